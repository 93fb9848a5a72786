//! The `taskc` command as a user runs it.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::process::Command;

fn taskc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .env_remove("TASKC_MENAGERIE")
        .output()
        .expect("taskc runs")
}

/// Runs `taskc` expecting success and one JSON object on stdout.
fn taskc_json(args: &[&str]) -> serde_json::Value {
    let out = taskc(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn sim_prints_a_one_line_summary() {
    let out = taskc(&["sim", "--duration", "1s"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 1, "{text}");
    assert!(
        text.starts_with(
            "taskc sim: model bundled, scene grasp, 500 steps of 2 ms, 1.000 s simulated"
        ),
        "{text}"
    );
    assert!(
        text.contains("real time") && text.contains("max joint drift"),
        "{text}"
    );
}

#[test]
fn sim_json_summary_is_one_object_with_the_measurements() {
    let v = taskc_json(&[
        "sim",
        "--duration",
        "500ms",
        "--scene",
        "stack",
        "--summary",
        "json",
    ]);
    assert_eq!(v["model"], "bundled");
    assert_eq!(v["scene"], "stack");
    assert_eq!(v["steps"], 250);
    assert!((v["sim_time_s"].as_f64().unwrap() - 0.5).abs() < 1e-9);
    assert!(v["wall_time_s"].as_f64().unwrap() > 0.0);
    assert!(v["real_time_factor"].as_f64().unwrap() > 1.0);
    let drift = v["max_joint_drift"].as_f64().unwrap();
    assert!(drift > 0.0 && drift < 0.01, "{drift}");
    assert_eq!(v["joints"].as_array().unwrap().len(), 8);
}

#[test]
fn menagerie_without_its_variable_says_what_to_set() {
    let out = taskc(&["sim", "--model", "menagerie", "--duration", "1s"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.starts_with("error: --model menagerie needs the environment variable TASKC_MENAGERIE"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn bad_arguments_are_usage_errors() {
    let out = taskc(&["sim", "--scene", "kitchen"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("the scenes are: grasp, stack, rectangle, table, empty")
    );
    let out = taskc(&["sim", "--duration", "3 parsecs"]);
    assert_eq!(out.status.code(), Some(2));
    let out = taskc(&["sim", "--model", "/nonexistent/tiago.xml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no such file"));
}

#[test]
fn the_bundled_urdf_can_be_given_as_a_file() {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/stdlib/robots/tiago/tiago.urdf"
    );
    let v = taskc_json(&[
        "sim",
        "--model",
        urdf,
        "--duration",
        "1s",
        "--summary",
        "json",
    ]);
    assert!(v["max_joint_drift"].as_f64().unwrap() < 0.01, "{v}");
}

#[test]
fn sim_refuses_the_kinematic_robot_and_says_it_is_for_run() {
    let out = taskc(&["sim", "--model", "kinematic"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(!err.contains("no such file"), "{err}");
    assert!(
        err.contains("needs a simulated model") && err.contains("only for `taskc run`"),
        "{err}"
    );
}

/// `taskc completions SHELL` prints a script that knows the subcommands and their options; an
/// unknown shell is a usage error naming the ones there are.
#[test]
fn completions_know_the_commands_and_options() {
    for shell in ["bash", "zsh", "fish"] {
        let out = taskc(&["completions", shell]);
        assert!(out.status.success(), "{shell}");
        let script = String::from_utf8_lossy(&out.stdout);
        for word in [
            "repl",
            "teach",
            "calibrate",
            "ft-cutoff",
            "storyboard",
            "format",
        ] {
            assert!(script.contains(word), "{shell}: no `{word}`");
        }
    }
    let out = taskc(&["completions", "tcsh"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bash"));
}
