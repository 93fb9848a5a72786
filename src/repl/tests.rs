//! The session engine on the kinematic robot: blended and instant priority swaps, refused
//! edits, and load → save → load.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use taskc_sims::Scene;

use super::commands::Repl;
use super::session::{Options, Session};

/// The continuity bound of `runtime/tests/priorities.rs` (`BLEND_STEP_BOUND`): the largest
/// tick-to-tick change of a commanded joint velocity in a blended swap of two strict levels.
const BLEND_STEP_BOUND: f64 = 0.05;

fn conflict() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/priorities/conflict.task")
}

fn options(blend: f64) -> Options {
    Options {
        model: "kinematic".into(),
        scene: Scene::Empty,
        blend,
    }
}

/// `a > b` settled for 2 s, then `b > a` typed: the largest tick-to-tick change of any joint's
/// commanded velocity over the 2 s after the edit, and the edit's latency to its first tick.
fn swap(blend: f64) -> (f64, f64) {
    let text = std::fs::read_to_string(conflict())
        .unwrap()
        .replace("priority a ~ b : 0.5", "priority a > b");
    let (mut s, _) = Session::load(options(blend), &conflict(), &text).unwrap();
    s.run_for(2.0).unwrap();
    let edited = text.replace("priority a > b", "priority b > a");
    s.edit(&edited).unwrap();
    let mut prev = s.last().unwrap().qd_virtual.clone();
    let mut worst = 0.0_f64;
    for _ in 0..1000 {
        s.tick().unwrap();
        let qd = &s.last().unwrap().qd_virtual;
        for (v, p) in qd.iter().zip(&prev) {
            worst = worst.max((v - p).abs());
        }
        prev.clone_from(qd);
    }
    assert!(!s.blending());
    (worst, s.swap_latency_us.unwrap())
}

#[test]
fn a_blended_swap_of_two_strict_levels_is_continuous_and_an_instant_one_is_not() {
    let (blended, latency) = swap(0.5);
    let (instant, _) = swap(0.0);
    eprintln!(
        "largest per-tick change of q̇: blended {blended:.4}, instant {instant:.4} rad/s; edit to first tick {latency:.0} µs"
    );
    assert!(
        blended < BLEND_STEP_BOUND,
        "blended swap jumps by {blended}"
    );
    assert!(instant > BLEND_STEP_BOUND, "instant swap only {instant}");
}

#[test]
fn refused_edits_leave_the_running_plan_and_its_ir() {
    let mut repl = Repl::new(options(0.5));
    assert!(!repl.load(&conflict()).failed);
    let ir = |r: &Repl| taskc_lang::print::print_ir(r.session.as_ref().unwrap().program());
    let before = ir(&repl);
    repl.execute("run 0.1s");
    for bad in [
        "set nosuch gains D 1",
        "remove nosuch",
        "priority a > b > a",
        "priority a > nosuch",
        "set a gains D -1",
        "set a frobnicate 3",
        "level a 2",
        "add task c: joint.position {\n axes joints.all\n source zero\n gains D 80\n}",
        "frobnicate",
        "undo",
        "redo",
    ] {
        let reply = repl.execute(bad);
        assert!(reply.failed, "`{bad}` was accepted: {}", reply.text);
    }
    assert_eq!(ir(&repl), before);
    // The last task cannot go.
    for line in ["remove a", "remove b"] {
        assert!(!repl.execute(line).failed, "{line}");
    }
    let last = repl.execute("remove rest");
    assert!(
        last.failed && last.text.contains("last task"),
        "{}",
        last.text
    );
    let s = repl.session.as_ref().unwrap();
    assert_eq!(s.program().tasks.len(), 1);
    // The removed tasks fade out first, then leave the plan.
    assert!(!repl.execute("run 1s").failed);
    let s = repl.session.as_ref().unwrap();
    assert_eq!(s.runner().plan().len(), 1);
}

#[test]
fn load_save_load_gives_the_same_ir() {
    let dir = std::env::temp_dir().join(format!("taskc-repl-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let saved = dir.join("saved.task");
    let mut repl = Repl::new(options(0.5));
    assert!(!repl.load(&conflict()).failed);
    assert!(!repl.execute("set a gains D 60, K 200").failed);
    assert!(!repl.execute(&format!("save {}", saved.display())).failed);
    let first = repl.session.as_ref().unwrap();
    let (ir, text) = (
        taskc_lang::print::print_ir(first.program()),
        first.text().to_string(),
    );
    let written = std::fs::read_to_string(&saved).unwrap();
    assert_eq!(written, text);
    assert_eq!(
        taskc_lang::fmt::format(&written).unwrap(),
        written,
        "saved formatted"
    );
    let mut again = Repl::new(options(0.5));
    assert!(!again.load(Path::new(&saved)).failed);
    assert_eq!(
        taskc_lang::print::print_ir(again.session.as_ref().unwrap().program()),
        ir
    );
    assert!(ir.contains("D 60") || ir.contains("60"), "{ir}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_log_goes_on_through_swaps_of_the_same_columns_and_ends_at_other_columns() {
    let dir = std::env::temp_dir().join(format!("taskc-repl-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let mut repl = Repl::new(options(0.5));
    assert!(!repl.load(&conflict()).failed);
    let started = repl.execute(&format!("log {}", csv.display()));
    assert!(!started.failed, "{}", started.text);
    for line in [
        "run 0.1s",
        "priority b > a; priority a > rest; priority b > rest",
        "run 0.1s",
        "set a gains D 60",
        "run 0.1s",
    ] {
        let r = repl.execute(line);
        assert!(!r.failed && !r.text.contains("log"), "{line}: {}", r.text);
    }
    let removed = repl.execute("remove b");
    assert!(
        removed
            .text
            .contains("the log ends when the leaving tasks are out"),
        "{}",
        removed.text
    );
    // `b` fades out over the blend (0.5 s), then the new plan comes in and the log ends.
    let ran = repl.execute("run 0.6s");
    assert!(ran.text.contains("ends here"), "{}", ran.text);
    assert_eq!(repl.execute("log off").text, "no log is being written\n");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(
        text.lines().count(),
        1 + 150 + 250,
        "header, the 150 ticks before `remove b` and the 250 of its fade-out"
    );
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("time,") && header.contains("b.x.ref"),
        "{header}"
    );
    // The log may not overwrite what the run reads.
    let refused = repl.execute(&format!("log {}", conflict().display()));
    assert!(refused.failed, "{}", refused.text);
    std::fs::remove_dir_all(&dir).unwrap();
}
