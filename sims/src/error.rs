//! Errors of the MuJoCo bridge.

use std::path::PathBuf;

use thiserror::Error;

/// Why a simulation could not be set up.
#[derive(Debug, Error)]
pub enum SimError {
    /// `--model menagerie` without `TASKC_MENAGERIE`.
    #[error(
        "--model menagerie needs the environment variable TASKC_MENAGERIE; set it to your \
         mujoco_menagerie checkout, e.g. TASKC_MENAGERIE=$HOME/mujoco_menagerie"
    )]
    MenagerieUnset,
    /// `TASKC_MENAGERIE` does not lead to `pal_tiago`.
    #[error(
        "TASKC_MENAGERIE={root} does not hold pal_tiago/tiago_position.xml; point it at the folder \
         that contains pal_tiago/ (the root of a mujoco_menagerie checkout)"
    )]
    MenagerieMissing {
        /// The value of TASKC_MENAGERIE.
        root: PathBuf,
    },
    /// A model file that does not exist or has an unknown extension.
    #[error("model file {path}: {what}")]
    ModelFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// MuJoCo refused to parse or compile the model.
    #[error("MuJoCo cannot load {model}: {message}")]
    Mujoco {
        /// Which model.
        model: String,
        /// MuJoCo's message.
        message: String,
    },
    /// The model lacks something taskc needs (a joint, a body).
    #[error("{model} is not a TIAGo that taskc can drive: {what}")]
    NotTiago {
        /// Which model.
        model: String,
        /// What is missing.
        what: String,
    },
    /// The model already has something the scene would add.
    #[error(
        "the model already has a {what}, which scene `{scene}` adds too; rename it, or run with --scene empty"
    )]
    SceneClash {
        /// The scene.
        scene: &'static str,
        /// The element that clashes.
        what: String,
    },
    /// A scene parameter out of its range ([`crate::scene::SceneParams::check`]).
    #[error("{0}")]
    SceneParams(String),
    /// An unknown scene name.
    #[error("unknown scene `{name}`; the scenes are: {known}")]
    UnknownScene {
        /// The name given.
        name: String,
        /// The scenes there are.
        known: String,
    },
}
