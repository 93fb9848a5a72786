//! The interpreter of the language's expressions of time (`fn(t) …` sources): each expression is
//! evaluated with its first and second time derivatives, exactly, by forward-mode automatic
//! differentiation on second-order jets. A reference needs ξ_r, ξ̇_r and ξ̈_r (Eq. 2.36), and
//! differentiating the tree is exact where finite differences would not be.
//!
//! The checker has resolved every name and function (`taskc_lang::ir::Expr`), so evaluating
//! compares no string; a tick runs the same jet operations from a compiled tape (`tape.rs`: shared
//! subexpressions once, constants folded, bit for bit this interpreter). A function's value and
//! derivatives come from the language's one function table (`taskc_lang::expr::FUNCTIONS`).

use taskc_lang::ast::BinOp;
use taskc_lang::ir::Expr;

/// A value with its first and second derivative with respect to t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet {
    /// f(t).
    pub v: f64,
    /// f′(t).
    pub d: f64,
    /// f″(t).
    pub dd: f64,
}

impl Jet {
    /// A constant.
    pub const fn constant(v: f64) -> Self {
        Jet { v, d: 0.0, dd: 0.0 }
    }

    /// The variable t itself.
    pub const fn variable(t: f64) -> Self {
        Jet {
            v: t,
            d: 1.0,
            dd: 0.0,
        }
    }

    fn is_constant(&self) -> bool {
        self.d == 0.0 && self.dd == 0.0
    }

    /// The composition g(f) from g, g′, g″ at f's value (chain rule to second order).
    pub(crate) fn chain(self, g: f64, g1: f64, g2: f64) -> Jet {
        Jet {
            v: g,
            d: g1 * self.d,
            dd: g2 * self.d * self.d + g1 * self.dd,
        }
    }

    pub(crate) fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }

    pub(crate) fn sub(self, o: Jet) -> Jet {
        Jet {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }

    pub(crate) fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }

    pub(crate) fn div(self, o: Jet) -> Jet {
        let q = self.v / o.v;
        let q1 = (self.d - q * o.d) / o.v;
        let q2 = (self.dd - 2.0 * q1 * o.d - q * o.dd) / o.v;
        Jet {
            v: q,
            d: q1,
            dd: q2,
        }
    }

    pub(crate) fn pow(self, o: Jet) -> Jet {
        if o.is_constant() {
            // Power rule: defined for a negative base with an integer exponent too.
            let b = o.v;
            let g = self.v.powf(b);
            let g1 = if b == 0.0 {
                0.0
            } else {
                b * self.v.powf(b - 1.0)
            };
            let g2 = if b == 0.0 || b == 1.0 {
                0.0
            } else {
                b * (b - 1.0) * self.v.powf(b - 2.0)
            };
            return self.chain(g, g1, g2);
        }
        // a^b = exp(b·ln a).
        let ln = self.chain(self.v.ln(), 1.0 / self.v, -1.0 / (self.v * self.v));
        let e = o.mul(ln);
        let x = e.v.exp();
        e.chain(x, x, x)
    }
}

/// Evaluates `e` at time `t` (the value of [`Expr::Param`]) with its two time derivatives.
pub fn eval(e: &Expr, t: f64) -> Jet {
    match e {
        Expr::Number(v) => Jet::constant(*v),
        Expr::Param => Jet::variable(t),
        Expr::Const(c) => Jet::constant(c.value()),
        Expr::Neg(a) => {
            let a = eval(a, t);
            Jet {
                v: -a.v,
                d: -a.d,
                dd: -a.dd,
            }
        }
        Expr::Binary { op, lhs, rhs } => {
            let (a, b) = (eval(lhs, t), eval(rhs, t));
            match op {
                BinOp::Add => a.add(b),
                BinOp::Sub => a.sub(b),
                BinOp::Mul => a.mul(b),
                BinOp::Div => a.div(b),
                BinOp::Pow => a.pow(b),
            }
        }
        Expr::Call { func, arg } => {
            let a = eval(arg, t);
            let [g, g1, g2] = func.derivatives(a.v);
            a.chain(g, g1, g2)
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use taskc_lang::ir::{FnBody, Source};

    /// The expressions of a `fn(t)` source written in the language, parsed and checked (the
    /// tape's tests read them too).
    pub(in crate::reference) fn exprs(body: &str) -> Vec<Expr> {
        let src = format!(
            "use std::tiago\ntask a: joint.position {{ axes joints[arm_1_joint, arm_2_joint, arm_3_joint] source fn(t) {body} rad }}\n"
        );
        let (program, diags) = taskc_lang::compile(0, &src);
        assert!(diags.is_empty(), "{diags:?}");
        match &program.unwrap().tasks[0].source {
            Source::Function { body, .. } => match body {
                FnBody::Scalar(e) => vec![e.clone()],
                FnBody::Vector(v) => v.clone(),
            },
            other => panic!("not a fn source: {other:?}"),
        }
    }

    /// Central differences of the value and of the first derivative.
    fn check_against_differences(body: &str, ts: &[f64]) {
        for e in exprs(body) {
            for &t in ts {
                let j = eval(&e, t);
                let h = 1e-5;
                let (a, b) = (eval(&e, t - h), eval(&e, t + h));
                let d = (b.v - a.v) / (2.0 * h);
                let dd = (b.d - a.d) / (2.0 * h);
                let tol = |x: f64| 1e-6 * (1.0 + x.abs());
                assert!((j.d - d).abs() < tol(d), "{body} at {t}: d {} vs {d}", j.d);
                assert!(
                    (j.dd - dd).abs() < tol(dd),
                    "{body} at {t}: dd {} vs {dd}",
                    j.dd
                );
            }
        }
    }

    #[test]
    fn derivatives_agree_with_finite_differences() {
        let ts = [0.1, 0.7, 1.3, 2.9];
        for body in [
            "0.65 + 0.08 * cos(2 * pi * t / 5)",
            "[0.08 * sin(2 * pi * t / 5), 0.62, -t^2 / 3]",
            "sqrt(1 + t) * exp(-t / 2)",
            "tan(t / 4) - abs(t - 1)",
            "t^t + 2^t",
            "(1 - t)^3 / (2 + t)",
            "10 * (t / 3)^3 - 15 * (t / 3)^4 + 6 * (t / 3)^5",
        ] {
            check_against_differences(body, &ts);
        }
    }

    #[test]
    fn values_and_constants() {
        let e = &exprs("2 * pi * t + 1")[0];
        let j = eval(e, 0.5);
        assert!((j.v - (std::f64::consts::PI + 1.0)).abs() < 1e-12);
        assert!((j.d - std::f64::consts::TAU).abs() < 1e-12);
        assert_eq!(j.dd, 0.0);
        // A negative base with an integer power.
        let j = eval(&exprs("(t - 2)^3")[0], 0.0);
        assert!(
            (j.v + 8.0).abs() < 1e-12 && (j.d - 12.0).abs() < 1e-12 && (j.dd + 12.0).abs() < 1e-12
        );
    }
}
