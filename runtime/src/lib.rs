//! taskc's runtime: everything a control tick needs, as a library that runs without a simulator.
//!
//! | module | job |
//! |---|---|
//! | [`model`] | the robot model read from a URDF: joints, limits, serial chains |
//! | [`kinematics`] | forward kinematics and the 6×n geometric Jacobian of any link or offset frame |
//! | [`quat`] | unit quaternions: product, conjugate, log/exp (rotation vector), their Jacobians |
//! | [`task`] | task types ([`task::TaskModel`]), frames and axes (Eq. 2.37–2.40), references, Eq. 2.36 |
//! | [`projector`] | the generalized null-space projector with strict and soft priorities (Alg. 1, 2) |
//! | [`qp`] | the tick's QP (Eq. 2.48–2.57): exact shortcut, warm active set, clarabel fallback |
//! | [`controller`] | [`controller::Controller::tick`]: one control tick (Alg. 3) with diagnostics |
//! | [`specs`] | the thesis's Tables 3.2–3.4 built in code (tests, benchmarks) |
//! | [`dmp`] | movement primitives: kernels, positional and quaternion DMPs, DMP-MPC, the library file |
//! | [`phase`] | canonical (phase) and duration systems |
//! | [`reference`](mod@reference) | where a task's reference comes from: the [`reference::Reference`] trait, constants, `fn(t)`, DMP sources on the shared phase clock |
//! | [`files`] | the user's files: bounded reads of regular files only, outputs that never overwrite an input, stale temporary files |
//! | [`runner`] | the control loop ([`runner::Runner`]): controller + physical robot at the control rate, one typed record per tick, plan swaps |
//! | [`tick_times`] | tick-time quantiles from a fixed histogram (bounded memory, ≤ 0.5 % error) |
//! | [`wrench`] | the wrist F/T wrench in the world frame, tared at the first tick |
//! | [`ft`] | the F/T signal path: a real sensor's model (noise, offset, drift, saturation) and the Butterworth low-pass |
//! | [`robot`] | the robot boundary: [`PhysicalRobot`], its state, and the pure-Rust [`KinematicRobot`] |
//! | [`hold`] | holding a posture for a time and measuring the drift (`taskc sim`) |
//!
//! Admittance comes next (see ARCHITECTURE.md at the repository root). Benchmarks and their numbers: `runtime/README.md`.

pub mod controller;
pub mod coupled;
pub mod dmp;
pub mod files;
pub mod ft;
pub mod hold;
mod kernels;
pub mod kinematics;
pub mod model;
pub mod phase;
pub mod projector;
pub mod qp;
pub mod quat;
pub mod reference;
pub mod robot;
pub mod runner;
pub mod specs;
pub mod synth;
pub mod task;
pub mod tick_times;
pub mod wrench;

pub use hold::{HoldReport, hold_posture};
pub use model::{Chain, Joint, JointKind, JointLimits, ModelError, RobotModel};
pub use robot::{FailingRobot, KinematicRobot, PhysicalRobot, RobotError, RobotState, Wrench};
