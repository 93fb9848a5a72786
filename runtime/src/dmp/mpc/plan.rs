//! One plan as a sequence of parts: the horizon's points and window ([`DmpMpc::begin`]), the
//! nominal at the points a chunk at a time, the rows and the factor, one DoF's active-set solve
//! at a time, the check ([`DmpMpc::part`]); then the clarabel fallback if needed and the commit
//! ([`DmpMpc::finish`]).
//!
//! A plan at the replan tick runs every part at once ([`DmpMpc::try_plan`]); a plan prepared
//! ahead ([`DmpMpc::prepare`], `ahead.rs`) runs the same parts on earlier ticks in its own
//! [`Scratch`]. The parts read nothing but the inputs, the nominal, the configuration and the
//! buffers they wrote themselves, so both give the same plan bit for bit.

use super::*;

/// Horizon points whose nominal one part evaluates (~2.4 k instructions each for 3 DoF).
pub(super) const POINTS_PER_PART: usize = 20;

/// The buffers one plan writes and reads: everything of a plan but its result (the correction)
/// and clarabel's data.
#[derive(Debug, Clone)]
pub(super) struct Scratch {
    /// The window width W the buffers are sized for.
    pub(super) window: usize,
    /// Phases x₀..x_N, then the substeps of the first two steps.
    pub(super) points: Vec<f64>,
    /// Window rows of the basis: ((k·3 + order)·W + j).
    pub(super) basis: Vec<f64>,
    /// Nominal reference at the points: ((k·dof + d)·3 + order).
    pub(super) reference: Vec<f64>,
    /// Per constraint row: does it apply at this call.
    pub(super) active: Vec<bool>,
    pub(super) sample: Sample,
    pub(super) gram: Vec<f64>,
    pub(super) b: Vec<f64>,
    /// The solution (active set or clarabel), clarabel's layout.
    pub(super) x: Vec<f64>,
    pub(super) dual: DualActiveSet,
}

impl Scratch {
    /// Buffers for `points` points and `dof` DoF, before the window is known.
    pub(super) fn new(points: usize, dof: usize) -> Self {
        Scratch {
            window: 0,
            points: vec![0.0; points],
            basis: Vec::new(),
            reference: vec![0.0; points * dof * 3],
            active: Vec::new(),
            sample: Sample::zeros(dof),
            gram: Vec::new(),
            b: Vec::new(),
            x: Vec::new(),
            dual: DualActiveSet::default(),
        }
    }
}

/// A plan in progress: what [`DmpMpc::begin`] found and the next part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Plan {
    /// ẋ = 1/τ.
    xd: f64,
    /// Kernels the points see, lo..hi, and the window's first kernel.
    lo: usize,
    hi: usize,
    start: usize,
    pub(super) next: Stage,
    /// Active-set steps so far.
    steps: u32,
}

/// The next part of a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Stage {
    /// The nominal at points k.. (a chunk of [`POINTS_PER_PART`]).
    Points(usize),
    /// Finiteness, b and the row activity.
    Rows,
    /// The Gram block, then for the active set G, its factor and the basis rows' norms.
    Gram,
    /// The active-set solve of DoF d.
    Solve(usize),
    /// The check of the active set's solution.
    Check,
    /// Every part done.
    Done(Outcome),
}

/// How the parts ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Outcome {
    /// The active set's solution passed the check.
    Ready,
    /// The plan goes to clarabel (active set off, failed, or rejected by the check).
    Clarabel,
    /// The plan fails (the last one is kept).
    Failed(MpcFailure),
}

/// Why [`DmpMpc::begin`] did not start a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum NotBegun {
    /// The plan fails at once.
    Failed(MpcFailure),
    /// The window would have to grow (only when the caller does not allow it).
    NeedsResize,
}

/// Whether every value is finite: v·0 is ±0 for a finite v and NaN otherwise, and a NaN stays
/// in a sum. Four independent sums, so that the loop vectorizes (the check was ~28 k
/// instructions of a Table 3.3 plan as `iter().all(is_finite)`).
pub(super) fn all_finite(values: &[f64]) -> bool {
    let mut lanes = [0.0_f64; 4];
    let chunks = values.chunks_exact(4);
    for (lane, v) in lanes.iter_mut().zip(chunks.remainder()) {
        *lane += v * 0.0;
    }
    for c in chunks {
        for (lane, v) in lanes.iter_mut().zip(c) {
            *lane += v * 0.0;
        }
    }
    lanes.iter().all(|l| *l == 0.0)
}

impl Plan {
    /// Whether every part is done.
    pub(super) fn done(&self) -> bool {
        matches!(self.next, Stage::Done(_))
    }
}

impl DmpMpc {
    /// The plan at once: every part, then the fallback and the commit.
    pub(super) fn try_plan(&mut self, x: f64, tau: f64, current: &Sample) -> MpcStatus {
        match self.begin(x, tau, current, true) {
            Ok(plan) => self.finish(plan, current),
            Err(NotBegun::Failed(reason)) => fail(reason),
            // A resize is allowed here.
            Err(NotBegun::NeedsResize) => fail(MpcFailure::Numerical),
        }
    }

    /// Checks the inputs, writes the points into `ws` and finds the window (growing it if
    /// `may_resize`).
    pub(super) fn begin(
        &mut self,
        x: f64,
        tau: f64,
        current: &Sample,
        may_resize: bool,
    ) -> Result<Plan, NotBegun> {
        let dof = self.dof;
        let state_ok = current.y.len() == dof
            && current.yd.len() == dof
            && current.y.iter().chain(&current.yd).all(|v| v.is_finite());
        if !(x.is_finite() && tau.is_finite() && tau > 0.0 && state_ok) {
            return Err(NotBegun::Failed(MpcFailure::InvalidInput));
        }
        let x0 = x.clamp(0.0, 1.0);
        let xd = 1.0 / tau;
        let dx = self.config.step / tau;
        let (horizon, substeps) = (self.config.horizon, self.config.substeps);
        for (k, p) in self.ws.points.iter_mut().enumerate() {
            let t = if k <= horizon {
                k as f64
            } else {
                substep_offset(k - horizon - 1, substeps)
            };
            *p = (x0 + t * dx).min(1.0);
        }
        // The substeps lie inside [x₀, x₂]: the supports of x₀ and x_N bound the union.
        let kernels = self.nominal.kernels();
        let lo = kernels.support(x0).start;
        let hi = kernels.support(self.ws.points[horizon]).end;
        if hi - lo > self.window {
            if !may_resize {
                return Err(NotBegun::NeedsResize);
            }
            let width = self.window_for(dx).max(hi - lo);
            self.resize(width);
        }
        let start = lo.min(self.n_kernels - self.window);
        Ok(Plan {
            xd,
            lo,
            hi,
            start,
            next: Stage::Points(0),
            steps: 0,
        })
    }

    /// Runs the next part of `plan` on `ws`.
    pub(super) fn part(&mut self, plan: &mut Plan, current: &Sample) {
        let (dof, w) = (self.dof, self.window);
        plan.next = match plan.next {
            Stage::Points(first) => {
                let n_points = self.ws.points.len();
                let end = (first + POINTS_PER_PART).min(n_points);
                self.eval_points(plan, first..end);
                if end == n_points {
                    Stage::Rows
                } else {
                    Stage::Points(end)
                }
            }
            Stage::Rows => {
                if all_finite(&self.ws.basis) && all_finite(&self.ws.reference) {
                    self.fill_b(current);
                    Stage::Gram
                } else {
                    Stage::Done(Outcome::Failed(MpcFailure::Numerical))
                }
            }
            Stage::Gram => {
                self.fill_gram();
                if self.use_active_set {
                    self.factor()
                } else {
                    Stage::Done(Outcome::Clarabel)
                }
            }
            Stage::Solve(d) => {
                self.build_rows(d);
                let ws = &mut self.ws;
                match ws.dual.solve(&ws.basis, w) {
                    Ok(steps) => {
                        plan.steps += steps;
                        let n_soft = self.soft_orders.len();
                        for j in 0..w {
                            ws.x[d * w + j] = ws.dual.x[j];
                        }
                        for s in 0..n_soft {
                            ws.x[dof * w + d * n_soft + s] = ws.dual.x[w + s];
                        }
                        if d + 1 < dof {
                            Stage::Solve(d + 1)
                        } else {
                            Stage::Check
                        }
                    }
                    Err(_) => Stage::Done(Outcome::Clarabel),
                }
            }
            Stage::Check => Stage::Done(if self.check(&self.ws.x, current) {
                Outcome::Ready
            } else {
                Outcome::Clarabel
            }),
            done @ Stage::Done(_) => done,
        };
    }

    /// Basis rows of the window and the nominal reference at points `range`. x_k lies in [0, 1],
    /// so the nominal's kernels at x_k are the basis (evaluated once).
    fn eval_points(&mut self, plan: &Plan, range: std::ops::Range<usize>) {
        let (dof, w) = (self.dof, self.window);
        let (xd, start) = (plan.xd, plan.start);
        let ws = &mut self.ws;
        for k in range {
            let xk = ws.points[k];
            self.nominal.eval(xk, xd, 0.0, &mut ws.sample);
            let (phi, dphi, ddphi) = self.nominal.kernel_values();
            let row = &mut ws.basis[k * 3 * w..(k + 1) * 3 * w];
            for j in 0..w {
                let i = start + j;
                row[j] = phi[i];
                row[w + j] = dphi[i] * xd;
                row[2 * w + j] = ddphi[i] * xd * xd;
            }
            for d in 0..dof {
                let r = &mut ws.reference[(k * dof + d) * 3..(k * dof + d + 1) * 3];
                r[0] = ws.sample.y[d];
                r[1] = ws.sample.yd[d];
                r[2] = ws.sample.ydd[d];
            }
        }
    }

    /// For the active set: G = 2·(Gram + ridge·I) (2·slack_weight for the slacks), its Cholesky
    /// factor and the basis rows' norms.
    fn factor(&mut self) -> Stage {
        let w = self.window;
        let n = w + self.soft_orders.len();
        let ws = &mut self.ws;
        let gi = &mut ws.dual;
        gi.resize(n, ws.points.len());
        for i in 0..n {
            for j in 0..=i {
                gi.chol[i * n + j] = if i < w {
                    2.0 * (ws.gram[i * w + j] + if i == j { self.config.ridge } else { 0.0 })
                } else if i == j {
                    2.0 * self.config.slack_weight
                } else {
                    0.0
                };
            }
        }
        if !cholesky(&mut gi.chol, n) {
            return Stage::Done(Outcome::Clarabel);
        }
        for (kb, norm) in gi.basis_norms.iter_mut().enumerate() {
            let row = &ws.basis[kb * w..(kb + 1) * w];
            *norm = row.iter().map(|a| a * a).sum::<f64>();
        }
        Stage::Solve(0)
    }

    /// The parts left, the clarabel fallback if they ask for it, and the commit: the window
    /// kernels the points see take the solution, the others keep theirs.
    pub(super) fn finish(&mut self, mut plan: Plan, current: &Sample) -> MpcStatus {
        while !plan.done() {
            self.part(&mut plan, current);
        }
        let status = match plan.next {
            Stage::Done(Outcome::Ready) => MpcStatus::ActiveSet { steps: plan.steps },
            Stage::Done(Outcome::Failed(reason)) => return fail(reason),
            _ => match self.solve_with_clarabel(current) {
                Ok(iterations) => MpcStatus::Solved { iterations },
                Err(reason) => return fail(reason),
            },
        };
        let (n, w) = (self.n_kernels, self.window);
        for d in 0..self.dof {
            for i in plan.lo..plan.hi {
                self.correction[d * n + i] = self.ws.x[d * w + i - plan.start];
            }
        }
        if self.nominal_changed {
            self.base.clone_from(&self.nominal);
            self.nominal_changed = false;
        }
        status
    }
}
