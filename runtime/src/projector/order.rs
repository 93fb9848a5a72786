//! The rows of the priority matrix in Alg. 1's order, per task.
//!
//! Alg. 1 expands row i of A over the rows of the stacked Jacobian and sorts them by weight,
//! highest first, stably; rows of weight 0 are skipped unless they are task i's own. A task's
//! rows are contiguous and share their weight, so the same order is the tasks j with A_ij > 0
//! sorted by A_ij, highest first, ties in task order, with task i itself added (at its weight,
//! or last when A_ii = 0). That list is what the projector walks, and only up to where the
//! directions run out.

use nalgebra::DMatrix;

/// Every row's list, stored back to back: O(n_t + non-zero entries).
#[derive(Debug, Clone, Default)]
pub(super) struct RowOrders {
    /// Row i's list is `pairs[start[i]..start[i + 1]]`.
    start: Vec<usize>,
    pairs: Vec<(usize, f64)>,
}

impl RowOrders {
    /// The lists of every row of `a` (square, entries checked).
    pub(super) fn new(a: &DMatrix<f64>) -> Self {
        let n_t = a.nrows();
        let mut start = Vec::with_capacity(n_t + 1);
        let mut pairs = Vec::new();
        let mut row = Vec::with_capacity(n_t);
        for i in 0..n_t {
            dense_row(a, i, &mut row);
            start.push(pairs.len());
            pairs.extend_from_slice(&row);
        }
        start.push(pairs.len());
        RowOrders { start, pairs }
    }

    /// The number of rows (0 before the first matrix is set).
    pub(super) fn len(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// Row i's list (empty out of range).
    pub(super) fn row(&self, i: usize) -> &[(usize, f64)] {
        match (self.start.get(i), self.start.get(i + 1)) {
            (Some(&s), Some(&e)) => &self.pairs[s..e],
            _ => &[],
        }
    }
}

/// Row i's list into `out` (cleared first; no allocation when `out` holds n_t): O(n_t) to read
/// the row, plus a stable insertion sort, linear for a row already in order (a strict chain).
pub(super) fn dense_row(a: &DMatrix<f64>, i: usize, out: &mut Vec<(usize, f64)>) {
    out.clear();
    for j in 0..a.ncols() {
        let w = a[(i, j)];
        if w > 0.0 || j == i {
            out.push((j, w));
        }
    }
    // Stable: move left only past strictly smaller weights.
    for k in 1..out.len() {
        let cur = out[k];
        let mut m = k;
        while m > 0 && out[m - 1].1 < cur.1 {
            out[m] = out[m - 1];
            m -= 1;
        }
        out[m] = cur;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_ordered_by_weight_then_task_with_the_own_task_kept() {
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 0.0, 0.0, 0.0, //
                1.0, 0.5, 0.0, 0.5, //
                0.5, 1.0, 0.0, 1.0, //
                0.0, 0.0, 0.0, 0.0, //
            ],
        );
        let o = RowOrders::new(&a);
        assert_eq!(o.len(), 4);
        assert_eq!(o.row(0), [(0, 0.0)]);
        assert_eq!(o.row(1), [(0, 1.0), (1, 0.5), (3, 0.5)]);
        assert_eq!(o.row(2), [(1, 1.0), (3, 1.0), (0, 0.5), (2, 0.0)]);
        assert_eq!(o.row(3), [(3, 0.0)]);
        assert!(o.row(4).is_empty());
        let mut row = Vec::new();
        dense_row(&a, 2, &mut row);
        assert_eq!(row, o.row(2));
    }
}
