//! Controller synthesis: the typed IR of a `.task` program ([`taskc_lang::ir::Program`]) → a
//! [`Controller`] with its tasks, sources, gains, bounds and priority matrix, sized once.
//!
//! The IR is the only description of the hierarchy used here. The caller supplies what the
//! language does not read itself: the robot's model text (the IR names the file), the DMP
//! primitives the program declares (loaded from their files, in [`Program::dmps`] order), the
//! positions of the scene's objects, and the robot's initial joint positions.
//!
//! | IR | runtime |
//! |---|---|
//! | `joint.position` | [`JointPosition`] on the selected joints; with `feedback physical`, [`PhysicalJointPosition`] |
//! | `cartesian.position` / `.orientation` / `.pose` | [`CartesianPose`] with the selected axes; with `feedback physical`, [`PhysicalCartesianPose`] |
//! | `force.indirect` | [`IndirectForce`], a spring between the robots (Eq. 3.4) of the task's `spring` ([`ir::Task::stiffness`], default [`ir::Stiffness::SPRING`]) |
//! | `force.measured` | [`MeasuredForce`] with the assumed contact stiffness of the task's `stiffness` (default [`ir::Stiffness::CONTACT`]) |
//! | `zero`, constant, `fn(t)` | values on the selected axes ([`Scatter`](crate::reference::Scatter), [`Function`](crate::reference::Function)) |
//! | `init` | the task's state at start ([`Init`]) |
//! | `dmp(d)`, `dmp(d.position)`, `dmp(d.orientation)` | [`DmpSource`] / [`PoseDmpSource`] on the run's phase clock |
//! | `dmp_mpc(d.position, …)` | [`DmpMpcSource`], the task's bounds as the MPC's hard limits; of a pose DMP the MPC plans the position and the orientation follows the DMP |
//! | `ft_sensor(…)` | [`Admittance`](crate::reference::Admittance) on the plan's wrench slot ([`Synthesized::wrench`]) |
//! | `object(o, offset: …)`, `goal: object(…)` | the object's position plus the offset |
//! | `position: …, orientation: …` | [`Blocks`](crate::reference::Blocks) |
//! | `bound position` / `bound velocity` | Cartesian bounds in the QP (and the MPC's limits) |
//! | `limits joints` | the joint limits of Eq. 2.54 |
//! | priorities | the n_t×n_t matrix A as it is |
//! | `run { … }` | the control period, the phase clock, the duration law and the QP objective |
//!
//! Everything that cannot be synthesized is an error with the span of the task it concerns and
//! a code `task::run::*`; nothing is silently dropped.

mod plan;
pub mod preflight;

pub use plan::TaskInputs;

use std::sync::{Arc, Mutex};

use nalgebra::DMatrix;
use taskc_lang::ir::{self, DmpPart, Program, Source};
use taskc_lang::{Diagnostic, Span};

use crate::controller::{Controller, ControllerConfig, Frame, Objective};
use crate::dmp::library::Primitive;
use crate::dmp::{DmpMpc, Limits, MpcConfig};
use crate::kinematics::Kinematics;
use crate::model::{JointLimits, RobotModel};
use crate::phase::{Canonical, DurationLaw};
use crate::reference::{
    ClockSettings, Constant, DmpMpcSource, DmpSource, Init, PhaseClock, PoseDmpSource, Reference,
    SharedClock, SharedWrench, shared_wrench,
};
use crate::task::{
    Axes, AxisBlock, CartesianBounds, CartesianPose, Expressed, Gains, IndirectForce,
    JointPosition, MeasuredForce, PhysicalCartesianPose, PhysicalJointPosition, Task, TaskModel,
};
pub use preflight::{PreflightInputs, preflight};

/// A named object of the scene with its position (world frame, m).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// The name (`cube_A`).
    pub name: String,
    /// Its position.
    pub position: [f64; 3],
}

/// What synthesis needs besides the IR.
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    /// The text of the robot's model file (URDF) that [`Program::robot`] names.
    pub urdf: &'a str,
    /// The program's DMPs, loaded, in [`Program::dmps`] order.
    pub dmps: &'a [Primitive],
    /// The scene's objects.
    pub objects: &'a [SceneObject],
    /// The robot's joint positions at start, in the order of the robot's joints.
    pub q0: &'a [f64],
}

/// A synthesized controller and what the loop around it needs.
#[derive(Debug)]
pub struct Synthesized {
    /// The controller, references started at `q0`.
    pub controller: Controller,
    /// The phase clock every DMP of the program runs on.
    pub clock: SharedClock,
    /// The slot the `ft_sensor` sources read the external wrench from (the runner writes it
    /// each tick; a plan synthesized on a running plan's [`Running`] shares its slot).
    pub wrench: SharedWrench,
    /// The control period, s.
    pub dt: f64,
    /// The run's duration, if the program gives one.
    pub duration: Option<f64>,
    /// The joint limits, in the order of q.
    pub limits: Vec<JointLimits>,
    /// Per task (declaration order): its rank in the hierarchy, 1 for the highest level.
    pub ranks: Vec<usize>,
    /// Per joint: whether it is prismatic (position in m) rather than revolute (rad).
    pub prismatic: Vec<bool>,
    /// The IR of the tasks, in the controller's order (their kinds; what a plan swap diffs).
    pub plan: Vec<ir::Task>,
    /// Per task of `plan`: the DMP primitives and object positions it was built from (a plan
    /// swap keeps a task only when its IR and these are unchanged).
    pub plan_inputs: Vec<TaskInputs>,
    /// The program's phase clock settings. [`synthesize_on`] does not apply them to the
    /// running clock it is given: a plan swap does, at the tick boundary.
    pub clock_settings: ClockSettings,
}

/// Builds the controller of `program`. On failure returns every problem found, as diagnostics
/// with stable codes (`task::run::*`) at the span they concern.
pub fn synthesize(program: &Program, inputs: &Inputs<'_>) -> Result<Synthesized, Vec<Diagnostic>> {
    synthesize_on(program, inputs, None)
}

/// [`synthesize`], with the program's DMPs on `clock` (a running plan's phase clock, so that a
/// new plan swapped in keeps the phase: [`crate::runner::Runner::synthesize_plan`]) instead of
/// a new clock. The program's `run { phase … }` is still checked, but the clock keeps its own.
pub fn synthesize_on(
    program: &Program,
    inputs: &Inputs<'_>,
    clock: Option<SharedClock>,
) -> Result<Synthesized, Vec<Diagnostic>> {
    synthesize_running(
        program,
        inputs,
        Running {
            clock,
            wrench: None,
        },
    )
}

/// What a running plan shares with the next one: its phase clock and its wrench slot
/// ([`crate::runner::Runner::running`]). `None` parts are made new.
#[derive(Debug, Clone, Default)]
pub struct Running {
    /// The phase clock the program's DMPs run on.
    pub clock: Option<SharedClock>,
    /// The slot the program's `ft_sensor` sources read.
    pub wrench: Option<SharedWrench>,
}

/// [`synthesize`] on a running plan's shared state (what [`crate::runner::Runner::synthesize_plan`]
/// and an editor on another thread call): the DMPs on its clock, the `ft_sensor` sources on its
/// wrench slot.
pub fn synthesize_running(
    program: &Program,
    inputs: &Inputs<'_>,
    running: Running,
) -> Result<Synthesized, Vec<Diagnostic>> {
    let given = Given {
        urdf: Some(inputs.urdf),
        dmps: inputs.dmps.iter().map(Some).collect(),
        objects: inputs.objects,
        every_scene: false,
        q0: inputs.q0,
    };
    match build(program, given, running, true)? {
        Some(s) => Ok(s),
        None => Err(vec![
            Diagnostic::error(
                "task::run::controller",
                "the controller was not built",
                program.robot_span,
            )
            .with_help("this is a bug; please report it"),
        ]),
    }
}

/// What [`Synth`] reads besides the IR: [`Inputs`], or the pre-flight's
/// ([`preflight::PreflightInputs`]), where what the caller could not load is `None` (and
/// reported by the caller).
struct Given<'a> {
    /// The model text; `None` when it could not be read.
    urdf: Option<&'a str>,
    /// Per declared DMP, the loaded primitive; `None` when its file could not be loaded.
    dmps: Vec<Option<&'a Primitive>>,
    /// The objects objects are resolved against.
    objects: &'a [SceneObject],
    /// Whether `objects` are every scene's (no scene chosen) rather than one scene's.
    every_scene: bool,
    /// The joint positions at start.
    q0: &'a [f64],
}

/// The one path of synthesis, for [`synthesize_on`] and [`preflight::preflight`]: every check,
/// every problem of every task collected, then (with `controller`) the controller. The
/// pre-flight stops before it: the controller's own checks fail only on bugs
/// (`task::run::controller`), and its dense n_t × n_t priority matrix would make `taskc check`
/// quadratic in the tasks.
fn build(
    program: &Program,
    given: Given<'_>,
    running: Running,
    controller: bool,
) -> Result<Option<Synthesized>, Vec<Diagnostic>> {
    let Running { clock, wrench } = running;
    let wrench = wrench.unwrap_or_else(shared_wrench);
    let mut s = Synth {
        program,
        inputs: given,
        diags: Vec::new(),
        clock: None,
        wrench: wrench.clone(),
    };
    let robot = s.robot();
    // A running plan's clock when one is given (its phase carries over a swap; a swap applies
    // changed settings), else the program's own.
    let clock_settings = s.clock_settings();
    let clock =
        clock.unwrap_or_else(|| Arc::new(Mutex::new(PhaseClock::from_settings(clock_settings))));
    s.clock = Some(clock.clone());
    let mut tasks = Vec::with_capacity(program.tasks.len());
    for task in &program.tasks {
        if let Some(t) = s.task(task) {
            tasks.push(t);
        }
    }
    let Some((frames, limits, prismatic)) = robot else {
        return Err(s.diags);
    };
    if !s.diags.is_empty() {
        return Err(s.diags);
    }
    if !controller {
        return Ok(None);
    }
    let nt = program.tasks.len();
    let priority = dense_priority(&program.priority, nt);
    let config = ControllerConfig {
        dt: program.run.dt_s,
        objective: match program.run.objective {
            ir::Objective::Coupled => Objective::Coupled,
            ir::Objective::Thesis => Objective::Thesis,
            ir::Objective::Projected => Objective::Projected,
        },
        ..ControllerConfig::default()
    };
    let q0 = s.inputs.q0;
    let controller =
        Controller::new(frames, limits.clone(), tasks, priority, config, q0).map_err(|e| {
            // `task::run::controller` is a bug, not a mistake of the program: every problem a
            // program can have is reported above, with its own code.
            vec![
                Diagnostic::error(
                    "task::run::controller",
                    format!("the controller cannot be built: {e}"),
                    program.robot_span,
                )
                .with_help("this is a bug if the program checked clean; please report it"),
            ]
        })?;
    Ok(Some(Synthesized {
        controller,
        clock,
        wrench,
        dt: program.run.dt_s,
        duration: program.run.duration_s,
        limits,
        ranks: program.priority.ranks(),
        prismatic,
        plan: program.tasks.clone(),
        plan_inputs: program
            .tasks
            .iter()
            .map(|t| {
                let available = plan::Available {
                    dmps: &s.inputs.dmps,
                    objects: s.inputs.objects,
                };
                plan::task_inputs(t, &available)
            })
            .collect(),
        clock_settings,
    }))
}

/// The IR's sparse priority matrix as the `nt × nt` matrix the controller takes: O(nt² + e).
pub fn dense_priority(priority: &ir::Priority, nt: usize) -> DMatrix<f64> {
    let mut a = DMatrix::zeros(nt, nt);
    for i in 0..nt.min(priority.len()) {
        for r in priority.row(i) {
            for j in r.start..r.end.min(nt) {
                a[(i, j)] = r.value;
            }
        }
    }
    a
}

/// Rank of each task, 1 for the highest level (see [`taskc_lang::ir::ranks`]).
pub fn ranks(priority: &[Vec<f64>]) -> Vec<usize> {
    ir::ranks(priority)
}

struct Synth<'a> {
    program: &'a Program,
    inputs: Given<'a>,
    diags: Vec<Diagnostic>,
    clock: Option<SharedClock>,
    /// The slot `ft_sensor` sources read.
    wrench: SharedWrench,
}

impl Synth<'_> {
    fn error(&mut self, code: &'static str, message: String, span: Span, help: &str) {
        self.diags.push(
            Diagnostic::error(code, message, span)
                .with_label("cannot run as written")
                .with_help(help.to_string()),
        );
    }

    /// The settings of the run's phase clock (one canonical system for every DMP, Alg. 3); the
    /// checker has filled every default of the laws.
    fn clock_settings(&self) -> ClockSettings {
        let run = &self.program.run;
        let canonical = match run.phase.law {
            ir::PhaseLaw::Linear => Canonical::Forward,
            ir::PhaseLaw::Reverse => Canonical::Reverse,
            ir::PhaseLaw::AtGoal => Canonical::AtGoal,
            ir::PhaseLaw::Hold { x } => Canonical::Hold(x),
            ir::PhaseLaw::SecondOrder { alpha } => Canonical::SecondOrder { alpha },
        };
        let law = match run.duration_law {
            ir::DurationLaw::Constant => DurationLaw::Constant,
            ir::DurationLaw::Stretch {
                gain,
                threshold,
                relax,
                max_factor,
            } => DurationLaw::Stretch {
                gain,
                threshold,
                relax,
                max_factor,
            },
        };
        // τ: the phase's, else the run's duration (the checker fills that in), else the longest
        // demonstration.
        let tau = run.phase.tau_s.unwrap_or_else(|| {
            self.inputs
                .dmps
                .iter()
                .flatten()
                .map(|p| p.tau())
                .fold(1.0_f64, f64::max)
        });
        ClockSettings {
            canonical,
            tau,
            law,
        }
    }

    fn task(&mut self, t: &ir::Task) -> Option<Task> {
        let n = self.program.dof;
        let axes = match &t.axes {
            ir::Axes::Joints(j) => Axes::Joints(j.clone()),
            ir::Axes::Cartesian { linear, angular } => Axes::Cartesian {
                linear: block(linear),
                angular: block(angular),
            },
        };
        let frame = t.frame.unwrap_or(0);
        let physical = t.feedback == ir::Feedback::Physical;
        let kind: Box<dyn TaskModel> = match t.kind {
            ir::TaskKind::JointPosition if physical => Box::new(PhysicalJointPosition),
            ir::TaskKind::JointPosition => Box::new(JointPosition),
            ir::TaskKind::CartesianPosition
            | ir::TaskKind::CartesianOrientation
            | ir::TaskKind::CartesianPose
                if physical =>
            {
                Box::new(PhysicalCartesianPose { frame })
            }
            ir::TaskKind::CartesianPosition
            | ir::TaskKind::CartesianOrientation
            | ir::TaskKind::CartesianPose => Box::new(CartesianPose { frame }),
            // The checker fills the stiffness of every force task; the defaults are its own.
            ir::TaskKind::ForceIndirect => Box::new(IndirectForce {
                frame,
                stiffness: t.stiffness.unwrap_or(ir::Stiffness::SPRING).rows(),
            }),
            ir::TaskKind::ForceMeasured => Box::new(MeasuredForce {
                frame,
                contact_stiffness: t.stiffness.unwrap_or(ir::Stiffness::CONTACT).rows(),
            }),
        };
        let full = match t.axes {
            ir::Axes::Joints(_) => n,
            ir::Axes::Cartesian { .. } => 6,
        };
        // Both, so that every problem of the task is reported.
        let reference = self.source(t, &t.source, full, Which::All);
        let bounds = self.bounds(t);
        let (reference, bounds) = (reference?, bounds?);
        let gains: Vec<Gains> = (0..t.dim)
            .map(|c| {
                Gains::new(
                    t.gains.m.get(c).copied().unwrap_or(0.0),
                    t.gains.d.get(c).copied().unwrap_or(0.0),
                    t.gains.k.get(c).copied().unwrap_or(0.0),
                )
            })
            .collect();
        let mut task = Task {
            name: t.name.clone(),
            model: kind,
            axes,
            reference,
            gains: gains.first().copied().unwrap_or(Gains::new(0.0, 0.0, 0.0)),
            axis_gains: gains,
            bounds,
            joint_limits: t.joint_limits,
            id: crate::task::fresh_task_id(),
        };
        if t.joint_limits {
            task = task.with_joint_limits();
        }
        Some(task)
    }

    fn bounds(&mut self, t: &ir::Task) -> Option<CartesianBounds> {
        let b = &t.bounds;
        let mut ok = true;
        // The QP bounds the frame's position and linear velocity (Eqs. 3.1-3.3): a task without
        // a position (orientation, forces) has nothing they could hold.
        let positional = matches!(
            t.kind,
            ir::TaskKind::CartesianPosition | ir::TaskKind::CartesianPose
        );
        if !positional
            && !matches!(t.axes, ir::Axes::Joints(_))
            && let Some(bound) = b.position.as_ref().or(b.velocity.as_ref())
        {
            self.error(
                "task::run::unsupported",
                format!(
                    "task `{}`: bounds hold a frame's position and linear velocity, which a `{}` task does not control",
                    t.name,
                    t.kind.as_str()
                ),
                bound.span,
                "put the bound on a `cartesian.position` or `cartesian.pose` task of the same frame",
            );
            ok = false;
        }
        if matches!(t.axes, ir::Axes::Joints(_)) && (b.position.is_some() || b.velocity.is_some()) {
            let span = b
                .position
                .as_ref()
                .or(b.velocity.as_ref())
                .map_or(t.span, |b| b.span);
            self.error(
                "task::run::unsupported",
                format!("task `{}`: bounds on a joint task cannot run yet", t.name),
                span,
                "joint position, velocity and acceleration limits come from the model with `limits joints`",
            );
            ok = false;
        }
        let mpc = matches!(&t.source, Source::DmpMpc { .. })
            || matches!(&t.source, Source::Blocks { position, .. } if matches!(**position, Source::DmpMpc { .. }));
        if let Some(a) = &b.acceleration
            && !mpc
        {
            self.error(
                "task::run::unsupported",
                format!(
                    "task `{}`: an acceleration bound needs a `dmp_mpc` source, which plans within it",
                    t.name
                ),
                a.span,
                "use `source dmp_mpc(…)`, or remove the acceleration bound",
            );
            ok = false;
        }
        if !ok {
            return None;
        }
        let three = |b: &ir::Bound| -> Option<([f64; 3], [f64; 3])> {
            Some((
                b.lower.clone().try_into().ok()?,
                b.upper.clone().try_into().ok()?,
            ))
        };
        let position = b.position.as_ref().and_then(three);
        let velocity = b.velocity.as_ref().and_then(three);
        Some(CartesianBounds { position, velocity })
    }

    /// The rows of the full space that the selected axes of `which` block(s) read, when they are
    /// world (or joint) axes; `None` when a block is expressed in the task frame.
    fn rows(t: &ir::Task, which: Which) -> Option<Vec<usize>> {
        match &t.axes {
            ir::Axes::Joints(j) => Some(j.clone()),
            ir::Axes::Cartesian { linear, angular } => {
                let mut rows = Vec::new();
                for (offset, b, on) in [
                    (0, linear, which != Which::Angular),
                    (3, angular, which != Which::Linear),
                ] {
                    if !on || b.count() == 0 {
                        continue;
                    }
                    if b.expressed == ir::Expressed::Frame {
                        return None;
                    }
                    rows.extend((0..3).filter(|k| b.select[*k]).map(|k| offset + k));
                }
                Some(rows)
            }
        }
    }
}

/// Which blocks of a Cartesian task a source covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Which {
    /// Every selected axis.
    All,
    /// The position block (`position: …`).
    Linear,
    /// The orientation block (`orientation: …`).
    Angular,
}

fn block(b: &ir::AxisBlock) -> AxisBlock {
    AxisBlock {
        expressed: match b.expressed {
            ir::Expressed::World => Expressed::World,
            ir::Expressed::Frame => Expressed::Frame,
        },
        select: b.select,
    }
}

mod robot;
mod source;

#[cfg(test)]
mod tests;

#[cfg(test)]
mod preflight_tests;

#[cfg(test)]
mod stiffness_tests;
