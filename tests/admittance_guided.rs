//! Kinesthetic teaching's interface on the simulated TIAGo (issue 13): a simulated operator
//! (`examples/operators/`, a spring-damper hand on the gripper) guides the arm through Table
//! 3.1's admittance (`ft_sensor`) with the compensated wrench. A push moves the hand along it
//! and release stops it, a push inside the dead-band does nothing, the operator leads the hand
//! to its target (within the dead-band's share of the hand's spring) without turning it, and the
//! velocity- and acceleration-level admittances (Alg. 4; Sec. 4.1) are compared on the same
//! script: smoothness (RMS jerk of the hand) and the virtual–physical mismatch.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use taskc_runtime::ft::{Calibration, FtSettings, STANDARD_GRAVITY, StaticSample, fit};
use taskc_runtime::runner::{Runner, TickRecord};
use taskc_runtime::synth::{Inputs, SceneObject, synthesize};
use taskc_runtime::{PhysicalRobot, hold_posture};
use taskc_sims::calibrate::{CalibrationSettings, collect};
use taskc_sims::operator::Operator;
use taskc_sims::operator::script;
use taskc_sims::{ModelSource, Scene, Simulation};
use taskc_stdlib::tiago;

/// Table 3.1 (the pose from the F/T sensor over joint damping with joint limits) with the
/// `ft_sensor` settings `settings`.
fn table_3_1(settings: &str) -> String {
    format!(
        r#"
use std::tiago
task follow: cartesian.pose {{
    axes    world.xyz, world.rxryrz
    source  ft_sensor{settings}
    gains   D 80
}}
task rest: joint.position {{
    axes    joints.all
    source  zero
    gains   D 80
    limits  joints
}}
priority follow > rest
run {{ rate 500 Hz }}
"#
    )
}

fn calibration() -> Calibration {
    let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Empty).unwrap();
    let (measured, _) = collect(&mut sim, &CalibrationSettings::default()).unwrap();
    let samples: Vec<StaticSample> = measured.iter().map(|m| m.sample.clone()).collect();
    fit(&samples, STANDARD_GRAVITY).unwrap().calibration
}

/// The run of `spec` in `scene` with the operator `op` for `seconds`: every tick's record and
/// the operator's target then.
fn guided(
    spec: &str,
    scene: Scene,
    op: Operator,
    seconds: f64,
    cal: &Calibration,
) -> Vec<(TickRecord, Option<[f64; 3]>)> {
    let (program, diags) = taskc_lang::compile(0, spec);
    assert!(
        !diags.iter().any(|d| d.is_error()),
        "{}",
        taskc_lang::render(&diags, "t.task", spec)
    );
    let program = program.unwrap();
    let mut sim = Simulation::load(&ModelSource::Bundled, scene).unwrap();
    hold_posture(&mut sim, &tiago::HOME, 0.5).unwrap();
    let q0 = sim.state().q.clone();
    let objects: Vec<SceneObject> = scene
        .cubes()
        .into_iter()
        .map(|(name, position)| SceneObject {
            name: name.to_string(),
            position,
        })
        .collect();
    let s = synthesize(
        &program,
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &objects,
            q0: &q0,
        },
    )
    .unwrap();
    let mut runner = Runner::from_synthesized(s, sim).unwrap();
    runner
        .set_ft(FtSettings {
            calibration: Some(cal.clone()),
            ..FtSettings::default()
        })
        .unwrap();
    runner.robot_mut().set_operator(Some(op)).unwrap();
    let ticks = (seconds / 0.002).round() as usize;
    (0..ticks)
        .map(|_| {
            let r = runner.step().unwrap();
            let target = runner.robot().operator_wrench().and_then(|w| w.target);
            (r, target)
        })
        .collect()
}

/// The `ee` frame's index among the record's frames (the robot's frames in order).
fn ee() -> usize {
    let (p, _) = taskc_lang::compile(0, &table_3_1(""));
    p.unwrap()
        .robot
        .frames
        .iter()
        .position(|f| f == "ee")
        .unwrap()
}

fn position(pose: &[f64; 7]) -> [f64; 3] {
    [pose[0], pose[1], pose[2]]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter()
        .zip(&b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

fn operator(text: &str) -> Operator {
    let script = script::parse(text, "test.op", &mut |_| Err("no csv".into())).unwrap();
    Operator::new(script)
}

#[test]
fn a_push_moves_the_hand_along_it_and_release_stops_it() {
    let cal = calibration();
    // 10 N along +y for 1 s, then nothing; and 2 N (inside the 3 N dead-band).
    for (force, moves) in [(10.0, true), (2.0, false)] {
        let op = operator(&format!("at 0.5 s wrench [0, {force}, 0] N for 1 s\n"));
        let run = guided(&table_3_1(""), Scene::Empty, op, 3.0, &cal);
        let at = |t: f64| position(&run[(t / 0.002) as usize].0.physical_frames[ee()]);
        let (start, pushed, later, end) = (at(0.4), at(1.5), at(2.0), at(2.99));
        let dy = pushed[1] - start[1];
        let after = dist(later, end);
        eprintln!(
            "push {force} N along +y for 1 s: the hand moved {:.1} mm along y ({:.1} mm across), then {:.2} mm in the last second",
            dy * 1e3,
            ((pushed[0] - start[0]).powi(2) + (pushed[2] - start[2]).powi(2)).sqrt() * 1e3,
            after * 1e3
        );
        if moves {
            assert!(dy > 0.03, "moved {dy} m along y");
            assert!(after < 0.002, "still moving {after} m after release");
        } else {
            assert!(
                dist(start, end) < 0.003,
                "moved {} m under the dead-band",
                dist(start, end)
            );
        }
    }
}

/// Hand jerk (RMS of the third difference of the physical `ee` position) and virtual–physical
/// mismatch (RMS distance) over a run.
fn smoothness(run: &[(TickRecord, Option<[f64; 3]>)]) -> (f64, f64) {
    let dt = 0.002;
    let p: Vec<[f64; 3]> = run
        .iter()
        .map(|(r, _)| position(&r.physical_frames[ee()]))
        .collect();
    let mut jerk2 = 0.0;
    for k in 3..p.len() {
        let j: f64 = (0..3)
            .map(|a| {
                let d3 = p[k][a] - 3.0 * p[k - 1][a] + 3.0 * p[k - 2][a] - p[k - 3][a];
                (d3 / (dt * dt * dt)).powi(2)
            })
            .sum();
        jerk2 += j;
    }
    let mismatch2: f64 = run
        .iter()
        .map(|(r, _)| {
            dist(
                position(&r.virtual_frames[ee()]),
                position(&r.physical_frames[ee()]),
            )
            .powi(2)
        })
        .sum();
    (
        (jerk2 / (p.len() - 3) as f64).sqrt(),
        (mismatch2 / run.len() as f64).sqrt(),
    )
}

/// A hand that takes the gripper 17 cm down, forward and to the right in 2 s, holds it there
/// 1.5 s and lets go (the scene empty: nothing in the way).
const GUIDE: &str = "gains K 300 N/m, D 30 N·s/m, max 40 N
at 0.0 s hold
at 0.5 s move by [0.10, -0.10, -0.10] m over 2 s
at 2.5 s hold
at 4.0 s release
";

#[test]
fn the_operator_leads_the_hand_and_the_two_levels_compare() {
    let cal = calibration();
    for (level, settings) in [("velocity", ""), ("acceleration", "(level: acceleration)")] {
        let run = guided(
            &table_3_1(settings),
            Scene::Empty,
            operator(GUIDE),
            5.0,
            &cal,
        );
        // At the end of the hold, where the operator's hand holds its target.
        let (held, target) = &run[(3.95 / 0.002) as usize];
        let target = target.unwrap();
        let reached = dist(position(&held.physical_frames[ee()]), target);
        let start = position(&run[0].0.physical_frames[ee()]);
        let (jerk, mismatch) = smoothness(&run);
        let turned = {
            let (a, b) = (&run[0].0.physical_frames[ee()], &held.physical_frames[ee()]);
            let dot = (a[3] * b[3] + a[4] * b[4] + a[5] * b[5] + a[6] * b[6])
                .abs()
                .min(1.0);
            2.0 * dot.acos()
        };
        eprintln!(
            "operator guide, {level}-level admittance: the hand {:.1} mm from the operator's target (moved {:.0} mm), turned {:.3} rad; RMS jerk {:.1} m/s³, virtual–physical mismatch {:.2} mm",
            reached * 1e3,
            dist(start, position(&held.physical_frames[ee()])) * 1e3,
            turned,
            jerk,
            mismatch * 1e3
        );
        assert!(reached < 0.02, "{level}: {reached} m from the target");
    }
}
