//! `taskc_lang::check` and `compile` from the outside: the full example lowered to the IR, one
//! bad input per diagnostic code, all errors at once, and random mutations of the example.

// Test helpers outside `#[test]` functions unwrap too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;

#[test]
fn the_example_lowers_to_the_ir() {
    let (program, diags) = compile(0, EXAMPLE);
    // The only diagnostic: `gains.angular` on a position task is ignored, with a warning.
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0].code, "task::ir::gains_do_not_fit");
    assert_eq!(diags[0].severity, Severity::Warning);
    let p = program.expect("a program");
    assert_eq!(p.robot.name, "tiago");
    assert_eq!(p.robot.model, "robots/tiago/tiago.urdf");
    assert_eq!(p.dof, 8);
    assert_eq!(p.dmps.len(), 1);
    assert_eq!(p.dmps[0].name, "grasp");
    assert_eq!(p.dmps[0].path, "demos/grasp.dmp.json");
    assert_eq!(
        &EXAMPLE[p.dmps[0].span.start as usize..p.dmps[0].span.end as usize],
        "\"demos/grasp.dmp.json\""
    );
    let names: Vec<&str> = p.tasks.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["reach", "align", "rest"]);

    let reach = &p.tasks[0];
    assert_eq!(reach.kind, TaskKind::CartesianPosition);
    assert_eq!(reach.frame, Some(0));
    assert_eq!(
        reach.axes,
        Axes::Cartesian {
            linear: AxisBlock::WORLD_ALL,
            angular: AxisBlock::NONE
        }
    );
    assert_eq!(reach.dim, 3);
    match &reach.source {
        Source::DmpMpc {
            dmp,
            part,
            horizon,
            step_s,
            goal: None,
            ..
        } => {
            assert_eq!((*dmp, *part, *horizon), (0, DmpPart::Position, 10));
            assert!(close(*step_s, 0.05), "50 ms is 0.05 s");
        }
        s => panic!("{s:?}"),
    }
    assert_eq!(reach.gains.m, [1.0; 3]);
    assert_eq!(reach.gains.d, [80.0; 3]);
    assert_eq!(reach.gains.k, [300.0; 3]);
    let pos = reach.bounds.position.as_ref().unwrap();
    assert_eq!(pos.lower, [-0.15, -3.0, -1.5]);
    assert_eq!(pos.upper, [3.0, 3.0, 3.0]);
    let vel = reach.bounds.velocity.as_ref().unwrap();
    assert_eq!(vel.lower, [-0.5; 3]);
    assert_eq!(vel.upper, [0.5; 3]);
    assert!(reach.bounds.acceleration.is_none());
    assert!(reach.joint_limits);
    assert!(close(reach.level, 0.3));

    let align = &p.tasks[1];
    assert_eq!(align.kind, TaskKind::CartesianOrientation);
    assert_eq!(align.dim, 3);
    assert_eq!(align.frame, Some(0), "default frame ee");
    assert!(
        matches!(
            align.source,
            Source::Dmp {
                dmp: 0,
                part: DmpPart::Orientation,
                goal: None,
                ..
            }
        ),
        "{:?}",
        align.source
    );
    assert!(!align.joint_limits);
    assert_eq!(align.level, 0.0);

    let rest = &p.tasks[2];
    assert_eq!(rest.kind, TaskKind::JointPosition);
    assert_eq!(rest.frame, None);
    assert_eq!(rest.axes, Axes::Joints((0..8).collect()));
    assert_eq!(rest.dim, 8);
    assert_eq!(rest.source, Source::Zero);
    assert_eq!(rest.gains.d, [80.0; 8]);
    assert_eq!(rest.gains.m, [0.0; 8], "default M: an omitted gain is 0");
    assert_eq!(rest.gains.k, [0.0; 8], "default K");

    // The matrix statement comes last and sets every row; `level 0.3` sets A_00.
    assert_eq!(
        p.priority.to_dense(),
        vec![
            vec![0.3, 0.0, 0.0],
            vec![1.0, 0.0, 0.0],
            vec![1.0, 1.0, 0.0]
        ]
    );

    assert_eq!(p.run.rate_hz, 500.0);
    assert!(close(p.run.dt_s, 0.002));
    assert_eq!(p.run.duration_s, Some(10.0));
    assert_eq!(p.run.phase.law, PhaseLaw::Linear);
    assert_eq!(p.run.phase.tau_s, Some(6.0));
    assert_eq!(
        p.run.duration_law,
        DurationLaw::Stretch {
            gain: 2.0,
            threshold: 0.01,
            relax: 1.0,
            max_factor: 3.0
        }
    );
}

#[test]
fn units_convert_to_si() {
    let p = ok("task a: cartesian.orientation {
            source [90, 0, 180] deg
            bound velocity -90 deg/s .. 90 deg/s
            bound acceleration -1 rad/s^2 .. 1 rad/s^2
            gains D 0.08 1/ms, K 4 1/s^2
        }
        run { rate 1 1/ms  duration 1500 ms }");
    let t = &p.tasks[0];
    let pi = std::f64::consts::PI;
    match &t.source {
        Source::Constant(v) => {
            assert!(close(v[0], pi / 2.0) && close(v[1], 0.0) && close(v[2], pi));
        }
        s => panic!("{s:?}"),
    }
    let vel = t.bounds.velocity.as_ref().unwrap();
    assert!(vel.upper.iter().all(|v| close(*v, pi / 2.0)));
    assert_eq!(t.bounds.acceleration.as_ref().unwrap().lower, [-1.0; 3]);
    assert!(
        t.gains.d.iter().all(|d| close(*d, 80.0)),
        "0.08 1/ms is 80 1/s"
    );
    assert_eq!(t.gains.k, [4.0; 3]);
    assert!(close(p.run.rate_hz, 1000.0), "1 1/ms is 1000 Hz");
    assert!(close(p.run.duration_s.unwrap(), 1.5));
    assert!(
        close(p.run.phase.tau_s.unwrap(), 1.5),
        "tau defaults to the duration"
    );
}

#[test]
fn defaults_are_filled() {
    let p = ok("task p: cartesian.pose {}
        task f: force.indirect { source -1 N }
        task j: joint.position { axes joints[arm_1_joint, torso_lift_joint] }");
    assert_eq!(p.tasks[0].dim, 6);
    assert_eq!(
        p.tasks[0].axes,
        Axes::Cartesian {
            linear: AxisBlock::WORLD_ALL,
            angular: AxisBlock::WORLD_ALL
        }
    );
    assert_eq!(p.tasks[0].source, Source::Init);
    assert_eq!(p.tasks[1].dim, 3);
    assert_eq!(p.tasks[1].source, Source::Constant(vec![-1.0; 3]));
    let joints = &RobotProfile::tiago().joints;
    let arm1 = joints.iter().position(|j| j == "arm_1_joint").unwrap();
    let torso = joints.iter().position(|j| j == "torso_lift_joint").unwrap();
    assert_eq!(p.tasks[2].axes, Axes::Joints(vec![arm1, torso]));
    assert_eq!(p.tasks[2].dim, 2);
    assert_eq!(p.run.rate_hz, 500.0);
    assert_eq!(p.run.duration_s, None);
    assert_eq!(p.run.phase.law, PhaseLaw::Linear);
    assert_eq!(p.run.duration_law, DurationLaw::Constant);
    // No priority statement: declaration order is a strict chain.
    assert_eq!(
        p.priority.to_dense(),
        vec![
            vec![0.0, 0.0, 0.0],
            vec![1.0, 0.0, 0.0],
            vec![1.0, 1.0, 0.0]
        ]
    );
}

#[test]
fn selected_axes_and_frames() {
    let p = ok(
        "task a: cartesian.pose { frame wrist_ft  axes world.xz, frame.rz  source [1, 2, 3] }
        priority a > a2
        task a2: cartesian.position { axes frame.y }",
    );
    let a = &p.tasks[0];
    assert_eq!(a.frame, Some(1));
    assert_eq!(a.dim, 3);
    assert_eq!(
        a.axes,
        Axes::Cartesian {
            linear: AxisBlock {
                expressed: Expressed::World,
                select: [true, false, true]
            },
            angular: AxisBlock {
                expressed: Expressed::Frame,
                select: [false, false, true]
            },
        }
    );
    assert_eq!(a.source, Source::Constant(vec![1.0, 2.0, 3.0]));
    assert_eq!(p.tasks[1].dim, 1);
}

#[test]
fn chains_and_soft_priorities_build_the_matrix() {
    let tasks = "task reach: cartesian.position {}
        task align: cartesian.orientation {}
        task rest: joint.position {}\n";
    let p = ok(&format!("{tasks}priority reach > align > rest"));
    assert_eq!(
        p.priority.to_dense(),
        vec![
            vec![0.0, 0.0, 0.0],
            vec![1.0, 0.0, 0.0],
            vec![1.0, 1.0, 0.0]
        ]
    );
    let p = ok(&format!(
        "{tasks}priority reach > rest\npriority reach ~ align : 0.5\npriority align ~ rest : 0.25"
    ));
    assert_eq!(
        p.priority.to_dense(),
        vec![
            vec![0.0, 0.0, 0.0],
            vec![0.5, 0.0, 0.0],
            vec![1.0, 0.25, 0.0]
        ]
    );
}

#[test]
fn functions_and_objects() {
    let p = ok(
        "task c: cartesian.position { source fn(t) [0.5 + 0.1*cos(2*pi*t), 0.1*sin(t), 0.8] m }
        task o: cartesian.position { source object(cube_A, offset: [0, 0, 10] m) }
        task d: cartesian.orientation { source fn(t) 90*t deg }",
    );
    match &p.tasks[0].source {
        Source::Function {
            param, si_scale, ..
        } => {
            assert_eq!(param, "t");
            assert_eq!(*si_scale, 1.0);
        }
        s => panic!("{s:?}"),
    }
    match &p.tasks[1].source {
        Source::Object { name, offset, .. } => {
            assert_eq!(name, "cube_A");
            assert_eq!(*offset, [0.0, 0.0, 10.0]);
        }
        s => panic!("{s:?}"),
    }
    match &p.tasks[2].source {
        Source::Function { si_scale, .. } => {
            assert!(close(*si_scale, std::f64::consts::PI / 180.0))
        }
        s => panic!("{s:?}"),
    }
}

#[test]
fn law_defaults_are_filled_by_the_checker() {
    let p = ok("task a: joint.position { gains K 1 }
        run { phase second_order(tau: 2 s), duration_law stretch(threshold: 0.05) }");
    assert_eq!(p.run.phase.law, PhaseLaw::SecondOrder { alpha: 4.0 });
    assert_eq!(p.run.phase.tau_s, Some(2.0));
    assert_eq!(
        p.run.duration_law,
        DurationLaw::Stretch {
            gain: 10.0,
            threshold: 0.05,
            relax: 1.0,
            max_factor: 3.0
        }
    );
    let p = ok("task a: joint.position { gains K 1 }\nrun { phase hold }");
    assert_eq!(p.run.phase.law, PhaseLaw::Hold { x: 0.0 });
    let p = ok("task a: joint.position { gains K 1 }\nrun { phase hold(x: 0.25), duration 3 s }");
    assert_eq!(p.run.phase.law, PhaseLaw::Hold { x: 0.25 });
    assert_eq!(p.run.phase.tau_s, Some(3.0));
}

#[test]
fn unknown_names_suggest_the_closest() {
    let src =
        "task reach: cartesian.position {}\ntask rest: joint.position {}\npriority raech > rest";
    let d = diag(src, "task::ir::unknown_name");
    assert_eq!(text(src, &d), "raech");
    assert!(d.help.contains("did you mean `reach`?"), "{}", d.help);

    let src = "dmp grasp from \"g.json\"\ntask a: cartesian.position { source dmp(grap.position) }";
    let d = diag(src, "task::ir::unknown_name");
    assert_eq!(text(src, &d), "grap");
    assert!(d.help.contains("`grasp`"));

    let src = "task a: cartesian.position { frame eee }";
    let d = diag(src, "task::ir::unknown_name");
    assert_eq!(text(src, &d), "eee");
    assert!(d.help.contains("`ee`"));

    let src = "task a: joint.position { axes joints[arm_1_jiont] }";
    let d = diag(src, "task::ir::unknown_name");
    assert_eq!(text(src, &d), "arm_1_jiont");
    assert!(d.help.contains("`arm_1_joint`"));

    let src = "task a: cartesian.position { frame nowhere_near }";
    let d = diag(src, "task::ir::unknown_name");
    assert!(
        d.help.contains("`wrist_ft`"),
        "lists the frames: {}",
        d.help
    );
}

#[test]
fn duplicate_task() {
    let src = "task a: cartesian.position {}\ntask a: joint.position {}";
    let d = diag(src, "task::ir::duplicate_task");
    assert_eq!(d.span.start as usize, src.rfind("a:").unwrap());
    assert_eq!(text(src, &d), "a");
}

#[test]
fn duplicate_property() {
    let src = "task a: cartesian.position { level 0.1  level 0.2 }";
    let d = diag(src, "task::ir::duplicate_property");
    assert_eq!(text(src, &d), "level");
    assert_eq!(d.span.start as usize, src.rfind("level").unwrap());
    let src = "task a: cartesian.position { gains D 1, D 2 }";
    let d = diag(src, "task::ir::duplicate_property");
    assert_eq!(d.span.start as usize, src.rfind('D').unwrap());
    let src = "run { rate 500 Hz  rate 400 Hz }";
    let d = diag(src, "task::ir::duplicate_property");
    assert_eq!(d.span.start as usize, src.rfind("rate").unwrap());
}

#[test]
fn axes_do_not_fit() {
    for (src, bad) in [
        (
            "task a: cartesian.position { axes joints.all }",
            "joints.all",
        ),
        ("task a: cartesian.position { axes world.xrz }", "world.xrz"),
        ("task a: cartesian.orientation { axes frame.x }", "frame.x"),
        ("task a: cartesian.position { axes world.xx }", "world.xx"),
        (
            "task a: cartesian.position { axes world.x, frame.yx }",
            "frame.yx",
        ),
        ("task a: joint.position { axes world.xyz }", "world.xyz"),
        (
            "task a: joint.position { axes joints[arm_1_joint, arm_1_joint] }",
            "arm_1_joint",
        ),
    ] {
        let d = diag(src, "task::ir::axes_do_not_fit");
        assert_eq!(text(src, &d), bad, "{src}");
    }
    let src = "task a: joint.position { axes joints[arm_1_joint, arm_1_joint] }";
    let d = diag(src, "task::ir::axes_do_not_fit");
    assert_eq!(d.span.start as usize, src.rfind("arm_1_joint").unwrap());
}

#[test]
fn dimension_mismatch() {
    // A constant gives one value per selected axis (or one value for all).
    let src = "task a: cartesian.position { axes world.xy  source [1, 2, 3] m }";
    let d = diag(src, "task::ir::dimension_mismatch");
    assert_eq!(text(src, &d), "[1, 2, 3] m");
    assert!(
        d.message.contains("3 values") && d.message.contains("2 are needed"),
        "{}",
        d.message
    );
    let src = "task a: cartesian.position { bound position [0, 0] m .. 1 m }";
    let d = diag(src, "task::ir::dimension_mismatch");
    assert_eq!(text(src, &d), "[0, 0] m");
    let src = "task a: cartesian.position {}\ntask b: cartesian.position {}\npriority matrix { a: [0, 0]  b: [1, 0, 0] }";
    let d = diag(src, "task::ir::dimension_mismatch");
    assert_eq!(text(src, &d), "[1, 0, 0]");
}

#[test]
fn priority_cycle() {
    let src = "task a: cartesian.position {}\ntask b: cartesian.orientation {}\npriority a > b\npriority b > a";
    let d = diag(src, "task::ir::priority_cycle");
    assert_eq!(text(src, &d), "b > a");
    assert_eq!(d.span.start as usize, src.rfind("b > a").unwrap());
    let src = "task a: cartesian.position {}\ntask b: cartesian.orientation {}\ntask c: cartesian.orientation {}\npriority a > b > c\npriority c ~ a : 1";
    diag(src, "task::ir::priority_cycle");
    let src = "task a: cartesian.position {}\ntask b: cartesian.orientation {}\npriority matrix { a: [0, 0]  b: [1, 0] }\npriority b ~ a : 1";
    diag(src, "task::ir::priority_cycle");
    let src = "task a: cartesian.position {}\npriority a > a";
    diag(src, "task::ir::priority_cycle");
    // Cycles are looked for once, then (only when there is one) statement by statement: every
    // other diagnostic is still reported once, and the statement that closes it is named.
    let src = "task a: cartesian.position {}\ntask b: cartesian.orientation {}\ntask c: joint.position {}\npriority a > b\npriority b > c\npriority c > zz\npriority c > a\npriority a ~ b : 2";
    let (_, diags) = taskc_lang::compile(0, src);
    let count = |code: &str| diags.iter().filter(|d| d.code == code).count();
    assert_eq!(count("task::ir::priority_cycle"), 1, "{diags:?}");
    assert_eq!(count("task::ir::unknown_name"), 1, "{diags:?}");
    assert_eq!(count("task::ir::soft_level_out_of_range"), 1, "{diags:?}");
    let d = diags
        .iter()
        .find(|d| d.code == "task::ir::priority_cycle")
        .unwrap();
    assert_eq!(text(src, d), "c > a");
}

#[test]
fn soft_priorities_may_point_both_ways() {
    // Sec. 4.3 of the thesis: a blocked secondary task gets a soft priority relative to the task
    // that blocks it. `b` stays strictly below `a`; `a` yields 90 % of `b`'s directions.
    let src = "use std::tiago\ntask a: cartesian.position {}\ntask b: cartesian.orientation {}\npriority a > b\npriority b ~ a : 0.9";
    let (p, diags) = taskc_lang::compile(0, src);
    assert!(diags.is_empty(), "{diags:?}");
    assert_eq!(
        p.unwrap().priority.to_dense(),
        vec![vec![0.0, 0.9], vec![1.0, 0.0]]
    );
}

#[test]
fn soft_level_out_of_range() {
    let src = "task a: cartesian.position {}\ntask b: cartesian.position {}\npriority a ~ b : 1.5";
    let d = diag(src, "task::ir::soft_level_out_of_range");
    assert_eq!(text(src, &d), "1.5");
    let src = "task a: cartesian.position { level -0.2 }";
    let d = diag(src, "task::ir::soft_level_out_of_range");
    assert_eq!(text(src, &d), "-0.2");
}

#[test]
fn wrong_unit() {
    let src = "run { rate 5 m }";
    let d = diag(src, "task::ir::wrong_unit");
    assert_eq!(text(src, &d), "m");
    assert!(d.help.contains("`Hz`"), "{}", d.help);
    let src = "task a: cartesian.position { bound position 0 s .. 1 m }";
    let d = diag(src, "task::ir::wrong_unit");
    assert_eq!(text(src, &d), "s");
    assert!(d.help.contains("`m`"));
    let src = "task a: cartesian.position { gains M 1 m }";
    let d = diag(src, "task::ir::wrong_unit");
    assert_eq!(text(src, &d), "m");
    assert!(d.help.contains("drop the unit"));
}

#[test]
fn missing_unit() {
    let src = "run { duration 10 }";
    let d = diag(src, "task::ir::missing_unit");
    assert_eq!(text(src, &d), "10");
    assert!(
        d.help.contains("`s`") && d.help.contains("`ms`"),
        "{}",
        d.help
    );
    let src = "run { rate 500 }";
    let d = diag(src, "task::ir::missing_unit");
    assert!(d.help.contains("`Hz`"));
    let src = "dmp g from \"g.json\"\ntask a: cartesian.position { source dmp_mpc(g.position, step: 50) }";
    let d = diag(src, "task::ir::missing_unit");
    assert_eq!(text(src, &d), "50");
}

#[test]
fn bound_inverted() {
    let src = "task a: cartesian.position { bound position [0, 2, 0] m .. [1, 1, 1] m }";
    let d = diag(src, "task::ir::bound_inverted");
    assert_eq!(text(src, &d), "[0, 2, 0] m .. [1, 1, 1] m");
    assert!(d.message.contains("axis 1"), "{}", d.message);
}

#[test]
fn unknown_module() {
    let src = "use std::nope\ntask a: cartesian.position {}";
    let d = diag(src, "task::ir::unknown_module");
    assert_eq!(text(src, &d), "std::nope");
    let src = "use std::tiag";
    let d = diag(src, "task::ir::unknown_module");
    assert!(d.help.contains("did you mean `std::tiago`?"));
}

#[test]
fn unprioritized_task() {
    let src = "task a: cartesian.position {}\ntask b: cartesian.position {}\ntask c: joint.position {}\npriority a > b";
    let d = diag(src, "task::ir::unprioritized_task");
    assert_eq!(d.span.start as usize, src.find("c:").unwrap());
    assert!(d.help.contains("priority"));
}

#[test]
fn too_many_dof_is_a_warning() {
    let src = "task a: cartesian.pose {}\ntask b: cartesian.pose {}\ntask c: joint.position {}\npriority a ~ b : 0.5\npriority b > c";
    let (program, diags) = compile(0, src);
    assert!(program.is_some(), "a warning does not reject the file");
    let d = diag(src, "task::ir::too_many_dof");
    assert_eq!(d.severity, Severity::Warning);
    assert_eq!(text(src, &d), "a");
    assert!(d.message.contains("`a`") && d.message.contains("`b`") && d.message.contains("12"));
    assert!(!d.message.contains("`c`"));
    assert_eq!(diags.len(), 1, "{diags:?}");
    // A strict chain puts each task on its own level: no warning.
    let (_, diags) = compile(
        0,
        "task a: cartesian.pose {}
task b: cartesian.pose {}",
    );
    assert!(diags.is_empty(), "{diags:?}");
}

#[test]
fn all_errors_at_once() {
    let src = "use std::nope
task a: cartesian.position { axes world.xx  gains D -1 }
run { rate 5 m }";
    let (program, diags) = compile(0, src);
    assert!(program.is_none());
    let mut codes: Vec<&str> = diags.iter().map(|d| d.code).collect();
    codes.sort_unstable();
    assert_eq!(
        codes,
        [
            "task::ir::axes_do_not_fit",
            "task::ir::negative_gain",
            "task::ir::unknown_module",
            "task::ir::wrong_unit"
        ]
    );
}

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

#[test]
fn mutations_of_the_example_never_panic() {
    let tokens = [
        "task",
        "reach",
        "align",
        "rest",
        "grasp",
        "ee",
        "deg",
        "ms",
        "m/s",
        "1/s",
        "-",
        "[1, 2]",
        "world.xx",
        "joints.all",
        "frame.rz",
        "~",
        ">",
        "0.5",
        "1.5",
        "level 2",
        "axes",
        "gains",
        "robot",
        "use std::tasks\n",
        "posture_damping",
        "hold_pose",
        "frame ee: ee_link",
        "joints [a, b]",
        "home [0]",
    ];
    // The seeds: the example, the standard library's modules, and a program on templates.
    let seeds = [
        EXAMPLE.to_string(),
        taskc_stdlib::module("std::tiago").unwrap().to_string(),
        format!(
            "{}use std::tiago\n",
            taskc_stdlib::module("std::tasks").unwrap()
        ),
        TEMPLATES.to_string(),
    ];
    let mut rng = Rng(7);
    let mut checked_clean = 0;
    for round in 0..800 {
        let mut s = seeds[round % seeds.len()].clone();
        for _ in 0..1 + rng.below(3) {
            let mut at = rng.below(s.len() + 1);
            while !s.is_char_boundary(at) {
                at -= 1;
            }
            let end = s[at..].chars().next().map_or(at, |c| at + c.len_utf8());
            match rng.below(4) {
                0 => s.replace_range(at..end, ""),
                1 => s.insert(at, (b' ' + rng.below(95) as u8) as char),
                2 => s.replace_range(at..end, &((b' ' + rng.below(95) as u8) as char).to_string()),
                _ => s.insert_str(at, tokens[rng.below(tokens.len())]),
            }
        }
        let (file, _) = parse(2, &s);
        let file = file.expect("an AST");
        let (program, diags) = taskc_lang::check(&file);
        for d in &diags {
            assert!(d.span.start <= d.span.end && d.span.end as usize <= s.len());
            assert!(!d.help.is_empty(), "{}: no help", d.code);
        }
        // A file the parser recovered from never checks to a program (its errors are the
        // parser's).
        assert_eq!(
            program.is_some(),
            file.is_complete() && diags.iter().all(|d| !d.is_error())
        );
        if diags.iter().all(|d| !d.is_error()) {
            checked_clean += 1;
        }
        let _ = taskc_lang::compile(2, &s);
    }
    assert!(checked_clean > 0 && checked_clean < 800, "{checked_clean}");
}

#[test]
fn per_block_sources_on_a_pose() {
    let p = ok("dmp g from \"g.json\"
        task p: cartesian.pose { axes world.xyz, world.rz  source position: [1, 2, 3] m, orientation: dmp(g.orientation) }");
    assert_eq!(p.tasks[0].dim, 4);
    let Source::Blocks {
        position,
        orientation,
    } = &p.tasks[0].source
    else {
        panic!("{:?}", p.tasks[0].source)
    };
    assert_eq!(**position, Source::Constant(vec![1.0, 2.0, 3.0]));
    assert!(
        matches!(
            **orientation,
            Source::Dmp {
                dmp: 0,
                part: DmpPart::Orientation,
                goal: None,
                ..
            }
        ),
        "{orientation:?}"
    );
    let src = "task a: cartesian.position { source position: init, orientation: zero }";
    let d = diag(src, "task::ir::source_does_not_fit");
    assert!(text(src, &d).starts_with("position: init"));
}

#[test]
fn other_codes() {
    let src = "task a: joint.position { gains.linear D 1 }";
    let (program, _) = compile(0, src);
    assert!(program.is_some(), "ignored gains are a warning");
    let d = diag(src, "task::ir::gains_do_not_fit");
    assert_eq!(d.severity, Severity::Warning);
    assert_eq!(text(src, &d), "D 1");

    let src = "dmp g from \"a\"\ndmp g from \"b\"";
    let d = diag(src, "task::ir::duplicate_dmp");
    assert_eq!(d.span.start as usize, src.rfind("g from").unwrap());

    let src = "run { rate 0 Hz }";
    let d = diag(src, "task::ir::out_of_range");
    assert_eq!(text(src, &d), "0 Hz");

    let src = "task a: cartesian.position { source fn(t) [t, 2*t] m }";
    diag(src, "task::ir::dimension_mismatch");
    let src = "task a: cartesian.position { source fn(t) [x, 0, 0] m }";
    let d = diag(src, "task::ir::unknown_name");
    assert_eq!(text(src, &d), "x");
}

#[test]
fn ft_sensor_settings_default_and_convert() {
    use taskc_lang::ir::{Admittance, AdmittanceLevel};
    let p = ok("task a: cartesian.pose { source ft_sensor  gains D 80 }
        task b: cartesian.position { source ft_sensor(force_deadband: 2 N, torque_deadband: 0.2 Nm, force_admittance: 0.05 m/Ns, torque_admittance: 0.3 rad/Nms, level: velocity) gains D 80 }
        task c: cartesian.orientation { source ft_sensor(level: acceleration, mass: 2 kg, inertia: 0.05 kgm^2, force_damping: 20 Ns/m, torque_damping: 1 Nms/rad) gains D 80 }
        task d: cartesian.pose { source position: ft_sensor(force_deadband: 0 N), orientation: init  gains D 80 }");
    assert_eq!(p.tasks[0].source, Source::FtSensor(Admittance::DEFAULT));
    let Source::FtSensor(b) = &p.tasks[1].source else {
        panic!("{:?}", p.tasks[1].source)
    };
    assert_eq!(b.level, AdmittanceLevel::Velocity);
    assert_eq!(b.deadband, [2.0, 0.2]);
    assert_eq!(b.admittance, [0.05, 0.3]);
    assert_eq!(b.inertia, Admittance::DEFAULT.inertia);
    let Source::FtSensor(c) = &p.tasks[2].source else {
        panic!("{:?}", p.tasks[2].source)
    };
    assert_eq!(c.level, AdmittanceLevel::Acceleration);
    assert_eq!(c.inertia, [2.0, 0.05]);
    assert_eq!(c.damping, [20.0, 1.0]);
    assert_eq!(c.deadband, Admittance::DEFAULT.deadband);
    let Source::Blocks { position, .. } = &p.tasks[3].source else {
        panic!("{:?}", p.tasks[3].source)
    };
    let Source::FtSensor(d) = position.as_ref() else {
        panic!("{position:?}")
    };
    assert_eq!(d.deadband[0], 0.0);
}

#[test]
fn ft_sensor_rejects_bad_settings() {
    let d = diag(
        "task a: cartesian.pose { source ft_sensor(force_deadband: 2 N, force_deadband: 3 N) }",
        "task::ir::duplicate_property",
    );
    assert!(d.message.contains("force_deadband"), "{}", d.message);
    let d = diag(
        "task a: cartesian.pose { source ft_sensor(force_admittance: 0.02) }",
        "task::ir::missing_unit",
    );
    assert!(d.help.contains("m/Ns"), "{}", d.help);
    diag(
        "task a: cartesian.pose { source ft_sensor(torque_damping: 1 Nms/rad) }",
        "task::ir::ft_sensor_level",
    );
    diag(
        "task a: cartesian.pose { source ft_sensor(level: 2 N) }",
        "task::ir::wrong_unit",
    );
    diag(
        "task a: cartesian.pose { source ft_sensor(mass: heavy) }",
        "task::ir::missing_unit",
    );
    diag(
        "task a: force.indirect { axes world.z  source ft_sensor }",
        "task::ir::source_does_not_fit",
    );
}
