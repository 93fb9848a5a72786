//! The operator script: a line-oriented text file of what the simulated person does, and when.
//!
//! The format is documented for users in `examples/operators/README.md`. In short, one statement
//! a line, `#` starts a comment, every number carries its unit:
//!
//! ```text
//! gains K 300 N/m, D 30 N·s/m, max 40 N, Kr 10 N·m/rad, Dr 1 N·m·s/rad, max 5 N·m
//! at 0 s hold
//! at 1 s move to cube_A + [0, 0, 0.10] m over 2 s
//! at 3 s move by [0, 0, -0.05] m over 1.5 s
//! at 4.5 s turn by [0, 0, 0.5] rad over 0.5 s
//! at 5 s release
//! at 6 s wrench [0, 0, -5] N, [0, 0, 0] N·m for 1 s
//! at 8 s csv "push.csv"
//! ```
//!
//! [`parse`] turns the text into a [`Script`] or the first error, with the file, the line, what
//! is wrong and how to fix it; it never panics. Values outside [`limits`] are errors. The
//! tokens and statements of a line are in `script/line.rs`, wrench CSVs in `script/csv.rs`.

use std::fmt;

use super::HandGains;

mod csv;
mod line;

pub use csv::parse_csv;
use line::{Parser, Statement, scan};

/// Bounds on what a script may ask for; a value outside is an error naming its line.
pub mod limits {
    /// Latest start of a statement, s (an hour).
    pub const MAX_TIME: f64 = 3600.0;
    /// Longest move or wrench segment, s.
    pub const MAX_DURATION: f64 = 600.0;
    /// Largest coordinate of an absolute target, m (the robot reaches about 1 m from its base).
    pub const MAX_COORD: f64 = 3.0;
    /// Largest component of a relative move or an object offset, m.
    pub const MAX_OFFSET: f64 = 2.0;
    /// Largest hand stiffness, N/m.
    pub const MAX_K: f64 = 5000.0;
    /// Largest hand damping, N·s/m.
    pub const MAX_D: f64 = 500.0;
    /// Largest rotational stiffness, N·m/rad.
    pub const MAX_KR: f64 = 200.0;
    /// Largest rotational damping, N·m·s/rad.
    pub const MAX_DR: f64 = 20.0;
    /// Largest force a script may apply or clamp to, N (a hard shove; a person guiding pushes
    /// up to about 50 N).
    pub const MAX_FORCE: f64 = 200.0;
    /// Largest torque a script may apply or clamp to, N·m.
    pub const MAX_TORQUE: f64 = 20.0;
    /// Most lines of a script.
    pub const MAX_LINES: usize = 10_000;
    /// Most rows of a wrench CSV.
    pub const MAX_ROWS: usize = 1_000_000;
}

/// A bad script or wrench CSV: `file:line: message` and how to fix it.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatorError {
    /// The file (as the caller named it).
    pub file: String,
    /// 1-based line; 0 when the error concerns the whole file.
    pub line: usize,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub help: String,
}

impl fmt::Display for OperatorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.file, self.line, self.message)?;
        if !self.help.is_empty() {
            write!(f, " (help: {})", self.help)?;
        }
        Ok(())
    }
}

impl std::error::Error for OperatorError {}

/// Where the hand takes the gripper.
#[derive(Debug, Clone, PartialEq)]
pub enum Place {
    /// A point in the world (= base) frame, m.
    Point([f64; 3]),
    /// A scene body's position at the start of the move, plus an offset in the world frame, m.
    Object {
        /// Body name, e.g. `cube_A`.
        name: String,
        /// Offset, m.
        offset: [f64; 3],
    },
}

/// What the hand does from a statement on.
#[derive(Debug, Clone, PartialEq)]
pub enum HandCommand {
    /// Grasp (if released) and hold the gripper where it is.
    Hold,
    /// Take the target to a place along a minimum-jerk path.
    MoveTo {
        /// The place.
        place: Place,
        /// Duration, s.
        duration: f64,
    },
    /// Take the target by an offset (world frame, m) along a minimum-jerk path.
    MoveBy {
        /// The offset, m.
        delta: [f64; 3],
        /// Duration, s.
        duration: f64,
    },
    /// Turn the target orientation by a rotation vector (world frame, rad) along a
    /// minimum-jerk path, the target position staying put.
    TurnBy {
        /// Axis · angle, rad.
        rotation: [f64; 3],
        /// Duration, s.
        duration: f64,
    },
    /// Let go: no force from the hand.
    Release,
}

/// One hand statement.
#[derive(Debug, Clone, PartialEq)]
pub struct HandStep {
    /// Its line in the script.
    pub line: usize,
    /// Start, s after the operator is attached.
    pub at: f64,
    /// What the hand does.
    pub command: HandCommand,
    /// The gains in force at this line.
    pub gains: HandGains,
}

/// A wrench applied as given at the grasp point (world frame) for a while.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchSegment {
    /// Its line in the script.
    pub line: usize,
    /// Start, s.
    pub at: f64,
    /// Duration, s.
    pub duration: f64,
    /// Force, N.
    pub force: [f64; 3],
    /// Torque, N·m.
    pub torque: [f64; 3],
}

/// One row of a wrench CSV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchSample {
    /// Time after the table's start, s.
    pub time: f64,
    /// Force, N (world frame).
    pub force: [f64; 3],
    /// Torque about the grasp point, N·m (world frame).
    pub torque: [f64; 3],
}

/// A CSV of wrenches over time, linearly interpolated between rows, zero outside them.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchTable {
    /// Its line in the script.
    pub line: usize,
    /// The CSV file as the script names it.
    pub file: String,
    /// Start, s (the CSV's times count from here).
    pub at: f64,
    /// Rows, strictly increasing in time.
    pub rows: Vec<WrenchSample>,
}

/// A parsed operator script.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Script {
    /// The file name, for messages.
    pub file: String,
    /// Hand statements, in time order.
    pub hand: Vec<HandStep>,
    /// Direct wrench segments.
    pub wrenches: Vec<WrenchSegment>,
    /// Wrench CSVs.
    pub tables: Vec<WrenchTable>,
}

impl Script {
    /// When the last statement ends, s.
    pub fn duration(&self) -> f64 {
        let hand = self.hand.iter().map(|h| match &h.command {
            HandCommand::MoveTo { duration, .. }
            | HandCommand::MoveBy { duration, .. }
            | HandCommand::TurnBy { duration, .. } => h.at + duration,
            _ => h.at,
        });
        let wrenches = self.wrenches.iter().map(|w| w.at + w.duration);
        let tables = self
            .tables
            .iter()
            .map(|t| t.at + t.rows.last().map_or(0.0, |r| r.time));
        hand.chain(wrenches).chain(tables).fold(0.0, f64::max)
    }

    /// The scene objects the script names, with the line of their first mention.
    pub fn objects(&self) -> Vec<(usize, &str)> {
        let mut out: Vec<(usize, &str)> = Vec::new();
        for h in &self.hand {
            if let HandCommand::MoveTo {
                place: Place::Object { name, .. },
                ..
            } = &h.command
                && !out.iter().any(|(_, n)| n == name)
            {
                out.push((h.line, name));
            }
        }
        out
    }
}

/// Parses a script. `file` names it in errors; `read_csv` reads a CSV the script names (the
/// caller resolves the path, e.g. against the script's folder) or says why it cannot.
pub fn parse(
    text: &str,
    file: &str,
    read_csv: &mut dyn FnMut(&str) -> Result<String, String>,
) -> Result<Script, OperatorError> {
    let mut script = Script {
        file: file.to_owned(),
        ..Script::default()
    };
    let mut gains = HandGains::default();
    // End of the last hand statement (a move runs until its end) and its line.
    let mut busy_until: (f64, usize) = (0.0, 0);
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        if line > limits::MAX_LINES {
            return Err(err(
                file,
                line,
                format!("the script has more than {} lines", limits::MAX_LINES),
                "split it, or use a wrench CSV for long force profiles",
            ));
        }
        let code = raw.split('#').next().unwrap_or("");
        let tokens = scan(code).map_err(|(m, h)| err(file, line, m, h))?;
        if tokens.is_empty() {
            continue;
        }
        let mut p = Parser {
            tokens,
            pos: 0,
            file,
            line,
        };
        match p.statement(&mut gains)? {
            Statement::Gains => {}
            Statement::Hand(at, command) => {
                if at < busy_until.0 {
                    return Err(p.error(
                        format!(
                            "this starts at {at} s, while the move of line {} runs until {} s",
                            busy_until.1, busy_until.0
                        ),
                        "hand statements follow one another: start it when the move before has ended, or shorten that move",
                    ));
                }
                let end = match &command {
                    HandCommand::MoveTo { duration, .. }
                    | HandCommand::MoveBy { duration, .. }
                    | HandCommand::TurnBy { duration, .. } => at + duration,
                    _ => at,
                };
                busy_until = (end, line);
                script.hand.push(HandStep {
                    line,
                    at,
                    command,
                    gains,
                });
            }
            Statement::Wrench(mut w) => {
                w.line = line;
                script.wrenches.push(w);
            }
            Statement::Csv(at, name) => {
                let text = read_csv(&name).map_err(|why| {
                    p.error(
                        format!("cannot read the wrench CSV \"{name}\": {why}"),
                        "the path is relative to the script's folder; check the name",
                    )
                })?;
                let rows = parse_csv(&text, &name)?;
                script.tables.push(WrenchTable {
                    line,
                    file: name,
                    at,
                    rows,
                });
            }
        }
    }
    Ok(script)
}

fn err(file: &str, line: usize, message: impl Into<String>, help: &str) -> OperatorError {
    OperatorError {
        file: file.to_owned(),
        line,
        message: message.into(),
        help: help.to_owned(),
    }
}
