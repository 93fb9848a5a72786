#![allow(clippy::expect_used)]
//! taskc on the peer-comparison problem of issue 17 (`benches/peers/peer.task`,
//! `benches/peers/README.md`): TIAGo's 8 DoF, start at home, `arm_7_link` along a minimum-jerk
//! path to home + (0.10, −0.15, 0.10) m and Rz(30°)·R₀ over 4 s, held 1 s; a posture below; the
//! URDF's limits; 2 ms, 2500 ticks on the kinematic robot.
//!
//! Each measured step is `Runner::step_into` on one record kept from tick to tick, as `Runner::run` (so `taskc run --model kinematic`) runs it: the
//! controller's tick (forward kinematics and Jacobians, the `fn(t)` references, the projector,
//! the composition and its QP), the typed `TickRecord`, the position command and the kinematic
//! robot's step. criterion times whole episodes (divide by 2500); a plain pass then times every
//! tick of `PEER_EPISODES` episodes (default 5) and prints the per-tick median and p99, the end
//! errors and the worst limit excess. With `TASKC_PEER_OUT=DIR` it also writes `DIR/taskc.json`
//! (per-tick times of the last episode, its joint trajectory) for `benches/peers/compare.py`.
//!
//! `cargo bench -p taskc-runtime --bench peer`

use std::fmt::Write as _;
use std::time::Instant;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use taskc_runtime::KinematicRobot;
use taskc_runtime::kinematics::Kinematics;
use taskc_runtime::model::RobotModel;
use taskc_runtime::runner::{Runner, TickRecord};
use taskc_stdlib::tiago;

const TICKS: usize = 2500;
const OFFSET: [f64; 3] = [0.10, -0.15, 0.10];
const YAW: f64 = std::f64::consts::PI / 6.0;
/// `arm_7_link`'s position at home as `peer.task` writes it.
const P0: [f64; 3] = [0.1499951003998625, 0.15697762280047367, 0.5733720263778439];

/// The loop and the one record it refills every tick, as `Runner::run` (and so `taskc run`)
/// keeps it.
type Loop = (Runner<KinematicRobot>, TickRecord);

fn program() -> taskc_lang::ir::Program {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../benches/peers/peer.task");
    let text = std::fs::read_to_string(path).expect("peer.task");
    let (program, diags) = taskc_lang::compile(0, &text);
    assert!(diags.is_empty(), "{diags:?}");
    program.expect("program")
}

fn setup(program: &taskc_lang::ir::Program) -> Loop {
    let s = taskc_runtime::synth::synthesize(
        program,
        &taskc_runtime::synth::Inputs {
            urdf: tiago::URDF,
            dmps: &[],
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

fn hand() -> (Kinematics, Vec<taskc_runtime::JointLimits>) {
    let model = RobotModel::from_urdf_str(tiago::URDF).expect("urdf");
    let chain = model.chain("base_link", "arm_7_link").expect("chain");
    (Kinematics::from_chain(&chain), chain.limits())
}

fn step((runner, record): &mut Loop) -> &[f64] {
    runner.step_into(record).expect("tick");
    assert!(runner.stopped().is_none(), "{:?}", runner.stopped());
    &record.q_virtual
}

fn peer(c: &mut Criterion) {
    let program = program();
    let (kin, limits) = hand();
    let start: Isometry3<f64> = kin.pose(&tiago::HOME).expect("fk");
    let p0 = start.translation.vector;
    assert!(
        (p0 - Vector3::from(P0)).norm() < 1e-12,
        "peer.task's start position {P0:?} is not arm_7_link's at home, {p0:?}"
    );

    let mut group = c.benchmark_group("peer");
    group.sample_size(10);
    group.bench_function("episode_2500_ticks", |b| {
        b.iter_batched_ref(
            || setup(&program),
            |runner| {
                for _ in 0..TICKS {
                    step(runner);
                }
            },
            BatchSize::LargeInput,
        )
    });
    group.finish();

    let episodes: usize = std::env::var("PEER_EPISODES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let mut times = Vec::with_capacity(episodes * TICKS);
    let mut last_ns = Vec::with_capacity(TICKS);
    let mut qs = vec![tiago::HOME.to_vec()];
    for e in 0..episodes.max(1) {
        let mut runner = setup(&program);
        for _ in 0..TICKS {
            let t0 = Instant::now();
            step(&mut runner);
            let dt = t0.elapsed();
            times.push(dt.as_secs_f64() * 1e6);
            if e + 1 == episodes.max(1) {
                last_ns.push(dt.as_nanos());
                qs.push(runner.1.q_virtual.clone());
            }
        }
    }
    times.sort_by(f64::total_cmp);
    let pct = |p: f64| times[((times.len() as f64 - 1.0) * p).round() as usize];

    let q_end = qs.last().expect("q");
    let end = kin.pose(q_end).expect("fk");
    let goal_p = p0 + Vector3::from(OFFSET);
    let goal_q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), YAW) * start.rotation;
    let e_p = (end.translation.vector - goal_p).norm();
    let e_r = end.rotation.angle_to(&goal_q);
    let mut excess: f64 = 0.0;
    for q in &qs {
        for (qi, l) in q.iter().zip(&limits) {
            excess = excess.max(l.lower - qi).max(qi - l.upper);
        }
    }
    println!(
        "\ntaskc, per tick over {episodes} episodes × {TICKS}: median {:.2} µs, p99 {:.2} µs, max \
         {:.1} µs; end error {e_p:.2e} m, {e_r:.2e} rad; worst position-limit excess {excess:.1e}",
        pct(0.5),
        pct(0.99),
        times[times.len() - 1],
    );

    if let Ok(dir) = std::env::var("TASKC_PEER_OUT") {
        let mut json = String::from("{\"solver\":\"taskc\",\"tick_ns\":[");
        for (i, t) in last_ns.iter().enumerate() {
            let _ = write!(json, "{}{t}", if i == 0 { "" } else { "," });
        }
        json.push_str("],\"q\":[");
        for (i, q) in qs.iter().enumerate() {
            json.push_str(if i == 0 { "[" } else { ",[" });
            for (j, v) in q.iter().enumerate() {
                let _ = write!(json, "{}{v:e}", if j == 0 { "" } else { "," });
            }
            json.push(']');
        }
        let _ = write!(
            json,
            "],\"position_error_m\":{e_p:e},\"orientation_error_rad\":{e_r:e}}}"
        );
        let path = std::path::Path::new(&dir).join("taskc.json");
        std::fs::write(&path, json).expect("write taskc.json");
        println!("wrote {}", path.display());
    }
}

criterion_group!(benches, peer);
criterion_main!(benches);
