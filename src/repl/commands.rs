//! The REPL's commands: one typed line (an `add` block may span lines) in, the text to show
//! out. Edits become new texts of the spec ([`super::edit`]) that the [`Session`] checks and
//! swaps in; nothing here prints.

use std::path::{Path, PathBuf};

use taskc_lang::{Diagnostic, Span, render};

use super::edit;
use super::session::{Job, Kind, Options, Prepared, Refused, Session, Typed};
use super::show;

/// What a line gave.
#[derive(Debug, Default)]
pub struct Reply {
    /// What to show (each line ends in a newline).
    pub text: String,
    /// The line was `quit`.
    pub quit: bool,
    /// The command failed (an edit refused, a bad argument).
    pub failed: bool,
}

impl Reply {
    pub(super) fn text(text: impl Into<String>) -> Reply {
        let mut text = text.into();
        if !text.is_empty() && !text.ends_with('\n') {
            text.push('\n');
        }
        Reply {
            text,
            ..Reply::default()
        }
    }

    pub(super) fn failed(text: impl Into<String>) -> Reply {
        Reply {
            failed: true,
            ..Reply::text(text)
        }
    }
}

/// Every command, for `help`.
pub const HELP: &str = "\
load FILE            load a .task file and build its robot (replaces the session)
reload               read the loaded file again and swap it in as an edit
run [DURATION]       run for DURATION (e.g. 2s, 500ms; default the spec's run duration)
pause                stop a background run (scripted mode runs synchronously)
step [N]             run N ticks (default 1)
reset                rebuild the robot at the start and the running spec's plan
show tasks           the tasks, their types and levels
show priorities      the priority matrix as it runs (mid-blend too)
show ir              the running IR
show status          time, each task's error and rank, active bounds and limits, tick time
show task NAME       the task's declaration
show spec            the running spec, formatted
priority …           the whole hierarchy, replacing every priority statement (`;` between)
level TASK X         set the task's own level (0 full strength … 1 off)
set TASK PROPERTY …  set a property in .task syntax, e.g. `set reach gains D 60`
enable TASK          remove the task's level (full strength), blended
disable TASK         set the task's level to 1 (off), blended
add task …{…}        add a task block (lines are read until the braces balance)
remove TASK          remove a task (and it from the priority chains)
undo, redo           step back or forward through the edits
save FILE            write the running spec, formatted
log FILE, log off    start (or end) a CSV log of every tick, as `taskc run --log` writes
plot [TASK] [--dir DIR]
                     write the figures of `taskc run --plot` (only TASK's, with TASK) of
                     what ran since the last load or reset into DIR (taskc-repl-plots)
help                 this list
quit                 end the session
";

/// What a line starts: a reply now, or an edit to check and synthesize ([`Job::prepare`], on
/// any thread) and then [`Repl::finish`].
pub enum Step {
    /// The command is done.
    Reply(Reply),
    /// An edit (or undo, redo, reload) to prepare.
    Job(Box<Job>),
}

/// A REPL: the options of the robot to build and the session, once a spec is loaded.
pub struct Repl {
    opts: Options,
    pub(super) session: Option<Session>,
}

/// The words of `line` with their byte offsets.
fn words(line: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in line.char_indices() {
        match (c.is_whitespace(), start) {
            (true, Some(s)) => {
                out.push((s, &line[s..i]));
                start = None;
            }
            (false, None) => start = Some(i),
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, &line[s..]));
    }
    out
}

/// The text of `line` after its first `n` words.
fn rest(line: &str, n: usize) -> &str {
    let w = words(line);
    match w.get(n) {
        Some(&(at, _)) => line[at..].trim_end(),
        None => "",
    }
}

impl Repl {
    /// A REPL with nothing loaded.
    pub fn new(opts: Options) -> Repl {
        Repl {
            opts,
            session: None,
        }
    }

    /// Loads the file at `path`.
    pub fn load(&mut self, path: &Path) -> Reply {
        let text = match crate::files::read_spec(path) {
            Ok(t) => t,
            Err(e) => return Reply::failed(format!("error: {e}")),
        };
        match Session::load(self.opts.clone(), path, &text) {
            Ok((s, warnings)) => {
                let message = format!(
                    "{warnings}loaded {}: {} tasks, {} joints, {} Hz",
                    path.display(),
                    s.program().tasks.len(),
                    s.program().dof,
                    (1.0 / s.runner().controller().dt()).round()
                );
                self.session = Some(s);
                Reply::text(message)
            }
            Err(e) => Reply::failed(e),
        }
    }

    /// What tab completion offers now: the running spec's tasks and the scene's objects.
    pub fn words(&self) -> super::complete::Words {
        super::complete::Words {
            tasks: self
                .session
                .iter()
                .flat_map(|s| s.program().tasks.iter().map(|t| t.name.clone()))
                .collect(),
            objects: self
                .opts
                .scene
                .cubes()
                .into_iter()
                .map(|(name, _)| name.to_string())
                .collect(),
        }
    }

    /// The session, once a spec is loaded.
    pub(super) fn session_mut(&mut self) -> Option<&mut Session> {
        self.session.as_mut()
    }

    /// Runs one command (a whole `add` block for `add`) here and now: an edit is prepared on
    /// this thread.
    pub fn execute(&mut self, line: &str) -> Reply {
        match self.begin(line) {
            Step::Reply(r) => r,
            Step::Job(job) => self.finish(job.prepare()),
        }
    }

    /// Swaps in an edit [`begin`](Repl::begin) started, once prepared.
    pub fn finish(&mut self, prepared: Result<Prepared, Refused>) -> Reply {
        match self.session.as_mut() {
            Some(s) => done(s.commit(prepared)),
            None => Reply::failed("internal: the edit's session is gone"),
        }
    }

    /// Starts one command: commands that do not edit run now; an edit is checked and
    /// synthesized by its [`Job`].
    pub fn begin(&mut self, line: &str) -> Step {
        let w = words(line);
        let Some(&(_, command)) = w.first() else {
            return Step::Reply(Reply::default());
        };
        let job = |j: Result<Job, Refused>| match j {
            Ok(j) => Step::Job(Box::new(j)),
            Err(e) => Step::Reply(Reply::failed(e)),
        };
        if let Some(s) = self.session.as_mut() {
            match command {
                "undo" => return job(s.undo_job()),
                "redo" => return job(s.redo_job()),
                "reload" => {
                    return job(crate::files::read_spec(&s.path)
                        .map_err(|e| format!("error: {e}"))
                        .map(|text| s.job(&text, None, Kind::Edit)));
                }
                "remove" | "set" | "level" | "enable" | "disable" | "priority" | "add" => {
                    return match edit_job(s, line, &w) {
                        Ok(j) => Step::Job(Box::new(j)),
                        Err(r) => Step::Reply(r),
                    };
                }
                _ => {}
            }
        }
        Step::Reply(self.run_command(line, &w, command))
    }

    /// A command that does not edit the spec.
    fn run_command(&mut self, line: &str, w: &[(usize, &str)], command: &str) -> Reply {
        let arg = |i: usize| w.get(i).map(|x| x.1);
        match command {
            "help" => return Reply::text(HELP),
            "quit" | "exit" => {
                return Reply {
                    quit: true,
                    ..Reply::default()
                };
            }
            "load" => {
                return match arg(1) {
                    Some(file) => self.load(&PathBuf::from(file)),
                    None => Reply::failed("usage: load FILE"),
                };
            }
            _ => {}
        }
        let Some(s) = self.session.as_mut() else {
            return Reply::failed("no spec is loaded: `load FILE` first");
        };
        match command {
            "run" => match run_seconds(s, arg(1)).and_then(|d| s.run_for(d)) {
                Ok(_) => Reply::text(with_notes(s, format!("t = {:.3} s", s.time()))),
                Err(e) => Reply::failed(with_notes(s, format!("error: {e}"))),
            },
            "step" => {
                let n = match arg(1).map(str::parse::<u64>) {
                    None => 1,
                    Some(Ok(n)) => n,
                    Some(Err(_)) => return Reply::failed("usage: step [N], N a whole number"),
                };
                for _ in 0..n {
                    if let Err(e) = s.tick() {
                        return Reply::failed(with_notes(s, format!("error: {e}")));
                    }
                }
                Reply::text(with_notes(s, format!("t = {:.3} s", s.time())))
            }
            "pause" => Reply::text("nothing runs in the background (scripted mode)"),
            "reset" => {
                let (path, text) = (s.path.clone(), s.text.clone());
                let (undo, redo) = (std::mem::take(&mut s.undo), std::mem::take(&mut s.redo));
                match Session::load(self.opts.clone(), &path, &text) {
                    Ok((mut fresh, _)) => {
                        fresh.undo = undo;
                        fresh.redo = redo;
                        self.session = Some(fresh);
                        Reply::text("reset to t = 0")
                    }
                    Err(e) => Reply::failed(e),
                }
            }
            "plot" => super::plot::command(s, line, w),
            "show" => show::show(s, &w[1..].iter().map(|x| x.1).collect::<Vec<_>>()),
            "log" => match arg(1) {
                None | Some("off") => match s.log_stop() {
                    Ok(Some(file)) => Reply::text(format!("the log {file} is written")),
                    Ok(None) => Reply::text("no log is being written"),
                    Err(e) => Reply::failed(format!("error: {e}")),
                },
                Some(file) => match s.log_start(Path::new(file)) {
                    Ok(m) => Reply::text(m),
                    Err(e) => Reply::failed(format!("error: {e}")),
                },
            },
            "save" => match arg(1) {
                Some(file) => match std::fs::write(file, s.text()) {
                    Ok(()) => Reply::text(format!("saved {file}")),
                    Err(e) => Reply::failed(format!("error: {file}: cannot write: {e}")),
                },
                None => Reply::failed("usage: save FILE"),
            },
            _ => Reply::failed(format!(
                "unknown command `{command}`: `help` lists the commands"
            )),
        }
    }
}

/// How long `run [DURATION]` runs: DURATION, else the spec's `run { duration … }`.
pub(super) fn run_seconds(s: &Session, duration: Option<&str>) -> Result<f64, String> {
    match duration {
        Some(d) => crate::sim::parse_positive_duration(d),
        None => {
            s.program().run.duration_s.ok_or_else(|| {
                "the spec has no `run { duration … }`: give `run DURATION`".to_string()
            })
        }
    }
}

/// `reply` after what happened during the ticks ([`Session::take_notes`]).
fn with_notes(s: &mut Session, reply: String) -> String {
    let mut notes = s.take_notes();
    notes.push(reply);
    notes.join("\n")
}

/// The reply of an edit, undo or redo.
fn done(result: Result<String, String>) -> Reply {
    match result {
        Ok(m) => Reply::text(m),
        Err(e) => Reply::failed(e),
    }
}

/// `no task NAME`, at the name in the line as typed.
pub(super) fn unknown_task(s: &Session, line: &str, at: usize, name: &str) -> Reply {
    let (ast, _) = taskc_lang::parse(0, s.text());
    let names = ast
        .as_ref()
        .map(|f| edit::task_names(f).join(", "))
        .unwrap_or_default();
    let d = Diagnostic::error(
        "task::repl::unknown_task",
        format!("the spec has no task `{name}`"),
        Span::new(0, at as u32, (at + name.len()) as u32),
    )
    .with_label("not a task of the running spec")
    .with_help(format!("its tasks are: {names}"));
    Reply::failed(render(&[d], "<input>", line))
}

/// The job of a command that edits the spec, or why there is none.
fn edit_job(s: &Session, line: &str, w: &[(usize, &str)]) -> Result<Job, Reply> {
    let command = w[0].1;
    let Some(file) = taskc_lang::parse(0, s.text()).0 else {
        return Err(Reply::failed("internal: the running spec does not parse"));
    };
    let text = s.text().to_string();
    // Where the typed text is in the line: its offset and length.
    let mut typed: Option<(usize, usize)> = None;
    let usage = |u: &str| Err(Reply::failed(format!("usage: {u}")));
    let edited = match command {
        // `priority a > b; priority b > rest`: every statement of the hierarchy, one line.
        "priority" => {
            let statements = line.trim().replace(';', "\n");
            let line_at = line.len() - line.trim_start().len();
            typed = Some((line_at, statements.len()));
            edit::replace_priorities(&text, &file, &statements)
        }
        "add" => {
            let item = rest(line, 1);
            if item.is_empty() {
                return usage("add task NAME: TYPE { … }");
            }
            typed = Some((w[1].0, item.len()));
            edit::add_item(&text, &file, item)
        }
        "remove" | "set" | "level" | "enable" | "disable" => {
            let Some(&(at, name)) = w.get(1) else {
                return usage(&format!("{command} TASK …"));
            };
            let Some(task) = edit::task(&file, name) else {
                return Err(unknown_task(s, line, at, name));
            };
            match command {
                "remove" => {
                    if edit::task_names(&file).len() == 1 {
                        return Err(Reply::failed(format!(
                            "error: `{name}` is the spec's last task; a spec needs one (add another first)"
                        )));
                    }
                    edit::remove_task(&text, &file, name)
                }
                "set" => {
                    let property = rest(line, 2);
                    if property.is_empty() {
                        return usage("set TASK PROPERTY …, e.g. `set reach gains D 60`");
                    }
                    typed = Some((w[2].0, property.len()));
                    edit::set_property(&text, task, &edit::key_of(property), Some(property))
                }
                "level" => {
                    let Some(x) = w.get(2).map(|x| x.1) else {
                        return usage("level TASK X");
                    };
                    edit::set_property(&text, task, "level", Some(&format!("level {x}")))
                }
                "disable" => edit::set_property(&text, task, "level", Some("level 1")),
                _ => edit::set_property(&text, task, "level", None),
            }
        }
        _ => {
            return Err(Reply::failed(format!(
                "unknown command `{command}`: `help` lists the commands"
            )));
        }
    };
    let typed = match (typed, edited.typed_at) {
        (Some((line_at, len)), Some(at)) => Some(Typed {
            at,
            len,
            line: line.to_string(),
            line_at,
        }),
        _ => None,
    };
    Ok(s.job(&edited.text, typed, Kind::Edit))
}
