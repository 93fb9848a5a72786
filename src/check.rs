//! `taskc check FILE...`: parse and check `.task` files against their robot, report every
//! diagnostic, and check that the DMP files they name exist and load.

use std::path::{Path, PathBuf};

use clap::Args;
use taskc_lang::{Diagnostic, Severity, ir::Program, render};
use taskc_runtime::dmp::library;

/// Arguments of `taskc check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The `.task` files to check.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
}

/// The outcome of checking one file.
pub struct Checked {
    /// The IR, when the file has no error.
    pub program: Option<Program>,
    /// Every diagnostic, rendered.
    pub rendered: String,
    /// Errors.
    pub errors: usize,
    /// Warnings.
    pub warnings: usize,
}

/// Parses and checks one file (the language's checks and the DMP files).
pub fn check_file(path: &Path) -> Result<Checked, String> {
    let source = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let (program, mut diagnostics) = taskc_lang::compile(0, &source);
    if let Some(program) = &program {
        diagnostics.extend(dmp_file_diagnostics(path, program));
    }
    let errors = diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .count();
    let warnings = diagnostics.len() - errors;
    let name = path.display().to_string();
    Ok(Checked {
        program: if errors == 0 { program } else { None },
        rendered: if diagnostics.is_empty() {
            String::new()
        } else {
            render(&diagnostics, &name, &source)
        },
        errors,
        warnings,
    })
}

/// `task::ir::dmp_file`: a declared DMP whose file is missing, unreadable or not a valid DMP
/// library file. Paths are relative to the `.task` file's folder.
fn dmp_file_diagnostics(task_file: &Path, program: &Program) -> Vec<Diagnostic> {
    let base = task_file.parent().unwrap_or_else(|| Path::new("."));
    program
        .dmps
        .iter()
        .filter_map(|dmp| {
            let file = base.join(&dmp.path);
            // A file given as `t.task` has the empty path as its folder: say which one that is.
            let folder = if base.as_os_str().is_empty() {
                "the current folder".to_string()
            } else {
                base.display().to_string()
            };
            let problem = if file.is_file() {
                library::load_taught(&file).err()?.to_string()
            } else {
                format!("{} does not exist", file.display())
            };
            Some(
                Diagnostic::error(
                    "task::ir::dmp_file",
                    format!("cannot use the DMP `{}`: {problem}", dmp.name),
                    dmp.span,
                )
                .with_label("this DMP file")
                .with_help(format!(
                    "the path is relative to the .task file's folder ({folder}); teach or fit it first, e.g. `taskc dmp fit DEMO.csv -o {}`",
                    dmp.path
                )),
            )
        })
        .collect()
}

/// Runs `taskc check`: exit status 0 when no file has an error (warnings are printed), 1 otherwise.
pub fn run(args: &CheckArgs) -> Result<bool, String> {
    let (mut errors, mut warnings) = (0, 0);
    for path in &args.files {
        match check_file(path) {
            Ok(checked) => {
                eprint!("{}", checked.rendered);
                errors += checked.errors;
                warnings += checked.warnings;
            }
            Err(message) => {
                eprintln!("error: {message}");
                errors += 1;
            }
        }
    }
    let files = args.files.len();
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    eprintln!(
        "checked {}: {}, {}",
        plural(files, "file"),
        plural(errors, "error"),
        plural(warnings, "warning")
    );
    Ok(errors == 0)
}
