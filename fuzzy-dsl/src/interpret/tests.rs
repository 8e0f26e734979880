//! Tests of the interpreter, on models built in code.

use super::examples::*;
use super::*;
use crate::model::*;
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------
// Helpers

/// Tiny deterministic xorshift64* generator.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

macro_rules! assert_close {
    ($a:expr, $b:expr, $tol:expr) => {{
        let (a, b, tol): (f64, f64, f64) = ($a, $b, $tol);
        assert!(
            close(a, b, tol),
            "{} = {a} vs {} = {b} (diff {:e}, tol {tol:e})",
            stringify!($a),
            stringify!($b),
            (a - b).abs()
        );
    }};
}

fn ops(implication: Implication, aggregation: Aggregation, defuzzifier: Defuzzifier) -> Operators {
    Operators {
        and: AndOp::Min,
        or: OrOp::Max,
        implication,
        aggregation,
        defuzzifier,
        activation: Activation::General,
    }
}

/// One input `x` on `[0, 1]` with a single term that is 1 everywhere, one output `y` on
/// `[lo, hi]` with the given terms (default `default`), and one rule per `(term, w)`:
/// `if x is all then y is term with w`, so the rule strengths are exactly the `w`s.
fn fixed(lo: f64, hi: f64, shapes: &[Shape], strengths: &[(usize, f64)], ops: Operators, default: f64) -> System {
    let all = Shape::Trapezoid {
        a: -1.0,
        b: 0.0,
        c: 1.0,
        d: 2.0,
    };
    let terms = shapes
        .iter()
        .enumerate()
        .map(|(i, s)| term(&format!("t{i}"), s.clone()))
        .collect();
    System {
        name: "fixed".into(),
        inputs: vec![variable("x", 0.0, 1.0, vec![term("all", all)])],
        outputs: vec![Output {
            var: variable("y", lo, hi, terms),
            default,
            ops: Default::default(),
        }],
        ops,
        rules: strengths
            .iter()
            .map(|&(t, w)| Rule {
                antecedent: Antecedent::Is { input: 0, term: 0 },
                consequents: vec![Consequent::new(0, t)],
                weight: w,
                origin: RuleOrigin::Single,
                span: Span::default(),
            })
            .collect(),
        tables: vec![],
        blocks: vec![],
        norms: vec![],
        hedges: vec![],
        span: Span::default(),
    }
}

fn run_fixed(lo: f64, hi: f64, shapes: &[Shape], strengths: &[(usize, f64)], ops: Operators) -> f64 {
    let s = fixed(lo, hi, shapes, strengths, ops, -999.0);
    evaluate(&s, &[0.5]).expect("arity")[0]
}

fn tri(a: f64, b: f64, c: f64) -> Shape {
    Shape::Triangle { a, b, c }
}

fn trap(a: f64, b: f64, c: f64, d: f64) -> Shape {
    Shape::Trapezoid { a, b, c, d }
}

fn with_defuzzifier(sys: &System, d: Defuzzifier) -> System {
    let mut s = sys.clone();
    s.ops.defuzzifier = d;
    s
}

// ---------------------------------------------------------------------------------------
// (1) The paper's reference grid

#[test]
fn paper_system_matches_reference_grid() {
    let csv = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/self_tuning_grid.csv"));
    let sys = paper_system();
    let mut ev = Evaluator::new(&sys);
    let mut rows = 0;
    let mut worst: f64 = 0.0;
    for line in csv.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split(',').map(|s| s.trim().parse().expect("number")).collect();
        let out = ev.evaluate(&[v[0], v[1]]).expect("arity");
        worst = worst.max((out[0] - v[2]).abs()).max((out[1] - v[3]).abs());
        assert!(
            close(out[0], v[2], 1e-9),
            "u({}, {}) = {} expected {}",
            v[0],
            v[1],
            out[0],
            v[2]
        );
        assert!(
            close(out[1], v[3], 1e-9),
            "alpha({}, {}) = {} expected {}",
            v[0],
            v[1],
            out[1],
            v[3]
        );
        rows += 1;
    }
    assert_eq!(rows, 674);
    eprintln!("worst deviation from the reference grid: {worst:e}");
}

#[test]
fn paper_system_structure() {
    let sys = paper_system();
    assert_eq!(sys.rules.len(), 98);
    assert_eq!(sys.tables.len(), 2);
    assert!(sys.inputs.iter().all(Variable::is_triangular_partition));
    assert!(sys.outputs.iter().all(|o| o.var.is_triangular_partition()));
    // At the origin only (de = Z, e = Z) fires: u is Z, alpha is Z.
    assert_eq!(
        implied_sets(&sys, 0, &[0.0, 0.0]).unwrap(),
        vec![ImpliedSet { term: 3, strength: 1.0 }]
    );
    assert_eq!(
        implied_sets(&sys, 1, &[0.0, 0.0]).unwrap(),
        vec![ImpliedSet { term: 0, strength: 1.0 }]
    );
    // Z of u is symmetric: centroid 0. Z of alpha is the shoulder (0, 0, 1/6): centroid 1/18.
    let out = evaluate(&sys, &[0.0, 0.0]).unwrap();
    assert_close!(out[0], 0.0, 1e-15);
    assert_close!(out[1], 1.0 / 18.0, 1e-15);
}

// ---------------------------------------------------------------------------------------
// (2) Exact centroid vs a fine midpoint rule; bisector and maxima too

#[test]
fn exact_centroid_matches_midpoint_rule() {
    let exact = paper_system();
    let fine = with_defuzzifier(&exact, Defuzzifier::Centroid(Some(Sampling::midpoint(1_000_000))));
    let mut rng = Rng::new(7);
    for _ in 0..12 {
        let x = [rng.uniform(-1.1, 1.1), rng.uniform(-1.1, 1.1)];
        let a = evaluate(&exact, &x).unwrap();
        let b = evaluate(&fine, &x).unwrap();
        assert_close!(a[0], b[0], 1e-9);
        assert_close!(a[1], b[1], 1e-9);
    }
}

#[test]
fn exact_bisector_and_maxima_match_sampling() {
    let base = paper_system();
    let mut rng = Rng::new(11);
    let points: Vec<[f64; 2]> = (0..8)
        .map(|_| [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)])
        .collect();
    let n = 400_000;
    let h = 2.0 / n as f64;
    for (exact, sampled, tol) in [
        (
            Defuzzifier::Bisector(None),
            Defuzzifier::Bisector(Some(Sampling::midpoint(n))),
            2.0 * h,
        ),
        (
            Defuzzifier::SmallestOfMaximum(None),
            Defuzzifier::SmallestOfMaximum(Some(Sampling::midpoint(n))),
            2.0 * h,
        ),
        (
            Defuzzifier::LargestOfMaximum(None),
            Defuzzifier::LargestOfMaximum(Some(Sampling::midpoint(n))),
            2.0 * h,
        ),
        (
            Defuzzifier::MeanOfMaximum(None),
            Defuzzifier::MeanOfMaximum(Some(Sampling::midpoint(n))),
            2.0 * h,
        ),
    ] {
        let e = with_defuzzifier(&base, exact);
        let s = with_defuzzifier(&base, sampled);
        for x in &points {
            let a = evaluate(&e, x).unwrap();
            let b = evaluate(&s, x).unwrap();
            assert!(
                close(a[0], b[0], tol) && close(a[1], b[1], tol),
                "{exact:?} at {x:?}: {a:?} vs {b:?}"
            );
        }
    }
}

// (3) The symmetry of the paper's tables is a property written in rules/self_tuning.fz
// (`u is odd`, `alpha is even`), checked by `fz test` and by `fuzzy!` (issue 13).

// ---------------------------------------------------------------------------------------
// (4) NaN, infinities, zero strength, degenerate shapes

#[test]
fn nan_input_gives_defaults() {
    let mut sys = paper_system();
    sys.outputs[0].default = 0.25;
    sys.outputs[1].default = 0.75;
    for x in [[f64::NAN, 0.0], [0.0, f64::NAN], [f64::NAN, f64::NAN]] {
        assert_eq!(evaluate(&sys, &x).unwrap(), vec![0.25, 0.75]);
        assert!(firing_strengths(&sys, &x).unwrap().iter().all(|&w| w == 0.0));
        assert!(implied_sets(&sys, 0, &x).unwrap().is_empty());
    }
    assert_eq!(evaluate(&tipper(), &[f64::NAN]).unwrap(), vec![15.0]);
}

#[test]
fn infinite_inputs_clip() {
    let sys = paper_system();
    for (inf, clipped) in [
        ([f64::INFINITY, f64::NEG_INFINITY], [1.0, -1.0]),
        ([f64::NEG_INFINITY, f64::INFINITY], [-1.0, 1.0]),
        ([1e308, -1e308], [1.0, -1.0]),
        ([f64::INFINITY, 0.3], [1.0, 0.3]),
    ] {
        assert_eq!(evaluate(&sys, &inf).unwrap(), evaluate(&sys, &clipped).unwrap());
    }
}

#[test]
fn zero_strength_gives_default() {
    let o = ops(Implication::Min, Aggregation::Max, Defuzzifier::Centroid(None));
    // Weight 0.
    assert_eq!(run_fixed(0.0, 1.0, &[tri(0.0, 0.5, 1.0)], &[(0, 0.0)], o), -999.0);
    // An input term that does not cover the input.
    let mut s = fixed(0.0, 1.0, &[tri(0.0, 0.5, 1.0)], &[(0, 1.0)], o, 42.0);
    s.inputs[0].terms[0].shape = tri(0.0, 0.1, 0.2);
    assert_eq!(evaluate(&s, &[0.8]).unwrap(), vec![42.0]);
    assert_eq!(evaluate(&s, &[0.1]).unwrap(), vec![0.5]);
    // Output term entirely outside the universe: zero area.
    assert_eq!(run_fixed(0.0, 1.0, &[tri(2.0, 3.0, 4.0)], &[(0, 1.0)], o), -999.0);
    for d in [
        Defuzzifier::Bisector(None),
        Defuzzifier::MeanOfMaximum(None),
        Defuzzifier::Centroid(Some(Sampling::midpoint(100))),
    ] {
        let o = ops(Implication::Min, Aggregation::Max, d);
        assert_eq!(run_fixed(0.0, 1.0, &[tri(2.0, 3.0, 4.0)], &[(0, 1.0)], o), -999.0);
    }
}

fn all_defuzzifiers() -> Vec<Defuzzifier> {
    let mut v = Vec::new();
    for n in [
        None,
        Some(Sampling::midpoint(1)),
        Some(Sampling::midpoint(7)),
        Some(Sampling::midpoint(1000)),
        Some(Sampling::linspace(2)),
        Some(Sampling::linspace(101)),
    ] {
        v.push(Defuzzifier::Centroid(n));
        v.push(Defuzzifier::Bisector(n));
        v.push(Defuzzifier::MeanOfMaximum(n));
        v.push(Defuzzifier::SmallestOfMaximum(n));
        v.push(Defuzzifier::LargestOfMaximum(n));
    }
    v
}

fn all_ops() -> Vec<Operators> {
    let mut v = Vec::new();
    for d in all_defuzzifiers() {
        for i in [Implication::Min, Implication::Product] {
            for a in [
                Aggregation::Max,
                Aggregation::Sum,
                Aggregation::BoundedSum,
                Aggregation::ProbSum,
            ] {
                v.push(ops(i, a, d));
            }
        }
    }
    v
}

#[test]
fn degenerate_shapes_never_nan() {
    let cases: Vec<Vec<Shape>> = vec![
        vec![tri(0.5, 0.5, 0.5)],
        vec![tri(0.5, 0.5, 0.5), tri(0.0, 0.0, 1.0)],
        vec![tri(0.0, 0.0, 1.0), tri(0.0, 1.0, 1.0)],
        vec![tri(0.3, 0.3, 0.6), tri(0.3, 0.6, 0.6)],
        vec![trap(0.2, 0.5, 0.5, 0.8)],
        vec![trap(0.2, 0.2, 0.2, 0.2)],
        vec![trap(0.0, 0.0, 1.0, 1.0)],
        vec![trap(-5.0, -4.0, 4.0, 5.0)],
        vec![tri(-1.0, 2.0, 3.0), trap(-3.0, -2.0, 0.25, 0.25)],
        vec![Shape::Gaussian { mean: 0.5, sigma: 1e-9 }],
        vec![Shape::Gaussian { mean: 30.0, sigma: 1.0 }],
        vec![
            Shape::Bell {
                a: 1e-6,
                b: 50.0,
                c: 0.5,
            },
            tri(0.5, 0.5, 0.5),
        ],
        vec![Shape::Sigmoid {
            slope: 1e6,
            center: 0.5,
        }],
        vec![Shape::Sigmoid {
            slope: -3.0,
            center: 0.0,
        }],
    ];
    for shapes in &cases {
        let strengths: Vec<(usize, f64)> = (0..shapes.len()).flat_map(|t| [(t, 0.6), (t, 1.0)]).collect();
        for o in all_ops() {
            for st in [&strengths[..], &strengths[..1]] {
                let v = run_fixed(0.0, 1.0, shapes, st, o);
                assert!(v == -999.0 || (0.0..=1.0).contains(&v), "{shapes:?} {o:?}: {v}");
            }
        }
    }
    // An a == b == c spike inside the universe has zero area and (exactly) zero maximum.
    let o = ops(Implication::Min, Aggregation::Max, Defuzzifier::Centroid(None));
    assert_eq!(run_fixed(0.0, 1.0, &[tri(0.5, 0.5, 0.5)], &[(0, 1.0)], o), -999.0);
    let o = ops(Implication::Min, Aggregation::Max, Defuzzifier::MeanOfMaximum(None));
    assert_eq!(run_fixed(0.0, 1.0, &[tri(0.5, 0.5, 0.5)], &[(0, 1.0)], o), -999.0);
    // A trapezoid with b == c is a triangle.
    let o = ops(Implication::Min, Aggregation::Max, Defuzzifier::Centroid(None));
    assert_close!(
        run_fixed(0.0, 1.0, &[trap(0.0, 0.25, 0.25, 1.0)], &[(0, 1.0)], o),
        1.25 / 3.0,
        1e-15
    );
}

#[test]
fn huge_universes_do_not_break() {
    for (lo, hi) in [
        (-1e300, 1e300),
        (-1.7e308, 1.7e308),
        (1e15, 1e15 + 1.0),
        (-1e-300, 1e-300),
    ] {
        let shapes = [
            tri(lo, 0.5 * lo + 0.5 * hi, hi),
            Shape::Gaussian {
                mean: 0.5 * lo + 0.5 * hi,
                sigma: (hi - lo) / 8.0,
            },
        ];
        for o in all_ops() {
            for st in [&[(0usize, 0.5)][..], &[(1usize, 0.5)][..], &[(0, 0.5), (1, 0.7)][..]] {
                let v = run_fixed(lo, hi, &shapes, st, o);
                assert!(v == -999.0 || (lo..=hi).contains(&v), "[{lo}, {hi}] {o:?}: {v}");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// (5) Each operator and defuzzifier on hand-computable cases

#[test]
fn bisector_and_maxima_of_a_shoulder() {
    // μ(y) = 1 - y on [0, 1]. Area 1/2; ∫_0^y (1 - t) dt = y - y²/2 = 1/4 ⇒ y = 1 - 1/√2.
    // Centroid ∫ y (1 - y) / (1/2) = (1/6) / (1/2) = 1/3. The maximum 1 is at 0 only.
    let shape = [tri(0.0, 0.0, 1.0)];
    let run = |d| {
        run_fixed(
            0.0,
            1.0,
            &shape,
            &[(0, 1.0)],
            ops(Implication::Min, Aggregation::Max, d),
        )
    };
    assert_close!(run(Defuzzifier::Bisector(None)), 1.0 - 0.5f64.sqrt(), 1e-15);
    assert_close!(run(Defuzzifier::Centroid(None)), 1.0 / 3.0, 1e-15);
    assert_eq!(run(Defuzzifier::SmallestOfMaximum(None)), 0.0);
    assert_eq!(run(Defuzzifier::LargestOfMaximum(None)), 0.0);
    assert_eq!(run(Defuzzifier::MeanOfMaximum(None)), 0.0);
    // Rising shoulder at the top of a wider universe: μ = (y - 0.5) / 0.5 on [0.5, 1],
    // area 1/4, half reached where ((y - 0.5) / 0.5)·(y - 0.5) / 2 = 1/8 ⇒ y = 0.5 + √(1/8).
    let shape = [tri(0.5, 1.0, 1.0)];
    let run = |d| {
        run_fixed(
            0.0,
            1.0,
            &shape,
            &[(0, 1.0)],
            ops(Implication::Min, Aggregation::Max, d),
        )
    };
    assert_close!(run(Defuzzifier::Bisector(None)), 0.5 + 0.125f64.sqrt(), 1e-15);
    assert_eq!(run(Defuzzifier::MeanOfMaximum(None)), 1.0);
}

#[test]
fn maxima_of_clipped_plateaus() {
    // T0 = (0, 2, 4) clipped at 0.5: plateau [1, 3]. T1 = trapezoid (3, 6, 8, 10) clipped
    // at 0.8: rises to 0.8 at 3 + 0.8·3 = 5.4, falls below it after 10 - 0.8·2 = 8.4.
    // The maximum is 0.8 on [5.4, 8.4]: SOM 5.4, LOM 8.4, MOM 6.9.
    let shapes = [tri(0.0, 2.0, 4.0), trap(3.0, 6.0, 8.0, 10.0)];
    let st = [(0, 0.5), (1, 0.8)];
    let run = |i, d| run_fixed(0.0, 10.0, &shapes, &st, ops(i, Aggregation::Max, d));
    assert_close!(run(Implication::Min, Defuzzifier::SmallestOfMaximum(None)), 5.4, 1e-14);
    assert_close!(run(Implication::Min, Defuzzifier::LargestOfMaximum(None)), 8.4, 1e-14);
    assert_close!(run(Implication::Min, Defuzzifier::MeanOfMaximum(None)), 6.9, 1e-14);
    // Product: T1 scaled to 0.8 has its plateau at [6, 8].
    assert_eq!(run(Implication::Product, Defuzzifier::SmallestOfMaximum(None)), 6.0);
    assert_eq!(run(Implication::Product, Defuzzifier::LargestOfMaximum(None)), 8.0);
    assert_eq!(run(Implication::Product, Defuzzifier::MeanOfMaximum(None)), 7.0);
    // Two separate plateaus at the same height: T0 at 0.8 is flat on [1.6, 2.4], so
    // SOM 1.6, LOM 8.4 and MOM the mean of the maximising set by length, as fuzzylite 7,
    // pyfuzzylite 8 and MATLAB average their maximising samples:
    // (0.8 · 2 + 3 · 6.9) / 3.8 = 22.3 / 3.8 (fuzzylite 6 took the midpoint, 5).
    let st = [(0, 0.8), (1, 0.8)];
    let run = |d| run_fixed(0.0, 10.0, &shapes, &st, ops(Implication::Min, Aggregation::Max, d));
    assert_close!(run(Defuzzifier::SmallestOfMaximum(None)), 1.6, 1e-14);
    assert_close!(run(Defuzzifier::LargestOfMaximum(None)), 8.4, 1e-14);
    assert_close!(run(Defuzzifier::MeanOfMaximum(None)), 22.3 / 3.8, 1e-14);
    // Sampled at 100 midpoints: 8 samples 1.65 .. 2.35 (mean 2) and 30 samples 5.45 .. 8.35
    // (mean 6.9): (8 · 2 + 30 · 6.9) / 38, the same value.
    assert_close!(
        run(Defuzzifier::MeanOfMaximum(Some(Sampling::midpoint(100)))),
        223.0 / 38.0,
        1e-12
    );
    // Smooth: gaussians (2, 0.5) and (7, 1) clipped at 0.8 are flat where
    // |x - c| <= sigma sqrt(-2 ln 0.8), lengths in the ratio 1 : 2, so MOM = (2 + 2 · 7) / 3.
    let smooth = [
        Shape::Gaussian { mean: 2.0, sigma: 0.5 },
        Shape::Gaussian { mean: 7.0, sigma: 1.0 },
    ];
    let mom = run_fixed(
        0.0,
        10.0,
        &smooth,
        &st,
        ops(Implication::Min, Aggregation::Max, Defuzzifier::MeanOfMaximum(None)),
    );
    assert_close!(mom, 16.0 / 3.0, 1e-9);
    // Sampled: 100 midpoints 0.05, 0.15, ...; the plateau [5.4, 8.4] holds 5.45 .. 8.35.
    let st = [(0, 0.5), (1, 0.8)];
    let run = |d| run_fixed(0.0, 10.0, &shapes, &st, ops(Implication::Min, Aggregation::Max, d));
    assert_close!(
        run(Defuzzifier::SmallestOfMaximum(Some(Sampling::midpoint(100)))),
        5.45,
        1e-12
    );
    assert_close!(
        run(Defuzzifier::LargestOfMaximum(Some(Sampling::midpoint(100)))),
        8.35,
        1e-12
    );
    assert_close!(
        run(Defuzzifier::MeanOfMaximum(Some(Sampling::midpoint(100)))),
        6.9,
        1e-12
    );
}

#[test]
fn product_and_min_implication_centroids() {
    // T0 = (0, 1, 2), T1 = (2, 3, 4), disjoint, strengths 0.5 and 1, on [0, 4].
    // Product: areas 0.5 and 1, centroids 1 and 3 ⇒ (0.5 + 3) / 1.5 = 7/3.
    // Min: T0 clipped at 0.5 has area 1 - 1/4 = 3/4, centroid 1 ⇒ (0.75 + 3) / 1.75 = 15/7.
    let shapes = [tri(0.0, 1.0, 2.0), tri(2.0, 3.0, 4.0)];
    let st = [(0, 0.5), (1, 1.0)];
    let run = |i| {
        run_fixed(
            0.0,
            4.0,
            &shapes,
            &st,
            ops(i, Aggregation::Max, Defuzzifier::Centroid(None)),
        )
    };
    assert_close!(run(Implication::Product), 7.0 / 3.0, 1e-14);
    assert_close!(run(Implication::Min), 15.0 / 7.0, 1e-14);
}

#[test]
fn sum_aggregation() {
    // T0 = (0, 1, 2) at 1, T1 = (1, 2, 3) at 0.5, on [0, 3]. With a sum the integrals add:
    // product: (1·1 + 0.5·2) / (1 + 0.5) = 4/3; min: T1 clipped has area 3/4 and
    // centroid 2 ⇒ (1 + 1.5) / 1.75 = 10/7.
    let shapes = [tri(0.0, 1.0, 2.0), tri(1.0, 2.0, 3.0)];
    let st = [(0, 1.0), (1, 0.5)];
    let run = |i, a| run_fixed(0.0, 3.0, &shapes, &st, ops(i, a, Defuzzifier::Centroid(None)));
    assert_close!(run(Implication::Product, Aggregation::Sum), 4.0 / 3.0, 1e-14);
    assert_close!(run(Implication::Min, Aggregation::Sum), 10.0 / 7.0, 1e-14);
    // Max differs: on [1, 2] the envelope is max(2 - y, 0.5 (y - 1)) (product), crossing at
    // y = 5/3. Area = 1/2 + ∫_1^{5/3} (2 - y) + ∫_{5/3}^2 0.5 (y - 1) + 1/4
    //           = 1/2 + 4/9 + 5/36 + 1/4 = 4/3.
    // Moment = 1/3 + ∫_1^{5/3} y(2 - y) + ∫_{5/3}^2 0.5 y (y - 1) + 0.25·(2 + 2 + 3)/3
    //        = 1/3 + 16/27 + 7/27 ... computed: 1/3 + 0.592592.. + 0.259259.. + 7/12.
    let area: f64 = 0.5 + 4.0 / 9.0 + 5.0 / 36.0 + 0.25;
    let m1 = {
        // ∫_1^{5/3} (2y - y²) = [y² - y³/3]
        let f = |y: f64| y * y - y * y * y / 3.0;
        f(5.0 / 3.0) - f(1.0)
    };
    let m2 = {
        // ∫_{5/3}^2 0.5 (y² - y) = 0.5 [y³/3 - y²/2]
        let f = |y: f64| 0.5 * (y * y * y / 3.0 - y * y / 2.0);
        f(2.0) - f(5.0 / 3.0)
    };
    let moment = 1.0 / 3.0 + m1 + m2 + 0.25 * 7.0 / 3.0;
    assert_close!(run(Implication::Product, Aggregation::Max), moment / area, 1e-14);
}

#[test]
fn bounded_sum_aggregation() {
    // T0 = (0, 1, 2), T1 = (0.5, 1.5, 2.5), both at 1, on [0, 3]. Their sum exceeds 1 on
    // (0.75, 1.75) (it is 1.5 on [1, 1.5]); the bounded sum is y, 2y - 0.5, 1, 4.5 - 2y,
    // 2.5 - y on [0, .5, .75, 1.75, 2, 2.5]: symmetric about 1.25, area 1.625.
    let shapes = [tri(0.0, 1.0, 2.0), tri(0.5, 1.5, 2.5), tri(2.5, 3.0, 3.0)];
    let st = [(0, 1.0), (1, 1.0)];
    let run = |a, d| run_fixed(0.0, 3.0, &shapes, &st, ops(Implication::Min, a, d));
    assert_close!(run(Aggregation::BoundedSum, Defuzzifier::Centroid(None)), 1.25, 1e-14);
    assert_close!(run(Aggregation::BoundedSum, Defuzzifier::Bisector(None)), 1.25, 1e-14);
    assert_close!(
        run(Aggregation::BoundedSum, Defuzzifier::SmallestOfMaximum(None)),
        0.75,
        1e-14
    );
    assert_close!(
        run(Aggregation::BoundedSum, Defuzzifier::LargestOfMaximum(None)),
        1.75,
        1e-14
    );
    // The plain sum peaks at 1.5 on [1, 1.5].
    assert_close!(run(Aggregation::Sum, Defuzzifier::SmallestOfMaximum(None)), 1.0, 1e-14);
    assert_close!(run(Aggregation::Sum, Defuzzifier::LargestOfMaximum(None)), 1.5, 1e-14);
    assert_close!(run(Aggregation::Sum, Defuzzifier::MeanOfMaximum(None)), 1.25, 1e-14);
    // Adding T2 = (2.5, 3, 3) (area 1/4, centroid 8.5/3) breaks the symmetry:
    // (1.625·1.25 + 0.25·8.5/3) / 1.875 = (65/32 + 17/24) / (15/8) = 263/180.
    let st = [(0, 1.0), (1, 1.0), (2, 1.0)];
    let v = run_fixed(
        0.0,
        3.0,
        &shapes,
        &st,
        ops(Implication::Min, Aggregation::BoundedSum, Defuzzifier::Centroid(None)),
    );
    assert_close!(v, 263.0 / 180.0, 1e-14);
}

/// Two inputs on [0, 1] with `lo` = 1 - x and `hi` = x, and four rules exercising the
/// connectives (their consequents are irrelevant here).
fn connectives(and: AndOp, or: OrOp) -> System {
    let terms = || vec![term("lo", tri(0.0, 0.0, 1.0)), term("hi", tri(0.0, 1.0, 1.0))];
    let is = |input, term| Antecedent::Is { input, term };
    let rule = |antecedent, weight| Rule {
        antecedent,
        consequents: vec![Consequent::new(0, 0)],
        weight,
        origin: RuleOrigin::Single,
        span: Span::default(),
    };
    System {
        name: "connectives".into(),
        inputs: vec![variable("x1", 0.0, 1.0, terms()), variable("x2", 0.0, 1.0, terms())],
        outputs: vec![Output {
            var: variable("y", 0.0, 1.0, terms()),
            default: 0.0,
            ops: Default::default(),
        }],
        ops: Operators {
            and,
            or,
            ..Operators::default()
        },
        rules: vec![
            rule(Antecedent::And(vec![is(0, 1), is(1, 1)]), 1.0),
            rule(Antecedent::Or(vec![is(0, 1), is(1, 1)]), 1.0),
            rule(Antecedent::Not(Box::new(is(0, 1))), 1.0),
            rule(
                Antecedent::Or(vec![
                    Antecedent::And(vec![is(0, 1), Antecedent::Not(Box::new(is(1, 0)))]),
                    is(1, 0),
                ]),
                0.5,
            ),
            rule(Antecedent::And(vec![is(0, 1), is(0, 1), is(1, 1)]), 1.0),
            rule(Antecedent::And(vec![]), 1.0),
            rule(Antecedent::Or(vec![]), 1.0),
        ],
        tables: vec![],
        blocks: vec![],
        norms: vec![],
        hedges: vec![],
        span: Span::default(),
    }
}

#[test]
fn connectives_and_weights() {
    // At (0.6, 0.5): x1 hi = 0.6, x2 hi = 0.5, x2 lo = 0.5.
    // min/max: [min(.6,.5), max(.6,.5), 1-.6, 0.5·max(min(.6, 1-.5), .5), min(.6,.6,.5), 1, 0]
    let w = firing_strengths(&connectives(AndOp::Min, OrOp::Max), &[0.6, 0.5]).unwrap();
    let expect = [0.5, 0.6, 0.4, 0.25, 0.5, 1.0, 0.0];
    for (a, b) in w.iter().zip(expect) {
        assert_close!(*a, b, 1e-15);
    }
    // product/probsum: [.3, .6+.5-.3, .4, 0.5·(.3 + .5 - .15), .6·.6·.5, 1, 0]
    let w = firing_strengths(&connectives(AndOp::Product, OrOp::ProbSum), &[0.6, 0.5]).unwrap();
    let expect = [0.3, 0.8, 0.4, 0.325, 0.18, 1.0, 0.0];
    for (a, b) in w.iter().zip(expect) {
        assert_close!(*a, b, 1e-15);
    }
    // Inputs are clipped before the memberships: (2, -1) is (1, 0).
    let w = firing_strengths(&connectives(AndOp::Min, OrOp::Max), &[2.0, -1.0]).unwrap();
    assert_eq!(w[..4], [0.0, 1.0, 0.0, 0.5]);
}

#[test]
fn weights_scale_strength_and_shift_centroid() {
    // Two symmetric shoulders (0, 0, 1) and (0, 1, 1) at weights 1 and 0.5, product:
    // areas 1/2 and 1/4, centroids 1/3 and 2/3 ⇒ (1/6 + 1/6) / (3/4) = 4/9.
    let shapes = [tri(0.0, 0.0, 1.0), tri(0.0, 1.0, 1.0)];
    let o = ops(Implication::Product, Aggregation::Sum, Defuzzifier::Centroid(None));
    assert_close!(run_fixed(0.0, 1.0, &shapes, &[(0, 1.0), (1, 0.5)], o), 4.0 / 9.0, 1e-15);
    let s = fixed(0.0, 1.0, &shapes, &[(0, 1.0), (1, 0.5)], o, 0.0);
    assert_eq!(firing_strengths(&s, &[0.3]).unwrap(), vec![1.0, 0.5]);
}

#[test]
fn max_merges_rules_on_the_same_term() {
    // Same term twice at 0.3 and 0.7 under max: identical to one rule at 0.7.
    let shapes = [tri(0.0, 0.3, 1.0), tri(0.5, 1.0, 1.0)];
    for d in all_defuzzifiers() {
        for i in [Implication::Min, Implication::Product] {
            let o = ops(i, Aggregation::Max, d);
            let a = run_fixed(0.0, 1.0, &shapes, &[(0, 0.3), (1, 0.2), (0, 0.7)], o);
            let b = run_fixed(0.0, 1.0, &shapes, &[(0, 0.7), (1, 0.2)], o);
            assert_eq!(a, b, "{o:?}");
        }
    }
    let s = fixed(
        0.0,
        1.0,
        &shapes,
        &[(0, 0.3), (1, 0.2), (0, 0.7)],
        Operators::default(),
        0.0,
    );
    assert_eq!(
        implied_sets(&s, 0, &[0.5]).unwrap(),
        vec![
            ImpliedSet { term: 0, strength: 0.7 },
            ImpliedSet { term: 1, strength: 0.2 }
        ]
    );
    let mut s = s;
    s.ops.aggregation = Aggregation::Sum;
    assert_eq!(implied_sets(&s, 0, &[0.5]).unwrap().len(), 3);
}

#[test]
fn terms_beyond_the_universe_are_cut() {
    // (−1, 1, 3) on [0, 2] is the piece rising from 0.5 at y = 0 to 1 at y = 1 and falling
    // to 0.5 at y = 2: symmetric ⇒ centroid 1.
    let o = ops(Implication::Min, Aggregation::Max, Defuzzifier::Centroid(None));
    assert_close!(run_fixed(0.0, 2.0, &[tri(-1.0, 1.0, 3.0)], &[(0, 1.0)], o), 1.0, 1e-15);
    // (−2, 0, 2) on [0, 2]: μ = 1 - y/2, area 1, moment ∫ y - y²/2 = 2 - 4/3 = 2/3.
    assert_close!(
        run_fixed(0.0, 2.0, &[tri(-2.0, 0.0, 2.0)], &[(0, 1.0)], o),
        2.0 / 3.0,
        1e-15
    );
}

#[test]
fn sampled_defuzzifiers_follow_the_documented_formula() {
    // μ = y on [0, 1] (shoulder (0, 1, 1)); n = 4 midpoints 1/8, 3/8, 5/8, 7/8.
    // centroid Σ y² / Σ y = (1 + 9 + 25 + 49)/64 / (16/8) = 84/128 = 0.65625.
    // bisector: running sums 1/8, 4/8, 9/8, 16/8 against half 1 ⇒ third sample 5/8.
    let shape = [tri(0.0, 1.0, 1.0)];
    let run = |d| {
        run_fixed(
            0.0,
            1.0,
            &shape,
            &[(0, 1.0)],
            ops(Implication::Min, Aggregation::Max, d),
        )
    };
    assert_close!(run(Defuzzifier::Centroid(Some(Sampling::midpoint(4)))), 0.65625, 1e-15);
    assert_eq!(run(Defuzzifier::Bisector(Some(Sampling::midpoint(4)))), 0.625);
    assert_eq!(run(Defuzzifier::LargestOfMaximum(Some(Sampling::midpoint(4)))), 0.875);
    assert_eq!(run(Defuzzifier::Centroid(Some(Sampling::midpoint(0)))), -999.0);
}

// ---------------------------------------------------------------------------------------
// (6) Smooth shapes

/// Midpoint-rule reference value of a defuzzifier with `n` samples.
fn smooth_pair(
    shapes: &[Shape],
    st: &[(usize, f64)],
    i: Implication,
    a: Aggregation,
    exact: Defuzzifier,
    sampled: Defuzzifier,
) -> (f64, f64) {
    (
        run_fixed(0.0, 10.0, shapes, st, ops(i, a, exact)),
        run_fixed(0.0, 10.0, shapes, st, ops(i, a, sampled)),
    )
}

#[test]
fn smooth_centroid_matches_fine_midpoint_rule() {
    let n = 2_000_000;
    let cases: Vec<(Vec<Shape>, Strengths)> = vec![
        (
            vec![
                Shape::Gaussian { mean: 3.0, sigma: 1.0 },
                Shape::Gaussian { mean: 7.0, sigma: 1.5 },
            ],
            vec![(0, 0.7), (1, 0.4)],
        ),
        (
            vec![
                Shape::Bell { a: 1.5, b: 2.0, c: 4.0 },
                Shape::Sigmoid {
                    slope: 2.0,
                    center: 7.0,
                },
                tri(1.0, 2.0, 6.0),
            ],
            vec![(0, 0.9), (1, 0.35), (2, 0.6)],
        ),
        (vec![Shape::Gaussian { mean: 9.5, sigma: 0.05 }], vec![(0, 0.5)]),
        (
            vec![Shape::Sigmoid {
                slope: -1.0,
                center: 4.0,
            }],
            vec![(0, 1.0)],
        ),
    ];
    for (shapes, st) in &cases {
        for i in [Implication::Min, Implication::Product] {
            for a in [Aggregation::Max, Aggregation::Sum, Aggregation::BoundedSum] {
                let (e, s) = smooth_pair(
                    shapes,
                    st,
                    i,
                    a,
                    Defuzzifier::Centroid(None),
                    Defuzzifier::Centroid(Some(Sampling::midpoint(n))),
                );
                assert!(close(e, s, 1e-9), "{shapes:?} {i:?} {a:?}: exact {e} sampled {s}");
            }
        }
    }
    // A lone gaussian well inside the universe: centroid at its mean.
    let o = ops(Implication::Product, Aggregation::Max, Defuzzifier::Centroid(None));
    assert_close!(
        run_fixed(0.0, 10.0, &[Shape::Gaussian { mean: 5.0, sigma: 0.5 }], &[(0, 0.3)], o),
        5.0,
        1e-12
    );
}

#[test]
fn smooth_bisector_and_maxima() {
    let n = 2_000_000;
    let h = 10.0 / n as f64;
    let shapes = [
        Shape::Gaussian { mean: 3.0, sigma: 1.0 },
        Shape::Gaussian { mean: 5.0, sigma: 1.5 },
    ];
    let st = [(0, 0.7), (1, 0.4)];
    for i in [Implication::Min, Implication::Product] {
        for a in [Aggregation::Max, Aggregation::Sum, Aggregation::BoundedSum] {
            let (e, s) = smooth_pair(
                &shapes,
                &st,
                i,
                a,
                Defuzzifier::Bisector(None),
                Defuzzifier::Bisector(Some(Sampling::midpoint(n))),
            );
            assert!(close(e, s, 2.0 * h), "bisector {i:?} {a:?}: {e} vs {s}");
            for (exact, sampled) in [
                (
                    Defuzzifier::SmallestOfMaximum(None),
                    Defuzzifier::SmallestOfMaximum(Some(Sampling::midpoint(n))),
                ),
                (
                    Defuzzifier::LargestOfMaximum(None),
                    Defuzzifier::LargestOfMaximum(Some(Sampling::midpoint(n))),
                ),
                (
                    Defuzzifier::MeanOfMaximum(None),
                    Defuzzifier::MeanOfMaximum(Some(Sampling::midpoint(n))),
                ),
            ] {
                let (e, s) = smooth_pair(&shapes, &st, i, a, exact, sampled);
                // A smooth peak is located to ~1e-8·width; the samples are h apart.
                assert!(close(e, s, 1e-4), "{exact:?} {i:?} {a:?}: {e} vs {s}");
            }
        }
    }
    // Exact cases: the clipped plateau of G0 at 0.7 is 3 ± √(-2 ln 0.7).
    let t = (-2.0 * 0.7f64.ln()).sqrt();
    let run = |i, d| run_fixed(0.0, 10.0, &shapes, &st, ops(i, Aggregation::Max, d));
    assert_close!(
        run(Implication::Min, Defuzzifier::SmallestOfMaximum(None)),
        3.0 - t,
        1e-12
    );
    assert_close!(
        run(Implication::Min, Defuzzifier::LargestOfMaximum(None)),
        3.0 + t,
        1e-12
    );
    // Product: the peak 0.7 at the mean.
    assert_close!(run(Implication::Product, Defuzzifier::MeanOfMaximum(None)), 3.0, 1e-12);
    // A gaussian centred in the universe: bisector at its mean.
    let o = ops(Implication::Product, Aggregation::Max, Defuzzifier::Bisector(None));
    assert_close!(
        run_fixed(0.0, 10.0, &[Shape::Gaussian { mean: 5.0, sigma: 0.8 }], &[(0, 0.3)], o),
        5.0,
        1e-10
    );
    // Off centre, the tail cut at 0 (5σ) is larger than the one at 10 (7.5σ): the half
    // area moves right by ≈ (σ√(2π) Φ(-5) · 0.3 / 2) / 0.3 = 0.8·2.5066·2.8665e-7 / 2.
    let shift = 0.8 * (2.0 * std::f64::consts::PI).sqrt() * 2.866_515_718_791_939e-7 / 2.0;
    let v = run_fixed(0.0, 10.0, &[Shape::Gaussian { mean: 4.0, sigma: 0.8 }], &[(0, 0.3)], o);
    assert_close!(v, 4.0 + shift, 1e-9);
}

// ---------------------------------------------------------------------------------------
// (7) Sugeno

fn sugeno(defuzzifier: Defuzzifier) -> System {
    let rule = |term_in: usize, term_out: usize, weight: f64| Rule {
        antecedent: Antecedent::Is {
            input: 0,
            term: term_in,
        },
        consequents: vec![Consequent::new(0, term_out)],
        weight,
        origin: RuleOrigin::Single,
        span: Span::default(),
    };
    System {
        name: "sugeno".into(),
        inputs: vec![variable(
            "x",
            0.0,
            1.0,
            vec![term("lo", tri(0.0, 0.0, 1.0)), term("hi", tri(0.0, 1.0, 1.0))],
        )],
        outputs: vec![Output {
            var: variable(
                "z",
                0.0,
                20.0,
                vec![
                    term("ten", Shape::Constant { c: 10.0 }),
                    term("lin", Shape::Linear { coeffs: vec![2.0, 1.0] }),
                    term("five", Shape::Singleton { x: 5.0 }),
                ],
            ),
            default: -1.0,
            ops: Default::default(),
        }],
        ops: Operators {
            defuzzifier,
            ..Operators::default()
        },
        rules: vec![rule(0, 0, 1.0), rule(1, 1, 0.5), rule(1, 2, 1.0)],
        tables: vec![],
        blocks: vec![],
        norms: vec![],
        hedges: vec![],
        span: Span::default(),
    }
}

#[test]
fn sugeno_weighted_average_and_sum() {
    // x = 0.25: w = 0.75 (z = 10), 0.5·0.25 = 0.125 (z = 2·0.25 + 1 = 1.5), 0.25 (z = 5).
    // Σ w z = 7.5 + 0.1875 + 1.25 = 8.9375, Σ w = 1.125.
    let wa = sugeno(Defuzzifier::WeightedAverage);
    let ws = sugeno(Defuzzifier::WeightedSum);
    assert!(wa.is_sugeno());
    assert_close!(evaluate(&wa, &[0.25]).unwrap()[0], 8.9375 / 1.125, 1e-15);
    assert_close!(evaluate(&ws, &[0.25]).unwrap()[0], 8.9375, 1e-15);
    // x = 1.5 clips to 1: w = 0, 0.5 (z = 3), 1 (z = 5) ⇒ 6.5 / 1.5 and 6.5.
    assert_close!(evaluate(&wa, &[1.5]).unwrap()[0], 6.5 / 1.5, 1e-15);
    assert_close!(evaluate(&ws, &[1.5]).unwrap()[0], 6.5, 1e-15);
    // NaN ⇒ default; zero total strength ⇒ default.
    assert_eq!(evaluate(&wa, &[f64::NAN]).unwrap(), vec![-1.0]);
    let mut zero = ws.clone();
    zero.rules.iter_mut().for_each(|r| r.weight = 0.0);
    assert_eq!(evaluate(&zero, &[0.5]).unwrap(), vec![-1.0]);
    // Sugeno results are not clipped to the universe.
    let mut big = ws.clone();
    big.outputs[0].var.terms[0].shape = Shape::Constant { c: 100.0 };
    assert_close!(evaluate(&big, &[0.0]).unwrap()[0], 100.0, 1e-15);
}

#[test]
fn mismatched_defuzzifier_gives_default() {
    // Sugeno terms with a Mamdani defuzzifier, and Mamdani terms with a Sugeno one.
    let s = sugeno(Defuzzifier::Centroid(None));
    assert_eq!(evaluate(&s, &[0.25]).unwrap(), vec![-1.0]);
    let p = with_defuzzifier(&paper_system(), Defuzzifier::WeightedAverage);
    assert_eq!(evaluate(&p, &[0.3, 0.2]).unwrap(), vec![0.0, 0.0]);
    let mut mixed = sugeno(Defuzzifier::WeightedAverage);
    mixed.outputs[0].var.terms[0].shape = tri(0.0, 5.0, 10.0);
    assert_eq!(evaluate(&mixed, &[0.25]).unwrap(), vec![-1.0]);
}

// ---------------------------------------------------------------------------------------
// (9) Errors, and the other entry points

#[test]
fn arity_error() {
    let sys = paper_system();
    let err = evaluate(&sys, &[0.0]).unwrap_err();
    assert_eq!(
        err,
        EvalError::Arity {
            system: "self_tuning".into(),
            expected: 2,
            got: 1
        }
    );
    assert_eq!(err.to_string(), "system `self_tuning` takes 2 inputs, got 1");
    assert!(firing_strengths(&sys, &[0.0, 0.0, 0.0]).is_err());
    assert!(evaluate_output(&sys, 0, &[]).is_err());
    let err = evaluate_output(&sys, 2, &[0.0, 0.0]).unwrap_err();
    assert_eq!(
        err,
        EvalError::NoSuchOutput {
            system: "self_tuning".into(),
            count: 2,
            index: 2
        }
    );
    assert!(aggregated_set(&sys, 5, &[0.0, 0.0], 10).is_err());
}

#[test]
fn evaluator_reuse_and_single_outputs_agree() {
    let sys = paper_system();
    let mut ev = Evaluator::new(&sys);
    let mut rng = Rng::new(5);
    for _ in 0..200 {
        let x = [rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)];
        let a = ev.evaluate(&x).unwrap().to_vec();
        assert_eq!(a, evaluate(&sys, &x).unwrap());
        assert_eq!(a[1], evaluate_output(&sys, 1, &x).unwrap());
        assert_eq!(a[0], ev.evaluate_output(0, &x).unwrap());
    }
}

#[test]
fn aggregated_set_samples() {
    // Tipper at service 2.5: 0.5 on [0, 22.5], then medium's edge (30 - y) / 15.
    let sys = tipper();
    let set = aggregated_set(&sys, 0, &[2.5], 31).unwrap();
    assert_eq!(set.len(), 31);
    assert_eq!(set[0], (0.0, 0.5));
    assert_eq!(set[20], (20.0, 0.5));
    assert_close!(set[26].1, 4.0 / 15.0, 1e-15);
    assert_eq!(set[30], (30.0, 0.0));
    assert!(aggregated_set(&sys, 0, &[2.5], 0).unwrap().is_empty());
    assert_eq!(
        aggregated_set(&sys, 0, &[f64::NAN], 3).unwrap(),
        vec![(0.0, 0.0), (15.0, 0.0), (30.0, 0.0)]
    );
    assert_close!(evaluate(&sys, &[2.5]).unwrap()[0], 185.0 / 14.0, 1e-12);
}

// ---------------------------------------------------------------------------------------
// (7b) The MATLAB / IEC 61131-7 additions: points, probor, linspace sampling

#[test]
fn points_outputs_exact_vs_fine_midpoint_rule() {
    // Vertical edges, plateaus, constant ends beyond the universe, linsmf/linzmf ramps.
    let shapes = [
        Shape::Points {
            points: vec![(-1.0, 0.2), (1.0, 1.0), (2.0, 1.0), (2.0, 0.4), (4.0, 0.0)],
        },
        Shape::Points {
            points: vec![(3.0, 0.0), (6.0, 1.0)],
        },
        Shape::Points {
            points: vec![(5.0, 1.0), (7.0, 0.75), (7.0, 0.0), (8.0, 0.0), (9.0, 0.5), (11.0, 0.5)],
        },
        tri(2.0, 5.0, 8.0),
    ];
    let mut rng = Rng::new(99);
    for _ in 0..6 {
        let st: Vec<(usize, f64)> = (0..4).map(|t| (t, rng.uniform(0.0, 1.0))).collect();
        for imp in [Implication::Min, Implication::Product] {
            for agg in [Aggregation::Max, Aggregation::Sum, Aggregation::BoundedSum] {
                let exact = run_fixed(0.0, 10.0, &shapes, &st, ops(imp, agg, Defuzzifier::Centroid(None)));
                let fine = Defuzzifier::Centroid(Some(Sampling::midpoint(1_000_000)));
                let sampled = run_fixed(0.0, 10.0, &shapes, &st, ops(imp, agg, fine));
                // Each vertical edge costs the midpoint rule O(h) = 1e-5.
                assert_close!(exact, sampled, 1e-4);
            }
        }
    }
}

#[test]
fn probor_aggregation() {
    // Two product sets of 0.5 on μ(y) = y over [0, 1]: f = y - y²/4, area 5/12, moment 13/48,
    // centroid 13/20.
    let ramp = Shape::Points {
        points: vec![(0.0, 0.0), (1.0, 1.0)],
    };
    let o = ops(Implication::Product, Aggregation::ProbSum, Defuzzifier::Centroid(None));
    let st = [(0, 0.5), (0, 0.5)];
    assert_close!(
        run_fixed(0.0, 1.0, std::slice::from_ref(&ramp), &st, o),
        13.0 / 20.0,
        1e-14
    );
    // Folded in rule order from 0: a + b - a b.
    let sys = fixed(0.0, 1.0, &[ramp], &st, o, -999.0);
    let sets = implied_sets(&sys, 0, &[0.5]).unwrap();
    assert_eq!(sets.len(), 2, "probor does not merge sets on the same term");
    let terms = &sys.outputs[0].var.terms;
    assert_eq!(
        aggregate_at(
            terms,
            &sets,
            o.implication.named().unwrap(),
            o.aggregation.named().unwrap(),
            0.5
        ),
        0.4375
    );
    // Exact (quadrature) vs a fine midpoint rule, on piecewise-linear and smooth terms.
    let shapes = [
        tri(0.0, 2.0, 6.0),
        trap(3.0, 5.0, 6.0, 9.0),
        Shape::Points {
            points: vec![(4.0, 0.0), (7.0, 1.0), (10.0, 0.25)],
        },
        Shape::SShape { a: 6.0, b: 9.5 },
        Shape::Gaussian { mean: 5.0, sigma: 1.0 },
    ];
    let mut rng = Rng::new(5);
    for _ in 0..5 {
        let st: Vec<(usize, f64)> = (0..8).map(|_| (rng.below(5), rng.uniform(0.0, 1.0))).collect();
        for imp in [Implication::Min, Implication::Product] {
            let exact = run_fixed(
                0.0,
                10.0,
                &shapes,
                &st,
                ops(imp, Aggregation::ProbSum, Defuzzifier::Centroid(None)),
            );
            let fine = Defuzzifier::Centroid(Some(Sampling::midpoint(1_000_000)));
            let sampled = run_fixed(0.0, 10.0, &shapes, &st, ops(imp, Aggregation::ProbSum, fine));
            assert_close!(exact, sampled, 1e-9);
            let bis = run_fixed(
                0.0,
                10.0,
                &shapes,
                &st,
                ops(imp, Aggregation::ProbSum, Defuzzifier::Bisector(None)),
            );
            let fine = Defuzzifier::Bisector(Some(Sampling::midpoint(1_000_000)));
            let sampled = run_fixed(0.0, 10.0, &shapes, &st, ops(imp, Aggregation::ProbSum, fine));
            assert_close!(bis, sampled, 2e-5);
        }
    }
}

#[test]
fn linspace_sampling() {
    // μ(y) = 1 - y on [0, 1].
    let shoulder = [tri(0.0, 0.0, 1.0)];
    let run = |d| {
        run_fixed(
            0.0,
            1.0,
            &shoulder,
            &[(0, 1.0)],
            ops(Implication::Min, Aggregation::Max, d),
        )
    };
    // Samples 0, 1/2, 1: values 1, 1/2, 0; centroid (1/4) / (3/2) = 1/6.
    assert_close!(
        run(Defuzzifier::Centroid(Some(Sampling::linspace(3)))),
        1.0 / 6.0,
        1e-15
    );
    // Midpoints 1/6, 1/2, 5/6 instead: (19/36) / (3/2) = 19/54.
    assert_close!(
        run(Defuzzifier::Centroid(Some(Sampling::midpoint(3)))),
        19.0 / 54.0,
        1e-15
    );
    // MATLAB's 101 points: Σ (i/100)(1 - i/100) / Σ (1 - i/100) = 16.665 / 50.5 = 0.33.
    assert_close!(run(Defuzzifier::Centroid(Some(Sampling::linspace(101)))), 0.33, 1e-14);
    // The maximum is the first sample, exactly the bound. The bisector is the first sample
    // where the running sum reaches half: with 5 samples the values are 1, 3/4, 1/2, 1/4,
    // 0, half the total is 5/4, reached at the second sample.
    assert_eq!(run(Defuzzifier::SmallestOfMaximum(Some(Sampling::linspace(3)))), 0.0);
    assert_eq!(run(Defuzzifier::Bisector(Some(Sampling::linspace(5)))), 0.25);
    // Fewer than two samples cannot include both bounds: the default.
    assert_eq!(run(Defuzzifier::Centroid(Some(Sampling::linspace(1)))), -999.0);
    // The grid itself: exact ends, MATLAB's `lo + i (hi - lo) / (n - 1)` inside.
    let g = Sampling::linspace(101);
    assert_eq!(g.point(0.0, 0.3, 0), 0.0);
    assert_eq!(g.point(0.0, 0.3, 100), 0.3);
    assert_eq!(g.point(-1.0, 1.0, 50), 0.0);
    assert_eq!(g.point(0.0, 0.3, 7), 7.0 * 0.3 / 100.0);
    assert_eq!(Sampling::midpoint(4).point(0.0, 1.0, 0), 0.125);
    // Through the language.
    let (model, _) = crate::load(
        "l.fz",
        "system l {\n input x in [0, 1] = triangles(a, b)\n output y in [0, 1] = triangles(lo, hi)\n \
         defuzzifier = centroid(101, linspace)\n if x is a then y is lo\n}\n",
    )
    .unwrap();
    let sys = &model.systems[0];
    assert_eq!(
        sys.ops.defuzzifier,
        Defuzzifier::Centroid(Some(Sampling::linspace(101)))
    );
    assert_close!(evaluate(sys, &[0.0]).unwrap()[0], 0.33, 1e-14);
    assert_eq!(
        crate::show::defuzzifier_text(sys.ops.defuzzifier),
        "centroid(101, linspace)"
    );
}

// ---------------------------------------------------------------------------------------
// (8) Properties

/// `(term, strength)` of each rule of a [`fixed`] system.
type Strengths = Vec<(usize, f64)>;
/// Universe bounds, terms, rule strengths and operators of a random [`fixed`] system.
type RandomCase = (f64, f64, Vec<Shape>, Strengths, Implication, Aggregation);

/// A random one-output system driven by fixed strengths (see [`fixed`]), with terms whose
/// parameters snap to a coarse grid so that degenerate and coinciding breakpoints are
/// common.
fn random_case(seed: u64, smooth: bool) -> RandomCase {
    let mut r = Rng::new(seed);
    let lo = [-1.0, 0.0, 2.5, -100.0][r.below(4)];
    let hi = lo + [1.0, 2.0, 10.0, 0.5][r.below(4)];
    let snap = |r: &mut Rng| {
        let t = (r.uniform(-0.2, 1.2) * 8.0).round() / 8.0;
        lo + t * (hi - lo)
    };
    let n_terms = 1 + r.below(4);
    let mut shapes = Vec::new();
    for _ in 0..n_terms {
        let mut p: Vec<f64> = (0..4).map(|_| snap(&mut r)).collect();
        p.sort_by(f64::total_cmp);
        let kind = r.below(if smooth { 11 } else { 3 });
        let wide = |a: f64, b: f64| if a < b { (a, b) } else { (a, a + 0.125 * (hi - lo)) };
        shapes.push(match kind {
            0 => tri(p[0], p[1], p[2]),
            1 => trap(p[0], p[1], p[2], p[3]),
            2 => {
                let m = |r: &mut Rng| [0.0, 0.5, 1.0, r.uniform(0.0, 1.0)][r.below(4)];
                Shape::Points {
                    points: p.iter().map(|&x| (x, m(&mut r))).collect(),
                }
            }
            3 => Shape::Gauss2 {
                mean1: p[1],
                sigma1: (hi - lo) * r.uniform(0.02, 0.5),
                mean2: p[2],
                sigma2: (hi - lo) * r.uniform(0.02, 0.5),
            },
            4 => Shape::DiffSigmoid {
                slope1: r.uniform(1.0, 20.0) / (hi - lo),
                center1: p[0],
                slope2: r.uniform(1.0, 20.0) / (hi - lo),
                center2: p[3] + 0.125 * (hi - lo),
            },
            5 => Shape::ProdSigmoid {
                slope1: r.uniform(1.0, 20.0) / (hi - lo),
                center1: p[0],
                slope2: -r.uniform(1.0, 20.0) / (hi - lo),
                center2: p[3],
            },
            6 => {
                let (a, b) = wide(p[0], p[2]);
                if r.below(2) == 0 {
                    Shape::SShape { a, b }
                } else {
                    Shape::ZShape { a, b }
                }
            }
            7 => {
                let (a, b) = wide(p[0], p[1]);
                let (c, d) = wide(p[2].max(b), p[3]);
                Shape::PiShape { a, b, c, d }
            }
            8 => Shape::Gaussian {
                mean: p[1],
                sigma: (hi - lo) * r.uniform(0.02, 0.5),
            },
            9 => Shape::Bell {
                a: (hi - lo) * r.uniform(0.05, 0.5),
                b: r.uniform(0.5, 4.0),
                c: p[2],
            },
            _ => Shape::Sigmoid {
                slope: r.uniform(-20.0, 20.0) / (hi - lo),
                center: p[1],
            },
        });
    }
    let n_rules = 1 + r.below(5);
    let strengths = (0..n_rules)
        .map(|_| (r.below(n_terms), [1.0, 0.5, 0.25, r.uniform(0.0, 1.0)][r.below(4)]))
        .collect();
    let imp = [Implication::Min, Implication::Product][r.below(2)];
    let agg = [
        Aggregation::Max,
        Aggregation::Sum,
        Aggregation::BoundedSum,
        Aggregation::ProbSum,
    ][r.below(4)];
    (lo, hi, shapes, strengths, imp, agg)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn paper_centroid_in_universe(
        e in prop_oneof![-1.5f64..1.5, prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO],
        de in prop_oneof![-1.5f64..1.5, prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO],
        which in 0usize..4,
    ) {
        let o = [
            Operators::default(),
            Operators { and: AndOp::Product, or: OrOp::ProbSum, implication: Implication::Product, aggregation: Aggregation::Sum, defuzzifier: Defuzzifier::Centroid(None), activation: Activation::General },
            Operators { implication: Implication::Product, aggregation: Aggregation::BoundedSum, ..Operators::default() },
            Operators { aggregation: Aggregation::Sum, ..Operators::default() },
        ][which];
        let sys = paper_system_with(o);
        let out = evaluate(&sys, &[e, de]).unwrap();
        prop_assert!((-1.0..=1.0).contains(&out[0]), "u = {}", out[0]);
        prop_assert!((0.0..=1.0).contains(&out[1]), "alpha = {}", out[1]);
    }

    #[test]
    fn random_pwl_systems_exact_vs_sampled(seed in any::<u64>()) {
        let (lo, hi, shapes, st, imp, agg) = random_case(seed, false);
        check_random(lo, hi, &shapes, &st, imp, agg, 100_000)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn random_smooth_systems_exact_vs_sampled(seed in any::<u64>()) {
        let (lo, hi, shapes, st, imp, agg) = random_case(seed, true);
        check_random(lo, hi, &shapes, &st, imp, agg, 100_000)?;
    }
}

fn check_random(
    lo: f64,
    hi: f64,
    shapes: &[Shape],
    st: &[(usize, f64)],
    imp: Implication,
    agg: Aggregation,
    n: u32,
) -> Result<(), TestCaseError> {
    let w = hi - lo;
    for d in all_defuzzifiers() {
        let v = run_fixed(lo, hi, shapes, st, ops(imp, agg, d));
        prop_assert!(v == -999.0 || (lo..=hi).contains(&v), "{d:?}: {v}");
    }
    let exact_c = run_fixed(lo, hi, shapes, st, ops(imp, agg, Defuzzifier::Centroid(None)));
    let sampled_c = run_fixed(
        lo,
        hi,
        shapes,
        st,
        ops(imp, agg, Defuzzifier::Centroid(Some(Sampling::midpoint(n)))),
    );
    // Jumps (vertical edges) inside the universe cost the midpoint rule O(h) each.
    if exact_c != -999.0 && sampled_c != -999.0 {
        prop_assert!(
            close(exact_c, sampled_c, 1e-3 * w),
            "centroid {exact_c} vs {sampled_c} ({shapes:?} {st:?} {imp:?} {agg:?})"
        );
    }
    let exact_b = run_fixed(lo, hi, shapes, st, ops(imp, agg, Defuzzifier::Bisector(None)));
    let sampled_b = run_fixed(
        lo,
        hi,
        shapes,
        st,
        ops(imp, agg, Defuzzifier::Bisector(Some(Sampling::midpoint(n)))),
    );
    if exact_b != -999.0 && sampled_b != -999.0 && !close(exact_b, sampled_b, 1e-3 * w) {
        // Allowed only across a gap: when half the area is reached exactly at the start of
        // a region where μ is 0, the exact bisector is that start while the samples'
        // running sum (a little short of half there) only reaches half after the gap.
        let sys = fixed(lo, hi, shapes, st, ops(imp, agg, Defuzzifier::Bisector(None)), -999.0);
        let sets = implied_sets(&sys, 0, &[0.5]).unwrap();
        let terms = &sys.outputs[0].var.terms;
        let (a, b) = (exact_b.min(sampled_b), exact_b.max(sampled_b));
        let gap = (1..1000).all(|i| {
            let y = a + (b - a) * i as f64 / 1000.0;
            y > b - 2e-3 * w || aggregate_at(terms, &sets, imp.named().unwrap(), agg.named().unwrap(), y) == 0.0
        });
        prop_assert!(
            gap,
            "bisector {exact_b} vs {sampled_b} ({shapes:?} {st:?} {imp:?} {agg:?})"
        );
    }
    Ok(())
}

/// Random systems of smooth, continuous terms only (gaussian, bell, sigmoid), with steep
/// bells (`b` up to 16) and nearby clip levels, so that implied sets cross away from any
/// special point (the kinks the crossing search adds): the exact centroid must agree with
/// a 2,000,000-sample midpoint rule to 1e-8 (the midpoint rule's own error on these
/// continuous, piecewise-smooth sets is far below that).
#[test]
fn random_smooth_crossings_exact_centroid_vs_fine_sampling() {
    let (lo, hi) = (-5.0, 5.0);
    for seed in 0..16u64 {
        let mut r = Rng::new(seed ^ 0x5eed);
        let n_terms = 2 + r.below(4);
        let shapes: Vec<Shape> = (0..n_terms)
            .map(|_| {
                let c = lo + (hi - lo) * (r.below(13) as f64 / 12.0);
                match r.below(4) {
                    0 => Shape::Gaussian {
                        mean: c,
                        sigma: r.uniform(0.2, 2.0),
                    },
                    1 => Shape::Sigmoid {
                        slope: r.uniform(-8.0, 8.0),
                        center: c,
                    },
                    _ => Shape::Bell {
                        a: r.uniform(0.8, 3.0),
                        b: [2.0, 4.0, 8.0, 16.0, r.uniform(1.0, 10.0)][r.below(5)],
                        c,
                    },
                }
            })
            .collect();
        // Strengths close to one another (like 0.1468 and 0.1527) or spread out.
        let base = r.uniform(0.05, 0.9);
        let st: Strengths = (0..n_terms)
            .map(|t| {
                let w = if r.below(2) == 0 {
                    base + r.uniform(-0.01, 0.01)
                } else {
                    r.uniform(0.05, 1.0)
                };
                (t, w)
            })
            .collect();
        for imp in [Implication::Min, Implication::Product] {
            // Sum and ProbSum have no crossing kinks (and are covered above).
            for agg in [Aggregation::Max, Aggregation::BoundedSum] {
                let exact = run_fixed(lo, hi, &shapes, &st, ops(imp, agg, Defuzzifier::Centroid(None)));
                let d = Defuzzifier::Centroid(Some(Sampling::midpoint(2_000_000)));
                let sampled = run_fixed(lo, hi, &shapes, &st, ops(imp, agg, d));
                assert!(
                    close(exact, sampled, 1e-8),
                    "seed {seed} {imp:?} {agg:?}: exact {exact} sampled {sampled} (diff {:e}) {shapes:?} {st:?}",
                    (exact - sampled).abs()
                );
            }
        }
    }
}

/// `ungated` gives the implied sets of the same system with `activation = general`, exactly,
/// where the activation method changes them (proportional: divided by their sum; highest:
/// one rule left out).
#[test]
fn ungated_evaluates_as_activation_general() {
    for activation in ["proportional", "highest(1)"] {
        let src = format!(
            "system g {{\n input a in [0, 1] = triangles(lo, mid, hi)\n input b in [0, 1] = triangles(lo, hi)\n \
             output y in [0, 10] {{\n s = singleton(1)\n m = constant(5)\n l = linear(4, 2, 3)\n }}\n \
             activation = {activation}\n defuzzifier = weighted_sum\n if a is lo or b is hi then y is s\n \
             if a is mid and b is lo then y is m\n if a is hi and b is hi then y is l\n}}\n"
        );
        let (model, _) = crate::load("g.fz", &src).unwrap();
        let sys = &model.systems[0];
        assert_ne!(sys.ops.activation, Activation::General);
        let mut general = sys.clone();
        general.ops.activation = Activation::General;
        let mut changed = false;
        for x in [[0.1, 0.2], [0.4, 0.3], [0.7, 0.6], [0.9, 0.9], [0.5, 0.5]] {
            let want = implied_sets(&general, 0, &x).unwrap();
            let got = Evaluator::new(sys).ungated().implied_sets(0, &x).unwrap().to_vec();
            assert_eq!(got, want, "{activation} at {x:?}");
            changed |= implied_sets(sys, 0, &x).unwrap() != want;
        }
        assert!(changed, "{activation}: the method changes no point's sets");
    }
}
