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

mod comments;
mod layout;
#[cfg(test)]
mod tests;

use crate::ast::{self, Item};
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
}
