//! Replaying a fuzzing corpus on stable (shared by the replay tests of `integration-tests`
//! and `hybrid-sim`, which include this file by path).

use std::path::{Path, PathBuf};

/// Every file of `fuzz/corpus/<target>/` below the workspace root `root`, sorted, with its
/// bytes; at least five (a seed corpus).
pub fn corpus(root: &Path, target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = root.join("fuzz/corpus").join(target);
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

/// Runs `run` (the target's pipeline) on every file of the corpus of `target`; a panic
/// fails the test, naming the file.
pub fn replay(root: &Path, target: &str, run: impl Fn(&[u8])) {
    for (path, bytes) in corpus(root, target) {
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(&bytes)));
        assert!(outcome.is_ok(), "{target}: {} fails its pipeline", path.display());
    }
}
