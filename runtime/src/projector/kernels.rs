//! The projector's inner kernels on slices: one Gram–Schmidt step (Alg. 2), the rank-one update
//! of a projector block, and the test for a task whose rows are the unit vectors. Sizes come
//! as `const N` where [`by_size`](crate::kernels::by_size) knows them.

use nalgebra::DMatrix;

use crate::kernels;

/// One step of modified Gram–Schmidt with one re-orthogonalization pass (Alg. 2), on slices with
/// nalgebra's operations and rounding: `v ← x`, then twice over the kept directions `b_k`
/// (`k < r`): `c = b_k·v` (its `dot`, up to the sign of a zero:
/// [`dot_unsigned_zero`](crate::kernels::dot_unsigned_zero)), `v ← (−c·b_k) + v` (its
/// `axpy`); when `|v| = √(v·v)`
/// exceeds `eps`, `b_r ← v/|v|` and true. `N` is `n` when known at compile time, else 0
/// ([`by_size`](crate::kernels::by_size)). Not inlined: inlined into `compute_checked` with its callers' loops it
/// measured ~1.3 k instructions per tick more on the peer problem (callgrind).
#[inline(never)]
pub(super) fn gram_schmidt_step<const N: usize>(
    n: usize,
    x: &[f64],
    v: &mut [f64],
    b: &mut [f64],
    r: usize,
    eps: f64,
) -> bool {
    let n = if N > 0 { N } else { n };
    let v = &mut v[..n];
    v.copy_from_slice(&x[..n]);
    for _pass in 0..2 {
        for bk in b[..r * n].chunks_exact(n) {
            let c = kernels::dot_unsigned_zero(bk, v);
            for (vi, bi) in v.iter_mut().zip(bk) {
                *vi += -c * bi;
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
