//! DMP with an MPC extension (thesis 2.2.4, Eq. 2.28–2.34): the nominal DMP gives the reference,
//! a QP re-optimizes the kernel weights over a receding horizon so that the planned motion tracks
//! it while respecting position, velocity and acceleration limits.
//!
//! **Model.** A DMP is affine in its weights, so the plan of DoF d is the nominal reference plus a
//! correction in the same kernels (Eq. 2.28–2.29, Φ = I_n ⊗ φ̄ᵀ):
//!
//! ```text
//!   y_d(x) = y_nom,d(x) + φ(x)ᵀΔw_d,   ẏ_d = ẏ_nom,d + (φ'(x)·ẋ)ᵀΔw_d,
//!   ÿ_d = ÿ_nom,d + (φ''(x)·ẋ² + φ'(x)·ẍ)ᵀΔw_d
//! ```
//!
//! i.e. the optimized weights are w₁ = w_nom + Δw (in the units of the reference, after the DMP's
//! spatial scaling). Writing the plan as nominal + correction keeps both scaling forms of
//! [`Dmp`] exact (the unscaled form has a term linear in x that no weight vector represents).
//! The phase is linear during the horizon: ẋ = 1/τ, ẍ = 0, with τ given at each call.
//!
//! **One call of [`DmpMpc::plan`]** at phase x₀ with duration τ: horizon points
//! x_k = min(x₀ + k·T_s/τ, 1), k = 1..N (points past the end repeat the goal). The variables are
//!
//! * Δw of the kernels in a *window*: a fixed number W of consecutive kernels containing the union
//!   of the supports ([`super::Kernels::support`]) of x₀..x_N. Kernels outside the window are
//!   exactly zero at every point of the problem (truncation), so their weights are constants that
//!   do not enter it; they keep the last plan's values. Window kernels that are not in that union
//!   (the window is wider than needed) also keep their values.
//! * one slack s ≥ 0 per DoF and per derivative order that has soft limits (Eq. 2.31's s: the
//!   largest soft-limit violation of that DoF and order over the horizon).
//!
//! The cost is Eq. 2.30 plus a ridge:
//!
//! ```text
//!   Σ_k [(1−λ)‖y(x_k) − y_nom(x_k)‖² + λ‖ẏ(x_k) − ẏ_nom(x_k)‖²] + slack_weight·‖s‖² + ridge·‖Δw‖²
//! ```
//!
//! The ridge (small, [`MpcConfig::ridge`]) keeps the QP strictly convex: N points constrain fewer
//! directions than the W weights per DoF, and without it the weights the points do not see would be
//! arbitrary. Among the weight vectors that fit the points it picks the one closest to the nominal.
//!
//! The constraints, for every DoF:
//!
//! * soft limits at x₁..x_N: l_soft − s ≤ (y, ẏ, ÿ) ≤ u_soft + s (Eq. 2.31), penalized through s;
//! * hard limits l_hard ≤ (y, ẏ, ÿ) ≤ u_hard, never relaxed (the intent of Eq. 2.32, written as
//!   direct bounds) at x₁..x_N and at the substeps (below). The acceleration limits (soft and
//!   hard) also hold at x₀, where the plan's acceleration is free; position and velocity at x₀
//!   are the current state;
//! * the initial state (Eq. 2.33): y(x₀) = current y and ẏ(x₀) = current ẏ, so each plan continues
//!   from where the robot is. The current acceleration is not constrained (the planned acceleration
//!   may step at a replan; constraining it too makes the problem infeasible far more often);
//! * the final state (Eq. 2.34, relaxed to a band): when the last point is x_N = 1,
//!   |y(1) − g̃| ≤ final_tolerance with g̃ the goal clamped into the hard position limits (a goal
//!   outside them can only be approached). Velocity and acceleration at the end are left to the
//!   tracking cost. An infinite tolerance drops the constraint. If the limits make the band
//!   unreachable in the time left, the solve fails and the last plan is kept: slow the phase
//!   (a larger τ) instead.
//!
//! **Substeps.** Bounds at the horizon points alone do not bound the motion between them: with
//! points 50 ms apart the plan bulges between them (measured on a far-goal reach with the
//! velocity limit active: 3e-5 over the position limit, 7.5e-3 over a 0.25 velocity limit, 0.07
//! over the acceleration limit at 2 ms ticks). The hard limits are therefore also imposed at
//! [`MpcConfig::substeps`] − 1 points inside each of the first two steps: the first is the part
//! of the plan the robot follows before the next replan, the second keeps the next plan's start
//! inside the densely checked region (with the first step only, a plan may end it at a position
//! limit with velocity still pointing out, and the next problem is infeasible). With substeps =
//! T_s/Δt and replanning on control ticks, every tick the robot is sent satisfies the hard limits
//! (between ticks the measured excess was 5e-8 in position, 1.3e-6 in velocity, 2e-5 in
//! acceleration).
//!
//! **Solvers.** The QP separates into one small problem per DoF (W weights and that DoF's slacks;
//! nothing couples two DoF), and its cost has no linear term. Each is solved by Goldfarb–Idnani's
//! dual active-set method (exact, typically 5–60 steps and ~150 µs for a whole 3-DoF plan with
//! limits active). If that fails (step limit, numerical trouble, a result the checks reject, or
//! infeasibility, which clarabel then confirms) the whole QP goes to clarabel, built on its first
//! use and afterwards updated by value: its sparsity pattern is fixed — dense W×W blocks of P per
//! DoF, every window weight in every row of its DoF, rows that do not apply at a call (an infinite
//! bound, position rows at x₀, the final band before the horizon reaches the end) written as
//! 0·x ≤ 1. clarabel alone takes ~24 ms per plan (10–35 ms; ≈1 100 rows, ~15 iterations), the reason
//! for the active-set path ([`DmpMpc::set_active_set`] turns it off for comparisons). W is sized
//! on the first call for its τ over the whole phase range; a later call with a shorter τ (a
//! longer horizon in phase) that needs a wider window resizes the buffers and rebuilds clarabel's
//! pattern once.
//!
//! **Failures.** A failed solve (infeasible, not converged, a non-finite value) or a solution that
//! breaks a hard limit, the final band or the initial state by more than [`CHECK_TOLERANCE`]
//! keeps the last plan ([`MpcStatus::KeptLastPlan`]); [`DmpMpc::eval`] never returns NaN.
//!
//! **Run-time changes.** The plan is a snapshot: changing the nominal through
//! [`DmpMpc::nominal_mut`] (a new goal) takes effect at the next successful [`DmpMpc::plan`],
//! which starts from the current state, so the reference does not jump between replans and the
//! checked limits stay valid. Corrections kept outside the window are relative to the nominal.
//! τ is an argument of every call; the robot's current ẏ is what it is, whatever the new τ.
//!
//! **Parts and plans prepared ahead.** A plan is a fixed sequence of parts (`plan.rs`: the
//! nominal at 20 points at a time, the rows, the Gram block and the factor, one DoF's
//! active-set solve each, the check). [`DmpMpc::plan`] runs them all; [`DmpMpc::prepare`] and
//! [`DmpMpc::prepare_part`] run them one call at a time, on earlier ticks, for predicted inputs,
//! in buffers of their own, and [`DmpMpc::plan`] uses them only for the same inputs bit for bit
//! (`ahead.rs`), so the plan is the same either way.
//!
//! Nothing is allocated per call on the active-set path; clarabel's solve allocates, and so do a
//! changed nominal (one copy of it), a window that grows, and the first preparation after it
//! (the prepared plan's buffers).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus, ZeroConeT,
};

use super::position::{Dmp, Sample};

/// A solution may break a hard limit, the final band or the initial state by at most
/// this much, times (1 + |bound|), before it is rejected (clarabel's feasibility tolerance is 1e-8).
pub const CHECK_TOLERANCE: f64 = 1e-7;

/// A derivative order of the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Order {
    /// y.
    Position,
    /// ẏ.
    Velocity,
    /// ÿ.
    Acceleration,
}

impl Order {
    /// The three orders, in order.
    pub const ALL: [Order; 3] = [Order::Position, Order::Velocity, Order::Acceleration];

    fn index(self) -> usize {
        match self {
            Order::Position => 0,
            Order::Velocity => 1,
            Order::Acceleration => 2,
        }
    }
}

impl std::fmt::Display for Order {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Order::Position => "position",
            Order::Velocity => "velocity",
            Order::Acceleration => "acceleration",
        })
    }
}

/// Lower and upper limits per DoF for each derivative order; `None` means no limit of that order.
/// Single entries may be ±∞ (no limit on that side of that DoF).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Limits {
    /// (lower, upper) of y.
    pub position: Option<(Vec<f64>, Vec<f64>)>,
    /// (lower, upper) of ẏ.
    pub velocity: Option<(Vec<f64>, Vec<f64>)>,
    /// (lower, upper) of ÿ.
    pub acceleration: Option<(Vec<f64>, Vec<f64>)>,
}

impl Limits {
    /// The limits of one order.
    pub fn get(&self, order: Order) -> Option<&(Vec<f64>, Vec<f64>)> {
        match order {
            Order::Position => self.position.as_ref(),
            Order::Velocity => self.velocity.as_ref(),
            Order::Acceleration => self.acceleration.as_ref(),
        }
    }
}

/// Parameters of the DMP-MPC.
#[derive(Debug, Clone, PartialEq)]
pub struct MpcConfig {
    /// Horizon points N ≥ 1.
    pub horizon: usize,
    /// Time between horizon points T_s, s (> 0); also the intended replanning period.
    pub step: f64,
    /// λ ∈ [0, 1]: weight of velocity tracking against position tracking (Eq. 2.30's H_i).
    pub lambda: f64,
    /// Weight of ‖s‖², the soft-limit violations (Eq. 2.30's H_s), > 0.
    pub slack_weight: f64,
    /// Weight of ‖Δw‖², the weights' change from the nominal, > 0 (strict convexity; keep it small
    /// against the tracking terms, which are O(1) per point).
    pub ridge: f64,
    /// Soft limits: may be exceeded, at a cost.
    pub soft: Limits,
    /// Hard limits: never exceeded at the horizon points. Soft limits must lie inside them.
    pub hard: Limits,
    /// Allowed |y(1) − goal| when the horizon reaches the end of the motion (≥ 0; ∞ disables).
    pub final_tolerance: f64,
    /// M ≥ 1: the hard limits are also imposed at the M − 1 points that split each of the first
    /// two steps into M equal parts ([x₀, x₁] is what the robot follows before the next replan).
    /// With M = T_s/Δt (Δt the control period) and replanning on control ticks, every tick is
    /// checked; between points the limits are not enforced (see the module documentation).
    pub substeps: usize,
}

impl Default for MpcConfig {
    /// N = 10, T_s = 50 ms, λ = 0.1, slack weight 10³, ridge 10⁻⁶, no limits, final tolerance
    /// 1 mm, 25 substeps (every 2 ms tick of a 500 Hz loop inside the first step).
    fn default() -> Self {
        MpcConfig {
            horizon: 10,
            step: 0.05,
            lambda: 0.1,
            slack_weight: 1e3,
            ridge: 1e-6,
            soft: Limits::default(),
            hard: Limits::default(),
            final_tolerance: 1e-3,
            substeps: 25,
        }
    }
}

/// The DMP-MPC: a nominal DMP, its limits, the current plan and the solver.
pub struct DmpMpc {
    /// The reference, as the user sets it.
    nominal: Dmp,
    /// The nominal the current plan is relative to (a copy taken at the last successful plan).
    base: Dmp,
    nominal_changed: bool,
    config: MpcConfig,
    dof: usize,
    n_kernels: usize,
    /// Orders with soft limits (one slack per DoF each) and with hard limits.
    soft_orders: Vec<Order>,
    hard_orders: Vec<Order>,
    /// Δw, DoF × kernels, row-major.
    correction: Vec<f64>,
    /// Window width W (0 before the first call).
    window: usize,
    /// The buffers of the last plan (points, basis, reference, rows, solution).
    ws: Scratch,
    /// A plan computed ahead, part by part ([`DmpMpc::prepare`]), in its own buffers.
    ahead: Ahead,
    /// Bumped by every [`DmpMpc::nominal_mut`] (a plan prepared before is stale).
    nominal_generation: u64,
    /// Calls of [`DmpMpc::plan`] so far (a plan prepared before the last one is stale).
    plans: u64,
    /// Plans that used prepared parts.
    prepared_used: u64,
    p_values: Vec<f64>,
    q: Vec<f64>,
    a_values: Vec<f64>,
    solver: Option<DefaultSolver<f64>>,
    use_active_set: bool,
    clarabel_calls: u64,
    solves: u64,
    failures: u64,
    last_status: Option<MpcStatus>,
}

impl std::fmt::Debug for DmpMpc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DmpMpc")
            .field("dof", &self.dof)
            .field("config", &self.config)
            .field("window", &self.window)
            .field("solver_built", &self.solver.is_some())
            .field("solves", &self.solves)
            .field("failures", &self.failures)
            .field("last_status", &self.last_status)
            .finish_non_exhaustive()
    }
}

/// Checks one set of limits; returns the orders that have them.
fn check_limits(limits: &Limits, kind: &'static str, dof: usize) -> Result<Vec<Order>, MpcError> {
    let mut orders = Vec::new();
    for order in Order::ALL {
        let Some((lo, hi)) = limits.get(order) else {
            continue;
        };
        for v in [lo, hi] {
            if v.len() != dof {
                return Err(MpcError::WrongDof {
                    kind,
                    order,
                    expected: dof,
                    got: v.len(),
                });
            }
        }
        for d in 0..dof {
            // NaN is not ordered; +∞ as a lower or −∞ as an upper bound is empty too.
            let ordered = matches!(
                lo[d].partial_cmp(&hi[d]),
                Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
            );
            if !ordered || lo[d] == f64::INFINITY || hi[d] == f64::NEG_INFINITY {
                return Err(MpcError::Inverted {
                    kind,
                    order,
                    dof: d,
                    lower: lo[d],
                    upper: hi[d],
                });
            }
        }
        orders.push(order);
    }
    Ok(orders)
}

/// The longest look-ahead `horizon` × `step`, s (the language's limit, LANGUAGE.md "Ranges").
pub const MAX_LOOKAHEAD_S: f64 = 60.0;

/// The most points one plan constrains, horizon + 1 + the substeps: the buffers grow with
/// points × kernels (the language's limit, LANGUAGE.md "Ranges").
pub const MAX_PLAN_POINTS: usize = 2000;

impl DmpMpc {
    /// An MPC around `nominal`. Checks the horizon, step and weights, the plan's size
    /// ([`MAX_LOOKAHEAD_S`], [`MAX_PLAN_POINTS`]), that every limit has one
    /// entry per DoF with lower ≤ upper, and that soft limits lie inside the hard ones.
    pub fn new(nominal: Dmp, config: MpcConfig) -> Result<Self, MpcError> {
        if config.horizon == 0 {
            return Err(MpcError::ZeroHorizon);
        }
        let params = [
            (
                "step",
                config.step,
                config.step > 0.0 && config.step.is_finite(),
                "> 0",
            ),
            (
                "lambda",
                config.lambda,
                (0.0..=1.0).contains(&config.lambda),
                "[0, 1]",
            ),
            (
                "slack_weight",
                config.slack_weight,
                config.slack_weight > 0.0 && config.slack_weight.is_finite(),
                "> 0",
            ),
            (
                "ridge",
                config.ridge,
                config.ridge > 0.0 && config.ridge.is_finite(),
                "> 0",
            ),
            (
                "final_tolerance",
                config.final_tolerance,
                config.final_tolerance >= 0.0,
                ">= 0",
            ),
            (
                "substeps",
                config.substeps as f64,
                config.substeps >= 1,
                ">= 1",
            ),
        ];
        let points = config.horizon as f64
            + 1.0
            + (config.horizon.min(DENSE_STEPS) as f64) * (config.substeps as f64 - 1.0);
        let lookahead = config.horizon as f64 * config.step;
        let sizes = [
            (
                "horizon × step",
                lookahead,
                lookahead <= MAX_LOOKAHEAD_S,
                "<= 60 s",
            ),
            (
                "plan points",
                points,
                points <= MAX_PLAN_POINTS as f64,
                "<= 2000",
            ),
        ];
        for (name, value, ok, expected) in params.into_iter().chain(sizes) {
            if !ok {
                return Err(MpcError::BadParameter {
                    name,
                    value,
                    expected,
                });
            }
        }
        let dof = nominal.dof();
        let soft_orders = check_limits(&config.soft, "soft", dof)?;
        let hard_orders = check_limits(&config.hard, "hard", dof)?;
        for &order in &soft_orders {
            let (Some((sl, su)), Some((hl, hu))) = (config.soft.get(order), config.hard.get(order))
            else {
                continue;
            };
            for d in 0..dof {
                if sl[d] < hl[d] || su[d] > hu[d] {
                    return Err(MpcError::SoftOutsideHard {
                        order,
                        dof: d,
                        soft_lower: sl[d],
                        soft_upper: su[d],
                        hard_lower: hl[d],
                        hard_upper: hu[d],
                    });
                }
            }
        }
        let n_kernels = nominal.kernels().len();
        let points = config.horizon + 1 + substep_count(config.horizon, config.substeps);
        Ok(DmpMpc {
            base: nominal.clone(),
            nominal,
            nominal_changed: false,
            dof,
            n_kernels,
            soft_orders,
            hard_orders,
            correction: vec![0.0; dof * n_kernels],
            window: 0,
            ws: Scratch::new(points, dof),
            ahead: Ahead::new(points, dof),
            nominal_generation: 0,
            plans: 0,
            prepared_used: 0,
            p_values: Vec::new(),
            q: Vec::new(),
            a_values: Vec::new(),
            solver: None,
            use_active_set: true,
            clarabel_calls: 0,
            solves: 0,
            failures: 0,
            last_status: None,
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MpcConfig {
        &self.config
    }

    /// The nominal DMP (the reference the next plan tracks).
    pub fn nominal(&self) -> &Dmp {
        &self.nominal
    }

    /// The nominal DMP, to change its goal or start at run time. The change takes effect at the
    /// next successful [`DmpMpc::plan`]; until then [`DmpMpc::eval`] gives the current plan.
    pub fn nominal_mut(&mut self) -> &mut Dmp {
        self.nominal_changed = true;
        self.nominal_generation += 1;
        &mut self.nominal
    }

    /// Successful plans so far.
    pub fn solves(&self) -> u64 {
        self.solves
    }

    /// Calls that kept the last plan.
    pub fn failures(&self) -> u64 {
        self.failures
    }

    /// How many times clarabel was called (every call with the active set off; otherwise only
    /// when the active-set solver failed).
    pub fn clarabel_calls(&self) -> u64 {
        self.clarabel_calls
    }

    /// Turns the dual active-set solver on (default) or off; off sends every call to clarabel
    /// (for comparisons).
    pub fn set_active_set(&mut self, on: bool) {
        self.use_active_set = on;
    }

    /// What the last [`DmpMpc::plan`] call did (None before the first).
    pub fn last_status(&self) -> Option<MpcStatus> {
        self.last_status
    }

    /// Window width W: kernels per DoF that are variables (0 before the first call).
    pub fn window(&self) -> usize {
        self.window
    }

    /// The phases x₀..x_N of the last [`DmpMpc::plan`] call (x₀ first; zeros before the first).
    pub fn horizon_points(&self) -> &[f64] {
        &self.ws.points[..=self.config.horizon]
    }

    /// The plan's correction Δw of the weights, DoF × kernels, row-major.
    pub fn correction(&self) -> &[f64] {
        &self.correction
    }

    /// The plan's reference at phase x with phase rates ẋ, ẍ (the nominal before any successful
    /// plan). Allocates nothing; always finite for finite input.
    pub fn eval(&mut self, x: f64, xd: f64, xdd: f64, out: &mut Sample) {
        let x = x.clamp(0.0, 1.0);
        // The base's kernels at x (already clamped) are the correction's basis.
        self.base.eval(x, xd, xdd, out);
        let range = self.base.kernels().support(x);
        let (phi, dphi, ddphi) = self.base.kernel_values();
        let n = self.n_kernels;
        for d in 0..self.dof {
            let (mut f, mut f1, mut f2) = (0.0, 0.0, 0.0);
            for i in range.clone() {
                let w = self.correction[d * n + i];
                f += w * phi[i];
                f1 += w * dphi[i];
                f2 += w * ddphi[i];
            }
            out.y[d] += f;
            out.yd[d] += f1 * xd;
            out.ydd[d] += f2 * xd * xd + f1 * xdd;
        }
    }

    /// Re-plans from phase `x` (the robot's current phase) with duration `tau` (s; ẋ = 1/τ) and the
    /// robot's current state `current` (its `y` and `yd`; `ydd` is not used). On success the new
    /// plan replaces the old one; otherwise the old one stays (see [`MpcStatus`]).
    ///
    /// If a plan prepared by [`DmpMpc::prepare`] is pending for the same `x`, `tau` and state,
    /// bit for bit, and nothing changed since (no other plan, no nominal change), its parts are
    /// used and only the ones left are computed; the result is the same as planning here.
    pub fn plan(&mut self, x: f64, tau: f64, current: &Sample) -> MpcStatus {
        let status = self.plan_or_finish(x, tau, current);
        self.plans += 1;
        match status {
            MpcStatus::ActiveSet { .. } | MpcStatus::Solved { .. } => self.solves += 1,
            MpcStatus::KeptLastPlan { .. } => self.failures += 1,
        }
        self.last_status = Some(status);
        status
    }

    /// The clarabel path: A and the data updates, the solve, the checks. The solution is in `x`.
    fn solve_with_clarabel(&mut self, current: &Sample) -> Result<u32, MpcFailure> {
        self.clarabel_calls += 1;
        self.fill_p();
        self.fill_a();
        if self
            .p_values
            .iter()
            .chain(&self.a_values)
            .chain(&self.ws.b)
            .any(|v| !v.is_finite())
        {
            return Err(MpcFailure::Numerical);
        }
        let updated = crate::qp::update_in_place(
            self.solver.as_mut(),
            &self.p_values,
            &self.a_values,
            &self.q,
            &self.ws.b,
        );
        if !updated {
            self.solver = self.build_solver();
        }
        let Some(solver) = self.solver.as_mut() else {
            return Err(MpcFailure::Numerical);
        };
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(MpcFailure::Infeasible);
            }
            SolverStatus::MaxIterations | SolverStatus::MaxTime => {
                return Err(MpcFailure::NotConverged);
            }
            _ => return Err(MpcFailure::Numerical),
        }
        if solver.solution.x.len() != self.ws.x.len()
            || solver.solution.x.iter().any(|v| !v.is_finite())
        {
            return Err(MpcFailure::Numerical);
        }
        let iterations = solver.solution.iterations;
        self.ws.x.copy_from_slice(&solver.solution.x);
        if !self.check(&self.ws.x, current) {
            return Err(MpcFailure::LimitCheck);
        }
        Ok(iterations)
    }
}

/// Steps from x₀ covered by the substeps (the first is followed, the second keeps the next plan's
/// start away from the edge of the checked region).
const DENSE_STEPS: usize = 2;

/// Number of substeps: M − 1 inside each of the first (up to) [`DENSE_STEPS`] steps.
fn substep_count(horizon: usize, substeps: usize) -> usize {
    horizon.min(DENSE_STEPS) * (substeps - 1)
}

/// Offset of substep i from x₀, in steps: 1/M, …, (M−1)/M, 1 + 1/M, …
fn substep_offset(i: usize, substeps: usize) -> f64 {
    let per_step = substeps - 1;
    (i / per_step) as f64 + ((i % per_step) + 1) as f64 / substeps as f64
}

fn fail(reason: MpcFailure) -> MpcStatus {
    MpcStatus::KeptLastPlan { reason }
}

mod ahead;
mod dual;
mod plan;
mod rows;
mod status;

use ahead::Ahead;
use dual::{DualActiveSet, Row, cholesky};
use plan::Scratch;
pub use status::{MpcError, MpcFailure, MpcStatus};

#[cfg(test)]
mod ahead_tests;
#[cfg(test)]
mod tests;
