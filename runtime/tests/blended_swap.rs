//! Blended plan swaps ([`Runner::swap_plan_blended`]) do not step the command: a task that
//! leaves, one that enters, a change of gains or of source, each taken over 0.5 s, keeps the
//! largest tick-to-tick change of the commanded joint velocity below the bound of the
//! priorities issue (0.05 rad/s per tick at 500 Hz), where the same swap at once exceeds it. And
//! the ramps end where they should: a task switched off through its level with an empty column
//! commands exactly what the plan without it commands, so the swap at the end of a fade-out is
//! invisible.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use taskc_lang::ir::Program;
use taskc_runtime::runner::Runner;
use taskc_runtime::synth::{Inputs, synthesize};
use taskc_runtime::{KinematicRobot, PhysicalRobot};
use taskc_stdlib::tiago;

/// The continuity bound of the priorities issue, rad/s per tick.
const BOUND: f64 = 0.05;

/// Two conflicting Cartesian tasks over joint damping (examples/priorities/conflict.task),
/// with `extra` items and the priority statements `priority`.
fn spec(b_props: &str, extra: &str, priority: &str) -> String {
    format!(
        r#"
use std::tiago
use std::tasks
task a: cartesian.position {{ axes world.xyz  source [0.5, 0.1, 0.8] m  gains D 80, K 300 }}
task b: cartesian.position {{ frame wrist_ft  axes world.xyz  {b_props} }}
{extra}
task rest: posture_damping
{priority}
run {{ rate 500 Hz }}
"#
    )
}

const B: &str = "source [0.5, 0.1, 0.5] m  gains D 80, K 300";

fn program(src: &str) -> Program {
    let (p, diags) = taskc_lang::compile(0, src);
    assert!(
        !diags.iter().any(|d| d.is_error()),
        "{}",
        taskc_lang::render(&diags, "blend.task", src)
    );
    p.unwrap()
}

fn runner(src: &str) -> Runner<KinematicRobot> {
    let s = synthesize(
        &program(src),
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0: &tiago::HOME,
        },
    )
    .unwrap();
    let robot = KinematicRobot::new(
        tiago::JOINTS.map(String::from).to_vec(),
        &tiago::HOME,
        0.002,
    )
    .unwrap();
    Runner::from_synthesized(s, robot).unwrap()
}

/// `src` synthesized as the next plan of `r`.
fn next_plan(r: &Runner<KinematicRobot>, src: &str) -> taskc_runtime::synth::Synthesized {
    r.synthesize_plan(
        &program(src),
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0: &[],
        },
    )
    .unwrap()
}

/// Runs `src` for `at` ticks, swaps in `next` over `seconds`, runs 1.5 s more: the largest
/// tick-to-tick change of q̇ (any joint) from the tick before the swap on.
fn largest_step(src: &str, next: &str, at: usize, seconds: f64) -> f64 {
    let mut r = runner(src);
    let mut last = Vec::new();
    for _ in 0..at {
        last = r.step().unwrap().qd_virtual;
    }
    let next = next_plan(&r, next);
    r.swap_plan_blended(next, seconds).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..750 {
        let qd = r.step().unwrap().qd_virtual;
        for (a, b) in qd.iter().zip(&last) {
            worst = worst.max((a - b).abs());
        }
        last = qd;
    }
    assert!(!r.blending(), "the blend ended");
    worst
}

/// Swaps `src` to `next` 0.1 s, 0.3 s (the arm in full motion) and 1 s into the run, over
/// 0.5 s and at once: every blended swap stays below [`BOUND`], and the largest instant one
/// exceeds it (the test would not see a step otherwise).
fn check_swap(what: &str, src: &str, next: &str) {
    let (mut blended_max, mut instant): (f64, f64) = (0.0, 0.0);
    for at in [50, 150, 500] {
        let blended = largest_step(src, next, at, 0.5);
        assert!(blended < BOUND, "{what} at tick {at}: blended {blended}");
        blended_max = blended_max.max(blended);
        instant = instant.max(largest_step(src, next, at, 0.0));
    }
    eprintln!("{what}: largest step blended {blended_max:.4}, at once {instant:.4} rad/s");
    assert!(instant > BOUND, "{what}: instant {instant}");
}

/// `spec` without task `b`.
fn without_b(priority: &str) -> String {
    spec(B, "", priority).replace(
        &format!("task b: cartesian.position {{ frame wrist_ft  axes world.xyz  {B} }}"),
        "",
    )
}

const STRICT: &str = "priority a > b > rest";

#[test]
fn a_task_that_leaves_fades_out_first() {
    check_swap(
        "b leaves",
        &spec(B, "", STRICT),
        &without_b("priority a > rest"),
    );
    check_swap("a leaves", &spec(B, "", STRICT), &spec(B, "", STRICT).replace("task a: cartesian.position { axes world.xyz  source [0.5, 0.1, 0.8] m  gains D 80, K 300 }", "").replace(STRICT, "priority b > rest"));
}

#[test]
fn a_task_that_enters_comes_in_through_its_level() {
    check_swap(
        "b enters",
        &without_b("priority a > rest"),
        &spec(B, "", STRICT),
    );
    check_swap(
        "b enters on top",
        &without_b("priority a > rest"),
        &spec(B, "", "priority b > a > rest"),
    );
}

#[test]
fn a_change_of_gains_or_source_fades_the_command() {
    // (Targets and gains whose own motion keeps within the bound: a far target under K 300
    // moves faster than the bound by itself, swap or not.)
    let src = spec(B, "", "priority b > a > rest");
    for next in [
        "source [0.5, 0.1, 0.5] m  gains D 80, K 30",
        "source [0.5, 0.1, 0.5] m  gains D 80, K 1000",
        "source [0.55, 0.0, 0.7] m  gains D 80, K 300",
        "source [0.5, 0.3, 0.6] m  gains D 80, K 300",
    ] {
        check_swap(next, &src, &spec(next, "", "priority b > a > rest"));
    }
}

#[test]
fn a_task_off_with_an_empty_column_commands_nothing() {
    // `x` at level 1 and strictly below every task (nobody keeps out of its directions), and
    // the same plan without it: the same command, tick by tick.
    let x = "task x: cartesian.position { axes world.xyz  source [0.3, -0.4, 0.6] m  gains D 80, K 300  level 1 }";
    let mut with = runner(&spec(B, x, "priority a > b > rest > x"));
    let mut without = runner(&spec(B, "", STRICT));
    for _ in 0..500 {
        let (p, q) = (with.step().unwrap(), without.step().unwrap());
        for (u, v) in p.qd_virtual.iter().zip(&q.qd_virtual) {
            assert!((u - v).abs() < 1e-9, "{u} vs {v}");
        }
    }
    assert_eq!(with.robot().state().q.len(), tiago::JOINTS.len());
}

#[test]
fn after_the_blend_the_plan_is_the_new_one() {
    let mut r = runner(&spec(B, "", STRICT));
    for _ in 0..100 {
        r.step().unwrap();
    }
    let x = "task x: cartesian.position { axes world.xyz  source [0.3, -0.4, 0.6] m  gains D 80, K 300 }";
    let next_src = spec(B, x, "priority b > a > rest\npriority x > rest").replace(
        "task a: cartesian.position { axes world.xyz  source [0.5, 0.1, 0.8] m  gains D 80, K 300 }",
        "",
    );
    let next_src = next_src.replace("priority b > a > rest", "priority b > rest");
    let next = next_plan(&r, &next_src);
    let expected = next.controller.priority().clone();
    let report = r.swap_plan_blended(next, 0.5).unwrap();
    assert_eq!(report.leaving, vec!["a"]);
    assert_eq!(report.entering, vec!["x"]);
    assert!((report.seconds - 1.0).abs() < 1e-9, "{}", report.seconds);
    // The fade-out runs on the old plan, then the new one comes in.
    for _ in 0..250 {
        assert!(r.swap_pending());
        r.step().unwrap();
    }
    r.step().unwrap();
    assert!(!r.swap_pending() && r.blending());
    for _ in 0..250 {
        r.step().unwrap();
    }
    assert!(!r.blending());
    assert_eq!(r.controller().priority(), &expected);
    let names: Vec<&str> = r.plan().iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["b", "x", "rest"]);
}
