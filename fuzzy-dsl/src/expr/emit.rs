//! The code generator: [`Expr::emit`] writes a plain Rust `f64` expression.

use super::{BinOp, Const, Expr, Kind, UnOp};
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
                let a = at(a, Level::Unary);
                (quote!(-#a), Level::Unary)
            }
            Kind::Unary(UnOp::Not, a) => {
                let a = at(a, Level::Add);
                (quote!(f64::from(#a == 0.0)), Level::Atom)
            }
            Kind::Binary(op, a, b) => {
                let arith = |min_a: Level, min_b: Level| (at(a, min_a), at(b, min_b));
                match op {
                    BinOp::Add | BinOp::Sub => {
                        let (a, b) = arith(Level::Add, Level::Mul);
                        let t = if *op == BinOp::Add {
                            quote!(#a + #b)
                        } else {
                            quote!(#a - #b)
                        };
                        (t, Level::Add)
                    }
                    BinOp::Mul | BinOp::Div => {
                        let (a, b) = arith(Level::Mul, Level::Unary);
                        let t = if *op == BinOp::Mul {
                            quote!(#a * #b)
                        } else {
                            quote!(#a / #b)
                        };
                        (t, Level::Mul)
                    }
                    BinOp::Rem | BinOp::Pow => {
                        let (a, b) = arith(Level::Add, Level::Add);
                        let f = if *op == BinOp::Rem { quote!(fmod) } else { quote!(pow) };
                        (quote!(#libm::#f(#a, #b)), Level::Atom)
                    }
                    _ => {
                        let (a, b) = arith(Level::Add, Level::Add);
                        let t = match op {
                            BinOp::Lt => quote!(#a < #b),
                            BinOp::Le => quote!(#a <= #b),
                            BinOp::Gt => quote!(#a > #b),
                            BinOp::Ge => quote!(#a >= #b),
                            BinOp::Eq => quote!(#a == #b),
                            BinOp::Ne => quote!(#a != #b),
                            BinOp::And => quote!(#a != 0.0 && #b != 0.0),
                            _ => quote!(#a != 0.0 || #b != 0.0),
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
