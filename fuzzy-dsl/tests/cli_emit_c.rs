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

/// Expression norms and hedges: `f64` and `f32` are written (the files of `emit_system`,
/// each formula a `static` C function; `tests/emit_c.rs` compiles them and compares them
/// with the interpreter), fixed point refuses the system naming the formula, writing nothing.
#[test]
fn cli_emits_expression_norms_in_floating_point_only() {
    let dir = out_dir("emit_c_expression");
    std::fs::create_dir_all(&dir).unwrap();
    let src = "system shaped {\n    input a in [0, 1] = triangles(lo, hi)\n    input b in [0, 1] = triangles(lo, hi)\n    output y in [0, 1] = triangles(l, h)\n    hedge barely = function(\"x ^ 1.3\")\n    and         = function(\"a * b\")\n    aggregation = function(\"a + b - a * b\")\n    if a is barely lo and b is hi then y is l\n    if a is hi or b is lo then y is h\n}\n";
    let path = dir.join("shaped.fz");
    std::fs::write(&path, src).unwrap();
    let out_f = dir.join("float");
    let out = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["emit", "c"])
        .arg(&path)
        .arg("--out")
        .arg(&out_f)
        .args(["--number", "f64", "--number", "f32"])
        .output()
        .expect("fz runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (model, _) = fuzzy_dsl::load("shaped.fz", src).unwrap();
    for number in [Number::F64, Number::F32] {
        let f = emit_system(&model.systems[0], number).unwrap();
        assert!(f.source.contains("static fz_real fz_norm_0(fz_real a, fz_real b)"));
        assert!(f.source.contains("static fz_real fz_hedge_0(fz_real x)"));
        for (name, text) in [(&f.header_name, &f.header), (&f.source_name, &f.source)] {
            assert_eq!(&std::fs::read_to_string(out_f.join(name)).unwrap(), text, "{name}");
        }
    }
    let out_q = dir.join("fixed");
    let out = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["emit", "c", "--number", "q15"])
        .arg(&path)
        .arg("--out")
        .arg(&out_q)
        .output()
        .expect("fz runs");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    // The report wraps long lines (`│` continues them).
    let flat = err
        .split_whitespace()
        .filter(|w| *w != "│")
        .collect::<Vec<_>>()
        .join(" ");
    assert!(
        flat.contains("system `shaped` cannot be emitted as q15: the expression norm `function(\"a * b\")` (fixed point cannot write a formula; `--number f64` or `f32` can)"),
        "{err}"
    );
    assert!(!out_q.exists(), "nothing is written when a system is refused");
}
