//! `--color auto|always|never` and `NO_COLOR`: which runs of taskc put ANSI escape sequences in
//! what they print. A test's standard error is a pipe, so `auto` (the default) must not colour.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::{Command, Output};

const ESC: char = '\x1b';

/// A file with an error (`rset` is not a task).
fn bad_file() -> PathBuf {
    let d = std::env::temp_dir().join(format!("taskc-color-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join("bad.task");
    std::fs::write(
        &p,
        "use std::tiago\n\ntask reach: cartesian.position {\n    axes world.xyz\n    \
         source [0.5, 0.1, 0.8] m\n    gains M 1, D 80, K 300\n}\n\n\
         task rest: joint.position {\n    source zero\n    gains D 80\n}\n\n\
         priority reach > rset\n",
    )
    .unwrap();
    p
}

/// Runs taskc with `args`; `no_color` is `NO_COLOR`'s value, `None` for unset.
fn taskc(args: &[&str], no_color: Option<&str>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_taskc"));
    cmd.args(args)
        .env_remove("NO_COLOR")
        .env_remove("CLICOLOR_FORCE");
    if let Some(v) = no_color {
        cmd.env("NO_COLOR", v);
    }
    cmd.output().expect("taskc runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn check(color: Option<&str>, no_color: Option<&str>) -> String {
    let file = bad_file();
    let file = file.to_str().unwrap();
    let mut args = vec!["check", file];
    if let Some(c) = color {
        args.extend(["--color", c]);
    }
    let out = taskc(&args, no_color);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("task::ir::unknown_name"), "{err}");
    err
}

#[test]
fn always_colours_the_diagnostics_even_into_a_pipe_and_over_no_color() {
    for no_color in [None, Some("1")] {
        let err = check(Some("always"), no_color);
        assert!(
            err.contains("\x1b[1;31merror[task::ir::unknown_name]\x1b[0m"),
            "{err:?}"
        );
        assert!(err.contains("\x1b[1;34m-->\x1b[0m"), "{err:?}");
    }
}

#[test]
fn never_no_color_and_the_default_in_a_pipe_print_no_escape() {
    for (color, no_color) in [
        (Some("never"), None),
        (Some("auto"), Some("1")),
        (None, Some("1")),
        (None, None),
        // An empty NO_COLOR does not disable colour, but a pipe is still no terminal.
        (None, Some("")),
    ] {
        let err = check(color, no_color);
        assert!(!err.contains(ESC), "{color:?} {no_color:?}: {err:?}");
        assert!(err.contains("error[task::ir::unknown_name]"), "{err}");
    }
}

#[test]
fn the_flag_is_global_and_colours_other_commands_errors() {
    // Before the subcommand, on `compile`, and the `error:` of a file that cannot be read.
    let file = bad_file();
    let out = taskc(&["--color=always", "compile", file.to_str().unwrap()], None);
    assert!(
        stderr(&out).contains("\x1b[1;31merror["),
        "{:?}",
        stderr(&out)
    );
    let out = taskc(&["check", "--color", "always", "/nonexistent/x.task"], None);
    assert!(
        stderr(&out).contains("\x1b[1;31merror\x1b[0m: "),
        "{:?}",
        stderr(&out)
    );
    let out = taskc(&["check", "--color", "never", "/nonexistent/x.task"], None);
    assert!(stderr(&out).starts_with("error: "), "{:?}", stderr(&out));
}

#[test]
fn clap_follows_the_flag_and_rejects_a_bad_value() {
    let out = taskc(&["--color", "always", "check"], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains(ESC), "{:?}", stderr(&out));
    let out = taskc(&["--color", "never", "check"], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(!stderr(&out).contains(ESC), "{:?}", stderr(&out));
    let out = taskc(&["--color", "purple", "check", "a.task"], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("purple"), "{}", stderr(&out));
}

#[test]
fn json_output_is_never_coloured() {
    let file = bad_file();
    let out = taskc(
        &[
            "check",
            "--color",
            "always",
            "--format",
            "json",
            file.to_str().unwrap(),
        ],
        None,
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("task::ir::unknown_name"), "{text}");
    assert!(!text.contains(ESC) && !text.contains("\\u001b"), "{text}");
}
