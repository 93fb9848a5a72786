//! The wrist F/T sensor's options of `taskc run`, `taskc repl` and `taskc teach`: how the
//! simulated sensor is read ([`taskc_runtime::ft::FtSettings`], the signal path of Alg. 4–5).

use std::path::PathBuf;

use clap::Args;
use taskc_runtime::ft::{
    CalibrationFile, DEFAULT_CUTOFF_HZ, FilterSettings, FtSettings, SensorModelSettings,
};

/// The sensor model: `mini45`, `ideal`, or a JSON file of `SensorModelSettings`.
#[derive(Debug, Clone, PartialEq)]
pub enum SensorKind {
    /// An ATI Mini45-like wrist sensor: noise, bounded drift, saturation (runtime::ft::sensor).
    Mini45,
    /// MuJoCo's wrench exactly.
    Ideal,
    /// The settings of a JSON file.
    File(PathBuf),
}

fn parse_sensor(text: &str) -> Result<SensorKind, String> {
    Ok(match text {
        "mini45" => SensorKind::Mini45,
        "ideal" => SensorKind::Ideal,
        path => SensorKind::File(PathBuf::from(path)),
    })
}

/// The settings of a sensor-model file, checked.
fn sensor_file(path: &std::path::Path) -> Result<SensorModelSettings, String> {
    let shown = path.display();
    let text = taskc_runtime::files::read_text(path, 1 << 20, "the sensor model")
        .map_err(|e| format!("--ft-sensor: {shown}: {e}"))?;
    let settings: SensorModelSettings = serde_json::from_str(&text).map_err(|e| {
        format!(
            "--ft-sensor: {shown}: {e}; a sensor model is a JSON object with noise_sigma, offset, drift_rate, drift_bound (six numbers each, Fx Fy Fz Tx Ty Tz in N and N·m) and range (six numbers, or null)"
        )
    })?;
    settings
        .validate()
        .map_err(|e| format!("--ft-sensor: {shown}: {e}"))?;
    Ok(settings)
}

/// Options of the wrist F/T sensor (simulated robots only; the kinematic robot has none).
#[derive(Debug, Clone, Args)]
pub struct FtArgs {
    /// The F/T calibration (`taskc calibrate -o FILE`): gravity and motion compensation of the
    /// wrist wrench with its mass, centre of mass and offsets. Without it the wrench is tared at
    /// the first tick.
    #[arg(long, value_name = "FILE.ftcal.json")]
    pub calibration: Option<PathBuf>,

    /// The sensor model the simulated wrench is read through: `mini45` (an ATI Mini45's noise,
    /// drift and ranges), `ideal` (MuJoCo's wrench as it is), or a JSON file with noise_sigma,
    /// offset, drift_rate, drift_bound and range (six numbers each, Fx Fy Fz Tx Ty Tz, N and N·m;
    /// range null for none).
    #[arg(long, default_value = "mini45", value_name = "mini45|ideal|FILE.json", value_parser = parse_sensor)]
    pub ft_sensor: SensorKind,

    /// The seed of the sensor model's noise and drift.
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub ft_seed: u64,

    /// The cutoff of the 5th-order Butterworth low-pass on the wrench, q and q̇ (Alg. 5), in Hz,
    /// or `off`; by default 100 Hz, or a quarter of the control rate when that is lower.
    #[arg(long, default_value = "auto", value_name = "HZ|off", value_parser = parse_cutoff)]
    pub ft_cutoff: Cutoff,
}

/// `--ft-cutoff`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cutoff {
    /// 100 Hz, or a quarter of the control rate.
    Auto,
    /// A cutoff, Hz.
    Hz(f64),
    /// No low-pass.
    Off,
}

fn parse_cutoff(text: &str) -> Result<Cutoff, String> {
    match text {
        "off" => return Ok(Cutoff::Off),
        "auto" => return Ok(Cutoff::Auto),
        _ => {}
    }
    match text.trim_end_matches("Hz").trim().parse::<f64>() {
        Ok(hz) if hz > 0.0 && hz.is_finite() => Ok(Cutoff::Hz(hz)),
        _ => Err(format!(
            "`{text}` is not a cutoff: a positive number of Hz below half the control rate (e.g. {DEFAULT_CUTOFF_HZ}), or `off`"
        )),
    }
}

impl FtArgs {
    /// The signal path these options ask for; the calibration file is read here. An error
    /// names the file and what is wrong with it.
    pub fn settings(&self) -> Result<FtSettings, String> {
        let mut settings = FtSettings {
            sensor: match &self.ft_sensor {
                SensorKind::Mini45 => SensorModelSettings::mini45(),
                SensorKind::Ideal => SensorModelSettings::ideal(),
                SensorKind::File(path) => sensor_file(path)?,
            },
            seed: self.ft_seed,
            filter: match self.ft_cutoff {
                Cutoff::Auto => Some(FilterSettings::default()),
                Cutoff::Hz(cutoff_hz) => Some(FilterSettings {
                    cutoff_hz: Some(cutoff_hz),
                    ..FilterSettings::default()
                }),
                Cutoff::Off => None,
            },
            calibration: None,
        };
        if let Some(path) = &self.calibration {
            let file = CalibrationFile::load(path).map_err(|e| format!("--calibration: {e}"))?;
            settings = settings.with_calibration_file(&file);
        }
        Ok(settings)
    }
}
