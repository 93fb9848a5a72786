//! Small dense kernels of the tick on slices: a finiteness check without a branch per value,
//! and the dot product summed in the order nalgebra's `dot` sums it, so that code moved from
//! nalgebra's views to slices (no stride arithmetic, no shape asserts) gives the same bits.

/// Whether every value is finite: x·0 is ±0 for a finite x and NaN for an infinite or NaN one,
/// so the sum is 0 exactly when all are (one multiplication and one addition per value).
/// Four partial sums, so the additions do not wait on each other (the answer is the same: each
/// sum is ±0 or NaN).
pub(crate) fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0; 4];
    let mut quads = v.chunks_exact(4);
    for q in &mut quads {
        for k in 0..4 {
            acc[k] += q[k] * 0.0;
        }
    }
    let tail = quads.remainder().iter().fold(0.0, |a, &x| a + x * 0.0);
    acc[0] + acc[1] + acc[2] + acc[3] + tail == 0.0
}

/// a·b (equal lengths) summed as nalgebra's `dot`: eight partial sums over the blocks of eight,
/// combined pairwise (0 + 4, 1 + 5, 2 + 6, 3 + 7), then the remaining products in order.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let blocks = a.len() / 8 * 8;
    let mut acc = [0.0; 8];
    for (ca, cb) in a[..blocks].chunks_exact(8).zip(b[..blocks].chunks_exact(8)) {
        for k in 0..8 {
            acc[k] += ca[k] * cb[k];
        }
    }
    // `0.0 + …`: nalgebra's sum starts from zero.
    combine(0.0 + (acc[0] + acc[4]), &acc, &a[blocks..], &b[blocks..])
}

/// The rest of [`dot`] after its first pair of partial sums (`first`): the other pairs in
/// order, then the remaining products in order.
#[inline(always)]
fn combine(first: f64, acc: &[f64; 8], a: &[f64], b: &[f64]) -> f64 {
    let mut res = first;
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    for (x, y) in a.iter().zip(b) {
        res += x * y;
    }
    res
}

/// [`dot`] without its additions of zero: the first partial sums are the products themselves
/// and the combination starts from the first pair, not from 0. Adding ±0 changes a sum only
/// when the sum is itself a zero (0 + (−0) is +0), so the value is `dot`'s up to the sign of a
/// zero result. Two additions shorter on the chain of dependent operations, which is what a
/// Gram–Schmidt step waits on.
#[inline]
pub(crate) fn dot_unsigned_zero(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    if a.len() < 8 {
        let mut pairs = a.iter().zip(b);
        let Some((x, y)) = pairs.next() else {
            return 0.0;
        };
        return pairs.fold(x * y, |s, (x, y)| s + x * y);
    }
    let blocks = a.len() / 8 * 8;
    let mut chunks = a[..blocks].chunks_exact(8).zip(b[..blocks].chunks_exact(8));
    let mut acc = [0.0; 8];
    if let Some((ca, cb)) = chunks.next() {
        for k in 0..8 {
            acc[k] = ca[k] * cb[k];
        }
    }
    for (ca, cb) in chunks {
        for k in 0..8 {
            acc[k] += ca[k] * cb[k];
        }
    }
    combine(acc[0] + acc[4], &acc, &a[blocks..], &b[blocks..])
}

/// `dst ← src` (equal lengths, as `copy_from_slice`), without a call into libc's `memcpy` for
/// the short slices of a tick (up to 16 values: a joint vector, a task's rows, a column of a
/// block): two copies of a fixed size, overlapping in the middle (the same values written
/// twice), so one branch on the length range and no jump table. The values are the same.
#[inline]
pub(crate) fn copy(dst: &mut [f64], src: &[f64]) {
    assert_eq!(dst.len(), src.len(), "kernels::copy: lengths differ");
    match src.len() {
        0 => {}
        1 => dst[0] = src[0],
        2..=3 => ends::<2>(dst, src),
        4..=7 => ends::<4>(dst, src),
        8..=16 => ends::<8>(dst, src),
        _ => dst.copy_from_slice(src),
    }
}

/// The first and the last `K` values of `src` into `dst` (equal lengths, `K ≤ len ≤ 2K`).
#[inline(always)]
fn ends<const K: usize>(dst: &mut [f64], src: &[f64]) {
    let tail = src.len() - K;
    dst[..K].copy_from_slice(&src[..K]);
    dst[tail..][..K].copy_from_slice(&src[tail..][..K]);
}

/// `dst ← src` for a vector kept from tick to tick: [`copy`] when the lengths match (no
/// allocation, no `memcpy` call for short vectors), else `clone_from`.
#[inline]
pub(crate) fn copy_vec(dst: &mut Vec<f64>, src: &[f64]) {
    if dst.len() == src.len() {
        copy(dst, src);
    } else {
        dst.clear();
        dst.extend_from_slice(src);
    }
}

/// Calls `$f::<N>(args…)` with the size `n` as a constant `N` for the joint counts of the
/// bundled robots and their sub-chains (6, 7 and 8), and `N = 0` (the size read at run time)
/// otherwise. A kernel written as `let n = if N > 0 { N } else { n };` then has loops of known
/// length for those sizes: the compiler unrolls and vectorizes them without the remainder and
/// bounds-check code of a run-time length. The arithmetic is the same for every `N`.
macro_rules! by_size {
    ($n:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        match $n {
            8 => $f::<8>($($arg),*),
            7 => $f::<7>($($arg),*),
            6 => $f::<6>($($arg),*),
            _ => $f::<0>($($arg),*),
        }
    };
}
pub(crate) use by_size;

/// Whether the column-major `n × n` `block` is exactly the identity (zeros of either sign).
/// Without a branch per entry: the bits of every entry, less its expected value's, are or-ed
/// together (the sign bit left out off the diagonal), so the loops unroll and vectorize.
#[inline]
pub(crate) fn is_identity(n: usize, block: &[f64]) -> bool {
    by_size!(n, is_identity_n(n, block))
}

fn is_identity_n<const N: usize>(n: usize, block: &[f64]) -> bool {
    const ONE: u64 = 0x3ff0_0000_0000_0000;
    const MAGNITUDE: u64 = !(1 << 63);
    let n = if N > 0 { N } else { n };
    let mut acc = 0;
    for (c, col) in block[..n * n].chunks_exact(n.max(1)).enumerate() {
        for (r, v) in col.iter().enumerate() {
            let (expected, mask) = if r == c { (ONE, !0) } else { (0, MAGNITUDE) };
            acc |= (v.to_bits() ^ expected) & mask;
        }
    }
    acc == 0
}

#[cfg(test)]
mod tests {
    use super::{all_finite, copy, copy_vec, dot, dot_unsigned_zero, is_identity};
    use nalgebra::DVector;

    #[test]
    fn one_non_finite_value_anywhere_is_found() {
        assert!(all_finite(&[]));
        assert!(all_finite(&[0.0, -0.0, 1e308, -1e308, f64::MIN_POSITIVE]));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for at in 0..4 {
                let mut v = [1.0, -2.0, 1e300, 3.0];
                v[at] = bad;
                assert!(!all_finite(&v), "{bad} at {at}");
            }
        }
    }

    #[test]
    fn dot_has_nalgebras_bits() {
        // Values spread over many magnitudes, so that another summation order would round
        // differently.
        for len in 0..40 {
            let a: Vec<f64> = (0..len)
                .map(|i| (i as f64 * 1.37).sin() * 10f64.powi(i % 9 - 4))
                .collect();
            let b: Vec<f64> = (0..len)
                .map(|i| (i as f64 * 0.71).cos() * 10f64.powi(5 - i % 11))
                .collect();
            let expected = DVector::from_column_slice(&a).dot(&DVector::from_column_slice(&b));
            assert_eq!(dot(&a, &b).to_bits(), expected.to_bits(), "length {len}");
        }
    }

    #[test]
    fn copy_and_copy_vec_copy_every_length() {
        for len in 0..40 {
            let src: Vec<f64> = (0..len).map(|i| i as f64 * 0.5 - 3.0).collect();
            let mut dst = vec![f64::NAN; len];
            copy(&mut dst, &src);
            assert_eq!(dst, src, "length {len}");
            for start in [0, len / 2, len + 3] {
                let mut v = vec![7.0; start];
                copy_vec(&mut v, &src);
                assert_eq!(v, src, "length {len} from {start}");
            }
        }
    }

    #[test]
    #[should_panic(expected = "lengths differ")]
    fn copy_rejects_unequal_lengths() {
        copy(&mut [0.0; 3], &[1.0; 4]);
    }

    #[test]
    fn is_identity_is_exact() {
        for n in 1..10 {
            let mut block = vec![0.0; n * n];
            for d in 0..n {
                block[d * n + d] = 1.0;
            }
            assert!(is_identity(n, &block), "n {n}");
            if n > 1 {
                block[1] = -0.0;
                assert!(is_identity(n, &block), "n {n}, a negative zero");
            }
            for (k, bad) in [f64::MIN_POSITIVE / 4.0, 0.5, 1.0, f64::NAN, -1.0]
                .into_iter()
                .enumerate()
            {
                let mut b = block.clone();
                let i = (k * 7 + 1) % (n * n);
                b[i] = if i % (n + 1) == 0 {
                    1.0 - f64::EPSILON
                } else {
                    bad
                };
                assert!(!is_identity(n, &b), "n {n}, entry {i}");
            }
            let mut b = block.clone();
            b[0] = -1.0;
            assert!(!is_identity(n, &b), "n {n}, a diagonal -1");
        }
    }

    #[test]
    fn dot_unsigned_zero_is_dot_up_to_the_sign_of_zero() {
        for len in 0..40 {
            let a: Vec<f64> = (0..len)
                .map(|i| (i as f64 * 1.37).sin() * 10f64.powi(i % 9 - 4))
                .collect();
            let b: Vec<f64> = (0..len)
                .map(|i| (i as f64 * 0.71).cos() * 10f64.powi(5 - i % 11))
                .collect();
            let (d, e) = (dot(&a, &b), dot_unsigned_zero(&a, &b));
            assert!(
                d.to_bits() == e.to_bits() || (d == 0.0 && e == 0.0),
                "length {len}"
            );
            // Negative zeros: the products −0, the sums' signs may differ, not their values.
            let z: Vec<f64> = (0..len)
                .map(|i| if i % 2 == 0 { -0.0 } else { 0.0 })
                .collect();
            assert_eq!(dot(&z, &a), 0.0);
            assert_eq!(dot_unsigned_zero(&z, &a), 0.0);
        }
    }
}
