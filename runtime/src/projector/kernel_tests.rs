//! The projector's kernels against the forms they replaced, bit for bit.

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The fused Gram–Schmidt step gives the bits of the step as it was (separate `dot` and `axpy`),
/// for every size the dispatch uses (6, 7, 8 at compile time, any at run time), any number of
/// kept directions, nearly dependent rows and unit vectors.
#[test]
fn the_fused_gram_schmidt_step_has_the_bits_of_the_old_one() {
    use kernels::{gram_schmidt_step, gram_schmidt_step_separate};
    let mut rng = ChaCha8Rng::seed_from_u64(30);
    for case in 0..3000 {
        let n = rng.random_range(1..=40);
        let r = rng.random_range(0..=n.min(20));
        // Orthonormal-ish directions (as Gram–Schmidt keeps them) or arbitrary ones.
        let mut b: Vec<f64> = (0..(r + 1) * n)
            .map(|_| rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-3..3)))
            .collect();
        let x: Vec<f64> = match case % 3 {
            0 => {
                let mut e = vec![0.0; n];
                e[rng.random_range(0..n)] = 1.0;
                e
            }
            1 if r > 0 => b[..n].iter().map(|v| v * (1.0 + 1e-9)).collect(),
            _ => (0..n).map(|_| rng.random_range(-1.0..1.0)).collect(),
        };
        let eps = if case % 5 == 0 { 1e3 } else { DEFAULT_EPSILON };
        let mut b_ref = b.clone();
        let mut v = vec![0.0; n];
        let mut v_ref = vec![0.0; n];
        // The fused walk (N = 0) at every size, the dispatch at the constant ones.
        let (mut b_const, mut v_const) = (b.clone(), v.clone());
        let kept = gram_schmidt_step::<0>(n, &x, &mut v, None, None, &mut b, r, eps);
        let kept_const = match n {
            8 => gram_schmidt_step::<8>(n, &x, &mut v_const, None, None, &mut b_const, r, eps),
            7 => gram_schmidt_step::<7>(n, &x, &mut v_const, None, None, &mut b_const, r, eps),
            6 => gram_schmidt_step::<6>(n, &x, &mut v_const, None, None, &mut b_const, r, eps),
            _ => gram_schmidt_step::<0>(n, &x, &mut v_const, None, None, &mut b_const, r, eps),
        };
        // The sizes known at compile time sum without the additions of zero
        // (`dot_unsigned_zero`): the same values, up to the sign of a zero.
        assert_eq!(kept, kept_const, "case {case}");
        assert_eq!(b, b_const, "case {case}");
        let kept_ref = gram_schmidt_step_separate::<0>(n, &x, &mut v_ref, &mut b_ref, r, eps);
        assert_eq!(kept, kept_ref, "case {case}");
        let bits = |s: &[f64]| s.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&v), bits(&v_ref), "case {case}: residual");
        assert_eq!(bits(&b), bits(&b_ref), "case {case}: directions");
    }
}

/// The rank-one update two columns per pass gives the bits of the one column per pass.
#[test]
fn the_paired_rank_one_update_has_the_bits_of_the_old_one() {
    use kernels::{subtract_outer, subtract_outer_columns};
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    for case in 0..2000 {
        let n = rng.random_range(1..=40);
        let a = rng.random_range(-2.0..2.0);
        let b: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut block: Vec<f64> = (0..n * n)
            .map(|_| rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-4..4)))
            .collect();
        let mut block_ref = block.clone();
        subtract_outer::<0>(n, a, &b, &mut block);
        subtract_outer_columns::<0>(n, a, &b, &mut block_ref);
        let bits = |s: &[f64]| s.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&block), bits(&block_ref), "case {case} (n {n})");
    }
}

/// The update from a copy gives the bits of the copy, then the update as it was.
#[test]
fn the_rank_one_update_from_a_copy_has_the_bits_of_copy_then_update() {
    use kernels::{subtract_outer_columns, subtract_outer_from};
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    for case in 0..2000 {
        let n = rng.random_range(1..=40);
        let a = rng.random_range(-2.0..2.0);
        let b: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let src: Vec<f64> = (0..n * n)
            .map(|_| rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-4..4)))
            .collect();
        let mut block = vec![f64::NAN; n * n];
        match n {
            8 => subtract_outer_from::<8>(n, a, &b, &src, &mut block),
            7 => subtract_outer_from::<7>(n, a, &b, &src, &mut block),
            6 => subtract_outer_from::<6>(n, a, &b, &src, &mut block),
            _ => subtract_outer_from::<0>(n, a, &b, &src, &mut block),
        }
        let mut block0 = vec![f64::NAN; n * n];
        subtract_outer_from::<0>(n, a, &b, &src, &mut block0);
        assert_eq!(
            block0.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            block.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            "case {case} (n {n})"
        );
        let mut block_ref = src.clone();
        subtract_outer_columns::<0>(n, a, &b, &mut block_ref);
        let bits = |s: &[f64]| s.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&block), bits(&block_ref), "case {case} (n {n})");
    }
}
