//! Positional DMP in the thesis's form (Eq. 2.9–2.21, 2.27), for any number of DoF.
//!
//! The learned shape is f_p(x) = φ(x)ᵀw per DoF (Eq. 2.13, 2.19), fitted by regularized least
//! squares to the demonstration (Eq. 2.27). The reference for a start y₀ and goal g is
//!
//! ```text
//!   y_x = k_s·(f_p(x) − f_p(0)) + y₀,   ẏ_x = k_s·f_p'(x)·ẋ,   ÿ_x = k_s·(f_p''(x)·ẋ² + f_p'(x)·ẍ)
//!   k_s = (g − y₀) / (f_p(1) − f_p(0))                                                (Eq. 2.12)
//! ```
//!
//! all analytic in the weights: no integration.
//!
//! **The degenerate case.** When a DoF of the demonstration ends close to where it started (a
//! loop, a there-and-back motion), f_p(1) − f_p(0) ≈ 0 and k_s would blow up or flip sign, and
//! the trajectory would be mirrored. For such a DoF — |f_p(1) − f_p(0)| below
//! [`DEGENERATE_RATIO`] times the demonstration's range — the DMP uses the *unscaled* shape with
//! a linear goal correction instead:
//!
//! ```text
//!   y_x = (f_p(x) − f_p(0)) + y₀ + x·((g − y₀) − (f_p(1) − f_p(0)))
//! ```
//!
//! which keeps the demonstrated shape and amplitude, starts at y₀ and ends at g. [`Dmp::scaling`]
//! says which form each DoF uses.

use nalgebra::{DMatrix, DVector};

use super::kernels::Kernels;

/// Below this |f_p(1) − f_p(0)| / range of the demonstration, a DoF is not spatially scaled.
pub const DEGENERATE_RATIO: f64 = 0.05;

/// How a DoF's reference is scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scaling {
    /// k_s = (g − y₀)/(f_p(1) − f_p(0)) (Eq. 2.12).
    Spatial,
    /// Unscaled shape plus a linear correction to the goal (start ≈ goal in the demonstration).
    Unscaled,
}

/// Position, velocity and acceleration of a reference, per DoF.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// y.
    pub y: Vec<f64>,
    /// ẏ.
    pub yd: Vec<f64>,
    /// ÿ.
    pub ydd: Vec<f64>,
}

impl Sample {
    /// Zeros for `dof` DoF.
    pub fn zeros(dof: usize) -> Self {
        Sample {
            y: vec![0.0; dof],
            yd: vec![0.0; dof],
            ydd: vec![0.0; dof],
        }
    }
}

/// Why a demonstration could not be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Too few samples for the kernels.
    #[error(
        "the demonstration has {samples} samples; fitting {kernels} kernels needs at least {kernels}"
    )]
    TooShort {
        /// Samples.
        samples: usize,
        /// Kernels.
        kernels: usize,
    },
    /// Times are not strictly increasing.
    #[error("time does not increase at sample {index} ({previous} s then {time} s)")]
    TimeNotIncreasing {
        /// Sample index.
        index: usize,
        /// Time before.
        previous: f64,
        /// Time at the index.
        time: f64,
    },
    /// A value is NaN or infinite.
    #[error("sample {index}, DoF {dof} is {value}, not a finite number")]
    NotFinite {
        /// Sample index.
        index: usize,
        /// DoF.
        dof: usize,
        /// The value.
        value: f64,
    },
    /// Samples have different numbers of values.
    #[error("sample {index} has {got} values, the first has {expected}")]
    Ragged {
        /// Sample index.
        index: usize,
        /// Values of the first sample.
        expected: usize,
        /// Values of this one.
        got: usize,
    },
    /// Kernel parameters are invalid.
    #[error(
        "kernels: need 2 to {max} kernels and a width scale in [{lo}, {hi}] (got {n}, {width_scale})",
        max = super::kernels::MAX_KERNELS,
        lo = super::kernels::MIN_WIDTH_SCALE,
        hi = super::kernels::MAX_WIDTH_SCALE
    )]
    BadKernels {
        /// Number asked for.
        n: usize,
        /// Width scale asked for.
        width_scale: f64,
    },
}

/// A positional DMP.
#[derive(Debug, Clone, PartialEq)]
pub struct Dmp {
    kernels: Kernels,
    /// Weights, DoF × N.
    weights: DMatrix<f64>,
    /// Demonstrated start and goal.
    demo_start: Vec<f64>,
    demo_goal: Vec<f64>,
    /// Demonstrated duration τ, s.
    demo_tau: f64,
    scaling: Vec<Scaling>,
    /// f_p(0) and f_p(1) per DoF.
    f0: Vec<f64>,
    f1: Vec<f64>,
    /// Start and goal in use.
    start: Vec<f64>,
    goal: Vec<f64>,
    phi: Vec<f64>,
    dphi: Vec<f64>,
    ddphi: Vec<f64>,
}

/// Fit parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Number of kernels N.
    pub kernels: usize,
    /// Kernel width scale (1.5–2 recommended).
    pub width_scale: f64,
    /// Ridge regularization λ, relative to the mean diagonal of ΦᵀΦ.
    pub regularization: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            kernels: 30,
            width_scale: 1.5,
            regularization: 1e-8,
        }
    }
}

impl Dmp {
    /// Fits a DMP to a demonstration: `times` (s, increasing) and `values[k]` the DoF values at
    /// `times[k]`. The phase of sample k is (tₖ − t₀)/(t_last − t₀).
    pub fn fit(times: &[f64], values: &[Vec<f64>], options: FitOptions) -> Result<Self, FitError> {
        let kernels =
            Kernels::new(options.kernels, options.width_scale).ok_or(FitError::BadKernels {
                n: options.kernels,
                width_scale: options.width_scale,
            })?;
        let n = kernels.len();
        if times.len() < n.max(2) || values.len() != times.len() {
            return Err(FitError::TooShort {
                samples: times.len().min(values.len()),
                kernels: n,
            });
        }
        let dof = values[0].len();
        for (k, v) in values.iter().enumerate() {
            if v.len() != dof {
                return Err(FitError::Ragged {
                    index: k,
                    expected: dof,
                    got: v.len(),
                });
            }
            if let Some((d, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(FitError::NotFinite {
                    index: k,
                    dof: d,
                    value,
                });
            }
            if k > 0 && (times[k].is_nan() || times[k] <= times[k - 1]) {
                return Err(FitError::TimeNotIncreasing {
                    index: k,
                    previous: times[k - 1],
                    time: times[k],
                });
            }
        }
        let t0 = times[0];
        let tau = times[times.len() - 1] - t0;
        // Normal equations ΦᵀΦ w = Φᵀ y, one right-hand side per DoF; Φ is banded (truncation).
        let mut ata = DMatrix::<f64>::zeros(n, n);
        let mut aty = DMatrix::<f64>::zeros(n, dof);
        let (mut phi, mut d1, mut d2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (t, v) in times.iter().zip(values) {
            let x = (t - t0) / tau;
            kernels.eval(x, &mut phi, &mut d1, &mut d2);
            let range = kernels.support(x);
            for i in range.clone() {
                for j in range.clone() {
                    ata[(i, j)] += phi[i] * phi[j];
                }
                for d in 0..dof {
                    aty[(i, d)] += phi[i] * v[d];
                }
            }
        }
        let mean_diag = ata.trace() / n as f64;
        for i in 0..n {
            ata[(i, i)] += options.regularization * mean_diag;
        }
        let weights_t = match ata.cholesky() {
            Some(c) => c.solve(&aty),
            None => {
                return Err(FitError::TooShort {
                    samples: times.len(),
                    kernels: n,
                });
            }
        };
        let weights = weights_t.transpose();
        let demo_start = values[0].clone();
        let demo_goal = values[values.len() - 1].clone();
        let mut dmp = Dmp {
            kernels,
            weights,
            demo_start: demo_start.clone(),
            demo_goal: demo_goal.clone(),
            demo_tau: tau,
            scaling: vec![Scaling::Spatial; dof],
            f0: vec![0.0; dof],
            f1: vec![0.0; dof],
            start: demo_start,
            goal: demo_goal,
            phi,
            dphi: d1,
            ddphi: d2,
        };
        let ranges: Vec<f64> = (0..dof)
            .map(|d| {
                let (lo, hi) = values
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v[d]), hi.max(v[d]))
                    });
                hi - lo
            })
            .collect();
        dmp.refresh(&ranges);
        Ok(dmp)
    }

    /// A DMP from stored parts (see the DMP library file). `ranges` are the demonstration's
    /// ranges per DoF, which decide the scaling form.
    pub fn from_parts(
        kernels: Kernels,
        weights: DMatrix<f64>,
        demo_start: Vec<f64>,
        demo_goal: Vec<f64>,
        demo_tau: f64,
        ranges: &[f64],
    ) -> Option<Self> {
        let dof = weights.nrows();
        if weights.ncols() != kernels.len()
            || demo_start.len() != dof
            || demo_goal.len() != dof
            || ranges.len() != dof
            || demo_tau.is_nan()
            || demo_tau <= 0.0
        {
            return None;
        }
        let n = kernels.len();
        let mut dmp = Dmp {
            kernels,
            weights,
            start: demo_start.clone(),
            goal: demo_goal.clone(),
            demo_start,
            demo_goal,
            demo_tau,
            scaling: vec![Scaling::Spatial; dof],
            f0: vec![0.0; dof],
            f1: vec![0.0; dof],
            phi: vec![0.0; n],
            dphi: vec![0.0; n],
            ddphi: vec![0.0; n],
        };
        dmp.refresh(ranges);
        Some(dmp)
    }

    fn refresh(&mut self, ranges: &[f64]) {
        let dof = self.dof();
        self.kernels
            .eval(0.0, &mut self.phi, &mut self.dphi, &mut self.ddphi);
        for d in 0..dof {
            self.f0[d] = self
                .weights
                .row(d)
                .iter()
                .zip(&self.phi)
                .map(|(w, p)| w * p)
                .sum();
        }
        self.kernels
            .eval(1.0, &mut self.phi, &mut self.dphi, &mut self.ddphi);
        for (d, range) in ranges.iter().enumerate().take(dof) {
            self.f1[d] = self
                .weights
                .row(d)
                .iter()
                .zip(&self.phi)
                .map(|(w, p)| w * p)
                .sum();
            let span = (self.f1[d] - self.f0[d]).abs();
            self.scaling[d] = if span < DEGENERATE_RATIO * range.max(1e-12) {
                Scaling::Unscaled
            } else {
                Scaling::Spatial
            };
        }
    }

    /// Number of DoF.
    pub fn dof(&self) -> usize {
        self.weights.nrows()
    }

    /// The kernels.
    pub fn kernels(&self) -> &Kernels {
        &self.kernels
    }

    /// Weights, DoF × N.
    pub fn weights(&self) -> &DMatrix<f64> {
        &self.weights
    }

    /// Demonstrated start.
    pub fn demo_start(&self) -> &[f64] {
        &self.demo_start
    }

    /// Demonstrated goal.
    pub fn demo_goal(&self) -> &[f64] {
        &self.demo_goal
    }

    /// Demonstrated duration τ, s.
    pub fn demo_tau(&self) -> f64 {
        self.demo_tau
    }

    /// The scaling form of each DoF.
    pub fn scaling(&self) -> &[Scaling] {
        &self.scaling
    }

    /// Start in use.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// Goal in use.
    pub fn goal(&self) -> &[f64] {
        &self.goal
    }

    /// Sets a new start (y₀); lengths must match the DoF (ignored otherwise, returns false).
    pub fn set_start(&mut self, start: &[f64]) -> bool {
        if start.len() != self.dof() {
            return false;
        }
        self.start.copy_from_slice(start);
        true
    }

    /// Sets a new goal g (at run time too); false if the length is wrong.
    pub fn set_goal(&mut self, goal: &[f64]) -> bool {
        if goal.len() != self.dof() {
            return false;
        }
        self.goal.copy_from_slice(goal);
        true
    }

    /// The reference at phase x with phase rates ẋ, ẍ, written into `out`. Allocates nothing.
    pub fn eval(&mut self, x: f64, xd: f64, xdd: f64, out: &mut Sample) {
        let x = x.clamp(0.0, 1.0);
        self.kernels
            .eval(x, &mut self.phi, &mut self.dphi, &mut self.ddphi);
        let range = self.kernels.support(x);
        for d in 0..self.dof() {
            let (mut f, mut f1, mut f2) = (0.0, 0.0, 0.0);
            for i in range.clone() {
                let w = self.weights[(d, i)];
                f += w * self.phi[i];
                f1 += w * self.dphi[i];
                f2 += w * self.ddphi[i];
            }
            let (y0, g, span) = (self.start[d], self.goal[d], self.f1[d] - self.f0[d]);
            match self.scaling[d] {
                Scaling::Spatial => {
                    let ks = (g - y0) / span;
                    out.y[d] = ks * (f - self.f0[d]) + y0;
                    out.yd[d] = ks * f1 * xd;
                    out.ydd[d] = ks * (f2 * xd * xd + f1 * xdd);
                }
                Scaling::Unscaled => {
                    let c = (g - y0) - span;
                    out.y[d] = f - self.f0[d] + y0 + x * c;
                    out.yd[d] = (f1 + c) * xd;
                    out.ydd[d] = f2 * xd * xd + (f1 + c) * xdd;
                }
            }
        }
    }

    /// The basis row of DoF-independent weights at phase x: φ(x) (for the MPC's Φ matrix).
    pub fn basis(&mut self, x: f64) -> (&[f64], &[f64], &[f64]) {
        self.kernels.eval(
            x.clamp(0.0, 1.0),
            &mut self.phi,
            &mut self.dphi,
            &mut self.ddphi,
        );
        (&self.phi, &self.dphi, &self.ddphi)
    }

    /// φ(x), dφ/dx and d²φ/dx² (N each) at the phase of the last [`Dmp::eval`] or
    /// [`Dmp::basis`] call, clamped into [0, 1]: the kernels that call evaluated, so a caller that
    /// needs both the reference and the basis at one phase evaluates the kernels once.
    pub fn kernel_values(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.phi, &self.dphi, &self.ddphi)
    }

    /// f_p(0) and f_p(1) of a DoF (the affine offsets of the reference).
    pub fn shape_ends(&self, dof: usize) -> (f64, f64) {
        (self.f0[dof], self.f1[dof])
    }

    /// RMS of (reference − demonstration) over the samples, per DoF, reproducing the
    /// demonstration with its own start, goal and a linear phase.
    pub fn fit_error(&mut self, times: &[f64], values: &[Vec<f64>]) -> Vec<f64> {
        let dof = self.dof();
        let (start, goal) = (self.start.clone(), self.goal.clone());
        self.start.copy_from_slice(&self.demo_start.clone());
        self.goal.copy_from_slice(&self.demo_goal.clone());
        let mut s = Sample::zeros(dof);
        let mut sum = DVector::<f64>::zeros(dof);
        let t0 = times.first().copied().unwrap_or(0.0);
        for (t, v) in times.iter().zip(values) {
            self.eval((t - t0) / self.demo_tau, 1.0 / self.demo_tau, 0.0, &mut s);
            for d in 0..dof {
                sum[d] += (s.y[d] - v[d]).powi(2);
            }
        }
        self.start = start;
        self.goal = goal;
        let count = times.len().max(1) as f64;
        sum.iter().map(|e| (e / count).sqrt()).collect()
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    /// A minimum-jerk-like 2-DoF reach plus a 1-DoF there-and-back, 10 s at 500 Hz.
    pub(crate) fn demo() -> (Vec<f64>, Vec<Vec<f64>>) {
        let times: Vec<f64> = (0..=5000).map(|k| k as f64 * 0.002).collect();
        let values = times
            .iter()
            .map(|t| {
                let s = t / 10.0;
                let mj = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
                vec![
                    0.3 + 0.4 * mj,
                    -0.1 + 0.2 * mj + 0.05 * (std::f64::consts::PI * s).sin(),
                    0.2 * (std::f64::consts::PI * s).sin().powi(2),
                ]
            })
            .collect();
        (times, values)
    }

    #[test]
    fn reproduces_the_demonstration_within_one_percent_of_its_range() {
        let (t, v) = demo();
        let mut dmp = Dmp::fit(&t, &v, FitOptions::default()).unwrap();
        let rms = dmp.fit_error(&t, &v);
        for (d, e) in rms.iter().enumerate() {
            let range = v.iter().map(|s| s[d]).fold(f64::NEG_INFINITY, f64::max)
                - v.iter().map(|s| s[d]).fold(f64::INFINITY, f64::min);
            assert!(*e <= 0.01 * range, "DoF {d}: RMS {e} vs range {range}");
        }
        // Start and goal hit exactly.
        let mut s = Sample::zeros(3);
        dmp.eval(0.0, 0.1, 0.0, &mut s);
        for d in 0..3 {
            assert!((s.y[d] - v[0][d]).abs() < 1e-12);
        }
        dmp.eval(1.0, 0.1, 0.0, &mut s);
        for d in 0..3 {
            assert!((s.y[d] - v[5000][d]).abs() < 1e-12);
        }
        assert_eq!(
            dmp.scaling(),
            &[Scaling::Spatial, Scaling::Spatial, Scaling::Unscaled]
        );
    }

    #[test]
    fn velocity_and_acceleration_are_the_derivatives_of_position() {
        let (t, v) = demo();
        let mut dmp = Dmp::fit(&t, &v, FitOptions::default()).unwrap();
        dmp.set_goal(&[0.9, 0.3, 0.1]);
        let tau = 4.0;
        let (mut a, mut b, mut c) = (Sample::zeros(3), Sample::zeros(3), Sample::zeros(3));
        let h = 1e-5;
        for k in 1..40 {
            let x = k as f64 / 40.0;
            dmp.eval(x, 1.0 / tau, 0.0, &mut a);
            dmp.eval(x + h / tau, 1.0 / tau, 0.0, &mut b);
            dmp.eval(x - h / tau, 1.0 / tau, 0.0, &mut c);
            for d in 0..3 {
                let vel = (b.y[d] - c.y[d]) / (2.0 * h);
                let acc = (b.yd[d] - c.yd[d]) / (2.0 * h);
                assert!(
                    (vel - a.yd[d]).abs() < 1e-6 * (1.0 + a.yd[d].abs()),
                    "ẏ DoF {d} at {x}"
                );
                assert!(
                    (acc - a.ydd[d]).abs() < 1e-4 * (1.0 + a.ydd[d].abs()),
                    "ÿ DoF {d} at {x}"
                );
            }
        }
    }

    #[test]
    fn degenerate_dof_keeps_its_shape_and_reaches_a_new_goal() {
        let (t, v) = demo();
        let mut dmp = Dmp::fit(&t, &v, FitOptions::default()).unwrap();
        // DoF 2 starts and ends at 0: unscaled. Move its goal to 0.05; no blow-up, no mirror.
        dmp.set_goal(&[v[5000][0], v[5000][1], 0.05]);
        let mut s = Sample::zeros(3);
        let mut peak: f64 = 0.0;
        for k in 0..=100 {
            dmp.eval(k as f64 / 100.0, 0.1, 0.0, &mut s);
            peak = peak.max(s.y[2]);
            assert!(s.y[2] > -0.01, "mirrored: {}", s.y[2]);
        }
        assert!((peak - 0.2).abs() < 0.03, "peak {peak} should stay ≈ 0.2");
        dmp.eval(1.0, 0.1, 0.0, &mut s);
        assert!((s.y[2] - 0.05).abs() < 1e-12);
    }

    /// Phases of the velocity's sign changes (the extrema) of DoF `d`.
    fn extrema(dmp: &mut Dmp, d: usize) -> Vec<f64> {
        let mut s = Sample::zeros(dmp.dof());
        let mut out = Vec::new();
        let mut last = 0.0;
        for k in 1..1000 {
            let x = k as f64 / 1000.0;
            dmp.eval(x, 1.0, 0.0, &mut s);
            if k > 1 && s.yd[d].signum() != last && s.yd[d].abs() > 1e-9 {
                out.push(x);
            }
            if s.yd[d].abs() > 1e-9 {
                last = s.yd[d].signum();
            }
        }
        out
    }

    #[test]
    fn generalization_to_a_new_start_and_goal_keeps_the_shape() {
        // A reach with an overshoot-and-return bump: two extrema inside the motion.
        let times: Vec<f64> = (0..=2500).map(|k| k as f64 * 0.002).collect();
        let values: Vec<Vec<f64>> = times
            .iter()
            .map(|t| {
                let s = t / 5.0;
                let mj = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
                vec![0.5 * mj + 0.15 * (2.0 * std::f64::consts::PI * s).sin()]
            })
            .collect();
        let mut dmp = Dmp::fit(&times, &values, FitOptions::default()).unwrap();
        let demo = extrema(&mut dmp, 0);
        assert_eq!(demo.len(), 2, "the demo has two extrema: {demo:?}");
        // Topological equivalence: the same extrema, in the same order, at the same phases,
        // for a farther goal and another start.
        dmp.set_start(&[-0.2]);
        dmp.set_goal(&[0.9]);
        let moved = extrema(&mut dmp, 0);
        assert_eq!(moved.len(), demo.len(), "{moved:?} vs {demo:?}");
        for (a, b) in moved.iter().zip(&demo) {
            assert!((a - b).abs() <= 2e-3, "extremum moved from {b} to {a}");
        }
        let mut s = Sample::zeros(1);
        dmp.eval(0.0, 1.0, 0.0, &mut s);
        assert!((s.y[0] + 0.2).abs() < 1e-12);
        dmp.eval(1.0, 1.0, 0.0, &mut s);
        assert!((s.y[0] - 0.9).abs() < 1e-12);
    }

    #[test]
    fn bad_demonstrations_are_errors_that_say_where() {
        let (t, mut v) = demo();
        v[10][1] = f64::NAN;
        let err = Dmp::fit(&t, &v, FitOptions::default()).unwrap_err();
        assert_eq!(
            err.to_string(),
            "sample 10, DoF 1 is NaN, not a finite number"
        );
        let (mut t, v) = demo();
        t[5] = t[4];
        assert!(matches!(
            Dmp::fit(&t, &v, FitOptions::default()),
            Err(FitError::TimeNotIncreasing { index: 5, .. })
        ));
        assert!(matches!(
            Dmp::fit(&t[..10], &v[..10], FitOptions::default()),
            Err(FitError::TooShort { .. })
        ));
    }
}
