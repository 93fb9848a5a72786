//! The projectors of a whole task list at once, as values ([`generalized_projector`]), and the
//! strict chain's priority matrix.

use nalgebra::{DMatrix, DMatrixView};

use super::{ProjectorError, ProjectorWorkspace, Weighting};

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

/// The projectors of all tasks: the stacked Jacobian `j_aug` (`(Σm) × n`, task 0's rows first),
/// the task sizes `m_i`, the priority matrix `A` (`n_t × n_t`, entries in `[0, 1]`), the
/// weighting `W` and the absolute Gram–Schmidt threshold `eps` ([`DEFAULT_EPSILON`](super::DEFAULT_EPSILON)) give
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
