//! A control tick allocates nothing: counted with a global allocator over 1000 ticks of the
//! Table 3.4 hierarchy (3 tasks, joint limits, Cartesian bounds), after the controller is built,
//! a gravity and motion compensation tick of the wrist F/T path, and the runner's loop refilling one
//! record (`Runner::step_into`).
//! (The clarabel fallback may allocate inside clarabel; these ticks do not reach it, which the
//! test checks too.)

#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::UnitQuaternion;
use taskc_runtime::controller::ControllerConfig;
use taskc_runtime::specs::{Table, tiago_controller};
use taskc_runtime::{KinematicRobot, PhysicalRobot};
use taskc_stdlib::tiago;

struct Counting;

thread_local! {
    /// Whether this thread's allocations are counted: only the test's own thread counts, so the
    /// harness's other threads (a test finishing, its output captured) do not.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

/// Counts this thread's allocations from now (`true`) or no more (`false`).
fn counting(on: bool) {
    COUNTING.with(|c| c.set(on));
}

/// Whether this thread's allocations are counted (not during the thread's teardown).
fn counted() -> bool {
    COUNTING.try_with(Cell::get).unwrap_or(false)
}

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if counted() {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if counted() {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter is global: the tests take turns.
static ALONE: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn ticks_allocate_nothing() {
    let _alone = ALONE.lock().unwrap_or_else(|e| e.into_inner());
    // The counter itself works.
    ALLOCATIONS.store(0, Ordering::Relaxed);
    counting(true);
    let v: Vec<u8> = std::hint::black_box(Vec::with_capacity(16));
    counting(false);
    drop(v);
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 1);

    let (goal_p, goal_q) = taskc_runtime::specs::goal_from_home(
        Table::T3_4,
        &tiago::HOME,
        UnitQuaternion::from_euler_angles(0.0, 0.4, 0.3),
    )
    .unwrap();
    let mut controller = tiago_controller(
        Table::T3_4,
        &tiago::HOME,
        goal_p,
        goal_q,
        ControllerConfig::default(),
    )
    .unwrap();
    let mut robot = KinematicRobot::new(
        tiago::JOINTS.map(String::from).to_vec(),
        &tiago::HOME,
        0.002,
    )
    .unwrap();
    let mut constrained = 0;
    let mut allocations = 0;
    for _ in 0..1000 {
        ALLOCATIONS.store(0, Ordering::Relaxed);
        counting(true);
        let out = controller.tick(robot.state()).unwrap();
        counting(false);
        allocations += ALLOCATIONS.load(Ordering::Relaxed);
        if !matches!(out.qp, taskc_runtime::qp::QpStatus::Unconstrained) {
            constrained += 1;
        }
        let q = out.q.clone();
        robot.command_positions(&q).unwrap();
        robot.step().unwrap();
    }
    assert_eq!(
        controller.solver_calls(),
        0,
        "these ticks should not need clarabel"
    );
    assert!(
        constrained > 100,
        "the test must exercise active constraints: {constrained}"
    );
    assert_eq!(allocations, 0, "allocations in 1000 ticks");
}

/// Controllers synthesized from specs allocate nothing per tick either: Table 3.3 with the taught
/// grasp DMP (DMP-MPC position replanned every 50 ms, DMP orientation), the soft variant of 3.4
/// (projected objective), Table 3.5 (indirect force, a function of time, per-block sources), and
/// admittance at the acceleration level (`ft_sensor`, pushed gently through its wrench slot).
#[test]
fn ticks_of_a_synthesized_spec_allocate_nothing() {
    let _alone = ALONE.lock().unwrap_or_else(|e| e.into_inner());
    for spec in [
        "examples/table_3_3.task",
        "examples/table_3_4_soft.task",
        "examples/table_3_5.task",
        "examples/admittance.task",
    ] {
        assert_eq!(count(spec), 0, "{spec}: allocations in 2000 ticks");
    }
}

fn count(spec: &str) -> usize {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join(spec)).unwrap();
    let (program, diags) = taskc_lang::compile(0, &text);
    assert!(diags.is_empty(), "{diags:?}");
    let program = program.unwrap();
    let dmps: Vec<_> = program
        .dmps
        .iter()
        .map(|d| {
            taskc_runtime::dmp::library::load_taught(&root.join("examples").join(&d.path))
                .unwrap()
                .1
                .into_primitive()
        })
        .collect();
    let mut s = taskc_runtime::synth::synthesize(
        &program,
        &taskc_runtime::synth::Inputs {
            urdf: tiago::URDF,
            dmps: &dmps,
            objects: &[],
            q0: &tiago::HOME,
        },
    )
    .unwrap();
    // A push just past the default dead-bands (read by `ft_sensor` sources only).
    taskc_runtime::reference::lock_wrench(&s.wrench).wrench = [2.5, 0.0, 0.0, 0.0, 0.0, 0.35];
    let mut robot = KinematicRobot::new(
        tiago::JOINTS.map(String::from).to_vec(),
        &tiago::HOME,
        0.002,
    )
    .unwrap();
    // Warm up past the first plan (its buffers are sized on first use).
    for _ in 0..30 {
        let q = s.controller.tick(robot.state()).unwrap().q.clone();
        robot.command_positions(&q).unwrap();
        robot.step().unwrap();
    }
    let mut allocations = 0;
    let mut worst_tick = 0;
    for k in 0..2000 {
        ALLOCATIONS.store(0, Ordering::Relaxed);
        counting(true);
        let out = s.controller.tick(robot.state()).unwrap();
        counting(false);
        let n = ALLOCATIONS.load(Ordering::Relaxed);
        if n > 0 && allocations == 0 {
            worst_tick = k;
        }
        allocations += n;
        let q = out.q.clone();
        robot.command_positions(&q).unwrap();
        robot.step().unwrap();
    }
    if allocations > 0 {
        eprintln!("{spec}: first allocation at tick {worst_tick}");
    }
    allocations
}

/// A compensation tick (`Compensator::external`, `external_at`) allocates nothing either, over
/// 1000 ticks.
#[test]
fn compensation_ticks_allocate_nothing() {
    let _alone = ALONE.lock().unwrap_or_else(|e| e.into_inner());
    let cal = taskc_runtime::ft::Calibration {
        mass_kg: 1.2,
        com_sensor_m: [0.0, 0.0, 0.06],
        ..taskc_runtime::ft::Calibration::default()
    };
    let mut comp = taskc_runtime::ft::Compensator::new(cal, 0.002).unwrap();
    let mut frame = taskc_runtime::task::FrameState::new(8);
    frame.twist[0] = 0.1;
    frame.twist[5] = 0.3;
    let reading = taskc_runtime::Wrench {
        force: [0.1, -0.2, 11.8],
        torque: [0.01, 0.0, -0.02],
    };
    // The counter itself works.
    ALLOCATIONS.store(0, Ordering::Relaxed);
    counting(true);
    let v: Vec<u8> = std::hint::black_box(Vec::with_capacity(16));
    counting(false);
    drop(v);
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 1);

    ALLOCATIONS.store(0, Ordering::Relaxed);
    let mut sum = 0.0;
    counting(true);
    for k in 0..1000 {
        let angle = f64::from(k) * 1e-3;
        let r: nalgebra::Matrix3<f64> =
            *nalgebra::Rotation3::from_euler_angles(angle, 0.2, 0.0).matrix();
        let w = comp.external(&reading, &r, &[0.0, 0.0, 0.01, 0.0, 0.5, 0.0]);
        frame.pose = nalgebra::Isometry3::from_parts(
            nalgebra::Vector3::zeros().into(),
            UnitQuaternion::from_euler_angles(0.0, angle, 0.0),
        );
        let v = comp.external_at(&reading, &frame);
        sum += w[2] + v[2];
    }
    counting(false);
    assert!(sum.is_finite());
    assert_eq!(
        ALLOCATIONS.load(Ordering::Relaxed),
        0,
        "allocations in 1000 ticks"
    );
}

/// The runner's loop allocates nothing per tick either when it refills one record
/// (`Runner::step_into`, as `Runner::run` and so `taskc run` do): the peer problem of issue 17
/// (`benches/peers/peer.task`: a `fn(t)` pose over a posture, two joint limits binding), 2000
/// ticks on the kinematic robot after the first has sized the record.
#[test]
fn the_loop_refilling_one_record_allocates_nothing() {
    let _alone = ALONE.lock().unwrap_or_else(|e| e.into_inner());
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join("benches/peers/peer.task")).unwrap();
    let (program, diags) = taskc_lang::compile(0, &text);
    assert!(diags.is_empty(), "{diags:?}");
    let s = taskc_runtime::synth::synthesize(
        &program.unwrap(),
        &taskc_runtime::synth::Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0: &tiago::HOME,
        },
    )
    .unwrap();
    let robot = KinematicRobot::new(
        tiago::JOINTS.map(String::from).to_vec(),
        &tiago::HOME,
        0.002,
    )
    .unwrap();
    let mut runner = taskc_runtime::runner::Runner::from_synthesized(s, robot).unwrap();
    let mut record = taskc_runtime::runner::TickRecord::default();
    runner.step_into(&mut record).unwrap();
    ALLOCATIONS.store(0, Ordering::Relaxed);
    counting(true);
    for _ in 0..2000 {
        runner.step_into(&mut record).unwrap();
    }
    counting(false);
    assert_eq!(
        ALLOCATIONS.load(Ordering::Relaxed),
        0,
        "allocations in 2000 steps"
    );
    assert!(runner.stopped().is_none());
    assert!(
        record.limit_active.iter().any(|&a| a),
        "a joint limit binds by the end (the active-set path ran)"
    );
}

/// The spread DMP-MPC replans (a plan predicted and prepared a part per tick, used at the replan
/// tick) allocate nothing after the first plan and the first preparation: a DMP-MPC source with
/// a velocity limit the nominal breaks, 1000 ticks, every replan but none from scratch.
#[test]
fn spread_replans_allocate_nothing() {
    use taskc_runtime::dmp::{Dmp, DmpMpc, FitOptions, Limits, MpcConfig};
    use taskc_runtime::phase::{Canonical, DurationLaw};
    use taskc_runtime::reference::{DmpMpcSource, RefSample, Reference, shared_clock};
    let _alone = ALONE.lock().unwrap_or_else(|e| e.into_inner());
    let times: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.002).collect();
    let values: Vec<Vec<f64>> = times
        .iter()
        .map(|t| {
            let s = t / 2.0;
            vec![
                10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5),
                0.1 * s,
            ]
        })
        .collect();
    let dmp = Dmp::fit(&times, &values, FitOptions::default()).unwrap();
    let config = MpcConfig {
        hard: Limits {
            velocity: Some((vec![-0.6, -1.0], vec![0.6, 1.0])),
            ..Limits::default()
        },
        final_tolerance: f64::INFINITY,
        ..MpcConfig::default()
    };
    let clock = shared_clock(Canonical::Forward, 4.0, DurationLaw::Constant);
    let mut source = DmpMpcSource::new(DmpMpc::new(dmp, config).unwrap(), clock, 0, false);
    let mut out = RefSample::zeros(2);
    let mut t = 0.0;
    // Past the first plan and the first preparation (their buffers are sized on first use).
    for _ in 0..30 {
        source.sample(t, &mut out);
        t += 0.002;
    }
    let prepared = source.mpc().prepared_plans();
    ALLOCATIONS.store(0, Ordering::Relaxed);
    counting(true);
    for _ in 0..1000 {
        source.sample(t, &mut out);
        t += 0.002;
    }
    counting(false);
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 0);
    assert_eq!(source.mpc().prepared_plans() - prepared, 40);
    assert_eq!(source.failures(), 0);
}
