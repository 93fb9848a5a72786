//! `robot` items → [`RobotProfile`], and the choice of the program's one robot.
//!
//! A robot comes from a `use` of a standard-library module that declares one (`use
//! std::tiago`) or from a `robot` item of the file itself. Exactly one is needed: none is
//! `task::ir::no_robot`, a second one `task::ir::two_robots` (the first is kept).

use crate::ast::{self, RobotPropKind};
use crate::{Diagnostic, RobotProfile, Span};

/// Lowers one `robot` item. Always returns a profile (possibly incomplete), so a caller that
/// ignores the diagnostics never panics; the profile is right when `diags` gained no error.
/// `in_stdlib` says whether the item is a standard-library module's (its model path is then
/// relative to `stdlib/`).
pub(crate) fn lower(
    decl: &ast::RobotDecl,
    in_stdlib: bool,
    diags: &mut Vec<Diagnostic>,
) -> RobotProfile {
    let mut profile = RobotProfile {
        name: decl.name.name.clone(),
        model: String::new(),
        model_in_stdlib: in_stdlib,
        base: String::new(),
        joints: Vec::new(),
        frames: Vec::new(),
        frame_links: Vec::new(),
        home: Vec::new(),
    };
    let mut seen: Vec<&str> = Vec::new();
    let mut home: Option<&ast::Vector> = None;
    for prop in &decl.props {
        let key = prop.kind.keyword();
        // `frame` repeats (one per frame); every other property is given once.
        if key != "frame" && seen.contains(&key) {
            diags.push(duplicate_property(key, prop.keyword_span));
            continue;
        }
        seen.push(key);
        match &prop.kind {
            RobotPropKind::Model(path) => profile.model = path.value.clone(),
            RobotPropKind::Base(link) => profile.base = link.name.clone(),
            RobotPropKind::Joints(joints) => {
                for j in joints {
                    if profile.joints.contains(&j.name) {
                        diags.push(
                            Diagnostic::error(
                                "task::ir::duplicate_joint",
                                format!("the joint `{}` is listed twice", j.name),
                                j.span,
                            )
                            .with_label("listed again here")
                            .with_help("list each actuated joint once, in the order of q"),
                        );
                    } else {
                        profile.joints.push(j.name.clone());
                    }
                }
            }
            RobotPropKind::Frame { name, link } => {
                if profile.frames.contains(&name.name) {
                    diags.push(
                        Diagnostic::error(
                            "task::ir::duplicate_frame",
                            format!("the frame `{}` is declared twice", name.name),
                            name.span,
                        )
                        .with_label("declared again here")
                        .with_help("give each frame its own name; tasks refer to frames by name"),
                    );
                } else {
                    profile.frames.push(name.name.clone());
                    profile.frame_links.push(link.name.clone());
                }
            }
            RobotPropKind::Home(v) => home = Some(v),
        }
    }
    let broken = |key: &str| ast::any_may_be(&decl.broken, key, &ast::ROBOT_KEYWORDS);
    for (key, what) in [
        ("model", "`model \"FILE.urdf\"`"),
        ("base", "`base LINK`"),
        ("joints", "`joints [a, b, …]`"),
    ] {
        // A property written but broken is reported by the parser, not as missing.
        if !seen.contains(&key) && !broken(key) {
            diags.push(
                Diagnostic::error(
                    "task::ir::missing_robot_property",
                    format!("the robot `{}` has no `{key}`", decl.name.name),
                    decl.name.span,
                )
                .with_label(format!("no `{key}`"))
                .with_help(format!("add {what} to the robot's body")),
            );
        }
    }
    let n = profile.joints.len();
    profile.home = match home {
        None => vec![0.0; n],
        Some(v) if v.elements.len() == n => v.elements.iter().map(|x| x.value).collect(),
        // With the joints broken their number is not known.
        Some(_) if broken("joints") => vec![0.0; n],
        Some(v) => {
            diags.push(
                Diagnostic::error(
                    "task::ir::home_length",
                    format!(
                        "the home posture has {} values, but the robot has {n} joints",
                        v.elements.len()
                    ),
                    v.span,
                )
                .with_label(format!("{} values", v.elements.len()))
                .with_help(format!(
                    "give one value per joint, {n} in all, in joint order"
                )),
            );
            vec![0.0; n]
        }
    };
    profile
}

/// The span of each frame of `profile` (lowered from `decl`): its first `frame` property.
pub(crate) fn frame_spans(decl: &ast::RobotDecl, profile: &RobotProfile) -> Vec<Span> {
    profile
        .frames
        .iter()
        .map(|f| {
            decl.props
                .iter()
                .find(|p| matches!(&p.kind, RobotPropKind::Frame { name, .. } if name.name == *f))
                .map_or(decl.name.span, |p| p.span)
        })
        .collect()
}

fn duplicate_property(key: &str, span: Span) -> Diagnostic {
    Diagnostic::error(
        "task::ir::duplicate_property",
        format!("`{key}` is given twice"),
        span,
    )
    .with_label("given again here")
    .with_help(format!("keep one `{key}` and delete the other"))
}

/// `task::ir::two_robots` at `span`, where a second robot is selected.
pub(crate) fn two_robots(first: &str, second: &str, span: Span) -> Diagnostic {
    Diagnostic::error(
        "task::ir::two_robots",
        format!("a second robot `{second}`: this program already controls `{first}`"),
        span,
    )
    .with_label("a second robot")
    .with_help("a program controls one robot: keep one `use` of a robot module or one `robot` item")
}

/// `task::ir::no_robot` at `span`.
pub(crate) fn no_robot(span: Span) -> Diagnostic {
    Diagnostic::error("task::ir::no_robot", "this program names no robot", span)
        .with_label("no robot for these tasks")
        .with_help("add `use std::tiago` at the top (or declare a `robot` item)")
}
