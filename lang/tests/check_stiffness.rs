//! A force task's `stiffness` (`force.measured`) and `spring` (`force.indirect`): defaults, SI
//! values per block, the diagnostics of each mistake, templates, and format → parse → same IR.

// Test helpers outside `#[test]` functions unwrap too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;

fn stiffness_of(source: &str) -> Option<Stiffness> {
    ok(source).tasks[0].stiffness
}

#[test]
fn force_tasks_get_the_defaults_and_motion_tasks_none() {
    let p = ok("task a: force.indirect {}
         task b: force.measured {}
         task c: cartesian.pose {}
         task d: joint.position {}");
    assert_eq!(p.tasks[0].stiffness, Some(Stiffness::SPRING));
    assert_eq!(p.tasks[1].stiffness, Some(Stiffness::CONTACT));
    assert_eq!(p.tasks[2].stiffness, None);
    assert_eq!(p.tasks[3].stiffness, None);
    // Today's values: every run from before the properties existed is unchanged.
    assert_eq!(Stiffness::SPRING.rows(), [1000.0; 6]);
    assert_eq!(Stiffness::CONTACT.rows(), [1000.0; 6]);
}

#[test]
fn each_value_sets_the_block_its_unit_names() {
    let s = stiffness_of("task a: force.measured { stiffness 250 N/m }").unwrap();
    assert_eq!((s.force, s.torque), (250.0, 1000.0));
    let s = stiffness_of("task a: force.measured { stiffness 20 Nm/rad }").unwrap();
    assert_eq!((s.force, s.torque), (1000.0, 20.0));
    let s = stiffness_of("task a: force.measured { stiffness 20 Nm/rad, 5e4 N/m }").unwrap();
    assert_eq!((s.force, s.torque), (5e4, 20.0));
    let s =
        stiffness_of("task a: force.indirect { spring 2000 N/m, 50 Nm/rad, level 0.5 }").unwrap();
    assert_eq!(s.rows(), [2000.0, 2000.0, 2000.0, 50.0, 50.0, 50.0]);
    // The range's ends are allowed.
    let s = stiffness_of("task a: force.indirect { spring 1 N/m, 1e7 Nm/rad }").unwrap();
    assert_eq!((s.force, s.torque), (1.0, 1e7));
}

#[test]
fn the_property_of_the_other_type_names_the_right_one() {
    let src = "task a: force.indirect { stiffness 500 N/m }";
    let d = diag(src, "task::ir::property_does_not_fit");
    assert_eq!(text(src, &d), "stiffness 500 N/m");
    assert!(d.help.contains("`spring`"), "{}", d.help);
    let src = "task a: force.measured { spring 500 N/m }";
    let d = diag(src, "task::ir::property_does_not_fit");
    assert!(d.help.contains("`stiffness`"), "{}", d.help);
    let src = "task a: cartesian.position { spring 500 N/m }";
    let d = diag(src, "task::ir::property_does_not_fit");
    assert!(d.help.contains("only `force.indirect`"), "{}", d.help);
    let src = "task a: joint.position { stiffness 500 N/m }";
    let d = diag(src, "task::ir::property_does_not_fit");
    assert!(d.help.contains("only `force.measured`"), "{}", d.help);
}

#[test]
fn units_values_and_repeats_are_checked() {
    let src = "task a: force.measured { stiffness 500 }";
    let d = diag(src, "task::ir::missing_unit");
    assert_eq!(text(src, &d), "500");
    assert!(
        d.help.contains("`N/m`") && d.help.contains("`Nm/rad`"),
        "{}",
        d.help
    );
    let src = "task a: force.measured { stiffness 500 N }";
    let d = diag(src, "task::ir::wrong_unit");
    assert_eq!(text(src, &d), "N");
    diag(
        "task a: force.measured { stiffness [1, 2, 3] N/m }",
        "task::ir::dimension_mismatch",
    );
    for bad in ["0 N/m", "-5 N/m", "0.5 Nm/rad", "2e7 N/m"] {
        let src = format!("task a: force.indirect {{ spring {bad} }}");
        let d = diag(&src, "task::ir::out_of_range");
        assert_eq!(text(&src, &d), bad);
        assert!(d.message.contains("from 1 to 1e7"), "{}", d.message);
    }
    let src = "task a: force.indirect { spring 500 N/m, 600 N/m }";
    let d = diag(src, "task::ir::duplicate_property");
    assert_eq!(text(src, &d), "600 N/m");
    diag(
        "task a: force.indirect { spring 500 N/m  spring 600 N/m }",
        "task::ir::duplicate_property",
    );
}

#[test]
fn a_changed_stiffness_is_a_changed_definition() {
    let a = ok("task a: force.measured { stiffness 500 N/m }");
    let b = ok("task a: force.measured { stiffness 250 N/m }");
    let c = ok("task a: force.measured { stiffness 500 N/m, 1000 Nm/rad }");
    assert_ne!(a.tasks[0].definition(), b.tasks[0].definition());
    // Writing the default is the default.
    assert_eq!(a.tasks[0].definition(), c.tasks[0].definition());
}

#[test]
fn format_then_parse_gives_the_same_ir() {
    let src = "use std::tiago
task press: force.indirect { axes world.z source -1 N spring 2000 N/m,50 Nm/rad gains D 80 }
task feel: force.measured {stiffness 250 N/m}
priority press > feel
";
    let formatted = taskc_lang::fmt::format(src).expect("formats");
    assert!(
        formatted.contains("spring  2000 N/m, 50 Nm/rad")
            || formatted.contains("spring 2000 N/m, 50 Nm/rad"),
        "{formatted}"
    );
    assert!(formatted.contains("250 N/m"), "{formatted}");
    let (a, da) = taskc_lang::compile(0, src);
    let (b, db) = taskc_lang::compile(0, &formatted);
    assert!(da.is_empty() && db.is_empty(), "{da:?} {db:?}");
    let (a, b) = (a.unwrap(), b.unwrap());
    let defs = |p: &Program| p.tasks.iter().map(Task::definition).collect::<Vec<_>>();
    assert_eq!(defs(&a), defs(&b));
    assert_eq!(taskc_lang::fmt::format(&formatted).unwrap(), formatted);
}

#[test]
fn the_ir_text_shows_the_stiffness() {
    let p = ok("task press: force.indirect { spring 2000 N/m }
         task feel: force.measured { stiffness 250 N/m, 20 Nm/rad }");
    let text = taskc_lang::print::print_ir(&p);
    assert!(
        text.contains("spring      2000 N/m, 1000 N·m/rad"),
        "{text}"
    );
    assert!(text.contains("stiffness   250 N/m, 20 N·m/rad"), "{text}");
}

#[test]
fn a_broken_value_is_a_syntax_error_and_only_that() {
    let (_, diags) = compile(0, "task a: force.measured { stiffness N/m  gains D 80 }");
    assert!(!diags.is_empty());
    assert!(
        diags.iter().all(|d| d.code.starts_with("task::syntax::")),
        "{diags:?}"
    );
}
