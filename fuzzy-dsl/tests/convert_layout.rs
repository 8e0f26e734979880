//! `fz convert` writes `.fz` files that read like hand-written ones: single rules forming a
//! complete grid over two inputs come back as a table, laid out as `fz fmt` does.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn convert(input: &PathBuf, output: &PathBuf) {
    let out = Command::new(env!("CARGO_BIN_EXE_fz"))
        .arg("convert")
        .arg(input)
        .arg(output)
        .output()
        .expect("fz runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// The `table NAME { ... }` block of `text`.
fn table<'t>(text: &'t str, name: &str) -> &'t str {
    let start = text.find(&format!("table {name} {{")).expect("table");
    let end = start + text[start..].find("\n    }").expect("end of table");
    &text[start..end]
}

#[test]
fn the_papers_tables_survive_a_round_trip_through_fis_and_fcl() {
    let dir = std::env::temp_dir().join(format!("fz-convert-layout-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let original_path = root().join("rules/self_tuning.fz");
    let original = std::fs::read_to_string(&original_path).expect("rules");
    for ext in ["fis", "fcl"] {
        let there = dir.join(format!("self_tuning.{ext}"));
        let back = dir.join(format!("back_from_{ext}.fz"));
        convert(&original_path, &there);
        convert(&there, &back);
        let text = std::fs::read_to_string(&back).expect("converted");
        assert_eq!(table(&text, "u"), table(&original, "u"), "{ext}:\n{text}");
        assert_eq!(table(&text, "alpha"), table(&original, "alpha"), "{ext}:\n{text}");
        assert!(!text.contains("if "), "{ext}: no single rules left:\n{text}");
        assert_eq!(
            fuzzy_dsl::fmt::format_source("b.fz", &text).expect("parses"),
            text,
            "formatted"
        );
        // Same behaviour on a grid of points.
        let (a, _) = fuzzy_dsl::load("a.fz", &original).expect("original checks");
        let (b, _) = fuzzy_dsl::load("b.fz", &text).expect("converted checks");
        for i in 0..=20 {
            for j in 0..=20 {
                let x = [-1.0 + 0.1 * f64::from(i), -1.0 + 0.1 * f64::from(j)];
                let ya = fuzzy_dsl::interpret::evaluate(&a.systems[0], &x).expect("eval");
                let yb = fuzzy_dsl::interpret::evaluate(&b.systems[0], &x).expect("eval");
                assert_eq!(ya, yb, "{ext} at {x:?}");
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn rules_that_are_not_a_complete_grid_stay_single() {
    let dir = std::env::temp_dir().join(format!("fz-convert-single-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let fis = root().join("fuzzy-dsl/tests/data/fis/tipper.fis");
    let back = dir.join("tipper.fz");
    convert(&fis, &back);
    let text = std::fs::read_to_string(&back).expect("converted");
    assert!(!text.contains("table "), "{text}");
    assert!(
        text.lines().filter(|l| l.trim_start().starts_with("if ")).count() >= 3,
        "{text}"
    );
    assert_eq!(fuzzy_dsl::fmt::format_source("t.fz", &text).expect("parses"), text);
    std::fs::remove_dir_all(&dir).ok();
}
