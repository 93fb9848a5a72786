//! The run-time checks of `taskc check` and `taskc run`, before any simulator: the DMP files
//! of every `dmp` item (read from the AST, so even a file with other errors gets them), and for
//! a program that checked clean the synthesis pre-flight ([`synth::preflight()`]: model, frames,
//! start posture, objects, DMP parts and DoF, dimensions, unsupported combinations) plus the
//! rate check of the physical robot ([`physical::physics`], the code `taskc run` uses).

use std::path::Path;

use taskc_lang::ir::Program;
use taskc_lang::{Diagnostic, Span, ast};
use taskc_runtime::dmp::library::{self, Primitive};
use taskc_runtime::synth::{self, PreflightInputs, SceneObject};
use taskc_sims::Scene;
use taskc_stdlib::tiago;

use crate::run::physical;

/// What the run-time checks are against.
#[derive(Debug, Clone, Copy)]
pub struct Against<'a> {
    /// The scene whose objects `object(…)` may name; `None`: any scene's.
    pub scene: Option<Scene>,
    /// The `--model` of the run (the rate check and, for a URDF, its joint limits depend on it).
    pub model: &'a str,
}

/// A `dmp` item's file, loaded: the span of its path literal and the primitive, if it loaded.
pub struct LoadedDmp {
    /// The path literal (the IR's [`taskc_lang::ir::DmpRef::span`]).
    pub span: Span,
    /// The primitive; `None` when the file is missing or invalid (reported).
    pub primitive: Option<Primitive>,
}

/// Loads the file of every `dmp` item of `file` (paths relative to the `.task` file's folder);
/// a missing, unreadable or invalid file is `task::ir::dmp_file` at the path.
pub fn dmp_files(task_file: &Path, file: &ast::File) -> (Vec<LoadedDmp>, Vec<Diagnostic>) {
    let base = task_file.parent().unwrap_or_else(|| Path::new("."));
    // A file given as `t.task` has the empty path as its folder: say which one that is.
    let folder = if base.as_os_str().is_empty() {
        "the current folder".to_string()
    } else {
        base.display().to_string()
    };
    let mut loaded = Vec::new();
    let mut diags = Vec::new();
    for item in &file.items {
        let ast::Item::Dmp(dmp) = item else {
            continue;
        };
        let path = base.join(&dmp.path.value);
        let result = match library::load_taught(&path) {
            Ok((_, taught)) => Ok(taught.into_primitive()),
            Err(library::LibraryError::Read { source, .. })
                if source.kind() == std::io::ErrorKind::NotFound =>
            {
                Err(format!("{} does not exist", path.display()))
            }
            Err(e) => Err(e.to_string()),
        };
        let primitive = match result {
            Ok(p) => Some(p),
            Err(problem) => {
                diags.push(
                    Diagnostic::error(
                        "task::ir::dmp_file",
                        format!("cannot use the DMP `{}`: {problem}", dmp.name.name),
                        dmp.path.span,
                    )
                    .with_label("this DMP file")
                    .with_help(format!(
                        "the path is relative to the .task file's folder ({folder}); teach or fit it first, e.g. `taskc dmp fit DEMO.csv -o {}`",
                        dmp.path.value
                    )),
                );
                None
            }
        };
        loaded.push(LoadedDmp {
            span: dmp.path.span,
            primitive,
        });
    }
    (loaded, diags)
}

/// The run-time problems of `program` (checked clean) against `against`, with its DMPs as
/// [`dmp_files`] loaded them.
pub fn run_checks(
    task_file: &Path,
    program: &Program,
    loaded: &[LoadedDmp],
    against: &Against<'_>,
) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    let urdf = match robot_model(task_file, program) {
        Ok(text) => Some(text),
        Err(problem) => {
            diags.push(
                Diagnostic::error("task::run::model", problem, program.robot_span)
                    .with_label("cannot run as written")
                    .with_help("check the robot's `model` file"),
            );
            None
        }
    };
    // The DMPs in the IR's order (a declaration given twice is in the IR once).
    let dmps: Vec<Option<Primitive>> = program
        .dmps
        .iter()
        .map(|d| {
            loaded
                .iter()
                .find(|l| l.span == d.span)
                .and_then(|l| l.primitive.clone())
        })
        .collect();
    let objects = scene_objects(against.scene);
    diags.extend(synth::preflight(
        program,
        &PreflightInputs {
            urdf: urdf.as_deref(),
            dmps: &dmps,
            objects: &objects,
            every_scene: against.scene.is_none(),
        },
    ));
    if let Err(d) = physical::physics(program, against.model, None) {
        diags.push(d);
    }
    // A `--model` URDF's joint limits (a file that cannot be read is the run's to report).
    if against.model != physical::KINEMATIC
        && let Err(physical::LoadError::Robot(d)) = physical::model_limits(against.model, program)
    {
        diags.push(*d);
    }
    diags
}

/// The objects of `scene`, or of every scene (each name once, its first position).
pub fn scene_objects(scene: Option<Scene>) -> Vec<SceneObject> {
    let scenes = match scene {
        Some(s) => vec![s],
        None => Scene::ALL.to_vec(),
    };
    let mut objects: Vec<SceneObject> = Vec::new();
    for (name, position) in scenes.into_iter().flat_map(Scene::cubes) {
        if !objects.iter().any(|o| o.name == name) {
            objects.push(SceneObject {
                name: name.to_string(),
                position,
            });
        }
    }
    objects
}

/// The text of the robot's model file: the bundled URDF for the standard library's TIAGo, else
/// the file relative to the `.task` file.
pub fn robot_model(task_file: &Path, program: &Program) -> Result<String, String> {
    let r = &program.robot;
    if r.model_in_stdlib {
        if r.model == tiago::URDF_STDLIB_PATH {
            return Ok(tiago::URDF.to_string());
        }
        return Err(format!(
            "robot `{}`: the standard library has no model file `{}`",
            r.name, r.model
        ));
    }
    let base = task_file.parent().unwrap_or_else(|| Path::new("."));
    let file = base.join(&r.model);
    taskc_runtime::files::read_text(&file, taskc_runtime::files::MAX_MODEL_BYTES, "a model file")
        .map_err(|e| {
            format!(
                "robot `{}`: cannot read the model {}: {e}",
                r.name,
                file.display()
            )
        })
}
