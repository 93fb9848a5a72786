//! The `.task` language front end: grammar (pest), AST with spans, checking, the typed IR and
//! diagnostics (miette). Pure: it takes source text and returns data, with no file IO and no
//! MuJoCo.
//!
//! | module | job |
//! |---|---|
//! | `grammar.pest` | the grammar |
//! | [`parse`] (`parser`) | text → [`ast::File`]; the only module that touches pest; recovery inside an item (`parser/recover.rs`) |
//! | `scan` | comments side table, cutting a file into items for error recovery |
//! | [`Span`] (`span`) | a byte range in one file, carried by every AST node, IR item and diagnostic |
//! | [`ast`] | the syntax tree, every node with its [`Span`]; what recovery left out (`ast/recovered.rs`) |
//! | [`diagnostic`] | [`Diagnostic`]: code, message, labelled span, help |
//! | [`render`] | diagnostics → stable plain text ([`render_styled`]: the same with ANSI colours) |
//! | [`fmt`] (`fmt/`) | the canonical layout of a source (`taskc fmt`): `layout.rs`, comments kept (`comments.rs`) |
//! | [`check`] (`check/`) | [`ast::File`] → [`ir::Program`]: `use` items and the robot, task templates, every name resolved, units in SI |
//! | [`expr`] | expressions of time: the IR's [`expr::Expr`], the function table, the one expression printer |
//! | [`ir`] | the typed IR |
//! | `kind` | [`ir::TaskKind`] (also [`ast::TaskKind`]): the task types, one enum for both |
//! | [`RobotProfile`] (`robot`) | the joints and frames names resolve against (lowered from a `robot` item) |
//! | [`print`](mod@print) | the IR as stable text (floats through `num`) |
//!
//! The standard library (`std::tiago`, `std::tasks`) is written in the language: its texts
//! live in `taskc-stdlib` and are parsed and checked here like a user's file.

pub mod ast;
mod check;
pub mod diagnostic;
pub mod expr;
pub mod fmt;
pub mod ir;
mod kind;
mod num;
mod parser;
pub mod print;
mod render;
mod robot;
mod scan;
mod span;

pub use check::{limits, vocab};
pub use diagnostic::{Diagnostic, Severity};
pub use render::{Style, line_col, render, render_styled};
pub use robot::RobotProfile;
pub use span::Span;

/// Parses the text of one `.task` file.
///
/// `file` is the index of the file in the caller's file table; it goes into every [`Span`].
/// Returns the AST of every item that parsed, the file's comments, and the diagnostics. A
/// syntax error in a property of a `task` or `robot` body or in a `run` setting leaves out
/// that property only ([`ast::TaskDecl::broken`] records it); any other syntax error leaves
/// out its whole item ([`ast::File::dropped`]). Each broken property or item gives one
/// diagnostic. Some checks on single tokens (unknown units and functions) report without dropping the
/// item. The AST is `None` only when the source is too large for [`Span`]'s offsets (4 GiB).
/// No input makes it panic.
pub fn parse(file: u32, source: &str) -> (Option<ast::File>, Vec<Diagnostic>) {
    parser::parse(file, source)
}

/// Checks a parsed file and lowers it to the IR.
///
/// The robot comes from the file: a `use` of a standard-library robot (`use std::tiago`) or a
/// `robot` item; none is the error `task::ir::no_robot`. `use` items are resolved against the
/// standard library (`taskc_stdlib::module`), whose texts are parsed with file ids from
/// `u32::MAX - 255` up: the caller's file ids must be smaller. No diagnostic points into a
/// module's text.
///
/// Returns every diagnostic found (errors and warnings); the program is `None` when any of
/// them is an error, and when the parser recovered from a syntax error in the file
/// ([`ast::File::is_complete`]): the checks do not report what the parser left out, and its
/// syntax errors are [`parse`]'s. No input makes it panic. DMP files are not read: [`ir::Program::dmps`]
/// lists their paths for the caller to load.
pub fn check(file: &ast::File) -> (Option<ir::Program>, Vec<Diagnostic>) {
    check::check(file)
}

/// Parses and checks one source: [`parse`] then [`check`].
///
/// The checker runs even when the parser reported syntax errors, on the items that parsed,
/// and the diagnostics of both come back together in source order. The parser leaves out
/// only what it could not read — a broken property ([`ast::Broken`]) or, when the error is
/// outside any body, a whole item ([`ast::Dropped`]) — and records it, so the checker does not
/// report what that text may have held: a property written but broken is not "missing" and
/// values are not checked against the defaults it would have replaced; a name a dropped item's
/// text contains is not "unknown"; a dropped `use` or `robot` item hides `no_robot`, template
/// and joint or frame name errors, a dropped `priority` item unprioritized tasks, and a
/// dropped `run` item (or `rate`) the gains' checks against the rate. Only after
/// `task::syntax::too_many_errors`, when the rest of the file was not parsed, are the
/// parser's diagnostics returned alone. A checker diagnostic at exactly the span of a parser
/// diagnostic (an unknown function is reported by both) is left out.
///
/// The program is `None` when any diagnostic is an error.
pub fn compile(file: u32, source: &str) -> (Option<ir::Program>, Vec<Diagnostic>) {
    let (ast, mut diags) = parse(file, source);
    let Some(ast) = ast else {
        return (None, diags);
    };
    if diags
        .iter()
        .any(|d| d.code == "task::syntax::too_many_errors")
    {
        return (None, diags);
    }
    let (program, more) = check(&ast);
    // The checker's word on text the parser already reported (an unknown function is both)
    // would say the same thing twice.
    let reported: Vec<Span> = diags.iter().map(|d| d.span).collect();
    diags.extend(more.into_iter().filter(|d| !reported.contains(&d.span)));
    // Stable: the parser's diagnostic comes first where both point at the same place.
    diags.sort_by_key(|d| (d.span.file, d.span.start));
    let program = program.filter(|_| !diags.iter().any(Diagnostic::is_error));
    (program, diags)
}
