//! The robot model read from a URDF: links, joints, limits, and the serial chain between two
//! links.
//!
//! The URDF is parsed by `urdf-rs`, which also reads the `acceleration` attribute of `<limit>`
//! that newer URDF versions define. A joint without one has no acceleration limit.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use thiserror::Error;

/// What a joint does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about `axis` (radians).
    Revolute,
    /// Rotation about `axis` with no position limits (radians).
    Continuous,
    /// Translation along `axis` (metres).
    Prismatic,
    /// No motion: the child is welded to the parent.
    Fixed,
}

impl JointKind {
    /// Whether the joint has a degree of freedom.
    pub fn is_actuated(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }
}

/// Limits of one joint, in SI units (m or rad, and their rates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (−∞ for a continuous joint).
    pub lower: f64,
    /// Upper position limit (+∞ for a continuous joint).
    pub upper: f64,
    /// Largest speed, |q̇| ≤ velocity.
    pub velocity: f64,
    /// Largest acceleration, |q̈| ≤ acceleration; `None` when the model gives none.
    pub acceleration: Option<f64>,
    /// Largest force or torque.
    pub effort: f64,
}

/// One joint of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint name.
    pub name: String,
    /// What the joint does.
    pub kind: JointKind,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// Pose of the joint frame in the parent link frame (URDF `<origin>`).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Limits (all infinite for a fixed joint).
    pub limits: JointLimits,
}

/// A robot model: its links and joints, as in the URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    /// Robot name.
    pub name: String,
    /// Link names, in file order.
    pub links: Vec<String>,
    /// Joints, in file order.
    pub joints: Vec<Joint>,
}

/// The joints on the path from a base link to a tip link, in order from the base.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Base link.
    pub base: String,
    /// Tip link.
    pub tip: String,
    /// Every joint on the path, fixed ones included, base first.
    pub joints: Vec<Joint>,
}

impl Chain {
    /// The joints with a degree of freedom, base first: the order of the joint vector q.
    pub fn actuated(&self) -> impl Iterator<Item = &Joint> {
        self.joints.iter().filter(|j| j.kind.is_actuated())
    }

    /// Number of degrees of freedom.
    pub fn dof(&self) -> usize {
        self.actuated().count()
    }

    /// Names of the actuated joints, base first.
    pub fn joint_names(&self) -> Vec<String> {
        self.actuated().map(|j| j.name.clone()).collect()
    }

    /// Limits of the actuated joints, base first.
    pub fn limits(&self) -> Vec<JointLimits> {
        self.actuated().map(|j| j.limits).collect()
    }
}

/// Why a model could not be read or a chain could not be formed.
#[derive(Debug, Error, PartialEq)]
pub enum ModelError {
    /// The text is not a URDF that urdf-rs accepts.
    #[error("cannot read the URDF: {0}")]
    Urdf(String),
    /// An `acceleration` limit is not a positive number.
    #[error("joint `{joint}`: acceleration limit {value} is not a positive number")]
    BadAcceleration {
        /// Joint name.
        joint: String,
        /// The value found.
        value: f64,
    },
    /// A joint's limits are inconsistent.
    #[error("joint `{joint}`: {what}")]
    BadLimits {
        /// Joint name.
        joint: String,
        /// What is wrong.
        what: String,
    },
    /// No link of that name.
    #[error("no link named `{name}` in robot `{robot}`")]
    UnknownLink {
        /// The name asked for.
        name: String,
        /// The robot.
        robot: String,
    },
    /// The tip is not below the base in the kinematic tree.
    #[error(
        "link `{tip}` is not a descendant of `{base}`: there is no chain from one to the other"
    )]
    NotAChain {
        /// Base link.
        base: String,
        /// Tip link.
        tip: String,
    },
}

impl RobotModel {
    /// Reads a model from URDF text.
    pub fn from_urdf_str(text: &str) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Urdf(e.to_string()))?;
        let mut joints = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            let kind = match &j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                urdf_rs::JointType::Fixed => JointKind::Fixed,
                other => {
                    return Err(ModelError::Urdf(format!(
                        "joint `{}` has type {other:?}; taskc supports revolute, continuous, prismatic and fixed joints",
                        j.name
                    )));
                }
            };
            let axis = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
            let norm = axis.norm();
            if kind.is_actuated() && !(norm.is_finite() && norm > 1e-12) {
                return Err(ModelError::BadLimits {
                    joint: j.name.clone(),
                    what: "its axis is zero".into(),
                });
            }
            let axis = if norm > 0.0 {
                axis / norm
            } else {
                Vector3::z()
            };
            let acceleration = match j.limit.acceleration {
                a if a == f64::INFINITY => None,
                a if a > 0.0 && a.is_finite() => Some(a),
                value => {
                    return Err(ModelError::BadAcceleration {
                        joint: j.name.clone(),
                        value,
                    });
                }
            };
            let limits = match kind {
                JointKind::Fixed => JointLimits {
                    lower: f64::NEG_INFINITY,
                    upper: f64::INFINITY,
                    velocity: f64::INFINITY,
                    acceleration: None,
                    effort: f64::INFINITY,
                },
                JointKind::Continuous => JointLimits {
                    lower: f64::NEG_INFINITY,
                    upper: f64::INFINITY,
                    velocity: velocity_limit(&j.name, j.limit.velocity)?,
                    acceleration,
                    effort: positive_or_inf(j.limit.effort),
                },
                JointKind::Revolute | JointKind::Prismatic => {
                    let (lower, upper) = (j.limit.lower, j.limit.upper);
                    let what = if !(lower.is_finite() && upper.is_finite()) {
                        Some(format!(
                            "position limits [{lower}, {upper}] are not finite numbers (a joint \
                             without limits is `continuous`)"
                        ))
                    } else if lower > upper {
                        Some(format!("lower limit {lower} is above upper limit {upper}"))
                    } else {
                        None
                    };
                    if let Some(what) = what {
                        return Err(ModelError::BadLimits {
                            joint: j.name.clone(),
                            what,
                        });
                    }
                    JointLimits {
                        lower,
                        upper,
                        velocity: velocity_limit(&j.name, j.limit.velocity)?,
                        acceleration,
                        effort: positive_or_inf(j.limit.effort),
                    }
                }
            };
            joints.push(Joint {
                name: j.name.clone(),
                kind,
                parent: j.parent.link.clone(),
                child: j.child.link.clone(),
                origin: isometry(&j.origin),
                axis,
                limits,
            });
        }
        Ok(RobotModel {
            name: robot.name.clone(),
            links: robot.links.iter().map(|l| l.name.clone()).collect(),
            joints,
        })
    }

    /// The joint whose child is `link`, if any (none for the root).
    pub fn parent_joint(&self, link: &str) -> Option<&Joint> {
        self.joints.iter().find(|j| j.child == link)
    }

    /// The joint of that name.
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// The serial chain from `base` down to `tip`.
    pub fn chain(&self, base: &str, tip: &str) -> Result<Chain, ModelError> {
        for name in [base, tip] {
            if !self.links.iter().any(|l| l == name) {
                return Err(ModelError::UnknownLink {
                    name: name.to_owned(),
                    robot: self.name.clone(),
                });
            }
        }
        let mut joints = Vec::new();
        let mut link = tip;
        while link != base {
            let Some(joint) = self.parent_joint(link) else {
                return Err(ModelError::NotAChain {
                    base: base.to_owned(),
                    tip: tip.to_owned(),
                });
            };
            // A URDF tree has as many joints as links minus one; more steps means a cycle.
            if joints.len() > self.joints.len() {
                return Err(ModelError::NotAChain {
                    base: base.to_owned(),
                    tip: tip.to_owned(),
                });
            }
            joints.push(joint.clone());
            link = &joint.parent;
        }
        joints.reverse();
        Ok(Chain {
            base: base.to_owned(),
            tip: tip.to_owned(),
            joints,
        })
    }
}

/// A moving joint's velocity limit: positive (∞ allowed: no limit). Zero, negative and NaN are
/// errors naming the joint (zero would forbid every motion; it once meant "no limit" silently).
fn velocity_limit(joint: &str, v: f64) -> Result<f64, ModelError> {
    if v > 0.0 {
        Ok(v)
    } else {
        Err(ModelError::BadLimits {
            joint: joint.to_owned(),
            what: format!("velocity limit {v} is not a positive number"),
        })
    }
}

fn positive_or_inf(x: f64) -> f64 {
    if x > 0.0 { x } else { f64::INFINITY }
}

fn isometry(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = *pose.xyz;
    let [roll, pitch, yaw] = *pose.rpy;
    // URDF: R = Rz(yaw)·Ry(pitch)·Rx(roll), which is nalgebra's from_euler_angles.
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use taskc_stdlib::tiago;

    fn tiago() -> RobotModel {
        RobotModel::from_urdf_str(tiago::URDF).unwrap()
    }

    #[test]
    fn bundled_tiago_chain_has_the_profile_joints_in_order() {
        let chain = tiago().chain(tiago::BASE_LINK, tiago::EE_LINK).unwrap();
        assert_eq!(chain.dof(), tiago::DOF);
        assert_eq!(
            chain.joint_names(),
            tiago::JOINTS.map(String::from).to_vec()
        );
        assert_eq!(chain.joints.first().unwrap().kind, JointKind::Prismatic);
        assert_eq!(chain.joints.last().unwrap().name, "ee_joint");
    }

    #[test]
    fn home_posture_is_within_limits() {
        let chain = tiago().chain(tiago::BASE_LINK, tiago::EE_LINK).unwrap();
        for (limits, (q, name)) in chain
            .limits()
            .iter()
            .zip(tiago::HOME.iter().zip(tiago::JOINTS))
        {
            assert!(
                limits.lower <= *q && *q <= limits.upper,
                "{name}: {q} outside {limits:?}"
            );
        }
    }

    #[test]
    fn every_controlled_joint_has_finite_velocity_and_acceleration_limits() {
        let chain = tiago().chain(tiago::BASE_LINK, tiago::EE_LINK).unwrap();
        for j in chain.actuated() {
            assert!(
                j.limits.velocity.is_finite() && j.limits.velocity > 0.0,
                "{}",
                j.name
            );
            let a = j.limits.acceleration.unwrap();
            // taskc's documented choice: the velocity limit is reached in 0.5 s.
            assert!(
                (a - 2.0 * j.limits.velocity).abs() < 1e-12,
                "{}: {a}",
                j.name
            );
        }
        assert_eq!(
            tiago().joint("torso_lift_joint").unwrap().limits.velocity,
            0.07
        );
    }

    #[test]
    fn rpy_origin_matches_menagerie_quaternion() {
        // Menagerie gives arm_3_link quat="0.5 -0.5 -0.5 0.5" (w x y z) in arm_2_link.
        let j = tiago().joint("arm_3_joint").unwrap().clone();
        let expected =
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(0.5, -0.5, -0.5, 0.5));
        assert!(j.origin.rotation.angle_to(&expected) < 1e-12);
    }

    #[test]
    fn chain_between_unrelated_links_is_an_error() {
        let err = tiago().chain("arm_3_link", "head_2_link").unwrap_err();
        assert!(matches!(err, ModelError::NotAChain { .. }), "{err}");
        let err = tiago().chain(tiago::BASE_LINK, "hand").unwrap_err();
        assert_eq!(err.to_string(), "no link named `hand` in robot `tiago`");
    }

    #[test]
    fn bad_acceleration_is_reported_with_the_joint() {
        let text = tiago::URDF.replace("acceleration=\"3.9\"", "acceleration=\"-3.9\"");
        let err = RobotModel::from_urdf_str(&text).unwrap_err();
        assert!(err.to_string().contains("arm_1_joint"), "{err}");
        let text = tiago::URDF.replace("acceleration=\"3.9\"", "acceleration=\"0\"");
        let err = RobotModel::from_urdf_str(&text).unwrap_err();
        assert!(err.to_string().contains("arm_1_joint"), "{err}");
    }

    /// A one-joint robot (a URDF without `version`, which urdf-rs reads without checking
    /// limits) whose `<limit>` has `attributes`.
    fn one_joint(attributes: &str) -> String {
        format!(
            "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\
             <joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
             <axis xyz=\"0 0 1\"/><limit {attributes} effort=\"1\"/></joint></robot>"
        )
    }

    #[test]
    fn bad_position_and_velocity_limits_are_errors_naming_the_joint() {
        assert!(
            RobotModel::from_urdf_str(&one_joint("lower=\"-1\" upper=\"1\" velocity=\"1\""))
                .is_ok()
        );
        for (bad, needle) in [
            ("lower=\"nan\" upper=\"1\" velocity=\"1\"", "not finite"),
            ("lower=\"-inf\" upper=\"1\" velocity=\"1\"", "not finite"),
            ("lower=\"-1\" upper=\"inf\" velocity=\"1\"", "not finite"),
            ("lower=\"2\" upper=\"1\" velocity=\"1\"", "above upper"),
            (
                "lower=\"-1\" upper=\"1\" velocity=\"0\"",
                "velocity limit 0",
            ),
            (
                "lower=\"-1\" upper=\"1\" velocity=\"-1\"",
                "velocity limit -1",
            ),
            (
                "lower=\"-1\" upper=\"1\" velocity=\"nan\"",
                "velocity limit NaN",
            ),
        ] {
            let err = RobotModel::from_urdf_str(&one_joint(bad))
                .unwrap_err()
                .to_string();
            assert!(err.contains("`j1`") && err.contains(needle), "{bad}: {err}");
        }
    }

    #[test]
    fn malformed_urdf_is_an_error_not_a_panic() {
        for text in [
            "",
            "<robot",
            "<robot name=\"x\"><joint name=\"j\" type=\"spherical\"/></robot>",
        ] {
            assert!(RobotModel::from_urdf_str(text).is_err(), "{text:?}");
        }
    }
}
