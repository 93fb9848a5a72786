//! The `taskc` command: argument parsing, file IO and rendering over the taskc crates.

use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

// First, so that its `out!` and `outln!` are seen by every module.
#[macro_use]
mod out;

mod calibrate;
mod check;
mod color;
mod compile;
mod dmp;
mod files;
mod fmt;
mod ft_args;
mod lsp;
mod preflight;
mod repl;
mod run;
mod sim;
mod teach;
mod words;

/// taskc: program a robot by priorities. A declarative language for task hierarchies, its
/// compiler, and an interpreter that runs it on the PAL TIAGo simulated in MuJoCo.
#[derive(Debug, Parser)]
#[command(name = "taskc", version, about, long_about = None)]
struct Cli {
    /// When to colour diagnostics and errors: `auto` on a terminal unless `NO_COLOR` is set,
    /// `always` (even into a pipe, over `NO_COLOR`), `never`.
    #[arg(long, global = true, value_enum, default_value_t, value_name = "WHEN")]
    color: color::ColorWhen,

    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Check `.task` files: syntax, names, units, dimensions, priorities, DMP files, and what
    /// would stop `taskc run` (model and frames, start posture, scene objects, DMP parts,
    /// unsupported combinations, the rate).
    /// Prints every diagnostic; exit status 1 if any file has an error.
    Check(check::CheckArgs),
    /// Check a `.task` file and print its IR (`--emit ir`, stable text with matrices) or JSON.
    Compile(compile::CompileArgs),
    /// Load a TIAGo in MuJoCo and hold the home posture for a while: checks that the simulator,
    /// the model and the servos work.
    Sim(sim::SimArgs),
    /// Teach a Dynamical Movement Primitive from a demonstration in a CSV file (`dmp fit`), or
    /// summarize and plot a DMP library file (`dmp show`).
    Dmp(dmp::DmpArgs),
    /// Run a `.task` file on TIAGo simulated in MuJoCo: synthesize the controller from the IR,
    /// run it at the spec's rate, and report tracking (`--summary`), a CSV log (`--log`) and
    /// figures (`--plot`).
    ///
    /// Memory does not grow with the duration: the summary is streamed, the log written as the
    /// run goes, the figures drawn from a decimated history. SIGINT, SIGTERM or SIGHUP stop the
    /// run at a tick boundary: the log holds every tick run, and the summary says where it was
    /// interrupted (a second signal ends it at once).
    ///
    /// Exit status: 0 the run reached its duration; 1 the spec has errors or cannot run, a file
    /// cannot be read or written (the log too: the run stops, the log ends at its last whole
    /// row), a run-time error stopped the run, or the controller held the robot (QP failed,
    /// projector failed) in more than 5 % of the ticks (the message names the first tick and the
    /// task likely to blame); 2 bad arguments; 130, 143, 129 interrupted by SIGINT, SIGTERM,
    /// SIGHUP.
    Run(run::RunArgs),
    /// Format `.task` files in the canonical layout, comments kept: print one file, `--check`
    /// (list the files that would change; exit status 1 if any) or `--write` (rewrite in place).
    Fmt(fmt::FmtArgs),
    /// Edit the task hierarchy while the robot moves: load a `.task` file, run it, and change
    /// priorities, levels and properties (in `.task` syntax), add and remove tasks, undo, redo
    /// and save; each edit is checked as `taskc check` checks a file and swapped in at a tick
    /// boundary, a priority change blended over `--blend`. On a terminal, a prompt (history,
    /// multi-line `add`) while `run` goes on in the background at `--speed` × real time
    /// (Ctrl-C stops the run, Ctrl-D quits); from a pipe or file, scripted mode (each command is
    /// echoed, `run` runs in simulated time). `help` lists the commands.
    /// Exit status 1 if a command failed.
    Repl(repl::ReplArgs),
    /// Calibrate the wrist F/T sensor of the simulated TIAGo: drive the wrist through static
    /// poses, read the sensor (an ATI Mini45's noise and drift unless --ideal-sensor), fit the
    /// mass and centre of mass beyond it and its offsets by least squares, and write them to a
    /// versioned JSON file; prints the fit and the model's true payload with the error.
    Calibrate(calibrate::CalibrateArgs),
    /// Teach a DMP kinesthetically in simulation: run a teaching spec (an `ft_sensor` pose
    /// task, as Table 3.1) while a simulated operator (`--operator`, a `.op` script) guides the
    /// gripper, record the end-effector's pose, trim it to rest-to-rest, fit a pose DMP and
    /// write it atomically (`-o`); prints the fit, its duration, start and goal, and how close
    /// the end-effector came to the operator's targets.
    /// Exit status 1 if the spec has errors, or the teaching or the fit failed.
    Teach(teach::TeachArgs),
    /// Serve the Language Server Protocol on standard input and output for editors: diagnostics
    /// (those of `taskc check`), hover, completion, go to definition, references, formatting
    /// (`taskc fmt`'s), document symbols and inlay hints. Exit status 0 after `shutdown` and
    /// `exit`, 1 on `exit` without `shutdown`.
    Lsp(lsp::LspArgs),
    /// Print the completion script of a shell for taskc's commands and options, e.g.
    /// `taskc completions bash > ~/.local/share/bash-completion/completions/taskc`.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

/// How a command reports its result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
enum SummaryFormat {
    /// Text for a reader.
    #[default]
    Text,
    /// One JSON object.
    Json,
}

fn main() -> ExitCode {
    use clap::{CommandFactory as _, FromArgMatches as _};
    // clap's own help and usage errors are coloured as `--color` says, so it is read first.
    let when = color::from_args(std::env::args_os()).unwrap_or_default();
    let matches = Cli::command().color(when.clap()).get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    color::init(cli.color);
    let code = run(cli.command);
    // Standard output that failed (not merely closed by its reader) fails the command.
    match out::failure() {
        Some(e) if code == ExitCode::SUCCESS => {
            eprintln!(
                "{}: cannot write to standard output: {e}",
                color::error_word()
            );
            ExitCode::FAILURE
        }
        _ => code,
    }
}

fn run(command: Command) -> ExitCode {
    let result = match command {
        Command::Check(args) => match check::run(&args) {
            Ok(true) => Ok(()),
            Ok(false) => return ExitCode::FAILURE,
            Err(message) => Err(message),
        },
        Command::Compile(args) => match compile::run(&args) {
            Ok(true) => Ok(()),
            Ok(false) => return ExitCode::FAILURE,
            Err(message) => Err(message),
        },
        Command::Fmt(args) => match fmt::run(&args) {
            Ok(true) => Ok(()),
            Ok(false) => return ExitCode::FAILURE,
            Err(message) => Err(message),
        },
        Command::Run(args) => match run::run(&args) {
            Ok(0) => Ok(()),
            Ok(code) => return ExitCode::from(code),
            Err(message) => Err(message),
        },
        Command::Repl(args) => match repl::run(&args) {
            Ok(true) => Ok(()),
            Ok(false) => return ExitCode::FAILURE,
            Err(message) => Err(message),
        },
        Command::Teach(args) => match teach::run(&args) {
            Ok(0) => Ok(()),
            Ok(code) => return ExitCode::from(code),
            Err(message) => Err(message),
        },
        Command::Lsp(args) => match lsp::run(&args) {
            Ok(true) => Ok(()),
            Ok(false) => return ExitCode::FAILURE,
            Err(message) => Err(message),
        },
        Command::Sim(args) => sim::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Dmp(args) => dmp::run(&args),
        Command::Completions { shell } => {
            use clap::CommandFactory as _;
            let mut cmd = Cli::command();
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut cmd, "taskc", &mut script);
            out!("{}", String::from_utf8_lossy(&script));
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("{}: {message}", color::error_word());
            ExitCode::FAILURE
        }
    }
}
