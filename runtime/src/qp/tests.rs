//! Tests of the QP: exact shortcuts, clarabel agreement, failure paths.

use super::*;

/// One task, two variables: minimize ½·2|x − t|² → x = t when unconstrained.
fn qp(target: [f64; 2]) -> Qp {
    let mut qp = Qp::new(2, 1, 2, 0.0);
    qp.h_blocks[0] = DMatrix::identity(2, 2) * 2.0;
    qp.f = vec![-2.0 * target[0], -2.0 * target[1]];
    qp.c = DMatrix::identity(2, 2);
    qp.lo = vec![-1.0, -1.0];
    qp.hi = vec![1.0, 1.0];
    qp
}

#[test]
fn inactive_constraints_take_the_exact_shortcut() {
    let mut q = qp([0.3, -0.4]);
    assert_eq!(q.solve(), QpStatus::Unconstrained);
    assert!((q.x[0] - 0.3).abs() < 1e-15 && (q.x[1] + 0.4).abs() < 1e-15);
    assert_eq!(q.solver_calls(), 0);
}

#[test]
fn active_constraints_are_solved_by_clarabel_and_hold() {
    let mut q = qp([2.0, 0.5]);
    q.set_warm_active_set(false);
    assert!(matches!(q.solve(), QpStatus::Solved { .. }));
    assert!((q.x[0] - 1.0).abs() < 1e-6, "{:?}", q.x);
    assert!((q.x[1] - 0.5).abs() < 1e-6, "{:?}", q.x);
    // The solver is reused: a second, different problem updates the same structure.
    q.f = vec![-2.0 * 0.2, -2.0 * -3.0];
    assert!(matches!(q.solve(), QpStatus::Solved { .. }));
    assert!(
        (q.x[0] - 0.2).abs() < 1e-6 && (q.x[1] + 1.0).abs() < 1e-6,
        "{:?}",
        q.x
    );
    assert_eq!(q.solver_calls(), 2);
}

#[test]
fn coupled_constraint_matches_the_analytic_optimum() {
    // min |x − (1, 1)|² s.t. x₀ + x₁ ≤ 1 → x = (0.5, 0.5).
    let mut q = Qp::new(2, 1, 1, 0.0);
    q.h_blocks[0] = DMatrix::identity(2, 2) * 2.0;
    q.f = vec![-2.0, -2.0];
    q.c = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    q.lo = vec![f64::NEG_INFINITY];
    q.hi = vec![1.0];
    assert_eq!(q.solve(), QpStatus::ActiveSet { iterations: 1 });
    assert!(
        (q.x[0] - 0.5).abs() < 1e-12 && (q.x[1] - 0.5).abs() < 1e-12,
        "{:?}",
        q.x
    );
    // Next tick, same active row: found at once.
    q.f = vec![-2.0, -2.2];
    assert_eq!(q.solve(), QpStatus::ActiveSet { iterations: 0 });
    assert!(
        (q.x[0] - 0.45).abs() < 1e-12 && (q.x[1] - 0.55).abs() < 1e-12,
        "{:?}",
        q.x
    );
    // clarabel agrees.
    q.set_warm_active_set(false);
    assert!(matches!(q.solve(), QpStatus::Solved { .. }));
    assert!(
        (q.x[0] - 0.45).abs() < 1e-6 && (q.x[1] - 0.55).abs() < 1e-6,
        "{:?}",
        q.x
    );
}

#[test]
fn infeasible_problem_fails_safely_with_zero_command() {
    let mut q = qp([0.0, 0.0]);
    q.lo = vec![2.0, -1.0];
    q.hi = vec![1.0, 1.0];
    let status = q.solve();
    assert!(matches!(status, QpStatus::Failed { .. }), "{status:?}");
    assert_eq!(q.x, vec![0.0, 0.0]);
}

#[test]
fn nan_data_never_leaves_the_qp() {
    let mut q = qp([f64::NAN, 0.0]);
    let status = q.solve();
    assert_eq!(
        status,
        QpStatus::Failed {
            status: FailureKind::Numerical
        }
    );
    assert!(q.x.iter().all(|v| *v == 0.0));
}

/// The active-set answer is clarabel's answer, on random problems of the controller's shape
/// (3 tasks × 8 joints, 11 two-sided rows), over a sequence of drifting ticks.
#[test]
fn active_set_optimum_matches_clarabel_on_random_problems() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let (n, nt, rows) = (8, 3, 11);
    let mut warm = Qp::new(n, nt, rows, 1e-6);
    let mut cold = Qp::new(n, nt, rows, 1e-6);
    cold.set_warm_active_set(false);
    let mut by_active_set = 0;
    for _ in 0..300 {
        for t in 0..nt {
            let j = DMatrix::from_fn(4, n, |_, _| rng.random_range(-1.0..1.0));
            let h = j.transpose() * &j * 2.0;
            warm.h_blocks[t].copy_from(&h);
            cold.h_blocks[t].copy_from(&h);
        }
        for v in 0..n * nt {
            let f = rng.random_range(-3.0..3.0);
            warm.f[v] = f;
            cold.f[v] = f;
        }
        let c = DMatrix::from_fn(rows, n * nt, |_, _| rng.random_range(-1.0..1.0));
        warm.c.copy_from(&c);
        cold.c.copy_from(&c);
        for r in 0..rows {
            let (lo, hi) = (-rng.random_range(0.1..2.0), rng.random_range(0.1..2.0));
            warm.lo[r] = lo;
            warm.hi[r] = hi;
            cold.lo[r] = lo;
            cold.hi[r] = hi;
        }
        let a = warm.solve();
        let b = cold.solve();
        if let QpStatus::ActiveSet { .. } = a {
            by_active_set += 1;
        }
        assert!(
            matches!(b, QpStatus::Solved { .. } | QpStatus::Unconstrained),
            "{b:?}"
        );
        let cost = |q: &Qp| {
            let mut s = 0.0;
            for t in 0..nt {
                let x = nalgebra::DVector::from_column_slice(&q.x[t * n..(t + 1) * n]);
                s += 0.5 * (x.transpose() * &q.h_blocks[t] * &x)[0];
            }
            s + q.f.iter().zip(&q.x).map(|(f, x)| f * x).sum::<f64>()
        };
        for r in 0..rows {
            assert!(
                // clarabel's own feasibility is ~1e-7; the active set's is FEASIBILITY_TOL.
                warm.cx[r] >= warm.lo[r] - 1e-6 && warm.cx[r] <= warm.hi[r] + 1e-6,
                "{a:?}: row {r}: {} outside [{}, {}]",
                warm.cx[r],
                warm.lo[r],
                warm.hi[r]
            );
        }
        // Same optimum: the costs agree (the minimizer may not be unique when ρ is tiny and
        // a block is rank deficient, the cost is).
        let (ca, cb) = (cost(&warm), cost(&cold));
        assert!(
            (ca - cb).abs() <= 1e-5 * (1.0 + cb.abs()),
            "{a:?} cost {ca} vs clarabel {cb}"
        );
    }
    assert!(
        by_active_set > 100,
        "the active-set step should solve most: {by_active_set}/300"
    );
}

/// Two variables, one task, five rows through the optimum x*, all active there with
/// positive multipliers: three random, one a scaled copy of row 0 (a negative scale makes it
/// a lower bound), one a combination of rows 1 and 2. clarabel's duals name all five (an
/// interior point splits a multiplier among dependent rows), so the next tick's equality
/// solve starts from five rows on two variables. It used to index past its buffers (when
/// rounding let the singular Cholesky through) or hand every such tick to clarabel.
#[test]
fn more_active_rows_than_variables_do_not_break_the_equality_solve() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(10);
    let m = 5;
    let mut by_active_set = 0;
    for _ in 0..200 {
        let x_star = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let mut q = Qp::new(2, 1, m, 1e-6);
        let j = DMatrix::from_fn(2, 2, |_, _| rng.random_range(-1.0..1.0));
        q.h_blocks[0] = j.transpose() * j * 2.0 + DMatrix::identity(2, 2) * 0.1;
        let mut c = DMatrix::from_fn(m, 2, |_, _| rng.random_range(-1.0..1.0));
        let scale = [-1.7, -0.3, 0.6, 1.1, 2.9][rng.random_range(0..5)];
        let (a, b) = (rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
        for k in 0..2 {
            c[(3, k)] = scale * c[(0, k)];
            c[(4, k)] = a * c[(1, k)] + b * c[(2, k)];
        }
        q.c.copy_from(&c);
        // Stationarity at x*: H·x* + f + Σ λᵣ·cᵣ = 0 with λᵣ > 0 on an upper bound and
        // λᵣ < 0 on a lower bound.
        let hx = (&q.h_blocks[0] + DMatrix::identity(2, 2) * 1e-6)
            * nalgebra::DVector::from_column_slice(&x_star);
        for k in 0..2 {
            q.f[k] = -hx[k];
        }
        for r in 0..m {
            let v = c[(r, 0)] * x_star[0] + c[(r, 1)] * x_star[1];
            let upper = r != 3 || scale > 0.0;
            let lambda = rng.random_range(0.1..1.0) * if upper { 1.0 } else { -1.0 };
            (q.lo[r], q.hi[r]) = if upper {
                (f64::NEG_INFINITY, v)
            } else {
                (v, f64::INFINITY)
            };
            for k in 0..2 {
                q.f[k] -= lambda * c[(r, k)];
            }
        }
        q.set_warm_active_set(false);
        let first = q.solve();
        assert!(matches!(first, QpStatus::Solved { .. }), "{first:?}");
        q.set_warm_active_set(true);
        let status = q.solve();
        if let QpStatus::ActiveSet { .. } = status {
            by_active_set += 1;
        }
        assert!(
            matches!(status, QpStatus::ActiveSet { .. } | QpStatus::Solved { .. }),
            "{status:?}"
        );
        let err = (q.x[0] - x_star[0]).abs().max((q.x[1] - x_star[1]).abs());
        assert!(err < 1e-7, "{status:?}: {:?} vs {x_star:?}", q.x);
    }
    // Dependent rows are set aside, not sent to clarabel.
    assert_eq!(by_active_set, 200);
}

#[test]
fn cholesky_solves_a_spd_system() {
    let a = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
    let mut l = a.clone();
    assert!(cholesky_in_place(&mut l, 3));
    let mut x = [1.0, 2.0, 3.0];
    cholesky_solve_in_place(&l, &mut x);
    let r = &a * nalgebra::DVector::from_column_slice(&x);
    assert!((r - nalgebra::DVector::from_column_slice(&[1.0, 2.0, 3.0])).norm() < 1e-12);
    let mut bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
    assert!(!cholesky_in_place(&mut bad, 2));
}
