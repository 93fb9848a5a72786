//! How a `taskc run` ends when it cannot go on as planned, and the exit status it tells:
//! SIGINT, SIGTERM and SIGHUP stop it at a tick boundary (summary marked "interrupted", the log
//! holds every tick run, 130/143/129); a log that cannot be written stops it (summary, message,
//! the log cut at its last whole row, 1); a robot held by a failing QP fails it (1, naming the
//! task and the first tick). Each runs the built binary on the kinematic robot.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

/// A cheap hierarchy at 50 Hz that would run for 31 years (the longest `duration`, 1e9 s).
fn long() -> String {
    common::cheap_spec("1e9 s")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskc-run-stop-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Every line of a CSV log has the header's number of fields and ends with a newline; returns
/// the rows (without the header).
fn whole_rows(log: &str) -> usize {
    let text = std::fs::read_to_string(log).unwrap();
    assert!(text.ends_with('\n'), "the log ends mid-row");
    let mut lines = text.lines();
    let fields = lines.next().expect("a header").split(',').count();
    let mut rows = 0;
    for (i, l) in lines.enumerate() {
        assert_eq!(l.split(',').count(), fields, "row {i} is cut: {l}");
        rows += 1;
    }
    rows
}

fn interrupt(signal: &str, code: i32) {
    let dir = temp(signal);
    let spec = write(&dir, "long.task", &long());
    let log = dir.join("log.csv").display().to_string();
    let child = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(["run", &spec, "--model", "kinematic", "--settle", "0s"])
        .args(["--log", &log, "--summary", "json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("taskc runs");
    // The run has started once the log holds a row past the header (the signal handlers are
    // installed before the log is created).
    let start = Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |t| t.lines().count()) < 2 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let sent = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(code), "{signal}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains(&format!("interrupted by SIG{signal} at t = ")),
        "{err}"
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let stopped = json["stopped"].as_str().unwrap();
    assert!(
        stopped.starts_with("interrupted at t = ") && stopped.ends_with(&format!("(SIG{signal})")),
        "{stopped}"
    );
    let ticks = json["ticks"].as_u64().unwrap();
    assert!(ticks >= 250, "{ticks}");
    // The summary's time is the ticks run, and the log holds every one of them.
    let t: f64 = stopped["interrupted at t = ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (t - ticks as f64 * 0.02).abs() < 1e-3,
        "{t} s, {ticks} ticks"
    );
    assert_eq!(whole_rows(&log) as u64, ticks);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sigint_stops_the_run_at_a_tick_keeps_the_whole_log_and_exits_130() {
    interrupt("INT", 130);
}

#[test]
fn sigterm_stops_the_run_and_exits_143() {
    interrupt("TERM", 143);
}

#[test]
fn sighup_stops_the_run_and_exits_129() {
    interrupt("HUP", 129);
}

#[test]
fn a_log_over_the_file_size_limit_stops_the_run_with_its_summary_and_whole_rows() {
    let dir = temp("ulimit");
    let spec = write(&dir, "long.task", &long());
    let log = dir.join("log.csv").display().to_string();
    // 200 blocks of 512 bytes: the limit falls inside the first 250 rows.
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -f 200 && exec \"$0\" run '{spec}' --model kinematic --settle 0s --log '{log}' --summary json"
        ))
        .arg(env!("CARGO_BIN_EXE_taskc"))
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("cannot write the log"), "{err}");
    assert!(err.contains("ends at its last whole row"), "{err}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let stopped = json["stopped"].as_str().unwrap();
    assert!(stopped.contains("cannot write the log"), "{stopped}");
    let ticks = json["ticks"].as_u64().unwrap();
    let rows = whole_rows(&log) as u64;
    assert!(rows > 0 && rows < ticks, "{rows} rows of {ticks} ticks");
    // 200 blocks: of 512 bytes (POSIX sh), at most of 1024.
    assert!(std::fs::metadata(&log).unwrap().len() <= 200 * 1024);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_log_on_a_full_disk_is_an_error_before_the_run() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let dir = temp("full");
    let spec = write(&dir, "long.task", &long());
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(["run", &spec, "--model", "kinematic", "--log", "/dev/full"])
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    // A device is refused unless forced; forced, the write error stops it before the run.
    assert!(
        err.contains("refusing to write the log: it is a character device"),
        "{err}"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args([
            "run",
            &spec,
            "--model",
            "kinematic",
            "--log",
            "/dev/full",
            "--force",
        ])
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("/dev/full: cannot write the log: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_robot_held_by_a_failing_qp_fails_the_run_naming_the_task_and_the_first_tick() {
    let dir = temp("held");
    // A constant 1e21 m is out of range (lengths are at most 1000 m); an `fn`'s values are
    // computed during the run, so one still reaches the QP.
    let spec = write(
        &dir,
        "far.task",
        "use std::tiago
use std::tasks
task reach: cartesian.position {
    axes    world.xyz
    source  fn(t) [1e21 + 0 * t, 0.1, 0.8] m
    gains   D 40, K 300
}
task rest: posture_damping
priority reach > rest
run {
    duration  1 s
    objective thesis
}
",
    );
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(["run", &spec, "--model", "kinematic", "--summary", "json"])
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("held the robot"), "{err}");
    assert!(err.contains("in 500 of 500 ticks"), "{err}");
    assert!(err.contains("first at tick 0 (t = 0.000 s)"), "{err}");
    assert!(err.contains("task `reach`"), "{err}");
    // The summary is printed all the same.
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["qp_fallbacks"], 500);
    let _ = std::fs::remove_dir_all(&dir);
}
