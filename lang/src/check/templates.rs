//! A task's base: a built-in type, or a template imported from the standard library.
//!
//! A task built on a template (`task rest: posture_damping { gains D 40 }`) takes the
//! template's type and properties; each property it writes replaces the template's property
//! of the same key ([`prop_key`]). Diagnostics caused by a template's property are re-pointed
//! at the task's header (`task rest: posture_damping`), and so are the spans the IR keeps.

use super::Checker;
use super::modules::{self, Template};
use super::names;
use crate::ast::{self, GainBlock, PropKind, TaskBase};
use crate::{Diagnostic, ir};

/// A task's type and its properties, once its base is resolved.
pub(crate) struct Resolved<'f> {
    /// The task type.
    pub(super) kind: ast::TaskKind,
    /// The template's properties the task does not replace, then the task's own.
    pub(super) props: Vec<&'f ast::Prop>,
    /// The template it is built on, if any.
    template: Option<Template>,
}

/// The value of a task's first `level` property.
pub(crate) fn level_of(r: &Resolved<'_>) -> Option<f64> {
    r.props.iter().find_map(|p| match &p.kind {
        PropKind::Level(n) => Some(n.value),
        _ => None,
    })
}

/// What a property sets: a property replaces a template's property with the same key.
/// `gains`, `gains.linear` and `gains.angular` are three keys, and so is each bound kind.
pub(crate) fn prop_key(kind: &PropKind) -> (&'static str, usize) {
    match kind {
        PropKind::Gains(g) => (
            "gains",
            match g.block {
                None => 0,
                Some(GainBlock::Linear) => 1,
                Some(GainBlock::Angular) => 2,
            },
        ),
        PropKind::Bound(b) => ("bound", b.kind as usize),
        other => (other.keyword(), 0),
    }
}

impl Checker<'_> {
    /// Resolves a task's base; `None` (reported) when it names no type or imported template.
    pub(crate) fn resolve<'f>(&mut self, t: &'f ast::TaskDecl) -> Option<Resolved<'f>> {
        let id = match &t.base {
            TaskBase::Type(kind) => {
                return Some(Resolved {
                    kind: *kind,
                    props: t.props.iter().collect(),
                    template: None,
                });
            }
            TaskBase::Template(id) => id,
        };
        if let Some(template) = self.templates.iter().find(|x| x.decl.name.name == id.name) {
            let TaskBase::Type(kind) = template.decl.base else {
                // The standard library's templates have built-in types (a test checks it).
                self.push(not_a_template(id, template.module));
                return None;
            };
            let own: Vec<(&str, usize)> = t.props.iter().map(|p| prop_key(&p.kind)).collect();
            // A property the task wrote but that did not parse replaces the template's too.
            let broken = |key: &str| ast::any_may_be(&t.broken, key, &ast::TASK_KEYWORDS);
            let mut props: Vec<&'f ast::Prop> = template
                .decl
                .props
                .iter()
                .filter(|p| !own.contains(&prop_key(&p.kind)) && !broken(prop_key(&p.kind).0))
                .collect();
            props.extend(&t.props);
            return Some(Resolved {
                kind,
                props,
                template: Some(*template),
            });
        }
        // An imported template is known only when no `use` was left out by the parser.
        if !id.name.contains('.') && self.may_be_lost("use") {
            return None;
        }
        if let Some(module) = modules::template_home(&id.name) {
            self.push(
                Diagnostic::error(
                    "task::ir::template_not_imported",
                    format!("the template `{}` of `{module}` is not imported", id.name),
                    id.span,
                )
                .with_label("not imported")
                .with_help(format!(
                    "add `use {module}` (or `use {module}::{}`) at the top",
                    id.name
                )),
            );
            return None;
        }
        let mut candidates: Vec<&str> = ast::TaskKind::ALL.iter().map(|k| k.as_str()).collect();
        candidates.extend(self.templates.iter().map(|x| x.decl.name.name.as_str()));
        let elsewhere = modules::template_names();
        let help = match (
            names::suggest(&id.name, &candidates),
            names::suggest(&id.name, &elsewhere),
        ) {
            (Some(s), _) => format!("did you mean `{s}`?"),
            (None, Some(s)) => {
                let module = modules::template_home(s).unwrap_or("std::tasks");
                format!("did you mean `{s}`? (add `use {module}` at the top)")
            }
            (None, None) => format!(
                "write a task type ({}) or a template imported with `use std::tasks`",
                ast::TaskKind::ALL.map(|k| k.as_str()).join(", ")
            ),
        };
        self.push(
            Diagnostic::error(
                "task::ir::unknown_task_type",
                format!("no task type or template `{}`", id.name),
                id.span,
            )
            .with_label("not a task type or an imported template")
            .with_help(help),
        );
        None
    }

    /// Lowers one task, resolved to `r`; `None` when it has an error.
    pub(crate) fn task(&mut self, t: &ast::TaskDecl, r: &Resolved<'_>) -> Option<ir::Task> {
        let first = self.diags.len();
        let task = self.lower(t, r);
        if let Some(template) = r.template {
            // A template's property may be what a diagnostic points at: point at the task.
            let what = format!(
                "the template `{}` of {}",
                template.decl.name.name, template.module
            );
            let header = t.header_span();
            for d in self.diags.iter_mut().skip(first) {
                *d = modules::repoint(d.clone(), header, &what);
            }
            return task.map(|mut task| {
                let bounds = &mut task.bounds;
                for b in [
                    &mut bounds.position,
                    &mut bounds.velocity,
                    &mut bounds.acceleration,
                ]
                .into_iter()
                .flatten()
                {
                    if modules::is_module_file(b.span.file) {
                        b.span = header;
                    }
                }
                task
            });
        }
        task
    }
}

/// `task::ir::unknown_task_type` for a template that is itself built on a template.
fn not_a_template(id: &ast::Ident, module: &str) -> Diagnostic {
    Diagnostic::error(
        "task::ir::unknown_task_type",
        format!(
            "`{}` of {module} is not a template with a task type",
            id.name
        ),
        id.span,
    )
    .with_label("not usable as a base")
    .with_help("build on a task type or on a template that has one")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{RobotProfile, Span};

    /// The first task of `text`, parsed as file `file` and kept for the test's duration.
    fn task_of(file: u32, text: &str) -> &'static ast::TaskDecl {
        let (parsed, diags) = crate::parse(file, text);
        assert!(diags.is_empty(), "{diags:?}");
        let parsed: &'static ast::File = Box::leak(Box::new(parsed.expect("a file")));
        match parsed.items.first() {
            Some(ast::Item::Task(t)) => t,
            other => panic!("not a task: {other:?}"),
        }
    }

    /// A checker of TIAGo at 500 Hz with `templates`.
    fn checker<'a>(robot: &'a RobotProfile, templates: &'a [Template]) -> Checker<'a> {
        Checker {
            robot,
            robot_known: true,
            templates,
            dmps: Vec::new(),
            task_names: Vec::new(),
            task_index: std::collections::HashMap::new(),
            rate_hz: Some(500.0),
            dropped: &[],
            diags: Vec::new(),
        }
    }

    #[test]
    fn what_a_template_causes_points_at_the_task_built_on_it() {
        let bad = task_of(
            modules::MODULE_FILE,
            "task bad: cartesian.position { source [1, 2] m  bound velocity -1 m/s .. 1 m/s }",
        );
        let good = task_of(
            modules::MODULE_FILE + 1,
            "task good: cartesian.position { bound velocity -1 m/s .. 1 m/s }",
        );
        let templates = [
            Template {
                module: "std::test",
                decl: bad,
            },
            Template {
                module: "std::test",
                decl: good,
            },
        ];
        let robot = RobotProfile::tiago();
        let mut c = checker(&robot, &templates);
        let mine = task_of(0, "task mine: bad");
        let r = c.resolve(mine).expect("resolved");
        assert!(c.task(mine, &r).is_none());
        assert_eq!(c.diags.len(), 1, "{:?}", c.diags);
        let d = &c.diags[0];
        assert_eq!(d.code, "task::ir::dimension_mismatch");
        assert_eq!(d.span, Span::new(0, 0, 14), "the header `task mine: bad`");
        assert!(
            d.label.contains("the template `bad` of std::test"),
            "{}",
            d.label
        );

        let yours = task_of(0, "task yours: good { gains D 1 }");
        let r = c.resolve(yours).expect("resolved");
        let task = c.task(yours, &r).expect("lowered");
        let bound = task.bounds.velocity.expect("the template's bound");
        assert_eq!(
            bound.span,
            Span::new(0, 0, 16),
            "the header `task yours: good`"
        );
        assert_eq!(task.gains.d, vec![1.0; 3]);
    }

    #[test]
    fn a_tasks_spring_replaces_its_templates_and_keeps_the_rest() {
        let press = task_of(
            modules::MODULE_FILE,
            "task press: force.indirect { axes world.z  spring 2000 N/m, 50 Nm/rad  gains D 80 }",
        );
        let templates = [Template {
            module: "std::test",
            decl: press,
        }];
        let robot = RobotProfile::tiago();
        let mut c = checker(&robot, &templates);
        let inherits = task_of(0, "task a: press");
        let r = c.resolve(inherits).expect("resolved");
        let task = c.task(inherits, &r).expect("lowered");
        let k = task.stiffness.expect("a force task's stiffness");
        assert_eq!((k.force, k.torque), (2000.0, 50.0));
        // The task's own `spring` replaces the template's as a whole: its torque rows are
        // the default again.
        let own = task_of(0, "task b: press { spring 300 N/m }");
        let r = c.resolve(own).expect("resolved");
        let task = c.task(own, &r).expect("lowered");
        assert!(c.diags.is_empty(), "{:?}", c.diags);
        let k = task.stiffness.expect("a force task's stiffness");
        assert_eq!((k.force, k.torque), (300.0, ir::Stiffness::SPRING.torque));
        assert_eq!(task.gains.d, vec![80.0]);
    }
}
