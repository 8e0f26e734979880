//! Whole-space coverage check speed (issue 10 item 3: near-linear, not terms × breakpoints).
//!
//! - `load/triangles_10000_one_rule`: parse and check `triangles(t0, ..., t9999)` with one
//!   rule (the whole checker, coverage included);
//! - `uncovered/...`: the coverage search alone, on that file, on the paper's tables, and on
//!   a full 4-input table over 7-term partitions (2,401 rules).

use criterion::{criterion_group, criterion_main, Criterion};
use fuzzy_dsl::coverage::uncovered;
use std::hint::black_box;

fn big_file() -> String {
    let names: Vec<String> = (0..10_000).map(|i| format!("t{i}")).collect();
    format!(
        "system s {{ input x in [0, 1] = triangles({}) output u in [0, 1] = triangles(a, b) if x is t0 then u is a }}",
        names.join(", ")
    )
}

fn four_inputs() -> String {
    let t = ["A", "B", "C", "D", "E", "F", "G"];
    let mut rules = String::new();
    for a in t {
        for b in t {
            for c in t {
                for d in t {
                    rules.push_str(&format!(
                        "if a is {a} and b is {b} and c is {c} and d is {d} then u is l\n"
                    ));
                }
            }
        }
    }
    let tri = "= triangles(A, B, C, D, E, F, G)";
    format!(
        "system s {{ input a in [-1, 1] {tri} input b in [-1, 1] {tri} input c in [-1, 1] {tri} input d in [-1, 1] {tri}
         output u in [0, 1] = triangles(l, h) {rules} }}"
    )
}

fn coverage(c: &mut Criterion) {
    let big = big_file();
    c.bench_function("load/triangles_10000_one_rule", |b| {
        b.iter(|| fuzzy_dsl::load("big.fz", black_box(&big)).unwrap())
    });
    let cases = [
        ("triangles_10000_one_rule", big.clone()),
        (
            "self_tuning",
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../rules/self_tuning.fz")).unwrap(),
        ),
        ("four_inputs_2401_rules", four_inputs()),
    ];
    for (name, src) in cases {
        let (model, _) = fuzzy_dsl::load("case.fz", &src).unwrap();
        let sys = &model.systems[0];
        c.bench_function(&format!("uncovered/{name}"), |b| {
            b.iter(|| uncovered(black_box(&sys.inputs), black_box(&sys.rules), 0))
        });
    }
}

criterion_group!(benches, coverage);
criterion_main!(benches);
