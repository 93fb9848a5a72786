//! `feedback physical` / `feedback virtual`: which robot a motion task's error is read from.
//! The default, each motion type, the diagnostics (a force task, a wrong word, twice), templates,
//! the IR text, and format → parse → same IR.

// Test helpers outside `#[test]` functions unwrap too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;

#[test]
fn motion_tasks_read_the_virtual_robot_unless_told() {
    let p = ok("task a: cartesian.pose {}
         task b: cartesian.position { feedback physical }
         task c: cartesian.orientation { feedback virtual }
         task d: joint.position { axes joints.all  feedback physical }");
    let f: Vec<Feedback> = p.tasks.iter().map(|t| t.feedback).collect();
    assert_eq!(
        f,
        [
            Feedback::Virtual,
            Feedback::Physical,
            Feedback::Virtual,
            Feedback::Physical
        ]
    );
    // Writing the default is the default.
    let a = ok("task a: cartesian.pose { feedback virtual }");
    let b = ok("task a: cartesian.pose {}");
    assert_eq!(a.tasks[0].definition(), b.tasks[0].definition());
}

#[test]
fn a_force_task_has_no_feedback() {
    for kind in ["force.measured", "force.indirect"] {
        let src = format!("task a: {kind} {{ axes world.z  feedback physical }}");
        let d = diag(&src, "task::ir::property_does_not_fit");
        assert_eq!(text(&src, &d), "physical");
        assert!(d.message.contains(kind), "{}", d.message);
        assert!(d.help.contains("joint and Cartesian tasks"), "{}", d.help);
    }
}

#[test]
fn a_wrong_word_or_a_second_feedback_is_reported() {
    let src = "task a: cartesian.pose { feedback measured }";
    let (_, diags) = compile(0, src);
    let d = diags.iter().find(|d| d.is_error()).expect("an error");
    assert!(
        d.message.contains("`physical` or `virtual`") || d.help.contains("feedback physical"),
        "{}",
        render(&diags, "t.task", src)
    );
    let src = "task a: cartesian.pose { feedback physical  feedback virtual }";
    let d = diag(src, "task::ir::duplicate_property");
    assert_eq!(text(src, &d), "feedback");
}

#[test]
fn a_template_takes_feedback_and_a_task_replaces_it() {
    let p = ok("use std::tasks
         task hold: hold_pose { feedback physical }
         task rest: posture_damping");
    assert_eq!(p.tasks[0].feedback, Feedback::Physical);
    assert_eq!(p.tasks[1].feedback, Feedback::Virtual);
}

#[test]
fn the_ir_shows_physical_feedback_and_nothing_for_the_default() {
    let p = ok("task a: cartesian.pose { feedback physical }
         task b: cartesian.pose {}
         priority a > b");
    let text = taskc_lang::print::print_ir(&p);
    assert_eq!(text.matches("feedback    physical").count(), 1, "{text}");
    let json = serde_json::to_value(&p).unwrap();
    assert_eq!(json["tasks"][0]["feedback"], "physical");
    assert!(json["tasks"][1].get("feedback").is_none(), "{json}");
}

#[test]
fn format_then_parse_gives_the_same_ir() {
    let src = "use std::tiago
task wipe: cartesian.pose { axes world.xy, world.rxryrz source init gains D 80, K 1600 feedback   physical }
task rest: joint.position {feedback virtual}
priority wipe > rest
";
    let formatted = taskc_lang::fmt::format(src).expect("formats");
    assert!(formatted.contains("physical"), "{formatted}");
    let (a, da) = taskc_lang::compile(0, src);
    let (b, db) = taskc_lang::compile(0, &formatted);
    assert!(da.is_empty() && db.is_empty(), "{da:?} {db:?}");
    let (a, b) = (a.unwrap(), b.unwrap());
    let defs = |p: &Program| p.tasks.iter().map(Task::definition).collect::<Vec<_>>();
    assert_eq!(defs(&a), defs(&b));
    assert_eq!(taskc_lang::fmt::format(&formatted).unwrap(), formatted);
}
