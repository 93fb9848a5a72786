//! `--color auto|always|never` and `NO_COLOR`: which runs of taskc put ANSI escape sequences in
//! what they print. A test's standard error is a pipe, so `auto` (the default) must not colour
//! there; on a pseudo-terminal of its own it must, unless `NO_COLOR` is set.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::{Command, Output};

const ESC: char = '\x1b';

/// A file with an error (`rset` is not a task), one per `name` (the tests run in parallel).
fn bad_file(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("taskc-color-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(format!("{name}.task"));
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
    let name = format!(
        "check-{}-{}",
        color.unwrap_or("default"),
        no_color.map_or("unset".to_string(), |v| format!("no-color-{v}"))
    );
    let file = bad_file(&name);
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
    let file = bad_file("compile");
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
    let file = bad_file("json");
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

/// Everything `taskc check` prints on a terminal of its own (a pty), until it exits.
fn check_on_a_terminal(name: &str, no_color: Option<&str>) -> String {
    use rexpect::session::{Options, spawn_with_options};
    let file = bad_file(name);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_taskc"));
    cmd.arg("check")
        .arg(&file)
        .env_remove("NO_COLOR")
        .env_remove("CLICOLOR_FORCE")
        .env("TERM", "xterm");
    if let Some(v) = no_color {
        cmd.env("NO_COLOR", v);
    }
    let options = Options::new()
        .timeout_ms(Some(20_000))
        .strip_ansi_escape_codes(false);
    let mut session = spawn_with_options(cmd, options).unwrap();
    session.exp_eof().unwrap()
}

#[test]
fn auto_colours_a_terminal_unless_no_color_is_set() {
    let text = check_on_a_terminal("tty", None);
    assert!(
        text.contains("\x1b[1;31merror[task::ir::unknown_name]"),
        "{text:?}"
    );
    // An empty NO_COLOR is as if unset (no-color.org).
    let text = check_on_a_terminal("tty-empty", Some(""));
    assert!(text.contains(ESC), "{text:?}");
    let text = check_on_a_terminal("tty-no-color", Some("1"));
    assert!(!text.contains(ESC), "{text:?}");
    assert!(text.contains("error[task::ir::unknown_name]"), "{text:?}");
}
