//! Expressions of time (`fn(t) …` sources): the IR's typed expression [`Expr`], the one table
//! of built-in functions ([`FUNCTIONS`]: name, arity, value and derivatives), and the one
//! expression printer ([`text`]) that both the IR printer and `fmt` use.
//!
//! The checker lowers an [`ast::Expr`] to an [`Expr`] once: names become [`Expr::Param`] or a
//! [`Constant`], function names a [`Func`], so evaluating needs no string comparison.
//!
//! Precedence, loosest first: `+ -`, `* /`, unary `-`, `^` (right associative). The printer
//! writes only the parentheses the tree needs, plus one kind it keeps for reading: a unary
//! minus as the exponent, `2 ^ (-t)`. So `-(t^2)` prints `-t ^ 2`, `2^(3^2)` prints `2 ^ 3 ^ 2`,
//! `(2^3)^2` prints `(2 ^ 3) ^ 2` and `(-t)^2` prints `(-t) ^ 2`.

use crate::ast::{self, BinOp};

/// A built-in function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func {
    /// `sin`.
    Sin,
    /// `cos`.
    Cos,
    /// `tan`.
    Tan,
    /// `sqrt`.
    Sqrt,
    /// `exp`.
    Exp,
    /// `abs`.
    Abs,
}

/// One row of the function table.
#[derive(Debug, Clone, Copy)]
pub struct FuncDef {
    /// The function.
    pub func: Func,
    /// Its name as written.
    pub name: &'static str,
    /// How many arguments it takes.
    pub arity: usize,
    /// `[g(x), g′(x), g″(x)]`: the value and the first two derivatives at `x` (what forward-mode
    /// differentiation of `g(f(t))` needs).
    pub derivatives: fn(f64) -> [f64; 3],
}

/// The functions expressions may call, in the order [`Func`] lists them.
pub const FUNCTIONS: [FuncDef; 6] = [
    FuncDef {
        func: Func::Sin,
        name: "sin",
        arity: 1,
        derivatives: |x| [x.sin(), x.cos(), -x.sin()],
    },
    FuncDef {
        func: Func::Cos,
        name: "cos",
        arity: 1,
        derivatives: |x| [x.cos(), -x.sin(), -x.cos()],
    },
    FuncDef {
        func: Func::Tan,
        name: "tan",
        arity: 1,
        derivatives: |x| {
            let t = x.tan();
            let s = 1.0 + t * t;
            [t, s, 2.0 * t * s]
        },
    },
    FuncDef {
        func: Func::Sqrt,
        name: "sqrt",
        arity: 1,
        derivatives: |x| {
            let s = x.sqrt();
            [s, 0.5 / s, -0.25 / (s * x)]
        },
    },
    FuncDef {
        func: Func::Exp,
        name: "exp",
        arity: 1,
        derivatives: |x| {
            let e = x.exp();
            [e, e, e]
        },
    },
    FuncDef {
        func: Func::Abs,
        name: "abs",
        arity: 1,
        derivatives: |x| [x.abs(), if x < 0.0 { -1.0 } else { 1.0 }, 0.0],
    },
];

impl Func {
    /// Its row of [`FUNCTIONS`].
    pub fn def(self) -> &'static FuncDef {
        &FUNCTIONS[self as usize]
    }

    /// The function named `name`, if there is one.
    pub fn from_name(name: &str) -> Option<Func> {
        FUNCTIONS.iter().find(|f| f.name == name).map(|f| f.func)
    }

    /// Its name as written.
    pub fn name(self) -> &'static str {
        self.def().name
    }

    /// `g(x)`.
    pub fn eval(self, x: f64) -> f64 {
        (self.def().derivatives)(x)[0]
    }

    /// `[g(x), g′(x), g″(x)]`.
    pub fn derivatives(self, x: f64) -> [f64; 3] {
        (self.def().derivatives)(x)
    }
}

/// A named constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Constant {
    /// `pi`.
    Pi,
}

impl Constant {
    /// Every constant.
    pub const ALL: [Constant; 1] = [Constant::Pi];

    /// Its name as written.
    pub fn name(self) -> &'static str {
        match self {
            Constant::Pi => "pi",
        }
    }

    /// Its value.
    pub fn value(self) -> f64 {
        match self {
            Constant::Pi => std::f64::consts::PI,
        }
    }

    /// The constant named `name`, if there is one.
    pub fn from_name(name: &str) -> Option<Constant> {
        Constant::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// A checked expression of the function's parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number.
    Number(f64),
    /// The parameter (`t`).
    Param,
    /// A named constant.
    Const(Constant),
    /// Unary minus.
    Neg(Box<Expr>),
    /// A binary operation.
    Binary {
        /// The operator.
        op: BinOp,
        /// The left operand.
        lhs: Box<Expr>,
        /// The right operand.
        rhs: Box<Expr>,
    },
    /// A call of a built-in function.
    Call {
        /// The function.
        func: Func,
        /// Its argument.
        arg: Box<Expr>,
    },
}

/// One node of an expression tree as the printer sees it: the AST's and the IR's expressions
/// both give this view, so one printer serves both.
#[derive(Debug, Clone, Copy)]
pub enum Node<'a, E> {
    /// A number (printed by the caller's number formatter).
    Number(f64),
    /// A name: the parameter or a constant.
    Name(&'a str),
    /// Unary minus.
    Neg(&'a E),
    /// A binary operation.
    Binary(BinOp, &'a E, &'a E),
    /// A call.
    Call(&'a str, &'a E),
}

/// An expression tree the printer can walk.
pub trait ExprTree: Sized {
    /// The node at the root, with `param` the name of the function's parameter.
    fn node<'a>(&'a self, param: &'a str) -> Node<'a, Self>;
}

impl ExprTree for Expr {
    fn node<'a>(&'a self, param: &'a str) -> Node<'a, Self> {
        match self {
            Expr::Number(v) => Node::Number(*v),
            Expr::Param => Node::Name(param),
            Expr::Const(c) => Node::Name(c.name()),
            Expr::Neg(a) => Node::Neg(a),
            Expr::Binary { op, lhs, rhs } => Node::Binary(*op, lhs, rhs),
            Expr::Call { func, arg } => Node::Call(func.name(), arg),
        }
    }
}

impl ExprTree for ast::Expr {
    fn node<'a>(&'a self, _param: &'a str) -> Node<'a, Self> {
        match &self.kind {
            ast::ExprKind::Number(v) => Node::Number(*v),
            ast::ExprKind::Name(n) => Node::Name(n),
            ast::ExprKind::Neg(a) => Node::Neg(a),
            ast::ExprKind::Binary { op, lhs, rhs } => Node::Binary(*op, lhs, rhs),
            ast::ExprKind::Call { func, arg } => Node::Call(&func.name, arg),
        }
    }
}

const ADD: u8 = 1;
const MUL: u8 = 2;
const NEG: u8 = 3;
const POW: u8 = 4;
const ATOM: u8 = 5;

/// Binding strength of the root of `e`.
fn precedence<E: ExprTree>(e: &E, param: &str) -> u8 {
    match e.node(param) {
        Node::Binary(BinOp::Add | BinOp::Sub, ..) => ADD,
        Node::Binary(BinOp::Mul | BinOp::Div, ..) => MUL,
        Node::Neg(_) => NEG,
        Node::Binary(BinOp::Pow, ..) => POW,
        Node::Number(_) | Node::Name(_) | Node::Call(..) => ATOM,
    }
}

/// `e` as infix text with one space around every binary operator (`2 * pi * t / 5`,
/// `(1 - t) ^ 2`) and the parentheses described in the module doc. `number` writes a number
/// node (the IR through [`crate::print::num`], `fmt` as written).
pub fn text<E: ExprTree>(e: &E, param: &str, number: &dyn Fn(&E, f64) -> String) -> String {
    let mut out = String::new();
    write(e, param, number, &mut out);
    out
}

fn write<E: ExprTree>(e: &E, param: &str, number: &dyn Fn(&E, f64) -> String, out: &mut String) {
    let sub = |x: &E, parens: bool, out: &mut String| {
        if parens {
            out.push('(');
        }
        write(x, param, number, out);
        if parens {
            out.push(')');
        }
    };
    match e.node(param) {
        Node::Number(v) => out.push_str(&number(e, v)),
        Node::Name(n) => out.push_str(n),
        Node::Neg(a) => {
            out.push('-');
            sub(a, precedence(a, param) < NEG, out);
        }
        Node::Binary(op, lhs, rhs) => {
            let (l, r) = (precedence(lhs, param), precedence(rhs, param));
            let (symbol, lhs_parens, rhs_parens) = match op {
                BinOp::Add => ("+", l < ADD, r <= ADD),
                BinOp::Sub => ("-", l < ADD, r <= ADD),
                BinOp::Mul => ("*", l < MUL, r <= MUL),
                BinOp::Div => ("/", l < MUL, r <= MUL),
                // Right associative: a power on the left needs parentheses, one on the right
                // does not; a unary minus as the exponent keeps them for reading.
                BinOp::Pow => ("^", l <= POW, r < POW),
            };
            sub(lhs, lhs_parens, out);
            out.push(' ');
            out.push_str(symbol);
            out.push(' ');
            sub(rhs, rhs_parens, out);
        }
        Node::Call(name, arg) => {
            out.push_str(name);
            sub(arg, true, out);
        }
    }
}

/// An IR expression as text, numbers through [`crate::print::num`].
pub fn ir_text(e: &Expr, param: &str) -> String {
    text(e, param, &|_, v| crate::num::num(v))
}

#[cfg(test)]
mod tests;
