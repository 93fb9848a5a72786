//! Wiping on the measured force (`examples/wipe_measured.task`, issue 15) and what it is checked
//! with: the table's parameters on the command line, and the hand's contact force from MuJoCo's
//! contact solver in the log (`contact.hand.*`), which checks the F/T signal path independently.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{root, stderr, taskc, temp};

/// A log's columns by name.
struct Log {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Log {
    fn read(path: &std::path::Path) -> Log {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| {
                l.split(',')
                    .map(|v| v.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        Log { header, rows }
    }

    fn column(&self, name: &str) -> Vec<f64> {
        let i = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

/// The command the README gives for the wiping spec: the compliant table, a 0.25 ms physics
/// step, an ideal sensor (so that the F/T estimate can be checked against the contact solver to
/// the newton), then `extra` (friction, height, sensor model).
fn wipe(name: &str, extra: &[&str]) -> (Log, serde_json::Value) {
    let dir = temp("wipe", name);
    let log = dir.join("log.csv");
    let spec = root().join("examples/wipe_measured.task");
    let mut args = vec![
        "run",
        spec.to_str().unwrap(),
        "--scene",
        "table",
        "--table-softness",
        "0.08",
        "--physics-step",
        "0.25ms",
        "--ft-sensor",
        "ideal",
        "--summary",
        "json",
        "--log",
        log.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = taskc(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    (Log::read(&log), summary)
}

/// Settling time after the first contact, s: the band is checked from then on.
const SETTLE_S: f64 = 1.5;

/// What issue 15 asks of the whole run (24 s, four laps of the circle): the hand touches the
/// table within a second and never leaves it (no tick without a contact force from MuJoCo's
/// solver); from first contact + 1.5 s the F/T estimate of the normal force stays within 1 N of
/// the -5 N reference, the physical hand within 2 mm of the circle (radius 8 cm about
/// (0.57, 0)) and its orientation within 0.02 rad of the start's; no joint leaves its limits.
/// The summary's own counts (`hand_contact`, `force_band`) say the same.
fn holds_the_band(log: &Log, summary: &serde_json::Value, case: &str) {
    let time = log.column("time");
    // The robot's force on the table, world z (negative: pressing down), both ways.
    let ft: Vec<f64> = log.column("wrist.external.fz").iter().map(|f| -f).collect();
    let solver: Vec<f64> = log.column("contact.hand.fz").iter().map(|f| -f).collect();
    let first = solver
        .iter()
        .position(|f| *f < 0.0)
        .unwrap_or_else(|| panic!("{case}: the hand never touches the table"));
    assert!(
        time[first] < 1.0,
        "{case}: first contact at {} s",
        time[first]
    );
    for i in first..time.len() {
        assert!(solver[i] < 0.0, "{case}: contact lost at {} s", time[i]);
    }
    let (x, y) = (log.column("ee.physical.x"), log.column("ee.physical.y"));
    let q: Vec<Vec<f64>> = ["qw", "qx", "qy", "qz"]
        .iter()
        .map(|c| log.column(&format!("ee.physical.{c}")))
        .collect();
    let q0: Vec<f64> = q.iter().map(|c| c[0]).collect();
    let (mut worst_force, mut worst_path, mut worst_angle) = (0.0f64, 0.0f64, 0.0f64);
    for i in first..time.len() {
        // Orientation error: the angle of q·q0⁻¹ (|⟨q, q0⟩| = cos(θ/2)).
        let dot: f64 = (0..4).map(|k| q[k][i] * q0[k]).sum::<f64>().abs().min(1.0);
        if time[i] >= time[first] + SETTLE_S {
            worst_force = worst_force.max((ft[i] + 5.0).abs());
            worst_angle = worst_angle.max(2.0 * dot.acos());
            worst_path = worst_path.max(((x[i] - 0.57).hypot(y[i]) - 0.08).abs());
        }
    }
    assert!(
        worst_force <= 1.0,
        "{case}: F/T force off by {worst_force} N"
    );
    assert!(worst_path <= 2e-3, "{case}: {worst_path} m off the circle");
    assert!(
        worst_angle <= 0.02,
        "{case}: orientation off by {worst_angle} rad"
    );
    assert_eq!(
        summary["max_limit_violation_physical"].as_f64(),
        Some(0.0),
        "{case}"
    );
    assert_eq!(
        summary["max_limit_violation_virtual"].as_f64(),
        Some(0.0),
        "{case}"
    );
    let hand = &summary["hand_contact"];
    assert_eq!(hand["lost_ticks"].as_u64(), Some(0), "{case}: {hand}");
    let band = &summary["tasks"][0]["force_band"];
    assert_eq!(
        band["within_percent"].as_f64(),
        Some(100.0),
        "{case}: {band}"
    );
    // The summary reads the force the task reads (the compensated wrench in the task's axes),
    // the log the external-wrench estimate: the same measurement to a few 1e-5 N.
    assert!(
        (band["peak_n"].as_f64().unwrap() - worst_force).abs() < 1e-3,
        "{case}: the summary's peak {band} against the log's {worst_force}"
    );
}

/// The nominal table (friction 1). Before the circle starts (3 s) the hand presses still, and
/// the F/T estimate agrees with MuJoCo's contact force to 0.5 N.
#[test]
fn the_measured_force_holds_the_band_on_the_nominal_table() {
    let (log, summary) = wipe("nominal", &[]);
    holds_the_band(&log, &summary, "friction 1");
    let time = log.column("time");
    let ft = log.column("wrist.external.fz");
    let solver = log.column("contact.hand.fz");
    for i in 0..time.len() {
        if (1.1..2.9).contains(&time[i]) {
            assert!(
                (ft[i] - solver[i]).abs() <= 0.5,
                "F/T {} N against the contact solver's {} N at {} s",
                -ft[i],
                -solver[i],
                time[i]
            );
        }
    }
}

/// The table's friction halved.
#[test]
fn the_measured_force_holds_the_band_with_the_friction_halved() {
    let (log, summary) = wipe("friction_half", &["--table-friction", "0.5"]);
    holds_the_band(&log, &summary, "friction 0.5");
}

/// The table's friction doubled.
#[test]
fn the_measured_force_holds_the_band_with_the_friction_doubled() {
    let (log, summary) = wipe("friction_double", &["--table-friction", "2"]);
    holds_the_band(&log, &summary, "friction 2");
}

/// The table's parameters are checked, with the flag named.
#[test]
fn table_parameters_out_of_range_are_refused_with_the_flag() {
    for (flag, says) in [
        ("--table-height=3", "table height"),
        ("--table-friction=-1", "friction coefficient"),
        ("--table-softness=0.001", "time constant"),
    ] {
        let out = taskc(&[
            "run",
            root().join("examples/wipe_measured.task").to_str().unwrap(),
            "--scene",
            "table",
            flag,
            "--duration",
            "0.1s",
        ]);
        assert_eq!(out.status.code(), Some(1), "{flag}");
        let err = stderr(&out);
        assert!(
            err.contains("--table-height, --table-friction, --table-softness"),
            "{err}"
        );
        assert!(err.contains(says), "{err}");
    }
}

/// The kinematic robot has no contacts: no `contact.hand` columns.
#[test]
fn a_kinematic_run_logs_no_contact_force() {
    let log = temp("wipe", "kinematic").join("log.csv");
    let out = taskc(&[
        "run",
        root().join("examples/table_3_3.task").to_str().unwrap(),
        "--model",
        "kinematic",
        "--duration",
        "0.1s",
        "--log",
        log.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(!text.lines().next().unwrap().contains("contact.hand"));
}
