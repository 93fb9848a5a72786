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
        ft: taskc_runtime::ft::FtSettings::ideal(),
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

/// The figures in `dir`, by file name.
fn figures(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn plot_draws_the_session_across_swaps_and_reset_clears_it() {
    let dir = std::env::temp_dir().join(format!("taskc-repl-plot-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut repl = Repl::new(options(0.5));
    assert!(!repl.load(&conflict()).failed);
    let nothing = repl.execute(&format!("plot --dir {}", dir.display()));
    assert!(
        nothing.failed && nothing.text.contains("nothing ran"),
        "{}",
        nothing.text
    );
    assert!(!dir.exists(), "nothing written before a run");
    let ir = |r: &Repl| taskc_lang::print::print_ir(r.session.as_ref().unwrap().program());
    for line in [
        "run 0.5s",
        "priority b > a; priority a > rest; priority b > rest",
        "run 0.5s",
    ] {
        let r = repl.execute(line);
        assert!(!r.failed, "{line}: {}", r.text);
    }
    let before = ir(&repl);
    let all = dir.join("all");
    let r = repl.execute(&format!("plot --dir {}", all.display()));
    assert!(!r.failed, "{}", r.text);
    assert!(
        r.text.contains("wrote 12 figures") && r.text.contains("edit at t = 0.500 s"),
        "{}",
        r.text
    );
    let stems = [
        "joint_velocities",
        "joints",
        "task_a",
        "task_b",
        "task_rest",
        "tick_time",
    ];
    let mut expected: Vec<String> = stems
        .iter()
        .flat_map(|s| [format!("{s}.png"), format!("{s}.svg")])
        .collect();
    expected.sort();
    assert_eq!(figures(&all), expected);
    for name in &expected {
        let len = std::fs::metadata(all.join(name)).unwrap().len();
        assert!(len > 1000, "{name}: {len} bytes");
    }
    // The plot leaves the plan and its time.
    assert_eq!(ir(&repl), before);
    assert!((repl.session.as_ref().unwrap().time() - 1.0).abs() < 1e-9);
    // The swap shows in the history: one edit, at the first tick of the new plan.
    let plots = repl.session.as_ref().unwrap().plots();
    assert!(
        plots.marks().len() == 1 && (plots.marks()[0] - 0.5).abs() < 1e-9,
        "{:?}",
        plots.marks()
    );
    assert_eq!(plots.segments(), 1, "a priority swap keeps the columns");
    let svg = std::fs::read_to_string(all.join("task_b.svg")).unwrap();
    assert!(svg.contains("priority 2 → 1"), "the swap in b's title");

    // One task: its figure only; an unknown task is the other commands' diagnostic.
    let one = dir.join("one");
    let r = repl.execute(&format!("plot a --dir {}", one.display()));
    assert!(!r.failed, "{}", r.text);
    assert_eq!(figures(&one), ["task_a.png", "task_a.svg"]);
    let r = repl.execute("plot nosuch");
    assert!(
        r.failed && r.text.contains("task::repl::unknown_task"),
        "{}",
        r.text
    );
    for bad in [
        "plot a b",
        "plot --dir",
        "plot --frob",
        "plot --dir x --dir y",
    ] {
        let r = repl.execute(bad);
        assert!(
            r.failed && r.text.contains("usage: plot"),
            "{bad}: {}",
            r.text
        );
    }
    // A folder that is a file is refused, not a panic.
    let r = repl.execute(&format!("plot --dir {}", conflict().display()));
    assert!(r.failed, "{}", r.text);

    // A task added, then one removed: other columns, and every task still drawn.
    let add = repl.execute("add task c: hold_position { frame wrist_ft } priority b > c");
    assert!(!add.failed, "{}", add.text);
    assert!(!repl.execute("run 0.2s").failed);
    let removed = repl.execute("remove a");
    assert!(!removed.failed, "{}", removed.text);
    // `a` fades out over the blend (0.5 s) before the plan without it comes in.
    assert!(!repl.execute("run 0.6s").failed);
    let plots = repl.session.as_ref().unwrap().plots();
    assert_eq!(plots.segments(), 3);
    assert_eq!(plots.marks().len(), 3);
    let swapped = dir.join("swapped");
    let r = repl.execute(&format!("plot --dir {}", swapped.display()));
    assert!(!r.failed, "{}", r.text);
    let names = figures(&swapped);
    for stem in [
        "task_a",
        "task_b",
        "task_c",
        "task_rest",
        "joints",
        "tick_time",
    ] {
        assert!(names.contains(&format!("{stem}.png")), "{stem}: {names:?}");
    }
    // The removed task is plotted by name; its history is not the running plan's.
    let r = repl.execute(&format!("plot a --dir {}", dir.join("a").display()));
    assert!(!r.failed, "{}", r.text);
    assert_eq!(figures(&dir.join("a")), ["task_a.png", "task_a.svg"]);

    // `reset` clears it.
    assert!(!repl.execute("reset").failed);
    let r = repl.execute(&format!("plot --dir {}", dir.join("after").display()));
    assert!(r.failed && r.text.contains("nothing ran"), "{}", r.text);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_plot_history_stays_bounded_over_many_swaps_of_other_columns() {
    let mut repl = Repl::new(options(0.0));
    assert!(!repl.load(&conflict()).failed);
    assert!(!repl.execute("step 20").failed);
    for i in 0..(super::plot::MAX_SEGMENTS + 3) {
        let line = if i % 2 == 0 { "remove b" } else { "undo" };
        let r = repl.execute(line);
        assert!(!r.failed, "{line}: {}", r.text);
        assert!(!repl.execute("step 20").failed);
    }
    let s = repl.session.as_ref().unwrap();
    let plots = s.plots();
    assert_eq!(plots.segments(), super::plot::MAX_SEGMENTS);
    assert_eq!(plots.marks().len(), super::plot::MAX_SEGMENTS + 3);
    let (t0, t1) = plots.span();
    assert!(t0 == 0.0 && (t1 - (s.time() - s.runner().controller().dt())).abs() < 1e-9);
    // Merged, every task is still there.
    let mut names = plots.task_names();
    names.sort();
    assert_eq!(names, ["a", "b", "rest"]);
}

#[test]
fn an_unstable_simulation_stops_the_run_and_keeps_the_repl_and_the_log() {
    let dir = std::env::temp_dir().join(format!("taskc-repl-unstable-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let mut repl = Repl::new(options(0.5));
    assert!(!repl.load(&conflict()).failed);
    assert!(!repl.execute(&format!("log {}", csv.display())).failed);
    {
        let s = repl.session.as_mut().unwrap();
        let robot = s.runner.robot_mut();
        let inner = std::mem::replace(
            robot,
            Box::new(taskc_runtime::KinematicRobot::new(vec![], &[], 0.002).unwrap()),
        );
        // The kinematic robot steps once a tick: the 101st tick's step fails.
        *robot = Box::new(taskc_runtime::FailingRobot::new(inner, 101));
    }
    let ran = repl.execute("run 1s");
    assert!(
        ran.failed && ran.text.contains("became unstable") && ran.text.contains("reset"),
        "{}",
        ran.text
    );
    // The REPL goes on: status answers, a new run is refused with the reason, edits check.
    let status = repl.execute("show status");
    assert!(
        !status.failed && status.text.contains("t = 0.202 s"),
        "{}",
        status.text
    );
    let again = repl.execute("run 1s");
    assert!(
        again.failed && again.text.contains("reset"),
        "{}",
        again.text
    );
    // The log holds every tick up to the failure, each row whole.
    assert!(!repl.execute("log off").failed);
    let text = std::fs::read_to_string(&csv).unwrap();
    let width = text.lines().next().unwrap().split(',').count();
    assert_eq!(
        text.lines().count(),
        1 + 101,
        "header and the 101 ticks, the failing one too"
    );
    assert!(text.lines().all(|l| l.split(',').count() == width));
    // `reset` builds the robot again and it runs.
    assert!(!repl.execute("reset").failed);
    assert!(!repl.execute("run 0.1s").failed);
    std::fs::remove_dir_all(&dir).unwrap();
}
