//! Unit tests of the parser: expressions, units, recovery details.

use crate::ast::*;
use crate::parse;

/// An expression as an S-expression: `(+ 1 (* 2 (^ t 2)))`.
fn sexp(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number(v) => format!("{v}"),
        ExprKind::Name(n) => n.clone(),
        ExprKind::Neg(x) => format!("(neg {})", sexp(x)),
        ExprKind::Binary { op, lhs, rhs } => {
            let op = match op {
                BinOp::Add => "+",
                BinOp::Sub => "-",
                BinOp::Mul => "*",
                BinOp::Div => "/",
                BinOp::Pow => "^",
            };
            format!("({op} {} {})", sexp(lhs), sexp(rhs))
        }
        ExprKind::Call { func, arg } => format!("({} {})", func.name, sexp(arg)),
    }
}

/// The scalar body of `task a: joint.position { source fn(t) BODY }`.
fn body(expr: &str) -> (Expr, Vec<crate::Diagnostic>) {
    let src = format!("task a: joint.position {{ source fn(t) {expr} rad }}");
    let (file, diags) = parse(0, &src);
    let file = file.expect("an AST");
    let Some(Item::Task(task)) = file.items.first() else {
        panic!("no task in {src:?}: {diags:?}");
    };
    let PropKind::Source(Source {
        kind: SourceKind::Function(f),
        ..
    }) = &task.props[0].kind
    else {
        panic!("not a function source");
    };
    let FnBody::Scalar(e) = &f.body else {
        panic!("not scalar");
    };
    (e.clone(), diags)
}

fn expr(text: &str) -> String {
    let (e, diags) = body(text);
    assert!(diags.is_empty(), "{text}: {diags:?}");
    sexp(&e)
}

#[test]
fn precedence_of_operators() {
    assert_eq!(expr("1 + 2*t^2"), "(+ 1 (* 2 (^ t 2)))");
    assert_eq!(expr("-t^2"), "(neg (^ t 2))");
    assert_eq!(expr("-2^2"), "(neg (^ 2 2))");
    assert_eq!(expr("sin(2*pi*t)"), "(sin (* (* 2 pi) t))");
    assert_eq!(expr("1 - 2 - 3"), "(- (- 1 2) 3)");
    assert_eq!(expr("8 / 4 / 2"), "(/ (/ 8 4) 2)");
    assert_eq!(expr("2^3^2"), "(^ 2 (^ 3 2))");
    assert_eq!(expr("2^-t"), "(^ 2 (neg t))");
    assert_eq!(expr("-2*t"), "(* (neg 2) t)");
    assert_eq!(expr("(1 + 2) * t"), "(* (+ 1 2) t)");
    assert_eq!(expr("t - -1"), "(- t (neg 1))");
    assert_eq!(expr("1e-3 * t"), "(* 0.001 t)");
    assert_eq!(
        expr("0.6 + 0.1*cos(2*pi*t/5)"),
        "(+ 0.6 (* 0.1 (cos (/ (* (* 2 pi) t) 5))))"
    );
}

#[test]
fn expression_spans_cover_their_text() {
    let src = "task a: joint.position { source fn(t) -(1 + t) * 2 rad }";
    let (e, _) = body("-(1 + t) * 2");
    let text = |e: &Expr| &src[e.span.start as usize..e.span.end as usize];
    assert_eq!(text(&e), "-(1 + t) * 2");
    let ExprKind::Binary { lhs, rhs, .. } = &e.kind else {
        panic!("not binary")
    };
    assert_eq!(text(lhs), "-(1 + t)");
    assert_eq!(text(rhs), "2");
    let ExprKind::Neg(inner) = &lhs.kind else {
        panic!("not neg")
    };
    assert_eq!(text(inner), "(1 + t)");
}

#[test]
fn unknown_functions_are_reported_and_kept() {
    let (e, diags) = body("sine(t)");
    assert_eq!(sexp(&e), "(sine t)");
    assert_eq!(diags.len(), 1);
    assert_eq!(diags[0].code, "task::syntax::unknown_function");
    assert!(diags[0].help.contains("sin"));
}

#[test]
fn long_operator_chains_are_refused_not_overflowed() {
    let long = vec!["t"; 5000].join("^");
    let (file, diags) = parse(
        0,
        &format!("task a: joint.position {{ source fn(t) {long} }}"),
    );
    // The task is kept; only its `source` is left out, and recorded as broken.
    match file.unwrap().items.as_slice() {
        [crate::ast::Item::Task(t)] => {
            assert!(t.props.is_empty());
            let keys: Vec<&str> = t.broken.iter().map(|b| b.key.as_str()).collect();
            assert_eq!(keys, ["source"]);
        }
        other => panic!("one task expected, got {other:?}"),
    }
    assert_eq!(diags.len(), 1);
    assert_eq!(diags[0].code, "task::syntax::expression_too_complex");
    let negs = format!("{}t", "-".repeat(5000));
    let (_, diags) = parse(
        0,
        &format!("task a: joint.position {{ source fn(t) {negs} }}"),
    );
    assert_eq!(diags[0].code, "task::syntax::expression_too_complex");
    // Just under the limit still parses.
    let ok = vec!["t"; 150].join(" + ");
    let (file, diags) = parse(
        0,
        &format!("task a: joint.position {{ source fn(t) {ok} }}"),
    );
    assert!(diags.is_empty(), "{diags:?}");
    assert_eq!(file.unwrap().items.len(), 1);
}

#[test]
fn nesting_at_the_limit_parses() {
    let depth = crate::scan::MAX_NESTING - 2; // `{` and `[` count too
    let e = format!("{}t{}", "(".repeat(depth), ")".repeat(depth));
    let src = format!("task a: joint.position {{ source fn(t) [{e}] }}");
    let (file, diags) = parse(0, &src);
    assert!(diags.is_empty(), "{diags:?}");
    assert_eq!(file.unwrap().items.len(), 1);
}

#[test]
fn units_are_checked_and_kept_as_text() {
    let (file, diags) = parse(
        0,
        "task a: joint.position { gains K 300 1/s^2, D 80 1/s  bound velocity -0.5 rad/s .. 0.5 furlongs }",
    );
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0].code, "task::syntax::unknown_unit");
    let Some(Item::Task(t)) = file.unwrap().items.into_iter().next() else {
        panic!()
    };
    let PropKind::Gains(g) = &t.props[0].kind else {
        panic!()
    };
    let units: Vec<_> = g
        .gains
        .iter()
        .map(|g| g.value.unit.as_ref().unwrap().text.as_str())
        .collect();
    assert_eq!(units, ["1/s^2", "1/s"]);
    let PropKind::Bound(b) = &t.props[1].kind else {
        panic!()
    };
    assert_eq!(b.high.unit.as_ref().unwrap().text, "furlongs");
}

#[test]
fn keywords_after_numbers_are_not_units() {
    let (file, diags) = parse(
        0,
        "task a: joint.position { level 0.3 frame ee source 5 gains D 80 }\nrun { rate 500 duration 10 s phase linear }",
    );
    assert!(diags.is_empty(), "{diags:?}");
    let file = file.unwrap();
    let Item::Task(t) = &file.items[0] else {
        panic!()
    };
    let kinds: Vec<_> = t.props.iter().map(|p| p.kind.keyword()).collect();
    assert_eq!(kinds, ["level", "frame", "source", "gains"]);
    let Item::Run(r) = &file.items[1] else {
        panic!()
    };
    assert_eq!(r.settings.len(), 3);
}

#[test]
fn strings_unescape() {
    let (file, diags) = parse(0, r#"dmp g from "a \"b\" \\c""#);
    assert!(diags.is_empty());
    let Some(Item::Dmp(d)) = file.unwrap().items.into_iter().next() else {
        panic!()
    };
    assert_eq!(d.path.value, r#"a "b" \c"#);
    assert_eq!(d.path.span, crate::Span::new(0, 11, 24));
}

#[test]
fn huge_numbers_are_reported() {
    let (_, diags) = parse(0, "task a: joint.position { level 1e999 }");
    assert_eq!(diags[0].code, "task::syntax::number_out_of_range");
}

#[test]
fn one_line_bodies_and_optional_commas() {
    let (file, diags) = parse(
        0,
        "task align: cartesian.orientation { axes world.rxryrz  source dmp(grasp.orientation)  gains M 1, D 80, K 300 }\n\
         run { rate 500 Hz, duration 10 s, phase linear(tau: 6 s) }",
    );
    assert!(diags.is_empty(), "{diags:?}");
    assert_eq!(file.unwrap().items.len(), 2);
}
