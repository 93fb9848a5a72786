//! The robot profile the checker resolves names against: joints, frames and degrees of freedom.

/// What the checker needs to know about a robot: its joint and frame names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RobotProfile {
    /// The profile's name, e.g. `tiago`.
    pub name: String,
    /// The actuated joints in the order of the joint vector q (n = their count).
    pub joints: Vec<String>,
    /// The frames a task may act on (`frame ee`); the first is not special, `ee` is the default.
    pub frames: Vec<String>,
}

impl RobotProfile {
    /// The TIAGo profile of `std::tiago`: its 8 joints and the frames `ee` and `wrist_ft`.
    pub fn tiago() -> Self {
        RobotProfile {
            name: "tiago".to_string(),
            joints: taskc_stdlib::tiago::JOINTS
                .iter()
                .map(|j| j.to_string())
                .collect(),
            frames: vec!["ee".to_string(), "wrist_ft".to_string()],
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
