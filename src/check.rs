//! `taskc check FILE...`: parse and check `.task` files against their robot, report every
//! diagnostic: the language's, the DMP files', and what would stop `taskc run` (the
//! pre-flight of `src/preflight.rs`), each at its span.

use std::path::{Path, PathBuf};

use clap::Args;
use taskc_lang::{Severity, ir::Program, render};
use taskc_runtime::dmp::library::Primitive;
use taskc_sims::Scene;

use crate::preflight::{self, Against};
use crate::run::parse_scene;

/// Arguments of `taskc check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The `.task` files to check.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,

    /// Check `object(…)` names against this scene (the values of `taskc run --scene`: grasp,
    /// stack, rectangle, table, empty). Without it, a name is checked against every scene's
    /// objects, and a name that is in no scene is an error.
    #[arg(long, value_parser = parse_scene)]
    scene: Option<Scene>,

    /// The `--model` the files are meant to run on (as `taskc run --model`); the check of the
    /// control rate depends on it (a simulated robot runs 1 Hz to 10 kHz, `kinematic` every rate
    /// the language allows, 1 Hz to 100 kHz), and a URDF file's joint limits are checked.
    #[arg(
        long,
        default_value = "bundled",
        value_name = "bundled|menagerie|kinematic|PATH"
    )]
    model: String,

    /// How to report: `text` (rendered, on standard error) or `json` (one JSON object per line
    /// on standard output, as `cargo --message-format json`: each diagnostic, then a summary).
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

/// `taskc check --format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Rendered diagnostics on standard error.
    Text,
    /// One JSON object per line on standard output.
    Json,
}

/// 1-based line and column (in characters) of byte `at` of `source`.
fn line_column(source: &str, at: usize) -> (usize, usize) {
    let at = at.min(source.len());
    let before = source.get(..at).unwrap_or(source);
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

/// One diagnostic of `file` as a JSON line: code, severity, message, the span in bytes and in
/// lines and columns, label, help and the rendered text.
pub fn diagnostic_json(file: &str, source: &str, d: &taskc_lang::Diagnostic) -> String {
    let (start, end) = (d.span.start as usize, d.span.end as usize);
    let (line_start, column_start) = line_column(source, start);
    let (line_end, column_end) = line_column(source, end);
    serde_json::json!({
        "type": "diagnostic",
        "code": d.code,
        "severity": match d.severity {
            Severity::Error => "error",
            _ => "warning",
        },
        "message": d.message,
        "file": file,
        "span": {
            "byte_start": start,
            "byte_end": end,
            "line_start": line_start,
            "column_start": column_start,
            "line_end": line_end,
            "column_end": column_end,
        },
        "label": d.label,
        "help": d.help,
        "rendered": render(std::slice::from_ref(d), file, source),
    })
    .to_string()
}

/// The outcome of checking one file.
pub struct Checked {
    /// The IR, when the file has no error.
    pub program: Option<Program>,
    /// Every diagnostic, rendered.
    pub rendered: String,
    /// Every diagnostic, in source order.
    pub diagnostics: Vec<taskc_lang::Diagnostic>,
    /// Errors.
    pub errors: usize,
    /// Warnings.
    pub warnings: usize,
    /// The file's text.
    pub source: String,
    /// The DMP primitives, in the program's order, when the file has no error (what `taskc run`
    /// runs: loaded once, by the check).
    pub dmps: Vec<Primitive>,
}

impl Checked {
    /// Prints the diagnostics on standard error, coloured when `--color` says so
    /// ([`crate::color`]); `path` is the file's, as given to [`check_file`]. (`rendered` stays
    /// plain: the REPL replies with it.)
    pub fn eprint(&self, path: &Path) {
        if crate::color::stderr() {
            let name = path.display().to_string();
            eprint!(
                "{}",
                crate::color::render(&self.diagnostics, &name, &self.source)
            );
        } else {
            eprint!("{}", self.rendered);
        }
    }
}

/// Parses and checks one file: the language's checks and the DMP files, and with `against`
/// the run-time checks of a file that checked clean so far (`taskc check`, `taskc run`).
pub fn check_file(path: &Path, against: Option<&Against<'_>>) -> Result<Checked, String> {
    let source = crate::files::read_spec(path)?;
    Ok(check_source(path, &source, against))
}

/// [`check_file`] on `source`, the text of the file at `path` (its DMP and model paths are
/// relative to `path`'s folder): `taskc repl` checks an edited spec this way before it runs.
pub fn check_source(path: &Path, source: &str, against: Option<&Against<'_>>) -> Checked {
    let (program, mut diagnostics) = taskc_lang::compile(0, source);
    // The DMP files from the `dmp` items themselves, whatever else is wrong with the file.
    let (ast, _) = taskc_lang::parse(0, source);
    let (loaded, dmp_diags) = ast
        .as_ref()
        .map(|file| preflight::dmp_files(path, file))
        .unwrap_or_default();
    diagnostics.extend(dmp_diags);
    if let (Some(program), Some(against)) = (&program, against)
        && !diagnostics.iter().any(|d| d.is_error())
    {
        diagnostics.extend(preflight::run_checks(path, program, &loaded, against));
    }
    // In source order, whichever check found them.
    diagnostics.sort_by_key(|d| (d.span.file, d.span.start));
    let errors = diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .count();
    let warnings = diagnostics.len() - errors;
    let name = path.display().to_string();
    let dmps = if errors == 0 {
        loaded.into_iter().filter_map(|d| d.primitive).collect()
    } else {
        Vec::new()
    };
    Checked {
        program: if errors == 0 { program } else { None },
        rendered: if diagnostics.is_empty() {
            String::new()
        } else {
            render(&diagnostics, &name, source)
        },
        diagnostics,
        errors,
        warnings,
        source: source.to_string(),
        dmps,
    }
}

/// Runs `taskc check`: exit status 0 when no file has an error (warnings are printed), 1 otherwise.
pub fn run(args: &CheckArgs) -> Result<bool, String> {
    let (mut errors, mut warnings) = (0, 0);
    for path in &args.files {
        let against = Against {
            scene: args.scene,
            model: &args.model,
        };
        let file = path.display().to_string();
        match (check_file(path, Some(&against)), args.format) {
            (Ok(checked), Format::Text) => {
                checked.eprint(path);
                errors += checked.errors;
                warnings += checked.warnings;
            }
            (Ok(checked), Format::Json) => {
                for d in &checked.diagnostics {
                    outln!("{}", diagnostic_json(&file, &checked.source, d));
                }
                errors += checked.errors;
                warnings += checked.warnings;
            }
            (Err(message), Format::Text) => {
                eprintln!("{}: {message}", crate::color::error_word());
                errors += 1;
            }
            (Err(message), Format::Json) => {
                outln!(
                    "{}",
                    serde_json::json!({
                        "type": "diagnostic",
                        "code": "task::io::read",
                        "severity": "error",
                        "message": message,
                        "file": file,
                        "span": null,
                        "label": "",
                        "help": "",
                        "rendered": format!("error: {message}\n"),
                    })
                );
                errors += 1;
            }
        }
    }
    let files = args.files.len();
    if args.format == Format::Json {
        outln!(
            "{}",
            serde_json::json!({
                "type": "summary",
                "files": files,
                "errors": errors,
                "warnings": warnings,
            })
        );
        return Ok(errors == 0);
    }
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    eprintln!(
        "checked {}: {}, {}",
        plural(files, "file"),
        plural(errors, "error"),
        plural(warnings, "warning")
    );
    Ok(errors == 0)
}
