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
//! **Cost in the tasks.** Steps 1–2 are done per task, not per row: a task's rows share its
//! weight, so the order is the tasks j with `A_ij > 0` by weight, ties in task order, task i
//! itself included (`order.rs`). Step 4 stops when `r = n` directions are kept: later rows would
//! all be dependent. And when task i's order starts with exactly the rows (and weights) task
//! i−1 took before its directions ran out, B is the same and `P_i = P_{i−1}` is copied. A strict
//! chain of n_t tasks thus costs O(n_t·n²) per call once its matrix is set
//! ([`ProjectorWorkspace::set_priority`], which orders the rows once), not O(n_t·Σm). The results
//! are those of Alg. 1–2 as written (`long_mostly_strict_hierarchies_match_the_algorithm_as_written`).
//!
//! # Use
//!
//! [`generalized_projector`] allocates its result; a control loop keeps a
//! [`ProjectorWorkspace`], sized once, and calls [`ProjectorWorkspace::compute`], which
//! allocates nothing, or sets the matrix once ([`ProjectorWorkspace::set_priority`]) and calls
//! [`ProjectorWorkspace::compute_prepared`] per tick, as the controller does.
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

use nalgebra::{DMatrix, DVector};

use crate::kernels::by_size;

mod checks;
mod kernels;
mod order;
mod projectors;

use kernels::{gram_schmidt_step, identity_rows, subtract_outer, subtract_outer_from};

pub use checks::check_priority_entries;
pub use projectors::{Projectors, generalized_projector, strict_chain};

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
    /// Each task's first row in the stacked Jacobian.
    task_start: Vec<usize>,
    /// The (task, weight) pairs the last projector computed took rows from, in order, up to
    /// where the directions ran out (capacity n_t: never reallocated).
    used: Vec<(usize, f64)>,
    /// Per entry of the last walk over a task list (this tick), the directions its task's rows
    /// gave: the first `walked` entries are valid (capacity n_t: never reallocated).
    spans: Vec<Span>,
    /// Valid entries of `spans`.
    walked: usize,
    /// The weights of the directions the last projector built (unweighted) took, the first
    /// `prev_r` entries: a block that starts the same is the last block plus its new terms.
    prev_a: Vec<f64>,
    prev_r: usize,
    /// Row i of A as Alg. 1 orders it, for [`ProjectorWorkspace::compute`] (capacity n_t).
    scratch: Vec<(usize, f64)>,
    /// Every row of A in that order, from [`ProjectorWorkspace::set_priority`].
    orders: order::RowOrders,
    /// `Lᵀ·Jᵀ`, `n × Σm`: column `k` is row `k` of `J`, weighted (unsorted).
    x: DMatrix<f64>,
    /// Orthonormal kept directions, `n × n` (only the first `r` columns are meaningful).
    b: DMatrix<f64>,
    /// The priority of each kept direction (first `r` entries).
    kept_a: Vec<f64>,
    /// The Gram–Schmidt residual being built.
    v: DVector<f64>,
    /// The next row's residual, started during this row's step (see `gram_schmidt_step`).
    v_next: DVector<f64>,
    /// The row `v` holds started, with how many first-pass steps it has had.
    ahead: Option<(usize, usize)>,
    /// Cholesky factor `L` of `W` (lower triangular), valid while a `Matrix` weighting is used.
    l: DMatrix<f64>,
    /// `L·b_k` for the kept directions.
    lb: DMatrix<f64>,
    /// `L^{-T}·b_k` for the kept directions.
    lib: DMatrix<f64>,
}

/// What one task's rows gave in a walk over a task list: directions `from..to` of `b`; `whole`
/// when every row of the task was walked (the directions did not run out within it).
#[derive(Debug, Clone, Copy, Default)]
struct Span {
    task: usize,
    from: usize,
    to: usize,
    whole: bool,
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
        let task_start = task_sizes
            .iter()
            .scan(0, |start, &m| {
                let s = *start;
                *start += m;
                Some(s)
            })
            .collect();
        Self {
            n,
            task_sizes: task_sizes.to_vec(),
            row_task,
            task_start,
            used: Vec::with_capacity(task_sizes.len()),
            spans: vec![Span::default(); task_sizes.len()],
            walked: 0,
            prev_a: vec![0.0; n],
            prev_r: 0,
            scratch: Vec::with_capacity(task_sizes.len()),
            orders: order::RowOrders::default(),
            x: DMatrix::zeros(n, total),
            b: DMatrix::zeros(n, n),
            kept_a: vec![0.0; n],
            v: DVector::zeros(n),
            v_next: DVector::zeros(n),
            ahead: None,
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
        self.check_inputs(j_aug, Some(priority), eps, out, ranks)?;
        check_priority_entries(priority)?;
        self.compute_checked(j_aug, Some(priority), weighting, eps, out, ranks)
    }

    /// [`ProjectorWorkspace::compute`] with the priority matrix of the last
    /// [`ProjectorWorkspace::set_priority`]: its rows were ordered once there, so a task costs
    /// what its ordered row holds up to where the directions run out, not a scan of n_t
    /// entries. The controller ticks through this: a tick of a strict chain, or of tasks each
    /// below a few others, is O(n_t) in the tasks. Allocates nothing.
    pub fn compute_prepared(
        &mut self,
        j_aug: &DMatrix<f64>,
        weighting: Weighting<'_>,
        eps: f64,
        out: &mut DMatrix<f64>,
        ranks: &mut [usize],
    ) -> Result<(), ProjectorError> {
        let n_t = self.task_sizes.len();
        if self.orders.len() != n_t {
            return Err(ProjectorError::PriorityShape {
                expected: n_t,
                rows: self.orders.len(),
                cols: self.orders.len(),
            });
        }
        self.check_inputs(j_aug, None, eps, out, ranks)?;
        self.compute_checked(j_aug, None, weighting, eps, out, ranks)
    }

    /// Checks the priority matrix (shape, entries in [0, 1]) and orders its rows for
    /// [`ProjectorWorkspace::compute_prepared`]. Allocates (O(n_t + non-zero entries)); call it
    /// when the matrix changes, not per tick. On error the previous matrix stays.
    pub fn set_priority(&mut self, priority: &DMatrix<f64>) -> Result<(), ProjectorError> {
        let n_t = self.task_sizes.len();
        if priority.nrows() != n_t || priority.ncols() != n_t {
            return Err(ProjectorError::PriorityShape {
                expected: n_t,
                rows: priority.nrows(),
                cols: priority.ncols(),
            });
        }
        check_priority_entries(priority)?;
        self.orders = order::RowOrders::new(priority);
        Ok(())
    }

    /// The projectors, the inputs checked; row i of A from `dense` when given, else from the
    /// prepared orders.
    fn compute_checked(
        &mut self,
        j_aug: &DMatrix<f64>,
        dense: Option<&DMatrix<f64>>,
        weighting: Weighting<'_>,
        eps: f64,
        out: &mut DMatrix<f64>,
        ranks: &mut [usize],
    ) -> Result<(), ProjectorError> {
        let n = self.n;
        let total = self.row_task.len();
        let weighted = match weighting {
            Weighting::Identity => false,
            Weighting::Matrix(w) => {
                self.factor_weighting(w)?;
                true
            }
        };

        // X = Lᵀ·Jᵀ, column by column, with a weighting; without one, a row of X is row k of J,
        // copied when the walk reaches it (`keep`): most rows of a long list are never walked.
        for row in (0..total).filter(|_| weighted) {
            let x = &mut self.x.as_mut_slice()[row * n..(row + 1) * n];
            let j_row = j_aug.as_slice()[row..].iter().step_by(total);
            for (xc, &j) in x.iter_mut().zip(j_row) {
                *xc = j;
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

        // The buffers leave `self` while their rows are walked (moves, no allocation).
        let orders = std::mem::take(&mut self.orders);
        let mut scratch = std::mem::take(&mut self.scratch);
        // Whether the previous task's directions ran out (r = n) within `used`.
        let mut prev_full = false;
        // The rows changed since the last tick's walks.
        self.walked = 0;
        // Whether `prev_a` describes the block before the current one.
        let mut prev_valid = false;
        for (i, rank) in ranks.iter_mut().enumerate() {
            let list: &[(usize, f64)] = match dense {
                Some(a) => {
                    order::dense_row(a, i, &mut scratch);
                    &scratch
                }
                None => orders.row(i),
            };
            *rank = 0;
            if prev_full && self.same_prefix(list, i) {
                // The same rows with the same weights in the same order give the same B, so
                // P_i = P_{i−1}; task i's own rows come after the directions ran out: rank 0.
                out.as_mut_slice()
                    .copy_within((i - 1) * n * n..i * n * n, i * n * n);
                continue;
            }
            // Alg. 1–2 over the rows of the tasks in `list`, each task's rows in order. The
            // directions depend on the rows walked and their order alone, not on the weights: a
            // list that starts with the tasks the last walk (this tick) took whole, in the same
            // order, has the same first directions, and only their weights are set again.
            self.used.clear();
            let mut r = 0;
            let mut reuse = true;
            // How many directions came from the last walk unchanged.
            let mut reused_r = None;
            'tasks: for (p, &(j, a)) in list.iter().enumerate() {
                if r == n {
                    break;
                }
                self.used.push((j, a));
                if reuse {
                    let s = self.spans[p];
                    if p < self.walked && s.task == j && s.whole {
                        self.kept_a[s.from..s.to].fill(a);
                        if j == i {
                            *rank += s.to - s.from;
                        }
                        r = s.to;
                        continue;
                    }
                    reuse = false;
                    reused_r = Some(r);
                }
                let from = r;
                let start = self.task_start[j];
                if j == i
                    && a == 0.0
                    && p + 1 == list.len()
                    && !weighted
                    && identity_rows(j_aug, start, self.task_sizes[j])
                {
                    // Task i's own rows last, with weight 0 (they leave P_i as it is), and they
                    // are the n unit vectors (a joint task on every joint): they span the whole
                    // space, so the walk would keep exactly the n − r directions left (every
                    // remaining residual is far above eps: their squares sum to n − r). That is
                    // task i's rank, without the walk; no later walk reuses these directions.
                    *rank += n - r;
                    self.spans[p] = Span {
                        task: j,
                        from: r,
                        to: r,
                        whole: false,
                    };
                    self.walked = p + 1;
                    break 'tasks;
                }
                let mut whole = true;
                let end = start + self.task_sizes[j];
                self.ahead = None;
                for row in start..end {
                    if r == n {
                        whole = false;
                        break;
                    }
                    // The next row is started in this row's step for the sizes known at
                    // compile time (a run-time size takes the fused walk, row by row).
                    let ahead = !weighted && matches!(n, 6..=8);
                    let next = (row + 1 < end && ahead).then_some(row + 1);
                    self.keep(j_aug, weighted, row, next, a, j == i, eps, &mut r, rank);
                }
                self.spans[p] = Span {
                    task: j,
                    from,
                    to: r,
                    whole,
                };
                self.walked = p + 1;
                if !whole {
                    break 'tasks;
                }
            }
            prev_full = r == n;

            // P_i = L·(I − Σ a_k b_k b_kᵀ)·L⁻¹ = I − Σ a_k (L b_k)(L^{-T} b_k)ᵀ, the terms
            // in the order of k. When the last block (unweighted) took the same first k0
            // directions with the same weights and nothing after them, P_i is that block and then
            // its terms from k0: the same operations in the same order, O(n²) for the copy
            // instead of O(k0·n²) (a chain of one-row tasks on many joints).
            let reused_r = reused_r.unwrap_or(r);
            let mut k0 = 0;
            if !weighted && prev_valid {
                let same = reused_r.min(self.prev_r);
                k0 = (0..same)
                    .find(|&k| self.kept_a[k].to_bits() != self.prev_a[k].to_bits())
                    .unwrap_or(same);
                if self.prev_a[k0..self.prev_r].iter().any(|&a| a != 0.0) {
                    k0 = 0;
                }
            }
            let mut k_from = k0;
            if k0 > 0 {
                // P_{i−1}, then its first term with a ≠ 0 from k0, in one pass (copy and update).
                let (left, right) = out.as_mut_slice().split_at_mut(i * n * n);
                let (prev, block) = (&left[(i - 1) * n * n..], &mut right[..n * n]);
                match (k0..r).find(|&k| self.kept_a[k] != 0.0) {
                    Some(k) => {
                        let bk = &self.b.as_slice()[k * n..(k + 1) * n];
                        let a = self.kept_a[k];
                        by_size!(n, subtract_outer_from(n, a, bk, prev, block));
                        k_from = k + 1;
                    }
                    None => block.copy_from_slice(prev),
                }
            } else {
                let block = &mut out.as_mut_slice()[i * n * n..(i + 1) * n * n];
                if n >= 16 {
                    // Column by column: a `memset` of 2 KiB or more is glibc's `rep stosb`
                    // (callgrind counts one instruction per byte).
                    for (d, col) in block.chunks_exact_mut(n).enumerate() {
                        col.fill(0.0);
                        col[d] = 1.0;
                    }
                } else {
                    block.fill(0.0);
                    for d in 0..n {
                        block[d * n + d] = 1.0;
                    }
                }
            }
            if !weighted {
                self.prev_a[..r].copy_from_slice(&self.kept_a[..r]);
                self.prev_r = r;
                prev_valid = true;
            }
            for k in k_from..r {
                let a = self.kept_a[k];
                if a == 0.0 {
                    continue;
                }
                if weighted {
                    self.weight_direction(k);
                    out.columns_mut(i * n, n)
                        .ger(-a, &self.lb.column(k), &self.lib.column(k), 1.0);
                } else {
                    // nalgebra's `ger` with its rounding, on the block's columns as slices:
                    // P[i, j] ← ((−a·b_j)·b_i) + P[i, j].
                    let bk = &self.b.as_slice()[k * n..(k + 1) * n];
                    let block = &mut out.as_mut_slice()[i * n * n..(i + 1) * n * n];
                    by_size!(n, subtract_outer(n, a, bk, block));
                }
            }
        }
        self.orders = orders;
        self.scratch = scratch;
        Ok(())
    }

    /// Whether `list` (task i's ordered row) starts with `used` (the previous task's, up to
    /// where its directions ran out) and task `i` is not among them: then task `i` takes the
    /// same rows with the same weights in the same order. O(len of `used`).
    fn same_prefix(&self, list: &[(usize, f64)], i: usize) -> bool {
        list.len() >= self.used.len()
            && list.iter().zip(&self.used).all(|(l, u)| l == u && l.0 != i)
    }

    /// Alg. 2, one step of modified Gram–Schmidt (with one re-orthogonalization pass): keeps
    /// row `row` of weight `a` as direction `r` when its residual exceeds `eps`.
    #[allow(clippy::too_many_arguments)]
    fn keep(
        &mut self,
        j_aug: &DMatrix<f64>,
        weighted: bool,
        row: usize,
        next: Option<usize>,
        a: f64,
        own: bool,
        eps: f64,
        r: &mut usize,
        rank: &mut usize,
    ) {
        let n = self.n;
        let done = match self.ahead.take() {
            Some((started, d)) if started == row => Some(d),
            _ => None,
        };
        if !weighted {
            let total = j_aug.nrows();
            // A row started at the last call was copied then.
            let first = if done.is_some() { row + 1 } else { row };
            for k in first..next.unwrap_or(row) + 1 {
                // Rows of X are copied from J when the walk reaches them (or the row before).
                let x = &mut self.x.as_mut_slice()[k * n..(k + 1) * n];
                for (xc, &j) in x
                    .iter_mut()
                    .zip(j_aug.as_slice()[k..].iter().step_by(total))
                {
                    *xc = j;
                }
            }
        }
        let xs = self.x.as_slice();
        let x = &xs[row * n..(row + 1) * n];
        let ahead = next.map(|k| (&xs[k * n..(k + 1) * n], self.v_next.as_mut_slice()));
        let (v, b) = (self.v.as_mut_slice(), self.b.as_mut_slice());
        let before = *r;
        if by_size!(n, gram_schmidt_step(n, x, v, done, ahead, b, *r, eps)) {
            self.kept_a[*r] = a;
            *r += 1;
            if own {
                *rank += 1;
            }
        }
        if let Some(k) = next {
            // The next row, started over the `before` directions this row saw.
            std::mem::swap(&mut self.v, &mut self.v_next);
            self.ahead = Some((k, before));
        }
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

#[cfg(test)]
mod kernel_tests;
#[cfg(test)]
mod tests;
