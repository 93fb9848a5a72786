//! A run's memory does not grow with its length: `taskc run` for 10 s and for 600 s of
//! simulated time (a cheap spec at 50 Hz on the kinematic robot) reach the same peak resident
//! size, within 5 MB. (When every tick was kept, 600 s took 62 MB more than 10 s.)
//!
//! The peak is the kernel's: `getrusage(RUSAGE_CHILDREN)` after waiting gives the largest
//! `ru_maxrss` of the children waited for, so the 10 s run goes first, alone: the second reading
//! is then max(10 s, 600 s). This file holds one test, so no other child of this process
//! interferes.

#![allow(clippy::expect_used, clippy::unwrap_used)]
// `getrusage` is a libc call: the one unsafe block of this file, on a zeroed plain struct.
#![allow(unsafe_code)]

use std::path::PathBuf;
use std::process::Command;

mod common;

/// The largest peak resident size of the children waited for so far, KB.
fn children_peak_kb() -> i64 {
    // SAFETY: `getrusage` writes a `rusage` through a valid pointer to one.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) };
    assert_eq!(rc, 0, "getrusage failed");
    usage.ru_maxrss
}

fn run(spec: &str, duration: &str, extra: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(["run", spec, "--model", "kinematic", "--settle", "0s"])
        .args(["--duration", duration, "--summary", "json"])
        .args(extra)
        .output()
        .expect("taskc runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ticks = json["ticks"].as_u64().unwrap();
    let seconds: f64 = duration.trim_end_matches('s').parse().unwrap();
    assert_eq!(ticks, (seconds * 50.0).round() as u64);
}

#[test]
fn ten_minutes_take_no_more_memory_than_ten_seconds() {
    let dir = std::env::temp_dir().join(format!("taskc-run-memory-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("hold.task");
    std::fs::write(&spec, common::cheap_spec("10 s")).unwrap();
    let spec = spec.display().to_string();
    let log = dir.join("log.csv").display().to_string();
    let plots: PathBuf = dir.join("plots");
    let plots = plots.display().to_string();
    // The log is streamed and the plots' history is bounded: both are on.
    let extra = ["--log", log.as_str(), "--plot", plots.as_str()];
    run(&spec, "10s", &extra);
    let short = children_peak_kb();
    run(&spec, "600s", &extra);
    let long = children_peak_kb();
    assert!(
        long - short < 5 * 1024,
        "600 s peaked at {long} KB, 10 s at {short} KB"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
