//! Every example, and every controller case of `tests/cases/controller/`, runs for 1 s on the
//! kinematic robot: no panic, exit 0, no QP fallback, every command inside the robot's limits.
//! Table 3.1 and `admittance.task` (`ft_sensor`) run too: the kinematic robot has no F/T
//! sensor, so the external wrench is zero and the hand holds still.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn specs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "task"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_example_and_controller_case_runs_a_second_on_the_kinematic_robot() {
    let mut files = specs(&root().join("examples"));
    files.extend(specs(&root().join("examples/demos")));
    files.extend(specs(&root().join("examples/priorities")));
    files.extend(specs(&root().join("tests/cases/controller")));
    assert!(files.len() >= 20, "{files:?}");
    let mut report = String::new();
    for f in &files {
        let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
            .args(["run", &f.display().to_string()])
            .args([
                "--model",
                "kinematic",
                "--duration",
                "1s",
                "--summary",
                "json",
            ])
            .current_dir(root())
            .output()
            .expect("taskc runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !stderr.contains("panicked"),
            "{}: panicked\n{stderr}",
            f.display()
        );
        let name = f.file_name().unwrap().to_string_lossy();
        assert!(out.status.success(), "{}: {stderr}", f.display());
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(json["qp_fallbacks"], 0, "{name}: {json}");
        assert_eq!(json["ticks"], 500, "{name}");
        assert_eq!(json["max_limit_violation_virtual"], 0.0, "{name}: {json}");
        report += &format!("{name}: clarabel ticks {}\n", json["qp_clarabel"]);
    }
    eprintln!("{report}");
}
