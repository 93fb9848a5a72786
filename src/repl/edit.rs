//! The REPL's edits as text edits of the spec: the `.task` syntax is the edit language. Each
//! function takes the current spec (which checked clean) and its AST and returns the edited
//! text, unformatted; the session checks it and formats it with `taskc_lang::fmt::format`.
//! Which names exist is checked here (a name that is not a task is an error of the typed
//! line); everything else is the language's to check.

use taskc_lang::ast::{File, Item, PriorityStmt, TaskDecl};

/// Replaces the byte ranges `edits` (start, end, replacement; not overlapping) of `src`.
fn splice(src: &str, mut edits: Vec<(usize, usize, String)>) -> String {
    edits.sort_by_key(|e| std::cmp::Reverse(e.0));
    let mut out = src.to_string();
    for (start, end, text) in edits {
        out.replace_range(start..end, &text);
    }
    out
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
pub fn replace_priorities(src: &str, file: &File, statements: &str) -> String {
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
    match edits.iter_mut().find(|e| e.0 == at) {
        Some(first) => first.2 = text,
        None => edits.push((at, at, format!("\n{text}\n"))),
    }
    splice(src, edits)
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
pub fn set_property(src: &str, task: &TaskDecl, key: &str, property: Option<&str>) -> String {
    let mut edits: Vec<(usize, usize, String)> = task
        .props
        .iter()
        .filter(|p| {
            let text = &src[p.span.start as usize..p.span.end as usize];
            property_key(text) == key
        })
        .map(|p| (p.span.start as usize, p.span.end as usize, String::new()))
        .collect();
    if let Some(property) = property {
        match edits.first_mut() {
            // A property's span may take its line's end with it: keep the line break.
            Some(first) if src[first.0..first.1].ends_with('\n') => {
                first.2 = format!("{property}\n");
            }
            Some(first) => first.2 = property.to_string(),
            None if task.body => {
                let close = task.span.end as usize - 1;
                edits.push((close, close, format!("\n    {property}\n")));
            }
            None => {
                let end = task.span.end as usize;
                edits.push((end, end, format!(" {{\n    {property}\n}}")));
            }
        }
    }
    splice(src, edits)
}

/// The key of a typed property ([`property_key`]).
pub fn key_of(property: &str) -> String {
    property_key(property)
}

/// Appends `item` (a task block, or any other item, as typed) before the priorities (else at
/// the end).
pub fn add_item(src: &str, file: &File, item: &str) -> String {
    let at = priorities(file).first().map_or(src.len(), |s| s.0);
    splice(src, vec![(at, at, format!("\n{item}\n\n"))])
}

/// Removes the task `name` and takes it out of the priority statements: a chain drops it (a
/// chain left with one task goes), a soft priority naming it goes; a priority matrix is left
/// for the check to report.
pub fn remove_task(src: &str, file: &File, name: &str) -> String {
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
            _ => {}
        }
    }
    splice(src, edits)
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
        let out = set_property(SRC, task(&f, "a").unwrap(), "gains", Some("gains D 60"));
        assert!(out.contains("gains D 60") && !out.contains("D 80"), "{out}");
        let out = set_property(SRC, task(&f, "rest").unwrap(), "level", Some("level 1"));
        assert!(
            out.contains("task rest: posture_damping {\n    level 1\n}"),
            "{out}"
        );
        assert!(taskc_lang::compile(0, &out).0.is_some(), "{out}");
    }

    #[test]
    fn priorities_are_replaced_where_they_were() {
        let out = replace_priorities(SRC, &file(), "priority rest > a");
        assert!(out.contains("priority rest > a\n") && !out.contains("a > rest"));
        assert!(out.find("priority").unwrap() < out.find("run").unwrap());
    }

    #[test]
    fn a_removed_task_leaves_the_chains() {
        let out = remove_task(SRC, &file(), "a");
        assert!(
            !out.contains("task a") && !out.contains("priority"),
            "{out}"
        );
        assert!(balanced("task x: y {\n}") && !balanced("task x: y {"));
    }
}
