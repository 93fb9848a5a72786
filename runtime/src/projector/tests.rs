//! The projector's tests: properties on random stacks with a seeded RNG, at tolerances, and the
//! errors.

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 8;
const TOL: f64 = 1e-10;

fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
}

/// A random symmetric positive definite matrix with a moderate condition number.
fn random_spd(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
    let r = random_matrix(rng, n, n);
    &r * r.transpose() + DMatrix::identity(n, n) * 0.5
}

/// Rows of task `i` of a stacked Jacobian.
fn task_rows(j: &DMatrix<f64>, sizes: &[usize], i: usize) -> DMatrix<f64> {
    let start: usize = sizes[..i].iter().sum();
    j.rows(start, sizes[i]).into_owned()
}

fn project(j: &DMatrix<f64>, sizes: &[usize], a: &DMatrix<f64>) -> Projectors {
    generalized_projector(j, sizes, a, Weighting::Identity, DEFAULT_EPSILON).unwrap()
}

fn assert_small(m: &DMatrix<f64>, tol: f64, what: &str) {
    let e = m.amax();
    assert!(e < tol, "{what}: largest entry {e:e} exceeds {tol:e}");
}

fn identity() -> DMatrix<f64> {
    DMatrix::identity(N, N)
}

#[test]
fn strict_chain_is_ones_below_the_diagonal() {
    let a = strict_chain(3);
    let expected = DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
    assert_eq!(a, expected);
    assert_eq!(strict_chain(0).shape(), (0, 0));
}

#[test]
fn strictly_higher_tasks_are_untouched() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let sizes = [3, 3, 8];
    let j = random_matrix(&mut rng, 14, N);
    let proj = project(&j, &sizes, &strict_chain(3));
    let (j1, j2) = (task_rows(&j, &sizes, 0), task_rows(&j, &sizes, 1));
    assert_small(&(&j1 * proj.block(1)), TOL, "J1 P2");
    assert_small(&(&j1 * proj.block(2)), TOL, "J1 P3");
    assert_small(&(&j2 * proj.block(2)), TOL, "J2 P3");
    assert_small(&(proj.block(0) - identity()), TOL, "P1 = I");
    assert_eq!(proj.ranks, vec![3, 3, 2]);
}

#[test]
fn soft_level_scales_the_higher_task() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let sizes = [3, 8];
    let j = random_matrix(&mut rng, 11, N);
    let j1 = task_rows(&j, &sizes, 0);
    for a in [0.0, 0.3, 0.5, 0.9, 1.0] {
        let prio = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, a, 0.0]);
        let proj = project(&j, &sizes, &prio);
        let err = &j1 * proj.block(1) - &j1 * (1.0 - a);
        assert_small(&err, TOL, &format!("J1 P2 = (1 - {a}) J1"));
    }
}

#[test]
fn trace_is_n_minus_the_kept_priorities() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let sizes = [3, 2, 2];
    let j = random_matrix(&mut rng, 7, N);
    let prio = DMatrix::from_fn(3, 3, |_, _| rng.random_range(0.0..1.0));
    let proj = project(&j, &sizes, &prio);
    // Σm = 7 < n: every row is kept for every task.
    for i in 0..3 {
        let kept: f64 = (0..3).map(|t| prio[(i, t)] * sizes[t] as f64).sum();
        let trace = proj.block(i).trace();
        assert!(
            (trace - (N as f64 - kept)).abs() < TOL,
            "task {i}: trace {trace}, expected {}",
            N as f64 - kept
        );
    }
    assert_eq!(proj.ranks, vec![3, 2, 2]);
}

#[test]
fn trace_is_n_minus_the_kept_priorities_when_over_determined() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let sizes = [6, 8];
    let j = random_matrix(&mut rng, 14, N);
    let prio = DMatrix::from_fn(2, 2, |_, _| rng.random_range(0.0..1.0));
    let proj = project(&j, &sizes, &prio);
    for i in 0..2 {
        // A generic J: the first n rows in (stable) priority order are the kept ones.
        let mut rows: Vec<(f64, usize)> = (0..14)
            .map(|r| {
                let t = usize::from(r >= 6);
                (prio[(i, t)], t)
            })
            .collect();
        rows.sort_by(|x, y| y.0.total_cmp(&x.0));
        let kept: f64 = rows[..N].iter().map(|x| x.0).sum();
        let own = rows[..N].iter().filter(|x| x.1 == i).count();
        let trace = proj.block(i).trace();
        assert!(
            (trace - (N as f64 - kept)).abs() < TOL,
            "task {i}: trace {trace}"
        );
        assert_eq!(proj.ranks[i], own, "task {i}");
    }
}

#[test]
fn own_level_one_removes_the_task() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let sizes = [3, 3];
    let j = random_matrix(&mut rng, 6, N);
    let (j1, j2) = (task_rows(&j, &sizes, 0), task_rows(&j, &sizes, 1));
    // Task 1 disabled, task 2 strictly below task 1 and disabled too.
    let prio = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, 1.0]);
    let proj = project(&j, &sizes, &prio);
    assert_small(&(&j1 * proj.block(0)), TOL, "J1 P1");
    assert_small(&(&j2 * proj.block(1)), TOL, "J2 P2");
    assert_small(&(&j1 * proj.block(1)), TOL, "J1 P2");
    assert!((proj.block(0).trace() - 5.0).abs() < TOL);
    assert!((proj.block(1).trace() - 2.0).abs() < TOL);
}

#[test]
fn nothing_above_gives_the_identity() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let sizes = [3, 3, 8];
    let j = random_matrix(&mut rng, 14, N);
    let proj = project(&j, &sizes, &DMatrix::zeros(3, 3));
    for i in 0..3 {
        assert_small(&(proj.block(i) - identity()), TOL, &format!("P{}", i + 1));
    }
    // Every task keeps all its independent rows, taken in task order.
    assert_eq!(proj.ranks, vec![3, 3, 8]);
}

#[test]
fn rank_deficient_stack_reports_ranks_and_keeps_properties() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let sizes = [3, 3, 8];
    let base = random_matrix(&mut rng, 3, N);
    let mut j = random_matrix(&mut rng, 14, N);
    let (r0, r1, s) = (base.row(0), base.row(1), base.row(2));
    // Task 1: a duplicated row (rank 2).
    j.row_mut(0).copy_from(&r0);
    j.row_mut(1).copy_from(&r0);
    j.row_mut(2).copy_from(&r1);
    // Task 2: a combination of task 1's rows, a new row, a copy of a task-1 row (rank 1).
    j.row_mut(3).copy_from(&(r0 * 0.7 - r1 * 2.0));
    j.row_mut(4).copy_from(&s);
    j.row_mut(5).copy_from(&r1);
    let proj = project(&j, &sizes, &strict_chain(3));
    assert!(proj.p.iter().all(|x| x.is_finite()));
    assert_eq!(proj.ranks, vec![2, 1, 5]);
    let (j1, j2) = (task_rows(&j, &sizes, 0), task_rows(&j, &sizes, 1));
    assert_small(&(&j1 * proj.block(1)), TOL, "J1 P2");
    assert_small(&(&j1 * proj.block(2)), TOL, "J1 P3");
    assert_small(&(&j2 * proj.block(2)), TOL, "J2 P3");
    assert!((proj.block(1).trace() - 6.0).abs() < TOL);
    assert!((proj.block(2).trace() - 5.0).abs() < TOL);
    // Still a projector.
    let p3 = proj.block(2);
    assert_small(&(p3 * p3 - p3), TOL, "P3 idempotent");
}

#[test]
fn over_determined_stack_leaves_the_null_space_of_the_higher_task() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let sizes = [6, 6];
    let j = random_matrix(&mut rng, 12, N);
    let proj = project(&j, &sizes, &strict_chain(2));
    assert_eq!(proj.ranks, vec![6, 2]);
    let j1 = task_rows(&j, &sizes, 0);
    assert_small(&(&j1 * proj.block(1)), TOL, "J1 P2");
    for _ in 0..5 {
        let z = random_matrix(&mut rng, N, 1) * 10.0;
        let moved = proj.block(1) * &z;
        assert_small(&(&j1 * moved), 1e-9, "J1 (P2 z)");
    }
    assert!((proj.block(1).trace() - 2.0).abs() < TOL);
}

/// Swaps tasks 0 and 1 of a stack (Jacobian blocks, sizes and the priority matrix).
fn swap_first_two(
    j: &DMatrix<f64>,
    sizes: &[usize],
    prio: &DMatrix<f64>,
) -> (DMatrix<f64>, Vec<usize>, DMatrix<f64>) {
    let perm = [1, 0, 2];
    let blocks: Vec<DMatrix<f64>> = perm.iter().map(|&t| task_rows(j, sizes, t)).collect();
    let new_sizes: Vec<usize> = perm.iter().map(|&t| sizes[t]).collect();
    let rows: usize = sizes.iter().sum();
    let mut new_j = DMatrix::zeros(rows, j.ncols());
    let mut start = 0;
    for b in &blocks {
        new_j.rows_mut(start, b.nrows()).copy_from(b);
        start += b.nrows();
    }
    let new_prio = DMatrix::from_fn(3, 3, |r, c| prio[(perm[r], perm[c])]);
    (new_j, new_sizes, new_prio)
}

#[test]
fn ties_do_not_change_the_result() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let sizes = [2, 3, 2];
    let j = random_matrix(&mut rng, 7, N);
    for level in [1.0, 0.4] {
        let prio =
            DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, level, level, 0.0]);
        let (j_swapped, sizes_swapped, prio_swapped) = swap_first_two(&j, &sizes, &prio);
        let a = project(&j, &sizes, &prio);
        let b = project(&j_swapped, &sizes_swapped, &prio_swapped);
        assert_small(
            &(a.block(2) - b.block(2)),
            TOL,
            &format!("P3 at level {level}"),
        );
        assert_eq!(a.ranks[2], b.ranks[2]);
    }
}

#[test]
fn agrees_with_the_pseudo_inverse_formula() {
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let sizes = [3, 8];
    let j = random_matrix(&mut rng, 11, N);
    let j1 = task_rows(&j, &sizes, 0);
    let proj = project(&j, &sizes, &strict_chain(2));
    let pinv = j1.clone().pseudo_inverse(1e-12).unwrap();
    let classic = identity() - pinv * &j1;
    assert_small(&(proj.block(1) - classic), TOL, "P2 vs I - J1+ J1");
}

#[test]
fn weighted_projector_is_the_dynamically_consistent_one() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let sizes = [3, 8];
    let j = random_matrix(&mut rng, 11, N);
    let j1 = task_rows(&j, &sizes, 0);
    let m = random_spd(&mut rng, N);
    let w = m.clone().try_inverse().unwrap();
    let w = (&w + w.transpose()) * 0.5;
    let proj = generalized_projector(
        &j,
        &sizes,
        &strict_chain(2),
        Weighting::Matrix(&w),
        DEFAULT_EPSILON,
    )
    .unwrap();
    let p2 = proj.block(1);
    let inner = (&j1 * &w * j1.transpose()).try_inverse().unwrap();
    let expected = identity() - &w * j1.transpose() * inner * &j1;
    assert_small(
        &(p2 - &expected),
        1e-9,
        "P2 vs I - W J1^T (J1 W J1^T)^-1 J1",
    );
    assert_small(&(&j1 * p2), 1e-9, "J1 P2");
    // P2·W is symmetric (W-orthogonal projector); the unweighted one would not be.
    let pw = p2 * &w;
    assert_small(&(&pw - pw.transpose()), 1e-9, "P2 W symmetric");
    let unweighted = project(&j, &sizes, &strict_chain(2));
    assert!((unweighted.block(1) - p2).amax() > 1e-3);
}

#[test]
fn weighted_strict_and_soft_properties_hold() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let sizes = [3, 3, 8];
    let j = random_matrix(&mut rng, 14, N);
    let m = random_spd(&mut rng, N);
    let w = m.try_inverse().unwrap();
    let w = (&w + w.transpose()) * 0.5;
    let (j1, j2) = (task_rows(&j, &sizes, 0), task_rows(&j, &sizes, 1));
    let weighted = |prio: &DMatrix<f64>| {
        generalized_projector(&j, &sizes, prio, Weighting::Matrix(&w), DEFAULT_EPSILON).unwrap()
    };
    let proj = weighted(&strict_chain(3));
    assert_small(&(&j1 * proj.block(1)), 1e-9, "J1 P2");
    assert_small(&(&j1 * proj.block(2)), 1e-9, "J1 P3");
    assert_small(&(&j2 * proj.block(2)), 1e-9, "J2 P3");
    assert_small(&(proj.block(0) - identity()), TOL, "P1 = I");
    assert_eq!(proj.ranks, vec![3, 3, 2]);
    let mut soft = strict_chain(3);
    soft[(1, 0)] = 0.3;
    let proj = weighted(&soft);
    assert_small(&(&j1 * proj.block(1) - &j1 * 0.7), 1e-9, "J1 P2 = 0.7 J1");
    assert!((proj.block(1).trace() - (N as f64 - 0.9)).abs() < 1e-9);
}

#[test]
fn identity_matrix_weighting_matches_identity() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let sizes = [3, 3, 8];
    let j = random_matrix(&mut rng, 14, N);
    let prio = DMatrix::from_fn(3, 3, |_, _| rng.random_range(0.0..1.0));
    let eye = identity();
    let a = project(&j, &sizes, &prio);
    let b =
        generalized_projector(&j, &sizes, &prio, Weighting::Matrix(&eye), DEFAULT_EPSILON).unwrap();
    assert_small(&(&a.p - &b.p), 1e-12, "Matrix(I) vs Identity");
    assert_eq!(a.ranks, b.ranks);
}

fn setup() -> (DMatrix<f64>, [usize; 2], DMatrix<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    (random_matrix(&mut rng, 11, N), [3, 8], strict_chain(2))
}

fn err(j: &DMatrix<f64>, sizes: &[usize], a: &DMatrix<f64>, w: Weighting<'_>) -> ProjectorError {
    generalized_projector(j, sizes, a, w, DEFAULT_EPSILON).unwrap_err()
}

#[test]
fn priority_entries_outside_the_unit_interval_are_errors() {
    let (j, sizes, _) = setup();
    for bad in [1.5, -0.1, f64::NAN, f64::INFINITY] {
        let mut a = strict_chain(2);
        a[(1, 0)] = bad;
        match err(&j, &sizes, &a, Weighting::Identity) {
            ProjectorError::PriorityEntry { row: 1, col: 0, .. } => {}
            e => panic!("{bad}: unexpected {e:?}"),
        }
    }
}

#[test]
fn non_finite_jacobian_is_an_error() {
    let (mut j, sizes, a) = setup();
    j[(4, 2)] = f64::NAN;
    match err(&j, &sizes, &a, Weighting::Identity) {
        ProjectorError::NonFiniteJacobian { row: 4, col: 2, .. } => {}
        e => panic!("unexpected {e:?}"),
    }
    j[(4, 2)] = f64::NEG_INFINITY;
    assert!(matches!(
        err(&j, &sizes, &a, Weighting::Identity),
        ProjectorError::NonFiniteJacobian { row: 4, col: 2, .. }
    ));
}

#[test]
fn wrong_sizes_are_errors() {
    let (j, sizes, a) = setup();
    assert!(matches!(
        err(&j, &[3, 7], &a, Weighting::Identity),
        ProjectorError::JacobianShape {
            expected_rows: 10,
            rows: 11,
            ..
        }
    ));
    assert!(matches!(
        err(&j, &sizes, &strict_chain(3), Weighting::Identity),
        ProjectorError::PriorityShape {
            expected: 2,
            rows: 3,
            cols: 3
        }
    ));
    assert!(matches!(
        err(&j, &sizes, &DMatrix::zeros(2, 3), Weighting::Identity),
        ProjectorError::PriorityShape { .. }
    ));
    let w = DMatrix::identity(7, 7);
    assert!(matches!(
        err(&j, &sizes, &a, Weighting::Matrix(&w)),
        ProjectorError::WeightingShape {
            expected: 8,
            rows: 7,
            cols: 7
        }
    ));
    let mut ws = ProjectorWorkspace::new(N, &sizes);
    let mut out = DMatrix::zeros(N, 2 * N);
    let mut ranks = [0; 2];
    let wrong_j = DMatrix::zeros(11, 7);
    assert!(matches!(
        ws.compute(
            &wrong_j,
            &a,
            Weighting::Identity,
            DEFAULT_EPSILON,
            &mut out,
            &mut ranks
        ),
        Err(ProjectorError::JacobianShape {
            expected_cols: 8,
            cols: 7,
            ..
        })
    ));
    let mut small_out = DMatrix::zeros(N, N);
    assert!(matches!(
        ws.compute(
            &j,
            &a,
            Weighting::Identity,
            DEFAULT_EPSILON,
            &mut small_out,
            &mut ranks
        ),
        Err(ProjectorError::OutputShape {
            expected_cols: 16,
            cols: 8,
            ..
        })
    ));
    let mut few_ranks = [0; 1];
    assert!(matches!(
        ws.compute(
            &j,
            &a,
            Weighting::Identity,
            DEFAULT_EPSILON,
            &mut out,
            &mut few_ranks
        ),
        Err(ProjectorError::RanksLength {
            expected: 2,
            len: 1
        })
    ));
}

#[test]
fn invalid_epsilon_is_an_error() {
    let (j, sizes, a) = setup();
    for eps in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            generalized_projector(&j, &sizes, &a, Weighting::Identity, eps),
            Err(ProjectorError::InvalidEpsilon { .. })
        ));
    }
}

#[test]
fn weighting_that_is_not_spd_is_an_error() {
    let (j, sizes, a) = setup();
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    // Indefinite: one negative eigenvalue.
    let mut indefinite = identity();
    indefinite[(5, 5)] = -1.0;
    assert!(matches!(
        err(&j, &sizes, &a, Weighting::Matrix(&indefinite)),
        ProjectorError::WeightingNotPositiveDefinite { pivot: 5 }
    ));
    // Singular: exactly, and to rounding (positive semidefinite, rank 7).
    let mut exact = identity();
    exact[(7, 7)] = 0.0;
    assert!(matches!(
        err(&j, &sizes, &a, Weighting::Matrix(&exact)),
        ProjectorError::WeightingNotPositiveDefinite { pivot: 7 }
    ));
    let r = random_matrix(&mut rng, N, 7);
    let singular = &r * r.transpose();
    assert!(matches!(
        err(&j, &sizes, &a, Weighting::Matrix(&singular)),
        ProjectorError::WeightingNotPositiveDefinite { .. }
    ));
    assert!(matches!(
        err(&j, &sizes, &a, Weighting::Matrix(&DMatrix::zeros(N, N))),
        ProjectorError::WeightingNotPositiveDefinite { pivot: 0 }
    ));
    // Not symmetric.
    let mut asym = random_spd(&mut rng, N);
    asym[(1, 4)] += 0.5;
    assert!(matches!(
        err(&j, &sizes, &a, Weighting::Matrix(&asym)),
        ProjectorError::WeightingNotSymmetric { row: 1, col: 4 }
    ));
    // Not finite.
    let mut nan = identity();
    nan[(2, 3)] = f64::NAN;
    assert!(matches!(
        err(&j, &sizes, &a, Weighting::Matrix(&nan)),
        ProjectorError::NonFiniteWeighting { row: 2, col: 3, .. }
    ));
}

#[test]
fn errors_leave_the_outputs_unchanged() {
    let (j, sizes, a) = setup();
    let mut ws = ProjectorWorkspace::new(N, &sizes);
    let mut out = DMatrix::from_element(N, 2 * N, 7.0);
    let mut ranks = [9; 2];
    let mut indefinite = identity();
    indefinite[(0, 0)] = -1.0;
    let result = ws.compute(
        &j,
        &a,
        Weighting::Matrix(&indefinite),
        DEFAULT_EPSILON,
        &mut out,
        &mut ranks,
    );
    assert!(result.is_err());
    assert!(out.iter().all(|&x| x == 7.0));
    assert_eq!(ranks, [9, 9]);
}

#[test]
fn compute_agrees_with_the_wrapper() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let sizes = [3, 3, 8];
    let j = random_matrix(&mut rng, 14, N);
    let prio = DMatrix::from_fn(3, 3, |_, _| rng.random_range(0.0..1.0));
    let w = random_spd(&mut rng, N);
    let mut ws = ProjectorWorkspace::new(N, &sizes);
    assert_eq!(ws.n(), N);
    assert_eq!(ws.task_sizes(), &sizes);
    let mut out = DMatrix::zeros(N, 3 * N);
    let mut ranks = [0; 3];
    for weighting in [Weighting::Identity, Weighting::Matrix(&w)] {
        ws.compute(&j, &prio, weighting, DEFAULT_EPSILON, &mut out, &mut ranks)
            .unwrap();
        let wrapped = generalized_projector(&j, &sizes, &prio, weighting, DEFAULT_EPSILON).unwrap();
        assert_eq!(out, wrapped.p);
        assert_eq!(ranks.to_vec(), wrapped.ranks);
        assert_eq!(wrapped.n_tasks(), 3);
        for i in 0..3 {
            assert_eq!(wrapped.get_block(i), Some(wrapped.block(i)));
            assert_eq!(wrapped.block(i), out.columns(i * N, N));
        }
        assert!(wrapped.get_block(3).is_none());
    }
}

#[test]
fn repeated_compute_has_no_stale_state() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let sizes = [3, 3, 8];
    let j_a = random_matrix(&mut rng, 14, N);
    let mut j_b = random_matrix(&mut rng, 14, N);
    // The second stack is rank deficient: fewer kept directions than the first.
    let dup = j_b.row(0).into_owned();
    j_b.row_mut(3).copy_from(&dup);
    let prio_a = DMatrix::from_fn(3, 3, |_, _| rng.random_range(0.0..1.0));
    let prio_b = strict_chain(3);
    let w = random_spd(&mut rng, N);

    let fresh = |j: &DMatrix<f64>, prio: &DMatrix<f64>, weighting: Weighting<'_>| {
        generalized_projector(j, &sizes, prio, weighting, DEFAULT_EPSILON).unwrap()
    };
    let mut ws = ProjectorWorkspace::new(N, &sizes);
    let mut out = DMatrix::zeros(N, 3 * N);
    let mut ranks = [0; 3];
    let cases = [
        (&j_a, &prio_a, Weighting::Matrix(&w)),
        (&j_b, &prio_b, Weighting::Identity),
        (&j_a, &prio_a, Weighting::Identity),
        (&j_b, &prio_b, Weighting::Matrix(&w)),
        (&j_a, &prio_a, Weighting::Matrix(&w)),
    ];
    for (j, prio, weighting) in cases {
        ws.compute(j, prio, weighting, DEFAULT_EPSILON, &mut out, &mut ranks)
            .unwrap();
        let expected = fresh(j, prio, weighting);
        assert_eq!(out, expected.p);
        assert_eq!(ranks.to_vec(), expected.ranks);
    }
    assert_eq!(
        fresh(&j_b, &prio_b, Weighting::Identity).ranks,
        vec![3, 2, 3]
    );
    assert_eq!(
        fresh(&j_a, &prio_b, Weighting::Identity).ranks,
        vec![3, 3, 2]
    );
}

#[test]
fn empty_and_zero_size_tasks_are_handled() {
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let j = random_matrix(&mut rng, 3, N);
    let proj = project(&j, &[0, 3, 0], &strict_chain(3));
    assert_eq!(proj.ranks, vec![0, 3, 0]);
    assert_small(&(proj.block(0) - identity()), TOL, "P1");
    assert_small(&(proj.block(1) - identity()), TOL, "P2");
    assert_small(&(&j * proj.block(2)), TOL, "J2 P3");
    let none = project(&DMatrix::zeros(0, N), &[], &DMatrix::zeros(0, 0));
    assert_eq!(none.p.shape(), (N, 0));
}

/// Alg. 1–2 as written, for the identity weighting: every row expanded, all rows sorted, no
/// shortcut. The workspace takes the weight-1 rows task by task and reuses P_{i−1} when task i
/// takes the same rows; it must give the same projectors and ranks.
fn reference_projector(j: &DMatrix<f64>, sizes: &[usize], a: &DMatrix<f64>) -> Projectors {
    let n = j.ncols();
    let row_task: Vec<usize> = sizes
        .iter()
        .enumerate()
        .flat_map(|(t, &m)| std::iter::repeat_n(t, m))
        .collect();
    let mut p = DMatrix::zeros(n, sizes.len() * n);
    let mut ranks = vec![0; sizes.len()];
    for i in 0..sizes.len() {
        let w: Vec<f64> = row_task.iter().map(|&t| a[(i, t)]).collect();
        let mut order: Vec<usize> = (0..row_task.len()).collect();
        order.sort_by(|x, y| w[*y].total_cmp(&w[*x]));
        let mut kept: Vec<(DVector<f64>, f64)> = Vec::new();
        for row in order {
            let own = row_task[row] == i;
            if kept.len() == n || (w[row] == 0.0 && !own) {
                continue;
            }
            let mut v = j.row(row).transpose();
            for _ in 0..2 {
                for (b, _) in &kept {
                    v -= b * b.dot(&v);
                }
            }
            let norm = v.norm();
            if norm > DEFAULT_EPSILON {
                kept.push((v / norm, w[row]));
                ranks[i] += usize::from(own);
            }
        }
        let mut block = DMatrix::identity(n, n);
        for (b, a) in &kept {
            block -= b * b.transpose() * *a;
        }
        p.columns_mut(i * n, n).copy_from(&block);
    }
    Projectors { p, ranks }
}

#[test]
fn compute_prepared_needs_a_matrix_set_first() {
    let mut ws = ProjectorWorkspace::new(3, &[1, 1]);
    let j = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let mut p = DMatrix::zeros(3, 6);
    let mut ranks = [0; 2];
    let err = ws.compute_prepared(&j, Weighting::Identity, DEFAULT_EPSILON, &mut p, &mut ranks);
    assert!(
        matches!(err, Err(ProjectorError::PriorityShape { .. })),
        "{err:?}"
    );
    let bad = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 1.5, 0.0]);
    assert!(matches!(
        ws.set_priority(&bad),
        Err(ProjectorError::PriorityEntry { row: 1, col: 0, .. })
    ));
    ws.set_priority(&strict_chain(2)).unwrap();
    ws.compute_prepared(&j, Weighting::Identity, DEFAULT_EPSILON, &mut p, &mut ranks)
        .unwrap();
    assert_eq!(ranks, [1, 1]);
}

#[test]
fn long_mostly_strict_hierarchies_match_the_algorithm_as_written() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    for case in 0..40 {
        let n = 2 + case % 5;
        let n_t = 5 + rng.random_range(0..40);
        let sizes: Vec<usize> = (0..n_t).map(|_| rng.random_range(0..3)).collect();
        let total: usize = sizes.iter().sum();
        let mut j = random_matrix(&mut rng, total, n);
        if total > 1 && case % 3 == 0 {
            // A repeated row: a dependent direction.
            let first = j.row(0).into_owned();
            j.row_mut(total - 1).copy_from(&first);
        }
        // A strict chain (or, every other case, each task below its neighbour only), with
        // some soft entries, levels and reversed pairs mixed in.
        let mut a = if case % 2 == 0 {
            strict_chain(n_t)
        } else {
            DMatrix::from_fn(n_t, n_t, |r, c| if c + 1 == r { 1.0 } else { 0.0 })
        };
        // Half of them among the first tasks, where a row's directions come from.
        for k in 0..rng.random_range(0..12) {
            let r = rng.random_range(0..n_t);
            let c = rng.random_range(0..if k % 2 == 0 { n_t } else { n_t.min(8) });
            a[(r, c)] = [0.0, 0.5, 1.0][rng.random_range(0..3)];
        }
        let got = project(&j, &sizes, &a);
        let want = reference_projector(&j, &sizes, &a);
        assert_eq!(got.ranks, want.ranks, "case {case}");
        assert_small(&(&got.p - &want.p), 1e-12, &format!("case {case}"));
        // The controller's path: the rows ordered once, then computed.
        let mut ws = ProjectorWorkspace::new(n, &sizes);
        let mut p = DMatrix::zeros(n, n_t * n);
        let mut ranks = vec![0; n_t];
        ws.set_priority(&a).unwrap();
        ws.compute_prepared(&j, Weighting::Identity, DEFAULT_EPSILON, &mut p, &mut ranks)
            .unwrap();
        assert_eq!(ranks, want.ranks, "case {case}, prepared");
        assert_small(&(&p - &want.p), 1e-12, &format!("case {case}, prepared"));
    }
}

/// The same on many joints with tasks of few rows, where the directions do not run out: each
/// task's walk reuses the directions of the tasks it shares with the last walk, and its block
/// starts from the last block when the weights agree (a chain), or from I when they do not (soft
/// entries, a task's own rows weighted, neighbour lines).
#[test]
fn few_row_tasks_on_many_joints_match_the_algorithm_as_written() {
    let mut rng = ChaCha8Rng::seed_from_u64(30);
    for case in 0..30 {
        let n = [12, 20, 30][case % 3];
        let n_t = 3 + rng.random_range(0..12);
        let sizes: Vec<usize> = (0..n_t).map(|_| rng.random_range(0..3)).collect();
        let total: usize = sizes.iter().sum();
        let j = random_matrix(&mut rng, total, n);
        let mut a = if case % 4 == 3 {
            DMatrix::from_fn(n_t, n_t, |r, c| if c + 1 == r { 1.0 } else { 0.0 })
        } else {
            strict_chain(n_t)
        };
        if case % 2 == 1 {
            for _ in 0..rng.random_range(1..6) {
                let (r, c) = (rng.random_range(0..n_t), rng.random_range(0..n_t));
                a[(r, c)] = [0.0, 0.5, 1.0][rng.random_range(0..3)];
            }
        }
        let want = reference_projector(&j, &sizes, &a);
        let mut ws = ProjectorWorkspace::new(n, &sizes);
        let mut p = DMatrix::zeros(n, n_t * n);
        let mut ranks = vec![0; n_t];
        ws.set_priority(&a).unwrap();
        // Twice: the second tick must not see the first's walks.
        for tick in 0..2 {
            ws.compute_prepared(&j, Weighting::Identity, DEFAULT_EPSILON, &mut p, &mut ranks)
                .unwrap();
            assert_eq!(ranks, want.ranks, "case {case}, tick {tick}");
            assert_small(&(&p - &want.p), 1e-12, &format!("case {case}, tick {tick}"));
        }
    }
}

#[test]
fn a_last_task_on_every_joint_has_the_rank_and_projector_of_the_full_walk() {
    // The walk skips the own rows of a task whose rows are the n unit vectors (a joint task on
    // every joint), last in its list with weight 0: its rank is n − r. The same rows permuted
    // are walked row by row; both must give the same ranks and the same projectors, for
    // higher tasks of full and deficient rank and for 2–3 levels.
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let unit = identity();
    let mut permuted = DMatrix::zeros(N, N);
    for k in 0..N {
        permuted[(k, (k + 3) % N)] = 1.0;
    }
    for case in 0..40 {
        let m0 = 1 + case % 7;
        let mut top = random_matrix(&mut rng, m0, N);
        if case % 3 == 0 && m0 > 1 {
            // A dependent row: the top task has rank m0 − 1.
            let r0 = top.row(0).into_owned();
            top.row_mut(m0 - 1).copy_from(&(r0 * 2.0));
        }
        let levels = 2 + case % 2;
        let mut sizes = vec![m0];
        let mut rows = vec![top];
        if levels == 3 {
            sizes.push(2);
            rows.push(random_matrix(&mut rng, 2, N));
        }
        sizes.push(N);
        let stack = |last: &DMatrix<f64>| {
            let total: usize = sizes.iter().sum();
            let mut j = DMatrix::zeros(total, N);
            let mut at = 0;
            for r in rows.iter().chain(std::iter::once(last)) {
                j.rows_mut(at, r.nrows()).copy_from(r);
                at += r.nrows();
            }
            j
        };
        let a = strict_chain(levels);
        let skipped = project(&stack(&unit), &sizes, &a);
        let walked = project(&stack(&permuted), &sizes, &a);
        assert_eq!(skipped.ranks, walked.ranks, "case {case}");
        let last = levels - 1;
        let above: usize = walked.ranks[..last].iter().sum();
        assert_eq!(skipped.ranks[last], N - above, "case {case}");
        assert_eq!(
            skipped.p, walked.p,
            "case {case}: the projectors bit for bit"
        );
    }
}
