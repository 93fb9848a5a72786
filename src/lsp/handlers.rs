//! The requests and notifications the server handles, each decoded from its JSON parameters
//! and answered as JSON. A request on a document the server does not have answers `null`.

use lsp_server::{ErrorCode, Notification, Request};
use lsp_types::{
    CompletionParams, CompletionResponse, DidChangeTextDocumentParams, DidCloseTextDocumentParams,
    DidOpenTextDocumentParams, DidSaveTextDocumentParams, DocumentFormattingParams,
    DocumentSymbolParams, GotoDefinitionParams, GotoDefinitionResponse, Hover, HoverContents,
    HoverParams, InlayHintParams, MarkupContent, MarkupKind, Position, ReferenceParams, TextEdit,
    Uri,
};
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::Server;
use super::complete::{self, Known};
use super::document::{Config, Document, View};

/// A failed request: its error code and message.
pub type Failure = (ErrorCode, String);

fn params<P: DeserializeOwned>(value: &Value) -> Result<P, Failure> {
    serde_json::from_value(value.clone())
        .map_err(|e| (ErrorCode::InvalidParams, format!("invalid parameters: {e}")))
}

fn json(value: impl serde::Serialize) -> Result<Value, Failure> {
    serde_json::to_value(value).map_err(|e| (ErrorCode::InternalError, e.to_string()))
}

/// Answers `req`.
pub fn request(server: &mut Server, req: &Request) -> Result<Value, Failure> {
    let config = server.config.clone();
    let p = &req.params;
    match req.method.as_str() {
        "textDocument/hover" => {
            let p: HoverParams = params(p)?;
            let pos = p.text_document_position_params;
            let Some((v, at)) = located(server, &config, &pos.text_document.uri, pos.position)
            else {
                return Ok(Value::Null);
            };
            match super::hover::hover(&v, at) {
                Some((body, span)) => json(Hover {
                    contents: HoverContents::Markup(MarkupContent {
                        kind: MarkupKind::Markdown,
                        value: body,
                    }),
                    range: Some(v.analysis.lines.range(v.text, span)),
                }),
                None => Ok(Value::Null),
            }
        }
        "textDocument/completion" => {
            let p: CompletionParams = params(p)?;
            let pos = p.text_document_position;
            let Some((v, at)) = located(server, &config, &pos.text_document.uri, pos.position)
            else {
                return Ok(Value::Null);
            };
            let known = Known {
                ast: v.analysis.ast.as_ref(),
                config: &config,
            };
            let (start, mut items) = complete::complete(v.text, at, &known);
            // Replace the word typed so far (`cartesian.po` → `cartesian.pose`).
            let lines = &v.analysis.lines;
            let range =
                lsp_types::Range::new(lines.position(v.text, start), lines.position(v.text, at));
            for item in &mut items {
                item.text_edit = Some(lsp_types::CompletionTextEdit::Edit(TextEdit::new(
                    range,
                    item.label.clone(),
                )));
            }
            json(CompletionResponse::Array(items))
        }
        "textDocument/definition" => {
            let p: GotoDefinitionParams = params(p)?;
            let pos = p.text_document_position_params;
            let Some((v, at)) = located(server, &config, &pos.text_document.uri, pos.position)
            else {
                return Ok(Value::Null);
            };
            let found = super::navigate::definition(v.uri, v.path, v.text, v.analysis, at);
            json(GotoDefinitionResponse::Array(found))
        }
        "textDocument/references" => {
            let p: ReferenceParams = params(p)?;
            let pos = p.text_document_position;
            let Some((v, at)) = located(server, &config, &pos.text_document.uri, pos.position)
            else {
                return Ok(Value::Null);
            };
            let declaration = p.context.include_declaration;
            json(super::navigate::references(
                v.uri,
                v.text,
                v.analysis,
                at,
                declaration,
            ))
        }
        "textDocument/formatting" => {
            let p: DocumentFormattingParams = params(p)?;
            let Some(doc) = server.docs.get_mut(&p.text_document.uri) else {
                return Ok(Value::Null);
            };
            let v = doc.analysis(&config);
            // A file that does not parse is not formatted (its diagnostics say why).
            match taskc_lang::fmt::format(v.text) {
                Ok(formatted) if formatted == v.text => json(Vec::<TextEdit>::new()),
                Ok(formatted) => json(vec![TextEdit::new(
                    v.analysis.lines.whole(v.text),
                    formatted,
                )]),
                Err(_) => Ok(Value::Null),
            }
        }
        "textDocument/documentSymbol" => {
            let p: DocumentSymbolParams = params(p)?;
            let Some(doc) = server.docs.get_mut(&p.text_document.uri) else {
                return Ok(Value::Null);
            };
            let v = doc.analysis(&config);
            json(super::symbols::document_symbols(v.text, v.analysis))
        }
        "textDocument/inlayHint" => {
            let p: InlayHintParams = params(p)?;
            let Some(doc) = server.docs.get_mut(&p.text_document.uri) else {
                return Ok(Value::Null);
            };
            let v = doc.analysis(&config);
            let lines = &v.analysis.lines;
            let range = (
                lines.offset(v.text, p.range.start),
                lines.offset(v.text, p.range.end),
            );
            json(super::symbols::inlay_hints(v.text, v.analysis, range))
        }
        // The test of the `catch_unwind` belt: a handler that panics, only when asked for.
        "taskc/testPanic" if std::env::var_os("TASKC_LSP_TEST_PANIC").is_some() => {
            panic!("taskc/testPanic: a handler panicked on purpose")
        }
        other => Err((
            ErrorCode::MethodNotFound,
            format!("taskc lsp does not handle `{other}`"),
        )),
    }
}

/// The analysed document `uri` and the byte offset of `position` in it.
fn located<'a>(
    server: &'a mut Server,
    config: &Config,
    uri: &Uri,
    position: Position,
) -> Option<(View<'a>, usize)> {
    let v = server.docs.get_mut(uri)?.analysis(config);
    let at = v.analysis.lines.offset(v.text, position);
    Some((v, at))
}

/// Handles one notification; malformed parameters are ignored (a notification has no answer).
/// Returns the URI of the document `didClose` closed.
pub fn notification(server: &mut Server, n: &Notification) -> Option<Uri> {
    match n.method.as_str() {
        "textDocument/didOpen" => {
            if let Ok(p) = params::<DidOpenTextDocumentParams>(&n.params) {
                let d = p.text_document;
                server
                    .docs
                    .insert(d.uri.clone(), Document::new(d.uri, d.version, d.text));
            }
        }
        "textDocument/didChange" => {
            if let Ok(p) = params::<DidChangeTextDocumentParams>(&n.params)
                && let Some(doc) = server.docs.get_mut(&p.text_document.uri)
            {
                // Full sync sends the whole text; a client that sends ranges anyway gets them
                // applied in order.
                let mut text = std::mem::take(&mut doc.text);
                for change in p.content_changes {
                    match change.range {
                        None => text = change.text,
                        Some(range) => {
                            let lines = super::position::LineIndex::new(&text);
                            let start = lines.offset(&text, range.start);
                            let end = lines.offset(&text, range.end).max(start);
                            text.replace_range(start..end, &change.text);
                        }
                    }
                }
                doc.set_text(p.text_document.version, text);
            }
        }
        "textDocument/didSave" => {
            if let Ok(p) = params::<DidSaveTextDocumentParams>(&n.params)
                && let Some(doc) = server.docs.get_mut(&p.text_document.uri)
            {
                let (version, text) = (doc.version, std::mem::take(&mut doc.text));
                doc.set_text(version, p.text.unwrap_or(text));
            }
        }
        "textDocument/didClose" => {
            if let Ok(p) = params::<DidCloseTextDocumentParams>(&n.params) {
                server.docs.remove(&p.text_document.uri);
                return Some(p.text_document.uri);
            }
        }
        _ => {}
    }
    None
}
