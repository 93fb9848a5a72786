//! Where a task's reference comes from (thesis 2.3, Alg. 3): the [`Reference`] trait every
//! source implements, and every source the language has.
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | [`Reference`], [`RefSample`] (ξ_r, ξ̇_r, ξ̈_r in the task's full space) |
//! | `basic.rs` | [`Constant`], [`Init`], [`PoseGoal`], [`FnReference`] |
//! | `adapt.rs` | what synthesis wraps sources in: [`Scatter`] (values on the selected axes), [`Blocks`] (one source per block of a pose), [`PositionGoal`], [`Function`] (a `fn(t)` body) |
//! | `expr.rs` | the interpreter of `fn(t)` bodies, with exact first and second derivatives |
//! | `clock.rs` | the [`PhaseClock`] every DMP of a hierarchy runs on, and its [`ClockSettings`] |
//! | `dmp.rs` | [`DmpSource`], [`DmpMpcSource`], [`PoseDmpSource`] on the shared clock |
//! | `admittance.rs` | [`Admittance`] (`ft_sensor`): the external wrench in the [`SharedWrench`] slot, dead-banded, as a velocity (Alg. 4) or through an apparent mass and damping (Sec. 4.1) |

use std::fmt::Debug;

use nalgebra::UnitQuaternion;

mod adapt;
mod admittance;
mod basic;
mod clock;
mod dmp;
pub mod expr;
mod tape;

pub use adapt::{Blocks, Function, PositionGoal, Scatter};
pub use admittance::{
    Admittance, AdmittanceLevel, AdmittanceSettings, SharedWrench, WrenchEstimate, deadband,
    lock_wrench, shared_wrench,
};
pub use basic::{Constant, FnReference, Init, PoseGoal, RefFn};
pub use clock::{ClockSettings, PhaseClock, SharedClock, lock, shared_clock};
pub use dmp::{DmpMpcSource, DmpSource, PoseDmpSource};

/// A reference sample in the task's full space: ξ_r, ξ̇_r, ξ̈_r.
#[derive(Debug, Clone, PartialEq)]
pub struct RefSample {
    /// ξ_r.
    pub value: Vec<f64>,
    /// ξ̇_r.
    pub rate: Vec<f64>,
    /// ξ̈_r.
    pub accel: Vec<f64>,
}

impl RefSample {
    /// Zeros of length `dim`.
    pub fn zeros(dim: usize) -> Self {
        RefSample {
            value: vec![0.0; dim],
            rate: vec![0.0; dim],
            accel: vec![0.0; dim],
        }
    }
}

/// Where a task's reference comes from.
pub trait Reference: Debug + Send {
    /// Called once when the controller starts, with the task's initial full state and, for a
    /// Cartesian task, its frame's initial orientation Q₀.
    fn start(&mut self, _xi0: &[f64], _orientation0: Option<&UnitQuaternion<f64>>) {}

    /// Sees the task's current full state before [`sample`](Reference::sample), once per tick
    /// (a DMP source reports its tracking error to the duration system). No-op by default.
    fn observe(&mut self, _xi: &[f64]) {}

    /// Writes the reference at controller time `t` (full space). Must not allocate.
    fn sample(&mut self, t: f64, out: &mut RefSample);
}
