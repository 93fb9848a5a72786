//! Completion: the words that fit where the cursor is.
//!
//! The context is read from the text before the cursor, not from the AST (a file being typed
//! rarely parses): the innermost open `{` block's header (`task NAME: TYPE {`, `run {`,
//! `robot NAME {`, `priority matrix {`), the words of the current line before the cursor, and
//! an open `(`. Comments and strings are skipped. The words come from [`crate::words`] (shared
//! with the REPL's prompt), the language's tables (`TASK_KEYWORDS`, `vocab`), the file's
//! declarations (tasks, DMPs), its robot (frames, joints: [`RobotSource`]) and the scene.

use lsp_types::{CompletionItem, CompletionItemKind, Documentation, MarkupContent, MarkupKind};
use taskc_lang::ast::{self, ROBOT_KEYWORDS, RUN_KEYWORDS, TASK_KEYWORDS};
use taskc_lang::vocab;

use super::document::Config;
use super::stdlib::{self, RobotSource};
use crate::words;

/// The block the cursor is in.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Block {
    /// Between items.
    Top,
    /// A task body.
    Task,
    /// A robot body.
    Robot,
    /// A run block.
    Run,
    /// `priority matrix { … }`.
    Matrix,
    /// Another block (unknown header).
    Other,
}

/// What is known of the file for completion.
pub struct Known<'a> {
    /// Its AST, if it parsed (declared names, the robot).
    pub ast: Option<&'a ast::File>,
    /// The run-time configuration (scene objects).
    pub config: &'a Config,
}

/// The completions at byte `at` of `text`: the start of the word being typed, and the items.
pub fn complete(text: &str, at: usize, known: &Known<'_>) -> (usize, Vec<CompletionItem>) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let (block, in_comment) = scan(before);
    if in_comment {
        return (at, Vec::new());
    }
    let line = &before[before.rfind('\n').map_or(0, |i| i + 1)..];
    let start = words::after_last(line, |c| !(c.is_alphanumeric() || "_.:/^".contains(c)));
    // `std::ta`: the whole path is the word; `name:` in a call is a key, not part of the word.
    let mut word_start = start;
    let partial = &line[start..];
    if !line.trim_start().starts_with("use") && partial.contains(':') {
        word_start = start + partial.rfind(':').map_or(0, |i| i + 1);
    }
    let partial = &line[word_start..];
    let head = &line[..word_start];
    let items = candidates(&block, head, known);
    let found = items
        .into_iter()
        .filter(|(w, _)| w.starts_with(partial) && w != partial)
        .map(|(label, kind)| {
            let (detail, documentation) = describe(&label, kind);
            CompletionItem {
                label,
                kind: Some(kind),
                detail,
                documentation: documentation.map(|d| {
                    Documentation::MarkupContent(MarkupContent {
                        kind: MarkupKind::Markdown,
                        value: d,
                    })
                }),
                ..Default::default()
            }
        })
        .collect();
    (at - line.len() + word_start, found)
}

/// A completion's detail and documentation: a template's module and comment, a unit's SI value,
/// what a `feedback` kind reads.
fn describe(label: &str, kind: CompletionItemKind) -> (Option<String>, Option<String>) {
    match kind {
        CompletionItemKind::CLASS => match stdlib::template(label) {
            Some((m, t)) => (
                Some(format!("template ({})", m.path)),
                Some(m.doc_above(t.span)),
            ),
            None => (Some("task type".to_string()), None),
        },
        CompletionItemKind::UNIT => (
            vocab::unit(label).map(|(factor, si, dim)| format!("{dim}: 1 {label} = {factor} {si}")),
            None,
        ),
        CompletionItemKind::ENUM_MEMBER if label == "physical" => (
            Some("feedback: the task's error read from the physical robot".to_string()),
            None,
        ),
        CompletionItemKind::ENUM_MEMBER if label == "virtual" => (
            Some("feedback: the task's error read from the virtual robot (default)".to_string()),
            None,
        ),
        _ => (None, None),
    }
}

/// The words that may start after `head` (the line before the word being typed) in `block`.
fn candidates(block: &Block, head: &str, known: &Known<'_>) -> Vec<(String, CompletionItemKind)> {
    use CompletionItemKind as K;
    let words_of = |ws: &mut dyn Iterator<Item = String>, kind: K| -> Vec<(String, K)> {
        ws.map(|w| (w, kind)).collect()
    };
    let strs = |ws: &[&str], kind: K| -> Vec<(String, K)> {
        ws.iter().map(|w| (w.to_string(), kind)).collect()
    };
    let tokens: Vec<&str> = head.split_whitespace().collect();
    let first = tokens.first().copied().unwrap_or("");
    // A number before the cursor: units.
    if let Some(last) = tokens.last()
        && head.ends_with(char::is_whitespace)
        && last
            .trim_start_matches(['[', '-'])
            .starts_with(|c: char| c.is_ascii_digit())
        && (last.ends_with(|c: char| c.is_ascii_digit() || c == ']' || c == '.'))
    {
        return strs(&vocab::units().collect::<Vec<_>>(), K::UNIT);
    }
    // Inside an open call: `dmp(`, `object(`, `phase linear(`.
    if let Some(call) = open_call(head) {
        return call_words(call, head, known);
    }
    match block {
        Block::Top => match first {
            "" => strs(&words::ITEMS, K::KEYWORD),
            "task" if head.trim_end().ends_with(':') => strs(&words::task_bases(), K::CLASS),
            "use" => {
                let mut out: Vec<String> = taskc_stdlib::MODULES
                    .iter()
                    .map(|m| m.to_string())
                    .collect();
                for m in stdlib::modules() {
                    out.extend(
                        m.templates()
                            .map(|t| format!("{}::{}", m.path, t.name.name)),
                    );
                }
                words_of(&mut out.into_iter(), K::MODULE)
            }
            "priority" if tokens.len() == 1 => {
                let mut out = tasks(known);
                out.push(("matrix".to_string(), K::KEYWORD));
                out
            }
            "priority" => tasks(known),
            _ => Vec::new(),
        },
        Block::Task => match first {
            "" => {
                let mut out = strs(&TASK_KEYWORDS, K::PROPERTY);
                out.extend(strs(&["gains.linear", "gains.angular"], K::PROPERTY));
                out
            }
            "frame" => frames(known),
            "axes" => {
                let mut out = words_of(&mut words::axes().into_iter(), K::ENUM_MEMBER);
                if head.contains("joints[") && !head.contains(']') {
                    out = joints(known);
                }
                out
            }
            "source" => strs(&words::SOURCES, K::FUNCTION)
                .into_iter()
                .map(|(w, k)| (w.trim_end().to_string(), k))
                .collect(),
            "bound" if tokens.len() == 1 => strs(&words::BOUND_KINDS, K::ENUM_MEMBER),
            "limits" => strs(&["joints"], K::ENUM_MEMBER),
            "feedback" if tokens.len() == 1 => strs(&words::FEEDBACK_KINDS, K::ENUM_MEMBER),
            g if g.starts_with("gains")
                && (tokens.len() == 1 || head.trim_end().ends_with(',')) =>
            {
                strs(&words::GAINS, K::FIELD)
            }
            _ => Vec::new(),
        },
        Block::Run => match first {
            "" => strs(&RUN_KEYWORDS, K::PROPERTY),
            "phase" => strs(
                &vocab::PHASE_LAWS.iter().map(|l| l.0).collect::<Vec<_>>(),
                K::FUNCTION,
            ),
            "duration_law" => strs(
                &vocab::DURATION_LAWS.iter().map(|l| l.0).collect::<Vec<_>>(),
                K::FUNCTION,
            ),
            "objective" => strs(&vocab::OBJECTIVES, K::ENUM_MEMBER),
            _ => Vec::new(),
        },
        Block::Robot => match first {
            "" => strs(&ROBOT_KEYWORDS, K::PROPERTY),
            _ => Vec::new(),
        },
        Block::Matrix => match first {
            "" => tasks(known),
            _ => Vec::new(),
        },
        Block::Other => Vec::new(),
    }
}

/// The words inside the open call `call` (`dmp`, `dmp_mpc`, `object`, `ft_sensor`, a law).
fn call_words(call: &str, head: &str, known: &Known<'_>) -> Vec<(String, CompletionItemKind)> {
    use CompletionItemKind as K;
    let args = &head[head.rfind('(').map_or(head.len(), |i| i + 1)..];
    let first_arg = !args.contains(',');
    let keys = |ks: &[&str]| -> Vec<(String, K)> {
        ks.iter().map(|k| (format!("{k}:"), K::FIELD)).collect()
    };
    let law_args = |laws: &[(&str, &[&str])]| {
        laws.iter()
            .find(|l| l.0 == call)
            .map(|l| keys(l.1))
            .unwrap_or_default()
    };
    match call {
        "dmp" | "dmp_mpc" if first_arg => {
            let mut out = dmps(known);
            // `grasp.` typed: its parts.
            for (d, _) in dmps(known) {
                for p in words::DMP_PARTS {
                    out.push((format!("{d}.{p}"), K::FIELD));
                }
            }
            out
        }
        "dmp" => keys(&["goal"]),
        "dmp_mpc" => {
            let mut k = vocab::DMP_MPC_ARGS.to_vec();
            k.push("goal");
            keys(&k)
        }
        "object" if first_arg => objects(known),
        "object" => keys(&vocab::OBJECT_ARGS),
        "ft_sensor" => keys(&vocab::FT_SENSOR_KEYS),
        _ if vocab::PHASE_LAWS.iter().any(|l| l.0 == call) => law_args(vocab::PHASE_LAWS),
        _ if vocab::DURATION_LAWS.iter().any(|l| l.0 == call) => law_args(vocab::DURATION_LAWS),
        _ => Vec::new(),
    }
}

/// The name of the innermost call still open at the end of `head`, if any.
fn open_call(head: &str) -> Option<&str> {
    let mut depth = 0i32;
    for (i, c) in head.char_indices().rev() {
        match c {
            ')' => depth += 1,
            '(' if depth == 0 => {
                let name_start =
                    words::after_last(&head[..i], |c| !(c.is_alphanumeric() || c == '_'));
                return Some(&head[name_start..i]);
            }
            '(' => depth -= 1,
            _ => {}
        }
    }
    None
}

fn tasks(known: &Known<'_>) -> Vec<(String, CompletionItemKind)> {
    declared(known, |i| match i {
        ast::Item::Task(t) => Some(t.name.name.clone()),
        _ => None,
    })
    .into_iter()
    .map(|n| (n, CompletionItemKind::VARIABLE))
    .collect()
}

fn dmps(known: &Known<'_>) -> Vec<(String, CompletionItemKind)> {
    declared(known, |i| match i {
        ast::Item::Dmp(d) => Some(d.name.name.clone()),
        _ => None,
    })
    .into_iter()
    .map(|n| (n, CompletionItemKind::VARIABLE))
    .collect()
}

fn declared(known: &Known<'_>, f: impl Fn(&ast::Item) -> Option<String>) -> Vec<String> {
    known
        .ast
        .map(|a| a.items.iter().filter_map(f).collect())
        .unwrap_or_default()
}

fn frames(known: &Known<'_>) -> Vec<(String, CompletionItemKind)> {
    known
        .ast
        .and_then(RobotSource::of)
        .map(|r| {
            r.frames()
                .into_iter()
                .map(|(n, _, _)| (n.to_string(), CompletionItemKind::REFERENCE))
                .collect()
        })
        .unwrap_or_default()
}

fn joints(known: &Known<'_>) -> Vec<(String, CompletionItemKind)> {
    known
        .ast
        .and_then(RobotSource::of)
        .map(|r| {
            r.joints()
                .into_iter()
                .map(|(n, _)| (n.to_string(), CompletionItemKind::REFERENCE))
                .collect()
        })
        .unwrap_or_default()
}

fn objects(known: &Known<'_>) -> Vec<(String, CompletionItemKind)> {
    crate::preflight::scene_objects(known.config.scene)
        .into_iter()
        .map(|o| (o.name, CompletionItemKind::VALUE))
        .collect()
}

/// The innermost open block at the end of `before`, and whether `before` ends inside a comment
/// or a string.
fn scan(before: &str) -> (Block, bool) {
    let b = before.as_bytes();
    let mut stack: Vec<Block> = Vec::new();
    let mut i = 0;
    let mut line_start = 0;
    while i < b.len() {
        match b[i] {
            b'\n' => line_start = i + 1,
            b'/' if b.get(i + 1) == Some(&b'/') => match before[i..].find('\n') {
                Some(n) => {
                    i += n;
                    continue;
                }
                None => return (Block::Other, true),
            },
            b'/' if b.get(i + 1) == Some(&b'*') => match before[i + 2..].find("*/") {
                Some(n) => {
                    i += n + 4;
                    continue;
                }
                None => return (Block::Other, true),
            },
            b'"' => {
                let mut j = i + 1;
                while j < b.len() && b[j] != b'"' && b[j] != b'\n' {
                    j += if b[j] == b'\\' { 2 } else { 1 };
                }
                if j >= b.len() {
                    return (Block::Other, true);
                }
                if b[j] == b'\n' {
                    line_start = j + 1;
                }
                i = j;
            }
            b'{' => {
                let header = before[line_start..i].trim_start();
                let word = header.split_whitespace().next().unwrap_or("");
                stack.push(match word {
                    "task" => Block::Task,
                    "run" => Block::Run,
                    "robot" => Block::Robot,
                    "priority" => Block::Matrix,
                    _ => Block::Other,
                });
            }
            b'}' => {
                stack.pop();
            }
            _ => {}
        }
        i += 1;
    }
    (stack.pop().unwrap_or(Block::Top), false)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(text: &str) -> Vec<String> {
        let (file, _) = taskc_lang::parse(0, text);
        let config = Config::default();
        let known = Known {
            ast: file.as_ref(),
            config: &config,
        };
        let at = text.find('|').unwrap_or(text.len());
        let text = text.replacen('|', "", 1);
        complete(&text, at, &known)
            .1
            .into_iter()
            .map(|i| i.label)
            .collect()
    }

    #[test]
    fn completion_follows_the_context() {
        let head = "use std::tiago\ndmp grasp from \"g.json\"\n";
        assert!(labels(&format!("{head}ta|")).contains(&"task".to_string()));
        let bases = labels(&format!("{head}task a: cart|"));
        assert!(bases.contains(&"cartesian.pose".to_string()), "{bases:?}");
        assert!(labels(&format!("{head}task a: hold_p|")).contains(&"hold_pose".to_string()));
        let body = format!("{head}task a: cartesian.pose {{\n    ");
        assert!(labels(&format!("{body}so|")).contains(&"source".to_string()));
        assert!(labels(&format!("{body}axes world.r|")).contains(&"world.rxryrz".to_string()));
        assert!(labels(&format!("{body}axes joints[arm_|")).contains(&"arm_1_joint".to_string()));
        assert!(labels(&format!("{body}frame |")).contains(&"ee".to_string()));
        assert!(labels(&format!("{body}source dmp(gr|")).contains(&"grasp".to_string()));
        assert!(
            labels(&format!("{body}source dmp(grasp.|")).contains(&"grasp.orientation".to_string())
        );
        assert!(
            labels(&format!("{body}source dmp(grasp.p|")).contains(&"grasp.position".to_string())
        );
        assert!(
            labels(&format!("{body}source dmp_mpc(grasp, h|")).contains(&"horizon:".to_string())
        );
        assert!(labels(&format!("{body}source object(cube|")).contains(&"cube_A".to_string()));
        assert!(labels(&format!("{body}bound velocity 0.5 m/|")).contains(&"m/s".to_string()));
        assert!(labels(&format!("{body}gains D 80, |")).contains(&"K".to_string()));
        assert!(labels(&format!("{body}fe|")).contains(&"feedback".to_string()));
        assert_eq!(
            labels(&format!("{body}feedback |")),
            ["virtual", "physical"]
        );
        assert_eq!(labels(&format!("{body}feedback p|")), ["physical"]);
        assert!(labels(&format!("{body}feedback physical |")).is_empty());
        assert!(labels(&format!("{body}// so|")).is_empty());
        assert!(
            labels(&format!("{head}run {{\n  phase second_order(al|"))
                .contains(&"alpha:".to_string())
        );
        assert!(labels(&format!("{head}run {{\n  phase |")).contains(&"linear".to_string()));
        assert!(labels(&format!("{head}run {{\n  ra|")).contains(&"rate".to_string()));
        assert!(
            labels(&format!("{head}use std::ta|")).contains(&"std::tasks::hold_pose".to_string())
        );
        let tasks =
            format!("{head}task a: posture_damping\ntask b: posture_damping\npriority a > |");
        assert_eq!(labels(&tasks), ["a", "b"]);
    }
}
