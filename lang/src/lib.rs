//! The `.task` language front end: grammar (pest), AST with spans, checking, the typed IR and
//! diagnostics (miette). Pure: it takes source text and returns data, with no file IO and no
//! MuJoCo.
//!
//! | module | job |
//! |---|---|
//! | `grammar.pest` | the grammar |
//! | [`parse`] (`parser`) | text → [`ast::File`]; the only module that touches pest |
//! | `scan` | comments side table, cutting a file into items for error recovery |
//! | [`Span`] (`span`) | a byte range in one file, carried by every AST node, IR item and diagnostic |
//! | [`ast`] | the syntax tree, every node with its [`Span`] |
//! | [`diagnostic`] | [`Diagnostic`]: code, message, labelled span, help |
//! | [`render`] | diagnostics → stable plain text |
//! | [`fmt`] | the canonical layout of a source (`taskc fmt`), comments kept |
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

pub use diagnostic::{Diagnostic, Severity};
pub use render::{line_col, render};
pub use robot::RobotProfile;
pub use span::Span;

/// Parses the text of one `.task` file.
///
/// `file` is the index of the file in the caller's file table; it goes into every [`Span`].
/// Returns the AST of every item that parsed, the file's comments, and the diagnostics: an item
/// with a syntax error is left out and reported, and several broken items give one diagnostic
/// each. Some checks on single tokens (unknown units and functions) report without dropping the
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
/// them is an error. No input makes it panic. DMP files are not read: [`ir::Program::dmps`]
/// lists their paths for the caller to load.
pub fn check(file: &ast::File) -> (Option<ir::Program>, Vec<Diagnostic>) {
    check::check(file)
}

/// Parses and checks one source: [`parse`] then [`check`].
///
/// When the source has a syntax error only the parser's diagnostics are returned: checking a
/// file with items left out would report names those items declare as unknown.
pub fn compile(file: u32, source: &str) -> (Option<ir::Program>, Vec<Diagnostic>) {
    let (ast, mut diags) = parse(file, source);
    let Some(ast) = ast else {
        return (None, diags);
    };
    if diags.iter().any(Diagnostic::is_error) {
        return (None, diags);
    }
    let (program, more) = check(&ast);
    diags.extend(more);
    (program, diags)
}
