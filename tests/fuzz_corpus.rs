//! Replays every file of the fuzzing corpus (`fuzz/corpus/<target>/`) through the same
//! pipeline as its cargo-fuzz target, on stable, so CI checks the corpus and every
//! reproducer in it without nightly. See fuzz/README.md.

#[path = "../fuzz/src/lib.rs"]
mod pipeline;
#[path = "../fuzz/src/scenario.rs"]
mod scenario;

use fuzzy_dsl::interop::Format;
use std::path::PathBuf;

fn corpus(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = integration_tests::workspace_root().join("fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(files.len() >= 5, "{}: a seed corpus", dir.display());
    files
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).expect("readable corpus file");
            (p, bytes)
        })
        .collect()
}

fn replay(target: &str, run: impl Fn(&[u8])) {
    for (path, bytes) in corpus(target) {
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(&bytes)));
        assert!(outcome.is_ok(), "{target}: {} fails its pipeline", path.display());
    }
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

#[test]
fn scenario_corpus() {
    replay("scenario", scenario::scenario_pipeline);
}
