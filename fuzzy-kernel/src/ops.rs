//! Implication, aggregation, what a defuzzifier looks for, and the last step of every
//! Mamdani output.

use crate::float::Float;
use crate::mf::Mf;

/// Implication: how a rule's firing strength shapes its consequent's set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Imp {
    /// `min(w, μ)` (clip).
    Min,
    /// `w μ` (scale).
    Product,
}

/// Aggregation of the implied sets of one output, pointwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Agg {
    /// `max`.
    Max,
    /// The sum, in order.
    Sum,
    /// `min(1, sum)`.
    BoundedSum,
    /// `acc + v - acc v`, folded from 0 in order.
    ProbSum,
}

/// What a defuzzifier looks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Centre of gravity.
    Centroid,
    /// Area bisector.
    Bisector,
    /// Smallest of maximum.
    Smallest,
    /// Largest of maximum.
    Largest,
    /// Mean of maximum (the midpoint of the smallest and the largest).
    Mean,
}

/// Where a discretised defuzzifier samples `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Grid {
    /// `lo + (i + 0.5) ((hi - lo) / n)` (fuzzylite).
    Midpoint,
    /// `lo + i (hi - lo) / (n - 1)`, the ends exactly `lo` and `hi` (MATLAB's `linspace`).
    Linspace,
}

impl Grid {
    /// The `i`-th of `n` sample points of `[lo, hi]`.
    #[inline]
    pub fn point<F: Float>(self, lo: F, hi: F, n: u32, i: u32) -> F {
        match self {
            Grid::Midpoint => lo + (F::of_u32(i) + F::HALF) * ((hi - lo) / F::of_u32(n)),
            Grid::Linspace => {
                if i == 0 {
                    lo
                } else if i + 1 >= n {
                    hi
                } else {
                    lo + F::of_u32(i) * (hi - lo) / F::of_u32(n - 1)
                }
            }
        }
    }
}

/// One rule's (or, with max aggregation, one term's) contribution to an output: the
/// consequent term and the strength it is implied with. Sets with a strength that is not
/// positive are ignored everywhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpliedSet<F> {
    /// Term index within the output.
    pub term: usize,
    /// Firing strength (weight included).
    pub strength: F,
}

impl<F> ImpliedSet<F> {
    /// `ImpliedSet { term, strength }`.
    #[inline(always)]
    pub const fn new(term: usize, strength: F) -> Self {
        ImpliedSet { term, strength }
    }
}

/// Tolerance (relative to `max(1, m)`) under which a value counts as the maximum `m`.
pub const MAX_TOLERANCE: f64 = 1e-12;

/// `x > 0`, false for NaN.
#[inline(always)]
pub(crate) fn positive<F: Float>(x: F) -> bool {
    x > F::ZERO
}

/// The implied membership of one rule: `min(w, mu)` or `w mu`.
#[inline(always)]
pub fn imply<F: Float>(imp: Imp, w: F, mu: F) -> F {
    match imp {
        Imp::Min => {
            if mu < w {
                mu
            } else {
                w
            }
        }
        Imp::Product => w * mu,
    }
}

/// The aggregated membership at `y` of `sets` on `terms` (sets on a missing term are
/// ignored).
#[inline]
pub fn aggregate_at<F: Float>(terms: &[Mf<'_, F>], sets: &[ImpliedSet<F>], imp: Imp, agg: Agg, y: F) -> F {
    let mut acc = F::ZERO;
    for s in sets {
        if !positive(s.strength) {
            continue;
        }
        let Some(t) = terms.get(s.term) else { continue };
        let v = imply(imp, s.strength, t.at(y));
        acc = match agg {
            Agg::Max => acc.max(v),
            Agg::ProbSum => acc + v - acc * v,
            Agg::Sum | Agg::BoundedSum => acc + v,
        };
    }
    if agg == Agg::BoundedSum {
        acc.min(F::ONE)
    } else {
        acc
    }
}

/// Tsukamoto inference (fuzzylite's weighted defuzzifiers on monotone terms): `degrees`
/// holds `(term, w)` for every term some rule concludes, `w` its activation degree (see
/// [`accumulate`]), in order of first conclusion; each gives `z = terms[term].tsukamoto(w)`.
/// The weighted average `Σ w z / Σ w` (`average`) or the weighted sum `Σ w z`, summed in
/// order, as fuzzylite does — a term at degree 0 whose inverse is infinite makes the result
/// NaN there, and no terms, or a zero total for the average, give NaN too (the caller's
/// "no value"). A term that is not monotone or missing counts as NaN.
#[inline]
pub fn tsukamoto<F: Float>(terms: &[Mf<'_, F>], degrees: &[(usize, F)], average: bool) -> F {
    if degrees.is_empty() {
        return F::NAN;
    }
    let (mut swz, mut sw) = (F::ZERO, F::ZERO);
    for &(t, w) in degrees {
        let z = terms.get(t).and_then(|m| m.tsukamoto(w)).unwrap_or(F::NAN);
        swz += w * z;
        sw += w;
    }
    if average {
        swz / sw
    } else {
        swz
    }
}

/// One more rule strength `w` folded into the activation degree `acc` of an output term, as
/// fuzzylite aggregates the degrees of one term (`Aggregated.grouped_terms`) when a rule
/// reads an output (`if Power is LOW then ...`): `max`, the sum, `min(1, sum)`, or
/// `acc + w - acc w`. Strengths that are not positive (0, NaN) leave `acc` as it is. Fold
/// from 0 over the rules that conclude the term, in rule order.
#[inline]
pub fn accumulate<F: Float>(agg: Agg, acc: F, w: F) -> F {
    if !positive(w) {
        return acc;
    }
    match agg {
        Agg::Max => acc.max(w),
        Agg::Sum => acc + w,
        Agg::BoundedSum => (acc + w).min(F::ONE),
        Agg::ProbSum => acc + w - acc * w,
    }
}

/// The term of the largest implied set at `y` (`usize::MAX` where none is positive): the
/// label whose changes are the kinks of a max aggregate.
#[inline]
pub(crate) fn top_term<F: Float>(terms: &[Mf<'_, F>], sets: &[ImpliedSet<F>], imp: Imp, y: F) -> usize {
    let (mut best, mut arg) = (F::ZERO, usize::MAX);
    for s in sets {
        if !positive(s.strength) {
            continue;
        }
        let Some(t) = terms.get(s.term) else { continue };
        let v = imply(imp, s.strength, t.at(y));
        if v > best {
            (best, arg) = (v, s.term);
        }
    }
    arg
}

/// The last step of every Mamdani output: clamp into `[lo, hi]` (against rounding), and
/// `default` for no value or a value that is not finite.
#[inline]
pub fn finish<F: Float>(v: Option<F>, lo: F, hi: F, default: F) -> F {
    match v {
        Some(v) => {
            let v = if v < lo {
                lo
            } else if v > hi {
                hi
            } else {
                v
            };
            if v.is_finite() {
                v
            } else {
                default
            }
        }
        None => default,
    }
}

/// SOM, LOM or MOM from the smallest and largest maximising points.
#[inline]
pub(crate) fn pick<F: Float>(kind: Kind, som: F, lom: F) -> F {
    match kind {
        Kind::Smallest => som,
        Kind::Largest => lom,
        _ => F::HALF * (som + lom),
    }
}

/// A list in caller-provided storage: pushes past the end are dropped (the sizes the
/// generator and the interpreter compute make that impossible).
pub(crate) struct List<'b, T> {
    v: &'b mut [T],
    n: usize,
}

impl<'b, T: Copy> List<'b, T> {
    #[inline]
    pub(crate) fn new(v: &'b mut [T]) -> Self {
        List { v, n: 0 }
    }
    #[inline]
    pub(crate) fn push(&mut self, x: T) {
        if let Some(slot) = self.v.get_mut(self.n) {
            *slot = x;
            self.n += 1;
        }
    }
    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.n
    }
    #[inline]
    pub(crate) fn as_slice(&self) -> &[T] {
        &self.v[..self.n]
    }
    #[inline]
    pub(crate) fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.v[..self.n]
    }
    #[inline]
    pub(crate) fn truncate(&mut self, n: usize) {
        self.n = self.n.min(n);
    }
}

impl<F: Float> List<'_, F> {
    /// Sort and remove duplicates.
    pub(crate) fn sort_dedup(&mut self) {
        let v = self.as_mut_slice();
        v.sort_unstable_by(F::total_cmp);
        let mut j = 0;
        for i in 0..v.len() {
            if j == 0 || v[i] != v[j - 1] {
                v[j] = v[i];
                j += 1;
            }
        }
        self.n = j;
    }
}

/// The special points of `sets` within `[lo, hi]` (`lo`, `hi` and every set's), sorted and
/// distinct, in `out`.
pub(crate) fn special_points<F: Float>(
    terms: &[Mf<'_, F>],
    sets: &[ImpliedSet<F>],
    imp: Imp,
    lo: F,
    hi: F,
    out: &mut List<'_, F>,
) {
    out.push(lo);
    out.push(hi);
    for s in sets {
        if !positive(s.strength) {
            continue;
        }
        if let Some(t) = terms.get(s.term) {
            t.special_points(imp, s.strength, &mut |y| out.push(y));
        }
    }
    let mut k = 0;
    for i in 0..out.len() {
        let y = out.v[i];
        if y >= lo && y <= hi {
            out.v[k] = y;
            k += 1;
        }
    }
    out.truncate(k);
    out.sort_dedup();
}
