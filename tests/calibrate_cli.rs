//! `taskc calibrate` as a user runs it.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fs;
use std::path::PathBuf;
use std::process::{Command, Output};

use taskc_runtime::ft::CalibrationFile;

fn taskc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .output()
        .expect("taskc runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("taskc-calibrate-cli-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn calibrate_writes_a_file_that_loads_and_does_not_overwrite_it_without_force() {
    let dir = temp_dir("write");
    let path = dir.join("hand.ftcal.json");
    let out = taskc(&["calibrate", "--poses", "8", "-o", path.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("mass"), "{stdout}");
    assert!(stdout.contains("model's payload  1.2068 kg"), "{stdout}");
    let file = CalibrationFile::load(&path).unwrap();
    assert_eq!(file.fit.as_ref().map(|f| f.poses), Some(8));
    assert!((file.mass_kg - 1.2068).abs() / 1.2068 < 0.02, "{file:?}");
    let before = fs::read(&path).unwrap();

    let again = taskc(&[
        "calibrate",
        "--poses",
        "8",
        "--seed",
        "3",
        "-o",
        path.to_str().unwrap(),
    ]);
    assert!(!again.status.success());
    let stderr = text(&again.stderr);
    assert!(stderr.contains("refusing to overwrite"), "{stderr}");
    assert_eq!(
        fs::read(&path).unwrap(),
        before,
        "the file is left as it was"
    );

    let forced = taskc(&[
        "calibrate",
        "--poses",
        "8",
        "--seed",
        "3",
        "--ideal-sensor",
        "--force",
        "-o",
        path.to_str().unwrap(),
    ]);
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    let file = CalibrationFile::load(&path).unwrap();
    assert!(
        (file.mass_kg - 1.20676).abs() < 1e-3,
        "ideal sensor: {file:?}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn calibrate_never_writes_over_its_model() {
    let dir = temp_dir("model");
    let model = dir.join("tiago.urdf");
    fs::write(&model, taskc_stdlib::tiago::URDF).unwrap();
    let out = taskc(&[
        "calibrate",
        "--model",
        model.to_str().unwrap(),
        "--force",
        "-o",
        model.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        text(&out.stderr).contains("which this command reads"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(
        fs::read_to_string(&model).unwrap(),
        taskc_stdlib::tiago::URDF
    );
    let _ = fs::remove_dir_all(&dir);
}
