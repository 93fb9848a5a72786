//! Golden transcripts of `taskc repl` in scripted mode: every `tests/repl/<name>.repl` is piped
//! into `taskc repl --model kinematic --scene empty` run in a fresh folder holding copies of
//! `examples/priorities/*.task` (so `load conflict.task` and `save FILE` stay there), and what
//! it writes to standard output, then its exit status, is compared byte for byte with
//! `tests/repl/<name>.out`. Times in µs (tick time, swap latency) are masked as `N`.
//! `TASKC_BLESS=1 cargo test -p taskc --test repl` (re)writes the expected files; with
//! `CI=true` nothing is written and a missing expected file fails.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn blessing() -> bool {
    let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
    !ci && std::env::var("TASKC_BLESS").is_ok_and(|v| v == "1")
}

/// Wall-clock numbers (on lines in µs) as `N`.
fn mask(text: &str) -> String {
    text.lines()
        .map(|l| {
            if !l.contains("µs") {
                return l.to_string();
            }
            let mut out = String::new();
            let mut in_number = false;
            for c in l.chars() {
                if c.is_ascii_digit() {
                    if !in_number {
                        out.push('N');
                    }
                    in_number = true;
                } else {
                    in_number = false;
                    out.push(c);
                }
            }
            out
        })
        .map(|l| l + "\n")
        .collect()
}

/// `taskc repl --model kinematic --scene empty` in `dir`, with `script` on its standard input.
fn scripted(dir: &Path, script: &str) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(["repl", "--model", "kinematic", "--scene", "empty"])
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(script.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

/// Runs the case `name` in a fresh folder: the masked transcript and the exit status line.
fn transcript(name: &str) -> String {
    let script =
        fs::read_to_string(root().join("tests/repl").join(format!("{name}.repl"))).unwrap();
    let dir = std::env::temp_dir().join(format!("taskc-repl-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    for entry in fs::read_dir(root().join("examples/priorities")).unwrap() {
        let path = entry.unwrap().path();
        fs::copy(&path, dir.join(path.file_name().unwrap())).unwrap();
    }
    let out = scripted(&dir, &script);
    fs::remove_dir_all(&dir).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.is_empty(), "{name}: standard error: {stderr}");
    format!(
        "{}exit status: {:?}\n",
        mask(&String::from_utf8_lossy(&out.stdout)),
        out.status.code()
    )
}

fn check(name: &str) -> String {
    let got = transcript(name);
    let expected_path = root().join("tests/repl").join(format!("{name}.out"));
    if blessing() {
        fs::write(&expected_path, &got).unwrap();
        return got;
    }
    let expected = fs::read_to_string(&expected_path).unwrap_or_else(|_| {
        panic!(
            "{name}: no {}; bless with TASKC_BLESS=1",
            expected_path.display()
        )
    });
    assert_eq!(
        got, expected,
        "{name}: the transcript differs (TASKC_BLESS=1 to accept)"
    );
    got
}

/// The output of the command `> cmd` (up to the next echoed line), each time it appears.
fn replies<'a>(transcript: &'a str, cmd: &str) -> Vec<&'a str> {
    let marker = format!("> {cmd}\n");
    transcript
        .match_indices(&marker)
        .map(|(at, _)| {
            let body = &transcript[at + marker.len()..];
            let end = body.find("\n> ").map_or(body.len(), |e| e + 1);
            &body[..end]
        })
        .collect()
}

#[test]
fn a_session_loads_runs_swaps_undoes_saves_and_reloads() {
    let t = check("session");
    // The swap shows mid-blend, then the new order; the undo brings the old one back.
    let p = replies(&t, "show priorities");
    assert_eq!(p.len(), 4, "{t}");
    assert!(
        p[0].contains("(blending)") && !p[1].contains("(blending)"),
        "{t}"
    );
    assert_ne!(p[1], p[2]);
    // `disable a` ramps a's own level to 1 over the blend.
    assert!(p[3].contains("a     1.00"), "{}", p[3]);
    assert!(t.contains("task a: cartesian.position  (disabled)"));
    assert!(t.contains("reset to t = 0"));
    assert!(t.contains("saved saved.task"));
    assert!(t.ends_with("exit status: Some(0)\n"), "{t}");
}

#[test]
fn a_session_of_bad_edits_ends_on_the_plan_it_started_with() {
    let t = check("bad_edits");
    let ir = replies(&t, "show ir");
    assert_eq!(ir.len(), 2, "{t}");
    assert_eq!(ir[0], ir[1], "the IR changed");
    assert!(ir[0].contains("task"), "{}", ir[0]);
    assert!(t.matches("error[").count() >= 12, "{t}");
    assert!(t.ends_with("exit status: Some(1)\n"), "{t}");
}

#[test]
fn plot_writes_the_figures_of_the_session_across_swaps() {
    let t = check("plot");
    let p = replies(&t, "plot");
    assert_eq!(p.len(), 3, "{t}");
    assert!(
        p[0].contains("nothing ran") && p[2].contains("nothing ran"),
        "{t}"
    );
    assert!(p[1].starts_with("wrote 12 figures"), "{}", p[1]);
    let one = replies(&t, "plot a --dir figures");
    assert!(one[0].contains("task_a.png task_a.svg\n"), "{}", one[0]);
    assert!(
        replies(&t, "plot nosuch")[0].contains("unknown_task"),
        "{t}"
    );
    let all = replies(&t, "plot --dir figures");
    assert!(
        all[0].contains("task_c.png") && all[0].contains("task_a.png"),
        "{t}"
    );
    assert!(t.ends_with("exit status: Some(1)\n"), "{t}");
}

/// The README's transcript is `tests/repl/readme.repl`'s, as run.
#[test]
fn the_readme_shows_a_session_as_it_runs() {
    let t = check("readme");
    let readme = fs::read_to_string(root().join("README.md")).unwrap();
    let shown = t
        .trim_end_matches(|c| c != '\n')
        .lines()
        .filter(|l| !l.starts_with("exit status"))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        readme.contains(&shown),
        "README.md does not hold the transcript:\n{shown}"
    );
}

#[test]
fn a_missing_file_fails() {
    let out = Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(["repl", "no/such.task", "--model", "kinematic"])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("cannot read"), "{text}");
}

/// Seeded nonsense: command words, task names, property pieces and stray tokens in random
/// lines. The REPL answers every line (exit status 0 or 1) and never panics.
#[test]
fn random_lines_get_answers_not_panics() {
    use rand::{Rng as _, SeedableRng as _};
    let words = [
        "run",
        "10ms",
        "step",
        "3",
        "pause",
        "reset",
        "show",
        "tasks",
        "priorities",
        "status",
        "task",
        "ir",
        "priority",
        ">",
        "~",
        ":",
        "0.5",
        "level",
        "set",
        "gains",
        "D",
        "-1",
        "80",
        "enable",
        "disable",
        "add",
        "remove",
        "undo",
        "redo",
        "a",
        "b",
        "rest",
        "nosuch",
        "{",
        "}",
        ";",
        "1e999",
        "NaN",
        "axes",
        "world.xyz",
        "source",
        "zero",
        "bound",
        "velocity",
        "..",
        "m/s",
        "limits",
        "joints",
        "frame",
        "ee",
        "\"x\"",
        "joint.position",
        "posture_damping",
        "matrix",
        "[",
        "]",
        ",",
        "save",
        "log",
    ];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let mut script = String::from("load conflict.task\n");
    for _ in 0..400 {
        let n = rng.random_range(1..7);
        let line: Vec<&str> = (0..n)
            .map(|_| words[rng.random_range(0..words.len())])
            .collect();
        script.push_str(&line.join(" "));
        script.push('\n');
    }
    let dir = std::env::temp_dir().join(format!("taskc-repl-random-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    fs::copy(
        root().join("examples/priorities/conflict.task"),
        dir.join("conflict.task"),
    )
    .unwrap();
    let out = scripted(&dir, &script);
    fs::remove_dir_all(&dir).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.is_empty(), "{stderr}");
    assert!(matches!(out.status.code(), Some(0 | 1)), "{:?}", out.status);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.matches("\n> ").count() > 100, "{stdout}");
}

#[test]
fn a_stiffness_edit_rebuilds_only_its_task() {
    let t = check("stiffness");
    let set = replies(&t, "set feel stiffness 500 N/m");
    assert_eq!(set.len(), 1, "{t}");
    assert!(set[0].contains("3 of 4 tasks kept"), "{}", set[0]);
    let shown = replies(&t, "show task feel");
    assert_eq!(shown.len(), 3, "{t}");
    let stiffness = |shown: &str| {
        shown
            .lines()
            .find(|l| l.trim_start().starts_with("stiffness"))
            .map(|l| l.split_whitespace().skip(1).collect::<Vec<_>>().join(" "))
    };
    assert_eq!(
        stiffness(shown[0]).as_deref(),
        Some("500 N/m"),
        "{}",
        shown[0]
    );
    assert_eq!(
        stiffness(shown[1]).as_deref(),
        Some("500 N/m, 20 Nm/rad"),
        "{}",
        shown[1]
    );
    assert_eq!(
        stiffness(shown[2]).as_deref(),
        Some("500 N/m"),
        "undo: {}",
        shown[2]
    );
    let refused = replies(&t, "set feel spring 500 N/m");
    assert!(
        refused[0].contains("task::ir::property_does_not_fit"),
        "{}",
        refused[0]
    );
    let refused = replies(&t, "set feel stiffness 0 N/m");
    assert!(
        refused[0].contains("task::ir::out_of_range"),
        "{}",
        refused[0]
    );
}
