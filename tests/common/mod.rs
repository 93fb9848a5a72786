//! What several test binaries of the `taskc` command share. Each binary uses a part of it.

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// The repository's root (the `taskc` package).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `taskc ARGS` run from the root, without the developer's Menagerie (a test that needs it says
/// so).
pub fn taskc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .current_dir(root())
        .env_remove("TASKC_MENAGERIE")
        .output()
        .unwrap_or_else(|e| panic!("taskc runs: {e}"))
}

/// A fresh folder of this test process, `taskc-SUITE-PID-NAME` in the temporary folder.
pub fn temp(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskc-{suite}-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir
}

/// The process's standard error, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// A cheap hierarchy at 50 Hz (a position hold over the joint damping) running for `duration`
/// (e.g. `10 s`).
pub fn cheap_spec(duration: &str) -> String {
    format!(
        "use std::tiago
task hold: cartesian.position {{
    axes    world.xyz
    source  init
    gains   D 20, K 100
}}
task rest: joint.position {{
    axes    joints.all
    source  zero
    gains   D 20
    limits  joints
}}
priority hold > rest
run {{
    rate      50 Hz
    duration  {duration}
}}
"
    )
}
