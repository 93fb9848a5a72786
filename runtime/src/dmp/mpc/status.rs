//! What the DMP-MPC refuses and reports: configuration errors, why a plan failed, and how a plan
//! was made.

use super::Order;

/// Why a configuration was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MpcError {
    /// The horizon has no point.
    #[error("the horizon needs at least one point")]
    ZeroHorizon,
    /// A scalar parameter is out of its range.
    #[error("{name} = {value} is out of range ({expected})")]
    BadParameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
    /// A limit vector does not have one entry per DoF.
    #[error("{kind} {order} limits have {got} entries, the DMP has {expected} DoF")]
    WrongDof {
        /// "soft" or "hard".
        kind: &'static str,
        /// The order.
        order: Order,
        /// DoF of the DMP.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// lower > upper, or a bound is NaN.
    #[error("{kind} {order} limits of DoF {dof}: [{lower}, {upper}] is not an interval")]
    Inverted {
        /// "soft" or "hard".
        kind: &'static str,
        /// The order.
        order: Order,
        /// The DoF.
        dof: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A soft limit lies outside the hard limit of the same DoF and order.
    #[error(
        "soft {order} limits of DoF {dof} [{soft_lower}, {soft_upper}] are not inside the hard ones [{hard_lower}, {hard_upper}]"
    )]
    SoftOutsideHard {
        /// The order.
        order: Order,
        /// The DoF.
        dof: usize,
        /// Soft lower bound.
        soft_lower: f64,
        /// Soft upper bound.
        soft_upper: f64,
        /// Hard lower bound.
        hard_lower: f64,
        /// Hard upper bound.
        hard_upper: f64,
    },
}

/// Why a plan was not replaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MpcFailure {
    /// x, τ or the current state is not finite, τ ≤ 0, or the state has the wrong length.
    InvalidInput,
    /// The constraints cannot all hold (e.g. the current state is too far outside the hard limits).
    Infeasible,
    /// clarabel hit its iteration limit.
    NotConverged,
    /// Numerical trouble, or a non-finite value in the data or the solution.
    Numerical,
    /// clarabel's solution breaks a hard limit, the final band or the initial state by more than
    /// [`CHECK_TOLERANCE`](super::CHECK_TOLERANCE).
    LimitCheck,
}

/// What a [`DmpMpc::plan`](super::DmpMpc::plan) call did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MpcStatus {
    /// A new plan from the dual active-set solver, in this many steps (all DoF).
    ActiveSet {
        /// Active-set steps (constraint additions and removals).
        steps: u32,
    },
    /// A new plan from clarabel, in this many interior-point iterations.
    Solved {
        /// clarabel's iterations.
        iterations: u32,
    },
    /// The solve failed; the last plan (or the nominal, before any plan) stays in use.
    KeptLastPlan {
        /// Why.
        reason: MpcFailure,
    },
}

impl MpcStatus {
    /// True when a new plan was made ([`MpcStatus::ActiveSet`] or [`MpcStatus::Solved`]).
    pub fn is_solved(&self) -> bool {
        !matches!(self, MpcStatus::KeptLastPlan { .. })
    }
}
