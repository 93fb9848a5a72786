//! [`TaskKind`]: the built-in task types, one enum for the AST (as written) and the IR (as
//! checked); the runtime binds each to its task model (`taskc_runtime::task::TaskModel`).

/// The type of a task (serialized as written: `"cartesian.pose"`), `joint.position` … `force.measured`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum TaskKind {
    /// `joint.position`: a posture or damping task over a joint subset.
    #[serde(rename = "joint.position")]
    JointPosition,
    /// `cartesian.position`: a frame's position.
    #[serde(rename = "cartesian.position")]
    CartesianPosition,
    /// `cartesian.orientation`: a frame's orientation.
    #[serde(rename = "cartesian.orientation")]
    CartesianOrientation,
    /// `cartesian.pose`: position and orientation together.
    #[serde(rename = "cartesian.pose")]
    CartesianPose,
    /// `force.indirect`: the spring between virtual and physical end-effector (Eq. 3.4).
    #[serde(rename = "force.indirect")]
    ForceIndirect,
    /// `force.measured`: the wrench read by the F/T sensor.
    #[serde(rename = "force.measured")]
    ForceMeasured,
}

impl TaskKind {
    /// Every task type, in the order the docs list them.
    pub const ALL: [TaskKind; 6] = [
        TaskKind::JointPosition,
        TaskKind::CartesianPosition,
        TaskKind::CartesianOrientation,
        TaskKind::CartesianPose,
        TaskKind::ForceIndirect,
        TaskKind::ForceMeasured,
    ];

    /// The type written `text`, if it is one.
    pub fn from_name(text: &str) -> Option<TaskKind> {
        TaskKind::ALL.into_iter().find(|k| k.as_str() == text)
    }

    /// The type as written in source.
    pub fn as_str(self) -> &'static str {
        match self {
            TaskKind::JointPosition => "joint.position",
            TaskKind::CartesianPosition => "cartesian.position",
            TaskKind::CartesianOrientation => "cartesian.orientation",
            TaskKind::CartesianPose => "cartesian.pose",
            TaskKind::ForceIndirect => "force.indirect",
            TaskKind::ForceMeasured => "force.measured",
        }
    }
}
