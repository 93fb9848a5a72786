//! DMP references (`dmp(…)`, `dmp_mpc(…)` in the language): a [`Reference`] that samples a DMP
//! at the phase of the shared [`PhaseClock`](super::PhaseClock). Sources report their tracking
//! error through [`Reference::observe`], which the clock's duration law may use to stretch τ.

use std::sync::Arc;

use nalgebra::UnitQuaternion;

use super::clock::{PhaseClock, SharedClock, lock};
use super::{RefSample, Reference};
use crate::dmp::{Dmp, DmpMpc, MpcStatus, QuatDmp, Sample};

/// A positional DMP writing rows `offset..offset + dof` of a task's full space (a joint task's
/// joints, or the position rows of a Cartesian task); other rows are zero.
#[derive(Debug)]
pub struct DmpSource {
    dmp: Dmp,
    clock: SharedClock,
    offset: usize,
    from_state: bool,
    sample: Sample,
}

impl DmpSource {
    /// A source for `dmp` at `offset`. With `from_state` the DMP starts where the task is when the
    /// controller starts (generalizing to that start); otherwise at the demonstrated start.
    pub fn new(dmp: Dmp, clock: SharedClock, offset: usize, from_state: bool) -> Self {
        let dof = dmp.dof();
        DmpSource {
            dmp,
            clock,
            offset,
            from_state,
            sample: Sample::zeros(dof),
        }
    }

    /// The DMP (for goal changes at run time).
    pub fn dmp_mut(&mut self) -> &mut Dmp {
        &mut self.dmp
    }
}

impl Reference for DmpSource {
    fn start(&mut self, xi0: &[f64], _orientation0: Option<&UnitQuaternion<f64>>) {
        let dof = self.dmp.dof();
        if self.from_state && xi0.len() >= self.offset + dof {
            self.dmp.set_start(&xi0[self.offset..self.offset + dof]);
        }
    }

    fn observe(&mut self, xi: &[f64]) {
        let dof = self.dmp.dof();
        if xi.len() < self.offset + dof {
            return;
        }
        let e: f64 = (0..dof)
            .map(|d| (xi[self.offset + d] - self.sample.y[d]).powi(2))
            .sum::<f64>()
            .sqrt();
        lock(&self.clock).report_error(e);
    }

    fn sample(&mut self, t: f64, out: &mut RefSample) {
        let (x, xd, xdd) = {
            let mut clock = lock(&self.clock);
            clock.advance_to(t);
            (clock.phase.x, clock.phase.xd, clock.phase.xdd)
        };
        self.dmp.eval(x, xd, xdd, &mut self.sample);
        out.value.fill(0.0);
        out.rate.fill(0.0);
        out.accel.fill(0.0);
        for d in 0..self
            .dmp
            .dof()
            .min(out.value.len().saturating_sub(self.offset))
        {
            out.value[self.offset + d] = self.sample.y[d];
            out.rate[self.offset + d] = self.sample.yd[d];
            out.accel[self.offset + d] = self.sample.ydd[d];
        }
    }
}

/// A DMP-MPC source (`dmp_mpc(...)`): the DMP's reference re-optimized every `step` seconds over
/// the MPC's horizon so that the limits hold (thesis 2.2.4), written like [`DmpSource`].
///
/// Replanning starts from the plan's own state at the current phase, so the reference is
/// continuous across replans. A failed plan keeps the previous one and is counted
/// ([`DmpMpcSource::failures`]).
///
/// **Spread replans.** On the 16 ticks (`PREPARE_TICKS`) before a replan the source predicts the
/// replan's phase, τ and state (a copy of the clock stepped tick by tick at the last tick's
/// period, no tracking error reported after this tick; the state is the current plan's there)
/// and prepares that plan a part per tick ([`DmpMpc::prepare`]). The replan uses the prepared
/// parts only if its inputs are the predicted ones bit for bit, so the reference is the same as
/// planning at the replan tick; a wrong prediction (the duration law changed τ, a goal change)
/// costs the replan tick the whole plan, as without the spread.
#[derive(Debug)]
pub struct DmpMpcSource {
    mpc: DmpMpc,
    clock: SharedClock,
    offset: usize,
    from_state: bool,
    last_plan: Option<f64>,
    /// The time of the last distinct tick and the period before it.
    last_t: Option<f64>,
    period: f64,
    current: Sample,
    /// The plan's state at the predicted replan.
    predicted: Sample,
    spread: bool,
    last_status: Option<MpcStatus>,
}

/// Ticks before a replan on which its plan is predicted and prepared (a part per tick: 9 parts
/// for a 3-DoF plan of 59 points, the rest re-checks the prediction and re-prepares if it moved).
pub(crate) const PREPARE_TICKS: usize = 16;

/// The phase and τ of the next replan if the clock goes on stepping every `period` from `t`
/// with no tracking error reported after this tick; None if that replan is more than
/// [`PREPARE_TICKS`] ticks away.
fn predict_replan(
    clock: &PhaseClock,
    t: f64,
    period: f64,
    last: f64,
    step: f64,
) -> Option<(f64, f64)> {
    // Far from the replan (more than the ticks prepared, with a tick to spare) nothing is stepped.
    if !(period > 0.0 && period.is_finite())
        || last + step - t > (PREPARE_TICKS + 1) as f64 * period
    {
        return None;
    }
    let mut c = clock.clone();
    let mut tk = t;
    for _ in 0..PREPARE_TICKS {
        tk += period;
        c.advance_to(tk);
        if tk - last >= step - 1e-9 {
            return Some((c.phase.x, c.duration.tau));
        }
    }
    None
}

impl DmpMpcSource {
    /// A source for `mpc` at `offset`; `from_state` as for [`DmpSource::new`].
    pub fn new(mpc: DmpMpc, clock: SharedClock, offset: usize, from_state: bool) -> Self {
        let dof = mpc.nominal().dof();
        DmpMpcSource {
            mpc,
            clock,
            offset,
            from_state,
            last_plan: None,
            last_t: None,
            period: 0.0,
            current: Sample::zeros(dof),
            predicted: Sample::zeros(dof),
            spread: true,
            last_status: None,
        }
    }

    /// Turns the spread replans on (default) or off (every plan at its replan tick, for
    /// comparisons; the reference is the same).
    pub fn set_spread(&mut self, on: bool) {
        self.spread = on;
    }

    /// Plans that failed and kept the previous plan.
    pub fn failures(&self) -> u64 {
        self.mpc.failures()
    }

    /// The status of the last plan.
    pub fn last_status(&self) -> Option<MpcStatus> {
        self.last_status
    }

    /// The MPC (read only: its counters, [`DmpMpc::prepared_plans`]).
    pub fn mpc(&self) -> &DmpMpc {
        &self.mpc
    }

    /// The MPC (goal changes go through its nominal DMP).
    pub fn mpc_mut(&mut self) -> &mut DmpMpc {
        &mut self.mpc
    }
}

impl Reference for DmpMpcSource {
    fn start(&mut self, xi0: &[f64], _orientation0: Option<&UnitQuaternion<f64>>) {
        let dof = self.mpc.nominal().dof();
        if self.from_state && xi0.len() >= self.offset + dof {
            self.mpc
                .nominal_mut()
                .set_start(&xi0[self.offset..self.offset + dof]);
        }
    }

    fn sample(&mut self, t: f64, out: &mut RefSample) {
        let step = self.mpc.config().step;
        let (x, xd, xdd, tau, next) = {
            let mut clock = lock(&self.clock);
            clock.advance_to(t);
            // The period that predicted this tick is kept (measured where the time's grid is
            // finest, from t = 0, it is the controller's own increment); else it is measured.
            if let Some(last) = self.last_t.filter(|&last| t > last)
                && last + self.period != t
            {
                self.period = t - last;
            }
            let next = match self.last_plan {
                Some(last) if self.spread && self.last_t != Some(t) => {
                    predict_replan(&clock, t, self.period, last, step)
                }
                _ => None,
            };
            (
                clock.phase.x,
                clock.phase.xd,
                clock.phase.xdd,
                clock.duration.tau,
                next,
            )
        };
        self.last_t = Some(t);
        let due = self.last_plan.is_none_or(|last| t - last >= step - 1e-9);
        if due {
            // The plan's own state at x (the nominal before the first plan).
            self.mpc.eval(x, 1.0 / tau, 0.0, &mut self.current);
            self.last_status = Some(self.mpc.plan(x, tau, &self.current));
            self.last_plan = Some(t);
        } else if let Some((xr, taur)) = next {
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
            let prepared = self
                .mpc
                .prepared_for()
                .is_some_and(|(px, pt)| same(px, xr) && same(pt, taur));
            if !prepared {
                // The state the replan will start from: the current plan's at the predicted x.
                self.mpc.eval(xr, 1.0 / taur, 0.0, &mut self.predicted);
                self.mpc.prepare(xr, taur, &self.predicted);
            }
            self.mpc.prepare_part();
        }
        self.mpc.eval(x, xd, xdd, &mut self.current);
        out.value.fill(0.0);
        out.rate.fill(0.0);
        out.accel.fill(0.0);
        let dof = self.current.y.len();
        for d in 0..dof.min(out.value.len().saturating_sub(self.offset)) {
            out.value[self.offset + d] = self.current.y[d];
            out.rate[self.offset + d] = self.current.yd[d];
            out.accel[self.offset + d] = self.current.ydd[d];
        }
    }
}

/// A pose source for a Cartesian task: a 3-DoF position DMP on rows 0–2 and a quaternion DMP on
/// rows 3–5 (either may be absent). Both start where the frame is when the controller starts, so
/// the orientation rows are η relative to the same Q₀ as the controller's.
#[derive(Debug)]
pub struct PoseDmpSource {
    position: Option<DmpSource>,
    orientation: Option<QuatDmp>,
    clock: SharedClock,
    eta: [f64; 3],
}

impl PoseDmpSource {
    /// Position and/or orientation DMPs on one clock. The orientation goal stays the
    /// demonstrated one (world frame) unless changed with [`PoseDmpSource::set_orientation_goal`].
    pub fn new(position: Option<Dmp>, orientation: Option<QuatDmp>, clock: SharedClock) -> Self {
        PoseDmpSource {
            position: position.map(|dmp| DmpSource::new(dmp, Arc::clone(&clock), 0, true)),
            orientation,
            clock,
            eta: [0.0; 3],
        }
    }

    /// A new goal orientation (world frame), at run time too.
    pub fn set_orientation_goal(&mut self, goal: UnitQuaternion<f64>) {
        if let Some(q) = self.orientation.as_mut() {
            let start = q.start();
            q.set_start_goal(start, goal);
        }
    }

    /// The position DMP (for goal changes at run time).
    pub fn position_mut(&mut self) -> Option<&mut Dmp> {
        self.position.as_mut().map(DmpSource::dmp_mut)
    }
}

impl Reference for PoseDmpSource {
    fn start(&mut self, xi0: &[f64], orientation0: Option<&UnitQuaternion<f64>>) {
        if let Some(p) = self.position.as_mut() {
            p.start(xi0, orientation0);
        }
        if let (Some(q), Some(q0)) = (self.orientation.as_mut(), orientation0) {
            let goal = q.demo_ends().1;
            q.set_start_goal(*q0, goal);
        }
    }

    fn observe(&mut self, xi: &[f64]) {
        if let Some(p) = self.position.as_mut() {
            p.observe(xi);
        }
        if xi.len() >= 6 {
            let e = (0..3)
                .map(|k| (xi[3 + k] - self.eta[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            lock(&self.clock).report_error(e);
        }
    }

    fn sample(&mut self, t: f64, out: &mut RefSample) {
        match self.position.as_mut() {
            Some(p) => p.sample(t, out),
            None => {
                lock(&self.clock).advance_to(t);
                out.value.fill(0.0);
                out.rate.fill(0.0);
                out.accel.fill(0.0);
            }
        }
        if let Some(q) = self.orientation.as_mut() {
            let (x, xd, xdd) = {
                let clock = lock(&self.clock);
                (clock.phase.x, clock.phase.xd, clock.phase.xdd)
            };
            let s = q.eval(x, xd, xdd);
            if out.value.len() >= 6 {
                for k in 0..3 {
                    out.value[3 + k] = s.eta[k];
                    out.rate[3 + k] = s.eta_dot[k];
                    out.accel[3 + k] = s.eta_ddot[k];
                    self.eta[k] = s.eta[k];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dmp::FitOptions;
    use crate::phase::{Canonical, DurationLaw};
    use crate::reference::shared_clock;

    fn line_dmp() -> Dmp {
        let t: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.002).collect();
        let v: Vec<Vec<f64>> = t
            .iter()
            .map(|t| {
                let s = t / 2.0;
                let mj = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
                vec![mj, 0.5 * (std::f64::consts::PI * s).sin()]
            })
            .collect();
        Dmp::fit(&t, &v, FitOptions::default()).unwrap()
    }

    #[test]
    fn one_clock_drives_several_sources_once_per_tick() {
        let clock = shared_clock(Canonical::Forward, 2.0, DurationLaw::Constant);
        let mut a = DmpSource::new(line_dmp(), Arc::clone(&clock), 0, false);
        let mut b = DmpSource::new(line_dmp(), Arc::clone(&clock), 2, false);
        let (mut ra, mut rb) = (RefSample::zeros(2), RefSample::zeros(4));
        for k in 0..=500 {
            let t = k as f64 * 0.002;
            a.sample(t, &mut ra);
            b.sample(t, &mut rb);
        }
        assert!((lock(&clock).phase.x - 0.5).abs() < 1e-9);
        assert_eq!(&rb.value[2..], &ra.value[..]);
        assert_eq!(&rb.value[..2], &[0.0, 0.0]);
    }

    #[test]
    fn reverse_phase_returns_along_the_same_path() {
        let clock = shared_clock(Canonical::Forward, 2.0, DurationLaw::Constant);
        let mut s = DmpSource::new(line_dmp(), Arc::clone(&clock), 0, false);
        let mut r = RefSample::zeros(2);
        let mut forward = Vec::new();
        for k in 0..=600 {
            s.sample(k as f64 * 0.002, &mut r);
            forward.push((r.value.clone(), r.rate.clone()));
        }
        lock(&clock).phase.switch(Canonical::Reverse);
        let mut worst: f64 = 0.0;
        for k in 1..=600 {
            s.sample((600 + k) as f64 * 0.002, &mut r);
            let (back, rate) = &forward[600 - k];
            worst = worst
                .max((r.value[0] - back[0]).abs())
                .max((r.value[1] - back[1]).abs());
            // Same point, opposite velocity (the first forward sample is before the phase moved).
            if k < 600 {
                assert!(
                    (r.rate[0] + rate[0]).abs() < 1e-9,
                    "ẏ {} vs forward {}",
                    r.rate[0],
                    rate[0]
                );
            }
        }
        assert!(worst < 1e-9, "reverse path differs by {worst}");
        assert!(
            r.value[0].abs() < 1e-12,
            "back at the start: {}",
            r.value[0]
        );
    }

    #[test]
    fn dmp_mpc_source_keeps_its_hard_limit_where_the_dmp_would_not() {
        use crate::dmp::{Limits, MpcConfig};
        let dmp = line_dmp();
        // The nominal DoF 0 goes 0 → 1 with a peak speed of 1.875/τ = 0.9375 m/s; cap it at 0.6.
        let config = MpcConfig {
            hard: Limits {
                velocity: Some((vec![-0.6, -10.0], vec![0.6, 10.0])),
                ..Limits::default()
            },
            final_tolerance: f64::INFINITY,
            ..MpcConfig::default()
        };
        let clock = shared_clock(Canonical::Forward, 2.0, DurationLaw::Constant);
        let mpc = crate::dmp::DmpMpc::new(dmp, config).unwrap();
        let mut s = DmpMpcSource::new(mpc, Arc::clone(&clock), 0, false);
        let mut nominal = DmpSource::new(
            line_dmp(),
            shared_clock(Canonical::Forward, 2.0, DurationLaw::Constant),
            0,
            false,
        );
        let (mut r, mut n) = (RefSample::zeros(2), RefSample::zeros(2));
        let (mut fastest, mut nominal_fastest): (f64, f64) = (0.0, 0.0);
        for k in 0..=1000 {
            let t = k as f64 * 0.002;
            s.sample(t, &mut r);
            nominal.sample(t, &mut n);
            fastest = fastest.max(r.rate[0].abs());
            nominal_fastest = nominal_fastest.max(n.rate[0].abs());
        }
        assert!(
            nominal_fastest > 0.9,
            "the nominal would break the limit: {nominal_fastest}"
        );
        assert!(fastest <= 0.6 + 1e-6, "MPC reference at {fastest} m/s");
        assert_eq!(s.failures(), 0);
    }

    /// Two DMP-MPC sources on two clocks under `law`, spread replans off and on, ticked with
    /// the controller's accumulated time; `error(k)` is the tracking error reported on tick k
    /// (after sampling, as the controller does). Their references must agree bit for bit on
    /// every tick; returns (replans, replans that used prepared parts).
    fn spread_against_at_once(law: DurationLaw, error: impl Fn(usize) -> f64) -> (u64, u64) {
        use crate::dmp::{Limits, MpcConfig};
        let config = MpcConfig {
            hard: Limits {
                velocity: Some((vec![-0.6, -10.0], vec![0.6, 10.0])),
                ..Limits::default()
            },
            final_tolerance: f64::INFINITY,
            ..MpcConfig::default()
        };
        let source = |spread: bool| {
            let clock = shared_clock(Canonical::Forward, 2.0, law);
            let mpc = crate::dmp::DmpMpc::new(line_dmp(), config.clone()).unwrap();
            let mut s = DmpMpcSource::new(mpc, Arc::clone(&clock), 1, false);
            s.set_spread(spread);
            (s, clock)
        };
        let ((mut a, clock_a), (mut b, clock_b)) = (source(false), source(true));
        let (mut ra, mut rb) = (RefSample::zeros(3), RefSample::zeros(3));
        let mut t = 0.0;
        for k in 0..1500 {
            a.sample(t, &mut ra);
            b.sample(t, &mut rb);
            for (u, v) in [
                (&ra.value, &rb.value),
                (&ra.rate, &rb.rate),
                (&ra.accel, &rb.accel),
            ] {
                let bits = |w: &Vec<f64>| w.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(u), bits(v), "tick {k}");
            }
            for clock in [&clock_a, &clock_b] {
                lock(clock).report_error(error(k));
            }
            t += 0.002;
        }
        assert_eq!(lock(&clock_a).duration, lock(&clock_b).duration);
        assert_eq!(a.mpc().prepared_plans(), 0);
        assert_eq!(a.mpc().solves(), b.mpc().solves());
        (b.mpc().solves() + b.failures(), b.mpc().prepared_plans())
    }

    #[test]
    fn spread_replans_give_the_reference_of_replans_at_once() {
        // Constant τ: every replan but the first is predicted (3 s at 500 Hz, one per 50 ms;
        // the phase ends at 2 s, and the points past it repeat the goal), also those at the
        // times where the clock's increments round differently (0.25, 0.5, 1, 2 s).
        let (replans, prepared) = spread_against_at_once(DurationLaw::Constant, |_| 0.0);
        assert_eq!((replans, prepared), (60, 59));
        // A stretching τ: while the error is above the threshold τ moves in a way the
        // prediction does not foresee and those replans are computed at once; once it relaxes
        // back the prediction holds again.
        let law = DurationLaw::Stretch {
            gain: 5.0,
            threshold: 0.01,
            relax: 0.5,
            max_factor: 4.0,
        };
        let lagging = |k: usize| if (200..400).contains(&k) { 0.05 } else { 0.0 };
        let (replans, prepared) = spread_against_at_once(law, lagging);
        assert!(prepared < replans - 5, "{prepared} of {replans}");
        assert!(prepared > replans / 2, "{prepared} of {replans}");
    }

    #[test]
    fn stretching_slows_the_phase_while_a_task_lags() {
        let law = DurationLaw::Stretch {
            gain: 5.0,
            threshold: 0.01,
            relax: 0.5,
            max_factor: 4.0,
        };
        let clock = shared_clock(Canonical::Forward, 2.0, law);
        let mut s = DmpSource::new(line_dmp(), Arc::clone(&clock), 0, false);
        let mut r = RefSample::zeros(2);
        for k in 0..=250 {
            s.sample(k as f64 * 0.002, &mut r);
            // The task is stuck at its start: the error grows, τ stretches.
            s.observe(&[0.0, 0.0]);
        }
        let c = lock(&clock);
        assert!(c.duration.tau > 2.0, "τ = {}", c.duration.tau);
        assert!(c.phase.x < 0.25, "x = {} should lag 0.5 s / 2 s", c.phase.x);
    }
}
