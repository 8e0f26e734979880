//! Discretised defuzzifiers: `n` samples of the aggregate on a [`Grid`], summed in order.

use crate::float::Float;
use crate::ops::{pick, plateau_mean, positive, Grid, Kind, MAX_TOLERANCE};

/// Defuzzify `f` on `n` samples of `[lo, hi]` on `grid`: `None` when `n == 0`, a linspace
/// grid has fewer than 2 samples, or the sum (centroid, bisector) or maximum (maxima) of
/// the samples is zero.
///
/// - centroid: `Σ y_i μ(y_i) / Σ μ(y_i)`;
/// - bisector: the first `y_i` where the running sum reaches half the total;
/// - maxima: the samples `>= m - 1e-12 max(1, m)`, then SOM, LOM or their midpoint.
pub fn defuzzify<F: Float, G: Fn(F) -> F>(f: &G, lo: F, hi: F, n: u32, grid: Grid, kind: Kind) -> Option<F> {
    if n == 0 || (grid == Grid::Linspace && n < 2) {
        return None;
    }
    let y_at = |i: u32| grid.point(lo, hi, n, i);
    match kind {
        Kind::Centroid => {
            let (mut s, mut sy) = (F::ZERO, F::ZERO);
            for i in 0..n {
                let y = y_at(i);
                let v = f(y);
                s += v;
                sy += y * v;
            }
            if positive(s) {
                Some(sy / s)
            } else {
                None
            }
        }
        Kind::Bisector => {
            let mut total = F::ZERO;
            for i in 0..n {
                total += f(y_at(i));
            }
            if !positive(total) {
                return None;
            }
            let half = F::HALF * total;
            let mut cum = F::ZERO;
            for i in 0..n {
                let y = y_at(i);
                cum += f(y);
                if cum >= half {
                    return Some(y);
                }
            }
            Some(y_at(n - 1))
        }
        Kind::Smallest | Kind::Largest | Kind::Mean => {
            let mut m = F::ZERO;
            for i in 0..n {
                m = m.max(f(y_at(i)));
            }
            if !positive(m) {
                return None;
            }
            let thr = m - F::of(MAX_TOLERANCE) * m.max(F::ONE);
            let (mut som, mut lom) = (None, None);
            // MOM: the mean of every maximising sample (fuzzylite 7, pyfuzzylite 8, MATLAB).
            let (mut count, mut sum) = (F::ZERO, F::ZERO);
            for i in 0..n {
                let y = y_at(i);
                if f(y) >= thr {
                    if som.is_none() {
                        som = Some(y);
                    }
                    lom = Some(y);
                    count += F::ONE;
                    sum += y;
                }
            }
            let (som, lom) = (som?, lom?);
            if kind == Kind::Mean {
                Some(plateau_mean(sum, count, som, lom))
            } else {
                Some(pick(kind, som, lom))
            }
        }
    }
}
