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
    cholesky_solve_in_place(&l, &mut x, 0);
    let r = &a * nalgebra::DVector::from_column_slice(&x);
    assert!((r - nalgebra::DVector::from_column_slice(&[1.0, 2.0, 3.0])).norm() < 1e-12);
    let mut bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
    assert!(!cholesky_in_place(&mut bad, 2));
}

/// A QP as plain data, for the `Qp` and for an independent clarabel model of it.
struct Problem {
    n: usize,
    nt: usize,
    rho: f64,
    h: Vec<DMatrix<f64>>,
    f: Vec<f64>,
    c: DMatrix<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Problem {
    fn cost(&self, x: &[f64]) -> f64 {
        let n = self.n;
        let mut s = 0.0;
        for t in 0..self.nt {
            let xt = nalgebra::DVector::from_column_slice(&x[t * n..(t + 1) * n]);
            s += 0.5 * ((xt.transpose() * &self.h[t] * &xt)[0] + self.rho * xt.norm_squared());
        }
        s + self.f.iter().zip(x).map(|(f, x)| f * x).sum::<f64>()
    }

    /// The largest amount by which x leaves a row's [lo, hi].
    fn violation(&self, x: &[f64]) -> f64 {
        let cx = &self.c * nalgebra::DVector::from_column_slice(x);
        (0..self.c.nrows()).fold(0.0_f64, |w, r| {
            w.max(self.lo[r] - cx[r]).max(cx[r] - self.hi[r])
        })
    }

    /// clarabel on its own model of the problem: equalities (lo = hi) in a zero cone, every
    /// finite side of the other rows one row of a nonnegative cone, sparse matrices from the
    /// nonzeros, presolve and tolerances tightened. Nothing of `Qp` is used.
    fn reference(&self) -> (clarabel::solver::SolverStatus, Vec<f64>) {
        let nx = self.n * self.nt;
        let mut p = DMatrix::zeros(nx, nx);
        for t in 0..self.nt {
            let b = t * self.n;
            p.view_mut((b, b), (self.n, self.n)).copy_from(&self.h[t]);
        }
        p += DMatrix::identity(nx, nx) * self.rho;
        let p = csc(&DMatrix::from_fn(nx, nx, |i, j| {
            if i <= j { p[(i, j)] } else { 0.0 }
        }));
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let row = |r: usize, s: f64| (0..nx).map(|k| s * self.c[(r, k)]).collect::<Vec<_>>();
        for r in 0..self.c.nrows() {
            if self.lo[r] == self.hi[r] {
                a.push(row(r, 1.0));
                b.push(self.hi[r]);
            }
        }
        let zeros = a.len();
        for r in 0..self.c.nrows() {
            if self.lo[r] == self.hi[r] {
                continue;
            }
            if self.hi[r].is_finite() {
                a.push(row(r, 1.0));
                b.push(self.hi[r]);
            }
            if self.lo[r].is_finite() {
                a.push(row(r, -1.0));
                b.push(-self.lo[r]);
            }
        }
        let m = a.len();
        let a = csc(&DMatrix::from_fn(m, nx, |i, j| a[i][j]));
        let mut cones = Vec::new();
        if zeros > 0 {
            cones.push(clarabel::solver::ZeroConeT(zeros));
        }
        if m > zeros {
            cones.push(NonnegativeConeT(m - zeros));
        }
        // Tight tolerances; clarabel's defaults where it cannot reach them (x of 1e6).
        let mut last = (SolverStatus::Unsolved, Vec::new());
        for tol in [1e-10, 1e-8] {
            let settings = DefaultSettingsBuilder::default()
                .verbose(false)
                .tol_gap_abs(tol)
                .tol_gap_rel(tol)
                .tol_feas(tol)
                .max_iter(200)
                .build()
                .unwrap_or_else(|e| panic!("{e:?}"));
            let mut solver = DefaultSolver::new(&p, &self.f, &a, &b, &cones, settings)
                .unwrap_or_else(|e| panic!("{e:?}"));
            solver.solve();
            last = (solver.solution.status, solver.solution.x.clone());
            if last.0 == SolverStatus::Solved {
                break;
            }
        }
        last
    }
}

/// The nonzeros of a dense matrix, column by column.
fn csc(m: &DMatrix<f64>) -> CscMatrix<f64> {
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if m[(i, j)] != 0.0 {
                rowval.push(i);
                nzval.push(m[(i, j)]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(m.nrows(), m.ncols(), colptr, rowval, nzval)
}

/// How a random problem is built.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    /// Rows around a feasible point x₀ (two-sided, one-sided, lo = hi), some duplicated, scaled
    /// or combinations of earlier rows; f random or in the range of H.
    Rows,
    /// The same rows, every one on a bound at x₀, and f chosen so that x₀ is the optimum with
    /// a nonzero multiplier on every row: an active set of all rows (usually more than the
    /// variables, rank deficient).
    Face,
    /// Rows, the last one contradicting an earlier one (a positive multiple of it whose interval
    /// misses its interval) or with crossed bounds (lo > hi).
    Infeasible,
}

fn random_problem(rng: &mut rand_chacha::ChaCha8Rng, shape: Shape) -> Problem {
    use rand::Rng;
    let n = rng.random_range(1..=4);
    let nt = rng.random_range(1..=2);
    let nx = n * nt;
    let rho = [1e-6, 1e-3, 0.1][rng.random_range(0..3)];
    let h = (0..nt)
        .map(|_| {
            // Fewer rows than n: a rank-deficient block, only ρ makes it definite.
            let rows = rng.random_range(0..=n + 1);
            let j = DMatrix::from_fn(rows, n, |_, _| rng.random_range(-1.0..1.0));
            j.transpose() * j * 2.0
        })
        .collect::<Vec<_>>();
    let rows = rng.random_range(1..=2 * nx + 3);
    let x0 = nalgebra::DVector::from_fn(nx, |_, _| rng.random_range(-1.0..1.0));
    let mut c = DMatrix::zeros(rows, nx);
    let (mut lo, mut hi, mut tight) = (vec![0.0; rows], vec![0.0; rows], vec![0_i8; rows]);
    for r in 0..rows {
        let kind = if r == 0 { 0 } else { rng.random_range(0..6) };
        for k in 0..nx {
            c[(r, k)] = match kind {
                0..=2 => rng.random_range(-1.0..1.0),
                _ => 0.0,
            };
        }
        if kind >= 3 {
            let (p, q) = (rng.random_range(0..r), rng.random_range(0..r));
            // An exact copy, a scaled copy (negative: the sides swap), a combination.
            let (a, b) = match kind {
                3 => (1.0, 0.0),
                4 => ([-2.5, -0.7, 0.3, 1.9][rng.random_range(0..4)], 0.0),
                _ => (rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)),
            };
            for k in 0..nx {
                c[(r, k)] = a * c[(p, k)] + b * c[(q, k)];
            }
        }
        let v = c.row(r).dot(&x0.transpose());
        let sides = rng.random_range(0..5);
        if shape == Shape::Face {
            // Every row on a bound at x₀ (a two-sided one on one side): `tight` says which.
            let width = rng.random_range(0.01..1.0);
            (lo[r], hi[r], tight[r]) = match sides {
                0 => (v, v, 0),
                1 => (f64::NEG_INFINITY, v, 1),
                2 => (v, f64::INFINITY, -1),
                3 => (v - width, v, 1),
                _ => (v, v + width, -1),
            };
            continue;
        }
        // Half of the sides are tight at x₀.
        let mut slack = || {
            if rng.random_bool(0.5) {
                0.0
            } else {
                rng.random_range(0.0..1.0)
            }
        };
        (lo[r], hi[r]) = match sides {
            0 => (v, v),
            1 => (f64::NEG_INFINITY, v + slack()),
            2 => (v - slack(), f64::INFINITY),
            _ => (v - slack(), v + slack()),
        };
    }
    // f random, or as the controller builds it, −2·Jᵀ·v in the range of H (then x stays of
    // the size of v even where ρ is all that makes H definite).
    let mut f: Vec<f64> = (0..nx).map(|_| rng.random_range(-3.0..3.0)).collect();
    if rng.random_bool(0.5) {
        for t in 0..nt {
            let v = nalgebra::DVector::from_fn(n, |_, _| rng.random_range(-3.0..3.0));
            let g = &h[t] * v;
            f[t * n..(t + 1) * n].copy_from_slice(g.as_slice());
        }
    }
    if shape == Shape::Face {
        // Stationarity at x₀: (H + ρI)·x₀ + f + Σ λᵣ·cᵣ = 0, λᵣ > 0 on an upper bound, < 0 on
        // a lower one, either sign on an equality.
        for t in 0..nt {
            let xt = x0.rows(t * n, n);
            let g = &h[t] * xt + xt * rho;
            for i in 0..n {
                f[t * n + i] = -g[i];
            }
        }
        for r in 0..rows {
            let sign = match tight[r] {
                0 if rng.random_bool(0.5) => -1.0,
                0 => 1.0,
                side => f64::from(side),
            };
            let lambda = sign * rng.random_range(0.1..1.0);
            for k in 0..nx {
                f[k] -= lambda * c[(r, k)];
            }
        }
    }
    if shape == Shape::Infeasible {
        // The last row contradicts an earlier one (the first row always has a finite side).
        let r = rows - 1;
        let p = if r == 0 { 0 } else { rng.random_range(0..r) };
        let gap = rng.random_range(0.05..1.0);
        if r == 0 || rng.random_bool(0.3) {
            // Crossed bounds on a row.
            (lo[r], hi[r]) = (hi[r].min(lo[r]) + gap, hi[r].min(lo[r]));
            if !hi[r].is_finite() {
                (lo[r], hi[r]) = (gap, 0.0);
            }
        } else {
            // A positive copy of row p whose interval misses p's.
            let s = [0.4, 1.0, 2.2][rng.random_range(0..3)];
            for k in 0..nx {
                c[(r, k)] = s * c[(p, k)];
            }
            (lo[r], hi[r]) = if hi[p].is_finite() {
                (s * (hi[p] + gap), f64::INFINITY)
            } else {
                (f64::NEG_INFINITY, s * (lo[p] - gap))
            };
        }
    }
    Problem {
        n,
        nt,
        rho,
        h,
        f,
        c,
        lo,
        hi,
    }
}

/// The `Qp` against an independent clarabel model (`Problem::reference`) on 1200 random
/// problems of 1–8 variables and 1–19 rows (`random_problem`): half with rows around a feasible
/// point (duplicated, scaled, combined, lo = hi), a third whose optimum has every row active
/// (more rows than variables, rank-deficient active sets), a sixth infeasible, with ρ from 1e-6
/// (rank-deficient blocks of H) to 0.1. Each problem is solved three times by one `Qp` per
/// shape, reused across problems: clarabel only (`set_warm_active_set(false)`, whose duals name
/// the next solve's active set: every row of a face), then the default twice, from clarabel's
/// active set and from its own.
///
/// Tolerances, feasible problems: x finite, not `Failed`, cost equal to clarabel's optimum
/// within 1e-6·max(1, |optimum|), no row violated by more than 1e-7 — by the default solves.
/// The clarabel-only solve is an interior point, accurate to clarabel's tolerances (1e-8) in
/// its equilibrated problem, and an in-place update keeps the equilibration of the problem the
/// solver was built for (here an unrelated one); x reaches 1e6 where ρ = 1e-6 and f is outside
/// H's range. It is held to a violation ≤ 1e-7·max(1, |x|∞) and a cost gap ≤ 1e-5 (seen: 3.5e-6
/// in 60 000 problems); when clarabel stopped short (AlmostSolved, at its reduced tolerances,
/// which the Qp accepts), 1e-4·max(1, |x|∞) and 1e-3.
/// Infeasible problems (by construction): `Failed`, x = 0, C·x = 0.
/// And the default reaches clarabel on at most 1% of the feasible solves.
#[test]
fn qp_matches_an_independent_clarabel_on_hard_random_problems() {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut qps: std::collections::HashMap<(usize, usize, usize, u64), Qp> = Default::default();
    // Worst cost gap and violation of the default solves, then of the clarabel-only ones.
    let (mut worst_gap, mut worst_violation) = ([0.0_f64; 2], [0.0_f64; 2]);
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    let (problems, mut default_solves, mut default_to_clarabel, mut clarabel_almost) =
        (1200, 0, 0, 0);
    for i in 0..problems {
        let shape = match i % 6 {
            0..=2 => Shape::Rows,
            3 | 4 => Shape::Face,
            _ => Shape::Infeasible,
        };
        let p = random_problem(&mut rng, shape);
        // Infeasible by construction; clarabel need not agree (where x would be 1e13 it has
        // been seen to call one solved).
        let (ref_status, ref_x) = if shape == Shape::Infeasible {
            (SolverStatus::PrimalInfeasible, Vec::new())
        } else {
            p.reference()
        };
        let key = (p.n, p.nt, p.c.nrows(), p.rho.to_bits());
        let q = qps
            .entry(key)
            .or_insert_with(|| Qp::new(p.n, p.nt, p.c.nrows(), p.rho));
        for t in 0..p.nt {
            q.h_blocks[t].copy_from(&p.h[t]);
        }
        q.f.copy_from_slice(&p.f);
        q.c.copy_from(&p.c);
        q.lo.copy_from_slice(&p.lo);
        q.hi.copy_from_slice(&p.hi);
        for warm in [false, true, true] {
            q.set_warm_active_set(warm);
            let status = q.solve();
            let what = format!("{shape:?}, active set {warm}: {status:?}");
            let kind = what.split(" {").next().unwrap_or_default().to_string();
            *counts.entry(kind).or_default() += 1;
            assert!(q.x.iter().all(|v| v.is_finite()), "{i} {what}: {:?}", q.x);
            if shape == Shape::Infeasible {
                assert!(matches!(status, QpStatus::Failed { .. }), "{i} {what}");
                assert!(q.x.iter().chain(&q.cx).all(|v| *v == 0.0), "{i} {what}");
                continue;
            }
            assert_eq!(ref_status, SolverStatus::Solved, "{i}: reference");
            assert!(!matches!(status, QpStatus::Failed { .. }), "{i} {what}");
            // The default: 1e-7 absolute. clarabel only: its tolerance relative to |x|∞, or
            // its reduced ones when it stopped short (AlmostSolved, which the Qp accepts).
            let almost = !warm
                && q.solver.as_ref().map(|s| s.solution.status) == Some(SolverStatus::AlmostSolved);
            let size = q.x.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            let (feas_tol, gap_tol) = match (warm, almost) {
                (true, _) => (1e-7, 1e-6),
                (false, false) => (1e-7 * size, 1e-5),
                (false, true) => (1e-4 * size, 1e-3),
            };
            let violation = p.violation(&q.x);
            assert!(violation <= feas_tol, "{i} {what}: violation {violation:e}");
            let (ca, cb) = (p.cost(&q.x), p.cost(&ref_x));
            let gap = (ca - cb).abs() / cb.abs().max(1.0);
            assert!(gap <= gap_tol, "{i} {what}: cost {ca}, clarabel's {cb}");
            if warm {
                default_solves += 1;
                if let QpStatus::Solved { .. } = status {
                    default_to_clarabel += 1;
                }
                worst_violation[0] = worst_violation[0].max(violation);
                worst_gap[0] = worst_gap[0].max(gap);
            } else if almost {
                clarabel_almost += 1;
            } else {
                worst_violation[1] = worst_violation[1].max(violation / size);
                worst_gap[1] = worst_gap[1].max(gap);
            }
        }
    }
    eprintln!(
        "{problems} problems. Default: worst relative cost gap {:.1e}, worst violation {:.1e}, \
         {default_to_clarabel}/{default_solves} solves reached clarabel. clarabel only: gap \
         {:.1e}, violation {:.1e}·|x|∞, {clarabel_almost} AlmostSolved.\n{counts:#?}",
        worst_gap[0], worst_violation[0], worst_gap[1], worst_violation[1]
    );
    assert!(
        default_to_clarabel * 100 <= default_solves,
        "{default_to_clarabel}/{default_solves}"
    );
}

/// A QP told which blocks of C's joint rows are the identity (`identity_blocks`), and with a
/// diagonal block of H, gives the solution, status and C·x of the same QP told nothing, bit
/// for bit (up to the sign of a zero), over drifting random problems of the controller's
/// shape: the first block of the joint rows I (the top task's P), the second a projector-like
/// dense block, Cartesian rows below, and the second task's H diagonal (a joint task's).
#[test]
fn identity_blocks_and_a_diagonal_h_change_no_bit() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    let (n, nt, rows) = (8, 2, 11);
    let mut told = Qp::new(n, nt, rows, 1e-6);
    let mut plain = Qp::new(n, nt, rows, 1e-6);
    told.identity_blocks[0] = true;
    let (mut by_active_set, mut unconstrained) = (0, 0);
    for tick in 0..400 {
        let j = DMatrix::from_fn(6, n, |_, _| rng.random_range(-1.0..1.0));
        let h0 = j.transpose() * &j * 2.0;
        let h1 = DMatrix::from_fn(n, n, |r, c| if r == c { 2.0 } else { 0.0 });
        for q in [&mut told, &mut plain] {
            q.h_blocks[0].copy_from(&h0);
            q.h_blocks[1].copy_from(&h1);
            q.h_unchanged[1] = tick > 0;
        }
        // f as the controller writes it, −2·J̃ᵀ·v: the free minimizer is then finite in size.
        let v = nalgebra::DVector::from_fn(6, |_, _| rng.random_range(-1.0..1.0));
        let mut f: Vec<f64> = (j.transpose() * v * -2.0).as_slice().to_vec();
        f.extend((0..n).map(|_| rng.random_range(-3.0..3.0)));
        let mut c = DMatrix::from_fn(rows, n * nt, |_, _| rng.random_range(-1.0..1.0));
        for r in 0..n {
            for k in 0..n {
                c[(r, k)] = if r == k { 1.0 } else { 0.0 };
            }
        }
        // Every third tick wide bounds, so that some ticks are unconstrained.
        let wide = if tick % 3 == 0 { 50.0 } else { 1.0 };
        let bounds: Vec<(f64, f64)> = (0..rows)
            .map(|_| {
                let (lo, hi) = (rng.random_range(0.1..2.0), rng.random_range(0.1..2.0));
                (-lo * wide, hi * wide)
            })
            .collect();
        for q in [&mut told, &mut plain] {
            q.f.copy_from_slice(&f);
            q.c.copy_from(&c);
            for (r, &(lo, hi)) in bounds.iter().enumerate() {
                q.lo[r] = lo;
                q.hi[r] = hi;
            }
        }
        let (a, b) = (told.solve(), plain.solve());
        assert_eq!(a, b, "tick {tick}");
        match a {
            QpStatus::ActiveSet { .. } => by_active_set += 1,
            QpStatus::Unconstrained => unconstrained += 1,
            _ => {}
        }
        for (u, v) in told
            .x
            .iter()
            .zip(&plain.x)
            .chain(told.cx.iter().zip(&plain.cx))
        {
            assert!(
                u == v && (u.to_bits() == v.to_bits() || *u == 0.0),
                "tick {tick}: {u} vs {v}"
            );
        }
    }
    assert!(
        by_active_set > 100 && unconstrained > 10,
        "{by_active_set} / {unconstrained}"
    );
}
