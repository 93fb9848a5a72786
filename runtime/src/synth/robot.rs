//! The robot of a program against its model: the model text read, every frame at the end of
//! the chain of the robot's joints, the written start posture and the posture the robot starts
//! from inside the joint limits (the part of [`Synth`] that needs the URDF).
//!
//! Problems of the model are reported at the robot ([`Program::robot_span`]) or the frame
//! ([`Program::frame_spans`]); a written `run { start … }` at its values
//! ([`ir::Run::start_spans`]), quoting what was written.

use super::*;

/// What [`Synth::robot`] gives: the frames (in the IR's frame order), the joint limits and per
/// joint whether it is prismatic (in the IR's joint order).
pub(super) type RobotParts = (Vec<Frame>, Vec<JointLimits>, Vec<bool>);

impl Synth<'_> {
    /// The frames and joint limits of the program's robot, or `None` after reporting why not.
    pub(super) fn robot(&mut self) -> Option<RobotParts> {
        let r = &self.program.robot;
        let at = self.program.robot_span;
        // No text: the caller could not read the model and has said so.
        let urdf = self.inputs.urdf?;
        let model = match RobotModel::from_urdf_str(urdf) {
            Ok(m) => m,
            Err(e) => {
                self.error(
                    "task::run::model",
                    format!(
                        "the model `{}` of robot `{}` cannot be read: {e}",
                        r.model, r.name
                    ),
                    at,
                    "check the robot's `model` file",
                );
                return None;
            }
        };
        let mut frames = Vec::with_capacity(r.frames.len());
        let mut limits = None;
        for (i, (name, link)) in r.frames.iter().zip(&r.frame_links).enumerate() {
            let span = self.program.frame_spans.get(i).copied().unwrap_or(at);
            let chain = match model.chain(&r.base, link) {
                Ok(c) => c,
                Err(e) => {
                    self.error(
                        "task::run::model",
                        format!("frame `{name}` of robot `{}`: {e}", r.name),
                        span,
                        "the frame's link must be below the robot's base link in the model",
                    );
                    continue;
                }
            };
            let joints = chain.joint_names();
            if joints != r.joints {
                self.error(
                    "task::run::model",
                    format!(
                        "frame `{name}` of robot `{}` moves with the joints [{}], but the robot's joints are [{}]",
                        r.name,
                        joints.join(", "),
                        r.joints.join(", ")
                    ),
                    span,
                    "every frame must hang at the end of the same chain of the robot's joints, in the same order",
                );
                continue;
            }
            limits.get_or_insert_with(|| {
                let prismatic = chain
                    .actuated()
                    .map(|j| j.kind == crate::model::JointKind::Prismatic)
                    .collect::<Vec<bool>>();
                (chain.limits(), prismatic)
            });
            frames.push(Frame {
                name: name.clone(),
                kinematics: Kinematics::from_chain(&chain),
            });
        }
        let (limits, prismatic) = match limits {
            Some(l) => l,
            None if r.frames.is_empty() => {
                self.error(
                    "task::run::model",
                    format!("robot `{}` has no frame", r.name),
                    at,
                    "declare at least one frame (e.g. the end-effector)",
                );
                return None;
            }
            None => return None,
        };
        let written_ok = self.written_start(&limits);
        if !self.start(&limits, written_ok) {
            return None;
        }
        (frames.len() == r.frames.len()).then_some((frames, limits, prismatic))
    }

    /// Checks the written `run { start … }` against `limits`, each value at its span; true when
    /// there is none or it is inside them.
    fn written_start(&mut self, limits: &[JointLimits]) -> bool {
        let Some(start) = self.program.run.start.as_ref() else {
            return true;
        };
        let mut ok = true;
        for (j, ((name, q), l)) in self
            .program
            .robot
            .joints
            .iter()
            .zip(start)
            .zip(limits)
            .enumerate()
        {
            if !inside(*q, l) {
                let span = self
                    .program
                    .run
                    .start_spans
                    .get(j)
                    .copied()
                    .unwrap_or(self.program.robot_span);
                self.error(
                    "task::run::start",
                    format!(
                        "`start` puts joint `{name}` at {q}, outside its limits [{}, {}]",
                        l.lower, l.upper
                    ),
                    span,
                    "start the robot inside its joint limits (SI: m or rad, in the model's limits)",
                );
                ok = false;
            }
        }
        ok
    }

    /// Checks the posture the robot actually starts from (`q0`: after settling at the start
    /// posture, or the home) against `limits`. A written start already reported outside is not
    /// reported again. False when `q0` does not fit the robot at all.
    fn start(&mut self, limits: &[JointLimits], written_ok: bool) -> bool {
        let r = &self.program.robot;
        let q0 = self.inputs.q0;
        if q0.len() != r.joints.len() {
            self.error(
                "task::run::start",
                format!(
                    "the robot starts with {} joint positions, but `{}` has {} joints",
                    q0.len(),
                    r.name,
                    r.joints.len()
                ),
                self.program.robot_span,
                "run the program on the robot it was written for",
            );
            return false;
        }
        let written = self.program.run.start.as_deref();
        if !written_ok || written == Some(q0) {
            return true;
        }
        for (j, ((name, q), l)) in r.joints.iter().zip(q0).zip(limits).enumerate() {
            if inside(*q, l) {
                continue;
            }
            let (span, from) = match written {
                Some(_) => (
                    self.program
                        .run
                        .start_spans
                        .get(j)
                        .copied()
                        .unwrap_or(self.program.robot_span),
                    "after settling at the written start",
                ),
                None => (self.program.robot_span, "at the robot's home"),
            };
            self.error(
                "task::run::start",
                format!(
                    "joint `{name}` starts at {q} ({from}), outside its limits [{}, {}]",
                    l.lower, l.upper
                ),
                span,
                "start the robot inside its joint limits",
            );
        }
        true
    }
}

/// Whether `q` is inside `l` (to rounding).
fn inside(q: f64, l: &JointLimits) -> bool {
    l.lower - 1e-9 <= q && q <= l.upper + 1e-9
}
