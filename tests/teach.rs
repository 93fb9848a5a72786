//! `taskc teach` as a user runs it: a taught demonstration is reproduced, and what cannot be
//! taught is refused with a message that says where and how to fix it.
//!
//! The reproductions re-teach committed demonstrations and compare the two DMPs by their
//! rolled-out paths at 200 phases from start to goal, and their durations:
//! - `examples/demos/nudge.dmp.json` (`taskc teach examples/teach.task --operator
//!   examples/operators/nudge.op`, a 3 s guided motion in free space, the orientation held):
//!   position within 1 cm, orientation within 0.02 rad, τ within 2 %;
//! - `examples/demos/grasp.dmp.json` (`taskc teach examples/teach_pose.task --operator
//!   examples/operators/grasp_a.op --calibration …`, position and orientation taught): position
//!   within 1 mm, orientation within 0.01 rad, τ within 2 %. Then Table 3.3 runs it and ends
//!   within 1 cm of the grasp pose the operator led the gripper to, touching nothing.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{root, stderr, taskc};

use taskc_runtime::dmp::Sample;
use taskc_runtime::dmp::library::{self, Primitive};

fn temp(name: &str) -> PathBuf {
    common::temp("teach", name)
}

/// Position and orientation of a pose primitive at `n` phases from its start to its goal.
fn rollout(p: &Primitive, n: usize) -> Vec<([f64; 3], nalgebra::UnitQuaternion<f64>)> {
    let (mut pos, mut ori) = (
        p.position().unwrap().clone(),
        p.orientation().unwrap().clone(),
    );
    let tau = p.tau();
    let mut s = Sample::zeros(3);
    (0..n)
        .map(|k| {
            let x = k as f64 / (n - 1) as f64;
            pos.eval(x, 1.0 / tau, 0.0, &mut s);
            ([s.y[0], s.y[1], s.y[2]], ori.eval(x, 1.0 / tau, 0.0).q)
        })
        .collect()
}

fn teach(out: &Path, extra: &[&str]) -> Output {
    let out = out.display().to_string();
    let mut args = vec![
        "teach",
        "examples/teach.task",
        "--operator",
        "examples/operators/nudge.op",
        "-o",
        &out,
    ];
    args.extend_from_slice(extra);
    taskc(&args)
}

#[test]
fn re_teaching_reproduces_the_committed_demonstration() {
    let dir = temp("again");
    let out = dir.join("nudge.dmp.json");
    let o = teach(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    // The end-effector came to rest near the operator's target.
    let goal_mm: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("  the DMP's goal is "))
        .and_then(|l| l.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no goal line in\n{stdout}"));
    assert!(goal_mm < 6.0, "the goal is {goal_mm} mm from the target");

    let (_, fresh) = library::load_taught(&out).unwrap();
    let (_, committed) =
        library::load_taught(&root().join("examples/demos/nudge.dmp.json")).unwrap();
    let (a, b) = (fresh.primitive(), committed.primitive());
    assert!(
        (a.tau() - b.tau()).abs() < 0.02 * b.tau(),
        "τ {} s against {} s",
        a.tau(),
        b.tau()
    );
    let (ra, rb) = (rollout(a, 200), rollout(b, 200));
    let mut worst = (0.0f64, 0.0f64);
    for ((pa, qa), (pb, qb)) in ra.iter().zip(&rb) {
        let d = (0..3).map(|i| (pa[i] - pb[i]).powi(2)).sum::<f64>().sqrt();
        worst = (worst.0.max(d), worst.1.max(qa.angle_to(qb)));
    }
    assert!(worst.0 < 0.01, "paths {} m apart", worst.0);
    assert!(worst.1 < 0.02, "orientations {} rad apart", worst.1);
    // The taught motion is the operator's: about 15 cm forward, 10 cm right, 5 cm up.
    let (start, goal) = (ra[0].0, ra[ra.len() - 1].0);
    let moved = [goal[0] - start[0], goal[1] - start[1], goal[2] - start[2]];
    for (m, want) in moved.iter().zip([0.15, -0.10, 0.05]) {
        assert!((m - want).abs() < 0.01, "moved {moved:?}");
    }

    // Over an existing file only with --force; without, the file is kept as it was.
    let before = std::fs::read(&out).unwrap();
    let o = teach(&out, &[]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&out).unwrap(), before);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_operator_script_is_an_error_at_its_line() {
    let dir = temp("bad-op");
    let op = dir.join("bad.op");
    std::fs::write(&op, "# a hand\nat 0 s hold\nat 1 s fly to [0, 0, 1] m\n").unwrap();
    let out = dir.join("x.dmp.json").display().to_string();
    let o = taskc(&[
        "teach",
        "examples/teach.task",
        "--operator",
        &op.display().to_string(),
        "-o",
        &out,
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("bad.op:3:"), "{e}");
    assert!(!Path::new(&out).exists());
    // A script written for another scene names the line of the object it lacks.
    let o = taskc(&[
        "teach",
        "examples/teach.task",
        "--operator",
        "examples/operators/stack_trace.op",
        "-o",
        &out,
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("stack_trace.op:14:") && e.contains("cube_B"),
        "{e}"
    );
    assert!(!Path::new(&out).exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn what_cannot_be_taught_is_refused() {
    let dir = temp("refused");
    let spec = dir.join("hold.task");
    std::fs::write(
        &spec,
        "use std::tiago\ntask hold: cartesian.pose {\n    axes world.xyz, world.rxryrz\n    source init\n    gains D 80\n}\ntask rest: joint.position {\n    axes joints.all\n    source zero\n    gains D 80\n}\npriority hold > rest\n",
    )
    .unwrap();
    let out = dir.join("x.dmp.json").display().to_string();
    let args = |spec: &str, model: &str| -> Output {
        taskc(&[
            "teach",
            spec,
            "--operator",
            "examples/operators/nudge.op",
            "-o",
            &out,
            "--model",
            model,
        ])
    };
    let o = args(&spec.display().to_string(), "bundled");
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("task::teach::no_follow_task"), "{e}");
    assert!(e.contains("ft_sensor"), "{e}");
    // Two tasks that follow the hand: which one is the demonstration?
    let two = dir.join("two.task");
    std::fs::write(
        &two,
        "use std::tiago\ntask a: cartesian.position {\n    axes world.xyz\n    source ft_sensor\n    gains D 80\n}\ntask b: cartesian.pose {\n    axes world.xyz, world.rxryrz\n    source ft_sensor\n    gains D 80\n}\ntask rest: joint.position {\n    axes joints.all\n    source zero\n    gains D 80\n}\npriority a > b > rest\n",
    )
    .unwrap();
    let o = args(&two.display().to_string(), "bundled");
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("task::teach::two_follow_tasks"), "{e}");
    // A hand that only holds: nothing to fit.
    let still = dir.join("still.op");
    std::fs::write(&still, "at 0 s hold\nat 0.5 s release\n").unwrap();
    let o = taskc(&[
        "teach",
        "examples/teach.task",
        "--operator",
        &still.display().to_string(),
        "-o",
        &out,
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("never moved"), "{e}");
    let o = args("examples/table_3_1.task", "kinematic");
    assert!(!o.status.success());
    assert!(stderr(&o).contains("nothing can push it"), "{}", stderr(&o));
    assert!(!Path::new(&out).exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The last target the operator's hand rested at, from `taskc teach`'s report.
fn last_target(stdout: &str) -> [f64; 3] {
    let line = stdout
        .lines()
        .rfind(|l| l.starts_with("  target "))
        .unwrap_or_else(|| panic!("no target line in\n{stdout}"));
    let inside = &line[line.find('[').unwrap() + 1..line.find(']').unwrap()];
    let v: Vec<f64> = inside
        .split(',')
        .map(|x| x.trim().parse().unwrap())
        .collect();
    [v[0], v[1], v[2]]
}

#[test]
fn the_taught_grasp_is_reproduced_and_table_3_3_ends_at_the_operators_grasp_pose() {
    let dir = temp("grasp");
    let calibration = dir.join("hand.ftcal.json").display().to_string();
    let o = taskc(&["calibrate", "-o", &calibration]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.join("grasp.dmp.json");
    let o = taskc(&[
        "teach",
        "examples/teach_pose.task",
        "--operator",
        "examples/operators/grasp_a.op",
        "--calibration",
        &calibration,
        "-o",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    // The fingers went around the cube without touching it or the table.
    assert!(!stdout.contains("contacts with the scene"), "{stdout}");
    let target = last_target(&stdout);
    // The operator's grasp pose: 12 mm above cube A's centre (0.65, 0, 0.625) m.
    for (t, want) in target.iter().zip([0.65, 0.0, 0.637]) {
        assert!((t - want).abs() < 1e-3, "the grasp pose is {target:?}");
    }

    let (_, fresh) = library::load_taught(&out).unwrap();
    let (_, committed) =
        library::load_taught(&root().join("examples/demos/grasp.dmp.json")).unwrap();
    let (a, b) = (fresh.primitive(), committed.primitive());
    assert!(
        (a.tau() - b.tau()).abs() < 0.02 * b.tau(),
        "τ {} s against {} s",
        a.tau(),
        b.tau()
    );
    let (ra, rb) = (rollout(a, 200), rollout(b, 200));
    let mut worst = (0.0f64, 0.0f64);
    for ((pa, qa), (pb, qb)) in ra.iter().zip(&rb) {
        let d = (0..3).map(|i| (pa[i] - pb[i]).powi(2)).sum::<f64>().sqrt();
        worst = (worst.0.max(d), worst.1.max(qa.angle_to(qb)));
    }
    assert!(worst.0 < 1e-3, "paths {} m apart", worst.0);
    assert!(worst.1 < 0.01, "orientations {} rad apart", worst.1);
    // The demonstration turned the gripper a quarter turn (about its axis, then pitched down).
    let (q0, q1) = (rb[0].1, rb[rb.len() - 1].1);
    let turned = q0.angle_to(&q1);
    assert!((turned - 1.56).abs() < 0.05, "turned {turned} rad");

    // Table 3.3 runs the committed grasp from where the teaching started.
    let log = dir.join("table_3_3.csv");
    let o = taskc(&[
        "run",
        "examples/table_3_3.task",
        "--summary",
        "json",
        "--log",
        &log.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        summary["contact_ticks"].as_u64().unwrap(),
        0,
        "{}",
        summary["contacts"]
    );
    let mut reader = csv::Reader::from_path(&log).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let last = reader.records().last().unwrap().unwrap();
    let at = |name: &str| -> f64 {
        let c = header.iter().position(|h| h == name).unwrap();
        last[c].parse().unwrap()
    };
    let end = [
        at("ee.physical.x"),
        at("ee.physical.y"),
        at("ee.physical.z"),
    ];
    let off = (0..3)
        .map(|k| (end[k] - target[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(
        off < 0.01,
        "Table 3.3 ends at {end:?}, {off} m from the operator's grasp pose {target:?}"
    );
    // And turned as the operator turned it.
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        at("ee.physical.qw"),
        at("ee.physical.qx"),
        at("ee.physical.qy"),
        at("ee.physical.qz"),
    ));
    let turn_off = q.angle_to(&q1);
    assert!(
        turn_off < 0.02,
        "{turn_off} rad from the taught orientation"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
