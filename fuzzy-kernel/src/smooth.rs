//! Numeric defuzzification of aggregates with smooth terms: adaptive Gauss–Kronrod
//! quadrature for the centroid and bisector, dense sampling plus golden-section search for
//! the maxima.

use crate::float::Float;
use crate::mf::Mf;
use crate::ops::{
    aggregate_at, pick, plateau_mean, positive, special_points, top_term, Agg, Imp, ImpliedSet, Kind, List, SNormOp,
    TNormOp, MAX_TOLERANCE,
};

/// Absolute tolerance on both `∫ μ` and `∫ y μ`.
const ABS_TOL: f64 = 1e-10;
/// Relative floor of the tolerance, so huge universes still converge. Never below
/// [`REL_TOL_ULPS`] machine epsilons of the number type, which its rounding can reach
/// (`f64`: 1e-13 = 450 ε; `f32`: 16 ε ≈ 1.9e-6, since 1e-13 is below `f32`'s rounding
/// and the quadrature would bisect to its limit on every call).
const REL_TOL: f64 = 1e-13;
/// The relative tolerance in machine epsilons at least (see [`REL_TOL`]).
const REL_TOL_ULPS: f64 = 16.0;
/// Samples (intervals) of the maximum search: `MAX_SAMPLES + 1` equally spaced points.
pub const MAX_SAMPLES: usize = 10_000;
/// At most this many local maxima are refined by golden-section search.
const MAX_REFINEMENTS: usize = 256;
/// Equal parts the universe is cut into when some implied set is a caller's function
/// ([`Mf::Fn`], which has no special points of its own).
pub const FN_SPLITS: usize = 32;
/// Samples per interval (between consecutive special points) of the crossing search.
pub const CROSS_SAMPLES: usize = 8;
/// Bisections of the adaptive quadrature beyond the initial intervals (bounds the work and
/// the scratch space; reached only by pathological sets).
pub const QUADRATURE_SPLITS: usize = 240;

/// Kronrod 15-point nodes on `[-1, 1]` (positive half, descending; the last is 0).
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Kronrod 15-point weights, matching [`XGK`].
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_18,
    0.140_653_259_715_525_92,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_83,
];
/// Gauss 7-point weights for the nodes `XGK[1], XGK[3], XGK[5], XGK[7]`.
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// One subinterval of the adaptive quadrature with its Kronrod estimates and errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece<F> {
    a: F,
    b: F,
    /// `∫_a^b μ` (Kronrod).
    i0: F,
    /// `∫_a^b y μ` (Kronrod).
    i1: F,
    /// `|Kronrod - Gauss|` for `i0`.
    e0: F,
    /// `|Kronrod - Gauss|` for `i1`.
    e1: F,
}

impl<F: Float> Piece<F> {
    /// An empty piece (to initialise scratch arrays).
    pub const ZERO: Piece<F> = Piece {
        a: F::ZERO,
        b: F::ZERO,
        i0: F::ZERO,
        i1: F::ZERO,
        e0: F::ZERO,
        e1: F::ZERO,
    };
}

/// The scratch space of the smooth path, sized for one output by [`Sizes`].
///
/// [`Sizes`]: crate::Sizes
pub struct SmoothScratch<'b, F> {
    /// The special points and crossings.
    pub points: &'b mut [F],
    /// The quadrature's subintervals (unused by the maxima).
    pub pieces: &'b mut [Piece<F>],
}

/// Numeric defuzzification of the aggregate of `sets` over `[lo, hi]`; `None` when its
/// area (centroid, bisector) or maximum (maxima) is zero.
///
/// The special points (`lo`, `hi`, every set's, and with `Max` / `BoundedSum` the kinks
/// where the largest set changes / the sum reaches 1, found by [`add_crossings`]) seed the
/// quadrature and the maximum search. A formula norm ([`crate::NormFunction`]) has no
/// known kinks: as the smooth norms (`Product`, `ProbSum`, ...), it adds none, and the
/// quadrature integrates it to the same tolerance.
#[allow(clippy::too_many_arguments)]
pub fn defuzzify<F: Float, I: TNormOp<F>, A: SNormOp<F>>(
    terms: &[Mf<'_, F>],
    sets: &[ImpliedSet<F>],
    imp: I,
    agg: A,
    lo: F,
    hi: F,
    kind: Kind,
    scratch: &mut SmoothScratch<'_, F>,
) -> Option<F> {
    let f = |y: F| aggregate_at(terms, sets, imp, agg, y);
    let pts = seed_points(terms, sets, imp, agg, lo, hi, &mut *scratch.points);
    match kind {
        Kind::Centroid => centroid(&f, pts, scratch.pieces),
        Kind::Bisector => bisector(&f, pts, scratch.pieces),
        Kind::Smallest | Kind::Largest => maxima(&f, pts, lo, hi).map(|(som, lom)| pick(kind, som, lom)),
        Kind::Mean => maxima(&f, pts, lo, hi).map(|(som, lom)| mean_of_maximum(&f, lo, hi, som, lom)),
    }
}

/// `∫ agg` over `[lo, hi]` by the centroid's adaptive quadrature (to its tolerance,
/// `max(1e-10, 1e-13 |∫|)`), for a caller that needs the area itself (the fixed-point
/// emitter's per-point bounds read the exact area).
#[allow(clippy::too_many_arguments)]
pub fn area<F: Float, I: TNormOp<F>, A: SNormOp<F>>(
    terms: &[Mf<'_, F>],
    sets: &[ImpliedSet<F>],
    imp: I,
    agg: A,
    lo: F,
    hi: F,
    scratch: &mut SmoothScratch<'_, F>,
) -> F {
    let f = |y: F| aggregate_at(terms, sets, imp, agg, y);
    let pts = seed_points(terms, sets, imp, agg, lo, hi, &mut *scratch.points);
    integrate(&f, pts, scratch.pieces).1
}

/// The points that seed the quadrature and the maximum search (see [`defuzzify`]), sorted
/// and distinct, in `points`.
fn seed_points<'p, F: Float, I: TNormOp<F>, A: SNormOp<F>>(
    terms: &[Mf<'_, F>],
    sets: &[ImpliedSet<F>],
    imp: I,
    agg: A,
    lo: F,
    hi: F,
    points: &'p mut [F],
) -> &'p [F] {
    let f = |y: F| aggregate_at(terms, sets, imp, agg, y);
    let mut pts = List::new(points);
    special_points(terms, sets, imp, lo, hi, &mut pts);
    // A caller's function has no known special points: the universe is cut into
    // `FN_SPLITS` equal parts, and where it becomes positive (the end of a piece written as
    // `(x < a) * ...`) and where it crosses its clipping strength are searched for as the
    // other crossings are (so at a sample spacing of 1/256 of the universe at most), one set
    // and one question at a time. What changes and changes back within one sample step is
    // not seen (the quadrature still integrates it, as well as it samples it).
    let functions = sets
        .iter()
        .any(|s| positive(s.strength) && matches!(terms.get(s.term), Some(Mf::Fn(_))));
    if functions {
        for k in 1..FN_SPLITS {
            pts.push(lo + (hi - lo) * (F::of_usize(k) / F::of_usize(FN_SPLITS)));
        }
        pts.sort_dedup();
    }
    for s in sets.iter().filter(|s| positive(s.strength)) {
        if let Some(t @ Mf::Fn(_)) = terms.get(s.term) {
            add_crossings(&|y: F| usize::from(positive(t.at(y))), &mut pts);
            if imp.named_t() == Some(Imp::Min) {
                add_crossings(&|y: F| usize::from(t.at(y) >= s.strength), &mut pts);
            }
        }
    }
    match agg.named_s() {
        Some(Agg::Max) => add_crossings(&|y: F| top_term(terms, sets, imp, y), &mut pts),
        // The aggregations that saturate at 1 have a kink or a jump where they reach it.
        Some(Agg::BoundedSum | Agg::NormalizedSum | Agg::NilpotentMax | Agg::DrasticSum) => {
            add_crossings(&|y: F| usize::from(f(y) >= F::ONE), &mut pts)
        }
        Some(Agg::Sum | Agg::ProbSum | Agg::EinsteinSum | Agg::HamacherSum) | None => {}
    }
    pts.into_slice()
}

/// Adds to `pts` (sorted, distinct; left so) the kinks of the aggregate that are not
/// special points of a single set: where `label(y)` changes. Each interval `[a, b]` between
/// consecutive points is sampled at `a + k ((b - a) / CROSS_SAMPLES)`, `k = 0..CROSS_SAMPLES`
/// (the last exactly `b`); between two consecutive samples with different labels,
/// bisection (at most 100 steps, down to adjacent floats) gives one point, the right end of
/// the final bracket. A label that changes and changes back within one sample step is not
/// seen. At most `CROSS_SAMPLES` points are added per interval.
fn add_crossings<F: Float, L: Fn(F) -> usize>(label: &L, pts: &mut List<'_, F>) {
    let n = pts.len();
    for i in 1..n {
        let (a, b) = (pts.as_slice()[i - 1], pts.as_slice()[i]);
        let step = (b - a) / F::of_usize(CROSS_SAMPLES);
        let mut y0 = a;
        let mut l0 = label(a);
        for k in 1..=CROSS_SAMPLES {
            let y1 = if k == CROSS_SAMPLES {
                b
            } else {
                a + F::of_usize(k) * step
            };
            let l1 = label(y1);
            if l1 != l0 {
                pts.push(crossing(label, y0, l0, y1));
            }
            (y0, l0) = (y1, l1);
        }
    }
    if pts.len() > n {
        pts.sort_dedup();
    }
}

/// Bisection for the end of the region starting at `lo` where `label` is `l0`, within
/// `[lo, hi]` (`label(hi) != l0`); returns the right end of the final bracket.
fn crossing<F: Float, L: Fn(F) -> usize>(label: &L, mut lo: F, l0: usize, mut hi: F) -> F {
    for _ in 0..100 {
        let mid = F::HALF * (lo + hi);
        if !(mid > lo && mid < hi) {
            break;
        }
        if label(mid) == l0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// Gauss–Kronrod 7-15 on `[a, b]` for `∫ f` and `∫ y f` at once.
fn gk15<F: Float, G: Fn(F) -> F>(f: &G, a: F, b: F) -> Piece<F> {
    let c = F::HALF * (a + b);
    let h = F::HALF * (b - a);
    let fc = f(c);
    let mut k0 = F::of(WGK[7]) * fc;
    let mut k1 = F::of(WGK[7]) * fc * c;
    let mut g0 = F::of(WG[3]) * fc;
    let mut g1 = F::of(WG[3]) * fc * c;
    for j in 0..7 {
        let dx = h * F::of(XGK[j]);
        let (yl, yr) = (c - dx, c + dx);
        let (fl, fr) = (f(yl), f(yr));
        let s0 = fl + fr;
        let s1 = fl * yl + fr * yr;
        k0 += F::of(WGK[j]) * s0;
        k1 += F::of(WGK[j]) * s1;
        if j % 2 == 1 {
            g0 += F::of(WG[j / 2]) * s0;
            g1 += F::of(WG[j / 2]) * s1;
        }
    }
    Piece {
        a,
        b,
        i0: k0 * h,
        i1: k1 * h,
        e0: ((k0 - g0) * h).abs(),
        e1: ((k1 - g1) * h).abs(),
    }
}

/// Globally adaptive quadrature of `∫ f` and `∫ y f` over `[pts[0], pts[last]]`, first
/// split at every point of `pts`. Repeatedly bisects the subinterval with the largest error
/// relative to the tolerance until both total errors are within `max(1e-10, 1e-13 |I|)`
/// (`f32`: `max(1e-10, 16 ε |I|)`, see [`REL_TOL`]) or
/// `pieces` is full. Returns the number of subintervals (left in `pieces`, sorted) and
/// `(∫ f, ∫ y f)`.
fn integrate<F: Float, G: Fn(F) -> F>(f: &G, pts: &[F], pieces: &mut [Piece<F>]) -> (usize, F, F) {
    let cap = pieces.len();
    let mut n = 0;
    for w in pts.windows(2) {
        if w[1] > w[0] && n < cap {
            pieces[n] = gk15(f, w[0], w[1]);
            n += 1;
        }
    }
    let (abs_tol, rel_tol) = (F::of(ABS_TOL), F::of(REL_TOL).max(F::of(REL_TOL_ULPS) * F::EPSILON));
    loop {
        let (mut t0, mut t1, mut e0, mut e1) = (F::ZERO, F::ZERO, F::ZERO, F::ZERO);
        for p in &pieces[..n] {
            t0 += p.i0;
            t1 += p.i1;
            e0 += p.e0;
            e1 += p.e1;
        }
        let tol0 = abs_tol.max(rel_tol * t0.abs());
        let tol1 = abs_tol.max(rel_tol * t1.abs());
        if (e0 <= tol0 && e1 <= tol1) || n >= cap {
            break;
        }
        let mut worst = None;
        let mut worst_err = F::ZERO;
        for (i, p) in pieces[..n].iter().enumerate() {
            let mid = F::HALF * (p.a + p.b);
            if !(mid > p.a && mid < p.b) {
                continue; // cannot be split any further
            }
            let err = (p.e0 / tol0).max(p.e1 / tol1);
            if err > worst_err {
                worst_err = err;
                worst = Some(i);
            }
        }
        let Some(i) = worst else { break };
        let p = pieces[i];
        let mid = F::HALF * (p.a + p.b);
        pieces[i] = gk15(f, p.a, mid);
        pieces[n] = gk15(f, mid, p.b);
        n += 1;
    }
    pieces[..n].sort_unstable_by(|x, y| x.a.total_cmp(&y.a));
    let (mut t0, mut t1) = (F::ZERO, F::ZERO);
    for p in &pieces[..n] {
        t0 += p.i0;
        t1 += p.i1;
    }
    (n, t0, t1)
}

/// Whether a computed `area` over `[pts[0], pts[last]]` is an area at all: above
/// `1e-13 (hi - lo)`, the quadrature's relative floor times the universe width (so a set
/// that is non-zero only at isolated points, which the quadrature may sample exactly, e.g.
/// a drastic product implied set at a triangle's peak, has none).
fn has_area<F: Float>(area: F, pts: &[F]) -> bool {
    let width = match (pts.first(), pts.last()) {
        (Some(&lo), Some(&hi)) => hi - lo,
        _ => F::ZERO,
    };
    positive(area) && area > F::of(REL_TOL) * width
}

/// Centroid by adaptive quadrature; `None` when there is no area ([`has_area`]).
fn centroid<F: Float, G: Fn(F) -> F>(f: &G, pts: &[F], pieces: &mut [Piece<F>]) -> Option<F> {
    let (_, area, moment) = integrate(f, pts, pieces);
    if has_area(area, pts) {
        Some(moment / area)
    } else {
        None
    }
}

/// Bisector: integrate adaptively, find the subinterval where the running area reaches
/// half, then bisect `y` inside it (each step one Gauss–Kronrod integral over `[piece
/// start, y]`, at most 200) until the bracket cannot shrink; the upper end of the bracket.
fn bisector<F: Float, G: Fn(F) -> F>(f: &G, pts: &[F], pieces: &mut [Piece<F>]) -> Option<F> {
    let (n, area, _) = integrate(f, pts, pieces);
    if !has_area(area, pts) {
        return None;
    }
    let target = F::HALF * area;
    let mut cum = F::ZERO;
    for p in &pieces[..n] {
        if cum + p.i0 >= target {
            let (mut lo, mut hi) = (p.a, p.b);
            for _ in 0..200 {
                let mid = F::HALF * (lo + hi);
                if !(mid > lo && mid < hi) {
                    break;
                }
                if cum + gk15(f, p.a, mid).i0 >= target {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(hi);
        }
        cum += p.i0;
    }
    pieces[..n].last().map(|p| p.b)
}

/// Golden-section search for a maximum of `f` on `[a, b]`; ties keep the left part.
fn golden<F: Float, G: Fn(F) -> F>(f: &G, mut a: F, mut b: F) -> (F, F) {
    let g = F::of(0.618_033_988_749_894_8);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let mut fc = f(c);
    let mut fd = f(d);
    for _ in 0..100 {
        if !(c > a && d > c && b > d) {
            break;
        }
        if fc >= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    if fc >= fd {
        (c, fc)
    } else {
        (d, fd)
    }
}

/// Smallest and largest maximising points of `f` on `[lo, hi]`: the candidates are the
/// special points `pts`, `MAX_SAMPLES + 1` equally spaced samples (the last is `hi`), and a
/// golden-section refinement of each strict local maximum among the samples (bracketed by
/// its neighbours; the first 256). With `m` the largest candidate value, the smallest and
/// largest candidate with value `>= m - 1e-12 max(1, m)`, each then moved outwards by
/// bisection (within one sample step) to the end of the region where `f` keeps its value.
/// `None` when `m == 0`. Needs no storage: the candidates are generated twice.
fn maxima<F: Float, G: Fn(F) -> F>(f: &G, pts: &[F], lo: F, hi: F) -> Option<(F, F)> {
    let step = (hi - lo) / F::of_usize(MAX_SAMPLES);
    let y_at = |i: usize| {
        if i == MAX_SAMPLES {
            hi
        } else {
            lo + F::of_usize(i) * step
        }
    };
    // Every candidate `(y, f(y))`, in a fixed order.
    let candidates = |take: &mut dyn FnMut(F, F)| {
        for &y in pts {
            take(y, f(y));
        }
        let (mut l, mut v) = (F::ZERO, f(y_at(0)));
        take(y_at(0), v);
        let mut refined = 0;
        for i in 1..=MAX_SAMPLES {
            let r = f(y_at(i));
            take(y_at(i), r);
            // `l`, `v`, `r` are the samples i - 2, i - 1, i.
            if i >= 2 && v > F::ZERO && v >= l && v >= r && (v > l || v > r) && refined < MAX_REFINEMENTS {
                refined += 1;
                let (y, fy) = golden(f, y_at(i - 2), y_at(i));
                take(y, fy);
            }
            (l, v) = (v, r);
        }
    };
    let mut m = F::ZERO;
    candidates(&mut |_, v| m = m.max(v));
    if !positive(m) {
        return None;
    }
    let thr = m - F::of(MAX_TOLERANCE) * m.max(F::ONE);
    let (mut som, mut lom) = (F::INFINITY, F::NEG_INFINITY);
    candidates(&mut |y, v| {
        if v >= thr {
            som = som.min(y);
            lom = lom.max(y);
        }
    });
    if som > lom || som.is_nan() || lom.is_nan() {
        return None;
    }
    // Move each end to the end of the region where μ keeps the candidate's value (a
    // plateau: clipped sets, or a bounded sum at 1), which lies within one sample step.
    let som = extend(f, som, (som - step).max(lo));
    let lom = extend(f, lom, (lom + step).min(hi));
    Some((som.min(lom), lom.max(som)))
}

/// MOM given the smallest and largest maximisers: the mean by length of the plateaus,
/// each a run of the `MAX_SAMPLES + 1` samples at the maximum (within `1e-12 max(1, m)`)
/// whose ends are moved outwards by bisection as in [`maxima`]. A plateau narrower than a
/// sample step that no sample hits is left out; the midpoint of `som` and `lom` when no
/// run has length (isolated peaks).
fn mean_of_maximum<F: Float, G: Fn(F) -> F>(f: &G, lo: F, hi: F, som: F, lom: F) -> F {
    let m = f(som).max(f(lom));
    let thr = m - F::of(MAX_TOLERANCE) * m.max(F::ONE);
    let step = (hi - lo) / F::of_usize(MAX_SAMPLES);
    let y_at = |i: usize| {
        if i == MAX_SAMPLES {
            hi
        } else {
            lo + F::of_usize(i) * step
        }
    };
    let (mut len, mut moment) = (F::ZERO, F::ZERO);
    let mut run: Option<F> = None; // the first sample of the current run
    for i in 0..=MAX_SAMPLES + 1 {
        let at_max = i <= MAX_SAMPLES && f(y_at(i)) >= thr;
        match (run, at_max) {
            (None, true) => run = Some(y_at(i)),
            (Some(first), false) => {
                let last = y_at(i - 1);
                let a = extend(f, first, (first - step).max(lo));
                let b = extend(f, last, (last + step).min(hi));
                if b > a {
                    len += b - a;
                    moment += (b - a) * F::HALF * (a + b);
                }
                run = None;
            }
            _ => {}
        }
    }
    if len > F::ZERO {
        plateau_mean(moment, len, som, lom)
    } else {
        pick(Kind::Mean, som, lom)
    }
}

/// From `y` towards `limit` (at most one sample step away), the farthest point found by
/// bisection where `f` is still `>= f(y)`. Stays at `y` when `f(limit) >= f(y)`, or when
/// `y` is a strict peak.
fn extend<F: Float, G: Fn(F) -> F>(f: &G, y: F, limit: F) -> F {
    let v = f(y);
    if limit == y || f(limit) >= v {
        return y;
    }
    let (mut inside, mut outside) = (y, limit);
    for _ in 0..100 {
        let mid = F::HALF * (inside + outside);
        if mid == inside || mid == outside {
            break;
        }
        if f(mid) >= v {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gk15_is_exact_for_polynomials() {
        let p = gk15(&|y: f64| 3.0 * y * y - 2.0 * y + 1.0, 0.0, 2.0);
        assert!((p.i0 - 6.0).abs() < 1e-13);
        assert!((p.i1 - (12.0 - 16.0 / 3.0 + 2.0)).abs() < 1e-13);
    }

    #[test]
    fn adaptive_quadrature_handles_kinks_and_is_bounded() {
        let f = |y: f64| (1.0 - (y - 0.3).abs()).max(0.0);
        let mut pieces = [Piece::ZERO; 64];
        let (n, a, m) = integrate(&f, &[-1.0, 2.0], &mut pieces);
        assert!(n <= 64);
        assert!((a - 1.0).abs() < 1e-9, "{a}");
        assert!((m / a - 0.3).abs() < 1e-9);
    }

    /// A caller's function ([`Mf::Fn`]) with kinks and a jump nowhere near a special point
    /// gives the centroid of the same shape written as the kernel's own terms: the cuts
    /// and the positivity and clip crossings find its corners.
    #[test]
    fn functions_find_their_corners() {
        use crate::mf::Formula;
        use crate::ops::{Agg, Imp, ImpliedSet, Kind};
        let tri = |x: f64| crate::mf::triangle(0.1, 1.3, 2.9, x);
        let step = |x: f64| if (2.2..=2.7).contains(&x) { 0.8 } else { 0.0 };
        let own = [Mf::Tri(0.1, 1.3, 2.9), Mf::Rect(2.2, 2.7)];
        let given = [Mf::Fn(Formula(&tri)), Mf::Fn(Formula(&step))];
        for (w, agg) in [(0.37, Agg::Max), (0.9, Agg::Sum), (1.0, Agg::Max)] {
            let sets = [ImpliedSet::new(0, w), ImpliedSet::new(1, 0.5)];
            let run = |terms: &[Mf<'_, f64>]| {
                let mut points = [0.0; 2000];
                let mut pieces = [Piece::ZERO; 2000];
                let mut scratch = SmoothScratch {
                    points: &mut points,
                    pieces: &mut pieces,
                };
                defuzzify(terms, &sets, Imp::Min, agg, 0.0, 3.0, Kind::Centroid, &mut scratch).unwrap()
            };
            let (a, b) = (run(&own), run(&given));
            assert!((a - b).abs() < 1e-10, "w = {w}: {a} vs {b}");
        }
    }

    #[test]
    fn golden_finds_peak() {
        let (y, v) = golden(&|y: f64| -(y - 0.25) * (y - 0.25), 0.0, 1.0);
        assert!((y - 0.25).abs() < 1e-7 && v <= 0.0);
    }
}
