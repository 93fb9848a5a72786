//! The bundled TIAGo and MuJoCo Menagerie's `pal_tiago` are the same robot: at 1000 seeded random
//! configurations within the joint limits, MuJoCo's own kinematics puts the end-effector, the
//! wrist F/T sensor and every arm link at the same pose in both (≤ 1e-6 m, ≤ 1e-6 rad).
//!
//! Needs Menagerie: set TASKC_MENAGERIE to the root of a mujoco_menagerie checkout. Without it
//! the test says so and passes, unless TASKC_REQUIRE_MENAGERIE=1, when it fails.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use taskc_runtime::RobotModel;
use taskc_sims::{MENAGERIE_VAR, ModelSource, Pose, Scene, Simulation};
use taskc_stdlib::tiago;

const CONFIGURATIONS: usize = 1000;
const TOLERANCE: f64 = 1e-6;

fn menagerie_available() -> bool {
    if std::env::var_os(MENAGERIE_VAR).is_some() {
        return true;
    }
    if std::env::var("TASKC_REQUIRE_MENAGERIE").as_deref() == Ok("1") {
        panic!("TASKC_REQUIRE_MENAGERIE=1 but {MENAGERIE_VAR} is not set");
    }
    eprintln!("skipped: {MENAGERIE_VAR} is not set, so Menagerie's pal_tiago cannot be compared");
    false
}

fn position_error(a: &Pose, b: &Pose) -> f64 {
    (0..3)
        .map(|k| (a.pos[k] - b.pos[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Rotation angle of Raᵀ·Rb, computed stably for small angles: ‖Ra − Rb‖_F / √2 = 2·sin(θ/2).
fn rotation_error(a: &Pose, b: &Pose) -> f64 {
    let frob = (0..9)
        .map(|k| (a.rot[k] - b.rot[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    2.0 * (frob / (2.0 * 2.0_f64.sqrt())).asin()
}

fn body_pose(sim: &Simulation, name: &str) -> Pose {
    let model = sim.model();
    let id = model
        .name_to_id(mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_BODY, name)
        .unwrap_or_else(|| panic!("no body {name}"));
    sim.body_pose(id)
}

#[test]
fn bundled_and_menagerie_tiago_agree_on_every_frame() {
    if !menagerie_available() {
        return;
    }
    let mut bundled = Simulation::load(&ModelSource::Bundled, Scene::Empty).unwrap();
    let mut menagerie = Simulation::load(&ModelSource::Menagerie, Scene::Empty).unwrap();
    let chain = RobotModel::from_urdf_str(tiago::URDF)
        .unwrap()
        .chain(tiago::BASE_LINK, tiago::EE_LINK)
        .unwrap();
    let limits = chain.limits();
    let mut rng = ChaCha8Rng::seed_from_u64(20261213);
    let bodies = [
        "torso_lift_link",
        "arm_1_link",
        "arm_2_link",
        "arm_3_link",
        "arm_4_link",
        "arm_5_link",
        "arm_6_link",
        "arm_7_link",
    ];
    let (mut worst_pos, mut worst_rot) = (0.0_f64, 0.0_f64);
    for _ in 0..CONFIGURATIONS {
        let q: Vec<f64> = limits
            .iter()
            .map(|l| rng.random_range(l.lower..=l.upper))
            .collect();
        bundled.set_joint_positions(&q);
        menagerie.set_joint_positions(&q);
        let mut pairs = vec![
            ("ee", bundled.ee_pose(), menagerie.ee_pose()),
            ("wrist_ft", bundled.ft_pose(), menagerie.ft_pose()),
        ];
        for body in bodies {
            pairs.push((body, body_pose(&bundled, body), body_pose(&menagerie, body)));
        }
        for (frame, a, b) in pairs {
            let (dp, dr) = (position_error(&a, &b), rotation_error(&a, &b));
            assert!(
                dp <= TOLERANCE,
                "{frame} at q = {q:?}: positions differ by {dp:e} m"
            );
            assert!(
                dr <= TOLERANCE,
                "{frame} at q = {q:?}: orientations differ by {dr:e} rad"
            );
            worst_pos = worst_pos.max(dp);
            worst_rot = worst_rot.max(dr);
        }
    }
    eprintln!(
        "{CONFIGURATIONS} configurations: worst position error {worst_pos:e} m, worst rotation error {worst_rot:e} rad"
    );
}

#[test]
fn menagerie_tiago_holds_home_like_the_bundled_one() {
    if !menagerie_available() {
        return;
    }
    let mut drifts = Vec::new();
    for source in [ModelSource::Bundled, ModelSource::Menagerie] {
        let mut sim = Simulation::load(&source, Scene::Grasp).unwrap();
        let report = taskc_runtime::hold_posture(&mut sim, &tiago::HOME, 2.0).unwrap();
        drifts.push(report.final_drift);
    }
    // Same masses and servo gains: both sag under gravity by nearly the same amount.
    for (j, (a, b)) in drifts[0].iter().zip(&drifts[1]).enumerate() {
        assert!(
            (a - b).abs() < 1e-3,
            "{}: bundled drifts {a}, Menagerie {b}",
            tiago::JOINTS[j]
        );
    }
}

#[test]
fn only_the_robots_free_joint_is_removed_from_a_users_scene() {
    if !menagerie_available() {
        return;
    }
    let root = std::path::PathBuf::from(std::env::var_os(MENAGERIE_VAR).unwrap());
    let robot = taskc_sims::source::menagerie_file(&root).unwrap();
    let dir = std::env::temp_dir().join(format!("taskc-user-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("scene.xml");
    std::fs::write(
        &file,
        format!(
            r#"<mujoco><include file="{}"/><compiler meshdir="{}"/>
               <worldbody><body name="ball" pos="1.5 0 1"><freejoint/><geom type="sphere" size="0.05" mass="0.1"/></body></worldbody>
               </mujoco>"#,
            robot.display(),
            root.join("pal_tiago/assets").display()
        ),
    )
    .unwrap();
    let mut sim = Simulation::load(&ModelSource::File(file), Scene::Empty).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let model = sim.model();
    let free = mujoco_rs::wrappers::mj_model::MjtJoint::mjJNT_FREE;
    assert_eq!(
        model.jnt_type().iter().filter(|t| **t == free).count(),
        1,
        "the ball keeps its free joint"
    );
    let ball = model
        .name_to_id(
            mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_BODY,
            "ball",
        )
        .unwrap();
    // Menagerie compiles with fusestatic, so the welded base_link merges into the world: look at
    // the lift instead, which sits at (-0.062, 0) above a fixed base.
    let lift = model
        .name_to_id(
            mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_BODY,
            "torso_lift_link",
        )
        .unwrap();
    taskc_runtime::hold_posture(&mut sim, &tiago::HOME, 0.2).unwrap();
    assert!(sim.body_pose(ball).pos[2] < 0.9, "the ball falls");
    let p = sim.body_pose(lift).pos;
    assert!(
        (p[0] + 0.062).abs() < 1e-12 && p[1].abs() < 1e-12,
        "the robot's base is welded: lift at {p:?}"
    );
}
