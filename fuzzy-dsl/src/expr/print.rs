//! [`Expr::to_text`]: an expression in the language's syntax, with the fewest parentheses.

use super::{BinOp, Const, Expr, Kind, UnOp};

/// How tightly a construct of the grammar binds (`expr.pest`, loosest first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Level {
    Or,
    And,
    Cmp,
    Add,
    Mul,
    Sign,
    Pow,
    Tight,
    Atom,
}

impl Expr {
    /// The expression as text that [`super::parse`] reads back into the same tree (with the
    /// same scope): parentheses only where the grammar needs them, numbers in the shortest
    /// form that reads back exactly.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        self.write(&mut out);
        out
    }

    fn write(&self, out: &mut String) -> Level {
        let level = self.level();
        match &self.kind {
            Kind::Number(v) => out.push_str(&number(*v)),
            Kind::Const(c) => out.push_str(match c {
                Const::Pi => "pi",
                Const::Inf => "inf",
                Const::Nan => "nan",
            }),
            Kind::Var { name, .. } => out.push_str(name),
            Kind::Unary(op, a) => {
                let (sym, min) = match op {
                    UnOp::Neg => ("-", Level::Sign),
                    UnOp::Not => ("!", Level::Tight),
                };
                out.push_str(sym);
                a.operand(out, min);
            }
            Kind::Binary(op, a, b) => {
                let (min_a, min_b) = match op {
                    BinOp::Or => (Level::Or, Level::And),
                    BinOp::And => (Level::And, Level::Cmp),
                    BinOp::Add | BinOp::Sub => (Level::Add, Level::Mul),
                    BinOp::Mul | BinOp::Div | BinOp::Rem => (Level::Mul, Level::Sign),
                    BinOp::Pow => (Level::Tight, Level::Sign),
                    _ => (Level::Add, Level::Add),
                };
                a.operand(out, min_a);
                out.push(' ');
                out.push_str(op.symbol());
                out.push(' ');
                b.operand(out, min_b);
            }
            Kind::Call(f, args) => {
                out.push_str(f.name());
                out.push('(');
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    a.write(out);
                }
                out.push(')');
            }
        }
        level
    }

    /// Write `self` as an operand that must bind at least as tightly as `min`.
    fn operand(&self, out: &mut String, min: Level) {
        if self.level() < min {
            out.push('(');
            self.write(out);
            out.push(')');
        } else {
            self.write(out);
        }
    }

    fn level(&self) -> Level {
        match &self.kind {
            Kind::Number(v) if v.is_sign_negative() => Level::Sign,
            Kind::Number(_) | Kind::Const(_) | Kind::Var { .. } | Kind::Call(..) => Level::Atom,
            Kind::Unary(UnOp::Neg, _) => Level::Sign,
            Kind::Unary(UnOp::Not, _) => Level::Tight,
            Kind::Binary(op, ..) => match op {
                BinOp::Or => Level::Or,
                BinOp::And => Level::And,
                BinOp::Add | BinOp::Sub => Level::Add,
                BinOp::Mul | BinOp::Div | BinOp::Rem => Level::Mul,
                BinOp::Pow => Level::Pow,
                _ => Level::Cmp,
            },
        }
    }
}

/// The shorter of the plain and the exponent form; both read back to the same `f64`.
fn number(v: f64) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    let plain = format!("{v}");
    let exp = format!("{v:e}");
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}
