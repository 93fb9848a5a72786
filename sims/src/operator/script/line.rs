//! One line of a script: tokens, then a statement.

use std::fmt;

use super::csv::check_wrench;
use super::{HandCommand, HandGains, OperatorError, Place, WrenchSegment, err, limits};

pub(super) enum Statement {
    Gains,
    Hand(f64, HandCommand),
    Wrench(WrenchSegment),
    Csv(f64, String),
}

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Token {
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

pub(super) fn scan(code: &str) -> Result<Vec<Token>, (String, &'static str)> {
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

pub(super) struct Parser<'a> {
    pub(super) tokens: Vec<Token>,
    pub(super) pos: usize,
    pub(super) file: &'a str,
    pub(super) line: usize,
}

const STATEMENTS: &str = "a line is `gains …`, `at T s hold`, `at T s release`, `at T s move to [x, y, z] m over D s`, `at T s move to cube_A + [dx, dy, dz] m over D s`, `at T s move by [dx, dy, dz] m over D s`, `at T s turn by [rx, ry, rz] rad over D s`, `at T s wrench [fx, fy, fz] N, [tx, ty, tz] N·m for D s`, or `at T s csv \"file.csv\"`";

impl Parser<'_> {
    pub(super) fn error(&self, message: impl Into<String>, help: &str) -> OperatorError {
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
                "every number carries its unit: m, s, rad, N, N·m, N/m, N·s/m, N·m/rad, N·m·s/rad",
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

    pub(super) fn statement(&mut self, gains: &mut HandGains) -> Result<Statement, OperatorError> {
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
            Some("turn") => Statement::Hand(at, self.turn()?),
            Some("wrench") => Statement::Wrench(self.wrench(at)?),
            Some("csv") => return self.csv(at),
            _ => {
                return Err(self.error(
                    format!(
                        "expected hold, release, move, turn, wrench or csv after the time, found {found}"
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

    fn turn(&mut self) -> Result<HandCommand, OperatorError> {
        self.keyword(
            "by",
            "`turn by [rx, ry, rz] rad over D s`: a rotation vector, world frame",
        )?;
        let rotation = self.vector("a rotation component")?;
        self.unit("rad")?;
        let angle = rotation.iter().map(|x| x * x).sum::<f64>().sqrt();
        if angle > std::f64::consts::PI {
            return Err(self.error(
                format!("a turn of {angle:.3} rad is more than half a turn"),
                "turn at most π rad in one statement; split a larger turn in two",
            ));
        }
        self.keyword("over", "a turn ends with its duration: `over 1 s`")?;
        Ok(HandCommand::TurnBy {
            rotation,
            duration: self.duration()?,
        })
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
