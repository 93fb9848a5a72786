//! `taskc compile FILE --emit ir|json`: check a `.task` file and print its IR, the input of
//! controller synthesis: as stable text (matrices included) or as JSON.

use std::path::PathBuf;

use crate::check::check_file;
use clap::{Args, ValueEnum};

/// What `taskc compile` prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum Emit {
    /// Human-readable IR text (stable: golden tests pin it).
    #[default]
    Ir,
    /// The IR as JSON.
    Json,
}

/// Arguments of `taskc compile`.
#[derive(Debug, Args)]
pub struct CompileArgs {
    /// The `.task` file.
    file: PathBuf,
    /// Output form.
    #[arg(long, value_enum, default_value_t = Emit::Ir)]
    emit: Emit,
}

/// Runs `taskc compile`: the IR on stdout, diagnostics on stderr; an error prints no IR.
pub fn run(args: &CompileArgs) -> Result<bool, String> {
    let checked = check_file(&args.file, None)?;
    checked.eprint(&args.file);
    let Some(program) = checked.program else {
        eprintln!(
            "{}: {} error{}; no IR",
            args.file.display(),
            checked.errors,
            if checked.errors == 1 { "" } else { "s" }
        );
        return Ok(false);
    };
    match args.emit {
        Emit::Ir => out!("{}", taskc_lang::print::print_ir(&program)),
        Emit::Json => {
            let text = serde_json::to_string_pretty(&program)
                .map_err(|e| format!("cannot write JSON: {e}"))?;
            outln!("{text}");
        }
    }
    Ok(true)
}
