//! The projector's inner kernels on slices: one Gram–Schmidt step (Alg. 2), the rank-one update
//! of a projector block, and the test for a task whose rows are the unit vectors. Sizes come
//! as `const N` where [`by_size`](crate::kernels::by_size) knows them.

use nalgebra::DMatrix;

use crate::kernels;

/// One step of modified Gram–Schmidt with one re-orthogonalization pass (Alg. 2), on slices with
/// nalgebra's operations and rounding: `v ← x`, then twice over the kept directions `b_k`
/// (`k < r`): `c = b_k·v` (its `dot`, up to the sign of a zero:
/// [`dot_unsigned_zero`](crate::kernels::dot_unsigned_zero)), `v ← (−c·b_k) + v` (its
/// `axpy`); when `|v| = √(v·v)` exceeds `eps`, `b_r ← v/|v|` and true.
///
/// Each step waits on the one before it, so the next row of the same task is started here:
/// `done = Some(d)` says `v` already holds this row after its first `d` first-pass steps (from
/// the call before), and `next = Some((x', v'))` runs the next row's first pass over the same
/// `r` directions into `v'`, interleaved with this row's second pass (the two chains do not
/// depend on each other). Every row gets the same operations in the same order as alone.
/// `N` is `n` when known at compile time, else 0 ([`by_size`](crate::kernels::by_size)).
/// Not inlined: inlined into `compute_checked` with its callers' loops it measured ~1.3 k
/// instructions per tick more on the peer problem (callgrind).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub(super) fn gram_schmidt_step<const N: usize>(
    n: usize,
    x: &[f64],
    v: &mut [f64],
    done: Option<usize>,
    next: Option<(&[f64], &mut [f64])>,
    b: &mut [f64],
    r: usize,
    eps: f64,
) -> bool {
    let n = if N > 0 { N } else { n };
    let v = &mut v[..n];
    let from = match done {
        Some(d) => d.min(r),
        None => {
            v.copy_from_slice(&x[..n]);
            0
        }
    };
    for bk in b[from * n..r * n].chunks_exact(n) {
        orthogonalize(v, bk);
    }
    match next {
        Some((x_next, v_next)) => {
            let v_next = &mut v_next[..n];
            v_next.copy_from_slice(&x_next[..n]);
            for bk in b[..r * n].chunks_exact(n) {
                orthogonalize(v, bk);
                orthogonalize(v_next, bk);
            }
        }
        None => {
            for bk in b[..r * n].chunks_exact(n) {
                orthogonalize(v, bk);
            }
        }
    }
    let norm = kernels::dot_unsigned_zero(v, v).sqrt();
    if norm > eps {
        for (bi, vi) in b[r * n..(r + 1) * n].iter_mut().zip(v.iter()) {
            *bi = vi / norm;
        }
        true
    } else {
        false
    }
}

/// `v ← (−(b·v)·b) + v`: one Gram–Schmidt step against the unit direction `b`.
#[inline(always)]
fn orthogonalize(v: &mut [f64], b: &[f64]) {
    let c = kernels::dot_unsigned_zero(b, v);
    for (vi, bi) in v.iter_mut().zip(b) {
        *vi += -c * bi;
    }
}

/// Whether rows `start..start + m` of the `(Σm) × n` column-major `j_aug` are the n unit vectors
/// in order (`m = n`, row k = e_k exactly).
pub(super) fn identity_rows(j_aug: &DMatrix<f64>, start: usize, m: usize) -> bool {
    let (total, n) = (j_aug.nrows(), j_aug.ncols());
    if m != n {
        return false;
    }
    let s = j_aug.as_slice();
    for c in 0..n {
        let col = &s[c * total + start..c * total + start + m];
        if col[c] != 1.0 || col[..c].iter().chain(&col[c + 1..]).any(|&v| v != 0.0) {
            return false;
        }
    }
    true
}

/// `P ← P − a·b·bᵀ` on an `n × n` column-major block, as nalgebra's `ger` rounds it:
/// `P[i, j] ← ((−a·b_j)·b_i) + P[i, j]`. `N` as in [`gram_schmidt_step`].
#[inline(never)]
pub(super) fn subtract_outer<const N: usize>(n: usize, a: f64, b: &[f64], block: &mut [f64]) {
    let n = if N > 0 { N } else { n };
    let b = &b[..n];
    for (col, &bj) in block[..n * n].chunks_exact_mut(n).zip(b) {
        let s = -a * bj;
        // In pairs: the compiler then vectorizes down the column (each entry its own sum).
        let mut pairs = col.chunks_exact_mut(2);
        let mut bs = b.chunks_exact(2);
        for (p, bi) in (&mut pairs).zip(&mut bs) {
            p[0] += s * bi[0];
            p[1] += s * bi[1];
        }
        for (p, &bi) in pairs.into_remainder().iter_mut().zip(bs.remainder()) {
            *p += s * bi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::gram_schmidt_step;

    /// Rows walked with the next row started in each step give the directions, bit for bit,
    /// of the rows walked one at a time, including a row that depends on the ones before it.
    #[test]
    fn a_started_next_row_gives_the_directions_of_rows_alone() {
        let n = 8;
        let mut rows: Vec<Vec<f64>> = (0..7)
            .map(|k| {
                (0..n)
                    .map(|i| {
                        (((k * n + i) * (k * n + i)) as f64 * 0.731).sin()
                            * 10f64.powi((i % 3) as i32)
                    })
                    .collect()
            })
            .collect();
        // Row 3 in the span of rows 0 and 1: not kept.
        rows[3] = rows[0]
            .iter()
            .zip(&rows[1])
            .map(|(a, b)| 2.0 * a - b)
            .collect();
        let eps = 1e-9;
        let walk = |ahead: bool| {
            let (mut b, mut v, mut v_next) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n]);
            let (mut r, mut kept, mut started) = (0, Vec::new(), None);
            for k in 0..rows.len() {
                let next =
                    (ahead && k + 1 < rows.len()).then(|| (&rows[k + 1][..], &mut v_next[..]));
                let before = r;
                if gram_schmidt_step::<0>(n, &rows[k], &mut v, started, next, &mut b, r, eps) {
                    r += 1;
                    kept.push(k);
                }
                if ahead {
                    std::mem::swap(&mut v, &mut v_next);
                    started = Some(before);
                }
            }
            (b.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), kept)
        };
        let (alone, kept) = walk(false);
        assert_eq!(kept, vec![0, 1, 2, 4, 5, 6]);
        assert_eq!(walk(true), (alone, kept));
    }
}
