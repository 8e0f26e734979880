//! Replays every file of the fuzzing corpus (`fuzz/corpus/<target>/`) through the same
//! pipeline as its cargo-fuzz target, on stable, so CI checks the corpus and every
//! reproducer in it without nightly. See fuzz/README.md. The `scenario` corpus is
//! replayed by hybrid-sim's own test (`hybrid-sim/tests/fuzz_corpus.rs`), so that this
//! crate does not depend on hybrid-sim.

#[path = "../fuzz/src/lib.rs"]
mod pipeline;
#[path = "../fuzz/src/replay.rs"]
mod replay;

use fuzzy_dsl::interop::Format;

fn replay(target: &str, run: impl Fn(&[u8])) {
    replay::replay(&integration_tests::workspace_root(), target, run);
}

#[test]
fn load_fz_corpus() {
    replay("load_fz", |b| pipeline::load_pipeline(Format::Fz, b));
}

#[test]
fn load_fis_corpus() {
    replay("load_fis", |b| pipeline::load_pipeline(Format::Fis, b));
}

#[test]
fn load_fcl_corpus() {
    replay("load_fcl", |b| pipeline::load_pipeline(Format::Fcl, b));
}

#[test]
fn eval_csv_corpus() {
    replay("eval_csv", pipeline::csv_pipeline);
}
