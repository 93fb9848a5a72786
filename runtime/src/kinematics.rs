//! Forward kinematics and the geometric Jacobian of a serial chain (thesis 2.1.2–2.1.4).
//!
//! A [`Kinematics`] is built once from a [`Chain`] (base link → any link), optionally with a fixed
//! offset frame past the tip (a tool point, a sensor frame). Each call then costs one pass over
//! the joints and allocates nothing.
//!
//! Conventions: poses and Jacobians are expressed in the base frame (the world, for a fixed-base
//! robot). The Jacobian is 6×n with the linear velocity of the frame origin in rows 0–2 and the
//! angular velocity in rows 3–5: `[v; ω] = J(q)·q̇` — the same as MuJoCo's `jacp` over `jacr`.

use nalgebra::{DMatrix, Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use thiserror::Error;

use crate::model::{Chain, JointKind};

/// One actuated joint with the fixed transform that leads to it.
#[derive(Debug, Clone, PartialEq)]
struct Segment {
    /// Pose of this joint's frame (at q = 0) in the previous actuated joint's moving frame (or
    /// the base): the product of the fixed joints' origins and this joint's origin.
    origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    axis: Unit<Vector3<f64>>,
    /// Revolute (continuous too) or prismatic.
    prismatic: bool,
}

/// Why kinematics could not be built or evaluated.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum KinematicsError {
    /// The joint vector has the wrong length.
    #[error("joint vector has {got} values, the chain has {expected} joints")]
    WrongLength {
        /// Joints of the chain.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// The output matrix has the wrong shape.
    #[error("Jacobian buffer is {rows}×{cols}, expected 6×{n}")]
    WrongShape {
        /// Rows of the buffer.
        rows: usize,
        /// Columns of the buffer.
        cols: usize,
        /// Joints of the chain.
        n: usize,
    },
}

/// Forward kinematics and Jacobian of one frame of a serial chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    base: String,
    tip: String,
    joint_names: Vec<String>,
    segments: Vec<Segment>,
    /// Pose of the frame in the last actuated joint's moving frame.
    tip_offset: Isometry3<f64>,
}

impl Kinematics {
    /// Kinematics of the tip link of `chain`.
    pub fn from_chain(chain: &Chain) -> Self {
        let mut segments = Vec::new();
        let mut pending = Isometry3::identity();
        let mut joint_names = Vec::new();
        for joint in &chain.joints {
            pending *= joint.origin;
            if joint.kind == JointKind::Fixed {
                continue;
            }
            segments.push(Segment {
                origin: pending,
                axis: Unit::new_normalize(joint.axis),
                prismatic: joint.kind == JointKind::Prismatic,
            });
            joint_names.push(joint.name.clone());
            pending = Isometry3::identity();
        }
        Kinematics {
            base: chain.base.clone(),
            tip: chain.tip.clone(),
            joint_names,
            segments,
            tip_offset: pending,
        }
    }

    /// The same chain, for a frame fixed at `offset` in the tip link's frame.
    pub fn with_offset(mut self, offset: Isometry3<f64>) -> Self {
        self.tip_offset *= offset;
        self
    }

    /// Number of joints (columns of the Jacobian).
    pub fn dof(&self) -> usize {
        self.segments.len()
    }

    /// Names of the actuated joints, in the order of q.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Base link name.
    pub fn base(&self) -> &str {
        &self.base
    }

    /// Tip link name (the frame may be offset from it).
    pub fn tip(&self) -> &str {
        &self.tip
    }

    fn check_q(&self, q: &[f64]) -> Result<(), KinematicsError> {
        if q.len() == self.dof() {
            Ok(())
        } else {
            Err(KinematicsError::WrongLength {
                expected: self.dof(),
                got: q.len(),
            })
        }
    }

    /// Pose of the frame in the base frame at `q`.
    pub fn pose(&self, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError> {
        self.check_q(q)?;
        let mut t = Isometry3::identity();
        for (segment, &qi) in self.segments.iter().zip(q) {
            t = t * segment.origin * motion(segment, qi);
        }
        Ok(t * self.tip_offset)
    }

    /// Pose of the frame and its 6×n geometric Jacobian (written into `jacobian`) at `q`, in one
    /// pass and without allocating.
    pub fn pose_and_jacobian(
        &self,
        q: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<Isometry3<f64>, KinematicsError> {
        self.check_q(q)?;
        self.check_jacobian(jacobian)?;
        // First pass: each column holds the joint's origin (rows 0–2) and world axis (rows 3–5);
        // the frame's position is known only at the end.
        let mut t = Isometry3::identity();
        for (i, (segment, &qi)) in self.segments.iter().zip(q).enumerate() {
            t *= segment.origin;
            let axis = t.rotation * segment.axis.into_inner();
            let origin = t.translation.vector;
            let mut col = jacobian.column_mut(i);
            col.fixed_rows_mut::<3>(0).copy_from(&origin);
            col.fixed_rows_mut::<3>(3).copy_from(&axis);
            t *= motion(segment, qi);
        }
        let pose = t * self.tip_offset;
        let p = pose.translation.vector;
        for (i, segment) in self.segments.iter().enumerate() {
            let mut col = jacobian.column_mut(i);
            let axis: Vector3<f64> = col.fixed_rows::<3>(3).into_owned();
            if segment.prismatic {
                col.fixed_rows_mut::<3>(0).copy_from(&axis);
                col.fixed_rows_mut::<3>(3).fill(0.0);
            } else {
                let origin: Vector3<f64> = col.fixed_rows::<3>(0).into_owned();
                col.fixed_rows_mut::<3>(0)
                    .copy_from(&axis.cross(&(p - origin)));
            }
        }
        Ok(pose)
    }

    /// Whether `other` moves along the same joints with the same fixed transforms, up to its
    /// own tip offset: then one [`ChainPass`] serves both ([`Kinematics::chain_pass`],
    /// [`Kinematics::frame_from_pass`]).
    pub fn same_chain(&self, other: &Kinematics) -> bool {
        self.segments == other.segments && self.base == other.base
    }

    /// The pass over the joints at `q` that every frame of this chain shares: each joint's
    /// world axis and origin, and the last joint's moving frame. Allocates nothing once `pass`
    /// has this chain's size ([`ChainPass::new`]).
    pub fn chain_pass(&self, q: &[f64], pass: &mut ChainPass) -> Result<(), KinematicsError> {
        self.check_q(q)?;
        if pass.axes.len() != self.dof() {
            return Err(KinematicsError::WrongLength {
                expected: self.dof(),
                got: pass.axes.len(),
            });
        }
        let mut t = Isometry3::identity();
        for (i, (segment, &qi)) in self.segments.iter().zip(q).enumerate() {
            t *= segment.origin;
            pass.axes[i] = t.rotation * segment.axis.into_inner();
            pass.origins[i] = t.translation.vector;
            t *= motion(segment, qi);
        }
        pass.end = t;
        Ok(())
    }

    /// This frame's pose and Jacobian from a pass over its chain ([`Kinematics::chain_pass`] of
    /// a kinematics with [`Kinematics::same_chain`]): the same numbers as
    /// [`Kinematics::pose_and_jacobian`], operation for operation.
    pub fn frame_from_pass(
        &self,
        pass: &ChainPass,
        jacobian: &mut DMatrix<f64>,
    ) -> Result<Isometry3<f64>, KinematicsError> {
        self.check_jacobian(jacobian)?;
        if pass.axes.len() != self.dof() {
            return Err(KinematicsError::WrongLength {
                expected: self.dof(),
                got: pass.axes.len(),
            });
        }
        let pose = pass.end * self.tip_offset;
        let p = pose.translation.vector;
        for (i, segment) in self.segments.iter().enumerate() {
            let axis = pass.axes[i];
            let mut col = jacobian.column_mut(i);
            if segment.prismatic {
                col.fixed_rows_mut::<3>(0).copy_from(&axis);
                col.fixed_rows_mut::<3>(3).fill(0.0);
            } else {
                col.fixed_rows_mut::<3>(0)
                    .copy_from(&axis.cross(&(p - pass.origins[i])));
                col.fixed_rows_mut::<3>(3).copy_from(&axis);
            }
        }
        Ok(pose)
    }

    fn check_jacobian(&self, jacobian: &DMatrix<f64>) -> Result<(), KinematicsError> {
        let n = self.dof();
        if jacobian.nrows() != 6 || jacobian.ncols() != n {
            return Err(KinematicsError::WrongShape {
                rows: jacobian.nrows(),
                cols: jacobian.ncols(),
                n,
            });
        }
        Ok(())
    }
}

/// The per-joint part of forward kinematics that the frames of one chain share
/// ([`Kinematics::chain_pass`]): sized once for a chain of `n` joints.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainPass {
    axes: Vec<Vector3<f64>>,
    origins: Vec<Vector3<f64>>,
    end: Isometry3<f64>,
}

impl ChainPass {
    /// A pass for a chain of `n` joints.
    pub fn new(n: usize) -> Self {
        ChainPass {
            axes: vec![Vector3::zeros(); n],
            origins: vec![Vector3::zeros(); n],
            end: Isometry3::identity(),
        }
    }
}

/// The joint's own motion at position `q`.
fn motion(segment: &Segment, q: f64) -> Isometry3<f64> {
    if segment.prismatic {
        Isometry3::from_parts(
            Translation3::from(segment.axis.into_inner() * q),
            UnitQuaternion::identity(),
        )
    } else {
        Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&segment.axis, q),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotModel;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use taskc_stdlib::tiago;

    fn ee() -> (Kinematics, Vec<crate::model::JointLimits>) {
        let chain = RobotModel::from_urdf_str(tiago::URDF)
            .unwrap()
            .chain(tiago::BASE_LINK, tiago::EE_LINK)
            .unwrap();
        (Kinematics::from_chain(&chain), chain.limits())
    }

    fn random_q(rng: &mut ChaCha8Rng, limits: &[crate::model::JointLimits]) -> Vec<f64> {
        limits
            .iter()
            .map(|l| rng.random_range(l.lower..=l.upper))
            .collect()
    }

    #[test]
    fn jacobian_matches_finite_differences_of_the_pose() {
        let (kin, limits) = ee();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut jac = DMatrix::zeros(6, kin.dof());
        let h = 1e-6;
        for _ in 0..200 {
            let q = random_q(&mut rng, &limits);
            let pose = kin.pose_and_jacobian(&q, &mut jac).unwrap();
            assert!(
                (pose.translation.vector - kin.pose(&q).unwrap().translation.vector).norm() < 1e-14
            );
            for i in 0..kin.dof() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[i] += h;
                qm[i] -= h;
                let (tp, tm) = (kin.pose(&qp).unwrap(), kin.pose(&qm).unwrap());
                let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
                // ω from the rotation difference: R(q+h)·R(q−h)ᵀ ≈ exp([ω]× 2h).
                let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
                let col = jac.column(i);
                assert!(
                    (col.fixed_rows::<3>(0) - v).norm() < 1e-8,
                    "linear column {i}"
                );
                assert!(
                    (col.fixed_rows::<3>(3) - w).norm() < 1e-8,
                    "angular column {i}"
                );
            }
        }
    }

    #[test]
    fn prismatic_lift_moves_the_end_effector_straight_up() {
        let (kin, _) = ee();
        let mut q = tiago::HOME.to_vec();
        let p0 = kin.pose(&q).unwrap().translation.vector;
        q[0] += 0.1;
        let p1 = kin.pose(&q).unwrap().translation.vector;
        assert!((p1 - p0 - Vector3::new(0.0, 0.0, 0.1)).norm() < 1e-14);
        let mut jac = DMatrix::zeros(6, 8);
        kin.pose_and_jacobian(&q, &mut jac).unwrap();
        assert_eq!(jac.column(0).as_slice(), &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn offset_frame_is_the_tip_pose_times_the_offset() {
        let chain = RobotModel::from_urdf_str(tiago::URDF)
            .unwrap()
            .chain(tiago::BASE_LINK, tiago::WRIST_LINK)
            .unwrap();
        let wrist = Kinematics::from_chain(&chain);
        let offset = Isometry3::translation(0.0, 0.0, tiago::EE_OFFSET_Z);
        let ee_from_offset = wrist.clone().with_offset(offset);
        let (ee, _) = ee();
        let q = tiago::HOME;
        let a = ee.pose(&q).unwrap();
        let b = ee_from_offset.pose(&q).unwrap();
        assert!((a.translation.vector - b.translation.vector).norm() < 1e-14);
        assert!(a.rotation.angle_to(&b.rotation) < 1e-14);
        assert_eq!(wrist.tip(), "arm_7_link");
        assert_eq!(ee.joint_names(), tiago::JOINTS.map(String::from).as_slice());
    }

    #[test]
    fn frames_from_one_chain_pass_equal_their_own_passes() {
        let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
        let ee = Kinematics::from_chain(&model.chain(tiago::BASE_LINK, tiago::EE_LINK).unwrap());
        let wrist =
            Kinematics::from_chain(&model.chain(tiago::BASE_LINK, tiago::WRIST_LINK).unwrap());
        assert!(ee.same_chain(&wrist));
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let limits = model
            .chain(tiago::BASE_LINK, tiago::EE_LINK)
            .unwrap()
            .limits();
        let mut pass = ChainPass::new(8);
        let (mut a, mut b) = (DMatrix::zeros(6, 8), DMatrix::zeros(6, 8));
        for _ in 0..50 {
            let q = random_q(&mut rng, &limits);
            ee.chain_pass(&q, &mut pass).unwrap();
            for kin in [&ee, &wrist] {
                let pa = kin.pose_and_jacobian(&q, &mut a).unwrap();
                let pb = kin.frame_from_pass(&pass, &mut b).unwrap();
                // Operation for operation: the same bits.
                assert_eq!(pa, pb);
                assert_eq!(a, b);
            }
        }
    }

    #[test]
    fn wrong_sizes_are_errors() {
        let (kin, _) = ee();
        assert_eq!(
            kin.pose(&[0.0; 3]).unwrap_err(),
            KinematicsError::WrongLength {
                expected: 8,
                got: 3
            }
        );
        let mut jac = DMatrix::zeros(3, 8);
        assert!(matches!(
            kin.pose_and_jacobian(&tiago::HOME, &mut jac),
            Err(KinematicsError::WrongShape { .. })
        ));
    }
}
