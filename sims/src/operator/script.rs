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
//! at 5 s release
//! at 6 s wrench [0, 0, -5] N, [0, 0, 0] N·m for 1 s
//! at 8 s csv "push.csv"
//! ```
//!
//! [`parse`] turns the text into a [`Script`] or the first error, with the file, the line, what
//! is wrong and how to fix it; it never panics. Values outside [`limits`] are errors.

use std::fmt;

use super::HandGains;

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
            HandCommand::MoveTo { duration, .. } | HandCommand::MoveBy { duration, .. } => {
                h.at + duration
            }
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
                    HandCommand::MoveTo { duration, .. } | HandCommand::MoveBy { duration, .. } => {
                        at + duration
                    }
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

/// Parses a wrench CSV: a header `time,fx,fy,fz,tx,ty,tz`, then rows of numbers (s, N, N·m).
pub fn parse_csv(text: &str, file: &str) -> Result<Vec<WrenchSample>, OperatorError> {
    const HEADER: [&str; 7] = ["time", "fx", "fy", "fz", "tx", "ty", "tz"];
    let mut rows: Vec<WrenchSample> = Vec::new();
    let mut header_seen = false;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let code = raw.trim();
        if code.is_empty() || code.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = code.split(',').map(str::trim).collect();
        if !header_seen {
            if cells != HEADER {
                return Err(err(
                    file,
                    line,
                    format!("the header is `{code}`"),
                    "the first line must be `time,fx,fy,fz,tx,ty,tz` (s, N, N·m, world frame)",
                ));
            }
            header_seen = true;
            continue;
        }
        if rows.len() >= limits::MAX_ROWS {
            return Err(err(
                file,
                line,
                format!("more than {} rows", limits::MAX_ROWS),
                "resample the profile to fewer rows (rows are interpolated linearly)",
            ));
        }
        if cells.len() != 7 {
            return Err(err(
                file,
                line,
                format!("{} columns, expected 7", cells.len()),
                "write time,fx,fy,fz,tx,ty,tz on every row",
            ));
        }
        let mut v = [0.0; 7];
        for (k, cell) in cells.iter().enumerate() {
            v[k] = match cell.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => {
                    return Err(err(
                        file,
                        line,
                        format!("`{cell}` in column {} is not a finite number", HEADER[k]),
                        "write plain decimal numbers, e.g. 0.25 or -1.5e-2",
                    ));
                }
            };
        }
        let sample = WrenchSample {
            time: v[0],
            force: [v[1], v[2], v[3]],
            torque: [v[4], v[5], v[6]],
        };
        if !(0.0..=limits::MAX_TIME).contains(&sample.time) {
            return Err(err(
                file,
                line,
                format!("time {} s is outside 0–{} s", sample.time, limits::MAX_TIME),
                "times count from the csv statement's start and are not negative",
            ));
        }
        if let Some(prev) = rows.last()
            && sample.time <= prev.time
        {
            return Err(err(
                file,
                line,
                format!(
                    "time {} s does not come after the previous row's {} s",
                    sample.time, prev.time
                ),
                "sort the rows by time, without repeats",
            ));
        }
        check_wrench(sample.force, sample.torque).map_err(|(m, h)| err(file, line, m, h))?;
        rows.push(sample);
    }
    if rows.is_empty() {
        return Err(err(
            file,
            0,
            "the CSV has no rows",
            "write a header `time,fx,fy,fz,tx,ty,tz` and at least one row",
        ));
    }
    Ok(rows)
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn check_wrench(force: [f64; 3], torque: [f64; 3]) -> Result<(), (String, &'static str)> {
    if norm(force) > limits::MAX_FORCE {
        return Err((
            format!(
                "a force of {:.1} N is more than a person applies (at most {} N)",
                norm(force),
                limits::MAX_FORCE
            ),
            "forces are in newtons; a person guiding a robot pushes up to about 50 N",
        ));
    }
    if norm(torque) > limits::MAX_TORQUE {
        return Err((
            format!(
                "a torque of {:.1} N·m is more than the wrist takes (at most {} N·m)",
                norm(torque),
                limits::MAX_TORQUE
            ),
            "torques are in N·m; the wrist servos give at most 6.6 N·m",
        ));
    }
    Ok(())
}

enum Statement {
    Gains,
    Hand(f64, HandCommand),
    Wrench(WrenchSegment),
    Csv(f64, String),
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Word(String),
    Str(String),
    Punct(char),
}

impl fmt::Display for Token {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Token::Word(w) => write!(f, "`{w}`"),
            Token::Str(s) => write!(f, "\"{s}\""),
            Token::Punct(c) => write!(f, "`{c}`"),
        }
    }
}

fn scan(code: &str) -> Result<Vec<Token>, (String, &'static str)> {
    let mut out = Vec::new();
    let mut chars = code.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
        } else if matches!(c, '[' | ']' | ',' | '+') {
            out.push(Token::Punct(c));
            chars.next();
        } else if c == '"' {
            chars.next();
            let mut s = String::new();
            loop {
                match chars.next() {
                    Some('"') => break,
                    Some(ch) => s.push(ch),
                    None => {
                        return Err((
                            "a file name is missing its closing `\"`".into(),
                            "write the name between double quotes, e.g. csv \"push.csv\"",
                        ));
                    }
                }
            }
            out.push(Token::Str(s));
        } else {
            let mut w = String::new();
            while let Some(&ch) = chars.peek() {
                let exponent_sign = ch == '+' && (w.ends_with('e') || w.ends_with('E'));
                if ch.is_whitespace()
                    || (matches!(ch, '[' | ']' | ',' | '+' | '"') && !exponent_sign)
                {
                    break;
                }
                w.push(ch);
                chars.next();
            }
            out.push(Token::Word(w));
        }
    }
    Ok(out)
}

/// Units compare with `·`, `*` and `.` as the same product sign.
fn unit_is(word: &str, unit: &str) -> bool {
    let norm = |s: &str| s.replace(['·', '*'], ".");
    norm(word) == norm(unit)
}

struct Parser<'a> {
    tokens: Vec<Token>,
    pos: usize,
    file: &'a str,
    line: usize,
}

const STATEMENTS: &str = "a line is `gains …`, `at T s hold`, `at T s release`, `at T s move to [x, y, z] m over D s`, `at T s move to cube_A + [dx, dy, dz] m over D s`, `at T s move by [dx, dy, dz] m over D s`, `at T s wrench [fx, fy, fz] N, [tx, ty, tz] N·m for D s`, or `at T s csv \"file.csv\"`";

impl Parser<'_> {
    fn error(&self, message: impl Into<String>, help: &str) -> OperatorError {
        err(self.file, self.line, message, help)
    }

    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn next_desc(&self) -> String {
        self.peek()
            .map_or_else(|| "the end of the line".to_owned(), Token::to_string)
    }

    fn word(&mut self) -> Option<String> {
        match self.peek() {
            Some(Token::Word(w)) => {
                let w = w.clone();
                self.pos += 1;
                Some(w)
            }
            _ => None,
        }
    }

    fn keyword(&mut self, kw: &str, help: &str) -> Result<(), OperatorError> {
        match self.peek() {
            Some(Token::Word(w)) if w == kw => {
                self.pos += 1;
                Ok(())
            }
            _ => Err(self.error(format!("expected `{kw}`, found {}", self.next_desc()), help)),
        }
    }

    fn punct(&mut self, c: char, help: &str) -> Result<(), OperatorError> {
        if self.peek() == Some(&Token::Punct(c)) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.error(format!("expected `{c}`, found {}", self.next_desc()), help))
        }
    }

    fn number(&mut self, what: &str) -> Result<f64, OperatorError> {
        let found = self.next_desc();
        match self.word().map(|w| w.parse::<f64>()) {
            Some(Ok(x)) if x.is_finite() => Ok(x),
            _ => Err(self.error(
                format!("expected {what} (a number), found {found}"),
                "write a plain decimal number, e.g. 0.25 or -1.5",
            )),
        }
    }

    fn unit(&mut self, unit: &str) -> Result<(), OperatorError> {
        let found = self.next_desc();
        match self.word() {
            Some(w) if unit_is(&w, unit) => Ok(()),
            _ => Err(self.error(
                format!("expected the unit `{unit}`, found {found}"),
                "every number carries its unit: m, s, N, N·m, N/m, N·s/m, N·m/rad, N·m·s/rad",
            )),
        }
    }

    fn vector(&mut self, what: &str) -> Result<[f64; 3], OperatorError> {
        let help = "a vector is three numbers in brackets, e.g. [0.5, 0, 0.8]";
        self.punct('[', help)?;
        let mut v = [0.0; 3];
        for (k, x) in v.iter_mut().enumerate() {
            if k > 0 {
                self.punct(',', help)?;
            }
            *x = self.number(what)?;
        }
        self.punct(']', help)?;
        Ok(v)
    }

    fn end(&self) -> Result<(), OperatorError> {
        match self.peek() {
            None => Ok(()),
            Some(t) => Err(self.error(
                format!("unexpected {t} after the end of the statement"),
                "one statement a line; comments start with #",
            )),
        }
    }

    fn time(&mut self) -> Result<f64, OperatorError> {
        let t = self.number("a time")?;
        self.unit("s")?;
        if !(0.0..=limits::MAX_TIME).contains(&t) {
            return Err(self.error(
                format!("the time {t} s is outside 0–{} s", limits::MAX_TIME),
                "times count in seconds from when the operator is attached",
            ));
        }
        Ok(t)
    }

    fn duration(&mut self) -> Result<f64, OperatorError> {
        let d = self.number("a duration")?;
        self.unit("s")?;
        if !(d > 0.0 && d <= limits::MAX_DURATION) {
            return Err(self.error(
                format!(
                    "the duration {d} s is not in (0, {}] s",
                    limits::MAX_DURATION
                ),
                "a duration is positive; a person takes at least a few tenths of a second to move",
            ));
        }
        Ok(d)
    }

    fn bounded(&self, v: [f64; 3], bound: f64, what: &str) -> Result<[f64; 3], OperatorError> {
        if v.iter().any(|x| x.abs() > bound) {
            return Err(self.error(
                format!("{what} {v:?} m is more than {bound} m out"),
                "positions are in metres in the robot's base frame; the arm reaches about 1 m",
            ));
        }
        Ok(v)
    }

    fn statement(&mut self, gains: &mut HandGains) -> Result<Statement, OperatorError> {
        let first = self.word();
        match first.as_deref() {
            Some("gains") => {
                self.gains(gains)?;
                Ok(Statement::Gains)
            }
            Some("at") => {
                let at = self.time()?;
                self.timed(at)
            }
            Some("csv") => self.csv(0.0),
            _ => Err(self.error(
                format!(
                    "unknown statement starting with {}",
                    first.map_or_else(|| self.next_desc(), |w| format!("`{w}`"))
                ),
                STATEMENTS,
            )),
        }
    }

    fn timed(&mut self, at: f64) -> Result<Statement, OperatorError> {
        let found = self.next_desc();
        let statement = match self.word().as_deref() {
            Some("hold") => Statement::Hand(at, HandCommand::Hold),
            Some("release") => Statement::Hand(at, HandCommand::Release),
            Some("move") => Statement::Hand(at, self.movement()?),
            Some("wrench") => Statement::Wrench(self.wrench(at)?),
            Some("csv") => return self.csv(at),
            _ => {
                return Err(self.error(
                    format!(
                        "expected hold, release, move, wrench or csv after the time, found {found}"
                    ),
                    STATEMENTS,
                ));
            }
        };
        self.end()?;
        Ok(statement)
    }

    fn movement(&mut self) -> Result<HandCommand, OperatorError> {
        let found = self.next_desc();
        let command = match self.word().as_deref() {
            Some("to") => {
                let place = if self.peek() == Some(&Token::Punct('[')) {
                    let p = self.vector("a coordinate")?;
                    self.unit("m")?;
                    Place::Point(self.bounded(p, limits::MAX_COORD, "the target")?)
                } else {
                    let found = self.next_desc();
                    let Some(name) = self.word().filter(|w| is_name(w)) else {
                        return Err(self.error(
                            format!("expected a target after `move to`, found {found}"),
                            "write a point, [x, y, z] m, or a scene object, e.g. cube_A + [0, 0, 0.1] m",
                        ));
                    };
                    let offset = if self.peek() == Some(&Token::Punct('+')) {
                        self.pos += 1;
                        let o = self.vector("an offset")?;
                        self.unit("m")?;
                        self.bounded(o, limits::MAX_OFFSET, "the offset")?
                    } else {
                        [0.0; 3]
                    };
                    Place::Object { name, offset }
                };
                self.keyword("over", "a move ends with its duration: `over 2 s`")?;
                HandCommand::MoveTo {
                    place,
                    duration: self.duration()?,
                }
            }
            Some("by") => {
                let d = self.vector("an offset")?;
                self.unit("m")?;
                let delta = self.bounded(d, limits::MAX_OFFSET, "the move")?;
                self.keyword("over", "a move ends with its duration: `over 2 s`")?;
                HandCommand::MoveBy {
                    delta,
                    duration: self.duration()?,
                }
            }
            _ => {
                return Err(self.error(
                    format!("expected `to` or `by` after `move`, found {found}"),
                    "`move to [x, y, z] m over D s`, `move to cube_A over D s` or `move by [dx, dy, dz] m over D s`",
                ));
            }
        };
        Ok(command)
    }

    fn wrench(&mut self, at: f64) -> Result<WrenchSegment, OperatorError> {
        let force = self.vector("a force component")?;
        self.unit("N")?;
        let mut torque = [0.0; 3];
        if self.peek() == Some(&Token::Punct(',')) {
            self.pos += 1;
            torque = self.vector("a torque component")?;
            self.unit("N·m")?;
        }
        check_wrench(force, torque).map_err(|(m, h)| self.error(m, h))?;
        self.keyword("for", "a wrench ends with its duration: `for 1 s`")?;
        let duration = self.duration()?;
        Ok(WrenchSegment {
            line: self.line,
            at,
            duration,
            force,
            torque,
        })
    }

    fn csv(&mut self, at: f64) -> Result<Statement, OperatorError> {
        let found = self.next_desc();
        let Some(Token::Str(name)) = self.peek().cloned() else {
            return Err(self.error(
                format!("expected the CSV's name in double quotes, found {found}"),
                "e.g. csv \"push.csv\" (columns time,fx,fy,fz,tx,ty,tz)",
            ));
        };
        self.pos += 1;
        self.end()?;
        Ok(Statement::Csv(at, name))
    }

    fn gains(&mut self, gains: &mut HandGains) -> Result<(), OperatorError> {
        let help = "gains are `K 300 N/m`, `D 30 N·s/m`, `Kr 10 N·m/rad`, `Dr 1 N·m·s/rad`, `max 40 N` or `max 5 N·m`, separated by commas";
        if self.peek().is_none() {
            return Err(self.error("`gains` names no gain", help));
        }
        loop {
            let found = self.next_desc();
            let name = self.word();
            match name.as_deref() {
                Some("K") => gains.k = self.gain("K", "N/m", 0.0, limits::MAX_K)?,
                Some("D") => gains.d = self.gain("D", "N·s/m", 0.0, limits::MAX_D)?,
                Some("Kr") => gains.k_rot = self.gain("Kr", "N·m/rad", 0.0, limits::MAX_KR)?,
                Some("Dr") => gains.d_rot = self.gain("Dr", "N·m·s/rad", 0.0, limits::MAX_DR)?,
                Some("max") => {
                    let x = self.number("a limit")?;
                    let found = self.next_desc();
                    match self.word() {
                        Some(u) if unit_is(&u, "N") => {
                            gains.max_force =
                                self.within("max force", x, "N", limits::MAX_FORCE)?;
                        }
                        Some(u) if unit_is(&u, "N·m") => {
                            gains.max_torque =
                                self.within("max torque", x, "N·m", limits::MAX_TORQUE)?;
                        }
                        _ => {
                            return Err(self.error(
                                format!("expected `N` or `N·m` after the limit, found {found}"),
                                "`max 40 N` limits the hand's force, `max 5 N·m` its torque",
                            ));
                        }
                    }
                }
                _ => return Err(self.error(format!("unknown gain {found}"), help)),
            }
            match self.peek() {
                None => return Ok(()),
                Some(Token::Punct(',')) => self.pos += 1,
                Some(t) => {
                    return Err(self.error(format!("expected `,` between gains, found {t}"), help));
                }
            }
        }
    }

    fn gain(&mut self, name: &str, unit: &str, lo: f64, hi: f64) -> Result<f64, OperatorError> {
        let x = self.number(name)?;
        self.unit(unit)?;
        if !(lo..=hi).contains(&x) {
            return Err(self.error(
                format!("{name} = {x} {unit} is outside {lo}–{hi} {unit}"),
                "a human hand is a few hundred N/m stiff, with tens of N·s/m of damping",
            ));
        }
        Ok(x)
    }

    fn within(&self, what: &str, x: f64, unit: &str, hi: f64) -> Result<f64, OperatorError> {
        if !(x > 0.0 && x <= hi) {
            return Err(self.error(
                format!("{what} {x} {unit} is not in (0, {hi}] {unit}"),
                "a person guiding a robot pushes up to about 50 N",
            ));
        }
        Ok(x)
    }
}

/// A scene object's name: letters, digits and `_`, not starting with a digit.
fn is_name(w: &str) -> bool {
    w.chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && w.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}
