//! A 10 s run of Table 3.3 at 500 Hz on the bundled TIAGo in MuJoCo (physics at 2 ms): the
//! controller, the servos and the physics together (target ≥ 20× faster than real time).
//!
//! Two versions: `table_3_3_spec` is what `taskc run examples/table_3_3.task` runs (the spec
//! compiled, its controller synthesized from the IR, the taught grasp DMP under DMP-MPC);
//! `table_3_3_code` is the hierarchy built in code toward a fixed goal pose (no DMP).
//!
//! `cargo bench -p taskc-sims --bench run`

#![allow(clippy::expect_used)]

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::{Unit, UnitQuaternion, Vector3};
use taskc_runtime::controller::{Controller, ControllerConfig};
use taskc_runtime::dmp::library;
use taskc_runtime::hold_posture;
use taskc_runtime::run::run;
use taskc_runtime::specs::{Table, tiago_controller};
use taskc_runtime::synth::{Inputs, synthesize};
use taskc_sims::{ModelSource, Scene, Simulation};
use taskc_stdlib::tiago;

/// The controller of `examples/table_3_3.task`, synthesized as `taskc run` does (after the same
/// 0.5 s settle at home).
fn setup_spec() -> (Controller, Simulation) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let spec = root.join("examples/table_3_3.task");
    let text = std::fs::read_to_string(&spec).expect("spec");
    let (program, diags) = taskc_lang::compile(0, &text);
    assert!(diags.is_empty(), "{diags:?}");
    let program = program.expect("program");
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
    let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Grasp).expect("model");
    hold_posture(&mut sim, &tiago::HOME, 0.5).expect("settle");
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
    (s.controller, sim)
}

fn setup() -> (Controller, Simulation) {
    let probe = tiago_controller(
        Table::T3_3,
        &tiago::HOME,
        Vector3::zeros(),
        UnitQuaternion::identity(),
        ControllerConfig::default(),
    )
    .expect("controller");
    let home = probe.virtual_frames()[0].pose;
    let goal_p = home.translation.vector + Vector3::new(0.20, -0.10, -0.15);
    let goal_q =
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(Vector3::new(0.3, 1.0, -0.4)), 0.5)
            * home.rotation;
    let controller = tiago_controller(
        Table::T3_3,
        &tiago::HOME,
        goal_p,
        goal_q,
        ControllerConfig::default(),
    )
    .expect("controller");
    let sim = Simulation::load(&ModelSource::Bundled, Scene::Grasp).expect("model");
    (controller, sim)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("run");
    group.sample_size(10);
    group.bench_function("table_3_3_spec_10s_500Hz_mujoco", |b| {
        b.iter_batched_ref(
            setup_spec,
            |(controller, sim)| run(controller, sim, 0.002, 10.0, |_, _| {}).expect("run"),
            BatchSize::LargeInput,
        )
    });
    group.bench_function("table_3_3_code_10s_500Hz_mujoco", |b| {
        b.iter_batched_ref(
            setup,
            |(controller, sim)| run(controller, sim, 0.002, 10.0, |_, _| {}).expect("run"),
            BatchSize::LargeInput,
        )
    });
    group.finish();
    for (name, make) in [
        ("spec", setup_spec as fn() -> (Controller, Simulation)),
        ("code", setup),
    ] {
        let (mut controller, mut sim) = make();
        let stats = run(&mut controller, &mut sim, 0.002, 10.0, |_, _| {}).expect("run");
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
