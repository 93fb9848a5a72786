//! `taskc fmt FILE... [--check] [--write]`: print, check or rewrite `.task` files in the
//! canonical layout of [`taskc_lang::fmt`].

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::color::render;
use clap::Args;

/// Arguments of `taskc fmt`.
#[derive(Debug, Args)]
pub struct FmtArgs {
    /// The `.task` files to format. Without `--check` or `--write`, exactly one.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// Print the names of the files that are not formatted and exit with status 1 if any.
    #[arg(long, conflicts_with = "write")]
    check: bool,
    /// Rewrite the files in place (only those that change).
    #[arg(long)]
    write: bool,
}

/// Runs `taskc fmt`. `Ok(false)` when a file has errors or (`--check`) is not formatted.
pub fn run(args: &FmtArgs) -> Result<bool, String> {
    if !args.check && !args.write && args.files.len() != 1 {
        return Err("give one file to print, or use --check or --write for several".into());
    }
    let mut ok = true;
    for path in &args.files {
        let source = crate::files::read_spec(path)?;
        let formatted = match taskc_lang::fmt::format(&source) {
            Ok(text) => text,
            Err(diagnostics) => {
                eprint!(
                    "{}",
                    render(&diagnostics, &path.display().to_string(), &source)
                );
                ok = false;
                continue;
            }
        };
        if args.check {
            if formatted != source {
                outln!("{}", path.display());
                ok = false;
            }
        } else if args.write {
            if formatted != source {
                write_atomically(path, &formatted)?;
            }
        } else {
            out!("{formatted}");
        }
    }
    Ok(ok)
}

/// Writes `text` to a temporary file next to `path`, then renames it over `path`.
fn write_atomically(path: &Path, text: &str) -> Result<(), String> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temp = path.with_file_name(format!(".{name}.fmt-{}.tmp", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut file = std::fs::File::create(&temp)?;
        if let Ok(meta) = std::fs::metadata(path) {
            file.set_permissions(meta.permissions())?;
        }
        file.write_all(text.as_bytes())?;
        file.sync_all()?;
        std::fs::rename(&temp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        format!("{}: cannot write: {e}", path.display())
    })
}
