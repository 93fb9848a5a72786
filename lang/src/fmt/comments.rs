//! Comments: attaching each comment of the side table to a unit of the layout, and rendering
//! the units with their comments (the rules are in the module docs of [`super`]).

use super::{MAX_COMMENT_COLUMN, Printer, usize_of};
use crate::ast::{self, CommentKind};

impl Printer<'_> {
    /// Attaches every comment to a unit; returns those after the last unit.
    pub(super) fn attach(&mut self, comments: &[ast::Comment]) -> Vec<usize> {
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

    pub(super) fn render(&self, comments: &[ast::Comment], at_end: &[usize]) -> String {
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
}
