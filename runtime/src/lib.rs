//! taskc's runtime: everything a control tick needs, as a library that runs without a simulator.
//!
//! | module | job |
//! |---|---|
//! | [`model`] | the robot model read from a URDF: joints, limits, serial chains |
//! | [`robot`] | the robot boundary: [`PhysicalRobot`], its state, and the pure-Rust [`KinematicRobot`] |
//! | [`hold`] | holding a posture for a time and measuring the drift (`taskc sim`) |
//!
//! Kinematics, tasks, the generalized projector, the QP controller and the DMPs come next
//! (see ARCHITECTURE.md at the repository root).

pub mod controller;
pub mod hold;
pub mod kinematics;
pub mod model;
pub mod projector;
pub mod qp;
pub mod quat;
pub mod robot;
pub mod specs;
pub mod task;

pub use hold::{HoldReport, hold_posture};
pub use model::{Chain, Joint, JointKind, JointLimits, ModelError, RobotModel};
pub use robot::{KinematicRobot, PhysicalRobot, RobotError, RobotState, Wrench};
