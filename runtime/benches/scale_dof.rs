#![allow(clippy::expect_used)]
//! What a tick costs per task and per DoF (issue 17, item 4): a generated mix of Cartesian and
//! joint tasks, 10, 100 and 1000 of them, on the bundled TIAGo (8 DoF) and on a generated
//! 30-DoF serial chain (plus 20 tasks on it, the "30 DoF with 20 tasks"), driven as a
//! kinematic robot through `Runner::step_into` on one record, as `Runner::run` (so `taskc run
//! --model kinematic`) runs it.
//!
//! The mix: every third task a Cartesian position task (`source init`, the frames taken in
//! turn: TIAGo's `ee` and `wrist_ft`; the chain's `tip` at link 30, as every frame of a robot
//! here hangs at the end of its one chain), the others
//! one-joint position tasks (joint `i mod n`, 0.1 rad), in one strict chain in declaration
//! order, the default objective (`coupled`). The chain: revolute joints about z, y, x in turn,
//! 5 cm apart, limits ±3 rad and 2 rad/s, at 0.3 rad each.
//!
//! criterion times one tick per case (`tick/ROBOT/N`); a plain pass then prints the per-tick
//! median of 200 ticks per case and the growth per task (from 100 to 1000 tasks) and per DoF
//! (30 against 8 DoF at equal task counts), for `runtime/README.md`.
//!
//! `cargo bench -p taskc-runtime --bench scale_dof`
//!
//! For profiles and before/after checks, the plain pass reads two variables: `SCALE_DOF_CASE`
//! (e.g. `chain30/20`) runs only that case, `SCALE_DOF_DUMP=FILE` writes every case's q̇ after
//! its ticks (one line per case, `{:e}` per joint) to compare builds. With `--bench none`
//! criterion runs nothing, so
//! `valgrind --tool=callgrind --toggle-collect='*Runner*step_into*' BENCH --bench none` counts
//! the case's ticks alone: the plain pass's 200 and the 20 warm-up ticks of each of its two
//! `runner` calls, 240.

use std::fmt::Write as _;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use taskc_runtime::KinematicRobot;
use taskc_runtime::runner::{Runner, TickRecord};
use taskc_runtime::synth::{Inputs, synthesize};
use taskc_stdlib::tiago;

const CHAIN_DOF: usize = 30;
const CHAIN_HOME: f64 = 0.3;

/// A robot to scale on: its `robot` block (or `use`), URDF, joints, frames and home.
struct Robot {
    name: &'static str,
    header: String,
    urdf: String,
    joints: Vec<String>,
    frames: Vec<String>,
    home: Vec<f64>,
}

fn tiago_robot() -> Robot {
    Robot {
        name: "tiago8",
        header: "use std::tiago\n".into(),
        urdf: tiago::URDF.into(),
        joints: tiago::JOINTS.map(String::from).to_vec(),
        frames: vec!["ee".into(), "wrist_ft".into()],
        home: tiago::HOME.to_vec(),
    }
}

/// The generated chain: `base_link` → `link1` … `link30` by `j1` … `j30`.
fn chain_robot() -> Robot {
    let mut urdf = String::from("<?xml version=\"1.0\"?>\n<robot name=\"chain30\">\n");
    urdf += "  <link name=\"base_link\"/>\n";
    for k in 1..=CHAIN_DOF {
        let parent = if k == 1 {
            "base_link".to_string()
        } else {
            format!("link{}", k - 1)
        };
        let axis = ["0 0 1", "0 1 0", "1 0 0"][(k - 1) % 3];
        let _ = write!(
            urdf,
            "  <link name=\"link{k}\"/>\n  <joint name=\"j{k}\" type=\"revolute\">\n    \
             <parent link=\"{parent}\"/>\n    <child link=\"link{k}\"/>\n    \
             <origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/>\n    <axis xyz=\"{axis}\"/>\n    \
             <limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"2\"/>\n  </joint>\n"
        );
    }
    urdf += "</robot>\n";
    let joints: Vec<String> = (1..=CHAIN_DOF).map(|k| format!("j{k}")).collect();
    // The runtime's robots are one serial chain with every frame at its end.
    let frames = vec!["tip".to_string()];
    let home = vec![CHAIN_HOME; CHAIN_DOF];
    let mut header = format!(
        "robot chain30 {{\n    model \"chain30.urdf\"\n    base base_link\n    joints [{}]\n",
        joints.join(", ")
    );
    let _ = writeln!(header, "    frame tip: link{CHAIN_DOF}");
    let _ = writeln!(
        header,
        "    home [{}]\n}}",
        home.iter()
            .map(f64::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    );
    Robot {
        name: "chain30",
        header,
        urdf,
        joints,
        frames,
        home,
    }
}

/// The spec of `n` tasks on `robot`, compiled.
fn program(robot: &Robot, n: usize) -> taskc_lang::ir::Program {
    let mut s = robot.header.clone();
    let mut names = Vec::with_capacity(n);
    for i in 0..n {
        let name = format!("t{i}");
        if i % 3 == 0 {
            let frame = &robot.frames[(i / 3) % robot.frames.len()];
            let _ = writeln!(
                s,
                "task {name}: cartesian.position {{ frame {frame}  axes world.xyz  source init  \
                 gains D 20, K 100 }}"
            );
        } else {
            let j = &robot.joints[i % robot.joints.len()];
            let _ = writeln!(
                s,
                "task {name}: joint.position {{ axes joints[{j}]  source 0.1 rad  gains D 20, \
                 K 10 }}"
            );
        }
        names.push(name);
    }
    let _ = writeln!(s, "priority {}", names.join(" > "));
    s += "run { rate 500 Hz }\n";
    let (program, diags) = taskc_lang::compile(0, &s);
    assert!(diags.iter().all(|d| !d.is_error()), "{diags:?}");
    program.expect("program")
}

type Loop = (Runner<KinematicRobot>, TickRecord);

fn runner(robot: &Robot, n: usize) -> Loop {
    let s = synthesize(
        &program(robot, n),
        &Inputs {
            urdf: &robot.urdf,
            dmps: &[],
            objects: &[],
            q0: &robot.home,
        },
    )
    .expect("synthesis");
    let kinematic = KinematicRobot::new(robot.joints.clone(), &robot.home, 0.002).expect("robot");
    let mut r = Runner::from_synthesized(s, kinematic).expect("runner");
    let mut record = TickRecord::default();
    // Past the first ticks (buffers sized on first use, the first active sets).
    for _ in 0..20 {
        r.step_into(&mut record).expect("tick");
    }
    (r, record)
}

/// The cases: (robot, task counts).
fn cases() -> [(Robot, &'static [usize]); 2] {
    [
        (tiago_robot(), &[10, 100, 1000]),
        (chain_robot(), &[10, 20, 100, 1000]),
    ]
}

fn scale(c: &mut Criterion) {
    let cases = cases();
    let only = std::env::var("SCALE_DOF_CASE").ok();
    let wanted = |robot: &Robot, n: usize| {
        only.as_deref()
            .is_none_or(|c| c == format!("{}/{n}", robot.name))
    };
    let mut dump = String::new();
    for (robot, sizes) in &cases {
        let mut group = c.benchmark_group(format!("tick/{}", robot.name));
        group.sample_size(10);
        for &n in sizes.iter().filter(|&&n| wanted(robot, n)) {
            let (mut r, mut record) = runner(robot, n);
            group.bench_function(BenchmarkId::from_parameter(n), |b| {
                b.iter(|| r.step_into(&mut record).expect("tick"))
            });
        }
        group.finish();
    }

    println!("\nper-tick median of 200 ticks, a mix of Cartesian and joint tasks in one chain:");
    println!("{:>8} {:>6} {:>12}", "robot", "tasks", "tick µs");
    let mut medians = Vec::new();
    for (robot, sizes) in &cases {
        for &n in sizes.iter().filter(|&&n| wanted(robot, n)) {
            let (mut r, mut record) = runner(robot, n);
            let mut times: Vec<f64> = (0..200)
                .map(|_| {
                    let t0 = Instant::now();
                    r.step_into(&mut record).expect("tick");
                    t0.elapsed().as_secs_f64() * 1e6
                })
                .collect();
            times.sort_by(f64::total_cmp);
            let median = times[times.len() / 2];
            println!("{:>8} {n:>6} {median:>12.1}", robot.name);
            medians.push((robot.name, n, median));
            let _ = write!(dump, "{}/{n}", robot.name);
            for v in &record.qd_virtual {
                let _ = write!(dump, " {v:e}");
            }
            dump.push('\n');
        }
    }
    if let Ok(path) = std::env::var("SCALE_DOF_DUMP") {
        std::fs::write(&path, &dump).expect("dump");
    }
    if only.is_some() {
        return;
    }
    let at = |name: &str, n: usize| {
        medians
            .iter()
            .find(|(r, k, _)| *r == name && *k == n)
            .map(|m| m.2)
            .expect("case")
    };
    for name in ["tiago8", "chain30"] {
        println!(
            "{name}: {:.2} µs per task (100 → 1000 tasks)",
            (at(name, 1000) - at(name, 100)) / 900.0
        );
    }
    for n in [10, 100, 1000] {
        println!(
            "{n} tasks: 30 DoF / 8 DoF = {:.1}× ({:.2} µs per DoF)",
            at("chain30", n) / at("tiago8", n),
            (at("chain30", n) - at("tiago8", n)) / 22.0
        );
    }
}

criterion_group!(benches, scale);
criterion_main!(benches);
