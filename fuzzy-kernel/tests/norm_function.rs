//! A norm written as a formula (`NormFunction`, fuzzylite's) goes through the same generic
//! paths as the named norms: the same closure as a named norm gives the same bits on the
//! sampled and the smooth defuzzifiers, and a formula is never taken for piecewise linear.

use fuzzy_kernel::defuzzify::{sampled, smooth, SmoothScratch};
use fuzzy_kernel::{
    accumulate, aggregate_at, Grid, ImpliedSet, Kind, Method, Mf, NormFunction, Piece, SNorm, SNormOp, Sizes, TNorm,
    TNormOp,
};

const TERMS: [Mf<'static, f64>; 3] = [
    Mf::Tri(0.0, 0.0, 0.5),
    Mf::Gauss(0.5, 0.15),
    Mf::Trap(0.4, 0.7, 1.0, 1.0),
];

#[test]
fn a_formula_norm_computes_as_the_named_norm_it_restates() {
    let prod = NormFunction(|a: f64, b: f64| a * b);
    let probor = NormFunction(|a: f64, b: f64| a + b - a * b);
    assert_eq!(TNormOp::<f64>::named_t(prod), None);
    assert_eq!(SNormOp::<f64>::named_s(probor), None);
    let sets = [
        ImpliedSet::new(0, 0.3),
        ImpliedSet::new(1, 0.8),
        ImpliedSet::new(2, 0.55),
    ];
    for i in 0..=100 {
        let y = f64::from(i) / 100.0;
        let named = aggregate_at(&TERMS, &sets, TNorm::Product, SNorm::ProbSum, y);
        let formula = aggregate_at(&TERMS, &sets, prod, probor, y);
        assert_eq!(named.to_bits(), formula.to_bits(), "at {y}");
    }
    assert_eq!(
        accumulate(probor, 0.25, 0.5).to_bits(),
        accumulate(SNorm::ProbSum, 0.25_f64, 0.5).to_bits()
    );
    for kind in [Kind::Centroid, Kind::Bisector, Kind::Mean] {
        let f = |y: f64| aggregate_at(&TERMS, &sets, prod, probor, y);
        let g = |y: f64| aggregate_at(&TERMS, &sets, TNorm::Product, SNorm::ProbSum, y);
        let a = sampled(&f, 0.0, 1.0, 200, Grid::Midpoint, kind).unwrap();
        let b = sampled(&g, 0.0, 1.0, 200, Grid::Midpoint, kind).unwrap();
        assert_eq!(a.to_bits(), b.to_bits());
        let s = Sizes::of(TERMS[1].special_point_capacity(), sets.len(), true, Method::Exact);
        let (mut p1, mut q1) = (vec![0.0; s.points], vec![Piece::ZERO; s.pieces]);
        let (mut p2, mut q2) = (vec![0.0; s.points], vec![Piece::ZERO; s.pieces]);
        let mut s1 = SmoothScratch {
            points: &mut p1,
            pieces: &mut q1,
        };
        let mut s2 = SmoothScratch {
            points: &mut p2,
            pieces: &mut q2,
        };
        let a = smooth(&TERMS, &sets, prod, probor, 0.0, 1.0, kind, &mut s1).unwrap();
        let b = smooth(&TERMS, &sets, TNorm::Product, SNorm::ProbSum, 0.0, 1.0, kind, &mut s2).unwrap();
        assert_eq!(a.to_bits(), b.to_bits(), "{kind:?}");
    }
}
