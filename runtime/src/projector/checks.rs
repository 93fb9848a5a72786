//! What the projector checks before it computes: the shapes and entries of its inputs, the
//! weighting (symmetric positive definite, factored here) and the priority matrix's entries.

use nalgebra::DMatrix;

use super::{ProjectorError, ProjectorWorkspace, SYMMETRY_TOLERANCE};

impl ProjectorWorkspace {
    /// Checks every shape and entry (but the weighting's) before anything is written.
    pub(super) fn check_inputs(
        &self,
        j_aug: &DMatrix<f64>,
        priority: Option<&DMatrix<f64>>,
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
        if let Some(priority) = priority
            && (priority.nrows() != n_t || priority.ncols() != n_t)
        {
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
        if crate::kernels::all_finite(j_aug.as_slice()) {
            return Ok(());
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
    pub(super) fn factor_weighting(&mut self, w: &DMatrix<f64>) -> Result<(), ProjectorError> {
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
}

/// Checks that every entry of the priority matrix lies in [0, 1] (O(n_t²)): the first one that
/// does not is the error.
pub fn check_priority_entries(priority: &DMatrix<f64>) -> Result<(), ProjectorError> {
    for row in 0..priority.nrows() {
        for col in 0..priority.ncols() {
            let value = priority[(row, col)];
            if !(0.0..=1.0).contains(&value) {
                return Err(ProjectorError::PriorityEntry { row, col, value });
            }
        }
    }
    Ok(())
}
