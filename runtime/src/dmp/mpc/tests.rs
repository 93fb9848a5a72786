//! Tests of the parent module.

#![allow(clippy::needless_range_loop)]
use super::*;
use crate::dmp::position::FitOptions;

const TAU: f64 = 5.0;
const DT: f64 = 0.002;

/// 3 DoF, 5 s at 500 Hz: a minimum-jerk reach, a reach with a bump, and a there-and-back bump.
pub(super) fn demo_dmp() -> Dmp {
    let times: Vec<f64> = (0..=2500).map(|k| k as f64 * DT).collect();
    let values: Vec<Vec<f64>> = times
        .iter()
        .map(|t| {
            let s = t / TAU;
            let mj = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
            let pi = std::f64::consts::PI;
            vec![
                0.3 + 0.4 * mj,
                -0.1 + 0.2 * mj + 0.05 * (pi * s).sin(),
                0.2 * (pi * s).sin().powi(2),
            ]
        })
        .collect();
    Dmp::fit(&times, &values, FitOptions::default()).unwrap()
}

pub(super) fn limits(pos: [f64; 3], vel: [f64; 3], acc: [f64; 3]) -> Limits {
    let sym = |v: [f64; 3]| Some((v.iter().map(|a| -a).collect(), v.to_vec()));
    Limits {
        position: sym(pos),
        velocity: sym(vel),
        acceleration: sym(acc),
    }
}

/// Largest excess over the limits of each order, over the DoF.
fn excess(limits: &Limits, s: &Sample) -> [f64; 3] {
    let mut out = [0.0_f64; 3];
    for order in Order::ALL {
        let Some((lo, hi)) = limits.get(order) else {
            continue;
        };
        let v = match order {
            Order::Position => &s.y,
            Order::Velocity => &s.yd,
            Order::Acceleration => &s.ydd,
        };
        for d in 0..v.len() {
            out[order.index()] = out[order.index()].max(v[d] - hi[d]).max(lo[d] - v[d]);
        }
    }
    out
}

/// The receding-horizon loop: 2 ms ticks over the whole motion, a replan every T_s, the robot
/// following the plan exactly. `tick` sees every executed sample; `planned` every plan's
/// samples at its horizon points x₁..x_N and the state it started from, right after the plan;
/// `between` the executed samples at 0.5 ms, between the ticks.
fn run_fine(
    mpc: &mut DmpMpc,
    mut tick: impl FnMut(f64, &Sample),
    mut planned: impl FnMut(&Sample, &Sample, &[Sample]),
    mut between: impl FnMut(&Sample),
) {
    let dof = mpc.nominal().dof();
    let every = (mpc.config().step / DT).round() as usize;
    let (mut current, mut out, mut start) =
        (Sample::zeros(dof), Sample::zeros(dof), Sample::zeros(dof));
    let mut horizon = vec![Sample::zeros(dof); mpc.config().horizon];
    let ticks = (TAU / DT).round() as usize;
    for i in 0..=ticks {
        let x = (i as f64 * DT / TAU).min(1.0);
        if i % every == 0 {
            mpc.eval(x, 1.0 / TAU, 0.0, &mut current);
            mpc.plan(x, TAU, &current);
            mpc.eval(x, 1.0 / TAU, 0.0, &mut start);
            let points = mpc.horizon_points().to_vec();
            for (k, s) in horizon.iter_mut().enumerate() {
                mpc.eval(points[k + 1], 1.0 / TAU, 0.0, s);
            }
            planned(&current, &start, &horizon);
        }
        mpc.eval(x, 1.0 / TAU, 0.0, &mut out);
        tick(x, &out);
        for q in 1..4 {
            if i < ticks {
                mpc.eval(x + q as f64 * DT / 4.0 / TAU, 1.0 / TAU, 0.0, &mut out);
                between(&out);
            }
        }
    }
}

fn run(
    mpc: &mut DmpMpc,
    tick: impl FnMut(f64, &Sample),
    planned: impl FnMut(&Sample, &Sample, &[Sample]),
) {
    run_fine(mpc, tick, planned, |_| {});
}

/// Largest excess of the nominal over the limits, per order, along the motion.
fn nominal_excess(dmp: &mut Dmp, limits: &Limits) -> [f64; 3] {
    let mut s = Sample::zeros(dmp.dof());
    let mut worst = [0.0_f64; 3];
    for i in 0..=2500 {
        dmp.eval(i as f64 / 2500.0, 1.0 / TAU, 0.0, &mut s);
        let e = excess(limits, &s);
        for o in 0..3 {
            worst[o] = worst[o].max(e[o]);
        }
    }
    worst
}

/// A far goal for DoF 0 (0.3 → 1.3) and the bump of DoF 2 (peak 0.2) against hard limits.
pub(super) fn far_goal_config() -> (Dmp, MpcConfig) {
    let mut dmp = demo_dmp();
    dmp.set_goal(&[1.3, 0.1, 0.0]);
    let mut hard = limits([1.0, 1.0, 0.15], [0.25, 0.5, 0.5], [1.0, 1.0, 1.0]);
    if let Some((lo, _)) = hard.position.as_mut() {
        lo.copy_from_slice(&[0.0, -1.0, -0.05]);
    }
    let config = MpcConfig {
        hard,
        ..MpcConfig::default()
    };
    (dmp, config)
}

#[test]
fn hard_limits_are_never_exceeded() {
    let (mut dmp, config) = far_goal_config();
    let hard = config.hard.clone();
    let nominal = nominal_excess(&mut dmp, &hard);
    // The nominal breaks position (DoF 0 by 0.3, DoF 2 by 0.05) and velocity (DoF 0: 0.375).
    assert!(
        nominal[0] > 0.04 && nominal[1] > 0.1,
        "nominal excess {nominal:?}"
    );
    let (mut peak, mut s) = ([f64::NEG_INFINITY; 3], Sample::zeros(3));
    for i in 0..=2500 {
        dmp.eval(i as f64 / 2500.0, 1.0 / TAU, 0.0, &mut s);
        peak = [
            peak[0].max(s.y[0]),
            peak[1].max(s.yd[0]),
            peak[2].max(s.y[2]),
        ];
    }
    // DoF 0 goes 0.3 past its position limit at 1.5× its velocity limit; DoF 2's bump 0.05
    // past its position limit.
    assert!(
        peak[0] > 1.0 + 0.25 && peak[1] > 0.25 * 1.4 && peak[2] > 0.15 + 0.04,
        "{peak:?}"
    );
    let mut mpc = DmpMpc::new(dmp, config).unwrap();
    let mut worst = [0.0_f64; 3];
    let mut worst_points = [0.0_f64; 3];
    let mut worst_between = [0.0_f64; 3];
    let mut end = Sample::zeros(3);
    run_fine(
        &mut mpc,
        |x, s| {
            let e = excess(&hard, s);
            for o in 0..3 {
                worst[o] = worst[o].max(e[o]);
            }
            if x >= 1.0 {
                end = s.clone();
            }
        },
        |_, _, horizon| {
            for s in horizon {
                let e = excess(&hard, s);
                for o in 0..3 {
                    worst_points[o] = worst_points[o].max(e[o]);
                }
            }
        },
        |s| {
            let e = excess(&hard, s);
            for o in 0..3 {
                worst_between[o] = worst_between[o].max(e[o]);
            }
        },
    );
    eprintln!(
        "nominal excess {nominal:?}; executed {worst:?}; horizon points {worst_points:?}; \
         between ticks {worst_between:?}; \
         solves {} failures {} clarabel {} window {}; end {:?}",
        mpc.solves(),
        mpc.failures(),
        mpc.clarabel_calls(),
        mpc.window(),
        end.y
    );
    assert_eq!(mpc.failures(), 0);
    // Between the 2 ms ticks nothing is imposed; the plans are smooth enough that it stays
    // small (measured 5e-8, 1.3e-6, 2e-5).
    for (o, bound) in [1e-6, 1e-5, 1e-3].into_iter().enumerate() {
        assert!(worst_between[o] <= bound, "{worst_between:?}");
    }
    for o in 0..3 {
        assert!(
            worst[o] <= 1e-6,
            "{}: executed excess {}",
            Order::ALL[o],
            worst[o]
        );
        assert!(
            worst_points[o] <= 1e-6,
            "{}: excess at horizon points {}",
            Order::ALL[o],
            worst_points[o]
        );
    }
    // The plan still gets where the limits let it: DoF 0 at its limit, the others at the goal.
    assert!((end.y[0] - 1.0).abs() < 2e-3, "{:?}", end.y);
    assert!(
        (end.y[1] - 0.1).abs() < 2e-3 && end.y[2].abs() < 2e-3,
        "{:?}",
        end.y
    );
}

/// Limits far outside the motion, and soft ones inside them.
fn wide_config() -> MpcConfig {
    MpcConfig {
        soft: limits([5.0; 3], [5.0; 3], [50.0; 3]),
        hard: limits([10.0; 3], [10.0; 3], [100.0; 3]),
        ..MpcConfig::default()
    }
}

#[test]
fn matches_the_nominal_dmp_where_limits_are_inactive() {
    let mut dmp = demo_dmp();
    dmp.set_goal(&[0.9, 0.2, 0.05]);
    let mut nominal = dmp.clone();
    let mut mpc = DmpMpc::new(dmp, wide_config()).unwrap();
    let mut reference = Sample::zeros(3);
    let mut ranges = [[f64::INFINITY, f64::NEG_INFINITY]; 6];
    let mut worst = [0.0_f64; 6];
    run(
        &mut mpc,
        |x, s| {
            nominal.eval(x, 1.0 / TAU, 0.0, &mut reference);
            for d in 0..3 {
                for (i, (a, b)) in [(s.y[d], reference.y[d]), (s.yd[d], reference.yd[d])]
                    .into_iter()
                    .enumerate()
                {
                    let c = 2 * d + i;
                    worst[c] = worst[c].max((a - b).abs());
                    ranges[c] = [ranges[c][0].min(b), ranges[c][1].max(b)];
                }
            }
        },
        |_, _, _| {},
    );
    eprintln!("|plan − nominal| (y, ẏ per DoF): {worst:?}");
    assert_eq!(mpc.failures(), 0);
    for c in 0..6 {
        let range = ranges[c][1] - ranges[c][0];
        assert!(
            worst[c] <= 1e-3 * range,
            "DoF {} {}: {} vs range {range}",
            c / 2,
            if c % 2 == 0 { "y" } else { "ẏ" },
            worst[c]
        );
    }
}

/// Peak of DoF 2 (nominal 0.2) executed under a soft upper limit 0.15 and a hard one 0.18.
fn soft_peak(slack_weight: f64) -> (f64, DmpMpc) {
    let mut config = wide_config();
    if let (Some((_, soft)), Some((_, hard))) =
        (config.soft.position.as_mut(), config.hard.position.as_mut())
    {
        soft[2] = 0.15;
        hard[2] = 0.18;
    }
    config.slack_weight = slack_weight;
    let mut mpc = DmpMpc::new(demo_dmp(), config).unwrap();
    let mut peak = f64::NEG_INFINITY;
    run(&mut mpc, |_, s| peak = peak.max(s.y[2]), |_, _, _| {});
    (peak, mpc)
}

#[test]
fn soft_limits_are_penalized_not_hard() {
    let mut dmp = demo_dmp();
    let mut s = Sample::zeros(3);
    dmp.eval(0.5, 1.0 / TAU, 0.0, &mut s);
    let nominal_peak = s.y[2];
    assert!((nominal_peak - 0.2).abs() < 2e-3, "{nominal_peak}");
    let (weak, a) = soft_peak(10.0);
    let (strong, b) = soft_peak(1e3);
    let (weakest, c) = soft_peak(0.1);
    eprintln!(
        "nominal peak {nominal_peak}; executed peak with slack weight 10: {weak}, 1e3: {strong}, 0.1: {weakest}"
    );
    for m in [&a, &b, &c] {
        assert_eq!(m.failures(), 0);
    }
    // Exceeded, by less than the nominal, more so the cheaper the slack.
    assert!(weak > 0.15 + 5e-3 && weak < nominal_peak - 5e-3, "{weak}");
    assert!(strong > 0.15 && strong < weak - 5e-3, "{strong} vs {weak}");
    // A cheap slack would go past the hard limit: the hard limit holds it.
    assert!(weakest <= 0.18 + 1e-6, "{weakest}");
    assert!(
        weakest > 0.18 - 1e-3,
        "the hard limit should be active: {weakest}"
    );
}

#[test]
fn the_plan_starts_at_the_current_state() {
    // One plan from a state off the nominal.
    let mut mpc = DmpMpc::new(demo_dmp(), wide_config()).unwrap();
    let mut current = Sample::zeros(3);
    mpc.nominal_mut().eval(0.3, 1.0 / TAU, 0.0, &mut current);
    for d in 0..3 {
        current.y[d] += [0.01, -0.02, 0.005][d];
        current.yd[d] += [0.02, 0.03, -0.03][d];
    }
    assert!(mpc.plan(0.3, TAU, &current).is_solved());
    let mut s = Sample::zeros(3);
    mpc.eval(0.3, 1.0 / TAU, 0.0, &mut s);
    let mut worst: f64 = 0.0;
    for d in 0..3 {
        worst = worst
            .max((s.y[d] - current.y[d]).abs())
            .max((s.yd[d] - current.yd[d]).abs());
    }
    // And every replan of a motion under active limits.
    let (dmp, config) = far_goal_config();
    let mut mpc = DmpMpc::new(dmp, config).unwrap();
    let mut worst_loop: f64 = 0.0;
    run(
        &mut mpc,
        |_, _| {},
        |current, start, _| {
            for d in 0..3 {
                worst_loop = worst_loop
                    .max((start.y[d] - current.y[d]).abs())
                    .max((start.yd[d] - current.yd[d]).abs());
            }
        },
    );
    eprintln!("|plan(x₀) − current|: single plan {worst:e}, receding loop {worst_loop:e}");
    assert!(worst <= 1e-6 && worst_loop <= 1e-6, "{worst} {worst_loop}");
    assert_eq!(mpc.failures(), 0);
}

#[test]
fn a_failed_solve_keeps_the_last_plan() {
    let (dmp, config) = far_goal_config();
    let mut mpc = DmpMpc::new(dmp, config).unwrap();
    let mut current = Sample::zeros(3);
    mpc.eval(0.2, 1.0 / TAU, 0.0, &mut current);
    assert!(mpc.plan(0.2, TAU, &current).is_solved());
    let phases = [0.2, 0.21, 0.25, 0.3, 0.5, 0.9];
    let before: Vec<Sample> = phases
        .iter()
        .map(|&x| {
            let mut s = Sample::zeros(3);
            mpc.eval(x, 1.0 / TAU, 0.0, &mut s);
            s
        })
        .collect();
    // The robot was pushed 0.5 past the upper position limit: with |ẏ| ≤ 0.25 it cannot
    // be back inside within the first 2 ms substep.
    mpc.eval(0.21, 1.0 / TAU, 0.0, &mut current);
    current.y[0] = 1.5;
    let status = mpc.plan(0.21, TAU, &current);
    assert_eq!(
        status,
        MpcStatus::KeptLastPlan {
            reason: MpcFailure::Infeasible
        }
    );
    // Bad input is refused the same way.
    let mut nan = current.clone();
    nan.yd[1] = f64::NAN;
    let invalid = MpcStatus::KeptLastPlan {
        reason: MpcFailure::InvalidInput,
    };
    assert_eq!(mpc.plan(0.21, TAU, &nan), invalid);
    assert_eq!(mpc.plan(0.21, 0.0, &before[1]), invalid);
    assert_eq!(mpc.plan(f64::NAN, TAU, &before[1]), invalid);
    assert_eq!((mpc.solves(), mpc.failures()), (1, 4));
    assert_eq!(mpc.last_status(), Some(invalid));
    for (x, old) in phases.iter().zip(&before) {
        let mut s = Sample::zeros(3);
        mpc.eval(*x, 1.0 / TAU, 0.0, &mut s);
        assert!(
            s.y.iter().chain(&s.yd).chain(&s.ydd).all(|v| v.is_finite()),
            "{s:?}"
        );
        assert_eq!(&s, old, "phase {x}");
    }
    // With clarabel alone the infeasibility is found the same way.
    mpc.set_active_set(false);
    assert_eq!(
        mpc.plan(0.21, TAU, &current),
        MpcStatus::KeptLastPlan {
            reason: MpcFailure::Infeasible
        }
    );
}

#[test]
fn bad_configurations_are_errors() {
    let make = |f: &dyn Fn(&mut MpcConfig)| {
        let mut config = far_goal_config().1;
        config.soft = limits([0.9, 0.9, 0.12], [0.2, 0.4, 0.4], [0.9, 0.9, 0.9]);
        if let Some((lo, _)) = config.soft.position.as_mut() {
            lo.copy_from_slice(&[0.0, -0.9, -0.04]);
        }
        f(&mut config);
        DmpMpc::new(demo_dmp(), config)
    };
    assert!(make(&|_| {}).is_ok());
    let err = make(&|c| {
        if let Some((lo, _)) = c.hard.velocity.as_mut() {
            lo[1] = 0.6;
        }
    })
    .unwrap_err();
    assert!(
        matches!(
            err,
            MpcError::Inverted {
                kind: "hard",
                order: Order::Velocity,
                dof: 1,
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "hard velocity limits of DoF 1: [0.6, 0.5] is not an interval"
    );
    let err = make(&|c| {
        if let Some((lo, hi)) = c.soft.position.as_mut() {
            lo.pop();
            hi.pop();
        }
    })
    .unwrap_err();
    assert_eq!(
        err,
        MpcError::WrongDof {
            kind: "soft",
            order: Order::Position,
            expected: 3,
            got: 2
        }
    );
    assert_eq!(make(&|c| c.horizon = 0).unwrap_err(), MpcError::ZeroHorizon);
    // Soft acceleration 0.9 is inside the hard 1.0; 1.1 is not.
    let err = make(&|c| {
        if let Some((_, hi)) = c.soft.acceleration.as_mut() {
            hi[2] = 1.1;
        }
    })
    .unwrap_err();
    assert!(
        matches!(
            err,
            MpcError::SoftOutsideHard {
                order: Order::Acceleration,
                dof: 2,
                ..
            }
        ),
        "{err}"
    );
    for (name, f) in [
        (
            "step",
            &(|c: &mut MpcConfig| c.step = 0.0) as &dyn Fn(&mut MpcConfig),
        ),
        ("lambda", &|c: &mut MpcConfig| c.lambda = 1.5),
        ("slack_weight", &|c: &mut MpcConfig| c.slack_weight = 0.0),
        ("ridge", &|c: &mut MpcConfig| c.ridge = f64::NAN),
        ("final_tolerance", &|c: &mut MpcConfig| {
            c.final_tolerance = -1.0
        }),
        ("substeps", &|c: &mut MpcConfig| c.substeps = 0),
    ] {
        let err = make(f).unwrap_err();
        assert!(
            matches!(err, MpcError::BadParameter { name: n, .. } if n == name),
            "{name}: {err}"
        );
    }
    let err = make(&|c| {
        if let Some((lo, _)) = c.hard.position.as_mut() {
            lo[0] = f64::NAN;
        }
    })
    .unwrap_err();
    assert!(matches!(err, MpcError::Inverted { dof: 0, .. }), "{err}");
}

/// ½zᵀPz of the last solution (the QP's objective).
fn objective(mpc: &DmpMpc) -> f64 {
    let (w, dof) = (mpc.window, mpc.dof);
    let mut cost = 0.0;
    for d in 0..dof {
        let z = &mpc.ws.x[d * w..(d + 1) * w];
        for i in 0..w {
            for j in 0..w {
                let g = if i <= j {
                    mpc.ws.gram[j * w + i]
                } else {
                    mpc.ws.gram[i * w + j]
                };
                cost += z[i] * g * z[j];
            }
            cost += mpc.config.ridge * z[i] * z[i];
        }
    }
    cost + mpc.config.slack_weight * mpc.ws.x[dof * w..].iter().map(|s| s * s).sum::<f64>()
}

/// The active-set optimum is clarabel's, on every plan of a motion with active hard and
/// soft limits (both fed the same state).
#[test]
fn active_set_optimum_matches_clarabel() {
    let (dmp, mut config) = far_goal_config();
    config.soft = limits([0.95, 0.9, 0.12], [0.22, 0.4, 0.4], [0.9, 0.9, 0.9]);
    if let Some((lo, _)) = config.soft.position.as_mut() {
        lo.copy_from_slice(&[0.0, -0.9, -0.04]);
    }
    let mut warm = DmpMpc::new(dmp.clone(), config.clone()).unwrap();
    let mut cold = DmpMpc::new(dmp, config).unwrap();
    cold.set_active_set(false);
    let (mut current, mut a, mut b) = (Sample::zeros(3), Sample::zeros(3), Sample::zeros(3));
    let (mut worst_cost, mut worst_y, mut steps) = (0.0_f64, 0.0_f64, 0);
    for i in 0..=100 {
        let x = i as f64 / 100.0;
        warm.eval(x, 1.0 / TAU, 0.0, &mut current);
        let sa = warm.plan(x, TAU, &current);
        let sb = cold.plan(x, TAU, &current);
        assert!(matches!(sa, MpcStatus::ActiveSet { .. }), "{x}: {sa:?}");
        assert!(matches!(sb, MpcStatus::Solved { .. }), "{x}: {sb:?}");
        if let MpcStatus::ActiveSet { steps: s } = sa {
            steps = steps.max(s);
        }
        let (ca, cb) = (objective(&warm), objective(&cold));
        // clarabel's duality gap tolerance is 1e-8, absolute and relative.
        worst_cost = worst_cost.max((ca - cb).abs() / (1e-2 + cb.abs()));
        assert!(
            ca <= cb * (1.0 + 1e-6) + 1e-12,
            "{x}: {ca} vs clarabel {cb}"
        );
        for &xk in warm.horizon_points().to_vec().iter() {
            warm.eval(xk, 1.0 / TAU, 0.0, &mut a);
            cold.eval(xk, 1.0 / TAU, 0.0, &mut b);
            for d in 0..3 {
                worst_y = worst_y.max((a.y[d] - b.y[d]).abs());
            }
        }
    }
    eprintln!(
        "cost difference / (0.01 + cost) ≤ {worst_cost:e}; |y_active set − y_clarabel| ≤ {worst_y:e}; \
         ≤ {steps} steps; clarabel calls of the active-set MPC: {}",
        warm.clarabel_calls()
    );
    assert!(worst_cost <= 1e-6, "{worst_cost}");
    assert!(worst_y <= 1e-4, "{worst_y}");
    assert_eq!(warm.clarabel_calls(), 0);
}

/// A new goal mid-motion: nothing changes until the next plan, which starts where the robot
/// is and ends at the new goal; a shorter duration (a longer horizon in phase) widens the
/// window and the limits still hold.
#[test]
fn goal_and_duration_change_at_run_time() {
    let (dmp, config) = far_goal_config();
    let hard = config.hard.clone();
    let mut mpc = DmpMpc::new(dmp, config).unwrap();
    let (mut current, mut s) = (Sample::zeros(3), Sample::zeros(3));
    let (mut x, mut t, mut tau) = (0.0_f64, 0.0_f64, TAU);
    let (mut worst, mut window, mut jumps) = ([0.0_f64; 3], 0, 0.0_f64);
    let mut next_plan = 0.0;
    while x < 1.0 {
        if t >= next_plan - 1e-9 {
            // The robot's state, at the phase rate it has been moving with.
            mpc.eval(x, 1.0 / tau, 0.0, &mut current);
            if (t - 2.0).abs() < 1e-6 {
                // New goal for DoF 1 and a faster rest of the motion.
                mpc.nominal_mut().set_goal(&[1.3, -0.3, 0.0]);
                mpc.eval(x, 1.0 / tau, 0.0, &mut s);
                assert_eq!(s, current, "the plan must not change before replanning");
                window = mpc.window();
                tau = 3.5;
            }
            let status = mpc.plan(x, tau, &current);
            assert!(status.is_solved(), "x {x}: {status:?}");
            mpc.eval(x, 1.0 / tau, 0.0, &mut s);
            for d in 0..3 {
                jumps = jumps.max((s.y[d] - current.y[d]).abs());
                jumps = jumps.max((s.yd[d] - current.yd[d]).abs());
            }
            next_plan += mpc.config().step;
        }
        mpc.eval(x, 1.0 / tau, 0.0, &mut s);
        let e = excess(&hard, &s);
        for o in 0..3 {
            worst[o] = worst[o].max(e[o]);
        }
        t += DT;
        x = (x + DT / tau).min(1.0);
    }
    mpc.eval(1.0, 1.0 / tau, 0.0, &mut s);
    eprintln!(
        "window {window} → {}; excess {worst:?}; jumps {jumps:e}; end {:?}",
        mpc.window(),
        s.y
    );
    assert!(mpc.window() > window, "{} vs {window}", mpc.window());
    assert!(worst.iter().all(|e| *e <= 1e-6), "{worst:?}");
    assert!(jumps <= 1e-6, "{jumps}");
    assert!((s.y[1] + 0.3).abs() < 2e-3, "{:?}", s.y);
}

/// A step whose phase increment is infinite (1e305 s, once an index out of bounds in
/// `try_plan`) is refused by `new`, and so is a plan too large to build (a 1e4 s step at a
/// 2 ms tick asked for 960 MB).
#[test]
fn absurd_steps_and_plans_are_errors_not_panics() {
    let (dmp, config) = far_goal_config();
    let err = DmpMpc::new(
        dmp.clone(),
        MpcConfig {
            step: 1e305,
            ..config.clone()
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            MpcError::BadParameter {
                name: "horizon × step",
                ..
            }
        ),
        "{err}"
    );
    let err = DmpMpc::new(
        dmp.clone(),
        MpcConfig {
            step: 1.0,
            substeps: 5_000_000,
            ..config.clone()
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            MpcError::BadParameter {
                name: "plan points",
                ..
            }
        ),
        "{err}"
    );
    // Within the limits the MPC plans at a tiny τ (an infinite phase rate) without panicking.
    let mut mpc = DmpMpc::new(
        dmp,
        MpcConfig {
            step: MAX_LOOKAHEAD_S / config.horizon as f64,
            ..config
        },
    )
    .unwrap();
    let start = Sample {
        y: vec![0.3, -0.1, 0.0],
        yd: vec![0.0; 3],
        ydd: vec![0.0; 3],
    };
    for tau in [5.0, 1e-300] {
        let _ = mpc.plan(0.0, tau, &start);
    }
}
