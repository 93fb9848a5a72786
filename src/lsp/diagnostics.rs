//! The checks' diagnostics as LSP diagnostics: severity, the stable code
//! (`task::ir::unknown_name`), the message with its help, and related locations.
//!
//! The language's [`Diagnostic`] carries one span. Related locations are found here from the
//! file's [`Index`](super::index::Index): every task or DMP the message names in backticks (`` `reach` ``), declared
//! elsewhere in the file, is "declared here"; a duplicate declaration points at the first one.

use lsp_types::{DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Uri};
use taskc_lang::{Diagnostic, Severity};

use super::document::Analysis;
use super::index::SymKind;

/// At most this many related locations per diagnostic (a cycle through many tasks).
const MAX_RELATED: usize = 8;

/// The diagnostics of `analysis` for the document `uri` of `text`.
pub fn to_lsp(uri: &Uri, text: &str, analysis: &Analysis) -> Vec<lsp_types::Diagnostic> {
    analysis
        .diagnostics
        .iter()
        .map(|d| one(uri, text, analysis, d))
        .collect()
}

fn one(uri: &Uri, text: &str, analysis: &Analysis, d: &Diagnostic) -> lsp_types::Diagnostic {
    let mut message = d.message.clone();
    if !d.label.is_empty() {
        message.push_str(&format!(" ({})", d.label));
    }
    if !d.help.is_empty() {
        message.push_str(&format!("\nhelp: {}", d.help));
    }
    let related = related(uri, text, analysis, d);
    lsp_types::Diagnostic {
        range: analysis.lines.range(text, d.span),
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
            Severity::Advice => DiagnosticSeverity::HINT,
        }),
        code: Some(NumberOrString::String(d.code.to_string())),
        source: Some("taskc".to_string()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..Default::default()
    }
}

/// The declarations of the tasks and DMPs `d`'s message names, other than where `d` points.
fn related(
    uri: &Uri,
    text: &str,
    analysis: &Analysis,
    d: &Diagnostic,
) -> Vec<DiagnosticRelatedInformation> {
    let mut out = Vec::new();
    for name in quoted(&d.message) {
        for kind in [SymKind::Task, SymKind::Dmp] {
            let decls: Vec<_> = analysis
                .index
                .occurrences(kind, name)
                .into_iter()
                .filter(|o| o.def)
                .collect();
            // A duplicate: the first declaration; anything else: the one declaration.
            let Some(first) = decls.first() else {
                continue;
            };
            if first.span == d.span || (decls.len() > 1 && !d.code.contains("duplicate")) {
                continue;
            }
            let what = match kind {
                SymKind::Task => "task",
                _ => "DMP",
            };
            let note = if d.code.contains("duplicate") {
                format!("`{name}` is first declared here")
            } else {
                format!("{what} `{name}` is declared here")
            };
            out.push(DiagnosticRelatedInformation {
                location: Location::new(uri.clone(), analysis.lines.range(text, first.span)),
                message: note,
            });
        }
        if out.len() >= MAX_RELATED {
            break;
        }
    }
    out.truncate(MAX_RELATED);
    out
}

/// The words in backticks in `message`, each once.
fn quoted(message: &str) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for (i, part) in message.split('`').enumerate() {
        let word = part.trim();
        let plain = !word.is_empty() && word.chars().all(|c| c.is_alphanumeric() || c == '_');
        if i % 2 == 1 && plain && !out.contains(&word) {
            out.push(word);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_names_are_the_words_in_backticks() {
        assert_eq!(
            quoted("priority cycle: `a` > `b` > `a` (`x.y`)"),
            ["a", "b"]
        );
        assert!(quoted("no backticks").is_empty());
    }
}
