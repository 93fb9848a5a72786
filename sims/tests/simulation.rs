//! The bundled TIAGo in MuJoCo: it loads in every scene, holds its home posture (alike at every
//! physics timestep a control rate chooses), its wrist sensor weighs the gripper, and bad
//! commands or unstable physics are reported, not hidden.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use taskc_runtime::{PhysicalRobot, RobotError, hold_posture};
use taskc_sims::{ModelSource, Scene, SimError, Simulation};
use taskc_stdlib::tiago;

#[test]
fn every_scene_loads_with_its_cubes_resting_where_placed() {
    for scene in Scene::ALL {
        let mut sim = Simulation::load(&ModelSource::Bundled, scene).unwrap();
        hold_posture(&mut sim, &tiago::HOME, 0.5).unwrap();
        for (name, start) in scene.cubes() {
            let model = sim.model();
            let id = model
                .name_to_id(mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_BODY, name)
                .unwrap_or_else(|| panic!("{scene:?}: no body {name}"));
            let now = sim.body_pose(id).pos;
            let moved = (0..3)
                .map(|k| (now[k] - start[k]).abs())
                .fold(0.0, f64::max);
            assert!(
                moved < 2e-3,
                "{scene:?}: {name} moved {moved} m (from {start:?} to {now:?})"
            );
        }
    }
}

#[test]
fn home_posture_is_held_within_the_servos_gravity_sag() {
    let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Grasp).unwrap();
    let report = hold_posture(&mut sim, &tiago::HOME, 5.0).unwrap();
    assert_eq!(report.steps, 2500);
    assert!((report.sim_time - 5.0).abs() < 1e-9);
    // The lift carries ~15 kg on a 30 kN/m servo: about 5 mm of sag; the arm joints a few mrad.
    assert!(report.max_drift < 0.01, "{report:?}");
    assert!(
        report.final_drift[0] > 1e-3,
        "gravity should make the lift sag a little: {report:?}"
    );
    for (j, drift) in report.final_drift.iter().enumerate().skip(1) {
        assert!(*drift < 5e-3, "{} drifts {drift} rad", tiago::JOINTS[j]);
    }
    // At rest at the end.
    assert!(
        sim.state().qd.iter().all(|v| v.abs() < 1e-3),
        "{:?}",
        sim.state().qd
    );
}

#[test]
fn wrist_sensor_weighs_what_hangs_beyond_it() {
    let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Empty).unwrap();
    hold_posture(&mut sim, &tiago::HOME, 2.0).unwrap();
    let w = sim.state().wrench.unwrap();
    let force = (w.force[0].powi(2) + w.force[1].powi(2) + w.force[2].powi(2)).sqrt();
    // wrist_ft_link (0.99276 kg) + two fingers (0.107001 kg each), at rest under 9.81 m/s².
    let expected = (0.99276 + 2.0 * 0.107001) * 9.81;
    assert!(
        (force - expected).abs() < 0.05 * expected,
        "|F| = {force} N, expected {expected} N"
    );
}

#[test]
fn commands_are_checked_before_they_reach_mujoco() {
    let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Empty).unwrap();
    let err = sim.command_positions(&[0.0; 3]).unwrap_err();
    assert_eq!(
        err,
        RobotError::WrongLength {
            expected: 8,
            got: 3
        }
    );
    let mut q = tiago::HOME;
    q[4] = f64::NAN;
    let err = sim.command_positions(&q).unwrap_err();
    assert!(err.to_string().contains("arm_4_joint"), "{err}");
}

#[test]
fn diverging_physics_stops_with_an_instability_error() {
    let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Empty).unwrap();
    // A position target 1000 rad away saturates the servos but stays finite: no error.
    let mut q = tiago::HOME;
    q[7] = 1e3;
    sim.command_positions(&q).unwrap();
    for _ in 0..50 {
        sim.step().unwrap();
    }
    // Poisoning the state itself is what an unstable simulation looks like.
    sim.set_joint_positions(&[f64::NAN; 8]);
    let err = sim.step().unwrap_err();
    assert!(matches!(err, RobotError::Unstable { .. }), "{err}");
}

#[test]
fn a_model_without_tiago_joints_is_refused_by_name() {
    let dir = std::env::temp_dir().join(format!("taskc-sims-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("pendulum.xml");
    std::fs::write(
        &file,
        r#"<mujoco><worldbody><body><joint name="hinge"/><geom size="0.1"/></body></worldbody></mujoco>"#,
    )
    .unwrap();
    let err = Simulation::load(&ModelSource::File(file), Scene::Empty).unwrap_err();
    assert!(matches!(err, SimError::NotTiago { .. }), "{err}");
    assert!(err.to_string().contains("torso_lift_joint"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_broken_model_file_reports_mujocos_message() {
    let dir = std::env::temp_dir().join(format!("taskc-sims-broken-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("broken.xml");
    std::fs::write(&file, "<mujoco><worldbody><body>").unwrap();
    let err = Simulation::load(&ModelSource::File(file), Scene::Empty).unwrap_err();
    assert!(matches!(err, SimError::Mujoco { .. }), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The timesteps that control rates choose (`taskc_sims::rate`): 2 ms (500 Hz and every rate
/// dividing it), 1.667 ms (300 Hz), 1 ms (1000 Hz), 0.1 ms (10 kHz, the fastest). The servos
/// hold the home posture and follow a step of their targets alike at every one: the sag and the
/// step response are the model's, not the integrator's (at 0.1 ms they differ from 2 ms by
/// 6e-7 in the sag and 3.4e-4 rad in mid-step).
#[test]
fn the_servos_hold_and_track_alike_at_every_timestep_a_rate_chooses() {
    let mut step = tiago::HOME;
    step[0] += 0.05; // lift +5 cm
    step[1] += 0.3;
    step[4] -= 0.3;
    step[6] -= 0.5;
    let run = |dt: f64| {
        let mut sim =
            Simulation::load_with_timestep(&ModelSource::Bundled, Scene::Empty, dt).unwrap();
        assert_eq!(sim.timestep().to_bits(), dt.to_bits());
        let held = hold_posture(&mut sim, &tiago::HOME, 1.0).unwrap();
        assert_eq!(held.steps, (1.0 / dt).round() as u64, "{dt} s");
        assert!((held.sim_time - 1.0).abs() < 1e-9, "{dt} s: {held:?}");
        // 0.25 s into the step (still moving), then at rest after 1.5 s.
        sim.command_positions(&step).unwrap();
        for _ in 0..(0.25 / dt).round() as usize {
            sim.step().unwrap();
        }
        let moving = sim.state().q.clone();
        for _ in 0..(1.25 / dt).round() as usize {
            sim.step().unwrap();
        }
        assert!(
            sim.state().qd.iter().all(|v| v.abs() < 1e-3),
            "{dt} s: not at rest: {:?}",
            sim.state().qd
        );
        (held.final_drift, moving, sim.state().q.clone())
    };
    let (sag_2ms, moving_2ms, end_2ms) = run(0.002);
    for dt in [1.0 / 600.0, 0.001, 0.0001] {
        let (sag, moving, end) = run(dt);
        for j in 0..tiago::DOF {
            let name = tiago::JOINTS[j];
            assert!(
                (sag[j] - sag_2ms[j]).abs() < 1e-5,
                "{dt} s: {name} sags {} against {} at 2 ms",
                sag[j],
                sag_2ms[j]
            );
            assert!(
                (moving[j] - moving_2ms[j]).abs() < 1e-3,
                "{dt} s: {name} at 0.25 s into the step: {} against {} at 2 ms",
                moving[j],
                moving_2ms[j]
            );
            assert!(
                (end[j] - end_2ms[j]).abs() < 5e-5,
                "{dt} s: {name} at rest at {} against {} at 2 ms",
                end[j],
                end_2ms[j]
            );
        }
    }
    // The step was a real one: 0.25 s in, the joints had moved but not yet arrived.
    assert!(
        (moving_2ms[6] - tiago::HOME[6]).abs() > 0.05,
        "{moving_2ms:?}"
    );
    assert!((end_2ms[6] - step[6]).abs() < 0.02, "{end_2ms:?}");
}
