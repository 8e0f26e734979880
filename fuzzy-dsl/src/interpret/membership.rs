//! Membership functions, their linear pieces and their special points.
//!
//! See the [module documentation](super) for the exact formulas.

use crate::model::{Implication, Shape};

/// Membership of `x` in `shape` (see the [module documentation](super#membership-functions)).
///
/// `x` is used as given (callers clip inputs to their universe first). NaN `x`, and any
/// NaN that a formula produces from extreme parameters, give 0. Sugeno-only shapes
/// ([`Shape::Constant`], [`Shape::Linear`]) have no membership function and give 0.
///
/// ```
/// use fuzzy_dsl::interpret::membership;
/// use fuzzy_dsl::model::Shape;
/// let t = Shape::Triangle { a: 0.0, b: 1.0, c: 3.0 };
/// assert_eq!(membership(&t, 0.5), 0.5);
/// assert_eq!(membership(&t, 2.0), 0.5);
/// assert_eq!(membership(&t, f64::NAN), 0.0);
/// ```
#[inline]
pub fn membership(shape: &Shape, x: f64) -> f64 {
    let m = match *shape {
        Shape::Triangle { a, b, c } => triangle(a, b, c, x),
        Shape::Trapezoid { a, b, c, d } => {
            if b <= x && x <= c {
                1.0
            } else if a < x && x < b {
                (x - a) / (b - a)
            } else if c < x && x < d {
                (d - x) / (d - c)
            } else {
                0.0
            }
        }
        Shape::Gaussian { mean, sigma } => {
            let z = (x - mean) / sigma;
            (-0.5 * z * z).exp()
        }
        Shape::Bell { a, b, c } => {
            let t = ((x - c) / a).abs();
            1.0 / (1.0 + t.powf(2.0 * b))
        }
        Shape::Sigmoid { slope, center } => sigmoid(slope, center, x),
        Shape::Gauss2 {
            mean1,
            sigma1,
            mean2,
            sigma2,
        } => {
            let f1 = if x < mean1 {
                let z = (x - mean1) / sigma1;
                (-0.5 * z * z).exp()
            } else {
                1.0
            };
            let f2 = if x > mean2 {
                let z = (x - mean2) / sigma2;
                (-0.5 * z * z).exp()
            } else {
                1.0
            };
            f1 * f2
        }
        Shape::DiffSigmoid {
            slope1,
            center1,
            slope2,
            center2,
        } => (sigmoid(slope1, center1, x) - sigmoid(slope2, center2, x)).abs(),
        Shape::ProdSigmoid {
            slope1,
            center1,
            slope2,
            center2,
        } => sigmoid(slope1, center1, x) * sigmoid(slope2, center2, x),
        Shape::SShape { a, b } => s_shape(a, b, x),
        Shape::ZShape { a, b } => z_shape(a, b, x),
        Shape::PiShape { a, b, c, d } => s_shape(a, b, x) * z_shape(c, d, x),
        Shape::Points { ref points } => points_at(points, x),
        Shape::Singleton { x: x0 } => {
            if x == x0 {
                1.0
            } else {
                0.0
            }
        }
        Shape::Constant { .. } | Shape::Linear { .. } => 0.0,
    };
    if m.is_nan() {
        0.0
    } else {
        m
    }
}

/// `1 / (1 + exp(-slope (x - center)))`.
#[inline]
fn sigmoid(slope: f64, center: f64, x: f64) -> f64 {
    1.0 / (1.0 + (-slope * (x - center)).exp())
}

/// The middle of `[a, b]`, `0.5 a + 0.5 b` (no overflow).
#[inline]
pub(crate) fn middle(a: f64, b: f64) -> f64 {
    0.5 * a + 0.5 * b
}

/// MATLAB's `smf(a, b)`: 0 up to `a`, `2 t²` with `t = (x - a) / (b - a)` up to the middle,
/// `1 - 2 t²` with `t = (x - b) / (b - a)` up to `b`, then 1.
#[inline]
fn s_shape(a: f64, b: f64, x: f64) -> f64 {
    if x <= a {
        0.0
    } else if x >= b {
        1.0
    } else if x <= middle(a, b) {
        let t = (x - a) / (b - a);
        2.0 * t * t
    } else {
        let t = (x - b) / (b - a);
        1.0 - 2.0 * t * t
    }
}

/// MATLAB's `zmf(a, b)`: 1 up to `a`, `1 - 2 t²` with `t = (x - a) / (b - a)` up to the
/// middle, `2 t²` with `t = (x - b) / (b - a)` up to `b`, then 0.
#[inline]
fn z_shape(a: f64, b: f64, x: f64) -> f64 {
    if x <= a {
        1.0
    } else if x >= b {
        0.0
    } else if x <= middle(a, b) {
        let t = (x - a) / (b - a);
        1.0 - 2.0 * t * t
    } else {
        let t = (x - b) / (b - a);
        2.0 * t * t
    }
}

/// The line through `(x0, y0)` and `(x1, y1)` (`x0 < x1`) at `x`:
/// `y0 + (y1 - y0) * ((x - x0) / (x1 - x0))`.
#[inline]
fn line(x0: f64, y0: f64, x1: f64, y1: f64, x: f64) -> f64 {
    y0 + (y1 - y0) * ((x - x0) / (x1 - x0))
}

/// [`Shape::Points`] membership: the first (last) membership left (right) of the points,
/// the largest membership written at an `x` equal to a point's, else the line between the
/// two points around `x`. 0 for NaN `x` or no points.
fn points_at(points: &[(f64, f64)], x: f64) -> f64 {
    let (Some(&(x0, y0)), Some(&(xl, yl))) = (points.first(), points.last()) else {
        return 0.0;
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
    if let Some(hit) = tied.map(|p| p.1).reduce(f64::max) {
        return hit;
    }
    match (at.checked_sub(1).map(|i| points[i]), points.get(at)) {
        (Some((xi, yi)), Some(&(xj, yj))) if xi < x && x < xj => line(xi, yi, xj, yj, x),
        _ => 0.0,
    }
}

/// Triangle membership (the hot path of most systems).
#[inline]
fn triangle(a: f64, b: f64, c: f64, x: f64) -> f64 {
    if x == b {
        1.0
    } else if a < x && x < b {
        (x - a) / (b - a)
    } else if b < x && x < c {
        (c - x) / (c - b)
    } else {
        0.0
    }
}

/// The implied membership of one rule: `min(w, mu)` or `w * mu`.
#[inline]
pub(crate) fn imply(imp: Implication, w: f64, mu: f64) -> f64 {
    match imp {
        Implication::Min => {
            if mu < w {
                mu
            } else {
                w
            }
        }
        Implication::Product => w * mu,
    }
}

/// Values at `p` and `q` of the straight piece of a piecewise-linear `shape` that contains
/// the open interval `(p, q)` (which must contain none of the shape's breakpoints). These
/// are the one-sided limits at the ends, so vertical edges are handled exactly. Values are
/// clamped to `[0, 1]` against rounding. Non piecewise-linear shapes give `(0, 0)`.
#[inline]
pub(crate) fn linear_piece(shape: &Shape, p: f64, q: f64) -> (f64, f64) {
    let m = 0.5 * (p + q);
    let (f0, f1) = match *shape {
        Shape::Triangle { a, b, c } if a < m && m < c => {
            if m <= b {
                ((p - a) / (b - a), (q - a) / (b - a))
            } else {
                ((c - p) / (c - b), (c - q) / (c - b))
            }
        }
        Shape::Trapezoid { a, b, c, d } if a < m && m < d => {
            if m < b {
                ((p - a) / (b - a), (q - a) / (b - a))
            } else if m <= c {
                return (1.0, 1.0);
            } else {
                ((d - p) / (d - c), (d - q) / (d - c))
            }
        }
        Shape::Points { ref points } => points_piece(points, p, q),
        _ => return (0.0, 0.0),
    };
    (clamp01(f0), clamp01(f1))
}

/// [`linear_piece`] for [`Shape::Points`].
#[inline]
fn points_piece(points: &[(f64, f64)], p: f64, q: f64) -> (f64, f64) {
    let m = 0.5 * (p + q);
    let (Some(&(x0, y0)), Some(&(xl, yl))) = (points.first(), points.last()) else {
        return (0.0, 0.0);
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
    (0.0, 0.0)
}

/// Clamp into `[0, 1]`, NaN to 0.
#[inline]
pub(crate) fn clamp01(v: f64) -> f64 {
    if v > 1.0 {
        1.0
    } else if v > 0.0 {
        v
    } else {
        0.0
    }
}

/// Push the *special points* of one implied set `imply(w, shape)` onto `out`: the shape's
/// breakpoints (feet, peak, plateau ends), its centre for smooth shapes, and, for
/// [`Implication::Min`] with `w < 1`, the points where the shape crosses `w`. Points that
/// are not finite are skipped; the caller filters to the universe.
///
/// For piecewise-linear shapes these are exactly the points where the implied set stops
/// being linear. For smooth shapes they are the points where it is not smooth (clip
/// crossings) or where its features are (centre, half-width points), used to seed the
/// adaptive quadrature and the maximum search.
pub(crate) fn special_points(shape: &Shape, imp: Implication, w: f64, out: &mut Vec<f64>) {
    let clip = imp == Implication::Min && w < 1.0 && w > 0.0;
    let mut push = |v: f64| {
        if v.is_finite() {
            out.push(v);
        }
    };
    match *shape {
        Shape::Triangle { a, b, c } => {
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
        Shape::Trapezoid { a, b, c, d } => {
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
        Shape::Gaussian { mean, sigma } => {
            push(mean);
            push(mean - sigma);
            push(mean + sigma);
            if clip {
                let t = sigma * (-2.0 * w.ln()).sqrt();
                push(mean - t);
                push(mean + t);
            }
        }
        Shape::Bell { a, b, c } => {
            push(c);
            push(c - a);
            push(c + a);
            if clip {
                let t = a * (1.0 / w - 1.0).powf(1.0 / (2.0 * b));
                push(c - t);
                push(c + t);
            }
        }
        Shape::Sigmoid { slope, center } => {
            push(center);
            if slope != 0.0 {
                push(center - 2.0 / slope);
                push(center + 2.0 / slope);
                if clip {
                    push(center - (1.0 / w - 1.0).ln() / slope);
                }
            }
        }
        Shape::Gauss2 {
            mean1,
            sigma1,
            mean2,
            sigma2,
        } => {
            push(mean1);
            push(mean2);
            push(mean1 - sigma1);
            push(mean2 + sigma2);
            if clip {
                let t = (-2.0 * w.ln()).sqrt();
                push(mean1 - sigma1 * t);
                push(mean2 + sigma2 * t);
            }
        }
        Shape::DiffSigmoid {
            slope1,
            center1,
            slope2,
            center2,
        }
        | Shape::ProdSigmoid {
            slope1,
            center1,
            slope2,
            center2,
        } => {
            for (slope, center) in [(slope1, center1), (slope2, center2)] {
                push(center);
                if slope != 0.0 {
                    push(center - 2.0 / slope);
                    push(center + 2.0 / slope);
                }
            }
            // Where the difference is 0 (a kink of the absolute value).
            if matches!(shape, Shape::DiffSigmoid { .. }) && slope1 != slope2 {
                push((slope1 * center1 - slope2 * center2) / (slope1 - slope2));
            }
        }
        Shape::SShape { a, b } => spline_points(a, b, false, clip, w, &mut push),
        Shape::ZShape { a, b } => spline_points(a, b, true, clip, w, &mut push),
        Shape::PiShape { a, b, c, d } => {
            spline_points(a, b, false, clip, w, &mut push);
            spline_points(c, d, true, clip, w, &mut push);
        }
        Shape::Points { ref points } => {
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
        Shape::Singleton { x } => push(x),
        Shape::Constant { .. } | Shape::Linear { .. } => {}
    }
}

/// The special points of an s-shaped (`z == false`) or z-shaped spline on `[a, b]`: its
/// ends and middle, and with `clip` where it crosses `w`.
fn spline_points(a: f64, b: f64, z: bool, clip: bool, w: f64, push: &mut impl FnMut(f64)) {
    push(a);
    push(middle(a, b));
    push(b);
    if clip {
        // The rising spline reaches `v` at `a + (b - a) sqrt(v / 2)` (v <= 1/2) or
        // `b - (b - a) sqrt((1 - v) / 2)` (v >= 1/2); the falling one reaches `w` where the
        // rising one reaches `1 - w`.
        let v = if z { 1.0 - w } else { w };
        if v <= 0.5 {
            push(a + (b - a) * (0.5 * v).sqrt());
        } else {
            push(b - (b - a) * (0.5 * (1.0 - v)).sqrt());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_values() {
        let t = Shape::Triangle { a: 0.0, b: 1.0, c: 3.0 };
        assert_eq!(membership(&t, -1.0), 0.0);
        assert_eq!(membership(&t, 0.0), 0.0);
        assert_eq!(membership(&t, 0.25), 0.25);
        assert_eq!(membership(&t, 1.0), 1.0);
        assert_eq!(membership(&t, 2.5), 0.25);
        assert_eq!(membership(&t, 3.0), 0.0);
        // Shoulders.
        let l = Shape::Triangle { a: 0.0, b: 0.0, c: 1.0 };
        assert_eq!(membership(&l, 0.0), 1.0);
        assert_eq!(membership(&l, -0.1), 0.0);
        assert_eq!(membership(&l, 0.5), 0.5);
        let r = Shape::Triangle { a: 0.0, b: 1.0, c: 1.0 };
        assert_eq!(membership(&r, 1.0), 1.0);
        assert_eq!(membership(&r, 1.1), 0.0);
        // a == b == c.
        let p = Shape::Triangle { a: 0.5, b: 0.5, c: 0.5 };
        assert_eq!(membership(&p, 0.5), 1.0);
        assert_eq!(membership(&p, 0.5000001), 0.0);
    }

    #[test]
    fn trapezoid_values() {
        let t = Shape::Trapezoid {
            a: 0.0,
            b: 1.0,
            c: 2.0,
            d: 4.0,
        };
        assert_eq!(membership(&t, 0.5), 0.5);
        assert_eq!(membership(&t, 1.0), 1.0);
        assert_eq!(membership(&t, 2.0), 1.0);
        assert_eq!(membership(&t, 3.0), 0.5);
        assert_eq!(membership(&t, 4.0), 0.0);
        let tri = Shape::Trapezoid {
            a: 0.0,
            b: 1.0,
            c: 1.0,
            d: 2.0,
        };
        assert_eq!(membership(&tri, 1.0), 1.0);
        assert_eq!(membership(&tri, 1.5), 0.5);
        let point = Shape::Trapezoid {
            a: 1.0,
            b: 1.0,
            c: 1.0,
            d: 1.0,
        };
        assert_eq!(membership(&point, 1.0), 1.0);
        assert_eq!(membership(&point, 0.0), 0.0);
    }

    #[test]
    fn smooth_values() {
        let g = Shape::Gaussian { mean: 1.0, sigma: 2.0 };
        assert_eq!(membership(&g, 1.0), 1.0);
        assert!((membership(&g, 3.0) - (-0.5f64).exp()).abs() < 1e-15);
        let b = Shape::Bell { a: 2.0, b: 1.5, c: 1.0 };
        assert_eq!(membership(&b, 1.0), 1.0);
        assert!((membership(&b, 3.0) - 0.5).abs() < 1e-15);
        let s = Shape::Sigmoid {
            slope: 3.0,
            center: 1.0,
        };
        assert_eq!(membership(&s, 1.0), 0.5);
        assert!(membership(&s, 1e300) == 1.0);
        assert!(membership(&s, -1e300) == 0.0);
        let s = Shape::Singleton { x: 2.0 };
        assert_eq!(membership(&s, 2.0), 1.0);
        assert_eq!(membership(&s, 2.1), 0.0);
        assert_eq!(membership(&Shape::Constant { c: 1.0 }, 1.0), 0.0);
        assert_eq!(membership(&Shape::Linear { coeffs: vec![1.0, 0.0] }, 1.0), 0.0);
    }

    #[test]
    fn never_nan() {
        let shapes = [
            Shape::Triangle {
                a: -1e308,
                b: 0.0,
                c: 1e308,
            },
            Shape::Trapezoid {
                a: -1e308,
                b: 0.0,
                c: 0.0,
                d: 1e308,
            },
            Shape::Gaussian {
                mean: 0.0,
                sigma: 1e-300,
            },
            Shape::Gaussian { mean: 0.0, sigma: 0.0 },
            Shape::Bell {
                a: 1e-300,
                b: 1e300,
                c: 0.0,
            },
            Shape::Sigmoid {
                slope: 0.0,
                center: 0.0,
            },
            Shape::Sigmoid {
                slope: 1e300,
                center: -1e308,
            },
        ];
        for s in &shapes {
            for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1e308, 0.0, 1e308, 1e-300] {
                let m = membership(s, x);
                assert!((0.0..=1.0).contains(&m), "{s:?} at {x}: {m}");
            }
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-15
    }

    #[test]
    fn gauss2_values() {
        let g = Shape::Gauss2 {
            mean1: 2.0,
            sigma1: 1.0,
            mean2: 4.0,
            sigma2: 2.0,
        };
        for x in [2.0, 3.0, 4.0] {
            assert_eq!(membership(&g, x), 1.0);
        }
        assert!(close(membership(&g, 1.0), (-0.5f64).exp()));
        assert!(close(membership(&g, 8.0), (-2.0f64).exp()));
        // mean1 > mean2: both flanks at once, the top is below 1.
        let g = Shape::Gauss2 {
            mean1: 4.0,
            sigma1: 1.0,
            mean2: 2.0,
            sigma2: 1.0,
        };
        assert!(close(membership(&g, 3.0), (-1.0f64).exp()));
        assert!(close(membership(&g, 5.0), (-4.5f64).exp()));
    }

    #[test]
    fn two_sigmoid_values() {
        // sig(2, 1) - sig(2, 5) at 3 is (1 - e^-4) / (1 + e^-4) = tanh 2; the absolute value
        // makes the order irrelevant.
        let d = |s1, c1, s2, c2| Shape::DiffSigmoid {
            slope1: s1,
            center1: c1,
            slope2: s2,
            center2: c2,
        };
        assert!(close(membership(&d(2.0, 1.0, 2.0, 5.0), 3.0), 2.0f64.tanh()));
        assert!(close(membership(&d(2.0, 5.0, 2.0, 1.0), 3.0), 2.0f64.tanh()));
        assert!(close(
            membership(&d(2.0, 1.0, 2.0, 5.0), 1.0),
            0.5 - 1.0 / (1.0 + 8.0f64.exp())
        ));
        // Different slopes: zero where the sigmoids cross, 2 (x - 1) = 4 (x - 2) at x = 3.
        assert_eq!(membership(&d(2.0, 1.0, 4.0, 2.0), 3.0), 0.0);
        let p = Shape::ProdSigmoid {
            slope1: 2.0,
            center1: 1.0,
            slope2: -2.0,
            center2: 5.0,
        };
        let s = 1.0 / (1.0 + (-4.0f64).exp());
        assert!(close(membership(&p, 3.0), s * s));
        assert!(close(membership(&p, 1.0), 0.5 / (1.0 + (-8.0f64).exp())));
    }

    #[test]
    fn spline_values() {
        let s = Shape::SShape { a: 0.0, b: 2.0 };
        let z = Shape::ZShape { a: 0.0, b: 2.0 };
        for (x, want) in [
            (-1.0, 0.0),
            (0.0, 0.0),
            (0.5, 0.125),
            (1.0, 0.5),
            (1.5, 0.875),
            (2.0, 1.0),
            (3.0, 1.0),
        ] {
            assert_eq!(membership(&s, x), want, "smf at {x}");
            assert_eq!(membership(&z, x), 1.0 - want, "zmf at {x}");
        }
        let pi = Shape::PiShape {
            a: 0.0,
            b: 2.0,
            c: 4.0,
            d: 8.0,
        };
        for (x, want) in [
            (-1.0, 0.0),
            (0.0, 0.0),
            (1.0, 0.5),
            (2.0, 1.0),
            (3.0, 1.0),
            (4.0, 1.0),
            (5.0, 0.875),
            (6.0, 0.5),
            (7.0, 0.125),
            (8.0, 0.0),
            (9.0, 0.0),
        ] {
            assert_eq!(membership(&pi, x), want, "pimf at {x}");
        }
    }

    #[test]
    fn points_values() {
        // A vertical edge at 2 (from 1 down to 0.5): the largest value there.
        let p = Shape::Points {
            points: vec![(0.0, 0.0), (2.0, 1.0), (2.0, 0.5), (4.0, 0.5), (6.0, 0.0)],
        };
        for (x, want) in [
            (-1.0, 0.0),
            (0.0, 0.0),
            (1.0, 0.5),
            (2.0, 1.0),
            (3.0, 0.5),
            (4.0, 0.5),
            (5.0, 0.25),
            (6.0, 0.0),
            (7.0, 0.0),
        ] {
            assert_eq!(membership(&p, x), want, "at {x}");
        }
        assert_eq!(membership(&p, f64::NAN), 0.0);
        // Constant beyond the ends (IEC 61131-7).
        let q = Shape::Points {
            points: vec![(1.0, 0.25), (3.0, 0.75)],
        };
        assert_eq!(membership(&q, -1e300), 0.25);
        assert_eq!(membership(&q, 2.0), 0.5);
        assert_eq!(membership(&q, f64::INFINITY), 0.75);
        // linsmf / linzmf as points agree with the triangle's edges.
        let up = Shape::Points {
            points: vec![(1.0, 0.0), (5.0, 1.0)],
        };
        let tri = Shape::Triangle { a: 1.0, b: 5.0, c: 5.0 };
        for i in 0..=40 {
            let x = 1.0 + 0.1 * f64::from(i);
            assert_eq!(membership(&up, x), membership(&tri, x), "at {x}");
        }
    }

    /// No jumps: at every special point, the values just left and right agree.
    #[test]
    fn smooth_shapes_are_continuous() {
        let shapes = [
            Shape::Gauss2 {
                mean1: 2.0,
                sigma1: 0.5,
                mean2: 4.0,
                sigma2: 2.0,
            },
            Shape::Gauss2 {
                mean1: 4.0,
                sigma1: 0.5,
                mean2: 2.0,
                sigma2: 2.0,
            },
            Shape::DiffSigmoid {
                slope1: 3.0,
                center1: 2.0,
                slope2: 1.0,
                center2: 6.0,
            },
            Shape::ProdSigmoid {
                slope1: 3.0,
                center1: 2.0,
                slope2: -1.0,
                center2: 6.0,
            },
            Shape::SShape { a: 1.0, b: 4.0 },
            Shape::ZShape { a: 1.0, b: 4.0 },
            Shape::PiShape {
                a: 1.0,
                b: 3.0,
                c: 3.0,
                d: 7.0,
            },
            Shape::Points {
                points: vec![(0.0, 0.25), (2.0, 1.0), (3.0, 1.0), (3.5, 0.0), (8.0, 0.5)],
            },
        ];
        for s in &shapes {
            let mut pts = Vec::new();
            special_points(s, Implication::Min, 0.3, &mut pts);
            for x in pts {
                let (l, m, r) = (membership(s, x - 1e-9), membership(s, x), membership(s, x + 1e-9));
                assert!(
                    (l - m).abs() < 1e-7 && (r - m).abs() < 1e-7,
                    "{s:?} at {x}: {l} {m} {r}"
                );
            }
        }
    }

    /// The clip crossings are where the shape equals the strength.
    #[test]
    fn clip_crossings() {
        for w in [0.1, 0.3, 0.7, 0.95] {
            for (s, n) in [
                (Shape::SShape { a: 1.0, b: 4.0 }, 1),
                (Shape::ZShape { a: 1.0, b: 4.0 }, 1),
                (
                    Shape::PiShape {
                        a: 1.0,
                        b: 3.0,
                        c: 5.0,
                        d: 9.0,
                    },
                    2,
                ),
                (
                    Shape::Gauss2 {
                        mean1: 2.0,
                        sigma1: 0.5,
                        mean2: 4.0,
                        sigma2: 2.0,
                    },
                    2,
                ),
                (
                    Shape::Points {
                        points: vec![(0.0, 0.0), (2.0, 1.0), (2.0, 0.0), (6.0, 1.0), (8.0, 1.0)],
                    },
                    2,
                ),
            ] {
                let (mut plain, mut clipped) = (Vec::new(), Vec::new());
                special_points(&s, Implication::Product, w, &mut plain);
                special_points(&s, Implication::Min, w, &mut clipped);
                let extra: Vec<f64> = clipped.iter().copied().filter(|x| !plain.contains(x)).collect();
                assert_eq!(extra.len(), n, "{s:?} at {w}: {extra:?}");
                for &x in &extra {
                    assert!((membership(&s, x) - w).abs() < 1e-12, "{s:?} at {w}: μ({x})");
                }
            }
        }
    }

    #[test]
    fn points_pieces() {
        let p = Shape::Points {
            points: vec![(0.0, 0.0), (2.0, 1.0), (2.0, 0.5), (4.0, 0.5)],
        };
        assert_eq!(linear_piece(&p, -1.0, 0.0), (0.0, 0.0));
        assert_eq!(linear_piece(&p, 1.0, 2.0), (0.5, 1.0));
        assert_eq!(linear_piece(&p, 2.0, 3.0), (0.5, 0.5));
        assert_eq!(linear_piece(&p, 4.0, 5.0), (0.5, 0.5));
        let q = Shape::Points {
            points: vec![(1.0, 1.0), (3.0, 0.0)],
        };
        assert_eq!(linear_piece(&q, 0.0, 1.0), (1.0, 1.0));
        assert_eq!(linear_piece(&q, 1.0, 2.0), (1.0, 0.5));
    }

    #[test]
    fn pieces_are_one_sided_limits() {
        // Left shoulder at 0: on (0, 0.5) the piece is the falling edge starting at 1.
        let l = Shape::Triangle { a: 0.0, b: 0.0, c: 1.0 };
        assert_eq!(linear_piece(&l, 0.0, 0.5), (1.0, 0.5));
        assert_eq!(linear_piece(&l, -1.0, 0.0), (0.0, 0.0));
        let t = Shape::Trapezoid {
            a: 0.0,
            b: 1.0,
            c: 2.0,
            d: 4.0,
        };
        assert_eq!(linear_piece(&t, 0.0, 1.0), (0.0, 1.0));
        assert_eq!(linear_piece(&t, 1.0, 2.0), (1.0, 1.0));
        assert_eq!(linear_piece(&t, 2.0, 3.0), (1.0, 0.5));
    }
}
