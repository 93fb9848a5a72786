//! Unit tests of the layout and of comments.

use super::format;

fn fmt(source: &str) -> String {
    match format(source) {
        Ok(text) => text,
        Err(diags) => panic!("not formatted: {diags:?}"),
    }
}

#[test]
fn items_properties_and_expressions_get_the_canonical_layout() {
    let source = "use std::tiago\nuse std::extra\ntask a: joint.position { source fn(t) 2*pi*t/5+(t) rad gains D 80 }\npriority a>b\n";
    let expected = "use std::tiago\nuse std::extra\n\ntask a: joint.position {\n    source  fn(t) 2 * pi * t / 5 + t rad\n    gains   D 80\n}\n\npriority a > b\n";
    assert_eq!(fmt(source), expected);
    assert_eq!(fmt(expected), expected);
}

#[test]
fn parentheses_the_tree_needs_are_kept() {
    let source =
        "task a: joint.position { source fn(t) (-t)^2 - (t - 1) / (2 * (t + 1)) + 2^-t rad }\n";
    let out = fmt(source);
    assert!(
        out.contains("fn(t) (-t) ^ 2 - (t - 1) / (2 * (t + 1)) + 2 ^ (-t) rad"),
        "{out}"
    );
}

#[test]
fn comments_are_kept_once() {
    let source = "// a\ntask a: joint.position { // b\n  source zero /* c */\n  // d\n}\n// e\n";
    let out = fmt(source);
    assert_eq!(
        out,
        "// a\ntask a: joint.position {  // b\n    source  zero  /* c */\n    // d\n}\n// e\n"
    );
    assert_eq!(fmt(&out), out);
}

#[test]
fn a_syntax_error_is_returned_not_formatted() {
    assert!(format("task a: joint.position { gains D }\n").is_err());
}
