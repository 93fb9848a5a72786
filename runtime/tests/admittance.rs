//! `ft_sensor` on the kinematic robot: a push on the gripper, given to the robot as its wrist
//! sensor's reading (sensor frame, the wrist's wrench on the gripper: the push with its sign
//! turned), moves the end-effector through the runner's whole path — the tare, the world frame,
//! the sign, the shared wrench slot, the admittance reference, the controller.
//!
//! Velocity level (Alg. 4): a push of 10 N along +x with dead-band 2 N and admittance A moves
//! the hand along +x at A·8 m/s; released, it stops; within the dead-band nothing moves; a
//! torque turns the hand about its axis. Acceleration level (Sec. 4.1): M·ẍ + D·ẋ = W_db settles
//! at W_db/D = 8/D m/s, and the reference rate never steps: per tick it changes by at most
//! Δt·W_db/M.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::Vector3;
use taskc_runtime::runner::{Runner, TickRecord};
use taskc_runtime::synth::{Inputs, synthesize};
use taskc_runtime::{KinematicRobot, Wrench};
use taskc_stdlib::tiago;

const DT: f64 = 0.002;

fn spec(source: &str) -> String {
    format!(
        "use std::tiago
task follow: cartesian.pose {{ axes world.xyz, world.rxryrz  source {source}  gains D 80 }}
task rest: joint.position {{ axes joints.all  source zero  gains D 80  limits joints }}
priority follow > rest
run {{ rate 500 Hz }}
"
    )
}

fn runner(source: &str) -> Runner<KinematicRobot> {
    let src = spec(source);
    let (p, diags) = taskc_lang::compile(0, &src);
    assert!(
        !diags.iter().any(|d| d.is_error()),
        "{}",
        taskc_lang::render(&diags, "adm.task", &src)
    );
    let s = synthesize(
        &p.unwrap(),
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0: &tiago::HOME,
        },
    )
    .unwrap();
    let mut robot =
        KinematicRobot::new(tiago::JOINTS.map(String::from).to_vec(), &tiago::HOME, DT).unwrap();
    // A sensor that reads zero at the first tick (the tare).
    robot.set_wrench(Some(Wrench {
        force: [0.0; 3],
        torque: [0.0; 3],
    }));
    Runner::from_synthesized(s, robot).unwrap()
}

/// Sets the robot's sensor reading to what a person's `push` on the gripper (world frame,
/// `[f; τ]`, applied at the grasp point `ee`, the torque about it) makes it read: the wrist's
/// wrench on the gripper balances it, −push, in the sensor frame, the torque about the
/// sensor's origin (the runner's rotation, from the last tick's physical frames).
fn push(r: &mut Runner<KinematicRobot>, push: [f64; 6]) {
    let c = r.controller();
    let at = |name: &str| c.frames().iter().position(|f| f.name == name).unwrap();
    let (k, e) = (at("wrist_ft"), at("ee"));
    let sensor = &c.physical_frames()[k].pose;
    let lever = c.physical_frames()[e].pose.translation.vector - sensor.translation.vector;
    let rot = sensor.rotation;
    let force = Vector3::new(push[0], push[1], push[2]);
    let about_sensor = Vector3::new(push[3], push[4], push[5]) + lever.cross(&force);
    let f = rot.inverse() * -force;
    let t = rot.inverse() * -about_sensor;
    r.robot_mut().set_wrench(Some(Wrench {
        force: [f.x, f.y, f.z],
        torque: [t.x, t.y, t.z],
    }));
}

/// `ticks` steps under `w`; the records.
fn steps(r: &mut Runner<KinematicRobot>, w: [f64; 6], ticks: usize) -> Vec<TickRecord> {
    (0..ticks)
        .map(|_| {
            push(r, w);
            r.step().unwrap()
        })
        .collect()
}

/// The end-effector's achieved rate (world `[ṗ; η̇]`) at a record.
fn rate(rec: &TickRecord) -> &[f64] {
    &rec.tasks[0].virtual_rate
}

fn position(rec: &TickRecord) -> &[f64] {
    &rec.tasks[0].virtual_state
}

const VELOCITY: &str = "ft_sensor(force_deadband: 2 N, torque_deadband: 0.2 Nm, force_admittance: 0.01 m/Ns, torque_admittance: 0.1 rad/Nms)";

#[test]
fn a_push_moves_the_hand_at_admittance_times_the_excess_and_release_stops_it() {
    let mut r = runner(VELOCITY);
    steps(&mut r, [0.0; 6], 5);
    let recs = steps(&mut r, [10.0, 0.0, 0.0, 0.0, 0.0, 0.0], 250);
    let last = recs.last().unwrap();
    let v = rate(last);
    // A·(10 − 2) = 0.08 m/s; the task's D = 80/s has settled after 0.5 s (e^-40).
    eprintln!("steady rate {v:?}");
    assert!((v[0] - 0.08).abs() < 0.08 * 0.01, "vx {}", v[0]);
    for (k, x) in v.iter().enumerate().skip(1) {
        assert!(x.abs() < 1e-3, "axis {k}: {x}");
    }
    assert!((last.tasks[0].reference_rate[0] - 0.08).abs() < 1e-9);
    let moved = position(last)[0] - position(&recs[0])[0];
    assert!(moved > 0.03, "moved {moved}");
    // Released: the reference rate is zero at once, the hand's within a few 1/D.
    let recs = steps(&mut r, [0.0; 6], 100);
    let v = rate(recs.last().unwrap());
    eprintln!("after release {v:?}");
    assert!(v.iter().all(|x| x.abs() < 1e-4), "{v:?}");
    let held = position(recs.last().unwrap())[0];
    let recs = steps(&mut r, [0.0; 6], 100);
    assert!((position(recs.last().unwrap())[0] - held).abs() < 1e-5);
}

#[test]
fn within_the_dead_band_nothing_moves() {
    let mut r = runner(VELOCITY);
    let start = steps(&mut r, [0.0; 6], 5).pop().unwrap();
    let recs = steps(&mut r, [1.5, 0.0, -1.0, 0.1, 0.0, 0.1], 200);
    let end = recs.last().unwrap();
    for k in 0..6 {
        assert!(
            (position(end)[k] - position(&start)[k]).abs() < 1e-9,
            "axis {k}"
        );
        assert_eq!(end.tasks[0].reference_rate[k], 0.0);
    }
}

#[test]
fn a_torque_turns_the_hand_about_its_axis() {
    let mut r = runner(VELOCITY);
    steps(&mut r, [0.0; 6], 5);
    let recs = steps(&mut r, [0.0, 0.0, 0.0, 0.0, 0.0, 1.2], 100);
    let v = rate(recs.last().unwrap());
    // A_τ·(1.2 − 0.2) = 0.1 rad/s about world z (η̇ = ω along η's own axis).
    eprintln!("turning {v:?}");
    assert!((v[5] - 0.1).abs() < 0.1 * 0.01, "wz {}", v[5]);
    for (k, x) in v.iter().enumerate().take(5) {
        assert!(x.abs() < 1e-3, "axis {k}: {x}");
    }
}

#[test]
fn pushing_the_gripper_down_moves_it_down() {
    let mut r = runner(VELOCITY);
    steps(&mut r, [0.0; 6], 5);
    let recs = steps(&mut r, [0.0, 0.0, -10.0, 0.0, 0.0, 0.0], 100);
    let last = recs.last().unwrap();
    // The reference is −0.08 m/s exactly; the hand follows at a little less (−0.076 m/s
    // measured: the torso lift is at its lower limit at home, so the arm alone moves it down).
    assert!((last.tasks[0].reference_rate[2] + 0.08).abs() < 1e-9);
    let v = rate(last);
    assert!(v[2] < -0.07, "vz {}", v[2]);
}

#[test]
fn the_acceleration_level_settles_at_the_push_over_the_damping_without_a_step() {
    // M = 10 kg, D = 100 N·s/m: W_db/D = 8/100 = 0.08 m/s, time constant M/D = 0.1 s.
    let mut r = runner(
        "ft_sensor(level: acceleration, force_deadband: 2 N, mass: 10 kg, force_damping: 100 Ns/m)",
    );
    steps(&mut r, [0.0; 6], 5);
    let recs = steps(&mut r, [10.0, 0.0, 0.0, 0.0, 0.0, 0.0], 750);
    let refs: Vec<f64> = recs.iter().map(|t| t.tasks[0].reference_rate[0]).collect();
    let bound = DT * 8.0 / 10.0;
    let max_step = refs
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .chain([refs[0].abs()])
        .fold(0.0, f64::max);
    eprintln!("largest rate change per tick {max_step} (bound {bound})");
    assert!(max_step <= bound * (1.0 + 1e-9), "{max_step} > {bound}");
    // 1.5 s = 15 time constants.
    let v = rate(recs.last().unwrap());
    eprintln!("steady rate {v:?}");
    assert!((v[0] - 0.08).abs() < 0.08 * 0.01, "vx {}", v[0]);
    // After one time constant the rate is at 1 − 1/e of its steady value.
    let at_tau = refs[50];
    assert!(
        (at_tau - 0.08 * (1.0 - (-1.0f64).exp())).abs() < 2e-3,
        "{at_tau}"
    );
    // Released, it decays smoothly too.
    let recs = steps(&mut r, [0.0; 6], 1000);
    let v = rate(recs.last().unwrap());
    assert!(v.iter().all(|x| x.abs() < 1e-4), "{v:?}");
}

#[test]
fn the_velocity_level_steps_where_the_acceleration_level_does_not() {
    let mut r = runner(VELOCITY);
    steps(&mut r, [0.0; 6], 5);
    let recs = steps(&mut r, [10.0, 0.0, 0.0, 0.0, 0.0, 0.0], 2);
    assert!((recs[0].tasks[0].reference_rate[0] - 0.08).abs() < 1e-12);
}

#[test]
fn without_a_sensor_the_hand_holds() {
    let mut r = runner("ft_sensor");
    r.robot_mut().set_wrench(None);
    let start = r.step().unwrap();
    let mut last = start.clone();
    for _ in 0..200 {
        last = r.step().unwrap();
    }
    for k in 0..6 {
        assert!((position(&last)[k] - position(&start)[k]).abs() < 1e-9);
    }
    assert_eq!(
        taskc_runtime::reference::lock_wrench(r.wrench_slot().unwrap()).wrench,
        [0.0; 6]
    );
}

#[test]
fn a_plan_swap_keeps_the_wrench_slot() {
    let mut r = runner(VELOCITY);
    steps(&mut r, [0.0; 6], 5);
    let slot = r.wrench_slot().unwrap().clone();
    // The admittance halved: a new task object, on the run's slot.
    let src = spec(&VELOCITY.replace("0.01 m/Ns", "0.005 m/Ns"));
    let (p, _) = taskc_lang::compile(0, &src);
    let next = r
        .synthesize_plan(
            &p.unwrap(),
            &Inputs {
                urdf: tiago::URDF,
                dmps: &[],
                objects: &[],
                q0: &tiago::HOME,
            },
        )
        .unwrap();
    assert!(std::sync::Arc::ptr_eq(&slot, &next.wrench));
    let reuse = r.swap_plan(next).unwrap();
    assert_eq!(reuse, [None, Some(1)]);
    assert!(std::sync::Arc::ptr_eq(&slot, r.wrench_slot().unwrap()));
    let recs = steps(&mut r, [10.0, 0.0, 0.0, 0.0, 0.0, 0.0], 250);
    let v = rate(recs.last().unwrap());
    assert!((v[0] - 0.04).abs() < 0.04 * 0.01, "vx {}", v[0]);
}
