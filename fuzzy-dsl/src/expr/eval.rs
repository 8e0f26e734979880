//! The interpreter: [`Expr::eval`]. Every operation is the IEEE operation or the [`libm`]
//! function that [`Expr::emit`] writes for it, applied in the same order.

use super::{BinOp, Const, Expr, Func, Kind, UnOp};

impl Expr {
    /// The value with `vars[i]` for the scope's `i`-th variable (NaN for a missing one).
    pub fn eval(&self, vars: &[f64]) -> f64 {
        self.eval_with(&|i: usize| vars.get(i).copied().unwrap_or(f64::NAN))
    }

    /// The value with `var(i)` for the scope's `i`-th variable (the same operations as
    /// [`Expr::eval`], without a slice of the variables).
    pub fn eval_with<V: Fn(usize) -> f64>(&self, var: &V) -> f64 {
        match &self.kind {
            Kind::Number(v) => *v,
            Kind::Const(c) => constant(*c),
            Kind::Var { index, .. } => var(*index),
            Kind::Unary(op, a) => unary(*op, a.eval_with(var)),
            Kind::Binary(op, a, b) => binary(*op, a.eval_with(var), b.eval_with(var)),
            Kind::Call(f, args) => {
                let a = args.first().map_or(f64::NAN, |a| a.eval_with(var));
                let b = args.get(1).map_or(f64::NAN, |b| b.eval_with(var));
                call(*f, a, b)
            }
        }
    }
}

/// The value of a constant.
pub(crate) fn constant(c: Const) -> f64 {
    match c {
        Const::Pi => core::f64::consts::PI,
        Const::Inf => f64::INFINITY,
        Const::Nan => f64::NAN,
    }
}

fn truth(x: f64) -> bool {
    x != 0.0
}

fn unary(op: UnOp, a: f64) -> f64 {
    match op {
        UnOp::Neg => -a,
        UnOp::Not => f64::from(a == 0.0),
    }
}

fn binary(op: BinOp, a: f64, b: f64) -> f64 {
    match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => a / b,
        BinOp::Rem => libm::fmod(a, b),
        BinOp::Pow => libm::pow(a, b),
        BinOp::Lt => f64::from(a < b),
        BinOp::Le => f64::from(a <= b),
        BinOp::Gt => f64::from(a > b),
        BinOp::Ge => f64::from(a >= b),
        BinOp::Eq => f64::from(a == b),
        BinOp::Ne => f64::from(a != b),
        BinOp::And => f64::from(truth(a) && truth(b)),
        BinOp::Or => f64::from(truth(a) || truth(b)),
    }
}

fn call(f: Func, a: f64, b: f64) -> f64 {
    match f {
        Func::Abs => libm::fabs(a),
        Func::Acos => libm::acos(a),
        Func::Acosh => libm::acosh(a),
        Func::Asin => libm::asin(a),
        Func::Asinh => libm::asinh(a),
        Func::Atan => libm::atan(a),
        Func::Atan2 => libm::atan2(a, b),
        Func::Atanh => libm::atanh(a),
        Func::Cbrt => libm::cbrt(a),
        Func::Ceil => libm::ceil(a),
        Func::Cos => libm::cos(a),
        Func::Cosh => libm::cosh(a),
        Func::Exp => libm::exp(a),
        Func::Expm1 => libm::expm1(a),
        Func::Floor => libm::floor(a),
        Func::Hypot => libm::hypot(a, b),
        Func::Log => libm::log(a),
        Func::Log10 => libm::log10(a),
        Func::Log1p => libm::log1p(a),
        Func::Log2 => libm::log2(a),
        Func::Max => libm::fmax(a, b),
        Func::Min => libm::fmin(a, b),
        Func::Round => libm::round(a),
        Func::Sin => libm::sin(a),
        Func::Sinh => libm::sinh(a),
        Func::Sqrt => libm::sqrt(a),
        Func::Tan => libm::tan(a),
        Func::Tanh => libm::tanh(a),
        Func::Trunc => libm::trunc(a),
    }
}
