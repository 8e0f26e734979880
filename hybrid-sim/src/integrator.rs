//! Fixed-step explicit integrators for the plant ODE (classical 4th-order Runge–Kutta).

use nalgebra::SVector;

/// Default integration step: 0.1 ms.
pub const DEFAULT_DT: f64 = 1e-4;

/// The right-hand side `f(t, x)` of `ẋ = f(t, x)` for [`rk4_step_of`]. Every closure
/// `Fn(f64, &SVector<f64, N>) -> SVector<f64, N>` is one. [`rk4_step_of`] evaluates it at
/// the four stages in order (`k1` at `x` itself, then `k2`, `k3`, `k4`), and a right-hand
/// side may carry terms from one evaluation to the next (`&mut self`): the simulator's hot
/// path does (`plant::Stage`), and implements the trait on a type because a closure cannot
/// be marked `#[inline(always)]`.
pub trait Rhs<const N: usize> {
    /// `f(t, x)`.
    fn eval(&mut self, t: f64, x: &SVector<f64, N>) -> SVector<f64, N>;
}

impl<const N: usize, F> Rhs<N> for F
where
    F: Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    #[inline(always)]
    fn eval(&mut self, t: f64, x: &SVector<f64, N>) -> SVector<f64, N> {
        self(t, x)
    }
}

/// One classical RK4 step of `ẋ = f(t, x)` from `(t, x)` with step `h`, for a closure `f`
/// ([`rk4_step_of`] with it).
#[inline(always)]
pub fn rk4_step<const N: usize, F>(mut f: F, t: f64, x: &SVector<f64, N>, h: f64) -> SVector<f64, N>
where
    F: Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    rk4_step_of(&mut f, t, x, h)
}

/// One classical RK4 step of `ẋ = f(t, x)` from `(t, x)` with step `h` (the one RK4 of the
/// crate). Works on fixed-size nalgebra vectors (no heap allocation). Always inlined, so
/// that the stages and their vector arithmetic are compiled into the caller (one call per
/// step in the simulator's hot path, [`crate::plant::Stepper::step`]).
#[inline(always)]
pub fn rk4_step_of<const N: usize, F>(f: &mut F, t: f64, x: &SVector<f64, N>, h: f64) -> SVector<f64, N>
where
    F: Rhs<N> + ?Sized,
{
    let k1 = f.eval(t, x);
    let k2 = f.eval(t + 0.5 * h, &(x + k1 * (0.5 * h)));
    let k3 = f.eval(t + 0.5 * h, &(x + k2 * (0.5 * h)));
    let k4 = f.eval(t + h, &(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn harmonic_oscillator_fourth_order() {
        // ẍ = −x, exact x = cos t
        let f = |_t: f64, s: &Vector2<f64>| Vector2::new(s[1], -s[0]);
        let err = |h: f64| {
            let n = (1.0 / h).round() as usize;
            let mut s = Vector2::new(1.0, 0.0);
            for k in 0..n {
                s = rk4_step(f, k as f64 * h, &s, h);
            }
            (s[0] - 1f64.cos()).abs()
        };
        let e1 = err(0.01);
        let e2 = err(0.005);
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.2, "order {order}");
    }

    #[test]
    fn time_dependent_rhs() {
        // ẋ = t², x(1) = 1/3
        let f = |t: f64, _x: &SVector<f64, 1>| SVector::<f64, 1>::new(t * t);
        let mut x = SVector::<f64, 1>::zeros();
        let h = 0.1;
        for k in 0..10 {
            x = rk4_step(f, k as f64 * h, &x, h);
        }
        assert!((x[0] - 1.0 / 3.0).abs() < 1e-14);
    }
}
