//! Unit tests of the membership functions, their linear pieces and special points, through
//! the model's shapes (the formulas live in `fuzzy-kernel`).

use crate::interpret::membership;
use crate::model::{Implication, Shape};

fn linear_piece(shape: &Shape, p: f64, q: f64) -> (f64, f64) {
    shape.to_mf().linear_piece(p, q)
}

fn special_points(shape: &Shape, imp: Implication, w: f64, out: &mut Vec<f64>) {
    shape
        .to_mf()
        .special_points(imp.named().expect("a named implication"), w, &mut |y| out.push(y));
}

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

/// fuzzylite's terms (Ramp, Rectangle, Cosine, Spike, Concave, SemiEllipse, Arc) against
/// pyfuzzylite itself.
mod fuzzylite_terms {
    use super::*;

    // Generated with pyfuzzylite 8.0.6 (`pip install pyfuzzylite==8.0.6`):
    // term.membership(x) for x in XS, printed with repr().
    const XS: [f64; 13] = [-6.0, -2.0, -1.0, -0.5, 0.0, 0.3, 1.0, 1.7, 2.5, 3.0, 3.5, 4.0, 7.0];
    const FUZZYLITE: &[(&str, [f64; 13])] = &[
        (
            "Ramp { start: -1.0, end: 3.0 }",
            [0.0, 0.0, 0.0, 0.125, 0.25, 0.325, 0.5, 0.675, 0.875, 1.0, 1.0, 1.0, 1.0],
        ),
        (
            "Ramp { start: 3.0, end: -1.0 }",
            [1.0, 1.0, 1.0, 0.875, 0.75, 0.675, 0.5, 0.325, 0.125, 0.0, 0.0, 0.0, 0.0],
        ),
        (
            "Rectangle { start: -1.0, end: 3.0 }",
            [0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0],
        ),
        (
            "Cosine { center: 1.0, width: 6.0 }",
            [
                0.0,
                0.0,
                0.2500000000000001,
                0.5,
                0.75,
                0.8715724127386972,
                1.0,
                0.8715724127386972,
                0.5,
                0.2500000000000001,
                0.06698729810778076,
                0.0,
                0.0,
            ],
        ),
        (
            "Spike { center: 1.0, width: 4.0 }",
            [
                2.5109991557439816e-08,
                0.0005530843701478336,
                0.006737946999085467,
                0.02351774585600911,
                0.0820849986238988,
                0.1737739434504451,
                1.0,
                0.1737739434504451,
                0.02351774585600911,
                0.006737946999085467,
                0.0019304541362277093,
                0.0005530843701478336,
                3.059023205018258e-07,
            ],
        ),
        (
            "Concave { inflection: -1.0, end: 3.0 }",
            [
                0.3076923076923077,
                0.4444444444444444,
                0.5,
                0.5333333333333333,
                0.5714285714285714,
                0.5970149253731343,
                0.6666666666666666,
                0.7547169811320755,
                0.8888888888888888,
                1.0,
                1.0,
                1.0,
                1.0,
            ],
        ),
        (
            "Concave { inflection: 3.0, end: -1.0 }",
            [
                1.0,
                1.0,
                1.0,
                0.8888888888888888,
                0.8,
                0.7547169811320755,
                0.6666666666666666,
                0.5970149253731343,
                0.5333333333333333,
                0.5,
                0.47058823529411764,
                0.4444444444444444,
                0.3333333333333333,
            ],
        ),
        (
            "SemiEllipse { start: -1.0, end: 3.0 }",
            [
                0.0,
                0.0,
                0.0,
                0.6614378277661477,
                0.8660254037844386,
                0.9367496997597597,
                1.0,
                0.9367496997597597,
                0.6614378277661477,
                0.0,
                0.0,
                0.0,
                0.0,
            ],
        ),
        (
            "Arc { start: -1.0, end: 3.0 }",
            [
                0.0,
                0.0,
                0.0,
                0.4841229182759271,
                0.6614378277661477,
                0.7378177281686853,
                0.8660254037844386,
                0.9457140159688869,
                0.9921567416492215,
                1.0,
                1.0,
                1.0,
                1.0,
            ],
        ),
        (
            "Arc { start: 3.0, end: -1.0 }",
            [
                1.0,
                1.0,
                1.0,
                0.9921567416492215,
                0.9682458365518543,
                0.9457140159688869,
                0.8660254037844386,
                0.7378177281686853,
                0.4841229182759271,
                0.0,
                0.0,
                0.0,
                0.0,
            ],
        ),
    ];

    fn shapes() -> Vec<Shape> {
        vec![
            Shape::Ramp { start: -1.0, end: 3.0 },
            Shape::Ramp { start: 3.0, end: -1.0 },
            Shape::Rectangle { start: -1.0, end: 3.0 },
            Shape::Cosine {
                center: 1.0,
                width: 6.0,
            },
            Shape::Spike {
                center: 1.0,
                width: 4.0,
            },
            Shape::Concave {
                inflection: -1.0,
                end: 3.0,
            },
            Shape::Concave {
                inflection: 3.0,
                end: -1.0,
            },
            Shape::SemiEllipse { start: -1.0, end: 3.0 },
            Shape::Arc { start: -1.0, end: 3.0 },
            Shape::Arc { start: 3.0, end: -1.0 },
        ]
    }

    #[test]
    fn values_are_fuzzylites() {
        let shapes = shapes();
        assert_eq!(shapes.len(), FUZZYLITE.len());
        for (s, (name, want)) in shapes.iter().zip(FUZZYLITE) {
            assert_eq!(format!("{s:?}"), *name);
            for (x, want) in XS.iter().zip(want) {
                let got = membership(s, *x);
                assert!((got - want).abs() <= 1e-15, "{name} at {x}: {got} (fuzzylite {want})");
            }
        }
    }

    /// Every extra special point under `min` is where the shape equals the strength.
    #[test]
    fn clip_crossings() {
        for s in shapes() {
            for w in [0.1, 0.3, 0.7, 0.95] {
                let (mut plain, mut clipped) = (Vec::new(), Vec::new());
                special_points(&s, Implication::Product, w, &mut plain);
                special_points(&s, Implication::Min, w, &mut clipped);
                for x in clipped.iter().filter(|x| !plain.contains(x)) {
                    assert!((membership(&s, *x) - w).abs() < 1e-12, "{s:?} at {w}: μ({x})");
                }
                if !matches!(s, Shape::Rectangle { .. }) {
                    assert!(clipped.len() > plain.len(), "{s:?} at {w}: no crossing");
                }
            }
        }
    }

    /// The straight pieces of ramp and rectangle are the one-sided limits of the formula.
    #[test]
    fn pieces() {
        let up = Shape::Ramp { start: -1.0, end: 3.0 };
        assert_eq!(linear_piece(&up, -2.0, -1.0), (0.0, 0.0));
        assert_eq!(linear_piece(&up, -1.0, 1.0), (0.0, 0.5));
        assert_eq!(linear_piece(&up, 3.0, 5.0), (1.0, 1.0));
        let down = Shape::Ramp { start: 3.0, end: -1.0 };
        assert_eq!(linear_piece(&down, 1.0, 3.0), (0.5, 0.0));
        assert_eq!(linear_piece(&down, -3.0, -1.0), (1.0, 1.0));
        assert_eq!(linear_piece(&down, 3.0, 4.0), (0.0, 0.0));
        let r = Shape::Rectangle { start: -1.0, end: 3.0 };
        assert_eq!(linear_piece(&r, -2.0, -1.0), (0.0, 0.0));
        assert_eq!(linear_piece(&r, -1.0, 3.0), (1.0, 1.0));
        assert_eq!(linear_piece(&r, 3.0, 4.0), (0.0, 0.0));
        for s in [up, down, r] {
            assert!(s.is_piecewise_linear());
        }
    }

    /// The smooth ones are continuous across their special points (spike and concave have
    /// a kink, cosine a curvature jump, none a step; semi-ellipse and arc a vertical tangent
    /// at their feet, where a step of 1e-9 moves the membership by sqrt(2e-9 / r)).
    #[test]
    fn smooth_ones_are_continuous() {
        for s in shapes().into_iter().filter(|s| !s.is_piecewise_linear()) {
            let mut pts = Vec::new();
            special_points(&s, Implication::Min, 0.3, &mut pts);
            let tol = match s {
                Shape::SemiEllipse { .. } | Shape::Arc { .. } => 1e-4,
                _ => 1e-7,
            };
            for x in pts {
                let (l, m, r) = (membership(&s, x - 1e-9), membership(&s, x), membership(&s, x + 1e-9));
                assert!((l - m).abs() < tol && (r - m).abs() < tol, "{s:?} at {x}: {l} {m} {r}");
            }
        }
    }
}
