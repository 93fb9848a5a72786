//! The tree-sitter grammar `editors/tree-sitter-task/`, checked with the tree-sitter CLI: the
//! committed parser is what `grammar.js` generates, its corpus and highlight tests pass, every
//! `.task` file of `examples/` (recursively) and `stdlib/` parses without an `ERROR` or `MISSING`
//! node, and `queries/highlights.scm` is valid on all of them; and (without the CLI) every word
//! of `lang/src/grammar.pest` is a token of `grammar.js`.
//!
//! The CLI is `tree-sitter` on `PATH` (or `TASKC_TREE_SITTER=PATH`), the version in
//! `editors/tree-sitter-task/TREE_SITTER_CLI_VERSION` (`.ci/run` installs it from crates.io).
//! Without it the tests say they skipped and why, and pass — except under `CI=true` or
//! `TASKC_REQUIRE_TREE_SITTER=1`, where a missing or different CLI fails them.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;

/// The CLI compiles the parser into one cache folder: one test at a time uses it.
static CLI: Mutex<()> = Mutex::new(());

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn grammar_dir() -> PathBuf {
    repo().join("editors/tree-sitter-task")
}

/// The generated files that are committed.
const GENERATED: [&str; 6] = [
    "src/parser.c",
    "src/grammar.json",
    "src/node-types.json",
    "src/tree_sitter/parser.h",
    "src/tree_sitter/array.h",
    "src/tree_sitter/alloc.h",
];

/// `tree-sitter generate` arguments (ABI 14: Neovim 0.7–0.10, Helix and older hosts load it).
const GENERATE: [&str; 3] = ["generate", "--abi", "14"];

fn required() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
        || std::env::var("TASKC_REQUIRE_TREE_SITTER").is_ok_and(|v| v == "1")
}

/// The CLI to use, or `None` after saying why the test skips (a failure when required).
fn cli() -> Option<String> {
    let program = std::env::var("TASKC_TREE_SITTER").unwrap_or_else(|_| "tree-sitter".into());
    let wanted = std::fs::read_to_string(grammar_dir().join("TREE_SITTER_CLI_VERSION")).unwrap();
    let wanted = wanted.trim();
    let why = match Command::new(&program).arg("--version").output() {
        Ok(out) if out.status.success() => {
            let version = String::from_utf8_lossy(&out.stdout);
            if version.split_whitespace().nth(1) == Some(wanted) {
                return Some(program);
            }
            format!("`{program}` is {}, not {wanted}", version.trim())
        }
        Ok(out) => format!("`{program} --version` failed: {}", out.status),
        Err(e) => format!("`{program}` cannot run ({e})"),
    };
    let install = format!("cargo install tree-sitter-cli --locked --version {wanted}");
    if required() {
        panic!(
            "the tree-sitter CLI is required here (CI=true or TASKC_REQUIRE_TREE_SITTER=1): {why}; `{install}`"
        );
    }
    eprintln!("skipped: {why}; `{install}` to run these tests");
    None
}

fn run(program: &str, dir: &Path, args: &[&str]) -> Output {
    let _cli = CLI.lock().unwrap_or_else(|p| p.into_inner());
    Command::new(program)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("tree-sitter runs")
}

fn text(out: &Output) -> String {
    format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Every `.task` file under `dir`, recursively.
fn task_files(dir: &Path, files: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            task_files(&path, files);
        } else if path.extension().is_some_and(|e| e == "task") {
            files.push(path);
        }
    }
}

fn corpus() -> Vec<String> {
    let mut files = Vec::new();
    task_files(&repo().join("examples"), &mut files);
    task_files(&repo().join("stdlib"), &mut files);
    files.sort();
    assert!(files.len() >= 20, "{files:?}");
    files
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect()
}

#[test]
fn the_committed_parser_is_what_grammar_js_generates() {
    let Some(ts) = cli() else { return };
    let tmp = std::env::temp_dir().join(format!("taskc-tree-sitter-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    for f in ["grammar.js", "tree-sitter.json"] {
        std::fs::copy(grammar_dir().join(f), tmp.join(f)).unwrap();
    }
    let out = run(&ts, &tmp, &GENERATE);
    assert!(out.status.success(), "{}", text(&out));
    for f in GENERATED {
        let fresh = std::fs::read(tmp.join(f)).unwrap();
        let committed = std::fs::read(grammar_dir().join(f)).unwrap();
        assert!(
            fresh == committed,
            "editors/tree-sitter-task/{f} is not what grammar.js generates: run \
             `tree-sitter {}` in editors/tree-sitter-task and commit src/",
            GENERATE.join(" ")
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn corpus_and_highlight_tests_pass() {
    let Some(ts) = cli() else { return };
    let out = run(&ts, &grammar_dir(), &["test"]);
    let all = text(&out);
    assert!(out.status.success(), "{all}");
    assert!(all.contains("successful parses: 18"), "{all}");
    assert!(all.contains("assertions"), "no highlight test ran: {all}");
}

#[test]
fn every_example_and_stdlib_file_parses_without_errors() {
    let Some(ts) = cli() else { return };
    let files = corpus();
    let mut args = vec!["parse", "--quiet"];
    args.extend(files.iter().map(String::as_str));
    let out = run(&ts, &grammar_dir(), &args);
    let all = text(&out);
    // `--quiet` prints a line only for a file with an ERROR or MISSING node.
    assert!(
        out.status.success() && !all.contains("ERROR") && !all.contains("MISSING"),
        "{all}"
    );
    // And the parser is the one of this grammar: a file with a mistake does have an ERROR.
    let broken = std::env::temp_dir().join(format!("taskc-ts-broken-{}.task", std::process::id()));
    std::fs::write(&broken, "task a: joint.position {\n    frob 3\n}\n").unwrap();
    let out = run(
        &ts,
        &grammar_dir(),
        &["parse", "--quiet", &broken.to_string_lossy()],
    );
    assert!(
        !out.status.success() && text(&out).contains("ERROR"),
        "{}",
        text(&out)
    );
    let _ = std::fs::remove_file(&broken);
}

#[test]
fn the_highlight_query_is_valid_on_every_file() {
    let Some(ts) = cli() else { return };
    let files = corpus();
    let mut args = vec!["query", "--quiet", "queries/highlights.scm"];
    args.extend(files.iter().map(String::as_str));
    let out = run(&ts, &grammar_dir(), &args);
    assert!(out.status.success(), "{}", text(&out));
}

/// Without the CLI too: every word of `lang/src/grammar.pest` is a token of `grammar.js`, so a
/// keyword added to the language cannot be forgotten here.
#[test]
fn every_word_of_the_pest_grammar_is_in_grammar_js() {
    let pest = std::fs::read_to_string(repo().join("lang/src/grammar.pest")).unwrap();
    let js = std::fs::read_to_string(grammar_dir().join("grammar.js")).unwrap();
    let word = regex::Regex::new(r#""([A-Za-z_][A-Za-z_.]*)""#).unwrap();
    // In grammar.js these are inside regular expressions: the identifier's characters, the
    // exponent, the axis components.
    let in_a_regex = ["_", "e", "rx", "ry", "rz", "x", "y", "z"];
    let mut missing = Vec::new();
    let mut seen = 0;
    for line in pest.lines().filter(|l| !l.trim_start().starts_with("//")) {
        for w in word.captures_iter(line) {
            let w = &w[1];
            seen += 1;
            if !in_a_regex.contains(&w) && !js.contains(&format!("'{w}'")) {
                missing.push(w.to_string());
            }
        }
    }
    assert!(seen > 60, "{seen} words found in grammar.pest");
    assert!(missing.is_empty(), "not in grammar.js: {missing:?}");
}
