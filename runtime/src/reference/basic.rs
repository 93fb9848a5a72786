//! The simplest references: a constant, the state at start, a fixed pose goal, a closure of time.

use std::fmt::Debug;

use nalgebra::{UnitQuaternion, Vector3};

use super::{RefSample, Reference};
use crate::quat;

/// A constant value with zero rate and acceleration (`0` for a damping task).
#[derive(Debug, Clone, PartialEq)]
pub struct Constant(pub Vec<f64>);

impl Reference for Constant {
    fn sample(&mut self, _t: f64, out: &mut RefSample) {
        crate::kernels::copy(&mut out.value, &self.0);
        out.rate.fill(0.0);
        out.accel.fill(0.0);
    }
}

/// Holds the task's state at start (`init`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Init(Vec<f64>);

impl Reference for Init {
    fn start(&mut self, xi0: &[f64], _orientation0: Option<&UnitQuaternion<f64>>) {
        self.0 = xi0.to_vec();
    }
    fn sample(&mut self, _t: f64, out: &mut RefSample) {
        crate::kernels::copy(&mut out.value, &self.0);
        out.rate.fill(0.0);
        out.accel.fill(0.0);
    }
}

/// A fixed goal pose in the world frame; its orientation becomes η_g = log(Q_g·Q₀⁻¹) at start.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseGoal {
    /// Goal position, m.
    pub position: Vector3<f64>,
    /// Goal orientation.
    pub orientation: UnitQuaternion<f64>,
    eta: Vector3<f64>,
}

impl PoseGoal {
    /// The goal (position, orientation) in the world frame.
    pub fn new(position: Vector3<f64>, orientation: UnitQuaternion<f64>) -> Self {
        PoseGoal {
            position,
            orientation,
            eta: Vector3::zeros(),
        }
    }
}

impl Reference for PoseGoal {
    fn start(&mut self, _xi0: &[f64], orientation0: Option<&UnitQuaternion<f64>>) {
        let q0 = orientation0
            .copied()
            .unwrap_or_else(UnitQuaternion::identity);
        self.eta = quat::log(&(self.orientation * q0.inverse()));
    }
    fn sample(&mut self, _t: f64, out: &mut RefSample) {
        out.value[..3].copy_from_slice(self.position.as_slice());
        out.value[3..6].copy_from_slice(self.eta.as_slice());
        out.rate.fill(0.0);
        out.accel.fill(0.0);
    }
}

/// The function behind a [`FnReference`]: writes ξ_r, ξ̇_r, ξ̈_r at time t.
pub type RefFn = Box<dyn FnMut(f64, &mut RefSample) + Send>;

/// A reference computed by a function of time (the language's expressions of `t`, circles,
/// lines): it writes ξ_r, ξ̇_r, ξ̈_r.
pub struct FnReference(pub RefFn);

impl Debug for FnReference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FnReference(..)")
    }
}

impl Reference for FnReference {
    fn sample(&mut self, t: f64, out: &mut RefSample) {
        (self.0)(t, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_goal_expresses_the_goal_orientation_relative_to_the_start() {
        let q0 = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3);
        let goal = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.8);
        let mut r = PoseGoal::new(Vector3::new(1.0, 2.0, 3.0), goal);
        r.start(&[0.0; 6], Some(&q0));
        let mut s = RefSample::zeros(6);
        r.sample(0.0, &mut s);
        let eta = Vector3::new(s.value[3], s.value[4], s.value[5]);
        let back = quat::exp(&eta) * q0;
        assert!(back.angle_to(&goal) < 1e-12);
        assert_eq!(&s.value[..3], &[1.0, 2.0, 3.0]);
    }
}
