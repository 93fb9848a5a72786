//! Gravity and motion compensation of the wrist wrench (thesis Alg. 5 and Alg. 4 line 2): the
//! external wrench on the hand, in the world frame, from the sensor's reading.
//!
//! # Sign convention
//!
//! The reading is **the wrench the wrist exerts on the hand** (on everything beyond the
//! sensor), in the sensor frame, the torque about the sensor's origin: MuJoCo's `force` and
//! `torque` sensors on a site of the hand's body report this (they read `cfrc_int`, the force
//! of the parent body on the child's subtree), so at rest the force is the hand's weight
//! turned up, +m·|g| (+11.8 N on the bundled TIAGo, [`crate::wrench`]). The thesis writes Eq.
//! 2.58 and Alg. 5 for the opposite sign (the hand's load on the sensor, F_sens = m(g − p̈) +
//! F_ext); its W^s is −(reading − offset) here. The offset is what the sensor adds to every
//! reading: reading = true wrench + W_offset^s, as [`super::SensorModel`]'s offset.
//!
//! The **external wrench** is what the world (an operator's hand, a table) applies to the hand:
//! force in N and torque about the sensor's origin in N·m, both in the world frame. Pushing the
//! hand down gives a negative z force.
//!
//! # The equations
//!
//! With R = R_s^w the sensor's rotation, c = R·p_CoM^s the centre of mass beyond the sensor
//! relative to the sensor's origin (world axes), (v_s, ω_s) = J_s·q̇ the sensor's twist, m the
//! mass and g the gravity vector (world):
//!
//! ```text
//! ṗ_CoM[k] = v_s + ω_s × c                                     (Alg. 5 line 8)
//! F_pred   = m·(g − (ṗ_CoM[k] − ṗ_CoM[k−1])/Δt)                (line 9, Euler backward)
//! T_pred   = c × F_pred                                         (line 10, hand inertia neglected)
//! W_ext^w  = R·W^s − [F_pred; T_pred] − R·W_offset^s            (Alg. 4 line 2, thesis's W^s)
//!          = −R·(reading − offset) − [F_pred; T_pred]           (this module's reading)
//! ```
//!
//! At rest the reading is −m·Rᵀg (support) and c^s × it, so W_ext = 0. The thesis starts
//! `ṗ_CoM[k−1]` at zero, which makes the first tick of a robot already moving see a spike of
//! m·ṗ_CoM/Δt; here the first tick (and the first after [`Compensator::reset`]) takes
//! `ṗ_CoM[k−1] = ṗ_CoM[k]`, zero acceleration.
//!
//! A tick does not allocate.

use nalgebra::{Matrix3, Vector3};
use thiserror::Error;

use crate::robot::Wrench;
use crate::task::FrameState;

/// Standard gravity in the world frame, z up, m/s².
pub const STANDARD_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// What the calibration tells about the hand beyond the sensor (thesis Sec. 3.2.1).
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// m: the mass beyond the sensor, kg.
    pub mass_kg: f64,
    /// p_CoM^s: its centre of mass in the sensor frame, m.
    pub com_sensor_m: [f64; 3],
    /// g: the gravity vector in the world frame, m/s² (default [`STANDARD_GRAVITY`]).
    pub gravity_m_s2: [f64; 3],
    /// F_offset^s: what the sensor adds to every force reading, sensor frame, N.
    pub force_offset_n: [f64; 3],
    /// T_offset^s: what the sensor adds to every torque reading, sensor frame, N·m.
    pub torque_offset_nm: [f64; 3],
}

impl Default for Calibration {
    /// Nothing beyond the sensor, no offsets, standard gravity.
    fn default() -> Self {
        Calibration {
            mass_kg: 0.0,
            com_sensor_m: [0.0; 3],
            gravity_m_s2: STANDARD_GRAVITY,
            force_offset_n: [0.0; 3],
            torque_offset_nm: [0.0; 3],
        }
    }
}

/// Why a calibration or a compensator was refused.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CompensationError {
    /// A value is NaN or infinite.
    #[error("{0} is not a finite number")]
    NotFinite(&'static str),
    /// The mass is negative.
    #[error("the mass beyond the sensor is {0} kg: it must be zero or positive")]
    NegativeMass(f64),
    /// The control period is not positive.
    #[error("the control period {0} s is not a positive finite number")]
    Period(f64),
}

impl Calibration {
    /// Checks that every value is finite and the mass is not negative.
    pub fn validate(&self) -> Result<(), CompensationError> {
        let all = [
            ("the mass", std::slice::from_ref(&self.mass_kg)),
            ("the centre of mass", &self.com_sensor_m[..]),
            ("the gravity vector", &self.gravity_m_s2[..]),
            ("the force offset", &self.force_offset_n[..]),
            ("the torque offset", &self.torque_offset_nm[..]),
        ];
        for (what, values) in all {
            if values.iter().any(|v| !v.is_finite()) {
                return Err(CompensationError::NotFinite(what));
            }
        }
        if self.mass_kg < 0.0 {
            return Err(CompensationError::NegativeMass(self.mass_kg));
        }
        Ok(())
    }

    /// The reading an ideal-but-offset sensor gives at rest with the sensor at rotation `r`
    /// (sensor → world): support force −m·Rᵀg and its torque c^s × F, plus the offsets.
    pub fn static_reading(&self, r: &Matrix3<f64>) -> Wrench {
        let u = r.transpose() * Vector3::from(self.gravity_m_s2);
        let f = -self.mass_kg * u;
        let t = Vector3::from(self.com_sensor_m).cross(&f);
        let fo = Vector3::from(self.force_offset_n);
        let to = Vector3::from(self.torque_offset_nm);
        Wrench {
            force: (f + fo).into(),
            torque: (t + to).into(),
        }
    }
}

/// Alg. 5 and Alg. 4 line 2 at a fixed control period: readings in, external wrench out (see
/// the module doc for the convention).
#[derive(Debug, Clone)]
pub struct Compensator {
    calibration: Calibration,
    dt: f64,
    /// ṗ_CoM of the last tick, world, m/s; `None` before the first tick.
    previous_com_velocity: Option<Vector3<f64>>,
}

impl Compensator {
    /// A compensator for `calibration`, called every `period_s` seconds.
    pub fn new(calibration: Calibration, period_s: f64) -> Result<Self, CompensationError> {
        calibration.validate()?;
        if !(period_s.is_finite() && period_s > 0.0) {
            return Err(CompensationError::Period(period_s));
        }
        Ok(Compensator {
            calibration,
            dt: period_s,
            previous_com_velocity: None,
        })
    }

    /// The calibration.
    pub fn calibration(&self) -> &Calibration {
        &self.calibration
    }

    /// Forgets the last tick's velocity: the next tick sees no acceleration.
    pub fn reset(&mut self) {
        self.previous_com_velocity = None;
    }

    /// [F_pred; T_pred] of Alg. 5 (the thesis's sign: the hand's load on the sensor, world
    /// frame) for the sensor at rotation `r` (sensor → world) moving with `twist` (linear m/s
    /// over angular rad/s, world frame, of the sensor's origin: J_s·q̇). Advances the
    /// differentiation by one tick.
    pub fn predicted(&mut self, r: &Matrix3<f64>, twist: &[f64; 6]) -> [f64; 6] {
        let cal = &self.calibration;
        let c = r * Vector3::from(cal.com_sensor_m);
        let v = Vector3::new(twist[0], twist[1], twist[2]);
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        let com_velocity = v + w.cross(&c);
        let previous = self.previous_com_velocity.unwrap_or(com_velocity);
        self.previous_com_velocity = Some(com_velocity);
        let acceleration = (com_velocity - previous) / self.dt;
        let f = cal.mass_kg * (Vector3::from(cal.gravity_m_s2) - acceleration);
        let t = c.cross(&f);
        [f.x, f.y, f.z, t.x, t.y, t.z]
    }

    /// W_ext^w: the external wrench on the hand (force N, torque about the sensor's origin
    /// N·m, world frame) from this tick's `reading` (sensor frame, filtered or not), the
    /// sensor's rotation `r` (sensor → world) and its `twist` (as [`Compensator::predicted`]).
    pub fn external(&mut self, reading: &Wrench, r: &Matrix3<f64>, twist: &[f64; 6]) -> [f64; 6] {
        let pred = self.predicted(r, twist);
        let cal = &self.calibration;
        let f = Vector3::from(reading.force) - Vector3::from(cal.force_offset_n);
        let t = Vector3::from(reading.torque) - Vector3::from(cal.torque_offset_nm);
        let (f, t) = (r * f, r * t);
        [
            -f.x - pred[0],
            -f.y - pred[1],
            -f.z - pred[2],
            -t.x - pred[3],
            -t.y - pred[4],
            -t.z - pred[5],
        ]
    }

    /// [`Compensator::external`] with the rotation and twist of the sensor's frame as the
    /// controller computes it (`pose.rotation` and `twist` = J·q̇).
    pub fn external_at(&mut self, reading: &Wrench, frame: &FrameState) -> [f64; 6] {
        let r = *frame.pose.rotation.to_rotation_matrix().matrix();
        let t = &frame.twist;
        self.external(reading, &r, &[t[0], t[1], t[2], t[3], t[4], t[5]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, UnitQuaternion};

    fn calibration() -> Calibration {
        Calibration {
            mass_kg: 1.2,
            com_sensor_m: [0.01, -0.02, 0.08],
            gravity_m_s2: STANDARD_GRAVITY,
            force_offset_n: [0.3, -0.2, 0.5],
            torque_offset_nm: [0.01, 0.02, -0.03],
        }
    }

    fn rotations() -> Vec<Matrix3<f64>> {
        (0..12)
            .map(|i| {
                let a = f64::from(i);
                *Rotation3::from_euler_angles(0.7 * a, -0.4 * a + 0.3, 1.1 * a).matrix()
            })
            .collect()
    }

    fn add(a: &Wrench, f: Vector3<f64>, t: Vector3<f64>) -> Wrench {
        Wrench {
            force: (Vector3::from(a.force) + f).into(),
            torque: (Vector3::from(a.torque) + t).into(),
        }
    }

    #[test]
    fn static_poses_give_no_external_wrench() {
        let cal = calibration();
        for r in rotations() {
            let mut c = Compensator::new(cal.clone(), 0.002).unwrap();
            let reading = cal.static_reading(&r);
            for _ in 0..3 {
                let w = c.external(&reading, &r, &[0.0; 6]);
                assert!(w.iter().all(|v| v.abs() < 1e-12), "{w:?}");
            }
        }
    }

    #[test]
    fn an_external_force_in_the_world_is_recovered() {
        let cal = calibration();
        // The operator pushes the hand with 5 N along (1, −2, −3)/‖·‖ at a point 0.1 m beyond
        // the sensor along its z: the torque about the sensor's origin is p × F.
        let f_ext = Vector3::new(1.0, -2.0, -3.0).normalize() * 5.0;
        for r in rotations() {
            let p = r * Vector3::new(0.0, 0.0, 0.1);
            let t_ext = p.cross(&f_ext);
            // The wrist then carries the weight and takes the push: reading = rest − Rᵀ·W_ext.
            let rt = r.transpose();
            let reading = add(&cal.static_reading(&r), -(rt * f_ext), -(rt * t_ext));
            let mut c = Compensator::new(cal.clone(), 0.002).unwrap();
            let w = c.external(&reading, &r, &[0.0; 6]);
            for k in 0..3 {
                assert!((w[k] - f_ext[k]).abs() < 1e-12, "force {w:?}");
                assert!((w[3 + k] - t_ext[k]).abs() < 1e-12, "torque {w:?}");
            }
        }
    }

    #[test]
    fn a_constant_acceleration_is_removed() {
        // The sensor translates with constant acceleration a (no rotation): the wrist pushes
        // the hand with m(a − g) and its torque c × m(a − g).
        let cal = calibration();
        let dt = 0.002;
        let r = *Rotation3::from_euler_angles(0.4, -0.9, 0.2).matrix();
        let a = Vector3::new(2.0, -1.0, 3.0);
        let mut c = Compensator::new(cal.clone(), dt).unwrap();
        let com = r * Vector3::from(cal.com_sensor_m);
        let uncompensated_max = (cal.mass_kg * a).norm();
        for k in 0..50 {
            let v = a * (f64::from(k) * dt);
            let f = cal.mass_kg * (a - Vector3::from(cal.gravity_m_s2));
            let t = com.cross(&f);
            let rt = r.transpose();
            let reading = Wrench {
                force: (rt * f + Vector3::from(cal.force_offset_n)).into(),
                torque: (rt * t + Vector3::from(cal.torque_offset_nm)).into(),
            };
            let w = c.external(&reading, &r, &[v.x, v.y, v.z, 0.0, 0.0, 0.0]);
            if k == 0 {
                // No previous velocity: no acceleration is assumed, so the first tick shows
                // m·a (and no spike of m·v/Δt).
                let fw = Vector3::new(w[0], w[1], w[2]);
                assert!((fw.norm() - uncompensated_max).abs() < 1e-9, "{w:?}");
                continue;
            }
            assert!(w.iter().all(|x| x.abs() < 1e-9), "tick {k}: {w:?}");
        }
    }

    #[test]
    fn a_rotation_at_constant_rate_is_removed() {
        // The sensor spins about the world z through its origin at ω: the CoM circles with
        // centripetal acceleration ω × (ω × c), which Alg. 5 sees by differencing.
        let cal = calibration();
        let dt = 0.001;
        let omega = Vector3::new(0.0, 0.0, 1.5);
        let mut c = Compensator::new(cal.clone(), dt).unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..200 {
            let angle = omega.z * f64::from(k) * dt;
            let r = *(UnitQuaternion::from_euler_angles(0.0, 0.0, angle)
                * UnitQuaternion::from_euler_angles(0.3, 0.5, 0.0))
            .to_rotation_matrix()
            .matrix();
            let com = r * Vector3::from(cal.com_sensor_m);
            let acc = omega.cross(&omega.cross(&com));
            let f = cal.mass_kg * (acc - Vector3::from(cal.gravity_m_s2));
            let rt = r.transpose();
            let reading = Wrench {
                force: (rt * f + Vector3::from(cal.force_offset_n)).into(),
                torque: (rt * com.cross(&f) + Vector3::from(cal.torque_offset_nm)).into(),
            };
            let w = c.external(&reading, &r, &[0.0, 0.0, 0.0, 0.0, 0.0, omega.z]);
            if k > 0 {
                worst = w.iter().fold(worst, |m, x| m.max(x.abs()));
            }
        }
        // The backward difference lags the rotating acceleration by half a tick: an error of
        // the order m·|ω|³·|c|·Δt/2 (≈ 1.7e-4 N here); without compensation it is m·|g|.
        let c_norm = Vector3::from(cal.com_sensor_m).norm();
        let bound = cal.mass_kg * omega.z.powi(3) * c_norm * dt;
        assert!(worst < bound, "{worst} ≥ {bound}");
    }

    #[test]
    fn bad_settings_are_refused() {
        let mut cal = calibration();
        cal.mass_kg = -1.0;
        assert_eq!(
            Compensator::new(cal.clone(), 0.002).unwrap_err(),
            CompensationError::NegativeMass(-1.0)
        );
        cal.mass_kg = 1.0;
        cal.com_sensor_m[1] = f64::NAN;
        assert!(matches!(
            Compensator::new(cal, 0.002),
            Err(CompensationError::NotFinite("the centre of mass"))
        ));
        assert!(Compensator::new(calibration(), 0.0).is_err());
    }
}
