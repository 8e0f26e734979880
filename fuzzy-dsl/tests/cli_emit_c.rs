//! `fz emit c` through the CLI: it writes exactly the files of `fuzzy_dsl::emit_c::emit_system`
//! (whose C is compiled and compared with the interpreter in the integration tests,
//! `tests/emit_c.rs`), one header and source per system and number type, and refuses a
//! system it cannot emit without writing anything.

use fuzzy_dsl::emit_c::{emit_system, Number};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// A fresh directory under cargo's scratch directory for this test binary.
fn out_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn cli_writes_the_emitter_files() {
    let dir = out_dir("cli_emit_c");
    let path = root().join("rules/self_tuning.fz");
    let out = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["emit", "c"])
        .arg(&path)
        .arg("--out")
        .arg(&dir)
        .args(["--number", "f64", "--number", "f32", "--number", "q15"])
        .output()
        .expect("fz runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let src = std::fs::read_to_string(&path).unwrap();
    let (model, _) = fuzzy_dsl::load("rules/self_tuning.fz", &src).unwrap();
    let sys = model.system("self_tuning").unwrap();
    let mut expected = Vec::new();
    for number in [Number::F64, Number::F32, Number::Q15] {
        let f = emit_system(sys, number).unwrap();
        expected.push((f.header_name, f.header));
        expected.push((f.source_name, f.source));
    }
    let mut written: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    written.sort();
    let mut names: Vec<String> = expected.iter().map(|(n, _)| n.clone()).collect();
    names.sort();
    assert_eq!(
        written, names,
        "one header and one source per number type, nothing else"
    );
    for (name, text) in &expected {
        assert_eq!(&std::fs::read_to_string(dir.join(name)).unwrap(), text, "{name}");
    }
}

/// A system the C emitter does not cover (`functions.fz`'s `functions` in fixed point: it
/// has function terms) is refused with a message naming the system and the construct, and
/// nothing is written.
#[test]
fn cli_refuses_an_unsupported_system_cleanly() {
    let dir = out_dir("emit_c_refused").join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["emit", "c", "--number", "q15"])
        .arg(root().join("tests/fixtures/functions.fz"))
        .arg("--out")
        .arg(&dir)
        .output()
        .expect("fz runs");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("system `functions`: the function term `sinc` of `wave` is an expression"),
        "{err}"
    );
    assert!(!dir.exists(), "nothing is written when a system is refused");
}
