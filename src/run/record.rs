//! What a `taskc run` records: a description of the run ([`RunMeta`]: tasks, their axes,
//! units and bounds; joints and their limits) and one [`TickRow`] per control tick (the library's
//! record, built by `taskc_runtime::runner::Runner::step`). The CSV log, the summary and the plots
//! are all made from these.

use taskc_lang::ir;

use super::reach::ArmReach;

/// One task of the hierarchy, as the log shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskMeta {
    /// The task's name.
    pub name: String,
    /// Its type (written as in the language by [`ir::TaskKind::as_str`]).
    pub kind: ir::TaskKind,
    /// Priority rank for display: 1 for the highest strict level.
    pub rank: usize,
    /// One name per selected axis: `x y z rx ry rz` (Cartesian; η's components for the angular
    /// ones) or joint names (joint tasks).
    pub axes: Vec<String>,
    /// The unit of each axis: `m`, `rad`, `N`, `Nm`.
    pub units: Vec<&'static str>,
    /// Per axis: the `bound position` (lower, upper) that applies to it, if any.
    pub position_bounds: Vec<Option<(f64, f64)>>,
    /// Per axis: the `bound velocity` (lower, upper), if any.
    pub velocity_bounds: Vec<Option<(f64, f64)>>,
    /// Per axis: whether it is velocity-controlled (K = 0, as the joint damping task of Tables
    /// 3.2–3.5 or the circle of Table 3.5): its tracking is judged on velocity, not position.
    pub velocity_controlled: Vec<bool>,
    /// For a Cartesian position or pose task on world axes: how far its frame reaches from the
    /// arm's shoulder (the evidence of "out of reach").
    pub reach: Option<ArmReach>,
}

/// One joint of the robot, with its limits.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMeta {
    /// The joint's name.
    pub name: String,
    /// Unit of its position: `m` (prismatic) or `rad`.
    pub unit: &'static str,
    /// Lower position limit.
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
    /// Velocity limit (symmetric).
    pub velocity: f64,
    /// Acceleration limit (symmetric), if the model gives one.
    pub acceleration: Option<f64>,
}

/// The description of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMeta {
    /// The `.task` file.
    pub spec: String,
    /// The model (`bundled`, `menagerie` or a path).
    pub model: String,
    /// The scene.
    pub scene: String,
    /// Control period, s.
    pub dt: f64,
    /// The physical robot's step, s (MuJoCo's timestep; the period for the kinematic robot).
    pub physics_timestep: f64,
    /// Robot steps per control tick.
    pub substeps: usize,
    /// How the tasks compose into one command (`run { objective … }`): `coupled`, `thesis` or
    /// `projected`.
    pub objective: &'static str,
    /// The tasks, in declaration order.
    pub tasks: Vec<TaskMeta>,
    /// The joints, in the order of q.
    pub joints: Vec<JointMeta>,
    /// The wrist F/T signal path, described, when the run reads the sensor through one
    /// (`taskc_runtime::ft::FtSettings::describe`): the log then has the external wrench's
    /// columns.
    pub ft: Option<String>,
    /// Whether the physical robot reports the contact force on the hand (a simulation, not the
    /// kinematic robot): the log then has the `contact.hand.{fx,fy,fz}` columns.
    pub contact: bool,
}

/// One task at one tick: the library's record ([`taskc_runtime::runner::TaskRecord`]).
pub use taskc_runtime::runner::TaskRecord as TaskRow;
/// One control tick: the library's record ([`taskc_runtime::runner::TickRecord`]).
pub use taskc_runtime::runner::TickRecord as TickRow;
