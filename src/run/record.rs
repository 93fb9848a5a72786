//! What a `taskc run` records: a description of the run ([`RunMeta`]: tasks, their axes,
//! units and bounds; joints and their limits) and one [`TickRow`] per control tick. The CSV log,
//! the summary and the plots are all made from these.

use super::reach::ArmReach;

/// One task of the hierarchy, as the log shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskMeta {
    /// The task's name.
    pub name: String,
    /// Its type as written (`cartesian.pose`, `joint.position`, …).
    pub kind: String,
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
}

/// One task at one tick; every vector has one entry per selected axis.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TaskRow {
    /// The reference Fᵀ·ξ_r.
    pub reference: Vec<f64>,
    /// The virtual robot's task state Fᵀ·ξ_v.
    pub virtual_state: Vec<f64>,
    /// The physical robot's task state Fᵀ·ξ_p; for an indirect force, the wrist F/T sensor's
    /// force (world axes) less its value at the first tick.
    pub physical_state: Vec<f64>,
    /// The reference rate Fᵀ·ξ̇_r.
    pub reference_rate: Vec<f64>,
    /// The virtual task velocity this tick commands, J̃·q̇_cmd (what the QP's bounds hold).
    pub virtual_rate: Vec<f64>,
    /// The physical task velocity Fᵀ·ξ̇_p; for a force task, its physical value differenced
    /// over the tick (0 at the first).
    pub physical_rate: Vec<f64>,
    /// Whether one of the task's Cartesian bounds is active.
    pub bound_active: bool,
    /// Directions of the task the projector kept (below the task's dimension when tasks above
    /// it, or a singular posture, took the others).
    pub rank: usize,
}

/// One control tick.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TickRow {
    /// Controller time at the start of the tick, s.
    pub time: f64,
    /// Per task, in declaration order.
    pub tasks: Vec<TaskRow>,
    /// Virtual joint positions at the start of the tick (the previous tick's command), where
    /// the tick's virtual frames and task states are.
    pub q_virtual: Vec<f64>,
    /// Physical joint positions.
    pub q_physical: Vec<f64>,
    /// Virtual joint velocities: the commanded q̇.
    pub qd_virtual: Vec<f64>,
    /// Physical joint velocities.
    pub qd_physical: Vec<f64>,
    /// Per joint: whether its limit row (Eq. 2.54) is active.
    pub limit_active: Vec<bool>,
    /// How the QP was solved: `unconstrained`, `active_set`, `clarabel` or `failed`.
    pub qp: &'static str,
    /// Wall time of the controller tick, µs.
    pub tick_us: f64,
    /// The physical robot's contacts with the scene at the tick's state: (robot body, object).
    pub contacts: Vec<(String, String)>,
}
