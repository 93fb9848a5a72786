//! The parser: source text → [`ast::File`] and diagnostics.
//!
//! This is the only module that touches pest's types (`pest::iterators::Pair`, `Rule`); every
//! pair is converted to the owned AST (`convert`) as soon as a chunk parses, and every pest
//! error to a [`Diagnostic`] in the user's words (`expected`).
//!
//! Recovery, at two levels. pest stops at the first error, so the file is cut into chunks at
//! the start of each top-level item (see [`crate::scan`]) and each chunk is parsed on its own.
//! Inside a chunk, an error in a property of a `task` or `robot` body or in a setting of a
//! `run` block costs only that property (`recover`): it is left out, recorded on the item as
//! an [`ast::Broken`], and the chunk parsed again, so each broken property yields one
//! diagnostic. An error anywhere else drops the chunk, recorded as an [`ast::Dropped`]; the
//! other items are still parsed.

mod convert;
mod expected;
mod recover;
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

/// At most this many properties are left out of one chunk before it is dropped whole.
const MAX_CUTS: usize = 32;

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
    let mut dropped = Vec::new();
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
        let text = source.get(chunk.start..chunk.end).unwrap_or_default();
        if let Some(d) = chunk.error {
            diags.push(d);
            dropped.push(recover::dropped(file, chunk.start, text));
            continue;
        }
        let at_file_end = chunk.end >= source.len();
        parse_chunk(
            file,
            text,
            chunk.start,
            at_file_end,
            &mut items,
            &mut dropped,
            &mut diags,
        );
    }
    let file = ast::File {
        items,
        comments: scan.comments,
        dropped,
    };
    (Some(file), diags)
}

/// Parses one chunk, `text`, which starts at byte `offset` of file `file`, appending its items,
/// what was dropped and its diagnostics (in source order).
///
/// A syntax error inside a body leaves out the property it lies in ([`recover::cut`]) and
/// the chunk is parsed again, up to [`MAX_CUTS`] times; any other error drops the chunk.
fn parse_chunk(
    file: u32,
    text: &str,
    offset: usize,
    at_file_end: bool,
    items: &mut Vec<ast::Item>,
    dropped: &mut Vec<ast::Dropped>,
    diags: &mut Vec<Diagnostic>,
) {
    let mut blanked: Option<String> = None;
    let mut cuts: Vec<recover::Cut> = Vec::new();
    let mut found = Vec::new();
    loop {
        let current = blanked.as_deref().unwrap_or(text);
        match TaskParser::parse(Rule::chunk, current) {
            Ok(mut pairs) => {
                if let Some(top) = pairs.next() {
                    convert::Converter::new(file, offset, &mut found)
                        .with_cuts(&cuts, text)
                        .chunk(&top, items, dropped);
                }
                break;
            }
            Err(e) => {
                found.push(expected::syntax_error(
                    file,
                    current,
                    offset,
                    at_file_end,
                    &e,
                ));
                let at = expected::position(&e);
                let cut = (cuts.len() < MAX_CUTS)
                    .then(|| recover::cut(current, at, expected::property_may_start(&e)))
                    .flatten();
                let Some(cut) = cut else {
                    dropped.push(recover::dropped(file, offset, text));
                    break;
                };
                let mut next = current.to_string();
                recover::blank(&mut next, cut.start, cut.end);
                blanked = Some(next);
                cuts.push(cut);
            }
        }
    }
    found.sort_by_key(|d| d.span.start);
    diags.extend(found);
}
