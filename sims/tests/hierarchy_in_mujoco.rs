//! The thesis hierarchies on the simulated TIAGo: the controller commands the virtual robot's
//! positions to MuJoCo's position servos, physics at 2 ms, control at 500 Hz.
//!
//! Table 3.3 toward a goal pose 27 cm / 0.5 rad from home: the virtual end-effector converges,
//! the physical one follows it closely, and the physical joints stay within 0.01 rad (0.005 m for
//! the lift) of their limits.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use taskc_runtime::controller::ControllerConfig;
use taskc_runtime::runner::Runner;
use taskc_runtime::specs::{Table, tiago_controller};
use taskc_runtime::{PhysicalRobot, RobotModel};
use taskc_sims::{ModelSource, Scene, Simulation};
use taskc_stdlib::tiago;

#[test]
fn table_3_3_on_mujoco_converges_and_the_physical_robot_follows() {
    let (goal_p, goal_q) = taskc_runtime::specs::goal_from_home(
        Table::T3_3,
        &tiago::HOME,
        taskc_runtime::specs::tilted_turn(),
    )
    .unwrap();
    let controller = tiago_controller(
        Table::T3_3,
        &tiago::HOME,
        goal_p,
        goal_q,
        ControllerConfig::default(),
    )
    .unwrap();
    let sim = Simulation::load(&ModelSource::Bundled, Scene::Empty).unwrap();
    let limits = RobotModel::from_urdf_str(tiago::URDF)
        .unwrap()
        .chain(tiago::BASE_LINK, tiago::EE_LINK)
        .unwrap()
        .limits();
    let mut worst_limit = 0.0_f64;
    let mut worst_gap = 0.0_f64;
    let mut virtual_q = tiago::HOME.to_vec();
    let mut runner = Runner::new(controller, sim).unwrap().with_duration(8.0);
    let stats = runner.run(|record| {
        for (j, (q, l)) in record.q_physical.iter().zip(&limits).enumerate() {
            let margin = if j == 0 { 0.005 } else { 0.01 };
            let excess = (l.lower - q).max(q - l.upper).max(0.0);
            assert!(
                excess <= margin,
                "physical joint {j} at {q}, limits [{}, {}]",
                l.lower,
                l.upper
            );
            worst_limit = worst_limit.max(excess);
        }
        for (v, p) in record.q_virtual.iter().zip(&record.q_physical).skip(1) {
            worst_gap = worst_gap.max((v - p).abs());
        }
        virtual_q.copy_from_slice(&record.q_virtual);
        std::ops::ControlFlow::Continue(())
    });
    assert_eq!(stats.stopped, None);
    let (controller, sim, _) = runner.into_parts();
    // Virtual converged.
    let v = controller.virtual_frames()[0].pose;
    assert!(
        (v.translation.vector - goal_p).norm() < 1e-3,
        "virtual position error {}",
        (v.translation.vector - goal_p).norm()
    );
    assert!(v.rotation.angle_to(&goal_q) < 0.01);
    // Physical end-effector, by MuJoCo's own kinematics, close to the goal at rest.
    let ee = sim.ee_pose();
    let p_err = (Vector3::from(ee.pos) - goal_p).norm();
    let r = UnitQuaternion::from_matrix(&Matrix3::from_row_slice(&ee.rot));
    let o_err = r.angle_to(&goal_q);
    eprintln!(
        "3.3 on MuJoCo: physical EE error {:.2} mm / {:.4} rad; worst virtual-physical arm joint gap {:.4} rad; worst limit excess {:.2e}; {} ticks, RTF {:.1}, tick median {:.1} µs, p99 {:.1} µs, fallbacks {}",
        p_err * 1e3,
        o_err,
        worst_gap,
        worst_limit,
        stats.ticks,
        stats.real_time_factor(),
        stats.tick_quantile(0.5),
        stats.tick_quantile(0.99),
        stats.fallbacks
    );
    assert_eq!(stats.fallbacks, 0);
    assert!(
        p_err < 0.01,
        "physical EE {p_err} m from the goal (gravity sag of the servos)"
    );
    assert!(o_err < 0.03, "physical EE {o_err} rad from the goal");
    assert!(
        sim.state().qd.iter().all(|v| v.abs() < 0.05),
        "at rest: {:?}",
        sim.state().qd
    );
}
