//! Which TIAGo to simulate: the bundled model, Menagerie's, or a file.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::error::SimError;

/// Environment variable naming the root of a `mujoco_menagerie` checkout.
pub const MENAGERIE_VAR: &str = "TASKC_MENAGERIE";

/// Which robot model to load (`--model`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ModelSource {
    /// taskc's own URDF of TIAGo (`std::tiago`), the default.
    Bundled,
    /// MuJoCo Menagerie's `pal_tiago`, found through [`MENAGERIE_VAR`].
    Menagerie,
    /// An MJCF (`.xml`) or URDF (`.urdf`) file of a TIAGo with the same joint names.
    File(PathBuf),
}

impl ModelSource {
    /// Reads a `--model` argument: `bundled`, `menagerie`, or a path.
    pub fn parse(arg: &str) -> ModelSource {
        match arg {
            "bundled" => ModelSource::Bundled,
            "menagerie" => ModelSource::Menagerie,
            path => ModelSource::File(PathBuf::from(path)),
        }
    }

    /// The file MuJoCo loads for this source.
    pub fn resolve(&self) -> Result<PathBuf, SimError> {
        match self {
            ModelSource::Bundled => Ok(PathBuf::from(taskc_stdlib::tiago::URDF_PATH)),
            ModelSource::Menagerie => {
                let root = std::env::var_os(MENAGERIE_VAR).ok_or(SimError::MenagerieUnset)?;
                menagerie_file(Path::new(&root))
            }
            ModelSource::File(path) => {
                if !path.is_file() {
                    return Err(SimError::ModelFile {
                        path: path.clone(),
                        what: "no such file".into(),
                    });
                }
                match path.extension().and_then(|e| e.to_str()) {
                    Some("xml" | "urdf" | "mjcf") => Ok(path.clone()),
                    _ => Err(SimError::ModelFile {
                        path: path.clone(),
                        what: "expected an MJCF (.xml) or URDF (.urdf) file".into(),
                    }),
                }
            }
        }
    }
}

/// `pal_tiago/tiago_position.xml` under a Menagerie root (the variant with position actuators).
pub fn menagerie_file(root: &Path) -> Result<PathBuf, SimError> {
    let file = root.join("pal_tiago").join("tiago_position.xml");
    if file.is_file() {
        Ok(file)
    } else {
        Err(SimError::MenagerieMissing {
            root: root.to_path_buf(),
        })
    }
}

impl fmt::Display for ModelSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelSource::Bundled => f.write_str("bundled"),
            ModelSource::Menagerie => f.write_str("menagerie"),
            ModelSource::File(path) => write!(f, "{}", path.display()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_three_forms() {
        assert_eq!(ModelSource::parse("bundled"), ModelSource::Bundled);
        assert_eq!(ModelSource::parse("menagerie"), ModelSource::Menagerie);
        assert_eq!(
            ModelSource::parse("a/b.xml"),
            ModelSource::File("a/b.xml".into())
        );
    }

    #[test]
    fn bundled_resolves_to_an_existing_urdf() {
        assert!(ModelSource::Bundled.resolve().unwrap().is_file());
    }

    #[test]
    fn wrong_menagerie_root_names_the_folder_and_the_fix() {
        let err = menagerie_file(Path::new("/nonexistent/menagerie")).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("/nonexistent/menagerie") && text.contains("pal_tiago"),
            "{text}"
        );
    }

    #[test]
    fn missing_or_foreign_model_files_are_errors() {
        let err = ModelSource::File("/nonexistent.xml".into())
            .resolve()
            .unwrap_err();
        assert!(err.to_string().contains("no such file"));
        let err = ModelSource::File(env!("CARGO_MANIFEST_DIR").into())
            .resolve()
            .unwrap_err();
        assert!(err.to_string().contains("no such file"), "{err}");
        let cargo = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"));
        let err = ModelSource::File(cargo).resolve().unwrap_err();
        assert!(err.to_string().contains("MJCF"), "{err}");
    }
}
