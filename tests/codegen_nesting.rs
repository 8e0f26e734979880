//! `fuzzy!` on conditions nested at the limit (`fuzzy_dsl::limits::MAX_NESTING`): the
//! generated code compiles (this file is the proof) and agrees with the interpreter.

fuzzy_macros::fuzzy!("fixtures/nesting_at_limit.fz");

#[test]
fn nesting_at_the_limit_compiles_and_agrees() {
    let src = include_str!("fixtures/nesting_at_limit.fz");
    let (model, _) = fuzzy_dsl::load("nesting_at_limit.fz", src).expect("checks");
    let sys = &model.systems[0];
    for k in 0..=20 {
        let e = -1.0 + k as f64 / 10.0;
        let want = fuzzy_dsl::interpret::evaluate(sys, &[e]).expect("one input")[0];
        let got = nesting::infer_u(e);
        assert!((got - want).abs() < 1e-12, "e = {e}: {got} vs {want}");
    }
    assert!(nesting::infer_u(-1.0) < -0.5, "the 64-level rule fires");
}
