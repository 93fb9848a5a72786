//! A taught motion executed by the controller: a pose DMP (position + quaternion) fitted to a
//! smooth end-effector demonstration, run under Table 3.3 (pose > joint damping) on the
//! kinematic TIAGo. The virtual end-effector tracks the DMP reference.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Arc;

use nalgebra::{Unit, UnitQuaternion, Vector3};
use taskc_runtime::controller::{Controller, ControllerConfig};
use taskc_runtime::dmp::{Dmp, FitOptions, QuatDmp};
use taskc_runtime::phase::{Canonical, DurationLaw};
use taskc_runtime::projector::strict_chain;
use taskc_runtime::reference::{Constant, PoseDmpSource, shared_clock};
use taskc_runtime::specs::{CARTESIAN_GAINS, JOINT_DAMPING, THESIS_BOUNDS, tiago_frames};
use taskc_runtime::task::{Axes, CartesianPose, Task};
use taskc_runtime::{KinematicRobot, PhysicalRobot, RobotModel};
use taskc_stdlib::tiago;

#[test]
fn pose_dmp_is_tracked_under_table_3_3() {
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let chain = model.chain(tiago::BASE_LINK, tiago::EE_LINK).unwrap();
    let frames = tiago_frames(&model).unwrap();
    let home = frames[0].kinematics.pose(&tiago::HOME).unwrap();
    // The demonstration: 6 s, minimum-jerk from home to a pose 25 cm and 0.5 rad away.
    let tau = 6.0;
    let times: Vec<f64> = (0..=3000).map(|k| k as f64 * 0.002).collect();
    let dp = Vector3::new(0.18, -0.12, -0.12);
    let axis = Unit::new_normalize(Vector3::new(0.3, 1.0, -0.4));
    let mj = |t: f64| {
        let s = t / tau;
        10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)
    };
    let positions: Vec<Vec<f64>> = times
        .iter()
        .map(|t| (home.translation.vector + dp * mj(*t)).as_slice().to_vec())
        .collect();
    let orientations: Vec<UnitQuaternion<f64>> = times
        .iter()
        .map(|t| UnitQuaternion::from_axis_angle(&axis, 0.5 * mj(*t)) * home.rotation)
        .collect();
    let position = Dmp::fit(&times, &positions, FitOptions::default()).unwrap();
    let orientation = QuatDmp::fit(&times, &orientations, FitOptions::default()).unwrap();

    let clock = shared_clock(Canonical::Forward, tau, DurationLaw::Constant);
    let source = PoseDmpSource::new(
        Some(position.clone()),
        Some(orientation.clone()),
        Arc::clone(&clock),
    );
    let tasks = vec![
        Task::new(
            "reach",
            CartesianPose { frame: 0 },
            Axes::pose(),
            source,
            CARTESIAN_GAINS,
        )
        .with_bounds(THESIS_BOUNDS),
        Task::new(
            "rest",
            taskc_runtime::task::JointPosition,
            Axes::all_joints(8),
            Constant(vec![0.0; 8]),
            JOINT_DAMPING,
        )
        .with_joint_limits(),
    ];
    let mut controller = Controller::new(
        frames,
        chain.limits(),
        tasks,
        strict_chain(2),
        ControllerConfig::default(),
        &tiago::HOME,
    )
    .unwrap();
    let mut robot = KinematicRobot::new(
        tiago::JOINTS.map(String::from).to_vec(),
        &tiago::HOME,
        0.002,
    )
    .unwrap();
    let (mut pos_sq, mut ori_sq, mut count) = (0.0, 0.0, 0.0);
    for _ in 0..4000 {
        let out = controller.tick(robot.state()).unwrap();
        let e = &out.tasks[0].error;
        pos_sq += e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        ori_sq += e[3] * e[3] + e[4] * e[4] + e[5] * e[5];
        count += 1.0;
        let q = out.q.clone();
        robot.command_positions(&q).unwrap();
        robot.step().unwrap();
    }
    let (pos_rms, ori_rms) = ((pos_sq / count).sqrt(), (ori_sq / count).sqrt());
    eprintln!(
        "pose DMP under 3.3: RMS tracking error {:.2} mm, {:.4} rad",
        pos_rms * 1e3,
        ori_rms
    );
    assert!(pos_rms <= 5e-3, "position RMS {pos_rms} m");
    assert!(ori_rms <= 0.02, "orientation RMS {ori_rms} rad");
    let end = controller.virtual_frames()[0].pose;
    assert!((end.translation.vector - (home.translation.vector + dp)).norm() < 1e-3);
    assert!(end.rotation.angle_to(orientations.last().unwrap()) < 0.01);
}
