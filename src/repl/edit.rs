//! The REPL's edits as text edits of the spec: the `.task` syntax is the edit language. Each
//! function takes the current spec (which checked clean) and its AST and returns the edited
//! text, unformatted; the session checks it and formats it with `taskc_lang::fmt::format`.
//! Which names exist is checked here (a name that is not a task is an error of the typed
//! line); everything else is the language's to check.

use taskc_lang::ast::{File, Item, PriorityStmt, TaskDecl};

/// An edited spec, and where in it the typed text was put (so that a diagnostic inside it can
/// be shown in the line as typed).
#[derive(Debug, Clone, PartialEq)]
pub struct Edited {
    /// The whole edited text.
    pub text: String,
    /// Where the typed text starts in it, if it was put there verbatim.
    pub typed_at: Option<usize>,
}

/// Replaces the byte ranges `edits` (start, end, replacement; not overlapping) of `src`; with
/// `mark` (an index into `edits` and an offset into its replacement), where that offset ends up.
fn splice(src: &str, edits: Vec<(usize, usize, String)>, mark: Option<(usize, usize)>) -> Edited {
    let typed_at = mark.and_then(|(k, inner)| {
        let (start, _, _) = edits.get(k)?;
        let shift: isize = edits
            .iter()
            .filter(|e| e.0 < *start)
            .map(|e| e.2.len() as isize - (e.1 - e.0) as isize)
            .sum();
        Some((*start as isize + shift) as usize + inner)
    });
    let mut edits = edits;
    edits.sort_by_key(|e| std::cmp::Reverse(e.0));
    let mut text = src.to_string();
    for (start, end, replacement) in edits {
        text.replace_range(start..end, &replacement);
    }
    Edited { text, typed_at }
}

/// The task declared as `name` in the spec's own text.
pub fn task<'a>(file: &'a File, name: &str) -> Option<&'a TaskDecl> {
    file.items.iter().find_map(|item| match item {
        Item::Task(t) if t.name.name == name => Some(t),
        _ => None,
    })
}

/// The names of the spec's own tasks, in declaration order.
pub fn task_names(file: &File) -> Vec<&str> {
    file.items
        .iter()
        .filter_map(|item| match item {
            Item::Task(t) => Some(t.name.name.as_str()),
            _ => None,
        })
        .collect()
}

/// The spans (start, end) of every priority statement.
fn priorities(file: &File) -> Vec<(usize, usize)> {
    file.items
        .iter()
        .filter_map(|item| match item {
            Item::Priority(p) => Some((p.span().start as usize, p.span().end as usize)),
            _ => None,
        })
        .collect()
}

/// Replaces every priority statement by `statements` (one or more, as typed), where the first
/// one was (else before `run`, else at the end).
pub fn replace_priorities(src: &str, file: &File, statements: &str) -> Edited {
    let spans = priorities(file);
    let at = spans.first().map(|s| s.0).unwrap_or_else(|| {
        file.items
            .iter()
            .find(|i| matches!(i, Item::Run(_)))
            .map_or(src.len(), |r| r.span().start as usize)
    });
    let mut edits: Vec<(usize, usize, String)> =
        spans.iter().map(|&(s, e)| (s, e, String::new())).collect();
    let text = format!("{statements}\n");
    let mark = match edits.iter().position(|e| e.0 == at) {
        Some(k) => {
            edits[k].2 = text;
            (k, 0)
        }
        None => {
            edits.push((at, at, format!("\n{text}\n")));
            (edits.len() - 1, 1)
        }
    };
    splice(src, edits, Some(mark))
}

/// How a property is identified in a task body: its keyword, and for `bound` also what it
/// bounds (`bound velocity` replaces only the velocity bound).
fn property_key(text: &str) -> String {
    let mut words = text.split_whitespace();
    match words.next() {
        Some("bound") => format!("bound {}", words.next().unwrap_or_default()),
        Some(word) => word.to_string(),
        None => String::new(),
    }
}

/// Sets the property `property` (as typed, e.g. `gains D 60`) on `task`: it replaces the
/// task's properties of the same key ([`property_key`]); an empty `property` with `key` given
/// removes them.
pub fn set_property(src: &str, task: &TaskDecl, key: &str, property: Option<&str>) -> Edited {
    let mut edits: Vec<(usize, usize, String)> = task
        .props
        .iter()
        .filter(|p| {
            let text = &src[p.span.start as usize..p.span.end as usize];
            property_key(text) == key
        })
        .map(|p| (p.span.start as usize, p.span.end as usize, String::new()))
        .collect();
    let mut mark = None;
    if let Some(property) = property {
        match edits.first_mut() {
            // A property's span may take the whitespace after it (its line's end, the next
            // line's indent) with it: keep that whitespace.
            Some(first) => {
                let old = &src[first.0..first.1];
                let trailing = &old[old.trim_end().len()..];
                first.2 = format!("{property}{trailing}");
                mark = Some((0, 0));
            }
            None if task.body => {
                let close = task.span.end as usize - 1;
                edits.push((close, close, format!("\n    {property}\n")));
                mark = Some((edits.len() - 1, 5));
            }
            None => {
                let end = task.span.end as usize;
                edits.push((end, end, format!(" {{\n    {property}\n}}")));
                mark = Some((edits.len() - 1, 7));
            }
        }
    }
    splice(src, edits, mark)
}

/// The key of a typed property ([`property_key`]).
pub fn key_of(property: &str) -> String {
    property_key(property)
}

/// Appends `item` (a task block, or any other item, as typed) before the priorities (else at
/// the end).
pub fn add_item(src: &str, file: &File, item: &str) -> Edited {
    let at = priorities(file).first().map_or(src.len(), |s| s.0);
    splice(src, vec![(at, at, format!("\n{item}\n\n"))], Some((0, 1)))
}

/// Removes the task `name` and takes it out of the priority statements: a chain drops it (a
/// chain left with one task goes), a soft priority naming it goes, a priority matrix loses its
/// row and its column (the entry at its place in declaration order in every other row).
pub fn remove_task(src: &str, file: &File, name: &str) -> Edited {
    let column = task_names(file).iter().position(|t| *t == name);
    let mut edits = Vec::new();
    for item in &file.items {
        match item {
            Item::Task(t) if t.name.name == name => {
                edits.push((t.span.start as usize, t.span.end as usize, String::new()));
            }
            Item::Priority(p @ PriorityStmt::Chain { tasks, .. })
                if tasks.iter().any(|t| t.name == name) =>
            {
                let kept: Vec<&str> = tasks
                    .iter()
                    .map(|t| t.name.as_str())
                    .filter(|t| *t != name)
                    .collect();
                let text = if kept.len() >= 2 {
                    format!("priority {}", kept.join(" > "))
                } else {
                    String::new()
                };
                edits.push((p.span().start as usize, p.span().end as usize, text));
            }
            Item::Priority(p @ PriorityStmt::Soft { high, low, .. })
                if high.name == name || low.name == name =>
            {
                edits.push((
                    p.span().start as usize,
                    p.span().end as usize,
                    String::new(),
                ));
            }
            Item::Priority(p @ PriorityStmt::Matrix { rows, .. }) => {
                let text = |span: taskc_lang::Span| &src[span.start as usize..span.end as usize];
                let kept: Vec<String> = rows
                    .iter()
                    .filter(|r| r.task.name != name)
                    .map(|r| {
                        let entries: Vec<&str> = r
                            .entries
                            .elements
                            .iter()
                            .enumerate()
                            .filter(|(k, _)| Some(*k) != column)
                            .map(|(_, e)| text(e.span))
                            .collect();
                        format!("    {}: [{}]", r.task.name, entries.join(", "))
                    })
                    .collect();
                edits.push((
                    p.span().start as usize,
                    p.span().end as usize,
                    format!("priority matrix {{\n{}\n}}", kept.join("\n")),
                ));
            }
            _ => {}
        }
    }
    splice(src, edits, None)
}

/// Whether the braces of `text` are balanced (an `add` goes on reading lines until they are).
pub fn balanced(text: &str) -> bool {
    let mut depth = 0i64;
    for c in text.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
    }
    depth <= 0
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]

    use super::*;

    const SRC: &str = "use std::tiago\nuse std::tasks\n\ntask a: cartesian.position {\n    axes world.xyz\n    source init\n    gains D 80, K 300\n}\n\ntask rest: posture_damping\n\npriority a > rest\n\nrun {\n    duration 1 s\n}\n";

    fn file() -> File {
        taskc_lang::parse(0, SRC).0.unwrap()
    }

    #[test]
    fn a_property_replaces_the_one_of_its_key() {
        let f = file();
        let e = set_property(SRC, task(&f, "a").unwrap(), "gains", Some("gains D 60"));
        let out = &e.text;
        assert!(out.contains("gains D 60") && !out.contains("D 80"), "{out}");
        assert!(
            out[e.typed_at.unwrap()..].starts_with("gains D 60"),
            "{out}"
        );
        // A task without a body gets one; one with a body gets the property before its `}`.
        for (name, typed) in [("rest", "level 1"), ("a", "level 0.5")] {
            let e = set_property(SRC, task(&f, name).unwrap(), "level", Some(typed));
            let out = &e.text;
            assert!(out[e.typed_at.unwrap()..].starts_with(typed), "{out}");
            assert!(taskc_lang::compile(0, out).0.is_some(), "{out}");
        }
        let e = add_item(SRC, &f, "task c: posture_damping");
        assert!(
            e.text[e.typed_at.unwrap()..].starts_with("task c:"),
            "{}",
            e.text
        );
    }

    #[test]
    fn a_property_keeps_the_line_break_after_it() {
        let f = file();
        for (key, typed) in [
            ("axes", "axes world.z"),
            ("source", "source [0.1, 0.2, 0.3] m"),
        ] {
            let e = set_property(SRC, task(&f, "a").unwrap(), key, Some(typed));
            let (p, diags) = taskc_lang::compile(0, &e.text);
            assert!(
                p.is_some() && !diags.iter().any(|d| d.is_error()),
                "{}",
                e.text
            );
            assert!(e.text.contains(&format!("{typed}\n")), "{}", e.text);
        }
    }

    #[test]
    fn priorities_are_replaced_where_they_were() {
        let e = replace_priorities(SRC, &file(), "priority rest > a");
        let out = &e.text;
        assert!(out[e.typed_at.unwrap()..].starts_with("priority rest > a"));
        assert!(out.contains("priority rest > a\n") && !out.contains("a > rest"));
        assert!(out.find("priority").unwrap() < out.find("run").unwrap());
    }

    #[test]
    fn a_removed_task_leaves_a_priority_matrix_row_and_column() {
        let src = SRC.replace(
            "priority a > rest",
            "task b: posture_damping\npriority matrix {\n    a: [0, 0, 0]\n    rest: [1, 0, 0.5]\n    b: [1, 0.25, 0]\n}",
        );
        let f = taskc_lang::parse(0, &src).0.unwrap();
        let out = remove_task(&src, &f, "rest").text;
        assert!(
            out.contains("a: [0, 0]") && out.contains("b: [1, 0]"),
            "{out}"
        );
        assert!(!out.contains("rest"), "{out}");
        let (p, diags) = taskc_lang::compile(0, &out);
        assert!(p.is_some() && !diags.iter().any(|d| d.is_error()), "{out}");
    }

    #[test]
    fn a_removed_task_leaves_the_chains() {
        let out = remove_task(SRC, &file(), "a").text;
        assert!(
            !out.contains("task a") && !out.contains("priority"),
            "{out}"
        );
        assert!(balanced("task x: y {\n}") && !balanced("task x: y {"));
    }
}
