//! Canonical (phase) and duration systems (thesis 2.2.1 Eq. 2.8, 3.1.1.3).
//!
//! The phase x ∈ [0, 1] drives every DMP of a task hierarchy; the duration τ says how long the
//! motion should take. Both are integrated with the control period, so τ can change while the
//! robot moves (temporal scaling), and a phase can stop or run backwards.
//!
//! | canonical system | ẋ | use |
//! |---|---|---|
//! | [`Canonical::Forward`] | 1/τ until x = 1 | execute a primitive |
//! | [`Canonical::Reverse`] | −1/τ until x = 0 | go back along the path |
//! | [`Canonical::AtGoal`] | x = 1, ẋ = 0 | hold the goal |
//! | [`Canonical::Hold`] | x fixed at a value, ẋ = 0 | teaching: stop mid-way |
//! | [`Canonical::SecondOrder`] | τ²ẍ = α(¼α(1 − x) − τẋ) | smooth start (ẋ(0) = 0), critically damped |
//!
//! With a changing τ the linear systems keep ẋ = ±1/τ, so ẍ = ∓τ̇/τ².
//!
//! The duration system either keeps τ constant or **stretches** it while the task falls behind
//! its reference: τ̇ = k_up·(e − e₀) when the tracking error e exceeds e₀, and relaxes back toward
//! the nominal τ₀ with rate k_down once the task has caught up; τ never exceeds `max_factor`·τ₀.

/// Which canonical system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Canonical {
    /// Linear, forward.
    Forward,
    /// Linear, backward.
    Reverse,
    /// Constant at the goal, x = 1.
    AtGoal,
    /// Constant at a given phase.
    Hold(f64),
    /// Second order with gain α (critically damped with β = α/4).
    SecondOrder {
        /// α.
        alpha: f64,
    },
}

/// The phase state x, ẋ, ẍ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase {
    /// The system in use.
    pub canonical: Canonical,
    /// x.
    pub x: f64,
    /// ẋ.
    pub xd: f64,
    /// ẍ.
    pub xdd: f64,
}

impl Phase {
    /// A phase at x = 0 (x = 1 for [`Canonical::Reverse`] and [`Canonical::AtGoal`]).
    pub fn new(canonical: Canonical) -> Self {
        let x = match canonical {
            Canonical::Reverse | Canonical::AtGoal => 1.0,
            Canonical::Hold(x) => x.clamp(0.0, 1.0),
            _ => 0.0,
        };
        Phase {
            canonical,
            x,
            xd: 0.0,
            xdd: 0.0,
        }
    }

    /// Switches the system, keeping x (a reverse after a forward retraces the path).
    pub fn switch(&mut self, canonical: Canonical) {
        self.canonical = canonical;
        if let Canonical::Hold(x) = canonical {
            self.x = x.clamp(0.0, 1.0);
        }
        if canonical == Canonical::AtGoal {
            self.x = 1.0;
        }
    }

    /// Advances by `dt` with the duration τ and its rate τ̇.
    pub fn step(&mut self, dt: f64, tau: f64, tau_dot: f64) {
        let tau = tau.max(1e-9);
        match self.canonical {
            Canonical::Forward | Canonical::Reverse => {
                let sign = if self.canonical == Canonical::Forward {
                    1.0
                } else {
                    -1.0
                };
                let next = self.x + sign * dt / tau;
                if (0.0..=1.0).contains(&next) {
                    self.x = next;
                    self.xd = sign / tau;
                    self.xdd = -sign * tau_dot / (tau * tau);
                } else {
                    self.x = next.clamp(0.0, 1.0);
                    self.xd = 0.0;
                    self.xdd = 0.0;
                }
            }
            Canonical::AtGoal | Canonical::Hold(_) => {
                self.xd = 0.0;
                self.xdd = 0.0;
            }
            Canonical::SecondOrder { alpha } => {
                let beta = alpha / 4.0;
                self.xdd = alpha * (beta * (1.0 - self.x) - tau * self.xd) / (tau * tau);
                // Semi-implicit Euler: stable for the critically damped system at control rates.
                self.xd += self.xdd * dt;
                self.x = (self.x + self.xd * dt).min(1.0);
            }
        }
    }
}

/// How τ evolves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DurationLaw {
    /// τ = τ₀.
    Constant,
    /// Stretch τ while the tracking error exceeds a threshold.
    Stretch {
        /// k_up, 1/(error unit).
        gain: f64,
        /// e₀, the error tolerated without slowing down.
        threshold: f64,
        /// k_down, 1/s: relaxation toward τ₀ once caught up.
        relax: f64,
        /// τ ≤ max_factor·τ₀.
        max_factor: f64,
    },
}

/// The duration state τ, τ̇ around a nominal τ₀.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Duration {
    /// The law.
    pub law: DurationLaw,
    /// Nominal τ₀, s.
    pub nominal: f64,
    /// τ, s.
    pub tau: f64,
    /// τ̇.
    pub tau_dot: f64,
}

impl Duration {
    /// τ = τ₀ under `law`.
    pub fn new(nominal: f64, law: DurationLaw) -> Self {
        Duration {
            law,
            nominal,
            tau: nominal,
            tau_dot: 0.0,
        }
    }

    /// A new nominal duration at run time (temporal scaling); τ jumps to it.
    pub fn set_nominal(&mut self, tau: f64) {
        self.nominal = tau;
        self.tau = tau;
        self.tau_dot = 0.0;
    }

    /// Advances by `dt` given the current tracking error (ignored by [`DurationLaw::Constant`]).
    pub fn step(&mut self, dt: f64, error: f64) {
        match self.law {
            DurationLaw::Constant => {
                self.tau = self.nominal;
                self.tau_dot = 0.0;
            }
            DurationLaw::Stretch {
                gain,
                threshold,
                relax,
                max_factor,
            } => {
                self.tau_dot = if error > threshold {
                    gain * (error - threshold) * self.nominal
                } else {
                    -relax * (self.tau - self.nominal)
                };
                let max = max_factor.max(1.0) * self.nominal;
                let next = (self.tau + self.tau_dot * dt).clamp(self.nominal, max);
                self.tau_dot = (next - self.tau) / dt;
                self.tau = next;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_reaches_the_goal_in_tau_and_stops() {
        let mut p = Phase::new(Canonical::Forward);
        for _ in 0..999 {
            p.step(0.002, 2.0, 0.0);
        }
        assert!((p.x - 0.999).abs() < 1e-9);
        assert!((p.xd - 0.5).abs() < 1e-12);
        p.step(0.002, 2.0, 0.0);
        p.step(0.002, 2.0, 0.0);
        assert_eq!((p.x, p.xd), (1.0, 0.0));
    }

    #[test]
    fn reverse_retraces_to_the_start() {
        let mut p = Phase::new(Canonical::Forward);
        for _ in 0..300 {
            p.step(0.01, 5.0, 0.0);
        }
        let mid = p.x;
        p.switch(Canonical::Reverse);
        p.step(0.01, 5.0, 0.0);
        assert!(p.x < mid && p.xd < 0.0);
        for _ in 0..1000 {
            p.step(0.01, 5.0, 0.0);
        }
        assert_eq!(p.x, 0.0);
    }

    #[test]
    fn hold_and_at_goal_keep_the_phase() {
        let mut p = Phase::new(Canonical::Hold(0.4));
        p.step(0.1, 1.0, 0.0);
        assert_eq!((p.x, p.xd), (0.4, 0.0));
        p.switch(Canonical::AtGoal);
        p.step(0.1, 1.0, 0.0);
        assert_eq!(p.x, 1.0);
    }

    #[test]
    fn second_order_starts_smoothly_and_converges_without_overshoot() {
        let mut p = Phase::new(Canonical::SecondOrder { alpha: 25.0 });
        let mut last = 0.0;
        p.step(0.002, 1.0, 0.0);
        // ẋ starts at 0 and grows with ẍ(0) = α²/4/τ² (a linear phase would jump to 1/τ = 1).
        assert!(
            (p.xd - 25.0 * 25.0 / 4.0 * 0.002).abs() < 1e-12,
            "smooth start: ẋ = {}",
            p.xd
        );
        for _ in 0..5000 {
            p.step(0.002, 1.0, 0.0);
            assert!(p.x >= last - 1e-15 && p.x <= 1.0);
            last = p.x;
        }
        assert!((p.x - 1.0).abs() < 1e-3, "{}", p.x);
    }

    #[test]
    fn stretch_slows_down_while_behind_and_recovers() {
        let law = DurationLaw::Stretch {
            gain: 2.0,
            threshold: 0.01,
            relax: 1.0,
            max_factor: 3.0,
        };
        let mut d = Duration::new(4.0, law);
        for _ in 0..500 {
            d.step(0.002, 0.05);
        }
        assert!(d.tau > 4.0 && d.tau <= 12.0, "{}", d.tau);
        let stretched = d.tau;
        for _ in 0..5000 {
            d.step(0.002, 0.0);
        }
        assert!(d.tau < stretched && (d.tau - 4.0) < 0.1, "{}", d.tau);
        d.set_nominal(2.0);
        assert_eq!(d.tau, 2.0);
    }

    #[test]
    fn linear_phase_follows_a_changing_tau() {
        let mut p = Phase::new(Canonical::Forward);
        p.step(0.01, 2.0, 0.5);
        assert!((p.xd - 0.5).abs() < 1e-12);
        assert!((p.xdd + 0.5 / 4.0).abs() < 1e-12);
    }
}
