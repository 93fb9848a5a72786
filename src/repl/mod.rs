//! `taskc repl [FILE]`: edit the task hierarchy while the robot moves. Commands are read line
//! by line; in scripted mode (standard input not a terminal) each is echoed (`> cmd`) with its
//! reply, and `run` runs synchronously in simulated time, so a transcript is deterministic; on a
//! terminal the prompt is interactive ([`interactive`]) and `run` goes on in the background.
//!
//! | file | job |
//! |---|---|
//! | `mod.rs` | arguments, the scripted driver (echo, multi-line `add`) |
//! | `commands.rs` | one command in, its reply out ([`commands::Repl`]) |
//! | `interactive.rs` | the rustyline prompt, a background run paced to the wall clock |
//! | `edit.rs` | edits as text edits of the spec |
//! | `session.rs` | the session engine: text, IR, runner, undo/redo, blended priority swaps |
//! | `show.rs` | `show …` |
//! | `plot.rs` | `plot …`: the figures of what ran since the last `load` or `reset` |
//! | `view.rs` | `--view`: MuJoCo's viewer on the session's simulation, one window for every load |

pub mod commands;
pub mod complete;
pub mod edit;
pub mod interactive;
pub mod plot;
pub mod session;
pub mod show;
#[cfg(test)]
mod tests;
pub mod view;

use std::io::{BufRead, IsTerminal as _};
use std::path::PathBuf;

use clap::Args;
use taskc_sims::Scene;

use commands::Repl;
use session::Options;

/// Arguments of `taskc repl`.
#[derive(Debug, Args)]
pub struct ReplArgs {
    /// The `.task` file to load first (else `load FILE`).
    #[arg(value_name = "FILE")]
    file: Option<PathBuf>,

    /// The physical robot, as `taskc run --model`.
    #[arg(
        long,
        default_value = "bundled",
        value_name = "bundled|menagerie|kinematic|PATH"
    )]
    model: String,

    /// The scene, as `taskc run --scene`.
    #[arg(long, default_value = "grasp", value_parser = crate::run::parse_scene)]
    scene: Scene,

    /// Seconds over which a priority change (and `enable`/`disable`) is blended; 0 at once.
    #[arg(long, default_value_t = 0.5, value_parser = parse_blend)]
    blend: f64,

    /// Interactive mode: a background `run` goes at this many times real time.
    #[arg(long, default_value_t = 1.0, value_parser = parse_speed)]
    speed: f64,

    /// Interactive mode: the file of the prompt's history (default `$HOME/.taskc_history`).
    #[arg(long, value_name = "FILE")]
    history: Option<PathBuf>,

    /// Show the simulated robot in MuJoCo's viewer while runs go, with the task frames and
    /// references drawn. Needs a display and a taskc built with `--features viewer`.
    #[arg(long)]
    view: bool,

    #[command(flatten)]
    ft: crate::ft_args::FtArgs,
}

fn parse_speed(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x > 0.0 && x <= 1000.0 => Ok(x),
        _ => Err(format!("`{text}` is not a speed in (0, 1000]")),
    }
}

fn parse_blend(text: &str) -> Result<f64, String> {
    let seconds: f64 = text
        .trim_end_matches('s')
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    if (0.0..=60.0).contains(&seconds) {
        Ok(seconds)
    } else {
        Err("the blend is 0 to 60 s".into())
    }
}

/// Runs `taskc repl`: exit status 0 when every command succeeded, 1 when one failed.
pub fn run(args: &ReplArgs) -> Result<bool, String> {
    let stdin = std::io::stdin();
    if args.view {
        if args.model == crate::run::physical::KINEMATIC {
            return Err(
                "--view shows the simulated robot: use a MuJoCo --model, not kinematic".into(),
            );
        }
        view::want()?;
    }
    let mut repl = Repl::new(Options {
        model: args.model.clone(),
        scene: args.scene,
        blend: args.blend,
        ft: args.ft.settings()?,
    });
    if !stdin.is_terminal() {
        return Ok(scripted(&mut repl, args.file.as_ref(), stdin.lock()));
    }
    let mut ok = true;
    if let Some(file) = &args.file {
        let reply = repl.load(file);
        out!("{}", reply.text);
        ok &= !reply.failed;
    }
    let history = args.history.clone().unwrap_or_else(|| {
        std::env::var_os("HOME")
            .map(PathBuf::from)
            .unwrap_or_default()
            .join(".taskc_history")
    });
    Ok(interactive::run(&mut repl, args.speed, history)? && ok)
}

/// Reads commands from `input` until its end or `quit`, echoing each with its reply; an `add`
/// goes on over lines until its braces balance. Whether every command succeeded.
pub fn scripted(repl: &mut Repl, file: Option<&PathBuf>, input: impl BufRead) -> bool {
    let mut ok = true;
    if let Some(file) = file {
        let reply = repl.load(file);
        out!("{}", reply.text);
        ok &= !reply.failed;
    }
    let mut pending = String::new();
    for line in input.lines() {
        let Ok(line) = line else { break };
        if pending.is_empty() && (line.trim().is_empty() || line.trim_start().starts_with('#')) {
            continue;
        }
        outln!("{} {line}", if pending.is_empty() { ">" } else { "." });
        pending.push_str(&line);
        pending.push('\n');
        if pending.trim_start().starts_with("add") && !edit::balanced(&pending) {
            continue;
        }
        let reply = repl.execute(pending.trim_end());
        pending.clear();
        out!("{}", reply.text);
        ok &= !reply.failed;
        if reply.quit {
            return ok;
        }
    }
    if !pending.is_empty() {
        outln!("error: the input ends inside an `add` block (its braces do not balance)");
        ok = false;
    }
    ok
}
