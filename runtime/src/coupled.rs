//! The coupled composition of tasks: one joint command for every priority matrix
//! ([`crate::controller::Objective::Coupled`], the default).
//!
//! # The problem with composing independent task commands
//!
//! Each task `i` asks for a task velocity `vᵢ` (Eq. 2.36 plus its compensation):
//!
//! ```text
//!     vᵢ = J̃ᵢ·q̇₋ + (M·ξ̈ᵣ + D·(ξ̇ᵣ − J̃ᵢ·q̇₋) + K·(ξᵣ − ξᵢ))·Δt
//! ```
//!
//! where `q̇₋` is the last command. The thesis (Eq. 2.51) gives each task its own joint
//! velocity `q̇′ᵢ`, optimized as if the task were alone, and sums them: `q̇ = Σᵢ Pᵢ·q̇′ᵢ`. Two
//! tasks that share a direction (equal or soft priority) then both re-issue the shared part
//! `J̃ᵢ·q̇₋`: the velocity loop's factor per tick becomes up to `n_t·(1 − D·Δt)` instead of
//! `1 − D·Δt`, and for `n_t = 2, D·Δt = 0.16` the command diverges within ticks. A task under a
//! strict one also ignores what the higher task's motion does in its own space, and so tracks
//! only through its `K` term (centimetres of lag on a feasible secondary task).
//!
//! # The coupled composition
//!
//! Measure every task's error on the **whole** command, `eᵢ = J̃ᵢ·q̇ − vᵢ`, and let each task
//! push on the command only through its own projector `Pᵢ` (Alg. 1, W = I, so `Pᵢ` is
//! symmetric with eigenvalues in [0, 1]). The command is the q̇ at which these pushes balance:
//!
//! ```text
//!     Σᵢ Pᵢ·J̃ᵢᵀ·(J̃ᵢ·q̇ − vᵢ) + ρ·q̇ = 0,   i.e.   (Σᵢ Pᵢ·J̃ᵢᵀ·J̃ᵢ + ρ·I)·q̇ = Σᵢ Pᵢ·J̃ᵢᵀ·vᵢ
//! ```
//!
//! one n×n linear system per tick (LU with partial pivoting, in place). What it gives:
//!
//! * **Strict levels are exact and compensated.** For `1 > 2 > 3`, `P₁ = I`, `P₂ = N₁`,
//!   `P₃ = N₁₂`, and the three terms lie in the mutually orthogonal subspaces `row(J̃₁)`,
//!   `row(J̃₁, J̃₂) ⊖ row(J̃₁)` and the rest, so each vanishes on its own: `J̃₁ᵀe₁ = 0` (task 1
//!   as if alone), `N₁J̃₂ᵀe₂ = 0` (task 2's best in N₁ *given* task 1's motion — the classical
//!   compensated law `(J̃₂N₁)⁺(v₂ − J̃₂q̇₁)`), and so on. More generally, a task `h` that every
//!   other task sees either strictly above or strictly below it (transitively) is untouched by
//!   the tasks below: their terms lie in `null(J̃_h, J̃_above)`.
//! * **Equal levels are their union.** With `A_ij = A_ji = 0` the projectors are the identity
//!   and the system is the normal equations of the stacked task: position + orientation at one
//!   level is the pose task.
//! * **Soft levels are a weighted compromise.** Two tasks on one shared direction with
//!   `A₁₂ = α`, `A₂₁ = β` get `q̇ = ((1−α)·v₁ + (1−β)·v₂) / (2 − α − β)`: task 1's weight grows
//!   continuously and monotonically with β from ½ (equal) to 1 (strict) and falls with α.
//!   When both defer (α = β = 1) nobody moves in the shared direction (ρ keeps it at rest).
//! * **The loop is stable for every A.** With one damping D for all tasks, the `J̃ᵢ·q̇₋` terms
//!   sum to `M·q̇₋`, so the velocity factor per tick is exactly `1 − D·Δt`, the single-task
//!   value, whatever the priorities. With one K, linearizing `ξᵢ = J̃ᵢ·q` gives the same
//!   `ë + D·ė + K·e = 0` in joint space. Gains that differ between tasks mix these factors.
//!
//! Near a singularity a task's least-squares velocity grows as 1/σ and flips sign as the arm
//! passes through it (a target out of reach chatters at the velocity limits). Before the solve,
//! [`damp_singular_directions`] therefore scales each Cartesian motion task's velocity along a
//! direction of J̃ᵢ with σ < ε by σ²/ε² (damped least squares on the weak directions only);
//! away from singularities nothing changes.
//!
//! The limits are then applied by a small QP in q̇ (joint rows and Cartesian bounds): the
//! command closest to q̇* in the metric `H = Σᵢ wᵢ·J̃ᵢᵀ·J̃ᵢ`, so a clamped joint is made up by
//! the others where the tasks care most (see [`priority_weights`]).

use nalgebra::DMatrix;

mod kernels;
use kernels::{accumulate, add_combination, add_products, fill_columns, gather, project};

/// Workspace of the coupled solve, sized once; [`CoupledWorkspace::solve`] allocates nothing.
#[derive(Debug, Clone)]
pub struct CoupledWorkspace {
    n: usize,
    system: DMatrix<f64>,
    rhs: Vec<f64>,
    /// J̃ₜᵀJ̃ₜ on the task's columns (a task of many rows).
    gram: DMatrix<f64>,
    gram_v: Vec<f64>,
    /// Pₜ·J̃ₜᵀ (n × m, m < n/2), for the tasks with few rows, column-major.
    pj: Vec<f64>,
    /// The columns of the task's rows with a non-zero entry, ascending (capacity n).
    cols: Vec<usize>,
    /// 0, 1, …, n − 1.
    iota: Vec<usize>,
    /// A task's entries on its columns, column by column (M·u ≤ 3n), for `gather`.
    coef: Vec<f64>,
    /// `coef` with each entry twice (the two lanes of a vector).
    coef_pairs: Vec<[f64; 2]>,
    /// One column being summed (n).
    column: Vec<f64>,
    perm: Vec<usize>,
    /// The unconstrained command q̇*, after a successful [`solve`](CoupledWorkspace::solve).
    pub target: Vec<f64>,
    /// The QP's metric H = Σᵢ wᵢ·J̃ᵢᵀ·J̃ᵢ (without ρ), after
    /// [`build_metric`](CoupledWorkspace::build_metric).
    pub metric: DMatrix<f64>,
}

/// Why the coupled solve gave no command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoupledError {
    /// A value was not finite, or the system is singular to working precision.
    Singular,
}

impl CoupledWorkspace {
    /// A workspace for `n` joints.
    pub fn new(n: usize) -> Self {
        CoupledWorkspace {
            n,
            system: DMatrix::zeros(n, n),
            rhs: vec![0.0; n],
            gram: DMatrix::zeros(n, n),
            gram_v: vec![0.0; n],
            pj: vec![0.0; n * (n / 2)],
            cols: Vec::with_capacity(n),
            iota: (0..n).collect(),
            coef: vec![0.0; 3 * n],
            coef_pairs: vec![[0.0; 2]; 3 * n],
            column: vec![0.0; n],
            perm: vec![0; n],
            target: vec![0.0; n],
            metric: DMatrix::zeros(n, n),
        }
    }

    /// Solves `(Σᵢ Pᵢ·J̃ᵢᵀ·J̃ᵢ + ρI)·q̇ = Σᵢ Pᵢ·J̃ᵢᵀ·vᵢ` into [`target`](Self::target).
    ///
    /// `j_aug` holds the tasks' J̃ᵢ stacked (task `i` in rows `rows[i].0 .. rows[i].0 +
    /// rows[i].1`), `v` their desired velocities in the same rows, `p = [P₁ … Pₙₜ]` the
    /// projector (n × n_t·n). Every value must be finite (else the solve fails or gives a
    /// non-finite command).
    ///
    /// **Cost.** A task's terms are summed over the columns where its rows are not zero only
    /// (a one-joint task has one): a product with a zero entry adds an exact zero to every
    /// sum, so the sums are those over all n columns, in the same order, to the bit (but for
    /// the sign of a zero). A task of m rows on u such columns costs O(n·u·m) for Pₜ·J̃ₜᵀ and
    /// the system when 2m < n (else O(n·u²) with O(u²·m) for J̃ₜᵀJ̃ₜ); the LU is O(n³) once.
    pub fn solve(
        &mut self,
        j_aug: &DMatrix<f64>,
        rows: &[(usize, usize)],
        v: &[f64],
        p: &DMatrix<f64>,
        rho: f64,
    ) -> Result<(), CoupledError> {
        let n = self.n;
        // Column by column (see `fill_columns`).
        fill_columns(self.system.as_mut_slice(), n);
        self.rhs.fill(0.0);
        for (t, &(row, m)) in rows.iter().enumerate() {
            // system += Pₜ·G, rhs += Pₜ·g. A task of few rows (2m < n) takes them as
            // (Pₜ·J̃ₜᵀ)·J̃ₜ and (Pₜ·J̃ₜᵀ)·vₜ: O(n²·m) instead of O(n³).
            let block = &p.as_slice()[t * n * n..(t + 1) * n * n];
            if 2 * m < n {
                self.add_few_rows(j_aug, row, m, &v[row..row + m], block);
            } else {
                self.add_many_rows(j_aug, row, m, v, block);
            }
        }
        for d in 0..n {
            self.system[(d, d)] += rho;
        }
        self.target.copy_from_slice(&self.rhs);
        if !lu_solve_in_place(&mut self.system, &mut self.perm, &mut self.target) {
            self.target.fill(0.0);
            return Err(CoupledError::Singular);
        }
        Ok(())
    }

    /// A task of m rows, 2m < n: system += (Pₜ·J̃ₜᵀ)·J̃ₜ and rhs += (Pₜ·J̃ₜᵀ)·vₜ, on the task's
    /// columns; `block` is Pₜ, column-major.
    fn add_few_rows(
        &mut self,
        j_aug: &DMatrix<f64>,
        row: usize,
        m: usize,
        v: &[f64],
        block: &[f64],
    ) {
        let n = self.n;
        let stride = j_aug.nrows();
        let j = j_aug.as_slice();
        // The task's non-zero columns; its entries are read from `j_aug` in place.
        self.nonzero_columns(j_aug, row, m);
        // A joint task (1 row) and a Cartesian position task (3) through the kernels of a
        // constant M; other sizes in general (a third instance moved the crate's codegen units:
        // the peer bench measured 0.9 M instructions more).
        match m {
            1 => return self.add_rows_of::<1>(j, stride, row, v, block),
            3 => return self.add_rows_of::<3>(j, stride, row, v, block),
            _ => {}
        }
        let entry = |i: usize, k: usize| j[k * stride + row + i];
        // Pₜ·J̃ₜᵀ, column i summed over the task's columns k in order.
        let pj = &mut self.pj[..n * m];
        for (i, out) in pj.chunks_exact_mut(n).enumerate() {
            out.fill(0.0);
            accumulate(out, block, n, &self.cols, |k| entry(i, k));
        }
        let pj = &self.pj[..n * m];
        let iota = &self.iota[..m];
        add_combination(&mut self.rhs, pj, n, iota, |i| v[i], &mut self.column);
        for &b in &self.cols {
            let out = &mut self.system.as_mut_slice()[b * n..(b + 1) * n];
            add_combination(out, pj, n, iota, |i| entry(i, b), &mut self.column);
        }
    }

    /// [`add_few_rows`](Self::add_few_rows) for M ≤ 3 rows, `cols` set: the same sums by the
    /// kernels below (the task's entries gathered once, Pₜ·J̃ₜᵀ summed in
    /// registers, the system's columns two at a time).
    fn add_rows_of<const M: usize>(
        &mut self,
        j: &[f64],
        stride: usize,
        row: usize,
        v: &[f64],
        block: &[f64],
    ) {
        let n = self.n;
        let coef = &mut self.coef[..self.cols.len() * M];
        gather::<M>(j, stride, row, &self.cols, coef);
        let pj = &mut self.pj[..n * M];
        project::<M>(pj, block, n, &self.cols, coef, &mut self.coef_pairs);
        let iota = &self.iota[..M];
        add_combination(&mut self.rhs, pj, n, iota, |i| v[i], &mut self.column);
        add_products::<M>(self.system.as_mut_slice(), pj, n, &self.cols, coef);
    }

    /// Builds [`metric`](Self::metric) `H = Σᵢ wᵢ·J̃ᵢᵀ·J̃ᵢ` for the tasks of
    /// [`solve`](Self::solve) (`weights` the wᵢ): only the limit QP reads it, so the controller
    /// builds it when q̇* breaks a limit. Entry (a, b) adds `wᵢ·Σᵣ J̃ᵢ[r, a]·J̃ᵢ[r, b]` per task in
    /// order, on the task's non-zero columns (elsewhere the term is an exact zero), O(u²·m).
    pub fn build_metric(&mut self, j_aug: &DMatrix<f64>, rows: &[(usize, usize)], weights: &[f64]) {
        let stride = j_aug.nrows();
        let j = j_aug.as_slice();
        fill_columns(self.metric.as_mut_slice(), self.n);
        for (&(row, m), &w) in rows.iter().zip(weights) {
            self.nonzero_columns(j_aug, row, m);
            for (x, &a) in self.cols.iter().enumerate() {
                for &b in &self.cols[x..] {
                    let mut s = 0.0;
                    for r in row..row + m {
                        s += j[a * stride + r] * j[b * stride + r];
                    }
                    self.metric[(a, b)] += w * s;
                    if a != b {
                        self.metric[(b, a)] += w * s;
                    }
                }
            }
        }
    }

    /// The columns where rows `row..row + m` of `j_aug` have a non-zero entry, into `cols`.
    fn nonzero_columns(&mut self, j_aug: &DMatrix<f64>, row: usize, m: usize) {
        let stride = j_aug.nrows();
        let j = j_aug.as_slice();
        self.cols.clear();
        if m == 1 {
            // One row: its entries one stride apart.
            let entries = j[row..].iter().step_by(stride).take(self.n);
            for (c, &x) in entries.enumerate() {
                if x != 0.0 {
                    self.cols.push(c);
                }
            }
            return;
        }
        for c in 0..self.n {
            if j[c * stride + row..c * stride + row + m]
                .iter()
                .any(|&x| x != 0.0)
            {
                self.cols.push(c);
            }
        }
    }

    /// A task of m rows, 2m ≥ n: system += Pₜ·G and rhs += Pₜ·g with G = J̃ₜᵀJ̃ₜ and g =
    /// J̃ₜᵀvₜ, on the task's columns.
    fn add_many_rows(
        &mut self,
        j_aug: &DMatrix<f64>,
        row: usize,
        m: usize,
        v: &[f64],
        block: &[f64],
    ) {
        let n = self.n;
        let stride = j_aug.nrows();
        let j = j_aug.as_slice();
        self.nonzero_columns(j_aug, row, m);
        for (x, &a) in self.cols.iter().enumerate() {
            let mut gv = 0.0;
            for r in row..row + m {
                gv += j[a * stride + r] * v[r];
            }
            self.gram_v[a] = gv;
            for &b in &self.cols[x..] {
                let mut s = 0.0;
                for r in row..row + m {
                    s += j[a * stride + r] * j[b * stride + r];
                }
                self.gram[(a, b)] = s;
                self.gram[(b, a)] = s;
            }
        }
        let cols = &self.cols;
        let gram_v = &self.gram_v;
        let gram = &self.gram;
        self.column.fill(0.0);
        accumulate(&mut self.column, block, n, cols, |k| gram_v[k]);
        for (r, c) in self.rhs.iter_mut().zip(&self.column) {
            *r += c;
        }
        for &b in cols {
            self.column.fill(0.0);
            accumulate(&mut self.column, block, n, cols, |k| gram[(k, b)]);
            let out = &mut self.system.as_mut_slice()[b * n..(b + 1) * n];
            for (o, c) in out.iter_mut().zip(&self.column) {
                *o += c;
            }
        }
    }
}

/// The metric weights wᵢ of the limit QP: `wᵢ = 10^min(hᵢ, 3)` with
/// `hᵢ = Σ_{j≠i} (1 − A_jj)·A_ji`, how many tasks see task `i` above them (soft entries count
/// in part, and a task `j` counts by its own strength `1 − A_jj`: a task switched off by its
/// level sees nothing), times task `i`'s own strength `1 − A_ii` (a task switched off does not
/// shape the metric). Continuous in A, so a blended priority change moves the metric
/// smoothly; capped so H stays well conditioned (the QP's ρ keeps it definite when every task
/// is off).
pub fn priority_weights(priority: &DMatrix<f64>, out: &mut [f64]) {
    let nt = priority.nrows();
    for (i, w) in out.iter_mut().enumerate().take(nt) {
        let h: f64 = (0..nt)
            .filter(|&j| j != i)
            .map(|j| (1.0 - priority[(j, j)]) * priority[(j, i)])
            .sum();
        *w = (1.0 - priority[(i, i)]) * 10f64.powf(h.min(3.0));
    }
}

/// Solves `a·x = b` in place (a is overwritten by its LU factors, b by x) with partial
/// pivoting. False when a pivot is below 1e-13 of the largest entry, or a value is not finite.
fn lu_solve_in_place(a: &mut DMatrix<f64>, perm: &mut [usize], b: &mut [f64]) -> bool {
    let n = a.nrows();
    let scale = max_abs(a.as_slice());
    if !(scale.is_finite() && scale > 0.0) || b.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let tiny = scale * 1e-13;
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    for k in 0..n {
        let mut piv = k;
        let mut best = a[(k, k)].abs();
        for r in k + 1..n {
            if a[(r, k)].abs() > best {
                best = a[(r, k)].abs();
                piv = r;
            }
        }
        if best <= tiny {
            return false;
        }
        if piv != k {
            a.swap_rows(piv, k);
            b.swap(piv, k);
            perm.swap(piv, k);
        }
        // The multipliers into column k below the pivot, then the trailing columns, each
        // entry as a[r][c] − f_r·a[k][c] (column by column: contiguous in memory). A zero
        // multiplier subtracts an exact zero.
        let d = a[(k, k)];
        let data = a.as_mut_slice();
        for r in k + 1..n {
            let f = data[k * n + r] / d;
            data[k * n + r] = f;
            b[r] -= f * b[k];
        }
        let (left, right) = data.split_at_mut((k + 1) * n);
        let f = &left[k * n + k + 1..(k + 1) * n];
        // Four, then two columns per pass over the multipliers (each entry its own update).
        let mut quads = right.chunks_exact_mut(4 * n);
        for quad in &mut quads {
            let (c01, c23) = quad.split_at_mut(2 * n);
            let (c0, c1) = c01.split_at_mut(n);
            let (c2, c3) = c23.split_at_mut(n);
            let a = [c0[k], c1[k], c2[k], c3[k]];
            let r = k + 1;
            eliminate_quad(&mut c0[r..], &mut c1[r..], &mut c2[r..], &mut c3[r..], f, a);
        }
        let mut pairs = quads.into_remainder().chunks_exact_mut(2 * n);
        for pair in &mut pairs {
            let (c0, c1) = pair.split_at_mut(n);
            let (a0, a1) = (c0[k], c1[k]);
            eliminate_pair(&mut c0[k + 1..], &mut c1[k + 1..], f, a0, a1);
        }
        for col in pairs.into_remainder().chunks_exact_mut(n) {
            let akc = col[k];
            for (x, &fr) in col[k + 1..].iter_mut().zip(f) {
                *x -= fr * akc;
            }
        }
    }
    for k in (0..n).rev() {
        let mut s = b[k];
        for c in k + 1..n {
            s -= a[(k, c)] * b[c];
        }
        b[k] = s / a[(k, k)];
    }
    b.iter().all(|v| v.is_finite())
}

/// The largest |v| (0 for none), ignoring NaNs as `f64::max` does: the maximum of a set, so four
/// running maxima combined give the value of one fold in order, to the bit.
fn max_abs(v: &[f64]) -> f64 {
    let mut m = [0.0_f64; 4];
    let mut quads = v.chunks_exact(4);
    for q in &mut quads {
        for k in 0..4 {
            m[k] = m[k].max(q[k].abs());
        }
    }
    for &x in quads.remainder() {
        m[0] = m[0].max(x.abs());
    }
    m[0].max(m[1]).max(m[2].max(m[3]))
}

/// `x0 ← x0 − f·a0` and `x1 ← x1 − f·a1` entry by entry: two trailing columns of the LU. Not
/// inlined: as arguments the three slices are known not to overlap, so the loop is vectorized
/// without run-time alias checks.
#[inline(never)]
fn eliminate_pair(x0: &mut [f64], x1: &mut [f64], f: &[f64], a0: f64, a1: f64) {
    for ((x0, x1), &fr) in x0.iter_mut().zip(x1.iter_mut()).zip(f) {
        *x0 -= fr * a0;
        *x1 -= fr * a1;
    }
}

/// [`eliminate_pair`] on four columns: `xⱼ ← xⱼ − f·aⱼ`.
#[inline(never)]
fn eliminate_quad(
    x0: &mut [f64],
    x1: &mut [f64],
    x2: &mut [f64],
    x3: &mut [f64],
    f: &[f64],
    a: [f64; 4],
) {
    let rows = x0
        .iter_mut()
        .zip(x1.iter_mut())
        .zip(x2.iter_mut())
        .zip(x3.iter_mut());
    for ((((x0, x1), x2), x3), &fr) in rows.zip(f) {
        *x0 -= fr * a[0];
        *x1 -= fr * a[1];
        *x2 -= fr * a[2];
        *x3 -= fr * a[3];
    }
}

/// Directions of a task whose singular value σ (of J̃ᵢ) is below this are damped, m/rad per rad.
pub const SINGULAR_THRESHOLD: f64 = 0.05;

/// Singularity-robust task velocities: for each selected task of at most six rows, the
/// component of vᵢ along a left singular direction uₖ of J̃ᵢ with σₖ < ε is scaled by σₖ²/ε².
///
/// This is damped least squares on the weak directions only (Maciejewski & Klein's numerical
/// filtering with Chiaverini's variable damping λ² = ε² − σ²): for a task alone it gives
/// q̇ = J̃ᵀ(J̃J̃ᵀ + λ²uuᵀ)⁻¹v, so a direction the arm can barely move (stretched out toward an
/// unreachable target) is asked for less instead of demanding joint speeds ∝ 1/σ that flip sign
/// as the arm passes the singularity. Directions with σ ≥ ε, and every task away from a
/// singularity, are untouched, so the composition stays exact there. `out` receives the
/// filtered velocities in the rows of `v`.
#[allow(clippy::needless_range_loop)] // entries (a, b) and (b, a) of the same array
pub fn damp_singular_directions(
    j_aug: &DMatrix<f64>,
    rows: &[(usize, usize)],
    selected: &[bool],
    v: &[f64],
    eps: f64,
    out: &mut [f64],
) {
    out.copy_from_slice(v);
    // The last decomposition: m, its input, its eigenvalues (diagonal) and eigenvectors.
    let mut last: Option<(usize, Block6, Block6, Block6)> = None;
    for (&(row, m), &on) in rows.iter().zip(selected) {
        if !on || m == 0 || m > 6 {
            continue;
        }
        // gₐᵦ = Σ_c J̃[a, c]·J̃[b, c], each sum over c in order, in one pass over the columns
        // (a column's m entries are contiguous).
        let mut g = [[0.0; 6]; 6];
        match m {
            1 => task_gram::<1>(j_aug, row, &mut g),
            2 => task_gram::<2>(j_aug, row, &mut g),
            3 => task_gram::<3>(j_aug, row, &mut g),
            4 => task_gram::<4>(j_aug, row, &mut g),
            5 => task_gram::<5>(j_aug, row, &mut g),
            _ => task_gram::<6>(j_aug, row, &mut g),
        }
        for a in 0..m {
            for b in a + 1..m {
                g[b][a] = g[a][b];
            }
        }
        // Tasks on one frame have the same J̃ₜJ̃ₜᵀ: the eigen-decomposition of the same bits is
        // the same, taken from the last task's when its matrix had them.
        let (g, u) = match &last {
            Some((m_last, input, g_out, u_out)) if *m_last == m && same_bits(input, &g) => {
                (*g_out, *u_out)
            }
            _ => {
                let input = g;
                let mut u = [[0.0; 6]; 6];
                jacobi_eigen(&mut g, &mut u, m);
                last = Some((m, input, g, u));
                (g, u)
            }
        };
        for k in 0..m {
            let sigma2 = g[k][k].max(0.0);
            if sigma2 >= eps * eps {
                continue;
            }
            let shrink = 1.0 - sigma2 / (eps * eps);
            let mut along = 0.0;
            for a in 0..m {
                along += u[a][k] * out[row + a];
            }
            for a in 0..m {
                out[row + a] -= shrink * along * u[a][k];
            }
        }
    }
}

/// A task's m×m matrices of the damping, in the top-left corner (m ≤ 6).
type Block6 = [[f64; 6]; 6];

/// Whether two 6×6 arrays hold the same bits.
fn same_bits(a: &[[f64; 6]; 6], b: &[[f64; 6]; 6]) -> bool {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The upper triangle of J̃ₜ·J̃ₜᵀ for the M rows from `row` into `g` (zero on entry): entry
/// (a, b), a ≤ b, sums J̃[a, c]·J̃[b, c] over the columns c in order, from 0.
fn task_gram<const M: usize>(j_aug: &DMatrix<f64>, row: usize, g: &mut [[f64; 6]; 6]) {
    let stride = j_aug.nrows();
    for col in j_aug.as_slice().chunks_exact(stride) {
        let col = &col[row..row + M];
        for a in 0..M {
            for b in a..M {
                g[a][b] += col[a] * col[b];
            }
        }
    }
}

/// Cyclic Jacobi eigenvalue iteration on the symmetric m×m top-left block of `a` (m ≤ 6): on
/// return the diagonal holds the eigenvalues and the columns of `v` the eigenvectors.
#[allow(clippy::needless_range_loop)] // rotations index rows and columns of the same arrays
fn jacobi_eigen(a: &mut [[f64; 6]; 6], v: &mut [[f64; 6]; 6], m: usize) {
    for (i, row) in v.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = if i == j { 1.0 } else { 0.0 };
        }
    }
    for _sweep in 0..50 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for p in 0..m {
            diag += a[p][p] * a[p][p];
            for q in p + 1..m {
                off += a[p][q] * a[p][q];
            }
        }
        if off <= 1e-30 * diag.max(f64::MIN_POSITIVE) {
            return;
        }
        for p in 0..m {
            for q in p + 1..m {
                if a[p][q].abs() < f64::MIN_POSITIVE {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..m {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..m {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut().take(m) {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
    }
}

#[cfg(test)]
mod reference;
#[cfg(test)]
mod tests;
