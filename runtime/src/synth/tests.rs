//! Tests of synthesis: programs written in the language, compiled by `taskc-lang`, synthesized
//! and run on the kinematic robot.

use nalgebra::{UnitQuaternion, Vector3};
use taskc_stdlib::tiago;

use super::*;
use crate::controller::ControllerConfig;
use crate::controller::TickOutput;
use crate::dmp::FitOptions;
use crate::dmp::library::{self, Demonstration};
use crate::robot::{KinematicRobot, PhysicalRobot};
use crate::runner::Runner;
use crate::specs::{Table, tiago_controller};

/// Runs `s` on `robot` for `duration` s through the runner, showing each tick's output to
/// `observe`; returns the controller.
fn run(
    s: Synthesized,
    robot: KinematicRobot,
    duration: f64,
    mut observe: impl FnMut(&TickOutput),
) -> Controller {
    let mut runner = Runner::from_synthesized(s, robot)
        .unwrap()
        .with_duration(duration);
    while !runner.done() {
        runner.step().unwrap();
        observe(runner.controller().output());
    }
    assert_eq!(runner.stopped(), None);
    runner.into_parts().0
}

/// The IR of `src`, which must check clean (shared with the pre-flight's tests).
pub(super) fn program(src: &str) -> Program {
    let (p, diags) = taskc_lang::compile(0, src);
    assert!(
        !diags.iter().any(|d| d.is_error()),
        "{}",
        taskc_lang::render(&diags, "test.task", src)
    );
    p.unwrap()
}

fn synth(
    src: &str,
    dmps: &[Primitive],
    objects: &[SceneObject],
) -> Result<Synthesized, Vec<Diagnostic>> {
    synthesize(
        &program(src),
        &Inputs {
            urdf: tiago::URDF,
            dmps,
            objects,
            q0: &tiago::HOME,
        },
    )
}

fn robot() -> KinematicRobot {
    KinematicRobot::new(
        tiago::JOINTS.map(String::from).to_vec(),
        &tiago::HOME,
        0.002,
    )
    .unwrap()
}

fn home_ee() -> (Vector3<f64>, UnitQuaternion<f64>) {
    let c = tiago_controller(
        Table::T3_3,
        &tiago::HOME,
        Vector3::zeros(),
        UnitQuaternion::identity(),
        ControllerConfig::default(),
    )
    .unwrap();
    let pose = c.virtual_frames()[0].pose;
    (pose.translation.vector, pose.rotation)
}

/// A smooth (minimum-jerk) pose demonstration from the home pose by `dp` and a rotation `dr`.
fn pose_dmp(dp: Vector3<f64>, dr: Vector3<f64>, tau: f64) -> Primitive {
    let (p0, q0) = home_ee();
    let times: Vec<f64> = (0..=500).map(|k| tau * k as f64 / 500.0).collect();
    let s = |t: f64| {
        let x = t / tau;
        10.0 * x.powi(3) - 15.0 * x.powi(4) + 6.0 * x.powi(5)
    };
    let positions: Vec<[f64; 3]> = times
        .iter()
        .map(|t| {
            let p = p0 + dp * s(*t);
            [p.x, p.y, p.z]
        })
        .collect();
    let orientations: Vec<UnitQuaternion<f64>> = times
        .iter()
        .map(|t| UnitQuaternion::from_scaled_axis(dr * s(*t)) * q0)
        .collect();
    library::fit(
        &Demonstration::Pose {
            times: &times,
            positions: &positions,
            orientations: &orientations,
        },
        FitOptions::default(),
    )
    .unwrap()
    .into_primitive()
}

const TABLE_3_3: &str = r#"
use std::tiago
dmp grasp from "grasp.dmp.json"
task reach: cartesian.pose {
    axes    world.xyz, world.rxryrz
    source  position: dmp_mpc(grasp.position, horizon: 10, step: 50 ms),
            orientation: dmp(grasp.orientation)
    gains   M 1, D 80, K 300
    bound   position [-0.15, -3.0, -1.5] m .. [3.0, 3.0, 3.0] m
    bound   velocity -0.5 m/s .. 0.5 m/s
}
task rest: joint.position {
    axes    joints.all
    source  zero
    gains   D 80
    limits  joints
}
priority reach > rest
run { rate 500 Hz, duration 6 s, phase linear(tau: 4 s) }
"#;

#[test]
fn table_3_3_tracks_a_pose_dmp_on_the_kinematic_robot() {
    let dmp = pose_dmp(
        Vector3::new(0.15, -0.1, -0.1),
        Vector3::new(0.0, 0.4, 0.2),
        4.0,
    );
    let s = synth(TABLE_3_3, std::slice::from_ref(&dmp), &[]).unwrap();
    assert_eq!(s.ranks, [1, 2]);
    assert_eq!(s.dt, 0.002);
    let r = robot();
    let (mut sq_p, mut sq_o, mut ticks) = (0.0, 0.0, 0.0);
    let mut position = dmp.position().unwrap().clone();
    let c = run(s, r, 6.0, |out| {
        let e = &out.tasks[0].error;
        sq_p += e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        sq_o += e[3] * e[3] + e[4] * e[4] + e[5] * e[5];
        ticks += 1.0;
    });
    let (rms_p, rms_o) = ((sq_p / ticks).sqrt(), (sq_o / ticks).sqrt());
    assert!(rms_p < 2e-3, "position RMS {rms_p}");
    assert!(rms_o < 5e-3, "orientation RMS {rms_o}");
    // The frame ends at the DMP's goal (the demonstrated end, from the same start).
    let end = c.virtual_frames()[0].pose.translation.vector;
    let mut sample = crate::dmp::Sample::zeros(3);
    position.eval(1.0, 0.0, 0.0, &mut sample);
    let goal = Vector3::from_column_slice(&sample.y);
    assert!((end - goal).norm() < 1e-3, "end {end} goal {goal}");
}

#[test]
fn an_object_source_matches_the_hand_built_controller() {
    // Table 3.4 toward a fixed point, once written in the language (the point as a scene object)
    // and once built in code (runtime::specs): the commands must agree tick by tick.
    let (p0, q0) = home_ee();
    let goal = p0 + Vector3::new(0.1, 0.05, -0.05);
    let src = r#"
use std::tiago
task reach: cartesian.position {
    axes world.xyz
    source object(target, offset: [0, 0, 0.05] m)
    gains M 1, D 80, K 300
    bound position [-0.15, -3.0, -1.5] m .. [3.0, 3.0, 3.0] m
    bound velocity -0.5 m/s .. 0.5 m/s
}
task align: cartesian.orientation { axes world.rxryrz  source init  gains M 1, D 80, K 300 }
task rest: joint.position { axes joints.all  source zero  gains D 80  limits joints }
priority reach > align > rest
"#;
    let objects = [SceneObject {
        name: "target".into(),
        position: [goal.x, goal.y, goal.z - 0.05],
    }];
    let mut a = synth(src, &[], &objects).unwrap();
    let mut b = tiago_controller(
        Table::T3_4,
        &tiago::HOME,
        goal,
        q0,
        ControllerConfig::default(),
    )
    .unwrap();
    let mut ra = robot();
    let mut rb = robot();
    for _ in 0..1500 {
        let qa = a.controller.tick(ra.state()).unwrap().q.clone();
        let qb = b.tick(rb.state()).unwrap().q.clone();
        for (x, y) in qa.iter().zip(&qb) {
            assert!((x - y).abs() < 1e-12, "{qa:?} vs {qb:?}");
        }
        ra.command_positions(&qa).unwrap();
        rb.command_positions(&qb).unwrap();
        ra.step().unwrap();
        rb.step().unwrap();
    }
    let end = a.controller.virtual_frames()[0].pose.translation.vector;
    assert!((end - goal).norm() < 1e-4, "{end} vs {goal}");
}

#[test]
fn a_function_of_time_is_followed_with_its_derivatives() {
    let (p0, _) = home_ee();
    let src = format!(
        r#"
use std::tiago
task draw: cartesian.position {{
    axes world.xyz
    source fn(t) [{x} + 0.05 * sin(2 * pi * t / 4), {y} + 0.05 * cos(2 * pi * t / 4) - 0.05, {z}] m
    gains M 1, D 80, K 300
}}
task align: cartesian.orientation {{ axes world.rxryrz  source init  gains D 80, K 300 }}
task rest: joint.position {{ axes joints.all  source zero  gains D 80  limits joints }}
priority draw > align > rest
"#,
        x = p0.x,
        y = p0.y,
        z = p0.z
    );
    let s = synth(&src, &[], &[]).unwrap();
    let r = robot();
    let mut worst: f64 = 0.0;
    let mut worst_rate: f64 = 0.0;
    run(s, r, 4.0, |out| {
        let d = &out.tasks[0];
        worst = worst.max(d.error_norm());
        // Feed-forward of the exact rate: the reference rate is the circle's derivative.
        let t = out.time - 0.002;
        let w = 2.0 * std::f64::consts::PI / 4.0;
        let expected = [0.05 * w * (w * t).cos(), -0.05 * w * (w * t).sin(), 0.0];
        for (r, e) in d.reference_rate.iter().zip(expected) {
            worst_rate = worst_rate.max((r - e).abs());
        }
    });
    assert!(worst < 1e-3, "worst position error {worst}");
    assert!(worst_rate < 1e-9, "reference rate off by {worst_rate}");
}

#[test]
fn a_joint_dmp_drives_the_selected_joints() {
    // A 2-DoF joint DMP on arm_1 and arm_4.
    let times: Vec<f64> = (0..=200).map(|k| 2.0 * k as f64 / 200.0).collect();
    let values: Vec<Vec<f64>> = times
        .iter()
        .map(|t| {
            let x = t / 2.0;
            let s = 10.0 * x.powi(3) - 15.0 * x.powi(4) + 6.0 * x.powi(5);
            vec![0.2 + 0.5 * s, 1.94 - 0.4 * s]
        })
        .collect();
    let dmp = library::fit(
        &Demonstration::Position {
            times: &times,
            values: &values,
        },
        FitOptions::default(),
    )
    .unwrap()
    .into_primitive();
    let src = r#"
use std::tiago
dmp wave from "wave.dmp.json"
task move: joint.position { axes joints[arm_1_joint, arm_4_joint]  source dmp(wave)  gains M 1, D 80, K 300  limits joints }
task rest: joint.position { axes joints.all  source zero  gains D 80 }
priority move > rest
run { duration 3 s, phase linear(tau: 2 s) }
"#;
    let s = synth(src, &[dmp], &[]).unwrap();
    let r = robot();
    let c = run(s, r, 3.0, |_| {});
    let q = &c.output().q;
    assert!((q[1] - 0.7).abs() < 2e-3, "arm_1 {}", q[1]);
    assert!((q[4] - 1.54).abs() < 2e-3, "arm_4 {}", q[4]);
}

fn codes(e: Vec<Diagnostic>) -> Vec<&'static str> {
    e.iter().map(|d| d.code).collect()
}

#[test]
fn what_cannot_run_is_an_error_with_its_code() {
    let rest = "task rest: joint.position { axes joints.all  source zero  gains D 80 }\n";

    let obj = format!(
        "use std::tiago\ntask r: cartesian.position {{ axes world.xyz  source object(cube_Z)  gains K 10 }}\n{rest}priority r > rest\n"
    );
    let e = synth(
        &obj,
        &[],
        &[SceneObject {
            name: "cube_A".into(),
            position: [0.7, 0.0, 0.6],
        }],
    )
    .unwrap_err();
    assert_eq!(codes(e.clone()), ["task::run::object"]);
    assert!(e[0].help.contains("cube_A"), "{:?}", e[0].help);

    // A position-only DMP asked for its orientation; a pose DMP on a joint task.
    let pose = pose_dmp(Vector3::new(0.1, 0.0, 0.0), Vector3::zeros(), 2.0);
    let position_only = Primitive::Position(pose.position().unwrap().clone());
    let orient = format!(
        "use std::tiago\ndmp d from \"d.json\"\ntask o: cartesian.orientation {{ axes world.rxryrz  source dmp(d.orientation)  gains K 10 }}\n{rest}priority o > rest\n"
    );
    assert_eq!(
        codes(synth(&orient, &[position_only], &[]).unwrap_err()),
        ["task::run::dmp"]
    );
    let joint = format!(
        "use std::tiago\ndmp d from \"d.json\"\ntask j: joint.position {{ axes joints.all  source dmp(d.position)  gains K 10 }}\n{rest}priority j > rest\n"
    );
    assert_eq!(
        codes(synth(&joint, std::slice::from_ref(&pose), &[]).unwrap_err()),
        ["task::run::dmp"]
    );

    // A constant on task-frame axes.
    let frame = format!(
        "use std::tiago\ntask c: cartesian.position {{ axes frame.z  source 0.1 m  gains K 10 }}\n{rest}priority c > rest\n"
    );
    assert_eq!(
        codes(synth(&frame, &[], &[]).unwrap_err()),
        ["task::run::unsupported"]
    );

    // A bound on an orientation task: the QP bounds positions.
    let orient_bound = format!(
        "use std::tiago\ntask o: cartesian.orientation {{ axes world.rxryrz  source init  gains K 10  bound velocity -1 rad/s .. 1 rad/s }}\n{rest}priority o > rest\n"
    );
    assert_eq!(
        codes(synth(&orient_bound, &[], &[]).unwrap_err()),
        ["task::run::unsupported"]
    );

    // Several problems are all reported.
    let both = format!(
        "use std::tiago\ntask f: cartesian.position {{ axes frame.z  source 0.1 m  gains K 10 }}\ntask r: cartesian.position {{ axes world.xyz  source object(nowhere)  gains K 10 }}\n{rest}priority f > r > rest\n"
    );
    assert_eq!(
        codes(synth(&both, &[], &[]).unwrap_err()),
        ["task::run::unsupported", "task::run::object"]
    );
}

#[test]
fn a_start_outside_the_limits_is_reported() {
    let src =
        "use std::tiago\ntask rest: joint.position { axes joints.all  source zero  gains D 80 }\n";
    let mut q0 = tiago::HOME;
    q0[0] = 0.5;
    let e = synthesize(
        &program(src),
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0: &q0,
        },
    )
    .unwrap_err();
    assert_eq!(codes(e), ["task::run::start"]);
}

#[test]
fn ranks_follow_the_priority_matrix() {
    assert_eq!(
        ranks(&[
            vec![0.0, 0.0, 0.0],
            vec![1.0, 0.0, 0.0],
            vec![1.0, 1.0, 0.0]
        ]),
        [1, 2, 3]
    );
    assert_eq!(ranks(&[vec![0.0, 0.5], vec![0.0, 0.0]]), [2, 1]);
    assert_eq!(ranks(&[vec![0.0, 0.0], vec![0.0, 0.0]]), [1, 1]);
    // A soft pair pointing both ways: the stronger direction counts.
    assert_eq!(
        ranks(&[
            vec![0.0, 0.99, 0.0],
            vec![1.0, 0.0, 0.0],
            vec![1.0, 1.0, 0.0]
        ]),
        [1, 2, 3]
    );
}

#[test]
fn the_projected_objective_keeps_a_softly_projected_task_whole() {
    // Position above orientation, the position yielding 90 % of the orientation's directions.
    // With the thesis's objective the position's velocity is optimized unprojected and loses
    // what the projection removes; with `objective projected` it is met exactly (the robot has
    // the DoF for both).
    let (p0, _) = home_ee();
    let spec = |objective: &str| {
        format!(
            r#"
use std::tiago
task reach: cartesian.position {{ axes world.xyz  source [{}, {}, {}] m  gains K 300 }}
task align: cartesian.orientation {{ axes world.rxryrz  source [0, 0.3, 0] rad  gains K 300 }}
priority reach > align
priority align ~ reach : 0.9
run {{ objective {objective} }}
"#,
            p0.x + 0.05,
            p0.y,
            p0.z - 0.05
        )
    };
    let mismatch = |objective: &str| {
        let mut s = synth(&spec(objective), &[], &[]).unwrap();
        let out = s.controller.tick(robot().state()).unwrap();
        let d = &out.tasks[0];
        let (mut e, mut v) = (0.0_f64, 0.0_f64);
        for (a, w) in d.achieved_velocity.iter().zip(&d.desired_velocity) {
            e = e.max((a - w).abs());
            v = v.max(w.abs());
        }
        (e, v)
    };
    let (projected, v) = mismatch("projected");
    let (thesis, _) = mismatch("thesis");
    assert!(v > 1e-3, "the task must want to move: {v}");
    // Only the regularization ρ = 1e-6 keeps it from exact.
    assert!(
        projected < 1e-4 * v,
        "projected objective: off by {projected} of {v}"
    );
    assert!(
        thesis > 1e-2 * v,
        "thesis objective: off by only {thesis} of {v}"
    );
}
