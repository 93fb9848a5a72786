//! The thesis's task hierarchies for TIAGo, built in code (Tables 3.2, 3.3, 3.4), toward a fixed
//! goal pose of the end-effector. The `.task` language will build the same from text; these are
//! what the controller tests and benchmarks run until then.

use nalgebra::{DMatrix, UnitQuaternion, Vector3};

use crate::controller::{Controller, ControllerConfig, ControllerError, Frame};
use crate::kinematics::Kinematics;
use crate::model::{ModelError, RobotModel};
use crate::projector::strict_chain;
use crate::reference::{Constant, PoseGoal};
use crate::task::{Axes, CartesianBounds, CartesianPose, Gains, JointPosition, Task};

/// Eqs. 3.1–3.3: end-effector position bounds [−0.15, −3, −1.5] m … [3, 3, 3] m and velocity
/// bounds ±0.5 m/s on every axis.
pub const THESIS_BOUNDS: CartesianBounds = CartesianBounds {
    position: Some(([-0.15, -3.0, -1.5], [3.0, 3.0, 3.0])),
    velocity: Some(([-0.5; 3], [0.5; 3])),
};

/// (M, D, K) = (1, 80, 300): the Cartesian tasks of Tables 3.2–3.4.
pub const CARTESIAN_GAINS: Gains = Gains::new(1.0, 80.0, 300.0);
/// (0, 80, 0): the joint damping task.
pub const JOINT_DAMPING: Gains = Gains::new(0.0, 80.0, 0.0);

/// Which table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Table {
    /// Position (priority 1), joint damping with limits (2).
    T3_2,
    /// Pose (1), joint damping with limits (2).
    T3_3,
    /// Position (1), orientation (2), joint damping with limits (3).
    T3_4,
}

/// The end-effector frame of the bundled TIAGo, as frame 0.
pub fn tiago_frames(model: &RobotModel) -> Result<Vec<Frame>, ModelError> {
    let chain = model.chain(taskc_stdlib::tiago::BASE_LINK, taskc_stdlib::tiago::EE_LINK)?;
    Ok(vec![Frame {
        name: "ee".into(),
        kinematics: Kinematics::from_chain(&chain),
    }])
}

/// The tasks and strict priority matrix of a table, toward the goal pose.
pub fn hierarchy(
    table: Table,
    n: usize,
    goal_position: Vector3<f64>,
    goal_orientation: UnitQuaternion<f64>,
) -> (Vec<Task>, DMatrix<f64>) {
    let goal = PoseGoal::new(goal_position, goal_orientation);
    let ee = CartesianPose { frame: 0 };
    let damping = Task::new(
        "rest",
        JointPosition,
        Axes::all_joints(n),
        Constant(vec![0.0; n]),
        JOINT_DAMPING,
    )
    .with_joint_limits();
    let tasks = match table {
        Table::T3_2 => vec![
            Task::new("reach", ee, Axes::position(), goal, CARTESIAN_GAINS)
                .with_bounds(THESIS_BOUNDS),
            damping,
        ],
        Table::T3_3 => vec![
            Task::new("reach", ee, Axes::pose(), goal, CARTESIAN_GAINS).with_bounds(THESIS_BOUNDS),
            damping,
        ],
        Table::T3_4 => vec![
            Task::new("reach", ee, Axes::position(), goal.clone(), CARTESIAN_GAINS)
                .with_bounds(THESIS_BOUNDS),
            Task::new("align", ee, Axes::orientation(), goal, CARTESIAN_GAINS),
            damping,
        ],
    };
    let nt = tasks.len();
    (tasks, strict_chain(nt))
}

/// A controller for the bundled TIAGo running `table` from `q0` toward the goal.
pub fn tiago_controller(
    table: Table,
    q0: &[f64],
    goal_position: Vector3<f64>,
    goal_orientation: UnitQuaternion<f64>,
    config: ControllerConfig,
) -> Result<Controller, ControllerError> {
    let setup = |e: ModelError| ControllerError::Setup(e.to_string());
    let model = RobotModel::from_urdf_str(taskc_stdlib::tiago::URDF).map_err(setup)?;
    let chain = model
        .chain(taskc_stdlib::tiago::BASE_LINK, taskc_stdlib::tiago::EE_LINK)
        .map_err(setup)?;
    let frames = tiago_frames(&model).map_err(setup)?;
    let (tasks, priority) = hierarchy(table, chain.dof(), goal_position, goal_orientation);
    Controller::new(frames, chain.limits(), tasks, priority, config, q0)
}

/// The goal the controller tests and benchmarks reach for: 20 cm forward, 10 cm to the right
/// and 15 cm down from the end-effector's pose under `table` at `q0`, its orientation turned by
/// `turn` (applied after the home orientation's, in the base frame). Returns
/// (goal position, goal orientation) for [`tiago_controller`].
pub fn goal_from_home(
    table: Table,
    q0: &[f64],
    turn: UnitQuaternion<f64>,
) -> Result<(Vector3<f64>, UnitQuaternion<f64>), ControllerError> {
    let probe = tiago_controller(
        table,
        q0,
        Vector3::zeros(),
        UnitQuaternion::identity(),
        ControllerConfig::default(),
    )?;
    let home = probe
        .virtual_frames()
        .first()
        .map(|f| f.pose)
        .ok_or_else(|| ControllerError::Setup("the TIAGo controller has no frame".to_string()))?;
    Ok((
        home.translation.vector + Vector3::new(0.20, -0.10, -0.15),
        turn * home.rotation,
    ))
}

/// 0.5 rad about the tilted axis (0.3, 1, −0.4): the turn of [`goal_from_home`] in the
/// Table 3.3 runs.
pub fn tilted_turn() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vector3::new(0.3, 1.0, -0.4)),
        0.5,
    )
}
