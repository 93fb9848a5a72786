//! The phase clock: one canonical system and one duration system for every DMP of a hierarchy
//! (thesis Alg. 3, lines 30–31). The runner steps it once per tick
//! ([`crate::runner::Runner::step`]); a controller ticked without a runner steps it from its first
//! DMP source, since [`PhaseClock::advance_to`] steps only once per distinct time.

use std::sync::{Arc, Mutex, MutexGuard};

use crate::phase::{Canonical, Duration, DurationLaw, Phase};

/// The phase and duration of a hierarchy's DMPs.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseClock {
    /// The phase x, ẋ, ẍ.
    pub phase: Phase,
    /// The duration τ, τ̇.
    pub duration: Duration,
    last_t: Option<f64>,
    error: f64,
}

impl PhaseClock {
    /// A clock at the start of `canonical`, with nominal duration `tau` under `law`.
    pub fn new(canonical: Canonical, tau: f64, law: DurationLaw) -> Self {
        PhaseClock {
            phase: Phase::new(canonical),
            duration: Duration::new(tau, law),
            last_t: None,
            error: 0.0,
        }
    }

    /// Steps duration and phase up to time `t` (once per distinct `t`).
    pub fn advance_to(&mut self, t: f64) {
        match self.last_t {
            None => self.last_t = Some(t),
            Some(last) if t > last => {
                let dt = t - last;
                self.duration.step(dt, self.error);
                self.phase
                    .step(dt, self.duration.tau, self.duration.tau_dot);
                self.error = 0.0;
                self.last_t = Some(t);
            }
            Some(_) => {}
        }
    }

    /// Reports a task's tracking error for the next step (the largest report wins).
    pub fn report_error(&mut self, error: f64) {
        if error.is_finite() {
            self.error = self.error.max(error);
        }
    }
}

/// What a program says about its phase clock (`run { phase …, duration_law … }`): the canonical
/// system, the nominal duration τ₀ and the duration law. A plan swap applies a changed setting
/// to the running clock ([`PhaseClock::apply`]) and keeps the phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClockSettings {
    /// The canonical system.
    pub canonical: Canonical,
    /// The nominal duration τ₀, s.
    pub tau: f64,
    /// How τ evolves.
    pub law: DurationLaw,
}

impl PhaseClock {
    /// A clock at the start of `settings`.
    pub fn from_settings(settings: ClockSettings) -> Self {
        PhaseClock::new(settings.canonical, settings.tau, settings.law)
    }

    /// Applies the settings of a new plan to a running clock, at the tick boundary, changing
    /// only what differs from `old` (the settings the clock runs under): a new canonical system
    /// switches at the current phase ([`Phase::switch`]: a reverse after a forward retraces the
    /// path), a new τ₀ becomes the duration at once, a new law takes over from the current τ.
    pub fn apply(&mut self, old: &ClockSettings, new: &ClockSettings) {
        if new.canonical != old.canonical {
            self.phase.switch(new.canonical);
        }
        if new.tau != old.tau {
            self.duration.set_nominal(new.tau);
        }
        if new.law != old.law {
            self.duration.law = new.law;
        }
    }
}

/// A clock shared by several sources.
pub type SharedClock = Arc<Mutex<PhaseClock>>;

/// A new shared clock.
pub fn shared_clock(canonical: Canonical, tau: f64, law: DurationLaw) -> SharedClock {
    Arc::new(Mutex::new(PhaseClock::new(canonical, tau, law)))
}

/// The clock behind `clock`, locked (a panic elsewhere cannot leave it half-written).
pub fn lock(clock: &SharedClock) -> MutexGuard<'_, PhaseClock> {
    // A panic elsewhere cannot leave a phase half-written: use the value as it is.
    clock
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}
