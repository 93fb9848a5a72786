//! What a real wrist F/T sensor reports for an ideal wrench: offset, drift, noise, saturation.
//!
//! Per axis k (0–5: force x y z in N, torque x y z in N·m, the order of [`crate::wrench`]),
//! reading i of the ideal value wₖ is
//!
//! ```text
//! dₖ[i] = clamp(dₖ[i−1] + rₖ·√Δt·ηₖ[i], −Dₖ, Dₖ),   dₖ[−1] = 0     (drift: a bounded random walk)
//! yₖ[i] = clamp(wₖ + oₖ + dₖ[i] + σₖ·νₖ[i], −Rₖ, Rₖ)                 (offset, noise, saturation)
//! ```
//!
//! with ηₖ, νₖ independent standard normal draws (Box–Muller on a ChaCha8 stream seeded by the
//! caller: the same seed and the same inputs give the same readings), σₖ the noise's standard
//! deviation, oₖ the constant offset, rₖ the drift's intensity (its standard deviation grows as
//! rₖ·√t until it meets the bound Dₖ) and Rₖ the sensing range. A random walk was chosen over a
//! linear drift rate because temperature drift wanders both ways and does not grow without
//! bound during a run; the bound keeps a long run's reading within what a re-tare would remove.
//!
//! Quantization to the sensor's resolution is not modelled: at σ ≥ one resolution step it is
//! hidden in the noise.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

use crate::robot::Wrench;

/// Six values, one per axis: force x y z (N), torque x y z (N·m).
pub type PerAxis = [f64; 6];

/// The axes' names, for messages.
const AXES: [&str; 6] = ["Fx", "Fy", "Fz", "Tx", "Ty", "Tz"];

/// ATI Mini45, calibration SI-290-10: sensing ranges ±290 N (Fx, Fy), ±580 N (Fz), and 10 N·m
/// (the calibration's name, SI-force-torque, gives the torque range; taken for all three torque
/// axes). Force resolution 1/8 N. Source: ATI's published Mini45 calibrations as quoted in a
/// public project's hardware notes (SI-145-5: ±145/290 N, 1/16 N; SI-290-10: ±290/580 N,
/// 1/8 N); ATI's own datasheet page was not reachable from here.
const MINI45_RANGE: PerAxis = [290.0, 290.0, 580.0, 10.0, 10.0, 10.0];

/// Torque per force in the Mini45 SI-290-10's ranges (10 N·m / 290 N): scales the force
/// figures that have no published torque counterpart here.
const TORQUE_PER_FORCE: f64 = 10.0 / 290.0;

/// Why sensor settings were refused.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SensorError {
    /// A setting is NaN or infinite.
    #[error("{setting} of axis {axis} is {value}, not a finite number")]
    NotFinite {
        /// The setting's name.
        setting: &'static str,
        /// The axis (Fx … Tz).
        axis: &'static str,
        /// Its value.
        value: f64,
    },
    /// A standard deviation, drift intensity or drift bound is negative.
    #[error("{setting} of axis {axis} is {value}: it must be zero (none) or positive")]
    Negative {
        /// The setting's name.
        setting: &'static str,
        /// The axis (Fx … Tz).
        axis: &'static str,
        /// Its value.
        value: f64,
    },
    /// A sensing range is zero or negative.
    #[error(
        "sensing range of axis {axis} is {value}: give a positive range, or no saturation at all"
    )]
    Range {
        /// The axis (Fx … Tz).
        axis: &'static str,
        /// Its value.
        value: f64,
    },
    /// The sample period is not a positive finite number.
    #[error("sample period {0} s is not a positive finite number: give the time between readings")]
    SamplePeriod(f64),
}

/// The sensor's imperfections, per axis (see the module doc for the model). As JSON (`taskc run
/// --ft-sensor FILE.json`): the five keys below, each six numbers in the order Fx Fy Fz Tx Ty Tz
/// (N, N·m), `range` `null` for no saturation.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorModelSettings {
    /// σₖ: the standard deviation of the white noise on each reading (N, N·m).
    pub noise_sigma: PerAxis,
    /// oₖ: a constant added to every reading (N, N·m).
    pub offset: PerAxis,
    /// rₖ: the drift's random-walk intensity (N/√s, N·m/√s).
    pub drift_rate: PerAxis,
    /// Dₖ: the drift never exceeds ±Dₖ (N, N·m).
    pub drift_bound: PerAxis,
    /// Rₖ: readings are clipped to ±Rₖ; `None` never clips.
    pub range: Option<PerAxis>,
}

impl SensorModelSettings {
    /// The perfect sensor: every reading is the ideal wrench.
    pub fn ideal() -> Self {
        SensorModelSettings {
            noise_sigma: [0.0; 6],
            offset: [0.0; 6],
            drift_rate: [0.0; 6],
            drift_bound: [0.0; 6],
            range: None,
        }
    }

    /// An ATI Mini45 (SI-290-10), the class of TIAGo's optional wrist F/T sensor.
    ///
    /// - range: ±290, ±290, ±580 N (Fx, Fy, Fz) and ±10 N·m (the SI-290-10 calibration; its name,
    ///   SI-force-torque, gives the torque range, taken for all three torque axes). Source:
    ///   ATI's Mini45 calibrations as quoted in a public project's hardware notes (SI-145-5:
    ///   ±145/290 N, 1/16 N; SI-290-10: ±290/580 N, 1/8 N); ATI's own datasheet was not
    ///   reachable from here, and no torque resolution was found;
    /// - noise σ: 1/8 N, the calibration's force resolution, taken as the noise level (our
    ///   assumption: the resolution ATI quotes is what noise lets one tell apart); torque σ the
    ///   same figure scaled by the torque-to-force range ratio, 1/8 · 10/290 ≈ 0.0043 N·m
    ///   (no torque resolution was found; an assumption, not a datasheet value);
    /// - offset: zero — a unit's offset is what its bias (tare) removes, and no datasheet
    ///   gives one; set it from a calibration (thesis Sec. 3.2.1's F/T offsets) when known;
    /// - drift: bound 1 N, the size of the slow, configuration-dependent error the thesis saw
    ///   on the real sensor after a motion (Sec. 3.3.1: Fy from below 0.5 N to about −1 N), and
    ///   intensity 0.05 N/√s (≈ 0.4 N after a minute); torque both scaled by 10/290. Both are
    ///   assumptions for a plausible order of magnitude, not measured values.
    pub fn mini45() -> Self {
        let force_sigma = 1.0 / 8.0;
        let (drift_rate, drift_bound) = (0.05, 1.0);
        let s = TORQUE_PER_FORCE;
        SensorModelSettings {
            noise_sigma: [
                force_sigma,
                force_sigma,
                force_sigma,
                force_sigma * s,
                force_sigma * s,
                force_sigma * s,
            ],
            offset: [0.0; 6],
            drift_rate: [
                drift_rate,
                drift_rate,
                drift_rate,
                drift_rate * s,
                drift_rate * s,
                drift_rate * s,
            ],
            drift_bound: [
                drift_bound,
                drift_bound,
                drift_bound,
                drift_bound * s,
                drift_bound * s,
                drift_bound * s,
            ],
            range: Some(MINI45_RANGE),
        }
    }

    /// Checks every value: finite; σ, drift intensity and bound not negative; ranges positive.
    pub fn validate(&self) -> Result<(), SensorError> {
        let non_negative = [
            ("noise σ", &self.noise_sigma),
            ("drift intensity", &self.drift_rate),
            ("drift bound", &self.drift_bound),
        ];
        for (setting, values) in non_negative {
            for (k, &value) in values.iter().enumerate() {
                let axis = AXES[k];
                if !value.is_finite() {
                    return Err(SensorError::NotFinite {
                        setting,
                        axis,
                        value,
                    });
                }
                if value < 0.0 {
                    return Err(SensorError::Negative {
                        setting,
                        axis,
                        value,
                    });
                }
            }
        }
        for (k, &value) in self.offset.iter().enumerate() {
            if !value.is_finite() {
                return Err(SensorError::NotFinite {
                    setting: "offset",
                    axis: AXES[k],
                    value,
                });
            }
        }
        for (k, &value) in self.range.iter().flatten().enumerate() {
            let axis = AXES[k];
            if !value.is_finite() {
                return Err(SensorError::NotFinite {
                    setting: "sensing range",
                    axis,
                    value,
                });
            }
            if value <= 0.0 {
                return Err(SensorError::Range { axis, value });
            }
        }
        Ok(())
    }
}

impl Default for SensorModelSettings {
    /// [`SensorModelSettings::mini45`].
    fn default() -> Self {
        SensorModelSettings::mini45()
    }
}

/// A wrist F/T sensor: ideal wrenches in, readings out (see the module doc).
#[derive(Debug, Clone)]
pub struct SensorModel {
    settings: SensorModelSettings,
    /// √Δt, s^½.
    sqrt_dt: f64,
    drift: PerAxis,
    rng: ChaCha8Rng,
    /// The second normal draw of the last Box–Muller pair.
    spare: Option<f64>,
}

impl SensorModel {
    /// A sensor read every `sample_period_s` seconds, its noise drawn from a stream seeded by
    /// `seed`.
    pub fn new(
        settings: SensorModelSettings,
        sample_period_s: f64,
        seed: u64,
    ) -> Result<Self, SensorError> {
        settings.validate()?;
        if !(sample_period_s.is_finite() && sample_period_s > 0.0) {
            return Err(SensorError::SamplePeriod(sample_period_s));
        }
        Ok(SensorModel {
            settings,
            sqrt_dt: sample_period_s.sqrt(),
            drift: [0.0; 6],
            rng: ChaCha8Rng::seed_from_u64(seed),
            spare: None,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &SensorModelSettings {
        &self.settings
    }

    /// The drift dₖ of the last reading (zero before the first).
    pub fn drift(&self) -> PerAxis {
        self.drift
    }

    /// The next reading of `ideal`. A non-finite ideal value reads as itself (clipped when
    /// infinite and the sensor saturates).
    pub fn read(&mut self, ideal: &Wrench) -> Wrench {
        let w = [
            ideal.force[0],
            ideal.force[1],
            ideal.force[2],
            ideal.torque[0],
            ideal.torque[1],
            ideal.torque[2],
        ];
        let mut y = [0.0; 6];
        for k in 0..6 {
            let (sigma, offset) = (self.settings.noise_sigma[k], self.settings.offset[k]);
            let (rate, bound) = (self.settings.drift_rate[k], self.settings.drift_bound[k]);
            if rate > 0.0 {
                let step = rate * self.sqrt_dt * self.normal();
                self.drift[k] = (self.drift[k] + step).clamp(-bound, bound);
            }
            let mut v = w[k] + offset + self.drift[k];
            if sigma > 0.0 {
                v += sigma * self.normal();
            }
            if let Some(range) = &self.settings.range {
                v = v.clamp(-range[k], range[k]);
            }
            y[k] = v;
        }
        Wrench {
            force: [y[0], y[1], y[2]],
            torque: [y[3], y[4], y[5]],
        }
    }

    /// One standard normal draw (Box–Muller, both values of a pair used).
    fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u₁ in (0, 1] so that ln u₁ is finite.
        let u1 = 1.0 - self.rng.random::<f64>();
        let u2 = self.rng.random::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}
