//! A plan prepared ahead, a part per call, so that a replan does not cost one tick the whole
//! plan (issue 17: a Table 3.3 tick p99 ≤ 30 µs with the replans).
//!
//! A plan's inputs (the phase x and duration τ of the replan tick, the state there) are known
//! only on that tick. The caller predicts them ([`crate::reference::DmpMpcSource`] steps a copy
//! of the phase clock to the next replan tick) and calls [`DmpMpc::prepare`] with the prediction,
//! then [`DmpMpc::prepare_part`] once per tick. [`DmpMpc::plan`] uses the prepared parts only if
//! its inputs equal the predicted ones bit for bit, the nominal did not change and no other plan
//! was made since; it then computes only the parts left. Otherwise it plans from scratch. Either
//! way the plan is the one [`DmpMpc::plan`] computes at once (`plan.rs`: the same parts on the
//! same inputs). The prepared parts live in their own buffers, so the current plan and its
//! [`DmpMpc::horizon_points`] are untouched until the plan is used.
//!
//! Allocation: the prepared buffers are sized on the first [`DmpMpc::prepare`] after the window
//! is sized (or grows); a prediction that would need a wider window is not prepared.

use super::plan::{NotBegun, Plan, Scratch};
use super::*;

/// A prepared plan: its buffers, its inputs and what it assumed.
#[derive(Debug)]
pub(super) struct Ahead {
    ws: Scratch,
    plan: Option<Plan>,
    x: f64,
    tau: f64,
    current: Sample,
    /// [`DmpMpc`]'s nominal generation, plan count and solver choice at [`DmpMpc::prepare`].
    generation: u64,
    plans: u64,
    use_active_set: bool,
}

impl Ahead {
    /// Nothing prepared; buffers for `points` points and `dof` DoF.
    pub(super) fn new(points: usize, dof: usize) -> Self {
        Ahead {
            ws: Scratch::new(points, dof),
            plan: None,
            x: 0.0,
            tau: 0.0,
            current: Sample::zeros(dof),
            generation: 0,
            plans: 0,
            use_active_set: true,
        }
    }
}

/// Bit-for-bit equality of two slices.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits())
}

impl DmpMpc {
    /// Starts preparing the plan that [`DmpMpc::plan`] would compute at phase `x` with duration
    /// `tau` from state `current` (discarding any plan prepared before). Nothing is computed
    /// yet: [`DmpMpc::prepare_part`] computes a part per call. Before the first plan (the window
    /// is not sized) and for a prediction that needs a wider window, nothing is prepared.
    pub fn prepare(&mut self, x: f64, tau: f64, current: &Sample) {
        self.ahead.plan = None;
        if self.window == 0 {
            return;
        }
        if self.ahead.ws.window != self.window {
            self.ahead.ws = self.ws.clone();
        }
        std::mem::swap(&mut self.ws, &mut self.ahead.ws);
        let begun = self.begin(x, tau, current, false);
        std::mem::swap(&mut self.ws, &mut self.ahead.ws);
        let plan = match begun {
            Ok(plan) => plan,
            Err(NotBegun::Failed(_) | NotBegun::NeedsResize) => return,
        };
        let ahead = &mut self.ahead;
        ahead.current.y.clone_from(&current.y);
        ahead.current.yd.clone_from(&current.yd);
        ahead.current.ydd.clone_from(&current.ydd);
        ahead.x = x;
        ahead.tau = tau;
        ahead.generation = self.nominal_generation;
        ahead.plans = self.plans;
        ahead.use_active_set = self.use_active_set;
        ahead.plan = Some(plan);
    }

    /// Computes the next part of the prepared plan; false when there is none to compute (nothing
    /// prepared, or every part done). A part is the nominal at up to 20 points, b and the row
    /// activity, the Gram block and the factor, one DoF's active-set solve, or the check.
    pub fn prepare_part(&mut self) -> bool {
        let Some(mut plan) = self.ahead.plan else {
            return false;
        };
        if plan.done() {
            return false;
        }
        let empty = Sample {
            y: Vec::new(),
            yd: Vec::new(),
            ydd: Vec::new(),
        };
        let current = std::mem::replace(&mut self.ahead.current, empty);
        std::mem::swap(&mut self.ws, &mut self.ahead.ws);
        self.part(&mut plan, &current);
        std::mem::swap(&mut self.ws, &mut self.ahead.ws);
        self.ahead.current = current;
        self.ahead.plan = Some(plan);
        true
    }

    /// The phase and duration of the prepared plan (None when nothing is prepared, or when what
    /// it was prepared from changed: the nominal, a plan made since, the solver choice).
    pub fn prepared_for(&self) -> Option<(f64, f64)> {
        let a = &self.ahead;
        let current = a.generation == self.nominal_generation
            && a.plans == self.plans
            && a.use_active_set == self.use_active_set;
        a.plan.filter(|_| current).map(|_| (a.x, a.tau))
    }

    /// Whether every part of the prepared plan is computed (false when nothing is prepared).
    pub fn prepared_done(&self) -> bool {
        self.ahead.plan.is_some_and(|p| p.done())
    }

    /// A plan at these inputs: the prepared one's parts if they apply (the prepared plan is
    /// consumed either way), else from scratch.
    pub(super) fn plan_or_finish(&mut self, x: f64, tau: f64, current: &Sample) -> MpcStatus {
        let Some(plan) = self.ahead.plan.take() else {
            return self.try_plan(x, tau, current);
        };
        let a = &self.ahead;
        let applies = a.x.to_bits() == x.to_bits()
            && a.tau.to_bits() == tau.to_bits()
            && same_bits(&a.current.y, &current.y)
            && same_bits(&a.current.yd, &current.yd)
            && a.generation == self.nominal_generation
            && a.plans == self.plans
            && a.use_active_set == self.use_active_set
            && a.ws.window == self.window;
        if !applies {
            return self.try_plan(x, tau, current);
        }
        std::mem::swap(&mut self.ws, &mut self.ahead.ws);
        self.prepared_used += 1;
        self.finish(plan, current)
    }

    /// Plans that used prepared parts (the others were computed at once).
    pub fn prepared_plans(&self) -> u64 {
        self.prepared_used
    }
}
