//! The interpreter of the language's expressions of time (`fn(t) …` sources): each expression is
//! evaluated with its first and second time derivatives, exactly, by forward-mode automatic
//! differentiation on second-order jets. A reference needs ξ_r, ξ̇_r and ξ̈_r (Eq. 2.36), and
//! differentiating the tree is exact where finite differences would not be.

use taskc_lang::ast::{BinOp, Expr, ExprKind};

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
    fn chain(self, g: f64, g1: f64, g2: f64) -> Jet {
        Jet {
            v: g,
            d: g1 * self.d,
            dd: g2 * self.d * self.d + g1 * self.dd,
        }
    }

    fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }

    fn sub(self, o: Jet) -> Jet {
        Jet {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }

    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }

    fn div(self, o: Jet) -> Jet {
        let q = self.v / o.v;
        let q1 = (self.d - q * o.d) / o.v;
        let q2 = (self.dd - 2.0 * q1 * o.d - q * o.dd) / o.v;
        Jet {
            v: q,
            d: q1,
            dd: q2,
        }
    }

    fn pow(self, o: Jet) -> Jet {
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

/// Why an expression cannot be evaluated (the checker accepts only what evaluates, so these are
/// internal inconsistencies reported as errors rather than panics).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExprError(pub String);

/// Checks once that every name and function of `e` is known, so that [`eval`] cannot fail.
pub fn validate(e: &Expr, param: &str) -> Result<(), ExprError> {
    match &e.kind {
        ExprKind::Number(_) => Ok(()),
        ExprKind::Name(n) => {
            if n == param || constant(n).is_some() {
                Ok(())
            } else {
                Err(ExprError(format!("unknown name `{n}` in an expression")))
            }
        }
        ExprKind::Neg(a) => validate(a, param),
        ExprKind::Binary { lhs, rhs, .. } => {
            validate(lhs, param)?;
            validate(rhs, param)
        }
        ExprKind::Call { func, arg } => {
            if !FUNCTIONS.contains(&func.name.as_str()) {
                return Err(ExprError(format!("unknown function `{}`", func.name)));
            }
            validate(arg, param)
        }
    }
}

/// The functions of one argument the interpreter knows.
pub const FUNCTIONS: &[&str] = &["sin", "cos", "tan", "sqrt", "exp", "abs"];

/// The named constants of expressions (the checker allows the same: `pi`).
fn constant(name: &str) -> Option<f64> {
    match name {
        "pi" => Some(std::f64::consts::PI),
        _ => None,
    }
}

/// Evaluates `e` at time `t` with its two time derivatives. Names other than `param` and the
/// constant `pi` evaluate to NaN (the controller turns a NaN reference into a safe
/// hold); [`validate`] rules them out beforehand.
pub fn eval(e: &Expr, param: &str, t: f64) -> Jet {
    match &e.kind {
        ExprKind::Number(v) => Jet::constant(*v),
        ExprKind::Name(n) if n == param => Jet::variable(t),
        ExprKind::Name(n) => Jet::constant(constant(n).unwrap_or(f64::NAN)),
        ExprKind::Neg(a) => {
            let a = eval(a, param, t);
            Jet {
                v: -a.v,
                d: -a.d,
                dd: -a.dd,
            }
        }
        ExprKind::Binary { op, lhs, rhs } => {
            let (a, b) = (eval(lhs, param, t), eval(rhs, param, t));
            match op {
                BinOp::Add => a.add(b),
                BinOp::Sub => a.sub(b),
                BinOp::Mul => a.mul(b),
                BinOp::Div => a.div(b),
                BinOp::Pow => a.pow(b),
            }
        }
        ExprKind::Call { func, arg } => {
            let a = eval(arg, param, t);
            let x = a.v;
            match func.name.as_str() {
                "sin" => a.chain(x.sin(), x.cos(), -x.sin()),
                "cos" => a.chain(x.cos(), -x.sin(), -x.cos()),
                "tan" => {
                    let t = x.tan();
                    let s = 1.0 + t * t;
                    a.chain(t, s, 2.0 * t * s)
                }
                "sqrt" => {
                    let s = x.sqrt();
                    a.chain(s, 0.5 / s, -0.25 / (s * x))
                }
                "exp" => {
                    let e = x.exp();
                    a.chain(e, e, e)
                }
                "abs" => {
                    let sign = if x < 0.0 { -1.0 } else { 1.0 };
                    a.chain(x.abs(), sign, 0.0)
                }
                _ => Jet::constant(f64::NAN),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use taskc_lang::ast::FnBody;

    /// The expressions of a `fn(t)` source written in the language, parsed by the real parser.
    fn exprs(body: &str) -> Vec<Expr> {
        let src = format!(
            "use std::tiago\ntask a: joint.position {{ axes joints[arm_1_joint] source fn(t) {body} rad }}\n"
        );
        let (file, diags) = taskc_lang::parse(0, &src);
        assert!(diags.is_empty(), "{diags:?}");
        let file = file.unwrap();
        let taskc_lang::ast::Item::Task(task) = &file.items[1] else {
            panic!("not a task")
        };
        let source = task
            .props
            .iter()
            .find_map(|p| match &p.kind {
                taskc_lang::ast::PropKind::Source(s) => Some(s.clone()),
                _ => None,
            })
            .unwrap();
        match source.kind {
            taskc_lang::ast::SourceKind::Function(f) => match f.body {
                FnBody::Scalar(e) => vec![e],
                FnBody::Vector(v) => v,
            },
            other => panic!("not a fn source: {other:?}"),
        }
    }

    /// Central differences of the value and of the first derivative.
    fn check_against_differences(body: &str, ts: &[f64]) {
        for e in exprs(body) {
            validate(&e, "t").unwrap();
            for &t in ts {
                let j = eval(&e, "t", t);
                let h = 1e-5;
                let (a, b) = (eval(&e, "t", t - h), eval(&e, "t", t + h));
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
        let j = eval(e, "t", 0.5);
        assert!((j.v - (std::f64::consts::PI + 1.0)).abs() < 1e-12);
        assert!((j.d - std::f64::consts::TAU).abs() < 1e-12);
        assert_eq!(j.dd, 0.0);
        // A negative base with an integer power.
        let j = eval(&exprs("(t - 2)^3")[0], "t", 0.0);
        assert!(
            (j.v + 8.0).abs() < 1e-12 && (j.d - 12.0).abs() < 1e-12 && (j.dd + 12.0).abs() < 1e-12
        );
    }
}
