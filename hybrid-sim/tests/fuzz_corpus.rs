//! Replays the `scenario` fuzzing corpus (`fuzz/corpus/scenario/`) through the pipeline
//! of its cargo-fuzz target, on stable (the other corpora: `tests/fuzz_corpus.rs` of the
//! workspace). See fuzz/README.md.

#[path = "../../fuzz/src/replay.rs"]
mod replay;
#[path = "../../fuzz/src/scenario.rs"]
mod scenario;

#[test]
fn scenario_corpus() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    replay::replay(&root, "scenario", scenario::scenario_pipeline);
}
