//! A 10 s run of Table 3.3 at 500 Hz on the bundled TIAGo in MuJoCo (physics at 2 ms): the
//! controller, the servos and the physics together (target ≥ 20× faster than real time).
//!
//! Two versions: `table_3_3_spec` is what `taskc run examples/table_3_3.task` runs (the spec
//! compiled, its controller synthesized from the IR, the taught grasp DMP under DMP-MPC);
//! `table_3_3_code` is the hierarchy built in code toward a fixed goal pose (no DMP).
//!
//! `mujoco_alone_table_3_3` is the baseline (issue 17: the run within 10 % of MuJoCo stepping
//! alone): the same model, scene, start and settle, and per tick the spec run's own command
//! written into `ctrl` and one bare `mj_step`, so MuJoCo steps through the run's states.
//! `benches/mujoco/run.sh` compares `taskc run` itself (README there).
//!
//! `cargo bench -p taskc-sims --bench run`

#![allow(clippy::expect_used)]

use std::ops::ControlFlow;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use taskc_runtime::controller::ControllerConfig;
use taskc_runtime::dmp::library;
use taskc_runtime::hold_posture;
use taskc_runtime::runner::Runner;
use taskc_runtime::specs::{Table, tiago_controller};
use taskc_runtime::synth::{Inputs, synthesize};
use taskc_sims::{ModelSource, Scene, Simulation};
use taskc_stdlib::tiago;

/// The program of `examples/table_3_3.task`.
fn spec_program() -> taskc_lang::ir::Program {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join("examples/table_3_3.task")).expect("spec");
    let (program, diags) = taskc_lang::compile(0, &text);
    assert!(diags.is_empty(), "{diags:?}");
    program.expect("program")
}

/// The simulated robot as `taskc run` has it before the controller starts: at the spec's
/// `run { start … }`, settled there for 0.5 s.
fn settled(program: &taskc_lang::ir::Program) -> Simulation {
    let start = program.run.start.clone().expect("start");
    let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Grasp).expect("model");
    sim.set_joint_positions(&start);
    hold_posture(&mut sim, &start, 0.5).expect("settle");
    sim
}

/// The controller of `examples/table_3_3.task`, synthesized as `taskc run` does (after the same
/// 0.5 s settle at its start).
fn setup_spec() -> Runner<Simulation> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let program = spec_program();
    let dmps: Vec<_> = program
        .dmps
        .iter()
        .map(|d| {
            library::load_taught(&root.join("examples").join(&d.path))
                .expect("dmp")
                .1
                .into_primitive()
        })
        .collect();
    let sim = settled(&program);
    let q0 = taskc_runtime::PhysicalRobot::state(&sim).q.clone();
    let s = synthesize(
        &program,
        &Inputs {
            urdf: tiago::URDF,
            dmps: &dmps,
            objects: &[],
            q0: &q0,
        },
    )
    .expect("synthesis");
    Runner::from_synthesized(s, sim)
        .expect("runner")
        .with_duration(10.0)
}

fn setup() -> Runner<Simulation> {
    let (goal_p, goal_q) = taskc_runtime::specs::goal_from_home(
        Table::T3_3,
        &tiago::HOME,
        taskc_runtime::specs::tilted_turn(),
    )
    .expect("goal");
    let controller = tiago_controller(
        Table::T3_3,
        &tiago::HOME,
        goal_p,
        goal_q,
        ControllerConfig::default(),
    )
    .expect("controller");
    let sim = Simulation::load(&ModelSource::Bundled, Scene::Grasp).expect("model");
    Runner::new(controller, sim)
        .expect("runner")
        .with_duration(10.0)
}

/// The commands of the spec's run (per tick the virtual positions it commands), recorded once.
fn spec_commands() -> Vec<Vec<f64>> {
    let mut runner = setup_spec();
    let mut q_virtual = Vec::new();
    let stats = runner.run(|r| {
        q_virtual.push(r.q_virtual.clone());
        ControlFlow::Continue(())
    });
    assert_eq!(stats.stopped, None, "the run stopped early");
    // The command of tick k is the virtual position tick k + 1 starts from.
    q_virtual.remove(0);
    q_virtual.push(runner.controller().output().q.clone());
    q_virtual
}

/// The whole run; a stop is a failure of the bench.
fn run(runner: &mut Runner<Simulation>) -> taskc_runtime::runner::RunStats {
    let stats = runner.run(|_| ControlFlow::Continue(()));
    assert_eq!(stats.stopped, None, "the run stopped early");
    stats
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("run");
    group.sample_size(10);
    group.bench_function("table_3_3_spec_10s_500Hz_mujoco", |b| {
        b.iter_batched_ref(setup_spec, run, BatchSize::LargeInput)
    });
    group.bench_function("table_3_3_code_10s_500Hz_mujoco", |b| {
        b.iter_batched_ref(setup, run, BatchSize::LargeInput)
    });
    let commands = spec_commands();
    let program = spec_program();
    group.bench_function("mujoco_alone_table_3_3_10s", |b| {
        b.iter_batched_ref(
            || settled(&program),
            |sim| {
                for q in &commands {
                    taskc_runtime::PhysicalRobot::command_positions(sim, q).expect("command");
                    sim.step_mujoco_only();
                }
            },
            BatchSize::LargeInput,
        )
    });
    group.finish();
    for (name, make) in [
        ("spec", setup_spec as fn() -> Runner<Simulation>),
        ("code", setup),
    ] {
        let stats = run(&mut make());
        println!(
            "10 s of Table 3.3 ({name}): {:.3} s wall, {:.1}× real time; tick median {:.1} µs, p99 {:.1} µs",
            stats.wall_time,
            stats.real_time_factor(),
            stats.tick_quantile(0.5),
            stats.tick_quantile(0.99)
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
