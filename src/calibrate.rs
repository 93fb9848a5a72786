//! `taskc calibrate`: calibrate the wrist F/T sensor of the simulated TIAGo (thesis Sec. 3.2.1)
//! and write the calibration file; print the estimate, the fit's residual and, since this is a
//! simulation, the model's own payload beyond the sensor with the estimate's error.

use std::path::PathBuf;

use clap::Args;
use nalgebra::Vector3;
use taskc_runtime::ft::{
    CalibrationFile, STANDARD_GRAVITY, SensorModelSettings, StaticSample, fit_robust,
};
use taskc_runtime::wrench::SENSOR_FRAME;
use taskc_sims::calibrate::{CalibrationSettings, collect, payload_bodies, true_payload};
use taskc_sims::{ModelSource, Scene, Simulation};

use crate::files;

/// Arguments of `taskc calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// Robot model: `bundled` (taskc's own TIAGo), `menagerie` (MuJoCo Menagerie's pal_tiago,
    /// found through TASKC_MENAGERIE), or the path of an MJCF (.xml) or URDF (.urdf) file.
    #[arg(long, default_value = "bundled", value_name = "bundled|menagerie|PATH")]
    model: String,

    /// The number of static wrist poses (at least 3; their gravity directions in the sensor
    /// frame are spread over the sphere).
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u16).range(3..=200))]
    poses: u16,

    /// The seed of the simulated sensor's noise and drift.
    #[arg(long, default_value_t = 0)]
    seed: u64,

    /// Read MuJoCo's sensor as it is, without the ATI Mini45's noise, drift and saturation.
    #[arg(long)]
    ideal_sensor: bool,

    /// The calibration file to write (`*.ftcal.json`, written atomically). An existing file is
    /// replaced only with --force; never the model file.
    #[arg(short, long, value_name = "FILE.ftcal.json")]
    output: PathBuf,

    /// Replace an existing --output (a symbolic link too: the link itself is replaced).
    #[arg(long)]
    force: bool,
}

/// Runs `taskc calibrate`.
pub fn run(args: &CalibrateArgs) -> Result<(), String> {
    let source = ModelSource::parse(&args.model);
    let inputs: Vec<PathBuf> = match &source {
        ModelSource::File(path) => vec![path.clone()],
        _ => Vec::new(),
    };
    files::check_output(&args.output, &inputs, args.force, "the calibration file")?;
    if !args.force && std::fs::symlink_metadata(&args.output).is_ok() {
        return Err(format!(
            "{}: refusing to overwrite an existing file; give another path, or --force to replace it",
            args.output.display()
        ));
    }
    let mut sim = Simulation::load(&source, Scene::Empty).map_err(|e| e.to_string())?;
    let sensor = if args.ideal_sensor {
        SensorModelSettings::ideal()
    } else {
        SensorModelSettings::mini45()
    };
    let settings = CalibrationSettings {
        poses: usize::from(args.poses),
        seed: args.seed,
        sensor,
        ..CalibrationSettings::default()
    };
    let (measured, _) = collect(&mut sim, &settings).map_err(|e| e.to_string())?;
    let samples: Vec<StaticSample> = measured.iter().map(|m| m.sample.clone()).collect();
    let (fitted, dropped) = fit_robust(&samples, STANDARD_GRAVITY).map_err(|e| e.to_string())?;
    let payload = true_payload(&sim);

    let mut file = CalibrationFile::from_fit(&fitted, SENSOR_FRAME);
    let sensor_name = if args.ideal_sensor {
        "ideal sensor".to_string()
    } else {
        format!("ATI Mini45 model, seed {}", args.seed)
    };
    file.source = Some(format!(
        "taskc calibrate: model {source}, {} static poses, {sensor_name}",
        fitted.poses
    ));
    file.save(&args.output).map_err(|e| e.to_string())?;

    let cal = &fitted.calibration;
    let mm = |v: [f64; 3]| {
        format!(
            "({:.2}, {:.2}, {:.2}) mm",
            v[0] * 1e3,
            v[1] * 1e3,
            v[2] * 1e3
        )
    };
    let com_error = (Vector3::from(cal.com_sensor_m) - Vector3::from(payload.com_sensor_m)).norm();
    outln!(
        "taskc calibrate: model {source}, {} poses fitted of {}, {sensor_name}",
        fitted.poses,
        measured.len()
    );
    for &(i, residual) in &dropped {
        let q = measured.get(i).map(|m| m.q).unwrap_or_default();
        outln!(
            "  dropped pose {} (arm_5..7 at {:.2}, {:.2}, {:.2} rad): its force is {residual:.2} N \
             off the fit of the others (a contact?)",
            i + 1,
            q[5],
            q[6],
            q[7]
        );
    }
    outln!("  mass             {:.4} kg", cal.mass_kg);
    outln!(
        "  centre of mass   {} in {SENSOR_FRAME}",
        mm(cal.com_sensor_m)
    );
    outln!(
        "  force offset     ({:.3}, {:.3}, {:.3}) N",
        cal.force_offset_n[0],
        cal.force_offset_n[1],
        cal.force_offset_n[2]
    );
    outln!(
        "  torque offset    ({:.4}, {:.4}, {:.4}) N·m",
        cal.torque_offset_nm[0],
        cal.torque_offset_nm[1],
        cal.torque_offset_nm[2]
    );
    outln!(
        "  residual RMS     {:.3} N, {:.4} N·m (condition number {:.2})",
        fitted.residual_rms_force_n,
        fitted.residual_rms_torque_nm,
        fitted.condition_number
    );
    outln!(
        "  model's payload  {:.4} kg at {} ({} bodies beyond the sensor: {})",
        payload.mass_kg,
        mm(payload.com_sensor_m),
        payload.bodies,
        payload_bodies(&sim).join(", ")
    );
    let mass_error = if payload.mass_kg > 0.0 {
        format!(
            "{:+.2} %",
            (cal.mass_kg - payload.mass_kg) / payload.mass_kg * 100.0
        )
    } else {
        format!("{:+.4} kg", cal.mass_kg - payload.mass_kg)
    };
    outln!(
        "  error            mass {mass_error}, centre of mass {:.2} mm",
        com_error * 1e3
    );
    outln!("  wrote {}", args.output.display());
    Ok(())
}
