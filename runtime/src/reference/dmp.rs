//! DMP references (`dmp(…)`, `dmp_mpc(…)` in the language): a [`Reference`] that samples a DMP
//! at the phase of the shared [`PhaseClock`](super::PhaseClock). Sources report their tracking
//! error through [`Reference::observe`], which the clock's duration law may use to stretch τ.

use std::sync::Arc;

use nalgebra::UnitQuaternion;

use super::clock::{SharedClock, lock};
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
#[derive(Debug)]
pub struct DmpMpcSource {
    mpc: DmpMpc,
    clock: SharedClock,
    offset: usize,
    from_state: bool,
    last_plan: Option<f64>,
    current: Sample,
    last_status: Option<MpcStatus>,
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
            current: Sample::zeros(dof),
            last_status: None,
        }
    }

    /// Plans that failed and kept the previous plan.
    pub fn failures(&self) -> u64 {
        self.mpc.failures()
    }

    /// The status of the last plan.
    pub fn last_status(&self) -> Option<MpcStatus> {
        self.last_status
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
        let (x, xd, xdd, tau) = {
            let mut clock = lock(&self.clock);
            clock.advance_to(t);
            (
                clock.phase.x,
                clock.phase.xd,
                clock.phase.xdd,
                clock.duration.tau,
            )
        };
        let step = self.mpc.config().step;
        let due = self.last_plan.is_none_or(|last| t - last >= step - 1e-9);
        if due {
            // The plan's own state at x (the nominal before the first plan).
            self.mpc.eval(x, 1.0 / tau, 0.0, &mut self.current);
            self.last_status = Some(self.mpc.plan(x, tau, &self.current));
            self.last_plan = Some(t);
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
