//! `taskc sim`: load the model, hold the home posture, print a summary.

use clap::Args;
use serde::Serialize;
use taskc_runtime::hold_posture;
use taskc_sims::{ModelSource, Scene, Simulation};
use taskc_stdlib::tiago;

use crate::SummaryFormat;
use crate::run::parse_scene;

/// Arguments of `taskc sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// Robot model: `bundled` (taskc's own TIAGo), `menagerie` (MuJoCo Menagerie's pal_tiago,
    /// found through TASKC_MENAGERIE), or the path of an MJCF (.xml) or URDF (.urdf) file.
    #[arg(
        long,
        default_value = "bundled",
        value_name = "bundled|menagerie|PATH",
        value_parser = parse_sim_model
    )]
    model: String,

    /// Objects around the robot: grasp (cube A), stack (A on B), rectangle (A-D), table (the
    /// table alone), empty (floor only).
    #[arg(long, default_value = "grasp", value_parser = parse_scene)]
    scene: Scene,

    /// Simulated time, e.g. `10s`, `500ms`, or a number of seconds.
    #[arg(long, default_value = "10s", value_parser = parse_duration)]
    duration: f64,

    /// Print the summary as one line of text or as one JSON object.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Text)]
    summary: SummaryFormat,
}

/// What `taskc sim` reports.
#[derive(Debug, Serialize)]
struct SimSummary {
    model: String,
    scene: &'static str,
    steps: u64,
    timestep_s: f64,
    sim_time_s: f64,
    wall_time_s: f64,
    real_time_factor: f64,
    max_joint_drift: f64,
    max_drift_joint: String,
    final_joint_drift: Vec<f64>,
    joints: Vec<&'static str>,
}

/// Runs `taskc sim`.
pub fn run(args: &SimArgs) -> Result<(), String> {
    let source = ModelSource::parse(&args.model);
    let mut sim = Simulation::load(&source, args.scene).map_err(|e| e.to_string())?;
    let dt = taskc_runtime::PhysicalRobot::timestep(&sim);
    let report = hold_posture(&mut sim, &tiago::HOME, args.duration).map_err(|e| e.to_string())?;
    let summary = SimSummary {
        model: source.to_string(),
        scene: args.scene.name(),
        steps: report.steps,
        timestep_s: dt,
        sim_time_s: report.sim_time,
        wall_time_s: report.wall_time,
        real_time_factor: report.real_time_factor(),
        max_joint_drift: report.max_drift,
        max_drift_joint: report.max_drift_joint.clone(),
        final_joint_drift: report.final_drift.clone(),
        joints: tiago::JOINTS.to_vec(),
    };
    match args.summary {
        SummaryFormat::Json => {
            let text = serde_json::to_string(&summary).map_err(|e| e.to_string())?;
            outln!("{text}");
        }
        SummaryFormat::Text => outln!(
            "taskc sim: model {}, scene {}, {} steps of {} ms, {:.3} s simulated in {:.3} s wall \
             ({:.1}x real time), max joint drift {:.2e} ({})",
            summary.model,
            summary.scene,
            summary.steps,
            summary.timestep_s * 1e3,
            summary.sim_time_s,
            summary.wall_time_s,
            summary.real_time_factor,
            summary.max_joint_drift,
            summary.max_drift_joint,
        ),
    }
    Ok(())
}

/// `kinematic` is `taskc run`'s robot without physics; `sim` exists to exercise the simulator.
fn parse_sim_model(text: &str) -> Result<String, String> {
    if text == "kinematic" {
        return Err(
            "`taskc sim` needs a simulated model (bundled, menagerie or an MJCF/URDF file); \
             `kinematic` has no physics and is only for `taskc run`"
                .to_string(),
        );
    }
    Ok(text.to_string())
}

/// `10s`, `2.5 s`, `500ms`, `1min` or a bare number of seconds.
pub fn parse_duration(text: &str) -> Result<f64, String> {
    let seconds = parse_seconds(text)?;
    if !(seconds.is_finite() && seconds >= 0.0) {
        return Err(format!(
            "duration `{}` must be a non-negative, finite time",
            text.trim()
        ));
    }
    Ok(seconds)
}

/// The longest `--settle` of `taskc run`: the servos settle within a second, and a longer
/// settle only delays the run.
pub const MAX_SETTLE_S: f64 = 60.0;

/// `--settle` of `taskc run`: a duration from 0 to [`MAX_SETTLE_S`].
pub fn parse_settle(text: &str) -> Result<f64, String> {
    let seconds = parse_duration(text)?;
    if seconds > MAX_SETTLE_S {
        return Err(format!(
            "settle `{}` is longer than {MAX_SETTLE_S} s; the servos settle within a second",
            text.trim()
        ));
    }
    Ok(seconds)
}

/// `--physics-step` of `taskc run`: 0.1–2 ms.
pub fn parse_physics_step(text: &str) -> Result<f64, String> {
    let seconds = parse_seconds(text)?;
    if !(taskc_sims::rate::MIN_PHYSICS_STEP..=taskc_sims::tiago::TIMESTEP).contains(&seconds) {
        return Err(format!(
            "physics step `{}` must be 0.1–2 ms (MuJoCo's default 2 ms is the longest), e.g. 0.25ms",
            text.trim()
        ));
    }
    Ok(seconds)
}

/// A duration that must be positive, as `run { duration … }` must: `--duration` of `taskc run`.
pub fn parse_positive_duration(text: &str) -> Result<f64, String> {
    let seconds = parse_seconds(text)?;
    let max = taskc_lang::limits::MAX_TIME_S;
    if !(seconds > 0.0 && seconds <= max) {
        return Err(format!(
            "duration `{}` must be a positive time of at most {max:e} s, as `run {{ duration … }}` \
             (0 runs no tick), e.g. 10s or 500ms",
            text.trim()
        ));
    }
    Ok(seconds)
}

/// The number of seconds `text` says, unchecked.
fn parse_seconds(text: &str) -> Result<f64, String> {
    let text = text.trim();
    // The unit is the trailing letters, so that an exponent (`1e3s`) stays with the number.
    let split = text
        .trim_end_matches(|c: char| c.is_ascii_alphabetic())
        .len();
    let (number, unit) = text.split_at(split);
    let value: f64 = number
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a duration; write e.g. 10s or 500ms"))?;
    let scale = match unit.trim() {
        "" | "s" => 1.0,
        "ms" => 1e-3,
        "min" => 60.0,
        other => return Err(format!("unknown time unit `{other}`; use s, ms or min")),
    };
    Ok(value * scale)
}

#[cfg(test)]
mod tests {
    use super::{parse_duration, parse_positive_duration};

    #[test]
    fn durations_with_and_without_units() {
        assert_eq!(parse_duration("10s").unwrap(), 10.0);
        assert_eq!(parse_duration("2.5 s").unwrap(), 2.5);
        assert_eq!(parse_duration("500ms").unwrap(), 0.5);
        assert_eq!(parse_duration("3").unwrap(), 3.0);
        assert_eq!(parse_duration("1min").unwrap(), 60.0);
        assert_eq!(parse_duration("1e3s").unwrap(), 1000.0);
        assert_eq!(parse_duration("2.5e-1 s").unwrap(), 0.25);
        assert_eq!(parse_duration("1e2").unwrap(), 100.0);
        assert!(super::parse_settle("61s").is_err());
        assert_eq!(super::parse_settle("0.5s").unwrap(), 0.5);
        assert!(
            parse_duration("ten")
                .unwrap_err()
                .contains("not a duration")
        );
        assert!(
            parse_duration("3h")
                .unwrap_err()
                .contains("unknown time unit `h`")
        );
        assert!(parse_duration("-1s").is_err());
        assert_eq!(parse_duration("0s").unwrap(), 0.0);
        assert!(
            parse_positive_duration("0s")
                .unwrap_err()
                .contains("positive")
        );
        assert!(parse_positive_duration("NaN").is_err());
        assert!(
            parse_positive_duration("-1s")
                .unwrap_err()
                .contains("positive")
        );
        assert_eq!(parse_positive_duration("2s").unwrap(), 2.0);
        // The language's longest duration, 1e9 s, holds for --duration too.
        assert_eq!(parse_positive_duration("1000000000s").unwrap(), 1e9);
        assert!(
            parse_positive_duration("1000000001s")
                .unwrap_err()
                .contains("at most 1e9 s")
        );
    }
}
