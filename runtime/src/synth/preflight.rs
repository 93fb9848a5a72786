//! The pre-flight: every `task::run::*` problem of a program that needs no simulator, found by
//! running synthesis itself ([`synthesize`]'s one path) on what is known before a run — the
//! model text, the DMPs that loaded, the object names of a scene (or of every scene) — with the
//! robot starting exactly at its written `run { start … }` (else its home).
//!
//! `taskc check` calls it on every file that checks clean at the language level, and `taskc
//! run` before it loads and settles the simulated robot, so a run reports what check reports,
//! at the same spans, quoting what was written. What the pre-flight cannot know — the rate a
//! simulator can follow, the simulated robot's joints — the caller adds (`src/run/physical.rs`).

use super::*;

/// What the pre-flight reads besides the IR. What the caller could not load is `None`: the
/// caller has reported it (`task::ir::dmp_file`, a model that cannot be read), and the
/// pre-flight says nothing more of it.
#[derive(Debug, Clone, Copy)]
pub struct PreflightInputs<'a> {
    /// The text of the robot's model file, if it could be read.
    pub urdf: Option<&'a str>,
    /// Per declared DMP ([`Program::dmps`] order), the primitive, if its file loaded.
    pub dmps: &'a [Option<Primitive>],
    /// The objects `object(…)` may name.
    pub objects: &'a [SceneObject],
    /// Whether `objects` are the union of every scene's (no scene chosen): an unknown object
    /// is then "in no scene".
    pub every_scene: bool,
}

/// Every problem [`synthesize`] would report for `program` started at its written start
/// posture (else its home); empty when it would build a controller. Everything but the
/// controller's construction runs (its failures are bugs, `task::run::controller`): the cost
/// stays linear in the tasks, without the controller's n_t × n_t priority matrix.
pub fn preflight(program: &Program, inputs: &PreflightInputs<'_>) -> Vec<Diagnostic> {
    let q0 = program
        .run
        .start
        .clone()
        .unwrap_or_else(|| program.robot.home.clone());
    let given = Given {
        urdf: inputs.urdf,
        dmps: inputs.dmps.iter().map(Option::as_ref).collect(),
        objects: inputs.objects,
        every_scene: inputs.every_scene,
        q0: &q0,
    };
    match build(program, given, Running::default(), false) {
        Ok(_) => Vec::new(),
        Err(diags) => diags,
    }
}
