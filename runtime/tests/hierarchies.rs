//! The thesis's Table 3.3 and 3.4 hierarchies, run kinematically on the bundled TIAGo from the
//! home posture toward a fixed goal pose (the physical robot is the pure-Rust kinematic one).
//!
//! - 3.3 (pose > joint damping): the pose converges, ≤ 1 mm and ≤ 0.01 rad;
//! - 3.4 (position > orientation > joint damping), with the thesis's objective: position
//!   converges first, orientation later (the thesis's finding);
//! - 3.4 with the coupled composition: the orientation, feasible under the position, is
//!   compensated for the position's motion and converges as fast as in 3.3;
//! - joint limits hold at every tick, and the Cartesian bounds of Eqs. 3.1–3.3 too.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{UnitQuaternion, Vector3};
use taskc_runtime::controller::{Controller, ControllerConfig, Event, Objective};
use taskc_runtime::specs::{Table, tiago_controller};
use taskc_runtime::{KinematicRobot, PhysicalRobot, RobotModel};
use taskc_stdlib::tiago;

const DT: f64 = 0.002;

struct Trace {
    /// Time at which position error first stays ≤ 1 mm (None if never).
    position_converged: Option<f64>,
    orientation_converged: Option<f64>,
    final_position_error: f64,
    final_orientation_error: f64,
}

fn goal() -> (Vector3<f64>, UnitQuaternion<f64>) {
    // 20 cm forward, 10 cm to the right, 15 cm down; turned 0.5 rad about a tilted axis.
    taskc_runtime::specs::goal_from_home(
        Table::T3_3,
        &tiago::HOME,
        taskc_runtime::specs::tilted_turn(),
    )
    .unwrap()
}

fn run(table: Table, seconds: f64) -> Trace {
    run_with(table, seconds, Objective::Thesis)
}

fn run_with(table: Table, seconds: f64, objective: Objective) -> Trace {
    let (gp, gq) = goal();
    let config = ControllerConfig {
        objective,
        ..ControllerConfig::default()
    };
    let mut controller: Controller = tiago_controller(table, &tiago::HOME, gp, gq, config).unwrap();
    let names = tiago::JOINTS.map(String::from).to_vec();
    let mut robot = KinematicRobot::new(names, &tiago::HOME, DT).unwrap();
    let chain = RobotModel::from_urdf_str(tiago::URDF)
        .unwrap()
        .chain(tiago::BASE_LINK, tiago::EE_LINK)
        .unwrap();
    let kin = taskc_runtime::kinematics::Kinematics::from_chain(&chain);
    let limits = chain.limits();
    let (mut pos_conv, mut ori_conv) = (None, None);
    let (mut pe, mut oe) = (f64::NAN, f64::NAN);
    let steps = (seconds / DT).round() as usize;
    for _ in 0..steps {
        let out = controller.tick(robot.state()).unwrap();
        assert!(
            !out.events.iter().any(|e| matches!(
                e,
                Event::QpFailed(_) | Event::NonFinite | Event::ProjectorFailed
            )),
            "{table:?} at t = {}: {:?}",
            out.time,
            out.events
        );
        for (j, (q, l)) in out.q.iter().zip(&limits).enumerate() {
            assert!(
                l.lower <= *q && *q <= l.upper,
                "{table:?}: joint {j} at {q} outside [{}, {}]",
                l.lower,
                l.upper
            );
            assert!(
                out.qd[j].abs() <= l.velocity * (1.0 + 1e-6),
                "{table:?}: joint {j} at {} rad/s",
                out.qd[j]
            );
        }
        let q = out.q.clone();
        let t = out.time;
        robot.command_positions(&q).unwrap();
        robot.step().unwrap();
        let pose = kin.pose(&q).unwrap();
        let p = pose.translation.vector;
        for k in 0..3 {
            assert!(
                p[k] >= [-0.15, -3.0, -1.5][k] - 1e-9 && p[k] <= 3.0 + 1e-9,
                "{table:?}: Eq. 3.1/3.2 violated: {p:?}"
            );
        }
        let v = controller.virtual_frames()[0].twist;
        for k in 0..3 {
            assert!(
                v[k].abs() <= 0.5 + 1e-6,
                "{table:?}: Eq. 3.3 violated: {v:?}"
            );
        }
        pe = (p - gp).norm();
        oe = pose.rotation.angle_to(&gq);
        pos_conv = if pe <= 1e-3 {
            pos_conv.or(Some(t))
        } else {
            None
        };
        ori_conv = if oe <= 0.01 {
            ori_conv.or(Some(t))
        } else {
            None
        };
    }
    Trace {
        position_converged: pos_conv,
        orientation_converged: ori_conv,
        final_position_error: pe,
        final_orientation_error: oe,
    }
}

#[test]
fn table_3_3_pose_task_converges() {
    let trace = run(Table::T3_3, 6.0);
    eprintln!(
        "3.3: position within 1 mm from t = {:?} s, orientation within 0.01 rad from t = {:?} s; final {:.2e} m, {:.2e} rad",
        trace.position_converged,
        trace.orientation_converged,
        trace.final_position_error,
        trace.final_orientation_error
    );
    assert!(
        trace.final_position_error <= 1e-3,
        "{}",
        trace.final_position_error
    );
    assert!(
        trace.final_orientation_error <= 0.01,
        "{}",
        trace.final_orientation_error
    );
}

#[test]
fn table_3_4_position_converges_first_and_orientation_later() {
    let pose = run(Table::T3_3, 6.0);
    let split = run(Table::T3_4, 20.0);
    eprintln!(
        "3.4: position within 1 mm from t = {:?} s, orientation within 0.01 rad from t = {:?} s; final {:.2e} m, {:.2e} rad",
        split.position_converged,
        split.orientation_converged,
        split.final_position_error,
        split.final_orientation_error
    );
    let p = split.position_converged.expect("3.4: position converges");
    let o = split
        .orientation_converged
        .expect("3.4: orientation converges eventually");
    assert!(
        p < o,
        "position ({p} s) must converge before orientation ({o} s)"
    );
    let o33 = pose
        .orientation_converged
        .expect("3.3 orientation converges");
    assert!(
        o > o33,
        "3.4 orientation ({o} s) must be slower than 3.3's ({o33} s)"
    );
}

#[test]
fn table_3_4_coupled_tracks_the_feasible_orientation_like_the_pose_task() {
    let pose = run_with(Table::T3_3, 6.0, Objective::Coupled);
    let split = run_with(Table::T3_4, 6.0, Objective::Coupled);
    eprintln!(
        "3.4 coupled: position within 1 mm from t = {:?} s, orientation within 0.01 rad from t = {:?} s (3.3: {:?} s); final {:.2e} m, {:.2e} rad",
        split.position_converged,
        split.orientation_converged,
        pose.orientation_converged,
        split.final_position_error,
        split.final_orientation_error
    );
    let o = split.orientation_converged.expect("orientation converges");
    let o33 = pose.orientation_converged.expect("3.3 converges");
    let thesis = run(Table::T3_4, 20.0)
        .orientation_converged
        .expect("thesis 3.4 converges");
    // The ±0.5 m/s bound of Eq. 3.3 is active early in both, and the limit QP's metric weighs the
    // split tasks differently from the pose task, so the times differ somewhat; the thesis's
    // lag (about 8 s) is gone.
    assert!(
        o < 1.5 * o33 && o < thesis / 3.0,
        "coupled 3.4 orientation ({o} s) should converge near 3.3's ({o33} s), not the thesis's ({thesis} s)"
    );
    assert!(split.final_position_error < 1e-6 && split.final_orientation_error < 1e-6);
}
