//! `taskc check` as a user runs it: clean files exit 0, errors exit 1 with every diagnostic
//! rendered, DMP files are looked for next to the `.task` file.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn taskc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .output()
        .expect("taskc runs")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("taskc-check-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(d: &Path, name: &str, text: &str) -> String {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

const GOOD: &str = "use std::tiago\n\ntask reach: cartesian.position {\n    axes world.xyz\n    source [0.5, 0.1, 0.8] m\n    gains M 1, D 80, K 300\n}\n\ntask rest: joint.position {\n    source zero\n    gains D 80\n    limits joints\n}\n\npriority reach > rest\n";

#[test]
fn a_clean_file_exits_zero() {
    let d = dir("good");
    let f = write(&d, "good.task", GOOD);
    let out = taskc(&["check", &f]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("checked 1 file: 0 errors, 0 warnings"),
        "{err}"
    );
}

#[test]
fn every_error_of_every_file_is_reported_and_the_exit_status_is_one() {
    let d = dir("bad");
    let a = write(
        &d,
        "a.task",
        &GOOD.replace("priority reach > rest", "priority reach > rset"),
    );
    let b = write(
        &d,
        "b.task",
        &GOOD
            .replace("gains D 80", "gains D -80")
            .replace("axes world.xyz", "axes world.rx"),
    );
    let out = taskc(&["check", &a, &b]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("task::ir::unknown_name") && err.contains("did you mean `rest`"),
        "{err}"
    );
    assert!(err.contains("task::ir::negative_gain"), "{err}");
    assert!(err.contains("task::ir::axes_do_not_fit"), "{err}");
    assert!(err.contains("a.task") && err.contains("b.task"), "{err}");
    assert!(err.contains("task::ir::unprioritized_task"), "{err}");
    assert!(err.contains("checked 2 files: 5 errors"), "{err}");
}

#[test]
fn a_syntax_error_does_not_hide_the_other_errors_of_its_file() {
    let d = dir("syntax");
    let a = write(
        &d,
        "a.task",
        &GOOD
            .replace("gains M 1, D 80, K 300", "gains M 1, D 80 K 300")
            .replace("gains D 80", "gains D -80")
            .replace("priority reach > rest", "priority reach > rset"),
    );
    let out = taskc(&["check", &a]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    // The missing comma, then the errors of the rest of the file, in source order.
    let at = |code: &str| {
        err.find(code)
            .unwrap_or_else(|| panic!("no {code} in {err}"))
    };
    assert!(
        at("task::syntax::unexpected") < at("task::ir::negative_gain"),
        "{err}"
    );
    assert!(
        at("task::ir::negative_gain") < at("task::ir::unknown_name"),
        "{err}"
    );
    assert!(err.contains("checked 1 file: 4 errors"), "{err}");
}

#[test]
fn a_missing_dmp_file_is_an_error_that_names_the_path() {
    let d = dir("dmp");
    let text = format!(
        "dmp grasp from \"demos/grasp.dmp.json\"\n{}",
        GOOD.replace("source [0.5, 0.1, 0.8] m", "source dmp(grasp)")
    );
    let f = write(&d, "t.task", &text);
    let out = taskc(&["check", &f]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("task::ir::dmp_file")
            && err.contains("grasp.dmp.json")
            && err.contains("does not exist"),
        "{err}"
    );
    // Fit one where the file says, and the same file checks.
    std::fs::create_dir_all(d.join("demos")).unwrap();
    let mut csv = String::from("time,x,y,z\n");
    for k in 0..=500 {
        let t = k as f64 * 0.01;
        let s = t / 5.0;
        csv += &format!(
            "{t},{},{},{}\n",
            0.4 + 0.2 * s * s * (3.0 - 2.0 * s),
            0.1,
            0.8 - 0.1 * s
        );
    }
    let demo = write(&d, "demo.csv", &csv);
    let dmp = d.join("demos/grasp.dmp.json");
    let fit = taskc(&["dmp", "fit", &demo, "-o", &dmp.to_string_lossy()]);
    assert!(
        fit.status.success(),
        "{}",
        String::from_utf8_lossy(&fit.stderr)
    );
    let out = taskc(&["check", &f]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A corrupt DMP file is an error too.
    std::fs::write(&dmp, "{ \"format\": ").unwrap();
    let out = taskc(&["check", &f]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("task::ir::dmp_file"), "{err}");
}

#[test]
fn a_missing_dmp_of_a_file_in_the_current_folder_names_that_folder() {
    let d = dir("dmp-cwd");
    let text = format!(
        "dmp grasp from \"grasp.dmp.json\"\n{}",
        GOOD.replace("source [0.5, 0.1, 0.8] m", "source dmp(grasp)")
    );
    write(&d, "t.task", &text);
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(["check", "t.task"])
        .current_dir(&d)
        .output()
        .expect("taskc runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        !err.contains("folder ()"),
        "empty folder in the help: {err}"
    );
    assert!(
        err.contains("relative to the .task file's folder (the current folder)"),
        "{err}"
    );
}

#[test]
fn an_unreadable_file_is_an_error() {
    let out = taskc(&["check", "/nonexistent/x.task"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/x.task: cannot read"));
}

#[test]
fn the_robot_comes_from_the_file() {
    let d = dir("robot");
    // No robot: an error that says which `use` to add.
    let none = write(&d, "none.task", &GOOD.replace("use std::tiago\n", ""));
    let out = taskc(&["check", &none]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("task::ir::no_robot") && err.contains("add `use std::tiago`"),
        "{err}"
    );
    // A robot of the file's own: its IR names it, its model relative to the file.
    let own = "robot arm {\n    model   \"arm.urdf\"\n    base    base_link\n    joints  [shoulder, elbow, wrist]\n    frame   ee: tool\n}\n\ntask reach: cartesian.position {\n    source  [0.5, 0, 0.3] m\n}\n";
    let own = write(&d, "own.task", own);
    let out = taskc(&["compile", &own, "--emit", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["robot"]["name"], "arm");
    assert_eq!(json["robot"]["model_in_stdlib"], false);
    assert_eq!(json["dof"], 3);
    // Enumerations are spelled as in the language.
    assert_eq!(json["tasks"][0]["kind"], "cartesian.position");
    assert_eq!(
        json["tasks"][0]["axes"]["cartesian"]["linear"]["expressed"],
        "world"
    );
    assert_eq!(json["tasks"][0]["source"]["constant"][0], 0.5);
    assert_eq!(json["run"]["objective"], "coupled");
    // Templates of std::tasks.
    let templated = GOOD
        .replace("use std::tiago\n", "use std::tiago\nuse std::tasks\n")
        .replace(
            "task rest: joint.position {\n    source zero\n    gains D 80\n    limits joints\n}",
            "task rest: posture_damping",
        );
    assert!(templated.contains("posture_damping"));
    let f = write(&d, "templated.task", &templated);
    let out = taskc(&["compile", &f]);
    let ir = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        ir.contains("task [1] rest") && ir.contains("limits      joints"),
        "{ir}"
    );
}

/// `taskc check --format json`: one JSON object per line on standard output (each diagnostic,
/// with its byte and line/column span, label, help and rendered text; a file that cannot be
/// read; then the summary), pinned as a golden file (`TASKC_BLESS=1` rewrites it, except in CI).
#[test]
fn check_format_json_prints_one_diagnostic_per_line() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args([
            "check",
            "--format",
            "json",
            "tests/check_json/mistakes.task",
            "tests/check_json/missing.task",
        ])
        .current_dir(root)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    // Every line is one JSON object.
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(
            v["type"] == "diagnostic" || v["type"] == "summary",
            "{line}"
        );
    }
    let golden = root.join("tests/check_json/mistakes.jsonl");
    let ci = std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false");
    if !ci && std::env::var("TASKC_BLESS").is_ok_and(|v| v == "1") {
        std::fs::write(&golden, &text).unwrap();
    }
    let expected = std::fs::read_to_string(&golden).unwrap_or_default();
    assert_eq!(text, expected, "TASKC_BLESS=1 to accept");
}
