//! Cost of the build-time property check (issue 13: the `fuzzy!` expansion of
//! `rules/self_tuning.fz`, properties included, must stay under 100 ms).
//!
//! - `expand/self_tuning`: the whole macro (`codegen::expand`: load, properties, generate);
//! - `expand/self_tuning_without_properties`: the same file with its `properties` block
//!   removed, for the difference;
//! - `build_time_check/self_tuning`: the property check alone.
//!
//! A proc-macro runs unoptimised in a debug build (`[profile.dev.build-override]`), so run
//! this both ways: `cargo bench -p fuzzy-dsl --bench properties` and
//! `cargo bench --profile dev -p fuzzy-dsl --bench properties`.

use criterion::{criterion_group, criterion_main, Criterion};
use fuzzy_dsl::codegen::{expand, TokenSpan};
use fuzzy_dsl::diagnostic::SourceFile;
use std::hint::black_box;

const PAPER: &str = include_str!("../../rules/self_tuning.fz");

fn without_properties(src: &str) -> String {
    let start = src.find("    properties {").expect("the file has properties");
    let end = start + src[start..].find("\n    }\n").expect("closed") + "\n    }\n".len();
    format!("{}{}", &src[..start], &src[end..])
}

fn bench(c: &mut Criterion) {
    let bare = without_properties(PAPER);
    let run = |src: &str| {
        expand(
            "rules/self_tuning.fz",
            "rules/self_tuning.fz",
            Ok(src.as_bytes().to_vec()),
            TokenSpan::call_site(),
        )
        .to_string()
        .len()
    };
    c.bench_function("expand/self_tuning", |b| b.iter(|| run(black_box(PAPER))));
    c.bench_function("expand/self_tuning_without_properties", |b| {
        b.iter(|| run(black_box(&bare)))
    });
    let (model, _) = fuzzy_dsl::load("rules/self_tuning.fz", PAPER).unwrap();
    let file = SourceFile::new("rules/self_tuning.fz", PAPER);
    c.bench_function("build_time_check/self_tuning", |b| {
        b.iter(|| fuzzy_dsl::properties::build_time_check(black_box(&file), &model).is_ok())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
