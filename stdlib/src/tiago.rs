//! `std::tiago` as Rust constants: PAL TIAGo, torso lift + 7-DoF arm, fixed base.
//!
//! The language reads the profile from `std/tiago.task`; these constants are for code that
//! needs the facts without parsing (the runtime's tests, the simulator). `taskc-lang` tests that
//! the module and these constants agree.

/// The bundled URDF, as text. Read it with `taskc_runtime::RobotModel::from_urdf_str`.
pub const URDF: &str = include_str!("../robots/tiago/tiago.urdf");

/// Path of the bundled URDF inside this crate (for messages and for loaders that want a file).
pub const URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/tiago/tiago.urdf");

/// Path of the bundled URDF relative to the `stdlib/` folder (how `.task` profiles name it).
pub const URDF_STDLIB_PATH: &str = "robots/tiago/tiago.urdf";

/// Root link of the kinematic chain (the mobile base, fixed to the world).
pub const BASE_LINK: &str = "base_link";

/// End-effector (grasp) frame: 225.7 mm along `arm_7_link`'s z axis, axes as `arm_7_link`.
pub const EE_LINK: &str = "ee_link";

/// Measuring frame of the wrist force/torque sensor: 46 mm along `arm_7_link`'s z axis.
pub const FT_LINK: &str = "wrist_ft_link";

/// Link whose frame the end-effector and F/T frames are fixed to.
pub const WRIST_LINK: &str = "arm_7_link";

/// Offset of [`EE_LINK`] from [`WRIST_LINK`] along its z axis, in metres.
pub const EE_OFFSET_Z: f64 = 0.2257;

/// Offset of [`FT_LINK`] from [`WRIST_LINK`] along its z axis, in metres.
pub const FT_OFFSET_Z: f64 = 0.046;

/// The controlled joints, in the order of the joint vector q (q₁ is the prismatic torso lift).
pub const JOINTS: [&str; 8] = [
    "torso_lift_joint",
    "arm_1_joint",
    "arm_2_joint",
    "arm_3_joint",
    "arm_4_joint",
    "arm_5_joint",
    "arm_6_joint",
    "arm_7_joint",
];

/// Number of controlled joints.
pub const DOF: usize = JOINTS.len();

/// The home posture, in [`JOINTS`] order (m for the lift, rad for the arm): Menagerie's `home`
/// keyframe of `pal_tiago`.
pub const HOME: [f64; DOF] = [0.15, 0.20, -1.34, -0.20, 1.94, -1.57, 1.37, 0.0];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urdf_names_every_profile_frame_and_joint() {
        for name in [BASE_LINK, EE_LINK, FT_LINK, WRIST_LINK] {
            assert!(
                URDF.contains(&format!("<link name=\"{name}\"")),
                "missing link {name}"
            );
        }
        for joint in JOINTS {
            assert!(
                URDF.contains(&format!("<joint name=\"{joint}\"")),
                "missing joint {joint}"
            );
        }
    }

    #[test]
    fn urdf_path_points_at_the_embedded_text() {
        let on_disk = std::fs::read_to_string(URDF_PATH).unwrap();
        assert_eq!(on_disk, URDF);
    }
}
