//! The typed IR: what the controller is synthesized from.
//!
//! Every name is resolved to an index (tasks, DMPs, robot frames and joints), every unit is
//! converted to SI, every default is filled in and every dimension is known. Each item keeps
//! the span of the source it came from.
//!
//! The DMP files are not read here (the language is pure): [`Program::dmps`] lists their paths
//! so the caller can load them and report a missing or unreadable file at [`DmpRef::span`].

use serde::ser::SerializeStruct as _;

use crate::Span;
use crate::expr::ir_text;
pub use crate::expr::{Constant, Expr, Func};

mod priority;
pub use priority::{Priority, PriorityRun};

/// A checked program.
#[derive(Debug, Clone, serde::Serialize, PartialEq)]
pub struct Program {
    /// The robot: model file, joints, frames and home posture.
    pub robot: crate::RobotProfile,
    /// The robot's degrees of freedom n.
    pub dof: usize,
    /// The declared DMPs, in declaration order (sources refer to them by index).
    pub dmps: Vec<DmpRef>,
    /// The tasks, in declaration order.
    pub tasks: Vec<Task>,
    /// The n_t × n_t priority matrix A, stored sparsely ([`Priority::to_dense`] gives the
    /// full matrix): row i is task i's A_i, entry (i, j) how strictly task i is projected into
    /// the null space of task j; the diagonal holds each task's `level`.
    pub priority: Priority,
    /// The run settings.
    pub run: Run,
    /// Where the robot is selected: the `robot` item's name, or the `use` path of a
    /// standard-library robot (never a span inside a module's text). Run-time problems of the
    /// robot's model are reported here.
    #[serde(skip)]
    pub robot_span: Span,
    /// Per frame of [`RobotProfile::frames`](crate::RobotProfile::frames): its `frame`
    /// property, or [`Program::robot_span`] for a standard-library robot.
    #[serde(skip)]
    pub frame_spans: Vec<Span>,
}

/// A declared DMP: its name and the file the caller must load.
#[derive(Debug, Clone, serde::Serialize, PartialEq, Eq)]
pub struct DmpRef {
    /// The declared name.
    pub name: String,
    /// The file path as written.
    pub path: String,
    /// The path literal (where a "cannot read" error belongs).
    #[serde(serialize_with = "span")]
    pub span: Span,
}

pub use crate::kind::TaskKind;

/// The rank of each task in a dense priority matrix (rows of any length; missing entries are
/// 0): see [`Priority::ranks`].
pub fn ranks(priority: &[Vec<f64>]) -> Vec<usize> {
    Priority::from_dense(priority).ranks()
}

/// One task.
#[derive(Debug, Clone, serde::Serialize, PartialEq)]
pub struct Task {
    /// The task's name.
    pub name: String,
    /// The whole declaration.
    #[serde(serialize_with = "span")]
    pub span: Span,
    /// Its type.
    pub kind: TaskKind,
    /// Index into the robot's frames; `Some(ee)` by default for Cartesian and force tasks,
    /// `None` for joint tasks.
    pub frame: Option<usize>,
    /// The selected axes.
    pub axes: Axes,
    /// The task dimension m_i: the number of selected axes.
    pub dim: usize,
    /// The reference source.
    pub source: Source,
    /// The gains, one value per selected axis (length `dim`).
    pub gains: Gains,
    /// The bounds.
    pub bounds: Bounds,
    /// Whether `limits joints` applies.
    pub joint_limits: bool,
    /// The task's own priority level A_ii (default 0).
    pub level: f64,
    /// The stiffness of a force task's model, defaults filled; `None` for motion tasks. For
    /// `force.indirect` the spring between the virtual and the physical frame (`spring`,
    /// Eq. 3.4), for `force.measured` the contact stiffness its Jacobian assumes (`stiffness`).
    pub stiffness: Option<Stiffness>,
    /// Which robot the task's error is read from (`feedback`; [`Feedback::Virtual`] unless
    /// written, and then left out of the JSON).
    #[serde(skip_serializing_if = "Feedback::is_virtual")]
    pub feedback: Feedback,
}

/// Which robot a motion task's error is read from (`feedback physical`).
#[derive(Debug, Clone, Copy, Default, serde::Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Feedback {
    /// The virtual robot, the controller's own integration of its command (the thesis's
    /// scheme): the error is the model's, and the physical robot follows through its servos.
    #[default]
    Virtual,
    /// The physical robot: the error is read from the forward kinematics of its measured joint
    /// positions, so an offset the servos leave (friction, a load, lag) is corrected too. The
    /// rate term of Eq. 2.36 stays the virtual robot's (the commanded motion).
    Physical,
}

impl Feedback {
    /// Whether it is the default.
    pub fn is_virtual(&self) -> bool {
        *self == Feedback::Virtual
    }
}

/// A force task's stiffness in SI: the force rows' in N/m, the torque rows' in N·m/rad.
#[derive(Debug, Clone, Copy, serde::Serialize, PartialEq)]
pub struct Stiffness {
    /// The force rows (x y z), N/m.
    pub force: f64,
    /// The torque rows (rx ry rz), N·m/rad.
    pub torque: f64,
}

impl Stiffness {
    /// The default spring of `force.indirect` (LANGUAGE.md, "The six task types"). The thesis
    /// leaves it open (Eq. 3.4: K ∈ ℝ⁺); 1000 N/m makes a 1 N reference (Table 3.5 asks for
    /// −1 N) a 1 mm offset between the virtual and the physical frame, and 1000 N·m/rad a
    /// 1 N·m reference 1 mrad.
    pub const SPRING: Stiffness = Stiffness {
        force: 1000.0,
        torque: 1000.0,
    };
    /// The default contact stiffness `force.measured` assumes (ξ̇ ≈ K_c·J·q̇). The thesis has
    /// no measured-force task to take it from; it equals [`Stiffness::SPRING`], so a
    /// measured-force task expects what the indirect one models.
    pub const CONTACT: Stiffness = Stiffness {
        force: 1000.0,
        torque: 1000.0,
    };

    /// The default of a task kind: [`Stiffness::SPRING`] for `force.indirect`,
    /// [`Stiffness::CONTACT`] for `force.measured`, `None` for a motion task.
    pub fn default_for(kind: TaskKind) -> Option<Stiffness> {
        match kind {
            TaskKind::ForceIndirect => Some(Stiffness::SPRING),
            TaskKind::ForceMeasured => Some(Stiffness::CONTACT),
            _ => None,
        }
    }

    /// The six per-row values, `[force; 3]` then `[torque; 3]`.
    pub fn rows(&self) -> [f64; 6] {
        [
            self.force,
            self.force,
            self.force,
            self.torque,
            self.torque,
            self.torque,
        ]
    }
}

/// Which frame an axis block is expressed in.
#[derive(Debug, Clone, serde::Serialize, Copy, PartialEq, Eq, Hash)]
#[serde(rename_all = "snake_case")]
pub enum Expressed {
    /// The world (base) frame.
    World,
    /// The task's own frame.
    Frame,
}

/// The selection of one Cartesian block (linear x y z or angular rx ry rz).
#[derive(Debug, Clone, serde::Serialize, Copy, PartialEq, Eq)]
pub struct AxisBlock {
    /// The frame the selected components are expressed in.
    pub expressed: Expressed,
    /// Which of the three components are selected.
    pub select: [bool; 3],
}

impl AxisBlock {
    /// No component selected.
    pub const NONE: AxisBlock = AxisBlock {
        expressed: Expressed::World,
        select: [false; 3],
    };
    /// All three components in the world frame.
    pub const WORLD_ALL: AxisBlock = AxisBlock {
        expressed: Expressed::World,
        select: [true; 3],
    };

    /// The number of selected components.
    pub fn count(&self) -> usize {
        self.select.iter().filter(|s| **s).count()
    }
}

/// The selected axes of a task (Eq. 2.39).
#[derive(Debug, Clone, serde::Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Axes {
    /// A Cartesian (or wrench) selection: a linear and an angular block.
    Cartesian {
        /// x y z.
        linear: AxisBlock,
        /// rx ry rz.
        angular: AxisBlock,
    },
    /// Joint indices into the robot's joints, in written order.
    Joints(Vec<usize>),
}

impl Axes {
    /// The number of selected axes.
    pub fn dim(&self) -> usize {
        match self {
            Axes::Cartesian { linear, angular } => linear.count() + angular.count(),
            Axes::Joints(j) => j.len(),
        }
    }
}

/// The part of a DMP a source uses.
#[derive(Debug, Clone, serde::Serialize, Copy, PartialEq, Eq, Hash)]
#[serde(rename_all = "snake_case")]
pub enum DmpPart {
    /// The whole DMP.
    All,
    /// `.position`.
    Position,
    /// `.orientation`.
    Orientation,
}

/// The settings of an `ft_sensor` source, SI, with every default filled: admittance from the
/// external wrench on the end-effector (world frame), thesis Alg. 4 (velocity level) and
/// Sec. 4.1 (acceleration level). Index 0 is the force part, 1 the torque part.
#[derive(Debug, Clone, Copy, serde::Serialize, PartialEq)]
pub struct Admittance {
    /// Where the wrench enters the reference.
    pub level: AdmittanceLevel,
    /// The dead-bands f_threshold (N) and τ_threshold (N·m) on the force's and torque's norms.
    pub deadband: [f64; 2],
    /// Velocity level: A_force (m/(N·s)) and A_torque (rad/(N·m·s)).
    pub admittance: [f64; 2],
    /// Acceleration level: the apparent mass (kg) and rotational inertia (kg·m²), M.
    pub inertia: [f64; 2],
    /// Acceleration level: the apparent damping D, N·s/m and N·m·s/rad.
    pub damping: [f64; 2],
}

impl Admittance {
    /// The defaults (LANGUAGE.md, "`ft_sensor`"). The thesis gives no values; the dead-bands
    /// sit above the estimate's error in contact-free motion (Sec. 3.3.1: force errors of
    /// several newtons, torque errors negligible), the admittances make a 10 N push move the
    /// hand at 0.14 m/s and a 1.3 N·m twist turn it at 0.2 rad/s, and the acceleration level's
    /// damping is their inverse (the same steady rate) with M/D = 0.1 s.
    pub const DEFAULT: Admittance = Admittance {
        level: AdmittanceLevel::Velocity,
        deadband: [3.0, 0.3],
        admittance: [0.02, 0.2],
        inertia: [5.0, 0.5],
        damping: [50.0, 5.0],
    };
}

impl Default for Admittance {
    fn default() -> Self {
        Admittance::DEFAULT
    }
}

/// Where an `ft_sensor`'s wrench enters the reference.
#[derive(Debug, Clone, Copy, serde::Serialize, PartialEq, Eq, Hash)]
#[serde(rename_all = "snake_case")]
pub enum AdmittanceLevel {
    /// Alg. 4: the dead-banded wrench times the admittance is the reference rate.
    Velocity,
    /// Sec. 4.1: ẍ_ref = M⁻¹·(W − D·ẋ_ref), an apparent inertia and damping.
    Acceleration,
}

/// A reference source, values in SI.
#[derive(Debug, Clone, serde::Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// A zero reference.
    Zero,
    /// Hold the value at start.
    Init,
    /// Admittance from the F/T sensor, every setting filled.
    FtSensor(Admittance),
    /// A constant, one SI value per selected axis (length `dim`).
    Constant(Vec<f64>),
    /// A DMP rolled out on the phase.
    Dmp {
        /// Index into [`Program::dmps`].
        dmp: usize,
        /// The part used.
        part: DmpPart,
        /// A new goal for the DMP: a scene object's position (default: the demonstrated goal).
        goal: Option<ObjectGoal>,
        /// The `dmp(…)` source as written (where a DMP that does not fit the task is reported).
        #[serde(skip)]
        span: Span,
    },
    /// A DMP under MPC.
    DmpMpc {
        /// Index into [`Program::dmps`].
        dmp: usize,
        /// The part used.
        part: DmpPart,
        /// Prediction horizon in steps (default 10).
        horizon: usize,
        /// Step length in seconds (default 0.05).
        step_s: f64,
        /// A new goal for the DMP: a scene object's position (default: the demonstrated goal).
        goal: Option<ObjectGoal>,
        /// The `dmp_mpc(…)` source as written.
        #[serde(skip)]
        span: Span,
    },
    /// The pose of a scene object (resolved by the runtime, which knows the scene).
    Object {
        /// The object's name.
        name: String,
        /// Offset from the object in metres (default zero).
        offset: [f64; 3],
        /// The `object(…)` source as written (where an unknown object is reported).
        #[serde(skip)]
        span: Span,
    },
    /// A function of time.
    #[serde(serialize_with = "function")]
    Function {
        /// The parameter's name (`t`).
        param: String,
        /// The body; one expression, or one per selected axis.
        body: FnBody,
        /// The factor that turns the body's values into SI (π/180 for `deg`).
        si_scale: f64,
    },
    /// One source per block of a pose task.
    Blocks {
        /// The position block's source.
        position: Box<Source>,
        /// The orientation block's source.
        orientation: Box<Source>,
    },
}

impl Source {
    /// Clears every span in the source (see [`Task::definition`]).
    fn clear_spans(&mut self) {
        match self {
            Source::Dmp { goal, span, .. } | Source::DmpMpc { goal, span, .. } => {
                *span = Span::default();
                if let Some(g) = goal {
                    g.span = Span::default();
                }
            }
            Source::Object { span, .. } => *span = Span::default(),
            Source::Blocks {
                position,
                orientation,
            } => {
                position.clear_spans();
                orientation.clear_spans();
            }
            Source::Zero
            | Source::Init
            | Source::FtSensor(_)
            | Source::Constant(_)
            | Source::Function { .. } => {}
        }
    }
}

/// The body of a function source.
#[derive(Debug, Clone, PartialEq)]
pub enum FnBody {
    /// One expression (for every selected axis).
    Scalar(Expr),
    /// One expression per selected axis.
    Vector(Vec<Expr>),
}

impl Task {
    /// What the task is, apart from where it is written: a copy with every span cleared and its
    /// own priority `level` zeroed. Two tasks with equal definitions (and equal inputs: DMPs,
    /// objects) build the same controller task, which is how a plan swap tells a kept task.
    pub fn definition(&self) -> Task {
        let mut t = self.clone();
        t.span = Span::default();
        t.level = 0.0;
        t.source.clear_spans();
        for b in [
            &mut t.bounds.position,
            &mut t.bounds.velocity,
            &mut t.bounds.acceleration,
        ]
        .into_iter()
        .flatten()
        {
            b.span = Span::default();
        }
        t
    }
}

/// A scene object as the goal of a DMP: the object's position plus an offset, world frame.
#[derive(Debug, Clone, serde::Serialize, PartialEq)]
pub struct ObjectGoal {
    /// The object's name in the scene (`cube_A`).
    pub name: String,
    /// Offset from the object in metres.
    pub offset: [f64; 3],
    /// The `goal: object(…)` argument as written.
    #[serde(skip)]
    pub span: Span,
}

/// The controller parameters of Eq. 2.36, one value per selected axis.
///
/// Defaults: M 0, D 0, K 0 (an omitted gain is zero). Plain `gains` set every block, `gains.linear` / `gains.angular`
/// then override their block.
#[derive(Debug, Clone, serde::Serialize, PartialEq)]
pub struct Gains {
    /// M: feed-forward of the reference acceleration (Eq. 2.36).
    pub m: Vec<f64>,
    /// Damping, 1/s.
    pub d: Vec<f64>,
    /// Stiffness, 1/s².
    pub k: Vec<f64>,
}

/// A lower and an upper bound in SI, one value per component of the bounded block (3 for
/// Cartesian and force tasks — the position block of a pose task — or one per selected joint).
#[derive(Debug, Clone, serde::Serialize, PartialEq)]
pub struct Bound {
    /// Lower bound per component.
    pub lower: Vec<f64>,
    /// Upper bound per component.
    pub upper: Vec<f64>,
    /// The property.
    #[serde(serialize_with = "span")]
    pub span: Span,
}

/// The bounds of a task.
#[derive(Debug, Clone, serde::Serialize, PartialEq, Default)]
pub struct Bounds {
    /// `bound position`.
    pub position: Option<Bound>,
    /// `bound velocity`.
    pub velocity: Option<Bound>,
    /// `bound acceleration`.
    pub acceleration: Option<Bound>,
}

/// The canonical system's law (`phase LAW`), arguments in SI and defaults filled.
#[derive(Debug, Clone, Copy, serde::Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum PhaseLaw {
    /// `linear`: x from 0 to 1 at rate 1/τ (the default).
    Linear,
    /// `reverse`: x from 1 to 0 at rate 1/τ.
    Reverse,
    /// `at_goal`: x stays at 1.
    AtGoal,
    /// `hold`: x fixed.
    Hold {
        /// The phase held (default 0).
        x: f64,
    },
    /// `second_order`: τ²ẍ = α(α/4·(1 − x) − τẋ).
    SecondOrder {
        /// α (default 4).
        alpha: f64,
    },
}

impl PhaseLaw {
    /// The law's name as written.
    pub fn name(&self) -> &'static str {
        match self {
            PhaseLaw::Linear => "linear",
            PhaseLaw::Reverse => "reverse",
            PhaseLaw::AtGoal => "at_goal",
            PhaseLaw::Hold { .. } => "hold",
            PhaseLaw::SecondOrder { .. } => "second_order",
        }
    }

    /// The arguments besides `tau`, in the documented order.
    pub fn args(&self) -> Vec<(&'static str, f64)> {
        match *self {
            PhaseLaw::Linear | PhaseLaw::Reverse | PhaseLaw::AtGoal => Vec::new(),
            PhaseLaw::Hold { x } => vec![("x", x)],
            PhaseLaw::SecondOrder { alpha } => vec![("alpha", alpha)],
        }
    }
}

/// The duration system's law (`duration_law LAW`), arguments in SI and defaults filled.
#[derive(Debug, Clone, Copy, serde::Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum DurationLaw {
    /// `constant`: τ = τ₀ (the default).
    Constant,
    /// `stretch`: τ grows while the tracking error exceeds `threshold`, relaxes back after.
    Stretch {
        /// k_up, 1/(error unit) (default 10).
        gain: f64,
        /// e₀, the error tolerated without slowing down (default 0.01).
        threshold: f64,
        /// k_down in 1/s: relaxation toward τ₀ once caught up (default 1).
        relax: f64,
        /// τ ≤ max_factor·τ₀ (default 3).
        max_factor: f64,
    },
}

impl DurationLaw {
    /// The law's name as written.
    pub fn name(&self) -> &'static str {
        match self {
            DurationLaw::Constant => "constant",
            DurationLaw::Stretch { .. } => "stretch",
        }
    }

    /// The arguments, in the documented order.
    pub fn args(&self) -> Vec<(&'static str, f64)> {
        match *self {
            DurationLaw::Constant => Vec::new(),
            DurationLaw::Stretch {
                gain,
                threshold,
                relax,
                max_factor,
            } => vec![
                ("gain", gain),
                ("threshold", threshold),
                ("relax", relax),
                ("max_factor", max_factor),
            ],
        }
    }
}

/// The canonical system.
#[derive(Debug, Clone, serde::Serialize, PartialEq)]
pub struct Phase {
    /// The law (default [`PhaseLaw::Linear`]).
    pub law: PhaseLaw,
    /// Its time constant in seconds: the `tau` argument, else the run's duration.
    pub tau_s: Option<f64>,
}

/// The run settings, defaults filled.
#[derive(Debug, Clone, serde::Serialize, PartialEq)]
pub struct Run {
    /// Control rate (default 500 Hz).
    pub rate_hz: f64,
    /// The `rate` setting (`rate 1000 Hz`), when the program writes one: where a rate that a
    /// backend cannot run is reported.
    #[serde(serialize_with = "opt_span")]
    pub rate_span: Option<Span>,
    /// The control period 1 / rate.
    pub dt_s: f64,
    /// How long the run lasts, if given.
    pub duration_s: Option<f64>,
    /// The canonical system.
    pub phase: Phase,
    /// The duration system (default [`DurationLaw::Constant`]).
    pub duration_law: DurationLaw,
    /// How tasks compose into one command (default [`Objective::Coupled`]).
    pub objective: Objective,
    /// The joint positions the run starts from, SI per joint; `None` for the robot's home.
    pub start: Option<Vec<f64>>,
    /// Per value of [`Run::start`]: where it is written (a posture outside the joint limits
    /// is reported there).
    #[serde(skip)]
    pub start_spans: Vec<Span>,
}

/// How the tasks compose into one joint command (`objective` in `run`).
#[derive(Debug, Clone, serde::Serialize, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Σᵢ Pᵢ·J̃ᵢᵀ·(J̃ᵢ·q̇ − vᵢ) = 0: each task's error on the whole command, seen through its
    /// projector; right for every priority matrix (the default).
    #[default]
    Coupled,
    /// Eq. 2.51: ‖ξ̇*ᵢ − J̃ᵢ·q̇′ᵢ‖², each task optimized as if alone, then projected.
    Thesis,
    /// ‖ξ̇*ᵢ − J̃ᵢ·Pᵢ·q̇′ᵢ‖²: each task optimizes the velocity its projector leaves it.
    Projected,
}

/// Serializes an optional span as `{start, end}` or `null`.
fn opt_span<S: serde::Serializer>(span: &Option<Span>, serializer: S) -> Result<S::Ok, S::Error> {
    match span {
        Some(s) => self::span(s, serializer),
        None => serializer.serialize_none(),
    }
}

/// Serializes a span as `{start, end}` (byte offsets).
fn span<S: serde::Serializer>(span: &Span, serializer: S) -> Result<S::Ok, S::Error> {
    let mut s = serializer.serialize_struct("Span", 2)?;
    s.serialize_field("start", &span.start)?;
    s.serialize_field("end", &span.end)?;
    s.end()
}

/// Serializes a function source as `{param, body, si_scale}`, the body as its expressions in
/// infix text: a string, or a list of strings for a vector body.
fn function<S: serde::Serializer>(
    param: &String,
    body: &FnBody,
    si_scale: &f64,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    struct Body<'a>(&'a FnBody, &'a str);
    impl serde::Serialize for Body<'_> {
        fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            match self.0 {
                FnBody::Scalar(e) => serializer.serialize_str(&ir_text(e, self.1)),
                FnBody::Vector(es) => serializer.collect_seq(es.iter().map(|e| ir_text(e, self.1))),
            }
        }
    }
    let mut s = serializer.serialize_struct("Function", 3)?;
    s.serialize_field("param", param)?;
    s.serialize_field("body", &Body(body, param))?;
    s.serialize_field("si_scale", si_scale)?;
    s.end()
}
