//! Go to definition and find references.
//!
//! - a task or DMP: its declaration in the file; references: every place the file names it;
//! - a DMP's or a model's path: the file, relative to the document's folder;
//! - a template (`task rest: posture_damping`) or a module (`use std::tasks`): the
//!   standard library's text, in the read-only copy [`stdlib::cached_module`] writes;
//! - a frame or a joint: where the robot declares it (the file's own `robot` item, or the copy
//!   of `std::tiago`), and the line of its `<link>` or `<joint>` in the model's URDF (the
//!   file's own model, or the copy of the bundled one) when it can be read.

use std::path::{Path, PathBuf};

use lsp_types::{Location, Position, Range, Uri};
use taskc_lang::Span;

use super::document::Analysis;
use super::index::{Occurrence, SymKind};
use super::position::LineIndex;
use super::stdlib::{self, RobotSource};
use super::uri;

/// The definitions of the name at byte `at`.
pub fn definition(
    doc_uri: &Uri,
    path: &Path,
    text: &str,
    analysis: &Analysis,
    at: usize,
) -> Vec<Location> {
    let Some(o) = analysis.index.name_at(at) else {
        return Vec::new();
    };
    let here = |span: Span| Location::new(doc_uri.clone(), analysis.lines.range(text, span));
    match o.kind {
        SymKind::Task | SymKind::Dmp => analysis
            .index
            .occurrences(o.kind, &o.name)
            .into_iter()
            .filter(|d| d.def)
            .take(1)
            .map(|d| here(d.span))
            .collect(),
        SymKind::Template => stdlib::template(&o.name)
            .and_then(|(m, t)| in_module(m, t.name.span))
            .into_iter()
            .collect(),
        SymKind::Module => stdlib::find_module(&o.name)
            .and_then(|m| in_module(m, Span::default()))
            .into_iter()
            .collect(),
        SymKind::Frame | SymKind::Joint => robot_definition(o, path, analysis, &here),
        SymKind::Object => Vec::new(),
        SymKind::File => {
            // Relative to the document's folder, when the file is there.
            let base = path.parent().unwrap_or_else(|| Path::new("."));
            std::path::absolute(base.join(&o.name))
                .ok()
                .filter(|f| f.is_file())
                .and_then(|f| uri::from_path(&f))
                .map(|u| Location::new(u, Range::default()))
                .into_iter()
                .collect()
        }
    }
}

/// The references of the name at byte `at` (its declaration too when `declaration`).
pub fn references(
    doc_uri: &Uri,
    text: &str,
    analysis: &Analysis,
    at: usize,
    declaration: bool,
) -> Vec<Location> {
    let Some(o) = analysis.index.name_at(at) else {
        return Vec::new();
    };
    analysis
        .index
        .occurrences(o.kind, &o.name)
        .into_iter()
        .filter(|r| declaration || !r.def)
        .map(|r| Location::new(doc_uri.clone(), analysis.lines.range(text, r.span)))
        .collect()
}

/// `span` of a standard-library module, in its cached copy.
fn in_module(m: &stdlib::Module, span: Span) -> Option<Location> {
    let file = stdlib::cached_module(m)?;
    let lines = LineIndex::new(m.text);
    Some(Location::new(
        uri::from_path(&file)?,
        lines.range(m.text, span),
    ))
}

/// A frame's or joint's declaration in the robot item and its element in the URDF.
fn robot_definition(
    o: &Occurrence,
    path: &Path,
    analysis: &Analysis,
    here: &dyn Fn(Span) -> Location,
) -> Vec<Location> {
    let Some(robot) = analysis.ast.as_ref().and_then(RobotSource::of) else {
        return Vec::new();
    };
    let (decl, element, urdf_name) = if o.kind == SymKind::Frame {
        let Some((_, link, span)) = robot.frames().into_iter().find(|f| f.0 == o.name) else {
            return Vec::new();
        };
        (span, "link", link.to_string())
    } else {
        let Some((_, span)) = robot.joints().into_iter().find(|j| j.0 == o.name) else {
            return Vec::new();
        };
        (span, "joint", o.name.clone())
    };
    let mut out = Vec::new();
    match &robot {
        RobotSource::Local(_) => out.push(here(decl)),
        RobotSource::Stdlib(m, _) => out.extend(in_module(m, decl)),
    }
    if let Some((file, urdf)) = model_text(&robot, path)
        && let Some(line) = stdlib::urdf_line(&urdf, element, &urdf_name)
        && let Some(u) = uri::from_path(&file)
    {
        let at = Position::new(line, 0);
        out.push(Location::new(u, Range::new(at, at)));
    }
    out
}

/// The model file of `robot` and its text: a standard-library robot's bundled URDF (its
/// cached copy), else the file relative to the `.task` file's folder.
fn model_text(robot: &RobotSource<'_>, path: &Path) -> Option<(PathBuf, String)> {
    let model = robot.model()?;
    match robot {
        RobotSource::Stdlib(..) if model == taskc_stdlib::tiago::URDF_STDLIB_PATH => Some((
            stdlib::cached_urdf()?,
            taskc_stdlib::tiago::URDF.to_string(),
        )),
        RobotSource::Stdlib(..) => None,
        RobotSource::Local(_) => {
            let base = path.parent().unwrap_or_else(|| Path::new("."));
            let file = std::path::absolute(base.join(model)).ok()?;
            let text = taskc_runtime::files::read_text(
                &file,
                taskc_runtime::files::MAX_MODEL_BYTES,
                "a model file",
            )
            .ok()?;
            Some((file, text))
        }
    }
}
