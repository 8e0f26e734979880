//! `fuzzy!` checks a file's properties at build time (issue 13): this file compiles only
//! because every property of `tests/properties/pass.fz` (and of `rules/self_tuning.fz`, the
//! paper's readings) holds; each failing fixture `fuzzy/tests/ui/property_*.fz` is a trybuild case
//! in `fuzzy/tests/ui.rs` (a located compile error at the property's line).

fuzzy_macros::fuzzy!("properties/pass.fz");
fuzzy_macros::fuzzy!("../rules/self_tuning.fz");

#[test]
fn checked_files_compile_and_agree_with_their_examples() {
    assert!((s::infer_y(1.0) + 0.6667).abs() < 1e-4);
    assert!(self_tuning::infer_alpha(0.0, 0.0).is_finite());
}
