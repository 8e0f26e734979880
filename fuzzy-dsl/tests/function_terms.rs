//! Function terms (`f = function("formula")`) under hostile input: every truncation and
//! seeded mutations of a formula either load (and then evaluate, print and format without
//! a panic) or give located errors, in `.fz` and in fuzzylite's FLL.

use fuzzy_dsl::interop::{load_as, Format, ImportOptions};
use proptest::prelude::*;

const FZ: &str = include_str!("../../tests/fixtures/functions.fz");
const FLL: &str = include_str!("data/fuzzylite/function_terms.fll");
/// Formulas reading earlier outputs (the `lock-previous`, `lock-range` and chained cases).
const READS: &str = include_str!("data/fuzzylite/function_reads_outputs.fll");
/// Expression norms and hedges (`and = function("a * b")`, `hedge barely = function("x ^ 1.3")`).
const NORMS: &str = include_str!("../../tests/fixtures/norms.fz");

/// `text` loads as `format` or fails with errors inside it; a model that loads evaluates at
/// a few points, prints as `.fz` that loads again, and its source formats.
fn never_panics(format: Format, text: &str) -> Result<(), TestCaseError> {
    match load_as(format, "m", text.as_bytes(), ImportOptions::default()) {
        Err(e) => {
            prop_assert!(e.has_errors());
            for d in &e.items {
                prop_assert!(d.span.start <= d.span.end && d.span.end <= text.len(), "{:?}", d.span);
            }
            let _ = e.render();
        }
        Ok((m, _)) => {
            for s in &m.systems {
                let mut ev = fuzzy_dsl::interpret::Evaluator::new(s);
                for x in [0.0, 0.5, -1.0, 7.25, f64::NAN] {
                    let _ = ev.evaluate(&vec![x; s.inputs.len()]);
                }
            }
            let shown = fuzzy_dsl::show::model_text(&m);
            prop_assert!(fuzzy_dsl::load("shown.fz", &shown).is_ok(), "{shown}");
            if format == Format::Fz {
                prop_assert!(fuzzy_dsl::fmt::format_source("m.fz", text).is_ok());
            }
        }
    }
    Ok(())
}

#[test]
fn every_truncation_gets_a_result_or_located_errors() {
    for (format, text) in [
        (Format::Fz, FZ),
        (Format::Fll, FLL),
        (Format::Fll, READS),
        (Format::Fz, NORMS),
    ] {
        for cut in (0..=text.len()).filter(|&i| text.is_char_boundary(i)) {
            never_panics(format, &text[..cut]).unwrap();
        }
    }
}

/// The byte ranges of the formulas in `text` (inside `"..."` for `.fz`, after `Function`
/// for FLL).
fn formulas(format: Format, text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut at = 0;
    let (open, close) = if format == Format::Fz {
        ("function(\"", "\"")
    } else {
        ("Function ", "\n")
    };
    while let Some(i) = text[at..].find(open) {
        let start = at + i + open.len();
        let end = text[start..].find(close).map_or(text.len(), |j| start + j);
        out.push((start, end));
        at = end;
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn mutated_formulas_never_panic(
        file in 0usize..4,
        which in 0usize..32,
        at in 0usize..200,
        len in 0usize..6,
        insert in prop::sample::select(vec![
            "", "(", ")", "((((", "^", "^-", "**", "~", "!", "-", "+", ",", "/ 0", "% 0", "1e999",
            "1e-400", "nan", "inf", "pi", "x", "e", "a", "b", "u", "sin(", "atan2(a", "max(1, 2, 3)",
            "lt(", "and", "or", "<", "<=", "==", "!=", ".", "..", "0x1F", "é", "\"", "\n", "#",
            "base", "level", "spread", "gap", "held", "offset", "scaled", " - base", "* gap",
        ]),
    ) {
        let (format, text) = [(Format::Fz, FZ), (Format::Fll, FLL), (Format::Fll, READS), (Format::Fz, NORMS)][file];
        let spans = formulas(format, text);
        let (start, end) = spans[which % spans.len()];
        let mut a = (start + at % (end - start + 1)).min(end);
        while !text.is_char_boundary(a) { a -= 1; }
        let mut b = (a + len).min(end);
        while !text.is_char_boundary(b) { b -= 1; }
        let mutated = format!("{}{insert}{}", &text[..a], &text[b..]);
        never_panics(format, &mutated)?;
    }
}

/// The C emitter writes Sugeno function terms and function membership functions as C
/// expressions (their agreement with the interpreter is `tests/emit_c.rs`'s), and refuses
/// them by name in fixed point; `fz trace` shows the formula.
#[test]
fn the_c_emitter_writes_sugeno_functions_and_names_what_it_refuses() {
    let src = "system s {\n input a in [0, 10] = triangles(low, high)\n output y in [-1, 1] {\n  sinc = function(\"sin(a) / a\")\n  one = constant(1)\n }\n if a is low then y is sinc\n if a is high then y is one\n}\n";
    let (c, _) = fuzzy_dsl::load("s.fz", src).unwrap();
    let files = fuzzy_dsl::emit_c::emit_system(&c.systems[0], fuzzy_dsl::emit_c::Number::F64)
        .unwrap_or_else(|e| panic!("a Sugeno function term is emitted: {e}"));
    assert!(
        files.source.contains("sin("),
        "the formula is in the C source:\n{}",
        files.source
    );
    let Err(e) = fuzzy_dsl::emit_c::emit_system(&c.systems[0], fuzzy_dsl::emit_c::Number::Q15) else {
        panic!("fixed point accepted a function term");
    };
    assert!(
        e.to_string()
            .contains("the function term `sinc` of `y` is an expression, which fixed point cannot write"),
        "{e}"
    );
    let membership = "system s {\n input a in [0, 10] {\n  near = function(\"max(0, 1 - abs(x - 5) / 5)\")\n }\n output y in [0, 1] = triangles(lo, hi)\n if a is near then y is hi\n}\n";
    let (m, _) = fuzzy_dsl::load("m.fz", membership).unwrap();
    let files = fuzzy_dsl::emit_c::emit_system(&m.systems[0], fuzzy_dsl::emit_c::Number::F64)
        .unwrap_or_else(|e| panic!("a function membership is emitted: {e}"));
    assert!(
        files.source.contains("fabs("),
        "the formula is in the C source:\n{}",
        files.source
    );
    let (m, _) = fuzzy_dsl::load("functions.fz", FZ).unwrap();
    let file = fuzzy_dsl::diagnostic::SourceFile::new("functions.fz", FZ);
    let t = fuzzy_dsl::trace::trace(&m.systems[0], &file, &[1.0, 0.5])
        .unwrap()
        .text();
    assert!(t.contains(r#"sinc = function("sin(a) / a") at strength"#), "{t}");
}

/// The C emitter writes a formula reading an earlier output (the settled value of `y`
/// beside the inputs, as the generated Rust passes it), in f64 and f32.
#[test]
fn the_c_emitter_writes_a_formula_reading_an_output() {
    let src = "system s {\n input a in [0, 10] = triangles(low, high)\n output y in [-1, 1] {\n  one = constant(1)\n  two = constant(-1)\n }\n output z in [0, 2] {\n  gap = function(\"abs(y - a / 10)\")\n }\n if a is low then y is one, z is gap\n if a is high then y is two\n}\n";
    let (m, _) = fuzzy_dsl::load("s.fz", src).unwrap();
    assert_eq!(m.systems[0].formula_reads(1), [0]);
    for number in [fuzzy_dsl::emit_c::Number::F64, fuzzy_dsl::emit_c::Number::F32] {
        let files = fuzzy_dsl::emit_c::emit_system(&m.systems[0], number)
            .unwrap_or_else(|e| panic!("a formula reading an output is emitted: {e}"));
        // `f->x` holds the clipped input `a` then the settled `y`.
        assert!(
            files.source.contains("f->x[1] - (") && files.source.contains("f->x[0] / 10.0"),
            "{}",
            files.source
        );
    }
}
