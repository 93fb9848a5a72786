//! Tests of `ahead.rs`: a prepared plan is the plan at once, bit for bit, and a wrong
//! prediction is not used.

use super::tests::{demo_dmp, far_goal_config, limits};
use super::*;

const TAU: f64 = 5.0;

/// A predicted phase, τ, and a change of the state the plan would start from.
type Prediction<'a> = (f64, f64, &'a dyn Fn(&mut Sample));

/// Plans `a` at once and `b` from a plan prepared for `(px, ptau, pstate)` with `parts` parts
/// computed ahead, both at `(x, tau)` from their own plan's state; checks that statuses,
/// corrections, horizon points and the new plans' samples agree bit for bit, and returns
/// whether `b` used its prepared parts.
fn plan_both(
    a: &mut DmpMpc,
    b: &mut DmpMpc,
    x: f64,
    tau: f64,
    prediction: Option<Prediction>,
    parts: usize,
) -> bool {
    let dof = a.nominal().dof();
    let (mut ca, mut cb, mut p) = (Sample::zeros(dof), Sample::zeros(dof), Sample::zeros(dof));
    a.eval(x, 1.0 / tau, 0.0, &mut ca);
    b.eval(x, 1.0 / tau, 0.0, &mut cb);
    assert_eq!(ca, cb);
    let (px, ptau, change) = prediction.unwrap_or((x, tau, &|_| {}));
    b.eval(px, 1.0 / ptau, 0.0, &mut p);
    change(&mut p);
    b.prepare(px, ptau, &p);
    let before = b.horizon_points().to_vec();
    for _ in 0..parts {
        b.prepare_part();
    }
    assert_eq!(
        b.horizon_points(),
        &before[..],
        "preparing moved the plan's points"
    );
    let used = b.prepared_plans();
    let (sa, sb) = (a.plan(x, tau, &ca), b.plan(x, tau, &cb));
    assert_eq!(sa, sb, "x {x}");
    assert_eq!(a.correction(), b.correction(), "x {x}");
    assert_eq!(a.horizon_points(), b.horizon_points());
    assert_eq!((a.solves(), a.failures()), (b.solves(), b.failures()));
    assert_eq!(a.clarabel_calls(), b.clarabel_calls());
    for k in 0..=20 {
        let xk = (x + k as f64 * 0.003).min(1.0);
        a.eval(xk, 1.0 / tau, 0.0, &mut ca);
        b.eval(xk, 1.0 / tau, 0.0, &mut cb);
        assert_eq!(ca, cb, "x {xk}");
    }
    b.prepared_plans() > used
}

fn pair() -> (DmpMpc, DmpMpc) {
    let (dmp, config) = far_goal_config();
    // Soft velocity and acceleration limits inside the hard ones: slacks in the problem.
    let mut soft = limits([1.0; 3], [0.22, 0.4, 0.4], [0.9, 0.9, 0.9]);
    soft.position = None;
    let config = MpcConfig { soft, ..config };
    (
        DmpMpc::new(dmp.clone(), config.clone()).unwrap(),
        DmpMpc::new(dmp, config).unwrap(),
    )
}

#[test]
fn a_prepared_plan_is_the_plan_at_once_bit_for_bit() {
    let (mut a, mut b) = pair();
    let dx = a.config().step / TAU;
    // Before the first plan nothing is prepared (the window is not sized).
    assert!(!plan_both(&mut a, &mut b, 0.0, TAU, None, 100));
    let mut used = 0;
    for i in 1..=(1.0 / dx) as usize + 2 {
        let x = (i as f64 * dx).min(1.0);
        // Every count of parts: none, some, all (9 for 3 DoF and 59 points), more.
        let parts = i % 11;
        used += usize::from(plan_both(&mut a, &mut b, x, TAU, None, parts));
    }
    assert_eq!(used as u64, b.prepared_plans());
    assert!(used >= 20, "{used} plans used their prepared parts");
    assert!(a.solves() > 20 && a.failures() == 0);
}

#[test]
fn a_wrong_prediction_is_not_used() {
    let (mut a, mut b) = pair();
    plan_both(&mut a, &mut b, 0.0, TAU, None, 0);
    let next = |x: f64| x + 1e-16_f64.max(x * f64::EPSILON);
    let cases: [Prediction; 5] = [
        (0.1, TAU, &|_| {}),
        // The phase one ulp off.
        (next(0.2), TAU, &|_| {}),
        // The duration law stretched τ.
        (0.3, TAU * 1.001, &|_| {}),
        // A state not the plan's.
        (0.4, TAU, &|s| s.y[1] += 1e-12),
        (0.5, TAU, &|s| s.yd[0] = -s.yd[0]),
    ];
    for (i, (px, ptau, change)) in cases.into_iter().enumerate() {
        let x = 0.1 * (i + 1) as f64;
        let used = plan_both(&mut a, &mut b, x, TAU, Some((px, ptau, change)), 8);
        assert_eq!(used, i == 0, "case {i}");
    }
    // A goal change after preparing makes the prepared plan stale.
    let mut s = Sample::zeros(3);
    b.eval(0.6, 1.0 / TAU, 0.0, &mut s);
    b.prepare(0.6, TAU, &s);
    assert_eq!(b.prepared_for(), Some((0.6, TAU)));
    for m in [&mut a, &mut b] {
        m.nominal_mut().set_goal(&[1.2, 0.0, 0.05]);
    }
    assert_eq!(b.prepared_for(), None);
    assert!(!plan_both(
        &mut a,
        &mut b,
        0.6,
        TAU,
        Some((0.7, TAU, &|_| {})),
        0
    ));
    // Prepared after the change it is used, and the new goal is taken.
    assert!(plan_both(&mut a, &mut b, 0.65, TAU, None, 3));
}

#[test]
fn a_prepared_plan_that_needs_clarabel_or_fails_ends_the_same() {
    let (mut a, mut b) = pair();
    plan_both(&mut a, &mut b, 0.2, TAU, None, 0);
    // Pushed past the position limit: the active set reports infeasible, clarabel confirms.
    let push: &dyn Fn(&mut Sample) = &|s| s.y[0] = 1.5;
    let (mut ca, mut cb) = (Sample::zeros(3), Sample::zeros(3));
    a.eval(0.21, 1.0 / TAU, 0.0, &mut ca);
    push(&mut ca);
    b.eval(0.21, 1.0 / TAU, 0.0, &mut cb);
    push(&mut cb);
    b.prepare(0.21, TAU, &cb);
    while b.prepare_part() {}
    assert!(b.prepared_done());
    let (sa, sb) = (a.plan(0.21, TAU, &ca), b.plan(0.21, TAU, &cb));
    assert_eq!(sa, sb);
    assert!(!sa.is_solved(), "{sa:?}");
    assert_eq!(b.prepared_plans(), 1);
    assert_eq!(a.correction(), b.correction());
    // With the active set off the prepared parts stop at the rows; clarabel solves at the plan.
    a.set_active_set(false);
    b.set_active_set(false);
    assert!(plan_both(&mut a, &mut b, 0.25, TAU, None, 8));
    assert!(a.last_status().is_some_and(|s| s.is_solved()));
    assert_eq!(a.clarabel_calls(), b.clarabel_calls());
}

#[test]
fn preparing_needs_no_wider_window_and_a_plain_dmp_works_too() {
    // τ much shorter than the window was sized for: the prediction is not prepared.
    let (mut a, mut b) = pair();
    plan_both(&mut a, &mut b, 0.0, TAU, None, 0);
    let w = b.window();
    assert!(!plan_both(
        &mut a,
        &mut b,
        0.1,
        TAU,
        Some((0.1, 0.5, &|_| {})),
        8
    ));
    assert!(!plan_both(
        &mut a,
        &mut b,
        0.2,
        0.5,
        Some((0.2, 0.5, &|_| {})),
        8
    ));
    assert!(b.window() > w);
    // Unconstrained: every plan is the nominal's, prepared or not.
    let config = MpcConfig::default();
    let mut a = DmpMpc::new(demo_dmp(), config.clone()).unwrap();
    let mut b = DmpMpc::new(demo_dmp(), config).unwrap();
    plan_both(&mut a, &mut b, 0.0, TAU, None, 0);
    assert!(plan_both(&mut a, &mut b, 0.5, TAU, None, 8));
}

#[test]
fn the_finiteness_check_finds_every_non_finite_value() {
    use super::plan::all_finite;
    let mut v: Vec<f64> = (0..23).map(|i| (i as f64 - 11.0) * 1e300).collect();
    v.push(-0.0);
    v.push(f64::MIN_POSITIVE);
    assert!(all_finite(&v) && all_finite(&[]));
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for i in 0..v.len() {
            let mut w = v.clone();
            w[i] = bad;
            assert!(!all_finite(&w), "{bad} at {i}");
            assert!(!all_finite(&w[i..=i]));
        }
    }
}
