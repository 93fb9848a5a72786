//! Diagnostics: owned, span-carrying error reports with a stable code and a help line.
//!
//! [`Diagnostic`] implements [`miette::Diagnostic`], so a binary with miette's `fancy` feature
//! can render it graphically; the library itself renders with [`crate::render`], plain text
//! without colours, stable for golden tests.

use std::fmt;

use crate::Span;

/// How serious a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Severity {
    /// A hint that needs no change.
    Advice,
    /// Suspicious, but the file is still accepted.
    Warning,
    /// The file is rejected.
    Error,
}

impl Severity {
    /// The word the renderer prints: `error`, `warning`, `advice`.
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Advice => "advice",
            Severity::Warning => "warning",
            Severity::Error => "error",
        }
    }
}

/// One report about a source file: what is wrong, where, and how to fix it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct Diagnostic {
    /// A stable, namespaced code such as `task::syntax::unknown_unit`.
    pub code: &'static str,
    /// One line saying what is wrong, in the user's words.
    pub message: String,
    /// The text the diagnostic points at.
    pub span: Span,
    /// The label printed under the span.
    pub label: String,
    /// How to fix it.
    pub help: String,
    /// How serious it is.
    pub severity: Severity,
}

impl Diagnostic {
    /// An error with `code` and `message` at `span`; label and help start empty.
    pub fn error(code: &'static str, message: impl Into<String>, span: Span) -> Self {
        Diagnostic {
            code,
            message: message.into(),
            span,
            label: String::new(),
            help: String::new(),
            severity: Severity::Error,
        }
    }

    /// The same diagnostic with `label` under its span.
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }

    /// The same diagnostic with `help`.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = help.into();
        self
    }

    /// The same diagnostic with `severity`.
    pub fn with_severity(mut self, severity: Severity) -> Self {
        self.severity = severity;
        self
    }

    /// Whether this diagnostic rejects the file.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

impl From<Span> for miette::SourceSpan {
    fn from(span: Span) -> Self {
        miette::SourceSpan::new((span.start as usize).into(), span.len() as usize)
    }
}

impl From<Severity> for miette::Severity {
    fn from(severity: Severity) -> Self {
        match severity {
            Severity::Advice => miette::Severity::Advice,
            Severity::Warning => miette::Severity::Warning,
            Severity::Error => miette::Severity::Error,
        }
    }
}

impl miette::Diagnostic for Diagnostic {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.code))
    }

    fn severity(&self) -> Option<miette::Severity> {
        Some(self.severity.into())
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        if self.help.is_empty() {
            None
        } else {
            Some(Box::new(&self.help))
        }
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        let label = (!self.label.is_empty()).then(|| self.label.clone());
        Some(Box::new(std::iter::once(
            miette::LabeledSpan::new_with_span(label, miette::SourceSpan::from(self.span)),
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn implements_miette_diagnostic_with_code_help_and_label() {
        let d = Diagnostic::error("task::syntax::unknown_unit", "unknown unit `furlongs`", {
            Span::new(0, 9, 17)
        })
        .with_label("not a unit")
        .with_help("write one of m, s");
        let m: &dyn miette::Diagnostic = &d;
        assert_eq!(
            m.code().map(|c| c.to_string()).as_deref(),
            Some("task::syntax::unknown_unit")
        );
        assert_eq!(
            m.help().map(|h| h.to_string()).as_deref(),
            Some("write one of m, s")
        );
        assert_eq!(m.severity(), Some(miette::Severity::Error));
        let labels: Vec<_> = m.labels().into_iter().flatten().collect();
        assert_eq!(labels.len(), 1);
        assert_eq!(labels[0].offset(), 9);
        assert_eq!(labels[0].len(), 8);
        assert_eq!(labels[0].label(), Some("not a unit"));
        assert_eq!(d.to_string(), "unknown unit `furlongs`");
        let e: &dyn std::error::Error = &d;
        assert!(e.source().is_none());
    }
}
