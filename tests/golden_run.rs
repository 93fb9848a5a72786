//! Golden tests of the run-time checks (`task::run::*`) as `taskc check` and `taskc run` report
//! them: every `tests/golden_run/<name>.task` is checked (run from that folder, so paths print
//! as `<name>.task`), and what the command writes to standard error, with its exit status, is
//! compared byte for byte with `tests/golden_run/<name>.stderr`.
//!
//! A case's first line states what the first command must report (`// expect: error CODE …`,
//! as in `lang/tests/golden`); lines `// args: check --scene grasp` or `// args: run --model
//! kinematic` right after it give the commands (default `check`), each pinned in turn.
//! `TASKC_BLESS=1 cargo test -p taskc --test golden_run` (re)writes the expected files; with
//! `CI=true` nothing is written and a missing expected file fails.
//!
//! One case per code a `.task` file can trigger: `dmp`, `model`, `object`, `rate`, `start`,
//! `unsupported`. `task::run::controller` is a bug-only code (the controller refused what
//! synthesis built), and `task::run::dimension` is a defensive check the language's own
//! `task::ir::dimension_mismatch` already covers: neither has a `.task` case (`dimension` is
//! tested on a hand-edited IR in `runtime/src/synth/preflight_tests.rs`).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden_run")
}

fn blessing() -> bool {
    let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
    !ci && std::env::var("TASKC_BLESS").is_ok_and(|v| v == "1")
}

/// The codes of the `// expect:` line, as they are rendered (`error[CODE]`).
fn expectations(name: &str, src: &str) -> Vec<String> {
    let first = src.lines().next().unwrap_or_default();
    let rest = first
        .strip_prefix("// expect:")
        .unwrap_or_else(|| panic!("{name}: the first line must be `// expect: error CODE…`"));
    let mut severity = "error";
    let mut out = Vec::new();
    for word in rest.split_whitespace() {
        match word {
            "error" | "warning" => severity = word,
            code => out.push(format!("{severity}[{code}]")),
        }
    }
    assert!(!out.is_empty(), "{name}: `// expect:` names no code");
    out
}

/// The commands of the `// args:` lines after the first, else `check`.
fn commands(src: &str) -> Vec<Vec<String>> {
    let args: Vec<Vec<String>> = src
        .lines()
        .skip(1)
        .map_while(|l| l.strip_prefix("// args:"))
        .map(|a| a.split_whitespace().map(String::from).collect())
        .collect();
    if args.is_empty() {
        vec![vec!["check".to_string()]]
    } else {
        args
    }
}

/// Runs `taskc ARGS FILE` in the cases' folder: its standard error and exit status.
fn taskc(args: &[String], file: &str) -> (String, Option<i32>) {
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .arg(file)
        .current_dir(dir())
        .env_remove("TASKC_MENAGERIE")
        .output()
        .expect("taskc runs");
    (
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.code(),
    )
}

fn cases() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "task"))
        .collect();
    files.sort();
    files
}

fn check_snapshot(path: &Path, actual: &str) -> Option<String> {
    match fs::read_to_string(path) {
        Ok(expected) if expected == actual => None,
        _ if blessing() => {
            fs::write(path, actual).unwrap();
            None
        }
        Ok(expected) => Some(format!(
            "{} differs:\n--- expected\n{expected}\n--- actual\n{actual}",
            path.display()
        )),
        Err(_) => Some(format!(
            "{} is missing; run `TASKC_BLESS=1 cargo test -p taskc --test golden_run` and review it:\n{actual}",
            path.display()
        )),
    }
}

#[test]
fn run_checks_give_the_golden_diagnostics() {
    let cases = cases();
    assert!(cases.len() >= 10, "{} cases", cases.len());
    let mut failures = Vec::new();
    for path in &cases {
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        let src = fs::read_to_string(path).unwrap();
        let mut pinned = String::new();
        for (i, args) in commands(&src).iter().enumerate() {
            let (stderr, status) = taskc(args, &file);
            if i == 0 {
                let missing: Vec<String> = expectations(&file, &src)
                    .into_iter()
                    .filter(|code| !stderr.contains(code.as_str()))
                    .collect();
                if !missing.is_empty() {
                    failures.push(format!(
                        "{file}: expected {} in:\n{stderr}",
                        missing.join(", ")
                    ));
                }
            }
            pinned += &format!(
                "$ taskc {} {file}\n{stderr}exit status: {}\n",
                args.join(" "),
                status.map_or("none".to_string(), |c| c.to_string())
            );
        }
        failures.extend(check_snapshot(&path.with_extension("stderr"), &pinned));
    }
    // An expected file whose case is gone.
    for e in fs::read_dir(dir()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "stderr") && !p.with_extension("task").exists() {
            failures.push(format!("{} has no .task case; delete it", p.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The diagnostics of `taskc ARGS robot_without_torso.task`, without the command's last line.
fn diagnostics(args: &[&str]) -> String {
    let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    let (stderr, status) = taskc(&args, "robot_without_torso.task");
    assert_eq!(status, Some(1), "{stderr}");
    stderr
        .lines()
        .filter(|l| !l.starts_with("checked "))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn a_robot_without_the_torso_is_one_coded_error_on_every_model() {
    let check = diagnostics(&["check"]);
    assert!(check.contains("error[task::run::model]"), "{check}");
    assert!(check.contains("robot_without_torso.task:10:5"), "{check}");
    assert_eq!(diagnostics(&["run", "--model", "bundled"]), check);
    assert_eq!(diagnostics(&["run", "--model", "kinematic"]), check);
}
