//! `fn(t)` expressions compiled once into a flat tape: what a tick evaluates in place of the
//! tree walk of [`super::expr::eval`].
//!
//! Compiling does three things, none of which changes a bit of the result:
//!
//! - **common subexpressions** are one instruction: the nodes are hash-consed over all the
//!   source's expressions (a pose's six components of one path parameter s(t) evaluate s once);
//! - **constant subexpressions** are folded: a subtree without the parameter is evaluated at
//!   compile time with the same jet operations;
//! - the tree becomes a **vector of instructions** whose operands come before them, evaluated in
//!   order into a scratch vector sized once (no recursion, no pointer chasing, no allocation).
//!
//! Every instruction applies the same [`Jet`] operation as [`super::expr::eval`] to the same operands,
//! so the tape's value and derivatives equal the interpreter's bit for bit
//! (`tape_equals_the_interpreter_bit_for_bit`).

use std::collections::HashMap;

use taskc_lang::ast::BinOp;
use taskc_lang::expr::Func;
use taskc_lang::ir::Expr;

use super::expr::Jet;

/// One instruction; operands are indices of earlier instructions.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    /// A constant jet (a number, a named constant, or a folded subtree).
    Const(Jet),
    /// The parameter t.
    Param,
    Neg(u32),
    Binary(BinOp, u32, u32),
    Call(Func, u32),
}

/// The hash-consing key of an instruction (constants by their bits).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Key {
    Const(u64, u64, u64),
    Param,
    Neg(u32),
    Binary(BinOp, u32, u32),
    Call(Func, u32),
}

/// Expressions of one parameter compiled together.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tape {
    ops: Vec<Op>,
    /// The instruction of each expression's root.
    outputs: Vec<u32>,
    /// Every instruction's value at the last evaluation.
    values: Vec<Jet>,
}

impl Tape {
    /// Compiles `exprs` (one tape for all of them).
    pub(crate) fn new(exprs: &[Expr]) -> Self {
        let mut b = Builder::default();
        let roots: Vec<u32> = exprs.iter().map(|e| b.node(e)).collect();
        let (ops, outputs) = live(&b.ops, &roots);
        let values = vec![Jet::constant(0.0); ops.len()];
        Tape {
            ops,
            outputs,
            values,
        }
    }

    /// The number of expressions.
    pub(crate) fn len(&self) -> usize {
        self.outputs.len()
    }

    /// The number of instructions (after sharing and folding).
    #[cfg(test)]
    fn instructions(&self) -> usize {
        self.ops.len()
    }

    /// Evaluates every instruction at `t`; [`Tape::output`] then reads each expression.
    pub(crate) fn eval(&mut self, t: f64) {
        for k in 0..self.ops.len() {
            let v = &self.values;
            let j = match self.ops[k] {
                Op::Const(c) => c,
                Op::Param => Jet::variable(t),
                Op::Neg(a) => {
                    let a = v[a as usize];
                    Jet {
                        v: -a.v,
                        d: -a.d,
                        dd: -a.dd,
                    }
                }
                Op::Binary(op, a, b) => binary(op, v[a as usize], v[b as usize]),
                Op::Call(func, a) => call(func, v[a as usize]),
            };
            self.values[k] = j;
        }
    }

    /// Expression `i` at the last [`Tape::eval`].
    pub(crate) fn output(&self, i: usize) -> Jet {
        self.values[self.outputs[i] as usize]
    }
}

/// Only the instructions the roots need (folding leaves its operands behind), renumbered.
fn live(ops: &[Op], roots: &[u32]) -> (Vec<Op>, Vec<u32>) {
    let mut needed = vec![false; ops.len()];
    for &r in roots {
        needed[r as usize] = true;
    }
    for k in (0..ops.len()).rev() {
        if !needed[k] {
            continue;
        }
        match ops[k] {
            Op::Neg(a) | Op::Call(_, a) => needed[a as usize] = true,
            Op::Binary(_, a, b) => {
                needed[a as usize] = true;
                needed[b as usize] = true;
            }
            Op::Const(_) | Op::Param => {}
        }
    }
    let mut index = vec![0u32; ops.len()];
    let mut out = Vec::new();
    for (k, op) in ops.iter().enumerate() {
        if !needed[k] {
            continue;
        }
        let at = |a: u32| index[a as usize];
        let op = match *op {
            Op::Neg(a) => Op::Neg(at(a)),
            Op::Call(f, a) => Op::Call(f, at(a)),
            Op::Binary(o, a, b) => Op::Binary(o, at(a), at(b)),
            other => other,
        };
        index[k] = out.len() as u32;
        out.push(op);
    }
    (out, roots.iter().map(|&r| index[r as usize]).collect())
}

fn binary(op: BinOp, a: Jet, b: Jet) -> Jet {
    match op {
        BinOp::Add => a.add(b),
        BinOp::Sub => a.sub(b),
        BinOp::Mul => a.mul(b),
        BinOp::Div => a.div(b),
        BinOp::Pow => a.pow(b),
    }
}

fn call(func: Func, a: Jet) -> Jet {
    let [g, g1, g2] = func.derivatives(a.v);
    a.chain(g, g1, g2)
}

#[derive(Default)]
struct Builder {
    ops: Vec<Op>,
    seen: HashMap<Key, u32>,
}

impl Builder {
    /// The instruction of `e`, its subtrees first; constant subtrees folded.
    fn node(&mut self, e: &Expr) -> u32 {
        let op = match e {
            Expr::Number(v) => Op::Const(Jet::constant(*v)),
            Expr::Param => Op::Param,
            Expr::Const(c) => Op::Const(Jet::constant(c.value())),
            Expr::Neg(a) => Op::Neg(self.node(a)),
            Expr::Binary { op, lhs, rhs } => {
                let (a, b) = (self.node(lhs), self.node(rhs));
                Op::Binary(*op, a, b)
            }
            Expr::Call { func, arg } => Op::Call(*func, self.node(arg)),
        };
        // Folding: the interpreter computes a subtree without the parameter to the same jet
        // at every t.
        let op = match op {
            Op::Neg(a) => match self.constant(a) {
                Some(a) => Op::Const(Jet {
                    v: -a.v,
                    d: -a.d,
                    dd: -a.dd,
                }),
                None => op,
            },
            Op::Binary(o, a, b) => match (self.constant(a), self.constant(b)) {
                (Some(a), Some(b)) => Op::Const(binary(o, a, b)),
                _ => op,
            },
            Op::Call(f, a) => match self.constant(a) {
                Some(a) => Op::Const(call(f, a)),
                None => op,
            },
            _ => op,
        };
        let key = match op {
            Op::Const(c) => Key::Const(c.v.to_bits(), c.d.to_bits(), c.dd.to_bits()),
            Op::Param => Key::Param,
            Op::Neg(a) => Key::Neg(a),
            Op::Binary(o, a, b) => Key::Binary(o, a, b),
            Op::Call(f, a) => Key::Call(f, a),
        };
        if let Some(&k) = self.seen.get(&key) {
            return k;
        }
        let k = self.ops.len() as u32;
        self.ops.push(op);
        self.seen.insert(key, k);
        k
    }

    fn constant(&self, k: u32) -> Option<Jet> {
        match self.ops[k as usize] {
            Op::Const(c) => Some(c),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::expr::tests::exprs;

    #[test]
    fn tape_equals_the_interpreter_bit_for_bit() {
        let u = "((t / 4 + 1 - abs(t / 4 - 1)) / 2)";
        let s = format!("({u} ^ 3 * (10 - 15 * {u} + 6 * {u} ^ 2))");
        let bodies = [
            format!("[0.1 + 0.1 * {s}, 0.2 - 0.15 * {s}, pi / 6 * {s}]"),
            "[sin(2 * pi * t / 5), -cos(t) ^ 2, sqrt(1 + t ^ 2) / exp(-t)]".to_string(),
            "[2 ^ t, t ^ t, (-t) ^ 3 - 2 ^ 3 ^ 2]".to_string(),
            "[tan(t / 3) * abs(t - 1), -(-t), 1 / (t + 2)]".to_string(),
            "0.5 + pi".to_string(),
        ];
        for body in &bodies {
            let es = exprs(body);
            let mut tape = Tape::new(&es);
            assert_eq!(tape.len(), es.len());
            for k in 0..=600 {
                let t = -0.5 + k as f64 * 0.01;
                tape.eval(t);
                for (i, e) in es.iter().enumerate() {
                    let (a, b) = (tape.output(i), crate::reference::expr::eval(e, t));
                    for (x, y) in [(a.v, b.v), (a.d, b.d), (a.dd, b.dd)] {
                        assert!(
                            x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                            "{body} at t = {t}: {a:?} vs {b:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn shared_subexpressions_and_constants_are_one_instruction() {
        let u = "((t / 4 + 1 - abs(t / 4 - 1)) / 2)";
        let s = format!("({u} ^ 3 * (10 - 15 * {u} + 6 * {u} ^ 2))");
        let es = exprs(&format!(
            "[0.1 + 0.1 * {s}, 0.2 - 0.15 * {s}, pi / 6 * {s}]"
        ));
        let tape = Tape::new(&es);
        fn nodes(e: &Expr) -> usize {
            match e {
                Expr::Number(_) | Expr::Param | Expr::Const(_) => 1,
                Expr::Neg(a) | Expr::Call { arg: a, .. } => 1 + nodes(a),
                Expr::Binary { lhs, rhs, .. } => 1 + nodes(lhs) + nodes(rhs),
            }
        }
        let tree: usize = es.iter().map(nodes).sum();
        // s(t) once (about 21 instructions), then per component its constants, product and sum.
        assert!(
            tape.instructions() <= 32,
            "{} of {tree}",
            tape.instructions()
        );
        assert!(
            tree > 4 * tape.instructions(),
            "{} of {tree}",
            tape.instructions()
        );
        let folded = Tape::new(&exprs("2 * pi + 3 ^ 2"));
        assert_eq!(folded.instructions(), 1);
    }
}
