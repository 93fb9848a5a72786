//! Checking: AST → typed IR ([`crate::ir`]), accumulating every diagnostic.
//!
//! | file | job |
//! |---|---|
//! | `mod.rs` | the driver: imports, DMPs, task names, the run block |
//! | `units.rs` | the units table and unit checks |
//! | `names.rs` | edit distance, "did you mean" |
//! | `tasks.rs` | one task: frame, axes, gains, bounds, level |
//! | `sources.rs` | a task's reference source |
//! | `priority.rs` | the priority matrix, cycles, DoF warnings |
//!
//! Decisions: a constant or function source gives one value per *selected* axis (a scalar
//! applies to every selected axis); bounds and vector gains give one value per component of
//! their block (3, or one per selected joint). Unitless values are taken as SI, except where a
//! unit is required (durations, rates, `tau`, `step`).

mod gains;
mod names;
mod priority;
mod sources;
mod tasks;
mod units;

use crate::ast::{self, Item, RunSettingKind};
use crate::{Diagnostic, RobotProfile, Span, ir};
use units::{Dim, Slot, qspan};

/// The standard-library modules `use` may import.
const MODULES: &[&str] = &["std::tiago"];

/// The state of one check: the robot, the declarations seen so far and the diagnostics.
pub(crate) struct Checker<'a> {
    robot: &'a RobotProfile,
    dmps: Vec<ir::DmpRef>,
    task_names: Vec<String>,
    diags: Vec<Diagnostic>,
}

impl<'a> Checker<'a> {
    fn push(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    fn duplicate(&mut self, what: &str, span: Span) {
        self.push(
            Diagnostic::error(
                "task::ir::duplicate_property",
                format!("`{what}` is given twice"),
                span,
            )
            .with_label("given again here")
            .with_help(format!("keep one `{what}` and delete the other")),
        );
    }

    /// Broadcasts a scalar to `len` values or checks a vector's length.
    fn fit(&mut self, values: Vec<f64>, len: usize, span: Span, what: &str) -> Option<Vec<f64>> {
        if values.len() == 1 && len != 1 {
            return Some(vec![values[0]; len]);
        }
        if values.len() == len {
            return Some(values);
        }
        self.push(
            Diagnostic::error(
                "task::ir::dimension_mismatch",
                format!("{what} has {} values, but {len} are needed", values.len()),
                span,
            )
            .with_label(format!("{} values", values.len()))
            .with_help(format!("give {len} values, or one value for all of them")),
        );
        None
    }
}

/// Checks a parsed file against `robot` and lowers it to the IR.
pub(crate) fn check(
    file: &ast::File,
    robot: &RobotProfile,
) -> (Option<ir::Program>, Vec<Diagnostic>) {
    let mut c = Checker {
        robot,
        dmps: Vec::new(),
        task_names: Vec::new(),
        diags: Vec::new(),
    };
    let mut decls: Vec<&ast::TaskDecl> = Vec::new();
    let mut run: Option<&ast::RunBlock> = None;
    let mut stmts: Vec<&ast::PriorityStmt> = Vec::new();
    for item in &file.items {
        match item {
            Item::Use(u) => c.use_item(u),
            Item::Dmp(d) => {
                if c.dmps.iter().any(|x| x.name == d.name.name) {
                    c.push(
                        Diagnostic::error(
                            "task::ir::duplicate_dmp",
                            format!("the DMP `{}` is declared twice", d.name.name),
                            d.name.span,
                        )
                        .with_label("declared again here")
                        .with_help("rename one of the DMPs"),
                    );
                } else {
                    c.dmps.push(ir::DmpRef {
                        name: d.name.name.clone(),
                        path: d.path.value.clone(),
                        span: d.path.span,
                    });
                }
            }
            Item::Task(t) => {
                if c.task_names.contains(&t.name.name) {
                    c.push(
                        Diagnostic::error(
                            "task::ir::duplicate_task",
                            format!("the task `{}` is declared twice", t.name.name),
                            t.name.span,
                        )
                        .with_label("declared again here")
                        .with_help("rename one of the tasks: priorities refer to tasks by name"),
                    );
                } else {
                    c.task_names.push(t.name.name.clone());
                    decls.push(t);
                }
            }
            Item::Priority(p) => stmts.push(p),
            Item::Run(r) => {
                if run.is_some() {
                    c.duplicate("run", r.span);
                } else {
                    run = Some(r);
                }
            }
        }
    }
    let tasks: Vec<Option<ir::Task>> = decls.iter().map(|t| c.task(t)).collect();
    let run = c.run(run);
    let dims: Vec<usize> = tasks
        .iter()
        .map(|t| t.as_ref().map_or(0, |t| t.dim))
        .collect();
    let levels: Vec<Option<f64>> = decls.iter().map(|t| tasks::level_of(t)).collect();
    let priority = c.priority(&stmts, &decls, &dims, &levels);
    let failed = c.diags.iter().any(|d| d.is_error());
    let tasks: Option<Vec<ir::Task>> = tasks.into_iter().collect();
    let program = match (failed, tasks, run, priority) {
        (false, Some(tasks), Some(run), Some(priority)) => Some(ir::Program {
            robot: robot.clone(),
            dof: robot.dof(),
            dmps: c.dmps,
            tasks,
            priority,
            run,
        }),
        _ => None,
    };
    // Report in source order, whatever order the checks ran in.
    c.diags.sort_by_key(|d| (d.span.file, d.span.start));
    (program, c.diags)
}

impl Checker<'_> {
    fn use_item(&mut self, u: &ast::Use) {
        let path: Vec<&str> = u.path.iter().map(|i| i.name.as_str()).collect();
        let path = path.join("::");
        if !MODULES.contains(&path.as_str()) {
            let help = match names::suggest(&path, MODULES) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!("the standard library has {}", MODULES.join(", ")),
            };
            let span = match (u.path.first(), u.path.last()) {
                (Some(a), Some(b)) => Span::new(a.span.file, a.span.start, b.span.end),
                _ => u.span,
            };
            self.push(
                Diagnostic::error(
                    "task::ir::unknown_module",
                    format!("no module `{path}` in the standard library"),
                    span,
                )
                .with_label("not a module")
                .with_help(help),
            );
        }
    }

    fn positive(&mut self, v: f64, what: &str, span: Span) -> bool {
        if v > 0.0 && v.is_finite() {
            return true;
        }
        self.push(
            Diagnostic::error(
                "task::ir::out_of_range",
                format!("{what} must be positive"),
                span,
            )
            .with_label("not positive")
            .with_help(format!("give {what} a value greater than zero")),
        );
        false
    }

    fn scalar(&mut self, q: &ast::Quantity, slot: &Slot) -> Option<f64> {
        let v = self.quantity(q, slot)?;
        if let [x] = v.as_slice() {
            return Some(*x);
        }
        self.push(
            Diagnostic::error(
                "task::ir::dimension_mismatch",
                format!("{} is one number, not a vector", slot.what),
                qspan(q),
            )
            .with_label("a vector")
            .with_help("write a single number"),
        );
        None
    }

    fn law(&mut self, law: &ast::Law) -> (ir::Law, Option<f64>) {
        let mut args = Vec::new();
        let mut tau = None;
        for a in &law.args {
            if args.iter().any(|(k, _): &(String, f64)| *k == a.key.name) {
                self.duplicate(&a.key.name, a.key.span);
                continue;
            }
            if a.key.name == "tau" {
                let slot = Slot {
                    what: "`tau`",
                    dims: &[Dim::Time],
                    required: true,
                };
                tau = self
                    .scalar(&a.value, &slot)
                    .filter(|v| self.positive(*v, "`tau`", qspan(&a.value)));
                continue;
            }
            let v = match &a.value.unit {
                Some(u) => units::lookup(&u.text).map_or(1.0, |(_, f)| f),
                None => 1.0,
            };
            if let ast::QuantityValue::Scalar(n) = &a.value.value {
                args.push((a.key.name.clone(), n.value * v));
            } else {
                self.scalar(
                    &a.value,
                    &Slot {
                        what: "a law argument",
                        dims: &[],
                        required: false,
                    },
                );
            }
        }
        (
            ir::Law {
                kind: law.name.name.clone(),
                args,
            },
            tau,
        )
    }

    fn run(&mut self, block: Option<&ast::RunBlock>) -> Option<ir::Run> {
        let mut rate = None;
        let mut duration = None;
        let mut phase: Option<(ir::Law, Option<f64>)> = None;
        let mut law = None;
        let mut seen: Vec<&str> = Vec::new();
        let mut ok = true;
        for s in block.map_or(&[][..], |b| &b.settings[..]) {
            let key = match &s.kind {
                RunSettingKind::Rate(_) => "rate",
                RunSettingKind::Duration(_) => "duration",
                RunSettingKind::Phase(_) => "phase",
                RunSettingKind::DurationLaw(_) => "duration_law",
            };
            if seen.contains(&key) {
                self.duplicate(key, s.keyword_span);
                continue;
            }
            seen.push(key);
            match &s.kind {
                RunSettingKind::Rate(q) => {
                    let slot = Slot {
                        what: "`rate`",
                        dims: &[Dim::PerTime],
                        required: true,
                    };
                    rate = self
                        .scalar(q, &slot)
                        .filter(|v| self.positive(*v, "`rate`", qspan(q)));
                    ok &= rate.is_some();
                }
                RunSettingKind::Duration(q) => {
                    let slot = Slot {
                        what: "`duration`",
                        dims: &[Dim::Time],
                        required: true,
                    };
                    duration = self
                        .scalar(q, &slot)
                        .filter(|v| self.positive(*v, "`duration`", qspan(q)));
                    ok &= duration.is_some();
                }
                RunSettingKind::Phase(l) => phase = Some(self.law(l)),
                RunSettingKind::DurationLaw(l) => law = Some(self.law(l).0),
            }
        }
        let rate_hz = rate.unwrap_or(500.0);
        let phase = match phase {
            Some((l, tau)) => ir::Phase {
                kind: l.kind,
                tau_s: tau.or(duration),
                args: l.args,
            },
            None => ir::Phase {
                kind: "linear".to_string(),
                tau_s: duration,
                args: Vec::new(),
            },
        };
        ok.then(|| ir::Run {
            rate_hz,
            dt_s: 1.0 / rate_hz,
            duration_s: duration,
            phase,
            duration_law: law.unwrap_or(ir::Law {
                kind: "constant".to_string(),
                args: Vec::new(),
            }),
        })
    }
}
