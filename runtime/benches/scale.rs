#![allow(clippy::expect_used)]
//! What synthesis and the tick cost per task: generated specs of 10, 100 and 1000 tasks on the
//! bundled TIAGo (8 DoF) driven as a kinematic robot through `Runner::step`, as `taskc run
//! --model kinematic` does.
//!
//! The spec: a Cartesian position task on top, then one-joint position tasks (joint `i mod 8`,
//! a constant reference, `gains D 20, K 10`), ordered as one strict chain in declaration order
//! (`chain`) or by one `priority a > b` line per neighbour pair (`lines`); composed by the
//! default objective (`coupled`) or the thesis's QP over q̇′ = [q̇′₁ … q̇′ₙₜ] (`thesis`).
//!
//! Groups: `synthesize/N` (IR → controller, the compile excluded; the chain) and
//! `tick/OBJECTIVE/SHAPE/N` (one tick of a running controller, as `Runner::step`). After criterion, a plain pass prints the per-tick median over
//! 200 ticks per case, for `runtime/README.md`.
//!
//! `cargo bench -p taskc-runtime --bench scale`

use std::fmt::Write as _;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use taskc_lang::ir::{Objective, Program};
use taskc_runtime::KinematicRobot;
use taskc_runtime::runner::Runner;
use taskc_runtime::synth::{Inputs, Synthesized, synthesize};
use taskc_stdlib::tiago;

const SIZES: [usize; 3] = [10, 100, 1000];

/// How the tasks are ordered: one chain (`priority reach > t1 > t2 > …`: every task below all
/// the tasks before it), or a `priority` line per neighbour pair (`reach > t1`, `t1 > t2`, …:
/// every task below the one before it only).
#[derive(Clone, Copy)]
enum Shape {
    Chain,
    Lines,
}

/// The spec of `n` tasks, compiled.
fn program(n: usize, shape: Shape, objective: Objective) -> Program {
    let mut s = String::from("use std::tiago\n");
    s += "task reach: cartesian.position { axes world.xyz  source init  gains D 20, K 100 }\n";
    for i in 1..n {
        let j = tiago::JOINTS[i % tiago::JOINTS.len()];
        let _ = writeln!(
            s,
            "task t{i}: joint.position {{ axes joints[{j}]  source 0.1 rad  gains D 20, K 10 }}"
        );
    }
    let names: Vec<String> = std::iter::once("reach".to_string())
        .chain((1..n).map(|i| format!("t{i}")))
        .collect();
    match shape {
        Shape::Chain => {
            let _ = writeln!(s, "priority {}", names.join(" > "));
        }
        Shape::Lines => {
            for w in names.windows(2) {
                let _ = writeln!(s, "priority {} > {}", w[0], w[1]);
            }
        }
    }
    s += "run { rate 500 Hz }\n";
    let (program, diags) = taskc_lang::compile(0, &s);
    assert!(diags.iter().all(|d| !d.is_error()), "{diags:?}");
    let mut program = program.expect("program");
    program.run.objective = objective;
    program
}

fn synthesized(program: &Program) -> Synthesized {
    synthesize(
        program,
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0: &tiago::HOME,
        },
    )
    .expect("synthesis")
}

fn runner(program: &Program) -> Runner<KinematicRobot> {
    let robot = KinematicRobot::new(
        tiago::JOINTS.map(String::from).to_vec(),
        &tiago::HOME,
        0.002,
    )
    .expect("robot");
    let mut r = Runner::from_synthesized(synthesized(program), robot).expect("runner");
    // Past the first ticks (buffers sized on first use, the first active sets).
    for _ in 0..20 {
        r.step().expect("tick");
    }
    r
}

const CASES: [(&str, Shape, Objective); 3] = [
    ("coupled/chain", Shape::Chain, Objective::Coupled),
    ("coupled/lines", Shape::Lines, Objective::Coupled),
    ("thesis/chain", Shape::Chain, Objective::Thesis),
];

fn scale(c: &mut Criterion) {
    let mut group = c.benchmark_group("synthesize");
    group.sample_size(10);
    for n in SIZES {
        let p = program(n, Shape::Chain, Objective::Coupled);
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter(|| synthesized(&p))
        });
    }
    group.finish();
    for (name, shape, objective) in CASES {
        let mut group = c.benchmark_group(format!("tick/{name}"));
        group.sample_size(10);
        for n in SIZES {
            let mut r = runner(&program(n, shape, objective));
            group.bench_function(BenchmarkId::from_parameter(n), |b| {
                b.iter(|| {
                    r.step().expect("tick");
                })
            });
        }
        group.finish();
    }

    println!("\nmedian of 200 ticks (synthesis: of 5 runs):");
    println!(
        "{:>6} {:>14} {:>16} {:>16} {:>16}",
        "tasks", "synthesis ms", "coupled/chain µs", "coupled/lines µs", "thesis/chain µs"
    );
    for n in SIZES {
        let p = program(n, Shape::Chain, Objective::Coupled);
        let mut synth: Vec<f64> = (0..5)
            .map(|_| {
                let t0 = Instant::now();
                let s = synthesized(&p);
                let t = t0.elapsed().as_secs_f64() * 1e3;
                drop(s);
                t
            })
            .collect();
        synth.sort_by(f64::total_cmp);
        let ticks = CASES.map(|(_, shape, objective)| {
            let mut r = runner(&program(n, shape, objective));
            let mut times: Vec<f64> = (0..200)
                .map(|_| {
                    let t0 = Instant::now();
                    r.step().expect("tick");
                    t0.elapsed().as_secs_f64() * 1e6
                })
                .collect();
            times.sort_by(f64::total_cmp);
            times[times.len() / 2]
        });
        let [chain, lines, thesis] = ticks;
        println!(
            "{n:>6} {:>14.2} {chain:>16.1} {lines:>16.1} {thesis:>16.1}",
            synth[2]
        );
    }
}

criterion_group!(benches, scale);
criterion_main!(benches);
