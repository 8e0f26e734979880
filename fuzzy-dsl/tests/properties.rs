//! `fz test` on the property fixtures (issue 13): every kind passes in
//! `tests/properties/pass.fz` and `rules/self_tuning.fz`; each failing fixture
//! `fuzzy/tests/ui/property_*.fz` exits 1 with an error at the property's line. How each kind is
//! checked (exact, by structure, by dense search) is pinned here too.

use fuzzy_dsl::diagnostic::SourceFile;
use fuzzy_dsl::properties::{collect, verify, Method, TEST_BUDGET};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .to_path_buf()
}

fn fz_test(file: &str) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["test", file])
        .current_dir(root())
        .output()
        .expect("fz runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn passing_fixture_passes_with_stated_methods() {
    let (ok, stdout, stderr) = fz_test("tests/properties/pass.fz");
    assert!(ok, "{stdout}{stderr}");
    for line in [
        "y(x = 1) ≈ -0.6667 ± 0.0001  (exact evaluation)",
        "y(x = 0.5) ~= -0.119 +- 0.001  (exact evaluation)",
        "y is odd  (proved by structure)",
        "y in [-1, 1]  (proved by structure)",
        "y is decreasing in x  (dense search, ",
        "y in [-1, 0] where x in [0, 1]  (dense search, ",
        "slow y is decreasing in x where x in [-0.5, 0.5]  (dense search, ",
    ] {
        assert!(stdout.contains(line), "missing `{line}` in:\n{stdout}");
    }
    assert!(stdout.contains("8 properties, 8 passed, 0 failed"), "{stdout}");
}

#[test]
fn paper_readings_hold() {
    let (ok, stdout, stderr) = fz_test("rules/self_tuning.fz");
    assert!(ok, "{stdout}{stderr}");
    // The readings that the file states are checked the documented way (an edit of the
    // file may drop one; the README's review loop does).
    for (text, method) in [
        ("u is odd  ", "(proved by structure)"),
        ("alpha is even  ", "(proved by structure)"),
        ("u in [-1, 0] where e in [0, 1], de in [0, 1]  ", "(dense search, "),
        ("slow u is decreasing in e ± 0.1  ", "(dense search, "),
    ] {
        if let Some(line) = stdout.lines().find(|l| l.contains(text)) {
            assert!(line.contains(method), "{line}");
        }
    }
    assert!(stdout.contains(" 0 failed"), "{stdout}");
}

/// What the two assertions below pin, for their failure messages.
const PAPER_NOTE: &str = "this file is the paper's Tables 1 and 2 as printed, and this figure is the README's reading of the printed Table 1, so an edited table fails here by design (README: Editing rules and reviewing the change)";

/// Table 1 as printed is not monotone to 1e-9: the tolerance written in the file is
/// needed. (This pins a reading of the paper's printed table, so an edit of the table may
/// fail it by design, like the reference-grid tests.)
#[test]
fn table_1_is_not_strictly_monotone() {
    let src = std::fs::read_to_string(root().join("rules/self_tuning.fz")).unwrap();
    let src = src.replacen(
        "    properties {\n",
        "    properties {\n        slow u is decreasing in e ± 0.1\n",
        1,
    );
    let strict = src.replacen("slow u is decreasing in e ± 0.1", "u is decreasing in e", 1);
    let (model, _) = fuzzy_dsl::load("st.fz", &strict).unwrap();
    let file = SourceFile::new("st.fz", &strict);
    let p = collect(&file, &model)
        .into_iter()
        .find(|p| p.text == "u is decreasing in e")
        .expect("the strict property");
    let out = verify(&model.systems[0], &p, TEST_BUDGET);
    assert!(
        !out.passed && out.detail.starts_with("u rises by "),
        "rules/self_tuning.fz: `u is decreasing in e` gave {out:?}, expected it to fail with a rise; {PAPER_NOTE}"
    );
    // The README's figure: with `± 0.07` a rise of 0.0703 is found.
    let loose = src.replacen("slow u is decreasing in e ± 0.1", "u is decreasing in e ± 0.07", 1);
    let (model, _) = fuzzy_dsl::load("st.fz", &loose).unwrap();
    let file = SourceFile::new("st.fz", &loose);
    let p = collect(&file, &model)
        .into_iter()
        .find(|p| p.text == "u is decreasing in e ± 0.07")
        .expect("the loose property");
    let out = verify(&model.systems[0], &p, TEST_BUDGET);
    assert!(
        !out.passed && out.detail.starts_with("u rises by 0.0703"),
        "rules/self_tuning.fz: `u is decreasing in e ± 0.07` gave `{}`, expected a rise of 0.0703; {PAPER_NOTE}",
        out.detail
    );
}

#[test]
fn failing_fixtures_are_located_at_the_property() {
    for (kind, method) in [
        ("example", "exact evaluation"),
        ("symmetry", "dense search"),
        ("monotone", "dense search"),
        ("bounds", "dense search"),
    ] {
        let file = format!("fuzzy/tests/ui/property_{kind}.fz");
        let (ok, stdout, stderr) = fz_test(&file);
        assert!(!ok, "{file} should fail:\n{stdout}");
        assert!(stdout.contains(&format!("FAIL {file}:12  ")), "{file}:\n{stdout}");
        assert!(stdout.contains("1 passed, 1 failed"), "{file}:\n{stdout}");
        assert!(stderr.contains(&format!("{file}:12:9")), "{file}:\n{stderr}");
        assert!(stderr.contains("property does not hold"), "{file}:\n{stderr}");
        assert!(stderr.contains(method), "{file}:\n{stderr}");
    }
}

#[test]
fn bad_properties_are_located_errors() {
    let cases = [
        ("v is odd", "`v` is not an output of `s`"),
        ("y(z = 1) ≈ 0", "`z` is not an input of `s`"),
        ("y(x = 1, x = 2) ≈ 0", "`x` is given twice"),
        ("y in [1, 0]", "the bounds are reversed"),
        ("y in [0, 1] where x in [0, 2]", "is not a range inside the universe"),
        ("y is increasing in x ± -1", "a tolerance must be a finite number >= 0"),
    ];
    for (prop, message) in cases {
        let src = format!(
            "system s {{ input x in [-1, 1] = triangles(N, P) output y in [0, 1] = triangles(a, b)
             if x is N then y is a
             if x is P then y is b
             properties {{ {prop} }} }}"
        );
        let err = fuzzy_dsl::load("p.fz", &src).expect_err(prop);
        let text = err.render();
        assert!(text.contains(message) && text.contains("p.fz:4:"), "{prop}:\n{text}");
    }
    let asym = "system s { input x in [0, 1] = triangles(N, P) output y in [0, 1] = triangles(a, b)
                if x is N then y is a
                properties { y is even } }";
    let text = fuzzy_dsl::load("p.fz", asym).expect_err("asymmetric").render();
    assert!(text.contains("symmetric about 0 (x is not)"), "{text}");
}

#[test]
fn methods_are_as_documented() {
    let src = std::fs::read_to_string(root().join("tests/properties/pass.fz")).unwrap();
    let (model, _) = fuzzy_dsl::load("pass.fz", &src).unwrap();
    let file = SourceFile::new("pass.fz", &src);
    let methods: Vec<Method> = collect(&file, &model)
        .iter()
        .map(|p| verify(&model.systems[0], p, 1000).method)
        .collect();
    assert_eq!(
        methods,
        [
            Method::Exact,
            Method::Exact,
            Method::Exact,
            Method::Structure,
            Method::Search(999),
            Method::Structure,
            Method::Search(1000),
            Method::Search(999),
        ]
    );
}
