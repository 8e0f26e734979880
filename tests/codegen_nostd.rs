//! The generated code needs only `core` and the kernel: every fixture's expansion is
//! compiled by `rustc` as a `#![no_std]` library (with warnings denied, so the generated
//! code is also warning-free) against the `fuzzy` facade this test crate is built with. The
//! macro path itself is built as `no_std` by `examples/outside-crate`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The directory of this test's dependencies (`target/<profile>/deps`) and the newest
/// `libfuzzy-*.rlib` in it (the facade crate, built as a dependency of this test).
fn facade() -> (PathBuf, PathBuf) {
    let exe = std::env::current_exe().expect("test binary path");
    let deps = exe.parent().expect("deps directory").to_path_buf();
    let newest = std::fs::read_dir(&deps)
        .expect("deps directory lists")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.starts_with("libfuzzy-") && name.ends_with(".rlib")
        })
        .max_by_key(|p| p.metadata().and_then(|m| m.modified()).ok())
        .expect("libfuzzy-*.rlib next to the test binary");
    (deps, newest)
}

fn dependency_arg(deps: &Path) -> String {
    format!("dependency={}", deps.display())
}

fn build_no_std(name: &str, path: &str, src: &str, uses: &str) {
    let (model, _) = fuzzy_dsl::load(path, src).unwrap_or_else(|d| panic!("{}", d.render()));
    let code = fuzzy_dsl::codegen::generate(&model).to_string();
    let text = format!("#![no_std]\n#![deny(warnings)]\n{code}\npub fn use_it() -> f64 {{ {uses} }}\n");
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("codegen_nostd");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.rs"));
    std::fs::write(&file, text).unwrap();
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let (deps, rlib) = facade();
    let out = Command::new(rustc)
        .args([
            "--edition",
            "2021",
            "--crate-type",
            "lib",
            "--emit",
            "metadata",
            "--crate-name",
            name,
        ])
        .arg("-L")
        .arg(dependency_arg(&deps))
        .arg("--extern")
        .arg(format!("fuzzy={}", rlib.display()))
        .arg("-o")
        .arg(dir.join(format!("lib{name}.rmeta")))
        .arg(&file)
        .output()
        .expect("rustc runs");
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn generated_code_is_no_std() {
    build_no_std(
        "self_tuning",
        "rules/self_tuning.fz",
        include_str!("../rules/self_tuning.fz"),
        "let o = self_tuning::infer(0.1, 0.2); o.u + o.alpha",
    );
    build_no_std(
        "grid_variants",
        "tests/fixtures/grid_variants.fz",
        include_str!("fixtures/grid_variants.fz"),
        "grid_product::infer(1.0, 0.5).y + grid_sum::infer(1.0, 0.5).z + grid_general_out::infer(1.0, 0.5).y + grid_sugeno::infer(1.0, 0.5).y",
    );
    build_no_std(
        "general",
        "tests/fixtures/general.fz",
        include_str!("fixtures/general.fz"),
        "tipper::infer(1.0, 2.0).tip + logic::infer(0.5, 0.0).y + sampled::infer(0.1, 0.2).y + smooth_out::infer(0.3).y + smooth_som::infer(0.3).y + sugeno::infer(1.0, 0.5).y",
    );
    build_no_std(
        "shapes",
        "tests/fixtures/shapes.fz",
        include_str!("fixtures/shapes.fz"),
        "shapes_pwl::infer(1.0, 2.0).y + shapes_pwl::infer(1.0, 2.0).w + shapes_bisector::infer(3.0).y + shapes_probor::infer(3.0).y + shapes_smooth::infer(3.0).y + shapes_linspace::infer(3.0).y + shapes_linspace_mom::infer(3.0).y",
    );
    build_no_std(
        "grid3",
        "tests/fixtures/grid3.fz",
        include_str!("fixtures/grid3.fz"),
        "grid3::infer(0.1, 0.2, 0.3).y",
    );
    build_no_std(
        "grid4",
        "tests/fixtures/grid4.fz",
        include_str!("fixtures/grid4.fz"),
        "grid4::infer(0.1, 0.2, 0.3, 0.4).y",
    );
}
