//! Expressions of the time parameter (`fn(t) …` sources).

use super::Ident;
use crate::Span;

/// An expression of the time parameter in an [`FnSource`](super::FnSource).
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// The node.
    pub kind: ExprKind,
    /// The expression as written (parentheses included when it was parenthesized).
    pub span: Span,
}

/// Expression nodes. Precedence, loosest first: `+ -`, `* /`, unary `-`, `^` (right
/// associative). So `-t^2` is `-(t^2)`, `2^-t` is `2^(-t)`, and `-2*t` is `(-2)*t`.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// An unsigned literal: `0.6`, `2`, `1e-3`.
    Number(f64),
    /// A name: the function's parameter (`t`) or a constant (`pi`); checking resolves it.
    Name(String),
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
    /// A call of a built-in function of one argument: `sin(2*pi*t)`.
    Call {
        /// The function's name, one of `sin cos tan sqrt exp abs` (the parser reports others).
        func: Ident,
        /// The argument.
        arg: Box<Expr>,
    },
}

/// Binary operators of expressions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^`
    Pow,
}
