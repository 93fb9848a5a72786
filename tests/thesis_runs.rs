//! The thesis's grasp experiments (Tables 3.2, 3.3, 3.4) run end to end as a user runs them:
//! `taskc run examples/table_3_x.task --log … --summary json` on the bundled TIAGo in MuJoCo,
//! with the grasp DMP taught by `taskc teach` (`examples/demos/grasp.dmp.json`, from
//! `examples/operators/grasp_a.op`), each run starting where the teaching started. The tests
//! assert the thesis's findings (Sec. 3.3) from the summary and, independently, from the log.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

struct Run {
    summary: serde_json::Value,
    header: HashMap<String, usize>,
    rows: Vec<Vec<f64>>,
}

impl Run {
    fn col(&self, name: &str) -> Vec<f64> {
        let c = *self
            .header
            .get(name)
            .unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[c]).collect()
    }

    fn task(&self, name: &str) -> &serde_json::Value {
        self.summary["tasks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["name"] == name)
            .unwrap_or_else(|| panic!("no task {name}"))
    }

    /// RMS virtual error of a task's group in `unit`.
    fn rms(&self, task: &str, unit: &str) -> f64 {
        self.task(task)["tracking"]
            .as_array()
            .unwrap()
            .iter()
            .find(|g| g["unit"] == unit)
            .unwrap_or_else(|| panic!("task {task} has no {unit} group"))["rms_virtual"]
            .as_f64()
            .unwrap()
    }

    /// ‖reference − virtual‖ per tick over the given axes of a task.
    fn error(&self, task: &str, axes: &[&str]) -> Vec<f64> {
        let cols: Vec<(Vec<f64>, Vec<f64>)> = axes
            .iter()
            .map(|a| {
                (
                    self.col(&format!("{task}.{a}.ref")),
                    self.col(&format!("{task}.{a}.virtual")),
                )
            })
            .collect();
        (0..self.rows.len())
            .map(|k| {
                cols.iter()
                    .map(|(r, v)| (r[k] - v[k]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect()
    }

    fn times(&self) -> Vec<f64> {
        self.col("time")
    }

    /// The virtual end-effector orientation per tick.
    fn ee_orientation(&self, robot: &str) -> Vec<UnitQuaternion<f64>> {
        let c: Vec<Vec<f64>> = ["qw", "qx", "qy", "qz"]
            .iter()
            .map(|k| self.col(&format!("ee.{robot}.{k}")))
            .collect();
        (0..self.rows.len())
            .map(|i| {
                UnitQuaternion::from_quaternion(Quaternion::new(c[0][i], c[1][i], c[2][i], c[3][i]))
            })
            .collect()
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(spec: &str, extra: &[&str]) -> Run {
    let dir = std::env::temp_dir().join(format!("taskc-thesis-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stem = Path::new(spec)
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .to_string();
    let log = dir.join(format!("{stem}{}.csv", extra.join("")));
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .arg("run")
        .arg(root().join(spec))
        .args(["--summary", "json", "--log"])
        .arg(&log)
        .args(extra)
        .env_remove("TASKC_MENAGERIE")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{spec}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut reader = csv::Reader::from_path(&log).unwrap();
    let header = reader
        .headers()
        .unwrap()
        .iter()
        .enumerate()
        .map(|(i, h)| (h.to_string(), i))
        .collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(|f| f.parse().unwrap()).collect())
        .collect();
    std::fs::remove_file(&log).unwrap();
    Run {
        summary,
        header,
        rows,
    }
}

fn t32() -> &'static Run {
    static R: OnceLock<Run> = OnceLock::new();
    R.get_or_init(|| run("examples/table_3_2.task", &[]))
}
fn t33() -> &'static Run {
    static R: OnceLock<Run> = OnceLock::new();
    R.get_or_init(|| run("examples/table_3_3.task", &[]))
}
fn t34() -> &'static Run {
    static R: OnceLock<Run> = OnceLock::new();
    // Long enough for the orientation to converge (it does, well after the position).
    R.get_or_init(|| run("examples/table_3_4.task", &["--duration", "30s"]))
}
fn t34_soft() -> &'static Run {
    static R: OnceLock<Run> = OnceLock::new();
    R.get_or_init(|| run("examples/table_3_4_soft.task", &[]))
}

/// The first time after which `error` stays below `tolerance`.
fn settle_time(times: &[f64], error: &[f64], tolerance: f64) -> f64 {
    let last_above = error.iter().rposition(|e| *e >= tolerance);
    match last_above {
        None => 0.0,
        Some(k) if k + 1 < times.len() => times[k + 1],
        Some(_) => f64::INFINITY,
    }
}

const XYZ: [&str; 3] = ["x", "y", "z"];
const RXYZ: [&str; 3] = ["rx", "ry", "rz"];

#[test]
fn the_position_tracks_its_reference_in_all_three_hierarchies() {
    for (name, r) in [("3.2", t32()), ("3.3", t33()), ("3.4", t34())] {
        let rms = r.rms("reach", "m");
        assert!(rms <= 5e-3, "Table {name}: position RMS {rms} m");
        // Independently from the log.
        let e = r.error("reach", &XYZ);
        let from_log = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
        assert!(
            (from_log - rms).abs() < 1e-9 + 1e-6 * rms,
            "{name}: {from_log} vs {rms}"
        );
    }
}

#[test]
fn with_the_full_pose_the_orientation_tracks_too() {
    let rms = t33().rms("reach", "rad");
    assert!(rms <= 0.02, "Table 3.3: orientation RMS {rms} rad");
}

#[test]
fn without_an_orientation_task_the_orientation_drifts_far_more() {
    // Table 3.2 has no orientation task; its orientation error is measured against the
    // orientation reference Table 3.3 follows (same DMP, same phase, same start): η relative to
    // the start orientation.
    let (a, b) = (t32(), t33());
    let q32 = a.ee_orientation("virtual");
    let q0 = q32[0];
    let refs: Vec<Vector3<f64>> = (0..b.rows.len())
        .map(|k| {
            Vector3::new(
                b.col("reach.rx.ref")[k],
                b.col("reach.ry.ref")[k],
                b.col("reach.rz.ref")[k],
            )
        })
        .collect();
    assert_eq!(q32.len(), refs.len());
    let sq: f64 = q32
        .iter()
        .zip(&refs)
        .map(|(q, r)| {
            let reference = UnitQuaternion::from_scaled_axis(*r) * q0;
            q.angle_to(&reference).powi(2)
        })
        .sum();
    let rms32 = (sq / q32.len() as f64).sqrt();
    let rms33 = b.rms("reach", "rad");
    assert!(rms32 > 0.1, "Table 3.2 orientation RMS only {rms32} rad");
    assert!(rms32 > 50.0 * rms33, "3.2: {rms32} rad vs 3.3: {rms33} rad");
}

#[test]
fn with_orientation_below_position_it_converges_only_after_the_position_and_slower() {
    let r = t34();
    let t = r.times();
    let position = settle_time(&t, &r.error("reach", &XYZ), 1e-3);
    let orientation = settle_time(&t, &r.error("align", &RXYZ), 0.02);
    let b = t33();
    let orientation33 = settle_time(&b.times(), &b.error("reach", &RXYZ), 0.02);
    assert!(
        orientation.is_finite(),
        "3.4: the orientation never converged"
    );
    assert!(
        orientation > position + 1.0,
        "3.4: orientation settles at {orientation} s, position at {position} s"
    );
    assert!(
        orientation > orientation33 + 5.0,
        "3.4 orientation settles at {orientation} s, 3.3's at {orientation33} s"
    );
    // And it tracks far worse while moving.
    assert!(r.rms("align", "rad") > 10.0 * b.rms("reach", "rad"));
}

#[test]
fn a_soft_priority_recovers_the_orientation_and_keeps_the_position() {
    let (soft, strict, pose) = (t34_soft(), t34(), t33());
    // Same 10 s window for the strict hierarchy.
    let window = |r: &Run, task: &str, axes: &[&str]| {
        let e = r.error(task, axes);
        let t = r.times();
        let v: Vec<f64> = e
            .iter()
            .zip(&t)
            .filter(|(_, t)| **t < 10.0)
            .map(|(e, _)| *e)
            .collect();
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
    };
    let position_soft = soft.rms("reach", "m");
    let position_strict = window(strict, "reach", &XYZ);
    let orientation_soft = soft.rms("align", "rad");
    let orientation_pose = pose.rms("reach", "rad");
    // The soft level lets the position yield a little while the taught quarter turn is made:
    // 2.7 mm RMS against the strict hierarchy's 0.13 mm, within the 5 mm all three hierarchies
    // keep (with the scripted demonstration's 0.5 rad of pitch it was 0.11 mm, as strict).
    assert!(
        position_soft <= 5e-3,
        "position: soft {position_soft} m vs strict {position_strict} m"
    );
    // The orientation, in turn, tracks within Table 3.3's bar (0.02 rad): 0.88 mrad RMS against
    // the full pose's 0.26 mrad (with the scripted demonstration both were 0.24 mrad).
    assert!(
        orientation_soft <= 0.02 && orientation_soft <= 5.0 * orientation_pose,
        "orientation: soft {orientation_soft} rad vs full pose {orientation_pose} rad"
    );
    let orientation_strict = window(strict, "align", &RXYZ);
    assert!(orientation_soft < orientation_strict / 100.0);
}

/// TIAGo's joint limits from the log's own columns.
fn limits(r: &Run, joint: &str) -> (f64, f64) {
    (
        r.col(&format!("{joint}.lower"))[0],
        r.col(&format!("{joint}.upper"))[0],
    )
}

#[test]
fn every_joint_limit_holds_virtually_exactly_and_physically_within_tolerance() {
    let joints = taskc_stdlib::tiago::JOINTS;
    for (name, r) in [
        ("3.2", t32()),
        ("3.3", t33()),
        ("3.4", t34()),
        ("3.4 soft", t34_soft()),
    ] {
        assert_eq!(
            r.summary["max_limit_violation_virtual"].as_f64().unwrap(),
            0.0
        );
        for j in joints {
            let (lo, hi) = limits(r, j);
            // In Tables 3.2 and 3.4 the gripper comes down on the table (see the contact test),
            // which presses the wrist past arm_6's limit (by 0.016 and 0.020 rad), more than
            // its servo lets it go in the runs that touch nothing (0.0002 rad).
            let tolerance = match (j, name) {
                ("torso_lift_joint", _) => 0.005,
                (_, "3.2" | "3.4") => 0.025,
                _ => 0.01,
            };
            for v in r.col(&format!("{j}.q_virtual")) {
                assert!(
                    lo <= v && v <= hi,
                    "{name}: virtual {j} = {v} outside [{lo}, {hi}]"
                );
            }
            for v in r.col(&format!("{j}.q_physical")) {
                assert!(
                    lo - tolerance <= v && v <= hi + tolerance,
                    "{name}: physical {j} = {v} outside [{lo}, {hi}] ± {tolerance}"
                );
            }
        }
    }
}

#[test]
fn the_cartesian_bounds_of_eqs_3_1_to_3_3_hold() {
    let lower = [-0.15, -3.0, -1.5];
    let upper = [3.0, 3.0, 3.0];
    for (name, r) in [("3.2", t32()), ("3.3", t33()), ("3.4", t34())] {
        for (k, a) in XYZ.iter().enumerate() {
            for p in r.col(&format!("reach.{a}.virtual")) {
                assert!(lower[k] <= p && p <= upper[k], "{name}: {a} = {p}");
            }
            // The commanded end-effector velocity (what the QP bounds).
            for v in r.col(&format!("reach.{a}.virtual_rate")) {
                assert!(v.abs() <= 0.5 + 1e-9, "{name}: {a} velocity {v}");
            }
        }
        let t = r.task("reach");
        assert_eq!(t["max_bound_violation_position"].as_f64().unwrap(), 0.0);
        assert!(t["max_bound_violation_velocity"].as_f64().unwrap() <= 1e-9);
    }
}

#[test]
fn the_physical_robot_touches_nothing_unless_the_orientation_wanders() {
    // Table 3.3 and the soft variant: the physical tracking error is the servos' alone, and the
    // fingers straddle cube A without touching it.
    for r in [t33(), t34_soft()] {
        assert_eq!(
            r.summary["contact_ticks"].as_u64().unwrap(),
            0,
            "{}",
            r.summary["contacts"]
        );
    }
    // Table 3.2 controls no orientation: the gripper keeps pointing forward with its fingers one
    // above the other instead of making the taught quarter turn, and the lower finger and the
    // gripper's body come down on the table in front of the cube. Table 3.4: while the
    // orientation converges in the position's null space, the gripper sinks onto the table and a
    // finger brushes cube A. The summary says which link touches what.
    for (name, r) in [("3.2", t32()), ("3.4", t34())] {
        let s = &r.summary;
        assert!(
            s["contact_ticks"].as_u64().unwrap() > 0,
            "{name}: no contact"
        );
        let contacts = s["contacts"].as_array().unwrap();
        assert!(
            contacts
                .iter()
                .all(|c| c[0].as_str().unwrap().starts_with("gripper")
                    && (c[1] == "table" || c[1] == "cube_A")),
            "{name}: {contacts:?}"
        );
    }
}

#[test]
fn the_runs_report_no_fallback_and_run_faster_than_real_time() {
    for r in [t32(), t33(), t34(), t34_soft()] {
        assert_eq!(r.summary["qp_fallbacks"].as_u64().unwrap(), 0);
        assert!(r.summary["stopped"].is_null());
        assert!(r.summary["real_time_factor"].as_f64().unwrap() > 1.0);
    }
}
