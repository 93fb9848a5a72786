//! `taskc run --sweep A,B`: the priority between two tasks swept from one strict order to the
//! other, on the kinematic robot.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::process::{Command, Output};

fn taskc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("taskc runs")
}

const SPEC: &str = "examples/priorities/conflict.task";

#[test]
fn a_sweep_prints_monotone_compromises_and_draws_them() {
    let dir = std::env::temp_dir().join(format!("taskc-sweep-{}", std::process::id()));
    let plot = dir.display().to_string();
    let out = taskc(&[
        "run",
        SPEC,
        "--sweep",
        "a,b",
        "--levels",
        "5",
        "--model",
        "kinematic",
        "--plot",
        &plot,
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<(String, f64, f64)> = text
        .lines()
        .skip(2)
        .map(|l| {
            let cols: Vec<&str> = l.split_whitespace().collect();
            let n = cols.len();
            (
                cols[..n - 2].join(" "),
                cols[n - 2].parse().unwrap(),
                cols[n - 1].parse().unwrap(),
            )
        })
        .collect();
    let labels: Vec<&str> = rows.iter().map(|r| r.0.as_str()).collect();
    assert_eq!(
        labels,
        ["b > a", "b ~ a : 0.50", "none", "a ~ b : 0.50", "a > b"],
        "{text}"
    );
    for w in rows.windows(2) {
        assert!(w[1].1 < w[0].1 && w[1].2 > w[0].2, "not monotone: {text}");
    }
    // The ends are the strict orders: the winner is exact, and "none" splits evenly.
    assert!(rows[0].2 < 1e-6 && rows[4].1 < 1e-6, "{text}");
    assert!((rows[2].1 - rows[2].2).abs() < 1e-3, "{text}");
    for ext in ["png", "svg"] {
        let f = dir.join(format!("sweep_a_b.{ext}"));
        assert!(
            std::fs::metadata(&f).unwrap().len() > 1000,
            "{}",
            f.display()
        );
    }
}

#[test]
fn a_sweep_of_tasks_the_spec_lacks_says_which_it_has() {
    let out = taskc(&["run", SPEC, "--sweep", "a,c", "--model", "kinematic"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("the spec's tasks are a, b, rest"),
        "{stderr}"
    );
    let out = taskc(&["run", SPEC, "--sweep", "a", "--model", "kinematic"]);
    assert_eq!(out.status.code(), Some(1));
}
