//! The interactive `taskc repl`: a rustyline prompt (history in a file, `add` blocks over
//! lines) on a reader thread, and the control loop on this one. `run [DURATION]` runs in the
//! background, paced to the wall clock × `--speed`, while the prompt takes commands, which run
//! between two ticks; an edit is checked and synthesized on a worker thread while the robot
//! moves on, and swapped in at the first tick boundary after it is ready. `pause` or Ctrl-C
//! stops the run (not the REPL); Ctrl-D or `quit` ends it.
//! Only the reader thread edits the terminal's line. What the run reports while a prompt is up
//! ("run done") is printed on a line of its own; the prompt is redrawn at the next key.
//! (rustyline's external printer is not used: with it, keys that arrive together — a paste, a
//! fast typist, `tmux send-keys` — were shown and acted on only at the next key.)

use std::path::PathBuf;
use std::sync::mpsc::{self, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rustyline::error::ReadlineError;
use rustyline::history::FileHistory;
use rustyline::{CompletionType, Config, Editor};

use super::commands::{Repl, Step, run_seconds};
use super::complete::{ReplHelper, Shared};
use super::edit;
use super::session::{Prepared, Refused};

/// What the reader thread read.
enum Input {
    /// A command (an `add` block whole).
    Line(String),
    /// Ctrl-C at the prompt.
    Interrupt,
    /// Ctrl-D, or the terminal is gone.
    Eof,
}

/// A run in the background: from `start_tick` at `start`, to `until` ticks.
struct Background {
    start: Instant,
    start_tick: u64,
    until: u64,
}

/// The ticks due `elapsed` seconds of wall time into a run paced at `speed` × real time with
/// period `dt`.
pub fn due_ticks(elapsed: f64, speed: f64, dt: f64) -> u64 {
    (elapsed * speed / dt).floor().max(0.0) as u64
}

/// Runs the interactive REPL until `quit` or Ctrl-D. Whether every command succeeded.
pub fn run(repl: &mut Repl, speed: f64, history: PathBuf) -> Result<bool, String> {
    // Tab completes the common prefix; a second Tab lists the candidates.
    let config = Config::builder()
        .completion_type(CompletionType::List)
        .build();
    let mut editor: Editor<ReplHelper, FileHistory> =
        Editor::with_config(config).map_err(|e| format!("cannot open the terminal: {e}"))?;
    let words: Shared = Arc::new(Mutex::new(repl.words()));
    editor.set_helper(Some(ReplHelper::new(Arc::clone(&words))));
    let _ = editor.load_history(&history);
    let (tx, rx) = mpsc::channel::<Input>();
    let (ack, acked) = mpsc::channel::<()>();
    let reader = std::thread::spawn(move || {
        loop {
            let mut block = String::new();
            let input = loop {
                let prompt = if block.is_empty() { "taskc> " } else { "...> " };
                match editor.readline(prompt) {
                    Ok(line) => {
                        block.push_str(&line);
                        block.push('\n');
                        if block.trim_start().starts_with("add") && !edit::balanced(&block) {
                            continue;
                        }
                        let _ = editor.add_history_entry(block.trim_end());
                        let _ = editor.save_history(&history);
                        break Input::Line(block.trim_end().to_string());
                    }
                    Err(ReadlineError::Interrupted) => break Input::Interrupt,
                    Err(_) => break Input::Eof,
                }
            };
            let eof = matches!(input, Input::Eof);
            if tx.send(input).is_err() || eof || acked.recv().is_err() {
                return;
            }
        }
    });
    let mut ok = true;
    let mut background: Option<Background> = None;
    // An edit being prepared on a worker thread (the reader waits for it).
    let mut job: Option<mpsc::Receiver<Result<Prepared, Refused>>> = None;
    loop {
        if let Some(rx_job) = &job {
            let prepared = match rx_job.try_recv() {
                Ok(p) => Some(p),
                Err(TryRecvError::Empty) => None,
                Err(TryRecvError::Disconnected) => {
                    Some(Err("internal: the edit's worker thread stopped".to_string()))
                }
            };
            if let Some(prepared) = prepared {
                job = None;
                let reply = repl.finish(prepared);
                out!("{}", reply.text);
                ok &= !reply.failed;
                *words.lock().unwrap_or_else(|p| p.into_inner()) = repl.words();
                let _ = ack.send(());
            }
        }
        // Between ticks of a run, look for a command without waiting long.
        let input = match &background {
            // An edit is being prepared: no command comes until it is in.
            _ if job.is_some() => {
                std::thread::sleep(Duration::from_micros(200));
                None
            }
            // Poll, and nap a fraction of a tick.
            Some(_) => match rx.try_recv() {
                Ok(i) => Some(i),
                Err(TryRecvError::Empty) => {
                    std::thread::sleep(Duration::from_micros(200));
                    None
                }
                Err(TryRecvError::Disconnected) => break,
            },
            None => match rx.recv() {
                Ok(i) => Some(i),
                Err(_) => break,
            },
        };
        if let Some(input) = input {
            let quit = match input {
                Input::Eof => true,
                Input::Interrupt => {
                    match background.take() {
                        Some(_) => outln!("run stopped at t = {:.3} s", time(repl)),
                        None => outln!("(Ctrl-D or `quit` ends the session)"),
                    }
                    false
                }
                Input::Line(line) => match command(repl, &line, &mut background) {
                    Outcome::Done { quit, failed } => {
                        ok &= !failed;
                        quit
                    }
                    Outcome::Preparing(rx_job) => {
                        job = Some(rx_job);
                        false
                    }
                },
            };
            if quit {
                break;
            }
            if job.is_some() {
                continue;
            }
            // Tab completion offers the tasks of the spec now running.
            *words.lock().unwrap_or_else(|p| p.into_inner()) = repl.words();
            let _ = ack.send(());
        }
        if let Some(bg) = &background
            && let Some(s) = repl.session_mut()
        {
            let dt = s.runner().controller().dt();
            let due = bg.start_tick + due_ticks(bg.start.elapsed().as_secs_f64(), speed, dt);
            let mut message = None;
            // How far the loop is behind the wall clock (× speed), in simulated seconds.
            let behind = due.min(bg.until).saturating_sub(s.runner().ticks());
            s.note_lag(behind.saturating_sub(1) as f64 * dt / speed);
            while s.runner().ticks() < due.min(bg.until) {
                if let Err(e) = s.tick() {
                    message = Some(format!("error: {e}"));
                    break;
                }
            }
            for note in s.take_notes() {
                outln!("\r{note}");
            }
            if message.is_none() && s.runner().ticks() >= bg.until {
                message = Some(format!("run done at t = {:.3} s", s.time()));
            }
            if let Some(m) = message {
                background = None;
                // On a line of its own, then the prompt again (rustyline redraws it at the
                // next key).
                outln!("\r{m}");
            }
        }
    }
    drop(ack);
    let _ = reader.join();
    Ok(ok)
}

/// The session's time, s (0 before a load).
fn time(repl: &mut Repl) -> f64 {
    repl.session_mut().map_or(0.0, |s| s.time())
}

/// What a typed command did.
enum Outcome {
    /// It is done: whether it was `quit`, and whether it failed.
    Done { quit: bool, failed: bool },
    /// An edit is being prepared on a worker thread, which sends it here.
    Preparing(mpsc::Receiver<Result<Prepared, Refused>>),
}

/// One typed command: `run` and `pause` drive the background run, the others are the
/// scripted mode's; an edit during a background run is prepared on a worker thread.
fn command(repl: &mut Repl, line: &str, background: &mut Option<Background>) -> Outcome {
    let done = |quit, failed| Outcome::Done { quit, failed };
    let mut words = line.split_whitespace();
    match (words.next(), repl.session_mut()) {
        (Some("run"), Some(s)) => match run_seconds(s, words.next()) {
            Ok(seconds) => {
                let dt = s.runner().controller().dt();
                let start_tick = s.runner().ticks();
                let until = start_tick + (seconds / dt).round() as u64;
                *background = Some(Background {
                    start: Instant::now(),
                    start_tick,
                    until,
                });
                outln!(
                    "running to t = {:.3} s (`pause` or Ctrl-C stops it)",
                    until as f64 * dt
                );
                done(false, false)
            }
            Err(e) => {
                outln!("error: {e}");
                done(false, true)
            }
        },
        (Some("pause"), Some(s)) => {
            match background.take() {
                Some(_) => outln!("paused at t = {:.3} s", s.time()),
                None => outln!("nothing is running"),
            }
            done(false, false)
        }
        // A new robot (`load`, `reset`) stops the run on the old one; it starts paused.
        (Some("load" | "reset"), _) if background.is_some() => {
            *background = None;
            let reply = repl.execute(line);
            out!("the run stops for the new robot\n{}", reply.text);
            done(reply.quit, reply.failed)
        }
        _ => match repl.begin(line) {
            Step::Reply(reply) => {
                out!("{}", reply.text);
                done(reply.quit, reply.failed)
            }
            // Nothing moves: the edit is prepared here.
            Step::Job(job) if background.is_none() => {
                let reply = repl.finish(job.prepare());
                out!("{}", reply.text);
                done(false, reply.failed)
            }
            Step::Job(job) => {
                let (tx, rx) = mpsc::channel();
                std::thread::spawn(move || {
                    let _ = tx.send(job.prepare());
                });
                Outcome::Preparing(rx)
            }
        },
    }
}

#[cfg(test)]
mod tests {
    use super::due_ticks;

    #[test]
    fn a_run_is_paced_to_the_wall_clock_times_the_speed() {
        assert_eq!(due_ticks(1.0, 1.0, 0.002), 500);
        assert_eq!(due_ticks(1.0, 0.5, 0.002), 250);
        assert_eq!(due_ticks(0.0011, 2.0, 0.002), 1);
        assert_eq!(due_ticks(-1.0, 1.0, 0.002), 0);
    }
}
