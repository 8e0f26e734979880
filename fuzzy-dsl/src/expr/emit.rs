//! The code generator: [`Expr::emit`] writes a plain Rust `f64` expression.

use super::{BinOp, Const, Expr, Func, Kind, UnOp};
use proc_macro2::{Ident, Literal, Span as TokenSpan, TokenStream};
use quote::quote;

/// How tightly a Rust expression binds (higher binds tighter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Level {
    Add,
    Mul,
    Unary,
    Atom,
}

impl Expr {
    /// A Rust expression of type `f64` computing [`Expr::eval`] bit for bit: `libm` is the
    /// path through which the generated code reaches the `libm` crate (e.g. `::libm` or
    /// `::fuzzy_runtime::libm`), `vars[i]` the expression for the scope's `i`-th variable
    /// (a name, a field, `inputs[0]`; it is used as an operand, so give a place or a
    /// parenthesised expression). Only the parentheses Rust needs are written; comparisons
    /// and logic become `f64::from(bool)`, `%` and `^` calls of `fmod` and `pow`.
    pub fn emit(&self, libm: &TokenStream, vars: &[TokenStream]) -> TokenStream {
        self.rust(libm, vars).0
    }

    fn rust(&self, libm: &TokenStream, vars: &[TokenStream]) -> (TokenStream, Level) {
        let at = |e: &Expr, min: Level| {
            let (t, l) = e.rust(libm, vars);
            if l < min {
                quote!((#t))
            } else {
                t
            }
        };
        match &self.kind {
            Kind::Number(v) => number(*v),
            Kind::Const(c) => (
                match c {
                    Const::Pi => quote!(::core::f64::consts::PI),
                    Const::Inf => quote!(f64::INFINITY),
                    Const::Nan => quote!(f64::NAN),
                },
                Level::Atom,
            ),
            Kind::Var { index, .. } => match vars.get(*index) {
                Some(t) => (t.clone(), Level::Atom),
                None => (quote!(f64::NAN), Level::Atom),
            },
            Kind::Unary(UnOp::Neg, a) => {
                // `-(-x)`, not `- -x` (rustc's `double_negations` lint)
                let a = at(a, Level::Atom);
                (quote!(-#a), Level::Unary)
            }
            // A comparison with a literal NaN has a known result: written as such, since
            // rustc warns about `x == f64::NAN` (`invalid_nan_comparisons`).
            Kind::Unary(UnOp::Not, a) if a.is_nan_literal() => (quote!(0.0), Level::Atom),
            Kind::Unary(UnOp::Not, a) => {
                let a = at(a, Level::Add);
                (quote!(f64::from(#a == 0.0)), Level::Atom)
            }
            Kind::Binary(op @ (BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne), a, b)
                if a.is_nan_literal() || b.is_nan_literal() =>
            {
                let v = if *op == BinOp::Ne { quote!(1.0) } else { quote!(0.0) };
                (v, Level::Atom)
            }
            Kind::Binary(op, a, b) => {
                let (ta, tb) = (at(a, Level::Add), at(b, Level::Add));
                match op {
                    BinOp::Add | BinOp::Sub => {
                        let (ta, tb) = (at(a, Level::Add), at(b, Level::Mul));
                        let t = if *op == BinOp::Add {
                            quote!(#ta + #tb)
                        } else {
                            quote!(#ta - #tb)
                        };
                        (t, Level::Add)
                    }
                    BinOp::Mul | BinOp::Div => {
                        let (ta, tb) = (at(a, Level::Mul), at(b, Level::Unary));
                        let t = if *op == BinOp::Mul {
                            quote!(#ta * #tb)
                        } else {
                            quote!(#ta / #tb)
                        };
                        (t, Level::Mul)
                    }
                    BinOp::Rem => (quote!(#libm::fmod(#ta, #tb)), Level::Atom),
                    BinOp::Pow => (quote!(#libm::pow(#ta, #tb)), Level::Atom),
                    BinOp::Lt => (quote!(f64::from(#ta < #tb)), Level::Atom),
                    BinOp::Le => (quote!(f64::from(#ta <= #tb)), Level::Atom),
                    BinOp::Gt => (quote!(f64::from(#ta > #tb)), Level::Atom),
                    BinOp::Ge => (quote!(f64::from(#ta >= #tb)), Level::Atom),
                    BinOp::Eq => (quote!(f64::from(#ta == #tb)), Level::Atom),
                    BinOp::Ne => (quote!(f64::from(#ta != #tb)), Level::Atom),
                    BinOp::And | BinOp::Or => {
                        // NaN is true (non-zero); written as `true`, see above.
                        let truth = |e: &Expr, t: TokenStream| {
                            if e.is_nan_literal() {
                                quote!(true)
                            } else {
                                quote!(#t != 0.0)
                            }
                        };
                        let (ta, tb) = (truth(a, ta), truth(b, tb));
                        let t = if *op == BinOp::And {
                            quote!(#ta && #tb)
                        } else {
                            quote!(#ta || #tb)
                        };
                        (quote!(f64::from(#t)), Level::Atom)
                    }
                }
            }
            Kind::Call(f, args) => {
                let name = Ident::new(f.libm_name(), TokenSpan::call_site());
                let args: Vec<TokenStream> = args.iter().map(|a| at(a, Level::Add)).collect();
                (quote!(#libm::#name(#(#args),*)), Level::Atom)
            }
        }
    }
}

impl Expr {
    /// Whether this is the literal `nan`.
    fn is_nan_literal(&self) -> bool {
        match self.kind {
            Kind::Const(Const::Nan) => true,
            Kind::Number(v) => v.is_nan(),
            _ => false,
        }
    }
}

/// A literal: `1.5`, or `-1.5` (a unary expression) for a negative one, or a constant path.
fn number(v: f64) -> (TokenStream, Level) {
    if v.is_nan() {
        (quote!(f64::NAN), Level::Atom)
    } else if v.is_infinite() {
        if v > 0.0 {
            (quote!(f64::INFINITY), Level::Atom)
        } else {
            (quote!(f64::NEG_INFINITY), Level::Atom)
        }
    } else if v.is_sign_negative() {
        let lit = Literal::f64_unsuffixed(-v);
        (quote!(-#lit), Level::Unary)
    } else {
        let lit = Literal::f64_unsuffixed(v);
        (quote!(#lit), Level::Atom)
    }
}

impl Expr {
    /// The expression as a C99 `double` expression over `vars` (C expressions of type
    /// `double`, in the order of [`Expr::eval`]'s variables), fully parenthesised so C
    /// evaluates the tree [`Expr::eval`] does; the functions are `<math.h>`'s of the same
    /// names as the `libm` crate's ([`Func::libm_name`]), comparisons and logic give `1.0`
    /// or `0.0`. For `fz emit c`.
    pub fn c(&self, vars: &[String]) -> String {
        let num = |v: f64| {
            if v.is_nan() {
                "(0.0 / 0.0)".to_string()
            } else if v.is_infinite() {
                if v > 0.0 { "HUGE_VAL" } else { "(-HUGE_VAL)" }.to_string()
            } else {
                format!("{v:?}")
            }
        };
        let bool01 = |c: String| format!("({c} ? 1.0 : 0.0)");
        match &self.kind {
            Kind::Number(v) => num(*v),
            Kind::Const(Const::Pi) => num(core::f64::consts::PI),
            Kind::Const(Const::Inf) => num(f64::INFINITY),
            Kind::Const(Const::Nan) => num(f64::NAN),
            Kind::Var { index, .. } => vars.get(*index).cloned().unwrap_or_else(|| num(f64::NAN)),
            Kind::Unary(UnOp::Neg, a) => format!("(-{})", a.c(vars)),
            Kind::Unary(UnOp::Not, a) => bool01(format!("{} == 0.0", a.c(vars))),
            Kind::Binary(op, a, b) => {
                let (a, b) = (a.c(vars), b.c(vars));
                match op {
                    BinOp::Add => format!("({a} + {b})"),
                    BinOp::Sub => format!("({a} - {b})"),
                    BinOp::Mul => format!("({a} * {b})"),
                    BinOp::Div => format!("({a} / {b})"),
                    BinOp::Rem => format!("fmod({a}, {b})"),
                    BinOp::Pow => format!("pow({a}, {b})"),
                    BinOp::Lt => bool01(format!("{a} < {b}")),
                    BinOp::Le => bool01(format!("{a} <= {b}")),
                    BinOp::Gt => bool01(format!("{a} > {b}")),
                    BinOp::Ge => bool01(format!("{a} >= {b}")),
                    BinOp::Eq => bool01(format!("{a} == {b}")),
                    BinOp::Ne => bool01(format!("{a} != {b}")),
                    BinOp::And => bool01(format!("({a} != 0.0) & ({b} != 0.0)")),
                    BinOp::Or => bool01(format!("({a} != 0.0) | ({b} != 0.0)")),
                }
            }
            Kind::Call(f, args) => {
                let a = args.first().map_or_else(|| num(f64::NAN), |a| a.c(vars));
                let name = f.libm_name();
                match f {
                    Func::Atan2 | Func::Hypot | Func::Max | Func::Min => {
                        let b = args.get(1).map_or_else(|| num(f64::NAN), |b| b.c(vars));
                        format!("{name}({a}, {b})")
                    }
                    _ => format!("{name}({a})"),
                }
            }
        }
    }
}
