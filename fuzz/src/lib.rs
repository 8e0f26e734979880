//! What each fuzz target does with its bytes, shared by the cargo-fuzz targets (nightly)
//! and by the stable corpus replay test (`tests/fuzz_corpus.rs`, included by path), so CI
//! checks every corpus file without nightly.
//!
//! A pipeline returns normally for every input; a panic, abort, hang or blow-up is a finding.
//! Besides "no crash", each checks properties that must hold for any input:
//! every diagnostic lies inside the file and renders (plain and through miette, as `fz`
//! prints it); a loaded model prints as `.fz` text that loads again and prints the same; the
//! interpreter's outputs are finite or the output's default; an export that succeeds
//! imports again.
//!
//! The scenario pipeline is in `scenario.rs`, apart, so that the other targets build without
//! hybrid-sim (`--features scenario` brings it in).

use fuzzy_dsl::interop::{self, Format, ImportOptions};
use fuzzy_dsl::{codegen, interpret, show, Diagnostics, Model};
use std::sync::OnceLock;

/// `data` as a file of `format`: load, render the diagnostics, print, read the print back,
/// evaluate every system at its corners and centre, generate Rust and export.
pub fn load_pipeline(format: Format, data: &[u8]) {
    let name = format!("fuzz.{}", format.extension());
    let loaded = interop::load_as(format, &name, data, ImportOptions::default());
    match &loaded {
        Ok((_, warnings)) => render_all(warnings),
        Err(errors) => {
            assert!(errors.has_errors(), "a failed load carries an error");
            render_all(errors);
        }
    }
    let Ok((model, _)) = loaded else { return };
    let text = show::model_text(&model);
    let again = match fuzzy_dsl::load("shown.fz", &text) {
        Ok((m, _)) => m,
        Err(e) => panic!("the printed model does not load again:\n{text}\n{e}"),
    };
    assert_eq!(show::model_text(&again), text, "printing is stable");
    evaluate_corners(&model);
    let _ = codegen::generate(&model).to_string();
    for target in [Format::Fis, Format::Fcl] {
        if let Ok(exported) = interop::export(&model, target) {
            let name = format!("exported.{}", target.extension());
            if let Err(e) = interop::load_as(target, &name, exported.as_bytes(), ImportOptions::default()) {
                panic!("the exported {name} does not import again:\n{exported}\n{e}");
            }
        }
    }
}

/// Every diagnostic lies in the file and renders, plain and as `fz` prints it.
fn render_all(ds: &Diagnostics) {
    let len = ds.file.text().len();
    for d in &ds.items {
        assert!(
            d.span.start <= d.span.end && d.span.end <= len,
            "span {:?} outside the file ({len} bytes): {}",
            d.span,
            d.message
        );
    }
    let plain = ds.render();
    assert!(ds.items.is_empty() || !plain.is_empty());
    let mut sink = Vec::new();
    fuzzy_dsl::report::write_diagnostics(&mut sink, ds, usize::MAX).expect("writing to memory");
}

/// Evaluate each system at every input's lower bound, upper bound and centre (all inputs
/// together), and at NaN: each output is finite or the output's default.
fn evaluate_corners(model: &Model) {
    for sys in &model.systems {
        let pick = |f: &dyn Fn(f64, f64) -> f64| -> Vec<f64> {
            sys.inputs.iter().map(|v| f(v.universe.lo, v.universe.hi)).collect()
        };
        let points = [
            pick(&|lo, _| lo),
            pick(&|_, hi| hi),
            pick(&|lo, hi| lo + (hi - lo) / 2.0),
            pick(&|_, _| f64::NAN),
        ];
        for p in &points {
            let Ok(outputs) = interpret::evaluate(sys, p) else {
                continue;
            };
            for (y, out) in outputs.iter().zip(&sys.outputs) {
                let default = out.default;
                assert!(
                    y.is_finite() || y.to_bits() == default.to_bits() || (y.is_nan() && default.is_nan()),
                    "system `{}` output `{}` at {p:?} is {y} (default {default})",
                    sys.name,
                    out.var.name
                );
            }
        }
    }
}

/// `data` as the CSV input of `fz eval rules/self_tuning.fz`: either a table of outputs
/// (one row per input row) or a located error.
pub fn csv_pipeline(data: &[u8]) {
    static MODEL: OnceLock<Model> = OnceLock::new();
    let model = MODEL.get_or_init(|| {
        let src = include_str!("../../rules/self_tuning.fz");
        fuzzy_dsl::load("rules/self_tuning.fz", src)
            .expect("the rule file loads")
            .0
    });
    let sys = &model.systems[0];
    let mut out = Vec::new();
    match fuzzy_dsl::batch::eval_csv(sys, data, &mut out) {
        Ok(rows) => {
            let text = String::from_utf8(out).expect("the output is UTF-8");
            assert_eq!(text.lines().count() as u64, rows + 1, "a header and one line per row");
        }
        Err(e) => {
            let message = e.to_string();
            assert!(message.starts_with("line "), "located: {message}");
        }
    }
}
