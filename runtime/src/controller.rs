//! One control tick (thesis Alg. 3, DESIGN.md "One control tick") as an API.
//!
//! [`Controller::tick`] takes the physical robot's state and returns the next position command
//! of the virtual robot:
//!
//! 1. virtual and physical frames: forward kinematics, Jacobians, η = log(Q·Q₀⁻¹), η̇;
//! 2. per task: state, reference, desired velocity (Eq. 2.36), compensation, frame matrix F,
//!    J̃ = FᵀJ (Eq. 2.40), stacked into the augmented Jacobian;
//! 3. the generalized projector P = [P₁ … Pₙₜ] (Alg. 1, 2) from the priority matrix;
//! 4. the composition ([`Objective`]): by default the coupled solve of [`crate::coupled`],
//!    (Σᵢ Pᵢ·J̃ᵢᵀ·J̃ᵢ + ρI)·q̇* = Σᵢ Pᵢ·J̃ᵢᵀ·vᵢ, then a QP in q̇ for the joint rows
//!    (Eq. 2.52–2.54, always) and the Cartesian bounds on J_p·q̇; or the thesis's QP (Eq. 2.48–2.57)
//!    with H, f per task, joint-limit shaping on P·x and Cartesian bounds on J_p·P·x. Either way the
//!    exact unconstrained answer when no row binds, else the warm active set or clarabel;
//! 5. q_v ← q_v + q̇·Δt, clamped to the position limits as a last safety net.
//!
//! Everything is sized in [`Controller::new`]; a tick allocates nothing (clarabel's solve, when
//! the constraints are active, aside). A failed or infeasible QP, or a non-finite value anywhere,
//! gives the safe command — hold: zero velocity — and a reported event; NaN never leaves.

use nalgebra::{DMatrix, UnitQuaternion};
use thiserror::Error;

use crate::coupled::{
    CoupledWorkspace, SINGULAR_THRESHOLD, damp_singular_directions, priority_weights,
};
use crate::kinematics::Kinematics;
use crate::model::JointLimits;
use crate::projector::{DEFAULT_EPSILON, ProjectorWorkspace, Weighting};
use crate::qp::{FailureKind, Qp, QpStatus};
use crate::robot::RobotState;
use crate::task::{FrameState, RefSample, Snapshot, Task, TaskSpace};

/// Settings of a controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerConfig {
    /// Control period Δt, s.
    pub dt: f64,
    /// Regularization ρ added to H (Eq. 2.48 ff.).
    pub rho: f64,
    /// Gram–Schmidt tolerance ε of the projector.
    pub epsilon: f64,
    /// What each task's term of the QP objective measures.
    pub objective: Objective,
}

/// How the tasks' desired velocities are composed into one joint command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Objective {
    /// The default: the command q̇ solves Σᵢ Pᵢ·J̃ᵢᵀ·(J̃ᵢ·q̇ − vᵢ) + ρ·q̇ = 0, each task's error
    /// measured on the *whole* command and seen through its own projector (see
    /// [`crate::coupled`]), then the robot's limits by a QP in q̇. Right for every priority
    /// matrix: strict levels are exact and compensated, equal levels are their union, soft
    /// levels a weighted compromise.
    #[default]
    Coupled,
    /// The thesis's Eq. 2.51: ‖ξ̇*ᵢ − J̃ᵢ·q̇′ᵢ‖², each task's q̇′ᵢ optimized as if alone and then
    /// projected (q̇ = P·q̇′). What a projection removes from q̇′ᵢ is lost to task i, and tasks
    /// that share directions re-issue each other's velocity (unstable at equal priority).
    Thesis,
    /// ‖ξ̇*ᵢ − J̃ᵢ·Pᵢ·q̇′ᵢ‖²: each task optimizes its *projected* velocity, so it gets the best
    /// velocity its projector leaves it (a soft or lower task is not weakened by the projection).
    Projected,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig {
            dt: 0.002,
            rho: 1e-6,
            epsilon: DEFAULT_EPSILON,
            objective: Objective::Coupled,
        }
    }
}

/// A named frame of the robot that tasks refer to by index.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Name (`ee`, `wrist_ft`, …).
    pub name: String,
    /// Its kinematics.
    pub kinematics: Kinematics,
}

/// Why a controller could not be built or ticked.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControllerError {
    /// The setup is inconsistent.
    #[error("{0}")]
    Setup(String),
    /// The robot state does not fit the controller.
    #[error("robot state has {got} joints, the controller drives {expected}")]
    StateSize {
        /// Joints of the controller.
        expected: usize,
        /// Joints in the state.
        got: usize,
    },
}

/// What happened at a tick that the user should know about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// The QP failed; the command is hold (zero velocity).
    QpFailed(FailureKind),
    /// The projector rejected its input (non-finite Jacobian); the command is hold.
    ProjectorFailed,
    /// A task state or reference was not finite; the command is hold.
    NonFinite,
    /// The integrated position had to be clamped into its limits (by more than 1e-9).
    PositionClamped,
}

/// Per-task diagnostics of the last tick.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskDiagnostics {
    /// Task name.
    pub name: String,
    /// Fᵀ·(ξ_r − ξ): the error on the task's axes.
    pub error: Vec<f64>,
    /// The reference on the task's axes, Fᵀ·ξ_r.
    pub reference: Vec<f64>,
    /// The reference rate, Fᵀ·ξ̇_r.
    pub reference_rate: Vec<f64>,
    /// The virtual robot's task state Fᵀ·ξ (before this tick's command).
    pub state: Vec<f64>,
    /// The virtual task velocity Fᵀ·ξ̇ (at the last command).
    pub state_rate: Vec<f64>,
    /// The physical robot's task state: the task's state computed from the physical joint
    /// positions and velocities, on the same axes (zero for an indirect force, which is the
    /// spring between the two robots).
    pub physical_state: Vec<f64>,
    /// The physical task velocity.
    pub physical_rate: Vec<f64>,
    /// Desired task velocity Fᵀ·(ξ̇* + ξ̇_comp).
    pub desired_velocity: Vec<f64>,
    /// Achieved task velocity J̃·q̇_cmd.
    pub achieved_velocity: Vec<f64>,
    /// Directions of this task the projector kept as independent (≤ its dimension).
    pub rank: usize,
    /// Whether one of this task's Cartesian bounds is active.
    pub bound_active: bool,
}

impl TaskDiagnostics {
    /// Euclidean norm of [`error`](TaskDiagnostics::error).
    pub fn error_norm(&self) -> f64 {
        self.error.iter().map(|e| e * e).sum::<f64>().sqrt()
    }
}

/// The result of a tick.
#[derive(Debug, Clone, PartialEq)]
pub struct TickOutput {
    /// Controller time after the tick, s.
    pub time: f64,
    /// The virtual joint positions: the position command.
    pub q: Vec<f64>,
    /// The commanded joint velocity P·x.
    pub qd: Vec<f64>,
    /// How the QP was solved.
    pub qp: QpStatus,
    /// Joints whose limit row (Eq. 2.54) is active.
    pub joint_limit_active: Vec<bool>,
    /// Events of this tick (empty when all went well).
    pub events: Vec<Event>,
    /// Per task, in hierarchy order.
    pub tasks: Vec<TaskDiagnostics>,
}

#[derive(Debug)]
struct TaskBuffers {
    full: usize,
    m: usize,
    row: usize,
    xi: Vec<f64>,
    xi_dot: Vec<f64>,
    xi_p: Vec<f64>,
    xi_dot_p: Vec<f64>,
    comp: Vec<f64>,
    reference: RefSample,
    jacobian: DMatrix<f64>,
    frame_matrix: DMatrix<f64>,
    /// J̃ᵢ·Pᵢ (only with [`Objective::Projected`]).
    projected: DMatrix<f64>,
    bound_row: Option<usize>,
}

/// The hierarchical velocity controller of one robot.
#[derive(Debug)]
pub struct Controller {
    config: ControllerConfig,
    n: usize,
    limits: Vec<JointLimits>,
    frames: Vec<Frame>,
    virtual_frames: Vec<FrameState>,
    physical_frames: Vec<FrameState>,
    tasks: Vec<Task>,
    buffers: Vec<TaskBuffers>,
    priority: DMatrix<f64>,
    j_aug: DMatrix<f64>,
    v_aug: Vec<f64>,
    projector: ProjectorWorkspace,
    p: DMatrix<f64>,
    ranks: Vec<usize>,
    qp: Qp,
    /// The coupled composition's solve and its limit QP in q̇ (one block of n variables).
    coupled: CoupledWorkspace,
    qp_q: Qp,
    task_rows: Vec<(usize, usize)>,
    /// Per task: whether its weak directions are damped (Cartesian motion tasks).
    singular_robust: Vec<bool>,
    /// The task velocities after [`damp_singular_directions`].
    v_robust: Vec<f64>,
    weights: Vec<f64>,
    qd_prev: Vec<f64>,
    output: TickOutput,
}

impl Controller {
    /// A controller over `tasks` (in hierarchy order, matching the rows of `priority`), for a robot
    /// with these joint `limits`, starting with the virtual robot at `q0` (the physical robot's
    /// positions, Alg. 3). Task references are started here.
    pub fn new(
        frames: Vec<Frame>,
        limits: Vec<JointLimits>,
        mut tasks: Vec<Task>,
        priority: DMatrix<f64>,
        config: ControllerConfig,
        q0: &[f64],
    ) -> Result<Self, ControllerError> {
        let n = limits.len();
        let setup = |s: String| Err(ControllerError::Setup(s));
        if q0.len() != n {
            return setup(format!(
                "initial posture has {} joints, the limits {n}",
                q0.len()
            ));
        }
        if !(config.dt > 0.0 && config.dt.is_finite()) {
            return setup(format!(
                "control period must be positive, got {}",
                config.dt
            ));
        }
        if tasks.is_empty() {
            return setup("a controller needs at least one task".into());
        }
        let nt = tasks.len();
        if priority.nrows() != nt || priority.ncols() != nt {
            return setup(format!(
                "priority matrix is {}×{}, expected {nt}×{nt} for {nt} tasks",
                priority.nrows(),
                priority.ncols()
            ));
        }
        for f in &frames {
            if f.kinematics.dof() != n {
                return setup(format!(
                    "frame `{}` has {} joints, the robot {n}",
                    f.name,
                    f.kinematics.dof()
                ));
            }
        }
        for (i, (l, q)) in limits.iter().zip(q0).enumerate() {
            if !(l.lower <= *q && *q <= l.upper) {
                return setup(format!(
                    "joint {i} starts at {q}, outside its limits [{}, {}]",
                    l.lower, l.upper
                ));
            }
        }
        let mut buffers = Vec::with_capacity(nt);
        let mut row = 0;
        let mut bound_rows = 0;
        // The robot's position and velocity limits (Eq. 2.52–2.54) bound every command, whether
        // or not a task says `limits joints`.
        let base_rows = n;
        for task in &tasks {
            let full = task.full_dim(n);
            let m = task.axes.dim();
            if let crate::task::Axes::Joints(j) = &task.axes {
                if task.model.space() != TaskSpace::Joint || j.iter().any(|&j| j >= n) {
                    return setup(format!(
                        "task `{}`: joint axes do not fit its type or the robot",
                        task.name
                    ));
                }
            } else if task.model.space() != TaskSpace::Cartesian {
                return setup(format!(
                    "task `{}`: Cartesian axes on a joint-space type",
                    task.name
                ));
            }
            if let Some(f) = task.model.frame()
                && f >= frames.len()
            {
                return setup(format!(
                    "task `{}` refers to frame {f}, there are {}",
                    task.name,
                    frames.len()
                ));
            }
            if !task.axis_gains.is_empty() && task.axis_gains.len() != m {
                return setup(format!(
                    "task `{}` has gains for {} axes, but {m} axes are selected",
                    task.name,
                    task.axis_gains.len()
                ));
            }
            let bounded = task.bounds.position.is_some() || task.bounds.velocity.is_some();
            if bounded && task.model.frame().is_none() {
                return setup(format!(
                    "task `{}` has Cartesian bounds but no frame",
                    task.name
                ));
            }
            let bound_row = bounded.then(|| {
                let r = base_rows + 3 * bound_rows;
                bound_rows += 1;
                r
            });
            buffers.push(TaskBuffers {
                full,
                m,
                row,
                xi: vec![0.0; full],
                xi_dot: vec![0.0; full],
                xi_p: vec![0.0; full],
                xi_dot_p: vec![0.0; full],
                comp: vec![0.0; full],
                reference: RefSample::zeros(full),
                jacobian: DMatrix::zeros(full, n),
                frame_matrix: DMatrix::zeros(full, m),
                projected: DMatrix::zeros(m, n),
                bound_row,
            });
            row += m;
        }
        let n_rows = base_rows + 3 * bound_rows;
        let sizes: Vec<usize> = buffers.iter().map(|b| b.m).collect();
        let mut virtual_frames = vec![FrameState::new(n); frames.len()];
        let mut physical_frames = vec![FrameState::new(n); frames.len()];
        let zeros = vec![0.0; n];
        for (k, f) in frames.iter().enumerate() {
            for states in [&mut virtual_frames, &mut physical_frames] {
                let s = &mut states[k];
                s.pose = f
                    .kinematics
                    .pose_and_jacobian(q0, &mut s.jacobian)
                    .map_err(|e| ControllerError::Setup(e.to_string()))?;
                s.orientation0 = s.pose.rotation;
                s.update_derived(&zeros);
            }
        }
        let physical = RobotState::at_rest(q0);
        // Start every reference from the task's initial state.
        for (task, buf) in tasks.iter_mut().zip(&mut buffers) {
            let snapshot = Snapshot {
                dt: config.dt,
                time: 0.0,
                q: q0,
                qd: &zeros,
                frames: &virtual_frames,
                physical: &physical,
                physical_frames: &physical_frames,
            };
            task.model.state(&snapshot, &mut buf.xi, &mut buf.xi_dot);
            let q0_frame: Option<UnitQuaternion<f64>> =
                task.model.frame().map(|f| virtual_frames[f].orientation0);
            task.reference.start(&buf.xi, q0_frame.as_ref());
        }
        let output = TickOutput {
            time: 0.0,
            q: q0.to_vec(),
            qd: vec![0.0; n],
            qp: QpStatus::Unconstrained,
            joint_limit_active: vec![false; n],
            events: Vec::with_capacity(4),
            tasks: tasks
                .iter()
                .zip(&buffers)
                .map(|(t, b)| TaskDiagnostics {
                    name: t.name.clone(),
                    error: vec![0.0; b.m],
                    reference: vec![0.0; b.m],
                    reference_rate: vec![0.0; b.m],
                    state: vec![0.0; b.m],
                    state_rate: vec![0.0; b.m],
                    physical_state: vec![0.0; b.m],
                    physical_rate: vec![0.0; b.m],
                    desired_velocity: vec![0.0; b.m],
                    achieved_velocity: vec![0.0; b.m],
                    rank: 0,
                    bound_active: false,
                })
                .collect(),
        };
        let task_rows = buffers.iter().map(|b| (b.row, b.m)).collect();
        let singular_robust = tasks
            .iter()
            .map(|t| {
                t.model.space() == TaskSpace::Cartesian && !t.model.name().starts_with("force")
            })
            .collect();
        Ok(Controller {
            task_rows,
            singular_robust,
            v_robust: vec![0.0; row],
            config,
            n,
            limits,
            frames,
            virtual_frames,
            physical_frames,
            tasks,
            buffers,
            weights: vec![1.0; nt],
            priority,
            j_aug: DMatrix::zeros(row, n),
            v_aug: vec![0.0; row],
            projector: ProjectorWorkspace::new(n, &sizes),
            p: DMatrix::zeros(n, nt * n),
            ranks: vec![0; nt],
            qp: Qp::new(n, nt, n_rows, config.rho),
            coupled: CoupledWorkspace::new(n),
            qp_q: Qp::new(n, 1, n_rows, config.rho),
            qd_prev: vec![0.0; n],
            output,
        })
    }

    /// The control period Δt, s.
    pub fn dt(&self) -> f64 {
        self.config.dt
    }

    /// The tasks, in hierarchy order.
    pub fn tasks(&self) -> &[Task] {
        &self.tasks
    }

    /// The frames tasks refer to.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The virtual frames after the last tick's kinematics (at the positions before its command).
    pub fn virtual_frames(&self) -> &[FrameState] {
        &self.virtual_frames
    }

    /// The physical robot's frames at the last tick.
    pub fn physical_frames(&self) -> &[FrameState] {
        &self.physical_frames
    }

    /// The priority matrix.
    pub fn priority(&self) -> &DMatrix<f64> {
        &self.priority
    }

    /// Replaces the priority matrix (same size, entries in [0, 1]); takes effect next tick.
    pub fn set_priority(&mut self, priority: DMatrix<f64>) -> Result<(), ControllerError> {
        if priority.shape() != self.priority.shape() {
            return Err(ControllerError::Setup(format!(
                "priority matrix is {}×{}, expected {}×{}",
                priority.nrows(),
                priority.ncols(),
                self.priority.nrows(),
                self.priority.ncols()
            )));
        }
        if priority.iter().any(|a| !(0.0..=1.0).contains(a)) {
            return Err(ControllerError::Setup(
                "priority entries must lie in [0, 1]".into(),
            ));
        }
        self.priority = priority;
        Ok(())
    }

    /// Swaps in the plan of `next` (its tasks, references, gains, bounds, priority matrix) and
    /// keeps this controller's state: time, the virtual robot's q and q̇, the frames and their
    /// orientation origins, the QP's warm active set and solver (when the new QP has the same
    /// shape) and the coupled solve's workspace. `reuse[i] = Some(j)` keeps this controller's task
    /// `j` (its object, its reference with a DMP-MPC's warm plan, its [`Task::id`]) as the new
    /// task `i`: the caller has checked that the two are the same task. The other new tasks'
    /// references are started again from the carried state (an `init` source holds the task
    /// where the virtual robot is now). Takes effect at the next tick.
    pub fn swap_plan(
        &mut self,
        mut next: Controller,
        reuse: &[Option<usize>],
    ) -> Result<(), ControllerError> {
        let setup = |s: String| Err(ControllerError::Setup(s));
        if next.n != self.n || next.config.dt != self.config.dt {
            return setup(format!(
                "the new plan drives {} joints at Δt = {} s, this one {} at {} s",
                next.n, next.config.dt, self.n, self.config.dt
            ));
        }
        if next.frames.len() != self.frames.len()
            || next
                .frames
                .iter()
                .zip(&self.frames)
                .any(|(a, b)| a.name != b.name)
        {
            return setup("the new plan has other frames".into());
        }
        if reuse.len() != next.tasks.len() {
            return setup(format!(
                "{} reuse entries for {} tasks",
                reuse.len(),
                next.tasks.len()
            ));
        }
        let mut taken = vec![false; self.tasks.len()];
        for (i, r) in reuse.iter().enumerate() {
            let Some(j) = *r else { continue };
            let (Some(old), new) = (self.tasks.get(j), &next.tasks[i]) else {
                return setup(format!("reuse of task {j}: there are {}", self.tasks.len()));
            };
            let bounded = |t: &Task| (t.bounds.position.is_some(), t.bounds.velocity.is_some());
            if std::mem::replace(&mut taken[j], true)
                || old.full_dim(self.n) != new.full_dim(self.n)
                || old.axes.dim() != new.axes.dim()
                || bounded(old) != bounded(new)
            {
                return setup(format!(
                    "task `{}` cannot be kept as `{}`",
                    old.name, new.name
                ));
            }
        }
        // The plan: the kept task objects move into the new controller.
        let mut old: Vec<Option<Task>> = std::mem::take(&mut self.tasks)
            .into_iter()
            .map(Some)
            .collect();
        let mut kept = vec![false; next.tasks.len()];
        for (i, r) in reuse.iter().enumerate() {
            if let Some(task) = r.and_then(|j| old[j].take()) {
                next.tasks[i] = task;
                kept[i] = true;
            }
        }
        // The state.
        std::mem::swap(&mut next.output.q, &mut self.output.q);
        std::mem::swap(&mut next.output.qd, &mut self.output.qd);
        std::mem::swap(&mut next.qd_prev, &mut self.qd_prev);
        next.output.time = self.output.time;
        next.output.qp = self.output.qp;
        std::mem::swap(&mut next.virtual_frames, &mut self.virtual_frames);
        std::mem::swap(&mut next.physical_frames, &mut self.physical_frames);
        std::mem::swap(&mut next.coupled, &mut self.coupled);
        if next.qp.same_shape(&self.qp) {
            std::mem::swap(&mut next.qp, &mut self.qp);
        }
        if next.qp_q.same_shape(&self.qp_q) {
            std::mem::swap(&mut next.qp_q, &mut self.qp_q);
        }
        for ((i, r), diag) in reuse.iter().enumerate().zip(&mut next.output.tasks) {
            if let Some(old) = r.and_then(|j| self.output.tasks.get(j)) {
                diag.clone_from(old);
            }
            debug_assert!(kept[i] == r.is_some());
        }
        // New tasks start from where the virtual robot is now, on the carried frame origins.
        if kept.iter().any(|k| !k) {
            let q = next.output.q.clone();
            for (frame, state) in next.frames.iter().zip(&mut next.virtual_frames) {
                if let Ok(pose) = frame.kinematics.pose_and_jacobian(&q, &mut state.jacobian) {
                    state.pose = pose;
                }
                state.update_derived(&next.qd_prev);
            }
            let physical = RobotState {
                time: next.output.time,
                q: q.clone(),
                qd: next.qd_prev.clone(),
                wrench: None,
            };
            for ((task, buf), _) in next
                .tasks
                .iter_mut()
                .zip(&mut next.buffers)
                .zip(&kept)
                .filter(|(_, k)| !**k)
            {
                let snapshot = Snapshot {
                    dt: next.config.dt,
                    time: next.output.time,
                    q: &q,
                    qd: &next.qd_prev,
                    frames: &next.virtual_frames,
                    physical: &physical,
                    physical_frames: &next.physical_frames,
                };
                task.model.state(&snapshot, &mut buf.xi, &mut buf.xi_dot);
                let q0_frame: Option<UnitQuaternion<f64>> = task
                    .model
                    .frame()
                    .map(|f| next.virtual_frames[f].orientation0);
                task.reference.start(&buf.xi, q0_frame.as_ref());
            }
        }
        *self = next;
        Ok(())
    }

    /// The last tick's result.
    pub fn output(&self) -> &TickOutput {
        &self.output
    }

    /// How many times clarabel has been called.
    pub fn solver_calls(&self) -> u64 {
        self.qp.solver_calls()
    }

    /// One control tick with the physical robot's state: returns the new virtual position command.
    pub fn tick(&mut self, physical: &RobotState) -> Result<&TickOutput, ControllerError> {
        let n = self.n;
        if physical.q.len() != n || physical.qd.len() != n {
            return Err(ControllerError::StateSize {
                expected: n,
                got: physical.q.len(),
            });
        }
        let dt = self.config.dt;
        self.output.events.clear();

        // 1. Frames of the virtual robot (at q_v, moving at the last command) and the physical one.
        let mut finite = true;
        for (k, frame) in self.frames.iter().enumerate() {
            for (state, q, qd) in [
                (&mut self.virtual_frames[k], &self.output.q, &self.qd_prev),
                (&mut self.physical_frames[k], &physical.q, &physical.qd),
            ] {
                match frame.kinematics.pose_and_jacobian(q, &mut state.jacobian) {
                    Ok(pose) => state.pose = pose,
                    Err(_) => finite = false,
                }
                state.update_derived(qd);
            }
        }

        // 2. Tasks.
        let snapshot = Snapshot {
            dt,
            time: self.output.time,
            q: &self.output.q,
            qd: &self.qd_prev,
            frames: &self.virtual_frames,
            physical,
            physical_frames: &self.physical_frames,
        };
        // The same tasks seen on the physical robot (for diagnostics and logs).
        let physical_snapshot = Snapshot {
            q: &physical.q,
            qd: &physical.qd,
            frames: &self.physical_frames,
            ..snapshot
        };
        for ((task, buf), diag) in self
            .tasks
            .iter_mut()
            .zip(&mut self.buffers)
            .zip(&mut self.output.tasks)
        {
            task.model.state(&snapshot, &mut buf.xi, &mut buf.xi_dot);
            task.model
                .state(&physical_snapshot, &mut buf.xi_p, &mut buf.xi_dot_p);
            task.reference.observe(&buf.xi);
            task.reference.sample(snapshot.time, &mut buf.reference);
            task.model.compensation(&snapshot, &mut buf.comp);
            task.model.jacobian(&snapshot, &mut buf.jacobian);
            let rotation = task
                .model
                .frame()
                .map_or_else(UnitQuaternion::identity, |f| {
                    snapshot.frames[f].pose.rotation
                });
            task.axes
                .write_frame_matrix(&rotation, &mut buf.frame_matrix);
            // J̃ = Fᵀ·J into the augmented Jacobian. Eq. 2.36 on each selected axis c, with the
            // axis's gains (F is fixed within the tick, so for equal gains this is Fᵀ·ξ̇*):
            // v_c = Fᵀξ̇ + (M·Fᵀξ̈_r + D·Fᵀ(ξ̇_r − ξ̇) + K·Fᵀ(ξ_r − ξ))·Δt + Fᵀξ̇_comp.
            self.j_aug
                .rows_mut(buf.row, buf.m)
                .gemm_tr(1.0, &buf.frame_matrix, &buf.jacobian, 0.0);
            let r = &buf.reference;
            for c in 0..buf.m {
                let (mut xi, mut xi_dot, mut rv, mut rd, mut rdd, mut comp) =
                    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
                let (mut xp, mut xdp) = (0.0, 0.0);
                for row in 0..buf.full {
                    let f = buf.frame_matrix[(row, c)];
                    xi += f * buf.xi[row];
                    xi_dot += f * buf.xi_dot[row];
                    xp += f * buf.xi_p[row];
                    xdp += f * buf.xi_dot_p[row];
                    rv += f * r.value[row];
                    rd += f * r.rate[row];
                    rdd += f * r.accel[row];
                    comp += f * buf.comp[row];
                }
                let gains = task.axis_gains.get(c).unwrap_or(&task.gains);
                let v = gains.desired_velocity(dt, xi, xi_dot, rv, rd, rdd) + comp;
                self.v_aug[buf.row + c] = v;
                diag.error[c] = rv - xi;
                diag.reference[c] = rv;
                diag.reference_rate[c] = rd;
                diag.state[c] = xi;
                diag.state_rate[c] = xi_dot;
                diag.physical_state[c] = xp;
                diag.physical_rate[c] = xdp;
                diag.desired_velocity[c] = v;
            }
        }
        finite &=
            self.v_aug.iter().all(|v| v.is_finite()) && self.j_aug.iter().all(|v| v.is_finite());

        // 3. Projector.
        let projected = finite
            && self
                .projector
                .compute(
                    &self.j_aug,
                    &self.priority,
                    Weighting::Identity,
                    self.config.epsilon,
                    &mut self.p,
                    &mut self.ranks,
                )
                .is_ok();

        // 4. QP.
        let status = if !finite {
            self.output.events.push(Event::NonFinite);
            None
        } else if !projected {
            self.output.events.push(Event::ProjectorFailed);
            None
        } else if self.config.objective == Objective::Coupled {
            self.solve_coupled()
        } else {
            self.fill_qp();
            Some(self.qp.solve())
        };
        let coupled = self.config.objective == Objective::Coupled;
        let qd = &mut self.output.qd;
        match status {
            Some(
                QpStatus::Unconstrained | QpStatus::ActiveSet { .. } | QpStatus::Solved { .. },
            ) if coupled => qd.copy_from_slice(&self.qp_q.x),
            Some(
                QpStatus::Unconstrained | QpStatus::ActiveSet { .. } | QpStatus::Solved { .. },
            ) => {
                qd.fill(0.0);
                for (c, x) in self.qp.x.iter().enumerate() {
                    for (r, v) in qd.iter_mut().enumerate() {
                        *v += self.p[(r, c)] * x;
                    }
                }
            }
            Some(QpStatus::Failed { status }) => {
                self.output.events.push(Event::QpFailed(status));
                qd.fill(0.0);
            }
            None => qd.fill(0.0),
        }
        if qd.iter().any(|v| !v.is_finite()) {
            qd.fill(0.0);
            self.output.events.push(Event::NonFinite);
        }
        self.output.qp = status.unwrap_or(QpStatus::Failed {
            status: FailureKind::Numerical,
        });

        // 5. Integrate, with the position limits as a last safety net.
        let mut clamped = false;
        for ((q, v), l) in self
            .output
            .q
            .iter_mut()
            .zip(qd.iter_mut())
            .zip(&self.limits)
        {
            let next = *q + *v * dt;
            let safe = next.clamp(l.lower, l.upper);
            if (safe - next).abs() > 1e-9 {
                clamped = true;
            }
            *v = (safe - *q) / dt;
            *q = safe;
        }
        if clamped {
            self.output.events.push(Event::PositionClamped);
        }
        self.qd_prev.copy_from_slice(&self.output.qd);
        self.output.time += dt;

        // Diagnostics: achieved velocity, ranks, active rows.
        let qp = if coupled { &self.qp_q } else { &self.qp };
        for ((buf, diag), rank) in self
            .buffers
            .iter()
            .zip(&mut self.output.tasks)
            .zip(&self.ranks)
        {
            for c in 0..buf.m {
                let mut s = 0.0;
                for j in 0..n {
                    s += self.j_aug[(buf.row + c, j)] * self.output.qd[j];
                }
                diag.achieved_velocity[c] = s;
            }
            diag.rank = *rank;
            diag.bound_active = buf
                .bound_row
                .is_some_and(|r| (r..r + 3).any(|k| row_active(qp.cx[k], qp.lo[k], qp.hi[k])));
        }
        for j in 0..n {
            self.output.joint_limit_active[j] = row_active(qp.cx[j], qp.lo[j], qp.hi[j]);
        }
        Ok(&self.output)
    }

    /// Writes H, f, C, lo, hi for the current tick.
    fn fill_qp(&mut self) {
        let n = self.n;
        let projected = self.config.objective == Objective::Projected;
        for (t, buf) in self.buffers.iter_mut().enumerate() {
            let jt = self.j_aug.rows(buf.row, buf.m);
            if projected {
                // J̃ᵢ·Pᵢ by hand: nalgebra's gemm on these two views allocates a temporary.
                for r in 0..buf.m {
                    for c in 0..n {
                        let mut acc = 0.0;
                        for k in 0..n {
                            acc += jt[(r, k)] * self.p[(k, t * n + c)];
                        }
                        buf.projected[(r, c)] = acc;
                    }
                }
            } else {
                buf.projected.copy_from(&jt);
            }
            let jt = &buf.projected;
            self.qp.h_blocks[t].gemm_tr(2.0, jt, jt, 0.0);
            for j in 0..n {
                let mut s = 0.0;
                for r in 0..buf.m {
                    s += jt[(r, j)] * self.v_aug[buf.row + r];
                }
                self.qp.f[t * n + j] = -2.0 * s;
            }
        }
        // Eq. 2.52–2.54 on P·x.
        self.qp.c.rows_mut(0, n).copy_from(&self.p);
        self.fill_limit_bounds(false);
        for (task, buf) in self.tasks.iter().zip(&self.buffers) {
            let (Some(row), Some(frame)) = (buf.bound_row, task.model.frame()) else {
                continue;
            };
            let state = &self.virtual_frames[frame];
            self.qp
                .c
                .rows_mut(row, 3)
                .gemm(1.0, &state.jacobian.rows(0, 3), &self.p, 0.0);
        }
    }

    /// The coupled composition: q̇* from [`CoupledWorkspace::solve`], then the limits by the
    /// one-block QP in q̇ (the exact q̇* when no limit binds). A singular or non-finite system
    /// is a failed status (the command is then hold).
    fn solve_coupled(&mut self) -> Option<QpStatus> {
        let n = self.n;
        priority_weights(&self.priority, &mut self.weights);
        damp_singular_directions(
            &self.j_aug,
            &self.task_rows,
            &self.singular_robust,
            &self.v_aug,
            SINGULAR_THRESHOLD,
            &mut self.v_robust,
        );
        if self
            .coupled
            .solve(
                &self.j_aug,
                &self.task_rows,
                &self.v_robust,
                &self.p,
                &self.weights,
                self.config.rho,
            )
            .is_err()
        {
            return Some(QpStatus::Failed {
                status: FailureKind::Numerical,
            });
        }
        // Joint rows: q̇ itself; Cartesian bounds: J_p·q̇.
        let c = &mut self.qp_q.c;
        c.rows_mut(0, n).fill_with_identity();
        for (task, buf) in self.tasks.iter().zip(&self.buffers) {
            let (Some(row), Some(frame)) = (buf.bound_row, task.model.frame()) else {
                continue;
            };
            c.rows_mut(row, 3)
                .copy_from(&self.virtual_frames[frame].jacobian.rows(0, 3));
        }
        self.fill_limit_bounds(true);
        // When q̇* satisfies every row it is the command, exactly.
        let qp = &mut self.qp_q;
        let target = &self.coupled.target;
        let mut feasible = true;
        for r in 0..qp.n_rows() {
            let mut s = 0.0;
            for (k, t) in target.iter().enumerate() {
                s += qp.c[(r, k)] * t;
            }
            qp.cx[r] = s;
            feasible &= s >= qp.lo[r] - crate::qp::FEASIBILITY_TOL
                && s <= qp.hi[r] + crate::qp::FEASIBILITY_TOL;
        }
        if feasible {
            qp.x.copy_from_slice(target);
            return Some(QpStatus::Unconstrained);
        }
        qp.h_blocks[0].copy_from(&self.coupled.metric);
        for (a, fa) in qp.f.iter_mut().enumerate() {
            let mut s = 0.0;
            for (b, t) in target.iter().enumerate() {
                s += self.coupled.metric[(a, b)] * t;
            }
            *fa = -s;
        }
        Some(qp.solve())
    }

    /// lo and hi of the joint rows and the Cartesian bounds, of the coupled QP or the thesis's.
    fn fill_limit_bounds(&mut self, coupled: bool) {
        let n = self.n;
        let dt = self.config.dt;
        let qp = if coupled {
            &mut self.qp_q
        } else {
            &mut self.qp
        };
        for (j, l) in self.limits.iter().enumerate() {
            let (lo, hi) = joint_velocity_bounds(l, self.output.q[j], dt);
            qp.lo[j] = lo;
            qp.hi[j] = hi;
        }
        debug_assert!(qp.n_rows() >= n);
        for (task, buf) in self.tasks.iter().zip(&self.buffers) {
            let (Some(row), Some(frame)) = (buf.bound_row, task.model.frame()) else {
                continue;
            };
            let state = &self.virtual_frames[frame];
            let p = state.pose.translation.vector;
            for k in 0..3 {
                let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
                if let Some((pl, pu)) = task.bounds.position {
                    lo = lo.max((pl[k] - p[k]) / dt);
                    hi = hi.min((pu[k] - p[k]) / dt);
                }
                if let Some((vl, vu)) = task.bounds.velocity {
                    lo = lo.max(vl[k]);
                    hi = hi.min(vu[k]);
                }
                qp.lo[row + k] = lo;
                qp.hi[row + k] = hi;
            }
        }
    }
}

fn row_active(value: f64, lo: f64, hi: f64) -> bool {
    const TOL: f64 = 1e-7;
    (value - lo).abs() <= TOL * (1.0 + lo.abs()) || (value - hi).abs() <= TOL * (1.0 + hi.abs())
}

/// Eq. 2.52–2.53: the joint velocity interval that respects the position limit within one
/// period, the velocity limit, and braking at the acceleration limit before the position limit.
pub fn joint_velocity_bounds(l: &JointLimits, q: f64, dt: f64) -> (f64, f64) {
    let mut lo = ((l.lower - q) / dt).max(-l.velocity);
    let mut hi = ((l.upper - q) / dt).min(l.velocity);
    if let Some(a) = l.acceleration {
        lo = lo.max(-(2.0 * a * (q - l.lower).max(0.0)).sqrt());
        hi = hi.min((2.0 * a * (l.upper - q).max(0.0)).sqrt());
    }
    // At (or numerically past) a limit the interval may invert: standing still is then the
    // only safe motion toward the inside.
    if lo > hi {
        let mid = 0.0_f64.clamp(lo.min(hi), lo.max(hi));
        return (mid, mid);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotModel;
    use crate::projector::strict_chain;
    use crate::specs::{JOINT_DAMPING, Table, tiago_controller, tiago_frames};
    use crate::task::{Axes, Constant, IndirectForce, Init, JointPosition, TaskModel};
    use nalgebra::Vector3;
    use taskc_stdlib::tiago;

    fn tiago_limits() -> Vec<JointLimits> {
        RobotModel::from_urdf_str(tiago::URDF)
            .unwrap()
            .chain(tiago::BASE_LINK, tiago::EE_LINK)
            .unwrap()
            .limits()
    }

    fn indirect_force_controller() -> Controller {
        let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
        let spring = IndirectForce {
            frame: 0,
            stiffness: [500.0; 6],
        };
        let tasks = vec![
            Task::new(
                "spring",
                spring,
                Axes::pose(),
                Constant(vec![0.0; 6]),
                Gains::new(0.0, 10.0, 50.0),
            ),
            Task::new(
                "rest",
                JointPosition,
                Axes::all_joints(8),
                Init::default(),
                JOINT_DAMPING,
            )
            .with_joint_limits(),
        ];
        Controller::new(
            tiago_frames(&model).unwrap(),
            tiago_limits(),
            tasks,
            strict_chain(2),
            ControllerConfig::default(),
            &tiago::HOME,
        )
        .unwrap()
    }

    use crate::task::Gains;

    #[test]
    fn non_finite_physical_state_gives_hold_and_an_event() {
        let mut c = indirect_force_controller();
        let mut state = RobotState::at_rest(&tiago::HOME);
        state.q[3] = f64::NAN;
        let out = c.tick(&state).unwrap();
        assert!(out.events.contains(&Event::NonFinite), "{:?}", out.events);
        assert!(out.qd.iter().all(|v| *v == 0.0));
        assert_eq!(out.q, tiago::HOME.to_vec());
        // And it recovers when the state is good again.
        let out = c.tick(&RobotState::at_rest(&tiago::HOME)).unwrap();
        assert!(out.events.is_empty(), "{:?}", out.events);
        assert!(out.q.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn indirect_force_compensation_removes_the_physical_motion() {
        let c = indirect_force_controller();
        let kind = IndirectForce {
            frame: 0,
            stiffness: [500.0; 6],
        };
        // Virtual at home moving one way, physical elsewhere moving another way.
        let n = 8;
        let kin = &c.frames()[0].kinematics;
        let mut frames_v = vec![FrameState::new(n)];
        let mut frames_p = vec![FrameState::new(n)];
        let qd_v = [0.01, 0.2, -0.1, 0.3, 0.1, -0.2, 0.1, 0.05];
        let mut q_p = tiago::HOME;
        q_p[2] += 0.05;
        let qd_p = [0.0, -0.3, 0.2, 0.1, 0.0, 0.1, -0.1, 0.2];
        frames_v[0].pose = kin
            .pose_and_jacobian(&tiago::HOME, &mut frames_v[0].jacobian)
            .unwrap();
        frames_v[0].orientation0 = frames_v[0].pose.rotation;
        frames_v[0].update_derived(&qd_v);
        frames_p[0].pose = kin
            .pose_and_jacobian(&q_p, &mut frames_p[0].jacobian)
            .unwrap();
        frames_p[0].orientation0 = frames_v[0].orientation0;
        frames_p[0].update_derived(&qd_p);
        let mut physical = RobotState::at_rest(&q_p);
        physical.qd = qd_p.to_vec();
        let snapshot = Snapshot {
            dt: 0.002,
            time: 0.0,
            q: &tiago::HOME,
            qd: &qd_v,
            frames: &frames_v,
            physical: &physical,
            physical_frames: &frames_p,
        };
        let (mut xi, mut xi_dot, mut comp) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        kind.state(&snapshot, &mut xi, &mut xi_dot);
        kind.compensation(&snapshot, &mut comp);
        let mut j = DMatrix::zeros(6, n);
        kind.jacobian(&snapshot, &mut j);
        let jq = &j * nalgebra::DVector::from_column_slice(&qd_v);
        for r in 0..6 {
            assert!((xi_dot[r] + comp[r] - jq[r]).abs() < 1e-9, "row {r}");
        }
    }

    #[test]
    fn a_strictly_higher_task_moves_as_if_it_were_alone() {
        let goal_p = |c: &Controller| {
            c.virtual_frames()[0].pose.translation.vector + Vector3::new(0.05, 0.02, -0.03)
        };
        let probe = tiago_controller(
            Table::T3_2,
            &tiago::HOME,
            Vector3::zeros(),
            UnitQuaternion::identity(),
            ControllerConfig::default(),
        )
        .unwrap();
        let g = goal_p(&probe);
        let mut with_rest = tiago_controller(
            Table::T3_2,
            &tiago::HOME,
            g,
            UnitQuaternion::identity(),
            ControllerConfig::default(),
        )
        .unwrap();
        let first_tick = |c: &mut Controller| {
            let out = c.tick(&RobotState::at_rest(&tiago::HOME)).unwrap();
            out.tasks[0].achieved_velocity.clone()
        };
        let a = first_tick(&mut with_rest);
        // The same reach task, alone.
        let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
        let (mut tasks, _) = crate::specs::hierarchy(Table::T3_2, 8, g, UnitQuaternion::identity());
        tasks.truncate(1);
        let mut alone = Controller::new(
            tiago_frames(&model).unwrap(),
            tiago_limits(),
            tasks,
            strict_chain(1),
            ControllerConfig::default(),
            &tiago::HOME,
        )
        .unwrap();
        let b = first_tick(&mut alone);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-9, "{a:?} vs {b:?}");
        }
        assert!(
            a.iter().any(|v| v.abs() > 1e-4),
            "the task should move: {a:?}"
        );
    }

    #[test]
    fn cartesian_velocity_bound_binds_and_is_reported() {
        let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
        let frames = tiago_frames(&model).unwrap();
        let home = frames[0].kinematics.pose(&tiago::HOME).unwrap();
        let goal = crate::task::PoseGoal::new(
            home.translation.vector + Vector3::new(0.2, 0.0, -0.1),
            home.rotation,
        );
        let run = |bounded: bool| {
            let mut reach = Task::new(
                "reach",
                crate::task::CartesianPose { frame: 0 },
                Axes::position(),
                goal.clone(),
                crate::specs::CARTESIAN_GAINS,
            );
            if bounded {
                reach = reach.with_bounds(crate::task::CartesianBounds {
                    position: None,
                    velocity: Some(([-0.05; 3], [0.05; 3])),
                });
            }
            let mut c = Controller::new(
                tiago_frames(&model).unwrap(),
                tiago_limits(),
                vec![reach],
                strict_chain(1),
                ControllerConfig::default(),
                &tiago::HOME,
            )
            .unwrap();
            let (mut fastest, mut reported) = (0.0_f64, false);
            let mut state = RobotState::at_rest(&tiago::HOME);
            for _ in 0..300 {
                let out = c.tick(&state).unwrap();
                reported |= out.tasks[0].bound_active;
                // J(q_k)·q̇_k: the velocity the linearized bound constrains.
                let v = &out.tasks[0].achieved_velocity;
                fastest = fastest.max(v[0].abs()).max(v[1].abs()).max(v[2].abs());
                state.q.copy_from_slice(&out.q);
            }
            (fastest, reported)
        };
        let (free, free_reported) = run(false);
        let (bounded, reported) = run(true);
        assert!(free > 0.1, "unbounded reach should be fast: {free}");
        assert!(!free_reported);
        assert!(bounded <= 0.05 + 1e-9, "bounded reach at {bounded} m/s");
        assert!(reported, "the active bound must be reported");
    }

    #[test]
    fn a_joint_driven_past_its_limit_stops_at_it() {
        let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
        let limits = tiago_limits();
        let mut target = tiago::HOME.to_vec();
        target[6] = 2.5; // arm_6's upper limit is 1.41372
        let task = Task::new(
            "pose",
            JointPosition,
            Axes::all_joints(8),
            Constant(target),
            Gains::new(0.0, 20.0, 100.0),
        )
        .with_joint_limits();
        let mut c = Controller::new(
            tiago_frames(&model).unwrap(),
            limits.clone(),
            vec![task],
            strict_chain(1),
            ControllerConfig::default(),
            &tiago::HOME,
        )
        .unwrap();
        let mut state = RobotState::at_rest(&tiago::HOME);
        let mut active_seen = false;
        for _ in 0..1500 {
            let out = c.tick(&state).unwrap();
            assert!(out.q[6] <= limits[6].upper, "{}", out.q[6]);
            assert!(
                !out.events.contains(&Event::PositionClamped),
                "the QP itself must keep the limit"
            );
            active_seen |= out.joint_limit_active[6];
            state.q.copy_from_slice(&out.q);
        }
        assert!(active_seen);
        assert!(
            (state.q[6] - limits[6].upper).abs() < 1e-6,
            "arm_6 rests at its limit: {}",
            state.q[6]
        );
    }

    #[test]
    fn a_swap_keeps_the_warm_active_set() {
        // A joint driven into its limit: the limit row is active tick after tick, and the warm
        // start finds it at once (0 working-set changes) where a cold one needs a step.
        let make = || {
            let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
            let mut target = tiago::HOME.to_vec();
            target[6] = 2.5;
            let task = Task::new(
                "pose",
                JointPosition,
                Axes::all_joints(8),
                Constant(target),
                Gains::new(0.0, 20.0, 100.0),
            )
            .with_joint_limits();
            let config = ControllerConfig {
                objective: Objective::Thesis,
                ..ControllerConfig::default()
            };
            Controller::new(
                tiago_frames(&model).unwrap(),
                tiago_limits(),
                vec![task],
                strict_chain(1),
                config,
                &tiago::HOME,
            )
            .unwrap()
        };
        let (mut plain, mut swapped) = (make(), make());
        let mut state = RobotState::at_rest(&tiago::HOME);
        let mut statuses = Vec::new();
        for _ in 0..600 {
            let a = plain.tick(&state).unwrap().clone();
            let b = swapped.tick(&state).unwrap();
            assert_eq!(&a, b);
            statuses.push(a.qp);
            state.q.copy_from_slice(&a.q);
        }
        assert!(
            matches!(statuses.last(), Some(QpStatus::ActiveSet { iterations: 0 })),
            "warm at the limit: {:?}",
            statuses.last()
        );
        let id = swapped.tasks()[0].id();
        swapped.swap_plan(make(), &[Some(0)]).unwrap();
        assert_eq!(swapped.tasks()[0].id(), id);
        for _ in 0..50 {
            let a = plain.tick(&state).unwrap().clone();
            let b = swapped.tick(&state).unwrap();
            assert_eq!(
                &a, b,
                "the same as without the swap, the QP's status included"
            );
            state.q.copy_from_slice(&a.q);
        }
    }

    #[test]
    fn per_axis_gains_apply_to_their_axes_only() {
        // Table 3.5's pose task: position velocity-controlled (0, 80, 0), orientation (1, 80, 300).
        let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
        let frames = tiago_frames(&model).unwrap();
        let home = frames[0].kinematics.pose(&tiago::HOME).unwrap();
        let goal_q = UnitQuaternion::from_euler_angles(0.0, 0.3, 0.0) * home.rotation;
        let goal = crate::task::PoseGoal::new(
            home.translation.vector + Vector3::new(0.1, 0.0, 0.0),
            goal_q,
        );
        let position = Gains::new(0.0, 80.0, 0.0);
        let orientation = Gains::new(1.0, 80.0, 300.0);
        let task = Task::new(
            "wipe",
            crate::task::CartesianPose { frame: 0 },
            Axes::pose(),
            goal,
            position,
        )
        .with_axis_gains(vec![
            position,
            position,
            position,
            orientation,
            orientation,
            orientation,
        ]);
        let mut c = Controller::new(
            frames,
            tiago_limits(),
            vec![task],
            strict_chain(1),
            ControllerConfig::default(),
            &tiago::HOME,
        )
        .unwrap();
        let mut state = RobotState::at_rest(&tiago::HOME);
        for _ in 0..3000 {
            let out = c.tick(&state).unwrap();
            state.q.copy_from_slice(&out.q);
        }
        let v = c.virtual_frames()[0].pose;
        assert!(
            v.rotation.angle_to(&goal_q) < 1e-3,
            "orientation (K 300) converges"
        );
        let moved = (v.translation.vector - home.translation.vector).norm();
        assert!(
            moved < 1e-3,
            "position (K 0) must not move toward its goal: moved {moved} m"
        );
        // A gains list of the wrong length is a setup error.
        let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
        let bad = Task::new(
            "x",
            JointPosition,
            Axes::all_joints(8),
            Init::default(),
            JOINT_DAMPING,
        )
        .with_axis_gains(vec![JOINT_DAMPING; 3]);
        let err = Controller::new(
            tiago_frames(&model).unwrap(),
            tiago_limits(),
            vec![bad],
            strict_chain(1),
            ControllerConfig::default(),
            &tiago::HOME,
        )
        .unwrap_err();
        assert!(err.to_string().contains("gains for 3 axes, but 8"), "{err}");
    }

    #[test]
    fn bad_setups_are_errors() {
        let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
        let frames = || tiago_frames(&model).unwrap();
        let rest = || {
            Task::new(
                "rest",
                JointPosition,
                Axes::all_joints(8),
                Init::default(),
                JOINT_DAMPING,
            )
        };
        let err = Controller::new(
            frames(),
            tiago_limits(),
            vec![rest()],
            strict_chain(2),
            ControllerConfig::default(),
            &tiago::HOME,
        )
        .unwrap_err();
        assert!(err.to_string().contains("priority matrix is 2×2"), "{err}");
        let mut q = tiago::HOME;
        q[6] = 3.0;
        let err = Controller::new(
            frames(),
            tiago_limits(),
            vec![rest()],
            strict_chain(1),
            ControllerConfig::default(),
            &q,
        )
        .unwrap_err();
        assert!(err.to_string().contains("outside its limits"), "{err}");
        let wrong = Task::new(
            "x",
            JointPosition,
            Axes::position(),
            Init::default(),
            JOINT_DAMPING,
        );
        let err = Controller::new(
            frames(),
            tiago_limits(),
            vec![wrong],
            strict_chain(1),
            ControllerConfig::default(),
            &tiago::HOME,
        )
        .unwrap_err();
        assert!(
            err.to_string()
                .contains("Cartesian axes on a joint-space type"),
            "{err}"
        );
    }

    fn limits() -> JointLimits {
        JointLimits {
            lower: -1.0,
            upper: 1.0,
            velocity: 2.0,
            acceleration: Some(4.0),
            effort: 10.0,
        }
    }

    #[test]
    fn joint_bounds_are_the_tightest_of_position_velocity_and_braking() {
        let l = limits();
        // Far from the limits: the velocity limit.
        assert_eq!(joint_velocity_bounds(&l, 0.0, 0.002), (-2.0, 2.0));
        // 0.1 from the upper limit: braking sqrt(2·4·0.1) ≈ 0.894 < 2.
        let (_, hi) = joint_velocity_bounds(&l, 0.9, 0.002);
        assert!((hi - (0.8_f64).sqrt()).abs() < 1e-12);
        // 1 mm from the limit with a long period: the position term (0.001/0.1 = 0.01).
        let (_, hi) = joint_velocity_bounds(&l, 0.999, 0.1);
        assert!((hi - 0.01).abs() < 1e-9, "{hi}");
        // At the limit: no motion outward.
        let (lo, hi) = joint_velocity_bounds(&l, 1.0, 0.002);
        assert_eq!(hi, 0.0);
        assert!(lo < 0.0);
    }
}
