//! A small, safe expression language: arithmetic, comparisons, logic and the usual maths
//! functions over named variables. It is what fuzzylite's `Function` term, expression
//! hedges and expression norms are written in, and what `.fz` expression terms will use.
//!
//! One pipeline, like the rest of the crate: text → [`parse`] (its own pest grammar,
//! `expr.pest`; names resolved against a scope the caller gives; every error located in the
//! *host* file) → [`Expr`] → either [`Expr::eval`] (the interpreter) or [`Expr::emit`] (a plain
//! Rust expression as a `TokenStream`). Both call the same [`libm`] functions and the same IEEE
//! operations in the same order, so their results are identical bit for bit.
//! [`Expr::to_text`] prints an expression back in this syntax, with the fewest parentheses.
//! Nothing is ever evaluated as code: the language has no assignments, loops, strings or
//! calls other than the fixed functions below.
//!
//! # Syntax
//!
//! Precedence, loosest first (one row binds looser than the next):
//!
//! | operators | meaning | fuzzylite |
//! | --- | --- | --- |
//! | `a or b`, `a \|\| b` | 1 if either is non-zero, else 0 | `or` |
//! | `a and b`, `a && b` | 1 if both are non-zero, else 0 | `and` |
//! | `a < b`, `<=`, `>`, `>=`, `==`, `!=` (one, not chained) | 1 or 0 | `lt(a, b)`, `le`, `gt`, `ge`, `eq`, `neq` (also accepted) |
//! | `a + b`, `a - b` | left-associative | same |
//! | `a * b`, `a / b`, `a % b` | left-associative; `%` is C's `fmod` (sign of `a`) | same (C++ `fmod`) |
//! | `-a`, `+a` | negation | `.-a`, `.+a` (pyfuzzylite) |
//! | `a ^ b`, `a ** b` | power, right-associative (`2^3^2` = 2^9); the exponent may be signed (`2^-x`); `-x^2` = −(x²) | `^` (`**` in pyfuzzylite) |
//! | `!a`, `~a` | logical not (1 if `a` is 0, else 0); negation. Both bind to the next operand: `~x^2` = (−x)² | `!`, `~` |
//! | `1`, `.5`, `2.5e-3`, names, `f(a, b)`, `(a)` | | |
//!
//! Constants: `pi`, `inf`, `nan` (also `pi()`, fuzzylite's spelling); a variable of the scope
//! with the same name takes precedence. There is no `e` constant (`e` is a common variable
//! name in control; write `exp(1)`).
//!
//! Functions (each is exactly the [`libm`] function of the same name unless noted):
//! `abs` (`fabs`), `acos`, `acosh`, `asin`, `asinh`, `atan`, `atan2(y, x)`, `atanh`, `cbrt`,
//! `ceil`, `cos`, `cosh`, `exp`, `expm1`, `floor`, `fmod(a, b)` (= `a % b`), `hypot(a, b)`,
//! `log` (natural), `log10`, `log1p`, `log2`, `max(a, b)` (`fmax`: a NaN argument is ignored),
//! `min(a, b)` (`fmin`), `pow(a, b)` (= `a ^ b`), `round` (half away from zero), `sin`, `sinh`,
//! `sqrt`, `tan`, `tanh`, `trunc`. These are every function of fuzzylite 7 / pyfuzzylite 8's
//! `FunctionFactory` plus `cbrt`, `expm1`, `hypot`, `log2` and `trunc`.
//!
//! Where fuzzylite's two implementations differ from each other, this language takes the
//! IEEE/C meaning: comparisons are exact (C++ fuzzylite compares within 1e-6; pyfuzzylite
//! exactly but with NaN equal to NaN), `and`/`or`/`!` treat any non-zero value (NaN included)
//! as true (pyfuzzylite; C++ fuzzylite tests `== 1`), `%` is `fmod` (C++; pyfuzzylite uses
//! Python's floored remainder), `round` rounds halves away from zero (C++; pyfuzzylite rounds
//! halves to even). For 0/1 truth values and ordinary arguments all three agree.
//!
//! # Limits
//!
//! Nesting is bounded so that no input can exhaust the stack: at most [`MAX_NESTING`] levels
//! of parentheses, prefix operators and powers inside one another (checked on the text before
//! the grammar runs), and at most [`MAX_DEPTH`] operations deep in the tree (a chain
//! `a + b + ... ` of more than that many terms is refused). Both are located errors.

mod emit;
mod eval;
mod parse;
mod print;
#[cfg(test)]
mod tests;

use crate::model::Span;

pub use parse::{parse, MAX_DEPTH, MAX_NESTING};

/// A parsed expression: a tree of [`Kind`]s, each with the span of its text in the host file.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// What the node is.
    pub kind: Kind,
    /// Where its text is, in the host file.
    pub span: Span,
}

/// One node of an expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// A literal (never negative from the parser: `-1` is [`UnOp::Neg`] of `1`).
    Number(f64),
    /// `pi`, `inf` or `nan`.
    Const(Const),
    /// A variable of the scope given to [`parse`].
    Var {
        /// The name as written.
        name: String,
        /// Its index in the scope: [`Expr::eval`] reads `vars[index]`, [`Expr::emit`]
        /// writes `vars[index]`.
        index: usize,
    },
    /// A prefix operator.
    Unary(UnOp, Box<Expr>),
    /// An infix operator.
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// A function call with the function's arity of arguments.
    Call(Func, Vec<Expr>),
}

/// A named constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Const {
    /// π.
    Pi,
    /// +∞.
    Inf,
    /// Not a number.
    Nan,
}

/// Prefix operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnOp {
    /// `-a` (also `~a`).
    Neg,
    /// `!a`: 1 if `a == 0`, else 0.
    Not,
}

/// Infix operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `a + b`.
    Add,
    /// `a - b`.
    Sub,
    /// `a * b`.
    Mul,
    /// `a / b`.
    Div,
    /// `a % b`: `fmod(a, b)`.
    Rem,
    /// `a ^ b`: `pow(a, b)`.
    Pow,
    /// `a < b`: 1 or 0.
    Lt,
    /// `a <= b`.
    Le,
    /// `a > b`.
    Gt,
    /// `a >= b`.
    Ge,
    /// `a == b`.
    Eq,
    /// `a != b`.
    Ne,
    /// `a and b`: 1 if both are non-zero.
    And,
    /// `a or b`: 1 if either is non-zero.
    Or,
}

impl BinOp {
    /// The operator as [`Expr::to_text`] writes it.
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Rem => "%",
            BinOp::Pow => "^",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::And => "and",
            BinOp::Or => "or",
        }
    }
}

/// The functions of the language, each with a fixed arity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    /// `abs(x)` (`fabs`).
    Abs,
    /// `acos(x)`.
    Acos,
    /// `acosh(x)`.
    Acosh,
    /// `asin(x)`.
    Asin,
    /// `asinh(x)`.
    Asinh,
    /// `atan(x)`.
    Atan,
    /// `atan2(y, x)`.
    Atan2,
    /// `atanh(x)`.
    Atanh,
    /// `cbrt(x)`.
    Cbrt,
    /// `ceil(x)`.
    Ceil,
    /// `cos(x)`.
    Cos,
    /// `cosh(x)`.
    Cosh,
    /// `exp(x)`.
    Exp,
    /// `expm1(x)`.
    Expm1,
    /// `floor(x)`.
    Floor,
    /// `hypot(a, b)`.
    Hypot,
    /// `log(x)`, natural.
    Log,
    /// `log10(x)`.
    Log10,
    /// `log1p(x)`.
    Log1p,
    /// `log2(x)`.
    Log2,
    /// `max(a, b)` (`fmax`).
    Max,
    /// `min(a, b)` (`fmin`).
    Min,
    /// `round(x)`, halves away from zero.
    Round,
    /// `sin(x)`.
    Sin,
    /// `sinh(x)`.
    Sinh,
    /// `sqrt(x)`.
    Sqrt,
    /// `tan(x)`.
    Tan,
    /// `tanh(x)`.
    Tanh,
    /// `trunc(x)`.
    Trunc,
}

/// Every function: its name in the language, itself, and its [`libm`] name.
pub const FUNCTIONS: &[(&str, Func, &str)] = &[
    ("abs", Func::Abs, "fabs"),
    ("acos", Func::Acos, "acos"),
    ("acosh", Func::Acosh, "acosh"),
    ("asin", Func::Asin, "asin"),
    ("asinh", Func::Asinh, "asinh"),
    ("atan", Func::Atan, "atan"),
    ("atan2", Func::Atan2, "atan2"),
    ("atanh", Func::Atanh, "atanh"),
    ("cbrt", Func::Cbrt, "cbrt"),
    ("ceil", Func::Ceil, "ceil"),
    ("cos", Func::Cos, "cos"),
    ("cosh", Func::Cosh, "cosh"),
    ("exp", Func::Exp, "exp"),
    ("expm1", Func::Expm1, "expm1"),
    ("floor", Func::Floor, "floor"),
    ("hypot", Func::Hypot, "hypot"),
    ("log", Func::Log, "log"),
    ("log10", Func::Log10, "log10"),
    ("log1p", Func::Log1p, "log1p"),
    ("log2", Func::Log2, "log2"),
    ("max", Func::Max, "fmax"),
    ("min", Func::Min, "fmin"),
    ("round", Func::Round, "round"),
    ("sin", Func::Sin, "sin"),
    ("sinh", Func::Sinh, "sinh"),
    ("sqrt", Func::Sqrt, "sqrt"),
    ("tan", Func::Tan, "tan"),
    ("tanh", Func::Tanh, "tanh"),
    ("trunc", Func::Trunc, "trunc"),
];

/// Other spellings (fuzzylite's): each becomes a function or an operator.
pub(crate) const ALIASES: &[(&str, Alias)] = &[
    ("fabs", Alias::Func(Func::Abs)),
    ("pow", Alias::Op(BinOp::Pow)),
    ("fmod", Alias::Op(BinOp::Rem)),
    ("lt", Alias::Op(BinOp::Lt)),
    ("le", Alias::Op(BinOp::Le)),
    ("gt", Alias::Op(BinOp::Gt)),
    ("ge", Alias::Op(BinOp::Ge)),
    ("eq", Alias::Op(BinOp::Eq)),
    ("neq", Alias::Op(BinOp::Ne)),
];

/// What an alias stands for.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Alias {
    Func(Func),
    Op(BinOp),
}

impl Func {
    /// The name the language writes.
    pub fn name(self) -> &'static str {
        FUNCTIONS.iter().find(|f| f.1 == self).map_or("?", |f| f.0)
    }

    /// The [`libm`] function it is.
    pub fn libm_name(self) -> &'static str {
        FUNCTIONS.iter().find(|f| f.1 == self).map_or("?", |f| f.2)
    }

    /// How many arguments it takes.
    pub fn arity(self) -> usize {
        match self {
            Func::Atan2 | Func::Hypot | Func::Max | Func::Min => 2,
            _ => 1,
        }
    }
}

impl Expr {
    /// Whether `self` and `other` are the same expression, ignoring where they were written.
    pub fn same_as(&self, other: &Expr) -> bool {
        match (&self.kind, &other.kind) {
            (Kind::Number(a), Kind::Number(b)) => a.to_bits() == b.to_bits(),
            (Kind::Const(a), Kind::Const(b)) => a == b,
            (Kind::Var { name: a, index: i }, Kind::Var { name: b, index: j }) => a == b && i == j,
            (Kind::Unary(o, a), Kind::Unary(p, b)) => o == p && a.same_as(b),
            (Kind::Binary(o, a1, a2), Kind::Binary(p, b1, b2)) => o == p && a1.same_as(b1) && a2.same_as(b2),
            (Kind::Call(f, a), Kind::Call(g, b)) => {
                f == g && a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.same_as(y))
            }
            _ => false,
        }
    }

    /// The indices of the scope variables the expression reads, ascending, each once.
    pub fn variables(&self) -> Vec<usize> {
        let mut out = Vec::new();
        self.visit(&mut |e| {
            if let Kind::Var { index, .. } = e.kind {
                out.push(index);
            }
        });
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Every variable the expression reads, in the order written: its scope index, its
    /// name and where it is.
    pub fn names(&self) -> Vec<(usize, String, Span)> {
        let mut out = Vec::new();
        self.visit(&mut |e| {
            if let Kind::Var { index, name } = &e.kind {
                out.push((*index, name.clone(), e.span));
            }
        });
        out
    }

    /// Call `f` on every node, parents before children.
    fn visit(&self, f: &mut impl FnMut(&Expr)) {
        f(self);
        match &self.kind {
            Kind::Unary(_, a) => a.visit(f),
            Kind::Binary(_, a, b) => {
                a.visit(f);
                b.visit(f);
            }
            Kind::Call(_, args) => args.iter().for_each(|a| a.visit(f)),
            Kind::Number(_) | Kind::Const(_) | Kind::Var { .. } => {}
        }
    }
}
