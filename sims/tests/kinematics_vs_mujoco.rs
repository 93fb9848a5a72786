//! taskc's own kinematics (runtime, from the URDF) against MuJoCo's: the pose and the 6×8
//! geometric Jacobian of the end-effector and wrist F/T frames agree to 1e-9 at seeded random
//! configurations, on the bundled model and (when TASKC_MENAGERIE is set) on Menagerie's.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{DMatrix, Matrix3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use taskc_runtime::RobotModel;
use taskc_runtime::kinematics::Kinematics;
use taskc_sims::{MENAGERIE_VAR, ModelSource, Scene, Simulation};
use taskc_stdlib::tiago;

const TOLERANCE: f64 = 1e-9;

fn compare(source: ModelSource) -> (f64, f64) {
    let mut sim = Simulation::load(&source, Scene::Empty).unwrap();
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let ee = Kinematics::from_chain(&model.chain(tiago::BASE_LINK, tiago::EE_LINK).unwrap());
    let ft = Kinematics::from_chain(&model.chain(tiago::BASE_LINK, tiago::FT_LINK).unwrap());
    let limits = model
        .chain(tiago::BASE_LINK, tiago::EE_LINK)
        .unwrap()
        .limits();
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut jac = DMatrix::zeros(6, tiago::DOF);
    let (mut worst_pose, mut worst_jac) = (0.0_f64, 0.0_f64);
    for _ in 0..300 {
        let q: Vec<f64> = limits
            .iter()
            .map(|l| rng.random_range(l.lower..=l.upper))
            .collect();
        sim.set_joint_positions(&q);
        for (kin, site) in [(&ee, sim.ee_site()), (&ft, sim.ft_site())] {
            let pose = kin.pose_and_jacobian(&q, &mut jac).unwrap();
            let mj = sim.site_pose(site);
            let rot = Matrix3::from_row_slice(&mj.rot);
            let dp = (0..3)
                .map(|k| (pose.translation.vector[k] - mj.pos[k]).abs())
                .fold(0.0, f64::max);
            let dr = (pose.rotation.to_rotation_matrix().matrix() - rot)
                .abs()
                .max();
            let mj_jac = sim.site_jacobian(site);
            let mut dj = 0.0_f64;
            for (r, row) in mj_jac.iter().enumerate() {
                for (c, value) in row.iter().enumerate() {
                    dj = dj.max((jac[(r, c)] - value).abs());
                }
            }
            assert!(
                dp.max(dr) <= TOLERANCE,
                "{source} {}: pose differs by {dp:e} m / {dr:e} at {q:?}",
                kin.tip()
            );
            assert!(
                dj <= TOLERANCE,
                "{source} {}: Jacobian differs by {dj:e} at {q:?}",
                kin.tip()
            );
            worst_pose = worst_pose.max(dp.max(dr));
            worst_jac = worst_jac.max(dj);
        }
    }
    (worst_pose, worst_jac)
}

#[test]
fn bundled_model_kinematics_match_mujoco() {
    let (pose, jac) = compare(ModelSource::Bundled);
    eprintln!("bundled: worst pose error {pose:e}, worst Jacobian error {jac:e}");
}

#[test]
fn menagerie_model_kinematics_match_mujoco() {
    if std::env::var_os(MENAGERIE_VAR).is_none() {
        assert_ne!(
            std::env::var("TASKC_REQUIRE_MENAGERIE").as_deref(),
            Ok("1"),
            "TASKC_REQUIRE_MENAGERIE=1 but {MENAGERIE_VAR} is not set"
        );
        eprintln!("skipped: {MENAGERIE_VAR} is not set");
        return;
    }
    let (pose, jac) = compare(ModelSource::Menagerie);
    eprintln!("menagerie: worst pose error {pose:e}, worst Jacobian error {jac:e}");
}
