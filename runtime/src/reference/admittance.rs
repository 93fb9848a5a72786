//! Admittance (`ft_sensor` in the language): the external wrench on the end-effector becomes the
//! task's reference motion.
//!
//! The wrench comes from a [`SharedWrench`] slot that the runner writes once per tick, before
//! the controller's tick ([`crate::wrench::external_wrench_estimate`]): world frame,
//! `[fx fy fz τx τy τz]`, the wrench a person applies on the gripper (pushing it down is −z).
//! First each part passes its dead-band (thesis Alg. 4, lines 5–16): below `f_th` the force
//! counts as zero, above it only the excess counts, along the force's direction,
//! `f_db = (‖f‖ − f_th)·f/‖f‖` (the same for the torque with `τ_th`). Then, by level:
//!
//! - **velocity** (Alg. 4, Eq. 2.60): the rates are `ṗ_r = A_f·f_db`, `ω_r = A_τ·τ_db`; the
//!   reference acceleration is reported as zero (Alg. 4 gives a velocity only). A D-only task
//!   (Table 3.1, gains (0, 80, 0)) follows the rate.
//! - **acceleration** (Sec. 4.1): `M·ẍ_r + D·ẋ_r = W_db`, an apparent mass (inertia) and
//!   damping per part, so the rate changes continuously and reaches `W_db/D` with time constant
//!   `M/D`. Each tick integrates it exactly for the wrench held over the tick,
//!   `ẋ ← ẋ_ss + (ẋ − ẋ_ss)·e^(−Δt·D/M)`, `ẋ_ss = W_db/D` (stable for every M, D, Δt); its
//!   change per tick is at most `Δt·‖W_db‖/M`.
//!
//! The value integrates the rate (`p ← p + ṗ·Δt`, `Q ← exp(ω·Δt)·Q`) from the task's state at
//! start, so a task with a position gain K holds where the push left it. The task's full space
//! is `[p; η]`, η = log(Q·Q₀⁻¹) (`crate::task`): the reference gives `η_r = log(Q_r·Q₀⁻¹)`,
//! `η̇_r = J_l⁻¹(η_r)·ω_r` and `η̈_r ≈ J_l⁻¹(η_r)·ω̇_r` (the J̇ term dropped). A
//! `cartesian.position` task selects the force part, `cartesian.orientation` the torque part.

use std::sync::{Arc, Mutex, MutexGuard};

use nalgebra::{UnitQuaternion, Vector3};

use super::{RefSample, Reference};
use crate::quat;

/// The external wrench on the end-effector, world frame: `[fx fy fz τx τy τz]`, N and N·m,
/// the torque about `point`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WrenchEstimate {
    /// Force then torque.
    pub wrench: [f64; 6],
    /// The point the torque is taken about (world frame, m): the F/T sensor's origin. An
    /// admittance moves it to its task frame's origin, `τ_frame = τ + (point − p_frame) × f`,
    /// so a push at the grasp point is a force there and not a twist (a 10 N push 18 cm beyond
    /// the sensor would read as 1.8 N·m about it).
    pub point: [f64; 3],
}

/// The slot the runner writes the external wrench estimate into and admittance references read
/// (state: a plan swap keeps it, like the [`super::SharedClock`]).
pub type SharedWrench = Arc<Mutex<WrenchEstimate>>;

/// A new slot holding a zero wrench.
pub fn shared_wrench() -> SharedWrench {
    Arc::new(Mutex::new(WrenchEstimate::default()))
}

/// The estimate behind `slot`, locked (a panic elsewhere cannot leave six numbers
/// half-written in a way that matters: the next tick overwrites them).
pub fn lock_wrench(slot: &SharedWrench) -> MutexGuard<'_, WrenchEstimate> {
    slot.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Where the wrench enters the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdmittanceLevel {
    /// Alg. 4: rate = A·W_db.
    Velocity,
    /// Sec. 4.1: M·ẍ + D·ẋ = W_db.
    Acceleration,
}

/// The settings of an admittance, SI; index 0 is the force part, 1 the torque part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmittanceSettings {
    /// The level.
    pub level: AdmittanceLevel,
    /// Dead-bands f_th (N), τ_th (N·m).
    pub deadband: [f64; 2],
    /// Velocity level: A_f (m/(N·s)), A_τ (rad/(N·m·s)).
    pub admittance: [f64; 2],
    /// Acceleration level: apparent mass (kg) and rotational inertia (kg·m²).
    pub inertia: [f64; 2],
    /// Acceleration level: apparent damping (N·s/m, N·m·s/rad).
    pub damping: [f64; 2],
}

/// `(‖v‖ − threshold)·v/‖v‖` above the dead-band, zero within it (Alg. 4, lines 7–16).
pub fn deadband(v: &Vector3<f64>, threshold: f64) -> Vector3<f64> {
    let n = v.norm();
    if n > threshold && n > 0.0 {
        v * ((n - threshold) / n)
    } else {
        Vector3::zeros()
    }
}

/// The admittance reference of an `ft_sensor` source.
#[derive(Debug, Clone)]
pub struct Admittance {
    settings: AdmittanceSettings,
    wrench: SharedWrench,
    /// p_r, ṗ_r, p̈_r.
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    accel: Vector3<f64>,
    /// Q_r, ω_r, ω̇_r (world frame).
    orientation: UnitQuaternion<f64>,
    omega: Vector3<f64>,
    omega_dot: Vector3<f64>,
    /// The frame's orientation origin Q₀.
    origin: UnitQuaternion<f64>,
    /// The task frame's origin at the last tick (world frame; the virtual robot's).
    frame: Option<Vector3<f64>>,
    last_t: Option<f64>,
}

impl Admittance {
    /// An admittance with `settings`, reading the wrench from `wrench`.
    pub fn new(settings: AdmittanceSettings, wrench: SharedWrench) -> Self {
        Admittance {
            settings,
            wrench,
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            accel: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
            omega: Vector3::zeros(),
            omega_dot: Vector3::zeros(),
            origin: UnitQuaternion::identity(),
            frame: None,
            last_t: None,
        }
    }

    /// The reference's world-frame rates: ṗ_r and ω_r.
    pub fn rates(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.velocity, self.omega)
    }

    /// One part's rate and acceleration after `dt` under the dead-banded `w`.
    fn step_part(&self, part: usize, w: &Vector3<f64>, rate: &Vector3<f64>, dt: f64) -> Step {
        let s = &self.settings;
        match s.level {
            AdmittanceLevel::Velocity => Step {
                rate: w * s.admittance[part],
                accel: Vector3::zeros(),
            },
            AdmittanceLevel::Acceleration => {
                let (m, d) = (s.inertia[part], s.damping[part]);
                let steady = w / d;
                let rate = steady + (rate - steady) * (-dt * d / m).exp();
                Step {
                    accel: (w - rate * d) / m,
                    rate,
                }
            }
        }
    }
}

struct Step {
    rate: Vector3<f64>,
    accel: Vector3<f64>,
}

impl Reference for Admittance {
    fn observe(&mut self, xi: &[f64]) {
        // A Cartesian task's state is [p; η]: p is its frame's origin.
        if let [x, y, z, ..] = xi {
            self.frame = Some(Vector3::new(*x, *y, *z));
        }
    }

    fn start(&mut self, xi0: &[f64], orientation0: Option<&UnitQuaternion<f64>>) {
        let at = |k: usize| xi0.get(k).copied().unwrap_or(0.0);
        self.position = Vector3::new(at(0), at(1), at(2));
        self.origin = orientation0
            .copied()
            .unwrap_or_else(UnitQuaternion::identity);
        self.orientation = quat::exp(&Vector3::new(at(3), at(4), at(5))) * self.origin;
        self.velocity = Vector3::zeros();
        self.accel = Vector3::zeros();
        self.omega = Vector3::zeros();
        self.omega_dot = Vector3::zeros();
        self.last_t = None;
    }

    fn sample(&mut self, t: f64, out: &mut RefSample) {
        let dt = match self.last_t {
            Some(last) if t > last => t - last,
            Some(_) => 0.0,
            None => 0.0,
        };
        if self.last_t.is_none_or(|last| t > last) {
            self.last_t = Some(t);
            let WrenchEstimate { wrench: w, point } = *lock_wrench(&self.wrench);
            let f = Vector3::new(w[0], w[1], w[2]);
            let mut tau = Vector3::new(w[3], w[4], w[5]);
            if let Some(frame) = self.frame {
                tau += (Vector3::from(point) - frame).cross(&f);
            }
            let force = deadband(&f, self.settings.deadband[0]);
            let torque = deadband(&tau, self.settings.deadband[1]);
            let lin = self.step_part(0, &force, &self.velocity, dt);
            let ang = self.step_part(1, &torque, &self.omega, dt);
            if lin.rate.iter().chain(&ang.rate).all(|v| v.is_finite()) {
                self.velocity = lin.rate;
                self.accel = lin.accel;
                self.omega = ang.rate;
                self.omega_dot = ang.accel;
            }
            self.position += self.velocity * dt;
            self.orientation = quat::exp(&(self.omega * dt)) * self.orientation;
        }
        let eta = quat::log(&(self.orientation * self.origin.inverse()));
        let to_eta = quat::eta_rate_from_omega(&eta);
        let eta_rate = to_eta * self.omega;
        let eta_accel = to_eta * self.omega_dot;
        let rows = out.value.len().min(6);
        for k in 0..rows {
            let (v, r, a) = if k < 3 {
                (self.position[k], self.velocity[k], self.accel[k])
            } else {
                (eta[k - 3], eta_rate[k - 3], eta_accel[k - 3])
            };
            out.value[k] = v;
            out.rate[k] = r;
            out.accel[k] = a;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(level: AdmittanceLevel) -> AdmittanceSettings {
        AdmittanceSettings {
            level,
            deadband: [2.0, 0.2],
            admittance: [0.02, 0.3],
            inertia: [2.0, 0.05],
            damping: [20.0, 1.0],
        }
    }

    fn run(level: AdmittanceLevel, w: [f64; 6], ticks: usize) -> (Admittance, RefSample) {
        let slot = shared_wrench();
        let mut r = Admittance::new(settings(level), slot.clone());
        r.start(
            &[0.5, 0.0, 0.8, 0.0, 0.0, 0.0],
            Some(&UnitQuaternion::identity()),
        );
        lock_wrench(&slot).wrench = w;
        let mut s = RefSample::zeros(6);
        for k in 0..ticks {
            r.sample(k as f64 * 0.002, &mut s);
        }
        (r, s)
    }

    #[test]
    fn the_dead_band_removes_its_threshold_along_the_push() {
        let f = deadband(&Vector3::new(3.0, 4.0, 0.0), 2.0);
        assert!((f - Vector3::new(1.8, 2.4, 0.0)).norm() < 1e-12);
        assert_eq!(
            deadband(&Vector3::new(1.0, 1.0, 0.0), 2.0),
            Vector3::zeros()
        );
        assert_eq!(deadband(&Vector3::zeros(), 0.0), Vector3::zeros());
    }

    #[test]
    fn velocity_level_rate_is_admittance_times_the_excess_and_the_value_integrates_it() {
        let (_, s) = run(
            AdmittanceLevel::Velocity,
            [10.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            501,
        );
        assert!((s.rate[0] - 0.02 * 8.0).abs() < 1e-12);
        // 500 steps of 2 ms at 0.16 m/s from x = 0.5.
        assert!((s.value[0] - (0.5 + 0.16)).abs() < 1e-9, "{}", s.value[0]);
        assert_eq!(&s.accel, &[0.0; 6]);
    }

    #[test]
    fn a_torque_turns_about_its_axis() {
        let (r, s) = run(
            AdmittanceLevel::Velocity,
            [0.0, 0.0, 0.0, 0.0, 0.0, 1.2],
            501,
        );
        // ω = 0.3·(1.2 − 0.2) = 0.3 rad/s about z, for 1 s.
        assert!((r.rates().1 - Vector3::new(0.0, 0.0, 0.3)).norm() < 1e-12);
        assert!((s.value[5] - 0.3).abs() < 1e-9, "{}", s.value[5]);
        assert!(s.value[3].abs() < 1e-12 && s.value[4].abs() < 1e-12);
        assert!((s.rate[5] - 0.3).abs() < 1e-9);
    }

    #[test]
    fn acceleration_level_settles_at_the_push_over_the_damping() {
        let (_, s) = run(
            AdmittanceLevel::Acceleration,
            [10.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            2000,
        );
        // M/D = 0.1 s: after 4 s the rate is (10 − 2)/20 = 0.4 m/s to e^-40.
        assert!((s.rate[0] - 0.4).abs() < 1e-12, "{}", s.rate[0]);
        assert!(s.accel[0].abs() < 1e-9);
    }
}
