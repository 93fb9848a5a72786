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

/// 4 s of the wiping spec on the compliant table with an ideal sensor: the hand touches the table
/// and stays on it, the F/T estimate of the normal force agrees with MuJoCo's contact force, and
/// both are within 1 N of the -5 N reference once settled (before the circle starts at 3 s and
/// into its first second).
#[test]
fn the_measured_force_holds_and_agrees_with_the_contact_solver() {
    let log = temp("wipe", "settle").join("log.csv");
    let out = taskc(&[
        "run",
        root().join("examples/wipe_measured.task").to_str().unwrap(),
        "--scene",
        "table",
        "--table-softness",
        "0.08",
        "--ft-sensor",
        "ideal",
        "--duration",
        "4s",
        "--log",
        log.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let log = Log::read(&log);
    let time = log.column("time");
    // The robot's force on the table, world z (negative: pressing down), both ways.
    let ft: Vec<f64> = log.column("wrist.external.fz").iter().map(|f| -f).collect();
    let solver: Vec<f64> = log.column("contact.hand.fz").iter().map(|f| -f).collect();
    let first = solver
        .iter()
        .position(|f| *f < 0.0)
        .expect("the hand touches the table");
    assert!(time[first] < 1.0, "first contact at {} s", time[first]);
    let settled = first + 500;
    for i in first..time.len() {
        assert!(solver[i] < 0.0, "contact lost at {} s", time[i]);
    }
    for i in settled..time.len() {
        assert!(
            (ft[i] + 5.0).abs() <= 1.0,
            "F/T force {} N at {} s",
            ft[i],
            time[i]
        );
        assert!(
            (ft[i] - solver[i]).abs() <= 0.5,
            "F/T {} N against the contact solver's {} N at {} s",
            ft[i],
            solver[i],
            time[i]
        );
    }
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
