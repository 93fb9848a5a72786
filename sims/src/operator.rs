//! The simulated operator of kinesthetic teaching: a person's hand on the gripper.
//!
//! The hand is a spring-damper between a target the person moves and the grasp point (the
//! `ee` site), plus a rotational one toward a target orientation:
//!
//! ```text
//! F = K·(p_target(t) − p_ee) − D·v_ee                       clamped to |F| ≤ max_force
//! τ = Kr·log(R_target·R_eeᵀ) − Dr·ω_ee                      clamped to |τ| ≤ max_torque
//! ```
//!
//! world frame, `log` the rotation vector (axis·angle), `v_ee`, `ω_ee` the site's velocity.
//! The target orientation is the gripper's when the hand takes it; `turn by` rotates it.
//! On top of the hand come wrenches applied as given ([`script::WrenchSegment`],
//! [`script::WrenchTable`]). The target moves along minimum-jerk paths, the way people move a
//! hand from point to point (Flash & Hogan 1985, J. Neurosci. 5(7)): s(τ) = 10τ³ − 15τ⁴ + 6τ⁵.
//!
//! The robot's position servos are stiff: while the controller holds its posture, the gripper
//! gives only millimetres (the wrist joints, whose servos saturate at 3–6.6 N·m, more) and the
//! hand's force grows toward its clamp. The gripper follows the hand once admittance turns the
//! sensed wrench into motion (thesis Alg. 4), which is not this module's job.
//!
//! **Defaults** ([`HandGains::default`]), a choice, stated as such:
//!
//! | gain | default | why |
//! |---|---|---|
//! | K | 300 N/m | a human arm's endpoint stiffness in posture is of the order of a few hundred N/m (Mussa-Ivaldi, Hogan & Bizzi 1985, J. Neurosci. 5(10)); a guiding hand is compliant, so 300 N/m is a choice at that order's low end |
//! | D | 30 N·s/m | a choice: time constant D/K = 0.1 s, a hand that follows without ringing |
//! | max force | 40 N | a choice under the ~50 N a person applies guiding a robot by the wrist (issue 13's figure) |
//! | Kr | 2 N·m/rad | a choice: a loose grip on the wrist that resists turning |
//! | Dr | 0.2 N·m·s/rad | a choice: the same 0.1 s time constant |
//! | max torque | 3 N·m | a choice under the wrist servos' 3–6.6 N·m limits (Menagerie's `forcerange`) |
//!
//! **Where it acts.** The wrench is applied through MuJoCo's `xfrc_applied` on the body that
//! holds the wrist F/T site (`wrist_ft_link`: everything it carries hangs beyond the sensor,
//! on both models; the bundled model's `ee_link` body is a sibling of it, not beyond the
//! sensor). `xfrc_applied` acts at that body's centre of mass, world frame; the hand grasps at
//! the `ee` site, so the torque written is τ + (p_ee − p_com) × F, the same wrench moved to the
//! centre of mass. The sensor then reads the applied wrench (negated, in its own frame) on top
//! of the gripper's weight. With an operator attached, a physics step is `mj_step1` (positions
//! and velocities of the current state), the hand's wrench from them, then `mj_step2`; the
//! sensor reading after the step is the one of that state, with that wrench.

use std::path::Path;

pub mod script;

pub use script::{OperatorError, Place, Script};

use script::HandCommand;

/// The hand's gains and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandGains {
    /// Translational stiffness, N/m.
    pub k: f64,
    /// Translational damping, N·s/m.
    pub d: f64,
    /// Rotational stiffness, N·m/rad.
    pub k_rot: f64,
    /// Rotational damping, N·m·s/rad.
    pub d_rot: f64,
    /// Largest force the hand applies, N.
    pub max_force: f64,
    /// Largest torque the hand applies, N·m.
    pub max_torque: f64,
}

impl Default for HandGains {
    /// The defaults of the module docs.
    fn default() -> Self {
        HandGains {
            k: 300.0,
            d: 30.0,
            k_rot: 2.0,
            d_rot: 0.2,
            max_force: 40.0,
            max_torque: 3.0,
        }
    }
}

/// The gripper as the hand feels it: the grasp point's pose and velocity, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperState {
    /// Position, m.
    pub pos: [f64; 3],
    /// Rotation matrix, row-major.
    pub rot: [f64; 9],
    /// Linear velocity, m/s.
    pub vel: [f64; 3],
    /// Angular velocity, rad/s.
    pub omega: [f64; 3],
}

/// The wrench of one step, at the grasp point, world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AppliedWrench {
    /// Script time, s (since the operator was attached).
    pub time: f64,
    /// Total force, N: the hand's plus the direct wrenches'.
    pub force: [f64; 3],
    /// Total torque about the grasp point, N·m.
    pub torque: [f64; 3],
    /// The hand's force alone (after its clamp), N.
    pub hand_force: [f64; 3],
    /// The hand's torque alone (after its clamp), N·m.
    pub hand_torque: [f64; 3],
    /// The hand's target position, when the hand holds the gripper.
    pub target: Option<[f64; 3]>,
    /// The grasp point's position used, m.
    pub gripper_pos: [f64; 3],
    /// The grasp point's velocity used, m/s.
    pub gripper_vel: [f64; 3],
}

/// What the hand is doing now.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Grip {
    Released,
    Holding {
        pos: [f64; 3],
        rot: [f64; 9],
        gains: HandGains,
    },
    Moving {
        from: [f64; 3],
        to: [f64; 3],
        start: f64,
        duration: f64,
        rot: [f64; 9],
        /// Rotation vector (world frame) the target orientation turns by over the move.
        turn: [f64; 3],
        gains: HandGains,
    },
}

/// A simulated operator: a script and where its hand is in it.
#[derive(Debug, Clone)]
pub struct Operator {
    script: Script,
    next: usize,
    grip: Grip,
}

impl Operator {
    /// An operator that runs `script` from time zero.
    pub fn new(script: Script) -> Self {
        Operator {
            script,
            next: 0,
            grip: Grip::Released,
        }
    }

    /// Reads a script file and the CSVs it names (relative to the script's folder).
    pub fn load(path: &Path) -> Result<Self, OperatorError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| OperatorError {
            file: file.clone(),
            line: 0,
            message: format!("cannot read the operator script: {e}"),
            help: "check the path".into(),
        })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut read =
            |name: &str| std::fs::read_to_string(dir.join(name)).map_err(|e| e.to_string());
        script::parse(&text, &file, &mut read).map(Operator::new)
    }

    /// The script.
    pub fn script(&self) -> &Script {
        &self.script
    }

    /// Whether the hand holds the gripper now.
    pub fn holding(&self) -> bool {
        !matches!(self.grip, Grip::Released)
    }

    /// Resolves the scene objects the script names (`move to cube_A + …`) to points, with
    /// `object` giving a body's position by name; [`crate::Simulation::set_operator`] calls it
    /// with the bodies' positions at attach time, so a script follows the scene it runs in. A
    /// name `object` does not know is an error naming the script line. An operator used
    /// without binding holds the gripper where it is at a move to an object.
    pub fn bind(&mut self, object: &dyn Fn(&str) -> Option<[f64; 3]>) -> Result<(), OperatorError> {
        for step in &mut self.script.hand {
            if let HandCommand::MoveTo { place, .. } = &mut step.command
                && let Place::Object { name, offset } = place
            {
                let Some(p) = object(name) else {
                    return Err(OperatorError {
                        file: self.script.file.clone(),
                        line: step.line,
                        message: format!("the scene has no object `{name}`"),
                        help: "name a body of the scene (cube_A … cube_D, by scene), or give a point [x, y, z] m".into(),
                    });
                };
                *place = Place::Point(add(p, *offset));
            }
        }
        Ok(())
    }

    /// The wrench at script time `t` on a gripper in state `g`. Times must not go backwards.
    pub fn wrench(&mut self, t: f64, g: &GripperState) -> AppliedWrench {
        while let Some(step) = self.script.hand.get(self.next) {
            if step.at > t {
                break;
            }
            let (target, rot) = match self.grip {
                Grip::Released => (g.pos, g.rot),
                _ => (
                    self.target_at(step.at).unwrap_or(g.pos),
                    self.target_rot_at(step.at, g),
                ),
            };
            self.grip = match &step.command {
                HandCommand::Release => Grip::Released,
                HandCommand::Hold => Grip::Holding {
                    pos: target,
                    rot,
                    gains: step.gains,
                },
                HandCommand::MoveTo { place, duration } => Grip::Moving {
                    from: target,
                    to: match place {
                        Place::Point(p) => *p,
                        Place::Object { .. } => target,
                    },
                    start: step.at,
                    duration: *duration,
                    rot,
                    turn: [0.0; 3],
                    gains: step.gains,
                },
                HandCommand::MoveBy { delta, duration } => Grip::Moving {
                    from: target,
                    to: add(target, *delta),
                    start: step.at,
                    duration: *duration,
                    rot,
                    turn: [0.0; 3],
                    gains: step.gains,
                },
                HandCommand::TurnBy { rotation, duration } => Grip::Moving {
                    from: target,
                    to: target,
                    start: step.at,
                    duration: *duration,
                    rot,
                    turn: *rotation,
                    gains: step.gains,
                },
            };
            self.next += 1;
        }
        let mut out = AppliedWrench {
            time: t,
            gripper_pos: g.pos,
            gripper_vel: g.vel,
            ..AppliedWrench::default()
        };
        if let (Some(target), Some(gains)) = (self.target_at(t), self.gains()) {
            let rot = self.target_rot_at(t, g);
            let f = sub(scale(sub(target, g.pos), gains.k), scale(g.vel, gains.d));
            let err = rotation_vector(&mat_mul_t(&rot, &g.rot));
            let tau = sub(scale(err, gains.k_rot), scale(g.omega, gains.d_rot));
            out.hand_force = clamp(f, gains.max_force);
            out.hand_torque = clamp(tau, gains.max_torque);
            out.target = Some(target);
        }
        let (f, tau) = self.direct(t);
        out.force = add(out.hand_force, f);
        out.torque = add(out.hand_torque, tau);
        out
    }

    fn gains(&self) -> Option<HandGains> {
        match self.grip {
            Grip::Released => None,
            Grip::Holding { gains, .. } | Grip::Moving { gains, .. } => Some(gains),
        }
    }

    /// The hand's target orientation at `t` (the gripper's own when released).
    pub fn target_rot_at(&self, t: f64, g: &GripperState) -> [f64; 9] {
        match self.grip {
            Grip::Released => g.rot,
            Grip::Holding { rot, .. } => rot,
            Grip::Moving {
                start,
                duration,
                rot,
                turn,
                ..
            } => mat_mul(
                &rotation_exp(scale(turn, progress(t, start, duration))),
                &rot,
            ),
        }
    }

    /// The hand's target position at `t`, when it holds the gripper.
    pub fn target_at(&self, t: f64) -> Option<[f64; 3]> {
        match self.grip {
            Grip::Released => None,
            Grip::Holding { pos, .. } => Some(pos),
            Grip::Moving {
                from,
                to,
                start,
                duration,
                ..
            } => Some(add(
                from,
                scale(sub(to, from), progress(t, start, duration)),
            )),
        }
    }

    /// The sum of the direct wrenches (segments and CSVs) at `t`.
    fn direct(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let mut f = [0.0; 3];
        let mut tau = [0.0; 3];
        for w in &self.script.wrenches {
            if t >= w.at && t < w.at + w.duration {
                f = add(f, w.force);
                tau = add(tau, w.torque);
            }
        }
        for table in &self.script.tables {
            let local = t - table.at;
            let rows = &table.rows;
            let i = rows.partition_point(|r| r.time <= local);
            let sample = match (i.checked_sub(1).and_then(|k| rows.get(k)), rows.get(i)) {
                (Some(a), _) if a.time == local => Some((a.force, a.torque)),
                (Some(a), Some(b)) => {
                    let s = (local - a.time) / (b.time - a.time);
                    let lerp = |x: [f64; 3], y: [f64; 3]| add(x, scale(sub(y, x), s));
                    Some((lerp(a.force, b.force), lerp(a.torque, b.torque)))
                }
                _ => None,
            };
            if let Some((sf, st)) = sample {
                f = add(f, sf);
                tau = add(tau, st);
            }
        }
        (f, tau)
    }
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

/// `v` scaled down to norm `max` if longer.
pub fn clamp(v: [f64; 3], max: f64) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > max && n > 0.0 {
        scale(v, max / n)
    } else {
        v
    }
}

/// Cross product.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The minimum-jerk progress, 0 → 1, of a move that starts at `start` and lasts `duration`.
fn progress(t: f64, start: f64, duration: f64) -> f64 {
    let tau = ((t - start) / duration).clamp(0.0, 1.0);
    tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau)
}

/// A·B of row-major 3×3 matrices.
fn mat_mul(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    let mut out = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            out[3 * r + c] = (0..3).map(|k| a[3 * r + k] * b[3 * k + c]).sum();
        }
    }
    out
}

/// The rotation matrix (row-major) of a rotation vector (Rodrigues' formula).
pub fn rotation_exp(v: [f64; 3]) -> [f64; 9] {
    let theta = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if theta < 1e-12 {
        return [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    }
    let [x, y, z] = scale(v, 1.0 / theta);
    let (s, c) = theta.sin_cos();
    let k = 1.0 - c;
    [
        c + x * x * k,
        x * y * k - z * s,
        x * z * k + y * s,
        y * x * k + z * s,
        c + y * y * k,
        y * z * k - x * s,
        z * x * k - y * s,
        z * y * k + x * s,
        c + z * z * k,
    ]
}

/// A·Bᵀ of row-major 3×3 matrices.
fn mat_mul_t(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    let mut out = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            out[3 * r + c] = (0..3).map(|k| a[3 * r + k] * b[3 * c + k]).sum();
        }
    }
    out
}

/// The rotation vector (axis·angle, angle in [0, π]) of a row-major rotation matrix, through
/// its unit quaternion (Shepperd's method, stable at every angle).
pub fn rotation_vector(m: &[f64; 9]) -> [f64; 3] {
    let (m00, m01, m02, m10, m11, m12, m20, m21, m22) =
        (m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]);
    let trace = m00 + m11 + m22;
    let (w, x, y, z) = if trace > m00.max(m11).max(m22) {
        let s = (1.0 + trace).sqrt() * 2.0;
        (0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s)
    } else if m00 >= m11 && m00 >= m22 {
        let s = (1.0 + m00 - m11 - m22).sqrt() * 2.0;
        ((m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s)
    } else if m11 >= m22 {
        let s = (1.0 + m11 - m00 - m22).sqrt() * 2.0;
        ((m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s)
    } else {
        let s = (1.0 + m22 - m00 - m11).sqrt() * 2.0;
        ((m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s)
    };
    let (w, v) = if w < 0.0 {
        (-w, [-x, -y, -z])
    } else {
        (w, [x, y, z])
    };
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n < 1e-12 {
        return scale(v, 2.0);
    }
    scale(v, 2.0 * n.atan2(w) / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_vector_inverts_rotation_exp_up_to_a_half_turn() {
        for v in [
            [0.0, 0.0, 0.0],
            [1e-9, 0.0, 0.0],
            [0.3, -0.2, 0.1],
            [0.0, 2.0, 0.0],
            [-1.0, 1.5, 1.0],
            [0.0, 0.0, 3.1],
        ] {
            let back = rotation_vector(&rotation_exp(v));
            let err = sub(back, v).iter().map(|x| x.abs()).fold(0.0, f64::max);
            assert!(err < 1e-9, "{v:?} → {back:?}");
        }
    }

    #[test]
    fn a_minimum_jerk_move_starts_and_ends_at_rest() {
        assert_eq!(progress(-1.0, 0.0, 2.0), 0.0);
        assert_eq!(progress(1.0, 0.0, 2.0), 0.5);
        assert_eq!(progress(3.0, 0.0, 2.0), 1.0);
        let h = 1e-6;
        for t in [0.0, 2.0] {
            let slope = (progress(t + h, 0.0, 2.0) - progress(t - h, 0.0, 2.0)) / (2.0 * h);
            assert!(slope.abs() < 1e-5, "{t}: {slope}");
        }
    }
}
