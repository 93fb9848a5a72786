//! The user's files as the commands read and write them (through `taskc_runtime::files`):
//! bounded reads of regular files only, and outputs that never overwrite an input of the
//! command.

use std::path::{Path, PathBuf};

use taskc_lang::ir::Program;
use taskc_runtime::files::{self, MAX_SPEC_BYTES};

/// Reads a `.task` file (a regular file of at most [`MAX_SPEC_BYTES`]).
pub fn read_spec(path: &Path) -> Result<String, String> {
    files::read_text(path, MAX_SPEC_BYTES, "a .task file")
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))
}

/// The files a run of `program` (from the file `spec`) reads: the spec, its DMP files, and its
/// robot's model file unless it is the standard library's.
pub fn run_inputs(spec: &Path, program: &Program) -> Vec<PathBuf> {
    let base = spec.parent().unwrap_or_else(|| Path::new("."));
    let mut inputs = vec![spec.to_path_buf()];
    inputs.extend(program.dmps.iter().map(|d| base.join(&d.path)));
    if !program.robot.model_in_stdlib {
        inputs.push(base.join(&program.robot.model));
    }
    inputs
}

/// [`files::check_output`] over paths.
pub fn check_output(
    path: &Path,
    inputs: &[PathBuf],
    force: bool,
    what: &str,
) -> Result<(), String> {
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    files::check_output(path, &inputs, force, what)
}
