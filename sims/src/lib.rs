//! taskc's MuJoCo bridge: the simulated TIAGo behind `taskc_runtime::PhysicalRobot`.
//!
//! | module | job |
//! |---|---|
//! | [`source`] | which model: bundled URDF, Menagerie's `pal_tiago`, or a file (`--model`) |
//! | [`tiago`] | fix-ups every source gets: fixed base, F/T and end-effector sites, sensors, servos |
//! | [`rate`] | the physics of a control rate: substeps per tick and their timestep (≤ 2 ms) |
//! | [`scene`] | floor, table and the cubes of the thesis's experiments (`--scene`) |
//! | [`operator`] | the simulated person of kinesthetic teaching: a spring-damper hand on the gripper, scripted ([`operator::script`]) |
//! | [`robot`] | [`Simulation`]: MuJoCo model + data, stepping, joint state, wrist wrench, site poses |
//! | [`calibrate`] | the wrist F/T calibration's static poses, the sensor read through a `SensorModel`, the model's true payload |
//! | [`render`] | pictures: MuJoCo's offscreen renderer (EGL) on a mirror of the simulation, overlay markers |
//! | [`view`] | MuJoCo's interactive viewer on the mirror, at wall-clock pace (feature `viewer`) |
//! | [`error`] | what can go wrong setting a simulation up |
//!
//! MuJoCo 3.17.0 comes from the official `mujoco` wheel on PyPI, fetched by `build.rs`.

pub mod calibrate;
pub mod error;
pub mod operator;
pub mod rate;
pub mod render;
pub mod robot;
pub mod scene;
pub mod source;
pub mod tiago;
pub mod view;

pub use error::SimError;
pub use operator::{AppliedWrench, HandGains, Operator, OperatorError};
pub use rate::{Physics, RateError};
pub use robot::{Pose, Simulation, load_model};
pub use scene::{Scene, SceneParams};
pub use source::{MENAGERIE_VAR, ModelSource};
