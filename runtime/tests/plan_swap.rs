//! A plan swapped in between two ticks keeps the run's state ([`Runner::swap_plan`]): the same
//! plan swapped in changes nothing, bit for bit; a changed plan moves on from where the robot
//! is; a priority-only change keeps every task object.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use taskc_lang::ir::Program;
use taskc_runtime::dmp::library::{self, Primitive};
use taskc_runtime::runner::Runner;
use taskc_runtime::synth::{Inputs, SceneObject, synthesize};
use taskc_runtime::{KinematicRobot, RobotModel};
use taskc_stdlib::tiago;

/// Table 3.2's reach under DMP-MPC (warm plans, the phase clock) above a pose task toward a
/// constant target, then the joint damping. The DMP is the scripted grasp, which starts at home
/// as these runners do.
fn spec(target: &str, priority: &str) -> String {
    format!(
        r#"
use std::tiago
dmp grasp from "demos/grasp_scripted.dmp.json"
task reach: cartesian.position {{
    axes    world.xyz
    source  dmp_mpc(grasp.position, horizon: 10, step: 50 ms)
    gains   M 1, D 80, K 300
    bound   position [-0.15, -3.0, -1.5] m .. [3.0, 3.0, 3.0] m
    bound   velocity -0.5 m/s .. 0.5 m/s
}}
task align: cartesian.orientation {{ axes world.rxryrz  source {target}  gains D 80, K 300 }}
task rest: joint.position {{ axes joints.all  source zero  gains D 80  limits joints }}
priority {priority}
run {{ rate 500 Hz, duration 10 s, phase linear(tau: 4 s) }}
"#
    )
}

const STRICT: &str = "reach > align > rest";

fn program(src: &str) -> Program {
    let (p, diags) = taskc_lang::compile(0, src);
    assert!(
        !diags.iter().any(|d| d.is_error()),
        "{}",
        taskc_lang::render(&diags, "swap.task", src)
    );
    p.unwrap()
}

fn dmps(program: &Program) -> Vec<Primitive> {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    program
        .dmps
        .iter()
        .map(|d| {
            library::load_taught(&examples.join(&d.path))
                .unwrap()
                .1
                .into_primitive()
        })
        .collect()
}

fn runner(src: &str) -> Runner<KinematicRobot> {
    runner_among(src, &[])
}

/// [`runner`] in a scene of `objects`.
fn runner_among(src: &str, objects: &[SceneObject]) -> Runner<KinematicRobot> {
    let program = program(src);
    let dmps = dmps(&program);
    let s = synthesize(
        &program,
        &Inputs {
            urdf: tiago::URDF,
            dmps: &dmps,
            objects,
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

/// Swaps `src` into `r` (synthesized at `q0`, which the swap must not take as the state).
fn swap(r: &mut Runner<KinematicRobot>, src: &str, q0: &[f64]) -> Vec<Option<usize>> {
    let program = program(src);
    let dmps = dmps(&program);
    let inputs = Inputs {
        urdf: tiago::URDF,
        dmps: &dmps,
        objects: &[],
        q0,
    };
    let next = r.synthesize_plan(&program, &inputs).unwrap();
    r.swap_plan(next).unwrap()
}

fn q_after(r: &mut Runner<KinematicRobot>, ticks: usize) -> Vec<Vec<f64>> {
    (0..ticks).map(|_| r.step().unwrap().q_virtual).collect()
}

#[test]
fn swapping_in_the_same_plan_changes_nothing() {
    let src = spec("init", STRICT);
    let mut plain = runner(&src);
    let mut swapped = runner(&src);
    let before = (q_after(&mut plain, 300), q_after(&mut swapped, 300));
    assert_eq!(before.0, before.1);
    let ids: Vec<u64> = swapped
        .controller()
        .tasks()
        .iter()
        .map(|t| t.id())
        .collect();
    let reuse = swap(&mut swapped, &src, &tiago::HOME);
    assert_eq!(reuse, [Some(0), Some(1), Some(2)]);
    let kept: Vec<u64> = swapped
        .controller()
        .tasks()
        .iter()
        .map(|t| t.id())
        .collect();
    assert_eq!(ids, kept, "every task object kept");
    let records = |r: &mut Runner<KinematicRobot>| -> Vec<_> {
        (0..500)
            .map(|_| {
                let t = r.step().unwrap();
                (t.q_virtual, t.qp)
            })
            .collect()
    };
    let (a, b) = (records(&mut plain), records(&mut swapped));
    // Bit for bit, and the QP solved the same way (the active-set iterations show a lost warm
    // start): the state (q, q̇, time, frame origins, phase, warm active set, MPC plans) is all
    // carried over.
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(x, y, "tick {k} after the swap");
    }
    assert!(
        a[0].0
            .iter()
            .zip(&a[499].0)
            .any(|(x, y)| (x - y).abs() > 1e-3),
        "the robot moves over the compared ticks"
    );
}

#[test]
fn a_changed_plan_moves_on_from_where_the_robot_is() {
    let mut r = runner(&spec("init", STRICT));
    let history = q_after(&mut r, 400);
    let last = history.last().unwrap().clone();
    let widest = history
        .windows(2)
        .flat_map(|w| w[0].iter().zip(&w[1]).map(|(a, b)| (a - b).abs()))
        .fold(0.0_f64, f64::max);
    let time = r.controller().output().time;
    let ids: Vec<u64> = r.controller().tasks().iter().map(|t| t.id()).collect();
    // A new orientation target, synthesized at home: the swap must keep q, not take q0.
    let reuse = swap(&mut r, &spec("[0, 0.3, 0] rad", STRICT), &tiago::HOME);
    assert_eq!(reuse, [Some(0), None, Some(2)], "only `align` changed");
    let new_ids: Vec<u64> = r.controller().tasks().iter().map(|t| t.id()).collect();
    assert_eq!((new_ids[0], new_ids[2]), (ids[0], ids[2]));
    assert_ne!(new_ids[1], ids[1], "the changed task is a new object");
    let first = r.step().unwrap();
    assert!(
        (first.time - time).abs() < 1e-12,
        "time goes on: {} vs {time}",
        first.time
    );
    let jump = last
        .iter()
        .zip(&first.q_virtual)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0_f64, f64::max);
    // One tick's motion: at most the fastest joint's velocity limit for Δt.
    let one_tick = RobotModel::from_urdf_str(tiago::URDF)
        .unwrap()
        .chain(tiago::BASE_LINK, tiago::EE_LINK)
        .unwrap()
        .limits()
        .iter()
        .map(|l| l.velocity * 0.002)
        .fold(0.0_f64, f64::max);
    assert!(
        jump <= one_tick + 1e-12,
        "q jumped by {jump} at the swap (one tick: {one_tick}, widest before: {widest})"
    );
    let from_home = last
        .iter()
        .zip(&tiago::HOME)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0_f64, f64::max);
    assert!(
        from_home > 10.0 * one_tick,
        "the robot left home: {from_home}"
    );
    // And the new target is tracked from there.
    q_after(&mut r, 1500);
    let err = r.controller().output().tasks[1].error_norm();
    assert!(err < 0.05, "orientation error {err} after the swap");
}

#[test]
fn a_priority_only_change_keeps_every_task_object() {
    let mut r = runner(&spec("init", STRICT));
    q_after(&mut r, 100);
    let ids: Vec<u64> = r.controller().tasks().iter().map(|t| t.id()).collect();
    let q = r.controller().output().q.clone();
    let reuse = swap(
        &mut r,
        &spec("init", "reach > rest\npriority align > rest"),
        &q,
    );
    assert_eq!(reuse, [Some(0), Some(1), Some(2)]);
    let kept: Vec<u64> = r.controller().tasks().iter().map(|t| t.id()).collect();
    assert_eq!(ids, kept);
    let p = r.controller().priority();
    assert_eq!(
        p[(0, 1)],
        0.0,
        "the new matrix: reach no longer above align"
    );
    assert!(r.step().is_ok());
}

/// The phase of `r`'s clock.
fn phase(r: &Runner<KinematicRobot>) -> f64 {
    taskc_runtime::reference::lock(r.clock().unwrap()).phase.x
}

/// Swaps in `src` built from `dmps` instead of the files it names.
fn swap_with(r: &mut Runner<KinematicRobot>, src: &str, dmps: &[Primitive]) -> Vec<Option<usize>> {
    let program = program(src);
    let inputs = Inputs {
        urdf: tiago::URDF,
        dmps,
        objects: &[],
        q0: &tiago::HOME,
    };
    let next = r.synthesize_plan(&program, &inputs).unwrap();
    r.swap_plan(next).unwrap()
}

#[test]
fn a_new_phase_law_takes_over_the_running_clock_at_its_phase() {
    let src = spec("init", STRICT);
    let mut r = runner(&src);
    q_after(&mut r, 500); // 1 s of τ = 4 s
    let x1 = phase(&r);
    assert!((x1 - 0.25).abs() < 2e-3, "x = {x1}");
    let back = src.replace("phase linear(tau: 4 s)", "phase reverse(tau: 8 s)");
    assert_ne!(back, src);
    let reuse = swap(&mut r, &back, &tiago::HOME);
    assert_eq!(
        reuse,
        [Some(0), Some(1), Some(2)],
        "the tasks are unchanged"
    );
    q_after(&mut r, 250); // 0.5 s of τ = 8 s, backward
    let x2 = phase(&r);
    assert!((x2 - (x1 - 0.0625)).abs() < 2e-3, "x = {x2}, was {x1}");
    // And swapping the same settings in again changes nothing.
    swap(&mut r, &back, &tiago::HOME);
    q_after(&mut r, 100);
    let x3 = phase(&r);
    assert!((x3 - (x2 - 0.025)).abs() < 2e-3, "x = {x3}, was {x2}");
}

#[test]
fn a_dmp_taught_again_behind_the_same_text_is_a_new_task() {
    let src = spec("init", STRICT);
    let mut r = runner(&src);
    q_after(&mut r, 100);
    let mut taught = dmps(&program(&src));
    assert_eq!(
        swap_with(&mut r, &src, &taught),
        [Some(0), Some(1), Some(2)]
    );
    let moved = match &mut taught[0] {
        Primitive::Position(d) | Primitive::Pose { position: d, .. } => {
            let goal: Vec<f64> = d.goal().iter().map(|g| g + 0.05).collect();
            d.set_goal(&goal)
        }
        Primitive::Quaternion(_) => false,
    };
    assert!(moved, "the demo's goal moved");
    let q_before = r.controller().output().q.clone();
    let reuse = swap_with(&mut r, &src, &taught);
    assert_eq!(
        reuse,
        [None, Some(1), Some(2)],
        "only the DMP's task is rebuilt"
    );
    let q_next = r.step().unwrap().q_virtual;
    assert_eq!(q_next, q_before, "the swap keeps q");
}

#[test]
fn the_phase_runs_on_while_the_plan_has_no_dmp() {
    let src = spec("init", STRICT);
    let mut r = runner(&src);
    q_after(&mut r, 250);
    let no_dmp = src.replace(
        "source  dmp_mpc(grasp.position, horizon: 10, step: 50 ms)",
        "source  init",
    );
    assert_ne!(no_dmp, src);
    swap(&mut r, &no_dmp, &tiago::HOME);
    q_after(&mut r, 500);
    let x = phase(&r);
    assert!((x - 0.375).abs() < 2e-3, "x = {x} with no DMP in the plan");
    swap(&mut r, &src, &tiago::HOME);
    q_after(&mut r, 250);
    // 2 s in all at τ = 4 s: the second without any DMP counted too.
    let x = phase(&r);
    assert!((x - 0.5).abs() < 2e-3, "x = {x}");
}

#[test]
fn a_plan_is_built_on_another_thread_while_the_robot_moves() {
    let src = spec("init", STRICT);
    let mut r = runner(&src);
    q_after(&mut r, 50);
    let edited = spec("init", "reach > rest > align");
    let program = program(&edited);
    let dmps = dmps(&program);
    let clock = r.clock().cloned();
    let next = std::thread::scope(|s| {
        // The editor's thread: check and synthesize on the run's clock…
        let build = s.spawn(|| {
            taskc_runtime::synth::synthesize_on(
                &program,
                &Inputs {
                    urdf: tiago::URDF,
                    dmps: &dmps,
                    objects: &[],
                    q0: &tiago::HOME,
                },
                clock,
            )
            .unwrap()
        });
        // …while the control thread keeps ticking.
        q_after(&mut r, 200);
        build.join().unwrap()
    });
    let q_before = r.controller().output().q.clone();
    let reuse = r.swap_plan(next).unwrap();
    assert_eq!(reuse, [Some(0), Some(1), Some(2)], "every task object kept");
    let q_next = r.step().unwrap().q_virtual;
    assert_eq!(q_next, q_before, "the swap keeps q");
}

#[test]
fn the_same_plan_written_elsewhere_in_the_file_keeps_every_task() {
    let src = spec("init", STRICT).replace(
        "step: 50 ms)",
        "step: 50 ms, goal: object(cube_A, offset: [0, 0, 0.1] m))",
    );
    assert!(src.contains("cube_A"));
    let objects = [SceneObject {
        name: "cube_A".into(),
        position: [0.6, 0.0, 0.8],
    }];
    let mut r = runner_among(&src, &objects);
    let dmps = dmps(&program(&src));
    let inputs = Inputs {
        urdf: tiago::URDF,
        dmps: &dmps,
        objects: &objects,
        q0: &tiago::HOME,
    };
    q_after(&mut r, 20);
    // Every span moves: a comment and blank lines above, the tasks indented.
    let moved = format!("// edited\n\n\n{}", src.replace("\ntask ", "\n  task "));
    let next = r.synthesize_plan(&program(&moved), &inputs).unwrap();
    assert_eq!(r.swap_plan(next).unwrap(), [Some(0), Some(1), Some(2)]);
}
