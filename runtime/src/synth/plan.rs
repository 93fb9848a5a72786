//! What a plan is built from besides its IR, so that a plan swap can tell a task that is
//! really unchanged from one whose DMP file or scene object changed behind the same text.

use taskc_lang::ir::{self, Source};

use super::SceneObject;
use crate::dmp::library::Primitive;

/// The inputs a task's objects were built from besides its IR: the DMP primitives and the
/// scene objects' positions its sources read, in the order its source names them. Two tasks
/// with equal IR and equal inputs build equal objects.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TaskInputs {
    /// The primitives of the DMPs the task's sources use.
    pub dmps: Vec<Primitive>,
    /// The positions of the scene objects the task's sources use (`None`: not in the scene).
    pub objects: Vec<Option<[f64; 3]>>,
}

/// What synthesis had: per declared DMP its primitive, and the scene's objects.
pub(crate) struct Available<'a> {
    pub dmps: &'a [Option<&'a Primitive>],
    pub objects: &'a [SceneObject],
}

/// The inputs `task` reads from `inputs`.
pub(crate) fn task_inputs(task: &ir::Task, inputs: &Available<'_>) -> TaskInputs {
    let mut used = TaskInputs::default();
    collect(&task.source, inputs, &mut used);
    used
}

fn collect(source: &Source, inputs: &Available<'_>, used: &mut TaskInputs) {
    let object = |name: &str, used: &mut TaskInputs| {
        used.objects.push(
            inputs
                .objects
                .iter()
                .find(|o| o.name == name)
                .map(|o| o.position),
        );
    };
    match source {
        Source::Dmp { dmp, goal, .. } | Source::DmpMpc { dmp, goal, .. } => {
            if let Some(Some(p)) = inputs.dmps.get(*dmp) {
                used.dmps.push((*p).clone());
            }
            if let Some(g) = goal {
                object(&g.name, used);
            }
        }
        Source::Object { name, .. } => object(name, used),
        Source::Blocks {
            position,
            orientation,
        } => {
            collect(position, inputs, used);
            collect(orientation, inputs, used);
        }
        Source::Zero
        | Source::Init
        | Source::FtSensor(_)
        | Source::Constant(_)
        | Source::Function { .. } => {}
    }
}
