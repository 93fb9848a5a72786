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
//! which orientation to add. [`fit_robust`] drops the poses that read a force the model has
//! no term for (a contact).
//!
//! The file ([`CalibrationFile`], `file.rs`) is versioned JSON with the units in the key names.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use thiserror::Error;

use super::compensation::Calibration;
use crate::robot::Wrench;

mod file;

pub use file::{CalibrationFile, CalibrationFileError, FORMAT, FitRecord, MAX_FILE_BYTES, VERSION};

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

#[cfg(test)]
mod tests;
