//! A real editor on `taskc lsp`: headless Neovim with the plugin of `editors/nvim` opens an
//! example with a mistake, starts the server, and the diagnostic it shows is the one
//! `taskc check` reports (code and line); the hover on a task names its type. And Neovim's own
//! tree-sitter loads the parser of `editors/tree-sitter-task` (compiled with `cc`) and its
//! highlight query, and parses every example without an error.
//!
//! The script `editors/nvim/test/diagnostics.lua` drives Neovim and writes what arrived as
//! JSON. Without `nvim` on `PATH`, or without a `taskc lsp` subcommand, the test says it skipped
//! and why, and passes, unless `TASKC_REQUIRE_EDITOR=1` (set in `.ci/run`), which fails it.
//! `TASKC_NVIM_SERVER=PATH` runs another `taskc` as the server (to try a server being built
//! elsewhere); by default it is this build's.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

const TASKC: &str = env!("CARGO_BIN_EXE_taskc");

/// How long Neovim may take to open the file, start the server and get diagnostics.
const TIMEOUT: Duration = Duration::from_secs(60);

/// The `taskc` whose `lsp` Neovim starts.
fn server() -> String {
    std::env::var("TASKC_NVIM_SERVER").unwrap_or_else(|_| TASKC.to_string())
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Passes with a message, or fails under `TASKC_REQUIRE_EDITOR=1`.
fn skip(why: &str) {
    if std::env::var("TASKC_REQUIRE_EDITOR").is_ok_and(|v| v == "1") {
        panic!("TASKC_REQUIRE_EDITOR=1 but {why}");
    }
    eprintln!("skipped: {why} (set TASKC_REQUIRE_EDITOR=1 to make this a failure)");
}

/// `program args` ran and exited 0.
fn runs(program: &str, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Table 3.5 with its last task misspelled in the priority line: `rset` for `rest`.
fn broken_example(dir: &Path) -> (PathBuf, String) {
    let text = std::fs::read_to_string(repo().join("examples/table_3_5.task")).unwrap();
    let good = "priority press > wipe > rest";
    assert!(text.contains(good), "examples/table_3_5.task changed");
    let text = text.replace(good, "priority press > wipe > rset");
    let path = dir.join("wipe.task");
    std::fs::write(&path, &text).unwrap();
    (path, text)
}

/// `taskc check --format json`'s diagnostics of `file` as (code, 0-based line, 0-based column).
fn checked(file: &Path) -> Vec<(String, u64, u64)> {
    let out = Command::new(TASKC)
        .args(["check", "--format", "json"])
        .arg(file)
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .filter(|v| v["type"] == "diagnostic")
        .map(|v| {
            (
                v["code"].as_str().unwrap().to_string(),
                v["span"]["line_start"].as_u64().unwrap() - 1,
                v["span"]["column_start"].as_u64().unwrap() - 1,
            )
        })
        .collect()
}

/// Runs the headless script on `file`; its JSON result.
fn nvim(file: &Path, out: &Path, hover: (u64, u64)) -> Value {
    let mut cmd = Command::new("nvim");
    cmd.env("TASKC_BIN", server())
        .env("TASKC_NVIM_FILE", file)
        .env("TASKC_NVIM_TIMEOUT_MS", "30000")
        .env("TASKC_NVIM_HOVER", format!("{}:{}", hover.0, hover.1));
    headless(cmd, "diagnostics.lua", out)
}

/// Runs `editors/nvim/test/SCRIPT` in headless Neovim with `cmd`'s environment; the JSON it
/// wrote to `out`.
fn headless(mut cmd: Command, script: &str, out: &Path) -> Value {
    let script = repo().join("editors/nvim/test").join(script);
    let mut child = cmd
        .args(["--headless", "--clean", "-u"])
        .arg(&script)
        .env("TASKC_NVIM_OUT", out)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("nvim starts");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("nvim did not finish within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut stderr = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = std::io::Read::read_to_string(&mut e, &mut stderr);
    }
    let text = std::fs::read_to_string(out)
        .unwrap_or_else(|e| panic!("nvim ({status}) wrote no result: {e}\n{stderr}"));
    let result: Value = serde_json::from_str(&text).unwrap();
    assert!(status.success(), "nvim exited {status}: {result}\n{stderr}");
    result
}

#[test]
fn neovim_shows_the_servers_diagnostic_at_the_mistake_and_its_hover() {
    if !runs("nvim", &["--version"]) {
        return skip("`nvim` is not installed (apt-get install -y neovim)");
    }
    let server = server();
    if !runs(&server, &["lsp", "--help"]) {
        return skip(&format!(
            "{server} has no `lsp` subcommand (`taskc lsp --help` failed)"
        ));
    }
    let dir = std::env::temp_dir().join(format!("taskc-nvim-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (file, text) = broken_example(&dir);

    // Where the mistake is, and what `taskc check` says about it.
    let line = text
        .lines()
        .position(|l| l.starts_with("priority press > wipe > rset"))
        .unwrap() as u64;
    let column = text
        .lines()
        .nth(line as usize)
        .unwrap()
        .find("rset")
        .unwrap() as u64;
    let expected = ("task::ir::unknown_name".to_string(), line, column);
    let by_check = checked(&file);
    assert!(by_check.contains(&expected), "{by_check:?}");

    // The hover on `wipe` in the same line: the task's type.
    let wipe = text
        .lines()
        .nth(line as usize)
        .unwrap()
        .find("wipe")
        .unwrap() as u64;
    let result = nvim(&file, &dir.join("nvim.json"), (line, wipe));
    assert_eq!(result["errors"], Value::Array(vec![]), "{result}");
    assert_eq!(result["filetype"], "task", "{result}");
    assert_eq!(
        result["timed_out"], false,
        "no diagnostics arrived: {result}"
    );

    // As the server sent it (LSP positions are 0-based)…
    let published: Vec<(String, u64, u64)> = result["published"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["uri"].as_str().is_some_and(|u| u.ends_with("/wipe.task")))
        .flat_map(|p| p["diagnostics"].as_array().cloned().unwrap_or_default())
        .map(|d| {
            (
                d["code"].as_str().unwrap_or_default().to_string(),
                d["range"]["start"]["line"].as_u64().unwrap(),
                d["range"]["start"]["character"].as_u64().unwrap(),
            )
        })
        .collect();
    assert!(published.contains(&expected), "{published:?} in {result}");
    // …and as Neovim shows it, an error.
    let shown = result["diagnostics"].as_array().unwrap();
    assert!(
        shown
            .iter()
            .any(|d| d["code"] == expected.0.as_str() && d["lnum"] == line && d["severity"] == 1),
        "{result}"
    );
    let hover = result["hover"].as_str().unwrap_or_default();
    assert!(
        hover.contains("wipe") && hover.contains("cartesian.pose"),
        "hover on `wipe`: {result}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn neovims_tree_sitter_loads_the_grammar_and_parses_every_example() {
    if !runs("nvim", &["--version"]) {
        return skip("`nvim` is not installed (apt-get install -y neovim)");
    }
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    if !runs(&cc, &["--version"]) {
        return skip(&format!("no C compiler `{cc}` to build the parser"));
    }
    let dir = std::env::temp_dir().join(format!("taskc-nvim-ts-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let grammar = repo().join("editors/tree-sitter-task");
    let parser = dir.join("task.so");
    let out = Command::new(&cc)
        .args(["-shared", "-fPIC", "-O1", "-I"])
        .arg(grammar.join("src"))
        .arg(grammar.join("src/parser.c"))
        .arg("-o")
        .arg(&parser)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let mut files = Vec::new();
    for top in ["examples", "stdlib"] {
        let mut stack = vec![repo().join(top)];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|x| x == "task") {
                    files.push(p.to_string_lossy().into_owned());
                }
            }
        }
    }
    // A file with a mistake: its tree must have an error, or the check checks nothing.
    let broken = dir.join("broken.task");
    std::fs::write(&broken, "task a: joint.position {\n    frob 3\n}\n").unwrap();
    files.push(broken.to_string_lossy().into_owned());
    let list = dir.join("files.txt");
    std::fs::write(&list, files.join("\n")).unwrap();

    let mut cmd = Command::new("nvim");
    cmd.env("TASKC_TS_PARSER", &parser)
        .env("TASKC_TS_QUERY", grammar.join("queries/highlights.scm"))
        .env("TASKC_TS_FILES", &list);
    let result = headless(cmd, "treesitter.lua", &dir.join("out.json"));
    assert_eq!(result["errors"], Value::Array(vec![]), "{result}");
    let parsed = result["files"].as_object().unwrap();
    assert_eq!(parsed.len(), files.len(), "{result}");
    for f in &files {
        let r = &parsed[f.as_str()];
        let is_broken = f.ends_with("broken.task");
        assert_eq!(r["error"], is_broken, "{f}: {r}");
        if !is_broken {
            assert!(r["captures"].as_u64().unwrap() > 30, "{f}: {r}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Without Neovim too: every keyword of `lang/src/grammar.pest` (`kw_*`) and every task type is
/// highlighted by the plugin's `syntax/task.vim`.
#[test]
fn the_syntax_file_knows_every_keyword_and_task_type() {
    let pest = std::fs::read_to_string(repo().join("lang/src/grammar.pest")).unwrap();
    let vim = std::fs::read_to_string(repo().join("editors/nvim/syntax/task.vim")).unwrap();
    let words: Vec<&str> = vim
        .lines()
        .filter(|l| l.starts_with("syntax keyword"))
        .flat_map(|l| l.split_whitespace().skip(3))
        .collect();
    let keyword = regex::Regex::new(r#"kw_\w+\s*=\s*@\{\s*"(\w+)""#).unwrap();
    let kws: Vec<&str> = keyword
        .captures_iter(&pest)
        .map(|c| c.get(1).unwrap().as_str())
        .collect();
    assert!(kws.len() > 25, "{kws:?}");
    let missing: Vec<&&str> = kws.iter().filter(|k| !words.contains(k)).collect();
    assert!(missing.is_empty(), "not in syntax/task.vim: {missing:?}");
    let types = pest.split("task_type = @{").nth(1).unwrap();
    let types = types.split('}').next().unwrap();
    for t in regex::Regex::new(r#""([a-z.]+)""#)
        .unwrap()
        .captures_iter(types)
    {
        let escaped = t[1].replace('.', r"\.");
        assert!(vim.contains(&escaped), "{} not in syntax/task.vim", &t[1]);
    }
}
