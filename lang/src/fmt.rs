//! The canonical layout of a `.task` file (`taskc fmt`).
//!
//! [`format()`] parses the source and, when it has no error, prints it back in the canonical
//! layout; a source with an error is not formatted (its diagnostics are returned). Formatting
//! is idempotent (`format(format(x)) == format(x)`) and does not change the program: the IR of
//! the formatted text is the IR of the source.
//!
//! # The canonical layout
//!
//! - Items are separated by one blank line; consecutive `use` lines and consecutive `dmp`
//!   lines stay together (no blank line between them).
//! - A task is `task NAME: TYPE {` (or `task NAME: TEMPLATE {`), one property per line
//!   indented by 4 spaces, then `}`; a task written without a body (`task rest:
//!   posture_damping`) stays one line. The property keyword is padded to 8 columns
//!   (`    axes    world.xyz`); the longer `gains.linear` and `gains.angular` are padded to 15
//!   (`    gains.linear   D 80`). Optional commas between properties are dropped. One blank
//!   line between two properties is kept when the source has one (more become one).
//! - A robot is `robot NAME {`, one property per line (`    joints  [a, b]`,
//!   `    frame   ee: ee_link`), keywords padded to 8, blank lines kept as in a task, then `}`.
//! - A per-block source (`position: …, orientation: …`) puts one block per line, the later
//!   ones aligned under the first. A `fn(t) […]` vector whose line would pass column 100 puts
//!   one element per line, aligned after its `[`.
//! - `run {` has one setting per line, indented by 4, the keywords padded to 10 columns
//!   (`    rate      500 Hz`), or all to 14 when the block has `duration_law` or `objective`.
//!   Consecutive `priority` statements stay together. `priority matrix {` has one row per line.
//! - `gains M 1, D 80, K 300` keeps the gains in written order; a bound is `LOW .. HIGH`;
//!   vectors are `[a, b, c]`; arguments `key: value`; a chain `priority a > b > c`; a soft
//!   level `priority a ~ b : 0.5`; a quantity `VALUE UNIT` with one space.
//! - Number literals are written exactly as in the source (the text of their span), so no
//!   value changes.
//! - Expressions have one space around every binary operator (`2 * pi * t / 5`, `t ^ 2`),
//!   none after unary minus or inside parentheses; parentheses are those the precedence needs
//!   plus a unary minus as an exponent (`2 ^ (-t)`), redundant ones dropped and the tree
//!   unchanged. The printer is the IR's too ([`crate::expr::text`]).
//! - The file ends with one newline; lines have no trailing spaces.
//!
//! # Comments
//!
//! Comments come from the side table [`ast::File::comments`]; each one is printed exactly
//! once, verbatim.
//!
//! - A comment with code before it on its line is a trailing comment of the line (property,
//!   setting, header, `}`, or block of a per-block source) that contains or precedes it: it
//!   goes at the end of that line, at the column it has in the source when that leaves at
//!   least two spaces after the code and is at most column 100 (so hand-aligned comments stay
//!   aligned), else after two spaces. Further comments on the same line follow after two spaces. When several trailing comments meet on one line and a `//` comment is
//!   not the last of them, the ones before the last move to their own lines above it.
//! - A comment on its own line stays on its own line before the construct that follows it,
//!   with that construct's indentation (inside a body, before `}`, the body's). One blank line
//!   before such a comment, or between it and the construct, is kept when the source has one.
//! - Comments after the last item stay at the end of the file.

use crate::ast::{
    self, AxesKind, AxisFrame, CommentKind, FnBody, Item, PriorityStmt, PropKind, QuantityValue,
    RunSettingKind, SourceKind,
};
use crate::{Diagnostic, Span};

/// Formats one `.task` source in the canonical layout (see the module docs).
///
/// Returns the diagnostics instead when the source has an error (a syntax error, or a source
/// too large to parse); such a source is never formatted.
pub fn format(source: &str) -> Result<String, Vec<Diagnostic>> {
    let (file, diags) = crate::parse(0, source);
    if diags.iter().any(Diagnostic::is_error) {
        return Err(diags);
    }
    let Some(file) = file else {
        return Err(diags);
    };
    Ok(Printer::new(source).file(&file))
}

/// One output line group of the layout, tied to where it starts in the source.
struct Unit {
    /// Where the construct starts in the source (comments attach by this offset).
    start: usize,
    /// The indentation of the construct's first line.
    indent: usize,
    /// The indentation of own-line comments before it.
    comment_indent: usize,
    /// The lines, without indentation for the first one (later lines carry their own).
    lines: Vec<String>,
    /// Whether a blank line separates it from the unit before (for items).
    blank_before: bool,
    /// Whether to keep one blank line before it (and its leading comments) when the source
    /// has one (for properties after the first of a body).
    keep_blank: bool,
    /// Own-line comments before it (indices into the comment table).
    leading: Vec<usize>,
    /// Where each line's text starts in the source (a trailing comment goes to the last line
    /// starting before it).
    line_starts: Vec<usize>,
    /// Comments at the end of each line.
    trailing: Vec<Vec<usize>>,
}

struct Printer<'a> {
    src: &'a str,
    units: Vec<Unit>,
}

/// Property keywords are padded to this width (4 spaces of indentation not included).
const PROP_COLUMN: usize = 8;
/// The width for the long keywords `gains.linear` and `gains.angular`.
const LONG_PROP_COLUMN: usize = 15;
/// Run setting keywords are padded to this width.
const RUN_COLUMN: usize = 10;
/// The width of a run block with `duration_law` or `objective`.
const LONG_RUN_COLUMN: usize = 14;
/// A trailing comment keeps its source column only up to this column.
const MAX_COMMENT_COLUMN: usize = 100;
/// A `fn` vector source whose line would pass this column puts one element per line.
const MAX_SOURCE_COLUMN: usize = 100;
/// The indentation of bodies.
const INDENT: usize = 4;

fn pad(keyword: &str, width: usize) -> String {
    format!("{keyword:<width$}")
}

fn usize_of(offset: u32) -> usize {
    usize::try_from(offset).unwrap_or(usize::MAX)
}

impl<'a> Printer<'a> {
    fn new(src: &'a str) -> Self {
        Printer {
            src,
            units: Vec::new(),
        }
    }

    fn text(&self, span: Span) -> &'a str {
        self.src
            .get(usize_of(span.start)..usize_of(span.end))
            .unwrap_or("")
    }

    fn push(&mut self, start: u32, indent: usize, comment_indent: usize, lines: Vec<String>) {
        let start = usize_of(start);
        self.units.push(Unit {
            start,
            indent,
            comment_indent,
            line_starts: vec![start; lines.len()],
            trailing: vec![Vec::new(); lines.len()],
            lines,
            blank_before: false,
            keep_blank: false,
            leading: Vec::new(),
        });
    }

    fn file(mut self, file: &ast::File) -> String {
        let mut previous: Option<&Item> = None;
        for item in &file.items {
            let first = self.units.len();
            self.item(item);
            let together = matches!(
                (previous, item),
                (Some(Item::Use(_)), Item::Use(_))
                    | (Some(Item::Dmp(_)), Item::Dmp(_))
                    | (Some(Item::Priority(_)), Item::Priority(_))
            );
            if let Some(unit) = self.units.get_mut(first) {
                unit.blank_before = previous.is_some() && !together;
            }
            previous = Some(item);
        }
        let end_comments = self.attach(&file.comments);
        self.render(&file.comments, &end_comments)
    }

    /// Attaches every comment to a unit; returns those after the last unit.
    fn attach(&mut self, comments: &[ast::Comment]) -> Vec<usize> {
        let mut at_end = Vec::new();
        for (i, comment) in comments.iter().enumerate() {
            let start = usize_of(comment.span.start);
            let end = usize_of(comment.span.end);
            if self.own_line(start) {
                match self.units.iter_mut().find(|u| u.start >= end) {
                    Some(unit) => unit.leading.push(i),
                    None => at_end.push(i),
                }
            } else {
                match self.units.iter_mut().rev().find(|u| u.start <= start) {
                    Some(unit) => {
                        let line = unit
                            .line_starts
                            .iter()
                            .rposition(|&s| s <= start)
                            .unwrap_or(0);
                        if let Some(trailing) = unit.trailing.get_mut(line) {
                            trailing.push(i);
                        }
                    }
                    None => match self.units.first_mut() {
                        Some(unit) => unit.leading.push(i),
                        None => at_end.push(i),
                    },
                }
            }
        }
        // A `//` comment that is not the last of its line's trailing comments would swallow
        // the ones after it: move all but the last above the line.
        for unit in &mut self.units {
            for trailing in &mut unit.trailing {
                let line_comment_before_last = trailing.split_last().is_some_and(|(_, rest)| {
                    rest.iter()
                        .any(|&c| comments.get(c).is_some_and(|c| c.kind == CommentKind::Line))
                });
                if line_comment_before_last {
                    let last = trailing.pop();
                    unit.leading.append(trailing);
                    trailing.extend(last);
                }
            }
        }
        at_end
    }

    /// Whether only whitespace precedes `offset` on its line.
    fn own_line(&self, offset: usize) -> bool {
        let before = self.src.get(..offset).unwrap_or("");
        let line = before.rsplit('\n').next().unwrap_or("");
        line.trim().is_empty()
    }

    /// The column (in characters, from 0) of `offset` on its line.
    fn column(&self, offset: usize) -> usize {
        let before = self.src.get(..offset).unwrap_or("");
        before.rsplit('\n').next().map_or(0, |l| l.chars().count())
    }

    /// Whether the line before the line of `offset` is blank.
    fn blank_line_before(&self, offset: usize) -> bool {
        let before = self.src.get(..offset).unwrap_or("");
        let mut lines = before.rsplit('\n');
        // The part of the current line before `offset`.
        lines.next();
        lines.next().is_some_and(|l| l.trim().is_empty()) && lines.next().is_some()
    }

    fn render(&self, comments: &[ast::Comment], at_end: &[usize]) -> String {
        let mut out = String::new();
        let comment_text = |i: usize| comments.get(i).map_or("", |c| self.text(c.span));
        for unit in &self.units {
            let first_start = unit
                .leading
                .first()
                .and_then(|&c| comments.get(c))
                .map_or(unit.start, |c| usize_of(c.span.start));
            let kept = unit.keep_blank
                && self.own_line(first_start)
                && self.blank_line_before(first_start);
            if (unit.blank_before || kept) && !out.is_empty() {
                out.push('\n');
            }
            for (n, &c) in unit.leading.iter().enumerate() {
                let start = comments.get(c).map_or(0, |c| usize_of(c.span.start));
                if n > 0 && self.blank_line_before(start) {
                    out.push('\n');
                }
                out.push_str(&" ".repeat(unit.comment_indent));
                out.push_str(comment_text(c));
                out.push('\n');
            }
            if !unit.leading.is_empty() && self.blank_line_before(unit.start) {
                out.push('\n');
            }
            for (n, (line, trailing)) in unit.lines.iter().zip(&unit.trailing).enumerate() {
                if n == 0 {
                    out.push_str(&" ".repeat(unit.indent));
                }
                out.push_str(line);
                for (k, &c) in trailing.iter().enumerate() {
                    let width = out.rsplit('\n').next().map_or(0, |l| l.chars().count());
                    let column = if k == 0 {
                        comments
                            .get(c)
                            .map_or(0, |c| self.column(usize_of(c.span.start)))
                    } else {
                        0
                    };
                    let column = if column <= MAX_COMMENT_COLUMN {
                        column
                    } else {
                        0
                    };
                    out.push_str(&" ".repeat(column.saturating_sub(width).max(2)));
                    out.push_str(comment_text(c));
                }
                out.push('\n');
            }
        }
        for &c in at_end {
            let start = comments.get(c).map_or(0, |c| usize_of(c.span.start));
            if !out.is_empty() && self.blank_line_before(start) {
                out.push('\n');
            }
            out.push_str(comment_text(c));
            out.push('\n');
        }
        out
    }

    fn item(&mut self, item: &Item) {
        match item {
            Item::Use(u) => {
                let path: Vec<&str> = u.path.iter().map(|i| i.name.as_str()).collect();
                self.push(u.span.start, 0, 0, vec![format!("use {}", path.join("::"))]);
            }
            Item::Dmp(d) => {
                let line = format!("dmp {} from {}", d.name.name, self.text(d.path.span));
                self.push(d.span.start, 0, 0, vec![line]);
            }
            Item::Robot(r) => {
                self.push(
                    r.span.start,
                    0,
                    0,
                    vec![format!("robot {} {{", r.name.name)],
                );
                for (n, prop) in r.props.iter().enumerate() {
                    let line = self.robot_prop(&prop.kind);
                    self.push(prop.span.start, INDENT, INDENT, vec![line]);
                    self.keep_blank(n);
                }
                self.close(r.span);
            }
            Item::Task(t) => {
                let base = match &t.base {
                    ast::TaskBase::Type(kind) => kind.as_str(),
                    ast::TaskBase::Template(id) => id.name.as_str(),
                };
                let header = format!("task {}: {base}", t.name.name);
                if !t.body {
                    self.push(t.span.start, 0, 0, vec![header]);
                    return;
                }
                self.push(t.span.start, 0, 0, vec![format!("{header} {{")]);
                for (n, prop) in t.props.iter().enumerate() {
                    let lines = self.prop(&prop.kind);
                    self.push(prop.span.start, INDENT, INDENT, lines);
                    self.keep_blank(n);
                    if let PropKind::Source(source) = &prop.kind {
                        let starts: Vec<u32> =
                            self.source(source).into_iter().map(|(_, at)| at).collect();
                        if let Some(unit) = self.units.last_mut() {
                            for (line_start, at) in unit.line_starts.iter_mut().zip(starts).skip(1)
                            {
                                *line_start = usize_of(at);
                            }
                        }
                    }
                }
                self.close(t.span);
            }
            Item::Priority(p) => self.priority(p),
            Item::Run(r) => {
                self.push(r.span.start, 0, 0, vec!["run {".to_string()]);
                // One value column for the block: the wide one if any keyword needs it.
                let wide = r.settings.iter().any(|setting| {
                    matches!(
                        setting.kind,
                        RunSettingKind::DurationLaw(_) | RunSettingKind::Objective(_)
                    )
                });
                let width = if wide { LONG_RUN_COLUMN } else { RUN_COLUMN };
                for setting in &r.settings {
                    let (keyword, value) = match &setting.kind {
                        RunSettingKind::Rate(q) => ("rate", self.quantity(q)),
                        RunSettingKind::Duration(q) => ("duration", self.quantity(q)),
                        RunSettingKind::Phase(law) => ("phase", self.law(law)),
                        RunSettingKind::DurationLaw(law) => ("duration_law", self.law(law)),
                        RunSettingKind::Objective(name) => ("objective", name.name.clone()),
                        RunSettingKind::Start(q) => ("start", self.quantity(q)),
                    };
                    let line = format!("{}{value}", pad(keyword, width));
                    self.push(setting.span.start, INDENT, INDENT, vec![line]);
                }
                self.close(r.span);
            }
        }
    }

    /// Marks the unit just pushed, the `n`th of a body, to keep one blank line before it when
    /// the source has one (never before the first).
    fn keep_blank(&mut self, n: usize) {
        if let Some(unit) = self.units.last_mut() {
            unit.keep_blank = n > 0;
        }
    }

    fn robot_prop(&self, kind: &ast::RobotPropKind) -> String {
        let (keyword, value) = match kind {
            ast::RobotPropKind::Model(path) => ("model", self.text(path.span).to_string()),
            ast::RobotPropKind::Base(link) => ("base", link.name.clone()),
            ast::RobotPropKind::Joints(joints) => {
                let names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
                ("joints", format!("[{}]", names.join(", ")))
            }
            ast::RobotPropKind::Frame { name, link } => {
                ("frame", format!("{}: {}", name.name, link.name))
            }
            ast::RobotPropKind::Home(v) => ("home", self.vector(v)),
        };
        format!("{}{value}", pad(keyword, PROP_COLUMN))
    }

    /// The closing `}` of a block whose span ends with it.
    fn close(&mut self, span: Span) {
        self.push(span.end.saturating_sub(1), 0, INDENT, vec!["}".to_string()]);
    }

    fn priority(&mut self, p: &PriorityStmt) {
        match p {
            PriorityStmt::Chain { tasks, span } => {
                let names: Vec<&str> = tasks.iter().map(|t| t.name.as_str()).collect();
                let line = format!("priority {}", names.join(" > "));
                self.push(span.start, 0, 0, vec![line]);
            }
            PriorityStmt::Soft {
                high,
                low,
                level,
                span,
            } => {
                let line = format!(
                    "priority {} ~ {} : {}",
                    high.name,
                    low.name,
                    self.text(level.span)
                );
                self.push(span.start, 0, 0, vec![line]);
            }
            PriorityStmt::Matrix { rows, span } => {
                self.push(span.start, 0, 0, vec!["priority matrix {".to_string()]);
                for row in rows {
                    let line = format!("{}: {}", row.task.name, self.vector(&row.entries));
                    self.push(row.span.start, INDENT, INDENT, vec![line]);
                }
                self.close(*span);
            }
        }
    }

    fn prop(&self, kind: &PropKind) -> Vec<String> {
        let (keyword, value): (String, Vec<String>) = match kind {
            PropKind::Frame(f) => ("frame".into(), vec![f.name.clone()]),
            PropKind::Axes(blocks) => {
                let blocks: Vec<String> = blocks.iter().map(|b| axes_block(&b.kind)).collect();
                ("axes".into(), vec![blocks.join(", ")])
            }
            PropKind::Source(s) => (
                "source".into(),
                self.source(s).into_iter().map(|(line, _)| line).collect(),
            ),
            PropKind::Gains(g) => {
                let keyword = match g.block {
                    None => "gains",
                    Some(ast::GainBlock::Linear) => "gains.linear",
                    Some(ast::GainBlock::Angular) => "gains.angular",
                };
                let gains: Vec<String> = g
                    .gains
                    .iter()
                    .map(|gain| {
                        let name = match gain.name {
                            ast::GainName::M => "M",
                            ast::GainName::D => "D",
                            ast::GainName::K => "K",
                        };
                        format!("{name} {}", self.quantity(&gain.value))
                    })
                    .collect();
                (keyword.into(), vec![gains.join(", ")])
            }
            PropKind::Bound(b) => {
                let kind = match b.kind {
                    ast::BoundKind::Position => "position",
                    ast::BoundKind::Velocity => "velocity",
                    ast::BoundKind::Acceleration => "acceleration",
                };
                let line = format!(
                    "{kind} {} .. {}",
                    self.quantity(&b.low),
                    self.quantity(&b.high)
                );
                ("bound".into(), vec![line])
            }
            PropKind::Limits(_) => ("limits".into(), vec!["joints".into()]),
            PropKind::Level(n) => ("level".into(), vec![self.text(n.span).to_string()]),
        };
        let width = if keyword.len() + 2 > PROP_COLUMN {
            LONG_PROP_COLUMN
        } else {
            PROP_COLUMN
        };
        let head = pad(&keyword, width);
        let continuation = " ".repeat(INDENT + width);
        value
            .into_iter()
            .enumerate()
            .map(|(n, v)| {
                if n == 0 {
                    format!("{head}{v}")
                } else {
                    format!("{continuation}{v}")
                }
            })
            .collect()
    }

    /// A source's lines in the value column, each with the source offset it starts at: one line,
    /// or one per block of a per-block source; a `fn` vector that would pass column
    /// [`MAX_SOURCE_COLUMN`] puts one element per line, aligned after its `[`.
    fn source(&self, s: &ast::Source) -> Vec<(String, u32)> {
        match &s.kind {
            SourceKind::Blocks(blocks) => {
                let count = blocks.len();
                let mut out = Vec::new();
                for (n, b) in blocks.iter().enumerate() {
                    let name = match b.block {
                        ast::Block::Position => "position: ",
                        ast::Block::Orientation => "orientation: ",
                    };
                    let mut lines = self.simple_lines(&b.source, name.len());
                    for (k, (line, _)) in lines.iter_mut().enumerate() {
                        let lead = if k == 0 {
                            name.to_string()
                        } else {
                            " ".repeat(name.len())
                        };
                        *line = format!("{lead}{line}");
                    }
                    if let Some(first) = lines.first_mut() {
                        first.1 = b.span.start;
                    }
                    if n + 1 < count
                        && let Some(last) = lines.last_mut()
                    {
                        last.0.push(',');
                    }
                    out.extend(lines);
                }
                out
            }
            _ => self.simple_lines(s, 0),
        }
    }

    /// One simple source as lines (see [`Printer::source`]); `indent` is how far right of the
    /// value column it starts.
    fn simple_lines(&self, src: &ast::Source, indent: usize) -> Vec<(String, u32)> {
        let one = self.simple_source(&src.kind);
        if let SourceKind::Function(f) = &src.kind
            && let FnBody::Vector(es) = &f.body
            && es.len() > 1
            && INDENT + PROP_COLUMN + indent + one.len() > MAX_SOURCE_COLUMN
        {
            let head = format!("fn({}) [", f.param.name);
            let pad = " ".repeat(head.len());
            let unit = f
                .unit
                .as_ref()
                .map_or(String::new(), |u| format!(" {}", u.text));
            let last = es.len() - 1;
            return es
                .iter()
                .enumerate()
                .map(|(k, e)| {
                    let text = self.expr(e);
                    let line = match k {
                        0 => format!("{head}{text},"),
                        k if k == last => format!("{pad}{text}]{unit}"),
                        _ => format!("{pad}{text},"),
                    };
                    (line, if k == 0 { src.span.start } else { e.span.start })
                })
                .collect();
        }
        vec![(one, src.span.start)]
    }

    fn simple_source(&self, kind: &SourceKind) -> String {
        match kind {
            SourceKind::Zero => "zero".into(),
            SourceKind::Init => "init".into(),
            SourceKind::FtSensor => "ft_sensor".into(),
            SourceKind::Constant(q) => self.quantity(q),
            SourceKind::Dmp(r) => format!("dmp({}{})", dmp_ref(r), self.goals(r)),
            SourceKind::DmpMpc { dmp, args } => format!(
                "dmp_mpc({}{}{})",
                dmp_ref(dmp),
                self.trailing_args(args),
                self.goals(dmp)
            ),
            SourceKind::Object { name, args } => {
                format!("object({}{})", name.name, self.trailing_args(args))
            }
            SourceKind::Function(f) => {
                let body = match &f.body {
                    FnBody::Scalar(e) => self.expr(e),
                    FnBody::Vector(es) => {
                        let es: Vec<String> = es.iter().map(|e| self.expr(e)).collect();
                        format!("[{}]", es.join(", "))
                    }
                };
                match &f.unit {
                    Some(u) => format!("fn({}) {body} {}", f.param.name, u.text),
                    None => format!("fn({}) {body}", f.param.name),
                }
            }
            // Blocks do not nest; print them on one line should one ever appear here.
            SourceKind::Blocks(_) => String::new(),
        }
    }

    /// `, goal: object(NAME, args…)` for every goal of a DMP source.
    fn goals(&self, r: &ast::DmpRef) -> String {
        r.goals
            .iter()
            .map(|g| {
                format!(
                    ", goal: object({}{})",
                    g.name.name,
                    self.trailing_args(&g.args)
                )
            })
            .collect()
    }

    /// `, key: value` for every argument.
    fn trailing_args(&self, args: &[ast::Arg]) -> String {
        args.iter().map(|a| format!(", {}", self.arg(a))).collect()
    }

    fn arg(&self, a: &ast::Arg) -> String {
        format!("{}: {}", a.key.name, self.quantity(&a.value))
    }

    fn law(&self, law: &ast::Law) -> String {
        if law.args.is_empty() {
            law.name.name.clone()
        } else {
            let args: Vec<String> = law.args.iter().map(|a| self.arg(a)).collect();
            format!("{}({})", law.name.name, args.join(", "))
        }
    }

    fn quantity(&self, q: &ast::Quantity) -> String {
        let value = match &q.value {
            QuantityValue::Scalar(n) => self.text(n.span).to_string(),
            QuantityValue::Vector(v) => self.vector(v),
        };
        match &q.unit {
            Some(u) => format!("{value} {}", u.text),
            None => value,
        }
    }

    fn vector(&self, v: &ast::Vector) -> String {
        let elements: Vec<&str> = v.elements.iter().map(|n| self.text(n.span)).collect();
        format!("[{}]", elements.join(", "))
    }

    fn expr(&self, e: &ast::Expr) -> String {
        crate::expr::text(e, "", &|e, _| number_literal(self.text(e.span)).to_string())
    }
}

/// The number literal inside the text of a number expression's span, which may be wrapped in
/// parentheses, whitespace and comments.
fn number_literal(text: &str) -> &str {
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        match bytes.get(i) {
            Some(b'/') if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes.get(i) != Some(&b'\n') {
                    i += 1;
                }
            }
            Some(b'/') if bytes.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i < bytes.len()
                    && !(bytes.get(i) == Some(&b'*') && bytes.get(i + 1) == Some(&b'/'))
                {
                    i += 1;
                }
                i += 2;
            }
            Some(b) if b.is_ascii_digit() => break,
            _ => i += 1,
        }
    }
    let start = i.min(bytes.len());
    let mut end = start;
    while let Some(&b) = bytes.get(end) {
        let exponent_sign = (b == b'+' || b == b'-')
            && end > start
            && matches!(bytes.get(end - 1), Some(b'e' | b'E'));
        if b.is_ascii_digit() || b == b'.' || b == b'e' || b == b'E' || exponent_sign {
            end += 1;
        } else {
            break;
        }
    }
    text.get(start..end).unwrap_or(text)
}

fn dmp_ref(r: &ast::DmpRef) -> String {
    match &r.part {
        Some(part) => format!("{}.{}", r.name.name, part.name),
        None => r.name.name.clone(),
    }
}

fn axes_block(kind: &AxesKind) -> String {
    match kind {
        AxesKind::Cartesian { frame, components } => {
            let frame = match frame {
                AxisFrame::World => "world",
                AxisFrame::Task => "frame",
            };
            let components: String = components
                .iter()
                .map(|a| match a {
                    ast::Axis::X => "x",
                    ast::Axis::Y => "y",
                    ast::Axis::Z => "z",
                    ast::Axis::Rx => "rx",
                    ast::Axis::Ry => "ry",
                    ast::Axis::Rz => "rz",
                })
                .collect();
            format!("{frame}.{components}")
        }
        AxesKind::AllJoints => "joints.all".into(),
        AxesKind::Joints(names) => {
            let names: Vec<&str> = names.iter().map(|n| n.name.as_str()).collect();
            format!("joints[{}]", names.join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::format;

    fn fmt(source: &str) -> String {
        match format(source) {
            Ok(text) => text,
            Err(diags) => panic!("not formatted: {diags:?}"),
        }
    }

    #[test]
    fn items_properties_and_expressions_get_the_canonical_layout() {
        let source = "use std::tiago\nuse std::extra\ntask a: joint.position { source fn(t) 2*pi*t/5+(t) rad gains D 80 }\npriority a>b\n";
        let expected = "use std::tiago\nuse std::extra\n\ntask a: joint.position {\n    source  fn(t) 2 * pi * t / 5 + t rad\n    gains   D 80\n}\n\npriority a > b\n";
        assert_eq!(fmt(source), expected);
        assert_eq!(fmt(expected), expected);
    }

    #[test]
    fn parentheses_the_tree_needs_are_kept() {
        let source =
            "task a: joint.position { source fn(t) (-t)^2 - (t - 1) / (2 * (t + 1)) + 2^-t rad }\n";
        let out = fmt(source);
        assert!(
            out.contains("fn(t) (-t) ^ 2 - (t - 1) / (2 * (t + 1)) + 2 ^ (-t) rad"),
            "{out}"
        );
    }

    #[test]
    fn comments_are_kept_once() {
        let source =
            "// a\ntask a: joint.position { // b\n  source zero /* c */\n  // d\n}\n// e\n";
        let out = fmt(source);
        assert_eq!(
            out,
            "// a\ntask a: joint.position {  // b\n    source  zero  /* c */\n    // d\n}\n// e\n"
        );
        assert_eq!(fmt(&out), out);
    }

    #[test]
    fn a_syntax_error_is_returned_not_formatted() {
        assert!(format("task a: joint.position { gains D }\n").is_err());
    }
}
