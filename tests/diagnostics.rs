//! Snapshot of the diagnostics for every deliberately broken file in `tests/broken/`.
//!
//! Files named `warning_*` must check with warnings only; every other file must fail with
//! at least one error. Each diagnostic must point inside the file.

use integration_tests::relative;

#[test]
fn broken_files() {
    insta::glob!("broken/*.fz", |path| {
        let src = std::fs::read(path).expect("readable fixture");
        let name = relative(path);
        let diags = match fuzzy_dsl::load_bytes(&name, &src) {
            Ok((_, warnings)) => warnings,
            Err(errors) => errors,
        };
        let file_name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        assert!(!diags.items.is_empty(), "{name}: expected a diagnostic");
        if file_name.starts_with("warning_") {
            assert!(!diags.has_errors(), "{name}: expected warnings only:\n{diags}");
        } else {
            assert!(diags.has_errors(), "{name}: expected an error:\n{diags}");
        }
        for d in &diags.items {
            assert!(
                d.span.start <= d.span.end && d.span.end <= src.len(),
                "{name}: span out of the file"
            );
            assert!(
                d.hint.is_some(),
                "{name}: every diagnostic carries a hint: {}",
                d.message
            );
        }
        insta::assert_snapshot!(diags.render());
    });
}

/// The same for fuzzylite's FLL (`tests/broken/fll/`): the importer's own errors and the
/// checker's, located in the `.fll` text.
#[test]
fn broken_fll_files() {
    insta::glob!("broken/fll/*.fll", |path| {
        insta::assert_snapshot!(imported_diagnostics(path));
    });
}

/// The same for FCL (`tests/broken/fcl/`): the importer's own errors, located in the `.fcl`
/// text.
#[test]
fn broken_fcl_files() {
    insta::glob!("broken/fcl/*.fcl", |path| {
        insta::assert_snapshot!(imported_diagnostics(path));
    });
}

/// The same for `.fis` files (`tests/broken/fis/`).
#[test]
fn broken_fis_files() {
    insta::glob!("broken/fis/*.fis", |path| {
        insta::assert_snapshot!(imported_diagnostics(path));
    });
}

/// The rendered diagnostics of importing the file at `path` (by its extension), checked:
/// errors unless its name starts with `warning_`, spans inside the file, a hint on each.
fn imported_diagnostics(path: &std::path::Path) -> String {
    let src = std::fs::read(path).expect("readable fixture");
    let name = relative(path);
    let diags = match fuzzy_dsl::interop::load_path(&name, &src, Default::default()) {
        Ok((_, warnings)) => warnings,
        Err(errors) => errors,
    };
    let file_name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
    assert!(!diags.items.is_empty(), "{name}: expected a diagnostic");
    assert_eq!(
        diags.has_errors(),
        !file_name.starts_with("warning_"),
        "{name}:\n{diags}"
    );
    for d in &diags.items {
        assert!(
            d.span.start <= d.span.end && d.span.end <= src.len(),
            "{name}: span out of the file"
        );
        assert!(
            d.hint.is_some(),
            "{name}: every diagnostic carries a hint: {}",
            d.message
        );
    }
    diags.render()
}

#[test]
fn non_utf8_is_located() {
    let bytes = b"system s {\n  input e in [0, 1] = triangles(a\xff, b)\n}\n";
    let err = fuzzy_dsl::load_bytes("bin.fz", bytes).expect_err("not UTF-8");
    let text = err.render();
    assert!(text.contains("bin.fz:2:34"), "{text}");
    assert!(text.contains("not valid UTF-8"), "{text}");
}

#[test]
fn all_errors_are_collected() {
    let src =
        std::fs::read_to_string(integration_tests::workspace_root().join("tests/broken/many_errors_collected.fz"))
            .expect("fixture");
    let err = fuzzy_dsl::load("many.fz", &src).expect_err("broken");
    assert!(err.error_count() >= 6, "{err}");
}
