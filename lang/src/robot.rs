//! The robot profile the checker resolves names against: joints, frames and degrees of freedom.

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
    pub fn tiago() -> Self {
        RobotProfile {
            name: "tiago".to_string(),
            model: taskc_stdlib::tiago::URDF_STDLIB_PATH.to_string(),
            model_in_stdlib: true,
            base: taskc_stdlib::tiago::BASE_LINK.to_string(),
            joints: taskc_stdlib::tiago::JOINTS
                .iter()
                .map(|j| j.to_string())
                .collect(),
            frames: vec!["ee".to_string(), "wrist_ft".to_string()],
            frame_links: vec![
                taskc_stdlib::tiago::EE_LINK.to_string(),
                taskc_stdlib::tiago::FT_LINK.to_string(),
            ],
            home: taskc_stdlib::tiago::HOME.to_vec(),
        }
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
    fn tiago_has_eight_joints_and_two_frames() {
        let r = RobotProfile::tiago();
        assert_eq!(r.dof(), taskc_stdlib::tiago::DOF);
        assert_eq!(r.dof(), 8);
        assert_eq!(r.frames, ["ee", "wrist_ft"]);
    }
}
