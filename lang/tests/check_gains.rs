//! The checker on gains: signs, and stability and chatter against the control rate.

// Test helpers outside `#[test]` functions unwrap too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;

#[test]
fn negative_gain() {
    let src = "task a: cartesian.position { gains M 1, D -80 }";
    let d = diag(src, "task::ir::negative_gain");
    assert_eq!(text(src, &d), "-80");
    let src = "task a: cartesian.position { gains M -1 }";
    let d = diag(src, "task::ir::negative_gain");
    assert_eq!(text(src, &d), "-1");
    // M 0 is the thesis's velocity-controlled task (0, 80, 0): no diagnostic.
    let (program, diags) = compile(0, "task a: joint.position { gains M 0, D 80 }");
    assert!(diags.is_empty() && program.is_some(), "{diags:?}");
}

/// The gains diagnostics of `source` (unstable or chattering), with their severities.
fn gain_diags(source: &str) -> Vec<(String, Severity)> {
    let (_, diags) = compile(0, source);
    diags
        .iter()
        .filter(|d| d.code.ends_with("_gains"))
        .map(|d| (d.code.to_string(), d.severity))
        .collect()
}

#[test]
fn unstable_gains_at_the_rate() {
    // The user report: D·Δt = 4, K·Δt² = 4 at 500 Hz.
    let src = "task a: cartesian.position { gains M 1, D 2000, K 1e6 }\nrun { rate 500 Hz }";
    let d = diag(src, "task::ir::unstable_gains");
    assert_eq!(
        text(src, &d),
        "D 2000, K 1e6",
        "both gains, from one property"
    );
    assert!(d.message.contains("D·Δt = 4, K·Δt² = 4"), "{}", d.message);
    assert!(d.message.contains("spectral radius 6.464"), "{}", d.message);
    assert!(d.help.contains("D must be below 1000 1/s"), "{}", d.help);
    assert!(d.help.contains("1208 Hz or more"), "{}", d.help);
    // D within range, K too large for it: the bound on K.
    let src = "task a: cartesian.position { gains D 600, K 5e5 }";
    let d = diag(src, "task::ir::unstable_gains");
    assert!(
        d.help.contains("K must be below 400000 1/s^2"),
        "{}",
        d.help
    );
    // D 80 velocity-only at 25 Hz (D·Δt = 3.2) and 10 Hz (8).
    for (rate, dt) in [("25", "3.2"), ("10", "8")] {
        let src = format!("task a: joint.position {{ gains D 80 }}\nrun {{ rate {rate} Hz }}");
        let d = diag(&src, "task::ir::unstable_gains");
        assert_eq!(text(&src, &d), "D 80");
        assert!(
            d.message.contains(&format!("D·Δt = {dt},")),
            "{}",
            d.message
        );
        assert!(d.help.contains("41 Hz or more"), "{}", d.help);
    }
    // One axis of three: named, and only it.
    let src = "task a: cartesian.position { gains D [80, 80, 2000] }";
    let d = diag(src, "task::ir::unstable_gains");
    assert!(d.message.contains("D 2000 on z are"), "{}", d.message);
    assert_eq!(gain_diags(src).len(), 1);
    // A block's own gains: `gains.angular` K with the plain D points at the K.
    let src = "task a: cartesian.pose { gains D 80\n gains.angular K 2e6 }";
    let d = diag(src, "task::ir::unstable_gains");
    assert_eq!(text(src, &d), "K 2e6");
    assert!(d.message.contains("on rx, ry, rz"), "{}", d.message);
    // A template's gains are checked at the program's rate, at the task's header.
    let src = "use std::tasks\ntask h: hold_pose\nrun { rate 20 Hz }";
    let d = diag(src, "task::ir::unstable_gains");
    assert_eq!(text(src, &d), "task h: hold_pose");
    assert!(d.label.contains("template `hold_pose`"), "{}", d.label);
    // An invalid rate is reported once, and the gains are not checked against it.
    assert!(gain_diags("task a: joint.position { gains D 80 }\nrun { rate 0 Hz }").is_empty());
}

#[test]
fn chattering_gains_at_the_rate() {
    // D·Δt = 1.6: the velocity error flips sign every tick, and decays.
    let src = "task a: joint.position { gains D 80 }\nrun { rate 50 Hz }";
    let d = diag(src, "task::ir::chattering_gains");
    assert_eq!(d.severity, Severity::Warning);
    assert!(d.message.contains("root -0.6 flips"), "{}", d.message);
    assert!(d.help.contains("D at most 50 1/s"), "{}", d.help);
    assert!(d.help.contains("80 Hz or more"), "{}", d.help);
    // A complex pair turning more than 90° per tick.
    let src = "task a: cartesian.position { gains D 100, K 6e5 }";
    let d = diag(src, "task::ir::chattering_gains");
    assert!(d.message.contains("poles turn"), "{}", d.message);
    assert!(d.help.contains("K at most 450000 1/s^2"), "{}", d.help);
    // No warning: the thesis's gains at 500 Hz, a deadbeat velocity loop (D·Δt = 1), and
    // continuous-time under-damping (D² < 4K) that is slow next to the tick.
    for src in [
        "task a: cartesian.pose { gains M 1, D 80, K 300 }",
        "task a: joint.position { gains D 80 }",
        "task a: joint.position { gains D 80 }\nrun { rate 80 Hz }",
        "task a: cartesian.position { gains D 1, K 1e4 }",
        "task a: cartesian.position { gains K 10 }",
        "task a: cartesian.position {}",
    ] {
        assert!(gain_diags(src).is_empty(), "{src}: {:?}", gain_diags(src));
    }
    // Raising the rate clears the warning.
    let src = "task a: cartesian.position { gains D 100, K 6e5 }\nrun { rate 1 1/ms }";
    assert!(gain_diags(src).is_empty());
}
