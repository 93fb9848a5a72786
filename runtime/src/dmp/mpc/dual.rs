//! The exact QP solver of one DoF's DMP-MPC problem: Goldfarb–Idnani's dual active set.

use super::MpcFailure;

/// One constraint of a DoF's QP for the active-set solver: nᵀz ≥ b (= b for an equality), with
/// n = sign·(basis row) plus 1 on a slack.
#[derive(Debug, Clone, Copy)]
pub(super) struct Row {
    /// Index (k·3 + order) of the basis row, None for a bound on a slack alone.
    pub(super) basis: Option<usize>,
    pub(super) sign: f64,
    /// Index of the slack among the DoF's slacks (coefficient +1).
    pub(super) slack: Option<usize>,
    pub(super) b: f64,
    pub(super) equality: bool,
}

/// Goldfarb–Idnani's dual active-set method for min ½zᵀGz s.t. nᵢᵀz ≥ bᵢ (and equalities), with
/// G = LLᵀ positive definite and no linear term (the unconstrained minimizer is z = 0).
///
/// It starts at the unconstrained minimizer and adds the most violated constraint at a time,
/// keeping the multipliers of the active set non-negative (dropping a constraint whose
/// multiplier reaches zero), so each step stays dual feasible and the first primal feasible
/// point is the optimum. The active normals in the L-scaled space, M = L⁻¹N, are kept as
/// M = QR (Gram–Schmidt with reorthogonalization, recomputed after a drop).
#[derive(Debug, Default, Clone)]
pub(super) struct DualActiveSet {
    pub(super) n: usize,
    /// L, row-major n×n lower triangle (G before the factorization).
    pub(super) chol: Vec<f64>,
    /// Q, R and M's columns, column c at c·n.
    pub(super) q: Vec<f64>,
    pub(super) r: Vec<f64>,
    pub(super) m: Vec<f64>,
    pub(super) active: Vec<usize>,
    /// Multipliers of the active rows.
    pub(super) u: Vec<f64>,
    pub(super) in_active: Vec<bool>,
    pub(super) x: Vec<f64>,
    pub(super) np: Vec<f64>,
    pub(super) d: Vec<f64>,
    pub(super) c: Vec<f64>,
    pub(super) zt: Vec<f64>,
    pub(super) z: Vec<f64>,
    pub(super) dir: Vec<f64>,
    /// basis row · Δw for every (point, order), and ‖basis row‖².
    pub(super) values: Vec<f64>,
    pub(super) basis_norms: Vec<f64>,
    /// Per (point, order): does a row use that basis row (only those values are computed).
    pub(super) used: Vec<bool>,
    pub(super) rows: Vec<Row>,
}

impl DualActiveSet {
    pub(super) fn resize(&mut self, n: usize, points: usize) {
        if self.n == n && self.values.len() == 3 * points {
            return;
        }
        self.n = n;
        for v in [&mut self.q, &mut self.r, &mut self.m, &mut self.chol] {
            *v = vec![0.0; n * n];
        }
        for v in [
            &mut self.x,
            &mut self.np,
            &mut self.d,
            &mut self.c,
            &mut self.zt,
            &mut self.z,
            &mut self.dir,
        ] {
            *v = vec![0.0; n];
        }
        self.active = Vec::with_capacity(n);
        self.u = Vec::with_capacity(n);
        self.values = vec![0.0; 3 * points];
        self.basis_norms = vec![0.0; 3 * points];
        self.used = vec![false; 3 * points];
    }

    /// nᵀx of row i (with `values` current).
    pub(super) fn row_value(&self, i: usize, w: usize) -> f64 {
        let row = &self.rows[i];
        let mut v = match row.basis {
            Some(kb) => row.sign * self.values[kb],
            None => 0.0,
        };
        if let Some(s) = row.slack {
            v += self.x[w + s];
        }
        v
    }

    /// The next constraint to add: an equality not yet active, else the most violated
    /// inequality (by distance, violation / ‖n‖), None when all hold. Updates `values` of the
    /// rows it looks at: the chosen equality's alone, else every used one.
    pub(super) fn next_violated(&mut self, basis: &[f64], w: usize) -> Option<usize> {
        let dot = |x: &[f64], kb: usize| -> f64 {
            basis[kb * w..(kb + 1) * w]
                .iter()
                .zip(&x[..w])
                .map(|(a, x)| a * x)
                .sum()
        };
        if let Some(i) = (0..self.rows.len()).find(|&i| self.rows[i].equality && !self.in_active[i])
        {
            if let Some(kb) = self.rows[i].basis {
                self.values[kb] = dot(&self.x, kb);
            }
            return Some(i);
        }
        for (kb, v) in self.values.iter_mut().enumerate() {
            if self.used[kb] {
                *v = dot(&self.x, kb);
            }
        }
        let mut best = (0.0, None);
        for i in 0..self.rows.len() {
            if self.in_active[i] {
                continue;
            }
            let row = self.rows[i];
            let slack = self.row_value(i, w) - row.b;
            if slack >= -ACTIVE_SET_TOLERANCE * (1.0 + row.b.abs()) {
                continue;
            }
            let norm2 = row.basis.map_or(0.0, |kb| self.basis_norms[kb])
                + if row.slack.is_some() { 1.0 } else { 0.0 };
            let score = -slack / norm2.sqrt().max(1e-300);
            if score > best.0 {
                best = (score, Some(i));
            }
        }
        best.1
    }

    /// n of row i times `orient` into `np`.
    pub(super) fn fill_normal(&mut self, i: usize, orient: f64, basis: &[f64], w: usize) {
        let row = self.rows[i];
        self.np.fill(0.0);
        if let Some(kb) = row.basis {
            for j in 0..w {
                self.np[j] = orient * row.sign * basis[kb * w + j];
            }
        }
        if let Some(s) = row.slack {
            self.np[w + s] = orient;
        }
    }

    /// Q and R from the columns of M (after a drop).
    pub(super) fn refactor_qr(&mut self) {
        let n = self.n;
        for c in 0..self.active.len() {
            self.zt.copy_from_slice(&self.m[c * n..(c + 1) * n]);
            for i in 0..=c {
                self.r[c * n + i] = 0.0;
            }
            for _ in 0..2 {
                for i in 0..c {
                    let qi = &self.q[i * n..(i + 1) * n];
                    let dot: f64 = qi.iter().zip(&self.zt).map(|(a, b)| a * b).sum();
                    self.r[c * n + i] += dot;
                    for (z, q) in self.zt.iter_mut().zip(qi) {
                        *z -= dot * q;
                    }
                }
            }
            let norm = self.zt.iter().map(|v| v * v).sum::<f64>().sqrt();
            self.r[c * n + c] = norm;
            for (q, z) in self.q[c * n..(c + 1) * n].iter_mut().zip(&self.zt) {
                *q = z / norm;
            }
        }
    }

    /// Solves one DoF's QP; the solution is in `x`. Returns the number of steps.
    pub(super) fn solve(&mut self, basis: &[f64], w: usize) -> Result<u32, MpcFailure> {
        let n = self.n;
        self.x.fill(0.0);
        self.active.clear();
        self.u.clear();
        self.in_active.clear();
        self.in_active.resize(self.rows.len(), false);
        let cap = 20 * n as u32 + 200;
        let mut steps = 0;
        loop {
            let Some(p) = self.next_violated(basis, w) else {
                return Ok(steps);
            };
            let s0 = self.row_value(p, w) - self.rows[p].b;
            let orient = if self.rows[p].equality && s0 > 0.0 {
                -1.0
            } else {
                1.0
            };
            // The constraint's slack, negative while it is violated.
            let mut sp = orient * s0;
            let mut up = 0.0;
            self.fill_normal(p, orient, basis, w);
            loop {
                steps += 1;
                if steps > cap {
                    return Err(MpcFailure::NotConverged);
                }
                // d = L⁻¹n_p; c = Qᵀd; z̃ = d − Qc (twice); r = R⁻¹c.
                self.d.copy_from_slice(&self.np);
                forward_substitute(&self.chol, n, &mut self.d);
                let q_len = self.active.len();
                self.zt.copy_from_slice(&self.d);
                self.c[..q_len].fill(0.0);
                for _ in 0..2 {
                    for i in 0..q_len {
                        let qi = &self.q[i * n..(i + 1) * n];
                        let dot: f64 = qi.iter().zip(&self.zt).map(|(a, b)| a * b).sum();
                        self.c[i] += dot;
                        for (z, q) in self.zt.iter_mut().zip(qi) {
                            *z -= dot * q;
                        }
                    }
                }
                let nz2: f64 = self.zt.iter().map(|v| v * v).sum();
                let nd2: f64 = self.d.iter().map(|v| v * v).sum();
                // With n active normals the space is spanned: anything new is dependent.
                let dependent = q_len >= n || nz2 <= DEPENDENCE * DEPENDENCE * nd2;
                for i in (0..q_len).rev() {
                    let mut v = self.c[i];
                    for j in i + 1..q_len {
                        v -= self.r[j * n + i] * self.dir[j];
                    }
                    self.dir[i] = v / self.r[i * n + i];
                }
                // Partial step: the first active inequality whose multiplier reaches zero.
                let mut t1 = f64::INFINITY;
                let mut drop = None;
                for j in 0..q_len {
                    if self.rows[self.active[j]].equality || self.dir[j] <= 0.0 {
                        continue;
                    }
                    let t = self.u[j] / self.dir[j];
                    if t < t1 {
                        t1 = t;
                        drop = Some(j);
                    }
                }
                let t2 = if dependent { f64::INFINITY } else { -sp / nz2 };
                let t = t1.min(t2);
                if !t.is_finite() {
                    return Err(MpcFailure::Infeasible);
                }
                if !dependent {
                    // z = L⁻ᵀz̃, the primal direction.
                    self.z.copy_from_slice(&self.zt);
                    back_substitute(&self.chol, n, &mut self.z);
                    for (x, z) in self.x.iter_mut().zip(&self.z) {
                        *x += t * z;
                    }
                    sp += t * nz2;
                }
                for j in 0..q_len {
                    self.u[j] -= t * self.dir[j];
                }
                up += t;
                if t2 <= t1 {
                    // Full step: p joins the active set.
                    let norm = nz2.sqrt();
                    for i in 0..n {
                        self.q[q_len * n + i] = self.zt[i] / norm;
                        self.m[q_len * n + i] = self.d[i];
                    }
                    for i in 0..q_len {
                        self.r[q_len * n + i] = self.c[i];
                    }
                    self.r[q_len * n + q_len] = norm;
                    self.active.push(p);
                    self.u.push(up);
                    self.in_active[p] = true;
                    break;
                }
                // Partial step: drop the constraint whose multiplier reached zero, retry p.
                let Some(k) = drop else {
                    return Err(MpcFailure::Numerical);
                };
                self.in_active[self.active[k]] = false;
                self.active.remove(k);
                self.u.remove(k);
                self.m.copy_within((k + 1) * n..q_len * n, k * n);
                self.refactor_qr();
            }
            if self.x.iter().any(|v| !v.is_finite()) {
                return Err(MpcFailure::Numerical);
            }
        }
    }
}

/// Violation below this, times (1 + |b|), counts as satisfied in the active-set solver.
pub(super) const ACTIVE_SET_TOLERANCE: f64 = 1e-11;

/// A new constraint whose normal is within this fraction of the active ones' span (in the
/// G-metric) counts as linearly dependent.
pub(super) const DEPENDENCE: f64 = 1e-9;

/// In-place Cholesky of a row-major n×n matrix (lower triangle): false if not positive definite.
pub(super) fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

/// x ← L⁻¹x.
pub(super) fn forward_substitute(l: &[f64], n: usize, x: &mut [f64]) {
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[i * n + k] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
}

/// x ← L⁻ᵀx.
pub(super) fn back_substitute(l: &[f64], n: usize, x: &mut [f64]) {
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[k * n + i] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
}
