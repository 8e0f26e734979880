//! trybuild UI tests of the `fuzzy!` macro's errors: each broken `.fz` file fails the build
//! with one `compile_error!` at the path literal carrying `path:line:col`, the caret
//! snippet and the hint (the same text as `fz check`), and no cascade of errors at the
//! use sites (the macro emits a skeleton of the module).
//!
//! trybuild compiles the cases in its own crate under the target directory, and `fuzzy!`
//! resolves paths against the invoking crate's `CARGO_MANIFEST_DIR`, so the `.fz` files
//! are copied there first (under `ui/`, the path the cases use). That crate depends on
//! everything this package does, dev-dependencies included, which is why the cases are
//! here, in the facade, and not in `integration-tests`.

use std::path::PathBuf;

/// The target directory, as `cargo metadata` (and so trybuild) sees it.
fn target_dir() -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    let json = String::from_utf8(out.stdout).unwrap();
    let key = "\"target_directory\":\"";
    let start = json.find(key).expect("target_directory in metadata") + key.len();
    let end = start + json[start..].find('"').unwrap();
    PathBuf::from(json[start..end].replace("\\\\", "\\"))
}

#[test]
fn ui() {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let project = target_dir()
        .join("tests")
        .join("trybuild")
        .join(env!("CARGO_PKG_NAME"))
        .join("ui");
    std::fs::create_dir_all(&project).unwrap();
    for entry in std::fs::read_dir(here.join("tests/ui")).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "fz") {
            std::fs::copy(&p, project.join(p.file_name().unwrap())).unwrap();
        }
    }
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
