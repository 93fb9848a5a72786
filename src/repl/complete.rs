//! Tab completion and hints of the interactive prompt: commands, `show` topics, the running
//! spec's task names, task properties, source forms, the standard library's task templates and
//! the scene's objects (the language's words from [`crate::words`], shared with `taskc lsp`). The words come from the session after every command
//! ([`Repl::words`](super::commands::Repl::words)); the prompt's thread reads them through a shared [`Shared`].

use std::sync::{Arc, Mutex};

use rustyline::completion::{Completer, FilenameCompleter, Pair};
use rustyline::highlight::Highlighter;
use rustyline::hint::Hinter;
use rustyline::validate::Validator;
use rustyline::{Context, Helper};
use taskc_lang::ast::TASK_KEYWORDS;

use super::commands::HELP;
use crate::words;

/// Every command word.
const COMMANDS: [&str; 23] = [
    "load", "reload", "run", "pause", "step", "reset", "show", "watch", "priority", "level", "set",
    "enable", "disable", "add", "remove", "undo", "redo", "save", "log", "plot", "help", "quit",
    "exit",
];
/// What `show` shows.
const TOPICS: [&str; 6] = ["tasks", "priorities", "ir", "status", "task", "spec"];
/// The words of the running session that completion offers.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Words {
    /// The running spec's tasks.
    pub tasks: Vec<String>,
    /// The scene's objects.
    pub objects: Vec<String>,
}

/// Words shared between the control thread (which updates them) and the prompt.
pub type Shared = Arc<Mutex<Words>>;

/// The prompt's helper.
pub struct ReplHelper {
    words: Shared,
    files: FilenameCompleter,
}

impl ReplHelper {
    /// A helper offering `words`.
    pub fn new(words: Shared) -> Self {
        ReplHelper {
            words,
            files: FilenameCompleter::new(),
        }
    }

    fn words(&self) -> Words {
        self.words.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}

/// The candidates for the word ending at `pos` of `line`: the word's start and the words.
pub fn candidates(line: &str, pos: usize, words: &Words) -> (usize, Vec<String>) {
    let before = &line[..pos];
    // After the last separator, whatever its width in bytes (a non-ASCII space).
    let start = words::after_last(before, |c| c.is_whitespace() || c == '(' || c == ',');
    let partial = &before[start..];
    let done: Vec<&str> = before[..start].split_whitespace().collect();
    let tasks = || words.tasks.iter().map(String::as_str).collect::<Vec<_>>();
    let pool: Vec<&str> = match done.as_slice() {
        [] => COMMANDS.to_vec(),
        ["show"] => TOPICS.to_vec(),
        ["show", "task"]
        | ["set" | "level" | "enable" | "disable" | "remove"]
        | ["priority", ..] => tasks(),
        ["plot"] | ["plot", "--dir", _] => tasks().into_iter().chain(["--dir"]).collect(),
        ["plot", t] if *t != "--dir" => vec!["--dir"],
        ["set", _] => TASK_KEYWORDS.to_vec(),
        ["set", _, "feedback"] => words::FEEDBACK_KINDS.to_vec(),
        ["set", _, "source", ..] if before.contains("object(") && !before.ends_with(')') => {
            words.objects.iter().map(String::as_str).collect()
        }
        ["set", _, "source", ..] => words::SOURCES.to_vec(),
        ["add", "task", name] if name.ends_with(':') => words::task_bases(),
        _ => Vec::new(),
    };
    let found = pool
        .into_iter()
        .filter(|w| w.starts_with(partial) && *w != partial)
        .map(str::to_string)
        .collect();
    (start, found)
}

/// The hint after `line`: the rest of a command's usage while its name is typed (`se` → `t TASK
/// PROPERTY …`), its arguments once the name and a space are typed.
pub fn hint(line: &str) -> Option<String> {
    if line.is_empty() || line.contains('\n') {
        return None;
    }
    let usage = |cmd: &str| {
        HELP.lines()
            .find(|l| l.split_whitespace().next() == Some(cmd))
            .map(|l| l.split("  ").next().unwrap_or(l).trim_end().to_string())
    };
    let first = line.split_whitespace().next()?;
    if !line.contains(' ') {
        let matching: Vec<&&str> = COMMANDS.iter().filter(|c| c.starts_with(first)).collect();
        return match matching.as_slice() {
            [one] => usage(one).and_then(|u| u.strip_prefix(first).map(str::to_string)),
            _ => None,
        };
    }
    // The command and a space, nothing else yet: its arguments.
    if line.trim_end() == first && line.ends_with(' ') {
        let u = usage(first)?;
        let args = u.strip_prefix(first)?.trim_start();
        return (!args.is_empty()).then(|| args.to_string());
    }
    None
}

impl Completer for ReplHelper {
    type Candidate = Pair;

    fn complete(
        &self,
        line: &str,
        pos: usize,
        ctx: &Context<'_>,
    ) -> rustyline::Result<(usize, Vec<Pair>)> {
        let first = line.split_whitespace().next();
        if matches!(first, Some("load" | "save" | "log")) && line[..pos].contains(' ') {
            return self.files.complete(line, pos, ctx);
        }
        // `plot … --dir DIR`: the folder.
        let before: Vec<&str> = line[..pos].split_whitespace().collect();
        let typing = !line[..pos].ends_with(char::is_whitespace);
        let dir_at = before.len().saturating_sub(usize::from(typing) + 1);
        if first == Some("plot") && before.get(dir_at) == Some(&"--dir") && dir_at > 0 {
            return self.files.complete(line, pos, ctx);
        }
        let (start, found) = candidates(line, pos, &self.words());
        Ok((
            start,
            found
                .into_iter()
                .map(|w| Pair {
                    display: w.clone(),
                    replacement: w,
                })
                .collect(),
        ))
    }
}

impl Hinter for ReplHelper {
    type Hint = String;

    fn hint(&self, line: &str, pos: usize, _ctx: &Context<'_>) -> Option<String> {
        if pos < line.len() {
            return None;
        }
        hint(line)
    }
}

impl Highlighter for ReplHelper {}
impl Validator for ReplHelper {}
impl Helper for ReplHelper {}

#[cfg(test)]
mod tests {
    use super::*;

    fn words() -> Words {
        Words {
            tasks: vec!["reach".into(), "rest".into(), "align".into()],
            objects: vec!["cube_A".into()],
        }
    }

    fn complete(line: &str) -> Vec<String> {
        candidates(line, line.len(), &words()).1
    }

    #[test]
    fn commands_topics_tasks_and_properties_complete() {
        assert_eq!(complete("pr"), ["priority"]);
        assert_eq!(complete("re"), ["reload", "reset", "remove", "redo"]);
        assert_eq!(complete("show p"), ["priorities"]);
        assert_eq!(complete("show task r"), ["reach", "rest"]);
        assert_eq!(complete("set re"), ["reach", "rest"]);
        assert_eq!(complete("set reach ga"), ["gains"]);
        assert_eq!(complete("set reach st"), ["stiffness"]);
        assert_eq!(complete("set reach sp"), ["spring"]);
        assert_eq!(complete("set reach fe"), ["feedback"]);
        assert_eq!(complete("set reach feedback p"), ["physical"]);
        assert_eq!(complete("priority reach > al"), ["align"]);
        assert_eq!(complete("set reach source dmp_"), ["dmp_mpc("]);
        assert_eq!(complete("set reach source object(cu"), ["cube_A"]);
        assert_eq!(
            complete("add task t: hold_p"),
            ["hold_pose", "hold_position"]
        );
        assert!(complete("undo x").is_empty());
        assert_eq!(complete("plot r"), ["reach", "rest"]);
        assert_eq!(complete("plot -"), ["--dir"]);
        assert_eq!(complete("plot reach "), ["--dir"]);
        assert!(complete("plot --dir ").is_empty());
        // The word starts after the last space.
        assert_eq!(candidates("set re", 6, &words()).0, 4);
    }

    #[test]
    fn hints_show_the_usage() {
        assert_eq!(hint("se").as_deref(), Some("t TASK PROPERTY …"));
        assert_eq!(hint("set ").as_deref(), Some("TASK PROPERTY …"));
        assert_eq!(hint("level ").as_deref(), Some("TASK X"));
        assert_eq!(hint("pl").as_deref(), Some("ot [TASK] [--dir DIR]"));
        assert_eq!(hint("plot ").as_deref(), Some("[TASK] [--dir DIR]"));
        assert_eq!(hint("re"), None, "several commands match");
        assert_eq!(hint("set reach "), None);
        assert_eq!(hint(""), None);
    }
}
