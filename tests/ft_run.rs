//! The wrist F/T signal path on the simulated TIAGo (issue 13): in free motion, with no one
//! touching the hand, the estimated external wrench is near zero after gravity and motion
//! compensation (the thesis's Fig. 3.3 comparison), and a `force.measured` task with a zero
//! reference does nothing in free space (it drove the hand 18 cm down before: the raw sensor
//! reads the hand's weight).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;

use taskc_runtime::ft::{FtSettings, STANDARD_GRAVITY, StaticSample, fit};
use taskc_runtime::runner::Runner;
use taskc_runtime::synth::{Inputs, synthesize};
use taskc_runtime::{PhysicalRobot, hold_posture};
use taskc_sims::calibrate::{CalibrationSettings, collect};
use taskc_sims::{ModelSource, Scene, Simulation};
use taskc_stdlib::tiago;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("taskc-ft-run-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The hand swept through a circle in 4 s while the wrist turns (`fn(t)` references), over the
/// joint damping.
const SWEEP: &str = r#"
use std::tiago
use std::tasks
task reach: cartesian.position {
    axes    world.xyz
    source  fn(t) [0.55 + 0.08 * cos(2 * pi * t / 4), 0.08 * sin(2 * pi * t / 4), 0.75] m
    gains   D 80, K 300
}
task rest: posture_damping
priority reach > rest
run { rate 500 Hz, duration 6 s }
"#;

/// RMS of the external wrench's force and torque norms over a free run of [`SWEEP`].
fn free_motion_rms(settings: FtSettings) -> (f64, f64) {
    let (program, diags) = taskc_lang::compile(0, SWEEP);
    assert!(!diags.iter().any(|d| d.is_error()));
    let program = program.unwrap();
    let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Empty).unwrap();
    hold_posture(&mut sim, &tiago::HOME, 0.5).unwrap();
    let q0 = sim.state().q.clone();
    let s = synthesize(
        &program,
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0: &q0,
        },
    )
    .unwrap();
    let mut runner = Runner::from_synthesized(s, sim).unwrap();
    runner.set_ft(settings).unwrap();
    let (mut f2, mut t2, mut n) = (0.0, 0.0, 0.0);
    for tick in 0..3000 {
        runner.step().unwrap();
        // After the start's jolt (the first physics step settles the servos).
        if tick < 50 {
            continue;
        }
        let e = runner.ft().unwrap().last().unwrap().external;
        f2 += e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        t2 += e[3] * e[3] + e[4] * e[4] + e[5] * e[5];
        n += 1.0;
    }
    ((f2 / n).sqrt(), (t2 / n).sqrt())
}

#[test]
fn in_free_motion_the_compensated_external_wrench_is_near_zero() {
    // Calibrated as `taskc calibrate` does: 16 static poses through the Mini45 model.
    let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Empty).unwrap();
    let (measured, _) = collect(&mut sim, &CalibrationSettings::default()).unwrap();
    let samples: Vec<StaticSample> = measured.iter().map(|m| m.sample.clone()).collect();
    let calibration = fit(&samples, STANDARD_GRAVITY).unwrap().calibration;
    let compensated = free_motion_rms(FtSettings {
        calibration: Some(calibration),
        ..FtSettings::default()
    });
    let tared = free_motion_rms(FtSettings::default());
    eprintln!(
        "free motion, external wrench RMS: compensated {:.3} N, {:.4} N·m; tared only {:.3} N, {:.4} N·m",
        compensated.0, compensated.1, tared.0, tared.1
    );
    assert!(compensated.0 < 1.0, "{compensated:?}");
    assert!(compensated.1 < 0.15, "{compensated:?}");
    assert!(
        compensated.0 < tared.0 / 2.0 && compensated.1 < tared.1 / 2.0,
        "{compensated:?} vs {tared:?}"
    );
}

const FORCE_ZERO: &str = r#"
use std::tiago
use std::tasks
task press: force.measured {
    frame   wrist_ft
    axes    world.z
    source  [0] N
    gains   D 80, K 300
}
task rest: posture_damping
priority press > rest
run { rate 500 Hz, duration 4 s }
"#;

/// How far the hand moved over a logged run: the first and last rows' physical `ee` position.
fn moved(csv: &std::path::Path) -> f64 {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let cols: Vec<usize> = ["ee.physical.x", "ee.physical.y", "ee.physical.z"]
        .iter()
        .map(|c| header.iter().position(|h| h == c).unwrap())
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            cols.iter().map(|&c| v[c].parse().unwrap()).collect()
        })
        .collect();
    let (a, b) = (&rows[0], &rows[rows.len() - 1]);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn a_zero_force_reference_in_free_space_does_nothing() {
    let d = dir("force");
    let spec = d.join("press.task");
    std::fs::write(&spec, FORCE_ZERO).unwrap();
    let taskc = env!("CARGO_BIN_EXE_taskc");
    let cal = d.join("hand.ftcal.json");
    let out = Command::new(taskc)
        .args(["calibrate", "-o"])
        .arg(&cal)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (name, extra) in [
        (
            "calibrated",
            vec!["--calibration".to_string(), cal.display().to_string()],
        ),
        ("tared", vec![]),
    ] {
        let log = d.join(format!("{name}.csv"));
        let out = Command::new(taskc)
            .arg("run")
            .arg(&spec)
            .args(["--scene", "empty", "--log"])
            .arg(&log)
            .args(&extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let m = moved(&log);
        eprintln!(
            "force.measured, zero reference, free space, 4 s ({name}): the hand moved {:.1} mm",
            m * 1e3
        );
        assert!(m < 0.02, "{name}: moved {m} m");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_sensor_model_file_is_read_and_a_bad_one_is_an_error_naming_it() {
    let d = dir("sensor");
    let spec = d.join("press.task");
    std::fs::write(&spec, FORCE_ZERO).unwrap();
    let run = |sensor: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_taskc"))
            .arg("run")
            .arg(&spec)
            .args(["--scene", "empty", "--duration", "0.2s", "--ft-sensor"])
            .arg(sensor)
            .output()
            .unwrap()
    };
    let good = d.join("noisy.json");
    std::fs::write(
        &good,
        r#"{ "noise_sigma": [0.5, 0.5, 0.5, 0.01, 0.01, 0.01], "offset": [0, 0, 1, 0, 0, 0],
             "drift_rate": [0, 0, 0, 0, 0, 0], "drift_bound": [0, 0, 0, 0, 0, 0], "range": null }"#,
    )
    .unwrap();
    let out = run(&good);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (name, text, says) in [
        (
            "short.json",
            r#"{ "noise_sigma": [1] }"#,
            "expected an array of length 6",
        ),
        (
            "negative.json",
            r#"{ "noise_sigma": [-0.5, 0, 0, 0, 0, 0], "offset": [0, 0, 0, 0, 0, 0],
                 "drift_rate": [0, 0, 0, 0, 0, 0], "drift_bound": [0, 0, 0, 0, 0, 0], "range": null }"#,
            "must be zero (none) or positive",
        ),
        (
            "typo.json",
            r#"{ "noise": [0, 0, 0, 0, 0, 0] }"#,
            "unknown field",
        ),
    ] {
        let bad = d.join(name);
        std::fs::write(&bad, text).unwrap();
        let out = run(&bad);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name} was accepted");
        assert!(err.contains(name) && err.contains(says), "{name}: {err}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}
