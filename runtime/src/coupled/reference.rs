//! The coupled solve as it was before its kernels were reworked (commit 135ab9c), kept for the
//! tests: the reworked one must give the same bits.
#![allow(dead_code, clippy::needless_range_loop)]

use nalgebra::DMatrix;

/// Workspace of the coupled solve, sized once; [`Workspace::solve`] allocates nothing.
#[derive(Debug, Clone)]
pub(super) struct Workspace {
    n: usize,
    system: DMatrix<f64>,
    rhs: Vec<f64>,
    /// J̃ₜᵀJ̃ₜ on the task's columns (a task of many rows).
    gram: DMatrix<f64>,
    gram_v: Vec<f64>,
    /// Pₜ·J̃ₜᵀ (n × m, m < n/2), for the tasks with few rows, column-major.
    pj: Vec<f64>,
    /// J̃ₜ of a task with few rows, row-major (m × n, m < n/2).
    jt: Vec<f64>,
    /// The columns of the task's rows with a non-zero entry, ascending (capacity n).
    cols: Vec<usize>,
    /// 0, 1, …, n − 1.
    iota: Vec<usize>,
    /// One column being summed (n).
    column: Vec<f64>,
    perm: Vec<usize>,
    /// The unconstrained command q̇*, after a successful [`solve`](Workspace::solve).
    pub target: Vec<f64>,
    /// The QP's metric H = Σᵢ wᵢ·J̃ᵢᵀ·J̃ᵢ (without ρ), after
    /// [`build_metric`](Workspace::build_metric).
    pub metric: DMatrix<f64>,
}

impl Workspace {
    /// A workspace for `n` joints.
    pub(super) fn new(n: usize) -> Self {
        Workspace {
            n,
            system: DMatrix::zeros(n, n),
            rhs: vec![0.0; n],
            gram: DMatrix::zeros(n, n),
            gram_v: vec![0.0; n],
            pj: vec![0.0; n * (n / 2)],
            jt: vec![0.0; n * (n / 2)],
            cols: Vec::with_capacity(n),
            iota: (0..n).collect(),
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
    pub(super) fn solve(
        &mut self,
        j_aug: &DMatrix<f64>,
        rows: &[(usize, usize)],
        v: &[f64],
        p: &DMatrix<f64>,
        rho: f64,
    ) -> Result<(), ()> {
        let n = self.n;
        self.system.as_mut_slice().fill(0.0);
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
            return Err(());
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
        // The rows, row-major, and their non-zero columns.
        let jt = &mut self.jt[..m * n];
        self.cols.clear();
        for c in 0..n {
            let mut any = false;
            for (i, &x) in j[c * stride + row..c * stride + row + m].iter().enumerate() {
                jt[i * n + c] = x;
                any |= x != 0.0;
            }
            if any {
                self.cols.push(c);
            }
        }
        let jt = &self.jt[..m * n];
        // Pₜ·J̃ₜᵀ, column i summed over the task's columns k in order.
        let pj = &mut self.pj[..n * m];
        for (i, out) in pj.chunks_exact_mut(n).enumerate() {
            out.fill(0.0);
            accumulate(out, block, n, &self.cols, |k| jt[i * n + k]);
        }
        let pj = &self.pj[..n * m];
        let iota = &self.iota[..m];
        add_combination(&mut self.rhs, pj, n, iota, |i| v[i], &mut self.column);
        for &b in &self.cols {
            let out = &mut self.system.as_mut_slice()[b * n..(b + 1) * n];
            add_combination(out, pj, n, iota, |i| jt[i * n + b], &mut self.column);
        }
    }

    /// Builds [`metric`](Self::metric) `H = Σᵢ wᵢ·J̃ᵢᵀ·J̃ᵢ` for the tasks of
    /// [`solve`](Self::solve) (`weights` the wᵢ): only the limit QP reads it, so the controller
    /// builds it when q̇* breaks a limit. Entry (a, b) adds `wᵢ·Σᵣ J̃ᵢ[r, a]·J̃ᵢ[r, b]` per task in
    /// order, on the task's non-zero columns (elsewhere the term is an exact zero), O(u²·m).
    pub(super) fn build_metric(
        &mut self,
        j_aug: &DMatrix<f64>,
        rows: &[(usize, usize)],
        weights: &[f64],
    ) {
        let stride = j_aug.nrows();
        let j = j_aug.as_slice();
        self.metric.as_mut_slice().fill(0.0);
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

/// out ← out + (Σᵢ columnᵢ(x)·f(i)), the sum over i = 0, 1, … formed first, in order (from 0),
/// then added; in one pass for up to three columns, else through `scratch` (n).
fn add_combination(
    out: &mut [f64],
    x: &[f64],
    n: usize,
    cols: &[usize],
    f: impl Fn(usize) -> f64,
    scratch: &mut [f64],
) {
    let col = |i: usize| &x[cols[i] * n..(cols[i] + 1) * n];
    match cols.len() {
        1 => {
            let f0 = f(0);
            for (o, &a0) in out.iter_mut().zip(col(0)) {
                *o += 0.0 + a0 * f0;
            }
        }
        2 => {
            let (f0, f1) = (f(0), f(1));
            for ((o, &a0), &a1) in out.iter_mut().zip(col(0)).zip(col(1)) {
                *o += 0.0 + a0 * f0 + a1 * f1;
            }
        }
        3 => {
            let (f0, f1, f2) = (f(0), f(1), f(2));
            for (((o, &a0), &a1), &a2) in out.iter_mut().zip(col(0)).zip(col(1)).zip(col(2)) {
                *o += 0.0 + a0 * f0 + a1 * f1 + a2 * f2;
            }
        }
        _ => {
            scratch.fill(0.0);
            accumulate(scratch, x, n, cols, f);
            for (o, c) in out.iter_mut().zip(scratch.iter()) {
                *o += c;
            }
        }
    }
}

/// out ← out + Σ_k columnₖ(x)·f(k) over the columns `cols` of `x` (each `n` long), added one
/// column at a time in the order of `cols` (four per pass over `out`, the same sums).
fn accumulate(out: &mut [f64], x: &[f64], n: usize, cols: &[usize], f: impl Fn(usize) -> f64) {
    let col = |k: usize| &x[k * n..(k + 1) * n];
    let mut quads = cols.chunks_exact(4);
    for q in &mut quads {
        let (c0, c1, c2, c3) = (col(q[0]), col(q[1]), col(q[2]), col(q[3]));
        let (f0, f1, f2, f3) = (f(q[0]), f(q[1]), f(q[2]), f(q[3]));
        for ((((o, &a0), &a1), &a2), &a3) in out.iter_mut().zip(c0).zip(c1).zip(c2).zip(c3) {
            *o = *o + a0 * f0 + a1 * f1 + a2 * f2 + a3 * f3;
        }
    }
    for &k in quads.remainder() {
        let fk = f(k);
        for (o, &a) in out.iter_mut().zip(col(k)) {
            *o += a * fk;
        }
    }
}

/// Solves `a·x = b` in place (a is overwritten by its LU factors, b by x) with partial
/// pivoting. False when a pivot is below 1e-13 of the largest entry, or a value is not finite.
fn lu_solve_in_place(a: &mut DMatrix<f64>, perm: &mut [usize], b: &mut [f64]) -> bool {
    let n = a.nrows();
    let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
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
        for col in right.chunks_exact_mut(n) {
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
pub(super) fn damp_singular_directions(
    j_aug: &DMatrix<f64>,
    rows: &[(usize, usize)],
    selected: &[bool],
    v: &[f64],
    eps: f64,
    out: &mut [f64],
) {
    out.copy_from_slice(v);
    for (&(row, m), &on) in rows.iter().zip(selected) {
        if !on || m == 0 || m > 6 {
            continue;
        }
        let mut g = [[0.0; 6]; 6];
        for a in 0..m {
            for b in a..m {
                let mut s = 0.0;
                for c in 0..j_aug.ncols() {
                    s += j_aug[(row + a, c)] * j_aug[(row + b, c)];
                }
                g[a][b] = s;
                g[b][a] = s;
            }
        }
        let mut u = [[0.0; 6]; 6];
        jacobi_eigen(&mut g, &mut u, m);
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
