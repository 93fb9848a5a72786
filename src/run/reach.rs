//! How far a frame can reach from the arm's shoulder, from the robot model: the evidence of the
//! summary's "target out of reach".
//!
//! The **shoulder** is the first rotating joint on the chain from the robot's base to the frame
//! (TIAGo: `arm_1_joint`). Every joint before it is prismatic or fixed, so those joints translate
//! the shoulder without turning anything: the shoulder moves on the box their travel spans
//! (TIAGo: the torso lift, a 0.35 m segment), affinely in their positions. The **span** is the sum
//! of the lengths of the joint origins from the shoulder to the frame, plus the travel of any
//! prismatic joint past the shoulder. By the triangle inequality no posture puts the frame farther
//! than the span from the shoulder, so a target farther than the span from every shoulder
//! position the joints before it can reach is out of reach whatever the controller does.

use taskc_lang::ir::{self, Program};
use taskc_runtime::kinematics::Kinematics;
use taskc_runtime::{JointKind, RobotModel};

/// The reach of a Cartesian position or pose task whose position axes are world axes (what
/// "out of reach" is judged on); `None` for other tasks.
pub fn of_task(program: &Program, t: &ir::Task, model: Option<&RobotModel>) -> Option<ArmReach> {
    let positional = matches!(
        t.kind,
        ir::TaskKind::CartesianPosition | ir::TaskKind::CartesianPose
    );
    let world = matches!(&t.axes, ir::Axes::Cartesian { linear, .. }
        if linear.expressed == ir::Expressed::World && linear.count() > 0);
    if !positional || !world {
        return None;
    }
    let link = program.robot.frame_links.get(t.frame?)?;
    ArmReach::from_model(model?, &program.robot.base, link)
}

/// The shoulder and span of the chain to one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmReach {
    /// The shoulder joint.
    pub shoulder_joint: String,
    /// The largest distance from the shoulder to the frame, m.
    pub span: f64,
    /// Kinematics of the shoulder joint's child link, whose origin is the shoulder.
    shoulder: Kinematics,
    /// The prismatic joints before the shoulder: (index in q, lower, upper).
    slides: Vec<(usize, f64, f64)>,
}

/// The shoulder position nearest to a target, and the distance between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Nearest {
    /// The shoulder, world frame, m (at the joint positions before it that bring it nearest).
    pub shoulder: [f64; 3],
    /// The distance to the target on the target's axes, m.
    pub distance: f64,
}

impl ArmReach {
    /// The reach of the frame on `link`, for the chain from `base`; `None` when the chain has no
    /// rotating joint or cannot be formed.
    pub fn from_model(model: &RobotModel, base: &str, link: &str) -> Option<ArmReach> {
        let chain = model.chain(base, link).ok()?;
        let at = chain
            .joints
            .iter()
            .position(|j| matches!(j.kind, JointKind::Revolute | JointKind::Continuous))?;
        let shoulder_joint = &chain.joints[at];
        let mut slides = Vec::new();
        for (i, j) in chain.joints[..at]
            .iter()
            .filter(|j| j.kind.is_actuated())
            .enumerate()
        {
            slides.push((i, j.limits.lower, j.limits.upper));
        }
        let mut span = 0.0;
        for j in &chain.joints[at + 1..] {
            span += j.origin.translation.vector.norm();
            if j.kind == JointKind::Prismatic {
                span += j.limits.lower.abs().max(j.limits.upper.abs());
            }
        }
        let shoulder = Kinematics::from_chain(&model.chain(base, &shoulder_joint.child).ok()?);
        Some(ArmReach {
            shoulder_joint: shoulder_joint.name.clone(),
            span,
            shoulder,
            slides,
        })
    }

    /// The shoulder position nearest to `target` over the travel of the joints before it
    /// (starting from `q`), and its distance to the target on the axes the target gives
    /// (`None`: any value).
    pub fn nearest(&self, q: &[f64], target: [Option<f64>; 3]) -> Option<Nearest> {
        let k = self.shoulder.dof();
        let mut q: Vec<f64> = q.get(..k)?.to_vec();
        let at = |q: &[f64]| -> Option<[f64; 3]> {
            let p = self.shoulder.pose(q).ok()?.translation.vector;
            Some([p.x, p.y, p.z])
        };
        let p0 = at(&q)?;
        // The shoulder is affine in the slides' positions: one direction per slide.
        let mut dirs = Vec::with_capacity(self.slides.len());
        for &(s, _, _) in &self.slides {
            q[s] += 1.0;
            let p = at(&q)?;
            q[s] -= 1.0;
            dirs.push([p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]]);
        }
        let mut p = p0;
        let mut d: Vec<f64> = self.slides.iter().map(|&(s, _, _)| q[s]).collect();
        // Coordinate descent on the box; exact in one sweep for a single slide (TIAGo).
        for _ in 0..50 {
            for (c, &(_, lo, hi)) in self.slides.iter().enumerate() {
                let dir = dirs[c];
                let (mut num, mut den) = (0.0, 0.0);
                for a in 0..3 {
                    if let Some(t) = target[a] {
                        num += dir[a] * (t - p[a]);
                        den += dir[a] * dir[a];
                    }
                }
                if den <= 0.0 {
                    continue;
                }
                let next = (d[c] + num / den).clamp(lo, hi);
                for a in 0..3 {
                    p[a] += dir[a] * (next - d[c]);
                }
                d[c] = next;
            }
        }
        let distance = (0..3)
            .filter_map(|a| target[a].map(|t| (t - p[a]).powi(2)))
            .sum::<f64>()
            .sqrt();
        Some(Nearest {
            shoulder: p,
            distance,
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]

    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use taskc_stdlib::tiago;

    fn tiago_reach() -> (RobotModel, ArmReach) {
        let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
        let reach = ArmReach::from_model(&model, tiago::BASE_LINK, tiago::EE_LINK).unwrap();
        (model, reach)
    }

    #[test]
    fn no_posture_puts_the_frame_beyond_the_span() {
        let (model, reach) = tiago_reach();
        assert_eq!(reach.shoulder_joint, "arm_1_joint");
        assert!((0.5..1.5).contains(&reach.span), "span {} m", reach.span);
        let chain = model.chain(tiago::BASE_LINK, tiago::EE_LINK).unwrap();
        let ee = Kinematics::from_chain(&chain);
        let limits = chain.limits();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut farthest: f64 = 0.0;
        for _ in 0..2000 {
            let q: Vec<f64> = limits
                .iter()
                .map(|l| rng.random_range(l.lower..=l.upper))
                .collect();
            let p = ee.pose(&q).unwrap().translation.vector;
            // With the torso where it is: the nearest shoulder is the shoulder itself.
            let mut fixed = reach.clone();
            fixed.slides.clear();
            let n = fixed
                .nearest(&q, [Some(p.x), Some(p.y), Some(p.z)])
                .unwrap();
            assert!(
                n.distance <= reach.span + 1e-12,
                "{} > {}",
                n.distance,
                reach.span
            );
            farthest = farthest.max(n.distance);
        }
        // The bound is not loose by more than the arm's offsets' bends.
        assert!(farthest > 0.8 * reach.span, "{farthest} of {}", reach.span);
    }

    #[test]
    fn the_shoulder_slides_with_the_torso_toward_the_target() {
        let (_, reach) = tiago_reach();
        let q = tiago::HOME;
        let here = reach.nearest(&q, [None; 3]).unwrap().shoulder;
        // Straight above: the lift rises to its top (0.35 m) and the distance is what is left.
        let above = [Some(here[0]), Some(here[1]), Some(here[2] + 1.0)];
        let n = reach.nearest(&q, above).unwrap();
        let lift = 0.35 - q[0];
        assert!((n.distance - (1.0 - lift)).abs() < 1e-9, "{n:?}");
        // Only z given: the x and y of the target do not matter.
        let n = reach
            .nearest(&q, [None, None, Some(here[2] - 0.05)])
            .unwrap();
        assert!(n.distance < 1e-9, "{n:?}");
    }
}
