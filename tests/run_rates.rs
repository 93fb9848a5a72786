//! `taskc run` at control rates other than 500 Hz. The physics follows the rate
//! (`taskc_sims::rate`): a tick takes k = ⌈Δt / 2 ms⌉ MuJoCo steps of Δt / k, 2 ms exactly when
//! it divides Δt. This holds on the bundled model, on Menagerie's (when TASKC_MENAGERIE is set;
//! with TASKC_REQUIRE_MENAGERIE=1 its absence fails), and on the kinematic robot, which takes
//! one step of Δt and runs every rate the language allows (1 Hz to 100 kHz). A rate the simulator cannot follow is a
//! `task::run::rate` diagnostic at the `rate` line.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The rates, with the substeps and the physics step each takes on a simulated robot.
const RATES: [(f64, usize, f64); 5] = [
    (1000.0, 1, 0.001),
    (500.0, 1, 0.002),
    (300.0, 2, 1.0 / 600.0),
    (250.0, 2, 0.002),
    (100.0, 5, 0.002),
];

/// How long each run lasts, s.
const DURATION: f64 = 1.5;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskc-run-rates-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A reach of 14 cm from home to a fixed point, critically damped (ω = 20/s) under a 0.5 m/s
/// bound: after 0.3 s the virtual robot is still 5 mm away, after 0.5 s 0.2 mm, after 1.5 s
/// 1e-11 m.
fn reach(rate_hz: f64) -> String {
    format!(
        "use std::tiago
use std::tasks

task reach: cartesian.position {{
    axes    world.xyz
    source  [0.25, 0.1, 0.85] m
    gains   D 40, K 400
    bound   velocity -0.5 m/s .. 0.5 m/s
}}

task rest: posture_damping

priority reach > rest

run {{
    rate      {rate_hz} Hz
    duration  {DURATION} s
}}
"
    )
}

/// The same reach with gains slow enough for a discrete loop at 0.5 Hz (D·Δt = 0.4,
/// K·Δt² = 0.2), for the rates at and past the limits.
fn slow_reach(rate_hz: f64) -> String {
    format!(
        "use std::tiago
use std::tasks

task reach: cartesian.position {{
    axes    world.xyz
    source  [0.25, 0.1, 0.85] m
    gains   D 0.2, K 0.05
}}

task rest: posture_damping {{
    gains   D 0.2
}}

priority reach > rest

run {{
    rate      {rate_hz} Hz
    duration  4 s
}}
"
    )
}

/// Runs `taskc run SPEC --model MODEL --scene empty --summary json`.
fn taskc_run(spec: &Path, model: &str, extra: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_taskc"));
    cmd.arg("run")
        .arg(spec)
        .args(["--model", model, "--scene", "empty", "--summary", "json"])
        .args(extra)
        .current_dir(root());
    if model != "menagerie" {
        cmd.env_remove("TASKC_MENAGERIE");
    }
    cmd.output().expect("taskc runs")
}

/// One run's summary, after checking it ran.
fn summary(dir: &Path, model: &str, rate_hz: f64) -> serde_json::Value {
    let spec = dir.join(format!("reach_{rate_hz}.task"));
    std::fs::write(&spec, reach(rate_hz)).unwrap();
    let out = taskc_run(&spec, model, &[]);
    assert!(
        out.status.success(),
        "{model}, {rate_hz} Hz: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn f(s: &serde_json::Value, key: &str) -> f64 {
    s[key]
        .as_f64()
        .unwrap_or_else(|| panic!("no number `{key}` in {s}"))
}

/// The reach's errors, m: final virtual, final physical, and how far the physical robot's RMS
/// error exceeds the virtual one's (it trails the virtual robot through the servos).
fn errors(s: &serde_json::Value) -> (f64, f64, f64) {
    let g = &s["tasks"][0]["tracking"][0];
    assert_eq!(g["unit"], "m");
    let at = |key: &str| g[key].as_f64().unwrap();
    (
        at("final_virtual"),
        at("final_physical"),
        at("rms_physical") - at("rms_virtual"),
    )
}

/// Every rate of [`RATES`] on `model`: the ticks, substeps and physics step it takes; the
/// physics clock keeps the controller's; the reach converges, virtually to 0.1 mm and physically
/// to the servos' sag, and the physical robot trails the virtual one as at 500 Hz.
fn every_rate_runs_on(model: &str) {
    let dir = temp(model);
    let runs: Vec<serde_json::Value> = RATES
        .iter()
        .map(|(rate, ..)| summary(&dir, model, *rate))
        .collect();
    let (_, sag_500, lag_500) = errors(&runs[1]);
    for ((rate, substeps, step), s) in RATES.into_iter().zip(&runs) {
        let ticks = (rate * DURATION).round() as u64;
        assert_eq!(s["ticks"], ticks, "{model}, {rate} Hz");
        assert_eq!(s["substeps"], substeps, "{model}, {rate} Hz");
        let timestep = f(s, "physics_timestep_s");
        if step == 0.002 {
            // Bit for bit the 2 ms of every existing run.
            assert_eq!(timestep.to_bits(), step.to_bits(), "{model}, {rate} Hz");
        } else {
            assert!(
                (timestep - step).abs() < 1e-15,
                "{model}, {rate} Hz: {timestep}"
            );
        }
        assert_eq!(
            s["physics_steps"],
            ticks * substeps as u64,
            "{model}, {rate} Hz"
        );
        let physics_time = f(s, "physics_time_s");
        assert!(
            (physics_time - DURATION).abs() < 1e-9,
            "{model}, {rate} Hz: the physics ran {physics_time} s of {DURATION} s"
        );
        let (virtual_error, physical_error, lag) = errors(s);
        // 1e-11 m at every rate; 5 mm if the controller's clock ran at a fifth of the time.
        assert!(
            virtual_error < 1e-4,
            "{model}, {rate} Hz: final virtual error {virtual_error} m"
        );
        // The servos sag 6.375 mm under gravity at the goal, at every rate alike to 2e-7 m.
        assert!(
            physical_error < 0.01 && (physical_error - sag_500).abs() < 1e-5,
            "{model}, {rate} Hz: final physical error {physical_error} m, {sag_500} m at 500 Hz"
        );
        // The lag is 3.7 mm at 500 Hz, 2.95 to 3.9 mm at the other rates; one physics step
        // per tick at 300 Hz (the physics at half speed) makes it 9.5 mm.
        assert!(
            (lag - lag_500).abs() < 1.5e-3,
            "{model}, {rate} Hz: the physical RMS error exceeds the virtual by {lag} m, by \
             {lag_500} m at 500 Hz"
        );
        assert_eq!(s["qp_fallbacks"], 0, "{model}, {rate} Hz");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_rate_runs_on_the_bundled_model() {
    every_rate_runs_on("bundled");
}

#[test]
fn every_rate_runs_on_menageries_model() {
    if std::env::var_os("TASKC_MENAGERIE").is_none() {
        assert_ne!(
            std::env::var("TASKC_REQUIRE_MENAGERIE").as_deref(),
            Ok("1"),
            "TASKC_REQUIRE_MENAGERIE=1 but TASKC_MENAGERIE is not set"
        );
        eprintln!("skipped: TASKC_MENAGERIE is not set");
        return;
    }
    every_rate_runs_on("menagerie");
}

#[test]
fn the_kinematic_robot_runs_every_rate_the_language_allows() {
    let dir = temp("kinematic");
    // The language's limits (1 Hz, 100 kHz), faster than any simulated rate, and in between.
    for (rate, duration) in [
        (1.0, "4s"),
        (300.0, "1s"),
        (1000.0, "1s"),
        (20_000.0, "0.1s"),
        (100_000.0, "0.01s"),
    ] {
        let spec = dir.join(format!("reach_{rate}.task"));
        std::fs::write(&spec, slow_reach(rate)).unwrap();
        let out = taskc_run(&spec, "kinematic", &["--duration", duration]);
        assert!(
            out.status.success(),
            "{rate} Hz: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let seconds: f64 = duration.trim_end_matches('s').parse().unwrap();
        let ticks = (rate * seconds).round() as u64;
        assert_eq!(s["ticks"], ticks, "{rate} Hz");
        assert_eq!(s["substeps"], 1, "{rate} Hz");
        assert_eq!(s["physics_steps"], ticks, "{rate} Hz");
        assert!(
            (f(&s, "physics_timestep_s") - 1.0 / rate).abs() < 1e-15,
            "{rate} Hz"
        );
        assert!(
            (f(&s, "physics_time_s") - seconds).abs() < 1e-9,
            "{rate} Hz"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_rate_the_simulator_cannot_follow_is_an_error_at_the_rate_line() {
    let dir = temp("limits");
    // Below 1 Hz the language refuses the rate itself, at the value.
    let spec = dir.join("reach_0.5.task");
    std::fs::write(&spec, slow_reach(0.5)).unwrap();
    let out = taskc_run(&spec, "bundled", &[]);
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("error[task::ir::out_of_range]"), "{e}");
    assert!(e.contains("between 1 Hz and 100000 Hz"), "{e}");
    // Above 10 kHz (the language allows up to 100 kHz) the simulator cannot follow.
    {
        let (rate, why, label) = (20_000.0, "too fast", "too fast to simulate");
        let spec = dir.join(format!("reach_{rate}.task"));
        std::fs::write(&spec, slow_reach(rate)).unwrap();
        let out = taskc_run(&spec, "bundled", &[]);
        assert_eq!(out.status.code(), Some(1), "{rate} Hz");
        assert!(out.stdout.is_empty(), "{rate} Hz: nothing ran");
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains("error[task::run::rate]"), "{e}");
        assert!(e.contains(why) && e.contains(label), "{e}");
        // The `rate` setting, from its keyword to its unit, is what is labelled.
        let text = slow_reach(rate);
        let line = 1 + text.lines().position(|l| l.contains("rate ")).unwrap();
        assert!(e.contains(&format!("reach_{rate}.task:{line}:5")), "{e}");
        let underline = "^".repeat(format!("rate      {rate} Hz").len());
        assert!(e.contains(&underline), "{e}");
        assert!(e.contains("1 Hz and 10000 Hz"), "{e}");
    }
    // The limits themselves run.
    for rate in [1.0, 10_000.0] {
        let spec = dir.join(format!("reach_{rate}.task"));
        std::fs::write(&spec, slow_reach(rate)).unwrap();
        let out = taskc_run(&spec, "bundled", &["--duration", "2s", "--settle", "0s"]);
        assert!(
            out.status.success(),
            "{rate} Hz: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let substeps = if rate == 1.0 { 500 } else { 1 };
        assert_eq!(s["substeps"], substeps, "{rate} Hz");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
