//! A 10 s run of Table 3.3 at 500 Hz on the bundled TIAGo in MuJoCo (physics at 2 ms): the
//! controller, the servos and the physics together (target ≥ 20× faster than real time).
//!
//! `cargo bench -p taskc-sims --bench run`

#![allow(clippy::expect_used)]

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::{Unit, UnitQuaternion, Vector3};
use taskc_runtime::controller::{Controller, ControllerConfig};
use taskc_runtime::run::run;
use taskc_runtime::specs::{Table, tiago_controller};
use taskc_sims::{ModelSource, Scene, Simulation};
use taskc_stdlib::tiago;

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
    group.bench_function("table_3_3_10s_500Hz_mujoco", |b| {
        b.iter_batched_ref(
            setup,
            |(controller, sim)| run(controller, sim, 0.002, 10.0, |_, _| {}).expect("run"),
            BatchSize::LargeInput,
        )
    });
    group.finish();
    let (mut controller, mut sim) = setup();
    let stats = run(&mut controller, &mut sim, 0.002, 10.0, |_, _| {}).expect("run");
    println!(
        "10 s of Table 3.3: {:.3} s wall, {:.1}× real time; tick median {:.1} µs, p99 {:.1} µs",
        stats.wall_time,
        stats.real_time_factor(),
        stats.tick_quantile(0.5),
        stats.tick_quantile(0.99)
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
