//! The projector's inner kernels on slices: one Gram–Schmidt step (Alg. 2), the rank-one update
//! of a projector block, and the test for a task whose rows are the unit vectors. Sizes come
//! as `const N` where [`by_size`](crate::kernels::by_size) knows them.

use nalgebra::DMatrix;

use crate::kernels;

/// One step of modified Gram–Schmidt with one re-orthogonalization pass (Alg. 2), on slices with
/// nalgebra's operations and rounding: `v ← x`, then twice over the kept directions `b_k`
/// (`k < r`): `c = b_k·v` (its `dot`), `v ← (−c·b_k) + v` (its `axpy`); when `|v| = √(v·v)`
/// exceeds `eps`, `b_r ← v/|v|` and true. `N` is `n` when known at compile time, else 0
/// ([`by_size`](crate::kernels::by_size)). Not inlined: inlined into `compute_checked` with its callers' loops it
/// measured ~1.3 k instructions per tick more on the peer problem (callgrind).
///
/// Each `axpy` runs in one pass with the `dot` that follows it (the next direction's, or
/// `v·v` after the last): entry i of v is updated, then its product is added to the dot's
/// partial sum i mod 8, as [`kernels::dot`] sums it; the same operations in the same order,
/// with one load and store of v per direction instead of two loads and a store.
#[inline(never)]
pub(super) fn gram_schmidt_step<const N: usize>(
    n: usize,
    x: &[f64],
    v: &mut [f64],
    b: &mut [f64],
    r: usize,
    eps: f64,
) -> bool {
    if N > 0 {
        return gram_schmidt_step_separate::<N>(n, x, v, b, r, eps);
    }
    // The last n mod 8 entries as a constant.
    match n % 8 {
        0 => gram_schmidt_walk::<N, 0>(n, x, v, b, r, eps),
        1 => gram_schmidt_walk::<N, 1>(n, x, v, b, r, eps),
        2 => gram_schmidt_walk::<N, 2>(n, x, v, b, r, eps),
        3 => gram_schmidt_walk::<N, 3>(n, x, v, b, r, eps),
        4 => gram_schmidt_walk::<N, 4>(n, x, v, b, r, eps),
        5 => gram_schmidt_walk::<N, 5>(n, x, v, b, r, eps),
        6 => gram_schmidt_walk::<N, 6>(n, x, v, b, r, eps),
        _ => gram_schmidt_walk::<N, 7>(n, x, v, b, r, eps),
    }
}

/// [`gram_schmidt_step`] with `T = n mod 8`.
#[inline(always)]
fn gram_schmidt_walk<const N: usize, const T: usize>(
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
    let b_dirs = &b[..r * n];
    let norm2 = if r == 0 || n == 0 {
        kernels::dot(v, v)
    } else {
        let (first, last) = (&b_dirs[..n], &b_dirs[(r - 1) * n..]);
        let dirs = || b_dirs.chunks_exact(n);
        let mut c = kernels::dot(first, v);
        // The first pass: b_k then b_{k+1}, the last then b_0.
        for (a, w) in dirs().zip(dirs().skip(1)) {
            c = axpy_then_dot::<T, false>(a, c, v, w);
        }
        c = axpy_then_dot::<T, false>(last, c, v, first);
        // The second: b_k then b_{k+1}, the last then v itself.
        for (a, w) in dirs().zip(dirs().skip(1)) {
            c = axpy_then_dot::<T, false>(a, c, v, w);
        }
        axpy_then_dot::<T, true>(last, c, v, &[])
    };
    let norm = norm2.sqrt();
    if norm > eps {
        for (bi, vi) in b[r * n..(r + 1) * n].iter_mut().zip(v.iter()) {
            *bi = vi / norm;
        }
        true
    } else {
        false
    }
}

/// `v ← (−c·a) + v`, then `w·v` (or `v·v` when `SELF`) summed as [`kernels::dot`] sums it, in
/// one pass: eight partial sums over the blocks of eight, combined pairwise, then the last
/// `T = len mod 8` products in order.
#[inline(always)]
fn axpy_then_dot<const T: usize, const SELF: bool>(
    a: &[f64],
    c: f64,
    v: &mut [f64],
    w: &[f64],
) -> f64 {
    let blocks = v.len() - T;
    let (v_blocks, v_tail) = v.split_at_mut(blocks);
    let (a_blocks, a_tail) = a[..blocks + T].split_at(blocks);
    let mut acc = [0.0; 8];
    if SELF {
        for (vb, ab) in v_blocks.chunks_exact_mut(8).zip(a_blocks.chunks_exact(8)) {
            for k in 0..8 {
                vb[k] += -c * ab[k];
                acc[k] += vb[k] * vb[k];
            }
        }
    } else {
        let w_blocks = &w[..blocks];
        for ((vb, ab), wb) in v_blocks
            .chunks_exact_mut(8)
            .zip(a_blocks.chunks_exact(8))
            .zip(w_blocks.chunks_exact(8))
        {
            for k in 0..8 {
                vb[k] += -c * ab[k];
                acc[k] += wb[k] * vb[k];
            }
        }
    }
    let mut res = 0.0;
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    let (a_tail, v_tail) = (&a_tail[..T], &mut v_tail[..T]);
    for k in 0..T {
        v_tail[k] += -c * a_tail[k];
    }
    let mut p = [0.0; T];
    if SELF {
        for k in 0..T {
            p[k] = v_tail[k] * v_tail[k];
        }
    } else {
        let w_tail = &w[blocks..blocks + T];
        for k in 0..T {
            p[k] = w_tail[k] * v_tail[k];
        }
    }
    for pk in p {
        res += pk;
    }
    res
}

/// [`gram_schmidt_step`] as it was before its `axpy`s and `dot`s were fused: the path of the
/// sizes known at compile time (`N > 0`, fully unrolled, where the fused walk measured ~0.3 M
/// instructions more on the peer bench), and the reference of the tests.
/// One step of modified Gram–Schmidt with one re-orthogonalization pass (Alg. 2), on slices with
/// nalgebra's operations and rounding: `v ← x`, then twice over the kept directions `b_k`
/// (`k < r`): `c = b_k·v` (its `dot`), `v ← (−c·b_k) + v` (its `axpy`); when `|v| = √(v·v)`
/// exceeds `eps`, `b_r ← v/|v|` and true. `N` is `n` when known at compile time, else 0
/// ([`by_size`](crate::kernels::by_size)). Not inlined: inlined into `compute_checked` with its callers' loops it
/// measured ~1.3 k instructions per tick more on the peer problem (callgrind).
#[inline(always)]
pub(super) fn gram_schmidt_step_separate<const N: usize>(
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
            let c = kernels::dot(bk, v);
            for (vi, bi) in v.iter_mut().zip(bk) {
                *vi += -c * bi;
            }
        }
    }
    let norm = kernels::dot(v, v).sqrt();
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
/// `P[i, j] ← ((−a·b_j)·b_i) + P[i, j]`. `N` as in [`gram_schmidt_step`]. Two columns per pass
/// over `b` (each entry its own update).
#[inline(never)]
pub(super) fn subtract_outer<const N: usize>(n: usize, a: f64, b: &[f64], block: &mut [f64]) {
    if N > 0 {
        return subtract_outer_columns::<N>(n, a, b, block);
    }
    let b = &b[..n];
    let block = &mut block[..n * n];
    let mut col_pairs = block.chunks_exact_mut(2 * n.max(1));
    let mut b_pairs = b.chunks_exact(2);
    for (cols, bj) in (&mut col_pairs).zip(&mut b_pairs) {
        let (c0, c1) = cols.split_at_mut(n);
        let (s0, s1) = (-a * bj[0], -a * bj[1]);
        for ((q0, q1), &bi) in c0.iter_mut().zip(c1.iter_mut()).zip(b) {
            *q0 += s0 * bi;
            *q1 += s1 * bi;
        }
    }
    if let (&[bj], col) = (b_pairs.remainder(), col_pairs.into_remainder()) {
        let s = -a * bj;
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

/// [`subtract_outer`] on a copy: `dst ← src − a·b·bᵀ`, i.e. `dst[i, j] ← ((−a·b_j)·b_i) +
/// src[i, j]`, the copy of `src` and the update in one pass (the same operations as copying
/// `src` into `dst`, then [`subtract_outer`]).
#[inline(never)]
pub(super) fn subtract_outer_from<const N: usize>(
    n: usize,
    a: f64,
    b: &[f64],
    src: &[f64],
    dst: &mut [f64],
) {
    if N > 0 {
        dst[..N * N].copy_from_slice(&src[..N * N]);
        return subtract_outer_columns::<N>(n, a, b, dst);
    }
    let b = &b[..n];
    let (src, dst) = (&src[..n * n], &mut dst[..n * n]);
    let width = 2 * n.max(1);
    let mut dst_pairs = dst.chunks_exact_mut(width);
    let mut src_pairs = src.chunks_exact(width);
    let mut b_pairs = b.chunks_exact(2);
    for ((d, s), bj) in (&mut dst_pairs).zip(&mut src_pairs).zip(&mut b_pairs) {
        let (d0, d1) = d.split_at_mut(n);
        let (p0, p1) = s.split_at(n);
        let (s0, s1) = (-a * bj[0], -a * bj[1]);
        for ((((q0, q1), &o0), &o1), &bi) in d0.iter_mut().zip(d1.iter_mut()).zip(p0).zip(p1).zip(b)
        {
            *q0 = o0 + s0 * bi;
            *q1 = o1 + s1 * bi;
        }
    }
    if let &[bj] = b_pairs.remainder() {
        let s = -a * bj;
        let (d, p) = (dst_pairs.into_remainder(), src_pairs.remainder());
        for ((q, &o), &bi) in d.iter_mut().zip(p).zip(b) {
            *q = o + s * bi;
        }
    }
}

/// [`subtract_outer`] as it was (one column per pass): the path of the sizes known at compile
/// time, and the reference of the tests.
/// `P ← P − a·b·bᵀ` on an `n × n` column-major block, as nalgebra's `ger` rounds it:
/// `P[i, j] ← ((−a·b_j)·b_i) + P[i, j]`. `N` as in [`gram_schmidt_step`].
#[inline(always)]
pub(super) fn subtract_outer_columns<const N: usize>(
    n: usize,
    a: f64,
    b: &[f64],
    block: &mut [f64],
) {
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
