//! [`Expr::to_text`]: an expression in the language's syntax, with the fewest parentheses.

use super::{BinOp, Const, Expr, Func, Kind, UnOp};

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

/// The functions fuzzylite (C++ 6/7 and pyfuzzylite 8) does not have.
const NOT_IN_FUZZYLITE: &[Func] = &[Func::Cbrt, Func::Expm1, Func::Hypot, Func::Log2, Func::Trunc];

impl Expr {
    /// The expression in the syntax both fuzzylite implementations read (what the FLL, and
    /// fuzzylite's FIS and FCL dialects, write after `Function`): every operand of an
    /// operator in parentheses unless it is a number, a name or a call; comparisons as
    /// `lt(a, b)`, `le`, `gt`, `ge`, `eq`, `neq`; `%` as `fmod(a, b)`; negation as `~`;
    /// numbers without exponent; `pi`, `inf` and `nan` as `3.141592653589793`, `(1 / 0)` and
    /// `(0 / 0)`. The function this language has and fuzzylite lacks (`cbrt`, `expm1`,
    /// `hypot`, `log2`, `trunc`) is the error.
    pub fn to_fuzzylite(&self) -> Result<String, &'static str> {
        let mut out = String::new();
        self.fuzzylite(&mut out)?;
        Ok(out)
    }

    fn fuzzylite(&self, out: &mut String) -> Result<(), &'static str> {
        match &self.kind {
            Kind::Number(v) if v.is_finite() => out.push_str(&format!("{v}")),
            Kind::Number(v) if v.is_nan() => out.push_str("(0 / 0)"),
            Kind::Number(v) if *v > 0.0 => out.push_str("(1 / 0)"),
            Kind::Number(_) => out.push_str("(~1 / 0)"),
            Kind::Const(Const::Pi) => out.push_str(&format!("{}", core::f64::consts::PI)),
            Kind::Const(Const::Inf) => out.push_str("(1 / 0)"),
            Kind::Const(Const::Nan) => out.push_str("(0 / 0)"),
            Kind::Var { name, .. } => out.push_str(name),
            Kind::Unary(op, a) => {
                out.push(if *op == UnOp::Neg { '~' } else { '!' });
                a.fuzzylite_operand(out)?;
            }
            Kind::Binary(op, a, b) => {
                let call = match op {
                    BinOp::Lt => Some("lt"),
                    BinOp::Le => Some("le"),
                    BinOp::Gt => Some("gt"),
                    BinOp::Ge => Some("ge"),
                    BinOp::Eq => Some("eq"),
                    BinOp::Ne => Some("neq"),
                    BinOp::Rem => Some("fmod"),
                    _ => None,
                };
                if let Some(f) = call {
                    out.push_str(f);
                    out.push('(');
                    a.fuzzylite(out)?;
                    out.push_str(", ");
                    b.fuzzylite(out)?;
                    out.push(')');
                } else {
                    a.fuzzylite_operand(out)?;
                    out.push(' ');
                    out.push_str(op.symbol());
                    out.push(' ');
                    b.fuzzylite_operand(out)?;
                }
            }
            Kind::Call(f, args) => {
                if NOT_IN_FUZZYLITE.contains(f) {
                    return Err(f.name());
                }
                out.push_str(if *f == Func::Abs { "fabs" } else { f.name() });
                out.push('(');
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    a.fuzzylite(out)?;
                }
                out.push(')');
            }
        }
        Ok(())
    }

    fn fuzzylite_operand(&self, out: &mut String) -> Result<(), &'static str> {
        let atom = match &self.kind {
            Kind::Number(v) => v.is_finite(),
            Kind::Var { .. } | Kind::Call(..) => true,
            Kind::Binary(op, ..) => matches!(
                op,
                BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne | BinOp::Rem
            ),
            Kind::Const(_) | Kind::Unary(..) => false,
        };
        if atom {
            self.fuzzylite(out)
        } else {
            out.push('(');
            self.fuzzylite(out)?;
            out.push(')');
            Ok(())
        }
    }
}
