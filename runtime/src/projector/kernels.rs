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
///
/// A run-time size with no row started (what the walk does for sizes other than 6, 7, 8) takes
/// the fused walk instead: each `axpy` in one pass with the `dot` that follows it (the next
/// direction's, or `v·v` after the last): entry i of v is updated, then its product is added to
/// the dot's partial sum i mod 8, as [`kernels::dot`] sums it; the same operations in the same
/// order (nalgebra's `dot` exactly), with one load and store of v per direction instead of two
/// loads and a store. Not inlined: inlined into `compute_checked` with its callers' loops it measured ~1.3 k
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
    if N == 0 && done.is_none() && next.is_none() {
        // The last n mod 8 entries as a constant.
        return match n % 8 {
            0 => gram_schmidt_walk::<N, 0>(n, x, v, b, r, eps),
            1 => gram_schmidt_walk::<N, 1>(n, x, v, b, r, eps),
            2 => gram_schmidt_walk::<N, 2>(n, x, v, b, r, eps),
            3 => gram_schmidt_walk::<N, 3>(n, x, v, b, r, eps),
            4 => gram_schmidt_walk::<N, 4>(n, x, v, b, r, eps),
            5 => gram_schmidt_walk::<N, 5>(n, x, v, b, r, eps),
            6 => gram_schmidt_walk::<N, 6>(n, x, v, b, r, eps),
            _ => gram_schmidt_walk::<N, 7>(n, x, v, b, r, eps),
        };
    }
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
    keep_direction(v, norm, eps, &mut b[r * n..(r + 1) * n])
}

/// Alg. 2's test: when the residual's norm exceeds `eps`, `b_r ← v/|v|` and true.
#[inline(always)]
fn keep_direction(v: &[f64], norm: f64, eps: f64, b_r: &mut [f64]) -> bool {
    if norm > eps {
        for (bi, vi) in b_r.iter_mut().zip(v) {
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
    keep_direction(v, norm, eps, &mut b[r * n..(r + 1) * n])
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

/// The Gram–Schmidt step as it was before its `axpy`s and `dot`s were fused and before
/// [`dot_unsigned_zero`](crate::kernels::dot_unsigned_zero): one row at a time, nalgebra's
/// `dot` and `axpy` (Alg. 2). The reference of the tests.
#[cfg(test)]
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
    keep_direction(v, norm, eps, &mut b[r * n..(r + 1) * n])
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
        subtract_scaled(col, -a * bj, b);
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

/// [`subtract_outer`] one column per pass, as it was before the pairs: the path of the sizes
/// known at compile time, and the reference of the tests. `N` as in [`gram_schmidt_step`].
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
        subtract_scaled(col, -a * bj, b);
    }
}

/// `col ← col + s·b` (`P[i, j] ← (s·b_i) + P[i, j]` down one column, `s = −a·b_j`), two entries
/// per step so that the compiler vectorizes down the column (each entry its own sum).
#[inline(always)]
fn subtract_scaled(col: &mut [f64], s: f64, b: &[f64]) {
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
