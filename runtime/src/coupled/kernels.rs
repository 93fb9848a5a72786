//! The inner kernels of the coupled solve for a task of M ≤ 3 rows (a Cartesian position task is
//! 3, a joint task 1), M a constant: Pₜ·J̃ₜᵀ with its sums kept in registers over the task's
//! columns, and the system's columns two at a time. Each entry is summed with the operations
//! and in the order of the general path (`accumulate`, `add_combination` in `coupled.rs`), so
//! the bits are the same (`coupled/tests.rs` checks them against the code as it was).

/// `coef[kk·M + i] = J̃[row + i, cols[kk]]` (`j` column-major, `stride` rows): the task's entries
/// on its columns, in the order of `cols`.
pub(super) fn gather<const M: usize>(
    j: &[f64],
    stride: usize,
    row: usize,
    cols: &[usize],
    coef: &mut [f64],
) {
    for (c, &k) in coef.chunks_exact_mut(M).zip(cols) {
        c.copy_from_slice(&j[k * stride + row..k * stride + row + M]);
    }
}

/// Column i of `out` (n × M, column-major) ← `0.0 + x[:, k₀]·coef[i] + x[:, k₁]·coef[M + i] + …`
/// over the columns `cols = [k₀, k₁, …]` of `x` (n × n, column-major) in order: `accumulate` from
/// a zeroed column, each entry's sum formed in registers, a few entries at a time. `pairs`
/// (capacity M·u) receives each coefficient twice, for the two lanes of a vector.
pub(super) fn project<const M: usize>(
    out: &mut [f64],
    x: &[f64],
    n: usize,
    cols: &[usize],
    coef: &[f64],
    pairs: &mut [[f64; 2]],
) {
    let pairs = &mut pairs[..cols.len() * M];
    for (p, &c) in pairs.iter_mut().zip(coef) {
        *p = [c, c];
    }
    let pairs = &*pairs;
    // Columns k₀, k₀ + 1, … (a task on a chain): one slice of them, no check per column.
    let contiguous = match (cols.first(), cols.last()) {
        (Some(&first), Some(&last)) => last - first + 1 == cols.len(),
        _ => true,
    };
    let first = cols.first().copied().unwrap_or(0);
    let span = &x[first * n..(first + cols.len()) * n];
    let mut e = 0;
    while e + 6 <= n {
        if contiguous {
            project_block::<M, 6>(out, span.chunks_exact(n), n, pairs, e);
        } else {
            let columns = cols.iter().map(|&k| &x[k * n..(k + 1) * n]);
            project_block::<M, 6>(out, columns, n, pairs, e);
        }
        e += 6;
    }
    while e + 2 <= n {
        let columns = cols.iter().map(|&k| &x[k * n..(k + 1) * n]);
        project_block::<M, 2>(out, columns, n, pairs, e);
        e += 2;
    }
    if e < n {
        let columns = cols.iter().map(|&k| &x[k * n..(k + 1) * n]);
        project_block::<M, 1>(out, columns, n, pairs, e);
    }
}

/// Entries `e..e + W` of [`project`], over the given columns of x (each n long).
#[inline(always)]
fn project_block<'a, const M: usize, const W: usize>(
    out: &mut [f64],
    columns: impl Iterator<Item = &'a [f64]>,
    n: usize,
    pairs: &[[f64; 2]],
    e: usize,
) {
    let mut acc = [[0.0; W]; M];
    for (c, col) in pairs.chunks_exact(M).zip(columns) {
        let col = &col[e..e + W];
        for i in 0..M {
            for l in 0..W {
                acc[i][l] += col[l] * c[i][l % 2];
            }
        }
    }
    for (i, a) in acc.iter().enumerate() {
        out[i * n + e..i * n + e + W].copy_from_slice(a);
    }
}

/// For each column b = `cols[kk]` of `system` (n × n, column-major):
/// `system[:, b] += 0.0 + pj[:, 0]·coef[kk·M] + pj[:, 1]·coef[kk·M + 1] + …` (`add_combination`'s
/// sum, formed first, then added), two columns per pass over `pj` (n × M). `cols` ascending.
pub(super) fn add_products<const M: usize>(
    system: &mut [f64],
    pj: &[f64],
    n: usize,
    cols: &[usize],
    coef: &[f64],
) {
    let pj: [&[f64]; M] = std::array::from_fn(|i| &pj[i * n..(i + 1) * n]);
    let mut pairs = cols.chunks_exact(2);
    let mut coefs = coef.chunks_exact(2 * M);
    for (b, c) in (&mut pairs).zip(&mut coefs) {
        let (lo, hi) = system.split_at_mut(b[1] * n);
        let out0 = &mut lo[b[0] * n..b[0] * n + n];
        let out1 = &mut hi[..n];
        let (c0, c1) = c.split_at(M);
        for (e, (o0, o1)) in out0.iter_mut().zip(out1.iter_mut()).enumerate() {
            let mut s0 = 0.0;
            let mut s1 = 0.0;
            for i in 0..M {
                let a = pj[i][e];
                s0 += a * c0[i];
                s1 += a * c1[i];
            }
            *o0 += s0;
            *o1 += s1;
        }
    }
    if let (&[b], c) = (pairs.remainder(), coefs.remainder()) {
        let out = &mut system[b * n..b * n + n];
        for (e, o) in out.iter_mut().enumerate() {
            let mut s = 0.0;
            for (i, &ci) in c.iter().enumerate().take(M) {
                s += pj[i][e] * ci;
            }
            *o += s;
        }
    }
}
