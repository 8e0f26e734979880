//! Exact defuzzification of piecewise-linear aggregates, in closed form.

use crate::float::Float;
use crate::mf::Mf;
use crate::ops::{
    imply, pick, plateau_mean, positive, special_points, Agg, Imp, ImpliedSet, Kind, List, MAX_TOLERANCE,
};

/// One straight piece of an aggregate: from `(x0, f0)` to `(x1, f1)`, `x0 < x1`.
///
/// The values are the one-sided limits at the ends, so a vertical edge of the aggregate
/// shows as two consecutive segments whose shared end has different values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seg<F> {
    /// Left end.
    pub x0: F,
    /// Right end.
    pub x1: F,
    /// Value just right of `x0`.
    pub f0: F,
    /// Value just left of `x1`.
    pub f1: F,
}

/// The scratch space of the piecewise-linear path, sized for one output by [`Sizes`].
///
/// [`Sizes`]: crate::Sizes
pub struct PwlScratch<'b, F> {
    /// The breakpoints.
    pub points: &'b mut [F],
    /// The implied sets' end values on one interval.
    pub lines: &'b mut [(F, F)],
    /// The split points of the upper envelope on one interval.
    pub splits: &'b mut [F],
}

/// Call `seg` for every straight segment of the aggregate of `sets` (on piecewise-linear
/// terms) over `[lo, hi]`, left to right; segments where the aggregate is 0 are omitted.
///
/// The breakpoints are `lo`, `hi` and the special points of every set; on each interval
/// between them every implied set is a line, and the aggregate is one segment (`Sum`),
/// one or two split where the sum crosses 1 (`BoundedSum`, `NormalizedSum`), or the upper
/// envelope split at every pairwise crossing (`Max`). The other aggregations are not
/// piecewise linear and give nothing; so do implications other than `Min` and `Product`
/// (see [`SNorm::is_piecewise_linear`], [`TNorm::is_piecewise_linear`]).
///
/// [`SNorm::is_piecewise_linear`]: crate::SNorm::is_piecewise_linear
/// [`TNorm::is_piecewise_linear`]: crate::TNorm::is_piecewise_linear
#[allow(clippy::too_many_arguments)]
pub fn segments<F: Float>(
    terms: &[Mf<'_, F>],
    sets: &[ImpliedSet<F>],
    imp: Imp,
    agg: Agg,
    lo: F,
    hi: F,
    scratch: &mut PwlScratch<'_, F>,
    mut seg: impl FnMut(Seg<F>),
) {
    let mut bps = List::new(&mut *scratch.points);
    special_points(terms, sets, imp, lo, hi, &mut bps);
    let bps = bps.as_slice();
    let mut push = |x0: F, x1: F, f0: F, f1: F| seg(Seg { x0, x1, f0, f1 });
    for i in 1..bps.len() {
        let (p, q) = (bps[i - 1], bps[i]);
        if q <= p {
            continue;
        }
        // The implied sets are linear on [p, q]: collect their end values.
        let mut vals = List::new(&mut *scratch.lines);
        for s in sets {
            if !positive(s.strength) {
                continue;
            }
            let Some(t) = terms.get(s.term) else { continue };
            let (f0, f1) = t.linear_piece(p, q);
            let g0 = imply(imp, s.strength, f0);
            let g1 = imply(imp, s.strength, f1);
            if g0 > F::ZERO || g1 > F::ZERO {
                vals.push((g0, g1));
            }
        }
        let vals = vals.as_slice();
        match vals.len() {
            0 => {}
            1 => {
                let (g0, g1) = vals[0];
                match agg {
                    Agg::BoundedSum | Agg::NormalizedSum => push(p, q, g0.min(F::ONE), g1.min(F::ONE)),
                    Agg::Max | Agg::Sum => push(p, q, g0, g1),
                    _ => {}
                }
            }
            _ => match agg {
                Agg::Sum | Agg::BoundedSum | Agg::NormalizedSum => {
                    let (mut s0, mut s1) = (F::ZERO, F::ZERO);
                    for &(g0, g1) in vals {
                        s0 += g0;
                        s1 += g1;
                    }
                    let one = F::ONE;
                    if agg == Agg::Sum {
                        push(p, q, s0, s1);
                    } else if (s0 < one && s1 > one) || (s0 > one && s1 < one) {
                        let x = p + (q - p) * ((one - s0) / (s1 - s0));
                        if x > p && x < q {
                            push(p, x, s0.min(one), one);
                            push(x, q, one, s1.min(one));
                        } else {
                            push(p, q, s0.min(one), s1.min(one));
                        }
                    } else {
                        push(p, q, s0.min(one), s1.min(one));
                    }
                }
                Agg::Max => envelope(vals, p, q, &mut *scratch.splits, &mut push),
                _ => {}
            },
        }
    }
}

/// The upper envelope of the lines `vals` on `[p, q]`, split at their pairwise crossings.
fn envelope<F: Float>(vals: &[(F, F)], p: F, q: F, splits: &mut [F], push: &mut impl FnMut(F, F, F, F)) {
    let mut sub = List::new(splits);
    sub.push(p);
    sub.push(q);
    for a in 0..vals.len() {
        for b in a + 1..vals.len() {
            let d0 = vals[a].0 - vals[b].0;
            let d1 = vals[a].1 - vals[b].1;
            if (d0 < F::ZERO && d1 > F::ZERO) || (d0 > F::ZERO && d1 < F::ZERO) {
                let x = p + (q - p) * (d0 / (d0 - d1));
                if x > p && x < q {
                    sub.push(x);
                }
            }
        }
    }
    if sub.len() > 3 {
        sub.sort_dedup();
    } else if sub.len() == 3 {
        sub.as_mut_slice().swap(1, 2);
    }
    let at = |x: F| -> F {
        let t = (x - p) / (q - p);
        vals.iter()
            .fold(F::ZERO, |m, &(g0, g1)| m.max((F::ONE - t) * g0 + t * g1))
    };
    let sub = sub.as_slice();
    let mut x0 = p;
    let mut f0 = at(p);
    for &x1 in &sub[1..] {
        let f1 = at(x1);
        if x1 > x0 {
            push(x0, x1, f0, f1);
        }
        x0 = x1;
        f0 = f1;
    }
}

/// `(∫ μ, ∫ y μ)` of one segment.
#[inline]
fn area_moment<F: Float>(s: &Seg<F>) -> (F, F) {
    let h = s.x1 - s.x0;
    let two = F::TWO;
    (
        h * (s.f0 + s.f1) * F::HALF,
        h / F::of(6.0) * (s.f0 * (two * s.x0 + s.x1) + s.f1 * (s.x0 + two * s.x1)),
    )
}

/// Exact defuzzification of the piecewise-linear aggregate of `sets` over `[lo, hi]`:
/// `None` when its area (centroid, bisector) or maximum (maxima) is zero.
///
/// - centroid: moment / area, both summed over the segments in closed form;
/// - bisector: the smallest `y` with `∫_lo^y μ = area / 2`, the stable root of the
///   quadratic on the segment where the running area reaches half;
/// - maxima: the segment ends whose value is `>= m - 1e-12 max(1, m)`, then SOM, LOM, or
///   their midpoint.
#[allow(clippy::too_many_arguments)]
pub fn defuzzify<F: Float>(
    terms: &[Mf<'_, F>],
    sets: &[ImpliedSet<F>],
    imp: Imp,
    agg: Agg,
    lo: F,
    hi: F,
    kind: Kind,
    scratch: &mut PwlScratch<'_, F>,
) -> Option<F> {
    let (mut area, mut moment, mut m) = (F::ZERO, F::ZERO, F::ZERO);
    segments(terms, sets, imp, agg, lo, hi, scratch, |s| {
        let (a, mo) = area_moment(&s);
        area += a;
        moment += mo;
        m = m.max(s.f0).max(s.f1);
    });
    match kind {
        Kind::Centroid => {
            if positive(area) {
                Some(moment / area)
            } else {
                None
            }
        }
        Kind::Bisector => {
            if !positive(area) {
                return None;
            }
            let target = F::HALF * area;
            let mut cum = F::ZERO;
            let (mut found, mut last) = (None, None);
            segments(terms, sets, imp, agg, lo, hi, scratch, |s| {
                last = Some(s.x1);
                if found.is_some() {
                    return;
                }
                let h = s.x1 - s.x0;
                let a = area_moment(&s).0;
                if cum + a >= target {
                    let t = target - cum;
                    if t <= F::ZERO {
                        found = Some(s.x0);
                        return;
                    }
                    // ∫_0^d (f0 + k u) du = t  ⇒  d = 2t / (f0 + sqrt(f0² + 2 k t)).
                    let k = (s.f1 - s.f0) / h;
                    let disc = (s.f0 * s.f0 + F::TWO * k * t).max(F::ZERO);
                    let den = s.f0 + disc.sqrt();
                    let d = if den > F::ZERO { F::TWO * t / den } else { h };
                    let d = if d < F::ZERO {
                        F::ZERO
                    } else if d > h {
                        h
                    } else {
                        d
                    };
                    found = Some(s.x0 + d);
                    return;
                }
                cum += a;
            });
            found.or(last)
        }
        Kind::Smallest | Kind::Largest | Kind::Mean => {
            if !positive(m) {
                return None;
            }
            let thr = m - F::of(MAX_TOLERANCE) * m.max(F::ONE);
            let (mut som, mut lom) = (F::INFINITY, F::NEG_INFINITY);
            // The plateaus: segments at the maximum at both ends (linear, so all along).
            let (mut len, mut moment) = (F::ZERO, F::ZERO);
            segments(terms, sets, imp, agg, lo, hi, scratch, |s| {
                if s.f0 >= thr {
                    som = som.min(s.x0);
                    lom = lom.max(s.x0);
                }
                if s.f1 >= thr {
                    som = som.min(s.x1);
                    lom = lom.max(s.x1);
                }
                if s.f0 >= thr && s.f1 >= thr {
                    let h = s.x1 - s.x0;
                    len += h;
                    moment += h * F::HALF * (s.x0 + s.x1);
                }
            });
            if som > lom {
                None
            } else if kind == Kind::Mean && len > F::ZERO {
                Some(plateau_mean(moment, len, som, lom))
            } else {
                Some(pick(kind, som, lom))
            }
        }
    }
}
