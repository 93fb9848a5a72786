//! When taskc colours what it prints: the global `--color auto|always|never` and `NO_COLOR`.
//!
//! `auto` (the default) colours a stream only when it is a terminal and `NO_COLOR` is unset or
//! empty (<https://no-color.org>); `always` colours even into a pipe and over `NO_COLOR`;
//! `never` never does. [`init`] decides once, in `main`; clap's own help and usage errors follow the same choice ([`from_args`] reads it
//! before clap parses). What is coloured: rendered diagnostics on standard error ([`render`]
//! for every command that prints them: `check`, `compile`, `fmt`, `run`, `teach`) and the
//! `error:` word of a failure ([`error_word`]). Machine output (`--format json`, CSVs, the IR)
//! and the REPL's replies are never coloured.

use std::ffi::{OsStr, OsString};
use std::io::IsTerminal as _;
use std::sync::atomic::{AtomicBool, Ordering};

use taskc_lang::{Diagnostic, Style, render_styled};

/// The values of `--color`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ColorWhen {
    /// Colour a stream that is a terminal, unless `NO_COLOR` is set (and not empty).
    #[default]
    Auto,
    /// Always colour, even into a pipe or a file, whatever `NO_COLOR` says.
    Always,
    /// Never colour.
    Never,
}

impl ColorWhen {
    /// The same choice for clap's help and error messages.
    pub fn clap(self) -> clap::ColorChoice {
        match self {
            ColorWhen::Auto => clap::ColorChoice::Auto,
            ColorWhen::Always => clap::ColorChoice::Always,
            ColorWhen::Never => clap::ColorChoice::Never,
        }
    }
}

/// Whether a stream is coloured: `when`, the value of `NO_COLOR` (if set), and whether the
/// stream is a terminal.
pub fn decide(when: ColorWhen, no_color: Option<&OsStr>, is_terminal: bool) -> bool {
    match when {
        ColorWhen::Always => true,
        ColorWhen::Never => false,
        ColorWhen::Auto => is_terminal && no_color.is_none_or(OsStr::is_empty),
    }
}

/// Standard error is coloured. (Nothing taskc prints on standard output is coloured: the IR,
/// JSON, CSV and tables are read by programs as often as by people.)
static STDERR: AtomicBool = AtomicBool::new(false);

/// Decides, once, whether standard error is coloured.
pub fn init(when: ColorWhen) {
    let no_color = std::env::var_os("NO_COLOR");
    let err = decide(when, no_color.as_deref(), std::io::stderr().is_terminal());
    STDERR.store(err, Ordering::Relaxed);
}

/// Standard error is coloured (after [`init`]).
pub fn stderr() -> bool {
    STDERR.load(Ordering::Relaxed)
}

/// The value of the last `--color` among the command's arguments (`--color WHEN` or
/// `--color=WHEN`, before a `--`), if it is one; clap checks the arguments properly afterwards.
pub fn from_args(args: impl IntoIterator<Item = OsString>) -> Option<ColorWhen> {
    let mut found = None;
    let mut args = args.into_iter();
    while let Some(arg) = args.next() {
        let value = match arg.to_str() {
            Some("--") => break,
            Some("--color") => args.next(),
            Some(a) => a.strip_prefix("--color=").map(OsString::from),
            None => None,
        };
        if let Some(value) = value {
            found = <ColorWhen as clap::ValueEnum>::from_str(&value.to_string_lossy(), false).ok();
        }
    }
    found
}

/// Renders diagnostics for standard error: [`taskc_lang::render`], in colour when standard
/// error is coloured.
pub fn render(diagnostics: &[Diagnostic], file_name: &str, source: &str) -> String {
    let style = if stderr() { Style::Ansi } else { Style::Plain };
    render_styled(diagnostics, file_name, source, style)
}

/// `error` for an `error: …` line on standard error, bold red when it is coloured.
pub fn error_word() -> &'static str {
    if stderr() {
        "\x1b[1;31merror\x1b[0m"
    } else {
        "error"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_colours_a_terminal_unless_no_color_is_set_and_not_empty() {
        let set = Some(OsStr::new("1"));
        let empty = Some(OsStr::new(""));
        assert!(decide(ColorWhen::Auto, None, true));
        assert!(decide(ColorWhen::Auto, empty, true));
        assert!(!decide(ColorWhen::Auto, set, true));
        assert!(!decide(ColorWhen::Auto, None, false));
        assert!(decide(ColorWhen::Always, set, false));
        assert!(!decide(ColorWhen::Never, None, true));
    }

    #[test]
    fn reads_the_last_color_option_before_a_double_dash() {
        let args = |a: &[&str]| a.iter().map(OsString::from).collect::<Vec<_>>();
        assert_eq!(from_args(args(&["taskc", "check", "a.task"])), None);
        assert_eq!(
            from_args(args(&["taskc", "--color", "never", "check"])),
            Some(ColorWhen::Never)
        );
        assert_eq!(
            from_args(args(&[
                "taskc",
                "check",
                "--color=always",
                "--color",
                "auto"
            ])),
            Some(ColorWhen::Auto)
        );
        assert_eq!(
            from_args(args(&["taskc", "--color=always", "--", "--color=never"])),
            Some(ColorWhen::Always)
        );
        assert_eq!(from_args(args(&["taskc", "--color", "purple"])), None);
    }
}
