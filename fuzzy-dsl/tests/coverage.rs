//! Whole-space coverage (issue 13, issue 10 items 3 and 8): planted gaps are found with
//! their exact corners, `or` / `not` / weights are accounted for, the paper's tables have
//! none, and a 10,000-term input with one rule is one sweep (benchmarked in
//! `benches/coverage.rs`).

use fuzzy_dsl::coverage::{uncovered, Coverage};
use fuzzy_dsl::interop::{load_path, ImportOptions};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace root")
}

fn coverage_messages(diags: &fuzzy_dsl::Diagnostics) -> Vec<String> {
    diags
        .items
        .iter()
        .filter(|d| d.message.starts_with("no rule for"))
        .map(|d| d.message.clone())
        .collect()
}

/// The MATLAB tipper: `food` has no term on (3, 7), but the `or` rules fire through
/// `service` (gaussians, positive everywhere). The old per-input check warned that no rule
/// fires there; food = 5 gives a tip well away from the default.
#[test]
fn tipper_or_rules_cover_the_food_gap() {
    let path = root().join("fuzzy-dsl/tests/data/fis/tipper.fis");
    let bytes = std::fs::read(&path).expect("tipper.fis");
    let (model, warnings) = load_path("tipper.fis", &bytes, ImportOptions::default()).expect("loads");
    assert_eq!(coverage_messages(&warnings), Vec::<String>::new(), "{warnings}");
    let sys = &model.systems[0];
    let fired: f64 = fuzzy_dsl::interpret::firing_strengths(sys, &[5.0, 5.0])
        .unwrap()
        .iter()
        .sum();
    assert!(fired > 0.5, "a rule fires at food = 5: {fired}");
}

#[test]
fn paper_tables_cover_the_whole_space() {
    let src = std::fs::read_to_string(root().join("rules/self_tuning.fz")).unwrap();
    let (model, _) = fuzzy_dsl::load("self_tuning.fz", &src).unwrap();
    let sys = &model.systems[0];
    for o in 0..sys.outputs.len() {
        assert_eq!(uncovered(&sys.inputs, &sys.rules, o), Coverage::Complete);
    }
}

/// `triangles(t0, ..., t9999)` with one rule on `t0`: uncovered from t0's right foot on.
#[test]
fn ten_thousand_terms_one_rule() {
    let names: Vec<String> = (0..10_000).map(|i| format!("t{i}")).collect();
    let src = format!(
        "system s {{ input x in [0, 1] = triangles({}) output u in [0, 1] = triangles(a, b) if x is t0 then u is a }}",
        names.join(", ")
    );
    let (_, warnings) = fuzzy_dsl::load("big.fz", &src).unwrap();
    let step = 1.0 / 9999.0;
    assert_eq!(
        coverage_messages(&warnings),
        vec![format!("no rule for `u` fires where x in [{step}, 1]")]
    );
}

#[test]
fn planted_box_and_corner() {
    let src = std::fs::read_to_string(root().join("tests/broken/warning_coverage_gap_2d.fz")).unwrap();
    let (_, warnings) = fuzzy_dsl::load("gap.fz", &src).unwrap();
    assert_eq!(
        coverage_messages(&warnings),
        vec![
            "no rule for `u` fires where e = -1, de = 1",
            "no rule for `u` fires where e in [0, 0.5], de in [0, 0.5]"
        ]
    );
}

/// Three inputs, one missing cell of a full rule set: exactly the peak point.
#[test]
fn three_inputs_missing_rule_is_a_point() {
    let mut rules = String::new();
    for a in ["N", "Z", "P"] {
        for b in ["N", "Z", "P"] {
            for c in ["N", "Z", "P"] {
                if (a, b, c) != ("Z", "P", "N") {
                    rules.push_str(&format!("if a is {a} and b is {b} and c is {c} then u is l\n"));
                }
            }
        }
    }
    let src = format!(
        "system s {{ input a in [-1, 1] = triangles(N, Z, P) input b in [-1, 1] = triangles(N, Z, P)
         input c in [0, 3] = triangles(N, Z, P) output u in [0, 1] = triangles(l, h) {rules} }}"
    );
    let (_, warnings) = fuzzy_dsl::load("three.fz", &src).unwrap();
    assert_eq!(
        coverage_messages(&warnings),
        vec!["no rule for `u` fires where a = 0, b = 1, c = 0"]
    );
}
