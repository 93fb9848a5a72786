//! Tests of the pre-flight: it reports what synthesis reports, every problem of a task, at the
//! spans the IR gives, and the written start posture as written.

use taskc_stdlib::tiago;

use super::*;

use super::tests::program;

fn cube_a() -> Vec<SceneObject> {
    vec![SceneObject {
        name: "cube_A".into(),
        position: [0.65, 0.0, 0.625],
    }]
}

fn check(program: &Program, objects: &[SceneObject]) -> Vec<Diagnostic> {
    preflight(
        program,
        &PreflightInputs {
            urdf: Some(tiago::URDF),
            dmps: &[],
            objects,
            every_scene: false,
        },
    )
}

fn codes(diags: &[Diagnostic]) -> Vec<&str> {
    diags.iter().map(|d| d.code).collect()
}

const TWO_PROBLEMS: &str = "use std::tiago\ntask reach: cartesian.position {\n    source object(cube_Z)\n    gains D 80, K 300\n    bound acceleration [-1, -1, -1] m/s^2 .. [1, 1, 1] m/s^2\n}\n";

#[test]
fn every_problem_of_a_task_is_reported_as_synthesis_reports_it() {
    let p = program(TWO_PROBLEMS);
    let found = check(&p, &cube_a());
    assert_eq!(
        codes(&found),
        ["task::run::object", "task::run::unsupported"],
        "{found:?}"
    );
    // The object at `object(cube_Z)`, not at the task.
    let at = TWO_PROBLEMS.find("object(cube_Z)").unwrap();
    assert_eq!(found[0].span.start as usize, at);
    assert_eq!(found[0].span.end as usize, at + "object(cube_Z)".len());
    // `synthesize` goes the same way and finds the same.
    let synthesized = synthesize(
        &p,
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &cube_a(),
            q0: &tiago::HOME,
        },
    );
    assert_eq!(synthesized.err(), Some(found));
}

#[test]
fn a_clean_program_passes() {
    let p = program(
        "use std::tiago\nuse std::tasks\ntask reach: cartesian.position { source object(cube_A) gains D 80, K 300 }\ntask rest: posture_damping\npriority reach > rest\n",
    );
    assert_eq!(check(&p, &cube_a()), Vec::new());
}

#[test]
fn the_written_start_is_checked_as_written_even_after_settling() {
    let src = "use std::tiago\nuse std::tasks\ntask hold: hold_pose\nrun { start [0.5, 0.2, -1.34, -0.2, 1.94, -1.57, 1.37, 0] }\n";
    let p = program(src);
    let found = check(&p, &[]);
    assert_eq!(codes(&found), ["task::run::start"], "{found:?}");
    assert!(found[0].message.contains("at 0.5"), "{}", found[0].message);
    assert_eq!(found[0].span.start as usize, src.find("0.5").unwrap());
    // A run that settled somewhere else (inside the limits) still reports what was written.
    let settled = [0.3, 0.2, -1.34, -0.2, 1.94, -1.57, 1.37, 0.0];
    let synthesized = synthesize(
        &p,
        &Inputs {
            urdf: tiago::URDF,
            dmps: &[],
            objects: &[],
            q0: &settled,
        },
    );
    assert_eq!(synthesized.err(), Some(found));
}

#[test]
fn model_problems_point_at_the_use_item_of_a_standard_library_robot() {
    let src = "use std::tiago\nuse std::tasks\ntask hold: hold_pose\n";
    let p = program(src);
    let found = preflight(
        &p,
        &PreflightInputs {
            urdf: Some("<robot name=\"other\"><link name=\"base_link\"/></robot>"),
            dmps: &[],
            objects: &[],
            every_scene: false,
        },
    );
    assert!(!found.is_empty());
    let use_path = src.find("std::tiago").unwrap();
    for d in &found {
        assert_eq!(d.code, "task::run::model", "{d:?}");
        assert_eq!(d.span.start as usize, use_path, "{d:?}");
    }
}

#[test]
fn a_reference_that_does_not_fit_its_axes_is_a_dimension_error() {
    // The language rejects this (`task::ir::dimension_mismatch`); synthesis checks it again.
    let mut p = program(
        "use std::tiago\ntask reach: cartesian.position { axes world.xyz source [0.6, 0.1, 0.8] m gains K 10 }\n",
    );
    p.tasks[0].source = Source::Constant(vec![0.6, 0.1]);
    assert_eq!(codes(&check(&p, &[])), ["task::run::dimension"]);
}

#[test]
fn ft_sensor_runs_at_both_levels() {
    let p = program(
        "use std::tiago\ntask follow: cartesian.pose { axes world.xyz, world.rxryrz source ft_sensor gains D 80 }\ntask up: cartesian.position { axes world.xyz source ft_sensor(level: acceleration, mass: 2 kg) gains D 80 }\n",
    );
    assert_eq!(check(&p, &[]), Vec::new());
}

#[test]
fn an_object_in_no_scene_lists_every_scenes_names() {
    let p = program(TWO_PROBLEMS);
    let found = preflight(
        &p,
        &PreflightInputs {
            urdf: Some(tiago::URDF),
            dmps: &[],
            objects: &cube_a(),
            every_scene: true,
        },
    );
    assert!(found[0].message.contains("no scene has an object `cube_Z`"));
    assert!(found[0].help.contains("cube_A"), "{}", found[0].help);
}
