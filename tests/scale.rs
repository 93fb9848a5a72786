//! `taskc check` and `taskc compile --emit ir` stay linear in the number of tasks: a generated
//! spec of 10 000 one-joint tasks (half chained by one `priority` line, half by a line per
//! neighbour pair, one soft entry) checks and compiles in a debug build in under 30 s with a
//! peak resident size under 300 MB each, and its IR text is under 1 kB per task.
//!
//! Measured on the development machine (2 cores, shared), debug: about 2 s and 55 MB each; release:
//! 0.2–0.45 s and 50 MB. Before the priority matrix was stored sparsely, the release build took
//! 7 s and 1.7 GB for `check`, and the IR held the dense 10 000 × 10 000 matrix (about 700 MB
//! of text): the bounds leave a wide margin for a loaded machine and still fail on anything
//! quadratic.
//!
//! The peak is the kernel's: `getrusage(RUSAGE_CHILDREN)` gives the largest `ru_maxrss` of the
//! children waited for; this file holds one test, so no other child interferes.

#![allow(clippy::expect_used, clippy::unwrap_used)]
// `getrusage` is a libc call: the one unsafe block of this file, on a zeroed plain struct.
#![allow(unsafe_code)]

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

const TASKS: usize = 10_000;
const MAX_TIME: Duration = Duration::from_secs(30);
const MAX_PEAK_KB: i64 = 300 * 1024;

/// The largest peak resident size of the children waited for so far, KB.
fn children_peak_kb() -> i64 {
    // SAFETY: `getrusage` writes a `rusage` through a valid pointer to one.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) };
    assert_eq!(rc, 0, "getrusage failed");
    usage.ru_maxrss
}

fn spec(n: usize) -> String {
    let joints = [
        "torso_lift_joint",
        "arm_1_joint",
        "arm_2_joint",
        "arm_3_joint",
        "arm_4_joint",
        "arm_5_joint",
        "arm_6_joint",
        "arm_7_joint",
    ];
    let mut s = String::from("use std::tiago\n");
    for i in 0..n {
        let j = joints[i % joints.len()];
        let _ = writeln!(
            s,
            "task t{i}: joint.position {{ axes joints[{j}]  source 0.1 rad  gains K 10 }}"
        );
    }
    let half = n / 2;
    let chain: Vec<String> = (0..=half).map(|i| format!("t{i}")).collect();
    let _ = writeln!(s, "priority {}", chain.join(" > "));
    for i in half..n - 1 {
        let _ = writeln!(s, "priority t{i} > t{}", i + 1);
    }
    let _ = writeln!(s, "priority t1 ~ t0 : 0.5");
    s += "run { rate 500 Hz  duration 1 s }\n";
    s
}

fn timed(args: &[&str]) -> (Duration, Vec<u8>) {
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .output()
        .expect("taskc runs");
    let took = start.elapsed();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "taskc {args:?}: {stderr}");
    (took, out.stdout)
}

#[test]
fn ten_thousand_tasks_check_and_compile_in_linear_time_and_memory() {
    let dir = std::env::temp_dir().join(format!("taskc-scale-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file: PathBuf = dir.join("many.task");
    std::fs::write(&file, spec(TASKS)).unwrap();
    let path = file.to_str().unwrap();

    let (took, _) = timed(&["check", path]);
    let peak = children_peak_kb();
    assert!(took < MAX_TIME, "check took {took:?}");
    assert!(peak < MAX_PEAK_KB, "check peaked at {peak} KB");

    let (took, ir) = timed(&["compile", path, "--emit", "ir"]);
    let peak = children_peak_kb();
    assert!(took < MAX_TIME, "compile took {took:?}");
    assert!(peak < MAX_PEAK_KB, "check or compile peaked at {peak} KB");
    assert!(ir.len() < 1000 * TASKS, "the IR is {} bytes", ir.len());
    let ir = String::from_utf8(ir).unwrap();
    assert!(ir.contains(&format!(
        "priority matrix A ({TASKS}×{TASKS}, over 32 tasks: sparse"
    )));
    // The chain's last task sees every task of the chain above it (one run), the next only its
    // neighbour, and t0 sees t1 at the soft level.
    let half = TASKS / 2;
    assert!(ir.contains(&format!(
        "\n  [{half}] t{half}  [0] t0 … [{}] t{}: 1\n",
        half - 1,
        half - 1
    )));
    assert!(ir.contains(&format!(
        "\n  [{}] t{}  [{half}] t{half}: 1\n",
        half + 1,
        half + 1
    )));
    assert!(ir.contains("\n  [0] t0  [1] t1: 0.5\n"));
    let _ = std::fs::remove_dir_all(&dir);
}
