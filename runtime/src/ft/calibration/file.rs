//! The calibration file: `{"format": "taskc-ft-calibration", "version": 1, ...}`, read with
//! an error for every way it can be wrong, written atomically.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::Fit;
use crate::ft::compensation::{Calibration, CompensationError};

/// The `format` of a calibration file.
pub const FORMAT: &str = "taskc-ft-calibration";
/// The version this taskc writes and reads.
pub const VERSION: u64 = 1;
/// The largest calibration file read, bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// How a fit went, as the file records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitRecord {
    /// The number of poses.
    pub poses: usize,
    /// RMS force residual, N.
    pub residual_rms_force_n: f64,
    /// RMS torque residual, N·m.
    pub residual_rms_torque_nm: f64,
    /// Condition number of the scaled least squares.
    pub condition_number: f64,
}

/// The calibration file: `{"format": "taskc-ft-calibration", "version": 1, ...}`, units in the
/// key names, the reading's sign as in [`crate::ft::compensation`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u64,
    /// The sensor's frame (`wrist_ft`).
    pub sensor_frame: String,
    /// m, kg.
    pub mass_kg: f64,
    /// p_CoM^s, m.
    pub com_sensor_m: [f64; 3],
    /// g in the world, m/s².
    pub gravity_m_s2: [f64; 3],
    /// F_offset^s, N.
    pub force_offset_n: [f64; 3],
    /// T_offset^s, N·m.
    pub torque_offset_nm: [f64; 3],
    /// How the fit went, when the file comes from one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit: Option<FitRecord>,
    /// Where the calibration comes from, in words (free text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

/// Why a calibration file could not be read or written. Every message starts with the path.
#[derive(Debug, Error)]
pub enum CalibrationFileError {
    /// The file cannot be read.
    #[error("{}: cannot read the F/T calibration: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: io::Error,
    },
    /// The file cannot be written.
    #[error("{}: cannot write the F/T calibration: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: io::Error,
    },
    /// Not JSON, or not the fields of a calibration (missing field, wrong type, a number out
    /// of range).
    #[error("{}: {message}", path.display())]
    Content {
        /// The file.
        path: PathBuf,
        /// What the parser says, with line and column.
        message: String,
    },
    /// Not a taskc F/T calibration file.
    #[error(
        "{}: not a taskc F/T calibration file ({found}); `taskc calibrate -o FILE` writes one",
        path.display()
    )]
    Format {
        /// The file.
        path: PathBuf,
        /// What the `format` key holds.
        found: String,
    },
    /// A version this taskc does not read.
    #[error(
        "{}: F/T calibration version {found} is not supported: this taskc reads version {VERSION}",
        path.display()
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// The version found.
        found: String,
    },
    /// The values are not a calibration (non-finite, negative mass, zero gravity).
    #[error("{}: {problem}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
}

impl CalibrationFile {
    /// The file of `calibration` for the sensor `frame`.
    pub fn new(calibration: &Calibration, frame: &str) -> Self {
        CalibrationFile {
            format: FORMAT.to_string(),
            version: VERSION,
            sensor_frame: frame.to_string(),
            mass_kg: calibration.mass_kg,
            com_sensor_m: calibration.com_sensor_m,
            gravity_m_s2: calibration.gravity_m_s2,
            force_offset_n: calibration.force_offset_n,
            torque_offset_nm: calibration.torque_offset_nm,
            fit: None,
            source: None,
        }
    }

    /// The file of a fit, with its record.
    pub fn from_fit(fit: &Fit, frame: &str) -> Self {
        let mut file = CalibrationFile::new(&fit.calibration, frame);
        file.fit = Some(FitRecord {
            poses: fit.poses,
            residual_rms_force_n: fit.residual_rms_force_n,
            residual_rms_torque_nm: fit.residual_rms_torque_nm,
            condition_number: fit.condition_number,
        });
        file
    }

    /// The calibration the file holds.
    pub fn calibration(&self) -> Calibration {
        Calibration {
            mass_kg: self.mass_kg,
            com_sensor_m: self.com_sensor_m,
            gravity_m_s2: self.gravity_m_s2,
            force_offset_n: self.force_offset_n,
            torque_offset_nm: self.torque_offset_nm,
        }
    }

    /// Checks the values: those of [`Calibration::validate`], a gravity vector not zero, and
    /// finite fit figures.
    pub fn validate(&self) -> Result<(), String> {
        self.calibration()
            .validate()
            .map_err(|e: CompensationError| e.to_string())?;
        if Vector3::from(self.gravity_m_s2).norm() == 0.0 {
            return Err("the gravity vector is zero".to_string());
        }
        if let Some(fit) = &self.fit {
            let figures = [
                fit.residual_rms_force_n,
                fit.residual_rms_torque_nm,
                fit.condition_number,
            ];
            if figures.iter().any(|v| !v.is_finite()) {
                return Err("a figure of `fit` is not a finite number".to_string());
            }
        }
        Ok(())
    }

    /// Reads the text of the file at `path` (`path` is for messages).
    pub fn parse(path: &Path, text: &str) -> Result<Self, CalibrationFileError> {
        let content = |e: serde_json::Error| CalibrationFileError::Content {
            path: path.to_path_buf(),
            message: format!("line {}, column {}: {e}", e.line(), e.column()),
        };
        let value: serde_json::Value = serde_json::from_str(text).map_err(content)?;
        let format = value.get("format");
        if format.and_then(|f| f.as_str()) != Some(FORMAT) {
            return Err(CalibrationFileError::Format {
                path: path.to_path_buf(),
                found: match format {
                    Some(f) => format!("its `format` is {f}, not \"{FORMAT}\""),
                    None => "it has no `format` key".to_string(),
                },
            });
        }
        match value.get("version") {
            Some(v) if v.as_u64() == Some(VERSION) => {}
            found => {
                return Err(CalibrationFileError::Version {
                    path: path.to_path_buf(),
                    found: found.map_or_else(|| "(none given)".to_string(), |v| v.to_string()),
                });
            }
        }
        let file: CalibrationFile = serde_json::from_str(text).map_err(content)?;
        file.validate()
            .map_err(|problem| CalibrationFileError::Invalid {
                path: path.to_path_buf(),
                problem,
            })?;
        Ok(file)
    }

    /// Reads the file at `path` (a regular file of at most [`MAX_FILE_BYTES`]).
    pub fn load(path: &Path) -> Result<Self, CalibrationFileError> {
        let text = crate::files::read_text(path, MAX_FILE_BYTES, "an F/T calibration file")
            .map_err(|source| CalibrationFileError::Read {
                path: path.to_path_buf(),
                source,
            })?;
        CalibrationFile::parse(path, &text)
    }

    /// The file's text: pretty JSON and a final newline.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        let mut text = serde_json::to_string_pretty(self)?;
        text.push('\n');
        Ok(text)
    }

    /// Checks the values and writes the file to `path` atomically (a temporary file in the
    /// same directory, synced, renamed over `path`; on error `path` is left as it was). Callers
    /// writing a user's path check it first ([`crate::files::check_output`]).
    pub fn save(&self, path: &Path) -> Result<(), CalibrationFileError> {
        let write_error = |source| CalibrationFileError::Write {
            path: path.to_path_buf(),
            source,
        };
        self.validate()
            .map_err(|problem| CalibrationFileError::Invalid {
                path: path.to_path_buf(),
                problem,
            })?;
        let text = self
            .to_json()
            .map_err(|e| write_error(io::Error::other(e)))?;
        write_atomically(path, text.as_bytes()).map_err(write_error)
    }
}

/// Distinguishes the temporary files of one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` through a temporary file `.NAME.PID.N.tmp` renamed over it.
fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path names no file"))?
        .to_string_lossy()
        .into_owned();
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if let Ok(meta) = fs::symlink_metadata(path)
        && !meta.is_file()
        && !meta.file_type().is_symlink()
    {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "it is {}, which a calibration file cannot replace",
                crate::files::describe(&meta.file_type())
            ),
        ));
    }
    crate::files::remove_stale_temps(path);
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let temp_path = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
    let result = (|| {
        let mut temp = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp_path)?;
        temp.write_all(bytes)?;
        temp.sync_all()?;
        drop(temp);
        fs::rename(&temp_path, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temp_path);
    }
    result
}
