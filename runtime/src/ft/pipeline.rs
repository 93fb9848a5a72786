//! The wrist F/T signal path of a run, as Alg. 4–5 compose it: MuJoCo's ideal wrench through the
//! sensor model ([`SensorModel`]), a Butterworth low-pass on the wrench and on the joint
//! positions and velocities ([`LowPass`]), and the external wrench on the hand: with a
//! calibration, gravity and motion compensation ([`Compensator`], at the filtered q and q̇);
//! without one, the filtered wrench tared at the first tick (the hand's weight at the start pose
//! removed, its change with orientation and its inertia not).
//!
//! [`FtPipeline::process`] is one tick; the runner calls it before the controller's tick and
//! hands the result on: `ft_sensor` sources read [`FtEstimate::external`], and the controller's
//! `force.measured` tasks see [`FtEstimate::compensated`] as the sensor's reading — what the
//! sensor would read if the hand had no mass and the sensor no offset, so a zero force
//! reference in free space does nothing.

use nalgebra::Vector3;
use thiserror::Error;

use super::calibration::CalibrationFile;
use super::compensation::{Calibration, CompensationError, Compensator};
use super::filter::{Butterworth, FilterError, LowPass};
use super::sensor::{SensorError, SensorModel, SensorModelSettings};
use crate::controller::Frame;
use crate::robot::{RobotState, Wrench};
use crate::task::FrameState;

/// The default low-pass cutoff, Hz. A 5th-order Butterworth at 100 Hz delays a slow signal by
/// about 5 ms (its group delay at low frequency, `the_default_filter_delays_by_about_five_ms`).
/// The thesis reports about 10 ms for its filter (Sec. 3.3.1, Fig. 3.6), which is 50 Hz here;
/// but with that lag and no calibration, the hand's own inertia, read as a push, drives the
/// admittance: `taskc teach` with `examples/operators/nudge.op` ends 10 cm off its target at
/// 50 Hz (and 15 cm at 20 Hz), 4 mm at 100 Hz. With a calibration 50 Hz works as well.
pub const DEFAULT_CUTOFF_HZ: f64 = 100.0;

/// The low-pass of the signal path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterSettings {
    /// Butterworth order (the thesis: 5).
    pub order: usize,
    /// Cutoff, Hz; `None`: [`DEFAULT_CUTOFF_HZ`], or a quarter of the control rate when that is
    /// lower (a slow loop cannot filter at 100 Hz).
    pub cutoff_hz: Option<f64>,
}

impl Default for FilterSettings {
    fn default() -> Self {
        FilterSettings {
            order: super::DEFAULT_ORDER,
            cutoff_hz: None,
        }
    }
}

impl FilterSettings {
    /// The cutoff at a control rate of `rate_hz`.
    pub fn cutoff_at(&self, rate_hz: f64) -> f64 {
        self.cutoff_hz
            .unwrap_or_else(|| DEFAULT_CUTOFF_HZ.min(rate_hz / 4.0))
    }
}

/// How a run reads its wrist F/T sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct FtSettings {
    /// The sensor model (default the ATI Mini45's, [`SensorModelSettings::mini45`]).
    pub sensor: SensorModelSettings,
    /// The seed of its noise and drift.
    pub seed: u64,
    /// The low-pass on wrench, q and q̇ (`None`: unfiltered).
    pub filter: Option<FilterSettings>,
    /// The hand beyond the sensor, for gravity and motion compensation (`None`: the tare).
    pub calibration: Option<Calibration>,
}

impl Default for FtSettings {
    fn default() -> Self {
        FtSettings {
            sensor: SensorModelSettings::mini45(),
            seed: 0,
            filter: Some(FilterSettings::default()),
            calibration: None,
        }
    }
}

impl FtSettings {
    /// An ideal sensor, unfiltered, tared: the wrench as MuJoCo computes it.
    pub fn ideal() -> Self {
        FtSettings {
            sensor: SensorModelSettings::ideal(),
            seed: 0,
            filter: None,
            calibration: None,
        }
    }

    /// With the calibration of `file`.
    pub fn with_calibration_file(mut self, file: &CalibrationFile) -> Self {
        self.calibration = Some(file.calibration());
        self
    }

    /// One line: what the signal path does.
    pub fn describe(&self) -> String {
        let sensor = if self.sensor == SensorModelSettings::ideal() {
            "ideal sensor".to_string()
        } else if self.sensor == SensorModelSettings::mini45() {
            format!("Mini45 sensor model (seed {})", self.seed)
        } else {
            format!("custom sensor model (seed {})", self.seed)
        };
        let filter = match self.filter {
            Some(f) => match f.cutoff_hz {
                Some(hz) => format!(
                    "order-{} Butterworth at {hz} Hz on wrench, q and q̇",
                    f.order
                ),
                None => format!(
                    "order-{} Butterworth at {DEFAULT_CUTOFF_HZ} Hz (at most a quarter of the rate) on wrench, q and q̇",
                    f.order
                ),
            },
            None => "unfiltered".into(),
        };
        let compensation = match &self.calibration {
            Some(c) => format!(
                "gravity and motion compensated ({:.3} kg beyond the sensor)",
                c.mass_kg
            ),
            None => "tared at the first tick (no calibration: `taskc calibrate`)".into(),
        };
        format!("{sensor}, {filter}, {compensation}")
    }
}

/// Why a signal path could not be built.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FtError {
    /// The sensor model's settings.
    #[error("F/T sensor model: {0}")]
    Sensor(#[from] SensorError),
    /// The low-pass.
    #[error("F/T low-pass: {0}")]
    Filter(#[from] FilterError),
    /// The calibration.
    #[error("F/T calibration: {0}")]
    Compensation(#[from] CompensationError),
}

/// One tick of the signal path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FtEstimate {
    /// The sensor model's reading (sensor frame).
    pub reading: Wrench,
    /// It, low-passed.
    pub filtered: Wrench,
    /// The external wrench on the hand, world frame, `[fx fy fz τx τy τz]`, torque about the
    /// sensor's origin (pushing the hand down is −z).
    pub external: [f64; 6],
    /// What the sensor would read with a massless hand and no offset (sensor frame, at the
    /// physical pose): `Rᵀ·(−external)`.
    pub compensated: Wrench,
}

/// The signal path's state: the sensor's noise and drift, the filters, the compensation's last
/// velocity or the tare.
#[derive(Debug)]
pub struct FtPipeline {
    settings: FtSettings,
    sensor: SensorModel,
    wrench_lp: Option<LowPass>,
    q_lp: Option<LowPass>,
    qd_lp: Option<LowPass>,
    compensator: Option<Compensator>,
    /// The sensor frame at the filtered q (scratch).
    frame: FrameState,
    q: Vec<f64>,
    qd: Vec<f64>,
    w: [f64; 6],
    /// Without a calibration: the first tick's world wrench.
    tare: Option<[f64; 6]>,
    last: Option<FtEstimate>,
}

impl FtPipeline {
    /// The signal path of a robot with `joints` joints ticked every `dt` seconds.
    pub fn new(settings: FtSettings, dt: f64, joints: usize) -> Result<Self, FtError> {
        let sensor = SensorModel::new(settings.sensor.clone(), dt, settings.seed)?;
        let lp = |channels: usize| -> Result<Option<LowPass>, FtError> {
            match settings.filter {
                Some(f) => {
                    let design = Butterworth::new(f.order, f.cutoff_at(1.0 / dt), 1.0 / dt)?;
                    Ok(Some(LowPass::new(design, channels)?))
                }
                None => Ok(None),
            }
        };
        let compensator = match &settings.calibration {
            Some(c) => Some(Compensator::new(c.clone(), dt)?),
            None => None,
        };
        Ok(FtPipeline {
            wrench_lp: lp(6)?,
            q_lp: lp(joints)?,
            qd_lp: lp(joints)?,
            compensator,
            sensor,
            frame: FrameState::new(joints),
            q: vec![0.0; joints],
            qd: vec![0.0; joints],
            w: [0.0; 6],
            tare: None,
            last: None,
            settings,
        })
    }

    /// Its settings.
    pub fn settings(&self) -> &FtSettings {
        &self.settings
    }

    /// The last tick's estimate.
    pub fn last(&self) -> Option<&FtEstimate> {
        self.last.as_ref()
    }

    /// One tick: the state's ideal wrench (sensor frame; `None` without a sensor) through the
    /// sensor model and the filters, and the external wrench at the sensor frame `sensor`'s pose
    /// for the filtered q and q̇. A sample the filters refuse (not finite) leaves them as they
    /// were and gives no estimate.
    pub fn process(&mut self, state: &RobotState, sensor: &Frame) -> Option<FtEstimate> {
        let ideal = state.wrench?;
        let reading = self.sensor.read(&ideal);
        self.w[..3].copy_from_slice(&reading.force);
        self.w[3..].copy_from_slice(&reading.torque);
        let n = self.q.len().min(state.q.len()).min(state.qd.len());
        self.q[..n].copy_from_slice(&state.q[..n]);
        self.qd[..n].copy_from_slice(&state.qd[..n]);
        for (lp, x) in [
            (&mut self.wrench_lp, &mut self.w[..]),
            (&mut self.q_lp, &mut self.q[..]),
            (&mut self.qd_lp, &mut self.qd[..]),
        ] {
            if let Some(lp) = lp
                && lp.filter_in_place(x).is_err()
            {
                self.last = None;
                return None;
            }
        }
        let filtered = Wrench {
            force: [self.w[0], self.w[1], self.w[2]],
            torque: [self.w[3], self.w[4], self.w[5]],
        };
        match sensor
            .kinematics
            .pose_and_jacobian(&self.q, &mut self.frame.jacobian)
        {
            Ok(pose) => self.frame.pose = pose,
            Err(_) => {
                self.last = None;
                return None;
            }
        }
        self.frame.update_derived(&self.qd);
        let r = self.frame.pose.rotation;
        let external = match &mut self.compensator {
            Some(c) => c.external_at(&filtered, &self.frame),
            None => {
                let f = r * Vector3::from(filtered.force);
                let t = r * Vector3::from(filtered.torque);
                let now = [f.x, f.y, f.z, t.x, t.y, t.z];
                let tare = *self.tare.get_or_insert(now);
                std::array::from_fn(|k| -(now[k] - tare[k]))
            }
        };
        let f = r.inverse() * Vector3::new(-external[0], -external[1], -external[2]);
        let t = r.inverse() * Vector3::new(-external[3], -external[4], -external[5]);
        let estimate = FtEstimate {
            reading,
            filtered,
            external,
            compensated: Wrench {
                force: [f.x, f.y, f.z],
                torque: [t.x, t.y, t.z],
            },
        };
        self.last = Some(estimate);
        Some(estimate)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn the_default_filter_delays_by_about_five_ms() {
        let design = Butterworth::new(5, DEFAULT_CUTOFF_HZ, 500.0).unwrap();
        // Group delay at 1 Hz from the phase slope: −dφ/dω.
        let (f1, f2) = (0.9, 1.1);
        let phase = |f: f64| design.response(f).arg();
        let delay = -(phase(f2) - phase(f1)) / (2.0 * std::f64::consts::PI * (f2 - f1));
        assert!((0.004..0.006).contains(&delay), "{delay} s");
    }
}
