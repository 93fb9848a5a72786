//! The robot profile the checker resolves names against: joints, frames and degrees of freedom.
//!
//! A program gets its profile from a `robot` item: its own, or the one of a standard-library
//! module it imports (`use std::tiago`).

use std::sync::LazyLock;

/// A robot as the checker and the controller synthesis see it: its model file, joint order and
/// named frames. It is part of the IR ([`crate::ir::Program::robot`]), so the IR alone says
/// which robot to build.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RobotProfile {
    /// The profile's name, e.g. `tiago`.
    pub name: String,
    /// The model file (URDF). For a standard-library profile the path is relative to the
    /// `stdlib/` folder; otherwise to the `.task` file's folder.
    pub model: String,
    /// Whether [`model`](RobotProfile::model) is a file of the standard library.
    pub model_in_stdlib: bool,
    /// The root link of every kinematic chain (fixed to the world).
    pub base: String,
    /// The actuated joints in the order of the joint vector q (n = their count).
    pub joints: Vec<String>,
    /// The frames a task may act on (`frame ee`); the first is not special, `ee` is the default.
    pub frames: Vec<String>,
    /// The model link of each frame, in the order of [`frames`](RobotProfile::frames).
    pub frame_links: Vec<String>,
    /// The home posture, one value per joint in SI (m or rad).
    pub home: Vec<f64>,
}

impl RobotProfile {
    /// The TIAGo profile of `std::tiago`: its 8 joints and the frames `ee` and `wrist_ft`.
    ///
    /// It is the `robot tiago` item of `stdlib/std/tiago.task`, parsed and lowered (once; later
    /// calls clone it), exactly what `use std::tiago` gives a program. A test checks that the
    /// module lowers without a diagnostic and agrees with `taskc_stdlib::tiago`'s constants.
    pub fn tiago() -> Self {
        static TIAGO: LazyLock<RobotProfile> = LazyLock::new(|| {
            crate::check::stdlib_robot("std::tiago").map_or_else(
                || RobotProfile {
                    name: "tiago".to_string(),
                    model: String::new(),
                    model_in_stdlib: true,
                    base: String::new(),
                    joints: Vec::new(),
                    frames: Vec::new(),
                    frame_links: Vec::new(),
                    home: Vec::new(),
                },
                |(profile, _)| profile,
            )
        });
        TIAGO.clone()
    }

    /// The number of degrees of freedom n.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
}

#[cfg(test)]
mod tests {
    use super::RobotProfile;

    #[test]
    fn std_tiago_lowers_cleanly_to_the_constants_of_the_stdlib() {
        use taskc_stdlib::tiago;
        let (profile, diags) = crate::check::stdlib_robot("std::tiago").expect("a robot");
        assert!(diags.is_empty(), "{diags:?}");
        assert_eq!(profile, RobotProfile::tiago());
        assert_eq!(profile.name, "tiago");
        assert_eq!(profile.model, tiago::URDF_STDLIB_PATH);
        assert!(profile.model_in_stdlib);
        assert_eq!(profile.base, tiago::BASE_LINK);
        assert_eq!(profile.joints, tiago::JOINTS);
        assert_eq!(profile.frames, ["ee", "wrist_ft"]);
        assert_eq!(profile.frame_links, [tiago::EE_LINK, tiago::FT_LINK]);
        assert_eq!(profile.home, tiago::HOME);
        let (_, diags) = crate::parse(0, taskc_stdlib::module("std::tiago").unwrap_or_default());
        assert!(diags.is_empty(), "{diags:?}");
    }

    #[test]
    fn tiago_has_eight_joints_and_two_frames() {
        let r = RobotProfile::tiago();
        assert_eq!(r.dof(), taskc_stdlib::tiago::DOF);
        assert_eq!(r.dof(), 8);
        assert_eq!(r.frames, ["ee", "wrist_ft"]);
    }
}
