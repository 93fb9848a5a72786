//! The standard library of the `.task` language.
//!
//! Its modules are written in the language itself and embedded here as text:
//!
//! | module | source | what it gives |
//! |---|---|---|
//! | `std::tiago` | `std/tiago.task` | the `robot tiago` profile: model, base, joint order, frames `ee` and `wrist_ft`, home posture |
//! | `std::tasks` | `std/tasks.task` | task templates (`posture_damping`, `hold_pose`, …) to use as bases |
//!
//! The language front end (`taskc-lang`) parses a module when a program names it in a `use`
//! item. This crate also holds the bundled TIAGo model (a URDF written by this project from
//! MuJoCo Menagerie's numbers, see `robots/tiago/tiago.urdf`) and, in [`tiago`], the same facts
//! as `std::tiago` as Rust constants for code that needs them without parsing (a test keeps the
//! two equal). See `README.md` for examples.

pub mod tiago;

/// The module paths of the standard library, in the order of [`module`]'s table.
pub const MODULES: &[&str] = &["std::tiago", "std::tasks"];

/// The source text of the module `path` (`"std::tiago"`), or `None` if there is no such module.
pub fn module(path: &str) -> Option<&'static str> {
    match path {
        "std::tiago" => Some(include_str!("../std/tiago.task")),
        "std::tasks" => Some(include_str!("../std/tasks.task")),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_module_has_a_source_and_nothing_else_does() {
        for path in MODULES {
            let text = module(path).unwrap_or_default();
            assert!(text.starts_with(&format!("// {path}:")), "{path}");
        }
        assert_eq!(module("std::nope"), None);
        assert_eq!(module("tiago"), None);
    }

    #[test]
    fn module_sources_are_the_files_on_disk() {
        for (path, file) in [("std::tiago", "tiago"), ("std::tasks", "tasks")] {
            let on_disk =
                std::fs::read_to_string(format!("{}/std/{file}.task", env!("CARGO_MANIFEST_DIR")))
                    .unwrap();
            assert_eq!(module(path), Some(on_disk.as_str()));
        }
    }
}
