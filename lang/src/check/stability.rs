//! Gains against the control rate: does Eq. 2.36's discrete loop converge, and does it chatter?
//!
//! Each tick, Eq. 2.36 commands ξ̇*ₖ = ξ̇ₖ + (M·ξ̈_r + D·(ξ̇_r − ξ̇ₖ) + K·(ξ_r − ξₖ))·Δt and the
//! virtual robot integrates it exactly when the task is achievable: ξₖ₊₁ = ξₖ + ξ̇*ₖ·Δt,
//! ξ̇ₖ₊₁ = ξ̇*ₖ. With the reference frozen and e = ξ_r − ξ, one tick maps the error as
//!
//! ```text
//! [eₖ₊₁; ėₖ₊₁] = [[1 − K·Δt², Δt·(1 − D·Δt)]; [−K·Δt, 1 − D·Δt]] · [eₖ; ėₖ]
//! ```
//!
//! (semi-implicit Euler of ë + D·ė + K·e = 0; M only scales the feed-forward). In the
//! dimensionless numbers a = D·Δt and b = K·Δt² its characteristic polynomial is
//! λ² − (2 − a − b)·λ + (1 − a). The Jury conditions for both roots inside the unit circle are
//! 0 < a < 2, b > 0 and 2a + b < 4; the last one implies a < 2. So, per axis:
//!
//! | region | rule | verdict |
//! |---|---|---|
//! | unstable | 2·D·Δt + K·Δt² ≥ 4 | error `task::ir::unstable_gains`: a root on or outside the unit circle |
//! | chatter | otherwise, D·Δt > 1 or D·Δt + K·Δt² > 2 | warning `task::ir::chattering_gains`: a root with negative real part |
//! | well damped | D·Δt ≤ 1 and D·Δt + K·Δt² ≤ 2 | clean |
//!
//! Edges: with K = 0 (a velocity task) the root λ = 1 is the position, which the task does not
//! control; the velocity error obeys ėₖ₊₁ = (1 − a)·ėₖ, and the rules above reduce to a < 2
//! (stable) and a > 1 (chatter). With D = 0 and 0 < b < 4 the roots lie on the unit circle:
//! the continuous loop's own undamped oscillation, which no rate changes, so it is not this
//! check's business (nor is any continuous under-damping, D² < 4K). D = K = 0 has no feedback.
//!
//! "Chatter" is a root with negative real part: a real root λ < 0 flips the error's sign every
//! tick; a complex pair with Re λ < 0 turns more than 90° per tick, an oscillation with a period
//! under four ticks. Both boundaries are lines in (a, b) (Re λ = 0 is T = 0, a real root 0 is
//! det = 0), so the rate each needs has a closed form: the loop is stable above
//! (D + √(D² + 4K))/4 Hz and free of chatter from max(D, (D + √(D² + 8K))/4) Hz.

use super::Checker;
use crate::{Diagnostic, Severity, Span, ir};

/// Where one axis's D and K were written: the property (0 `gains`, 1 `gains.linear`,
/// 2 `gains.angular`) and the span of the gain (`D 80`); `None` for a default 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Written {
    pub(crate) d: Option<(usize, Span)>,
    pub(crate) k: Option<(usize, Span)>,
}

/// What the discrete loop of one axis does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// No root with negative real part and all controlled roots inside the unit circle (or no
    /// feedback, or the undamped D = 0 loop).
    WellDamped,
    /// Converges, but a root has negative real part: the error changes sign tick by tick.
    Chatters,
    /// A controlled root on or outside the unit circle: the error does not decay.
    Unstable,
}

/// The verdict for a = D·Δt and b = K·Δt² (both ≥ 0).
pub(crate) fn verdict(a: f64, b: f64) -> Verdict {
    if a == 0.0 && b == 0.0 {
        Verdict::WellDamped
    } else if 2.0 * a + b >= 4.0 {
        Verdict::Unstable
    } else if a > 1.0 || a + b > 2.0 {
        Verdict::Chatters
    } else {
        Verdict::WellDamped
    }
}

/// The two roots of λ² − (2 − a − b)·λ + (1 − a), as (re, im); the larger modulus first.
pub(crate) fn roots(a: f64, b: f64) -> [(f64, f64); 2] {
    let trace = 2.0 - a - b;
    let det = 1.0 - a;
    let disc = trace * trace - 4.0 * det;
    if disc < 0.0 {
        let (re, im) = (trace / 2.0, (-disc).sqrt() / 2.0);
        return [(re, im), (re, -im)];
    }
    // The root away from zero first, the other from the product, without cancellation.
    let big = (trace + trace.signum() * disc.sqrt()) / 2.0;
    let small = if big == 0.0 { 0.0 } else { det / big };
    [(big, 0.0), (small, 0.0)]
}

/// The largest modulus of the roots the gains control: with K = 0 the position's root 1 is
/// left out.
pub(crate) fn spectral_radius(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        return (1.0 - a).abs();
    }
    let [(re, im), _] = roots(a, b);
    re.hypot(im)
}

/// The lowest rate (Hz) at which D and K are stable: 2·D/f + K/f² < 4 for every f above it.
pub(crate) fn stable_rate(d: f64, k: f64) -> f64 {
    (d + (d * d + 4.0 * k).sqrt()) / 4.0
}

/// The lowest rate (Hz) from which D and K do not chatter: D/f ≤ 1 and D/f + K/f² ≤ 2.
pub(crate) fn calm_rate(d: f64, k: f64) -> f64 {
    d.max((d + (d * d + 8.0 * k).sqrt()) / 4.0)
}

/// A number for a message: four significant digits, trailing zeros trimmed.
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return crate::print::num(v);
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    s.to_string()
}

/// The names of a task's axes in the order of [`ir::Gains`].
fn axis_names(axes: &ir::Axes, joints: &[String]) -> Vec<String> {
    match axes {
        ir::Axes::Cartesian { linear, angular } => {
            let lin = ["x", "y", "z"].iter().zip(linear.select);
            let ang = ["rx", "ry", "rz"].iter().zip(angular.select);
            lin.chain(ang)
                .filter(|(_, on)| *on)
                .map(|(n, _)| n.to_string())
                .collect()
        }
        ir::Axes::Joints(j) => j
            .iter()
            .map(|i| {
                joints
                    .get(*i)
                    .cloned()
                    .unwrap_or_else(|| format!("joint {i}"))
            })
            .collect(),
    }
}

/// The span a diagnostic about D and K points at: both gains when one property wrote them,
/// else the one that weighs more (`d_first`).
fn gains_span(w: &Written, d_first: bool, fallback: Span) -> Span {
    match (w.d, w.k) {
        (Some((pd, sd)), Some((pk, sk))) if pd == pk && sd.file == sk.file => {
            Span::new(sd.file, sd.start.min(sk.start), sd.end.max(sk.end))
        }
        (Some((_, sd)), Some((_, sk))) => {
            if d_first {
                sd
            } else {
                sk
            }
        }
        (Some((_, s)), None) | (None, Some((_, s))) => s,
        (None, None) => fallback,
    }
}

impl Checker<'_> {
    /// Checks a task's gains against the control rate (module doc): `task::ir::unstable_gains`
    /// or `task::ir::chattering_gains`, once per distinct (D, K) of the task.
    pub(crate) fn gains_at_rate(
        &mut self,
        axes: &ir::Axes,
        gains: &ir::Gains,
        written: &[Written],
        fallback: Span,
    ) {
        let Some(rate) = self.rate_hz else { return };
        let names = axis_names(axes, &self.robot.joints);
        let mut pairs: Vec<(f64, f64, Vec<usize>)> = Vec::new();
        for (i, (d, k)) in gains.d.iter().zip(&gains.k).enumerate() {
            match pairs.iter_mut().find(|(pd, pk, _)| pd == d && pk == k) {
                Some(p) => p.2.push(i),
                None => pairs.push((*d, *k, vec![i])),
            }
        }
        let mixed = pairs.len() > 1;
        for (d, k, on) in &pairs {
            let on_axes = if mixed {
                let n: Vec<&str> = on
                    .iter()
                    .filter_map(|i| names.get(*i))
                    .map(|s| s.as_str())
                    .collect();
                format!(" on {}", n.join(", "))
            } else {
                String::new()
            };
            let w = on.first().and_then(|i| written.get(*i)).copied();
            let w = w.unwrap_or(Written { d: None, k: None });
            if let Some(diag) = at_rate(*d, *k, rate, &on_axes, &w, fallback) {
                self.push(diag);
            }
        }
    }
}

/// The diagnostic for one (D, K) at `rate` Hz, if any.
fn at_rate(d: f64, k: f64, rate: f64, on: &str, w: &Written, fallback: Span) -> Option<Diagnostic> {
    let dt = 1.0 / rate;
    let (a, b) = (d * dt, k * dt * dt);
    let verdict = verdict(a, b);
    if verdict == Verdict::WellDamped {
        return None;
    }
    let mut written = Vec::new();
    if d > 0.0 {
        written.push(format!("D {}", short(d)));
    }
    if k > 0.0 {
        written.push(format!("K {}", short(k)));
    }
    let gains = written.join(", ");
    let hz = short(rate);
    let numbers = format!("D·Δt = {}, K·Δt² = {}", short(a), short(b));
    let calm = calm_rate(d, k).ceil();
    if verdict == Verdict::Unstable {
        let rho = spectral_radius(a, b);
        let span = gains_span(w, 2.0 * a >= b, fallback);
        let grows = if rho > 1.0 { "grows" } else { "does not decay" };
        let limit = if k == 0.0 {
            format!(
                "a velocity loop (K = 0) converges only while D·Δt < 2: D below {} 1/s",
                short(2.0 * rate)
            )
        } else if a >= 2.0 {
            format!(
                "the loop converges only while 2·D·Δt + K·Δt² < 4, so D must be below {} 1/s \
                 whatever K",
                short(2.0 * rate)
            )
        } else {
            format!(
                "the loop converges only while 2·D·Δt + K·Δt² < 4: with D {}, K must be below \
                 {} 1/s^2",
                short(d),
                short((4.0 - 2.0 * a) * rate * rate)
            )
        };
        let faster = (stable_rate(d, k).floor() + 1.0).max(1.0);
        return Some(
            Diagnostic::error(
                "task::ir::unstable_gains",
                format!(
                    "the gains {gains}{on} are unstable at {hz} Hz: {numbers}, spectral radius {} ≥ 1",
                    short(rho)
                ),
                span,
            )
            .with_label(format!("the error {grows} every tick"))
            .with_help(format!(
                "at {hz} Hz {limit}; or raise the rate to {} Hz or more ({} Hz or more to avoid \
                 chatter)",
                short(faster),
                short(calm)
            )),
        );
    }
    let span = gains_span(w, a >= b, fallback);
    let [(re, im), (re2, _)] = roots(a, b);
    let how = if im != 0.0 {
        let turn = im.atan2(re).to_degrees();
        format!(
            "its poles turn {}° per tick, an oscillation of period {} ticks",
            short(turn),
            short(360.0 / turn)
        )
    } else {
        format!(
            "its root {} flips the error's sign every tick",
            short(re.min(re2))
        )
    };
    let limit = if k == 0.0 {
        format!(
            "a velocity loop (K = 0) is free of chatter while D·Δt ≤ 1: D at most {} 1/s",
            short(rate)
        )
    } else if a > 1.0 {
        format!(
            "the loop is free of chatter while D·Δt ≤ 1 and D·Δt + K·Δt² ≤ 2, so D must be at \
             most {} 1/s",
            short(rate)
        )
    } else {
        format!(
            "the loop is free of chatter while D·Δt ≤ 1 and D·Δt + K·Δt² ≤ 2: with D {}, K at \
             most {} 1/s^2",
            short(d),
            short((2.0 - a) * rate * rate)
        )
    };
    Some(
        Diagnostic::error(
            "task::ir::chattering_gains",
            format!("the gains {gains}{on} chatter at {hz} Hz: {numbers}; {how}"),
            span,
        )
        .with_label("chatters at the tick rate")
        .with_help(format!(
            "at {hz} Hz {limit}; or raise the rate to {} Hz or more",
            short(calm)
        ))
        .with_severity(Severity::Warning),
    )
}

#[cfg(test)]
mod tests;
