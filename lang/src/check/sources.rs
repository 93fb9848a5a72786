//! A task's reference source.

use super::Checker;
use super::names;
use super::ranges::{MAX_HORIZON, num};
use super::tasks::value_dims;
use super::units::{Dim, Slot, qspan};
use crate::ast::{self, Block, ExprKind, FnBody, SourceKind};
use crate::ir::{self, DmpPart, TaskKind};
use crate::{Diagnostic, Span};

impl Checker<'_> {
    /// The task's source; the default is `init` for motion tasks and `zero` for force tasks.
    pub(crate) fn source(
        &mut self,
        kind: TaskKind,
        axes: &ir::Axes,
        src: Option<&ast::Source>,
    ) -> ir::Source {
        let Some(src) = src else {
            return match kind {
                TaskKind::ForceIndirect | TaskKind::ForceMeasured => ir::Source::Zero,
                _ => ir::Source::Init,
            };
        };
        if let SourceKind::Blocks(blocks) = &src.kind {
            let ir::Axes::Cartesian { linear, angular } = axes else {
                return self.not_fit(kind, src.span);
            };
            if kind != TaskKind::CartesianPose {
                return self.not_fit(kind, src.span);
            }
            let mut pos: Option<ir::Source> = None;
            let mut ori: Option<ir::Source> = None;
            for b in blocks {
                let (slot, dims, len, name) = match b.block {
                    Block::Position => (
                        &mut pos,
                        value_dims(TaskKind::CartesianPosition, 0),
                        linear.count(),
                        "position",
                    ),
                    Block::Orientation => (
                        &mut ori,
                        value_dims(TaskKind::CartesianOrientation, 0),
                        angular.count(),
                        "orientation",
                    ),
                };
                let lowered = self.simple(&b.source, dims, len);
                if b.block == Block::Orientation {
                    self.object_needs_position(&lowered, "the orientation block", b.source.span);
                }
                if slot.replace(lowered).is_some() {
                    self.duplicate(name, b.block_span);
                }
            }
            return ir::Source::Blocks {
                position: Box::new(pos.unwrap_or(ir::Source::Init)),
                orientation: Box::new(ori.unwrap_or(ir::Source::Init)),
            };
        }
        let dims: &[Dim] = if kind == TaskKind::CartesianPose {
            &[]
        } else {
            value_dims(kind, 0)
        };
        let lowered = self.simple(src, dims, axes.dim());
        if matches!(lowered, ir::Source::FtSensor(_))
            && !matches!(
                kind,
                TaskKind::CartesianPose
                    | TaskKind::CartesianPosition
                    | TaskKind::CartesianOrientation
            )
        {
            self.push(
                Diagnostic::error(
                    "task::ir::source_does_not_fit",
                    format!(
                        "`ft_sensor` moves a Cartesian frame, which a `{}` task does not have",
                        kind.as_str()
                    ),
                    src.span,
                )
                .with_label("admittance from the wrist F/T sensor")
                .with_help(
                    "put `ft_sensor` on a `cartesian.pose`, `cartesian.position` (its force) or `cartesian.orientation` (its torque) task",
                ),
            );
        }
        if !matches!(kind, TaskKind::CartesianPosition | TaskKind::CartesianPose) {
            self.object_needs_position(&lowered, &format!("a `{}` task", kind.as_str()), src.span);
        }
        lowered
    }

    /// `object(…)` is a position goal: an error where what it feeds (`what`) has no position.
    fn object_needs_position(&mut self, source: &ir::Source, what: &str, span: Span) {
        if let ir::Source::Object { name, .. } = source {
            self.push(
                Diagnostic::error(
                    "task::ir::source_does_not_fit",
                    format!("`object({name})` gives a position, which {what} does not have"),
                    span,
                )
                .with_label("a position goal")
                .with_help(
                    "put `object(…)` on a `cartesian.position` task or the position of a `cartesian.pose`",
                ),
            );
        }
    }

    fn not_fit(&mut self, kind: TaskKind, span: Span) -> ir::Source {
        self.push(
            Diagnostic::error(
                "task::ir::source_does_not_fit",
                format!(
                    "a `{}` task has no position and orientation blocks",
                    kind.as_str()
                ),
                span,
            )
            .with_label("per-block source")
            .with_help("per-block sources belong to `cartesian.pose` tasks; give one source"),
        );
        ir::Source::Init
    }

    /// A source other than per-block: values of `dims`, `len` of them.
    fn simple(&mut self, src: &ast::Source, dims: &[Dim], len: usize) -> ir::Source {
        match &src.kind {
            SourceKind::Zero => ir::Source::Zero,
            SourceKind::Init => ir::Source::Init,
            SourceKind::FtSensor(args) => ir::Source::FtSensor(self.ft_sensor(args)),
            SourceKind::Constant(q) => {
                let slot = Slot {
                    what: "the constant source",
                    dims,
                    required: false,
                };
                let v = self
                    .quantity(q, &slot)
                    .and_then(|v| self.fit(v, len, qspan(q), "the constant source"));
                ir::Source::Constant(v.unwrap_or_default())
            }
            SourceKind::Dmp(r) => {
                let (dmp, part) = self.dmp_ref(r);
                ir::Source::Dmp {
                    dmp,
                    part,
                    goal: self.goal(r),
                    span: src.span,
                }
            }
            SourceKind::DmpMpc { dmp, args } => {
                let dmp_ast = dmp;
                let (dmp, part) = self.dmp_ref(dmp);
                let mut horizon = 10;
                let mut step_s = 0.05;
                let mut horizon_span = None;
                let mut step_span = None;
                let mut seen: Vec<&str> = Vec::new();
                for a in args {
                    if seen.contains(&a.key.name.as_str()) {
                        self.duplicate(&a.key.name, a.key.span);
                        continue;
                    }
                    seen.push(&a.key.name);
                    match a.key.name.as_str() {
                        "horizon" => {
                            let slot = Slot {
                                what: "`horizon`",
                                dims: &[],
                                required: false,
                            };
                            if let Some(h) = self.scalar(&a.value, &slot) {
                                let ok = (1.0..=MAX_HORIZON).contains(&h) && h.fract() == 0.0;
                                let range =
                                    format!("a whole number of steps from 1 to {MAX_HORIZON}");
                                if self.in_range(ok, "`horizon`", &num(h), &range, qspan(&a.value))
                                {
                                    horizon = h as usize;
                                    horizon_span = Some(qspan(&a.value));
                                }
                            }
                        }
                        "step" => {
                            let slot = Slot {
                                what: "`step`",
                                dims: &[Dim::Time],
                                required: true,
                            };
                            if let Some(s) = self.scalar(&a.value, &slot)
                                && self.time(s, "`step`", &a.value)
                            {
                                step_s = s;
                                step_span = Some(qspan(&a.value));
                            }
                        }
                        _ => self.push(names::unknown(
                            "argument",
                            &a.key,
                            &super::vocab::DMP_MPC_ARGS,
                        )),
                    }
                }
                self.mpc_plan_size(horizon, step_s, horizon_span, step_span, src.span);
                ir::Source::DmpMpc {
                    dmp,
                    part,
                    horizon,
                    step_s,
                    goal: self.goal(dmp_ast),
                    span: src.span,
                }
            }
            SourceKind::Object { name, args } => ir::Source::Object {
                name: name.name.clone(),
                offset: self.offset(args),
                span: src.span,
            },
            SourceKind::Function(f) => self.function(f, dims, len),
            SourceKind::Blocks(_) => {
                self.push(
                    Diagnostic::error(
                        "task::ir::source_does_not_fit",
                        "per-block sources do not nest",
                        src.span,
                    )
                    .with_label("nested")
                    .with_help("give this block a single source"),
                );
                ir::Source::Init
            }
        }
    }

    /// The `offset` argument of an object (`object(cube_A, offset: [0, 0, 0.1] m)`), in m.
    fn offset(&mut self, args: &[ast::Arg]) -> [f64; 3] {
        let mut offset = [0.0; 3];
        let mut seen = false;
        for a in args {
            if a.key.name != "offset" {
                self.push(names::unknown(
                    "argument",
                    &a.key,
                    &super::vocab::OBJECT_ARGS,
                ));
                continue;
            }
            if std::mem::replace(&mut seen, true) {
                self.duplicate("offset", a.key.span);
                continue;
            }
            let slot = Slot {
                what: "`offset`",
                dims: &[Dim::Length],
                required: false,
            };
            let v = self
                .quantity(&a.value, &slot)
                .and_then(|v| self.fit(v, 3, qspan(&a.value), "`offset`"));
            if let Some([x, y, z]) = v.as_deref() {
                offset = [*x, *y, *z];
            }
        }
        offset
    }

    /// The new goal of a DMP source (`goal: object(…)`), at most one; it moves a position, so
    /// the source must use one (`dmp(grasp)` of a pose or `dmp(grasp.position)`).
    fn goal(&mut self, r: &ast::DmpRef) -> Option<ir::ObjectGoal> {
        if let Some(second) = r.goals.get(1) {
            self.duplicate("goal", second.span);
        }
        let g = r.goals.first()?;
        if r.part.as_ref().is_some_and(|p| p.name == "orientation") {
            self.push(
                Diagnostic::error(
                    "task::ir::source_does_not_fit",
                    "a `goal` moves a DMP's position, but this source uses its orientation",
                    g.span,
                )
                .with_label("no position to move")
                .with_help("put the goal on the position's source, e.g. `dmp(grasp.position, goal: object(cube_A))`"),
            );
            return None;
        }
        Some(ir::ObjectGoal {
            name: g.name.name.clone(),
            offset: self.offset(&g.args),
            span: g.span,
        })
    }

    fn dmp_ref(&mut self, r: &ast::DmpRef) -> (usize, DmpPart) {
        let names: Vec<&str> = self.dmps.iter().map(|d| d.name.as_str()).collect();
        let dmp = match names.iter().position(|n| *n == r.name.name) {
            Some(i) => i,
            None if self.may_be_declared(&r.name.name) => 0,
            None => {
                let d = names::unknown("DMP", &r.name, &names);
                self.push(d);
                0
            }
        };
        let part = match r.part.as_ref().map(|p| (p, p.name.as_str())) {
            None => DmpPart::All,
            Some((_, "position")) => DmpPart::Position,
            Some((_, "orientation")) => DmpPart::Orientation,
            Some((p, _)) => {
                self.push(names::unknown("DMP part", p, &["position", "orientation"]));
                DmpPart::All
            }
        };
        (dmp, part)
    }

    fn function(&mut self, f: &ast::FnSource, dims: &[Dim], len: usize) -> ir::Source {
        let one = ast::Quantity {
            value: ast::QuantityValue::Scalar(ast::Number {
                value: 1.0,
                span: f.span,
            }),
            unit: f.unit.clone(),
            span: f.unit.as_ref().map_or(f.span, |u| u.span),
        };
        let slot = Slot {
            what: "the function source",
            dims,
            required: false,
        };
        let si_scale = self
            .quantity(&one, &slot)
            .and_then(|v| v.first().copied())
            .unwrap_or(1.0);
        let param = &f.param.name;
        let body = match &f.body {
            FnBody::Scalar(e) => ir::FnBody::Scalar(self.lower_expr(e, param)),
            FnBody::Vector(v) => {
                if v.len() != len && v.len() != 1 {
                    self.fit(vec![0.0; v.len()], len, f.span, "the function source");
                }
                ir::FnBody::Vector(v.iter().map(|e| self.lower_expr(e, param)).collect())
            }
        };
        ir::Source::Function {
            param: param.clone(),
            body,
            si_scale,
        }
    }

    /// Lowers an expression, resolving its names and functions; an unknown one is reported
    /// and lowered to NaN (the program is then not returned).
    fn lower_expr(&mut self, e: &ast::Expr, param: &str) -> ir::Expr {
        let lower = |this: &mut Self, x: &ast::Expr| Box::new(this.lower_expr(x, param));
        match &e.kind {
            ExprKind::Number(v) => ir::Expr::Number(*v),
            ExprKind::Name(n) if n == param => ir::Expr::Param,
            ExprKind::Name(n) => match ir::Constant::from_name(n) {
                Some(c) => ir::Expr::Const(c),
                None => {
                    let mut known = vec![param];
                    known.extend(ir::Constant::ALL.map(ir::Constant::name));
                    let id = ast::Ident {
                        name: n.clone(),
                        span: e.span,
                    };
                    self.push(names::unknown("name", &id, &known));
                    ir::Expr::Number(f64::NAN)
                }
            },
            ExprKind::Neg(x) => ir::Expr::Neg(lower(self, x)),
            ExprKind::Binary { op, lhs, rhs } => ir::Expr::Binary {
                op: *op,
                lhs: lower(self, lhs),
                rhs: lower(self, rhs),
            },
            ExprKind::Call { func, arg } => {
                let arg = lower(self, arg);
                match ir::Func::from_name(&func.name) {
                    Some(func) => ir::Expr::Call { func, arg },
                    None => {
                        // The parser reports it (`task::syntax::unknown_function`); an AST
                        // built without the parser gets the same error here.
                        let known: Vec<&str> =
                            crate::expr::FUNCTIONS.iter().map(|f| f.name).collect();
                        self.push(names::unknown("function", func, &known));
                        ir::Expr::Number(f64::NAN)
                    }
                }
            }
        }
    }
}
