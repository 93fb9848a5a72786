//! Properties of the coupled composition, on random Jacobians and priority matrices (seeded).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use crate::projector::{DEFAULT_EPSILON, Weighting, generalized_projector, strict_chain};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const RHO: f64 = 1e-12;

fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
}

fn random_vec(rng: &mut ChaCha8Rng, len: usize) -> Vec<f64> {
    (0..len).map(|_| rng.random_range(-1.0..1.0)).collect()
}

/// q̇ of the coupled composition for stacked `j` (task sizes `sizes`), velocities `v`, priority `a`.
fn command(j: &DMatrix<f64>, sizes: &[usize], v: &[f64], a: &DMatrix<f64>) -> DVector<f64> {
    let n = j.ncols();
    let proj = generalized_projector(j, sizes, a, Weighting::Identity, DEFAULT_EPSILON).unwrap();
    let mut rows = Vec::new();
    let mut r = 0;
    for &m in sizes {
        rows.push((r, m));
        r += m;
    }
    let mut ws = CoupledWorkspace::new(n);
    ws.solve(j, &rows, v, &proj.p, RHO).unwrap();
    DVector::from_column_slice(&ws.target)
}

fn task_rows(j: &DMatrix<f64>, sizes: &[usize], i: usize) -> DMatrix<f64> {
    let start: usize = sizes[..i].iter().sum();
    j.rows(start, sizes[i]).into_owned()
}

fn task_vec(v: &[f64], sizes: &[usize], i: usize) -> DVector<f64> {
    let start: usize = sizes[..i].iter().sum();
    DVector::from_column_slice(&v[start..start + sizes[i]])
}

/// Strict chain 1 > 2 > 3 on 7 joints (sizes 3, 3, 7: the last is a joint task over everything).
/// Task 1 is exact and does not see tasks 2–3; task 2 is the compensated law: N₁J₂ᵀ(J₂q̇ − v₂) = 0.
#[test]
fn strict_levels_are_exact_and_compensated() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let sizes = [3, 3, 7];
    for _ in 0..200 {
        let mut j = random_matrix(&mut rng, 13, 7);
        j.rows_mut(6, 7).copy_from(&DMatrix::identity(7, 7));
        let v = random_vec(&mut rng, 13);
        let a = strict_chain(3);
        let qd = command(&j, &sizes, &v, &a);
        let j1 = task_rows(&j, &sizes, 0);
        let e1 = &j1 * &qd - task_vec(&v, &sizes, 0);
        assert!(e1.norm() < 1e-9, "task 1 error {}", e1.norm());
        // Perturbing the lower tasks leaves task 1's velocity where it was.
        let mut v2 = v.clone();
        for x in &mut v2[3..] {
            *x += rng.random_range(-5.0..5.0);
        }
        let qd2 = command(&j, &sizes, &v2, &a);
        assert!((&j1 * (&qd2 - &qd)).norm() < 1e-9);
        // Task 2 is the best it can do in N₁ given task 1's motion.
        let j2 = task_rows(&j, &sizes, 1);
        let n1 = DMatrix::identity(7, 7) - j1.clone().pseudo_inverse(1e-12).unwrap() * &j1;
        let grad = &n1 * j2.transpose() * (&j2 * &qd - task_vec(&v, &sizes, 1));
        assert!(
            grad.norm() < 1e-8,
            "task 2 not compensated: {}",
            grad.norm()
        );
        // 3 + 3 < 7: task 2 is feasible under task 1, so it is exact too.
        let e2 = &j2 * &qd - task_vec(&v, &sizes, 1);
        assert!(e2.norm() < 1e-8, "feasible task 2 error {}", e2.norm());
    }
}

/// Tasks at one level (A = 0) are their union: the stacked least-squares command.
#[test]
fn equal_levels_are_their_union() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for &(sizes, n) in &[(&[3usize, 3][..], 8), (&[3, 4][..], 5), (&[2, 2, 2][..], 4)] {
        for _ in 0..100 {
            let rows: usize = sizes.iter().sum();
            let j = random_matrix(&mut rng, rows, n);
            let v = random_vec(&mut rng, rows);
            let a = DMatrix::zeros(sizes.len(), sizes.len());
            let qd = command(&j, sizes, &v, &a);
            let vv = DVector::from_column_slice(&v);
            // The normal equations of the stacked task hold.
            let normal = j.transpose() * (&j * &qd - &vv);
            assert!(normal.norm() < 1e-8, "{sizes:?}: {}", normal.norm());
        }
    }
}

/// Two tasks on one shared direction with A₁₂ = α, A₂₁ = β: q̇ = ((1−α)v₁ + (1−β)v₂)/(2−α−β),
/// continuous, and task 1's weight rises with β and falls with α.
#[test]
fn soft_levels_are_a_monotone_weighted_compromise() {
    let j = DMatrix::from_row_slice(2, 1, &[1.0, 1.0]);
    let (v1, v2) = (1.0, -1.0);
    let mut last_row = Vec::new();
    for ai in 0..=10 {
        let alpha = ai as f64 / 10.0;
        let mut row = Vec::new();
        for bi in 0..=10 {
            let beta = bi as f64 / 10.0;
            let a = DMatrix::from_row_slice(2, 2, &[0.0, alpha, beta, 0.0]);
            let proj = generalized_projector(&j, &[1, 1], &a, Weighting::Identity, DEFAULT_EPSILON)
                .unwrap();
            let mut ws = CoupledWorkspace::new(1);
            ws.solve(&j, &[(0, 1), (1, 1)], &[v1, v2], &proj.p, 1e-9)
                .unwrap();
            let qd = ws.target[0];
            if ai < 10 || bi < 10 {
                let expect = ((1.0 - alpha) * v1 + (1.0 - beta) * v2) / (2.0 - alpha - beta);
                assert!(
                    (qd - expect).abs() < 1e-6,
                    "α {alpha} β {beta}: {qd} vs {expect}"
                );
            } else {
                assert!(qd.abs() < 1e-12, "both defer: nobody moves, got {qd}");
            }
            row.push(qd);
        }
        // Monotone in β (task 1 gains), and in α (task 2 gains), except the both-defer corner.
        for w in row[..10].windows(2) {
            assert!(
                w[1] >= w[0] - 1e-12,
                "α {alpha}: not monotone in β: {row:?}"
            );
        }
        if !last_row.is_empty() {
            for (b, (now, before)) in row.iter().zip(&last_row).enumerate().take(10) {
                assert!(now <= &(before + 1e-12), "β {b}: not monotone in α");
            }
        }
        last_row = row;
    }
}

/// A task that every other task sees strictly above or strictly below it (transitively) is
/// untouched by the tasks below, whatever soft priorities hold among the others.
#[test]
fn a_separated_task_is_untouched_by_everything_below_it() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let n = 9;
    let sizes = [2usize, 2, 2, 3, 3];
    // Tasks 0, 1 above; 2 is h; 3, 4 below. Soft among {0, 1} and among {3, 4}.
    for _ in 0..200 {
        let mut a = DMatrix::zeros(5, 5);
        for i in 2..5 {
            for k in 0..i.min(2) {
                a[(i, k)] = 1.0; // 0 and 1 strictly above 2, 3, 4.
            }
        }
        a[(3, 2)] = 1.0;
        a[(4, 2)] = 1.0;
        a[(0, 1)] = rng.random_range(0.0..1.0);
        a[(1, 0)] = rng.random_range(0.0..1.0);
        a[(3, 4)] = rng.random_range(0.0..1.0);
        a[(4, 3)] = rng.random_range(0.0..1.0);
        let j = random_matrix(&mut rng, 12, n);
        let v = random_vec(&mut rng, 12);
        let qd = command(&j, &sizes, &v, &a);
        let mut v2 = v.clone();
        for x in &mut v2[6..] {
            *x += rng.random_range(-3.0..3.0);
        }
        let qd2 = command(&j, &sizes, &v2, &a);
        let jh = task_rows(&j, &sizes, 2);
        let moved = (&jh * (&qd2 - &qd)).norm();
        assert!(moved < 1e-9, "task h moved by {moved}");
        for i in 0..2 {
            let ju = task_rows(&j, &sizes, i);
            assert!((&ju * (&qd2 - &qd)).norm() < 1e-9);
        }
    }
}

/// The velocity loop is the single-task one for every priority matrix: with vᵢ = (1 − DΔt)·J̃ᵢq̇₋
/// (no reference, no error), every task's next velocity is (1 − DΔt)·J̃ᵢq̇₋.
#[test]
fn the_velocity_loop_factor_does_not_depend_on_priorities() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let sizes = [3usize, 3, 2];
    let n = 10;
    for _ in 0..300 {
        let a = DMatrix::from_fn(3, 3, |i, k| {
            if i == k {
                0.0
            } else {
                let x: f64 = rng.random_range(0.0..1.0);
                // Strict, none and soft entries alike.
                if x < 0.2 {
                    0.0
                } else if x > 0.8 {
                    1.0
                } else {
                    x
                }
            }
        });
        // Both directions strict between the same pair: both defer; skip the degenerate corner.
        if (0..3).any(|i| (0..3).any(|k| i != k && a[(i, k)] == 1.0 && a[(k, i)] == 1.0)) {
            continue;
        }
        let j = random_matrix(&mut rng, 8, n);
        let prev = DVector::from_vec(random_vec(&mut rng, n));
        let factor = 1.0 - 80.0 * 0.002;
        let v: Vec<f64> = (&j * &prev * factor).iter().copied().collect();
        let qd = command(&j, &sizes, &v, &a);
        let expect = &j * &prev * factor;
        let got = &j * &qd;
        assert!(
            (&got - &expect).norm() < 1e-8 * expect.norm(),
            "A = {a}: {got} vs {expect}"
        );
    }
}

#[test]
fn singular_or_non_finite_systems_are_errors_not_nan() {
    let j = DMatrix::from_row_slice(1, 2, &[1.0, f64::NAN]);
    let p = DMatrix::identity(2, 2);
    let mut ws = CoupledWorkspace::new(2);
    assert_eq!(
        ws.solve(&j, &[(0, 1)], &[1.0], &p, 0.0),
        Err(CoupledError::Singular)
    );
    assert!(ws.target.iter().all(|v| *v == 0.0));
    let j = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    assert_eq!(
        ws.solve(&j, &[(0, 1)], &[1.0], &p, 0.0),
        Err(CoupledError::Singular)
    );
    ws.solve(&j, &[(0, 1)], &[1.0], &p, 1e-9).unwrap();
    assert!((ws.target[0] - 1.0).abs() < 1e-6 && ws.target[1].abs() < 1e-12);
}

#[test]
fn priority_weights_count_the_tasks_below() {
    let mut w = [0.0; 3];
    priority_weights(&strict_chain(3), &mut w);
    assert_eq!(w, [100.0, 10.0, 1.0]);
    priority_weights(&DMatrix::zeros(3, 3), &mut w);
    assert_eq!(w, [1.0; 3]);
}

#[test]
fn jacobi_finds_the_eigenpairs_of_a_symmetric_matrix() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    for m in 1..=6 {
        let x = random_matrix(&mut rng, m, 8);
        let g = &x * x.transpose();
        let mut a = [[0.0; 6]; 6];
        for i in 0..m {
            for j in 0..m {
                a[i][j] = g[(i, j)];
            }
        }
        let mut v = [[0.0; 6]; 6];
        jacobi_eigen(&mut a, &mut v, m);
        for k in 0..m {
            let vk = DVector::from_fn(m, |i, _| v[i][k]);
            let r = &g * &vk - &vk * a[k][k];
            assert!(
                r.norm() < 1e-10 * g.norm(),
                "m {m} k {k}: residual {}",
                r.norm()
            );
            assert!((vk.norm() - 1.0).abs() < 1e-12);
        }
    }
}

/// A task with one weak direction (σ below ε) is asked for σ²/ε² of its velocity there and for
/// all of it elsewhere; a task away from singularities is untouched.
#[test]
fn weak_directions_are_damped_and_strong_ones_untouched() {
    let eps = SINGULAR_THRESHOLD;
    let sigma = 0.02;
    let j = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, sigma, 0.0]);
    let mut out = [0.0; 2];
    damp_singular_directions(&j, &[(0, 2)], &[true], &[1.0, 1.0], eps, &mut out);
    assert!((out[0] - 1.0).abs() < 1e-12);
    assert!(
        (out[1] - sigma * sigma / (eps * eps)).abs() < 1e-12,
        "{out:?}"
    );
    damp_singular_directions(&j, &[(0, 2)], &[false], &[1.0, 1.0], eps, &mut out);
    assert_eq!(out, [1.0, 1.0]);
    // The damped command stays bounded as σ → 0: |q̇| ≤ |v|/ε.
    for sigma in [1e-2, 1e-4, 1e-8] {
        let j = DMatrix::from_row_slice(1, 2, &[sigma, 0.0]);
        let mut v = [0.0];
        damp_singular_directions(&j, &[(0, 1)], &[true], &[1.0], eps, &mut v);
        let qd = command(&j, &[1], &v, &DMatrix::zeros(1, 1));
        assert!(qd.norm() <= 1.0 / eps + 1e-9, "σ {sigma}: {qd}");
    }
}

/// The system and right side of the coupled solve as the formula writes them, dense:
/// Σₜ Pₜ·J̃ₜᵀ·J̃ₜ + ρI and Σₜ Pₜ·J̃ₜᵀ·vₜ, and the metric Σₜ wₜ·J̃ₜᵀ·J̃ₜ.
fn dense_formula(
    j: &DMatrix<f64>,
    sizes: &[usize],
    v: &[f64],
    p: &DMatrix<f64>,
    weights: &[f64],
    rho: f64,
) -> (DMatrix<f64>, DVector<f64>, DMatrix<f64>) {
    let n = j.ncols();
    let mut system = DMatrix::identity(n, n) * rho;
    let mut rhs = DVector::zeros(n);
    let mut metric = DMatrix::zeros(n, n);
    for (t, &w) in weights.iter().enumerate() {
        let jt = task_rows(j, sizes, t);
        let pt = p.columns(t * n, n);
        system += pt * jt.transpose() * &jt;
        rhs += pt * jt.transpose() * task_vec(v, sizes, t);
        metric += jt.transpose() * &jt * w;
    }
    (system, rhs, metric)
}

/// A stacked Jacobian with sparse rows, as a tick's are: a one-joint task's row is a unit
/// vector, a Cartesian one on a chain is zero on the joints past its frame.
fn sparse_jacobian(rng: &mut ChaCha8Rng, sizes: &[usize], n: usize) -> DMatrix<f64> {
    let total: usize = sizes.iter().sum();
    let mut j = DMatrix::zeros(total, n);
    let mut r = 0;
    for &m in sizes {
        let kind = rng.random_range(0..3);
        for i in 0..m {
            match kind {
                0 => j[(r + i, rng.random_range(0..n))] = 1.0,
                1 => {
                    let end = rng.random_range(1..=n);
                    for c in 0..end {
                        j[(r + i, c)] = rng.random_range(-1.0..1.0);
                    }
                }
                _ => {
                    for c in 0..n {
                        if rng.random_bool(0.5) {
                            j[(r + i, c)] = rng.random_range(-1.0..1.0);
                        }
                    }
                }
            }
        }
        r += m;
    }
    j
}

/// The solve (summed over each task's non-zero columns, the LU by columns) gives the dense
/// formula's command and metric, on sparse stacks of tasks of 1–8 rows on 3–30 joints, with
/// strict chains, random soft matrices and tasks switched off.
#[test]
fn the_solve_is_the_dense_formula() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for case in 0..300 {
        let n = rng.random_range(3..=30);
        let n_t = rng.random_range(1..=25);
        let sizes: Vec<usize> = (0..n_t)
            .map(|_| *[1, 1, 2, 3, 6, 8].get(rng.random_range(0..6)).unwrap_or(&1))
            .collect();
        let j = sparse_jacobian(&mut rng, &sizes, n);
        let total = j.nrows();
        let v = random_vec(&mut rng, total);
        let a = match case % 3 {
            0 => strict_chain(n_t),
            1 => DMatrix::from_fn(n_t, n_t, |r, c| {
                if r == c {
                    0.0
                } else {
                    rng.random_range(0.0..1.0)
                }
            }),
            _ => DMatrix::from_fn(n_t, n_t, |r, c| {
                if r == c {
                    if rng.random_bool(0.2) { 1.0 } else { 0.0 }
                } else if c < r {
                    *[0.0, 0.5, 1.0].get(rng.random_range(0..3)).unwrap_or(&1.0)
                } else {
                    0.0
                }
            }),
        };
        let proj =
            generalized_projector(&j, &sizes, &a, Weighting::Identity, DEFAULT_EPSILON).unwrap();
        let weights: Vec<f64> = (0..n_t).map(|_| rng.random_range(0.5..10.0)).collect();
        let mut rows = Vec::new();
        let mut r = 0;
        for &m in &sizes {
            rows.push((r, m));
            r += m;
        }
        // ρ = 1e-12 leaves a system singular where no task reaches a joint: give those ρ = 1.
        let reached = (0..n).all(|c| (0..total).any(|r| j[(r, c)] != 0.0));
        let rho = if reached { RHO } else { 1.0 };
        let mut ws = CoupledWorkspace::new(n);
        let solved = ws.solve(&j, &rows, &v, &proj.p, rho);
        ws.build_metric(&j, &rows, &weights);
        let (system, rhs, metric) = dense_formula(&j, &sizes, &v, &proj.p, &weights, rho);
        let metric_err = (&ws.metric - &metric).abs().max();
        assert!(
            metric_err <= 1e-12 * (1.0 + metric.abs().max()),
            "case {case}: {metric_err}"
        );
        let svd = system.clone().svd(false, false);
        let cond = svd.singular_values.max() / svd.singular_values.min();
        if solved.is_err() {
            // Singular to working precision (a soft matrix can leave a direction to ρ alone).
            assert!(cond > 1e12, "case {case}: cond {cond:e}");
            continue;
        }
        // It solves the dense system (backward stable), and where that is well conditioned
        // it is the dense system's solution.
        let qd = DVector::from_column_slice(&ws.target);
        let residual = (&system * &qd - &rhs).abs().max();
        let size = system.abs().max() * qd.abs().max() + rhs.abs().max();
        assert!(
            residual <= 1e-12 * size,
            "case {case} (n {n}, n_t {n_t}): {residual:e}"
        );
        if cond < 1e6 {
            let exact = system.lu().solve(&rhs).expect("regular");
            let err = (&qd - &exact).abs().max();
            assert!(err <= 1e-9 * exact.abs().max(), "case {case}: {err:e}");
        }
    }
}

/// The solve, the metric and the damping give the bits of the code before their kernels were
/// reworked (`reference.rs`), on the sparse stacks of `the_solve_is_the_dense_formula` and on
/// chains of one-joint and Cartesian tasks as the scaling bench builds them.
#[test]
fn the_solve_has_the_bits_of_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    for case in 0..400 {
        let n = rng.random_range(3..=34);
        let n_t = rng.random_range(1..=25);
        let sizes: Vec<usize> = (0..n_t)
            .map(|_| *[1, 1, 2, 3, 6, 8].get(rng.random_range(0..6)).unwrap_or(&1))
            .collect();
        let mut j = sparse_jacobian(&mut rng, &sizes, n);
        if case % 5 == 0 {
            // Tasks on one frame: every task of task 0's size repeats its rows.
            let mut r = 0;
            for &m in &sizes {
                if m == sizes[0] {
                    for i in 0..m {
                        for c in 0..n {
                            j[(r + i, c)] = j[(i, c)];
                        }
                    }
                }
                r += m;
            }
        }
        let j = j;
        let total = j.nrows();
        let v = random_vec(&mut rng, total);
        let a = if case % 2 == 0 {
            strict_chain(n_t)
        } else {
            DMatrix::from_fn(n_t, n_t, |r, c| {
                if r == c {
                    0.0
                } else {
                    rng.random_range(0.0..1.0)
                }
            })
        };
        let proj =
            generalized_projector(&j, &sizes, &a, Weighting::Identity, DEFAULT_EPSILON).unwrap();
        let weights: Vec<f64> = (0..n_t).map(|_| rng.random_range(0.5..10.0)).collect();
        let selected: Vec<bool> = (0..n_t).map(|_| rng.random_bool(0.7)).collect();
        let mut rows = Vec::new();
        let mut r = 0;
        for &m in &sizes {
            rows.push((r, m));
            r += m;
        }
        // Small singular values, so that the damping acts.
        let eps = if case % 3 == 0 {
            10.0
        } else {
            SINGULAR_THRESHOLD
        };
        let mut damped = vec![0.0; total];
        let mut damped_ref = vec![0.0; total];
        damp_singular_directions(&j, &rows, &selected, &v, eps, &mut damped);
        reference::damp_singular_directions(&j, &rows, &selected, &v, eps, &mut damped_ref);
        assert_eq!(bits(&damped), bits(&damped_ref), "case {case}: damping");
        let rho = if case % 4 == 0 { 1.0 } else { RHO };
        let mut ws = CoupledWorkspace::new(n);
        let mut old = reference::Workspace::new(n);
        let solved = ws.solve(&j, &rows, &damped, &proj.p, rho);
        let solved_ref = old.solve(&j, &rows, &damped, &proj.p, rho);
        assert_eq!(solved.is_ok(), solved_ref.is_ok(), "case {case}");
        assert_eq!(bits(&ws.target), bits(&old.target), "case {case}: target");
        ws.build_metric(&j, &rows, &weights);
        old.build_metric(&j, &rows, &weights);
        assert_eq!(
            bits(ws.metric.as_slice()),
            bits(old.metric.as_slice()),
            "case {case}: metric"
        );
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}
