//! The active-set step of the QP (see the module doc of `qp`): primal–dual iterations on a
//! working set W of rows held at their bounds, each an equality-constrained solve
//! x = x_free − H⁻¹·C_Wᵀ·λ with (C_W·H⁻¹·C_Wᵀ)·λ = C_W·x_free − b_W, accepted only under the KKT
//! certificate (stationarity, primal feasibility, working rows on their bounds, multiplier
//! signs).
//!
//! W stays linearly independent: the Cholesky of C_W·H⁻¹·C_Wᵀ is taken row by row and a row
//! with a pivot below `DEPENDENT_PIVOT` of its diagonal is set aside; a violated row that
//! depends on W swaps in for the row the dual ratio test of Goldfarb and Idnani names. So
//! k ≤ min(rows, variables) and every buffer, sized once in `Qp::new`, suffices.

use super::{Qp, cholesky_solve_in_place, solve_block_from};
use crate::kernels::by_size;

/// A working row whose Cholesky pivot in C_W·H⁻¹·C_Wᵀ falls below this fraction of its diagonal
/// is taken as linearly dependent on the rows before it. Exactly dependent rows leave ~3e-16
/// (seen, ρ = 1e-6); the condition of H, up to ~1/ρ, can raise that by orders of magnitude. A
/// row kept on a pivot of rounding noise would give λ of noise; one set aside wrongly costs at
/// most a clarabel call.
const DEPENDENT_PIVOT: f64 = 1e-8;

/// Stationarity tolerance of the active-set certificate, relative to the largest term.
const STATIONARITY_TOL: f64 = 1e-9;

impl Qp {
    /// `col` ← H⁻¹·c_rᵀ, block by block with H's Cholesky factors.
    fn h_inv_row(&mut self, r: usize) {
        let n = self.n;
        let mut col = std::mem::take(&mut self.col);
        col.fill(0.0);
        self.row_entries(r, |j, c| col[j] = c);
        self.col = col;
        for t in 0..self.n_tasks {
            // An identity block's part of c_r is the unit vector e_r.
            let from = if self.identity_blocks[t] && r < n {
                r
            } else {
                0
            };
            solve_block_from(
                &self.chol[t],
                self.h_diagonal[t],
                &mut self.col[t * n..(t + 1) * n],
                from,
            );
        }
    }

    /// Primal–dual active-set iterations from the last tick's active rows. Returns the number
    /// of working-set changes when the KKT conditions hold (within tolerance), None to hand the
    /// problem to clarabel (crossed bounds, iteration cap, a violated row dependent on the
    /// working set that no working row can make room for, a KKT condition that does not hold
    /// to tolerance, a non-finite solve).
    pub(super) fn active_set(&mut self) -> Option<u32> {
        // Crossed bounds (lo > hi) go to clarabel, which reports the infeasibility.
        if self.lo.iter().zip(&self.hi).any(|(lo, hi)| lo > hi) {
            return None;
        }
        // Rows whose active side became infinite are dropped.
        for r in 0..self.n_rows {
            let bound = match self.active[r] {
                1 => self.hi[r],
                -1 => self.lo[r],
                _ => continue,
            };
            if !bound.is_finite() {
                self.active[r] = 0;
            }
        }
        // The working set in the order its rows joined: the last tick's rows first, by index.
        // Invariant after each equality solve: `working` holds exactly the rows with a non-zero
        // `active` side, linearly independent, so never more than the variables.
        self.working.clear();
        self.working
            .extend((0..self.n_rows).filter(|&r| self.active[r] != 0));
        let mut joined = None;
        let max_changes = 4 * self.n_rows as u32 + 4;
        for changes in 0..=max_changes {
            if !self.equality_solve() {
                return None;
            }
            // The row that just joined (making room if it had to) still depends on the working
            // set: rounding, or a near-dependence `join` could not see.
            if let Some(r) = joined
                && self.active[r] == 0
            {
                return None;
            }
            joined = None;
            let k = self.working.len();
            // Dual feasibility: a multiplier of the wrong sign leaves the working set.
            let mut worst = (0.0, None);
            for (a, &r) in self.working.iter().enumerate() {
                if self.lo[r] == self.hi[r] {
                    continue;
                }
                let signed = f64::from(self.active[r]) * self.lambda[a];
                if signed < worst.0 {
                    worst = (signed, Some(r));
                }
            }
            let scale = self.lambda[..k].iter().fold(1.0_f64, |a, l| a.max(l.abs()));
            if let (v, Some(r)) = worst
                && v < -1e-9 * scale
            {
                self.active[r] = 0;
                self.working.retain(|&w| w != r);
                continue;
            }
            // Primal feasibility: the most violated row joins. A working row must sit on its
            // bound (to rounding: H may be ill-conditioned).
            self.feasible();
            let mut worst = (0.0, None);
            for r in 0..self.n_rows {
                if self.active[r] != 0 {
                    let bound = if self.active[r] > 0 {
                        self.hi[r]
                    } else {
                        self.lo[r]
                    };
                    if (self.cx[r] - bound).abs() > 1e-7 * (1.0 + bound.abs()) {
                        return None;
                    }
                    continue;
                }
                let (below, above) = (self.lo[r] - self.cx[r], self.cx[r] - self.hi[r]);
                let tol = self.row_tol(r);
                if above > tol && above > worst.0 {
                    worst = (above, Some((r, 1)));
                }
                if below > tol && below > worst.0 {
                    worst = (below, Some((r, -1)));
                }
            }
            match worst.1 {
                Some((r, side)) => {
                    if !self.join(r, side) {
                        return None;
                    }
                    joined = Some(r);
                }
                None => return self.stationary().then_some(changes),
            }
        }
        None
    }

    /// Row r joins the working set on `side` (+1 upper, −1 lower), after the equality solve of
    /// the current working set (its factor L of S and Y = H⁻¹·C_Wᵀ are in `s` and `y`).
    ///
    /// If r is linearly dependent on W, c_r = C_Wᵀ·α, holding it means letting a row go. In
    /// the ≤ form (normals nₐ = σₐ·cₐ, multipliers uₐ = σₐ·λₐ ≥ 0) n_r = Σ βₐ·nₐ with
    /// βₐ = σ_r·σₐ·αₐ; as r's multiplier t grows, stationarity keeps uₐ − t·βₐ, and the row
    /// whose multiplier reaches zero first, min uₐ/βₐ over βₐ > 0, leaves (the dual step of
    /// Goldfarb and Idnani, 1983). Rows with lo = hi have free multipliers and never limit t.
    /// False when nothing limits it: W's rows and r contradict each other (the problem is
    /// infeasible), and clarabel reports it.
    fn join(&mut self, r: usize, side: i8) -> bool {
        let nx = self.x.len();
        let k = self.working.len();
        self.h_inv_row(r);
        // l = L⁻¹·C_W·H⁻¹·c_r in `dlambda`, the pivot r would have in the factor.
        let diagonal = self.dot_row(r, &self.col);
        let mut pivot = diagonal;
        for a in 0..k {
            let mut v = self.dot_row(self.working[a], &self.col);
            for b in 0..a {
                v -= self.s[(b, a)] * self.dlambda[b];
            }
            let l = v / self.s[(a, a)];
            self.dlambda[a] = l;
            pivot -= l * l;
        }
        if independent(k, nx, diagonal, pivot) {
            self.active[r] = side;
            self.working.push(r);
            return true;
        }
        // α = L⁻ᵀ·l = S⁻¹·C_W·H⁻¹·c_r.
        for a in (0..k).rev() {
            let mut v = self.dlambda[a];
            for b in a + 1..k {
                v -= self.s[(a, b)] * self.dlambda[b];
            }
            self.dlambda[a] = v / self.s[(a, a)];
        }
        let size = self.dlambda[..k]
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        let mut leaving = None;
        for a in 0..k {
            let w = self.working[a];
            if self.lo[w] == self.hi[w] {
                continue;
            }
            let sigma = f64::from(self.active[w]);
            let beta = f64::from(side) * sigma * self.dlambda[a];
            if beta > 1e-9 * size {
                let ratio = (sigma * self.lambda[a]).max(0.0) / beta;
                if leaving.is_none_or(|(_, t)| ratio < t) {
                    leaving = Some((a, ratio));
                }
            }
        }
        let Some((a, _)) = leaving else {
            return false;
        };
        let w = self.working.remove(a);
        self.active[w] = 0;
        self.active[r] = side;
        self.working.push(r);
        true
    }

    /// Minimizes the cost with the working-set rows held at their bounds:
    /// x = x_free − H⁻¹·C_Wᵀ·λ, (C_W·H⁻¹·C_Wᵀ)·λ = C_W·x_free − b_W.
    ///
    /// S = C_W·H⁻¹·C_Wᵀ is factored one row at a time, in working-set order. A row whose pivot
    /// is below `DEPENDENT_PIVOT` times its diagonal (the squared sine of its angle to the span
    /// of the rows before it, in the H⁻¹ metric) is linearly dependent on them: it leaves the
    /// working set (its multiplier is 0; whether its bound holds is the primal check's
    /// question). So the working set stays independent, at most min(rows, variables) long, and
    /// the factor well defined. False when the result is not finite.
    fn equality_solve(&mut self) -> bool {
        let nx = self.x.len();
        crate::kernels::copy(&mut self.x, &self.x_free);
        let mut k = 0;
        for w in 0..self.working.len() {
            let r = self.working[w];
            self.h_inv_row(r);
            // Row k of S (c_r·H⁻¹·c_a for the kept rows a), then of its Cholesky factor L.
            let diagonal = self.dot_row(r, &self.col);
            let mut pivot = diagonal;
            for a in 0..k {
                let mut v = 0.0;
                let ya = &self.y.as_slice()[a * nx..(a + 1) * nx];
                self.row_entries(r, |j, c| v += c * ya[j]);
                for b in 0..a {
                    v -= self.s[(b, k)] * self.s[(b, a)];
                }
                let l = v / self.s[(a, a)];
                self.s[(a, k)] = l;
                pivot -= l * l;
            }
            if !independent(k, nx, diagonal, pivot) {
                self.active[r] = 0;
                continue;
            }
            self.s[(k, k)] = pivot.sqrt();
            crate::kernels::copy(&mut self.y.as_mut_slice()[k * nx..(k + 1) * nx], &self.col);
            self.lambda[k] = self.dot_row(r, &self.x_free) - self.bound(r);
            self.working[k] = r;
            k += 1;
        }
        self.working.truncate(k);
        if k == 0 {
            return true;
        }
        cholesky_solve_in_place(&self.s, &mut self.lambda[..k], 0);
        self.subtract_y_times(false, k);
        // Iterative refinement: H can be ill-conditioned (ρ is small and a task block may be
        // rank deficient), so the working rows are brought back onto their bounds. The
        // correction δλ is solved in `dlambda` and accumulated into λ.
        for _ in 0..2 {
            let mut worst = 0.0_f64;
            for a in 0..k {
                let r = self.working[a];
                let residual = self.dot_row(r, &self.x) - self.bound(r);
                self.dlambda[a] = residual;
                worst = worst.max(residual.abs());
            }
            if worst <= 1e-12 {
                break;
            }
            cholesky_solve_in_place(&self.s, &mut self.dlambda[..k], 0);
            for a in 0..k {
                self.lambda[a] += self.dlambda[a];
            }
            self.subtract_y_times(true, k);
        }
        self.x.iter().all(|v| v.is_finite()) && self.lambda[..k].iter().all(|v| v.is_finite())
    }

    /// The bound a working row is held at.
    fn bound(&self, r: usize) -> f64 {
        if self.active[r] > 0 {
            self.hi[r]
        } else {
            self.lo[r]
        }
    }

    /// Stationarity, checked rather than assumed: (H + ρI)·x + f + C_Wᵀ·λ small against the
    /// size of its terms, max |H + ρI|·(|x| + |x_free|) + |f| + |C_Wᵀ|·|λ| (the rounding of the
    /// solves with H is relative to that, not to |H·x|: x_free is large along H's small
    /// eigenvalues, and nearly dependent working rows give large λ of opposite signs). It holds
    /// by construction up to that rounding; where it does not, clarabel decides.
    fn stationary(&mut self) -> bool {
        let n = self.n;
        let nx = self.x.len();
        let mut scale = f64::MIN_POSITIVE;
        for t in 0..self.n_tasks {
            let block = t * n..(t + 1) * n;
            let (x, x_free, f) = (
                &self.x[block.clone()],
                &self.x_free[block.clone()],
                &self.f[block.clone()],
            );
            let (col, term) = (&mut self.col[block.clone()], &mut self.term_size[block]);
            for i in 0..n {
                col[i] = self.rho * x[i] + f[i];
                term[i] = self.rho * (x[i].abs() + x_free[i].abs()) + f[i].abs();
            }
            // Column j of the block adds H[i, j]·x_j to every row i: each row's sum takes its
            // terms in the order of j, as a row-wise loop would.
            // A diagonal H (a joint task's): its entries off the diagonal would add only zero
            // products, so the diagonal alone gives the same sums (up to the sign of a zero).
            let h = self.h_blocks[t].as_slice();
            if self.h_diagonal[t] {
                for (i, (v, size)) in col.iter_mut().zip(term.iter_mut()).enumerate() {
                    let h = h[i * n + i];
                    *v += h * x[i];
                    *size += h.abs() * (x[i].abs() + x_free[i].abs());
                }
            } else if n > 0 {
                by_size!(n, add_block_terms(n, h, x, x_free, col, term));
            }
        }
        let (mut col, mut term) = (
            std::mem::take(&mut self.col),
            std::mem::take(&mut self.term_size),
        );
        for (a, &r) in self.working.iter().enumerate() {
            let lambda = self.lambda[a];
            self.row_entries(r, |j, c| {
                let v = c * lambda;
                col[j] += v;
                term[j] += v.abs();
            });
        }
        (self.col, self.term_size) = (col, term);
        for c in 0..nx {
            scale = scale.max(self.term_size[c]);
        }
        let worst = self.col.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        worst <= STATIONARITY_TOL * scale
    }

    /// x −= Y·v with v = λ, or v = the refinement correction δλ.
    fn subtract_y_times(&mut self, correction: bool, k: usize) {
        let nx = self.x.len();
        let v = if correction {
            &self.dlambda[..k]
        } else {
            &self.lambda[..k]
        };
        for c in 0..nx {
            let mut s = 0.0;
            for (a, m) in v.iter().enumerate() {
                s += self.y[(c, a)] * m;
            }
            self.x[c] -= s;
        }
    }
}

/// Whether a row with this diagonal of C_W·H⁻¹·C_Wᵀ and this Cholesky pivot, after k rows of
/// nx variables, is linearly independent of them (`DEPENDENT_PIVOT`).
/// `col += H·x` and `term += |H|·(|x| + |x_free|)` for one n × n column-major block, column by
/// column (each row's sum in the order of j). `N` is `n` when known at compile time, else 0
/// ([`by_size`]).
fn add_block_terms<const N: usize>(
    n: usize,
    h: &[f64],
    x: &[f64],
    x_free: &[f64],
    col: &mut [f64],
    term: &mut [f64],
) {
    let n = if N > 0 { N } else { n };
    let (col, term) = (&mut col[..n], &mut term[..n]);
    for ((hj, &xj), &fj) in h[..n * n].chunks_exact(n).zip(&x[..n]).zip(&x_free[..n]) {
        let size_j = xj.abs() + fj.abs();
        for ((v, size), &h) in col.iter_mut().zip(term.iter_mut()).zip(hj) {
            *v += h * xj;
            *size += h.abs() * size_j;
        }
    }
}

fn independent(k: usize, nx: usize, diagonal: f64, pivot: f64) -> bool {
    k < nx && diagonal.is_finite() && diagonal > 0.0 && pivot > DEPENDENT_PIVOT * diagonal
}

impl Qp {
    /// Row r of C times v, summed in the order of the columns (as `Iterator::sum`, from −0).
    fn dot_row(&self, r: usize, v: &[f64]) -> f64 {
        let mut s = -0.0;
        self.row_entries(r, |j, c| s += c * v[j]);
        s
    }
}
