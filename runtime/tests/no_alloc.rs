//! A control tick allocates nothing: counted with a global allocator over 1000 ticks of the
//! Table 3.4 hierarchy (3 tasks, joint limits, Cartesian bounds), after the controller is built.
//! (The clarabel fallback may allocate inside clarabel; these ticks do not reach it, which the
//! test checks too.)

#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use nalgebra::{UnitQuaternion, Vector3};
use taskc_runtime::controller::ControllerConfig;
use taskc_runtime::specs::{Table, tiago_controller};
use taskc_runtime::{KinematicRobot, PhysicalRobot};
use taskc_stdlib::tiago;

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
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
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn ticks_allocate_nothing() {
    // The counter itself works.
    ALLOCATIONS.store(0, Ordering::Relaxed);
    COUNTING.store(true, Ordering::Relaxed);
    let v: Vec<u8> = std::hint::black_box(Vec::with_capacity(16));
    COUNTING.store(false, Ordering::Relaxed);
    drop(v);
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 1);

    let probe = tiago_controller(
        Table::T3_4,
        &tiago::HOME,
        Vector3::zeros(),
        UnitQuaternion::identity(),
        ControllerConfig::default(),
    )
    .unwrap();
    let home = probe.virtual_frames()[0].pose;
    let goal_p = home.translation.vector + Vector3::new(0.2, -0.1, -0.15);
    let goal_q = UnitQuaternion::from_euler_angles(0.0, 0.4, 0.3) * home.rotation;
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
        COUNTING.store(true, Ordering::Relaxed);
        let out = controller.tick(robot.state()).unwrap();
        COUNTING.store(false, Ordering::Relaxed);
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
