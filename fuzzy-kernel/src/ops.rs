//! Implication, aggregation, what a defuzzifier looks for, and the last step of every
//! Mamdani output.

use crate::float::Float;
use crate::mf::Mf;

/// A T-norm (fuzzy AND): the conjunction of a rule's antecedent, and the implication of
/// its consequent (`apply(w, μ)`). fuzzylite's names are in brackets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TNorm {
    /// `min(a, b)` (`Minimum`).
    Min,
    /// `a b` (`AlgebraicProduct`).
    Product,
    /// `max(0, a + b - 1)` (`BoundedDifference`, the Łukasiewicz T-norm).
    BoundedDifference,
    /// `min(a, b)` if `max(a, b) == 1`, else 0 (`DrasticProduct`).
    DrasticProduct,
    /// `a b / (2 - (a + b - a b))` (`EinsteinProduct`).
    EinsteinProduct,
    /// `a b / (a + b - a b)`, 0 when `a + b == 0` (`HamacherProduct`).
    HamacherProduct,
    /// `min(a, b)` if `a + b > 1`, else 0 (`NilpotentMinimum`).
    NilpotentMin,
}

/// An S-norm (fuzzy OR): the disjunction of a rule's antecedent, and the aggregation of
/// the implied sets of an output (folded from 0 in rule order). fuzzylite's names are in
/// brackets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SNorm {
    /// `max(a, b)` (`Maximum`).
    Max,
    /// `a + b - a b` (`AlgebraicSum`, MATLAB's `probor`).
    ProbSum,
    /// `min(1, a + b)` (`BoundedSum`).
    BoundedSum,
    /// `max(a, b)` if `min(a, b) == 0`, else 1 (`DrasticSum`).
    DrasticSum,
    /// `(a + b) / (1 + a b)` (`EinsteinSum`).
    EinsteinSum,
    /// `(a + b - 2 a b) / (1 - a b)`, 1 when `a b == 1` (`HamacherSum`; computed as
    /// `1 - (1 - a)(1 - b) / (1 - a b)`, see [`SNorm::apply`]).
    HamacherSum,
    /// `max(a, b)` if `a + b < 1`, else 1 (`NilpotentMaximum`).
    NilpotentMax,
    /// `(a + b) / max(1, a + b)` (`NormalizedSum`; for values in `[0, 1]` the same as
    /// `BoundedSum`).
    NormalizedSum,
    /// `a + b`, which may exceed 1 (`UnboundedSum`; MATLAB's `sum`).
    Sum,
}

/// A hedge: a function applied to a membership (in an antecedent) or to a firing strength
/// (on a consequent), fuzzylite's `Hedge`s (`any` is not one here: it is the constant 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Hedge {
    /// `1 - x` (`Not`).
    Not,
    /// `x²` (`Very`).
    Very,
    /// `sqrt(x)` (`Somewhat`).
    Somewhat,
    /// `2 x²` if `x <= 0.5`, else `1 - 2 (1 - x)²` (`Extremely`).
    Extremely,
    /// `sqrt(x / 2)` if `x <= 0.5`, else `1 - sqrt((1 - x) / 2)` (`Seldom`).
    Seldom,
}

impl Hedge {
    /// The hedged value, exactly pyfuzzylite's formula, operation for operation.
    #[inline]
    pub fn apply<F: Float>(self, x: F) -> F {
        match self {
            Hedge::Not => F::ONE - x,
            Hedge::Very => x * x,
            Hedge::Somewhat => x.sqrt(),
            Hedge::Extremely => {
                if x <= F::HALF {
                    F::TWO * (x * x)
                } else {
                    let y = F::ONE - x;
                    F::ONE - F::TWO * (y * y)
                }
            }
            Hedge::Seldom => {
                if x <= F::HALF {
                    (F::HALF * x).sqrt()
                } else {
                    F::ONE - (F::HALF * (F::ONE - x)).sqrt()
                }
            }
        }
    }
}

/// Implication: how a rule's firing strength `w` shapes its consequent's set, `T(w, μ)`.
pub type Imp = TNorm;

/// A T-norm the kernel's generic paths apply ([`aggregate_at`], [`accumulate`], the smooth
/// and the sampled defuzzifiers): a named [`TNorm`] or a formula ([`NormFunction`],
/// fuzzylite's `NormFunction`). The closed-form paths take named norms only.
pub trait TNormOp<F: Float>: Copy {
    /// `a ⊗ b`.
    fn t(self, a: F, b: F) -> F;
    /// The named T-norm; `None` for a formula (no known kinks: never piecewise linear).
    fn named_t(self) -> Option<TNorm>;
}

/// An S-norm the kernel's generic paths apply: a named [`SNorm`] or a formula
/// ([`NormFunction`]). See [`TNormOp`].
pub trait SNormOp<F: Float>: Copy {
    /// `a ⊕ b`.
    fn s(self, a: F, b: F) -> F;
    /// The named S-norm; `None` for a formula.
    fn named_s(self) -> Option<SNorm>;
}

impl<F: Float> TNormOp<F> for TNorm {
    #[inline(always)]
    fn t(self, a: F, b: F) -> F {
        self.apply(a, b)
    }
    #[inline(always)]
    fn named_t(self) -> Option<TNorm> {
        Some(self)
    }
}

impl<F: Float> SNormOp<F> for SNorm {
    #[inline(always)]
    fn s(self, a: F, b: F) -> F {
        self.apply(a, b)
    }
    #[inline(always)]
    fn named_s(self) -> Option<SNorm> {
        Some(self)
    }
}

/// A norm written as a formula `f(a, b)` (fuzzylite's `NormFunction`, C++ `TNormFunction` /
/// `SNormFunction`): used as a T-norm or an S-norm, its value whatever the formula gives
/// (values outside [0, 1] and NaN included, as fuzzylite uses them). Every
/// `Fn(F, F) -> F + Copy` is one, a closure with no captures or with borrowed ones.
#[derive(Clone, Copy)]
pub struct NormFunction<G>(pub G);

impl<G> core::fmt::Debug for NormFunction<G> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("NormFunction")
    }
}

impl<F: Float, G: Fn(F, F) -> F + Copy> TNormOp<F> for NormFunction<G> {
    #[inline(always)]
    fn t(self, a: F, b: F) -> F {
        (self.0)(a, b)
    }
    #[inline(always)]
    fn named_t(self) -> Option<TNorm> {
        None
    }
}

impl<F: Float, G: Fn(F, F) -> F + Copy> SNormOp<F> for NormFunction<G> {
    #[inline(always)]
    fn s(self, a: F, b: F) -> F {
        (self.0)(a, b)
    }
    #[inline(always)]
    fn named_s(self) -> Option<SNorm> {
        None
    }
}

/// Aggregation of the implied sets of one output, pointwise: `S` folded from 0 in order.
pub type Agg = SNorm;

impl TNorm {
    /// `a ⊗ b`, exactly pyfuzzylite's formula, operation for operation.
    #[inline(always)]
    pub fn apply<F: Float>(self, a: F, b: F) -> F {
        match self {
            TNorm::Min => {
                if b < a {
                    b
                } else {
                    a
                }
            }
            TNorm::Product => a * b,
            TNorm::BoundedDifference => F::ZERO.max(a + b - F::ONE),
            TNorm::DrasticProduct => {
                if a.max(b) == F::ONE {
                    a.min(b)
                } else {
                    F::ZERO
                }
            }
            TNorm::EinsteinProduct => (a * b) / (F::TWO - (a + b - a * b)),
            TNorm::HamacherProduct => {
                if a + b != F::ZERO {
                    (a * b) / (a + b - a * b)
                } else {
                    F::ZERO
                }
            }
            TNorm::NilpotentMin => {
                if a + b > F::ONE {
                    a.min(b)
                } else {
                    F::ZERO
                }
            }
        }
    }

    /// `a_0 ⊗ a_1 ⊗ ...` folded left from the first value (as fuzzylite's left-associative
    /// tree computes `a and b and c`); 1 for no values.
    #[inline]
    pub fn fold<F: Float>(self, values: impl IntoIterator<Item = F>) -> F {
        let mut it = values.into_iter();
        match it.next() {
            Some(first) => it.fold(first, |acc, v| self.apply(acc, v)),
            None => F::ONE,
        }
    }

    /// Whether `T(w, μ)` of a piecewise-linear `μ` is piecewise linear with no kinks but the
    /// clip crossings the kernel knows (`Min`, `Product`): the closed-form path applies.
    pub const fn is_piecewise_linear(self) -> bool {
        matches!(self, TNorm::Min | TNorm::Product)
    }
}

impl SNorm {
    /// `a ⊕ b`, exactly pyfuzzylite's formula, operation for operation, but for `HamacherSum`
    /// (the same function, rewritten without its cancellation near `a = b = 1`).
    #[inline(always)]
    pub fn apply<F: Float>(self, a: F, b: F) -> F {
        match self {
            SNorm::Max => a.max(b),
            SNorm::ProbSum => a + b - a * b,
            SNorm::BoundedSum => F::ONE.min(a + b),
            SNorm::DrasticSum => {
                if a.min(b) == F::ZERO {
                    a.max(b)
                } else {
                    F::ONE
                }
            }
            SNorm::EinsteinSum => (a + b) / (F::ONE + a * b),
            // pyfuzzylite's `(a + b - 2ab) / (1 - ab)` rewritten as `1 - (1-a)(1-b) / (1-ab)`,
            // the same function: near `a = b = 1` pyfuzzylite's numerator cancels (in f32,
            // `S(1, 0.99999875)` gives 1.0476 where the exact value is 1, as for every `S(1, b)`),
            // this form keeps `1 - a` and `1 - b` exact there (away from 1 the two agree to the
            // last bits).
            SNorm::HamacherSum => {
                if a * b != F::ONE {
                    F::ONE - ((F::ONE - a) * (F::ONE - b)) / (F::ONE - a * b)
                } else {
                    F::ONE
                }
            }
            SNorm::NilpotentMax => {
                if a + b < F::ONE {
                    a.max(b)
                } else {
                    F::ONE
                }
            }
            SNorm::NormalizedSum => (a + b) / F::ONE.max(a + b),
            SNorm::Sum => a + b,
        }
    }

    /// `a_0 ⊕ a_1 ⊕ ...` folded left from the first value; 0 for no values.
    #[inline]
    pub fn fold<F: Float>(self, values: impl IntoIterator<Item = F>) -> F {
        let mut it = values.into_iter();
        match it.next() {
            Some(first) => it.fold(first, |acc, v| self.apply(acc, v)),
            None => F::ZERO,
        }
    }

    /// Whether the aggregate of piecewise-linear implied sets is piecewise linear and the
    /// closed-form path knows its kinks (`Max`, `Sum`, `BoundedSum`, `NormalizedSum`).
    pub const fn is_piecewise_linear(self) -> bool {
        matches!(self, SNorm::Max | SNorm::Sum | SNorm::BoundedSum | SNorm::NormalizedSum)
    }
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
    /// Mean of maximum: the mean of the set where the aggregate takes its maximum, by
    /// length (the midpoint of a single plateau; plateaus weighted by their lengths), as
    /// fuzzylite 7, pyfuzzylite 8 and MATLAB average their maximising samples. Where the set
    /// has no length (isolated peaks), the midpoint of the smallest and the largest.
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

/// The implied membership of one rule: `T(w, μ)` ([`TNorm::apply`]).
#[inline(always)]
pub fn imply<F: Float, I: TNormOp<F>>(imp: I, w: F, mu: F) -> F {
    imp.t(w, mu)
}

/// The aggregated membership at `y` of `sets` on `terms` (sets on a missing term are
/// ignored).
#[inline]
pub fn aggregate_at<F: Float, I: TNormOp<F>, A: SNormOp<F>>(
    terms: &[Mf<'_, F>],
    sets: &[ImpliedSet<F>],
    imp: I,
    agg: A,
    y: F,
) -> F {
    let mut acc = F::ZERO;
    for s in sets {
        if !positive(s.strength) {
            continue;
        }
        let Some(t) = terms.get(s.term) else { continue };
        let v = imply(imp, s.strength, t.at(y));
        acc = agg.s(acc, v);
    }
    acc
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
    weighted(degrees, average, |t, w| terms.get(t).and_then(|m| m.tsukamoto(w)))
}

/// fuzzylite's inverse Tsukamoto inference (`WeightedAverage` / `WeightedSum` of type
/// `TakagiSugeno` on membership functions, pyfuzzylite's `WeightedAverage.defuzzify`):
/// as [`tsukamoto`], but each concluded term at degree `w` gives `z = terms[term].at(w)`,
/// its membership *at the degree* (values outside [0, 1] used as they are). A missing term
/// counts as NaN.
#[inline]
pub fn inverse_tsukamoto<F: Float>(terms: &[Mf<'_, F>], degrees: &[(usize, F)], average: bool) -> F {
    weighted(degrees, average, |t, w| terms.get(t).map(|m| m.at(w)))
}

/// `Σ w z / Σ w` (`average`) or `Σ w z` over `degrees`, `z = value(term, w)` (`None`: NaN),
/// summed in order; NaN without degrees.
#[inline]
fn weighted<F: Float>(degrees: &[(usize, F)], average: bool, value: impl Fn(usize, F) -> Option<F>) -> F {
    if degrees.is_empty() {
        return F::NAN;
    }
    let (mut swz, mut sw) = (F::ZERO, F::ZERO);
    for &(t, w) in degrees {
        let z = value(t, w).unwrap_or(F::NAN);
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
/// reads an output (`if Power is LOW then ...`): the aggregation's S-norm
/// ([`SNorm::apply`]) of `acc` and `w`. Strengths that are not positive (0, NaN) leave `acc` as it is. Fold
/// from 0 over the rules that conclude the term, in rule order.
#[inline]
pub fn accumulate<F: Float, A: SNormOp<F>>(agg: A, acc: F, w: F) -> F {
    if !positive(w) {
        return acc;
    }
    agg.s(acc, w)
}

/// The term of the largest implied set at `y` (`usize::MAX` where none is positive): the
/// label whose changes are the kinks of a max aggregate.
#[inline]
pub(crate) fn top_term<F: Float, I: TNormOp<F>>(terms: &[Mf<'_, F>], sets: &[ImpliedSet<F>], imp: I, y: F) -> usize {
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

/// SOM or LOM from the smallest and largest maximising points; for MOM, their midpoint
/// (MOM's value when the maximising set is one interval or has no length).
#[inline]
pub(crate) fn pick<F: Float>(kind: Kind, som: F, lom: F) -> F {
    match kind {
        Kind::Smallest => som,
        Kind::Largest => lom,
        _ => F::HALF * (som + lom),
    }
}

/// MOM over plateaus of total length `len > 0` and first moment `moment`, kept inside
/// `[som, lom]` against rounding.
#[inline]
pub(crate) fn plateau_mean<F: Float>(moment: F, len: F, som: F, lom: F) -> F {
    let y = moment / len;
    if y < som {
        som
    } else if y > lom {
        lom
    } else {
        y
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
    /// The pushed elements, for as long as the buffer is borrowed.
    #[inline]
    pub(crate) fn into_slice(self) -> &'b [T] {
        let v: &'b [T] = self.v;
        &v[..self.n]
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
pub(crate) fn special_points<F: Float, I: TNormOp<F>>(
    terms: &[Mf<'_, F>],
    sets: &[ImpliedSet<F>],
    imp: I,
    lo: F,
    hi: F,
    out: &mut List<'_, F>,
) {
    // A formula's kinks are unknown: the terms' own points only (as for `Product`, which
    // adds no clip crossings).
    let imp = imp.named_t().unwrap_or(Imp::Product);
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

#[cfg(test)]
mod tests {
    use super::{inverse_tsukamoto, tsukamoto, SNorm};
    use crate::Mf;

    /// The Hamacher sum is pyfuzzylite's formula away from 1 and does not cancel near it:
    /// `S(1, b) = 1` for every `b` in f32 too, where `(a + b - 2ab) / (1 - ab)` gives 1.0476
    /// at `b = 0.99999875` (`1 + b` rounds; found by `codegen_f32` in the release build).
    #[test]
    fn hamacher_sum_is_fuzzylites_and_exact_near_one() {
        let grid = (0..=40).map(|k| k as f64 / 40.0);
        for a in grid.clone() {
            for b in grid.clone() {
                let want = if a * b != 1.0 {
                    (a + b - 2.0 * a * b) / (1.0 - a * b)
                } else {
                    1.0
                };
                // 1e-12: pyfuzzylite's own rounding near 1 (`S(0.9, 1)` = 1 - 1.1e-15 there).
                assert!((SNorm::HamacherSum.apply(a, b) - want).abs() < 1e-12, "S({a}, {b})");
            }
        }
        for k in 1..=1000 {
            let b = 1.0f32 - k as f32 * (f32::EPSILON / 2.0);
            assert_eq!(SNorm::HamacherSum.apply(1.0f32, b), 1.0, "S(1, {b})");
            assert_eq!(SNorm::HamacherSum.apply(b, 1.0f32), 1.0, "S({b}, 1)");
        }
    }

    /// Inverse Tsukamoto weighs each term's membership at its degree; Tsukamoto the point
    /// where the term reaches it (on the same ramp: `z = w` against `z = w`, then apart).
    #[test]
    fn inverse_tsukamoto_takes_the_membership_at_the_degree() {
        let terms = [Mf::Tri(0.0, 0.2, 0.6), Mf::Ramp(0.0, 2.0), Mf::Gauss(0.7, 0.2)];
        let degrees = [(0, 0.4), (2, 0.6)];
        let g = (-(0.1f64 * 0.1) / (2.0 * 0.04)).exp();
        let want = (0.4 * 0.5 + 0.6 * g) / 1.0;
        assert!((inverse_tsukamoto(&terms, &degrees, true) - want).abs() < 1e-15);
        assert!((inverse_tsukamoto(&terms, &degrees, false) - want).abs() < 1e-15);
        // On `ramp(0, 2)` at w = 0.5: μ(0.5) = 0.25, the inverse 1.
        assert_eq!(inverse_tsukamoto(&terms, &[(1, 0.5)], true), 0.25);
        assert_eq!(tsukamoto(&terms, &[(1, 0.5)], true), 1.0);
        // No degrees, a missing term: NaN (the caller's default).
        assert!(inverse_tsukamoto::<f64>(&terms, &[], true).is_nan());
        assert!(inverse_tsukamoto(&terms, &[(7, 0.5)], true).is_nan());
    }
}
