//! From a control rate to the physics that runs under it: how many MuJoCo steps one control
//! tick takes, and how long each is.
//!
//! The physics step is at most [`TIMESTEP`] (2 ms, MuJoCo's default, which Menagerie's TIAGo
//! runs at) and divides the control period Δt exactly, so the simulator and the controller keep
//! the same clock:
//!
//! - a period that is a whole multiple of 2 ms (500 Hz, 250 Hz, 100 Hz, … — every rate that
//!   divides 500 Hz) runs k = Δt / 2 ms steps of exactly 2 ms: a 500 Hz run is what it always
//!   was, bit for bit;
//! - any other period runs k = ⌈Δt / 2 ms⌉ steps of Δt / k: 1000 Hz one step of 1 ms, 300 Hz two
//!   steps of 1.667 ms, 400 Hz two steps of 1.25 ms.
//!
//! The physics step is then between 1 ms and 2 ms for every rate below 500 Hz, and Δt itself
//! above. The servos' damping comes from their `dampratio`, which MuJoCo turns into a gain from
//! the model's inertia, not from the step; with `implicitfast` the servos hold and follow their
//! targets alike at every step from 2 ms down to 0.1 ms (`sims/tests/simulation.rs`).
//!
//! A finer physics step can be asked for (`taskc run --physics-step`, [`Physics::with_step`]):
//! k = ⌈Δt / step⌉ steps of Δt / k, the step between [`MIN_PHYSICS_STEP`] and 2 ms. Contact
//! that slides needs it: a finger dragged over the table at 2 ms steps hops and sticks in ways
//! that change with the friction coefficient, which a 0.25 ms step resolves (the wiping spec,
//! README "Wiping").
//!
//! What a simulated run accepts is [`MIN_RATE_HZ`] ≤ rate ≤ [`MAX_RATE_HZ`]: below 1 Hz a tick
//! takes more than 500 physics steps during which the servos' targets stand still (the command
//! is a staircase of whole seconds); above 10 kHz the physics step falls under 0.1 ms, and a
//! 10 s run takes more than 100 000 ticks, beyond any arm's controller. The kinematic robot has
//! no physics and runs every rate the language allows, 1 Hz to 100 kHz (one step of Δt per tick).

use thiserror::Error;

use crate::tiago::TIMESTEP;

/// The slowest control rate a simulated run accepts, Hz.
pub const MIN_RATE_HZ: f64 = 1.0;
/// The fastest control rate a simulated run accepts, Hz.
pub const MAX_RATE_HZ: f64 = 10_000.0;

/// The finest physics step [`Physics::with_step`] accepts, s (as the fastest rate's).
pub const MIN_PHYSICS_STEP: f64 = 1e-4;

/// The physics of one control tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Physics {
    /// MuJoCo steps per control tick.
    pub substeps: usize,
    /// Length of each, s (`opt.timestep` of the compiled model).
    pub timestep: f64,
}

/// A control rate that a simulated run cannot follow.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RateError {
    /// Below [`MIN_RATE_HZ`].
    #[error(
        "a control rate of {rate_hz} Hz is too slow for the simulated robot: one tick would take {substeps} physics steps of 2 ms (the slowest rate is {MIN_RATE_HZ} Hz)"
    )]
    TooSlow {
        /// The rate, Hz.
        rate_hz: f64,
        /// The physics steps one tick would take.
        substeps: f64,
    },
    /// Above [`MAX_RATE_HZ`].
    #[error(
        "a control rate of {rate_hz} Hz is too fast for the simulated robot: its physics step would be {step_us:.1} µs (the fastest rate is {MAX_RATE_HZ} Hz, a 100 µs step)"
    )]
    TooFast {
        /// The rate, Hz.
        rate_hz: f64,
        /// The physics step it would need, µs.
        step_us: f64,
    },
    /// A physics step outside [`MIN_PHYSICS_STEP`]–2 ms.
    #[error(
        "a physics step of {step_ms} ms is outside 0.1–2 ms (MuJoCo's default 2 ms is the longest; 0.1 ms the shortest)"
    )]
    Step {
        /// The step asked for, ms.
        step_ms: f64,
    },
    /// Not a positive finite number (the checker refuses those first).
    #[error("a control rate of {rate_hz} Hz is not a positive number")]
    NotPositive {
        /// The rate, Hz.
        rate_hz: f64,
    },
}

impl Physics {
    /// The physics of a control period `dt` (s), by the rule of the module docs.
    pub fn for_period(dt: f64) -> Result<Physics, RateError> {
        Physics::new(1.0 / dt, dt)
    }

    /// The physics of `rate_hz`, whose period is `1 / rate_hz` (as the IR's `dt_s`).
    pub fn for_rate(rate_hz: f64) -> Result<Physics, RateError> {
        Physics::new(rate_hz, 1.0 / rate_hz)
    }

    /// The physics of `rate_hz` with steps of at most `max_step` s: k = ⌈Δt / max_step⌉ steps of
    /// Δt / k (module docs). A `max_step` of 2 ms is [`Physics::for_rate`] exactly.
    pub fn with_step(rate_hz: f64, max_step: f64) -> Result<Physics, RateError> {
        let base = Physics::for_rate(rate_hz)?;
        if !(max_step.is_finite() && (MIN_PHYSICS_STEP..=TIMESTEP).contains(&max_step)) {
            return Err(RateError::Step {
                step_ms: max_step * 1e3,
            });
        }
        if base.timestep <= max_step {
            return Ok(base);
        }
        let dt = 1.0 / rate_hz;
        // A step that divides Δt up to rounding is that many steps, not one more.
        let substeps = (dt / max_step * (1.0 - 1e-12)).ceil().max(1.0);
        Ok(Physics {
            substeps: substeps as usize,
            timestep: dt / substeps,
        })
    }

    fn new(rate_hz: f64, dt: f64) -> Result<Physics, RateError> {
        if !(dt.is_finite() && dt > 0.0 && rate_hz.is_finite()) {
            return Err(RateError::NotPositive { rate_hz });
        }
        if rate_hz < MIN_RATE_HZ {
            return Err(RateError::TooSlow {
                rate_hz,
                substeps: (dt / TIMESTEP).ceil(),
            });
        }
        if rate_hz > MAX_RATE_HZ {
            return Err(RateError::TooFast {
                rate_hz,
                step_us: dt * 1e6,
            });
        }
        // A whole multiple of 2 ms keeps the 2 ms step itself (not Δt / k, which may differ from
        // it in the last bit).
        let whole = (dt / TIMESTEP).round();
        if whole >= 1.0 && (whole * TIMESTEP - dt).abs() <= 1e-12 * dt {
            return Ok(Physics {
                substeps: whole as usize,
                timestep: TIMESTEP,
            });
        }
        let substeps = (dt / TIMESTEP).ceil().max(1.0);
        Ok(Physics {
            substeps: substeps as usize,
            timestep: dt / substeps,
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    #[test]
    fn a_finer_step_divides_the_period_and_two_ms_is_the_default_rule() {
        use super::*;
        let p = Physics::with_step(500.0, 0.25e-3).unwrap();
        assert_eq!(p.substeps, 8);
        assert!((p.timestep - 0.25e-3).abs() < 1e-15);
        let p = Physics::with_step(500.0, 0.3e-3).unwrap();
        assert_eq!(p.substeps, 7);
        assert!(p.timestep <= 0.3e-3);
        for rate in [500.0, 300.0, 100.0, 1000.0] {
            assert_eq!(
                Physics::with_step(rate, TIMESTEP).unwrap(),
                Physics::for_rate(rate).unwrap()
            );
        }
        // A step longer than the period is the period.
        assert_eq!(Physics::with_step(5000.0, 1e-3).unwrap().substeps, 1);
        for bad in [0.0, 5e-5, 3e-3, f64::NAN] {
            assert!(matches!(
                Physics::with_step(500.0, bad),
                Err(RateError::Step { .. })
            ));
        }
    }

    use super::*;

    #[test]
    fn rates_dividing_500_hz_keep_the_2_ms_step() {
        for (rate, k) in [(500.0, 1), (250.0, 2), (100.0, 5), (50.0, 10), (1.0, 500)] {
            let p = Physics::for_rate(rate).unwrap();
            assert_eq!(p.substeps, k, "{rate} Hz");
            assert_eq!(p.timestep.to_bits(), TIMESTEP.to_bits(), "{rate} Hz");
        }
    }

    #[test]
    fn other_rates_take_the_fewest_steps_of_at_most_2_ms_that_divide_the_period() {
        for (rate, k) in [
            (1000.0, 1),
            (300.0, 2),
            (400.0, 2),
            (333.0, 2),
            (200.0 / 3.0, 8),
            (10_000.0, 1),
            (1.5, 334),
        ] {
            let dt = 1.0 / rate;
            let p = Physics::for_rate(rate).unwrap();
            assert_eq!(p.substeps, k, "{rate} Hz");
            assert!(p.timestep <= TIMESTEP, "{rate} Hz: {} s", p.timestep);
            assert!(
                (p.timestep * p.substeps as f64 - dt).abs() <= 1e-15,
                "{rate} Hz: {k} × {} s ≠ {dt} s",
                p.timestep
            );
            // One step fewer would be longer than 2 ms.
            assert!(dt / (p.substeps as f64 - 1.0) > TIMESTEP || p.substeps == 1);
        }
    }

    #[test]
    fn rates_out_of_range_are_refused() {
        assert!(matches!(
            Physics::for_rate(0.5),
            Err(RateError::TooSlow { substeps, .. }) if substeps == 1000.0
        ));
        assert!(matches!(
            Physics::for_rate(20_000.0),
            Err(RateError::TooFast { .. })
        ));
        assert!(matches!(
            Physics::for_period(0.0),
            Err(RateError::NotPositive { .. })
        ));
        assert!(matches!(
            Physics::for_period(f64::NAN),
            Err(RateError::NotPositive { .. })
        ));
        assert!(Physics::for_rate(MIN_RATE_HZ).is_ok());
        assert!(Physics::for_rate(MAX_RATE_HZ).is_ok());
    }
}
