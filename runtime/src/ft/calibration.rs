//! The F/T calibration (thesis Sec. 3.2.1): the mass and centre of mass beyond the sensor and
//! the sensor's offsets, fitted by least squares to readings at static poses, and the versioned
//! JSON file that keeps them.
//!
//! # The fit
//!
//! At rest the wrist carries the hand's weight (the reading's sign as in
//! [`super::compensation`]): with u = Rᵀg, gravity in the sensor frame of pose i,
//!
//! ```text
//! F^s = −m·u + F_off                 (3 rows per pose)
//! T^s = p_CoM × F^s_true + T_off = u × (m·p_CoM) + T_off
//! ```
//!
//! is linear in the ten unknowns x = (m, m·p_CoM, F_off, T_off): A·x = b with, per pose, the
//! rows `[−u, 0, I, 0]` and `[0, [u]×, 0, I]`. The columns are scaled to unit length and the
//! system solved by SVD; p_CoM = (m·p_CoM)/m. The scaled matrix's condition number says whether the
//! poses excite every unknown: one gravity direction in the sensor frame leaves the mass and the
//! offsets inseparable, two leave the centre of mass along their difference unseen; three or
//! more distinct directions determine everything, the better the farther apart they are. A
//! condition number above [`MAX_CONDITION`] is an error that says which unknown is not seen and
//! which orientation to add.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::compensation::{Calibration, CompensationError};
use crate::robot::Wrench;

/// The fewest poses a fit takes (three distinct gravity directions).
pub const MIN_POSES: usize = 3;

/// The largest condition number of the column-scaled least-squares matrix that is accepted.
/// Poses spread over the sphere give below 10; a set that sees a direction only through a few
/// degrees of tilt exceeds 10³, where noise is amplified a thousandfold.
pub const MAX_CONDITION: f64 = 1e3;

/// Two gravity directions closer than this count as one, in messages (degrees).
const SAME_DIRECTION_DEG: f64 = 5.0;

/// One static pose: the sensor's rotation and its (averaged) reading.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticSample {
    /// R_s^w, the sensor frame's rotation in the world, row-major (as MuJoCo's `site_xmat`).
    pub rotation: [f64; 9],
    /// The reading, sensor frame (N, N·m).
    pub wrench: Wrench,
}

impl StaticSample {
    /// R_s^w as a matrix.
    pub fn rotation_matrix(&self) -> Matrix3<f64> {
        Matrix3::from_row_slice(&self.rotation)
    }
}

/// The result of [`fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The estimate.
    pub calibration: Calibration,
    /// The number of poses fitted.
    pub poses: usize,
    /// The RMS of the force residuals over every pose and axis, N.
    pub residual_rms_force_n: f64,
    /// The RMS of the torque residuals, N·m.
    pub residual_rms_torque_nm: f64,
    /// The condition number of the column-scaled least-squares matrix.
    pub condition_number: f64,
}

/// Why the poses do not give a calibration.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CalibrationError {
    /// Fewer than [`MIN_POSES`] poses.
    #[error(
        "{poses} pose(s) cannot calibrate the F/T sensor: give at least {MIN_POSES} static poses \
         with gravity along different sensor axes (e.g. the sensor's z, x and y axes turned down \
         in turn)"
    )]
    TooFewPoses {
        /// How many were given.
        poses: usize,
    },
    /// A pose holds NaN or infinity.
    #[error("pose {pose} holds a value that is not a finite number")]
    NotFinite {
        /// The pose, 0-based.
        pose: usize,
    },
    /// The gravity vector is zero or not finite.
    #[error("the gravity vector {0:?} m/s² must be finite and not zero")]
    Gravity([f64; 3]),
    /// The poses do not excite every unknown.
    #[error(
        "the {poses} poses see gravity along {directions} distinct sensor direction(s) \
         (condition number {condition:.3e} > {MAX_CONDITION:e}): {unseen}. Add at least {add} \
         pose(s) with gravity along other sensor axes, e.g. {suggestion}"
    )]
    Degenerate {
        /// How many poses.
        poses: usize,
        /// Their distinct gravity directions in the sensor frame (within 5°).
        directions: usize,
        /// The condition number.
        condition: f64,
        /// What the fit cannot tell apart.
        unseen: String,
        /// How many poses to add at least.
        add: usize,
        /// Which orientation to add.
        suggestion: String,
    },
    /// The fitted mass is negative: the readings have the opposite sign.
    #[error(
        "the fitted mass is {mass_kg:.4} kg, negative: the readings look like the hand's load on \
         the sensor; taskc expects the wrist's support of the hand (MuJoCo's force sensor: +m·|g| \
         up at rest): negate the readings"
    )]
    NegativeMass {
        /// The fitted mass.
        mass_kg: f64,
    },
}

/// Fits a [`Calibration`] to `samples` taken at rest under `gravity` (world, m/s²).
pub fn fit(samples: &[StaticSample], gravity: [f64; 3]) -> Result<Fit, CalibrationError> {
    let g = Vector3::from(gravity);
    if !(g.iter().all(|v| v.is_finite()) && g.norm() > 0.0) {
        return Err(CalibrationError::Gravity(gravity));
    }
    if samples.len() < MIN_POSES {
        return Err(CalibrationError::TooFewPoses {
            poses: samples.len(),
        });
    }
    let n = samples.len();
    let mut a = DMatrix::<f64>::zeros(6 * n, 10);
    let mut b = DVector::<f64>::zeros(6 * n);
    let mut directions = Vec::with_capacity(n);
    for (i, s) in samples.iter().enumerate() {
        let finite = s.rotation.iter().all(|v| v.is_finite())
            && s.wrench
                .force
                .iter()
                .chain(&s.wrench.torque)
                .all(|v| v.is_finite());
        if !finite {
            return Err(CalibrationError::NotFinite { pose: i });
        }
        let u = s.rotation_matrix().transpose() * g;
        directions.push(u.normalize());
        let skew = u.cross_matrix();
        for k in 0..3 {
            let (rf, rt) = (6 * i + k, 6 * i + 3 + k);
            a[(rf, 0)] = -u[k];
            a[(rf, 4 + k)] = 1.0;
            b[rf] = s.wrench.force[k];
            for j in 0..3 {
                a[(rt, 1 + j)] = skew[(k, j)];
            }
            a[(rt, 7 + k)] = 1.0;
            b[rt] = s.wrench.torque[k];
        }
    }
    let scale: Vec<f64> = (0..10)
        .map(|j| {
            let norm = a.column(j).norm();
            if norm > 0.0 { 1.0 / norm } else { 1.0 }
        })
        .collect();
    let mut scaled = a.clone();
    for (j, s) in scale.iter().enumerate() {
        scaled.column_mut(j).scale_mut(*s);
    }
    let svd = scaled.svd(true, true);
    let sv = &svd.singular_values;
    let (smax, smin) = (sv.max(), sv.min());
    let condition = if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    };
    if condition.is_nan() || condition > MAX_CONDITION {
        let weakest = sv.imin();
        let v: Vec<f64> = match &svd.v_t {
            Some(vt) => (0..10).map(|j| vt[(weakest, j)] * scale[j]).collect(),
            None => vec![0.0; 10],
        };
        return Err(degenerate(n, &directions, condition, &v));
    }
    let x_scaled = svd
        .solve(&b, 0.0)
        .map_err(|_| degenerate(n, &directions, condition, &[0.0; 10]))?;
    let x: Vec<f64> = (0..10).map(|j| x_scaled[j] * scale[j]).collect();
    let mass = x[0];
    if mass < 0.0 {
        return Err(CalibrationError::NegativeMass { mass_kg: mass });
    }
    let com = if mass > 0.0 {
        [x[1] / mass, x[2] / mass, x[3] / mass]
    } else {
        [0.0; 3]
    };
    let residual = &a * DVector::from_column_slice(&x) - &b;
    let (mut ssf, mut sst) = (0.0, 0.0);
    for i in 0..n {
        for k in 0..3 {
            ssf += residual[6 * i + k].powi(2);
            sst += residual[6 * i + 3 + k].powi(2);
        }
    }
    let rows = (3 * n) as f64;
    Ok(Fit {
        calibration: Calibration {
            mass_kg: mass,
            com_sensor_m: com,
            gravity_m_s2: gravity,
            force_offset_n: [x[4], x[5], x[6]],
            torque_offset_nm: [x[7], x[8], x[9]],
        },
        poses: n,
        residual_rms_force_n: (ssf / rows).sqrt(),
        residual_rms_torque_nm: (sst / rows).sqrt(),
        condition_number: condition,
    })
}

/// A pose whose force residual (against the fit of the others) exceeds this many times the
/// median pose's is an outlier for [`fit_robust`].
pub const OUTLIER_FACTOR: f64 = 3.0;

/// …and exceeds this, N (below it a pose is within what noise and drift explain).
pub const OUTLIER_FLOOR_N: f64 = 1.0;

/// The force residual ‖F_fit − F‖ of each pose, N.
pub fn pose_residuals(fit: &Fit, samples: &[StaticSample]) -> Vec<f64> {
    samples
        .iter()
        .map(|s| {
            let predicted = fit.calibration.static_reading(&s.rotation_matrix());
            (Vector3::from(predicted.force) - Vector3::from(s.wrench.force)).norm()
        })
        .collect()
}

/// [`fit`], then, while the worst pose's force residual against the fit of the other poses
/// is more than [`OUTLIER_FACTOR`] times
/// the median pose's and more than [`OUTLIER_FLOOR_N`], drops it and fits again (a pose where the hand
/// touches something — a cable, the robot's own arm — reads a force the model has no term
/// for). Drops at most a quarter of the poses and never below a well-conditioned set. Returns
/// the fit and the dropped poses (indices into `samples`, with their residual, N).
pub fn fit_robust(
    samples: &[StaticSample],
    gravity: [f64; 3],
) -> Result<(Fit, Vec<(usize, f64)>), CalibrationError> {
    let mut kept: Vec<usize> = (0..samples.len()).collect();
    let mut dropped = Vec::new();
    let subset = |kept: &[usize]| kept.iter().map(|&i| samples[i].clone()).collect::<Vec<_>>();
    let mut current = fit(samples, gravity)?;
    while dropped.len() < samples.len() / 4 {
        // Each pose against the fit of the others (leave one out): an outlier cannot pull the
        // fit it is judged by.
        let residuals: Vec<f64> = (0..kept.len())
            .map(|j| {
                let others: Vec<usize> = kept.iter().copied().filter(|&i| i != kept[j]).collect();
                match fit(&subset(&others), gravity) {
                    Ok(f) => pose_residuals(&f, std::slice::from_ref(&samples[kept[j]]))[0],
                    Err(_) => 0.0,
                }
            })
            .collect();
        let mut sorted = residuals.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        let Some((worst, &r)) = residuals
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
        else {
            break;
        };
        if r <= OUTLIER_FACTOR * median || r <= OUTLIER_FLOOR_N || r.is_nan() {
            break;
        }
        let mut next = kept.clone();
        next.remove(worst);
        let Ok(refit) = fit(&subset(&next), gravity) else {
            break;
        };
        dropped.push((kept[worst], r));
        kept = next;
        current = refit;
    }
    Ok((current, dropped))
}

/// The error for poses that leave the unknown combination `v` (unscaled) unseen.
fn degenerate(
    poses: usize,
    directions: &[Vector3<f64>],
    condition: f64,
    v: &[f64],
) -> CalibrationError {
    let cos_same = SAME_DIRECTION_DEG.to_radians().cos();
    let mut distinct: Vec<Vector3<f64>> = Vec::new();
    for d in directions {
        if !distinct.iter().any(|e| e.dot(d) >= cos_same) {
            distinct.push(*d);
        }
    }
    let force_weight = v[0].powi(2) + v[4..7].iter().map(|x| x * x).sum::<f64>();
    let torque_weight: f64 = v[1..4].iter().chain(&v[7..10]).map(|x| x * x).sum();
    let unseen = if force_weight >= torque_weight {
        "the mass cannot be told from the force offset".to_string()
    } else {
        let c = Vector3::new(v[1], v[2], v[3]);
        let c = if c.norm() > 0.0 { c.normalize() } else { c };
        format!(
            "the centre of mass along the sensor direction ({:.2}, {:.2}, {:.2}) cannot be told \
             from the torque offset",
            c.x, c.y, c.z
        )
    };
    // The sensor axis farthest from every direction seen.
    let axes = [
        ("+x", Vector3::x()),
        ("−x", -Vector3::x()),
        ("+y", Vector3::y()),
        ("−y", -Vector3::y()),
        ("+z", Vector3::z()),
        ("−z", -Vector3::z()),
    ];
    let mut best = ("+x", f64::NEG_INFINITY);
    for (name, axis) in axes {
        let nearest = distinct
            .iter()
            .map(|d| d.dot(&axis))
            .fold(f64::NEG_INFINITY, f64::max);
        let far = -nearest;
        if far > best.1 {
            best = (name, far);
        }
    }
    CalibrationError::Degenerate {
        poses,
        directions: distinct.len(),
        condition,
        unseen,
        add: 3usize.saturating_sub(distinct.len()).max(1),
        suggestion: format!(
            "a pose with the sensor's {} axis pointing down (gravity along it), tilted ≥ 30° from \
             the poses given",
            best.0
        ),
    }
}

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
/// key names, the reading's sign as in [`super::compensation`].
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

#[cfg(test)]
#[path = "calibration_tests.rs"]
mod tests;
