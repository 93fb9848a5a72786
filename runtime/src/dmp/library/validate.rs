//! Checking a file's content ([`DmpFile::validate`], [`FormatError`]) and converting between
//! the file and a [`Taught`] primitive.

use nalgebra::DMatrix;

use super::super::kernels::{Kernels, MAX_KERNELS, MAX_WIDTH_SCALE, MIN_WIDTH_SCALE};
use super::super::position::Dmp;
use super::super::quaternion::QuatDmp;
use super::{
    DmpFile, FORMAT, KernelsRecord, Kind, OrientationRecord, PositionRecord, Primitive,
    SUPPORTED_VERSIONS, Taught, Training, UNIT_NORM_TOLERANCE, VERSION,
};
use crate::quat;

/// What is wrong with the content of a DMP file (without the file's name: see
/// [`LibraryError::Invalid`](super::LibraryError::Invalid)).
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

/// The largest magnitude of a weight, start, goal or range, in the primitive's units (m or
/// rad): the weights are positions along the path (Σφᵢwᵢ), and the language's lengths are at
/// most 1000 m too.
pub const MAX_MAGNITUDE: f64 = 1000.0;

/// The longest demonstration `tau`, s: the language's longest time (`duration`, `tau`).
pub const MAX_TAU_S: f64 = 1e9;

pub(super) fn inconsistent(field: impl Into<String>, problem: impl Into<String>) -> FormatError {
    FormatError::Inconsistent {
        field: field.into(),
        problem: problem.into(),
    }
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
        if self.tau > MAX_TAU_S {
            return Err(inconsistent(
                "tau",
                format!("must be at most {MAX_TAU_S:e} s, got {:e}", self.tau),
            ));
        }
        let n = self.kernels.count;
        if !(2..=MAX_KERNELS).contains(&n) {
            return Err(inconsistent(
                "kernels.count",
                format!(
                    "must be from 2 to {MAX_KERNELS} (the DMP-MPC's dense QP grows with the \
                     square of the kernels), got {n}"
                ),
            ));
        }
        finite("kernels.width_scale", self.kernels.width_scale)?;
        let s = self.kernels.width_scale;
        if !(MIN_WIDTH_SCALE..=MAX_WIDTH_SCALE).contains(&s) {
            return Err(inconsistent(
                "kernels.width_scale",
                format!(
                    "must be in [{MIN_WIDTH_SCALE}, {MAX_WIDTH_SCALE}] (outside it the kernels' \
                     widths over- or underflow), got {s:e}"
                ),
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

pub(super) fn supported_list() -> String {
    SUPPORTED_VERSIONS
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

pub(super) fn unsupported(found: String) -> FormatError {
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

/// [`finite`], and at most [`MAX_MAGNITUDE`] in magnitude.
fn moderate(field: &str, value: f64) -> Result<(), FormatError> {
    finite(field, value)?;
    if value.abs() > MAX_MAGNITUDE {
        return Err(inconsistent(
            field,
            format!(
                "is {value:e}; a DMP's weights, starts, goals and ranges are at most \
                 {MAX_MAGNITUDE} in magnitude (m or rad)"
            ),
        ));
    }
    Ok(())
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
            moderate(&format!("{field}[{r}][{i}]"), *w)?;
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
        moderate(&format!("{field}[{i}]"), *v)?;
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
