//! The ranges of the values a file can write (LANGUAGE.md, "Ranges"), and the one diagnostic a
//! value outside its range gets, `task::ir::out_of_range`, at the value.
//!
//! Each limit says what needs it: the machine (a tick count, a buffer), the math of the law it
//! feeds (`runtime/src/phase.rs`), or plain sense (a position 1 km away is a typo).

use super::Checker;
use super::units::qspan;
use crate::ast;
use crate::{Diagnostic, Severity, Span};

/// The slowest control rate, Hz: below it one tick is longer than a second, and no gain that
/// converges at 1 Hz moves a robot usefully.
pub const MIN_RATE_HZ: f64 = 1.0;
/// The fastest control rate, Hz: a 10 µs tick, ten times what a simulated robot can follow
/// (`task::run::rate`); the kinematic robot runs every rate in between.
pub const MAX_RATE_HZ: f64 = 100_000.0;
/// The longest `duration` and `tau`, s (about 31 years). Time is a 64-bit float counted in
/// seconds: at 1e9 s its resolution is 0.12 µs, still 80 times finer than the fastest tick.
pub const MAX_TIME_S: f64 = 1e9;
/// The largest DMP-MPC `horizon`, steps.
pub const MAX_HORIZON: f64 = 1000.0;
/// The longest time a DMP-MPC looks ahead, `horizon` × `step`, s.
pub const MAX_LOOKAHEAD_S: f64 = 60.0;
/// The most points one DMP-MPC plan constrains: horizon + 1 plus the substeps of the first two
/// steps, 2·(step/Δt − 1). Its buffers grow with points × kernels (with a 1000-kernel DMP,
/// 2000 points are 48 MB of basis rows), and the plan must be solved at every step.
pub const MAX_MPC_POINTS: f64 = 2000.0;
/// The most points a DMP-MPC plan may constrain and still be expected to be solved within a
/// tick at 500 Hz (a warning above it, `task::ir::slow_mpc_plan`). Measured on the 2-core
/// development machine (release build, 3-DoF demonstration, 30 kernels): the default plan at
/// 500 Hz, 59 points, takes 0.1 ms on average; 109 points 5 ms (60 ms at worst); 509 points
/// 43 ms. A plan runs inside the tick at which it is due, so a slower one delays that tick.
pub const MAX_REALTIME_MPC_POINTS: f64 = 100.0;
/// The largest `ft_sensor` force dead-band, N: a hand pushes with tens of newtons; a dead-band
/// above this would never let the robot move.
pub const MAX_FORCE_DEADBAND_N: f64 = 100.0;
/// The largest `ft_sensor` torque dead-band, N·m.
pub const MAX_TORQUE_DEADBAND_NM: f64 = 10.0;
/// The largest force admittance, m/(N·s): 1 N would push the hand at 1 m/s, beyond the arm's
/// Cartesian speed.
pub const MAX_FORCE_ADMITTANCE: f64 = 1.0;
/// The largest torque admittance, rad/(N·m·s): 1 N·m would turn the hand at 10 rad/s.
pub const MAX_TORQUE_ADMITTANCE: f64 = 10.0;
/// The largest apparent mass, kg, and rotational inertia, kg·m², of `ft_sensor(level:
/// acceleration)`: beyond them a push barely moves the hand.
pub const MAX_APPARENT_INERTIA: [f64; 2] = [1000.0, 100.0];
/// The largest apparent damping, N·s/m and N·m·s/rad.
pub const MAX_APPARENT_DAMPING: [f64; 2] = [10_000.0, 1000.0];

/// The softest `stiffness` / `spring`, N/m (force rows) and N·m/rad (torque rows): below it a
/// 1 N reference is more than a metre between the virtual and the physical frame (1 N·m more
/// than a radian), beyond the arm's reach; zero would make the task's Jacobian K·J vanish.
pub const MIN_STIFFNESS: f64 = 1.0;
/// The stiffest `stiffness` / `spring`, N/m and N·m/rad: ten times a robot arm's own
/// structure (10⁵–10⁶ N/m), where 1 N is 0.1 µm of offset, far below what a position servo
/// resolves; the Jacobian K·J enters the coupled composition's metric squared, and 10¹⁴
/// against its unit regularization already spends 14 of a double's 16 digits.
pub const MAX_STIFFNESS: f64 = 1e7;

/// The largest second-order phase gain α.
pub const MAX_ALPHA: f64 = 100.0;
/// The semi-implicit Euler step of the second-order phase (`runtime/src/phase.rs`) converges
/// while α·Δt/τ < 4(√2 − 1) ≈ 1.657 (its characteristic polynomial z² − (2 − u − u²/4)z +
/// (1 − u), u = α·Δt/τ, has both roots inside the unit circle).
pub const MAX_ALPHA_DT_PER_TAU: f64 = 1.656_854_249_492_38;
/// The largest magnitude of a length anywhere in a file, m.
pub const MAX_LENGTH_M: f64 = 1000.0;

/// A scalar as written, and its SI value `si` (in `unit`) when the unit scales it:
/// `1e308 ms (1e305 s)`, `0 Hz`.
fn written(q: &ast::Quantity, si: f64, unit: &str) -> String {
    let (ast::QuantityValue::Scalar(n), Some(u)) = (&q.value, &q.unit) else {
        return format!("{} {unit}", num(si));
    };
    if u.text == unit || n.value == si {
        format!("{} {}", num(n.value), u.text)
    } else {
        format!("{} {} ({} {unit})", num(n.value), u.text, num(si))
    }
}

/// A number as a diagnostic prints it: `1e308`, `0.5`.
pub(crate) fn num(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-4) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

impl Checker<'_> {
    /// Reports `task::ir::out_of_range` at `span` unless `ok`: "`what` is VALUE; it must be
    /// RANGE".
    pub(crate) fn in_range(
        &mut self,
        ok: bool,
        what: &str,
        shown: &str,
        range: &str,
        span: Span,
    ) -> bool {
        if ok {
            return true;
        }
        self.push(
            Diagnostic::error(
                "task::ir::out_of_range",
                format!("{what} is {shown}; it must be {range}"),
                span,
            )
            .with_label("out of range")
            .with_help(format!("allowed: {range} (LANGUAGE.md, \"Ranges\")")),
        );
        false
    }

    /// A time (`duration`, `tau`, `step`): positive, at most [`MAX_TIME_S`].
    pub(crate) fn time(&mut self, v: f64, what: &str, q: &ast::Quantity) -> bool {
        let ok = v > 0.0 && v <= MAX_TIME_S;
        let range = format!("positive and at most {} s", num(MAX_TIME_S));
        self.in_range(ok, what, &written(q, v, "s"), &range, qspan(q))
    }

    /// The control rate: [`MIN_RATE_HZ`] to [`MAX_RATE_HZ`].
    pub(crate) fn rate(&mut self, v: f64, q: &ast::Quantity) -> bool {
        let ok = (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&v);
        let range = format!("between {MIN_RATE_HZ} Hz and {MAX_RATE_HZ} Hz");
        self.in_range(ok, "`rate`", &written(q, v, "Hz"), &range, qspan(q))
    }

    /// The second-order phase's Euler step converges: α·Δt/τ < [`MAX_ALPHA_DT_PER_TAU`].
    pub(crate) fn second_order_step(&mut self, alpha: f64, tau: f64, dt: f64, span: Span) {
        let u = alpha * dt / tau;
        if u < MAX_ALPHA_DT_PER_TAU {
            return;
        }
        self.push(
            Diagnostic::error(
                "task::ir::out_of_range",
                format!(
                    "the second-order phase diverges: α·Δt/τ = {} · {} s / {} s = {} is not \
                     below {MAX_ALPHA_DT_PER_TAU:.3}",
                    num(alpha),
                    num(dt),
                    num(tau),
                    num(u)
                ),
                span,
            )
            .with_label("diverges at this rate")
            .with_help(format!(
                "lower `alpha` below {:.3}, lengthen `tau`, or raise the rate",
                MAX_ALPHA_DT_PER_TAU * tau / dt
            )),
        );
    }

    /// A DMP-MPC's `step` against the control period and its plan's size: `step` ≥ Δt,
    /// `horizon` × `step` ≤ [`MAX_LOOKAHEAD_S`], and at most [`MAX_MPC_POINTS`] points per plan.
    /// At the `step` (else the `horizon`, else the source) as written.
    pub(crate) fn mpc_plan_size(
        &mut self,
        horizon: usize,
        step: f64,
        horizon_span: Option<Span>,
        step_span: Option<Span>,
        source: Span,
    ) {
        let at_step = step_span.unwrap_or(source);
        let at_either = step_span.or(horizon_span).unwrap_or(source);
        let h = horizon as f64;
        if h * step > MAX_LOOKAHEAD_S {
            let what = format!("`horizon` × `step` ({} × {} s)", num(h), num(step));
            let range = format!("at most {MAX_LOOKAHEAD_S} s");
            self.in_range(
                false,
                &what,
                &format!("{} s", num(h * step)),
                &range,
                at_either,
            );
            return;
        }
        let Some(rate) = self.rate_hz else {
            return;
        };
        let dt = 1.0 / rate;
        if step < dt * (1.0 - 1e-9) {
            let range = format!(
                "at least the control period, {} s at {} Hz",
                num(dt),
                num(rate)
            );
            let what = if step_span.is_some() {
                "`step`"
            } else {
                "the default `step`"
            };
            self.in_range(false, what, &format!("{} s", num(step)), &range, at_step);
            return;
        }
        // As `runtime/src/synth/source.rs` builds it: step/Δt substeps in each of the first two
        // steps.
        let substeps = (step / dt).round().max(1.0);
        let points = h + 1.0 + h.min(2.0) * (substeps - 1.0);
        if points > MAX_MPC_POINTS {
            self.push(
                Diagnostic::error(
                    "task::ir::out_of_range",
                    format!(
                        "this DMP-MPC plan has {} points (horizon + 1 + 2·(step/Δt − 1) = {} + 1 \
                         + {}·({} − 1)), more than the {MAX_MPC_POINTS} one plan may constrain",
                        num(points),
                        num(h),
                        num(h.min(2.0)),
                        num(substeps)
                    ),
                    at_either,
                )
                .with_label("too large a plan")
                .with_help(format!(
                    "shorten `step` (each of the first two steps is checked at every {} s tick) \
                     or the `horizon`, or lower the rate",
                    num(dt)
                )),
            );
        } else if points > MAX_REALTIME_MPC_POINTS {
            self.push(
                Diagnostic::error(
                    "task::ir::slow_mpc_plan",
                    format!(
                        "this DMP-MPC plan has {} points (horizon + 1 + 2·(step/Δt − 1) = {} + 1 \
                         + {}·({} − 1)), more than the {MAX_REALTIME_MPC_POINTS} a plan can have \
                         and still be solved within a 2 ms tick",
                        num(points),
                        num(h),
                        num(h.min(2.0)),
                        num(substeps)
                    ),
                    at_either,
                )
                .with_severity(Severity::Warning)
                .with_label("slow to plan")
                .with_help(format!(
                    "a tick at which it replans (every `step`) may take much longer than the {} s \
                     of a tick (measured: 109 points, 5 ms on average); shorten `step` or the `horizon`, or \
                     lower the rate",
                    num(dt)
                )),
            );
        }
    }
}
