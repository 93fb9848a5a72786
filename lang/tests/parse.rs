//! `taskc_lang::parse` from the outside: the full example, recovery over broken items,
//! malformed and hostile inputs, and random mutations of the example.

// Test helpers outside `#[test]` functions unwrap too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use taskc_lang::ast::*;
use taskc_lang::{line_col, parse, render};

/// The full example of the syntax (shared by the parse and check tests).
const EXAMPLE: &str = include_str!("fixtures/full_example.task");

fn ok(source: &str) -> File {
    let (file, diags) = parse(0, source);
    assert!(diags.is_empty(), "{}", render(&diags, "t.task", source));
    file.expect("an AST")
}

fn text(source: &str, span: taskc_lang::Span) -> &str {
    &source[span.start as usize..span.end as usize]
}

fn scalar(q: &Quantity) -> (f64, Option<&str>) {
    match &q.value {
        QuantityValue::Scalar(n) => (n.value, q.unit.as_ref().map(|u| u.text.as_str())),
        QuantityValue::Vector(_) => panic!("not a scalar: {q:?}"),
    }
}

fn vector(q: &Quantity) -> (Vec<f64>, Option<&str>) {
    match &q.value {
        QuantityValue::Vector(v) => (
            v.elements.iter().map(|n| n.value).collect(),
            q.unit.as_ref().map(|u| u.text.as_str()),
        ),
        QuantityValue::Scalar(_) => panic!("not a vector: {q:?}"),
    }
}

fn gains(g: &Gains) -> Vec<(GainName, f64)> {
    g.gains
        .iter()
        .map(|g| (g.name, scalar(&g.value).0))
        .collect()
}

fn args(args: &[Arg]) -> Vec<(&str, f64, Option<&str>)> {
    args.iter()
        .map(|a| {
            let (v, u) = scalar(&a.value);
            (a.key.name.as_str(), v, u)
        })
        .collect()
}

#[test]
fn the_full_example_parses_to_the_expected_structure() {
    let file = ok(EXAMPLE);
    assert_eq!(file.items.len(), 9);

    let Item::Use(u) = &file.items[0] else {
        panic!("use")
    };
    let path: Vec<_> = u.path.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(path, ["std", "tiago"]);
    assert_eq!(text(EXAMPLE, u.span), "use std::tiago");

    let Item::Dmp(d) = &file.items[1] else {
        panic!("dmp")
    };
    assert_eq!(d.name.name, "grasp");
    assert_eq!(d.path.value, "demos/grasp.dmp.json");

    // task reach
    let Item::Task(reach) = &file.items[2] else {
        panic!("reach")
    };
    assert_eq!(reach.name.name, "reach");
    assert_eq!(reach.base, TaskBase::Type(TaskKind::CartesianPosition));
    assert_eq!(text(EXAMPLE, reach.base_span), "cartesian.position");
    let kw: Vec<_> = reach.props.iter().map(|p| p.kind.keyword()).collect();
    assert_eq!(
        kw,
        [
            "frame", "axes", "source", "gains", "gains", "bound", "bound", "limits", "level"
        ]
    );
    assert!(
        text(EXAMPLE, reach.span).starts_with("task reach")
            && text(EXAMPLE, reach.span).ends_with('}')
    );
    let p = &reach.props;
    assert!(matches!(&p[0].kind, PropKind::Frame(f) if f.name == "ee"));
    assert_eq!(text(EXAMPLE, p[0].keyword_span), "frame");
    let PropKind::Axes(axes) = &p[1].kind else {
        panic!("axes")
    };
    assert_eq!(
        axes[0].kind,
        AxesKind::Cartesian {
            frame: AxisFrame::World,
            components: vec![Axis::X, Axis::Y, Axis::Z]
        }
    );
    assert_eq!(text(EXAMPLE, axes[0].span), "world.xyz");
    let PropKind::Source(src) = &p[2].kind else {
        panic!("source")
    };
    let SourceKind::DmpMpc { dmp, args: a } = &src.kind else {
        panic!("dmp_mpc")
    };
    assert_eq!(dmp.name.name, "grasp");
    assert_eq!(dmp.part.as_ref().map(|i| i.name.as_str()), Some("position"));
    assert_eq!(
        args(a),
        [("horizon", 10.0, None), ("step", 50.0, Some("ms"))]
    );
    assert_eq!(
        text(EXAMPLE, src.span),
        "dmp_mpc(grasp.position, horizon: 10, step: 50 ms)"
    );
    let PropKind::Gains(g) = &p[3].kind else {
        panic!("gains")
    };
    assert_eq!(g.block, None);
    assert_eq!(
        gains(g),
        [
            (GainName::M, 1.0),
            (GainName::D, 80.0),
            (GainName::K, 300.0)
        ]
    );
    let PropKind::Gains(g) = &p[4].kind else {
        panic!("gains.angular")
    };
    assert_eq!(g.block, Some(GainBlock::Angular));
    assert_eq!(gains(g).len(), 3);
    let PropKind::Bound(b) = &p[5].kind else {
        panic!("bound")
    };
    assert_eq!(b.kind, BoundKind::Position);
    assert_eq!(vector(&b.low), (vec![-0.15, -3.0, -1.5], Some("m")));
    assert_eq!(vector(&b.high), (vec![3.0, 3.0, 3.0], Some("m")));
    let PropKind::Bound(b) = &p[6].kind else {
        panic!("bound")
    };
    assert_eq!(b.kind, BoundKind::Velocity);
    assert_eq!(scalar(&b.low), (-0.5, Some("m/s")));
    assert_eq!(scalar(&b.high), (0.5, Some("m/s")));
    assert!(matches!(&p[7].kind, PropKind::Limits(l) if l.kind == LimitKind::Joints));
    assert!(matches!(&p[8].kind, PropKind::Level(n) if n.value == 0.3));

    // task align (one line)
    let Item::Task(align) = &file.items[3] else {
        panic!("align")
    };
    assert_eq!(
        (align.name.name.as_str(), align.base.clone()),
        ("align", TaskBase::Type(TaskKind::CartesianOrientation))
    );
    let PropKind::Axes(axes) = &align.props[0].kind else {
        panic!("axes")
    };
    assert_eq!(
        axes[0].kind,
        AxesKind::Cartesian {
            frame: AxisFrame::World,
            components: vec![Axis::Rx, Axis::Ry, Axis::Rz]
        }
    );
    let PropKind::Source(src) = &align.props[1].kind else {
        panic!("source")
    };
    let SourceKind::Dmp(r) = &src.kind else {
        panic!("dmp")
    };
    assert_eq!(
        (
            r.name.name.as_str(),
            r.part.as_ref().map(|p| p.name.as_str())
        ),
        ("grasp", Some("orientation"))
    );
    let PropKind::Gains(g) = &align.props[2].kind else {
        panic!("gains")
    };
    assert_eq!(
        gains(g),
        [
            (GainName::M, 1.0),
            (GainName::D, 80.0),
            (GainName::K, 300.0)
        ]
    );

    // task rest
    let Item::Task(rest) = &file.items[4] else {
        panic!("rest")
    };
    assert_eq!(rest.base, TaskBase::Type(TaskKind::JointPosition));
    assert!(matches!(&rest.props[0].kind, PropKind::Axes(a) if a[0].kind == AxesKind::AllJoints));
    assert!(matches!(&rest.props[1].kind, PropKind::Source(s) if s.kind == SourceKind::Zero));
    assert!(matches!(&rest.props[2].kind, PropKind::Gains(g) if gains(g) == [(GainName::D, 80.0)]));
    assert!(matches!(&rest.props[3].kind, PropKind::Limits(_)));

    // priorities
    let Item::Priority(PriorityStmt::Chain { tasks, span }) = &file.items[5] else {
        panic!("chain")
    };
    let names: Vec<_> = tasks.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["reach", "align", "rest"]);
    assert_eq!(text(EXAMPLE, *span), "priority reach > align > rest");
    let Item::Priority(PriorityStmt::Soft {
        high, low, level, ..
    }) = &file.items[6]
    else {
        panic!("soft")
    };
    assert_eq!(
        (high.name.as_str(), low.name.as_str(), level.value),
        ("reach", "align", 0.5)
    );
    let Item::Priority(PriorityStmt::Matrix { rows, .. }) = &file.items[7] else {
        panic!("matrix")
    };
    let rows: Vec<_> = rows
        .iter()
        .map(|r| {
            (
                r.task.name.as_str(),
                r.entries
                    .elements
                    .iter()
                    .map(|n| n.value)
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    assert_eq!(
        rows,
        [
            ("reach", vec![0.0, 0.0, 0.0]),
            ("align", vec![1.0, 0.0, 0.0]),
            ("rest", vec![1.0, 1.0, 0.0])
        ]
    );

    // run
    let Item::Run(run) = &file.items[8] else {
        panic!("run")
    };
    let [rate, duration, phase, law] = run.settings.as_slice() else {
        panic!("four settings")
    };
    assert!(matches!(&rate.kind, RunSettingKind::Rate(q) if scalar(q) == (500.0, Some("Hz"))));
    assert!(
        matches!(&duration.kind, RunSettingKind::Duration(q) if scalar(q) == (10.0, Some("s")))
    );
    let RunSettingKind::Phase(phase) = &phase.kind else {
        panic!("phase")
    };
    assert_eq!(phase.name.name, "linear");
    assert_eq!(args(&phase.args), [("tau", 6.0, Some("s"))]);
    let RunSettingKind::DurationLaw(law) = &law.kind else {
        panic!("duration_law")
    };
    assert_eq!(law.name.name, "stretch");
    assert_eq!(
        args(&law.args),
        [
            ("gain", 2.0, None),
            ("threshold", 0.01, None),
            ("relax", 1.0, None),
            ("max_factor", 3.0, None)
        ]
    );

    // comments: the side table has every one of them, in order
    assert_eq!(file.comments.len(), 17);
    assert_eq!(
        file.comments[0].text,
        " line comments and /* block comments */"
    );
    let block = file
        .comments
        .iter()
        .find(|c| c.kind == CommentKind::Block)
        .expect("block");
    assert_eq!(
        text(EXAMPLE, block.span),
        "/* a block comment\n   over two lines */"
    );
}

#[test]
fn other_sources_of_the_thesis_tables() {
    let src = "task kt: cartesian.pose { axes world.xyz, world.rxryrz  source ft_sensor  gains D 80 }\n\
task push: force.indirect { axes frame.z  source -1 N  gains M 1, D 80, K 300 }\n\
task wipe: cartesian.pose {\n\
    axes world.xyz, world.rxryrz\n\
    source position: fn(t) [0.6 + 0.1*cos(2*pi*t/5), 0.1*sin(2*pi*t/5), 0.8] m, orientation: init\n\
    gains.linear D 80\n\
    gains.angular M 1, D 80, K 300\n\
}\n\
task pick: cartesian.position { source object(cube_A, offset: [0, 0, 0.1] m) }\n\
task hold: cartesian.position { source [0.5, 0, 0.8] m }\n\
task some: joint.position { axes joints[torso_lift_joint, arm_1_joint]  source init }\n\
task sense: force.measured { axes frame.rxry  source fn(t) 0.1 * t Nm }\n\
run { phase second_order(alpha: 25, tau: 6 s)  duration_law constant }\n";
    let file = ok(src);
    let sources: Vec<&SourceKind> = file
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Task(t) => t.props.iter().find_map(|p| match &p.kind {
                PropKind::Source(s) => Some(&s.kind),
                _ => None,
            }),
            _ => None,
        })
        .collect();
    assert_eq!(sources.len(), 7);
    assert_eq!(sources[0], &SourceKind::FtSensor(Vec::new()));
    let SourceKind::Constant(c) = sources[1] else {
        panic!("constant")
    };
    assert_eq!(scalar(c), (-1.0, Some("N")));
    let SourceKind::Blocks(blocks) = sources[2] else {
        panic!("blocks")
    };
    assert_eq!(blocks.len(), 2);
    assert_eq!(blocks[0].block, Block::Position);
    let SourceKind::Function(f) = &blocks[0].source.kind else {
        panic!("fn")
    };
    assert_eq!(f.param.name, "t");
    assert!(matches!(&f.body, FnBody::Vector(v) if v.len() == 3));
    assert_eq!(f.unit.as_ref().map(|u| u.text.as_str()), Some("m"));
    assert_eq!(
        (blocks[1].block, &blocks[1].source.kind),
        (Block::Orientation, &SourceKind::Init)
    );
    let SourceKind::Object { name, args: a } = sources[3] else {
        panic!("object")
    };
    assert_eq!(name.name, "cube_A");
    assert_eq!(a[0].key.name, "offset");
    assert_eq!(vector(&a[0].value), (vec![0.0, 0.0, 0.1], Some("m")));
    let SourceKind::Constant(c) = sources[4] else {
        panic!("vector constant")
    };
    assert_eq!(vector(c), (vec![0.5, 0.0, 0.8], Some("m")));
    assert_eq!(sources[5], &SourceKind::Init);
    let SourceKind::Function(f) = sources[6] else {
        panic!("scalar fn")
    };
    assert!(matches!(&f.body, FnBody::Scalar(_)));
    assert_eq!(f.unit.as_ref().map(|u| u.text.as_str()), Some("Nm"));

    let Item::Task(push) = &file.items[1] else {
        panic!()
    };
    assert!(matches!(&push.props[0].kind, PropKind::Axes(a)
        if a[0].kind == AxesKind::Cartesian { frame: AxisFrame::Task, components: vec![Axis::Z] }));
    let Item::Task(some) = &file.items[5] else {
        panic!()
    };
    let PropKind::Axes(a) = &some.props[0].kind else {
        panic!()
    };
    let AxesKind::Joints(joints) = &a[0].kind else {
        panic!()
    };
    let joints: Vec<_> = joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(joints, ["torso_lift_joint", "arm_1_joint"]);
    let Item::Task(wipe) = &file.items[2] else {
        panic!()
    };
    let blocks: Vec<_> = wipe
        .props
        .iter()
        .filter_map(|p| match &p.kind {
            PropKind::Gains(g) => Some(g.block),
            _ => None,
        })
        .collect();
    assert_eq!(blocks, [Some(GainBlock::Linear), Some(GainBlock::Angular)]);
}

#[test]
fn duplicate_properties_are_kept_for_checking() {
    let file = ok("task a: joint.position { source zero source init frame ee frame ee }");
    let Item::Task(t) = &file.items[0] else {
        panic!()
    };
    assert_eq!(t.props.len(), 4);
    assert_ne!(t.props[0].span, t.props[1].span);
}

#[test]
fn three_broken_properties_give_three_diagnostics_and_keep_their_items() {
    let src = "use std::tiago\n\
task reach: cartesian.position {\n\
    axes world.q\n\
}\n\
task align: cartesian.orientation { axes world.rxryrz }\n\
task rest: joint.position {\n\
    gains D\n\
}\n\
priority reach > align\n\
run { rate 500 Hz duration 10 furlongs phase }\n";
    let (file, diags) = parse(7, src);
    let file = file.expect("an AST");
    // Every item is kept, without its broken property, which is recorded.
    let kinds: Vec<_> = file
        .items
        .iter()
        .map(|i| match i {
            Item::Use(_) => "use".to_string(),
            Item::Task(t) => format!("task {} {}/{}", t.name.name, t.props.len(), keys(&t.broken)),
            Item::Priority(_) => "priority".to_string(),
            Item::Run(r) => format!("run {}/{}", r.settings.len(), keys(&r.broken)),
            other => format!("{other:?}"),
        })
        .collect();
    assert_eq!(
        kinds,
        [
            "use",
            "task reach 0/axes",
            "task align 1/",
            "task rest 0/gains",
            "priority",
            "run 2/phase"
        ]
    );
    assert!(file.dropped.is_empty());
    assert!(!file.is_complete());
    let at: Vec<_> = diags
        .iter()
        .map(|d| (d.code, line_col(src, d.span.start), d.span.file))
        .collect();
    // The run block is kept, so its unknown unit is reported too.
    assert_eq!(
        at,
        [
            ("task::syntax::unexpected", (3, 12), 7),
            ("task::syntax::unexpected", (8, 1), 7),
            ("task::syntax::unknown_unit", (10, 31), 7),
            ("task::syntax::unexpected", (10, 46), 7),
        ]
    );
    assert!(
        diags[0].message.contains("axis components"),
        "{}",
        diags[0].message
    );
    assert!(diags[1].message.contains("a value"), "{}", diags[1].message);
    assert!(diags[3].message.contains("a law"), "{}", diags[3].message);
    let rendered = render(&diags, "three.task", src);
    assert_eq!(rendered.matches("error[").count(), 4);
    assert!(rendered.contains(" --> three.task:3:12\n"), "{rendered}");
}

/// The keys of broken properties, joined by `,`.
fn keys(broken: &[taskc_lang::ast::Broken]) -> String {
    let keys: Vec<&str> = broken.iter().map(|b| b.key.as_str()).collect();
    keys.join(",")
}

#[test]
fn syntax_errors_read_in_the_users_words() {
    let src = "task a: joint.position {\n  axes joints.all\n";
    let (_, diags) = parse(0, src);
    assert_eq!(
        render(&diags, "a.task", src),
        "error[task::syntax::unexpected]: expected `}`, `,` or a property (`frame`, `axes`, \
         `source`, `gains`, `bound`, `limits`, `level`, `stiffness`, `spring` or `feedback`), found the \
         end of the file\n \
         --> a.task:2:18\n  \
         |\n\
         2 |   axes joints.all\n  \
         |                  ^ missing here\n  \
         |\n  \
         = help: close the block with `}` before the item ends\n"
    );
}

#[test]
fn a_thousand_tasks_parse_one_item_each() {
    let mut src = String::from("use std::tiago\n");
    for i in 0..1000 {
        src.push_str(&format!(
            "task t{i}: joint.position {{\n    axes joints.all\n    source zero\n    gains D {i}\n}}\n"
        ));
    }
    let names: Vec<String> = (0..1000).map(|i| format!("t{i}")).collect();
    src.push_str(&format!("priority {}\n", names.join(" > ")));
    let file = ok(&src);
    assert_eq!(file.items.len(), 1002);
    let Item::Priority(PriorityStmt::Chain { tasks, .. }) = &file.items[1001] else {
        panic!()
    };
    assert_eq!(tasks.len(), 1000);
    let Item::Task(last) = &file.items[1000] else {
        panic!()
    };
    assert_eq!(last.name.name, "t999");
}

#[test]
fn robot_items_and_tasks_on_templates() {
    let src = "robot arm {\n    model \"arm.urdf\"\n    base base_link\n    joints [a, b]\n    frame ee: tool\n    home [0, 1.5]\n}\ntask rest: posture_damping // c\ntask soft: posture_damping { gains D 40 }\ntask typo: joint.positon {}\n";
    let file = ok(src);
    let Item::Robot(r) = &file.items[0] else {
        panic!("robot")
    };
    assert_eq!(r.name.name, "arm");
    let keys: Vec<&str> = r.props.iter().map(|p| p.kind.keyword()).collect();
    assert_eq!(keys, ["model", "base", "joints", "frame", "home"]);
    match &r.props[4].kind {
        RobotPropKind::Home(v) => assert_eq!(text(src, v.span), "[0, 1.5]"),
        other => panic!("{other:?}"),
    }
    match &r.props[3].kind {
        RobotPropKind::Frame { name, link } => {
            assert_eq!((&*name.name, &*link.name), ("ee", "tool"))
        }
        other => panic!("{other:?}"),
    }
    let Item::Task(rest) = &file.items[1] else {
        panic!("rest")
    };
    assert!(matches!(&rest.base, TaskBase::Template(id) if id.name == "posture_damping"));
    assert!(!rest.body && rest.props.is_empty());
    assert_eq!(
        text(src, rest.span),
        "task rest: posture_damping",
        "no trailing space or comment"
    );
    let Item::Task(soft) = &file.items[2] else {
        panic!("soft")
    };
    assert!(soft.body && soft.props.len() == 1);
    let Item::Task(typo) = &file.items[3] else {
        panic!("typo")
    };
    assert!(matches!(&typo.base, TaskBase::Template(id) if id.name == "joint.positon"));
    // `robot` is reserved and starts an item.
    let (_, diags) = parse(0, "task robot: joint.position {}");
    assert_eq!(diags[0].code, "task::syntax::keyword_as_name");
}
