//! `taskc lsp` driven over JSON-RPC by a small client (`common/lsp_client.rs`): the real
//! binary, `Content-Length` framing, the whole session from `initialize` to `exit`.
//!
//! - `a_session_checks_hovers_completes_navigates_formats_and_exits_cleanly`: every feature
//!   once, with a non-ASCII comment before the error (UTF-16 columns).
//! - `a_handler_that_panics_answers_an_error_and_the_server_goes_on` (the `catch_unwind` belt),
//!   `related_information_points_at_the_declarations`,
//!   `malformed_requests_get_errors_and_exit_without_shutdown_is_status_1`.
//! - `feedback_is_completed_hovered_and_formatted`: the `feedback` property on the wiping spec.
//!
//! The mutants and the latency are in `lsp_stress.rs`.

#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;
#[path = "common/lsp_client.rs"]
mod lsp_client;

use std::path::PathBuf;

use lsp_client::{Client, at, binary, file_uri, pos};
use serde_json::{Value, json};

/// The spec of the session test: an unknown task `rset` after a comment with `é` (2 bytes, 1
/// UTF-16 unit) and `🦾` (4 bytes, 2 units).
const BROKEN: &str = "// Ünïcode 🦾 comment
use std::tiago
use std::tasks

dmp grasp from \"grasp.dmp.json\"

task reach: cartesian.position {
    frame   ee
    axes    world.xyz
    source  dmp(grasp.position)
    gains   D 20, K 100
}

task rest: posture_damping

/* é🦾 */ priority reach > rset

run {
    rate      500 Hz
    duration  2000 ms
}
";

fn session_dir(name: &str) -> PathBuf {
    let dir = common::temp("lsp", name);
    std::fs::copy(
        common::root().join("examples/demos/grasp.dmp.json"),
        dir.join("grasp.dmp.json"),
    )
    .unwrap();
    dir
}

#[test]
fn a_session_checks_hovers_completes_navigates_formats_and_exits_cleanly() {
    let dir = session_dir("session");
    let (mut c, init) = Client::start(&binary(), &dir, Value::Null);
    let caps = &init["capabilities"];
    for cap in [
        "hoverProvider",
        "definitionProvider",
        "referencesProvider",
        "documentFormattingProvider",
        "documentSymbolProvider",
        "inlayHintProvider",
    ] {
        assert_eq!(caps[cap], true, "{cap}: {init}");
    }
    let uri = file_uri(&dir.join("t.task"));

    // The error, at its UTF-16 range, with its code and help.
    c.open(&uri, BROKEN);
    let diags = c.diagnostics(&uri, 1);
    let unknown = diags
        .iter()
        .find(|d| d["code"] == "task::ir::unknown_name")
        .unwrap_or_else(|| panic!("unknown_name in {diags:?}"));
    assert_eq!(
        unknown["range"]["start"],
        json!({"line": 15, "character": 27})
    );
    assert_eq!(
        unknown["range"]["end"],
        json!({"line": 15, "character": 31})
    );
    assert_eq!(unknown["severity"], 1);
    let message = unknown["message"].as_str().unwrap_or("");
    assert!(message.contains("unknown task `rset`"), "{message}");
    assert!(message.contains("help: did you mean `rest`?"), "{message}");

    // Fixed: the diagnostics clear.
    let fixed = BROKEN.replace("rset", "rest");
    c.change(&uri, 2, &fixed);
    assert_eq!(c.diagnostics(&uri, 2), Vec::<Value>::new());

    // Hover: a task, a quantity, a DMP, a template.
    let hover = |c: &mut Client, needle: &str, shift: usize| -> String {
        let r = c.request("textDocument/hover", at(&uri, pos(&fixed, needle, shift)));
        r["contents"]["value"].as_str().unwrap_or("").to_string()
    };
    let reach = hover(&mut c, "reach > rest", 1);
    for part in [
        "cartesian.position",
        "dimension 3",
        "frame `ee`",
        "F (3×6",
        "D 20 1/s",
        "K 100 1/s²",
        "rank 1 of 2",
    ] {
        assert!(reach.contains(part), "{part} in {reach}");
    }
    let ms = hover(&mut c, "2000 ms", 5);
    assert!(ms.contains("= 2 s (a time)"), "{ms}");
    let dmp = hover(&mut c, "grasp.position", 2);
    assert!(
        dmp.contains("DoF") && dmp.contains("τ =") && dmp.contains("kernels"),
        "{dmp}"
    );
    let template = hover(&mut c, "posture_damping", 3);
    assert!(
        template.contains("task posture_damping: joint.position"),
        "{template}"
    );

    // Completion: task types and templates after `task NAME:`, properties in a body.
    let labels = |c: &mut Client, position: Value| -> Vec<String> {
        let r = c.request("textDocument/completion", at(&uri, position));
        r.as_array()
            .cloned()
            .unwrap_or_default()
            .iter()
            .filter_map(|i| i["label"].as_str().map(str::to_string))
            .collect()
    };
    let bases = labels(&mut c, pos(&fixed, "posture_damping", 4));
    assert_eq!(bases, ["posture_damping"]);
    let bases = labels(&mut c, pos(&fixed, "posture_damping", 0));
    assert!(
        bases.contains(&"cartesian.pose".to_string()) && bases.contains(&"hold_pose".to_string()),
        "{bases:?}"
    );
    let props = labels(&mut c, pos(&fixed, "axes    world", 0));
    for p in ["source", "gains", "bound", "level"] {
        assert!(props.contains(&p.to_string()), "{p} in {props:?}");
    }
    let frames = labels(&mut c, pos(&fixed, "ee\n", 0));
    assert!(frames.contains(&"wrist_ft".to_string()), "{frames:?}");

    // Definition and references.
    let def = c.request(
        "textDocument/definition",
        at(&uri, pos(&fixed, "rest\n\nrun", 1)),
    );
    assert_eq!(def[0]["uri"], uri.as_str());
    assert_eq!(def[0]["range"]["start"], pos(&fixed, "rest: posture", 0));
    let def = c.request(
        "textDocument/definition",
        at(&uri, pos(&fixed, "posture_damping", 2)),
    );
    let target = def[0]["uri"].as_str().unwrap_or("");
    assert!(target.ends_with("/std/tasks.task"), "{def}");
    let copy = std::fs::read_to_string(target.trim_start_matches("file://")).unwrap();
    let line = def[0]["range"]["start"]["line"].as_u64().unwrap_or(0) as usize;
    assert!(
        copy.lines()
            .nth(line)
            .unwrap_or("")
            .starts_with("task posture_damping")
    );
    // The copy opened in the editor is the library's text, not a program with errors.
    c.open(target, &copy);
    assert_eq!(c.diagnostics(target, 1), Vec::<Value>::new());
    let def = c.request("textDocument/definition", at(&uri, pos(&fixed, "ee\n", 1)));
    let urdf = def
        .as_array()
        .and_then(|d| {
            d.iter()
                .find(|l| l["uri"].as_str().unwrap_or("").ends_with(".urdf"))
        })
        .unwrap_or_else(|| panic!("the URDF in {def}"));
    let model = std::fs::read_to_string(
        urdf["uri"]
            .as_str()
            .unwrap_or("")
            .trim_start_matches("file://"),
    )
    .unwrap();
    let line = urdf["range"]["start"]["line"].as_u64().unwrap_or(0) as usize;
    assert!(
        model
            .lines()
            .nth(line)
            .unwrap_or("")
            .contains("<link name=\"ee_link\"")
    );
    let def = c.request(
        "textDocument/definition",
        at(&uri, pos(&fixed, "grasp.dmp.json", 2)),
    );
    assert_eq!(
        def[0]["uri"],
        file_uri(&dir.join("grasp.dmp.json")).as_str(),
        "{def}"
    );
    let refs = c.request(
        "textDocument/references",
        json!({"textDocument": {"uri": uri}, "position": pos(&fixed, "reach:", 1),
               "context": {"includeDeclaration": true}}),
    );
    assert_eq!(refs.as_array().map(Vec::len), Some(2), "{refs}");

    // Symbols and inlay hints.
    let symbols = c.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": uri}}),
    );
    let names: Vec<&str> = symbols
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| s["name"].as_str())
        .collect();
    assert_eq!(
        names,
        ["grasp", "reach", "rest", "priority reach > rest", "run"]
    );
    let hints = c.request(
        "textDocument/inlayHint",
        json!({"textDocument": {"uri": uri},
               "range": {"start": {"line": 0, "character": 0}, "end": {"line": 99, "character": 0}}}),
    );
    let hints: Vec<(Value, String)> = hints
        .as_array()
        .unwrap()
        .iter()
        .map(|h| {
            (
                h["position"].clone(),
                h["label"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect();
    assert_eq!(
        hints,
        [
            (pos(&fixed, "reach:", 5), "priority 1".to_string()),
            (pos(&fixed, "rest:", 4), "priority 2".to_string()),
        ]
    );

    // Formatting: the edits of `taskc fmt`.
    let messy = fixed.replace("    gains   D 20, K 100", "  gains D 20,K 100");
    c.change(&uri, 3, &messy);
    assert_eq!(c.diagnostics(&uri, 3), Vec::<Value>::new());
    let edits = c.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    let formatted = taskc_lang::fmt::format(&messy).unwrap();
    assert_eq!(edits.as_array().map(Vec::len), Some(1), "{edits}");
    assert_eq!(edits[0]["newText"], formatted.as_str());
    assert_eq!(
        edits[0]["range"]["start"],
        json!({"line": 0, "character": 0})
    );

    // A save checks again: the DMP file it reads is gone now.
    std::fs::remove_file(dir.join("grasp.dmp.json")).unwrap();
    c.notify(
        "textDocument/didSave",
        json!({"textDocument": {"uri": uri}}),
    );
    let diags = c.diagnostics(&uri, 3);
    assert!(
        diags.iter().any(|d| d["code"] == "task::ir::dmp_file"),
        "{diags:?}"
    );

    // Broken again: a task's hover is the last version's that checked, and says so.
    c.change(&uri, 4, BROKEN);
    assert!(!c.diagnostics(&uri, 4).is_empty());
    let stale = c.request("textDocument/hover", at(&uri, pos(BROKEN, "reach:", 1)));
    let stale = stale["contents"]["value"].as_str().unwrap_or("");
    assert!(
        stale.contains("rank 1 of 2") && stale.contains("the last version that checked"),
        "{stale}"
    );

    // Closing the document clears its diagnostics.
    c.notify(
        "textDocument/didClose",
        json!({"textDocument": {"uri": uri}}),
    );
    assert_eq!(c.diagnostics_at(&uri, Value::Null), Vec::<Value>::new());

    let status = c.shutdown();
    assert_eq!(status.code(), Some(0));
}

#[test]
fn a_handler_that_panics_answers_an_error_and_the_server_goes_on() {
    let dir = session_dir("panic");
    let (mut c, _) = Client::start_with(
        &binary(),
        &dir,
        Value::Null,
        &[("TASKC_LSP_TEST_PANIC", "1"), ("RUST_BACKTRACE", "0")],
    );
    let uri = file_uri(&dir.join("t.task"));
    c.open(&uri, BROKEN);
    assert!(!c.diagnostics(&uri, 1).is_empty());
    let r = c.request_raw("taskc/testPanic", Value::Null);
    assert_eq!(r["error"]["code"], -32603, "{r}");
    // The documents are checked again, and every request still answers.
    let diags = c.diagnostics(&uri, 1);
    assert!(
        diags.iter().any(|d| d["code"] == "task::ir::unknown_name"),
        "{diags:?}"
    );
    let hover = c.request("textDocument/hover", at(&uri, pos(BROKEN, "reach:", 1)));
    assert!(
        hover["contents"]["value"]
            .as_str()
            .unwrap_or("")
            .contains("reach")
    );
    assert_eq!(c.shutdown().code(), Some(0));
}

#[test]
fn related_information_points_at_the_declarations() {
    let dir = session_dir("related");
    let (mut c, _) = Client::start(&binary(), &dir, Value::Null);
    let uri = file_uri(&dir.join("cycle.task"));
    let text = "use std::tiago\nuse std::tasks\ntask a: posture_damping\ntask b: hold_pose\ntask a: hold_pose\npriority a > b\npriority b > a\n";
    c.open(&uri, text);
    let diags = c.diagnostics(&uri, 1);
    let related = |code: &str| -> Vec<(Value, String)> {
        let d = diags
            .iter()
            .find(|d| d["code"] == code)
            .unwrap_or_else(|| panic!("{code} in {diags:?}"));
        d["relatedInformation"]
            .as_array()
            .cloned()
            .unwrap_or_default()
            .iter()
            .map(|r| {
                (
                    r["location"]["range"]["start"].clone(),
                    r["message"].as_str().unwrap_or("").to_string(),
                )
            })
            .collect()
    };
    assert_eq!(
        related("task::ir::duplicate_task"),
        [(
            pos(text, "a: posture", 0),
            "`a` is first declared here".to_string()
        )]
    );
    let cycle = related("task::ir::priority_cycle");
    assert_eq!(
        cycle,
        [(
            pos(text, "b: hold", 0),
            "task `b` is declared here".to_string()
        )],
        "a is declared twice: no single declaration to point at"
    );
    assert_eq!(c.shutdown().code(), Some(0));
}

/// `feedback physical` (a task property): completed with its kinds, shown in the task's hover,
/// kept by formatting, and a force task with it is the checker's error.
#[test]
fn feedback_is_completed_hovered_and_formatted() {
    let dir = common::root().join("examples");
    let (mut c, _) = Client::start(&binary(), &dir, Value::Null);
    let uri = file_uri(&dir.join("wipe_measured.task"));
    let text = std::fs::read_to_string(dir.join("wipe_measured.task")).unwrap();
    c.open(&uri, &text);
    assert_eq!(c.diagnostics(&uri, 1), Vec::<Value>::new());
    let hover = |c: &mut Client, needle: &str| -> String {
        let r = c.request("textDocument/hover", at(&uri, pos(&text, needle, 1)));
        r["contents"]["value"].as_str().unwrap_or("").to_string()
    };
    let wipe = hover(&mut c, "wipe > rest");
    assert!(wipe.contains("feedback `physical`"), "{wipe}");
    let press = hover(&mut c, "press > wipe");
    assert!(!press.contains("feedback"), "{press}");
    let labels = |c: &mut Client, position: Value| -> Vec<String> {
        let r = c.request("textDocument/completion", at(&uri, position));
        r.as_array()
            .cloned()
            .unwrap_or_default()
            .iter()
            .filter_map(|i| i["label"].as_str().map(str::to_string))
            .collect()
    };
    let kinds = labels(&mut c, pos(&text, "feedback       physical", 15));
    assert_eq!(kinds, ["virtual", "physical"]);
    let props = labels(&mut c, pos(&text, "gains   D 200, K 2500", 0));
    assert!(props.contains(&"feedback".to_string()), "{props:?}");
    // The example is in `taskc fmt`'s layout: squeezed, formatting gives it back.
    let format = |c: &mut Client| {
        c.request(
            "textDocument/formatting",
            json!({"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
        )
    };
    assert_eq!(format(&mut c), json!([]));
    let squeezed = text.replace("feedback       physical", "feedback physical");
    assert_ne!(squeezed, text);
    c.change(&uri, 2, &squeezed);
    let edits = format(&mut c);
    assert_eq!(edits[0]["newText"].as_str(), Some(text.as_str()), "{edits}");
    // On a force task it does not fit.
    let wrong = text.replacen("    stiffness", "    feedback physical\n    stiffness", 1);
    c.change(&uri, 3, &wrong);
    let diags = c.diagnostics(&uri, 3);
    assert!(
        diags
            .iter()
            .any(|d| d["code"] == "task::ir::property_does_not_fit"),
        "{diags:?}"
    );
    assert_eq!(c.shutdown().code(), Some(0));
}

#[test]
fn malformed_requests_get_errors_and_exit_without_shutdown_is_status_1() {
    let dir = common::temp("lsp", "exit");
    let (mut c, _) = Client::start(&binary(), &dir, Value::Null);
    // Parameters of the wrong shape: InvalidParams; an unknown method: MethodNotFound; a
    // document never opened: null.
    let r = c.request_raw("textDocument/hover", json!({"textDocument": 3}));
    assert_eq!(r["error"]["code"], -32602, "{r}");
    let r = c.request_raw("textDocument/rename", json!({}));
    assert_eq!(r["error"]["code"], -32601, "{r}");
    let r = c.request_raw(
        "textDocument/hover",
        at("file:///nowhere.task", json!({"line": 0, "character": 0})),
    );
    assert_eq!(r["result"], Value::Null, "{r}");
    c.notify("exit", Value::Null);
    assert_eq!(c.wait().code(), Some(1));
}
