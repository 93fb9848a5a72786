//! `taskc lsp` driven over JSON-RPC by a small client (`common/lsp_client.rs`): the real
//! binary, `Content-Length` framing, the whole session from `initialize` to `exit`.
//!
//! - `a_session_checks_hovers_completes_navigates_formats_and_exits_cleanly`: every feature
//!   once, with a non-ASCII comment before the error (UTF-16 columns).
//! - `a_handler_that_panics_answers_an_error_and_the_server_goes_on` (the `catch_unwind` belt),
//!   `related_information_points_at_the_declarations`,
//!   `malformed_requests_get_errors_and_exit_without_shutdown_is_status_1`.
//! - `mutants_never_kill_the_server`: the examples and every spec of the other suites (`lang`'s
//!   golden cases, `tests/cases/`, `tests/check_json/`), then seeded mutations of them (the
//!   number, unit and line mutations of `run_fuzz.rs`, plus cuts and stray text) through didChange, with
//!   hover, completion, definition, references at many positions, formatting, symbols and
//!   inlay hints on each; every request must be answered without an error.
//! - `latency_from_change_to_diagnostics`: didChange → publishDiagnostics on the largest
//!   example and on a generated 1000-task file (`--nocapture` prints the numbers; with
//!   `TASKC_LSP_BIN=target/release/taskc` it measures a release build), and a burst of edits
//!   checked once.

#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;
#[path = "common/lsp_client.rs"]
mod lsp_client;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use lsp_client::{Client, binary, file_uri};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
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

/// The position (line, UTF-16 column) of the first `needle` in `text`, plus `shift` columns.
fn pos(text: &str, needle: &str, shift: usize) -> Value {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle} in the text"));
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let line = text[..at].matches('\n').count();
    let column: usize = text[line_start..at].chars().map(char::len_utf16).sum();
    json!({"line": line, "character": column + shift})
}

fn at(uri: &str, position: Value) -> Value {
    json!({"textDocument": {"uri": uri}, "position": position})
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

/// Every `.task` file under `dir`, recursively.
fn task_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            task_files(&path, out);
        } else if path.extension().is_some_and(|x| x == "task") {
            out.push(path);
        }
    }
}

/// The corpus the mutants come from: the examples, and the specs the other suites check
/// (`lang`'s golden good and bad cases, the controller cases, `check --format json`'s).
fn corpus() -> Vec<(String, String)> {
    let root = common::root();
    let mut files = Vec::new();
    for dir in ["examples", "lang/tests", "tests/cases", "tests/check_json"] {
        task_files(&root.join(dir), &mut files);
    }
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect()
}

/// The examples, as (name, text).
fn examples() -> Vec<(String, String)> {
    let root = common::root().join("examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .chain(std::fs::read_dir(root.join("priorities")).unwrap())
        .chain(std::fs::read_dir(root.join("demos")).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "task"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect()
}

/// Values and units a mutation writes (those of `run_fuzz.rs`).
const NUMBERS: [&str; 12] = [
    "0", "-0", "1", "-1", "0.5", "1e-300", "5e-324", "1e21", "1e308", "-1e308", "9", "1e-3",
];
const UNITS: [&str; 10] = [
    "ms", "s", "Hz", "m", "deg", "rad", "N", "m/s", "1/s", "Nm/rad",
];
/// Stray text a mutation inserts.
const STRAYS: [&str; 12] = [
    "é", "🦾", "{", "}", "(", ")", "\"", "/*", "//", ":", "\u{0}", "task x: ",
];

/// The index of a char boundary of `t` near byte `i`.
fn boundary(t: &str, mut i: usize) -> usize {
    i = i.min(t.len());
    while !t.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// One to three mutations of `text`: a number or a unit replaced, a line removed or doubled
/// (as `run_fuzz.rs`), a cut at a random place, or stray text inserted.
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut t = text.to_string();
    for _ in 0..rng.random_range(1..=3) {
        let lines: Vec<String> = t.lines().map(|l| format!("{l}\n")).collect();
        match rng.random_range(0..12) {
            0..=3 => {
                let digits: Vec<usize> = t
                    .char_indices()
                    .filter(|(_, c)| c.is_ascii_digit())
                    .map(|(i, _)| i)
                    .collect();
                if let Some(&i) = digits.get(rng.random_range(0..digits.len().max(1))) {
                    let end = t[i..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                        .map_or(t.len(), |n| i + n);
                    t.replace_range(i..end, NUMBERS[rng.random_range(0..NUMBERS.len())]);
                }
            }
            4 | 5 => {
                let spots: Vec<(usize, &str)> = UNITS
                    .iter()
                    .flat_map(|u| {
                        t.match_indices(&format!(" {u}"))
                            .map(|(i, _)| (i + 1, *u))
                            .collect::<Vec<_>>()
                    })
                    .collect();
                if !spots.is_empty() {
                    let (i, u) = spots[rng.random_range(0..spots.len())];
                    t.replace_range(i..i + u.len(), UNITS[rng.random_range(0..UNITS.len())]);
                }
            }
            6 if !lines.is_empty() => {
                let k = rng.random_range(0..lines.len());
                t = lines
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != k)
                    .map(|(_, l)| l.as_str())
                    .collect();
            }
            7 if !lines.is_empty() => {
                let k = rng.random_range(0..lines.len());
                t = lines
                    .iter()
                    .enumerate()
                    .flat_map(|(i, l)| std::iter::repeat_n(l.as_str(), if i == k { 2 } else { 1 }))
                    .collect();
            }
            8 => {
                let i = boundary(&t, rng.random_range(0..=t.len()));
                t.truncate(i);
            }
            _ => {
                let i = boundary(&t, rng.random_range(0..=t.len()));
                t.insert_str(i, STRAYS[rng.random_range(0..STRAYS.len())]);
            }
        }
    }
    t
}

/// Positions all over `text`, some past the ends of lines and of the text.
fn positions(text: &str, rng: &mut ChaCha8Rng, n: usize) -> Vec<Value> {
    let lines: Vec<&str> = text.lines().collect();
    (0..n)
        .map(|_| {
            let line = rng.random_range(0..lines.len() + 2);
            let width = lines.get(line).map_or(0, |l| l.encode_utf16().count());
            json!({"line": line, "character": rng.random_range(0..width + 3)})
        })
        .collect()
}

/// Mutants per `cargo test` (`TASKC_LSP_MUTANTS` for more, `TASKC_LSP_SEED` for others).
const MUTANTS: usize = 150;

#[test]
fn mutants_never_kill_the_server() {
    let mutants: usize = std::env::var("TASKC_LSP_MUTANTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(MUTANTS);
    let examples = corpus();
    assert!(examples.len() > 100, "{} specs", examples.len());
    let dir = common::root().join("examples");
    let (mut c, _) = Client::start(&binary(), &dir, Value::Null);
    let uri = file_uri(&dir.join("fuzz-mutant.task"));
    let seed = std::env::var("TASKC_LSP_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(18);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    c.open(&uri, "");
    c.diagnostics(&uri, 1);
    let mut texts: Vec<String> = examples.iter().map(|(_, t)| t.clone()).collect();
    texts.extend((0..mutants).map(|i| mutate(&examples[i % examples.len()].1, &mut rng)));
    texts.extend(["", "\n", "{", "task", "task x: ", "\u{feff}é🦾\r\n\r\n"].map(str::to_string));
    let mut requests = 0;
    for (k, text) in texts.into_iter().enumerate() {
        let version = k as i64 + 2;
        c.change(&uri, version, &text);
        c.diagnostics(&uri, version);
        let doc = json!({"textDocument": {"uri": uri}});
        let mut ask = |c: &mut Client, method: &str, params: Value| {
            let r = c.request_raw(method, params);
            assert!(
                r.get("error").is_none(),
                "{method} on mutant {k}:\n{text}\n{r}"
            );
            requests += 1;
        };
        for p in positions(&text, &mut rng, 12) {
            ask(&mut c, "textDocument/hover", at(&uri, p.clone()));
            ask(&mut c, "textDocument/completion", at(&uri, p.clone()));
            ask(&mut c, "textDocument/definition", at(&uri, p.clone()));
            ask(
                &mut c,
                "textDocument/references",
                json!({"textDocument": {"uri": uri}, "position": p, "context": {"includeDeclaration": true}}),
            );
        }
        ask(
            &mut c,
            "textDocument/formatting",
            json!({"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
        );
        ask(&mut c, "textDocument/documentSymbol", doc.clone());
        ask(
            &mut c,
            "textDocument/inlayHint",
            json!({"textDocument": {"uri": uri},
                   "range": {"start": {"line": 0, "character": 0}, "end": {"line": 9999, "character": 0}}}),
        );
        assert!(c.alive(), "the server died on mutant {k}");
    }
    assert!(requests > mutants * 40, "{requests} requests");
    assert_eq!(c.shutdown().code(), Some(0));
}

/// A spec of `n` tasks in one strict chain.
fn many_tasks(n: usize) -> String {
    let mut s = String::from("use std::tiago\nuse std::tasks\n\n");
    for i in 0..n {
        s.push_str(&format!(
            "task t{i}: cartesian.position {{\n    axes    world.xyz\n    source  init\n    gains   D 20, K 100\n}}\n\n"
        ));
    }
    s.push_str("task rest: posture_damping\n\npriority ");
    for i in 0..n {
        s.push_str(&format!("t{i} > "));
    }
    s.push_str("rest\n\nrun {\n    rate      500 Hz\n    duration  1 s\n}\n");
    s
}

/// The median time from didChange to publishDiagnostics over `rounds` edits of `text` (each
/// edit appends a comment, so the text differs), and the number of diagnostics.
fn latency(
    c: &mut Client,
    uri: &str,
    text: &str,
    first_version: i64,
    rounds: usize,
) -> (Duration, usize) {
    let mut times = Vec::new();
    let mut count = 0;
    for r in 0..rounds {
        let version = first_version + r as i64;
        let edited = format!("{text}// edit {r}\n");
        let start = Instant::now();
        c.change(uri, version, &edited);
        count = c.diagnostics(uri, version).len();
        times.push(start.elapsed());
    }
    times.sort();
    (times[times.len() / 2], count)
}

/// The median time of `rounds` requests.
fn request_time(c: &mut Client, method: &str, params: &Value, rounds: usize) -> Duration {
    let mut times: Vec<Duration> = (0..rounds)
        .map(|_| {
            let start = Instant::now();
            c.request(method, params.clone());
            start.elapsed()
        })
        .collect();
    times.sort();
    times[times.len() / 2]
}

#[test]
fn latency_from_change_to_diagnostics() {
    let largest = examples().into_iter().max_by_key(|(_, t)| t.len()).unwrap();
    let path = Path::new(&largest.0);
    let dir = path.parent().unwrap();
    let (mut c, _) = Client::start(&binary(), dir, Value::Null);
    let uri = file_uri(&dir.join("latency-probe.task"));
    c.open(&uri, "");
    c.diagnostics(&uri, 1);
    let (example, n) = latency(&mut c, &uri, &largest.1, 2, 9);
    assert_eq!(n, 0, "{} checks clean", largest.0);
    let big = many_tasks(1000);
    let (thousand, n) = latency(&mut c, &uri, &big, 100, 5);
    assert_eq!(n, 0, "the 1000 tasks check clean");
    let hover = request_time(
        &mut c,
        "textDocument/hover",
        &at(&uri, pos(&big, "t500:", 1)),
        5,
    );
    let hints = request_time(
        &mut c,
        "textDocument/inlayHint",
        &json!({"textDocument": {"uri": uri},
                "range": {"start": {"line": 0, "character": 0}, "end": {"line": 99999, "character": 0}}}),
        5,
    );
    // A burst of edits is checked once it has arrived: not every version is published, the
    // last one is.
    c.pending.clear();
    let burst = 20;
    for v in 300..300 + burst {
        c.change(&uri, v, &format!("{big}// burst {v}\n"));
    }
    c.diagnostics(&uri, 300 + burst - 1);
    let published = c
        .pending
        .iter()
        .filter(|m| m["method"] == "textDocument/publishDiagnostics")
        .count();
    eprintln!("a burst of {burst} edits: {} checked", published + 1);
    assert!(
        published < burst as usize - 1,
        "{published} of {burst} edits checked"
    );

    // A negative gain in every task: 1000 errors to publish.
    let negative = big.replace("D 20, K 100", "D -20, K 100");
    let (errors, n) = latency(&mut c, &uri, &negative, 400, 5);
    assert!(n >= 1000, "{n} diagnostics");
    eprintln!(
        "didChange → publishDiagnostics (median): {} ({} bytes): {example:?}; 1000 tasks ({} bytes): \
         {thousand:?}; 1000 tasks with {n} errors: {errors:?}; on 1000 tasks: hover {hover:?}, \
         inlay hints {hints:?}",
        largest.0,
        largest.1.len(),
        big.len()
    );
    // Generous bounds for a debug build on a loaded machine; the README has release numbers.
    assert!(example < Duration::from_secs(5), "{example:?}");
    assert!(thousand < Duration::from_secs(30), "{thousand:?}");
    assert!(errors < Duration::from_secs(30), "{errors:?}");
    assert_eq!(c.shutdown().code(), Some(0));
}
