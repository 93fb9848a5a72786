//! Primitives in memory: [`Primitive`], the [`Demonstration`] it is taught from, the [`Taught`]
//! primitive with its ranges, and [`fit`].

use nalgebra::UnitQuaternion;

use super::super::kernels::Kernels;
use super::super::position::{Dmp, FitError, FitOptions};
use super::super::quaternion::QuatDmp;
use super::Kind;
use crate::quat;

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
/// it. Built by [`fit`], [`DmpFile::to_taught`](super::DmpFile::to_taught) or [`Taught::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Taught {
    pub(super) primitive: Primitive,
    pub(super) range: Vec<f64>,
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
pub(super) fn rows(positions: &[[f64; 3]]) -> Vec<Vec<f64>> {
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
