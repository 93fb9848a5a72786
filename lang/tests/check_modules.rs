//! The checker on the standard library: templates, robots, imports.

// Test helpers outside `#[test]` functions unwrap too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;

/// `p`'s task `name` with its span cleared (to compare tasks written differently).
fn task_named(p: &Program, name: &str) -> Task {
    let mut t = p
        .tasks
        .iter()
        .find(|t| t.name == name)
        .unwrap_or_else(|| panic!("no task {name}"))
        .clone();
    t.span = taskc_lang::Span::default();
    t
}

#[test]
fn a_task_on_a_template_is_the_template_with_its_properties_replaced() {
    let p = ok(TEMPLATES);
    assert_eq!(p.tasks.len(), 2, "templates are not tasks of the program");
    let explicit =
        ok("task rest: joint.position { axes joints.all  source zero  gains D 80  limits joints }");
    assert_eq!(task_named(&p, "rest"), task_named(&explicit, "rest"));
    // `gains D 10` replaces the template's whole `gains D 80, K 300`: K is back to 0.
    let hold = task_named(&p, "hold");
    assert_eq!(hold.kind, TaskKind::CartesianPose);
    assert_eq!(hold.gains.d, vec![10.0; 6]);
    assert_eq!(hold.gains.k, vec![0.0; 6]);
    assert_eq!(hold.source, Source::Init);
    // A property of another key leaves the template's alone.
    let p = ok("use std::tasks\ntask rest: posture_damping { level 0.5  gains.linear D 1 }");
    let rest = task_named(&p, "rest");
    assert_eq!(rest.gains.d, vec![80.0; 8]);
    assert!(rest.joint_limits);
    assert_eq!(rest.level, 0.5);
    // The task's span is the user's.
    let src = "use std::tasks\ntask rest: posture_damping\n";
    let p = ok(src);
    let span = p.tasks[0].span;
    assert_eq!(
        &src[span.start as usize..span.end as usize],
        "task rest: posture_damping"
    );
}

#[test]
fn every_template_of_std_tasks_checks_clean_as_a_base() {
    let (file, diags) = parse(0, taskc_stdlib::module("std::tasks").unwrap());
    assert!(diags.is_empty(), "{diags:?}");
    let file = file.unwrap();
    let mut src = String::from("use std::tiago\nuse std::tasks\n");
    let mut n = 0;
    for item in &file.items {
        let taskc_lang::ast::Item::Task(t) = item else {
            panic!("std::tasks holds only tasks: {item:?}");
        };
        assert!(
            matches!(t.base, taskc_lang::ast::TaskBase::Type(_)),
            "{}: a template has a task type",
            t.name.name
        );
        src += &format!("task t{n}: {}\n", t.name.name);
        n += 1;
    }
    assert!(n >= 3, "{n} templates");
    let (program, diags) = taskc_lang::compile(0, &src);
    assert!(diags.is_empty(), "{}", render(&diags, "t.task", &src));
    assert_eq!(program.unwrap().tasks.len(), n);
    // The module is a valid file on its own too (with a robot).
    let module = format!(
        "{}use std::tiago\n",
        taskc_stdlib::module("std::tasks").unwrap()
    );
    let (program, diags) = taskc_lang::compile(0, &module);
    assert!(diags.is_empty(), "{diags:?}");
    assert_eq!(program.unwrap().tasks.len(), n);
}

#[test]
fn the_stdlib_modules_check_clean_and_are_formatted() {
    for path in taskc_stdlib::MODULES {
        let text = taskc_stdlib::module(path).unwrap();
        let formatted = taskc_lang::fmt::format(text).unwrap();
        assert_eq!(formatted, text, "{path} is not in the canonical layout");
        // As a file of its own (with TIAGo when it declares no robot), and imported.
        let own = if text.contains("\nrobot ") {
            text.to_string()
        } else {
            format!("{text}use std::tiago\n")
        };
        let (program, diags) = taskc_lang::compile(0, &own);
        assert!(diags.is_empty(), "{path}: {}", render(&diags, path, &own));
        assert!(program.is_some(), "{path}");
        let src = format!("use std::tiago\nuse {path}\n");
        let (_, diags) = taskc_lang::compile(0, &src);
        assert!(diags.is_empty(), "use {path}: {diags:?}");
    }
}

#[test]
fn imports_of_one_template_and_of_unknown_items() {
    let src = "use std::tasks::hold_pose\ntask a: hold_pose\ntask b: posture_damping";
    let d = diag(src, "task::ir::template_not_imported");
    assert_eq!(text(src, &d), "posture_damping");
    assert!(d.help.contains("`use std::tasks`"), "{}", d.help);
    let d = diag(
        "use std::tasks::nothing_like_it",
        "task::ir::unknown_import",
    );
    assert!(d.help.contains("hold_pose"), "lists the items: {}", d.help);
    let src = "use std::taks::hold_pose";
    let d = diag(src, "task::ir::unknown_module");
    assert!(d.help.contains("`std::tasks::hold_pose`"), "{}", d.help);
    let src = "task a: hold_pos";
    let d = diag(src, "task::ir::unknown_task_type");
    assert!(
        d.help.contains("`hold_pose`") && d.help.contains("use std::tasks"),
        "{}",
        d.help
    );
    let src = "use std::tasks\ntask a: hold_pos";
    let d = diag(src, "task::ir::unknown_task_type");
    assert!(d.help.contains("`hold_pose`"), "{}", d.help);
    let src = "task a: cartesian.posit {}";
    let d = diag(src, "task::ir::unknown_task_type");
    assert!(d.help.contains("`cartesian.pose`"), "{}", d.help);
}

const ARM: &str = "robot arm {
    model   \"arm.urdf\"
    base    base_link
    joints  [shoulder, elbow, wrist]
    frame   tool: tool_link
    frame   ee: flange
    home    [0.1, -0.2, 0.3]
}
task reach: cartesian.position { source [0.5, 0, 0.3] m }
task bend: joint.position { axes joints[elbow] }
";

#[test]
fn a_file_may_declare_its_own_robot() {
    let (program, diags) = taskc_lang::compile(0, ARM);
    assert!(diags.is_empty(), "{}", render(&diags, "t.task", ARM));
    let p = program.unwrap();
    assert_eq!(
        p.robot,
        RobotProfile {
            name: "arm".into(),
            model: "arm.urdf".into(),
            model_in_stdlib: false,
            base: "base_link".into(),
            joints: vec!["shoulder".into(), "elbow".into(), "wrist".into()],
            frames: vec!["tool".into(), "ee".into()],
            frame_links: vec!["tool_link".into(), "flange".into()],
            home: vec![0.1, -0.2, 0.3],
        }
    );
    assert_eq!(p.dof, 3);
    assert_eq!(p.tasks[0].frame, Some(1), "`ee` is the default frame");
    assert_eq!(p.tasks[1].axes, Axes::Joints(vec![1]));
    // TIAGo's joints are not this robot's.
    let src = format!("{ARM}task c: joint.position {{ axes joints[arm_1_joint] }}");
    let (_, diags) = taskc_lang::compile(0, &src);
    assert!(
        diags.iter().any(|d| d.code == "task::ir::unknown_name"),
        "{diags:?}"
    );
    // `use std::tiago` is TIAGo: the same profile as `RobotProfile::tiago()`.
    assert_eq!(ok("task a: joint.position {}").robot, RobotProfile::tiago());
}

#[test]
fn one_robot_per_program() {
    let (program, diags) = taskc_lang::compile(0, "task a: joint.position {}");
    assert!(program.is_none());
    let codes: Vec<&str> = diags.iter().map(|d| d.code).collect();
    assert_eq!(
        codes,
        ["task::ir::no_robot"],
        "nothing else is reported: {diags:?}"
    );
    assert!(diags[0].help.contains("use std::tiago"));
    let (_, diags) = taskc_lang::compile(0, "");
    assert_eq!(diags.len(), 1);
    assert_eq!(diags[0].code, "task::ir::no_robot");
    let d = diag(ARM, "task::ir::two_robots");
    // The appended `use std::tiago` is the second robot.
    assert_eq!(d.span.start as usize, ARM.len() + "\nuse ".len());
    assert!(
        d.message.contains("`tiago`") && d.message.contains("`arm`"),
        "{}",
        d.message
    );
    // A module imported twice is one robot.
    ok("use std::tiago\nuse std::tiago\ntask a: joint.position {}");
}

#[test]
fn robot_items_are_checked() {
    let d = diag(
        "robot r { model \"r.urdf\" base b joints [j, k, j] home [0, 0, 0] }",
        "task::ir::duplicate_joint",
    );
    assert!(d.message.contains("`j`"));
    diag(
        "robot r { model \"r.urdf\" base b joints [j] frame ee: a frame ee: b }",
        "task::ir::duplicate_frame",
    );
    diag(
        "robot r { model \"r.urdf\" base b joints [j] home [0, 1] }",
        "task::ir::home_length",
    );
    let d = diag("robot r { base b }", "task::ir::missing_robot_property");
    assert!(d.message.contains("`model`"), "{}", d.message);
    diag(
        "robot r { model \"a\" model \"b\" base b joints [j] }",
        "task::ir::duplicate_property",
    );
    // A robot without `home` starts at zeros.
    let (p, diags) = taskc_lang::compile(0, "robot r { model \"r.urdf\" base b joints [j, k] }");
    assert!(diags.is_empty(), "{diags:?}");
    assert_eq!(p.unwrap().robot.home, vec![0.0, 0.0]);
}
