//! The generalized null-space projector for strict and soft task priorities.
//!
//! This is the method of Dehio & Steil ("Dynamically-consistent generalized hierarchical
//! control", ICRA 2019) as written in the thesis *From Learning to Execution*, Sec. 2.4.1,
//! Alg. 1 and 2, Eq. 2.45–2.47.
//!
//! # The math
//!
//! A robot with `n` joints runs `n_t` tasks of sizes `m_1 … m_nt`. Their Jacobians are stacked
//! into the augmented Jacobian `J ∈ R^{(Σm)×n}`, task 1's rows first. The **priority matrix**
//! `A ∈ [0,1]^{n_t×n_t}` says, in row `i`, how task `i` sees every task `j`:
//!
//! * `A_ij = 1`: task `j` is strictly higher than task `i` (task `i` must not disturb it);
//! * `A_ij = 0`: task `j` is strictly lower than task `i`, or does not affect it;
//! * `0 < A_ij < 1`: a soft priority, task `i` may disturb task `j` in part;
//! * `A_ii` is task `i`'s own level: `A_ii = 1` removes task `i` entirely, so moving `A_ii`
//!   from 0 to 1 enables or disables a task smoothly.
//!
//! The strict chain `1 > 2 > 3` is `A = [[0,0,0],[1,0,0],[1,1,0]]` (see [`strict_chain`]).
//!
//! With a symmetric positive definite weighting `W = L·Lᵀ` (Cholesky; `W = I` gives `L = I`,
//! `W = M⁻¹` gives the dynamically consistent projector), the projector of task `i` is built as
//! follows (Alg. 1):
//!
//! 1. expand row `i` of `A` over the rows of `J`: `a = (A_i1·1_{m1}, …, A_int·1_{mnt})`;
//! 2. order the rows of `J` by `a`, highest first, **stably** (ties keep the task order);
//! 3. `X = Lᵀ·J_sortedᵀ`: column `k` of `X` is the `k`-th sorted row, weighted;
//! 4. Alg. 2, modified Gram–Schmidt over the columns of `X`: a column is kept only if its
//!    residual norm after removing the kept directions exceeds `ε`, giving an orthonormal
//!    `B ∈ R^{n×r}` and the kept rows `p`;
//! 5. with `A_sr = diag(a_sorted[p])`,
//!
//! ```text
//!     P_i = L · (I − B·A_sr·Bᵀ) · L⁻¹                                       (Eq. 2.46)
//! ```
//!
//! The full projector is `P = [P_1 … P_nt] ∈ R^{n×(n_t·n)}`, so that the commanded joint velocity
//! is `q̇_cmd = P·q̇'` with `q̇' = [q̇'_1; …; q̇'_nt]` (Eq. 2.47).
//!
//! **The weighting convention.** Here `L` is the Cholesky factor of `W` itself, `W = L·Lᵀ`, so
//! `X = Lᵀ·Jᵀ` and `P_i = L·(I − B·A_sr·Bᵀ)·L⁻¹`. The form `L^{-T}·(…)·Lᵀ` of Eq. 2.46 is the
//! same projector written with the Cholesky factor of `W⁻¹` (for `W = M⁻¹`: of the inertia
//! `M`), whose Gram–Schmidt input is `X = L⁻¹·Jᵀ`. The result does not depend on which factor
//! of `W` is used. For two strict tasks it is the classic weighted projector
//! `P_2 = I − W·J_1ᵀ·(J_1·W·J_1ᵀ)⁻¹·J_1`, so `J_1·P_2 = 0`.
//!
//! Two consequences are used by the tests: `J_j·P_i = (1 − A_ij)·J_j` whenever task `j`'s rows
//! are the first in `i`'s ordering, and `trace(P_i) = n − Σ_{k kept} a_k`.
//!
//! **Numerics.** Gram–Schmidt runs each column through the kept directions twice ("twice is
//! enough"): in exact arithmetic this changes nothing, in floating point it keeps `B`
//! orthonormal to rounding even when a row is nearly dependent on the rows before it. `P_i`
//! stays bounded however close `J` is to a singularity (no pseudo-inverse is formed); the
//! threshold `ε` ([`DEFAULT_EPSILON`]) only decides when a direction counts as new.
//!
//! # Use
//!
//! [`generalized_projector`] allocates its result; a control loop keeps a
//! [`ProjectorWorkspace`], sized once, and calls [`ProjectorWorkspace::compute`], which
//! allocates nothing.
//!
//! ```
//! use nalgebra::{DMatrix, DVector};
//! use taskc_runtime::projector::{
//!     DEFAULT_EPSILON, ProjectorWorkspace, Weighting, generalized_projector, strict_chain,
//! };
//!
//! // Three joints, two one-dimensional tasks, task 1 strictly above task 2.
//! let j = DMatrix::from_row_slice(2, 3, &[
//!     1.0, 0.0, 0.0, // task 1: joint 0
//!     1.0, 1.0, 0.0, // task 2: joints 0 and 1
//! ]);
//! let a = strict_chain(2);
//! let proj = generalized_projector(&j, &[1, 1], &a, Weighting::Identity, DEFAULT_EPSILON)?;
//!
//! // Task 1 sees nothing above it: P_1 = I. Task 2's motions leave task 1 untouched.
//! assert!((proj.block(0) - DMatrix::<f64>::identity(3, 3)).norm() < 1e-12);
//! let j1 = j.rows(0, 1);
//! assert!((j1 * proj.block(1)).norm() < 1e-12);
//! assert_eq!(proj.ranks, vec![1, 1]);
//!
//! // q̇_cmd = P·q̇', with q̇' = [q̇'_1; q̇'_2].
//! let qd_prime = DVector::from_vec(vec![0.1, 0.0, 0.0, 0.5, 0.5, 0.2]);
//! let qd = &proj.p * &qd_prime;
//! assert_eq!(qd.len(), 3);
//!
//! // The same without allocating in the loop: size the buffers once, then compute.
//! let mut ws = ProjectorWorkspace::new(3, &[1, 1]);
//! let mut out = DMatrix::zeros(3, 2 * 3);
//! let mut ranks = [0; 2];
//! ws.compute(&j, &a, Weighting::Identity, DEFAULT_EPSILON, &mut out, &mut ranks)?;
//! assert!((&out - &proj.p).norm() < 1e-14);
//! # Ok::<(), taskc_runtime::projector::ProjectorError>(())
//! ```

use nalgebra::{DMatrix, DMatrixView, DVector};

/// The default Gram–Schmidt threshold `ε`: an **absolute** bound on the residual norm of a
/// (weighted) Jacobian row after the directions kept before it are removed; the row counts as a
/// new direction only if its residual is larger.
///
/// Why `1e-6`: Jacobian rows are in SI units (m/rad, rad/rad) with entries of order 0.1–1, so
/// the rounding residual of an exactly dependent row is about `n·2.2e-16·‖row‖ ≈ 1e-15`, nine
/// orders below the threshold (dependence survives even badly conditioned stacks). A residual
/// under `1e-6` means that to move along that direction the joints would have to move `10⁶`
/// times faster than the task: it is not a direction a controller can use, and treating it as
/// independent would only make the projector switch directions erratically near singularities.
/// With a weighting `W`, the residual is measured in the weighted space (`Lᵀ·rowᵀ`).
pub const DEFAULT_EPSILON: f64 = 1e-6;

/// Relative tolerance on the asymmetry of a weighting matrix: `|W_ij − W_ji|` may be at most
/// this times the largest `|W_kl|` (a numerically inverted inertia is symmetric only to rounding).
const SYMMETRY_TOLERANCE: f64 = 1e-8;

/// The weighting `W` of the projector (the metric in joint space).
#[derive(Debug, Clone, Copy)]
pub enum Weighting<'a> {
    /// `W = I`: the plain (kinematic, least-squares) projector.
    Identity,
    /// A symmetric positive definite `n×n` matrix `W`, e.g. `W = M⁻¹` (the inverse joint-space
    /// inertia) for the dynamically consistent projector. It must be symmetric to a relative
    /// tolerance of `1e-8`; its two triangles are averaged.
    Matrix(&'a DMatrix<f64>),
}

/// Why the projector could not be computed. Every variant is an input error; none is a
/// numerical failure of the method itself.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProjectorError {
    /// The augmented Jacobian's shape does not match the workspace's `(Σm) × n`.
    #[error(
        "augmented Jacobian is {rows}x{cols}, expected {expected_rows}x{expected_cols} (sum of task sizes x joints)"
    )]
    JacobianShape {
        /// Rows expected: the sum of the task sizes.
        expected_rows: usize,
        /// Columns expected: the number of joints.
        expected_cols: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// An entry of the augmented Jacobian is NaN or infinite.
    #[error("augmented Jacobian entry ({row}, {col}) is not finite: {value}")]
    NonFiniteJacobian {
        /// Row of the entry (in the stacked Jacobian).
        row: usize,
        /// Column (joint) of the entry.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// The priority matrix is not `n_t × n_t`.
    #[error(
        "priority matrix is {rows}x{cols}, expected {expected}x{expected} (one row and column per task)"
    )]
    PriorityShape {
        /// The number of tasks.
        expected: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// An entry of the priority matrix lies outside `[0, 1]` or is NaN.
    #[error("priority matrix entry ({row}, {col}) is {value}, must lie in [0, 1]")]
    PriorityEntry {
        /// Row of the entry (the task whose view it is).
        row: usize,
        /// Column of the entry (the task it is about).
        col: usize,
        /// The entry.
        value: f64,
    },
    /// The weighting matrix is not `n × n`.
    #[error("weighting matrix is {rows}x{cols}, expected {expected}x{expected} (joints x joints)")]
    WeightingShape {
        /// The number of joints.
        expected: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// An entry of the weighting matrix is NaN or infinite.
    #[error("weighting matrix entry ({row}, {col}) is not finite: {value}")]
    NonFiniteWeighting {
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// The weighting matrix is not symmetric (beyond a relative tolerance of `1e-8`).
    #[error("weighting matrix is not symmetric: entries ({row}, {col}) and ({col}, {row}) differ")]
    WeightingNotSymmetric {
        /// Row of the first differing entry.
        row: usize,
        /// Column of the first differing entry.
        col: usize,
    },
    /// The weighting matrix is not (numerically) positive definite: its Cholesky factorization
    /// found a non-positive pivot.
    #[error("weighting matrix is not positive definite (Cholesky pivot {pivot} is not positive)")]
    WeightingNotPositiveDefinite {
        /// Index of the failing pivot (the leading `pivot+1` minor is not positive definite).
        pivot: usize,
    },
    /// The Gram–Schmidt threshold is negative, zero or not finite.
    #[error("Gram-Schmidt threshold must be positive and finite, got {value}")]
    InvalidEpsilon {
        /// The threshold given.
        value: f64,
    },
    /// The output matrix is not `n × (n_t·n)`.
    #[error("output matrix is {rows}x{cols}, expected {expected_rows}x{expected_cols}")]
    OutputShape {
        /// Rows expected: the number of joints.
        expected_rows: usize,
        /// Columns expected: tasks times joints.
        expected_cols: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// The rank slice does not have one entry per task.
    #[error("rank slice has {len} entries, expected {expected} (one per task)")]
    RanksLength {
        /// The number of tasks.
        expected: usize,
        /// Entries given.
        len: usize,
    },
}

/// The strict chain `1 > 2 > … > n_t` as a priority matrix: ones strictly below the diagonal
/// (`A_ij = 1` for `j < i`), zeros elsewhere.
pub fn strict_chain(n_t: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n_t, n_t, |i, j| if j < i { 1.0 } else { 0.0 })
}

/// The projectors of all tasks, as returned by [`generalized_projector`].
#[derive(Debug, Clone, PartialEq)]
pub struct Projectors {
    /// `P = [P_1 … P_nt]`, `n × (n_t·n)`: `P_i` in columns `i·n .. (i+1)·n`.
    pub p: DMatrix<f64>,
    /// Per task, the rank the projector gives it (see [`ProjectorWorkspace::compute`]).
    pub ranks: Vec<usize>,
}

impl Projectors {
    /// The number of tasks.
    pub fn n_tasks(&self) -> usize {
        self.ranks.len()
    }

    /// `P_i`, the `n × n` projector of task `i` (0-based), or `None` if there is no task `i`.
    pub fn get_block(&self, i: usize) -> Option<DMatrixView<'_, f64>> {
        let n = self.p.nrows();
        (i < self.ranks.len()).then(|| self.p.columns(i * n, n))
    }

    /// `P_i`, the `n × n` projector of task `i` (0-based).
    ///
    /// # Panics
    ///
    /// If `i` is not a task index (`i ≥ n_t`), like slice indexing; [`Projectors::get_block`]
    /// is the non-panicking form.
    pub fn block(&self, i: usize) -> DMatrixView<'_, f64> {
        let n = self.p.nrows();
        self.p.columns(i * n, n)
    }
}

/// Preallocated buffers for computing the projectors of a fixed robot (`n` joints) and a fixed
/// task list (task sizes): build it once, then [`ProjectorWorkspace::compute`] allocates nothing.
#[derive(Debug, Clone)]
pub struct ProjectorWorkspace {
    /// Joints.
    n: usize,
    /// Rows of each task.
    task_sizes: Vec<usize>,
    /// For every row of the stacked Jacobian, the task it belongs to.
    row_task: Vec<usize>,
    /// `Lᵀ·Jᵀ`, `n × Σm`: column `k` is row `k` of `J`, weighted (unsorted).
    x: DMatrix<f64>,
    /// The priority of every row as seen by the task being computed.
    weights: Vec<f64>,
    /// The rows of `J` in priority order (a permutation of `0..Σm`).
    order: Vec<usize>,
    /// Orthonormal kept directions, `n × n` (only the first `r` columns are meaningful).
    b: DMatrix<f64>,
    /// The priority of each kept direction (first `r` entries).
    kept_a: Vec<f64>,
    /// The Gram–Schmidt residual being built.
    v: DVector<f64>,
    /// Cholesky factor `L` of `W` (lower triangular), valid while a `Matrix` weighting is used.
    l: DMatrix<f64>,
    /// `L·b_k` for the kept directions.
    lb: DMatrix<f64>,
    /// `L^{-T}·b_k` for the kept directions.
    lib: DMatrix<f64>,
}

impl ProjectorWorkspace {
    /// Buffers for `n` joints and tasks of the given sizes (task `i` has `task_sizes[i]` rows in
    /// the stacked Jacobian). Tasks of size 0 are allowed (they get a projector, and rank 0).
    pub fn new(n: usize, task_sizes: &[usize]) -> Self {
        let total: usize = task_sizes.iter().sum();
        let row_task = task_sizes
            .iter()
            .enumerate()
            .flat_map(|(t, &m)| std::iter::repeat_n(t, m))
            .collect();
        Self {
            n,
            task_sizes: task_sizes.to_vec(),
            row_task,
            x: DMatrix::zeros(n, total),
            weights: vec![0.0; total],
            order: (0..total).collect(),
            b: DMatrix::zeros(n, n),
            kept_a: vec![0.0; n],
            v: DVector::zeros(n),
            l: DMatrix::zeros(n, n),
            lb: DMatrix::zeros(n, n),
            lib: DMatrix::zeros(n, n),
        }
    }

    /// The number of joints the workspace is sized for.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The task sizes the workspace is sized for.
    pub fn task_sizes(&self) -> &[usize] {
        &self.task_sizes
    }

    /// Computes every `P_i` into `out` (`n × n_t·n`, `P_i` in columns `i·n..(i+1)·n`) and, per
    /// task `i`, the number of task `i`'s own rows kept as independent directions in `P_i`'s
    /// decomposition (the rank the projector gives it) into `ranks` (len `n_t`). Allocates
    /// nothing (after [`ProjectorWorkspace::new`]), for either weighting.
    ///
    /// * `j_aug`: the stacked Jacobian, `(Σm) × n`, task 0's rows first; all entries finite.
    /// * `priority`: the priority matrix `A`, `n_t × n_t`, entries in `[0, 1]`.
    /// * `weighting`: `W` (its Cholesky factor is computed in place, in a workspace buffer).
    /// * `eps`: the absolute Gram–Schmidt threshold, positive ([`DEFAULT_EPSILON`]).
    ///
    /// **Rank.** In `P_i`'s decomposition, rows of *other* tasks that task `i` gives priority 0
    /// contribute nothing to `P_i` and are skipped, so they never take directions from task `i`.
    /// `ranks[i]` then counts task `i`'s rows that are independent (residual `> eps`) of the
    /// rows ordered before them. In a strict hierarchy that is
    /// `rank([J_higher; J_i]) − rank(J_higher)`: the dimensions task `i` can still act in.
    /// With `A_ii > 0` the count is the same but those directions are (partly, for `A_ii = 1`
    /// fully) removed from `P_i`.
    ///
    /// Every input is checked before anything is written: on error, `out` and `ranks` are
    /// unchanged.
    pub fn compute(
        &mut self,
        j_aug: &DMatrix<f64>,
        priority: &DMatrix<f64>,
        weighting: Weighting<'_>,
        eps: f64,
        out: &mut DMatrix<f64>,
        ranks: &mut [usize],
    ) -> Result<(), ProjectorError> {
        let n = self.n;
        let total = self.row_task.len();
        self.check_inputs(j_aug, priority, eps, out, ranks)?;
        let weighted = match weighting {
            Weighting::Identity => false,
            Weighting::Matrix(w) => {
                self.factor_weighting(w)?;
                true
            }
        };

        // X = Lᵀ·Jᵀ, column by column.
        for row in 0..total {
            for c in 0..n {
                self.x[(c, row)] = j_aug[(row, c)];
            }
            if weighted {
                // x ← Lᵀ·x in place: entry c depends only on entries r ≥ c.
                for c in 0..n {
                    let mut s = 0.0;
                    for r in c..n {
                        s += self.l[(r, c)] * self.x[(r, row)];
                    }
                    self.x[(c, row)] = s;
                }
            }
        }

        for (i, rank) in ranks.iter_mut().enumerate() {
            // Expand row i of A over the rows, and order the rows by it.
            for row in 0..total {
                self.weights[row] = priority[(i, self.row_task[row])];
                self.order[row] = row;
            }
            stable_sort_descending(&mut self.order, &self.weights);

            // Alg. 2: modified Gram–Schmidt (with one re-orthogonalization pass).
            let mut r = 0;
            *rank = 0;
            for k in 0..total {
                if r == n {
                    break;
                }
                let row = self.order[k];
                let a = self.weights[row];
                let own = self.row_task[row] == i;
                if a == 0.0 && !own {
                    continue;
                }
                self.v.copy_from(&self.x.column(row));
                for _pass in 0..2 {
                    for kept in 0..r {
                        let bk = self.b.column(kept);
                        let c = bk.dot(&self.v);
                        self.v.axpy(-c, &bk, 1.0);
                    }
                }
                let norm = self.v.norm();
                if norm > eps {
                    let mut col = self.b.column_mut(r);
                    col.copy_from(&self.v);
                    col.unscale_mut(norm);
                    self.kept_a[r] = a;
                    r += 1;
                    if own {
                        *rank += 1;
                    }
                }
            }

            // P_i = L·(I − Σ a_k b_k b_kᵀ)·L⁻¹ = I − Σ a_k (L b_k)(L^{-T} b_k)ᵀ.
            let mut block = out.columns_mut(i * n, n);
            block.fill_with_identity();
            for k in 0..r {
                let a = self.kept_a[k];
                if a == 0.0 {
                    continue;
                }
                if weighted {
                    self.weight_direction(k);
                    block.ger(-a, &self.lb.column(k), &self.lib.column(k), 1.0);
                } else {
                    let bk = self.b.column(k);
                    block.ger(-a, &bk, &bk, 1.0);
                }
            }
        }
        Ok(())
    }

    /// Checks every shape and entry (but the weighting's) before anything is written.
    fn check_inputs(
        &self,
        j_aug: &DMatrix<f64>,
        priority: &DMatrix<f64>,
        eps: f64,
        out: &DMatrix<f64>,
        ranks: &[usize],
    ) -> Result<(), ProjectorError> {
        let n = self.n;
        let n_t = self.task_sizes.len();
        let total = self.row_task.len();
        if j_aug.nrows() != total || j_aug.ncols() != n {
            return Err(ProjectorError::JacobianShape {
                expected_rows: total,
                expected_cols: n,
                rows: j_aug.nrows(),
                cols: j_aug.ncols(),
            });
        }
        if priority.nrows() != n_t || priority.ncols() != n_t {
            return Err(ProjectorError::PriorityShape {
                expected: n_t,
                rows: priority.nrows(),
                cols: priority.ncols(),
            });
        }
        if out.nrows() != n || out.ncols() != n_t * n {
            return Err(ProjectorError::OutputShape {
                expected_rows: n,
                expected_cols: n_t * n,
                rows: out.nrows(),
                cols: out.ncols(),
            });
        }
        if ranks.len() != n_t {
            return Err(ProjectorError::RanksLength {
                expected: n_t,
                len: ranks.len(),
            });
        }
        if !(eps.is_finite() && eps > 0.0) {
            return Err(ProjectorError::InvalidEpsilon { value: eps });
        }
        for row in 0..n_t {
            for col in 0..n_t {
                let value = priority[(row, col)];
                if !(0.0..=1.0).contains(&value) {
                    return Err(ProjectorError::PriorityEntry { row, col, value });
                }
            }
        }
        for row in 0..total {
            for col in 0..n {
                let value = j_aug[(row, col)];
                if !value.is_finite() {
                    return Err(ProjectorError::NonFiniteJacobian { row, col, value });
                }
            }
        }
        Ok(())
    }

    /// Checks `W` and factors it in place, `W = L·Lᵀ`, into `self.l` (the averaged triangles of
    /// `W` are used, so rounding asymmetry does not matter).
    fn factor_weighting(&mut self, w: &DMatrix<f64>) -> Result<(), ProjectorError> {
        let n = self.n;
        if w.nrows() != n || w.ncols() != n {
            return Err(ProjectorError::WeightingShape {
                expected: n,
                rows: w.nrows(),
                cols: w.ncols(),
            });
        }
        let mut max_abs: f64 = 0.0;
        for col in 0..n {
            for row in 0..n {
                let value = w[(row, col)];
                if !value.is_finite() {
                    return Err(ProjectorError::NonFiniteWeighting { row, col, value });
                }
                max_abs = max_abs.max(value.abs());
            }
        }
        let tol = SYMMETRY_TOLERANCE * max_abs;
        for row in 0..n {
            for col in row + 1..n {
                if (w[(row, col)] - w[(col, row)]).abs() > tol {
                    return Err(ProjectorError::WeightingNotSymmetric { row, col });
                }
            }
        }
        // Cholesky, column by column; the upper triangle of L is zero.
        let pivot_floor = n as f64 * f64::EPSILON * max_abs;
        self.l.fill(0.0);
        for j in 0..n {
            let mut d = w[(j, j)];
            for k in 0..j {
                d -= self.l[(j, k)] * self.l[(j, k)];
            }
            // A pivot at the rounding level of W (a numerically singular W) is as bad as a
            // negative one: L⁻¹ would amplify rounding without bound.
            if !d.is_finite() || d <= pivot_floor {
                return Err(ProjectorError::WeightingNotPositiveDefinite { pivot: j });
            }
            let ljj = d.sqrt();
            self.l[(j, j)] = ljj;
            for i in j + 1..n {
                let mut s = 0.5 * (w[(i, j)] + w[(j, i)]);
                for k in 0..j {
                    s -= self.l[(i, k)] * self.l[(j, k)];
                }
                self.l[(i, j)] = s / ljj;
            }
        }
        Ok(())
    }

    /// `lb_k = L·b_k` and `lib_k = L^{-T}·b_k` for the kept direction `k`.
    fn weight_direction(&mut self, k: usize) {
        let n = self.n;
        for c in 0..n {
            let mut s = 0.0;
            for r in 0..=c {
                s += self.l[(c, r)] * self.b[(r, k)];
            }
            self.lb[(c, k)] = s;
        }
        // Back substitution for Lᵀ·y = b_k (Lᵀ is upper triangular).
        for c in (0..n).rev() {
            let mut s = self.b[(c, k)];
            for r in c + 1..n {
                s -= self.l[(r, c)] * self.lib[(r, k)];
            }
            self.lib[(c, k)] = s / self.l[(c, c)];
        }
    }
}

/// Stable insertion sort of `order` by `key[order[·]]`, largest first; allocation-free (the
/// standard library's stable sort may allocate a buffer). The row count is small.
fn stable_sort_descending(order: &mut [usize], key: &[f64]) {
    for i in 1..order.len() {
        let cur = order[i];
        let k = key[cur];
        let mut j = i;
        // Move left only past strictly smaller keys: equal keys keep their order.
        while j > 0 && key[order[j - 1]] < k {
            order[j] = order[j - 1];
            j -= 1;
        }
        order[j] = cur;
    }
}

/// The projectors of all tasks: the stacked Jacobian `j_aug` (`(Σm) × n`, task 0's rows first),
/// the task sizes `m_i`, the priority matrix `A` (`n_t × n_t`, entries in `[0, 1]`), the
/// weighting `W` and the absolute Gram–Schmidt threshold `eps` ([`DEFAULT_EPSILON`]) give
/// `P = [P_1 … P_nt]` and the ranks of [`ProjectorWorkspace::compute`].
///
/// Allocates a [`ProjectorWorkspace`] and the result; a control loop should keep a workspace
/// instead.
pub fn generalized_projector(
    j_aug: &DMatrix<f64>,
    task_sizes: &[usize],
    priority: &DMatrix<f64>,
    weighting: Weighting<'_>,
    eps: f64,
) -> Result<Projectors, ProjectorError> {
    let n = j_aug.ncols();
    let n_t = task_sizes.len();
    let mut ws = ProjectorWorkspace::new(n, task_sizes);
    let mut p = DMatrix::zeros(n, n_t * n);
    let mut ranks = vec![0; n_t];
    ws.compute(j_aug, priority, weighting, eps, &mut p, &mut ranks)?;
    Ok(Projectors { p, ranks })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const N: usize = 8;
    const TOL: f64 = 1e-10;

    fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
    }

    /// A random symmetric positive definite matrix with a moderate condition number.
    fn random_spd(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
        let r = random_matrix(rng, n, n);
        &r * r.transpose() + DMatrix::identity(n, n) * 0.5
    }

    /// Rows of task `i` of a stacked Jacobian.
    fn task_rows(j: &DMatrix<f64>, sizes: &[usize], i: usize) -> DMatrix<f64> {
        let start: usize = sizes[..i].iter().sum();
        j.rows(start, sizes[i]).into_owned()
    }

    fn project(j: &DMatrix<f64>, sizes: &[usize], a: &DMatrix<f64>) -> Projectors {
        generalized_projector(j, sizes, a, Weighting::Identity, DEFAULT_EPSILON).unwrap()
    }

    fn assert_small(m: &DMatrix<f64>, tol: f64, what: &str) {
        let e = m.amax();
        assert!(e < tol, "{what}: largest entry {e:e} exceeds {tol:e}");
    }

    fn identity() -> DMatrix<f64> {
        DMatrix::identity(N, N)
    }

    #[test]
    fn strict_chain_is_ones_below_the_diagonal() {
        let a = strict_chain(3);
        let expected =
            DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
        assert_eq!(a, expected);
        assert_eq!(strict_chain(0).shape(), (0, 0));
    }

    #[test]
    fn strictly_higher_tasks_are_untouched() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let sizes = [3, 3, 8];
        let j = random_matrix(&mut rng, 14, N);
        let proj = project(&j, &sizes, &strict_chain(3));
        let (j1, j2) = (task_rows(&j, &sizes, 0), task_rows(&j, &sizes, 1));
        assert_small(&(&j1 * proj.block(1)), TOL, "J1 P2");
        assert_small(&(&j1 * proj.block(2)), TOL, "J1 P3");
        assert_small(&(&j2 * proj.block(2)), TOL, "J2 P3");
        assert_small(&(proj.block(0) - identity()), TOL, "P1 = I");
        assert_eq!(proj.ranks, vec![3, 3, 2]);
    }

    #[test]
    fn soft_level_scales_the_higher_task() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let sizes = [3, 8];
        let j = random_matrix(&mut rng, 11, N);
        let j1 = task_rows(&j, &sizes, 0);
        for a in [0.0, 0.3, 0.5, 0.9, 1.0] {
            let prio = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, a, 0.0]);
            let proj = project(&j, &sizes, &prio);
            let err = &j1 * proj.block(1) - &j1 * (1.0 - a);
            assert_small(&err, TOL, &format!("J1 P2 = (1 - {a}) J1"));
        }
    }

    #[test]
    fn trace_is_n_minus_the_kept_priorities() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let sizes = [3, 2, 2];
        let j = random_matrix(&mut rng, 7, N);
        let prio = DMatrix::from_fn(3, 3, |_, _| rng.random_range(0.0..1.0));
        let proj = project(&j, &sizes, &prio);
        // Σm = 7 < n: every row is kept for every task.
        for i in 0..3 {
            let kept: f64 = (0..3).map(|t| prio[(i, t)] * sizes[t] as f64).sum();
            let trace = proj.block(i).trace();
            assert!(
                (trace - (N as f64 - kept)).abs() < TOL,
                "task {i}: trace {trace}, expected {}",
                N as f64 - kept
            );
        }
        assert_eq!(proj.ranks, vec![3, 2, 2]);
    }

    #[test]
    fn trace_is_n_minus_the_kept_priorities_when_over_determined() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let sizes = [6, 8];
        let j = random_matrix(&mut rng, 14, N);
        let prio = DMatrix::from_fn(2, 2, |_, _| rng.random_range(0.0..1.0));
        let proj = project(&j, &sizes, &prio);
        for i in 0..2 {
            // A generic J: the first n rows in (stable) priority order are the kept ones.
            let mut rows: Vec<(f64, usize)> = (0..14)
                .map(|r| {
                    let t = usize::from(r >= 6);
                    (prio[(i, t)], t)
                })
                .collect();
            rows.sort_by(|x, y| y.0.total_cmp(&x.0));
            let kept: f64 = rows[..N].iter().map(|x| x.0).sum();
            let own = rows[..N].iter().filter(|x| x.1 == i).count();
            let trace = proj.block(i).trace();
            assert!(
                (trace - (N as f64 - kept)).abs() < TOL,
                "task {i}: trace {trace}"
            );
            assert_eq!(proj.ranks[i], own, "task {i}");
        }
    }

    #[test]
    fn own_level_one_removes_the_task() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let sizes = [3, 3];
        let j = random_matrix(&mut rng, 6, N);
        let (j1, j2) = (task_rows(&j, &sizes, 0), task_rows(&j, &sizes, 1));
        // Task 1 disabled, task 2 strictly below task 1 and disabled too.
        let prio = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, 1.0]);
        let proj = project(&j, &sizes, &prio);
        assert_small(&(&j1 * proj.block(0)), TOL, "J1 P1");
        assert_small(&(&j2 * proj.block(1)), TOL, "J2 P2");
        assert_small(&(&j1 * proj.block(1)), TOL, "J1 P2");
        assert!((proj.block(0).trace() - 5.0).abs() < TOL);
        assert!((proj.block(1).trace() - 2.0).abs() < TOL);
    }

    #[test]
    fn nothing_above_gives_the_identity() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let sizes = [3, 3, 8];
        let j = random_matrix(&mut rng, 14, N);
        let proj = project(&j, &sizes, &DMatrix::zeros(3, 3));
        for i in 0..3 {
            assert_small(&(proj.block(i) - identity()), TOL, &format!("P{}", i + 1));
        }
        // Every task keeps all its independent rows, taken in task order.
        assert_eq!(proj.ranks, vec![3, 3, 8]);
    }

    #[test]
    fn rank_deficient_stack_reports_ranks_and_keeps_properties() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let sizes = [3, 3, 8];
        let base = random_matrix(&mut rng, 3, N);
        let mut j = random_matrix(&mut rng, 14, N);
        let (r0, r1, s) = (base.row(0), base.row(1), base.row(2));
        // Task 1: a duplicated row (rank 2).
        j.row_mut(0).copy_from(&r0);
        j.row_mut(1).copy_from(&r0);
        j.row_mut(2).copy_from(&r1);
        // Task 2: a combination of task 1's rows, a new row, a copy of a task-1 row (rank 1).
        j.row_mut(3).copy_from(&(r0 * 0.7 - r1 * 2.0));
        j.row_mut(4).copy_from(&s);
        j.row_mut(5).copy_from(&r1);
        let proj = project(&j, &sizes, &strict_chain(3));
        assert!(proj.p.iter().all(|x| x.is_finite()));
        assert_eq!(proj.ranks, vec![2, 1, 5]);
        let (j1, j2) = (task_rows(&j, &sizes, 0), task_rows(&j, &sizes, 1));
        assert_small(&(&j1 * proj.block(1)), TOL, "J1 P2");
        assert_small(&(&j1 * proj.block(2)), TOL, "J1 P3");
        assert_small(&(&j2 * proj.block(2)), TOL, "J2 P3");
        assert!((proj.block(1).trace() - 6.0).abs() < TOL);
        assert!((proj.block(2).trace() - 5.0).abs() < TOL);
        // Still a projector.
        let p3 = proj.block(2);
        assert_small(&(p3 * p3 - p3), TOL, "P3 idempotent");
    }

    #[test]
    fn over_determined_stack_leaves_the_null_space_of_the_higher_task() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let sizes = [6, 6];
        let j = random_matrix(&mut rng, 12, N);
        let proj = project(&j, &sizes, &strict_chain(2));
        assert_eq!(proj.ranks, vec![6, 2]);
        let j1 = task_rows(&j, &sizes, 0);
        assert_small(&(&j1 * proj.block(1)), TOL, "J1 P2");
        for _ in 0..5 {
            let z = random_matrix(&mut rng, N, 1) * 10.0;
            let moved = proj.block(1) * &z;
            assert_small(&(&j1 * moved), 1e-9, "J1 (P2 z)");
        }
        assert!((proj.block(1).trace() - 2.0).abs() < TOL);
    }

    /// Swaps tasks 0 and 1 of a stack (Jacobian blocks, sizes and the priority matrix).
    fn swap_first_two(
        j: &DMatrix<f64>,
        sizes: &[usize],
        prio: &DMatrix<f64>,
    ) -> (DMatrix<f64>, Vec<usize>, DMatrix<f64>) {
        let perm = [1, 0, 2];
        let blocks: Vec<DMatrix<f64>> = perm.iter().map(|&t| task_rows(j, sizes, t)).collect();
        let new_sizes: Vec<usize> = perm.iter().map(|&t| sizes[t]).collect();
        let rows: usize = sizes.iter().sum();
        let mut new_j = DMatrix::zeros(rows, j.ncols());
        let mut start = 0;
        for b in &blocks {
            new_j.rows_mut(start, b.nrows()).copy_from(b);
            start += b.nrows();
        }
        let new_prio = DMatrix::from_fn(3, 3, |r, c| prio[(perm[r], perm[c])]);
        (new_j, new_sizes, new_prio)
    }

    #[test]
    fn ties_do_not_change_the_result() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let sizes = [2, 3, 2];
        let j = random_matrix(&mut rng, 7, N);
        for level in [1.0, 0.4] {
            let prio =
                DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, level, level, 0.0]);
            let (j_swapped, sizes_swapped, prio_swapped) = swap_first_two(&j, &sizes, &prio);
            let a = project(&j, &sizes, &prio);
            let b = project(&j_swapped, &sizes_swapped, &prio_swapped);
            assert_small(
                &(a.block(2) - b.block(2)),
                TOL,
                &format!("P3 at level {level}"),
            );
            assert_eq!(a.ranks[2], b.ranks[2]);
        }
    }

    #[test]
    fn agrees_with_the_pseudo_inverse_formula() {
        let mut rng = ChaCha8Rng::seed_from_u64(10);
        let sizes = [3, 8];
        let j = random_matrix(&mut rng, 11, N);
        let j1 = task_rows(&j, &sizes, 0);
        let proj = project(&j, &sizes, &strict_chain(2));
        let pinv = j1.clone().pseudo_inverse(1e-12).unwrap();
        let classic = identity() - pinv * &j1;
        assert_small(&(proj.block(1) - classic), TOL, "P2 vs I - J1+ J1");
    }

    #[test]
    fn weighted_projector_is_the_dynamically_consistent_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let sizes = [3, 8];
        let j = random_matrix(&mut rng, 11, N);
        let j1 = task_rows(&j, &sizes, 0);
        let m = random_spd(&mut rng, N);
        let w = m.clone().try_inverse().unwrap();
        let w = (&w + w.transpose()) * 0.5;
        let proj = generalized_projector(
            &j,
            &sizes,
            &strict_chain(2),
            Weighting::Matrix(&w),
            DEFAULT_EPSILON,
        )
        .unwrap();
        let p2 = proj.block(1);
        let inner = (&j1 * &w * j1.transpose()).try_inverse().unwrap();
        let expected = identity() - &w * j1.transpose() * inner * &j1;
        assert_small(
            &(p2 - &expected),
            1e-9,
            "P2 vs I - W J1^T (J1 W J1^T)^-1 J1",
        );
        assert_small(&(&j1 * p2), 1e-9, "J1 P2");
        // P2·W is symmetric (W-orthogonal projector); the unweighted one would not be.
        let pw = p2 * &w;
        assert_small(&(&pw - pw.transpose()), 1e-9, "P2 W symmetric");
        let unweighted = project(&j, &sizes, &strict_chain(2));
        assert!((unweighted.block(1) - p2).amax() > 1e-3);
    }

    #[test]
    fn weighted_strict_and_soft_properties_hold() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let sizes = [3, 3, 8];
        let j = random_matrix(&mut rng, 14, N);
        let m = random_spd(&mut rng, N);
        let w = m.try_inverse().unwrap();
        let w = (&w + w.transpose()) * 0.5;
        let (j1, j2) = (task_rows(&j, &sizes, 0), task_rows(&j, &sizes, 1));
        let weighted = |prio: &DMatrix<f64>| {
            generalized_projector(&j, &sizes, prio, Weighting::Matrix(&w), DEFAULT_EPSILON).unwrap()
        };
        let proj = weighted(&strict_chain(3));
        assert_small(&(&j1 * proj.block(1)), 1e-9, "J1 P2");
        assert_small(&(&j1 * proj.block(2)), 1e-9, "J1 P3");
        assert_small(&(&j2 * proj.block(2)), 1e-9, "J2 P3");
        assert_small(&(proj.block(0) - identity()), TOL, "P1 = I");
        assert_eq!(proj.ranks, vec![3, 3, 2]);
        let mut soft = strict_chain(3);
        soft[(1, 0)] = 0.3;
        let proj = weighted(&soft);
        assert_small(&(&j1 * proj.block(1) - &j1 * 0.7), 1e-9, "J1 P2 = 0.7 J1");
        assert!((proj.block(1).trace() - (N as f64 - 0.9)).abs() < 1e-9);
    }

    #[test]
    fn identity_matrix_weighting_matches_identity() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let sizes = [3, 3, 8];
        let j = random_matrix(&mut rng, 14, N);
        let prio = DMatrix::from_fn(3, 3, |_, _| rng.random_range(0.0..1.0));
        let eye = identity();
        let a = project(&j, &sizes, &prio);
        let b = generalized_projector(&j, &sizes, &prio, Weighting::Matrix(&eye), DEFAULT_EPSILON)
            .unwrap();
        assert_small(&(&a.p - &b.p), 1e-12, "Matrix(I) vs Identity");
        assert_eq!(a.ranks, b.ranks);
    }

    fn setup() -> (DMatrix<f64>, [usize; 2], DMatrix<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(14);
        (random_matrix(&mut rng, 11, N), [3, 8], strict_chain(2))
    }

    fn err(
        j: &DMatrix<f64>,
        sizes: &[usize],
        a: &DMatrix<f64>,
        w: Weighting<'_>,
    ) -> ProjectorError {
        generalized_projector(j, sizes, a, w, DEFAULT_EPSILON).unwrap_err()
    }

    #[test]
    fn priority_entries_outside_the_unit_interval_are_errors() {
        let (j, sizes, _) = setup();
        for bad in [1.5, -0.1, f64::NAN, f64::INFINITY] {
            let mut a = strict_chain(2);
            a[(1, 0)] = bad;
            match err(&j, &sizes, &a, Weighting::Identity) {
                ProjectorError::PriorityEntry { row: 1, col: 0, .. } => {}
                e => panic!("{bad}: unexpected {e:?}"),
            }
        }
    }

    #[test]
    fn non_finite_jacobian_is_an_error() {
        let (mut j, sizes, a) = setup();
        j[(4, 2)] = f64::NAN;
        match err(&j, &sizes, &a, Weighting::Identity) {
            ProjectorError::NonFiniteJacobian { row: 4, col: 2, .. } => {}
            e => panic!("unexpected {e:?}"),
        }
        j[(4, 2)] = f64::NEG_INFINITY;
        assert!(matches!(
            err(&j, &sizes, &a, Weighting::Identity),
            ProjectorError::NonFiniteJacobian { row: 4, col: 2, .. }
        ));
    }

    #[test]
    fn wrong_sizes_are_errors() {
        let (j, sizes, a) = setup();
        assert!(matches!(
            err(&j, &[3, 7], &a, Weighting::Identity),
            ProjectorError::JacobianShape {
                expected_rows: 10,
                rows: 11,
                ..
            }
        ));
        assert!(matches!(
            err(&j, &sizes, &strict_chain(3), Weighting::Identity),
            ProjectorError::PriorityShape {
                expected: 2,
                rows: 3,
                cols: 3
            }
        ));
        assert!(matches!(
            err(&j, &sizes, &DMatrix::zeros(2, 3), Weighting::Identity),
            ProjectorError::PriorityShape { .. }
        ));
        let w = DMatrix::identity(7, 7);
        assert!(matches!(
            err(&j, &sizes, &a, Weighting::Matrix(&w)),
            ProjectorError::WeightingShape {
                expected: 8,
                rows: 7,
                cols: 7
            }
        ));
        let mut ws = ProjectorWorkspace::new(N, &sizes);
        let mut out = DMatrix::zeros(N, 2 * N);
        let mut ranks = [0; 2];
        let wrong_j = DMatrix::zeros(11, 7);
        assert!(matches!(
            ws.compute(
                &wrong_j,
                &a,
                Weighting::Identity,
                DEFAULT_EPSILON,
                &mut out,
                &mut ranks
            ),
            Err(ProjectorError::JacobianShape {
                expected_cols: 8,
                cols: 7,
                ..
            })
        ));
        let mut small_out = DMatrix::zeros(N, N);
        assert!(matches!(
            ws.compute(
                &j,
                &a,
                Weighting::Identity,
                DEFAULT_EPSILON,
                &mut small_out,
                &mut ranks
            ),
            Err(ProjectorError::OutputShape {
                expected_cols: 16,
                cols: 8,
                ..
            })
        ));
        let mut few_ranks = [0; 1];
        assert!(matches!(
            ws.compute(
                &j,
                &a,
                Weighting::Identity,
                DEFAULT_EPSILON,
                &mut out,
                &mut few_ranks
            ),
            Err(ProjectorError::RanksLength {
                expected: 2,
                len: 1
            })
        ));
    }

    #[test]
    fn invalid_epsilon_is_an_error() {
        let (j, sizes, a) = setup();
        for eps in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                generalized_projector(&j, &sizes, &a, Weighting::Identity, eps),
                Err(ProjectorError::InvalidEpsilon { .. })
            ));
        }
    }

    #[test]
    fn weighting_that_is_not_spd_is_an_error() {
        let (j, sizes, a) = setup();
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        // Indefinite: one negative eigenvalue.
        let mut indefinite = identity();
        indefinite[(5, 5)] = -1.0;
        assert!(matches!(
            err(&j, &sizes, &a, Weighting::Matrix(&indefinite)),
            ProjectorError::WeightingNotPositiveDefinite { pivot: 5 }
        ));
        // Singular: exactly, and to rounding (positive semidefinite, rank 7).
        let mut exact = identity();
        exact[(7, 7)] = 0.0;
        assert!(matches!(
            err(&j, &sizes, &a, Weighting::Matrix(&exact)),
            ProjectorError::WeightingNotPositiveDefinite { pivot: 7 }
        ));
        let r = random_matrix(&mut rng, N, 7);
        let singular = &r * r.transpose();
        assert!(matches!(
            err(&j, &sizes, &a, Weighting::Matrix(&singular)),
            ProjectorError::WeightingNotPositiveDefinite { .. }
        ));
        assert!(matches!(
            err(&j, &sizes, &a, Weighting::Matrix(&DMatrix::zeros(N, N))),
            ProjectorError::WeightingNotPositiveDefinite { pivot: 0 }
        ));
        // Not symmetric.
        let mut asym = random_spd(&mut rng, N);
        asym[(1, 4)] += 0.5;
        assert!(matches!(
            err(&j, &sizes, &a, Weighting::Matrix(&asym)),
            ProjectorError::WeightingNotSymmetric { row: 1, col: 4 }
        ));
        // Not finite.
        let mut nan = identity();
        nan[(2, 3)] = f64::NAN;
        assert!(matches!(
            err(&j, &sizes, &a, Weighting::Matrix(&nan)),
            ProjectorError::NonFiniteWeighting { row: 2, col: 3, .. }
        ));
    }

    #[test]
    fn errors_leave_the_outputs_unchanged() {
        let (j, sizes, a) = setup();
        let mut ws = ProjectorWorkspace::new(N, &sizes);
        let mut out = DMatrix::from_element(N, 2 * N, 7.0);
        let mut ranks = [9; 2];
        let mut indefinite = identity();
        indefinite[(0, 0)] = -1.0;
        let result = ws.compute(
            &j,
            &a,
            Weighting::Matrix(&indefinite),
            DEFAULT_EPSILON,
            &mut out,
            &mut ranks,
        );
        assert!(result.is_err());
        assert!(out.iter().all(|&x| x == 7.0));
        assert_eq!(ranks, [9, 9]);
    }

    #[test]
    fn compute_agrees_with_the_wrapper() {
        let mut rng = ChaCha8Rng::seed_from_u64(16);
        let sizes = [3, 3, 8];
        let j = random_matrix(&mut rng, 14, N);
        let prio = DMatrix::from_fn(3, 3, |_, _| rng.random_range(0.0..1.0));
        let w = random_spd(&mut rng, N);
        let mut ws = ProjectorWorkspace::new(N, &sizes);
        assert_eq!(ws.n(), N);
        assert_eq!(ws.task_sizes(), &sizes);
        let mut out = DMatrix::zeros(N, 3 * N);
        let mut ranks = [0; 3];
        for weighting in [Weighting::Identity, Weighting::Matrix(&w)] {
            ws.compute(&j, &prio, weighting, DEFAULT_EPSILON, &mut out, &mut ranks)
                .unwrap();
            let wrapped =
                generalized_projector(&j, &sizes, &prio, weighting, DEFAULT_EPSILON).unwrap();
            assert_eq!(out, wrapped.p);
            assert_eq!(ranks.to_vec(), wrapped.ranks);
            assert_eq!(wrapped.n_tasks(), 3);
            for i in 0..3 {
                assert_eq!(wrapped.get_block(i), Some(wrapped.block(i)));
                assert_eq!(wrapped.block(i), out.columns(i * N, N));
            }
            assert!(wrapped.get_block(3).is_none());
        }
    }

    #[test]
    fn repeated_compute_has_no_stale_state() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let sizes = [3, 3, 8];
        let j_a = random_matrix(&mut rng, 14, N);
        let mut j_b = random_matrix(&mut rng, 14, N);
        // The second stack is rank deficient: fewer kept directions than the first.
        let dup = j_b.row(0).into_owned();
        j_b.row_mut(3).copy_from(&dup);
        let prio_a = DMatrix::from_fn(3, 3, |_, _| rng.random_range(0.0..1.0));
        let prio_b = strict_chain(3);
        let w = random_spd(&mut rng, N);

        let fresh = |j: &DMatrix<f64>, prio: &DMatrix<f64>, weighting: Weighting<'_>| {
            generalized_projector(j, &sizes, prio, weighting, DEFAULT_EPSILON).unwrap()
        };
        let mut ws = ProjectorWorkspace::new(N, &sizes);
        let mut out = DMatrix::zeros(N, 3 * N);
        let mut ranks = [0; 3];
        let cases = [
            (&j_a, &prio_a, Weighting::Matrix(&w)),
            (&j_b, &prio_b, Weighting::Identity),
            (&j_a, &prio_a, Weighting::Identity),
            (&j_b, &prio_b, Weighting::Matrix(&w)),
            (&j_a, &prio_a, Weighting::Matrix(&w)),
        ];
        for (j, prio, weighting) in cases {
            ws.compute(j, prio, weighting, DEFAULT_EPSILON, &mut out, &mut ranks)
                .unwrap();
            let expected = fresh(j, prio, weighting);
            assert_eq!(out, expected.p);
            assert_eq!(ranks.to_vec(), expected.ranks);
        }
        assert_eq!(
            fresh(&j_b, &prio_b, Weighting::Identity).ranks,
            vec![3, 2, 3]
        );
        assert_eq!(
            fresh(&j_a, &prio_b, Weighting::Identity).ranks,
            vec![3, 3, 2]
        );
    }

    #[test]
    fn empty_and_zero_size_tasks_are_handled() {
        let mut rng = ChaCha8Rng::seed_from_u64(18);
        let j = random_matrix(&mut rng, 3, N);
        let proj = project(&j, &[0, 3, 0], &strict_chain(3));
        assert_eq!(proj.ranks, vec![0, 3, 0]);
        assert_small(&(proj.block(0) - identity()), TOL, "P1");
        assert_small(&(proj.block(1) - identity()), TOL, "P2");
        assert_small(&(&j * proj.block(2)), TOL, "J2 P3");
        let none = project(&DMatrix::zeros(0, N), &[], &DMatrix::zeros(0, 0));
        assert_eq!(none.p.shape(), (N, 0));
    }
}
