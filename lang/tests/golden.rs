//! Golden tests (see `tests/README.md`): every example's IR text, and the rendered diagnostics
//! of every bad input, compared byte for byte with the files under `lang/tests/golden/`.
//!
//! `TASKC_BLESS=1 cargo test -p taskc-lang --test golden` (re)writes the expected files; with `CI=true`
//! nothing is written and a missing expected file fails.

// Test helpers outside `#[test]` functions unwrap too.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// The harness reads the cases and writes blessed files; `lang` itself stays pure.
#![allow(clippy::disallowed_methods)]

use std::fs;
use std::path::{Path, PathBuf};

use taskc_lang::print::print_ir;
use taskc_lang::{Severity, compile, render};

/// The workspace root (the examples live in `examples/`).
fn root() -> PathBuf {
    lang().parent().unwrap().to_path_buf()
}

/// The `lang` crate (the expected files live in `tests/golden/`).
fn lang() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn is_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}

fn blessing() -> bool {
    !is_ci() && std::env::var("TASKC_BLESS").is_ok_and(|v| v == "1")
}

/// The `.task` files of `dir`, sorted by name.
fn task_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "task"))
        .collect();
    files.sort();
    files
}

fn stem(path: &Path) -> String {
    path.file_stem().unwrap().to_string_lossy().into_owned()
}

/// Lines of context kept around each change in [`diff`].
const CONTEXT: usize = 3;

/// A line diff of `expected` → `actual` (longest common subsequence), unified-style: `-` only
/// in the expected file, `+` only in the new output, `CONTEXT` unchanged lines (` `) around
/// each change, and `@@ line N @@` (of the expected file) before each hunk.
fn diff(expected: &str, actual: &str) -> String {
    let a: Vec<&str> = expected.lines().collect();
    let b: Vec<&str> = actual.lines().collect();
    let mut lcs = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for i in (0..a.len()).rev() {
        for j in (0..b.len()).rev() {
            lcs[i][j] = if a[i] == b[j] {
                lcs[i + 1][j + 1] + 1
            } else {
                lcs[i + 1][j].max(lcs[i][j + 1])
            };
        }
    }
    // (mark, expected line number, text)
    let mut ops: Vec<(char, usize, &str)> = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        if i < a.len() && j < b.len() && a[i] == b[j] {
            ops.push((' ', i + 1, a[i]));
            i += 1;
            j += 1;
        } else if i < a.len() && (j == b.len() || lcs[i + 1][j] >= lcs[i][j + 1]) {
            ops.push(('-', i + 1, a[i]));
            i += 1;
        } else {
            ops.push(('+', i + 1, b[j]));
            j += 1;
        }
    }
    let changed: Vec<usize> = (0..ops.len()).filter(|k| ops[*k].0 != ' ').collect();
    let near = |k: usize| changed.iter().any(|c| c.abs_diff(k) <= CONTEXT);
    let mut out = String::new();
    let mut last: Option<usize> = None;
    for (k, (mark, line, text)) in ops.iter().enumerate() {
        if !near(k) {
            continue;
        }
        if last.is_none_or(|l| l + 1 != k) {
            out.push_str(&format!("@@ line {line} @@\n"));
        }
        out.push_str(&format!("{mark} {text}\n"));
        last = Some(k);
    }
    if expected.ends_with('\n') != actual.ends_with('\n') {
        out.push_str("(the files differ in the final newline)\n");
    }
    out
}

/// Compares `actual` with the file at `path`, or writes it when blessing. Returns a failure
/// message, if any.
fn check_snapshot(path: &Path, actual: &str) -> Option<String> {
    let shown = path.strip_prefix(root()).unwrap_or(path).display();
    match fs::read_to_string(path) {
        Ok(expected) if expected == actual => None,
        _ if blessing() => {
            fs::write(path, actual).unwrap_or_else(|e| panic!("cannot write {shown}: {e}"));
            None
        }
        Ok(expected) => Some(format!(
            "{shown} differs (- expected, + actual):\n{}",
            diff(&expected, actual)
        )),
        Err(_) => Some(format!(
            "{shown} is missing; run `TASKC_BLESS=1 cargo test -p taskc-lang --test golden` and review it:\n{actual}"
        )),
    }
}

/// Fails with every message, or passes when there is none.
fn report(failures: &[String]) {
    assert!(
        failures.is_empty(),
        "{} golden failure(s):\n\n{}\nTo accept the new output: TASKC_BLESS=1 cargo test -p taskc-lang --test golden, then review `git diff lang/tests/golden`.",
        failures.len(),
        failures.join("\n")
    );
}

/// Expected files of `dir` with extension `ext` whose `.task` case is gone.
fn orphans(expected_dir: &Path, ext: &str, cases: &[PathBuf]) -> Vec<String> {
    let names: Vec<String> = cases.iter().map(|c| stem(c)).collect();
    let Ok(entries) = fs::read_dir(expected_dir) else {
        return Vec::new();
    };
    let mut out: Vec<String> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .filter(|p| !names.contains(&stem(p)))
        .map(|p| format!("{} has no .task case; delete it\n", p.display()))
        .collect();
    out.sort();
    out
}

#[test]
fn examples_lower_to_the_golden_ir() {
    let examples = task_files(&root().join("examples"));
    assert!(examples.len() >= 12, "{} examples", examples.len());
    let ir_dir = lang().join("tests/golden/ir");
    if blessing() {
        fs::create_dir_all(&ir_dir).unwrap();
    }
    let mut failures = Vec::new();
    for path in &examples {
        let name = stem(path);
        let src = fs::read_to_string(path).unwrap();
        let (program, diags) = compile(0, &src);
        if diags.iter().any(|d| d.is_error()) || program.is_none() {
            failures.push(format!(
                "examples/{name}.task has errors:\n{}",
                render(&diags, &format!("{name}.task"), &src)
            ));
            continue;
        }
        let program = program.unwrap();
        // The JSON form has the same tasks, and spans as {start, end}.
        let json = serde_json::to_value(&program).unwrap();
        assert_eq!(
            json["tasks"].as_array().map(Vec::len),
            Some(program.tasks.len()),
            "{name}"
        );
        let span = &json["tasks"][0]["span"];
        assert!(
            span["start"].is_u64() && span["end"].is_u64(),
            "{name}: {span}"
        );
        failures.extend(check_snapshot(
            &ir_dir.join(format!("{name}.ir")),
            &print_ir(&program),
        ));
    }
    failures.extend(orphans(&ir_dir, "ir", &examples));
    report(&failures);
}

/// The expectations of a case's first line `// expect: error CODE warning CODE …`: each code
/// with the severity word written before it (error when none is).
fn expectations(name: &str, src: &str) -> Vec<(Severity, String)> {
    let first = src.lines().next().unwrap_or_default();
    let rest = first
        .strip_prefix("// expect:")
        .unwrap_or_else(|| panic!("{name}.task: the first line must be `// expect: error CODE…`"));
    let mut severity = Severity::Error;
    let mut out = Vec::new();
    for word in rest.split_whitespace() {
        match word {
            "error" => severity = Severity::Error,
            "warning" => severity = Severity::Warning,
            code => out.push((severity, code.to_string())),
        }
    }
    assert!(!out.is_empty(), "{name}.task: `// expect:` names no code");
    out
}

#[test]
fn bad_inputs_give_the_golden_diagnostics() {
    let dir = lang().join("tests/golden/bad");
    let cases = task_files(&dir);
    assert!(cases.len() >= 30, "{} bad cases", cases.len());
    let mut failures = Vec::new();
    for path in &cases {
        let name = stem(path);
        let src = fs::read_to_string(path).unwrap();
        let (_, diags) = compile(0, &src);
        let rendered = render(&diags, &format!("{name}.task"), &src);
        let mut missing = Vec::new();
        for (severity, code) in expectations(&name, &src) {
            if !diags
                .iter()
                .any(|d| d.code == code && d.severity == severity)
            {
                missing.push(format!("{} {code}", severity.as_str()));
            }
        }
        if !missing.is_empty() {
            failures.push(format!(
                "{name}.task: expected {} among:\n{rendered}",
                missing.join(", ")
            ));
            continue;
        }
        failures.extend(check_snapshot(
            &dir.join(format!("{name}.stderr")),
            &rendered,
        ));
    }
    failures.extend(orphans(&dir, "stderr", &cases));
    report(&failures);
}

#[test]
fn the_diff_marks_changed_lines() {
    assert_eq!(
        diff("a\nb\nc\n", "a\nx\nc\n"),
        "@@ line 1 @@\n  a\n- b\n+ x\n  c\n"
    );
    assert_eq!(diff("a\n", "a\nb\n"), "@@ line 1 @@\n  a\n+ b\n");
    // Far from the change, unchanged lines are left out.
    let long: String = (0..20).map(|i| format!("{i}\n")).collect();
    let changed = long.replace("10\n", "ten\n");
    assert_eq!(
        diff(&long, &changed),
        "@@ line 8 @@\n  7\n  8\n  9\n- 10\n+ ten\n  11\n  12\n  13\n"
    );
    assert!(diff("a\n", "a").contains("final newline"));
}
