use super::*;
use crate::ir::{FnBody, Source};

/// A small seeded generator (xorshift), so a failure reproduces.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// A random expression of at most `depth` levels; numbers have at most three decimals, so
/// [`crate::print::num`] writes them exactly.
fn random(rng: &mut Rng, depth: u32) -> Expr {
    let leaf = depth == 0 || rng.below(4) == 0;
    if leaf {
        return match rng.below(4) {
            0 => Expr::Param,
            1 => Expr::Const(Constant::Pi),
            2 => Expr::Number(rng.below(20) as f64),
            _ => Expr::Number(rng.below(100_000) as f64 / 1000.0),
        };
    }
    let sub = |rng: &mut Rng| Box::new(random(rng, depth - 1));
    match rng.below(8) {
        0 => Expr::Neg(sub(rng)),
        1 => Expr::Call {
            func: FUNCTIONS[rng.below(FUNCTIONS.len() as u64) as usize].func,
            arg: sub(rng),
        },
        k => Expr::Binary {
            op: [
                BinOp::Add,
                BinOp::Sub,
                BinOp::Mul,
                BinOp::Div,
                BinOp::Pow,
                BinOp::Pow,
            ][(k - 2) as usize],
            lhs: sub(rng),
            rhs: sub(rng),
        },
    }
}

/// The IR expression of `fn(t) BODY` compiled in a one-task program.
fn compiled(body: &str) -> Expr {
    let src = format!(
        "use std::tiago\ntask a: joint.position {{ axes joints[arm_1_joint] source fn(t) {body} rad }}\n"
    );
    let (program, diags) = crate::compile(0, &src);
    assert!(diags.is_empty(), "{body}: {diags:?}");
    let Some(program) = program else {
        panic!("{body}: no program")
    };
    match &program.tasks[0].source {
        Source::Function {
            body: FnBody::Scalar(e),
            ..
        } => e.clone(),
        other => panic!("{body}: not a scalar fn source: {other:?}"),
    }
}

#[test]
fn printing_then_parsing_gives_the_same_expression() {
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    for _ in 0..300 {
        let e = random(&mut rng, 5);
        let text = ir_text(&e, "t");
        assert_eq!(compiled(&text), e, "{text}");
        // `fmt` prints the parsed AST with the same printer: its text is the IR's.
        let src = format!(
            "use std::tiago\ntask a: joint.position {{ axes joints[arm_1_joint] source fn(t) {text} rad }}\n"
        );
        let formatted = crate::fmt::format(&src).unwrap_or_else(|d| panic!("{text}: {d:?}"));
        assert!(
            formatted.contains(&format!("fn(t) {text} rad")),
            "{formatted}"
        );
    }
}

#[test]
fn precedence_is_the_languages() {
    let cases = [
        ("-t^2", "-t ^ 2"),
        ("-(t^2)", "-t ^ 2"),
        ("(-t)^2", "(-t) ^ 2"),
        ("2^3^2", "2 ^ 3 ^ 2"),
        ("2^(3^2)", "2 ^ 3 ^ 2"),
        ("(2^3)^2", "(2 ^ 3) ^ 2"),
        ("2^-t", "2 ^ (-t)"),
        ("-2*t", "-2 * t"),
        ("1-(t-1)", "1 - (t - 1)"),
        ("(1-t)-1", "1 - t - 1"),
        ("t/(2*t)", "t / (2 * t)"),
        ("2*-t", "2 * -t"),
        ("--t", "--t"),
        ("sin((t))", "sin(t)"),
    ];
    for (written, printed) in cases {
        assert_eq!(ir_text(&compiled(written), "t"), printed, "{written}");
    }
    // The trees: `-t^2` is `-(t^2)`, `2^3^2` is `2^(3^2)`.
    assert_eq!(compiled("-t^2"), compiled("-(t^2)"));
    assert_eq!(compiled("2^3^2"), compiled("2^(3^2)"));
    assert_ne!(compiled("2^3^2"), compiled("(2^3)^2"));
}

#[test]
fn the_function_table_is_in_enum_order() {
    for (i, f) in FUNCTIONS.iter().enumerate() {
        assert_eq!(f.func as usize, i, "{}", f.name);
        assert_eq!(Func::from_name(f.name), Some(f.func));
        assert_eq!(f.arity, 1);
    }
    assert_eq!(Func::from_name("log"), None);
    assert!((Func::Sin.eval(1.0) - 1f64.sin()).abs() < 1e-15);
}
