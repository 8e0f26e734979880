//! Membership functions: the formula, the linear pieces and the special points of every
//! shape, once.

use crate::float::Float;
use crate::ops::Imp;

/// A membership function (a term's shape with its parameters).
///
/// The variants are the kernel's half of the table of shapes (`fuzzy_dsl::shapes`): a new
/// shape is a variant here, its arm in [`Mf::at`], [`Mf::special_points`] (and
/// [`Mf::linear_piece`] if it is piecewise linear) and [`Mf::special_point_capacity`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mf<'a, F> {
    /// `triangle(a, b, c)`.
    Tri(F, F, F),
    /// `trapezoid(a, b, c, d)`.
    Trap(F, F, F, F),
    /// `gaussian(mean, sigma)`.
    Gauss(F, F),
    /// `bell(a, b, c)`.
    Bell(F, F, F),
    /// `sigmoid(slope, center)`.
    Sig(F, F),
    /// `gauss2(mean1, sigma1, mean2, sigma2)`.
    Gauss2(F, F, F, F),
    /// `dsigmoid(slope1, center1, slope2, center2)`.
    DSig(F, F, F, F),
    /// `psigmoid(slope1, center1, slope2, center2)`.
    PSig(F, F, F, F),
    /// `s_shape(a, b)`.
    S(F, F),
    /// `z_shape(a, b)`.
    Z(F, F),
    /// `pi_shape(a, b, c, d)`.
    Pi(F, F, F, F),
    /// `ramp(start, end)`: 0 on `start`'s side, 1 from `end` on, linear between.
    Ramp(F, F),
    /// `rectangle(start, end)`: 1 on `[start, end]`, 0 elsewhere.
    Rect(F, F),
    /// `cosine(center, width)`: `(1 + cos(2 pi (x - center) / width)) / 2` within
    /// `width / 2` of the centre, 0 elsewhere.
    Cos(F, F),
    /// `spike(center, width)`: `exp(-|10 (x - center) / width|)`.
    Spike(F, F),
    /// `concave(inflection, end)`: `(end - inflection) / (2 end - inflection - x)` on the
    /// inflection's side of `end`, 1 beyond.
    Concave(F, F),
    /// `semi_ellipse(start, end)`: the upper half of the ellipse over `[start, end]`, of height 1.
    SemiEllipse(F, F),
    /// `arc(start, end)`: a quarter circle from 0 at `start` to 1 at `end`, 1 beyond.
    Arc(F, F),
    /// `binary(start, direction)`: 1 from `start` on towards `direction` (`start`
    /// included), 0 on the other side.
    Binary(F, F),
    /// `points(x1, m1, ...)`: the `(x, membership)` points, `x` non-decreasing.
    Pts(&'a [(F, F)]),
    /// `singleton(x)`.
    Single(F),
    /// A membership function given by its caller (fuzzylite's `Function` term used as a
    /// membership function: an expression of `x`): smooth, with no special points, its
    /// values used as they come (not clamped to `[0, 1]`, as fuzzylite; NaN becomes 0).
    Fn(Formula<'a, F>),
    /// A Sugeno term, or no term: membership 0 everywhere.
    None,
}

/// A membership function the kernel calls but does not know ([`Mf::Fn`]): the
/// interpreter implements it over a parsed expression, generated code passes a closure
/// (every `Fn(F) -> F` is one).
pub trait Membership<F> {
    /// The membership of `x`.
    fn at(&self, x: F) -> F;
}

impl<F, G: Fn(F) -> F> Membership<F> for G {
    #[inline]
    fn at(&self, x: F) -> F {
        self(x)
    }
}

/// A borrowed [`Membership`], the payload of [`Mf::Fn`] (`Sync`, so that tables of terms
/// may be statics). Two are equal when they are the same object.
#[derive(Clone, Copy)]
pub struct Formula<'a, F>(pub &'a (dyn Membership<F> + Sync));

impl<F> core::fmt::Debug for Formula<'_, F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("Formula")
    }
}

impl<F> PartialEq for Formula<'_, F> {
    fn eq(&self, other: &Self) -> bool {
        core::ptr::addr_eq(
            self.0 as *const (dyn Membership<F> + Sync),
            other.0 as *const (dyn Membership<F> + Sync),
        )
    }
}

impl<F: Float> Mf<'_, F> {
    /// Whether the term is monotone, so that [`Mf::tsukamoto`] inverts it: ramp, sigmoid,
    /// s- and z-shape, concave and arc (fuzzylite's `Term.is_monotonic`).
    pub fn is_monotone(&self) -> bool {
        matches!(
            self,
            Mf::Ramp(..) | Mf::Sig(..) | Mf::S(..) | Mf::Z(..) | Mf::Concave(..) | Mf::Arc(..)
        )
    }

    /// The point where a monotone term reaches membership `w` (fuzzylite's
    /// `Term.tsukamoto`, height 1, the same formulas): ramp `start + (end - start) w`;
    /// sigmoid `center + ln(1 / w - 1) / -slope`; s-shape `a + (b - a) sqrt(w / 2)` for
    /// `w <= 1/2`, else `b - (b - a) sqrt((1 - w) / 2)`, z-shape the mirror; concave
    /// `(inflection - end) / w + 2 end - inflection`; arc `end ∓ sqrt(r² - (w r)²)`,
    /// `r = end - start`, `-` when `start < end`. Not finite where the inverse is (a sigmoid or
    /// concave at `w = 0`). `None` for a term that is not monotone.
    pub fn tsukamoto(&self, w: F) -> Option<F> {
        Some(match *self {
            Mf::Ramp(start, end) => start + (end - start) * w,
            Mf::Sig(slope, center) => center + (F::ONE / w - F::ONE).ln() / -slope,
            Mf::S(a, b) => {
                if w <= F::HALF {
                    a + (b - a) * (w / F::TWO).sqrt()
                } else {
                    b - (b - a) * ((F::ONE - w) / F::TWO).sqrt()
                }
            }
            Mf::Z(a, b) => {
                if w <= F::HALF {
                    b - (b - a) * (w / F::TWO).sqrt()
                } else {
                    a + (b - a) * ((F::ONE - w) / F::TWO).sqrt()
                }
            }
            Mf::Concave(inflection, end) => (inflection - end) / w + F::TWO * end - inflection,
            Mf::Arc(start, end) => {
                let r = end - start;
                let root = (r * r - (w * r) * (w * r)).sqrt();
                if start < end {
                    end - root
                } else {
                    end + root
                }
            }
            _ => return None,
        })
    }

    /// Membership of `x` (NaN results, from NaN `x` or extreme parameters, become 0).
    #[inline]
    pub fn at(&self, x: F) -> F {
        let v = match *self {
            Mf::Tri(a, b, c) => triangle(a, b, c, x),
            Mf::Trap(a, b, c, d) => {
                if b <= x && x <= c {
                    F::ONE
                } else if a < x && x < b {
                    (x - a) / (b - a)
                } else if c < x && x < d {
                    (d - x) / (d - c)
                } else {
                    F::ZERO
                }
            }
            Mf::Gauss(mean, sigma) => gauss(mean, sigma, x),
            Mf::Bell(a, b, c) => {
                let t = ((x - c) / a).abs();
                F::ONE / (F::ONE + t.powf(F::TWO * b))
            }
            Mf::Sig(slope, center) => sigmoid(slope, center, x),
            Mf::Gauss2(mean1, sigma1, mean2, sigma2) => {
                let f1 = if x < mean1 { gauss(mean1, sigma1, x) } else { F::ONE };
                let f2 = if x > mean2 { gauss(mean2, sigma2, x) } else { F::ONE };
                f1 * f2
            }
            Mf::DSig(s1, c1, s2, c2) => (sigmoid(s1, c1, x) - sigmoid(s2, c2, x)).abs(),
            Mf::PSig(s1, c1, s2, c2) => sigmoid(s1, c1, x) * sigmoid(s2, c2, x),
            Mf::S(a, b) => s_shape(a, b, x),
            Mf::Z(a, b) => z_shape(a, b, x),
            Mf::Pi(a, b, c, d) => s_shape(a, b, x) * z_shape(c, d, x),
            Mf::Ramp(start, end) => ramp(start, end, x),
            Mf::Rect(start, end) => {
                if start <= x && x <= end {
                    F::ONE
                } else {
                    F::ZERO
                }
            }
            Mf::Binary(start, direction) => {
                if (direction > start && x >= start) || (direction < start && x <= start) {
                    F::ONE
                } else {
                    F::ZERO
                }
            }
            Mf::Cos(center, width) => {
                if (x - center).abs() <= F::HALF * width {
                    F::HALF * (F::ONE + (F::TWO * F::PI * (x - center) / width).cos())
                } else {
                    F::ZERO
                }
            }
            Mf::Spike(center, width) => (-(F::of(10.0) * (x - center) / width).abs()).exp(),
            Mf::Concave(inflection, end) => {
                if inflection <= end && x < end {
                    (end - inflection) / (F::TWO * end - inflection - x)
                } else if inflection > end && x > end {
                    (inflection - end) / (inflection - F::TWO * end + x)
                } else {
                    F::ONE
                }
            }
            Mf::SemiEllipse(start, end) => {
                let r = F::HALF * (end - start);
                let t = x - (start + r);
                if start <= x && x <= end {
                    (r * r - t * t).sqrt() / r
                } else {
                    F::ZERO
                }
            }
            Mf::Arc(start, end) => {
                // fuzzylite's Arc: radius end - start, centre at `end`.
                let r = end - start;
                let t = x - end;
                let on = (start < end && start <= x && x <= end) || (start > end && end <= x && x <= start);
                if on {
                    (r * r - t * t).sqrt() / r.abs()
                } else if (start < end && x > end) || (start > end && x < end) {
                    F::ONE
                } else {
                    F::ZERO
                }
            }
            Mf::Pts(points) => points_at(points, x),
            Mf::Fn(m) => m.0.at(x),
            Mf::Single(x0) => {
                if x == x0 {
                    F::ONE
                } else {
                    F::ZERO
                }
            }
            Mf::None => F::ZERO,
        };
        if v.is_nan() {
            F::ZERO
        } else {
            v
        }
    }

    /// The variant's name and its scalar parameters in order (for code generators: the
    /// generated constant is `Mf::name(params)`); `Pts` has no scalars.
    pub fn parts(&self) -> (&'static str, [F; 4], usize) {
        let z = F::ZERO;
        match *self {
            Mf::Tri(a, b, c) => ("Tri", [a, b, c, z], 3),
            Mf::Trap(a, b, c, d) => ("Trap", [a, b, c, d], 4),
            Mf::Gauss(a, b) => ("Gauss", [a, b, z, z], 2),
            Mf::Bell(a, b, c) => ("Bell", [a, b, c, z], 3),
            Mf::Sig(a, b) => ("Sig", [a, b, z, z], 2),
            Mf::Gauss2(a, b, c, d) => ("Gauss2", [a, b, c, d], 4),
            Mf::DSig(a, b, c, d) => ("DSig", [a, b, c, d], 4),
            Mf::PSig(a, b, c, d) => ("PSig", [a, b, c, d], 4),
            Mf::S(a, b) => ("S", [a, b, z, z], 2),
            Mf::Z(a, b) => ("Z", [a, b, z, z], 2),
            Mf::Pi(a, b, c, d) => ("Pi", [a, b, c, d], 4),
            Mf::Ramp(a, b) => ("Ramp", [a, b, z, z], 2),
            Mf::Rect(a, b) => ("Rect", [a, b, z, z], 2),
            Mf::Binary(a, b) => ("Binary", [a, b, z, z], 2),
            Mf::Cos(a, b) => ("Cos", [a, b, z, z], 2),
            Mf::Spike(a, b) => ("Spike", [a, b, z, z], 2),
            Mf::Concave(a, b) => ("Concave", [a, b, z, z], 2),
            Mf::SemiEllipse(a, b) => ("SemiEllipse", [a, b, z, z], 2),
            Mf::Arc(a, b) => ("Arc", [a, b, z, z], 2),
            Mf::Pts(_) => ("Pts", [z; 4], 0),
            Mf::Fn(_) => ("Fn", [z; 4], 0),
            Mf::Single(a) => ("Single", [a, z, z, z], 1),
            Mf::None => ("None", [z; 4], 0),
        }
    }

    /// Whether the shape is made of straight pieces (so the exact defuzzifiers work in
    /// closed form on it).
    #[inline]
    pub fn is_piecewise_linear(&self) -> bool {
        matches!(
            self,
            Mf::Tri(..) | Mf::Trap(..) | Mf::Ramp(..) | Mf::Rect(..) | Mf::Binary(..) | Mf::Pts(..)
        )
    }

    /// At most how many points [`Mf::special_points`] pushes for one implied set (at
    /// least 6, so buffers sized with it fit every shape of the original table).
    pub const fn special_point_capacity(&self) -> usize {
        match self {
            // Every point, and one clip crossing per segment.
            Mf::Pts(points) => {
                let n = (2 * points.len()).saturating_sub(1);
                if n > 6 {
                    n
                } else {
                    6
                }
            }
            Mf::DSig(..) => 7,
            Mf::Pi(..) => 8,
            // None of its own, but room for the universe's cuts and the crossings searched
            // for (where it becomes positive, where it crosses the clip; see
            // `smooth::defuzzify`).
            Mf::Fn(_) => crate::smooth::FN_SPLITS + 8,
            _ => 6,
        }
    }

    /// `(value just right of p, value just left of q)` on the straight piece containing the
    /// open interval `(p, q)`, which holds none of the shape's breakpoints: the one-sided
    /// limits, so vertical edges are exact. Clamped to `[0, 1]`; `(0, 0)` for smooth shapes.
    #[inline]
    pub fn linear_piece(&self, p: F, q: F) -> (F, F) {
        let m = F::HALF * (p + q);
        let (f0, f1) = match *self {
            Mf::Tri(a, b, c) if a < m && m < c => {
                if m <= b {
                    ((p - a) / (b - a), (q - a) / (b - a))
                } else {
                    ((c - p) / (c - b), (c - q) / (c - b))
                }
            }
            Mf::Trap(a, b, c, d) if a < m && m < d => {
                if m < b {
                    ((p - a) / (b - a), (q - a) / (b - a))
                } else if m <= c {
                    return (F::ONE, F::ONE);
                } else {
                    ((d - p) / (d - c), (d - q) / (d - c))
                }
            }
            Mf::Ramp(start, end) => {
                let between = (start < m && m < end) || (end < m && m < start);
                if between {
                    ((p - start) / (end - start), (q - start) / (end - start))
                } else if (start < end && m > end) || (start > end && m < end) {
                    return (F::ONE, F::ONE);
                } else {
                    return (F::ZERO, F::ZERO);
                }
            }
            Mf::Rect(start, end) if start < m && m < end => return (F::ONE, F::ONE),
            Mf::Binary(start, direction) if (direction > start && m > start) || (direction < start && m < start) => {
                return (F::ONE, F::ONE)
            }
            Mf::Pts(points) => points_piece(points, p, q),
            _ => return (F::ZERO, F::ZERO),
        };
        (clamp01(f0), clamp01(f1))
    }

    /// Call `push` with the *special points* of the implied set `imply(w, self)`: the
    /// breakpoints (feet, peak, plateau ends), for smooth shapes the centre and the points
    /// one width away, and for [`Imp::Min`] with `0 < w < 1` where the shape crosses `w`.
    /// Points that are not finite are skipped; the caller keeps those in its universe.
    ///
    /// For piecewise-linear shapes these are exactly the points where the implied set stops
    /// being linear; for smooth ones where it is not smooth or where its features are.
    pub fn special_points(&self, imp: Imp, w: F, push: &mut impl FnMut(F)) {
        let clip = imp == Imp::Min && w < F::ONE && w > F::ZERO;
        let mut push = |v: F| {
            if v.is_finite() {
                push(v);
            }
        };
        let two = F::TWO;
        match *self {
            Mf::Tri(a, b, c) => {
                push(a);
                push(b);
                push(c);
                if clip {
                    if b > a {
                        push(a + w * (b - a));
                    }
                    if c > b {
                        push(c - w * (c - b));
                    }
                }
            }
            Mf::Trap(a, b, c, d) => {
                push(a);
                push(b);
                push(c);
                push(d);
                if clip {
                    if b > a {
                        push(a + w * (b - a));
                    }
                    if d > c {
                        push(d - w * (d - c));
                    }
                }
            }
            Mf::Gauss(mean, sigma) => {
                push(mean);
                push(mean - sigma);
                push(mean + sigma);
                if clip {
                    let t = sigma * (-two * w.ln()).sqrt();
                    push(mean - t);
                    push(mean + t);
                }
            }
            Mf::Bell(a, b, c) => {
                push(c);
                push(c - a);
                push(c + a);
                if clip {
                    let t = a * (F::ONE / w - F::ONE).powf(F::ONE / (two * b));
                    push(c - t);
                    push(c + t);
                }
            }
            Mf::Sig(slope, center) => {
                push(center);
                if slope != F::ZERO {
                    push(center - two / slope);
                    push(center + two / slope);
                    if clip {
                        push(center - (F::ONE / w - F::ONE).ln() / slope);
                    }
                }
            }
            Mf::Gauss2(mean1, sigma1, mean2, sigma2) => {
                push(mean1);
                push(mean2);
                push(mean1 - sigma1);
                push(mean2 + sigma2);
                if clip {
                    let t = (-two * w.ln()).sqrt();
                    push(mean1 - sigma1 * t);
                    push(mean2 + sigma2 * t);
                }
            }
            Mf::DSig(slope1, center1, slope2, center2) | Mf::PSig(slope1, center1, slope2, center2) => {
                for (slope, center) in [(slope1, center1), (slope2, center2)] {
                    push(center);
                    if slope != F::ZERO {
                        push(center - two / slope);
                        push(center + two / slope);
                    }
                }
                // Where the difference is 0 (a kink of the absolute value).
                if matches!(self, Mf::DSig(..)) && slope1 != slope2 {
                    push((slope1 * center1 - slope2 * center2) / (slope1 - slope2));
                }
            }
            Mf::S(a, b) => spline_points(a, b, false, clip, w, &mut push),
            Mf::Z(a, b) => spline_points(a, b, true, clip, w, &mut push),
            Mf::Pi(a, b, c, d) => {
                spline_points(a, b, false, clip, w, &mut push);
                spline_points(c, d, true, clip, w, &mut push);
            }
            Mf::Ramp(start, end) => {
                push(start);
                push(end);
                if clip {
                    push(start + w * (end - start));
                }
            }
            Mf::Rect(start, end) => {
                push(start);
                push(end);
            }
            Mf::Binary(start, _) => push(start),
            Mf::Cos(center, width) => {
                push(center);
                push(center - F::HALF * width);
                push(center + F::HALF * width);
                if clip {
                    // (1 + cos(2 pi t / width)) / 2 = w at |t| = width acos(2w - 1) / (2 pi).
                    let t = width * (F::TWO * w - F::ONE).acos() / (F::TWO * F::PI);
                    push(center - t);
                    push(center + t);
                }
            }
            Mf::Spike(center, width) => {
                let tenth = width / F::of(10.0);
                push(center);
                push(center - tenth);
                push(center + tenth);
                if clip {
                    let t = -w.ln() * tenth;
                    push(center - t);
                    push(center + t);
                }
            }
            Mf::Concave(inflection, end) => {
                push(end);
                push(inflection);
                // One more inflection-to-end distance out, where the curve is 1/3.
                push(F::TWO * inflection - end);
                if clip {
                    push(F::TWO * end - inflection - (end - inflection) / w);
                }
            }
            Mf::SemiEllipse(start, end) => {
                let r = F::HALF * (end - start);
                push(start);
                push(start + r);
                push(end);
                if clip {
                    // sqrt(r² - t²) / r = w at |t| = r sqrt(1 - w²).
                    let t = r * (F::ONE - w * w).sqrt();
                    push(start + r - t);
                    push(start + r + t);
                }
            }
            Mf::Arc(start, end) => {
                push(start);
                push(end);
                if clip {
                    // 1 at `end`, w at distance |r| sqrt(1 - w²) from it, towards `start`.
                    push(end - (end - start) * (F::ONE - w * w).sqrt());
                }
            }
            Mf::Pts(points) => {
                for &(x, _) in points {
                    push(x);
                }
                if clip {
                    for s in points.windows(2) {
                        let ((x0, y0), (x1, y1)) = (s[0], s[1]);
                        if x0 < x1 && ((y0 < w && y1 > w) || (y0 > w && y1 < w)) {
                            push(x0 + (w - y0) / (y1 - y0) * (x1 - x0));
                        }
                    }
                }
            }
            Mf::Single(x) => push(x),
            // Nothing is known of a caller's function: the quadrature adapts to it.
            Mf::Fn(_) | Mf::None => {}
        }
    }
}

/// Triangle membership (the hot path of most systems); `a == b` or `b == c` is a shoulder.
#[inline(always)]
pub fn triangle<F: Float>(a: F, b: F, c: F, x: F) -> F {
    if x == b {
        F::ONE
    } else if a < x && x < b {
        (x - a) / (b - a)
    } else if b < x && x < c {
        (c - x) / (c - b)
    } else {
        F::ZERO
    }
}

/// fuzzylite's `Ramp`: `(x - start) / (end - start)` between the two, 1 from `end` on
/// (away from `start`), 0 on `start`'s side.
#[inline]
fn ramp<F: Float>(start: F, end: F, x: F) -> F {
    let rising = start < end;
    if (rising && x >= end) || (!rising && x <= end) {
        F::ONE
    } else if (rising && x > start) || (!rising && x < start) {
        (x - start) / (end - start)
    } else {
        F::ZERO
    }
}

/// `exp(-z² / 2)`, `z = (x - mean) / sigma`.
#[inline]
fn gauss<F: Float>(mean: F, sigma: F, x: F) -> F {
    let z = (x - mean) / sigma;
    (-F::HALF * z * z).exp()
}

/// `1 / (1 + exp(-slope (x - center)))`.
#[inline]
fn sigmoid<F: Float>(slope: F, center: F, x: F) -> F {
    F::ONE / (F::ONE + (-slope * (x - center)).exp())
}

/// The middle of `[a, b]`, `a / 2 + b / 2` (no overflow).
#[inline]
fn middle<F: Float>(a: F, b: F) -> F {
    F::HALF * a + F::HALF * b
}

/// MATLAB's `smf(a, b)`.
#[inline]
fn s_shape<F: Float>(a: F, b: F, x: F) -> F {
    if x <= a {
        F::ZERO
    } else if x >= b {
        F::ONE
    } else if x <= middle(a, b) {
        let t = (x - a) / (b - a);
        F::TWO * t * t
    } else {
        let t = (x - b) / (b - a);
        F::ONE - F::TWO * t * t
    }
}

/// MATLAB's `zmf(a, b)`.
#[inline]
fn z_shape<F: Float>(a: F, b: F, x: F) -> F {
    if x <= a {
        F::ONE
    } else if x >= b {
        F::ZERO
    } else if x <= middle(a, b) {
        let t = (x - a) / (b - a);
        F::ONE - F::TWO * t * t
    } else {
        let t = (x - b) / (b - a);
        F::TWO * t * t
    }
}

/// The line through `(x0, y0)` and `(x1, y1)` at `x`.
#[inline]
fn line<F: Float>(x0: F, y0: F, x1: F, y1: F, x: F) -> F {
    y0 + (y1 - y0) * ((x - x0) / (x1 - x0))
}

/// `points` membership: the first (last) membership left (right) of the points, the
/// largest membership written at an `x` equal to a point's, else the line between the two
/// points around `x`.
fn points_at<F: Float>(points: &[(F, F)], x: F) -> F {
    let (Some(&(x0, y0)), Some(&(xl, yl))) = (points.first(), points.last()) else {
        return F::ZERO;
    };
    if x < x0 {
        return y0;
    }
    if x > xl {
        return yl;
    }
    // Binary search (the points are sorted by x): a file may hold 100,000 of them.
    let at = points.partition_point(|p| p.0 < x);
    let tied = points[at..].iter().take_while(|p| p.0 == x);
    if let Some(hit) = tied.map(|p| p.1).reduce(F::max) {
        return hit;
    }
    match (at.checked_sub(1).map(|i| points[i]), points.get(at)) {
        (Some((xi, yi)), Some(&(xj, yj))) if xi < x && x < xj => line(xi, yi, xj, yj, x),
        _ => F::ZERO,
    }
}

/// [`Mf::linear_piece`] of a `points` shape.
#[inline]
fn points_piece<F: Float>(points: &[(F, F)], p: F, q: F) -> (F, F) {
    let m = F::HALF * (p + q);
    let (Some(&(x0, y0)), Some(&(xl, yl))) = (points.first(), points.last()) else {
        return (F::ZERO, F::ZERO);
    };
    if m < x0 {
        return (y0, y0);
    }
    if m >= xl {
        return (yl, yl);
    }
    for w in points.windows(2) {
        let ((xi, yi), (xj, yj)) = (w[0], w[1]);
        if xi <= m && m < xj {
            return (line(xi, yi, xj, yj, p), line(xi, yi, xj, yj, q));
        }
    }
    (F::ZERO, F::ZERO)
}

/// Clamp into `[0, 1]`, NaN to 0.
#[inline]
pub(crate) fn clamp01<F: Float>(v: F) -> F {
    if v > F::ONE {
        F::ONE
    } else if v > F::ZERO {
        v
    } else {
        F::ZERO
    }
}

/// The special points of an s-shaped (`z == false`) or z-shaped spline on `[a, b]`: its
/// ends and middle, and with `clip` where it crosses `w`.
fn spline_points<F: Float>(a: F, b: F, z: bool, clip: bool, w: F, push: &mut impl FnMut(F)) {
    push(a);
    push(middle(a, b));
    push(b);
    if clip {
        // The rising spline reaches `v` at `a + (b - a) sqrt(v / 2)` (v <= 1/2) or
        // `b - (b - a) sqrt((1 - v) / 2)`; the falling one reaches `w` where the rising
        // one reaches `1 - w`.
        let v = if z { F::ONE - w } else { w };
        if v <= F::HALF {
            push(a + (b - a) * (F::HALF * v).sqrt());
        } else {
            push(b - (b - a) * (F::HALF * (F::ONE - v)).sqrt());
        }
    }
}
