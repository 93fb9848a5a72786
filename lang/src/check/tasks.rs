//! One task, its base resolved (`templates.rs`): frame, axes, gains, bounds, limits, level and
//! stiffness (`stiffness.rs`).

use super::Checker;
use super::names;
use super::templates::Resolved;
use super::units::{Dim, Slot, qspan};
use crate::ast::{self, AxesKind, Axis, AxisFrame, GainBlock, GainName, PropKind};
use crate::ir::{self, AxisBlock, Expressed, TaskKind};
use crate::{Diagnostic, Span};

/// The dimensions of a value, its rate and its second rate for a task kind.
pub(crate) fn value_dims(kind: TaskKind, order: usize) -> &'static [Dim] {
    use Dim::*;
    match (kind, order) {
        (TaskKind::CartesianPosition | TaskKind::CartesianPose, 0) => &[Length],
        (TaskKind::CartesianPosition | TaskKind::CartesianPose, 1) => &[LinVel],
        (TaskKind::CartesianPosition | TaskKind::CartesianPose, _) => &[LinAcc],
        (TaskKind::CartesianOrientation, 0) => &[Angle],
        (TaskKind::CartesianOrientation, 1) => &[AngVel],
        (TaskKind::CartesianOrientation, _) => &[AngAcc],
        (TaskKind::JointPosition, 0) => &[Angle, Length],
        (TaskKind::JointPosition, 1) => &[AngVel, LinVel],
        (TaskKind::JointPosition, _) => &[AngAcc, LinAcc],
        (TaskKind::ForceIndirect | TaskKind::ForceMeasured, 0) => &[Force, Torque],
        (TaskKind::ForceIndirect | TaskKind::ForceMeasured, 1) => &[ForceRate, TorqueRate],
        (TaskKind::ForceIndirect | TaskKind::ForceMeasured, _) => &[],
    }
}

/// The diagnostics of values that do not fit a task's axes.
const FITS: [&str; 3] = [
    "task::ir::dimension_mismatch",
    "task::ir::source_does_not_fit",
    "task::ir::gains_do_not_fit",
];

/// The diagnostics of gains against the control rate.
const STABILITY: [&str; 2] = ["task::ir::unstable_gains", "task::ir::chattering_gains"];

fn not_fit(message: String, span: Span, help: &str) -> Diagnostic {
    Diagnostic::error("task::ir::axes_do_not_fit", message, span)
        .with_label("does not fit this task")
        .with_help(help)
}

/// The task's properties, one of each (duplicates reported).
#[derive(Default)]
struct Props<'t> {
    frame: Option<&'t ast::Ident>,
    axes: Option<&'t [ast::AxesBlock]>,
    source: Option<&'t ast::Source>,
    gains: [Option<&'t ast::Gains>; 3],
    bounds: [Option<&'t ast::Bound>; 3],
    limits: bool,
    level: Option<&'t ast::Number>,
    stiffness: Option<&'t ast::Prop>,
    spring: Option<&'t ast::Prop>,
    feedback: Option<&'t ast::Feedback>,
}

impl Checker<'_> {
    fn props<'t>(&mut self, props: &[&'t ast::Prop]) -> Props<'t> {
        let mut p = Props::default();
        for prop in props.iter().copied() {
            let dup = match &prop.kind {
                PropKind::Frame(f) => p.frame.replace(f).is_some(),
                PropKind::Axes(a) => p.axes.replace(a).is_some(),
                PropKind::Source(s) => p.source.replace(s).is_some(),
                PropKind::Gains(g) => {
                    let i = match g.block {
                        None => 0,
                        Some(GainBlock::Linear) => 1,
                        Some(GainBlock::Angular) => 2,
                    };
                    p.gains[i].replace(g).is_some()
                }
                PropKind::Bound(b) => p.bounds[b.kind as usize].replace(b).is_some(),
                PropKind::Limits(_) => std::mem::replace(&mut p.limits, true),
                PropKind::Level(n) => p.level.replace(n).is_some(),
                PropKind::Stiffness(_) => p.stiffness.replace(prop).is_some(),
                PropKind::Spring(_) => p.spring.replace(prop).is_some(),
                PropKind::Feedback(f) => p.feedback.replace(f).is_some(),
            };
            if dup {
                self.duplicate(prop.kind.keyword(), prop.keyword_span);
            }
        }
        p
    }

    pub(super) fn lower(&mut self, t: &ast::TaskDecl, r: &Resolved<'_>) -> Option<ir::Task> {
        let errors = self.diags.iter().filter(|d| d.is_error()).count();
        let first = self.diags.len();
        let kind = r.kind;
        let p = self.props(&r.props);
        let frame = self.frame(kind, p.frame, t.base_span);
        let axes = self.axes(kind, p.axes);
        let dim = axes.dim();
        let source = self.source(kind, &axes, p.source);
        let (gains, written) = self.gains(kind, &axes, p.gains);
        self.gains_at_rate(&axes, &gains, &written, t.header_span());
        let mut bounds = ir::Bounds::default();
        let len = block_len(&axes);
        for (i, b) in p.bounds.iter().enumerate() {
            let Some(b) = b else { continue };
            let v = self.bound(kind, i, len, b);
            match i {
                0 => bounds.position = v,
                1 => bounds.velocity = v,
                _ => bounds.acceleration = v,
            }
        }
        let level = p.level.map_or(0.0, |n| n.value);
        if let Some(n) = p.level {
            self.unit_interval(n, "`level`");
        }
        let stiffness = self.stiffness(kind, p.stiffness, p.spring);
        let feedback = self.feedback(kind, p.feedback);
        self.forget_follow_ons(t, first);
        let now = self.diags.iter().filter(|d| d.is_error()).count();
        (now == errors).then(|| ir::Task {
            name: t.name.name.clone(),
            span: t.span,
            kind,
            frame,
            axes,
            dim,
            source,
            gains,
            bounds,
            joint_limits: p.limits,
            level,
            stiffness,
            feedback,
        })
    }

    /// A task's `feedback`: any motion task may read its error from the physical robot; a force
    /// task's state is fixed by its type (`force.measured` reads the sensor, `force.indirect`
    /// both robots), so `feedback` there is `task::ir::property_does_not_fit`.
    fn feedback(&mut self, kind: TaskKind, f: Option<&ast::Feedback>) -> ir::Feedback {
        let Some(f) = f else {
            return ir::Feedback::Virtual;
        };
        if matches!(kind, TaskKind::ForceIndirect | TaskKind::ForceMeasured) {
            self.push(
                Diagnostic::error(
                    "task::ir::property_does_not_fit",
                    format!("a `{}` task has no `feedback`", kind.as_str()),
                    f.kind_span,
                )
                .with_label("not for a force task")
                .with_help(
                    "`force.measured` reads the wrist sensor and `force.indirect` the spring \
                     between the virtual and the physical robot; `feedback` is for joint and \
                     Cartesian tasks",
                ),
            );
            return ir::Feedback::Virtual;
        }
        match f.kind {
            ast::FeedbackKind::Virtual => ir::Feedback::Virtual,
            ast::FeedbackKind::Physical => ir::Feedback::Physical,
        }
    }

    /// Drops the diagnostics from the `first`th on that a property of `t` the parser left out
    /// may cause: values that do not fit the default axes, stability of the default gains, a
    /// missing frame. Each property is still checked on its own.
    fn forget_follow_ons(&mut self, t: &ast::TaskDecl, first: usize) {
        let broken = |key: &str| ast::any_may_be(&t.broken, key, &ast::TASK_KEYWORDS);
        let mut follow_ons: Vec<&str> = Vec::new();
        if broken("axes") {
            follow_ons.extend(FITS);
            follow_ons.extend(STABILITY);
        }
        if broken("gains") {
            follow_ons.extend(STABILITY);
        }
        if broken("frame") {
            follow_ons.push("task::ir::no_frame");
        }
        if follow_ons.is_empty() {
            return;
        }
        let mut new = self.diags.split_off(first.min(self.diags.len()));
        new.retain(|d| !follow_ons.contains(&d.code));
        self.diags.extend(new);
    }

    /// Reports `task::ir::soft_level_out_of_range` unless `n` is in [0, 1].
    pub(crate) fn unit_interval(&mut self, n: &ast::Number, what: &str) -> bool {
        if (0.0..=1.0).contains(&n.value) {
            return true;
        }
        self.push(
            Diagnostic::error(
                "task::ir::soft_level_out_of_range",
                format!("{what} {} is outside [0, 1]", n.value),
                n.span,
            )
            .with_label("not in [0, 1]")
            .with_help(if what == "`level`" {
                "a task's own level runs from 0 (full strength) to 1 (off)"
            } else {
                "a priority entry runs from 0 (no priority) to 1 (strict priority)"
            }),
        );
        false
    }

    fn frame(&mut self, kind: TaskKind, frame: Option<&ast::Ident>, at: Span) -> Option<usize> {
        let frames: Vec<&str> = self.robot.frames.iter().map(String::as_str).collect();
        if kind == TaskKind::JointPosition {
            if let Some(f) = frame {
                self.push(not_fit(
                    "a `joint.position` task has no frame".to_string(),
                    f.span,
                    "delete the `frame` line, or use a Cartesian task type",
                ));
            }
            return None;
        }
        match frame {
            None if frames.is_empty() && self.robot_known => {
                self.push(
                    Diagnostic::error(
                        "task::ir::no_frame",
                        format!(
                            "a `{}` task acts on a frame, but the robot `{}` declares none",
                            kind.as_str(),
                            self.robot.name
                        ),
                        at,
                    )
                    .with_label("no frame to act on")
                    .with_help("add `frame ee: LINK` to the robot's body"),
                );
                None
            }
            None => Some(frames.iter().position(|f| *f == "ee").unwrap_or(0)),
            Some(f) => {
                let i = frames.iter().position(|x| *x == f.name);
                if i.is_none() && self.robot_known {
                    self.push(names::unknown("frame", f, &frames));
                }
                i.or((!self.robot_known).then_some(0))
            }
        }
    }

    fn axes(&mut self, kind: TaskKind, blocks: Option<&[ast::AxesBlock]>) -> ir::Axes {
        let Some(blocks) = blocks else {
            return match kind {
                TaskKind::JointPosition => ir::Axes::Joints((0..self.robot.dof()).collect()),
                TaskKind::CartesianOrientation => ir::Axes::Cartesian {
                    linear: AxisBlock::NONE,
                    angular: AxisBlock::WORLD_ALL,
                },
                TaskKind::CartesianPose => ir::Axes::Cartesian {
                    linear: AxisBlock::WORLD_ALL,
                    angular: AxisBlock::WORLD_ALL,
                },
                _ => ir::Axes::Cartesian {
                    linear: AxisBlock::WORLD_ALL,
                    angular: AxisBlock::NONE,
                },
            };
        };
        if kind == TaskKind::JointPosition {
            let mut joints: Vec<usize> = Vec::new();
            let names: Vec<&str> = self.robot.joints.iter().map(String::as_str).collect();
            for b in blocks {
                let picked: Vec<(usize, Span)> = match &b.kind {
                    AxesKind::Cartesian { .. } => {
                        self.push(not_fit(
                            "a `joint.position` task selects joints, not Cartesian axes"
                                .to_string(),
                            b.span,
                            "write `joints.all` or `joints[name, …]`",
                        ));
                        continue;
                    }
                    AxesKind::AllJoints => (0..names.len()).map(|i| (i, b.span)).collect(),
                    AxesKind::Joints(ids) => ids
                        .iter()
                        .filter_map(|id| match names.iter().position(|n| *n == id.name) {
                            Some(i) => Some((i, id.span)),
                            None => {
                                if self.robot_known {
                                    self.push(names::unknown("joint", id, &names));
                                }
                                None
                            }
                        })
                        .collect(),
                };
                for (i, span) in picked {
                    if joints.contains(&i) {
                        self.push(not_fit(
                            format!("the joint `{}` is selected twice", names[i]),
                            span,
                            "select each joint once",
                        ));
                    } else {
                        joints.push(i);
                    }
                }
            }
            return ir::Axes::Joints(joints);
        }
        let mut lin = AxisBlock::NONE;
        let mut ang = AxisBlock::NONE;
        let mut lin_set = false;
        let mut ang_set = false;
        for b in blocks {
            let (frame, comps) = match &b.kind {
                AxesKind::Cartesian { frame, components } => (*frame, components),
                _ => {
                    self.push(not_fit(
                        format!(
                            "a `{}` task selects Cartesian axes, not joints",
                            kind.as_str()
                        ),
                        b.span,
                        "write axes such as `world.xyz` or `frame.rz`",
                    ));
                    continue;
                }
            };
            let expressed = match frame {
                AxisFrame::World => Expressed::World,
                AxisFrame::Task => Expressed::Frame,
            };
            for c in comps {
                let (angular, i) = match c {
                    Axis::X => (false, 0),
                    Axis::Y => (false, 1),
                    Axis::Z => (false, 2),
                    Axis::Rx => (true, 0),
                    Axis::Ry => (true, 1),
                    Axis::Rz => (true, 2),
                };
                if angular && kind == TaskKind::CartesianPosition {
                    self.push(not_fit(
                        "`cartesian.position` has no rotation axes".to_string(),
                        b.span,
                        "select among x, y, z, or use `cartesian.pose`",
                    ));
                    continue;
                }
                if !angular && kind == TaskKind::CartesianOrientation {
                    self.push(not_fit(
                        "`cartesian.orientation` has no translation axes".to_string(),
                        b.span,
                        "select among rx, ry, rz, or use `cartesian.pose`",
                    ));
                    continue;
                }
                let (block, set) = if angular {
                    (&mut ang, &mut ang_set)
                } else {
                    (&mut lin, &mut lin_set)
                };
                if block.select[i] {
                    self.push(not_fit(
                        "an axis is selected twice".to_string(),
                        b.span,
                        "select each component once",
                    ));
                    continue;
                }
                if *set && block.expressed != expressed {
                    self.push(not_fit(
                        "one block's axes are expressed in both `world` and `frame`".to_string(),
                        b.span,
                        "express the x y z (or rx ry rz) axes of a task in one frame",
                    ));
                    continue;
                }
                block.expressed = expressed;
                block.select[i] = true;
                *set = true;
            }
        }
        ir::Axes::Cartesian {
            linear: lin,
            angular: ang,
        }
    }

    fn bound(
        &mut self,
        kind: TaskKind,
        order: usize,
        len: usize,
        b: &ast::Bound,
    ) -> Option<ir::Bound> {
        let what = [
            "a position bound",
            "a velocity bound",
            "an acceleration bound",
        ][order.min(2)];
        let slot = Slot {
            what,
            dims: value_dims(kind, order),
            required: false,
        };
        let lo = self.quantity(&b.low, &slot);
        let hi = self.quantity(&b.high, &slot);
        let lo = self.fit(lo?, len, qspan(&b.low), what);
        let hi = self.fit(hi?, len, qspan(&b.high), what);
        let (lower, upper) = (lo?, hi?);
        let span = Span::new(qspan(&b.low).file, qspan(&b.low).start, qspan(&b.high).end);
        for (i, (l, h)) in lower.iter().zip(&upper).enumerate() {
            if l > h {
                self.push(
                    Diagnostic::error(
                        "task::ir::bound_inverted",
                        format!("the lower bound {l} is above the upper bound {h} on axis {i}"),
                        span,
                    )
                    .with_label("lower > upper")
                    .with_help("write the range as LOW .. HIGH"),
                );
                return None;
            }
        }
        Some(ir::Bound { lower, upper, span })
    }
}

/// The components of one block: 3 for Cartesian, the selected joints for joint tasks.
pub(crate) fn block_len(axes: &ir::Axes) -> usize {
    match axes {
        ir::Axes::Cartesian { .. } => 3,
        ir::Axes::Joints(j) => j.len(),
    }
}

/// Which gain name is at which index of [`ir::Gains`]-ordered triples.
pub(crate) fn gain_index(g: GainName) -> usize {
    match g {
        GainName::M => 0,
        GainName::D => 1,
        GainName::K => 2,
    }
}
