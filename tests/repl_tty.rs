//! The interactive `taskc repl` on a pseudo-terminal (`script` from util-linux; the test says
//! so and passes when it is missing): a `run` goes on in the background paced to the wall
//! clock while the prompt takes commands, Ctrl-C stops the run and not the REPL, a multi-line
//! `add` is read until its braces balance, Ctrl-D ends the session, and the lines go to the
//! history file.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Write as _;
use std::process::{Command, Stdio};
use std::thread::sleep;
use std::time::Duration;

/// The terminal's text without escape sequences and carriage returns.
fn plain(raw: &[u8]) -> String {
    let text = String::from_utf8_lossy(raw);
    let mut out = String::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            if chars.peek() == Some(&'[') {
                chars.next();
                for d in chars.by_ref() {
                    if d.is_ascii_alphabetic() || d == '~' {
                        break;
                    }
                }
            }
        } else if c != '\r' {
            out.push(c);
        }
    }
    out
}

#[test]
fn a_background_run_takes_commands_and_ctrl_c_stops_it() {
    if Command::new("script").arg("--version").output().is_err() {
        eprintln!("no `script` to give taskc repl a terminal: skipped");
        return;
    }
    let dir = std::env::temp_dir().join(format!("taskc-repl-tty-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/priorities/conflict.task"
    );
    std::fs::copy(spec, dir.join("conflict.task")).unwrap();
    let history = dir.join("history");
    let command = format!(
        "{} repl conflict.task --model kinematic --scene empty --history {}",
        env!("CARGO_BIN_EXE_taskc"),
        history.display()
    );
    let mut child = Command::new("script")
        .args(["-qec", &command, "/dev/null"])
        .current_dir(&dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    // Keys, each after a pause (the first once the prompt is up).
    for (wait_ms, keys) in [
        (1500, "run 10s\r"),
        (500, "show tasks\r"),
        (1000, "\u{3}"),
        (300, "show status\r"),
        (300, "add task c: posture_damping {\r"),
        (200, "level 1\r"),
        (200, "}\r"),
        (500, "\u{4}"),
    ] {
        sleep(Duration::from_millis(wait_ms));
        stdin.write_all(keys.as_bytes()).unwrap();
        stdin.flush().unwrap();
    }
    drop(stdin);
    let out = child.wait_with_output().unwrap();
    let text = plain(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if text.is_empty() && (stderr.contains("pseudo-terminal") || stderr.contains("openpty")) {
        eprintln!("`script` cannot open a terminal here ({stderr}): skipped");
        return;
    }
    let history = std::fs::read_to_string(&history).unwrap_or_default();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(
        out.status.code(),
        Some(1),
        "the add failed: status 1\n{text}"
    );
    assert!(text.contains("running to t = 10.000 s"), "{text}");
    // The prompt answered while the robot ran.
    assert!(text.contains("task b: cartesian.position"), "{text}");
    // Ctrl-C after about 1.5 s of wall time stopped the run, paced to the wall clock.
    let at = text
        .split("run stopped at t = ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|t| t.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("no stop:\n{text}"));
    assert!((0.7..3.0).contains(&at), "stopped at {at} s\n{text}");
    assert!(text.contains(&format!("t = {at:.3} s")), "{text}");
    // The block was read whole (its task is in no priority: refused, at the typed line).
    assert!(text.contains("...> "), "{text}");
    assert!(text.contains("<input>:1:10"), "{text}");
    assert!(history.contains("show status"), "{history}");
}
