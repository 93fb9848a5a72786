//! Tasks (thesis 2.3): what a task is, the frames and axes it acts on, where its reference comes
//! from, and its controller (Eq. 2.36).
//!
//! A task has a *type* (a [`TaskModel`]: joint position, Cartesian pose, indirect or measured
//! force, …) that gives its full state ξ, ξ̇, its full Jacobian and its compensation, read from a
//! [`Snapshot`] of the robot. Its [`Axes`] give the frame matrix F (Eq. 2.37–2.39); the controller
//! works with F·ξ quantities: J_F = Fᵀ·J (Eq. 2.40), desired velocity Fᵀ·(ξ̇* + ξ̇_comp).
//!
//! Cartesian kinds share one full space, `[position; η]` (6 rows), with η = log(Q·Q₀⁻¹) the
//! orientation relative to the frame's orientation when the controller started (Alg. 3, line 4).
//! A position task is that space with the linear axes selected, an orientation task with the
//! angular ones, a pose task with all six. Adding a task type is implementing [`TaskModel`].

use std::fmt::Debug;

use nalgebra::{DMatrix, Isometry3, Matrix3, UnitQuaternion, Vector3, Vector6};

use crate::quat;
use crate::reference::Reference;
use crate::robot::RobotState;

/// Everything a task may read at one tick: the virtual robot (the one the controller integrates)
/// and the physical one (what the sensors report).
#[derive(Debug, Clone, Copy)]
pub struct Snapshot<'a> {
    /// Control period Δt, s.
    pub dt: f64,
    /// Controller time, s.
    pub time: f64,
    /// Virtual joint positions.
    pub q: &'a [f64],
    /// Virtual joint velocities (last command).
    pub qd: &'a [f64],
    /// Virtual frames, by [`FrameId`].
    pub frames: &'a [FrameState],
    /// Physical robot state.
    pub physical: &'a RobotState,
    /// Physical frames (forward kinematics of the physical joint positions), by [`FrameId`].
    pub physical_frames: &'a [FrameState],
}

/// Index of a frame in the controller's frame table.
pub type FrameId = usize;

/// Kinematic state of one frame, computed once per tick and shared by every task.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameState {
    /// Pose in the world (base) frame.
    pub pose: Isometry3<f64>,
    /// Orientation when the controller started, Q₀.
    pub orientation0: UnitQuaternion<f64>,
    /// Geometric Jacobian, 6×n: linear over angular.
    pub jacobian: DMatrix<f64>,
    /// Linear and angular velocity, `J·q̇`.
    pub twist: Vector6<f64>,
    /// η = log(Q·Q₀⁻¹), rad.
    pub eta: Vector3<f64>,
    /// η̇ = J_l⁻¹(η)·ω.
    pub eta_rate: Vector3<f64>,
    /// Log-space pose Jacobian, 6×n: `[J_p; J_l⁻¹(η)·J_ω]`.
    pub log_jacobian: DMatrix<f64>,
}

impl FrameState {
    /// A frame at rest at the identity, for a robot with `n` joints.
    pub fn new(n: usize) -> Self {
        FrameState {
            pose: Isometry3::identity(),
            orientation0: UnitQuaternion::identity(),
            jacobian: DMatrix::zeros(6, n),
            twist: Vector6::zeros(),
            eta: Vector3::zeros(),
            eta_rate: Vector3::zeros(),
            log_jacobian: DMatrix::zeros(6, n),
        }
    }

    /// Recomputes twist and the log-space quantities from `pose`, `jacobian` and `qd`, without
    /// allocating.
    pub fn update_derived(&mut self, qd: &[f64]) {
        // On the 6-row columns as slices (the same sums in the same order).
        self.twist.fill(0.0);
        for (col, &v) in self.jacobian.as_slice().chunks_exact(6).zip(qd) {
            for (t, &jr) in self.twist.iter_mut().zip(col) {
                *t += jr * v;
            }
        }
        self.eta = quat::log(&(self.pose.rotation * self.orientation0.inverse()));
        let inv: Matrix3<f64> = quat::eta_rate_from_omega(&self.eta);
        let omega = Vector3::new(self.twist[3], self.twist[4], self.twist[5]);
        self.eta_rate = inv * omega;
        let columns = self.jacobian.as_slice().chunks_exact(6);
        for (to, col) in self
            .log_jacobian
            .as_mut_slice()
            .chunks_exact_mut(6)
            .zip(columns)
        {
            let e = inv * Vector3::new(col[3], col[4], col[5]);
            to[..3].copy_from_slice(&col[..3]);
            crate::kernels::copy(&mut to[3..], e.as_slice());
        }
    }

    /// `[p; η]`.
    pub fn log_pose(&self) -> Vector6<f64> {
        let p = self.pose.translation.vector;
        Vector6::new(p.x, p.y, p.z, self.eta.x, self.eta.y, self.eta.z)
    }

    /// `[ṗ; η̇]`.
    pub fn log_pose_rate(&self) -> Vector6<f64> {
        Vector6::new(
            self.twist[0],
            self.twist[1],
            self.twist[2],
            self.eta_rate.x,
            self.eta_rate.y,
            self.eta_rate.z,
        )
    }
}

/// The space a task's full state lives in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskSpace {
    /// Six rows `[linear; angular]`; the frame matrix is F = diag(R₁, R₂)·S (Eq. 2.37).
    Cartesian,
    /// One row per robot joint; F = S (Eq. 2.38).
    Joint,
}

/// A task type: its state, Jacobian and compensation in its full space.
pub trait TaskModel: Debug + Send {
    /// The type's name as the language writes it, e.g. `cartesian.pose`.
    fn name(&self) -> &'static str;

    /// Which full space the task lives in.
    fn space(&self) -> TaskSpace;

    /// The frame whose orientation the `frame`-expressed axes of a Cartesian task use.
    fn frame(&self) -> Option<FrameId> {
        None
    }

    /// Writes ξ and ξ̇ (full space).
    fn state(&self, s: &Snapshot<'_>, xi: &mut [f64], xi_dot: &mut [f64]);

    /// Writes the full Jacobian ∂ξ/∂q (rows of the full space × n).
    fn jacobian(&self, s: &Snapshot<'_>, out: &mut DMatrix<f64>);

    /// Whether [`TaskModel::jacobian`] writes the same matrix at every tick, whatever the
    /// snapshot (the joint tasks' identity). The controller then writes it, its rows of the
    /// augmented Jacobian and the task's QP block once, not per tick. False by default.
    fn constant_jacobian(&self) -> bool {
        false
    }

    /// Writes the task velocity compensation ξ̇_comp (full space); zero by default.
    fn compensation(&self, _s: &Snapshot<'_>, out: &mut [f64]) {
        out.fill(0.0);
    }
}

/// Joint positions (all joints; the axes select a subset).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct JointPosition;

impl TaskModel for JointPosition {
    fn constant_jacobian(&self) -> bool {
        true
    }
    fn name(&self) -> &'static str {
        "joint.position"
    }
    fn space(&self) -> TaskSpace {
        TaskSpace::Joint
    }
    fn state(&self, s: &Snapshot<'_>, xi: &mut [f64], xi_dot: &mut [f64]) {
        crate::kernels::copy(xi, s.q);
        crate::kernels::copy(xi_dot, s.qd);
    }
    fn jacobian(&self, _s: &Snapshot<'_>, out: &mut DMatrix<f64>) {
        identity(out);
    }
}

/// [`JointPosition`] with its error read from the physical robot (`feedback physical`): ξ is
/// the measured joint positions, ξ̇ the virtual robot's (the command), the Jacobian I.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhysicalJointPosition;

impl TaskModel for PhysicalJointPosition {
    fn constant_jacobian(&self) -> bool {
        true
    }
    fn name(&self) -> &'static str {
        "joint.position"
    }
    fn space(&self) -> TaskSpace {
        TaskSpace::Joint
    }
    fn state(&self, s: &Snapshot<'_>, xi: &mut [f64], xi_dot: &mut [f64]) {
        crate::kernels::copy(xi, &s.physical.q);
        crate::kernels::copy(xi_dot, s.qd);
    }
    fn jacobian(&self, _s: &Snapshot<'_>, out: &mut DMatrix<f64>) {
        identity(out);
    }
}

/// The pose of a frame in log space, `[p; η]`: position, orientation or pose by its axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CartesianPose {
    /// The frame.
    pub frame: FrameId,
}

impl TaskModel for CartesianPose {
    fn name(&self) -> &'static str {
        "cartesian.pose"
    }
    fn space(&self) -> TaskSpace {
        TaskSpace::Cartesian
    }
    fn frame(&self) -> Option<FrameId> {
        Some(self.frame)
    }
    fn state(&self, s: &Snapshot<'_>, xi: &mut [f64], xi_dot: &mut [f64]) {
        let f = &s.frames[self.frame];
        xi.copy_from_slice(f.log_pose().as_slice());
        xi_dot.copy_from_slice(f.log_pose_rate().as_slice());
    }
    fn jacobian(&self, s: &Snapshot<'_>, out: &mut DMatrix<f64>) {
        // As slices (same shape, both column-major): a memcpy, not nalgebra's generic copy.
        out.as_mut_slice()
            .copy_from_slice(s.frames[self.frame].log_jacobian.as_slice());
    }
}

/// [`CartesianPose`] with its error read from the physical robot (`feedback physical`): ξ is the
/// physical frame's `[p; η]`, η taken against the virtual frame's Q₀ (the references' origin),
/// ξ̇ and the Jacobian the virtual robot's, so Eq. 2.36 drives the virtual robot until the
/// physical frame is where the reference is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhysicalCartesianPose {
    /// The frame.
    pub frame: FrameId,
}

impl TaskModel for PhysicalCartesianPose {
    fn name(&self) -> &'static str {
        "cartesian.pose"
    }
    fn space(&self) -> TaskSpace {
        TaskSpace::Cartesian
    }
    fn frame(&self) -> Option<FrameId> {
        Some(self.frame)
    }
    fn state(&self, s: &Snapshot<'_>, xi: &mut [f64], xi_dot: &mut [f64]) {
        let (v, p) = (&s.frames[self.frame], &s.physical_frames[self.frame]);
        let position = p.pose.translation.vector;
        let eta = quat::log(&(p.pose.rotation * v.orientation0.inverse()));
        xi[..3].copy_from_slice(position.as_slice());
        xi[3..].copy_from_slice(eta.as_slice());
        xi_dot.copy_from_slice(v.log_pose_rate().as_slice());
    }
    fn jacobian(&self, s: &Snapshot<'_>, out: &mut DMatrix<f64>) {
        // As slices (same shape, both column-major): a memcpy, not nalgebra's generic copy.
        out.as_mut_slice()
            .copy_from_slice(s.frames[self.frame].log_jacobian.as_slice());
    }
}

/// Indirect force (thesis 2.3, 3.5): a spring of stiffness K between the virtual and the physical
/// frame, ξ = K·(x_v − x_p) in log space. Its compensation K·ẋ_p removes the physical motion
/// from ξ̇ so that the Jacobian K·J_v maps virtual joint velocities alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndirectForce {
    /// The frame.
    pub frame: FrameId,
    /// Spring stiffness per row, N/m (linear) and N·m/rad (angular): the task's `spring`
    /// (`taskc_lang::ir::Task::stiffness`, default 1000 on every row).
    pub stiffness: [f64; 6],
}

impl TaskModel for IndirectForce {
    fn name(&self) -> &'static str {
        "force.indirect"
    }
    fn space(&self) -> TaskSpace {
        TaskSpace::Cartesian
    }
    fn frame(&self) -> Option<FrameId> {
        Some(self.frame)
    }
    fn state(&self, s: &Snapshot<'_>, xi: &mut [f64], xi_dot: &mut [f64]) {
        let (v, p) = (&s.frames[self.frame], &s.physical_frames[self.frame]);
        let (xv, xp) = (v.log_pose(), p.log_pose());
        let (dv, dp) = (v.log_pose_rate(), p.log_pose_rate());
        for r in 0..6 {
            xi[r] = self.stiffness[r] * (xv[r] - xp[r]);
            xi_dot[r] = self.stiffness[r] * (dv[r] - dp[r]);
        }
    }
    fn jacobian(&self, s: &Snapshot<'_>, out: &mut DMatrix<f64>) {
        let j = &s.frames[self.frame].log_jacobian;
        for r in 0..6 {
            for c in 0..j.ncols() {
                out[(r, c)] = self.stiffness[r] * j[(r, c)];
            }
        }
    }
    fn compensation(&self, s: &Snapshot<'_>, out: &mut [f64]) {
        let dp = s.physical_frames[self.frame].log_pose_rate();
        for r in 0..6 {
            out[r] = self.stiffness[r] * dp[r];
        }
    }
}

/// Measured force: the wrench of the wrist F/T sensor, rotated into the world frame
/// (`[force; torque]`). Its Jacobian assumes a contact of stiffness K_c: ξ̇ ≈ K_c·J·q̇. ξ̇ is taken
/// as K_c·J·q̇_v (the sensor's own rate is too noisy to differentiate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasuredForce {
    /// The sensor frame.
    pub frame: FrameId,
    /// Assumed contact stiffness per row, N/m (force rows) and N·m/rad (torque rows): the task's
    /// `stiffness` (`taskc_lang::ir::Task::stiffness`, default 1000 on every row).
    pub contact_stiffness: [f64; 6],
}

impl TaskModel for MeasuredForce {
    fn name(&self) -> &'static str {
        "force.measured"
    }
    fn space(&self) -> TaskSpace {
        TaskSpace::Cartesian
    }
    fn frame(&self) -> Option<FrameId> {
        Some(self.frame)
    }
    fn state(&self, s: &Snapshot<'_>, xi: &mut [f64], xi_dot: &mut [f64]) {
        let wrench = s.physical.wrench.unwrap_or_default();
        let r = s.physical_frames[self.frame].pose.rotation;
        let f = r * Vector3::from(wrench.force);
        let t = r * Vector3::from(wrench.torque);
        xi[..3].copy_from_slice(f.as_slice());
        xi[3..6].copy_from_slice(t.as_slice());
        let twist = &s.frames[self.frame].twist;
        for row in 0..6 {
            xi_dot[row] = self.contact_stiffness[row] * twist[row];
        }
    }
    fn jacobian(&self, s: &Snapshot<'_>, out: &mut DMatrix<f64>) {
        let j = &s.frames[self.frame].jacobian;
        for r in 0..6 {
            for c in 0..j.ncols() {
                out[(r, c)] = self.contact_stiffness[r] * j[(r, c)];
            }
        }
    }
}

/// In which frame a block of three Cartesian axes is expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Expressed {
    /// The world (base) frame: R = I.
    World,
    /// The task's own frame (e.g. the end-effector): R = R_frame, read from the virtual robot.
    Frame,
}

/// Three axes of a Cartesian block and the frame they are expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AxisBlock {
    /// Frame of the block's rotation matrix.
    pub expressed: Expressed,
    /// Which of x, y, z are controlled.
    pub select: [bool; 3],
}

impl AxisBlock {
    /// No axis.
    pub const NONE: AxisBlock = AxisBlock {
        expressed: Expressed::World,
        select: [false; 3],
    };
    /// x, y and z of the world frame.
    pub const WORLD_XYZ: AxisBlock = AxisBlock {
        expressed: Expressed::World,
        select: [true; 3],
    };
    /// x, y and z of the task's frame.
    pub const FRAME_XYZ: AxisBlock = AxisBlock {
        expressed: Expressed::Frame,
        select: [true; 3],
    };

    fn count(&self) -> usize {
        self.select.iter().filter(|s| **s).count()
    }
}

/// The frame matrix F of a task (Eq. 2.37–2.39), given by its selected axes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Axes {
    /// Cartesian: linear and angular blocks.
    Cartesian {
        /// Rows 0–2.
        linear: AxisBlock,
        /// Rows 3–5.
        angular: AxisBlock,
    },
    /// Joint space: the selected joint indices, in order.
    Joints(Vec<usize>),
}

impl Axes {
    /// Position only, world axes: F = [I₃; 0].
    pub fn position() -> Self {
        Axes::Cartesian {
            linear: AxisBlock::WORLD_XYZ,
            angular: AxisBlock::NONE,
        }
    }
    /// Orientation only, world axes: F = [0; I₃].
    pub fn orientation() -> Self {
        Axes::Cartesian {
            linear: AxisBlock::NONE,
            angular: AxisBlock::WORLD_XYZ,
        }
    }
    /// Full pose, world axes: F = I₆.
    pub fn pose() -> Self {
        Axes::Cartesian {
            linear: AxisBlock::WORLD_XYZ,
            angular: AxisBlock::WORLD_XYZ,
        }
    }
    /// All `n` joints: F = Iₙ.
    pub fn all_joints(n: usize) -> Self {
        Axes::Joints((0..n).collect())
    }

    /// The task dimension m (columns of F).
    pub fn dim(&self) -> usize {
        match self {
            Axes::Cartesian { linear, angular } => linear.count() + angular.count(),
            Axes::Joints(j) => j.len(),
        }
    }

    /// Whether F depends on the frame's orientation: a selected axis of a block expressed in the
    /// frame. World and joint axes give a constant F.
    pub fn rotates(&self) -> bool {
        match self {
            Axes::Cartesian { linear, angular } => [linear, angular]
                .iter()
                .any(|b| b.expressed == Expressed::Frame && b.select.contains(&true)),
            Axes::Joints(_) => false,
        }
    }

    /// Writes F (full rows × m) for the given frame orientation (used by `Frame` blocks).
    pub fn write_frame_matrix(&self, rotation: &UnitQuaternion<f64>, out: &mut DMatrix<f64>) {
        out.fill(0.0);
        match self {
            Axes::Cartesian { linear, angular } => {
                let r = rotation.to_rotation_matrix();
                let mut col = 0;
                for (block, offset) in [(linear, 0), (angular, 3)] {
                    for k in 0..3 {
                        if !block.select[k] {
                            continue;
                        }
                        for row in 0..3 {
                            out[(offset + row, col)] = match block.expressed {
                                Expressed::World => f64::from(u8::from(row == k)),
                                Expressed::Frame => r[(row, k)],
                            };
                        }
                        col += 1;
                    }
                }
            }
            Axes::Joints(joints) => {
                for (col, &j) in joints.iter().enumerate() {
                    out[(j, col)] = 1.0;
                }
            }
        }
    }
}

/// The controller parameters of Eq. 2.36: ξ̇* = ξ̇ + (M·ξ̈_r + D·(ξ̇_r − ξ̇) + K·(ξ_r − ξ))·Δt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Reference-acceleration feed-forward M.
    pub m: f64,
    /// Velocity gain D, 1/s.
    pub d: f64,
    /// Position gain K, 1/s².
    pub k: f64,
}

impl Gains {
    /// (M, D, K).
    pub const fn new(m: f64, d: f64, k: f64) -> Self {
        Gains { m, d, k }
    }

    /// Eq. 2.36 for one row.
    pub fn desired_velocity(
        &self,
        dt: f64,
        xi: f64,
        xi_dot: f64,
        r: f64,
        r_dot: f64,
        r_ddot: f64,
    ) -> f64 {
        xi_dot + (self.m * r_ddot + self.d * (r_dot - xi_dot) + self.k * (r - xi)) * dt
    }
}

/// Bounds on the position and velocity of a Cartesian task's frame origin (world axes), enforced
/// as linearized inequalities on the commanded velocity (thesis Eqs. 3.1–3.3, B.4–B.6).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CartesianBounds {
    /// Lower and upper position, m.
    pub position: Option<([f64; 3], [f64; 3])>,
    /// Lower and upper velocity, m/s.
    pub velocity: Option<([f64; 3], [f64; 3])>,
}

/// One task of a hierarchy.
#[derive(Debug)]
pub struct Task {
    /// Name, unique in the hierarchy.
    pub name: String,
    /// Its model: the type's state, Jacobian and compensation.
    pub model: Box<dyn TaskModel>,
    /// Frame matrix F by axes.
    pub axes: Axes,
    /// Reference source.
    pub reference: Box<dyn Reference>,
    /// (M, D, K) of every selected axis without its own entry in `axis_gains`.
    pub gains: Gains,
    /// Per selected axis (column of F), when the axes differ (Table 3.5: position (0, 80, 0),
    /// orientation (1, 80, 300)); empty means `gains` everywhere.
    pub axis_gains: Vec<Gains>,
    /// Cartesian bounds, for Cartesian tasks.
    pub bounds: CartesianBounds,
    /// Whether this task asks for the joint limits of Eq. 2.54 on the command.
    pub joint_limits: bool,
    /// This task object's identity ([`Task::id`]).
    pub(crate) id: u64,
}

/// A new task identity: a counter, unique in the process.
pub(crate) fn fresh_task_id() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl Task {
    /// The identity of this task object, its reference and its solver state: unique per task
    /// built, and kept by a plan swap that keeps the task
    /// ([`Controller::swap_plan`](crate::controller::Controller::swap_plan)).
    pub fn id(&self) -> u64 {
        self.id
    }

    /// A task with no bounds and no joint limits.
    pub fn new(
        name: &str,
        model: impl TaskModel + 'static,
        axes: Axes,
        reference: impl Reference + 'static,
        gains: Gains,
    ) -> Self {
        Task {
            name: name.to_owned(),
            model: Box::new(model),
            axes,
            reference: Box::new(reference),
            gains,
            axis_gains: Vec::new(),
            bounds: CartesianBounds::default(),
            joint_limits: false,
            id: fresh_task_id(),
        }
    }

    /// With gains per selected axis (one entry per column of F, in axis order).
    pub fn with_axis_gains(mut self, gains: Vec<Gains>) -> Self {
        self.axis_gains = gains;
        self
    }

    /// With Cartesian bounds.
    pub fn with_bounds(mut self, bounds: CartesianBounds) -> Self {
        self.bounds = bounds;
        self
    }

    /// With the joint limits of Eq. 2.54.
    pub fn with_joint_limits(mut self) -> Self {
        self.joint_limits = true;
        self
    }

    /// Rows of the full space (6 or n).
    pub fn full_dim(&self, n: usize) -> usize {
        match self.model.space() {
            TaskSpace::Cartesian => 6,
            TaskSpace::Joint => n,
        }
    }
}

/// `out ← I`, the storage zeroed at once (nalgebra's `fill_with_identity` writes entry by entry:
/// on 30 joints that was a tenth of a tick of one-joint tasks).
fn identity(out: &mut DMatrix<f64>) {
    out.as_mut_slice().fill(0.0);
    out.fill_diagonal(1.0);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_matrix_of_eq_2_39_selects_world_x_and_frame_z() {
        let axes = Axes::Cartesian {
            linear: AxisBlock {
                expressed: Expressed::World,
                select: [true, false, false],
            },
            angular: AxisBlock {
                expressed: Expressed::Frame,
                select: [false, false, true],
            },
        };
        assert_eq!(axes.dim(), 2);
        let r = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.9);
        let mut f = DMatrix::zeros(6, 2);
        axes.write_frame_matrix(&r, &mut f);
        let rz = r.to_rotation_matrix().matrix().column(2).into_owned();
        assert_eq!(f.column(0).as_slice(), &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(&f.column(1).as_slice()[3..], rz.as_slice());
        assert_eq!(&f.column(1).as_slice()[..3], &[0.0; 3]);
    }

    #[test]
    fn joint_subset_frame_matrix_picks_columns_of_the_identity() {
        let axes = Axes::Joints(vec![0, 3]);
        let mut f = DMatrix::zeros(8, 2);
        axes.write_frame_matrix(&UnitQuaternion::identity(), &mut f);
        assert_eq!(f[(0, 0)], 1.0);
        assert_eq!(f[(3, 1)], 1.0);
        assert_eq!(f.sum(), 2.0);
    }

    #[test]
    fn eq_2_36_with_velocity_only_gains_damps_toward_the_reference_rate() {
        let g = Gains::new(0.0, 80.0, 0.0);
        // ξ̇ = 1, reference 0: 1 + 80·(0 − 1)·0.002 = 0.84.
        assert!((g.desired_velocity(0.002, 5.0, 1.0, 0.0, 0.0, 0.0) - 0.84).abs() < 1e-15);
        let g = Gains::new(1.0, 80.0, 300.0);
        let v = g.desired_velocity(0.002, 0.0, 0.0, 0.1, 0.2, 3.0);
        assert!((v - (3.0 + 80.0 * 0.2 + 300.0 * 0.1) * 0.002).abs() < 1e-15);
    }
}
