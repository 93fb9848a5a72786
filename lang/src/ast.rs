//! The abstract syntax tree: the text of a `.task` file as owned data.
//!
//! The AST mirrors the source: names are not resolved, units are kept as written, duplicate
//! properties are all kept (checking reports them), and every node carries the [`Span`] of the
//! text it came from. The IR, built from this by checking and lowering, is a different type.
//!
//! Block comments do not nest; comments are not part of the tree but of a side table,
//! [`File::comments`], so a formatter can put them back.

use crate::Span;

mod expr;
mod recovered;

pub use expr::{BinOp, Expr, ExprKind};
pub use recovered::{Broken, Dropped, ROBOT_KEYWORDS, RUN_KEYWORDS, TASK_KEYWORDS, any_may_be};

/// A whole `.task` file: its items in source order and its comments.
#[derive(Debug, Clone, PartialEq)]
pub struct File {
    /// The top-level items that parsed. An item with a syntax error outside its body is left
    /// out (reported, and recorded in `dropped`); one with a broken property keeps the others.
    pub items: Vec<Item>,
    /// Every comment of the file, in source order.
    pub comments: Vec<Comment>,
    /// The items (and text between items) left out because of a syntax error, in source order.
    pub dropped: Vec<Dropped>,
}

/// A comment: `// text` or `/* text */`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Comment {
    /// Line or block comment.
    pub kind: CommentKind,
    /// The text between the delimiters (`//` and the line end, or `/*` and `*/`).
    pub text: String,
    /// The whole comment, delimiters included.
    pub span: Span,
}

/// Which of the two comment forms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommentKind {
    /// `// …` up to the end of the line.
    Line,
    /// `/* … */`, possibly over several lines.
    Block,
}

/// A name as written: a task, DMP, frame, joint, object or argument name (`reach`, `ee`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ident {
    /// The name.
    pub name: String,
    /// Where it is written.
    pub span: Span,
}

/// A string literal, `"demos/grasp.dmp.json"`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StrLit {
    /// The value, escapes (`\"`, `\\`) resolved.
    pub value: String,
    /// The literal, quotes included.
    pub span: Span,
}

/// A number literal outside expressions: `80`, `-0.5`, `1e-3`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number {
    /// Its value.
    pub value: f64,
    /// The literal, sign included.
    pub span: Span,
}

/// A unit as written after a number or vector: `m`, `m/s^2`, `1/s`, `Hz`.
///
/// The parser only checks that it is one of the known units; checking converts it to SI.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unit {
    /// The unit's text, e.g. `"rad/s^2"`.
    pub text: String,
    /// Where it is written.
    pub span: Span,
}

/// A value with an optional unit: `50 ms`, `-1 N`, `300`, `[0.5, 0, 0.8] m`.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// The number or the vector.
    pub value: QuantityValue,
    /// The unit, if one is written.
    pub unit: Option<Unit>,
    /// The value and its unit.
    pub span: Span,
}

/// The numeric part of a [`Quantity`].
#[derive(Debug, Clone, PartialEq)]
pub enum QuantityValue {
    /// A scalar: `0.5`.
    Scalar(Number),
    /// A vector of numbers: `[-0.15, -3.0, -1.5]`.
    Vector(Vector),
}

/// A bracketed list of numbers: `[0, 1, 0.5]` (also the rows of `priority matrix`).
#[derive(Debug, Clone, PartialEq)]
pub struct Vector {
    /// The elements in order.
    pub elements: Vec<Number>,
    /// From `[` to `]`.
    pub span: Span,
}

/// A `key: value` argument inside parentheses: `horizon: 10`, `tau: 6 s`,
/// `offset: [0, 0, 0.1] m`.
#[derive(Debug, Clone, PartialEq)]
pub struct Arg {
    /// The key.
    pub key: Ident,
    /// The value.
    pub value: Quantity,
    /// From the key to the end of the value.
    pub span: Span,
}

/// A top-level item of a file.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `use std::tiago`
    Use(Use),
    /// `robot tiago { model "…" … }`
    Robot(RobotDecl),
    /// `dmp grasp from "demos/grasp.dmp.json"`
    Dmp(DmpDecl),
    /// `task reach: cartesian.position { … }`
    Task(TaskDecl),
    /// `priority reach > align`, `priority reach ~ align : 0.5`, `priority matrix { … }`
    Priority(PriorityStmt),
    /// `run { … }`
    Run(RunBlock),
}

impl Item {
    /// The span of the whole item.
    pub fn span(&self) -> Span {
        match self {
            Item::Use(u) => u.span,
            Item::Robot(r) => r.span,
            Item::Dmp(d) => d.span,
            Item::Task(t) => t.span,
            Item::Priority(p) => p.span(),
            Item::Run(r) => r.span,
        }
    }
}

/// An import from the standard library: a module (`use std::tiago`, `use std::tasks`) or one
/// item of a module (`use std::tasks::hold_pose`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Use {
    /// The path's segments: `std`, `tiago`.
    pub path: Vec<Ident>,
    /// The whole item.
    pub span: Span,
}

impl Use {
    /// The span of the path, from its first segment to its last.
    pub fn path_span(&self) -> Span {
        match (self.path.first(), self.path.last()) {
            (Some(a), Some(b)) => Span::new(a.span.file, a.span.start, b.span.end),
            _ => self.span,
        }
    }

    /// The path as written, `std::tiago`.
    pub fn path_text(&self) -> String {
        let segments: Vec<&str> = self.path.iter().map(|i| i.name.as_str()).collect();
        segments.join("::")
    }
}

/// A robot profile: `robot tiago { model "robots/tiago/tiago.urdf"  base base_link  joints
/// [...]  frame ee: ee_link  home [...] }`. Checking lowers it to a
/// [`RobotProfile`](crate::RobotProfile).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDecl {
    /// The robot's name.
    pub name: Ident,
    /// The properties in source order, duplicates included (checking rejects those).
    pub props: Vec<RobotProp>,
    /// The properties written but left out because of a syntax error.
    pub broken: Vec<Broken>,
    /// From `robot` to `}`.
    pub span: Span,
}

/// One property line of a robot body.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotProp {
    /// Which property and its value.
    pub kind: RobotPropKind,
    /// Where the property's keyword is written.
    pub keyword_span: Span,
    /// The whole property.
    pub span: Span,
}

/// The properties of a robot body.
#[derive(Debug, Clone, PartialEq)]
pub enum RobotPropKind {
    /// `model "robots/tiago/tiago.urdf"`: the URDF, which also holds the joint limits.
    Model(StrLit),
    /// `base base_link`: the root link of every kinematic chain.
    Base(Ident),
    /// `joints [torso_lift_joint, …]`: the actuated joints in the order of q.
    Joints(Vec<Ident>),
    /// `frame ee: ee_link`: a frame tasks may name, and the model link it is.
    Frame {
        /// The frame's name in tasks.
        name: Ident,
        /// The link of the model.
        link: Ident,
    },
    /// `home [0.15, 0.2, …]`: the home posture, one value per joint, in SI (m or rad).
    Home(Vector),
}

impl RobotPropKind {
    /// The property's keyword: `model`, `base`, `joints`, `frame`, `home`.
    pub fn keyword(&self) -> &'static str {
        match self {
            RobotPropKind::Model(_) => "model",
            RobotPropKind::Base(_) => "base",
            RobotPropKind::Joints(_) => "joints",
            RobotPropKind::Frame { .. } => "frame",
            RobotPropKind::Home(_) => "home",
        }
    }
}

/// A DMP declaration: `dmp grasp from "demos/grasp.dmp.json"`, a taught motion loaded from a
/// DMP library file (the caller reads it; the language only names it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DmpDecl {
    /// The name tasks refer to: `grasp`.
    pub name: Ident,
    /// The file path, as written.
    pub path: StrLit,
    /// The whole item.
    pub span: Span,
}

/// A task declaration: `task reach: cartesian.position { properties }`, or one built on a
/// template: `task rest: posture_damping { gains D 40 }` (the body is optional).
#[derive(Debug, Clone, PartialEq)]
pub struct TaskDecl {
    /// The task's name.
    pub name: Ident,
    /// What follows the colon: a task type or a template.
    pub base: TaskBase,
    /// Where the type or template is written.
    pub base_span: Span,
    /// The properties in source order, duplicates included (checking rejects those).
    pub props: Vec<Prop>,
    /// The properties written but left out because of a syntax error.
    pub broken: Vec<Broken>,
    /// Whether a body `{ … }` is written (it may be empty).
    pub body: bool,
    /// From `task` to `}` (or to the base when there is no body).
    pub span: Span,
}

impl TaskDecl {
    /// The span from `task` to the end of the base: `task rest: posture_damping`.
    pub fn header_span(&self) -> Span {
        Span::new(self.span.file, self.span.start, self.base_span.end)
    }
}

/// What a task is built on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TaskBase {
    /// A built-in task type, `cartesian.pose`.
    Type(TaskKind),
    /// A template imported from the standard library, `posture_damping` (checking resolves
    /// it; a dotted name such as `joint.positon` is kept so checking can suggest a type).
    Template(Ident),
}

pub use crate::kind::TaskKind;

/// One property line of a task body: `axes world.xyz`, `gains D 80`, ….
#[derive(Debug, Clone, PartialEq)]
pub struct Prop {
    /// Which property and its value.
    pub kind: PropKind,
    /// Where the property's keyword is written (for "duplicate property" messages).
    pub keyword_span: Span,
    /// The whole property.
    pub span: Span,
}

/// The property kinds of a task body.
#[derive(Debug, Clone, PartialEq)]
pub enum PropKind {
    /// `frame ee`: the robot-profile frame the task acts on (default `ee`).
    Frame(Ident),
    /// `axes world.xyz, frame.rz`: the selected axis blocks, comma separated (Eq. 2.39).
    Axes(Vec<AxesBlock>),
    /// `source dmp(grasp.orientation)`: where the reference comes from.
    Source(Source),
    /// `gains M 1, D 80, K 300` or `gains.angular …`: controller parameters (Eq. 2.36).
    Gains(Gains),
    /// `bound velocity -0.5 m/s .. 0.5 m/s`: an inequality constraint; may repeat.
    Bound(Bound),
    /// `limits joints`: the joint-limit constraints of Eq. 2.54 on this task.
    Limits(Limits),
    /// `level 0.3`: the task's own priority level A_ii (smooth enable/disable; default 0).
    Level(Number),
    /// `stiffness 1000 N/m, 50 Nm/rad`: the contact stiffness a `force.measured` task assumes.
    Stiffness(Stiffness),
    /// `spring 1000 N/m`: the spring of a `force.indirect` task (Eq. 3.4).
    Spring(Stiffness),
    /// `feedback physical`: which robot the task's error is read from (default `virtual`).
    Feedback(Feedback),
}

/// `feedback physical` or `feedback virtual`.
#[derive(Debug, Clone, PartialEq)]
pub struct Feedback {
    /// Which robot.
    pub kind: FeedbackKind,
    /// Where the kind is written.
    pub kind_span: Span,
}

/// Which robot a motion task's error is read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FeedbackKind {
    /// The virtual robot (the controller's own integration of its command): the thesis's
    /// scheme, and the default.
    Virtual,
    /// The physical robot: the forward kinematics of its measured joint positions.
    Physical,
}

/// The values of a `stiffness` or `spring` property as written, comma separated: one per
/// block, its unit saying which (`N/m` the force rows, `Nm/rad` the torque rows).
#[derive(Debug, Clone, PartialEq)]
pub struct Stiffness {
    /// The values in written order.
    pub values: Vec<Quantity>,
}

impl PropKind {
    /// The property's keyword: `frame`, `axes`, `source`, `gains`, `bound`, `limits`, `level`,
    /// `stiffness`, `spring`, `feedback`.
    pub fn keyword(&self) -> &'static str {
        match self {
            PropKind::Frame(_) => "frame",
            PropKind::Axes(_) => "axes",
            PropKind::Source(_) => "source",
            PropKind::Gains(_) => "gains",
            PropKind::Bound(_) => "bound",
            PropKind::Limits(_) => "limits",
            PropKind::Level(_) => "level",
            PropKind::Stiffness(_) => "stiffness",
            PropKind::Spring(_) => "spring",
            PropKind::Feedback(_) => "feedback",
        }
    }
}

/// One comma-separated block of an `axes` property.
#[derive(Debug, Clone, PartialEq)]
pub struct AxesBlock {
    /// What the block selects.
    pub kind: AxesKind,
    /// The block as written, e.g. `world.xyz`.
    pub span: Span,
}

/// The selections an axes block can make.
#[derive(Debug, Clone, PartialEq)]
pub enum AxesKind {
    /// `world.xz`, `frame.rxry`: Cartesian components in the world or the task's frame.
    /// Components are kept in written order; repeats and mixes are left to checking.
    Cartesian {
        /// `world` or `frame`.
        frame: AxisFrame,
        /// The components, e.g. `[X, Z]` for `xz`.
        components: Vec<Axis>,
    },
    /// `joints.all`: every joint of the robot profile.
    AllJoints,
    /// `joints[torso_lift_joint, arm_1_joint]`: the named joints.
    Joints(Vec<Ident>),
}

/// The frame an axis block is expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AxisFrame {
    /// `world.…`: the world (base) frame.
    World,
    /// `frame.…`: the task's own frame (its `frame` property).
    Task,
}

/// A Cartesian component: linear `x y z` or angular `rx ry rz`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// `x`
    X,
    /// `y`
    Y,
    /// `z`
    Z,
    /// `rx`
    Rx,
    /// `ry`
    Ry,
    /// `rz`
    Rz,
}

/// A reference source expression (the `source` property).
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// Which source.
    pub kind: SourceKind,
    /// The whole expression.
    pub span: Span,
}

/// The kinds of reference source.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceKind {
    /// `zero`: a zero reference (e.g. damp all joints).
    Zero,
    /// `init`: hold the value the task had at start.
    Init,
    /// `ft_sensor`, `ft_sensor(force_deadband: 2 N, level: acceleration, …)`: admittance from
    /// the wrist F/T sensor (Table 3.1, Alg. 4; Sec. 4.1), with its settings in written order.
    FtSensor(Vec<FtArg>),
    /// A constant: `-1 N`, `[0.5, 0, 0.8] m`.
    Constant(Quantity),
    /// `dmp(grasp.orientation)`: a taught DMP rolled out on the run's phase.
    Dmp(DmpRef),
    /// `dmp_mpc(grasp.position, horizon: 10, step: 50 ms)`: a DMP under MPC with the task's
    /// bounds as constraints (Sec. 2.2.4).
    DmpMpc {
        /// The DMP and part.
        dmp: DmpRef,
        /// The settings, in written order.
        args: Vec<Arg>,
    },
    /// `object(cube_A, offset: [0, 0, 0.1] m)`: the pose of a scene object as the goal.
    Object {
        /// The object's name in the scene.
        name: Ident,
        /// The settings (`offset`), in written order.
        args: Vec<Arg>,
    },
    /// `fn(t) [x, y, z] m`: a user-defined function of time.
    Function(FnSource),
    /// `position: fn(t) [...] m, orientation: init`: one source per block of a pose task
    /// (Table 3.5).
    Blocks(Vec<BlockSource>),
}

/// One setting of `ft_sensor(…)`: `force_deadband: 2 N` or `level: acceleration`.
#[derive(Debug, Clone, PartialEq)]
pub struct FtArg {
    /// The key.
    pub key: Ident,
    /// The value.
    pub value: FtValue,
    /// From the key to the end of the value.
    pub span: Span,
}

/// The value of an [`FtArg`].
#[derive(Debug, Clone, PartialEq)]
pub enum FtValue {
    /// A quantity: `2 N`, `0.02 m/Ns`.
    Quantity(Quantity),
    /// A word: `velocity`, `acceleration`.
    Word(Ident),
}

/// A reference to a declared DMP and optionally one of its parts: `grasp`, `grasp.position`,
/// with the goals given to it (`goal: object(cube_A)`; checking allows one).
#[derive(Debug, Clone, PartialEq)]
pub struct DmpRef {
    /// The DMP's declared name.
    pub name: Ident,
    /// The part after the dot (`position`, `orientation`), if written.
    pub part: Option<Ident>,
    /// `goal: object(…)` arguments of the source, in written order.
    pub goals: Vec<ObjectGoal>,
    /// The reference as written.
    pub span: Span,
}

/// `goal: object(cube_A, offset: [0, 0, 0.25] m)`: a scene object as a DMP's new goal.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectGoal {
    /// The object's name in the scene.
    pub name: Ident,
    /// The settings (`offset`), in written order.
    pub args: Vec<Arg>,
    /// From `goal` to the closing parenthesis.
    pub span: Span,
}

/// `fn(t) BODY UNIT`: a reference given as a function of time.
#[derive(Debug, Clone, PartialEq)]
pub struct FnSource {
    /// The parameter's name, `t`.
    pub param: Ident,
    /// A scalar expression or a vector of expressions.
    pub body: FnBody,
    /// The unit of the values, if written.
    pub unit: Option<Unit>,
    /// From `fn` to the unit.
    pub span: Span,
}

/// The body of an [`FnSource`].
#[derive(Debug, Clone, PartialEq)]
pub enum FnBody {
    /// `0.8 + 0.1*t`: one value.
    Scalar(Expr),
    /// `[x_expr, y_expr, z_expr]`: one value per axis.
    Vector(Vec<Expr>),
}

/// One `block: source` entry of a per-block source.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSource {
    /// `position` or `orientation`.
    pub block: Block,
    /// Where the block's name is written.
    pub block_span: Span,
    /// The block's source (never itself a per-block source).
    pub source: Source,
    /// The entry.
    pub span: Span,
}

/// The two blocks of a pose task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Block {
    /// `position` (`gains.linear` applies to it).
    Position,
    /// `orientation` (`gains.angular` applies to it).
    Orientation,
}

/// `gains M 1, D 80, K 300`, optionally for one block: `gains.angular …`.
#[derive(Debug, Clone, PartialEq)]
pub struct Gains {
    /// `gains.linear` / `gains.angular`; `None` for plain `gains` (every block).
    pub block: Option<GainBlock>,
    /// The gains in written order (any subset of M, D, K; repeats left to checking).
    pub gains: Vec<Gain>,
}

/// The block a `gains.…` property applies to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GainBlock {
    /// `gains.linear`: the position block.
    Linear,
    /// `gains.angular`: the orientation block.
    Angular,
}

/// One gain: `D 80`, `K 300 1/s^2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Gain {
    /// `M`, `D` or `K`.
    pub name: GainName,
    /// Where the letter is written.
    pub name_span: Span,
    /// The value (a number or a per-axis vector, with an optional unit).
    pub value: Quantity,
    /// The gain.
    pub span: Span,
}

/// The controller parameters of Eq. 2.36.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GainName {
    /// `M`: virtual inertia.
    M,
    /// `D`: damping.
    D,
    /// `K`: stiffness.
    K,
}

/// `bound KIND LOW .. HIGH`: an inequality constraint on the task's state or its rates.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// What is bounded.
    pub kind: BoundKind,
    /// Where the kind is written.
    pub kind_span: Span,
    /// The lower bound; a scalar applies to every axis.
    pub low: Quantity,
    /// The upper bound; a scalar applies to every axis.
    pub high: Quantity,
}

/// What a [`Bound`] constrains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BoundKind {
    /// `position` (Eqs. 3.1–3.2).
    Position,
    /// `velocity` (Eq. 3.3).
    Velocity,
    /// `acceleration`.
    Acceleration,
}

/// `limits joints`: which limits constrain the task.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// The limits named.
    pub kind: LimitKind,
    /// Where the kind is written.
    pub kind_span: Span,
}

/// The kinds of `limits`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LimitKind {
    /// `joints`: the joint position limits shaped as in Eq. 2.54.
    Joints,
}

/// A `priority` statement. Several may appear; checking combines them into the priority
/// matrix A (rows and columns in task declaration order).
#[derive(Debug, Clone, PartialEq)]
pub enum PriorityStmt {
    /// `priority reach > align > rest`: a strict chain, highest first (two or more tasks).
    /// Every later task is fully projected into the null space of every earlier one.
    Chain {
        /// The tasks, highest priority first.
        tasks: Vec<Ident>,
        /// The statement.
        span: Span,
    },
    /// `priority reach ~ align : 0.5`: a soft level, `A[align, reach] = 0.5` — the lower task
    /// (`align`) is projected only by that fraction, so it may disturb the higher task
    /// (`reach`) by half. 1 is a strict priority, 0 no priority at all.
    Soft {
        /// The task written first (the one being protected).
        high: Ident,
        /// The task written second (the one that may disturb `high`).
        low: Ident,
        /// The level in [0, 1] (checking enforces the range).
        level: Number,
        /// The statement.
        span: Span,
    },
    /// `priority matrix { reach: [0, 0, 0] … }`: explicit rows of A.
    Matrix {
        /// The rows as written (checking wants one per task, in declaration order).
        rows: Vec<MatrixRow>,
        /// The statement.
        span: Span,
    },
}

impl PriorityStmt {
    /// The span of the whole statement.
    pub fn span(&self) -> Span {
        match self {
            PriorityStmt::Chain { span, .. }
            | PriorityStmt::Soft { span, .. }
            | PriorityStmt::Matrix { span, .. } => *span,
        }
    }
}

/// `align: [1, 0, 0]`: the row of A for one task (entry j: how strictly this task is projected
/// into the null space of task j).
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixRow {
    /// The task whose row this is.
    pub task: Ident,
    /// The row's entries.
    pub entries: Vector,
    /// The row.
    pub span: Span,
}

/// `run { rate 500 Hz  duration 10 s  phase linear(tau: 6 s) }`: the run settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RunBlock {
    /// The settings in source order, duplicates included.
    pub settings: Vec<RunSetting>,
    /// The settings written but left out because of a syntax error.
    pub broken: Vec<Broken>,
    /// From `run` to `}`.
    pub span: Span,
}

/// One setting of a run block.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSetting {
    /// Which setting and its value.
    pub kind: RunSettingKind,
    /// Where the setting's keyword is written.
    pub keyword_span: Span,
    /// The whole setting.
    pub span: Span,
}

/// The settings of a run block.
#[derive(Debug, Clone, PartialEq)]
pub enum RunSettingKind {
    /// `rate 500 Hz`: the control rate.
    Rate(Quantity),
    /// `duration 10 s`: how long the run lasts.
    Duration(Quantity),
    /// `phase linear(tau: 6 s)`: the canonical system (Sec. 3.1.1.3).
    Phase(Law),
    /// `duration_law stretch(gain: 2, …)`: the duration system (default `constant`).
    DurationLaw(Law),
    /// `objective projected`: what each task's term of the QP objective measures (default
    /// `thesis`, Eq. 2.51).
    Objective(Ident),
    /// `start [0.15, 0.2, …]`: the joint positions the run starts from (default: the robot's
    /// home), SI per joint.
    Start(Quantity),
}

/// A named law with optional arguments: `linear`, `hold(x: 0.5)`,
/// `second_order(alpha: 25, tau: 6 s)`. Checking knows the names and their arguments.
#[derive(Debug, Clone, PartialEq)]
pub struct Law {
    /// The law's name.
    pub name: Ident,
    /// The arguments in written order (empty without parentheses).
    pub args: Vec<Arg>,
    /// The law as written.
    pub span: Span,
}
