//! The QP's rows of a tick: the thesis's H, f, C (Eq. 2.48–2.57), the coupled composition's
//! one-block QP in q̇, and the joint and Cartesian limit bounds (Eq. 2.52–2.54).

use super::{Controller, Objective};
use crate::coupled::{SINGULAR_THRESHOLD, damp_singular_directions};
use crate::kernels::{self, by_size};
use crate::model::JointLimits;
use crate::qp::{FailureKind, QpStatus};

impl Controller {
    /// Writes H, f, C, lo, hi for the current tick.
    #[inline(never)]
    pub(super) fn fill_qp(&mut self) {
        let n = self.n;
        let projected = self.config.objective == Objective::Projected;
        for (t, buf) in self.buffers.iter_mut().enumerate() {
            let jt = self.j_aug.rows(buf.row, buf.m);
            if projected {
                // J̃ᵢ·Pᵢ by hand: nalgebra's gemm on these two views allocates a temporary.
                for r in 0..buf.m {
                    for c in 0..n {
                        let mut acc = 0.0;
                        for k in 0..n {
                            acc += jt[(r, k)] * self.p[(k, t * n + c)];
                        }
                        buf.projected[(r, c)] = acc;
                    }
                }
            } else if buf.h_ready && buf.jacobian_ready && buf.m > 0 {
                // A constant J̃ (written at an earlier tick, as are J̃ here and the H block
                // with its factor): only f changes, f = −2·J̃ᵀ·v.
                let (m, jt) = (buf.m, buf.projected.as_slice());
                let v = &self.v_aug[buf.row..buf.row + m];
                for (fj, cj) in self.qp.f[t * n..(t + 1) * n]
                    .iter_mut()
                    .zip(jt.chunks_exact(m))
                {
                    *fj = linear_term(cj, v);
                }
                self.qp.h_unchanged[t] = true;
                continue;
            } else {
                // Column by column: each is contiguous in both (column-major) matrices.
                let total = self.j_aug.nrows();
                let (j_aug, m) = (self.j_aug.as_slice(), buf.m);
                for (c, to) in buf.projected.as_mut_slice().chunks_exact_mut(m).enumerate() {
                    kernels::copy(to, &j_aug[c * total + buf.row..c * total + buf.row + m]);
                }
            }
            // 2·J̃ᵀJ̃ is symmetric: each dot product once, into both triangles (entry (i, j) is
            // 2·(colᵢ·colⱼ) summed as gemm_tr sums it, and the dot is the same either way round);
            // the columns of J̃ (m × n, column-major) are slices.
            let (m, jt) = (buf.m, buf.projected.as_slice());
            let h = self.qp.h_blocks[t].as_mut_slice();
            let v = &self.v_aug[buf.row..buf.row + m];
            let f = &mut self.qp.f[t * n..(t + 1) * n];
            if m < 8 {
                by_size!(n, gram_block_few(m, n, jt, v, h, f));
            } else {
                by_size!(m, gram_block(m, n, jt, v, h, f));
            }
            self.qp.h_unchanged[t] = false;
            buf.h_ready = !projected && buf.jacobian_ready;
        }
        // Eq. 2.52–2.54 on P·x.
        let rows = self.qp.c.nrows();
        if n > 0 {
            for (to, from) in self
                .qp
                .c
                .as_mut_slice()
                .chunks_exact_mut(rows)
                .zip(self.p.as_slice().chunks_exact(n))
            {
                kernels::copy(&mut to[..n], from);
            }
        }
        self.fill_limit_bounds(false);
        for (task, buf) in self.tasks.iter().zip(&self.buffers) {
            let (Some(row), Some(frame)) = (buf.bound_row, task.model.frame()) else {
                continue;
            };
            let state = &self.virtual_frames[frame];
            self.qp
                .c
                .rows_mut(row, 3)
                .gemm(1.0, &state.jacobian.rows(0, 3), &self.p, 0.0);
        }
    }

    /// The coupled composition: q̇* from [`CoupledWorkspace::solve`], then the limits by the
    /// one-block QP in q̇ (the exact q̇* when no limit binds). A singular or non-finite system
    /// is a failed status (the command is then hold).
    ///
    /// [`CoupledWorkspace::solve`]: crate::coupled::CoupledWorkspace::solve
    #[inline(never)]
    pub(super) fn solve_coupled(&mut self) -> Option<QpStatus> {
        let n = self.n;
        damp_singular_directions(
            &self.j_aug,
            &self.task_rows,
            &self.singular_robust,
            &self.v_aug,
            SINGULAR_THRESHOLD,
            &mut self.v_robust,
        );
        if self
            .coupled
            .solve(
                &self.j_aug,
                &self.task_rows,
                &self.v_robust,
                &self.p,
                self.config.rho,
            )
            .is_err()
        {
            return Some(QpStatus::Failed {
                status: FailureKind::Numerical,
            });
        }
        // Joint rows: q̇ itself; Cartesian bounds: J_p·q̇.
        let c = &mut self.qp_q.c;
        // The identity in rows 0..n, column by column on the slice (a strided view's
        // `fill_with_identity` walks it entry by entry).
        let stride = c.nrows();
        for (k, col) in c.as_mut_slice().chunks_exact_mut(stride.max(1)).enumerate() {
            col[..n].fill(0.0);
            if k < n {
                col[k] = 1.0;
            }
        }
        for (task, buf) in self.tasks.iter().zip(&self.buffers) {
            let (Some(row), Some(frame)) = (buf.bound_row, task.model.frame()) else {
                continue;
            };
            c.rows_mut(row, 3)
                .copy_from(&self.virtual_frames[frame].jacobian.rows(0, 3));
        }
        self.fill_limit_bounds(true);
        // When q̇* satisfies every row it is the command, exactly.
        let qp = &mut self.qp_q;
        let target = &self.coupled.target;
        // C·q̇* column by column: row r's sum still adds C[r, k]·q̇*[k] for k = 0, 1, … in order,
        // from 0, and the column is contiguous.
        let rows = qp.n_rows();
        let cx = &mut qp.cx[..rows];
        cx.fill(0.0);
        for (col, &t) in qp.c.as_slice().chunks_exact(rows.max(1)).zip(target) {
            for (s, &c) in cx.iter_mut().zip(col) {
                *s += c * t;
            }
        }
        let mut feasible = true;
        for ((&s, &lo), &hi) in cx.iter().zip(&qp.lo).zip(&qp.hi) {
            feasible &=
                s >= lo - crate::qp::FEASIBILITY_TOL && s <= hi + crate::qp::FEASIBILITY_TOL;
        }
        if feasible {
            qp.x.copy_from_slice(target);
            return Some(QpStatus::Unconstrained);
        }
        // H only when q̇* breaks a row (building it is O(n²) per dense task).
        self.coupled
            .build_metric(&self.j_aug, &self.task_rows, &self.weights);
        let (qp, target) = (&mut self.qp_q, &self.coupled.target);
        qp.h_blocks[0].copy_from(&self.coupled.metric);
        for (a, fa) in qp.f.iter_mut().enumerate() {
            let mut s = 0.0;
            for (b, t) in target.iter().enumerate() {
                s += self.coupled.metric[(a, b)] * t;
            }
            *fa = -s;
        }
        Some(qp.solve())
    }

    /// lo and hi of the joint rows and the Cartesian bounds, of the coupled QP or the thesis's.
    fn fill_limit_bounds(&mut self, coupled: bool) {
        let n = self.n;
        let dt = self.config.dt;
        let qp = if coupled {
            &mut self.qp_q
        } else {
            &mut self.qp
        };
        for (j, l) in self.limits.iter().enumerate() {
            let (lo, hi) = joint_velocity_bounds(l, self.output.q[j], dt);
            qp.lo[j] = lo;
            qp.hi[j] = hi;
        }
        debug_assert!(qp.n_rows() >= n);
        for (task, buf) in self.tasks.iter().zip(&self.buffers) {
            let (Some(row), Some(frame)) = (buf.bound_row, task.model.frame()) else {
                continue;
            };
            let state = &self.virtual_frames[frame];
            let p = state.pose.translation.vector;
            for k in 0..3 {
                let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
                if let Some((pl, pu)) = task.bounds.position {
                    lo = lo.max((pl[k] - p[k]) / dt);
                    hi = hi.min((pu[k] - p[k]) / dt);
                }
                if let Some((vl, vu)) = task.bounds.velocity {
                    lo = lo.max(vl[k]);
                    hi = hi.min(vu[k]);
                }
                qp.lo[row + k] = lo;
                qp.hi[row + k] = hi;
            }
        }
    }
}

/// `H = 2·J̃ᵀJ̃` (`n × n`, both triangles, each dot once, summed as gemm_tr sums it) and
/// `f = −2·J̃ᵀ·v` for a task's `m × n` column-major `J̃` (its columns are `m`-long slices). `N`
/// is `m` when known at compile time, else 0 ([`by_size`]).
fn gram_block<const N: usize>(
    m: usize,
    n: usize,
    jt: &[f64],
    v: &[f64],
    h: &mut [f64],
    f: &mut [f64],
) {
    let m = if N > 0 { N } else { m };
    let v = &v[..m];
    for j in 0..n {
        let cj = &jt[j * m..(j + 1) * m];
        for i in 0..=j {
            let d = 2.0 * kernels::dot(&jt[i * m..(i + 1) * m], cj);
            h[j * n + i] = d;
            h[i * n + j] = d;
        }
        f[j] = linear_term(cj, v);
    }
}

/// [`gram_block`] for a task of fewer than 8 rows, with the same bits: for m < 8,
/// `kernels::dot` is the sum from +0 of the m products in order, so H's column j is built as
/// Σₖ J̃[k, ·]·J̃[k, j] over the rows k in order, from +0, across a row of J̃ at a time (n
/// entries side by side, which vectorizes; a row-major copy of J̃ makes the rows contiguous).
/// Both triangles come out of the same products (a·b = b·a exactly). `N` is `n` when known
/// at compile time; for other sizes [`gram_block`].
fn gram_block_few<const N: usize>(
    m: usize,
    n: usize,
    jt: &[f64],
    v: &[f64],
    h: &mut [f64],
    f: &mut [f64],
) {
    if N == 0 {
        return by_size!(m, gram_block(m, n, jt, v, h, f));
    }
    debug_assert!(m < 8 && n == N);
    let mut rows = [[0.0; N]; 7];
    for (i, col) in jt[..N * m].chunks_exact(m.max(1)).enumerate() {
        for (row, &x) in rows.iter_mut().zip(col) {
            row[i] = x;
        }
    }
    let v = &v[..m];
    for (j, hj) in h[..N * N].chunks_exact_mut(N).enumerate() {
        let cj = &jt[j * m..(j + 1) * m];
        let mut acc = [0.0; N];
        for (row, &b) in rows.iter().zip(cj) {
            for (a, &x) in acc.iter_mut().zip(row) {
                *a += x * b;
            }
        }
        for (hij, a) in hj.iter_mut().zip(acc) {
            *hij = 2.0 * a;
        }
        f[j] = linear_term(cj, v);
    }
}

/// One entry of f = −2·J̃ᵀ·v: −2 times column `cj` of J̃ dotted with v, summed in order.
fn linear_term(cj: &[f64], v: &[f64]) -> f64 {
    -2.0 * cj.iter().zip(v).fold(0.0, |s, (a, b)| s + a * b)
}

/// Eq. 2.52–2.53: the joint velocity interval that respects the position limit within one
/// period, the velocity limit, and braking at the acceleration limit before the position limit.
pub fn joint_velocity_bounds(l: &JointLimits, q: f64, dt: f64) -> (f64, f64) {
    let mut lo = ((l.lower - q) / dt).max(-l.velocity);
    let mut hi = ((l.upper - q) / dt).min(l.velocity);
    if let Some(a) = l.acceleration {
        lo = lo.max(-(2.0 * a * (q - l.lower).max(0.0)).sqrt());
        hi = hi.min((2.0 * a * (l.upper - q).max(0.0)).sqrt());
    }
    // At (or numerically past) a limit the interval may invert: standing still is then the
    // only safe motion toward the inside.
    if lo > hi {
        let mid = 0.0_f64.clamp(lo.min(hi), lo.max(hi));
        return (mid, mid);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::{gram_block, gram_block_few};

    /// The row-wise H of a task of few rows has the dot products' bits, for every row count
    /// below 8 on the bundled joint counts.
    #[test]
    fn gram_block_few_has_gram_blocks_bits() {
        for n in [6, 7, 8] {
            for m in 0..8 {
                let jt: Vec<f64> = (0..m * n)
                    .map(|i| (i as f64 * 1.37).sin() * 10f64.powi(i as i32 % 7 - 3))
                    .collect();
                let v: Vec<f64> = (0..m).map(|i| (i as f64 * 0.3).cos() * 5.0).collect();
                let (mut h0, mut f0) = (vec![f64::NAN; n * n], vec![f64::NAN; n]);
                let (mut h1, mut f1) = (vec![f64::NAN; n * n], vec![f64::NAN; n]);
                gram_block::<0>(m, n, &jt, &v, &mut h0, &mut f0);
                match n {
                    6 => gram_block_few::<6>(m, n, &jt, &v, &mut h1, &mut f1),
                    7 => gram_block_few::<7>(m, n, &jt, &v, &mut h1, &mut f1),
                    _ => gram_block_few::<8>(m, n, &jt, &v, &mut h1, &mut f1),
                }
                let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&h0), bits(&h1), "H, n {n}, m {m}");
                assert_eq!(bits(&f0), bits(&f1), "f, n {n}, m {m}");
            }
        }
    }
}
