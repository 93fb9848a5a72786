//! `taskc lsp` under stress, over the client of `common/lsp_client.rs`:
//!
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

use lsp_client::{Client, at, binary, file_uri, pos};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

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
