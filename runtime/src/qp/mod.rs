//! The QP of one control tick (thesis 2.4.2, Eq. 2.48–2.57), solved with clarabel.
//!
//! Variables x = q̇' = [q̇'₁; …; q̇'ₙₜ] ∈ R^{n_t·n}. Cost ½xᵀHx + fᵀx with
//! H = 2·blockdiag(J̃ᵢᵀJ̃ᵢ) + ρI and f = −2·[J̃ᵢᵀ·vᵢ], where J̃ᵢ = FᵢᵀJᵢ and vᵢ the desired task
//! velocity. Constraints are two-sided rows lo ≤ C·x ≤ hi (joint limits on P·x, Cartesian bounds
//! on J_p·P·x).
//!
//! The exact shortcut: H is block diagonal, so the unconstrained minimizer is one small Cholesky
//! solve per task. When it satisfies every constraint it is the optimum of the QP (the constraints
//! are inactive at an unconstrained minimum of a convex problem) and clarabel is not called.
//!
//! Its extension to active constraints: starting from the rows active at the last tick, a few
//! primal–dual active-set steps solve the equality-constrained problem on a working set W (one
//! k×k Cholesky of C_W·H⁻¹·C_Wᵀ) and accept it only when every KKT condition holds —
//! stationarity (checked against the rounding of the solves), primal feasibility of all rows,
//! working rows on their bounds, multipliers of the right sign — which for a convex QP proves it
//! is the optimum. Active sets change rarely from one tick to the next, so this is usually one
//! step.
//!
//! Active rows may outnumber the variables, repeat, or depend on each other (clarabel's duals
//! name every row of a face, and a joint limit can coincide with a Cartesian bound). The
//! Cholesky is taken row by row, and a row whose pivot is below `DEPENDENT_PIVOT` times its
//! diagonal leaves W with multiplier 0: W stays linearly independent, k ≤ min(rows, variables).
//! That is exact when the set-aside row's bound is implied by W's. When it is not, the row is
//! violated and joins in place of the row named by the dual ratio test of Goldfarb and Idnani;
//! if no row can make room, the rows contradict each other and clarabel reports it. Feasibility
//! allows for the rounding of C·x, which grows with |x| (up to 1e6 where ρ alone makes H
//! definite).
//!
//! Otherwise the clarabel solver — built on the first constrained tick with a fixed sparsity
//! pattern (dense blocks of H, dense C) and then updated by value, rebuilt once when an updated
//! solve stalls — solves it. Nothing is allocated per tick by this module except inside
//! clarabel.
//!
//! Files: this one (the data, `solve`, the clarabel path), `active_set.rs` (the working-set
//! iterations and their certificate), `tests.rs`.

mod active_set;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus,
};
use nalgebra::DMatrix;

use crate::kernels::by_size;

/// How a tick's QP was solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpStatus {
    /// The unconstrained minimizer satisfied every constraint: no solver call.
    Unconstrained,
    /// The equality-constrained minimizer on a working set of active rows (started from the last
    /// tick's) satisfied every KKT condition: the exact optimum, no solver call.
    ActiveSet {
        /// Working-set changes needed (0: last tick's active set was right).
        iterations: u32,
    },
    /// clarabel solved it, in this many interior-point iterations.
    Solved {
        /// Iterations.
        iterations: u32,
    },
    /// clarabel failed or found the problem infeasible: the command is the safe one (hold).
    Failed {
        /// What clarabel said.
        status: FailureKind,
    },
}

/// Why a QP solve failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureKind {
    /// Primal infeasible: the constraints cannot all hold.
    Infeasible,
    /// Iteration or time limit.
    NotConverged,
    /// Numerical trouble, or a non-finite value in the data or the result.
    Numerical,
}

/// The QP's data and solver, sized once.
pub struct Qp {
    n: usize,
    n_tasks: usize,
    n_rows: usize,
    rho: f64,
    /// Diagonal blocks of H (n × n each), written by the caller.
    pub h_blocks: Vec<DMatrix<f64>>,
    /// Per block: its H is the one of the last solve (the caller says so; a block the caller
    /// rewrote is false). A factor computed then is kept.
    pub h_unchanged: Vec<bool>,
    /// f, written by the caller.
    pub f: Vec<f64>,
    /// C (n_rows × n_t·n), written by the caller.
    pub c: DMatrix<f64>,
    /// Per block: rows 0..n of C in the block's n columns are exactly the identity (the caller
    /// says so, as the projector of a task with nothing above it is I; false when unsure). The
    /// sums over C's rows then skip those zeros: the same values (up to the sign of a zero).
    pub identity_blocks: Vec<bool>,
    /// Lower bounds of C·x.
    pub lo: Vec<f64>,
    /// Upper bounds of C·x.
    pub hi: Vec<f64>,
    /// The solution.
    pub x: Vec<f64>,
    /// C·x of the solution.
    pub cx: Vec<f64>,
    /// Σⱼ|C_rj·xⱼ| per row, the scale of the rounding in `cx`.
    row_size: Vec<f64>,
    chol: Vec<DMatrix<f64>>,
    /// Per block: `chol` holds the factor of the block's H + ρI.
    chol_valid: Vec<bool>,
    /// Per block: every entry of H off the diagonal is exactly zero (of either sign, as for a
    /// joint task's 2·I), checked when the factor is taken. Its factor is then diagonal too, so
    /// its solves are a division per entry, and the stationarity check takes the diagonal alone.
    h_diagonal: Vec<bool>,
    x_free: Vec<f64>,
    /// Per row: 0 inactive, +1 at its upper bound, −1 at its lower bound.
    active: Vec<i8>,
    working: Vec<usize>,
    y: DMatrix<f64>,
    s: DMatrix<f64>,
    lambda: Vec<f64>,
    dlambda: Vec<f64>,
    /// Per variable: the size of the stationarity terms (see `stationary`).
    term_size: Vec<f64>,
    col: Vec<f64>,
    polish_backup: Vec<f64>,
    p_values: Vec<f64>,
    a_values: Vec<f64>,
    b: Vec<f64>,
    solver: Option<DefaultSolver<f64>>,
    solver_calls: u64,
    warm_active_set: bool,
}

impl std::fmt::Debug for Qp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Qp")
            .field("n", &self.n)
            .field("n_tasks", &self.n_tasks)
            .field("n_rows", &self.n_rows)
            .field("solver_built", &self.solver.is_some())
            .field("solver_calls", &self.solver_calls)
            .finish_non_exhaustive()
    }
}

/// Feasibility tolerance on C·x, absolute. A row r holds when it is within
/// FEASIBILITY_TOL + `ROUNDING_TOL`·Σⱼ|C_rj·xⱼ| of [lo, hi].
pub const FEASIBILITY_TOL: f64 = 1e-9;

/// The rounding of a computed C_r·x, relative to Σⱼ|C_rj·xⱼ| (a dot product of up to 64 terms).
/// It matters where x is large (ρ small, f outside H's range: |x| ~ 1e6): a row implied by the
/// working rows, say a multiple of an equality row, is then off by ~1e-16·Σ ≈ 1e-9, more than
/// FEASIBILITY_TOL, and would look violated.
const ROUNDING_TOL: f64 = 64.0 * f64::EPSILON;

impl Qp {
    /// A QP for `n_tasks` tasks of `n` joints with `n_rows` constraint rows and regularization ρ.
    pub fn new(n: usize, n_tasks: usize, n_rows: usize, rho: f64) -> Self {
        let nx = n * n_tasks;
        Qp {
            n,
            n_tasks,
            n_rows,
            rho,
            h_blocks: vec![DMatrix::zeros(n, n); n_tasks],
            h_unchanged: vec![false; n_tasks],
            f: vec![0.0; nx],
            c: DMatrix::zeros(n_rows, nx),
            identity_blocks: vec![false; n_tasks],
            lo: vec![f64::NEG_INFINITY; n_rows],
            hi: vec![f64::INFINITY; n_rows],
            x: vec![0.0; nx],
            cx: vec![0.0; n_rows],
            row_size: vec![0.0; n_rows],
            chol: vec![DMatrix::zeros(n, n); n_tasks],
            chol_valid: vec![false; n_tasks],
            h_diagonal: vec![false; n_tasks],
            x_free: vec![0.0; nx],
            active: vec![0; n_rows],
            working: Vec::with_capacity(n_rows),
            y: DMatrix::zeros(nx, n_rows),
            s: DMatrix::zeros(n_rows, n_rows),
            lambda: vec![0.0; n_rows],
            dlambda: vec![0.0; n_rows],
            term_size: vec![0.0; nx],
            col: vec![0.0; nx],
            polish_backup: vec![0.0; nx],
            p_values: Vec::with_capacity(n_tasks * n * (n + 1) / 2),
            a_values: Vec::with_capacity(2 * n_rows * nx),
            b: Vec::with_capacity(2 * n_rows),
            solver: None,
            solver_calls: 0,
            warm_active_set: true,
        }
    }

    /// Whether `other` has the same variables, rows and ρ (so its warm active set and solver
    /// fit this problem).
    pub fn same_shape(&self, other: &Qp) -> bool {
        (self.n, self.n_tasks, self.n_rows, self.rho)
            == (other.n, other.n_tasks, other.n_rows, other.rho)
    }

    /// Number of constraint rows.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// Turns the active-set step on (default) or off; off sends every constrained problem to
    /// clarabel (for comparisons).
    pub fn set_warm_active_set(&mut self, on: bool) {
        self.warm_active_set = on;
    }

    /// How many times clarabel has been called.
    pub fn solver_calls(&self) -> u64 {
        self.solver_calls
    }

    /// Solves with the data written into `h_blocks` (without ρ), `f`, `c`, `lo`, `hi`.
    pub fn solve(&mut self) -> QpStatus {
        // NaN bounds or a non-finite C: nothing below could check a row (comparisons with NaN
        // are false, so a NaN row would look satisfied).
        if self.lo.iter().chain(&self.hi).any(|v| v.is_nan())
            || !crate::kernels::all_finite(self.c.as_slice())
        {
            return self.fail(FailureKind::Numerical);
        }
        // C·x ≥ +∞ or C·x ≤ −∞ cannot hold (clarabel would read an infinite side as no bound).
        if self.lo.contains(&f64::INFINITY) || self.hi.contains(&f64::NEG_INFINITY) {
            return self.fail(FailureKind::Infeasible);
        }
        let free_ok = self.unconstrained_minimizer();
        // A row of the last tick's active set that the free minimizer violates (the usual case
        // while a limit binds) decides it without the pass over every row.
        if free_ok && !self.violates_a_warm_row() && self.feasible() {
            self.active.fill(0);
            return QpStatus::Unconstrained;
        }
        if free_ok
            && self.warm_active_set
            && let Some(iterations) = self.active_set()
        {
            return QpStatus::ActiveSet { iterations };
        }
        if self.n_rows == 0 {
            // No constraint to blame: the unconstrained solve itself failed.
            return self.fail(FailureKind::Numerical);
        }
        self.solver_calls += 1;
        let status = self.solve_with_clarabel();
        if let QpStatus::Failed { status } = status {
            return self.fail(status);
        }
        // Polish: clarabel's duals name the active rows; the exact equality solve on them (with
        // the KKT check) replaces clarabel's interior-point answer, feasible only to its
        // tolerance. If the check fails, clarabel's answer stands. It needs H's factors and
        // x_free, which exist only when every block of H was positive definite.
        if free_ok && self.warm_active_set {
            crate::kernels::copy(&mut self.polish_backup, &self.x);
            if self.active_set().is_none() {
                crate::kernels::copy(&mut self.x, &self.polish_backup);
                self.feasible();
            }
        }
        status
    }

    /// The safe answer: x = 0 (hold), with C·x = 0 and no active rows.
    fn fail(&mut self, status: FailureKind) -> QpStatus {
        self.x.fill(0.0);
        self.cx.fill(0.0);
        self.active.fill(0);
        QpStatus::Failed { status }
    }

    /// x = −H⁻¹f block by block; false if a block is not positive definite or the result is not finite.
    fn unconstrained_minimizer(&mut self) -> bool {
        let n = self.n;
        for t in 0..self.n_tasks {
            let chol = &mut self.chol[t];
            if !(self.h_unchanged[t] && self.chol_valid[t]) {
                chol.as_mut_slice()
                    .copy_from_slice(self.h_blocks[t].as_slice());
                for d in 0..n {
                    chol[(d, d)] += self.rho;
                }
                self.chol_valid[t] = cholesky_in_place(chol, n);
                if !self.chol_valid[t] {
                    return false;
                }
                self.h_diagonal[t] = off_diagonal_is_zero(&self.h_blocks[t], n);
            }
            let x = &mut self.x[t * n..(t + 1) * n];
            for (xi, fi) in x.iter_mut().zip(&self.f[t * n..(t + 1) * n]) {
                *xi = -fi;
            }
            solve_block(chol, self.h_diagonal[t], x);
        }
        crate::kernels::copy(&mut self.x_free, &self.x);
        self.x.iter().all(|v| v.is_finite())
    }

    /// C·x (and the size of its terms) of the current x; true when every row holds.
    fn feasible(&mut self) -> bool {
        // Column by column over C (column-major, contiguous): each row's sums still add their
        // terms in the order of the columns, from 0, so the bits are those of a row-wise loop.
        let rows = self.c.nrows();
        let (cx, size) = (&mut self.cx[..rows], &mut self.row_size[..rows]);
        cx.fill(0.0);
        size.fill(0.0);
        let (n, c) = (self.n, self.c.as_slice());
        if rows > 0 && n > 0 && self.identity_blocks.iter().any(|&i| i) {
            // Block by block, in the order of the columns: an identity block adds its x to
            // rows 0..n (each row's one non-zero term) and its columns to the rows below.
            for (t, (cb, xb)) in c
                .chunks_exact(rows * n)
                .zip(self.x.chunks_exact(n))
                .enumerate()
            {
                if self.identity_blocks[t] && rows >= n {
                    for ((s, z), &x) in cx.iter_mut().zip(size.iter_mut()).zip(xb) {
                        *s += x;
                        *z += x.abs();
                    }
                    for (col, &x) in cb.chunks_exact(rows).zip(xb) {
                        for ((s, z), &c) in cx[n..].iter_mut().zip(&mut size[n..]).zip(&col[n..]) {
                            let v = c * x;
                            *s += v;
                            *z += v.abs();
                        }
                    }
                } else {
                    by_size!(rows, c_times_x(rows, cb, xb, cx, size));
                }
            }
        } else if rows > 0 {
            by_size!(rows, c_times_x(rows, c, &self.x, cx, size));
        }
        (0..self.n_rows).all(|r| {
            let tol = self.row_tol(r);
            self.cx[r] >= self.lo[r] - tol && self.cx[r] <= self.hi[r] + tol
        })
    }

    /// Whether `x` violates one of the rows active at the last solve, each row's `C·x` and its
    /// tolerance summed as [`Qp::feasible`] sums them (the same numbers, so the same verdict).
    fn violates_a_warm_row(&self) -> bool {
        (0..self.n_rows).filter(|&r| self.active[r] != 0).any(|r| {
            let (mut cx, mut size) = (0.0, 0.0);
            self.row_entries(r, |j, c| {
                let v = c * self.x[j];
                cx += v;
                size += v.abs();
            });
            let tol = row_tolerance(size);
            cx < self.lo[r] - tol || cx > self.hi[r] + tol
        })
    }

    /// Calls `f(j, C[r, j])` for the entries of row r in the order of the columns, all of them
    /// except the zeros of an identity block ([`identity_blocks`](Qp::identity_blocks)), where
    /// row r < n has its one entry 1 at the block's column r. A sum over the calls is then the
    /// sum over the whole row (the zeros' products would add only zeros).
    #[inline]
    fn row_entries(&self, r: usize, mut f: impl FnMut(usize, f64)) {
        let (n, rows) = (self.n, self.c.nrows());
        let c = self.c.as_slice();
        for t in 0..self.n_tasks {
            if self.identity_blocks[t] && r < n {
                f(t * n + r, 1.0);
            } else {
                for j in t * n..(t + 1) * n {
                    f(j, c[j * rows + r]);
                }
            }
        }
    }

    /// How far row r may leave [lo, hi] at the x of the last `feasible` call.
    fn row_tol(&self, r: usize) -> f64 {
        row_tolerance(self.row_size[r])
    }

    fn fill_solver_data(&mut self) {
        let n = self.n;
        let nx = n * self.n_tasks;
        self.p_values.clear();
        for t in 0..self.n_tasks {
            for col in 0..n {
                for row in 0..=col {
                    let rho = if row == col { self.rho } else { 0.0 };
                    self.p_values.push(self.h_blocks[t][(row, col)] + rho);
                }
            }
        }
        // An infinite side becomes the row 0·x ≤ 1: always true, and the sparsity pattern stays.
        self.a_values.clear();
        for col in 0..nx {
            for r in 0..self.n_rows {
                let keep = self.hi[r].is_finite();
                self.a_values
                    .push(if keep { self.c[(r, col)] } else { 0.0 });
            }
            for r in 0..self.n_rows {
                let keep = self.lo[r].is_finite();
                self.a_values
                    .push(if keep { -self.c[(r, col)] } else { 0.0 });
            }
        }
        self.b.clear();
        self.b
            .extend(self.hi.iter().map(|v| if v.is_finite() { *v } else { 1.0 }));
        self.b
            .extend(self.lo.iter().map(|v| if v.is_finite() { -v } else { 1.0 }));
    }

    fn solve_with_clarabel(&mut self) -> QpStatus {
        self.fill_solver_data();
        if self
            .p_values
            .iter()
            .chain(&self.a_values)
            .chain(&self.b)
            .chain(&self.f)
            .any(|v| !v.is_finite())
        {
            return QpStatus::Failed {
                status: FailureKind::Numerical,
            };
        }
        let updated = update_in_place(
            self.solver.as_mut(),
            &self.p_values,
            &self.a_values,
            &self.f,
            &self.b,
        );
        if !updated {
            self.solver = self.build_solver();
        }
        // Data updated in place is scaled by the equilibration of the problem the solver was
        // built for; far from it clarabel can stall (InsufficientProgress). Then, once, a
        // solver built for this problem.
        let stalled = self.solver.as_mut().is_some_and(|solver| {
            solver.solve();
            !matches!(
                solver.solution.status,
                SolverStatus::Solved
                    | SolverStatus::AlmostSolved
                    | SolverStatus::PrimalInfeasible
                    | SolverStatus::AlmostPrimalInfeasible
            )
        });
        if updated && stalled {
            self.solver = self.build_solver();
            if let Some(solver) = self.solver.as_mut() {
                solver.solve();
            }
        }
        let Some(solver) = self.solver.as_mut() else {
            return QpStatus::Failed {
                status: FailureKind::Numerical,
            };
        };
        let status = match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let iterations = solver.solution.iterations;
                self.x.copy_from_slice(&solver.solution.x);
                if self.x.iter().all(|v| v.is_finite()) {
                    QpStatus::Solved { iterations }
                } else {
                    QpStatus::Failed {
                        status: FailureKind::Numerical,
                    }
                }
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                QpStatus::Failed {
                    status: FailureKind::Infeasible,
                }
            }
            SolverStatus::MaxIterations | SolverStatus::MaxTime => QpStatus::Failed {
                status: FailureKind::NotConverged,
            },
            _ => QpStatus::Failed {
                status: FailureKind::Numerical,
            },
        };
        if matches!(status, QpStatus::Solved { .. }) {
            let m = self.n_rows;
            let z = &solver.solution.z;
            let scale = z.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
            for r in 0..m {
                self.active[r] = if z[r] > 1e-7 * scale {
                    1
                } else if z[m + r] > 1e-7 * scale {
                    -1
                } else {
                    0
                };
            }
            self.feasible();
        }
        status
    }

    fn build_solver(&self) -> Option<DefaultSolver<f64>> {
        let n = self.n;
        let nx = n * self.n_tasks;
        // Upper triangle of each dense diagonal block, column by column.
        let mut colptr = Vec::with_capacity(nx + 1);
        let mut rowval = Vec::with_capacity(self.p_values.len());
        colptr.push(0);
        for t in 0..self.n_tasks {
            for col in 0..n {
                for row in 0..=col {
                    rowval.push(t * n + row);
                }
                colptr.push(rowval.len());
            }
        }
        let p = CscMatrix::new(nx, nx, colptr, rowval, self.p_values.clone());
        let m = 2 * self.n_rows;
        let mut colptr = Vec::with_capacity(nx + 1);
        let mut rowval = Vec::with_capacity(m * nx);
        colptr.push(0);
        for _ in 0..nx {
            rowval.extend(0..m);
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, nx, colptr, rowval, self.a_values.clone());
        let settings: DefaultSettings<f64> = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(100)
            .build()
            .ok()?;
        let cones = [NonnegativeConeT(m)];
        DefaultSolver::new(&p, &self.f, &a, &self.b, &cones, settings).ok()
    }
}

/// How far a row whose products sum to `size` in magnitude may leave its bounds: the absolute
/// tolerance plus the rounding of that many products.
fn row_tolerance(size: f64) -> f64 {
    FEASIBILITY_TOL + ROUNDING_TOL * size
}

/// `cx = C·x` and `size = |C|·|x|` (entry by entry: the sums of the products' magnitudes),
/// column by column over C's `rows`-long contiguous columns; both start at zero. `N` is `rows`
/// when it is known at compile time, else 0 ([`by_size`]).
fn c_times_x<const N: usize>(rows: usize, c: &[f64], x: &[f64], cx: &mut [f64], size: &mut [f64]) {
    let rows = if N > 0 { N } else { rows };
    let (cx, size) = (&mut cx[..rows], &mut size[..rows]);
    for (col, &x) in c.chunks_exact(rows).zip(x) {
        for ((s, z), &c) in cx.iter_mut().zip(size.iter_mut()).zip(&col[..rows]) {
            let v = c * x;
            *s += v;
            *z += v.abs();
        }
    }
}

/// In-place Cholesky H = L·Lᵀ of the leading n×n block, H read from its upper triangle and L
/// stored **transposed** there (L[i, k] at (k, i)): row i of L is then column i of the matrix,
/// contiguous in the column-major storage, so the inner products run over slices. The
/// arithmetic is the textbook row-by-column order (the same operations whichever way L is
/// stored). False when not positive definite.
fn cholesky_in_place(a: &mut DMatrix<f64>, n: usize) -> bool {
    let ld = a.nrows();
    debug_assert!(n <= ld && n <= a.ncols());
    if ld == n {
        by_size!(n, cholesky_n(n, n, a.as_mut_slice()))
    } else {
        cholesky_n::<0>(n, ld, a.as_mut_slice())
    }
}

/// [`cholesky_in_place`] on the column-major storage `s` (leading dimension `ld`); `N` is `n`
/// when it is known at compile time (and then `ld = n`), else 0 ([`by_size`]).
fn cholesky_n<const N: usize>(n: usize, ld: usize, s: &mut [f64]) -> bool {
    let (n, ld) = if N > 0 { (N, N) } else { (n, ld) };
    for j in 0..n {
        let (left, right) = s.split_at_mut((j + 1) * ld);
        let cj = &mut left[j * ld..j * ld + n];
        let mut d = cj[j];
        for &v in &cj[..j] {
            d -= v * v;
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        cj[j] = d;
        let lj = &cj[..j];
        for ci in right.chunks_exact_mut(ld).take(n - j - 1) {
            let mut t = ci[j];
            for (&a, &b) in ci[..j].iter().zip(lj) {
                t -= a * b;
            }
            ci[j] = t / d;
        }
    }
    true
}

/// Whether every entry off the diagonal of the leading n×n block is zero (of either sign).
fn off_diagonal_is_zero(a: &DMatrix<f64>, n: usize) -> bool {
    let ld = a.nrows();
    let s = a.as_slice();
    (0..n).all(|j| {
        let col = &s[j * ld..j * ld + n];
        col[..j].iter().chain(&col[j + 1..]).all(|&v| v == 0.0)
    })
}

/// [`cholesky_solve_in_place`] for a block's factor; a diagonal one (`diagonal`: the factor of
/// a diagonal H, whose entries off the diagonal are then zeros) by the same two divisions per entry, without the zero products (they
/// would leave each finite entry as it is, x − 0·y = x, up to the sign of a zero).
fn solve_block(l: &DMatrix<f64>, diagonal: bool, x: &mut [f64]) {
    solve_block_from(l, diagonal, x, 0);
}

/// [`solve_block`] for a right-hand side whose entries before `from` are zeros (a unit row
/// of an identity block): the forward pass starts at `from`, as the zeros' products would add
/// only zeros and the entries before it stay zero (the same values, up to the sign of a zero).
pub(super) fn solve_block_from(l: &DMatrix<f64>, diagonal: bool, x: &mut [f64], from: usize) {
    if diagonal {
        let ld = l.nrows();
        let u = l.as_slice();
        for (i, xi) in x.iter_mut().enumerate() {
            let d = u[i * ld + i];
            *xi = *xi / d / d;
        }
    } else {
        cholesky_solve_in_place(l, x, from);
    }
}

/// Solves L·Lᵀ·x = b in place, with L as [`cholesky_in_place`] stores it (transposed, in the
/// upper triangle of `l`); `x.len()` is the factor's size; `b`'s entries before `from` are zeros
/// ([`solve_block_from`]).
fn cholesky_solve_in_place(l: &DMatrix<f64>, x: &mut [f64], from: usize) {
    let (n, ld) = (x.len(), l.nrows());
    if ld == n {
        by_size!(n, cholesky_solve_n(n, n, l.as_slice(), x, from));
    } else {
        cholesky_solve_n::<0>(n, ld, l.as_slice(), x, from);
    }
}

/// [`cholesky_solve_in_place`] on the factor's storage `u` (leading dimension `ld`); `N` as in
/// [`cholesky_n`].
fn cholesky_solve_n<const N: usize>(n: usize, ld: usize, u: &[f64], x: &mut [f64], from: usize) {
    let (n, ld) = if N > 0 { (N, N) } else { (n, ld) };
    let x = &mut x[..n];
    let from = from.min(n);
    for i in from..n {
        let ci = &u[i * ld..i * ld + i + 1];
        let mut s = x[i];
        for (&a, &b) in ci[from..i].iter().zip(&x[from..i]) {
            s -= a * b;
        }
        x[i] = s / ci[i];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= u[k * ld + i] * x[k];
        }
        x[i] = s / u[i * ld + i];
    }
}

/// Writes new problem data into a built clarabel solver by value, keeping its structure (and
/// equilibration). False when there is no solver yet or clarabel refuses the update: then the
/// caller rebuilds it. Shared by the controller's QP and the DMP-MPC.
// clarabel's data-update traits are implemented for `Vec`, not for slices.
#[allow(clippy::ptr_arg)]
pub(crate) fn update_in_place(
    solver: Option<&mut DefaultSolver<f64>>,
    p: &Vec<f64>,
    a: &Vec<f64>,
    q: &Vec<f64>,
    b: &Vec<f64>,
) -> bool {
    match solver {
        Some(solver) => {
            solver.update_P(p).is_ok()
                && solver.update_A(a).is_ok()
                && solver.update_q(q).is_ok()
                && solver.update_b(b).is_ok()
        }
        None => false,
    }
}

#[cfg(test)]
mod tests;
