//! Error recovery inside an item: a syntax error costs only its property (or its item), and
//! `compile` still reports every semantic error of the rest of the file, without the follow-on
//! errors of what the parser left out.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use taskc_lang::ast::Item;
use taskc_lang::{Diagnostic, compile, parse, render};

fn codes(diags: &[Diagnostic]) -> Vec<&'static str> {
    diags.iter().map(|d| d.code).collect()
}

/// The diagnostics of `source`, after checking they are in source order and give no program.
fn errors(source: &str) -> Vec<Diagnostic> {
    let (program, diags) = compile(0, source);
    assert!(program.is_none(), "a program from a broken file");
    let starts: Vec<u32> = diags.iter().map(|d| d.span.start).collect();
    assert!(starts.is_sorted(), "not in source order: {starts:?}");
    diags
}

#[test]
fn one_syntax_error_does_not_hide_the_semantic_errors() {
    let src = "use std::tiago
use std::nope
dmp grasp from \"grasp.json\"
dmp grasp from \"again.json\"
task reach: cartesian.position { axes world.xx  gains D -1  source fn(t) [1, 2 *] m }
task align: cartesian.orientation { frame hand  axes world.rxryrz }
task rest: joint.position { axes joints[arm_9_joint]  source dmp(nothing) }
task rest: joint.position { }
task far: cartesian.positon { }
task push: force.indirect { level 2 }
priority reach > align > rest > far > push > ghost
run { rate 5 m  objective best }
";
    let diags = errors(src);
    assert_eq!(
        codes(&diags),
        [
            "task::ir::unknown_module",
            "task::ir::duplicate_dmp",
            "task::ir::axes_do_not_fit",
            "task::ir::negative_gain",
            "task::syntax::unexpected",
            "task::ir::unknown_name",
            "task::ir::unknown_name",
            "task::ir::unknown_name",
            "task::ir::duplicate_task",
            "task::ir::unknown_task_type",
            "task::ir::soft_level_out_of_range",
            "task::ir::unknown_name",
            "task::ir::wrong_unit",
            "task::ir::unknown_name",
        ],
        "{}",
        render(&diags, "t.task", src)
    );
    // The syntax error is the one `parse` gives, message and span unchanged.
    let (_, syntax) = parse(0, src);
    assert_eq!(syntax.len(), 1);
    assert_eq!(diags[4], syntax[0]);
}

#[test]
fn a_broken_source_is_not_missing_and_leaves_the_task_checked() {
    // `source` broken: the task is kept without it and only the syntax error is reported.
    let src = "use std::tiago\ntask a: cartesian.position { axes world.xy  source fn(t) [t, ] m  gains D 80 }\n";
    let (file, _) = parse(0, src);
    let file = file.unwrap();
    let Some(Item::Task(t)) = file.items.get(1) else {
        panic!("the task is kept")
    };
    assert_eq!(t.props.len(), 2);
    assert_eq!(t.broken.len(), 1);
    assert_eq!(t.broken[0].key, "source");
    assert_eq!(
        &src[t.broken[0].span.start as usize..t.broken[0].span.end as usize],
        "source fn(t) [t, ] m"
    );
    assert_eq!(codes(&errors(src)), ["task::syntax::unexpected"]);
    // Its other properties are still checked.
    let src = "use std::tiago\ntask a: cartesian.position { axes world.xy  source fn(t) [t, ] m  gains D -80 }\n";
    assert_eq!(
        codes(&errors(src)),
        ["task::syntax::unexpected", "task::ir::negative_gain"]
    );
}

#[test]
fn values_are_not_checked_against_the_defaults_of_a_broken_property() {
    // With `axes` broken, the two-valued source and gains are not held against the default
    // three axes.
    let src = "use std::tiago\ntask a: cartesian.position { axes world.q  source [1, 2] m  gains D [80, 80] }\n";
    assert_eq!(codes(&errors(src)), ["task::syntax::unexpected"]);
    // The same values with no `axes` at all do not fit.
    let src = "use std::tiago\ntask a: cartesian.position { source [1, 2] m  gains D [80, 80] }\n";
    let (_, diags) = compile(0, src);
    assert!(diags.iter().any(|d| d.is_error()), "{diags:?}");
}

#[test]
fn a_broken_robot_property_is_not_reported_missing() {
    let src = "robot r {\n  model \"r.urdf\"\n  base base_link\n  joints [a, b\n  frame ee: tool\n}\ntask t: joint.position { axes joints[a] }\n";
    let diags = errors(src);
    // Not `missing_robot_property` for `joints`, nor `unknown_name` for the joint `a`.
    assert_eq!(
        codes(&diags),
        ["task::syntax::unexpected"],
        "{}",
        render(&diags, "r.task", src)
    );
    // A misspelled property keyword may be any property: none is reported missing.
    let src = "robot r {\n  model \"r.urdf\"\n  bse base_link\n  joints [a]\n}\n";
    assert_eq!(codes(&errors(src)), ["task::syntax::unexpected"]);
    // Without the property at all, it is missing.
    let src = "robot r {\n  model \"r.urdf\"\n  joints [a]\n}\n";
    let (_, diags) = compile(0, src);
    assert_eq!(codes(&diags), ["task::ir::missing_robot_property"]);
}

#[test]
fn names_a_dropped_item_declares_are_not_unknown() {
    // `task b` has no colon: the whole item is dropped, but `b` is not an unknown task.
    let src = "use std::tiago\ntask a: joint.position {}\ntask b joint.position {}\ndmp g from\ntask c: joint.position { source dmp(g) }\npriority a > b > c > d\n";
    let diags = errors(src);
    assert_eq!(
        codes(&diags),
        [
            "task::syntax::unexpected",
            "task::syntax::unexpected",
            "task::ir::unknown_name",
        ],
        "{}",
        render(&diags, "t.task", src)
    );
    assert!(diags[2].message.contains("`d`"), "{}", diags[2].message);
    let (file, _) = parse(0, src);
    assert_eq!(file.unwrap().dropped.len(), 2);
}

#[test]
fn a_dropped_use_or_priority_hides_what_its_absence_causes() {
    // The only `use` is broken: no `no_robot`, no unknown joint, no unknown template.
    let src = "use std::tiago::\ntask a: joint.position { axes joints[arm_9_joint] }\ntask b: hold_pose\n";
    assert_eq!(codes(&errors(src)), ["task::syntax::unexpected"]);
    // A misspelled item keyword may have been a `priority`: no unprioritized task.
    let src = "use std::tiago\ntask a: joint.position {}\ntask b: joint.position {}\npriority a > b\nprioriy b > c\ntask c: joint.position {}\n";
    let diags = errors(src);
    assert_eq!(
        codes(&diags),
        ["task::syntax::unexpected"],
        "{}",
        render(&diags, "t.task", src)
    );
    // Written correctly but without `c`, the chain leaves `c` out.
    let src =
        "use std::tiago\ntask a: joint.position {}\ntask c: joint.position {}\npriority a > b\n";
    let (_, diags) = compile(0, src);
    assert_eq!(
        codes(&diags),
        ["task::ir::unprioritized_task", "task::ir::unknown_name"]
    );
}

#[test]
fn several_broken_properties_of_one_item_give_one_diagnostic_each() {
    let src = "use std::tiago\ntask a: cartesian.position {\n  axes world.xyz\n  source fn(t) [1 +, 2, 3] m\n  gains D\n  bound velocity -1 m/s ..\n  level 0.5\n}\n";
    let (file, diags) = parse(0, src);
    let lines: Vec<usize> = diags
        .iter()
        .map(|d| taskc_lang::line_col(src, d.span.start).0)
        .collect();
    assert_eq!(lines, [4, 6, 7], "{}", render(&diags, "t.task", src));
    let Some(Item::Task(t)) = file.unwrap().items.get(1).cloned() else {
        panic!("the task is kept")
    };
    let keys: Vec<&str> = t.broken.iter().map(|b| b.key.as_str()).collect();
    assert_eq!(keys, ["source", "gains", "bound"]);
    assert_eq!(t.props.len(), 2, "{:?}", t.props);
}
