//! The file's records: what [`DmpFile`] holds, as serde reads and writes it (format version 1,
//! documented field by field in the module doc of [`super`]).

use std::fmt;

use serde::{Deserialize, Serialize};

use super::super::position::FitOptions;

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
    /// Always [`FORMAT`](super::FORMAT).
    pub format: String,
    /// The format version ([`VERSION`](super::VERSION) when written by this code).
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
    /// When the fit was made, RFC 3339 UTC ([`rfc3339_utc`](super::io::rfc3339_utc)).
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
