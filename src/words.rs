//! The words of the language that completion offers, shared by the REPL's prompt
//! (`repl/complete.rs`) and the language server (`lsp/complete.rs`): task types, the standard
//! library's templates (read from its text, so a new template needs no list here), the forms of
//! a `source`, axis selections, bound kinds, feedback kinds, gains. Property keywords and laws come from the
//! language itself (`taskc_lang::ast::TASK_KEYWORDS`, `taskc_lang::vocab`).

use taskc_lang::ast::TaskKind;

/// The forms of a `source`, as typed (a call's opening parenthesis included).
pub const SOURCES: [&str; 9] = [
    "zero",
    "init",
    "ft_sensor",
    "dmp(",
    "dmp_mpc(",
    "object(",
    "fn(t) ",
    "position: ",
    "orientation: ",
];

/// What `bound` bounds.
pub const BOUND_KINDS: [&str; 3] = ["position", "velocity", "acceleration"];

/// Which robot `feedback` reads a task's error from (`virtual`, the default, first).
pub const FEEDBACK_KINDS: [&str; 2] = ["virtual", "physical"];

/// The gains of Eq. 2.36.
pub const GAINS: [&str; 3] = ["M", "D", "K"];

/// The parts of a DMP a source may take.
pub const DMP_PARTS: [&str; 2] = ["position", "orientation"];

/// The item keywords of a file.
pub const ITEMS: [&str; 6] = ["use", "robot", "dmp", "task", "priority", "run"];

/// The task types, as written.
pub fn task_types() -> impl Iterator<Item = &'static str> {
    TaskKind::ALL.into_iter().map(TaskKind::as_str)
}

/// The standard library's task templates, in module order.
pub fn templates() -> Vec<&'static str> {
    crate::lsp::stdlib::modules()
        .iter()
        .flat_map(|m| m.templates().map(|t| t.name.name.as_str()))
        .collect()
}

/// What may follow `task NAME:`: the task types, then the templates.
pub fn task_bases() -> Vec<&'static str> {
    task_types().chain(templates()).collect()
}

/// The axis selections of `axes`: `world.` and `frame.` blocks, `joints.all`, `joints[`.
pub fn axes() -> Vec<String> {
    let blocks = [
        "x", "y", "z", "xy", "xz", "yz", "xyz", "rx", "ry", "rz", "rxryrz",
    ];
    let mut out: Vec<String> = ["world", "frame"]
        .iter()
        .flat_map(|f| blocks.iter().map(move |b| format!("{f}.{b}")))
        .collect();
    out.push("joints.all".to_string());
    out.push("joints[".to_string());
    out
}

/// The byte just after the last character of `s` that satisfies `stop` (0 if none does): where
/// the word being typed starts, whatever the width of the separator in bytes.
pub fn after_last(s: &str, stop: impl Fn(char) -> bool) -> usize {
    s.char_indices()
        .rev()
        .find(|(_, c)| stop(*c))
        .map_or(0, |(i, c)| i + c.len_utf8())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_templates_are_those_of_the_standard_library() {
        let t = templates();
        for name in ["posture_damping", "hold_pose", "follow_push"] {
            assert!(t.contains(&name), "{t:?}");
        }
        assert_eq!(task_bases()[0], "joint.position");
        assert!(axes().contains(&"frame.rxryrz".to_string()));
        assert_eq!(after_last("a\u{3000}bc", char::is_whitespace), 4);
        assert_eq!(after_last("abc", char::is_whitespace), 0);
    }
}
