//! The DMP library file (thesis Fig. 1.1, "DMP Library"): taught primitives on disk.
//!
//! A taught primitive is stored as one JSON document, conventionally named `NAME.dmp.json`.
//! It holds everything [`Dmp::from_parts`] and [`QuatDmp::from_parts`] need to rebuild the
//! primitive exactly (the reference is analytic in the weights, so nothing is integrated), plus
//! a record of how it was taught.
//!
//! # Format, version 1
//!
//! ```json
//! {
//!   "format": "taskc-dmp",
//!   "version": 1,
//!   "kind": "pose",
//!   "tau": 10.0,
//!   "kernels": { "count": 30, "width_scale": 1.5 },
//!   "position": {
//!     "dof": 3,
//!     "weights": [[0.31, 0.32, "… 30 numbers …"], ["…"], ["…"]],
//!     "start": [0.3, -0.1, 0.0],
//!     "goal": [0.7, 0.1, 0.0],
//!     "range": [0.4, 0.21, 0.2]
//!   },
//!   "orientation": {
//!     "weights": [["… 30 numbers …"], ["…"], ["…"]],
//!     "start": [1.0, 0.0, 0.0, 0.0],
//!     "goal": [0.8253, 0.0, 0.5646, 0.0],
//!     "range": [0.0, 1.2, 0.0]
//!   },
//!   "training": {
//!     "source": "demo.csv",
//!     "date": "2026-12-13T21:30:00Z",
//!     "samples": 5001,
//!     "columns": ["x", "y", "z", "qw", "qx", "qy", "qz"],
//!     "rms_error": [1e-5, 2e-5, 1e-5, 3e-5, 1e-4, 2e-5],
//!     "fit_options": { "kernels": 30, "width_scale": 1.5, "regularization": 1e-8 }
//!   }
//! }
//! ```
//!
//! | field | meaning |
//! |---|---|
//! | `format` | always the string `"taskc-dmp"`: what the file is |
//! | `version` | the format version, an integer; this code reads [`SUPPORTED_VERSIONS`] and writes [`VERSION`] |
//! | `kind` | `"position"` (any number of DoF), `"quaternion"` (an orientation), or `"pose"` (3-DoF position plus orientation, sharing one phase) |
//! | `tau` | the demonstrated duration τ, in seconds (> 0) |
//! | `kernels.count` | the number N ≥ 2 of Gaussian kernels; centres are equally spaced on the phase x ∈ \[0, 1\] ([`Kernels`]) |
//! | `kernels.width_scale` | the kernel width scale s > 0 (σ = 1/(s·Δc)², Eq. 2.16 for s = 1) |
//! | `position` | present for `position` and `pose`, absent for `quaternion` |
//! | `position.dof` | number of DoF (3 for a pose) |
//! | `position.weights` | `dof` rows of N weights: row d is w of DoF d (Eq. 2.18–2.19), in the demonstration's units |
//! | `position.start`, `position.goal` | demonstrated start y₀ and goal g per DoF, in the demonstration's units (metres for a pose) |
//! | `position.range` | max − min of the demonstration per DoF (≥ 0), same units. It decides each DoF's scaling form (spatial, or unscaled when start ≈ goal: [`super::position`]) |
//! | `orientation` | present for `quaternion` and `pose`, absent for `position` |
//! | `orientation.weights` | 3 rows of N weights, one per component of η = log(Q·Q₀⁻¹) (rotation vector, radians; Eq. 2.23–2.26) |
//! | `orientation.start`, `orientation.goal` | demonstrated start Q₀ and goal Q_g, unit quaternions written `[w, x, y, z]` (norm 1 within [`UNIT_NORM_TOLERANCE`]) |
//! | `orientation.range` | max − min of each component of η over the demonstration, radians (≥ 0) |
//! | `training` | optional, informative only (never changes the reference): how the primitive was taught |
//! | `training.source` | the demonstration the primitive was fitted to (e.g. a CSV file name) |
//! | `training.date` | when it was fitted, RFC 3339 in UTC (`YYYY-MM-DDTHH:MM:SSZ`) |
//! | `training.samples` | number of samples in the demonstration |
//! | `training.columns` | names of the demonstrated values: the position DoF, then the quaternion's four `w, x, y, z` columns |
//! | `training.rms_error` | RMS of reference − demonstration per DoF: position DoF (demonstration units), then η's 3 components (radians) |
//! | `training.fit_options` | `kernels`, `width_scale` and `regularization` (ridge λ relative to the mean diagonal of ΦᵀΦ) used by the fit |
//!
//! All numbers must be finite (JSON has no NaN or infinity). Fields not listed here are
//! ignored when reading, so later minor additions stay readable by version-1 readers; a
//! change that alters the meaning of a listed field gets a new `version`.
//!
//! # Reading and writing
//!
//! [`load`] reads and checks a file; every problem is a [`LibraryError`] that names the file and
//! says what is wrong (unreadable, not JSON with the line and column, not a taskc DMP file, an
//! unsupported version, a missing field, inconsistent sizes, a non-unit quaternion, a
//! non-finite number). [`save`] checks the same things before writing, and writes atomically:
//! the JSON goes into a temporary file in the target's directory, is flushed to disk, and is
//! renamed over the target, so the target is either the old complete file or the new one.
//!
//! [`fit`] teaches a [`Taught`] primitive from a [`Demonstration`], keeping the demonstration's
//! ranges that the file needs; [`DmpFile::from_taught`] and [`DmpFile::to_taught`] convert.

use std::fmt;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use nalgebra::{DMatrix, UnitQuaternion};
use serde::{Deserialize, Serialize};

use super::kernels::Kernels;
use super::position::{Dmp, FitError, FitOptions};
use super::quaternion::QuatDmp;
use crate::quat;

/// The value of the `format` field.
pub const FORMAT: &str = "taskc-dmp";

/// The version [`save`] writes.
pub const VERSION: u32 = 1;

/// The versions [`load`] reads.
pub const SUPPORTED_VERSIONS: &[u32] = &[1];

/// A stored quaternion must have |‖q‖ − 1| at most this.
pub const UNIT_NORM_TOLERANCE: f64 = 1e-6;

/// What a primitive drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A positional DMP of any number of DoF.
    Position,
    /// A quaternion DMP (orientation).
    Quaternion,
    /// A 3-DoF position and an orientation on one phase.
    Pose,
}

impl Kind {
    /// The name used in the file.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Position => "position",
            Kind::Quaternion => "quaternion",
            Kind::Pose => "pose",
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A DMP library file as stored (see the module docs for each field).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DmpFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// The format version ([`VERSION`] when written by this code).
    pub version: u32,
    /// What the primitive drives.
    pub kind: Kind,
    /// Demonstrated duration τ, s.
    pub tau: f64,
    /// The kernels.
    pub kernels: KernelsRecord,
    /// The positional part (`position` and `pose`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<PositionRecord>,
    /// The orientation part (`quaternion` and `pose`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<OrientationRecord>,
    /// How the primitive was taught (informative).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub training: Option<Training>,
}

/// `kernels`: the Gaussian kernels of the phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KernelsRecord {
    /// Number of kernels N.
    pub count: usize,
    /// Width scale s.
    pub width_scale: f64,
}

/// `position`: a positional DMP's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PositionRecord {
    /// Number of DoF.
    pub dof: usize,
    /// `dof` rows of N weights.
    pub weights: Vec<Vec<f64>>,
    /// Demonstrated start per DoF.
    pub start: Vec<f64>,
    /// Demonstrated goal per DoF.
    pub goal: Vec<f64>,
    /// Demonstrated range (max − min) per DoF.
    pub range: Vec<f64>,
}

/// `orientation`: a quaternion DMP's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrientationRecord {
    /// 3 rows of N weights (η components).
    pub weights: Vec<Vec<f64>>,
    /// Demonstrated start quaternion, `[w, x, y, z]`.
    pub start: Vec<f64>,
    /// Demonstrated goal quaternion, `[w, x, y, z]`.
    pub goal: Vec<f64>,
    /// Demonstrated range of each η component, rad.
    pub range: Vec<f64>,
}

/// `training`: how the primitive was taught. Every field is optional.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Training {
    /// The demonstration (e.g. a CSV file name).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// When the fit was made, RFC 3339 UTC ([`rfc3339_utc`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub date: Option<String>,
    /// Number of demonstration samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<usize>,
    /// Names of the demonstrated values (position DoF, then `w, x, y, z`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub columns: Vec<String>,
    /// RMS fit error per DoF: position DoF, then η's 3 components (rad).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rms_error: Vec<f64>,
    /// The fit's parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit_options: Option<FitRecord>,
}

/// `training.fit_options`: [`FitOptions`] as stored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitRecord {
    /// Number of kernels N.
    pub kernels: usize,
    /// Kernel width scale.
    pub width_scale: f64,
    /// Ridge regularization λ.
    pub regularization: f64,
}

impl From<FitOptions> for FitRecord {
    fn from(o: FitOptions) -> Self {
        FitRecord {
            kernels: o.kernels,
            width_scale: o.width_scale,
            regularization: o.regularization,
        }
    }
}

impl From<FitRecord> for FitOptions {
    fn from(r: FitRecord) -> Self {
        FitOptions {
            kernels: r.kernels,
            width_scale: r.width_scale,
            regularization: r.regularization,
        }
    }
}

/// A primitive of any kind.
// A pose is two DMPs side by side; primitives are few and long-lived, so the variants stay
// unboxed for plain pattern matching.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Primitive {
    /// A positional DMP.
    Position(Dmp),
    /// A quaternion DMP.
    Quaternion(QuatDmp),
    /// A 3-DoF position and an orientation on one phase (same τ and kernels).
    Pose {
        /// The position (3 DoF).
        position: Dmp,
        /// The orientation.
        orientation: QuatDmp,
    },
}

impl Primitive {
    /// Its kind.
    pub fn kind(&self) -> Kind {
        match self {
            Primitive::Position(_) => Kind::Position,
            Primitive::Quaternion(_) => Kind::Quaternion,
            Primitive::Pose { .. } => Kind::Pose,
        }
    }

    /// The positional part, if any.
    pub fn position(&self) -> Option<&Dmp> {
        match self {
            Primitive::Position(p) | Primitive::Pose { position: p, .. } => Some(p),
            Primitive::Quaternion(_) => None,
        }
    }

    /// The orientation part, if any.
    pub fn orientation(&self) -> Option<&QuatDmp> {
        match self {
            Primitive::Quaternion(q) | Primitive::Pose { orientation: q, .. } => Some(q),
            Primitive::Position(_) => None,
        }
    }

    /// Number of DoF: the positional DoF plus 3 for an orientation (η's components).
    pub fn dof(&self) -> usize {
        self.position().map_or(0, Dmp::dof) + self.orientation().map_or(0, |_| 3)
    }

    /// Demonstrated duration τ, s.
    pub fn tau(&self) -> f64 {
        match self {
            Primitive::Position(p) | Primitive::Pose { position: p, .. } => p.demo_tau(),
            Primitive::Quaternion(q) => q.eta_dmp().demo_tau(),
        }
    }

    /// The kernels.
    pub fn kernels(&self) -> &Kernels {
        match self {
            Primitive::Position(p) | Primitive::Pose { position: p, .. } => p.kernels(),
            Primitive::Quaternion(q) => q.eta_dmp().kernels(),
        }
    }
}

/// A demonstration to teach from: times (s, increasing) and the values at those times.
#[derive(Debug, Clone, Copy)]
pub enum Demonstration<'a> {
    /// Positions, one row of DoF values per time.
    Position {
        /// Times, s.
        times: &'a [f64],
        /// Values per sample.
        values: &'a [Vec<f64>],
    },
    /// Orientations.
    Quaternion {
        /// Times, s.
        times: &'a [f64],
        /// Orientation per sample.
        orientations: &'a [UnitQuaternion<f64>],
    },
    /// 3-DoF positions and orientations.
    Pose {
        /// Times, s.
        times: &'a [f64],
        /// Position per sample.
        positions: &'a [[f64; 3]],
        /// Orientation per sample.
        orientations: &'a [UnitQuaternion<f64>],
    },
}

/// A primitive with the demonstration ranges that decide its scaling forms, as a file stores
/// it. Built by [`fit`], [`DmpFile::to_taught`] or [`Taught::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Taught {
    primitive: Primitive,
    range: Vec<f64>,
}

impl Taught {
    /// A primitive and its demonstration ranges per DoF (positional DoF, then η's 3). `None` if
    /// the number of ranges is not [`Primitive::dof`], a range is negative or not finite, or a
    /// pose's parts have different τ, kernels, or a position that is not 3-DoF.
    pub fn new(primitive: Primitive, range: Vec<f64>) -> Option<Self> {
        if range.len() != primitive.dof() || range.iter().any(|r| !(r.is_finite() && *r >= 0.0)) {
            return None;
        }
        if let Primitive::Pose {
            position,
            orientation,
        } = &primitive
        {
            let eta = orientation.eta_dmp();
            if position.dof() != 3
                || position.demo_tau() != eta.demo_tau()
                || position.kernels() != eta.kernels()
            {
                return None;
            }
        }
        Some(Taught { primitive, range })
    }

    /// The primitive.
    pub fn primitive(&self) -> &Primitive {
        &self.primitive
    }

    /// The primitive, consuming this.
    pub fn into_primitive(self) -> Primitive {
        self.primitive
    }

    /// Demonstration ranges per DoF: positional DoF, then η's 3 components (rad).
    pub fn range(&self) -> &[f64] {
        &self.range
    }

    /// RMS of reference − demonstration per DoF (positional DoF, then η's components in rad),
    /// reproducing the demonstration with its own start, goal and a linear phase. A
    /// demonstration of another kind than the primitive gives an empty vector.
    pub fn rms_error(&self, demo: &Demonstration<'_>) -> Vec<f64> {
        match (&self.primitive, demo) {
            (Primitive::Position(p), Demonstration::Position { times, values }) => {
                p.clone().fit_error(times, values)
            }
            (
                Primitive::Quaternion(q),
                Demonstration::Quaternion {
                    times,
                    orientations,
                },
            ) => q.eta_dmp().clone().fit_error(times, &etas(orientations)),
            (
                Primitive::Pose {
                    position,
                    orientation,
                },
                Demonstration::Pose {
                    times,
                    positions,
                    orientations,
                },
            ) => {
                let mut e = position.clone().fit_error(times, &rows(positions));
                e.extend(
                    orientation
                        .eta_dmp()
                        .clone()
                        .fit_error(times, &etas(orientations)),
                );
                e
            }
            _ => Vec::new(),
        }
    }
}

/// Positions as rows.
fn rows(positions: &[[f64; 3]]) -> Vec<Vec<f64>> {
    positions.iter().map(|p| p.to_vec()).collect()
}

/// η = log(Q·Q₀⁻¹) of each orientation, exactly as [`QuatDmp::fit`] computes it.
fn etas(orientations: &[UnitQuaternion<f64>]) -> Vec<Vec<f64>> {
    let first = orientations
        .first()
        .copied()
        .unwrap_or_else(UnitQuaternion::identity);
    orientations
        .iter()
        .map(|q| quat::log(&(q * first.inverse())).as_slice().to_vec())
        .collect()
}

/// max − min per DoF, exactly as [`Dmp::fit`] computes it.
fn ranges(values: &[Vec<f64>], dof: usize) -> Vec<f64> {
    (0..dof)
        .map(|d| {
            let (lo, hi) = values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v[d]), hi.max(v[d]))
                });
            hi - lo
        })
        .collect()
}

/// Teaches a primitive from a demonstration (Eq. 2.27 for each part), keeping the
/// demonstration's ranges.
pub fn fit(demo: &Demonstration<'_>, options: FitOptions) -> Result<Taught, FitError> {
    match demo {
        Demonstration::Position { times, values } => {
            let dmp = Dmp::fit(times, values, options)?;
            let range = ranges(values, dmp.dof());
            Ok(Taught {
                primitive: Primitive::Position(dmp),
                range,
            })
        }
        Demonstration::Quaternion {
            times,
            orientations,
        } => {
            let q = QuatDmp::fit(times, orientations, options)?;
            let range = ranges(&etas(orientations), 3);
            Ok(Taught {
                primitive: Primitive::Quaternion(q),
                range,
            })
        }
        Demonstration::Pose {
            times,
            positions,
            orientations,
        } => {
            let values = rows(positions);
            let position = Dmp::fit(times, &values, options)?;
            let orientation = QuatDmp::fit(times, orientations, options)?;
            let mut range = ranges(&values, 3);
            range.extend(ranges(&etas(orientations), 3));
            Ok(Taught {
                primitive: Primitive::Pose {
                    position,
                    orientation,
                },
                range,
            })
        }
    }
}

/// What is wrong with the content of a DMP file (without the file's name: see
/// [`LibraryError::Invalid`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FormatError {
    /// `format` is not [`FORMAT`].
    #[error("`format` is {found}, not \"taskc-dmp\": this is not a taskc DMP file")]
    WrongFormat {
        /// The value found, as JSON (or `missing`).
        found: String,
    },
    /// `version` is missing.
    #[error("`version` is missing: this taskc reads version {supported}")]
    NoVersion {
        /// The supported versions, listed.
        supported: String,
    },
    /// `version` is not one of [`SUPPORTED_VERSIONS`].
    #[error("version {found} is not supported: this taskc reads version {supported}")]
    UnsupportedVersion {
        /// The value found, as JSON (or `missing`).
        found: String,
        /// The supported versions, listed.
        supported: String,
    },
    /// A number is NaN or infinite.
    #[error("{field} is {value}, not a finite number")]
    NotFinite {
        /// Where, e.g. `position.weights[1][4]`.
        field: String,
        /// The value.
        value: f64,
    },
    /// Sizes or values that do not fit together.
    #[error("{field}: {problem}")]
    Inconsistent {
        /// Where, e.g. `position.weights`.
        field: String,
        /// What is wrong.
        problem: String,
    },
}

fn inconsistent(field: impl Into<String>, problem: impl Into<String>) -> FormatError {
    FormatError::Inconsistent {
        field: field.into(),
        problem: problem.into(),
    }
}

/// Why a DMP file could not be read or written. Every message starts with the file's path.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    /// The file cannot be read (missing, a directory, no permission, not UTF-8).
    #[error("{}: cannot read the DMP file: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: io::Error,
    },
    /// The file cannot be written.
    #[error("{}: cannot write the DMP file: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: io::Error,
    },
    /// The file is not JSON.
    #[error("{}: line {line}, column {column}: not valid JSON: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Line, 1-based.
        line: usize,
        /// Column, 1-based.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// The JSON ends early.
    #[error(
        "{}: line {line}, column {column}: the file ends in the middle of the JSON (truncated?): {message}",
        path.display()
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Line, 1-based.
        line: usize,
        /// Column, 1-based.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// The JSON does not have the fields of a DMP file (missing field, wrong type).
    #[error("{}: line {line}, column {column}: {message}", path.display())]
    Content {
        /// The file.
        path: PathBuf,
        /// Line, 1-based.
        line: usize,
        /// Column, 1-based.
        column: usize,
        /// The parser's message, e.g. "missing field `tau`".
        message: String,
    },
    /// The content is inconsistent, or not a taskc DMP file of a supported version.
    #[error("{}: {problem}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: FormatError,
    },
}

impl DmpFile {
    /// The file of a taught primitive (format [`FORMAT`], version [`VERSION`]).
    pub fn from_taught(taught: &Taught, training: Training) -> DmpFile {
        let primitive = taught.primitive();
        let kernels = primitive.kernels();
        let pos_dof = primitive.position().map_or(0, Dmp::dof);
        let position = primitive.position().map(|p| PositionRecord {
            dof: p.dof(),
            weights: weight_rows(p.weights()),
            start: p.demo_start().to_vec(),
            goal: p.demo_goal().to_vec(),
            range: taught.range[..pos_dof].to_vec(),
        });
        let orientation = primitive.orientation().map(|q| {
            let (start, goal) = q.demo_ends();
            OrientationRecord {
                weights: weight_rows(q.eta_dmp().weights()),
                start: quat::to_wxyz(&start).to_vec(),
                goal: quat::to_wxyz(&goal).to_vec(),
                range: taught.range[pos_dof..].to_vec(),
            }
        });
        DmpFile {
            format: FORMAT.to_string(),
            version: VERSION,
            kind: primitive.kind(),
            tau: primitive.tau(),
            kernels: KernelsRecord {
                count: kernels.len(),
                width_scale: kernels.width_scale(),
            },
            position,
            orientation,
            training: Some(training),
        }
    }

    /// Checks the content: format, version, sizes, finite numbers, unit quaternions.
    pub fn validate(&self) -> Result<(), FormatError> {
        if self.format != FORMAT {
            return Err(FormatError::WrongFormat {
                found: serde_json::Value::from(self.format.as_str()).to_string(),
            });
        }
        if !SUPPORTED_VERSIONS.contains(&self.version) {
            return Err(unsupported(self.version.to_string()));
        }
        finite("tau", self.tau)?;
        if self.tau <= 0.0 {
            return Err(inconsistent(
                "tau",
                format!("must be a positive duration in seconds, got {}", self.tau),
            ));
        }
        let n = self.kernels.count;
        if n < 2 {
            return Err(inconsistent(
                "kernels.count",
                format!("must be at least 2, got {n}"),
            ));
        }
        finite("kernels.width_scale", self.kernels.width_scale)?;
        if self.kernels.width_scale <= 0.0 {
            return Err(inconsistent(
                "kernels.width_scale",
                format!("must be positive, got {}", self.kernels.width_scale),
            ));
        }
        let (want_position, want_orientation) = match self.kind {
            Kind::Position => (true, false),
            Kind::Quaternion => (false, true),
            Kind::Pose => (true, true),
        };
        match (&self.position, want_position) {
            (None, true) => {
                return Err(inconsistent(
                    "position",
                    format!("missing: a {} primitive needs a `position` part", self.kind),
                ));
            }
            (Some(_), false) => {
                return Err(inconsistent(
                    "position",
                    format!("a {} primitive has no `position` part", self.kind),
                ));
            }
            (Some(p), true) => self.validate_position(p)?,
            (None, false) => {}
        }
        match (&self.orientation, want_orientation) {
            (None, true) => {
                return Err(inconsistent(
                    "orientation",
                    format!(
                        "missing: a {} primitive needs an `orientation` part",
                        self.kind
                    ),
                ));
            }
            (Some(_), false) => {
                return Err(inconsistent(
                    "orientation",
                    format!("a {} primitive has no `orientation` part", self.kind),
                ));
            }
            (Some(o), true) => self.validate_orientation(o)?,
            (None, false) => {}
        }
        if let Some(t) = &self.training {
            for (i, e) in t.rms_error.iter().enumerate() {
                finite(&format!("training.rms_error[{i}]"), *e)?;
            }
            if let Some(o) = &t.fit_options {
                finite("training.fit_options.width_scale", o.width_scale)?;
                finite("training.fit_options.regularization", o.regularization)?;
            }
        }
        Ok(())
    }

    fn validate_position(&self, p: &PositionRecord) -> Result<(), FormatError> {
        if p.dof == 0 {
            return Err(inconsistent("position.dof", "must be at least 1, got 0"));
        }
        if self.kind == Kind::Pose && p.dof != 3 {
            return Err(inconsistent(
                "position.dof",
                format!("a pose has 3 positional DoF, got {}", p.dof),
            ));
        }
        check_weights(
            "position.weights",
            &p.weights,
            p.dof,
            "DoF",
            self.kernels.count,
        )?;
        for (name, values) in [
            ("position.start", &p.start),
            ("position.goal", &p.goal),
            ("position.range", &p.range),
        ] {
            check_vector(
                name,
                values,
                p.dof,
                &format!("one per DoF (dof = {})", p.dof),
            )?;
        }
        check_ranges("position.range", &p.range)
    }

    fn validate_orientation(&self, o: &OrientationRecord) -> Result<(), FormatError> {
        check_weights(
            "orientation.weights",
            &o.weights,
            3,
            "component of η",
            self.kernels.count,
        )?;
        for (name, q) in [
            ("orientation.start", &o.start),
            ("orientation.goal", &o.goal),
        ] {
            check_vector(name, q, 4, "a quaternion [w, x, y, z]")?;
            let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > UNIT_NORM_TOLERANCE {
                return Err(inconsistent(
                    name,
                    format!(
                        "the quaternion {q:?} has norm {norm}, not a unit quaternion \
                         (norm 1 ± {UNIT_NORM_TOLERANCE:e})"
                    ),
                ));
            }
        }
        check_vector("orientation.range", &o.range, 3, "one per component of η")?;
        check_ranges("orientation.range", &o.range)
    }

    /// The primitive and its ranges, after [`DmpFile::validate`].
    pub fn to_taught(&self) -> Result<Taught, FormatError> {
        self.validate()?;
        let kernels =
            Kernels::new(self.kernels.count, self.kernels.width_scale).ok_or_else(|| {
                inconsistent(
                    "kernels",
                    format!(
                        "{} kernels of width scale {} are not valid",
                        self.kernels.count, self.kernels.width_scale
                    ),
                )
            })?;
        let position = match &self.position {
            Some(p) => Some(
                Dmp::from_parts(
                    kernels.clone(),
                    weight_matrix(&p.weights, self.kernels.count),
                    p.start.clone(),
                    p.goal.clone(),
                    self.tau,
                    &p.range,
                )
                .ok_or_else(|| inconsistent("position", "the parts do not fit together"))?,
            ),
            None => None,
        };
        let orientation = match &self.orientation {
            Some(o) => {
                let start = quat::from_wxyz(quaternion_array(&o.start));
                let goal = quat::from_wxyz(quaternion_array(&o.goal));
                let eta_goal = quat::log(&(goal * start.inverse()));
                let eta = Dmp::from_parts(
                    kernels,
                    weight_matrix(&o.weights, self.kernels.count),
                    vec![0.0; 3],
                    eta_goal.as_slice().to_vec(),
                    self.tau,
                    &o.range,
                )
                .ok_or_else(|| inconsistent("orientation", "the parts do not fit together"))?;
                Some(
                    QuatDmp::from_parts(eta, start, goal)
                        .ok_or_else(|| inconsistent("orientation", "η must have 3 components"))?,
                )
            }
            None => None,
        };
        let mut range = self
            .position
            .as_ref()
            .map(|p| p.range.clone())
            .unwrap_or_default();
        range.extend(
            self.orientation
                .iter()
                .flat_map(|o| o.range.iter().copied()),
        );
        let primitive = match (position, orientation) {
            (Some(p), None) => Primitive::Position(p),
            (None, Some(q)) => Primitive::Quaternion(q),
            (Some(position), Some(orientation)) => Primitive::Pose {
                position,
                orientation,
            },
            (None, None) => return Err(inconsistent("kind", "the file holds no primitive")),
        };
        Taught::new(primitive, range)
            .ok_or_else(|| inconsistent("range", "does not match the primitive"))
    }

    /// The primitive (see [`DmpFile::to_taught`]).
    pub fn to_primitive(&self) -> Result<Primitive, FormatError> {
        self.to_taught().map(Taught::into_primitive)
    }
}

fn supported_list() -> String {
    SUPPORTED_VERSIONS
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

fn unsupported(found: String) -> FormatError {
    FormatError::UnsupportedVersion {
        found,
        supported: supported_list(),
    }
}

fn finite(field: &str, value: f64) -> Result<(), FormatError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(FormatError::NotFinite {
            field: field.to_string(),
            value,
        })
    }
}

fn check_weights(
    field: &str,
    weights: &[Vec<f64>],
    rows: usize,
    row_name: &str,
    kernels: usize,
) -> Result<(), FormatError> {
    if weights.len() != rows {
        return Err(inconsistent(
            field,
            format!(
                "has {} rows, expected {rows} (one per {row_name})",
                weights.len()
            ),
        ));
    }
    for (r, row) in weights.iter().enumerate() {
        if row.len() != kernels {
            return Err(inconsistent(
                format!("{field}[{r}]"),
                format!(
                    "has {} weights, expected {kernels} (one per kernel, kernels.count = {kernels})",
                    row.len()
                ),
            ));
        }
        for (i, w) in row.iter().enumerate() {
            finite(&format!("{field}[{r}][{i}]"), *w)?;
        }
    }
    Ok(())
}

fn check_vector(field: &str, values: &[f64], len: usize, what: &str) -> Result<(), FormatError> {
    if values.len() != len {
        return Err(inconsistent(
            field,
            format!("has {} values, expected {len} ({what})", values.len()),
        ));
    }
    for (i, v) in values.iter().enumerate() {
        finite(&format!("{field}[{i}]"), *v)?;
    }
    Ok(())
}

fn check_ranges(field: &str, range: &[f64]) -> Result<(), FormatError> {
    match range.iter().position(|r| *r < 0.0) {
        Some(i) => Err(inconsistent(
            format!("{field}[{i}]"),
            format!("is {}; a range (max − min) cannot be negative", range[i]),
        )),
        None => Ok(()),
    }
}

fn weight_rows(w: &DMatrix<f64>) -> Vec<Vec<f64>> {
    w.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// Rows × `n` matrix of validated rows.
fn weight_matrix(rows: &[Vec<f64>], n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), n, |r, c| rows[r][c])
}

/// The first four values of a validated quaternion.
fn quaternion_array(q: &[f64]) -> [f64; 4] {
    let mut a = [0.0; 4];
    for (d, s) in a.iter_mut().zip(q) {
        *d = *s;
    }
    a
}

/// Splits a serde_json error into its message (without " at line L column C"), line and column.
fn json_parts(e: &serde_json::Error) -> (String, usize, usize) {
    let (line, column) = (e.line(), e.column());
    let text = e.to_string();
    let suffix = format!(" at line {line} column {column}");
    let message = text.strip_suffix(&suffix).unwrap_or(&text).to_string();
    (message, line, column)
}

/// Parses and checks the text of a DMP file; `path` is only used in errors.
pub fn parse(path: &Path, text: &str) -> Result<DmpFile, LibraryError> {
    let path_buf = || path.to_path_buf();
    // First as plain JSON: syntax errors and truncation, then `format` and `version`, which
    // must be judged before the rest (another format or version may have other fields).
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        let (message, line, column) = json_parts(&e);
        if e.is_eof() {
            LibraryError::Truncated {
                path: path_buf(),
                line,
                column,
                message,
            }
        } else {
            LibraryError::Syntax {
                path: path_buf(),
                line,
                column,
                message,
            }
        }
    })?;
    let invalid = |problem| LibraryError::Invalid {
        path: path_buf(),
        problem,
    };
    let Some(object) = value.as_object() else {
        return Err(invalid(FormatError::WrongFormat {
            found: format!(
                "missing (the file holds a JSON {}, not an object)",
                json_type(&value)
            ),
        }));
    };
    match object.get("format") {
        Some(serde_json::Value::String(s)) if s == FORMAT => {}
        Some(other) => {
            return Err(invalid(FormatError::WrongFormat {
                found: other.to_string(),
            }));
        }
        None => {
            return Err(invalid(FormatError::WrongFormat {
                found: "missing".to_string(),
            }));
        }
    }
    match object.get("version") {
        Some(v)
            if v.as_u64()
                .is_some_and(|n| SUPPORTED_VERSIONS.iter().any(|s| u64::from(*s) == n)) => {}
        Some(other) => return Err(invalid(unsupported(other.to_string()))),
        None => {
            return Err(invalid(FormatError::NoVersion {
                supported: supported_list(),
            }));
        }
    }
    // Then typed, from the text again so that errors carry the line and column.
    let file: DmpFile = serde_json::from_str(text).map_err(|e| {
        let (message, line, column) = json_parts(&e);
        LibraryError::Content {
            path: path_buf(),
            line,
            column,
            message,
        }
    })?;
    file.to_taught().map_err(invalid)?;
    Ok(file)
}

fn json_type(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "boolean",
        serde_json::Value::Number(_) => "number",
        serde_json::Value::String(_) => "string",
        serde_json::Value::Array(_) => "array",
        serde_json::Value::Object(_) => "object",
    }
}

/// Reads and checks a DMP file.
pub fn load(path: &Path) -> Result<DmpFile, LibraryError> {
    let text = fs::read_to_string(path).map_err(|source| LibraryError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse(path, &text)
}

/// Reads a DMP file and rebuilds its primitive.
pub fn load_taught(path: &Path) -> Result<(DmpFile, Taught), LibraryError> {
    let file = load(path)?;
    let taught = file.to_taught().map_err(|problem| LibraryError::Invalid {
        path: path.to_path_buf(),
        problem,
    })?;
    Ok((file, taught))
}

/// Distinguishes the temporary files of one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Checks `file` and writes it to `path` atomically: into a temporary file in the same
/// directory, flushed to disk, then renamed over `path`. On any error the temporary file is
/// removed and an existing `path` is left as it was.
pub fn save(path: &Path, file: &DmpFile) -> Result<(), LibraryError> {
    let write_error = |source| LibraryError::Write {
        path: path.to_path_buf(),
        source,
    };
    file.to_taught().map_err(|problem| LibraryError::Invalid {
        path: path.to_path_buf(),
        problem,
    })?;
    let mut text =
        serde_json::to_string_pretty(file).map_err(|e| write_error(io::Error::other(e)))?;
    text.push('\n');
    let name = path.file_name().ok_or_else(|| {
        write_error(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the path does not name a file",
        ))
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let (temp_path, mut temp) = create_temp(&dir, &name.to_string_lossy()).map_err(write_error)?;
    let result = (|| {
        temp.write_all(text.as_bytes())?;
        if let Ok(meta) = fs::metadata(path)
            && meta.is_file()
        {
            // Keep the permissions of the file being replaced.
            temp.set_permissions(meta.permissions())?;
        }
        temp.sync_all()?;
        drop(temp);
        fs::rename(&temp_path, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&temp_path);
        return Err(write_error(e));
    }
    sync_dir(&dir);
    Ok(())
}

/// Creates a new, uniquely named temporary file `.NAME.PID.N.tmp` in `dir`.
fn create_temp(dir: &Path, name: &str) -> io::Result<(PathBuf, fs::File)> {
    let mut last = None;
    for _ in 0..100 {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let temp = dir.join(format!(".{name}.{}.{n}.{nanos}.tmp", std::process::id()));
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
        {
            Ok(f) => return Ok((temp, f)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| io::Error::other("no temporary file name is free")))
}

/// Flushes a directory entry (the rename) to disk where the platform allows it; best effort.
fn sync_dir(dir: &Path) {
    #[cfg(unix)]
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    #[cfg(not(unix))]
    let _ = dir;
}

/// `time` as RFC 3339 in UTC, to the second: `YYYY-MM-DDTHH:MM:SSZ`.
pub fn rfc3339_utc(time: SystemTime) -> String {
    let secs: i64 = match time.duration_since(UNIX_EPOCH) {
        Ok(d) => i64::try_from(d.as_secs()).unwrap_or(i64::MAX),
        Err(e) => {
            let d = e.duration();
            let whole = i64::try_from(d.as_secs()).unwrap_or(i64::MAX);
            -whole - i64::from(d.subsec_nanos() > 0)
        }
    };
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The current time, RFC 3339 UTC.
pub fn now_rfc3339() -> String {
    rfc3339_utc(SystemTime::now())
}

/// Proleptic Gregorian (year, month, day) of a day count from 1970-01-01 (H. Hinnant's
/// `civil_from_days`).
fn civil_from_days(days: i64) -> (i64, i64, i64) {
    let z = days.saturating_add(719_468);
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

#[cfg(test)]
mod tests;
