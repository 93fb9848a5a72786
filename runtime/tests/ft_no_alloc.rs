//! A compensation tick allocates nothing: counted with a global allocator over 1000 ticks of
//! `Compensator::external` and `external_at`.

#![allow(clippy::unwrap_used, clippy::expect_used)]
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use nalgebra::{Isometry3, Matrix3, Rotation3, UnitQuaternion, Vector3};
use taskc_runtime::Wrench;
use taskc_runtime::ft::{Calibration, Compensator};
use taskc_runtime::task::FrameState;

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
fn compensation_ticks_allocate_nothing() {
    let cal = Calibration {
        mass_kg: 1.2,
        com_sensor_m: [0.0, 0.0, 0.06],
        ..Calibration::default()
    };
    let mut comp = Compensator::new(cal, 0.002).unwrap();
    let mut frame = FrameState::new(8);
    frame.twist[0] = 0.1;
    frame.twist[5] = 0.3;
    let reading = Wrench {
        force: [0.1, -0.2, 11.8],
        torque: [0.01, 0.0, -0.02],
    };
    // The counter itself works.
    ALLOCATIONS.store(0, Ordering::Relaxed);
    COUNTING.store(true, Ordering::Relaxed);
    let v: Vec<u8> = std::hint::black_box(Vec::with_capacity(16));
    COUNTING.store(false, Ordering::Relaxed);
    drop(v);
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 1);

    ALLOCATIONS.store(0, Ordering::Relaxed);
    let mut sum = 0.0;
    COUNTING.store(true, Ordering::Relaxed);
    for k in 0..1000 {
        let angle = f64::from(k) * 1e-3;
        let r: Matrix3<f64> = *Rotation3::from_euler_angles(angle, 0.2, 0.0).matrix();
        let w = comp.external(&reading, &r, &[0.0, 0.0, 0.01, 0.0, 0.5, 0.0]);
        frame.pose = Isometry3::from_parts(
            Vector3::zeros().into(),
            UnitQuaternion::from_euler_angles(0.0, angle, 0.0),
        );
        let v = comp.external_at(&reading, &frame);
        sum += w[2] + v[2];
    }
    COUNTING.store(false, Ordering::Relaxed);
    assert!(sum.is_finite());
    assert_eq!(
        ALLOCATIONS.load(Ordering::Relaxed),
        0,
        "allocations in 1000 ticks"
    );
}
