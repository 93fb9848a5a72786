//! The wrist F/T sensor weighs exactly what hangs beyond it, on the bundled model and on
//! Menagerie's (whose fused wrist body `tiago::wrist` splits at the sensor).
//!
//! Menagerie's half needs TASKC_MENAGERIE; without it that half says so and passes, unless
//! TASKC_REQUIRE_MENAGERIE=1, when it fails.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use mujoco_rs::wrappers::mj_model::MjtObjBase;
use taskc_runtime::{PhysicalRobot, hold_posture};
use taskc_sims::{MENAGERIE_VAR, ModelSource, Scene, Simulation};
use taskc_stdlib::tiago;

fn sources() -> Vec<ModelSource> {
    let mut out = vec![ModelSource::Bundled];
    if std::env::var_os(MENAGERIE_VAR).is_some() {
        out.push(ModelSource::Menagerie);
    } else {
        assert_ne!(
            std::env::var("TASKC_REQUIRE_MENAGERIE").as_deref(),
            Ok("1"),
            "TASKC_REQUIRE_MENAGERIE=1 but {MENAGERIE_VAR} is not set"
        );
        eprintln!("skipped Menagerie: {MENAGERIE_VAR} is not set");
    }
    out
}

/// Sum of the body masses in the subtree of `root`, from the compiled model.
fn subtree_mass(sim: &Simulation, root: usize) -> f64 {
    let m = sim.model();
    let parent = m.body_parentid();
    let within = |mut b: usize| loop {
        if b == root {
            return true;
        }
        if b == 0 {
            return false;
        }
        b = parent[b] as usize;
    };
    (0..m.ffi().nbody as usize)
        .filter(|&b| within(b))
        .map(|b| m.body_mass()[b])
        .sum()
}

#[test]
fn at_home_the_wrist_sensor_reads_the_weight_beyond_it_within_one_percent() {
    for source in sources() {
        let mut sim = Simulation::load(&source, Scene::Empty).unwrap();
        let body = sim.model().site_bodyid()[sim.ft_site()] as usize;
        let mass = subtree_mass(&sim, body);
        // Wrist F/T link (0.99276 kg) and two fingers (0.107001 kg each) on both models.
        assert!((mass - 1.206762).abs() < 1e-6, "{source}: {mass} kg");
        hold_posture(&mut sim, &tiago::HOME, 2.0).unwrap();
        let w = sim.state().wrench.unwrap();
        let force = w.force.iter().map(|f| f * f).sum::<f64>().sqrt();
        let expected = mass * 9.81;
        eprintln!("{source}: |F| = {force:.6} N, m·g = {expected:.6} N");
        assert!(
            (force - expected).abs() < 0.01 * expected,
            "{source}: |F| = {force} N, m·g = {expected} N"
        );
    }
}

#[test]
fn menagerie_wrist_keeps_only_the_flange_and_the_gripper_moves_beyond_the_sensor() {
    if !sources().contains(&ModelSource::Menagerie) {
        return;
    }
    let sim = Simulation::load(&ModelSource::Menagerie, Scene::Empty).unwrap();
    let m = sim.model();
    let id = |name: &str| m.name_to_id(MjtObjBase::mjOBJ_BODY, name).unwrap();
    let (wrist, ft) = (id(tiago::WRIST_LINK), id(tiago::FT_LINK));
    assert_eq!(m.body_parentid()[ft] as usize, wrist);
    assert_eq!(m.body_jntnum()[ft], 0, "welded");
    assert_eq!(
        m.body_geomnum()[wrist],
        0,
        "every wrist geom lies beyond the sensor"
    );
    assert_eq!(m.body_geomnum()[ft], 4);
    for finger in ["gripper_left_finger_link", "gripper_right_finger_link"] {
        assert_eq!(m.body_parentid()[id(finger)] as usize, ft, "{finger}");
    }
    // The compound keeps Menagerie's 1.00276 kg; the fingers keep their joints and servos.
    assert!((m.body_mass()[wrist] + m.body_mass()[ft] - 1.00276).abs() < 1e-9);
    for joint in ["gripper_left_finger_joint", "gripper_right_finger_joint"] {
        assert!(
            m.name_to_id(MjtObjBase::mjOBJ_JOINT, joint).is_some(),
            "{joint}"
        );
    }
    for act in [
        "gripper_left_finger_position",
        "gripper_right_finger_position",
    ] {
        assert!(
            m.name_to_id(MjtObjBase::mjOBJ_ACTUATOR, act).is_some(),
            "{act}"
        );
    }
    assert_eq!(m.site_bodyid()[sim.ft_site()] as usize, ft);
    assert_eq!(m.site_bodyid()[sim.ee_site()] as usize, ft);
}
