//! A sweep of priority matrices between strict and none, with the default (coupled)
//! composition, on the kinematic TIAGo. Programs are written in the language, compiled by
//! `taskc-lang` and synthesized, as `taskc run` does.
//!
//! Grid: soft levels × one or both directions × a compatible pair (position and orientation of
//! `ee`) and a conflicting pair (`ee` and `wrist_ft` to points 30 cm apart) × three start
//! postures. Asserted for every cell: no divergence, no chattering, the compatible pair
//! converges, the conflicting pair settles at a bounded compromise; and, along the path from
//! `b > a` through `a ~ b` at every level to `a > b`, the compromise moves monotonically.
//!
//! Then the continuity property the REPL relies on: blending A from one strict order to the
//! reverse over 0.5 s changes the command by less than [`BLEND_STEP_BOUND`] per tick; an instant
//! swap exceeds it.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use taskc_runtime::controller::Controller;
use taskc_runtime::synth::{Inputs, synthesize};
use taskc_runtime::{KinematicRobot, PhysicalRobot};
use taskc_stdlib::tiago;

const DT: f64 = 0.002;

/// Largest tick-to-tick change of any joint's commanded velocity while A is blended from
/// `a > b` to `b > a` over 0.5 s, rad/s (or m/s for the lift).
///
/// Why this number: an instant swap moves the conflicting pair's equilibrium by Δe ≈ 0.12 m (the
/// distance between the two strict compromises, as the sweep measures) in one tick, and Eq. 2.36
/// answers at once with K·Δt·Δe ≈ 300 · 0.002 · 0.12 ≈ 0.07 m/s of task velocity, ≈ 0.15 rad/s
/// on the arm's joints. Blended over T = 0.5 s the equilibrium moves at Δe/T ≈ 0.24 m/s, and the
/// loop's per-tick change is that of tracking the ramp, of order (Δe/T)·D·Δt ≈ 0.04 m/s at most.
/// The bound, 0.05 rad/s per tick (25 rad/s² at 500 Hz), is a third of the instant jump.
const BLEND_STEP_BOUND: f64 = 0.05;

fn program_text(pair: Pair, priority: &str, start: &[f64]) -> String {
    let b = match pair {
        Pair::Compatible => {
            "task b: cartesian.orientation {\n    axes    world.rxryrz\n    source  init\n    gains   D 80, K 300\n}"
        }
        Pair::Conflicting => {
            "task b: cartesian.position {\n    frame   wrist_ft\n    axes    world.xyz\n    source  [0.5, 0.1, 0.5] m\n    gains   D 80, K 300\n}"
        }
    };
    let start: Vec<String> = start.iter().map(|q| format!("{q}")).collect();
    format!(
        "use std::tiago\nuse std::tasks\n\n\
         task a: cartesian.position {{\n    axes    world.xyz\n    source  [0.5, 0.1, 0.8] m\n    gains   D 80, K 300\n}}\n\n\
         {b}\n\ntask rest: posture_damping\n\n{priority}\npriority a > rest\npriority b > rest\n\n\
         run {{\n    rate      500 Hz\n    duration  6 s\n    start     [{}]\n}}\n",
        start.join(", ")
    )
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Pair {
    Compatible,
    Conflicting,
}

fn controller(src: &str, q0: &[f64]) -> Controller {
    let (p, diags) = taskc_lang::compile(0, src);
    assert!(
        !diags.iter().any(|d| d.is_error()),
        "{}",
        taskc_lang::render(&diags, "sweep.task", src)
    );
    let s = synthesize(
        &p.unwrap(),
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0,
        },
    )
    .unwrap();
    s.controller
}

#[derive(Debug)]
struct Outcome {
    final_a: f64,
    final_b: f64,
    /// Largest |q̇| in the last 0.5 s.
    late_speed: f64,
    /// Largest number of sign flips of one joint's command between two ticks where both are
    /// above 1e-4 in magnitude.
    flips: usize,
    /// Largest excess of |q̇| over the joint's velocity limit at any tick (0 when they held).
    peak_excess: f64,
}

fn error_of(c: &Controller, name: &str) -> f64 {
    c.output()
        .tasks
        .iter()
        .find(|t| t.name == name)
        .map(|t| t.error_norm())
        .unwrap()
}

fn simulate(src: &str, q0: &[f64], seconds: f64) -> Outcome {
    simulate_named(src, q0, seconds, "a", "b")
}

fn simulate_named(src: &str, q0: &[f64], seconds: f64, a: &str, b: &str) -> Outcome {
    let mut c = controller(src, q0);
    let names = tiago::JOINTS.map(String::from).to_vec();
    let mut robot = KinematicRobot::new(names, q0, DT).unwrap();
    let ticks = (seconds / DT) as usize;
    let late = ticks - (0.5 / DT) as usize;
    let mut prev: Vec<f64> = vec![0.0; q0.len()];
    let mut flips = vec![0usize; q0.len()];
    let limits = taskc_runtime::RobotModel::from_urdf_str(tiago::URDF)
        .unwrap()
        .chain(tiago::BASE_LINK, tiago::EE_LINK)
        .unwrap()
        .limits();
    let (mut late_speed, mut peak_excess) = (0.0_f64, 0.0_f64);
    for k in 0..ticks {
        let out = c.tick(robot.state()).unwrap();
        assert!(
            out.events.iter().all(|e| !matches!(
                e,
                taskc_runtime::controller::Event::QpFailed(_)
                    | taskc_runtime::controller::Event::NonFinite
                    | taskc_runtime::controller::Event::ProjectorFailed
            )),
            "tick {k}: {:?}",
            out.events
        );
        for (j, (&v, p)) in out.qd.iter().zip(&mut prev).enumerate() {
            if v.abs() > 1e-4 && p.abs() > 1e-4 && v.signum() != p.signum() {
                flips[j] += 1;
            }
            *p = v;
            peak_excess = peak_excess.max(v.abs() - limits[j].velocity);
            if k >= late {
                late_speed = late_speed.max(v.abs());
            }
        }
        let q = out.q.clone();
        robot.command_positions(&q).unwrap();
        robot.step().unwrap();
    }
    // The errors at the last tick's state (diagnostics are of the state before the command).
    Outcome {
        final_a: error_of(&c, a),
        final_b: error_of(&c, b),
        late_speed,
        flips: flips.into_iter().max().unwrap_or(0),
        peak_excess,
    }
}

fn starts() -> Vec<Vec<f64>> {
    let home = tiago::HOME.to_vec();
    let mut s1 = home.clone();
    s1[0] = 0.30;
    s1[1] += 0.3;
    s1[3] -= 0.4;
    let mut s2 = home.clone();
    s2[2] += 0.3;
    s2[4] -= 0.5;
    s2[6] -= 0.4;
    vec![home, s1, s2]
}

/// The priority lines of a point on the path s ∈ [−1, 1]: −1 is `b > a`, 0 none, 1 `a > b`.
fn one_direction(s: f64) -> String {
    if s >= 1.0 {
        "priority a > b".into()
    } else if s <= -1.0 {
        "priority b > a".into()
    } else if s > 0.0 {
        format!("priority a ~ b : {s}")
    } else if s < 0.0 {
        format!("priority b ~ a : {}", -s)
    } else {
        "// a and b at one level".into()
    }
}

const LEVELS: [f64; 9] = [-1.0, -0.9, -0.5, -0.1, 0.0, 0.1, 0.5, 0.9, 1.0];

#[test]
fn every_priority_between_strict_and_none_is_stable_and_the_compromise_monotone() {
    let mut report = String::new();
    for (si, q0) in starts().iter().enumerate() {
        for pair in [Pair::Compatible, Pair::Conflicting] {
            // One direction: the path from b > a to a > b.
            let mut path = Vec::new();
            for s in LEVELS {
                let o = simulate(&program_text(pair, &one_direction(s), q0), q0, 6.0);
                report += &format!("start {si} {pair:?} s {s:+.1}: {o:?}\n");
                path.push((s, o));
            }
            // Both directions at once.
            let mut both = Vec::new();
            for (x, y) in [(0.5, 0.5), (0.9, 0.1), (0.1, 0.9), (0.99, 0.99)] {
                let lines = format!("priority a ~ b : {x}\npriority b ~ a : {y}");
                let o = simulate(&program_text(pair, &lines, q0), q0, 6.0);
                report += &format!("start {si} {pair:?} both {x}/{y}: {o:?}\n");
                both.push(o);
            }
            for o in path.iter().map(|(_, o)| o).chain(&both) {
                assert!(o.flips <= 3, "chattering: {o:?}\n{report}");
                assert!(o.late_speed < 2e-3, "not settled: {o:?}\n{report}");
                assert!(
                    o.peak_excess <= 1e-9,
                    "velocity limit exceeded: {o:?}\n{report}"
                );
                match pair {
                    Pair::Compatible => assert!(
                        o.final_a < 1e-4 && o.final_b < 1e-4,
                        "compatible pair must converge: {o:?}\n{report}"
                    ),
                    Pair::Conflicting => assert!(
                        o.final_a < 0.35 && o.final_b < 0.35,
                        "compromise out of bounds: {o:?}\n{report}"
                    ),
                }
            }
            if pair == Pair::Conflicting {
                // Monotone along the path: a's error falls as a rises, b's grows.
                for w in path.windows(2) {
                    let ((s0, o0), (s1, o1)) = (&w[0], &w[1]);
                    assert!(
                        o1.final_a <= o0.final_a + 1e-4 && o1.final_b >= o0.final_b - 1e-4,
                        "not monotone between s = {s0} and {s1}: {o0:?} {o1:?}\n{report}"
                    );
                }
                // The strict ends are different compromises (a truly wins at one end).
                let (first, last) = (&path[0].1, &path[path.len() - 1].1);
                assert!(last.final_a + 0.05 < first.final_a, "{report}");
            }
        }
    }
    eprintln!("{report}");
}

/// Conflicting pair settled under `a > b` for 2 s; then A goes to `b > a`, blended linearly
/// over 0.5 s or at once. Returns the largest tick-to-tick change of one joint's command after
/// the change starts.
fn swap(blend_seconds: f64) -> f64 {
    let q0 = tiago::HOME.to_vec();
    let src = program_text(Pair::Conflicting, "priority a > b", &q0);
    let mut c = controller(&src, &q0);
    let names = tiago::JOINTS.map(String::from).to_vec();
    let mut robot = KinematicRobot::new(names, &q0, DT).unwrap();
    let order: Vec<String> = c.tasks().iter().map(|t| t.name.clone()).collect();
    let ia = order.iter().position(|n| n == "a").unwrap();
    let ib = order.iter().position(|n| n == "b").unwrap();
    let start = c.priority().clone();
    let mut prev: Vec<f64> = vec![0.0; q0.len()];
    let mut worst = 0.0_f64;
    let change_at = (2.0 / DT) as usize;
    for k in 0..(4.0 / DT) as usize {
        if k >= change_at {
            let t = (k - change_at) as f64 * DT;
            let s = if blend_seconds > 0.0 {
                (t / blend_seconds).min(1.0)
            } else {
                1.0
            };
            let mut a = start.clone();
            a[(ib, ia)] = 1.0 - s; // a above b fades out …
            a[(ia, ib)] = s; // … as b above a fades in.
            c.set_priority(a).unwrap();
        }
        let out = c.tick(robot.state()).unwrap();
        if k > change_at {
            for (v, p) in out.qd.iter().zip(&prev) {
                worst = worst.max((v - p).abs());
            }
        }
        prev.copy_from_slice(&out.qd);
        let q = out.q.clone();
        robot.command_positions(&q).unwrap();
        robot.step().unwrap();
    }
    worst
}

#[test]
fn a_blended_priority_swap_is_continuous_and_an_instant_one_is_not() {
    let blended = swap(0.5);
    let instant = swap(0.0);
    eprintln!("largest per-tick command change: blended {blended:.4}, instant {instant:.4}");
    assert!(
        blended < BLEND_STEP_BOUND,
        "blended swap jumps by {blended}"
    );
    assert!(instant > BLEND_STEP_BOUND, "instant swap only {instant}");
}

/// RMS over the run of the position error of `task` (its first three axes).
fn position_rms(src: &str, task: &str, seconds: f64) -> f64 {
    let q0 = tiago::HOME.to_vec();
    let mut c = controller(src, &q0);
    let names = tiago::JOINTS.map(String::from).to_vec();
    let mut robot = KinematicRobot::new(names, &q0, DT).unwrap();
    let ticks = (seconds / DT) as usize;
    let mut sum = 0.0;
    for _ in 0..ticks {
        let out = c.tick(robot.state()).unwrap();
        let d = out.tasks.iter().find(|t| t.name == task).unwrap();
        sum += d.error[..3].iter().map(|e| e * e).sum::<f64>();
        let q = out.q.clone();
        robot.command_positions(&q).unwrap();
        robot.step().unwrap();
    }
    (sum / ticks as f64).sqrt()
}

const ROCK: &str = "fn(t) [0, 0, 0.4 * sin(2 * pi * t / 4)] rad";

/// A feasible secondary task under a strict primary tracks like the same motion written as one
/// task: the orientation rocks ±0.4 rad about world z (period 4 s) strictly over holding the
/// position (6 of 8 DoF, both feasible). The thesis's composition lags by centimetres here.
#[test]
fn a_feasible_secondary_task_tracks_like_one_task() {
    let split = |objective: &str| {
        format!(
            "use std::tiago\nuse std::tasks\n\n\
             task rock: cartesian.orientation {{\n    axes    world.rxryrz\n    source  {ROCK}\n    gains   D 80, K 300\n}}\n\n\
             task stay: hold_position\n\ntask rest: posture_damping\n\n\
             priority rock > stay > rest\n\nrun {{\n    rate      500 Hz\n    objective {objective}\n}}\n"
        )
    };
    let pose = format!(
        "use std::tiago\nuse std::tasks\n\n\
         task both: cartesian.pose {{\n    axes    world.xyz, world.rxryrz\n    source  position: init, orientation: {ROCK}\n    gains   D 80, K 300\n}}\n\n\
         task rest: posture_damping\n\npriority both > rest\n\nrun {{\n    rate      500 Hz\n}}\n"
    );
    let one = position_rms(&pose, "both", 8.0);
    let coupled = position_rms(&split("coupled"), "stay", 8.0);
    let thesis = position_rms(&split("thesis"), "stay", 8.0);
    eprintln!(
        "position RMS: one pose task {one:.2e} m, coupled {coupled:.2e} m, thesis {thesis:.2e} m"
    );
    assert!(
        coupled <= 10.0 * one.max(1e-7) && coupled <= 8e-5,
        "coupled secondary {coupled} vs one task {one}"
    );
    assert!(
        thesis > 100.0 * coupled,
        "the thesis's lag is the reference point: {thesis}"
    );
}

/// Position and orientation of `ee` at one level follow the pose task's trajectory.
#[test]
fn position_and_orientation_at_one_level_are_the_pose_task() {
    let text = |tasks: &str, priority: &str| {
        format!(
            "use std::tiago\nuse std::tasks\n\n{tasks}\n\ntask rest: posture_damping\n\n{priority}\n\nrun {{\n    rate      500 Hz\n}}\n"
        )
    };
    let split = text(
        "task reach: cartesian.position {\n    axes    world.xyz\n    source  [0.5, 0.1, 0.8] m\n    gains   D 80, K 300\n}\n\
         task align: cartesian.orientation {\n    axes    world.rxryrz\n    source  init\n    gains   D 80, K 300\n}",
        "priority matrix {\n    reach: [0, 0, 0]\n    align: [0, 0, 0]\n    rest:  [1, 1, 0]\n}",
    );
    let pose = text(
        "task grip: cartesian.pose {\n    axes    world.xyz, world.rxryrz\n    source  position: [0.5, 0.1, 0.8] m, orientation: init\n    gains   D 80, K 300\n}",
        "priority grip > rest",
    );
    let q0 = tiago::HOME.to_vec();
    let (mut a, mut b) = (controller(&split, &q0), controller(&pose, &q0));
    let names = tiago::JOINTS.map(String::from).to_vec();
    let mut ra = KinematicRobot::new(names.clone(), &q0, DT).unwrap();
    let mut rb = KinematicRobot::new(names, &q0, DT).unwrap();
    let mut worst = 0.0_f64;
    for _ in 0..(5.0 / DT) as usize {
        let qa = a.tick(ra.state()).unwrap().q.clone();
        let qb = b.tick(rb.state()).unwrap().q.clone();
        for (x, y) in qa.iter().zip(&qb) {
            worst = worst.max((x - y).abs());
        }
        ra.command_positions(&qa).unwrap();
        ra.step().unwrap();
        rb.command_positions(&qb).unwrap();
        rb.step().unwrap();
    }
    let err = error_of(&a, "reach");
    eprintln!(
        "largest joint difference from the pose task over 5 s: {worst:.2e}; final error {err:.2e} m"
    );
    assert!(worst < 1e-6, "{worst}");
    assert!(err < 1e-6);
}

/// A target 2 m beyond the arm's reach: the arm stretches toward it and stops, without
/// chattering at its velocity limits (the thesis's composition chatters here).
#[test]
fn an_unreachable_target_is_approached_without_chattering() {
    let src = "use std::tiago\nuse std::tasks\n\n\
               task reach: cartesian.position {\n    axes    world.xyz\n    source  [2.5, 0.1, 0.8] m\n    gains   D 80, K 300\n}\n\n\
               task rest: posture_damping\n\npriority reach > rest\n\nrun {\n    rate      500 Hz\n}\n";
    let o = simulate_one(src, 5.0);
    let thesis = simulate_one(
        &src.replace("rate      500 Hz", "rate      500 Hz\n    objective thesis"),
        5.0,
    );
    eprintln!("unreachable: coupled {o:?}, thesis {thesis:?}");
    // A few reversals while the arm swings out are motion; chatter flips most ticks.
    assert!(o.flips <= 10, "{o:?}");
    assert!(
        thesis.flips > 250,
        "the thesis's composition chatters here: {thesis:?}"
    );
    assert!(o.late_speed < 0.05, "{o:?}");
    assert!(o.peak_excess <= 1e-9, "{o:?}");
}

fn simulate_one(src: &str, seconds: f64) -> Outcome {
    // `simulate` reads errors of tasks `a` and `b`; give the one task both names' roles.
    let src = src
        .replace("task reach:", "task a:")
        .replace("priority reach", "priority a");
    let src = src
        .replace("task rest: posture_damping", "task b: posture_damping")
        .replace("> rest", "> b");
    simulate(&src, &tiago::HOME, seconds)
}

/// Random priority matrices over four tasks (two of them conflicting), every entry strict, none
/// or soft, from random start postures: no QP fallback, no chattering, limits held, settled.
#[test]
fn random_priority_matrices_are_stable() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let tasks = "task a: cartesian.position {\n    axes    world.xyz\n    source  [0.55, 0.0, 0.85] m\n    gains   D 80, K 300\n}\n\
                 task o: cartesian.orientation {\n    axes    world.rxryrz\n    source  init\n    gains   D 80, K 300\n}\n\
                 task b: cartesian.position {\n    frame   wrist_ft\n    axes    world.xyz\n    source  [0.5, 0.2, 0.6] m\n    gains   D 80, K 300\n}\n\
                 task rest: posture_damping\n";
    let mut report = String::new();
    for case in 0..40 {
        let mut row = |i: usize| -> String {
            let v: Vec<String> = (0..4)
                .map(|j| {
                    if i == j || j == 3 {
                        "0".into()
                    } else if i == 3 {
                        "1".into()
                    } else {
                        let x: f64 = rng.random_range(0.0..1.0);
                        let v = if x < 0.25 {
                            0.0
                        } else if x > 0.75 {
                            1.0
                        } else {
                            x
                        };
                        format!("{v:.3}")
                    }
                })
                .collect();
            format!("[{}]", v.join(", "))
        };
        let rows: Vec<String> = ["a", "o", "b", "rest"]
            .iter()
            .enumerate()
            .map(|(i, n)| format!("    {n}: {}", row(i)))
            .collect();
        let matrix = format!("priority matrix {{\n{}\n}}", rows.join("\n"));
        let limits = taskc_runtime::RobotModel::from_urdf_str(tiago::URDF)
            .unwrap()
            .chain(tiago::BASE_LINK, tiago::EE_LINK)
            .unwrap()
            .limits();
        let mut q0 = tiago::HOME.to_vec();
        for (q, l) in q0.iter_mut().zip(&limits).skip(1) {
            *q = (*q + rng.random_range(-0.2..0.2)).clamp(l.lower + 0.05, l.upper - 0.05);
        }
        let start: Vec<String> = q0.iter().map(|q| format!("{q:.4}")).collect();
        let src = format!(
            "use std::tiago\nuse std::tasks\n\n{tasks}\n{matrix}\n\nrun {{\n    rate      500 Hz\n    start     [{}]\n}}\n",
            start.join(", ")
        );
        let (p, diags) = taskc_lang::compile(0, &src);
        if diags.iter().any(|d| d.is_error()) {
            // A strict cycle drawn by chance is the checker's to refuse; not this test's case.
            assert!(
                diags.iter().any(|d| d.code == "task::ir::priority_cycle"),
                "{}",
                taskc_lang::render(&diags, "random.task", &src)
            );
            continue;
        }
        drop(p);
        let q0: Vec<f64> = start.iter().map(|s| s.parse().unwrap()).collect();
        let o = simulate_named(&src, &q0, 4.0, "a", "b");
        report += &format!("case {case}: {o:?}\n");
        assert!(o.flips <= 10, "case {case} chatters: {o:?}\n{src}");
        assert!(o.peak_excess <= 1e-9, "case {case}: {o:?}");
        assert!(o.late_speed < 0.05, "case {case} not settled: {o:?}\n{src}");
    }
    eprintln!("{report}");
}
