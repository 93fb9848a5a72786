//! `taskc lsp`: a language server for `.task` files over standard input and output.
//!
//! Built on `lsp-server` and `lsp-types`, rust-analyzer's crates: a synchronous connection
//! (two IO threads and a channel), JSON-RPC framing and the protocol's types, with no async
//! runtime. A compiler's checks are synchronous, milliseconds long and CPU bound, so an async
//! executor would add a large build (on two cores) and nothing the server needs.
//!
//! | module | job |
//! |---|---|
//! | `mod.rs` | the loop: initialize, dispatch, publish diagnostics, shutdown; every handler under `catch_unwind` |
//! | `handlers.rs` | each request and notification: its parameters decoded, its answer encoded (`taskc/testPanic`, only under `TASKC_LSP_TEST_PANIC`, panics for the test of the belt) |
//! | [`document`] | an open document, its analysis by `check::check_source` (what `taskc check` runs) |
//! | [`position`] | byte offsets ↔ LSP positions (UTF-16 columns) |
//! | [`uri`] | `file://` URIs ↔ paths |
//! | [`index`] | the names and quantities of a file by span (from the AST: works with errors) |
//! | [`diagnostics`] | diagnostics with code, help and related locations |
//! | [`hover`] | tasks (kind, m, F, gains, priority row), quantities in SI, DMPs, templates |
//! | [`complete`] | completion from the context before the cursor (words shared with the REPL: [`crate::words`]) |
//! | [`navigate`] | go to definition (into the standard library's cached copy, the URDF) and references |
//! | [`symbols`] | document symbols, inlay hints (priority ranks) |
//! | [`stdlib`] | the standard library's modules parsed, and their read-only copies on disk |
//!
//! Diagnostics: after an edit (full-text sync) or a save (a DMP or model file the document
//! reads may have changed) the document is checked again once the queue of incoming messages
//! is empty, so a burst of edits is checked once, for its last text; a request on an edited
//! document checks it first. There is no timer debounce: a check of 1000 tasks takes tens of
//! milliseconds in a release build (README, "Language server"), less than a keystroke's
//! interval, so a timer would only delay the answer. Formatting is `taskc fmt`'s
//! ([`taskc_lang::fmt::format`]). Run-time checks are against `initializationOptions`
//! `{"scene": …, "model": …}` (as `taskc check --scene --model`; default: any scene, the
//! bundled model).

use std::collections::HashMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::TryRecvError;

use clap::Args;
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types::{
    CompletionOptions, InitializeParams, OneOf, ServerCapabilities, TextDocumentSyncCapability,
    TextDocumentSyncKind, TextDocumentSyncOptions, TextDocumentSyncSaveOptions, Uri,
};
use serde_json::Value;

pub mod complete;
pub mod diagnostics;
pub mod document;
pub mod hover;
pub mod index;
pub mod navigate;
pub mod position;
pub mod stdlib;
pub mod symbols;
pub mod uri;

mod handlers;

use document::{Config, Document};

/// Arguments of `taskc lsp` (none: the client configures it through `initializationOptions`).
#[derive(Debug, Args)]
pub struct LspArgs {}

/// The server's state: the open documents and the configuration.
pub struct Server {
    docs: HashMap<Uri, Document>,
    config: Config,
}

/// Runs the server on standard input and output until the client says `exit`. `Ok(true)` when
/// `shutdown` came before `exit` (exit status 0), `Ok(false)` otherwise (status 1, as the
/// protocol asks).
pub fn run(_args: &LspArgs) -> Result<bool, String> {
    let (connection, io_threads) = Connection::stdio();
    let result = serve(&connection);
    drop(connection);
    io_threads
        .join()
        .map_err(|e| format!("language server: {e}"))?;
    result
}

/// The capabilities the server announces.
fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Options(
            TextDocumentSyncOptions {
                open_close: Some(true),
                change: Some(TextDocumentSyncKind::FULL),
                // On save the file is checked again: a DMP or model file it reads may have
                // changed.
                save: Some(TextDocumentSyncSaveOptions::Supported(true)),
                ..Default::default()
            },
        )),
        hover_provider: Some(lsp_types::HoverProviderCapability::Simple(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![".".into(), "(".into(), "[".into(), ":".into()]),
            ..Default::default()
        }),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        inlay_hint_provider: Some(OneOf::Left(true)),
        ..Default::default()
    }
}

/// The protocol on `connection`: the handshake, then the message loop.
pub fn serve(connection: &Connection) -> Result<bool, String> {
    let (id, params) = connection
        .initialize_start()
        .map_err(|e| format!("language server: initialize: {e}"))?;
    let params: InitializeParams = serde_json::from_value(params).unwrap_or_default();
    let init = serde_json::json!({
        "capabilities": capabilities(),
        "serverInfo": { "name": "taskc", "version": env!("CARGO_PKG_VERSION") },
    });
    connection
        .initialize_finish(id, init)
        .map_err(|e| format!("language server: initialize: {e}"))?;
    let mut server = Server {
        docs: HashMap::new(),
        config: Config::from_options(params.initialization_options.as_ref()),
    };
    // lsp-server hands over each message through a rendezvous channel: forwarded into a queue,
    // the loop sees what has arrived and checks an edited document only once nothing waits.
    let (queue, queued) = std::sync::mpsc::channel();
    let incoming = connection.receiver.clone();
    std::thread::spawn(move || {
        for message in incoming {
            if queue.send(message).is_err() {
                break;
            }
        }
    });
    let mut shutting_down = false;
    let mut next = queued.recv().ok();
    while let Some(message) = next {
        match message {
            Message::Request(req) if shutting_down => {
                send(
                    connection,
                    Response::new_err(
                        req.id,
                        ErrorCode::InvalidRequest as i32,
                        "the server is shutting down".into(),
                    ),
                );
            }
            Message::Request(req) if req.method == "shutdown" => {
                shutting_down = true;
                send(connection, Response::new_ok(req.id, Value::Null));
            }
            Message::Request(req) => {
                let response = server.request(req);
                send(connection, response);
            }
            Message::Notification(n) if n.method == "exit" => return Ok(shutting_down),
            Message::Notification(n) => {
                if let Some(uri) = server.notify(n) {
                    // A closed document's diagnostics are cleared.
                    let params = serde_json::json!({"uri": uri, "diagnostics": []});
                    send(
                        connection,
                        Notification::new("textDocument/publishDiagnostics".into(), params),
                    );
                }
            }
            Message::Response(_) => {}
        }
        next = match queued.try_recv() {
            Ok(message) => Some(message),
            Err(TryRecvError::Empty) => {
                server.publish_stale(connection);
                queued.recv().ok()
            }
            Err(TryRecvError::Disconnected) => None,
        };
    }
    // The client went away without `exit`.
    Ok(false)
}

fn send(connection: &Connection, message: impl Into<Message>) {
    // A closed channel means the client is gone: the loop ends at the next receive.
    let _ = connection.sender.send(message.into());
}

impl Server {
    /// Answers one request; a handler that panics answers an internal error (and the document's
    /// analysis is dropped, so a later request starts afresh).
    fn request(&mut self, req: Request) -> Response {
        let id = req.id.clone();
        match catch_unwind(AssertUnwindSafe(|| handlers::request(self, &req))) {
            Ok(Ok(value)) => Response::new_ok(id, value),
            Ok(Err((code, message))) => Response::new_err(id, code as i32, message),
            Err(_) => {
                self.forget_analyses();
                Response::new_err(
                    id,
                    ErrorCode::InternalError as i32,
                    format!(
                        "taskc lsp: `{}` failed (a bug: please report it)",
                        req.method
                    ),
                )
            }
        }
    }

    /// Handles one notification (open, change, close); a panic is caught as for requests.
    /// Returns the URI of a document it closed.
    fn notify(&mut self, n: Notification) -> Option<Uri> {
        match catch_unwind(AssertUnwindSafe(|| handlers::notification(self, &n))) {
            Ok(closed) => closed,
            Err(_) => {
                self.forget_analyses();
                None
            }
        }
    }

    /// Checks every edited document (unless a request did already) and publishes its
    /// diagnostics.
    fn publish_stale(&mut self, connection: &Connection) {
        let config = self.config.clone();
        for doc in self.docs.values_mut().filter(|d| d.unpublished) {
            doc.unpublished = false;
            let published = catch_unwind(AssertUnwindSafe(|| {
                let v = doc.analysis(&config);
                let diagnostics = diagnostics::to_lsp(v.uri, v.text, v.analysis);
                serde_json::json!({
                    "uri": v.uri,
                    "version": v.version,
                    "diagnostics": diagnostics,
                })
            }));
            let params = match published {
                Ok(params) => params,
                Err(_) => serde_json::json!({
                    "uri": doc.uri,
                    "version": doc.version,
                    "diagnostics": [{
                        "range": {"start": {"line": 0, "character": 0}, "end": {"line": 0, "character": 0}},
                        "severity": 1,
                        "code": "task::lsp::internal",
                        "source": "taskc",
                        "message": "taskc lsp could not check this file (a bug: please report it)",
                    }],
                }),
            };
            send(
                connection,
                Notification::new("textDocument/publishDiagnostics".into(), params),
            );
        }
    }

    fn forget_analyses(&mut self) {
        for doc in self.docs.values_mut() {
            let (version, text) = (doc.version, std::mem::take(&mut doc.text));
            doc.set_text(version, text);
        }
    }
}
