//! Unit tests of `taskc run`'s loop.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use taskc_runtime::{FailingRobot, KinematicRobot};
use taskc_stdlib::tiago;

fn setup() -> (Synthesized, RunMeta) {
    let src = "use std::tiago\nuse std::tasks\ntask hold: hold_pose\ntask rest: posture_damping\npriority hold > rest\nrun { duration 1 s }\n";
    let (program, diags) = taskc_lang::compile(0, src);
    assert!(diags.is_empty(), "{diags:?}");
    let program = program.unwrap();
    let s = synth::synthesize(
        &program,
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0: &tiago::HOME,
        },
    )
    .unwrap();
    let args = RunArgs {
        file: "hold.task".into(),
        model: "kinematic".into(),
        scene: Scene::Empty,
        table_height: None,
        table_friction: None,
        table_softness: None,
        duration: None,
        settle: 0.0,
        log: None,
        force: false,
        plot: None,
        sweep: None,
        levels: 11,
        summary: SummaryFormat::Json,
        ft: crate::ft_args::FtArgs {
            calibration: None,
            ft_sensor: crate::ft_args::SensorKind::Ideal,
            ft_seed: 0,
            ft_cutoff: crate::ft_args::Cutoff::Off,
        },
        pictures: Default::default(),
    };
    let physics = Physics {
        substeps: 1,
        timestep: s.dt,
    };
    let meta = run_meta(&args, &program, &s, physics, tiago::URDF);
    (s, meta)
}

#[test]
fn an_instability_stops_the_run_and_keeps_what_was_logged() {
    let (s, meta) = setup();
    let dir = std::env::temp_dir().join(format!("taskc-run-unit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("log.csv");
    let mut csv = CsvLog::create(&path, &meta, &["ee".into(), "wrist_ft".into()]).unwrap();
    let mut robot = FailingRobot::new(
        KinematicRobot::new(
            tiago::JOINTS.map(String::from).to_vec(),
            &tiago::HOME,
            0.002,
        )
        .unwrap(),
        101,
    );
    let mut sink = Sink::new(&meta, Some(500), false);
    let Looped { stopped, .. } = control_loop(
        s,
        &mut robot,
        LoopSettings {
            duration: 1.0,
            ft: None,
            film: None,
        },
        &meta,
        Some(&mut csv),
        &mut sink,
        None,
    )
    .unwrap();
    csv.finish().unwrap();
    assert_eq!(
        sink.summary.ticks(),
        101,
        "the tick whose step failed is logged too"
    );
    let why = stopped.expect("stopped early");
    assert!(why.contains("diverged"), "{why}");
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), 1 + 101, "header and one row per tick");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_log_header_names_every_column_once() {
    let (_, meta) = setup();
    let dir = std::env::temp_dir().join(format!("taskc-run-header-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("log.csv");
    let mut csv = CsvLog::create(&path, &meta, &["ee".into(), "wrist_ft".into()]).unwrap();
    csv.finish().unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let mut unique = header.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), header.len(), "duplicate column names");
    for c in [
        "time",
        "hold.x.ref",
        "hold.rz.physical_rate",
        "rest.arm_7_joint.virtual",
        "ee.physical.qw",
        "torso_lift_joint.upper",
        "qp",
        "tick_us",
    ] {
        assert!(header.contains(&c), "no column {c}");
    }
    // 6 pose axes + 8 joints, 6 values each, plus a bound flag per task.
    let expected = 1 + (6 + 8) * 6 + 2 + 2 * 2 * 7 + 8 * 7 + 3;
    assert_eq!(header.len(), expected);
    std::fs::remove_dir_all(&dir).unwrap();
}
