//! Diagnostics → text in a rustc-like layout: no terminal width probing, the same bytes on every
//! machine (for golden tests and the `taskc` command). [`render`] writes plain text;
//! [`render_styled`] with [`Style::Ansi`] adds ANSI colours around the same characters (the
//! binary decides when, from `--color` and `NO_COLOR`; messages themselves never hold colour).
//!
//! ```text
//! error[task::syntax::unknown_unit]: unknown unit `furlongs`
//!  --> reach.task:3:14
//!   |
//! 3 |     source 5 furlongs
//!   |              ^^^^^^^^ not a unit taskc knows
//!   |
//!   = help: write one of m, rad, …
//! ```

use std::fmt::Write as _;

use crate::diagnostic::Diagnostic;

/// Source lines wider than this many columns are cut around the span.
const MAX_LINE: usize = 80;

/// Columns of context kept before the span when a line is cut.
const CONTEXT: usize = 20;

/// Largest char boundary of `source` at or below `offset`.
fn floor_boundary(source: &str, offset: usize) -> usize {
    let mut i = offset.min(source.len());
    while !source.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The 1-based line and column (in characters) of byte `offset` of `source`.
pub fn line_col(source: &str, offset: u32) -> (usize, usize) {
    let offset = floor_boundary(source, offset as usize);
    let before = source.get(..offset).unwrap_or_default();
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = before.matches('\n').count() + 1;
    let col = before.get(line_start..).unwrap_or_default().chars().count() + 1;
    (line, col)
}

/// One source line as displayed (tabs as four spaces, control characters as `�`), with the
/// display column where each character starts.
fn display(line: &str) -> (Vec<char>, Vec<usize>) {
    let mut shown = Vec::new();
    let mut starts = Vec::new();
    for c in line.chars() {
        starts.push(shown.len());
        match c {
            '\t' => shown.extend([' '; 4]),
            c if c.is_control() => shown.push('\u{FFFD}'),
            c => shown.push(c),
        }
    }
    starts.push(shown.len());
    (shown, starts)
}

/// Whether [`render_styled`] colours its text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// Plain text, as [`render`].
    #[default]
    Plain,
    /// ANSI SGR colours as rustc uses them: the severity and the carets in red (error), yellow
    /// (warning) or cyan (advice), the gutter in blue, the headline and `help` bold.
    Ansi,
}

/// The SGR sequences of one diagnostic's parts; all empty for [`Style::Plain`].
struct Paint {
    /// The severity word and the carets.
    level: &'static str,
    /// The headline's message and the word `help`.
    bold: &'static str,
    /// The gutter: `-->`, `|`, `=`, line numbers.
    gutter: &'static str,
    /// Back to the terminal's default.
    reset: &'static str,
}

impl Paint {
    fn new(style: Style, severity: crate::Severity) -> Paint {
        match style {
            Style::Plain => Paint {
                level: "",
                bold: "",
                gutter: "",
                reset: "",
            },
            Style::Ansi => Paint {
                level: match severity {
                    crate::Severity::Error => "\x1b[1;31m",
                    crate::Severity::Warning => "\x1b[1;33m",
                    crate::Severity::Advice => "\x1b[1;36m",
                },
                bold: "\x1b[1m",
                gutter: "\x1b[1;34m",
                reset: "\x1b[0m",
            },
        }
    }
}

/// Renders `diagnostics` about the file `file_name` whose text is `source`, as plain text.
pub fn render(diagnostics: &[Diagnostic], file_name: &str, source: &str) -> String {
    render_styled(diagnostics, file_name, source, Style::Plain)
}

/// [`render`], coloured when `style` is [`Style::Ansi`]: the same text once the escape
/// sequences are removed.
pub fn render_styled(
    diagnostics: &[Diagnostic],
    file_name: &str,
    source: &str,
    style: Style,
) -> String {
    let mut out = String::new();
    for (i, d) in diagnostics.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        render_one(
            &mut out,
            d,
            file_name,
            source,
            &Paint::new(style, d.severity),
        );
    }
    out
}

fn render_one(out: &mut String, d: &Diagnostic, file_name: &str, source: &str, p: &Paint) {
    let start = floor_boundary(source, d.span.start as usize);
    let end = floor_boundary(source, d.span.end as usize).max(start);
    let (line_no, col) = line_col(source, start as u32);
    let line_start = source
        .get(..start)
        .unwrap_or_default()
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let rest = source.get(line_start..).unwrap_or_default();
    let line = rest.split('\n').next().unwrap_or_default();
    let line = line.strip_suffix('\r').unwrap_or(line);
    let line_end = line_start + line.len();

    let (shown, starts) = display(line);
    let col_of = |byte: usize| {
        let chars = source
            .get(line_start..byte.min(line_end))
            .unwrap_or_default()
            .chars()
            .count();
        starts.get(chars).copied().unwrap_or(shown.len())
    };
    let caret_start = col_of(start);
    let caret_end = if end > line_end {
        shown.len().max(caret_start + 1)
    } else {
        col_of(end).max(caret_start + 1)
    };

    // Cut long lines around the span.
    let (mut from, mut to) = (0, shown.len());
    if shown.len() > MAX_LINE {
        from = caret_start.saturating_sub(CONTEXT);
        to = (from + MAX_LINE).min(shown.len());
    }
    let lead = if from > 0 { "…" } else { "" };
    let tail = if to < shown.len() { "…" } else { "" };
    let text: String = shown.get(from..to).unwrap_or_default().iter().collect();
    let pad = caret_start - from + usize::from(from > 0);
    let width = caret_end.min(to.max(caret_start + 1)) - caret_start;

    let gutter = line_no.to_string().len();
    let blank = " ".repeat(gutter);
    let Paint {
        level,
        bold,
        gutter: g,
        reset: r,
    } = *p;
    let _ = writeln!(
        out,
        "{level}{}[{}]{r}{bold}: {}{r}",
        d.severity.as_str(),
        d.code,
        d.message
    );
    let _ = writeln!(out, "{blank}{g}-->{r} {file_name}:{line_no}:{col}");
    let _ = writeln!(out, "{blank} {g}|{r}");
    let _ = writeln!(out, "{g}{line_no} |{r} {lead}{text}{tail}");
    let carets = "^".repeat(width.max(1));
    let label = if d.label.is_empty() {
        String::new()
    } else {
        format!(" {}", d.label)
    };
    let _ = writeln!(
        out,
        "{blank} {g}|{r} {}{level}{carets}{label}{r}",
        " ".repeat(pad)
    );
    if !d.help.is_empty() {
        let _ = writeln!(out, "{blank} {g}|{r}");
        let _ = writeln!(out, "{blank} {g}={r} {bold}help{r}: {}", d.help);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Span;

    fn diag(start: u32, end: u32) -> Diagnostic {
        Diagnostic::error(
            "task::test::x",
            "something is wrong",
            Span::new(0, start, end),
        )
        .with_label("here")
        .with_help("fix it")
    }

    #[test]
    fn line_and_column_count_characters() {
        let src = "ab\ncé\tx\n";
        assert_eq!(line_col(src, 0), (1, 1));
        assert_eq!(line_col(src, 3), (2, 1));
        assert_eq!(line_col(src, 7), (2, 4)); // after `c`, `é` (2 bytes), tab
        assert_eq!(line_col(src, 99), (3, 1));
    }

    #[test]
    fn renders_like_rustc_without_colour() {
        let src = "use std::tiago\ntask a: joint.position {\n\tsource 5 furlongs\n}\n";
        let start = src.find("furlongs").unwrap() as u32;
        let text = render(&[diag(start, start + 8)], "a.task", src);
        assert_eq!(
            text,
            "error[task::test::x]: something is wrong\n \
             --> a.task:3:11\n  \
             |\n\
             3 |     source 5 furlongs\n  \
             |              ^^^^^^^^ here\n  \
             |\n  \
             = help: fix it\n"
        );
    }

    /// `text` without its SGR sequences (`ESC [ … m`).
    fn strip_sgr(text: &str) -> String {
        let mut out = String::new();
        let mut chars = text.chars();
        while let Some(c) = chars.next() {
            if c == '\x1b' {
                for c in chars.by_ref() {
                    if c == 'm' {
                        break;
                    }
                }
            } else {
                out.push(c);
            }
        }
        out
    }

    #[test]
    fn ansi_style_colours_the_same_text() {
        let src = "use std::tiago\ntask a: joint.position {\n\tsource 5 furlongs\n}\n";
        let start = src.find("furlongs").unwrap() as u32;
        let warning = Diagnostic::error("task::test::w", "odd", Span::new(0, 0, 3))
            .with_severity(crate::Severity::Warning);
        let diags = [diag(start, start + 8), warning];
        let plain = render(&diags, "a.task", src);
        let ansi = render_styled(&diags, "a.task", src, Style::Ansi);
        assert_ne!(ansi, plain);
        assert_eq!(strip_sgr(&ansi), plain);
        assert!(
            ansi.starts_with("\x1b[1;31merror[task::test::x]\x1b[0m"),
            "{ansi:?}"
        );
        assert!(
            ansi.contains("\x1b[1;33mwarning[task::test::w]"),
            "{ansi:?}"
        );
        assert!(ansi.contains("\x1b[1;31m^^^^^^^^ here\x1b[0m"), "{ansi:?}");
        assert_eq!(render_styled(&diags, "a.task", src, Style::Plain), plain);
    }

    #[test]
    fn zero_width_and_out_of_range_spans_get_one_caret() {
        let src = "run {";
        let text = render(&[diag(5, 5), diag(40, 90)], "r.task", src);
        assert!(text.contains("1 | run {\n  |      ^ here\n"), "{text}");
        assert_eq!(text.matches("--> r.task:1:6").count(), 2, "{text}");
    }

    #[test]
    fn cuts_long_lines_around_the_span() {
        let src = format!("{}@{}", "a".repeat(500), "b".repeat(500));
        let text = render(&[diag(500, 501)], "l.task", &src);
        let line = text.lines().nth(3).unwrap();
        assert!(
            line.starts_with("1 | …aaaa") && line.ends_with("bbb…"),
            "{line}"
        );
        let caret = text.lines().nth(4).unwrap();
        assert_eq!(
            caret.chars().position(|c| c == '^'),
            line.chars().position(|c| c == '@')
        );
    }

    #[test]
    fn spans_over_several_lines_underline_to_the_line_end() {
        let src = "abc\ndef";
        let text = render(&[diag(1, 6)], "m.task", src);
        assert!(text.contains("1 | abc\n  |  ^^ here\n"), "{text}");
    }
}
