//! Quaternion DMP (thesis Eq. 2.22–2.26) in log space: η = log(Q·Q₀⁻¹).
//!
//! The demonstrated orientations become η_d = log(Q_d·Q_d0⁻¹) (a vector space, exact near the
//! identity where every motion starts: see [`crate::quat`]); a 3-DoF positional DMP learns them
//! with start 0 and goal η_g. For a new start Q₀ and goal Q_g it runs toward η_g = log(Q_g·Q₀⁻¹)
//! (Eq. 2.23–2.24), and the orientation is Q = exp(η_x)·Q₀ — a unit quaternion by construction,
//! reaching Q_g at x = 1. A component of η_g that is ≈ 0 in the demonstration (rotation about
//! one axis) uses the unscaled form, as in [`super::position`].

use nalgebra::{UnitQuaternion, Vector3};

use super::position::{Dmp, FitError, FitOptions, Sample};
use crate::quat;

/// A quaternion DMP.
#[derive(Debug, Clone, PartialEq)]
pub struct QuatDmp {
    eta: Dmp,
    demo_start: UnitQuaternion<f64>,
    demo_goal: UnitQuaternion<f64>,
    start: UnitQuaternion<f64>,
    goal: UnitQuaternion<f64>,
    sample: Sample,
}

/// Orientation reference: Q, and η, η̇, η̈ relative to the start, and ω.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientationSample {
    /// Q = exp(η)·Q₀.
    pub q: UnitQuaternion<f64>,
    /// η = log(Q·Q₀⁻¹).
    pub eta: Vector3<f64>,
    /// η̇.
    pub eta_dot: Vector3<f64>,
    /// η̈.
    pub eta_ddot: Vector3<f64>,
    /// Angular velocity ω = J(η)·η̇ (world frame).
    pub omega: Vector3<f64>,
}

impl QuatDmp {
    /// Fits to demonstrated orientations at `times`.
    pub fn fit(
        times: &[f64],
        orientations: &[UnitQuaternion<f64>],
        options: FitOptions,
    ) -> Result<Self, FitError> {
        let first = orientations
            .first()
            .copied()
            .unwrap_or_else(UnitQuaternion::identity);
        let etas: Vec<Vec<f64>> = orientations
            .iter()
            .map(|q| quat::log(&(q * first.inverse())).as_slice().to_vec())
            .collect();
        let eta = Dmp::fit(times, &etas, options)?;
        let last = orientations.last().copied().unwrap_or(first);
        Ok(QuatDmp {
            eta,
            demo_start: first,
            demo_goal: last,
            start: first,
            goal: last,
            sample: Sample::zeros(3),
        })
    }

    /// From a stored η-DMP and the demonstrated start and goal.
    pub fn from_parts(
        eta: Dmp,
        demo_start: UnitQuaternion<f64>,
        demo_goal: UnitQuaternion<f64>,
    ) -> Option<Self> {
        (eta.dof() == 3).then(|| QuatDmp {
            eta,
            demo_start,
            demo_goal,
            start: demo_start,
            goal: demo_goal,
            sample: Sample::zeros(3),
        })
    }

    /// The η-space DMP.
    pub fn eta_dmp(&self) -> &Dmp {
        &self.eta
    }

    /// Demonstrated start and goal orientations.
    pub fn demo_ends(&self) -> (UnitQuaternion<f64>, UnitQuaternion<f64>) {
        (self.demo_start, self.demo_goal)
    }

    /// Sets the start Q₀ and goal Q_g.
    pub fn set_start_goal(&mut self, start: UnitQuaternion<f64>, goal: UnitQuaternion<f64>) {
        self.start = start;
        self.goal = goal;
        let eta_g = quat::log(&(goal * start.inverse()));
        self.eta.set_start(&[0.0; 3]);
        self.eta.set_goal(eta_g.as_slice());
    }

    /// Start in use.
    pub fn start(&self) -> UnitQuaternion<f64> {
        self.start
    }

    /// Goal in use.
    pub fn goal(&self) -> UnitQuaternion<f64> {
        self.goal
    }

    /// The reference at phase x with rates ẋ, ẍ. Allocates nothing.
    pub fn eval(&mut self, x: f64, xd: f64, xdd: f64) -> OrientationSample {
        self.eta.eval(x, xd, xdd, &mut self.sample);
        let s = &self.sample;
        let eta = Vector3::new(s.y[0], s.y[1], s.y[2]);
        let eta_dot = Vector3::new(s.yd[0], s.yd[1], s.yd[2]);
        let eta_ddot = Vector3::new(s.ydd[0], s.ydd[1], s.ydd[2]);
        OrientationSample {
            q: quat::exp(&eta) * self.start,
            eta,
            eta_dot,
            eta_ddot,
            omega: quat::omega_from_eta_rate(&eta) * eta_dot,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Unit;

    fn demo() -> (Vec<f64>, Vec<UnitQuaternion<f64>>) {
        let times: Vec<f64> = (0..=2500).map(|k| k as f64 * 0.002).collect();
        let q0 = UnitQuaternion::from_euler_angles(0.2, -0.3, 0.5);
        let axis = Unit::new_normalize(Vector3::new(0.2, 1.0, 0.3));
        let qs = times
            .iter()
            .map(|t| {
                let s = t / 5.0;
                let mj = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
                UnitQuaternion::from_axis_angle(&axis, 1.2 * mj)
                    * UnitQuaternion::from_euler_angles(0.1 * (3.0 * s).sin(), 0.0, 0.0)
                    * q0
            })
            .collect();
        (times, qs)
    }

    #[test]
    fn reproduces_the_demonstration_and_reaches_the_goal_on_the_unit_sphere() {
        let (t, qs) = demo();
        let mut dmp = QuatDmp::fit(&t, &qs, FitOptions::default()).unwrap();
        let mut worst: f64 = 0.0;
        for (k, q) in qs.iter().enumerate().step_by(25) {
            let s = dmp.eval(t[k] / 5.0, 0.2, 0.0);
            assert!((s.q.quaternion().norm() - 1.0).abs() < 1e-12);
            worst = worst.max(s.q.angle_to(q));
        }
        assert!(
            worst < 0.012,
            "worst angle error {worst} rad over a 1.2 rad motion"
        );
        // A new start and goal: still on the sphere, reaches Q_g exactly.
        let start = UnitQuaternion::from_euler_angles(-0.4, 0.1, 0.0);
        let goal = UnitQuaternion::from_euler_angles(0.3, 0.6, -0.9);
        dmp.set_start_goal(start, goal);
        assert!(dmp.eval(0.0, 0.2, 0.0).q.angle_to(&start) < 1e-12);
        for k in 0..=50 {
            let s = dmp.eval(k as f64 / 50.0, 0.2, 0.0);
            assert!((s.q.quaternion().norm() - 1.0).abs() < 1e-12);
        }
        assert!(dmp.eval(1.0, 0.2, 0.0).q.angle_to(&goal) < 1e-12);
    }

    #[test]
    fn angular_velocity_matches_finite_differences_of_the_orientation() {
        let (t, qs) = demo();
        let mut dmp = QuatDmp::fit(&t, &qs, FitOptions::default()).unwrap();
        let tau = 5.0;
        let h = 1e-6;
        for k in 1..20 {
            let x = k as f64 / 20.0;
            let s = dmp.eval(x, 1.0 / tau, 0.0);
            let (a, b) = (
                dmp.eval(x + h / tau, 1.0 / tau, 0.0).q,
                dmp.eval(x - h / tau, 1.0 / tau, 0.0).q,
            );
            let w = (a * b.inverse()).scaled_axis() / (2.0 * h);
            assert!((w - s.omega).norm() < 1e-6, "{w} vs {}", s.omega);
        }
    }
}
