//! MuJoCo stepping alone: the baseline of `taskc run`'s loop on MuJoCo (issue 17: "the 10 s
//! MuJoCo run of Table 3.3 within 10 % of MuJoCo stepping alone").
//!
//! ```text
//! cargo run --release -p taskc-sims --example step_alone -- SPEC [--scene S] [--replay LOG.csv] [--repeat N]
//! ```
//!
//! It loads the spec's robot and scene as `taskc run` does (the bundled TIAGo, the physics step
//! of the spec's rate, the start posture, the 0.5 s settle), then times the same number of
//! control ticks and `mj_step` calls as the run, two ways, alternating `--repeat` times:
//!
//! - `mujoco`: per tick the position command written into `ctrl`, then `mj_step` alone
//!   ([`Simulation::step_mujoco_only`]);
//! - `wrapper`: per tick [`PhysicalRobot::command_positions`] and [`PhysicalRobot::step`] (what
//!   the runner calls: `mj_step`, the stability check, the joint state, the wrist sensor and
//!   the hand's contact force read back).
//!
//! With `--replay`, the commands are the run's own, read from its `taskc run --log` (the
//! command of tick k is the virtual position the log gives at tick k + 1), so MuJoCo steps
//! through the very states of the run (contacts included); the wrapper pass checks that and
//! prints the largest difference from the log's physical joint positions. Without it the
//! robot holds its start posture for the spec's duration. Times are of the loop alone, as
//! `taskc run`'s `wall_time_s` is (loading and settling excluded). `benches/mujoco/run.sh`
//! alternates this with `taskc run` and prints the ratio.

#![allow(clippy::expect_used)]

use std::path::Path;
use std::time::Instant;

use taskc_runtime::PhysicalRobot;
use taskc_sims::{ModelSource, Physics, Scene, SceneParams, Simulation};

/// What to replay: per tick the position command, and the physical positions the log expects
/// after the tick's physics steps.
struct Commands {
    commands: Vec<Vec<f64>>,
    expected: Vec<Option<Vec<f64>>>,
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut spec = None;
    let mut scene = Scene::Grasp;
    let mut replay = None;
    let mut repeat = 5usize;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--scene" => scene = value()?.parse().map_err(|e| format!("--scene: {e}"))?,
            "--replay" => replay = Some(value()?),
            "--repeat" => repeat = value()?.parse().map_err(|e| format!("--repeat: {e}"))?,
            _ if spec.is_none() && !a.starts_with('-') => spec = Some(a.clone()),
            _ => return Err(format!("unexpected argument `{a}`")),
        }
    }
    let spec = spec.ok_or("usage: step_alone SPEC [--scene S] [--replay LOG.csv] [--repeat N]")?;
    let text = std::fs::read_to_string(&spec).map_err(|e| format!("{spec}: {e}"))?;
    let (program, diags) = taskc_lang::compile(0, &text);
    let program = program.ok_or(format!("{spec}: does not compile: {diags:?}"))?;
    let run = &program.run;
    let start = run
        .start
        .clone()
        .unwrap_or_else(|| program.robot.home.clone());
    let physics = Physics::for_rate(run.rate_hz).map_err(|e| e.to_string())?;
    let joints = &program.robot.joints;
    let plan = match &replay {
        Some(log) => read_log(Path::new(log), joints, run.dt_s)?,
        None => {
            let ticks = (run.duration_s.unwrap_or(10.0) / run.dt_s).round() as usize;
            Commands {
                commands: vec![start.clone(); ticks],
                expected: vec![None; ticks],
            }
        }
    };
    let load = || -> Result<Simulation, String> {
        let mut sim = Simulation::load_scene(
            &ModelSource::Bundled,
            scene,
            &SceneParams::default(),
            physics.timestep,
        )
        .map_err(|e| e.to_string())?;
        sim.set_joint_positions(&start);
        taskc_runtime::hold_posture(&mut sim, &start, 0.5).map_err(|e| e.to_string())?;
        Ok(sim)
    };
    let ticks = plan.commands.len();
    println!(
        "{spec} ({} scene): {ticks} ticks of {} mj_step, {} s each{}",
        scene.name(),
        physics.substeps,
        physics.timestep,
        if replay.is_some() {
            ", the run's commands replayed"
        } else {
            ", holding the start posture"
        }
    );
    let (mut alone, mut wrapper) = (Vec::new(), Vec::new());
    for _ in 0..repeat.max(1) {
        let mut sim = load()?;
        let t0 = Instant::now();
        mujoco_pass(&mut sim, &plan, physics.substeps)?;
        alone.push(t0.elapsed().as_secs_f64());

        let mut sim = load()?;
        let t0 = Instant::now();
        let worst = wrapper_pass(&mut sim, &plan, physics.substeps)?;
        wrapper.push(t0.elapsed().as_secs_f64());
        if replay.is_some() {
            println!("  replay: largest |q - logged q_physical| {worst:.2e}");
        }
    }
    for (name, times) in [("mujoco", &alone), ("wrapper", &wrapper)] {
        let mut t = times.clone();
        t.sort_by(f64::total_cmp);
        let all: Vec<String> = times.iter().map(|s| format!("{s:.4}")).collect();
        println!(
            "{name:8} wall s: min {:.4} median {:.4} max {:.4}  [{}]",
            t[0],
            t[t.len() / 2],
            t[t.len() - 1],
            all.join(" ")
        );
    }
    Ok(())
}

/// Per tick the command into `ctrl` and `substeps` bare `mj_step`. Not inlined: callgrind
/// counts its instructions with `--toggle-collect='*mujoco_pass*'`.
#[inline(never)]
fn mujoco_pass(sim: &mut Simulation, plan: &Commands, substeps: usize) -> Result<(), String> {
    for q in &plan.commands {
        sim.command_positions(q).map_err(|e| e.to_string())?;
        for _ in 0..substeps {
            sim.step_mujoco_only();
        }
    }
    Ok(())
}

/// Per tick the command and `substeps` steps of the simulated robot, as the runner calls them;
/// the largest difference from the log's physical joint positions.
#[inline(never)]
fn wrapper_pass(sim: &mut Simulation, plan: &Commands, substeps: usize) -> Result<f64, String> {
    let mut worst: f64 = 0.0;
    for (q, expected) in plan.commands.iter().zip(&plan.expected) {
        sim.command_positions(q).map_err(|e| e.to_string())?;
        for _ in 0..substeps {
            sim.step().map_err(|e| e.to_string())?;
        }
        if let Some(e) = expected {
            let q = &sim.state().q;
            worst = q
                .iter()
                .zip(e)
                .fold(worst, |w, (a, b)| w.max((a - b).abs()));
        }
    }
    Ok(worst)
}

/// The commands of a `taskc run --log`: per row, the next row's `<joint>.q_virtual` (the last
/// row's own, moved on by its `qd_virtual` over one period), and the next row's
/// `<joint>.q_physical`.
fn read_log(path: &Path, joints: &[String], dt: f64) -> Result<Commands, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty log")?.split(',').collect();
    let column = |name: String| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or(format!("{}: no column `{name}`", path.display()))
    };
    let cols = |suffix: &str| -> Result<Vec<usize>, String> {
        joints
            .iter()
            .map(|j| column(format!("{j}.{suffix}")))
            .collect()
    };
    let (qv, qdv, qp) = (cols("q_virtual")?, cols("qd_virtual")?, cols("q_physical")?);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let pick = |row: &[f64], cols: &[usize]| cols.iter().map(|&c| row[c]).collect::<Vec<f64>>();
    let mut commands = Vec::new();
    let mut expected = Vec::new();
    for (k, row) in rows.iter().enumerate() {
        match rows.get(k + 1) {
            Some(next) => {
                commands.push(pick(next, &qv));
                expected.push(Some(pick(next, &qp)));
            }
            None => {
                let q = pick(row, &qv);
                let qd = pick(row, &qdv);
                commands.push(q.iter().zip(&qd).map(|(q, v)| q + v * dt).collect());
                expected.push(None);
            }
        }
    }
    Ok(Commands { commands, expected })
}
