#![allow(clippy::expect_used)]
//! One DMP-MPC [`DmpMpc::plan`] call (thesis 2.2.4) for 3 DoF, horizon 10, T_s = 50 ms, 25
//! substeps, with hard position and velocity limits the nominal breaks (a far goal for DoF 0, a
//! bump capped for DoF 2) and soft limits inside them, so constraints and slacks are active.
//!
//! Steady state: the solver is built before measuring; each iteration replans at the next phase
//! (x advances by T_s/τ, the "robot" follows the plan exactly), wrapping to the start at the end.
//! After criterion, a plain pass times every plan of 10 full motions and prints the median, p99
//! and max, how many calls kept the last plan and how many needed clarabel; a second pass does
//! one motion with the active-set solver off (clarabel alone) for comparison. A third pass
//! prepares each plan ahead ([`DmpMpc::prepare`], as `DmpMpcSource` does on the ticks before a
//! replan) and times every part ([`DmpMpc::prepare_part`]) and the plan call that uses them.
//!
//! `cargo bench -p taskc-runtime --bench dmp_mpc`

use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use taskc_runtime::dmp::mpc::{DmpMpc, Limits, MpcConfig};
use taskc_runtime::dmp::{Dmp, FitOptions, Sample};

const TAU: f64 = 5.0;

fn mpc() -> DmpMpc {
    let times: Vec<f64> = (0..=2500).map(|k| k as f64 * 0.002).collect();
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
    let mut dmp = Dmp::fit(&times, &values, FitOptions::default()).expect("fit");
    dmp.set_goal(&[1.3, 0.1, 0.0]);
    let pair = |lo: [f64; 3], hi: [f64; 3]| Some((lo.to_vec(), hi.to_vec()));
    let hard = Limits {
        position: pair([0.0, -1.0, -0.05], [1.0, 1.0, 0.15]),
        velocity: pair([-0.25, -0.5, -0.5], [0.25, 0.5, 0.5]),
        acceleration: pair([-1.0; 3], [1.0; 3]),
    };
    let soft = Limits {
        position: pair([0.0, -0.9, -0.04], [0.95, 0.9, 0.12]),
        velocity: pair([-0.22, -0.4, -0.4], [0.22, 0.4, 0.4]),
        acceleration: None,
    };
    let config = MpcConfig {
        soft,
        hard,
        ..MpcConfig::default()
    };
    DmpMpc::new(dmp, config).expect("config")
}

/// The receding loop's state: phase and the robot's state (= the plan at the phase).
struct Loop {
    mpc: DmpMpc,
    x: f64,
    current: Sample,
}

impl Loop {
    fn new(active_set: bool) -> Self {
        let mut l = Loop {
            mpc: mpc(),
            x: 0.0,
            current: Sample::zeros(3),
        };
        l.mpc.set_active_set(active_set);
        l.step(); // sizes the buffers (and builds clarabel when it is used)
        l
    }

    /// One replan at the current phase, then advance one step.
    fn step(&mut self) -> bool {
        self.mpc.eval(self.x, 1.0 / TAU, 0.0, &mut self.current);
        let solved = self.mpc.plan(self.x, TAU, &self.current).is_solved();
        let dx = self.mpc.config().step / TAU;
        self.x += dx;
        if self.x > 1.0 + 1e-9 {
            // A new motion, from the plan's own start.
            self.x = 0.0;
        }
        solved
    }
}

/// Times `calls` plans; prints median, p99, max.
fn plain_pass(label: &str, active_set: bool, calls: usize) {
    let mut l = Loop::new(active_set);
    let mut times = Vec::with_capacity(calls);
    let mut kept = 0;
    for _ in 0..calls {
        let t = Instant::now();
        let solved = l.step();
        times.push(t.elapsed().as_secs_f64() * 1e6);
        kept += usize::from(!solved);
    }
    times.sort_by(f64::total_cmp);
    let at = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
    println!(
        "{label}: median {:.0} µs, p99 {:.0} µs, max {:.0} µs over {} calls \
         ({} kept the last plan, {} clarabel calls; window {} kernels)",
        at(0.5),
        at(0.99),
        at(1.0),
        times.len(),
        kept,
        l.mpc.clarabel_calls(),
        l.mpc.window()
    );
}

/// Times the parts of `calls` plans prepared ahead, and the plan calls that use them.
fn prepared_pass(calls: usize) {
    let mut l = Loop::new(true);
    let (mut parts, mut plans) = (Vec::new(), Vec::with_capacity(calls));
    for _ in 0..calls {
        l.mpc.eval(l.x, 1.0 / TAU, 0.0, &mut l.current);
        l.mpc.prepare(l.x, TAU, &l.current);
        loop {
            let t = Instant::now();
            let more = l.mpc.prepare_part();
            if !more {
                break;
            }
            parts.push(t.elapsed().as_secs_f64() * 1e6);
        }
        let t = Instant::now();
        l.step();
        plans.push(t.elapsed().as_secs_f64() * 1e6);
    }
    let stats = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        format!(
            "median {:.1} µs, p99 {:.1} µs, max {:.1} µs",
            at(0.5),
            at(0.99),
            at(1.0)
        )
    };
    println!(
        "prepared ahead: {} parts ({}), {} plans using them ({}, {} used)",
        parts.len(),
        stats(&mut parts),
        calls,
        stats(&mut plans),
        l.mpc.prepared_plans()
    );
}

fn bench(c: &mut Criterion) {
    let mut l = Loop::new(true);
    c.bench_function("dmp_mpc/plan_3dof_h10_active", |b| {
        b.iter(|| std::hint::black_box(l.step()))
    });
    plain_pass("plan (active set)", true, 10 * 101);
    plain_pass("plan (clarabel alone)", false, 101);
    prepared_pass(10 * 101);
}

criterion_group!(benches, bench);
criterion_main!(benches);
