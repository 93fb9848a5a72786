//! The DMP library file (thesis Fig. 1.1, "DMP Library"): taught primitives on disk.
//!
//! A taught primitive is stored as one JSON document, conventionally named `NAME.dmp.json`.
//! It holds everything [`Dmp::from_parts`](crate::dmp::Dmp::from_parts) and [`QuatDmp::from_parts`](crate::dmp::QuatDmp::from_parts) need to rebuild the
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
//! | `kernels.count` | the number N ≥ 2 of Gaussian kernels; centres are equally spaced on the phase x ∈ \[0, 1\] ([`Kernels`](crate::dmp::Kernels)) |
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

mod format;
mod io;
mod primitive;
#[cfg(test)]
mod tests;
mod validate;

pub use format::{
    DmpFile, FitRecord, KernelsRecord, Kind, OrientationRecord, PositionRecord, Training,
};
pub use io::{LibraryError, load, load_taught, now_rfc3339, parse, rfc3339_utc, save};
pub use primitive::{Demonstration, Primitive, Taught, fit};
pub use validate::FormatError;

/// The value of the `format` field.
pub const FORMAT: &str = "taskc-dmp";

/// The version [`save`] writes.
pub const VERSION: u32 = 1;

/// The versions [`load`] reads.
pub const SUPPORTED_VERSIONS: &[u32] = &[1];

/// A stored quaternion must have |‖q‖ − 1| at most this.
pub const UNIT_NORM_TOLERANCE: f64 = 1e-6;
