//! Helpers shared by the checker's test files (`check.rs`, `check_gains.rs`,
//! `check_modules.rs`).

// Each test file uses a part of these.
#![allow(dead_code, unused_imports, clippy::unwrap_used, clippy::expect_used)]

pub use taskc_lang::ir::*;
pub use taskc_lang::{Diagnostic, RobotProfile, Severity, parse, render};

/// The full example of the syntax (shared by the parse and check tests).
pub const EXAMPLE: &str = include_str!("../fixtures/full_example.task");

/// Compiles `source` with `use std::tiago` appended, after the text, so that spans into
/// `source` stay valid (importing a module twice is the same as once).
pub fn compile(file: u32, source: &str) -> (Option<Program>, Vec<Diagnostic>) {
    taskc_lang::compile(file, &format!("{source}\nuse std::tiago\n"))
}

/// Compiles a source that must have no error; warnings are allowed.
pub fn ok(source: &str) -> Program {
    let (program, diags) = compile(0, source);
    assert!(
        diags.iter().all(|d| !d.is_error()),
        "{}",
        render(&diags, "t.task", source)
    );
    program.expect("a program")
}

/// Compiles a source that must be rejected (or warned about) with `code`; returns that
/// diagnostic after checking its help is not empty.
pub fn diag(source: &str, code: &str) -> Diagnostic {
    let (program, diags) = compile(0, source);
    let d = diags
        .iter()
        .find(|d| d.code == code)
        .unwrap_or_else(|| panic!("no {code} in {}", render(&diags, "t.task", source)))
        .clone();
    assert!(!d.help.is_empty(), "{code} has no help");
    assert!(!d.label.is_empty(), "{code} has no label");
    if d.is_error() {
        assert!(program.is_none());
    }
    d
}

pub fn text(source: &str, d: &Diagnostic) -> String {
    source[d.span.start as usize..d.span.end as usize].to_string()
}

pub fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

/// A program built on templates of `std::tasks`.
pub const TEMPLATES: &str = "use std::tiago
use std::tasks

task hold: hold_pose { gains D 10 }
task rest: posture_damping
priority hold > rest
";
