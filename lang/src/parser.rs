//! The parser: source text → [`ast::File`] and diagnostics.
//!
//! This is the only module that touches pest's types (`pest::iterators::Pair`, `Rule`); every
//! pair is converted to the owned AST (`convert`) as soon as a chunk parses, and every pest
//! error to a [`Diagnostic`] in the user's words (`expected`).
//!
//! Recovery: pest stops at the first error, so the file is cut into chunks at the start of
//! each top-level item (see [`crate::scan`]) and each chunk is parsed on its own. A broken
//! item yields one diagnostic and is left out of the AST; the other items are still parsed.

mod convert;
mod expected;
#[cfg(test)]
mod tests;

use pest::Parser as _;

use crate::Span;
use crate::ast;
use crate::diagnostic::Diagnostic;
use crate::scan;

/// The pest parser generated from `grammar.pest`.
#[derive(pest_derive::Parser)]
#[grammar = "grammar.pest"]
struct TaskParser;

/// At most this many diagnostics are reported for one file.
pub(crate) const MAX_DIAGNOSTICS: usize = 100;

/// Parses `source`, the text of file `file`: see [`crate::parse`].
pub(crate) fn parse(file: u32, source: &str) -> (Option<ast::File>, Vec<Diagnostic>) {
    if u32::try_from(source.len()).is_err() {
        let d = Diagnostic::error(
            "task::syntax::file_too_large",
            "the file is larger than 4 GiB",
            Span::new(file, 0, 0),
        )
        .with_label("this file")
        .with_help("split the specification into smaller files");
        return (None, vec![d]);
    }
    let scan = scan::scan(file, source);
    let mut items = Vec::new();
    let mut diags = Vec::new();
    for chunk in scan.chunks {
        if diags.len() >= MAX_DIAGNOSTICS {
            let at = u32::try_from(chunk.start).unwrap_or(u32::MAX);
            diags.push(
                Diagnostic::error(
                    "task::syntax::too_many_errors",
                    format!(
                        "more than {MAX_DIAGNOSTICS} errors; the rest of the file was not checked"
                    ),
                    Span::new(file, at, at),
                )
                .with_label("checking stopped here")
                .with_help("fix the errors above and check again"),
            );
            break;
        }
        if let Some(d) = chunk.error {
            diags.push(d);
            continue;
        }
        let text = source.get(chunk.start..chunk.end).unwrap_or_default();
        match TaskParser::parse(Rule::chunk, text) {
            Ok(mut pairs) => {
                if let Some(top) = pairs.next() {
                    convert::Converter::new(file, chunk.start, &mut diags).chunk(&top, &mut items);
                }
            }
            Err(e) => diags.push(expected::syntax_error(
                file,
                source,
                chunk.start,
                chunk.end,
                &e,
            )),
        }
    }
    let file = ast::File {
        items,
        comments: scan.comments,
    };
    (Some(file), diags)
}
