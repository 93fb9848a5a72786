//! The standard-library modules: `use` items, the robots and task templates they import.
//!
//! A module is a `.task` text of `taskc-stdlib` ([`taskc_stdlib::module`]), parsed once (with
//! a file id of its own, [`MODULE_FILE`] and up) and shared. Its `robot` items are robots a
//! program may select; its `task` items are templates, which become tasks of a program only
//! as the base of one of its own tasks (`task rest: posture_damping`).
//!
//! `use std::tasks` imports every item of the module, `use std::tasks::hold_pose` only that
//! one. No diagnostic points into a module: those caused by a module are re-pointed at the
//! `use` (or, for a template's properties, at the task built on it). The modules check clean
//! (a test), so this is a safety net.

use std::sync::LazyLock;

use super::names;
use super::robot;
use crate::ast::{self, Item};
use crate::{Diagnostic, RobotProfile, Span};

/// The file id of the first standard-library module; the others follow. Callers' files must
/// use smaller ids.
pub(crate) const MODULE_FILE: u32 = u32::MAX - 255;

/// Whether `file` is a standard-library module's id.
pub(crate) fn is_module_file(file: u32) -> bool {
    file >= MODULE_FILE
}

/// A parsed module.
pub(crate) struct Module {
    /// Its path, `std::tasks`.
    pub path: &'static str,
    /// Its items.
    pub file: ast::File,
}

/// Every module of the standard library, parsed.
static MODULES: LazyLock<Vec<Module>> = LazyLock::new(|| {
    taskc_stdlib::MODULES
        .iter()
        .zip(MODULE_FILE..)
        .map(|(path, id)| {
            let text = taskc_stdlib::module(path).unwrap_or_default();
            let (file, _) = crate::parse(id, text);
            Module {
                path,
                file: file.unwrap_or(ast::File {
                    items: Vec::new(),
                    comments: Vec::new(),
                    dropped: Vec::new(),
                }),
            }
        })
        .collect()
});

/// The parsed module at `path`.
pub(crate) fn module(path: &str) -> Option<&'static Module> {
    MODULES.iter().find(|m| m.path == path)
}

/// A task template a program may build on.
#[derive(Clone, Copy)]
pub(crate) struct Template {
    /// The module it comes from.
    pub module: &'static str,
    /// Its declaration (spans in the module's file).
    pub decl: &'static ast::TaskDecl,
}

/// The module that declares a template named `name`, imported or not.
pub(crate) fn template_home(name: &str) -> Option<&'static str> {
    MODULES.iter().find_map(|m| {
        m.file
            .items
            .iter()
            .any(|i| matches!(i, Item::Task(t) if t.name.name == name))
            .then_some(m.path)
    })
}

/// The names of every template of every module.
pub(crate) fn template_names() -> Vec<&'static str> {
    MODULES
        .iter()
        .flat_map(|m| &m.file.items)
        .filter_map(|i| match i {
            Item::Task(t) => Some(t.name.name.as_str()),
            _ => None,
        })
        .collect()
}

/// A robot the program selects, and where.
pub(crate) struct Selected {
    /// The profile.
    pub profile: RobotProfile,
    /// The `use` path or the `robot` item's name.
    pub span: Span,
    /// The module it comes from, if any.
    pub module: Option<&'static str>,
    /// Whether its joints or frames may be incomplete: a `robot` item whose `joints` or
    /// `frame` did not parse (names of joints and frames are then not reported).
    pub partial: bool,
    /// Per frame of the profile: its `frame` property in the user's `robot` item, or `span`
    /// for a module's robot (nothing may point into a module's text).
    pub frame_spans: Vec<Span>,
}

/// What a file's `use` and `robot` items give: its robots in source order and the imported
/// templates.
#[derive(Default)]
pub(crate) struct Imports {
    /// Every robot selected, in source order (one is right).
    pub robots: Vec<Selected>,
    /// The templates, each name once.
    pub templates: Vec<Template>,
}

/// Resolves the `use` and `robot` items of `file`.
pub(crate) fn resolve(file: &ast::File, diags: &mut Vec<Diagnostic>) -> Imports {
    let mut imports = Imports::default();
    for item in &file.items {
        match item {
            Item::Use(u) => use_item(u, &mut imports, diags),
            Item::Robot(r) => {
                let profile = robot::lower(r, false, diags);
                let broken = |key| ast::any_may_be(&r.broken, key, &ast::ROBOT_KEYWORDS);
                let frame_spans = robot::frame_spans(r, &profile);
                imports.robots.push(Selected {
                    profile,
                    span: r.name.span,
                    module: None,
                    partial: broken("joints") || broken("frame"),
                    frame_spans,
                });
            }
            _ => {}
        }
    }
    imports
}

fn use_item(u: &ast::Use, imports: &mut Imports, diags: &mut Vec<Diagnostic>) {
    let path = u.path_text();
    let span = u.path_span();
    if let Some(m) = module(&path) {
        for item in &m.file.items {
            import(m, item, span, imports, diags);
        }
        return;
    }
    let (prefix, last) = match path.rsplit_once("::") {
        Some((p, l)) => (p, l),
        None => ("", path.as_str()),
    };
    if let Some(m) = module(prefix) {
        let item = m.file.items.iter().find(|i| item_name(i) == Some(last));
        match item {
            Some(item) => import(m, item, span, imports, diags),
            None => {
                let candidates: Vec<&str> = m.file.items.iter().filter_map(item_name).collect();
                let help = match names::suggest(last, &candidates) {
                    Some(s) => format!("did you mean `{prefix}::{s}`?"),
                    None => format!("`{prefix}` has {}", candidates.join(", ")),
                };
                let at = u.path.last().map_or(span, |i| i.span);
                diags.push(
                    Diagnostic::error(
                        "task::ir::unknown_import",
                        format!("`{prefix}` has no item `{last}`"),
                        at,
                    )
                    .with_label("not in the module")
                    .with_help(help),
                );
            }
        }
        return;
    }
    let modules = taskc_stdlib::MODULES;
    let help = match names::suggest(&path, modules) {
        Some(s) => format!("did you mean `{s}`?"),
        None => match names::suggest(prefix, modules) {
            Some(s) => format!("did you mean `{s}::{last}`?"),
            None => format!("the standard library has {}", modules.join(", ")),
        },
    };
    diags.push(
        Diagnostic::error(
            "task::ir::unknown_module",
            format!("no module `{path}` in the standard library"),
            span,
        )
        .with_label("not a module")
        .with_help(help),
    );
}

fn item_name(item: &Item) -> Option<&str> {
    match item {
        Item::Task(t) => Some(&t.name.name),
        Item::Robot(r) => Some(&r.name.name),
        _ => None,
    }
}

/// Imports one item of module `m`, selected by the `use` path at `span`.
fn import(
    m: &'static Module,
    item: &'static Item,
    span: Span,
    imports: &mut Imports,
    diags: &mut Vec<Diagnostic>,
) {
    match item {
        Item::Task(t)
            if !imports
                .templates
                .iter()
                .any(|x| x.decl.name.name == t.name.name) =>
        {
            imports.templates.push(Template {
                module: m.path,
                decl: t,
            });
        }
        Item::Robot(r) => {
            let same = |s: &Selected| s.module == Some(m.path) && s.profile.name == r.name.name;
            if imports.robots.iter().any(same) {
                return;
            }
            let mut found = Vec::new();
            let profile = robot::lower(r, true, &mut found);
            diags.extend(found.into_iter().map(|d| repoint(d, span, m.path)));
            let frame_spans = vec![span; profile.frames.len()];
            imports.robots.push(Selected {
                profile,
                span,
                module: Some(m.path),
                partial: false,
                frame_spans,
            });
        }
        _ => {}
    }
}

/// `d`, pointed at `span` of the user's file if it points into a module.
pub(crate) fn repoint(mut d: Diagnostic, span: Span, what: &str) -> Diagnostic {
    if is_module_file(d.span.file) {
        d.span = span;
        d.label = format!("{} (in {what})", d.label);
    }
    d
}
