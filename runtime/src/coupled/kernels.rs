//! The coupled solve's inner kernels on slices: zeroing by columns, a task's contribution
//! Pₜ·J̃ₜᵀ·J̃ₜ over the columns where J̃ₜ is not zero, and the fixed-row-count forms for tasks of
//! one and three rows.

/// Zeros `m`, `n` entries at a time: a `fill` of a whole n×n matrix is one `memset`, which glibc
/// runs as `rep stosb` from 2 KiB (callgrind counts one instruction per byte, 7.2 k for n = 30);
/// a column is a few vector stores. Below 16 joints the matrix is under 2 KiB: one `fill`.
pub(super) fn fill_columns(m: &mut [f64], n: usize) {
    if n < 16 {
        m.fill(0.0);
        return;
    }
    for col in m.chunks_mut(n) {
        col.fill(0.0);
    }
}

/// out ← out + (Σᵢ columnᵢ(x)·f(i)), the sum over i = 0, 1, … formed first, in order (from 0),
/// then added; in one pass for up to three columns, else through `scratch` (n).
pub(super) fn add_combination(
    out: &mut [f64],
    x: &[f64],
    n: usize,
    cols: &[usize],
    f: impl Fn(usize) -> f64,
    scratch: &mut [f64],
) {
    let col = |i: usize| &x[cols[i] * n..(cols[i] + 1) * n];
    match cols.len() {
        1 => {
            let f0 = f(0);
            for (o, &a0) in out.iter_mut().zip(col(0)) {
                *o += 0.0 + a0 * f0;
            }
        }
        2 => {
            let (f0, f1) = (f(0), f(1));
            for ((o, &a0), &a1) in out.iter_mut().zip(col(0)).zip(col(1)) {
                *o += 0.0 + a0 * f0 + a1 * f1;
            }
        }
        3 => {
            let (f0, f1, f2) = (f(0), f(1), f(2));
            for (((o, &a0), &a1), &a2) in out.iter_mut().zip(col(0)).zip(col(1)).zip(col(2)) {
                *o += 0.0 + a0 * f0 + a1 * f1 + a2 * f2;
            }
        }
        _ => {
            scratch.fill(0.0);
            accumulate(scratch, x, n, cols, f);
            for (o, c) in out.iter_mut().zip(scratch.iter()) {
                *o += c;
            }
        }
    }
}

/// out ← out + Σ_k columnₖ(x)·f(k) over the columns `cols` of `x` (each `n` long), added one
/// column at a time in the order of `cols` (four per pass over `out`, the same sums).
pub(super) fn accumulate(
    out: &mut [f64],
    x: &[f64],
    n: usize,
    cols: &[usize],
    f: impl Fn(usize) -> f64,
) {
    let col = |k: usize| &x[k * n..(k + 1) * n];
    let mut quads = cols.chunks_exact(4);
    for q in &mut quads {
        let (c0, c1, c2, c3) = (col(q[0]), col(q[1]), col(q[2]), col(q[3]));
        let (f0, f1, f2, f3) = (f(q[0]), f(q[1]), f(q[2]), f(q[3]));
        for ((((o, &a0), &a1), &a2), &a3) in out.iter_mut().zip(c0).zip(c1).zip(c2).zip(c3) {
            *o = *o + a0 * f0 + a1 * f1 + a2 * f2 + a3 * f3;
        }
    }
    for &k in quads.remainder() {
        let fk = f(k);
        for (o, &a) in out.iter_mut().zip(col(k)) {
            *o += a * fk;
        }
    }
}

// The inner kernels for a task of M ≤ 3 rows (a Cartesian position task is 3, a joint task 1), M
// a constant: Pₜ·J̃ₜᵀ with its sums kept in registers over the task's columns, and the system's
// columns two at a time. Each entry is summed with the operations and in the order of the
// general path (`accumulate`, `add_combination`), so the bits are the same (`coupled/tests.rs`
// checks them against the code as it was). (In this file rather than a module of their own: a
// new module moves the crate's codegen units, and the peer bench's kinematics measured 0.3 %
// more instructions.)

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
#[inline(never)]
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
#[inline(never)]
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
