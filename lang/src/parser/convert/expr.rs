//! Expressions of time: `expr` pairs → [`Expr`], operators through pest's [`PrattParser`].

use std::cell::Cell;
use std::sync::LazyLock;

use pest::iterators::Pair;
use pest::pratt_parser::{Assoc, Op, PrattParser};

use super::{Conv, Converter, Reported, kids, pest_span};
use crate::Span;
use crate::ast::{BinOp, Expr, ExprKind};
use crate::diagnostic::Diagnostic;
use crate::parser::Rule;

/// An expression may nest operators at most this deep (summed over parentheses).
pub(crate) const MAX_EXPR_DEPTH: usize = 200;

/// Operator precedence, loosest first; unary minus binds looser than `^`: `-t^2` = `-(t^2)`.
static PRATT: LazyLock<PrattParser<Rule>> = LazyLock::new(|| {
    PrattParser::new()
        .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
        .op(Op::infix(Rule::mul, Assoc::Left) | Op::infix(Rule::div, Assoc::Left))
        .op(Op::prefix(Rule::neg))
        .op(Op::infix(Rule::pow, Assoc::Right))
});

impl Converter<'_> {
    /// Converts an `expr` pair nested `depth` operators deep.
    pub(super) fn expr(&mut self, pair: &Pair<'_, Rule>, depth: usize) -> Conv<Expr> {
        let ops = pair
            .clone()
            .into_inner()
            .filter(|p| bin_op(p.as_rule()).is_some() || p.as_rule() == Rule::neg)
            .count();
        let depth = depth + ops;
        if depth > MAX_EXPR_DEPTH {
            let span = self.span(pair);
            self.diags.push(
                Diagnostic::error(
                    "task::syntax::expression_too_complex",
                    format!("expression nests more than {MAX_EXPR_DEPTH} operators"),
                    span,
                )
                .with_label("too complex")
                .with_help("split the reference into simpler terms"),
            );
            return Err(Reported);
        }
        let (file, offset) = (self.file, self.offset);
        let bad_op = Cell::new(false);
        let result = PRATT
            .map_primary(|p| self.primary(&p, depth))
            .map_prefix(|op, rhs| {
                let rhs = rhs?;
                let start = pest_span(file, offset, op.as_span()).start;
                Ok(Expr {
                    span: Span::new(file, start, rhs.span.end),
                    kind: ExprKind::Neg(Box::new(rhs)),
                })
            })
            .map_infix(|lhs, op, rhs| {
                let (lhs, rhs) = (lhs?, rhs?);
                let Some(op) = bin_op(op.as_rule()) else {
                    bad_op.set(true);
                    return Err(Reported);
                };
                Ok(Expr {
                    span: Span::new(file, lhs.span.start, rhs.span.end),
                    kind: ExprKind::Binary {
                        op,
                        lhs: Box::new(lhs),
                        rhs: Box::new(rhs),
                    },
                })
            })
            .parse(pair.clone().into_inner());
        if bad_op.get() {
            let span = self.span(pair);
            return Err(self.internal(span, "unknown operator"));
        }
        result
    }

    fn primary(&mut self, pair: &Pair<'_, Rule>, depth: usize) -> Conv<Expr> {
        let span = self.span(pair);
        let kind = match pair.as_rule() {
            Rule::expr_number => ExprKind::Number(self.float(pair.as_str(), span)),
            Rule::name => ExprKind::Name(pair.as_str().to_string()),
            Rule::paren => {
                let inner = self.only(pair)?;
                let e = self.expr(&inner, depth + 1)?;
                return Ok(Expr { span, ..e });
            }
            Rule::call => {
                let mut it = kids(pair);
                let func = self.next(&mut it, Rule::ident, pair)?;
                let arg = self.next(&mut it, Rule::expr, pair)?;
                let func = self.ident(&func);
                if crate::expr::Func::from_name(&func.name).is_none() {
                    self.diags.push(
                        Diagnostic::error(
                            "task::syntax::unknown_function",
                            format!("unknown function `{}`", func.name),
                            func.span,
                        )
                        .with_label("not a function taskc knows")
                        .with_help(format!(
                            "call one of {}",
                            crate::expr::FUNCTIONS.map(|f| f.name).join(", ")
                        )),
                    );
                }
                ExprKind::Call {
                    func,
                    arg: Box::new(self.expr(&arg, depth + 1)?),
                }
            }
            _ => return Err(self.unexpected(pair)),
        };
        Ok(Expr { kind, span })
    }
}

fn bin_op(rule: Rule) -> Option<BinOp> {
    match rule {
        Rule::add => Some(BinOp::Add),
        Rule::sub => Some(BinOp::Sub),
        Rule::mul => Some(BinOp::Mul),
        Rule::div => Some(BinOp::Div),
        Rule::pow => Some(BinOp::Pow),
        _ => None,
    }
}
