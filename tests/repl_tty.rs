//! The interactive `taskc repl` on a pseudo-terminal, driven by `rexpect` (the REPL runs on a
//! pty of its own, as in a terminal; each test waits for the text it expects, 20 s at most,
//! and fails with what the terminal showed). Every session runs `examples/priorities/
//! conflict.task` on the kinematic robot in the empty scene, in a temporary directory with its
//! own `--history` file:
//!
//! - a `run` goes on in the background, paced to the wall clock, while the prompt takes
//!   commands; Ctrl-C stops the run and not the REPL; a multi-line `add` is read until its
//!   braces balance (`...> ` on its continuation lines) and swapped in; Ctrl-D ends the
//!   session (exit status 0); the lines are in the history file;
//! - priorities swapped while the robot runs (the matrix blends to the new one), `undo`,
//!   `save`, `pause`, `load` of the saved file: the same IR as the original's, and the file
//!   checks clean;
//! - bad edits during a run, each an error, leave the IR as it was and the run going;
//! - Tab completes a command and lists the `show` topics and the commands.
//!
//! `rexpect` strips escape sequences but reads bytes as Latin-1, so the needles are ASCII.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use rexpect::process::WaitStatus;
use rexpect::session::{Options, PtySession, spawn_with_options};

/// How long one expected text may take (a slow CI machine takes 10–20 s).
const TIMEOUT_MS: u64 = 20_000;
/// How long a state polled for (a blend's end, the time advancing) may take.
const POLL: Duration = Duration::from_secs(20);
/// The example every session loads.
const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/examples/priorities/conflict.task"
);
/// The prompt, drawn on a line of its own.
const PROMPT: &str = "\n\rtaskc> ";
/// The prompt of an `add` block's next line.
const MORE: &str = "\n\r...> ";

/// A `taskc repl` on a pseudo-terminal, and what its terminal showed; its directory goes when
/// it is dropped (a failed test's too).
struct Term {
    session: PtySession,
    dir: PathBuf,
    /// Everything read so far, escape sequences stripped.
    seen: String,
}

impl Term {
    /// `taskc repl conflict.task` in a fresh temporary directory named after `name`, once its
    /// first prompt is up.
    fn start(name: &str) -> Term {
        let dir =
            std::env::temp_dir().join(format!("taskc-repl-tty-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(EXAMPLE, dir.join("conflict.task")).unwrap();
        let mut command = Command::new(env!("CARGO_BIN_EXE_taskc"));
        command
            .args([
                "repl",
                "conflict.task",
                "--model",
                "kinematic",
                "--scene",
                "empty",
            ])
            .arg("--history")
            .arg(dir.join("history"))
            .current_dir(&dir)
            .env("TERM", "xterm");
        let options = Options::new()
            .timeout_ms(Some(TIMEOUT_MS))
            .strip_ansi_escape_codes(true);
        let session = spawn_with_options(command, options).unwrap();
        let mut term = Term {
            session,
            dir,
            seen: String::new(),
        };
        term.expect("loaded conflict.task: 3 tasks, 8 joints, 500 Hz");
        term.expect(PROMPT);
        term
    }

    /// Waits for `needle`; the text before it.
    fn expect(&mut self, needle: &str) -> String {
        match self.session.exp_string(needle) {
            Ok(before) => {
                self.seen.push_str(&before);
                self.seen.push_str(needle);
                before
            }
            Err(e) => panic!(
                "waiting for {needle:?}: {e}\n--- the terminal so far ---\n{}",
                self.seen
            ),
        }
    }

    /// Types `keys` (a line ends in `\r`, the Enter key).
    fn keys(&mut self, keys: &str) {
        self.session.send(keys).unwrap();
        self.session.flush().unwrap();
    }

    /// Types `line` and Enter at the prompt; the reply, once the next prompt is up.
    fn command(&mut self, line: &str) -> String {
        self.keys(&format!("{line}\r"));
        let shown = self.expect(PROMPT);
        // The line as it was edited (redrawn at each key, on one row), then the reply.
        match shown.split_once('\n') {
            Some((_, reply)) => reply.replace('\r', ""),
            None => panic!("no reply to {line:?}\n{}", self.seen),
        }
    }

    /// Waits for the REPL to end; its exit status.
    fn exit_status(&mut self) -> i32 {
        if let Err(e) = self.session.exp_eof() {
            panic!("the REPL did not end: {e}\n{}", self.seen);
        }
        match self.session.process().wait().unwrap() {
            WaitStatus::Exited(_, code) => code,
            other => panic!("the REPL ended with {other:?}\n{}", self.seen),
        }
    }
}

impl Drop for Term {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.dir).ok();
    }
}

/// The session time of a reply holding `t = X s` (`show status`, a stop).
fn time(reply: &str) -> f64 {
    reply
        .split("t = ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no time in {reply:?}"))
}

/// The matrix of `show priorities`: (row, column) → entry; whether it is mid-blend.
fn matrix(reply: &str) -> (BTreeMap<(String, String), f64>, bool) {
    let mut lines = reply.lines();
    let header: Vec<&str> = lines
        .find(|l| l.starts_with("A "))
        .unwrap_or_else(|| panic!("no matrix in {reply:?}"))
        .split_whitespace()
        .skip(1)
        .collect();
    let mut out = BTreeMap::new();
    let mut blending = false;
    for line in lines {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["(blending)"] => blending = true,
            [row, entries @ ..] if entries.len() == header.len() => {
                for (column, x) in header.iter().zip(entries) {
                    let x = x
                        .parse()
                        .unwrap_or_else(|_| panic!("{line:?} in {reply:?}"));
                    out.insert((row.to_string(), column.to_string()), x);
                }
            }
            _ => {}
        }
    }
    assert_eq!(out.len(), header.len() * header.len(), "{reply:?}");
    (out, blending)
}

/// The entry of `row` over `column`.
fn entry(m: &BTreeMap<(String, String), f64>, row: &str, column: &str) -> f64 {
    m[&(row.to_string(), column.to_string())]
}

/// `show priorities` until `done` holds of a matrix no longer blending (at most [`POLL`]).
fn priorities_until(
    term: &mut Term,
    done: impl Fn(&BTreeMap<(String, String), f64>) -> bool,
) -> BTreeMap<(String, String), f64> {
    let start = Instant::now();
    loop {
        let (m, blending) = matrix(&term.command("show priorities"));
        if !blending && done(&m) {
            return m;
        }
        assert!(
            start.elapsed() < POLL,
            "the priorities did not get there: {m:?}\n{}",
            term.seen
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// `show status` until the session time is past `t` (at most [`POLL`]); that time.
fn time_past(term: &mut Term, t: f64) -> f64 {
    let start = Instant::now();
    loop {
        let now = time(&term.command("show status"));
        if now > t {
            return now;
        }
        assert!(
            start.elapsed() < POLL,
            "the time stays at {now} s\n{}",
            term.seen
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn a_background_run_takes_commands_ctrl_c_stops_it_and_ctrl_d_ends() {
    let mut term = Term::start("run");
    term.keys("run 10s\r");
    let asked = Instant::now();
    term.expect("running to t = 10.000 s (`pause` or Ctrl-C stops it)");
    let started = Instant::now();
    term.expect(PROMPT);
    // The prompt answers while the robot runs.
    let tasks = term.command("show tasks");
    assert!(tasks.contains("task b: cartesian.position"), "{tasks}");
    // A second of the run, as `show status` tells.
    time_past(&mut term, 1.0);

    // Ctrl-C stops the run, at the time the wall clock says.
    let stop = Instant::now();
    term.session.send_control('c').unwrap();
    term.expect("run stopped at t = ");
    let at = term.expect(" s");
    let stopped = Instant::now();
    term.expect(PROMPT);
    let at_s: f64 = at.trim().parse().unwrap();
    let (least, most) = (
        (stop - started).as_secs_f64(),
        (stopped - asked).as_secs_f64(),
    );
    // (The REPL's clock is read at its last tick before the key: a busy machine may nap it.)
    assert!(
        least - 0.25 <= at_s && at_s <= most + 0.01,
        "stopped at {at_s} s, {least}..{most} s of wall time into the run\n{}",
        term.seen
    );
    // The REPL goes on, the robot stays where it stopped.
    let status = term.command("show status");
    assert!(status.starts_with(&format!("t = {at} s")), "{status}");
    assert!(status.contains("a            error"), "{status}");

    // A block is read until its braces balance, then swapped in as one edit (a task in no
    // priority is refused, so its last line puts it in the hierarchy too).
    term.keys("add task c: posture_damping {\r");
    term.expect(MORE);
    term.keys("level 1\r");
    term.expect(MORE);
    let reply = term.command("} priority c > rest");
    assert!(
        reply.contains(&format!("swapped in at t = {at} s: 3 of 4 tasks kept")),
        "{reply}"
    );
    let tasks = term.command("show tasks");
    assert!(
        tasks.contains("task c: posture_damping  (disabled)"),
        "{tasks}"
    );

    // Ctrl-D ends the session; every command succeeded.
    term.session.send_control('d').unwrap();
    let dir = term.dir.clone();
    assert_eq!(term.exit_status(), 0);
    let history = std::fs::read_to_string(dir.join("history")).unwrap();
    for line in [
        "run 10s",
        "show tasks",
        "show status",
        "add task c: posture_damping {",
        "level 1",
        "} priority c > rest",
    ] {
        assert!(
            history.contains(line),
            "{line:?} not in the history:\n{history}"
        );
    }
}

#[test]
fn priorities_swapped_while_running_blend_undo_and_the_saved_file_loads_the_same() {
    let mut term = Term::start("swap");
    let ir = term.command("show ir");
    assert!(ir.contains("priority matrix A"), "{ir}");
    // The file's `priority a ~ b : 0.5`: b half in a's null space.
    let (original, _) = matrix(&term.command("show priorities"));
    assert_eq!(entry(&original, "b", "a"), 0.5);
    assert_eq!(entry(&original, "a", "b"), 0.0);

    // Long enough not to end before `pause` on a slow machine.
    let reply = term.command("run 20s");
    assert!(reply.contains("running to t = 20.000 s"), "{reply}");
    let t0 = time_past(&mut term, 0.0);
    // Reversed: a half in b's null space.
    let reply = term.command("priority b ~ a : 0.5; priority a > rest; priority b > rest");
    assert!(reply.contains("swapped in at t = "), "{reply}");
    assert!(reply.contains("priorities blended over 0.500 s"), "{reply}");
    // Mid-blend, the matrix is between the two (the blend's logistic path leaves 0 slowly, so
    // poll until the two-decimal print shows it).
    let start = Instant::now();
    loop {
        let (moving, blending) = matrix(&term.command("show priorities"));
        assert!(
            blending,
            "the blend ended unseen: {moving:?}\n{}",
            term.seen
        );
        if entry(&moving, "a", "b") > 0.0 {
            assert!(entry(&moving, "b", "a") < 0.5, "{moving:?}");
            break;
        }
        assert!(start.elapsed() < POLL, "{moving:?}\n{}", term.seen);
        std::thread::sleep(Duration::from_millis(20));
    }
    let swapped = priorities_until(&mut term, |m| entry(m, "a", "b") == 0.5);
    assert_eq!(entry(&swapped, "b", "a"), 0.0);
    let t1 = time_past(&mut term, t0);

    // Undone, the file's priorities blend back.
    let reply = term.command("undo");
    assert!(reply.contains("swapped in at t = "), "{reply}");
    let back = priorities_until(&mut term, |m| entry(m, "b", "a") == 0.5);
    assert_eq!(back, original);
    time_past(&mut term, t1);

    let reply = term.command("save out.task");
    assert!(reply.contains("saved out.task"), "{reply}");
    let reply = term.command("pause");
    assert!(reply.contains("paused at t = "), "{reply}");
    let reply = term.command("load out.task");
    assert!(
        reply.contains("loaded out.task: 3 tasks, 8 joints, 500 Hz"),
        "{reply}"
    );
    assert_eq!(term.command("show ir"), ir);
    assert!(term.command("show status").starts_with("t = 0.000 s"));

    term.keys("quit\r");
    let dir = term.dir.clone();
    assert_eq!(term.exit_status(), 0);
    // The saved file checks clean on its own.
    let check = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args([
            "check",
            "out.task",
            "--scene",
            "empty",
            "--model",
            "kinematic",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let saved = std::fs::read_to_string(dir.join("out.task")).unwrap();
    assert!(saved.contains("priority a ~ b : 0.5"), "{saved}");
}

#[test]
fn bad_edits_while_running_are_errors_and_change_nothing() {
    let mut term = Term::start("bad");
    let ir = term.command("show ir");
    let reply = term.command("run 30s");
    assert!(reply.contains("running to t = 30.000 s"), "{reply}");
    let mut t = time_past(&mut term, 0.0);
    for (line, error) in [
        ("set nosuch gains D 1", "error[task::repl::unknown_task]"),
        ("remove nosuch", "error[task::repl::unknown_task]"),
        ("priority a > b > a", "error[task::ir::priority_cycle]"),
        ("priority a > nosuch", "error[task::ir::unknown_name]"),
        ("priority b > a", "error[task::ir::unprioritized_task]"),
        ("set a gains D -1", "error[task::ir::negative_gain]"),
        ("set a frobnicate 3", "error[task::syntax::unexpected]"),
        ("level a 2", "error[task::ir::soft_level_out_of_range]"),
        (
            "set b frame nosuch",
            "error[task::ir::unknown_name]: unknown frame",
        ),
        ("run -1s", "error: duration `-1s` must be a positive time"),
    ] {
        let reply = term.command(line);
        assert!(reply.contains(error), "{line}: {reply}");
    }
    // A block in no priority: refused, at the typed line.
    term.keys("add task c: joint.position {\r");
    term.expect(MORE);
    term.keys("axes joints.all\r");
    term.expect(MORE);
    let reply = term.command("}");
    assert!(
        reply.contains("error[task::ir::unprioritized_task]: the task `c`"),
        "{reply}"
    );
    assert!(reply.contains("<input>:1:10"), "{reply}");
    let reply = term.command("undo");
    assert!(reply.contains("nothing to undo"), "{reply}");

    // Nothing changed, and the run goes on.
    assert_eq!(term.command("show ir"), ir);
    for _ in 0..2 {
        t = time_past(&mut term, t);
    }
    let reply = term.command("pause");
    assert!(reply.contains("paused at t = "), "{reply}");
    term.keys("quit\r");
    // A command failed: exit status 1.
    assert_eq!(term.exit_status(), 1);
}

#[test]
fn tab_completes_a_command_and_lists_the_candidates() {
    let mut term = Term::start("tab");
    // `sh` Tab completes to `show`; after a space, Tab Tab lists the topics.
    term.keys("sh\t \t\t");
    let listed = term.expect(PROMPT);
    let topics: Vec<&str> = listed
        .lines()
        .last()
        .unwrap_or_default()
        .split_whitespace()
        .collect();
    assert_eq!(
        topics,
        ["tasks", "priorities", "ir", "status", "task", "spec"],
        "{listed:?}"
    );
    // The line is still `show `: `pr` Tab completes the topic.
    let reply = term.command("pr\t");
    assert!(reply.starts_with("A        a     b  rest"), "{reply}");
    // `re` Tab Tab: the commands that start so.
    term.keys("re\t\t");
    let listed = term.expect(PROMPT);
    let commands: Vec<&str> = listed
        .lines()
        .last()
        .unwrap_or_default()
        .split_whitespace()
        .collect();
    assert_eq!(
        commands,
        ["reload", "reset", "remove", "redo"],
        "{listed:?}"
    );
    // Ctrl-U empties the line; Tab Tab on it lists every command.
    term.keys("\u{15}\t\t");
    let listed = term.expect(PROMPT);
    for command in ["load", "run", "show", "priority", "undo", "save", "quit"] {
        assert!(
            listed.split_whitespace().any(|w| w == command),
            "{command} not in {listed:?}"
        );
    }
    term.keys("quit\r");
    assert_eq!(term.exit_status(), 0);
}

#[test]
fn a_load_during_a_run_starts_the_new_robot_at_zero() {
    let mut term = Term::start("load");
    let reply = term.command("run 10s");
    assert!(reply.contains("running to t = 10.000 s"), "{reply}");
    time_past(&mut term, 1.0);
    let reply = term.command("load conflict.task");
    assert!(
        reply.contains("the run stops for the new robot") && reply.contains("loaded conflict.task"),
        "{reply}"
    );
    let t = time(&term.command("show status"));
    assert!(t < 0.5, "the new robot is at t = {t} s just after its load");
    // So does `reset`.
    let reply = term.command("run 10s");
    assert!(reply.contains("running to t = 10.000 s"), "{reply}");
    time_past(&mut term, 1.0);
    let reply = term.command("reset");
    assert!(reply.contains("the run stops for the new robot"), "{reply}");
    let t = time(&term.command("show status"));
    assert!(t < 0.5, "the robot is at t = {t} s just after its reset");
    term.keys("quit\r");
    assert_eq!(term.exit_status(), 0);
}

#[test]
fn a_pasted_add_block_is_read_whole() {
    let mut term = Term::start("paste");
    term.keys("add task c: posture_damping {\rlevel 1\r} priority c > rest\r");
    term.expect("swapped in at t = ");
    term.expect(PROMPT);
    let tasks = term.command("show tasks");
    assert!(
        tasks.contains("task c: posture_damping  (disabled)"),
        "{tasks}"
    );
    term.keys("quit\r");
    assert_eq!(term.exit_status(), 0);
}
