//! Unit tests of the runner.

use super::*;
use crate::controller::ControllerConfig;
use crate::robot::{FailingRobot, KinematicRobot};
use crate::specs::{Table, tiago_controller};
use nalgebra::{UnitQuaternion, Vector3};
use taskc_stdlib::tiago;

fn controller() -> Controller {
    tiago_controller(
        Table::T3_2,
        &tiago::HOME,
        Vector3::new(0.3, 0.0, 0.8),
        UnitQuaternion::identity(),
        ControllerConfig::default(),
    )
    .unwrap()
}

fn kinematic(dt: f64) -> KinematicRobot {
    KinematicRobot::new(tiago::JOINTS.map(String::from).to_vec(), &tiago::HOME, dt).unwrap()
}

#[test]
fn runs_for_the_duration_and_observes_every_tick() {
    let mut r = Runner::new(controller(), kinematic(0.001))
        .unwrap()
        .with_duration(0.5);
    assert_eq!(r.substeps(), 2);
    let mut seen = 0;
    let stats = r.run(|_| {
        seen += 1;
        ControlFlow::Continue(())
    });
    assert_eq!((stats.ticks, seen), (250, 250));
    assert_eq!(stats.physics_steps, 500);
    assert!(
        (stats.sim_time - 0.5).abs() < 1e-9,
        "two robot steps per tick"
    );
    assert_eq!(stats.fallbacks, 0);
    assert_eq!(stats.stopped, None);
    assert!(stats.tick_quantile(0.5) > 0.0);
    assert!(r.done());
}

#[test]
fn quantile_takes_the_nearest_rank_of_the_sorted_values() {
    let v = [4.0, 1.0, 3.0, 2.0, 5.0];
    assert_eq!(super::quantile(&v, 0.5), 3.0);
    assert_eq!(super::quantile(&v, 0.0), 1.0);
    assert_eq!(super::quantile(&v, 1.0), 5.0);
    assert_eq!(super::quantile(&v, 0.99), 5.0);
    assert_eq!(super::quantile(&v, 7.0), 5.0, "p is clamped");
    assert_eq!(super::quantile(&[], 0.5), 0.0);
}

#[test]
fn mismatched_rates_are_an_error() {
    assert!(matches!(
        Runner::new(controller(), kinematic(0.0015)),
        Err(RunError::Rates { .. })
    ));
}

#[test]
fn a_failed_step_is_recorded_and_stops_the_loop() {
    let robot = FailingRobot::new(kinematic(0.002), 101);
    let mut r = Runner::new(controller(), robot).unwrap().with_duration(1.0);
    let mut seen = 0;
    let stats = r.run(|_| {
        seen += 1;
        ControlFlow::Continue(())
    });
    assert_eq!(
        (stats.ticks, seen),
        (101, 101),
        "the failing tick is recorded"
    );
    assert!(
        matches!(
            &stats.stopped,
            Some(RunError::Robot(RobotError::Unstable { .. }))
        ),
        "{:?}",
        stats.stopped
    );
    assert!(r.step().is_err(), "a stopped runner does not tick again");
}

#[test]
fn a_record_holds_the_tick_as_the_controller_saw_it() {
    let mut r = Runner::new(controller(), kinematic(0.002)).unwrap();
    let first = r.step().unwrap();
    let second = r.step().unwrap();
    assert_eq!(first.time, 0.0);
    assert!((second.time - 0.002).abs() < 1e-15);
    assert_eq!(first.q_virtual, first.q_physical, "both start at home");
    assert_eq!(
        second.q_virtual, second.q_physical,
        "the kinematic robot follows; a record is the tick's start"
    );
    assert_eq!(first.tasks.len(), 2);
    assert_eq!(first.virtual_frames.len(), r.controller().frames().len());
    assert_eq!(first.wrench, None, "no task shows the sensor");
    let out = r.controller().output();
    assert_eq!(second.qd_virtual, out.qd);
    assert_eq!(second.qp, out.qp);
}
