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
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the types, [`Controller::new`] and the accessors |
//! | `tick.rs` | [`Controller::tick`] |
//! | `qp_rows.rs` | the QP's rows: H, f, C; the coupled solve; [`joint_velocity_bounds`] |
//! | `swap.rs` | [`Controller::swap_plan`] |
//! | `tests.rs` | the controller's tests |

mod qp_rows;
mod swap;
#[cfg(test)]
mod tests;
mod tick;

use nalgebra::{DMatrix, UnitQuaternion};
use thiserror::Error;

use crate::coupled::{CoupledWorkspace, priority_weights};
use crate::kinematics::{ChainPass, Kinematics};
use crate::model::JointLimits;
use crate::projector::{DEFAULT_EPSILON, ProjectorWorkspace};
use crate::qp::{FailureKind, Qp, QpStatus};
use crate::reference::RefSample;
use crate::robot::RobotState;
use crate::task::{FrameState, Snapshot, Task, TaskSpace};

pub use qp_rows::joint_velocity_bounds;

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
    /// When F selects one row per axis (world and joint axes), that row per axis.
    selected: Vec<usize>,
    /// F does not depend on the frame's orientation ([`Axes::rotates`](crate::task::Axes::rotates)
    /// is false): `frame_matrix` and `selected` are written once, when the controller is built.
    constant_f: bool,
    /// With `constant_f`: whether F selects one row per axis (`selected` holds them).
    selects: bool,
    /// The task's Jacobian is the same at every tick and F is constant
    /// ([`TaskModel::constant_jacobian`](crate::task::TaskModel::constant_jacobian) and
    /// `constant_f`): J̃ is written into the augmented Jacobian once, and with the thesis's
    /// objective the task's H block (and its Cholesky factor) is kept from tick to tick.
    constant_jacobian: bool,
    /// With `constant_jacobian`: `jacobian` and the task's rows of J̃ are written (false until
    /// the first tick).
    jacobian_ready: bool,
    /// With `constant_jacobian`: the task's H block in the QP is written (false until the first
    /// tick of this controller: the QP may come from the plan before a swap).
    h_ready: bool,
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
    /// J̃·q̇ of the tick (the achieved task velocities, stacked as `v_aug`).
    achieved: Vec<f64>,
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
    /// The task velocities after [`crate::coupled::damp_singular_directions`].
    v_robust: Vec<f64>,
    /// The coupled limit QP's metric weights, [`priority_weights`] of `priority`: computed
    /// when the matrix is set (O(n_t²)), not per tick.
    weights: Vec<f64>,
    qd_prev: Vec<f64>,
    /// One kinematics pass per distinct chain, shared by its frames (`ee` and `wrist_ft` of
    /// TIAGo move along the same joints): the pass of each chain, and per frame the index of
    /// its chain's pass.
    chain_passes: Vec<ChainPass>,
    frame_chain: Vec<usize>,
    output: TickOutput,
    /// Per task: the task it replaced in a plan swap, fading out ([`Controller::swap_plan_fading`]).
    fades: Vec<Option<Fade>>,
}

/// A task replaced by a plan swap whose command fades into its successor's: over `ticks` ticks
/// the successor's task-space command is `(1 − s)·v_old + s·v_new`, `s` rising linearly to 1,
/// both computed on the same task state (the two have the same type, frame and axes).
#[derive(Debug)]
struct Fade {
    /// The replaced task, its reference running on.
    old: Task,
    /// Its reference's sample, this tick.
    sample: RefSample,
    ticks: u64,
    done: u64,
}

/// The distinct chains of `frames` (each a [`ChainPass`] sized for `n` joints) and, per frame,
/// the index of its chain: the first frame of each chain computes the pass.
fn chain_passes(frames: &[Frame], n: usize) -> (Vec<ChainPass>, Vec<usize>) {
    let mut leaders: Vec<usize> = Vec::new();
    let mut frame_chain = Vec::with_capacity(frames.len());
    for (k, f) in frames.iter().enumerate() {
        match leaders
            .iter()
            .position(|&l| frames[l].kinematics.same_chain(&f.kinematics))
        {
            Some(c) => frame_chain.push(c),
            None => {
                frame_chain.push(leaders.len());
                leaders.push(k);
            }
        }
    }
    (vec![ChainPass::new(n); leaders.len()], frame_chain)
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
            let constant_f = !task.axes.rotates();
            let mut frame_matrix = DMatrix::zeros(full, m);
            let mut selected = vec![0; m];
            let mut selects = false;
            if constant_f {
                task.axes
                    .write_frame_matrix(&UnitQuaternion::identity(), &mut frame_matrix);
                selects = tick::selection(&frame_matrix, &mut selected);
            }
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
                frame_matrix,
                selected,
                constant_f,
                selects,
                constant_jacobian: constant_f && task.model.constant_jacobian(),
                jacobian_ready: false,
                h_ready: false,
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
        // The matrix is checked and its rows ordered once here (and in `set_priority`), not
        // per tick.
        let mut projector = ProjectorWorkspace::new(n, &sizes);
        if let Err(e) = projector.set_priority(&priority) {
            return setup(e.to_string());
        }
        let task_rows = buffers.iter().map(|b| (b.row, b.m)).collect();
        let singular_robust = tasks
            .iter()
            .map(|t| {
                t.model.space() == TaskSpace::Cartesian && !t.model.name().starts_with("force")
            })
            .collect();
        let (chain_passes, frame_chain) = chain_passes(&frames, n);
        Ok(Controller {
            chain_passes,
            frame_chain,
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
            weights: {
                let mut w = vec![1.0; nt];
                priority_weights(&priority, &mut w);
                w
            },
            priority,
            j_aug: DMatrix::zeros(row, n),
            v_aug: vec![0.0; row],
            achieved: vec![0.0; row],
            projector,
            p: DMatrix::zeros(n, nt * n),
            ranks: vec![0; nt],
            qp: Qp::new(n, nt, n_rows, config.rho),
            coupled: CoupledWorkspace::new(n),
            qp_q: {
                // Its rows 0..n are q̇ itself: `solve_coupled` writes them as I every tick.
                let mut qp = Qp::new(n, 1, n_rows, config.rho);
                qp.identity_blocks[0] = true;
                qp
            },
            qd_prev: vec![0.0; n],
            output,
            fades: (0..nt).map(|_| None).collect(),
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
        self.projector
            .set_priority(&priority)
            .map_err(|e| ControllerError::Setup(e.to_string()))?;
        priority_weights(&priority, &mut self.weights);
        self.priority = priority;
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
}
