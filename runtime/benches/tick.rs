#![allow(clippy::expect_used)]
//! One full control tick for the thesis's Tables 3.2, 3.3 and 3.4 on the bundled TIAGo, with the
//! joint limits far (home posture, reachable goal) and near (arm_6 1 mrad from its upper limit,
//! goal pushing it outward, so the joint-limit rows are active and clarabel solves).
//!
//! Each measured iteration is an episode of 250 ticks (0.5 s at 500 Hz) of a freshly built
//! controller driving a kinematic robot through the product's loop, `Runner::step_into` on one kept record, as `Runner::run` runs it (the tick, its
//! typed record, the command and the robot's step, as `taskc run` does); criterion reports
//! per-episode time (divide by 250).
//! After criterion, a plain pass times every tick of 20 episodes and prints the per-tick median,
//! p99 and max, and how many ticks needed clarabel.
//!
//! The code-built hierarchies use the default composition (`Objective::Coupled`).
//!
//! A second group times the controllers `taskc run` synthesizes from `examples/table_3_*.task`
//! (the taught grasp DMP, DMP-MPC replanning every 50 ms), 2500 ticks (5 s) per episode: as
//! written (the tables name `objective thesis`) and, marked `+coupled`, with the default
//! composition instead.
//!
//! `cargo bench -p taskc-runtime --bench tick`

use std::time::Instant;

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::UnitQuaternion;
use taskc_runtime::KinematicRobot;
use taskc_runtime::controller::ControllerConfig;
use taskc_runtime::qp::QpStatus;
use taskc_runtime::runner::{Runner, TickRecord};
use taskc_runtime::specs::{Table, tiago_controller};
use taskc_stdlib::tiago;

const EPISODE: usize = 250;

thread_local! {
    static ACTIVE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// The loop and the one record it refills every tick, as `Runner::run` (so `taskc run`) keeps it.
type Loop = (Runner<KinematicRobot>, TickRecord);

fn setup(table: Table, near: bool) -> Loop {
    let mut q0 = tiago::HOME;
    if near {
        q0[6] = 1.41372 - 1e-3; // arm_6 next to its upper limit
    }
    let (goal_p, goal_q) = taskc_runtime::specs::goal_from_home(
        table,
        &q0,
        UnitQuaternion::from_euler_angles(0.0, 0.4, 0.3),
    )
    .expect("goal");
    let controller = tiago_controller(table, &q0, goal_p, goal_q, ControllerConfig::default())
        .expect("controller");
    let robot =
        KinematicRobot::new(tiago::JOINTS.map(String::from).to_vec(), &q0, 0.002).expect("robot");
    (
        Runner::new(controller, robot).expect("runner"),
        TickRecord::default(),
    )
}

/// One tick of the loop; whether clarabel solved its QP.
fn step((runner, record): &mut Loop) -> bool {
    runner.step_into(record).expect("tick");
    assert!(runner.stopped().is_none(), "{:?}", runner.stopped());
    let solved = matches!(record.qp, QpStatus::Solved { .. });
    if let QpStatus::ActiveSet { .. } = record.qp {
        ACTIVE.with(|a| a.set(a.get() + 1));
    }
    solved
}

const CASES: [(&str, Table); 3] = [
    ("3.2", Table::T3_2),
    ("3.3", Table::T3_3),
    ("3.4", Table::T3_4),
];

fn tick(c: &mut Criterion) {
    let mut group = c.benchmark_group("episode_250_ticks");
    group.sample_size(30);
    for (name, table) in CASES {
        for near in [false, true] {
            let label = if near { "limits-near" } else { "limits-far" };
            group.bench_function(BenchmarkId::new(name, label), |b| {
                b.iter_batched_ref(
                    || setup(table, near),
                    |runner| {
                        for _ in 0..EPISODE {
                            step(runner);
                        }
                    },
                    BatchSize::LargeInput,
                )
            });
        }
    }
    group.finish();

    println!("\nper tick (20 episodes × {EPISODE} ticks each):");
    println!(
        "{:<5} {:<7} {:>10} {:>10} {:>10} {:>16} {:>16}",
        "table", "limits", "median µs", "p99 µs", "max µs", "active-set ticks", "clarabel ticks"
    );
    for (name, table) in CASES {
        for near in [false, true] {
            let mut times = Vec::with_capacity(20 * EPISODE);
            let mut solved = 0;
            ACTIVE.with(|a| a.set(0));
            for _ in 0..20 {
                let mut runner = setup(table, near);
                for _ in 0..EPISODE {
                    let t0 = Instant::now();
                    let s = step(&mut runner);
                    times.push(t0.elapsed().as_secs_f64() * 1e6);
                    solved += usize::from(s);
                }
            }
            times.sort_by(f64::total_cmp);
            let pct = |p: f64| times[((times.len() as f64 - 1.0) * p).round() as usize];
            println!(
                "{:<5} {:<7} {:>10.1} {:>10.1} {:>10.1} {:>16} {:>16}",
                name,
                if near { "near" } else { "far" },
                pct(0.5),
                pct(0.99),
                times[times.len() - 1],
                format!("{}/{}", ACTIVE.with(|a| a.get()), times.len()),
                format!("{solved}/{}", times.len())
            );
        }
    }
}

const SPECS: [&str; 4] = ["table_3_2", "table_3_3", "table_3_4", "table_3_4_soft"];
const SPEC_EPISODE: usize = 2500;

/// The program of `examples/NAME.task` and its DMPs.
fn load(
    name: &str,
) -> (
    taskc_lang::ir::Program,
    Vec<taskc_runtime::dmp::library::Primitive>,
) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let text = std::fs::read_to_string(root.join(format!("{name}.task"))).expect("spec");
    let (program, diags) = taskc_lang::compile(0, &text);
    assert!(diags.is_empty(), "{diags:?}");
    let program = program.expect("program");
    let dmps = program
        .dmps
        .iter()
        .map(|d| {
            taskc_runtime::dmp::library::load_taught(&root.join(&d.path))
                .expect("dmp")
                .1
                .into_primitive()
        })
        .collect();
    (program, dmps)
}

fn synthesized(
    program: &taskc_lang::ir::Program,
    dmps: &[taskc_runtime::dmp::library::Primitive],
) -> Loop {
    let s = taskc_runtime::synth::synthesize(
        program,
        &taskc_runtime::synth::Inputs {
            urdf: tiago::URDF,
            dmps,
            objects: &[],
            q0: &tiago::HOME,
        },
    )
    .expect("synthesis");
    let robot = KinematicRobot::new(
        tiago::JOINTS.map(String::from).to_vec(),
        &tiago::HOME,
        0.002,
    )
    .expect("robot");
    (
        Runner::from_synthesized(s, robot).expect("runner"),
        TickRecord::default(),
    )
}

fn specs(c: &mut Criterion) {
    let mut loaded: Vec<(String, _)> = SPECS.iter().map(|n| (n.to_string(), load(n))).collect();
    for n in &SPECS[..3] {
        let (mut program, dmps) = load(n);
        program.run.objective = taskc_lang::ir::Objective::Coupled;
        loaded.push((format!("{n}+coupled"), (program, dmps)));
    }
    let mut group = c.benchmark_group("spec_episode_2500_ticks");
    group.sample_size(10);
    for (name, (program, dmps)) in &loaded {
        group.bench_function(name.as_str(), |b| {
            b.iter_batched_ref(
                || synthesized(program, dmps),
                |runner| {
                    for _ in 0..SPEC_EPISODE {
                        step(runner);
                    }
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
    println!("\nper tick of the synthesized specs (5 episodes × {SPEC_EPISODE} ticks):");
    println!(
        "{:<24} {:>10} {:>10} {:>10}",
        "spec", "median µs", "p99 µs", "max µs"
    );
    for (name, (program, dmps)) in &loaded {
        let mut times = Vec::with_capacity(5 * SPEC_EPISODE);
        for _ in 0..5 {
            let mut runner = synthesized(program, dmps);
            for _ in 0..SPEC_EPISODE {
                let t0 = Instant::now();
                step(&mut runner);
                times.push(t0.elapsed().as_secs_f64() * 1e6);
            }
        }
        times.sort_by(f64::total_cmp);
        let pct = |p: f64| times[((times.len() as f64 - 1.0) * p).round() as usize];
        println!(
            "{:<24} {:>10.1} {:>10.1} {:>10.1}",
            name,
            pct(0.5),
            pct(0.99),
            times[times.len() - 1]
        );
    }
}

criterion_group!(benches, tick, specs);
criterion_main!(benches);
