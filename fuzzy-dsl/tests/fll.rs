//! fuzzylite's FLL import and export through the public interop API.

use fuzzy_dsl::interop::{export, load_as, load_path, Format, ImportOptions};
use fuzzy_dsl::interpret::evaluate;
use fuzzy_dsl::model::*;
use proptest::prelude::*;
use std::path::PathBuf;

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn data(name: &str) -> String {
    let path = crate_dir().join("tests/data/fll").join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn exact() -> ImportOptions {
    ImportOptions::default()
}

/// The model and its warnings, or the errors; each diagnostic as `message (t.fll:line:col)`
/// followed by its rendering.
fn fll_with(text: &str, options: ImportOptions) -> Result<(Model, String), String> {
    let located = |ds: &fuzzy_dsl::Diagnostics| {
        ds.items
            .iter()
            .map(|d| {
                let (line, col) = ds.file.line_col(d.span.start);
                format!("{} (t.fll:{line}:{col})\n{}", d.message, ds.render_one(d))
            })
            .collect::<String>()
    };
    load_as(Format::Fll, "t.fll", text.as_bytes(), options)
        .map(|(m, w)| (m, located(&w)))
        .map_err(|d| located(&d))
}

fn fll(text: &str) -> Model {
    fll_with(text, exact()).unwrap_or_else(|e| panic!("{e}")).0
}

fn fll_err(text: &str) -> String {
    match fll_with(text, exact()) {
        Ok((m, _)) => panic!("expected an error, got {m:?}"),
        Err(e) => e,
    }
}

fn fz(text: &str) -> Model {
    fuzzy_dsl::load("t.fz", text).unwrap_or_else(|d| panic!("{d}")).0
}

/// Seeded points in and up to 20 % outside every input's universe.
fn points(s: &System, n: usize) -> Vec<Vec<f64>> {
    let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            s.inputs
                .iter()
                .map(|v| v.universe.lo - 0.2 * v.universe.width() + 1.4 * v.universe.width() * next())
                .collect()
        })
        .collect()
}

/// Both systems give bit-identical outputs on `n` points.
fn same_outputs(a: &System, b: &System, n: usize) {
    for x in points(a, n) {
        let (ya, yb) = (evaluate(a, &x).unwrap(), evaluate(b, &x).unwrap());
        let bits = |v: &[f64]| v.iter().map(|y| y.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&ya), bits(&yb), "at {x:?}: {ya:?} vs {yb:?}");
    }
}

const HEATER_FZ: &str = r"
system heater {
    input error in [-5, 5] {
        cold = trapezoid(-5, -5, -3, 0)
        ok   = triangle(-2, 0, 2)
        hot  = trapezoid(0, 3, 5, 5)
    }
    input rate in [-1, 1] {
        falling = sigmoid(-10, -0.2)
        steady  = gaussian(0, 0.3)
        rising  = bell(0.4, 3, 0.6)
    }
    output valve in [0, 100] default 50 {
        shut = triangle(0, 0, 40)
        half = pi_shape(20, 45, 55, 80)
        open = points(60, 0, 100, 1)
    }
    and = min
    or = probor
    implication = product
    aggregation = max
    defuzzifier = centroid
    if error is cold then valve is open
    if error is ok and rate is steady then valve is half
    if error is hot or rate is rising then valve is shut
    if error is not hot and (rate is falling or error is cold) then valve is open with 0.5
}
";

const MIXER_FZ: &str = r"
system mixer {
    input level in [0, 1] {
        low  = z_shape(0.2, 0.6)
        high = s_shape(0.4, 0.8)
    }
    input flow in [0, 10] {
        small = gauss2(0, 1, 2, 1.5)
        large = dsigmoid(2, 4, -3, 9)
    }
    output pump in [0, 1] default 0 {
        off  = constant(0)
        on   = constant(1)
        ramp = linear(0.5, 0.05, 0.1)
    }
    output drain in [-1, 1] default nan {
        closed = constant(-1)
        trim   = linear(-0.25, 0.02, 0)
    }
    and = product
    or = max
    defuzzifier = weighted_average
    if level is low and flow is small then pump is on, drain is closed
    if level is high then pump is off, drain is trim with 0.75
    if flow is large then pump is ramp
}
";

#[test]
fn heater_equals_its_fz_translation() {
    let m = fll(&data("heater.fll"));
    let want = fz(HEATER_FZ);
    assert_eq!(m.systems[0].ops, want.systems[0].ops);
    for (a, b) in m.systems[0].inputs.iter().zip(&want.systems[0].inputs) {
        let shapes = |v: &Variable| {
            v.terms
                .iter()
                .map(|t| (t.name.clone(), t.shape.clone()))
                .collect::<Vec<_>>()
        };
        assert_eq!(shapes(a), shapes(b), "parameter order of `{}`", a.name);
    }
    same_outputs(&m.systems[0], &want.systems[0], 2000);
}

#[test]
fn heater_native_sampling_is_fuzzylites_midpoint_rule() {
    let (m, _) = fll_with(&data("heater.fll"), ImportOptions { native_sampling: true }).unwrap();
    assert_eq!(
        m.systems[0].ops.defuzzifier,
        Defuzzifier::Centroid(Some(Sampling::midpoint(200)))
    );
    // without a resolution: pyfuzzylite 8's default, 1000 (its FllExporter leaves it out)
    let text = data("heater.fll").replace("Centroid 200", "Centroid");
    let (m, _) = fll_with(&text, ImportOptions { native_sampling: true }).unwrap();
    assert_eq!(
        m.systems[0].ops.defuzzifier,
        Defuzzifier::Centroid(Some(Sampling::midpoint(1000)))
    );
    assert_eq!(fll(&text).systems[0].ops.defuzzifier, Defuzzifier::Centroid(None));
}

#[test]
fn mixer_equals_its_fz_translation_with_a_nan_default() {
    let (m, _) = fll_with(&data("mixer.fll"), exact()).unwrap();
    // `default: nan` is fuzzylite's "no value": the output is NaN where no rule fires.
    assert!(m.systems[0].outputs[1].default.is_nan());
    same_outputs(&m.systems[0], &fz(MIXER_FZ).systems[0], 2000);
}

// ---- round trips ---------------------------------------------------------------------

fn round_trip(m: &Model, what: &str) {
    let text = export(m, Format::Fll).unwrap_or_else(|e| panic!("{what}: {e}"));
    let again = fll_with(&text, exact())
        .unwrap_or_else(|e| panic!("{what}:\n{e}\n{text}"))
        .0;
    same_outputs(&m.systems[0], &again.systems[0], 300);
    assert_eq!(export(&again, Format::Fll).unwrap(), text, "{what}: export is stable");
    // and back to .fz text, which reads as the same system
    let fz_text = fuzzy_dsl::show::model_text(&again);
    same_outputs(&again.systems[0], &fz(&fz_text).systems[0], 50);
}

#[test]
fn fz_to_fll_to_fz_round_trips() {
    let paper = std::fs::read_to_string(crate_dir().join("../rules/self_tuning.fz")).unwrap();
    let paper = fz(&paper);
    for s in &paper.systems {
        round_trip(
            &Model {
                systems: vec![s.clone()],
                trees: Vec::new(),
            },
            &s.name,
        );
    }
    for name in ["shapes.fz", "general.fz", "grid3.fz", "grid_variants.fz"] {
        let text = std::fs::read_to_string(crate_dir().join("../tests/fixtures").join(name)).unwrap();
        for s in fz(&text).systems {
            let what = format!("{name}: {}", s.name);
            let m = Model {
                systems: vec![s],
                trees: Vec::new(),
            };
            match export(&m, Format::Fll) {
                Ok(_) => round_trip(&m, &what),
                // only `linspace` sampling and singleton Mamdani terms have no FLL form
                Err(e) => assert!(
                    e.to_string().contains("linspace") || e.to_string().contains("`singleton` has no fuzzylite term"),
                    "{what}: {e}"
                ),
            }
        }
    }
    round_trip(&fll(&data("heater.fll")), "heater");
    round_trip(&fll(&data("mixer.fll")), "mixer");
    round_trip(&fz(&HEATER_FZ.replace("centroid", "centroid(100)")), "sampled");
}

#[test]
fn export_reads_like_fuzzylites_own() {
    let text = export(&fz(HEATER_FZ), Format::Fll).unwrap();
    for line in [
        "Engine: heater\n",
        "InputVariable: error\n  enabled: true\n  range: -5 5\n  lock-range: true\n",
        "  term: falling Sigmoid -0.2 -10\n",
        "  term: rising Bell 0.6 0.4 3\n",
        "  term: half PiShape 20 45 55 80\n",
        "  term: open Discrete 60 0 100 1\n",
        "  aggregation: Maximum\n  defuzzifier: Centroid\n  default: 50\n  lock-previous: false\n",
        "  conjunction: Minimum\n  disjunction: AlgebraicSum\n  implication: AlgebraicProduct\n  activation: General\n",
        "  rule: if error is not hot and (rate is falling or error is cold) then valve is open with 0.5\n",
    ] {
        assert!(text.contains(line), "{line:?} in\n{text}");
    }
    let sugeno = export(&fz(MIXER_FZ), Format::Fll).unwrap();
    assert!(sugeno.contains("  term: ramp Linear 0.5 0.05 0.1\n"), "{sugeno}");
    assert!(
        sugeno.contains("  defuzzifier: WeightedAverage TakagiSugeno\n"),
        "{sugeno}"
    );
    assert!(sugeno.contains("then pump is on and drain is closed\n"), "{sugeno}");
}

#[test]
fn export_refuses_what_fll_cannot_say() {
    let refuse = |text: &str| export(&fz(text), Format::Fll).unwrap_err().to_string();
    let e = refuse(&HEATER_FZ.replace("defuzzifier = centroid", "defuzzifier = centroid(101, linspace)"));
    assert!(e.contains("fuzzylite samples midpoints"), "{e}");
    let e = refuse(&HEATER_FZ.replace(
        "if error is cold then valve is open",
        "if not (error is cold and rate is steady) then valve is open",
    ));
    assert!(e.contains("fuzzylite negates propositions only"), "{e}");
    let e = refuse(
        &HEATER_FZ
            .replace("ok   = triangle", "very = triangle")
            .replace("error is ok", "error is very"),
    );
    assert!(e.contains("the name `very`"), "{e}");
    let two = format!("{HEATER_FZ}\n{}", HEATER_FZ.replace("system heater", "system other"));
    assert!(refuse(&two).contains("2 systems in one file"));
}

// ---- errors ----------------------------------------------------------------------------

const MINI: &str = "Engine: mini
InputVariable: x
  range: 0 1
  term: lo Triangle 0 0 1
  term: hi Triangle 0 1 1
OutputVariable: y
  range: 0 1
  defuzzifier: Centroid 100
  default: 0
  term: a Triangle 0 0 1
  term: b Triangle 0 1 1
RuleBlock:
  implication: Minimum
  rule: if x is lo then y is a
  rule: if x is hi then y is b
";

/// The first error of MINI with `from` replaced by `to`: message and `line:col`.
fn first_error(from: &str, to: &str) -> String {
    assert!(MINI.contains(from), "{from}");
    fll_err(&MINI.replacen(from, to, 1))
}

#[test]
fn constructs_not_in_the_language_are_named_and_located() {
    for (from, to, want) in [
        (
            "lo Triangle 0 0 1",
            "lo Triangle 0 0 1 0.5",
            "a term height other than 1 (`0.5`) is not supported yet (t.fll:4:27)",
        ),
        (
            "implication: Minimum",
            "implication: NormFunction",
            "the T-norm `NormFunction` as implication is not supported yet (t.fll:13:16)",
        ),
        (
            "implication: Minimum",
            "activation: Strongest",
            "`Strongest` is not an activation method (t.fll:13:15)",
        ),
        (
            "default: 0",
            "enabled: false",
            "a disabled output (`enabled: false`) is not supported yet (t.fll:9:3)",
        ),
        (
            "Centroid 100",
            "WeightedAverage Tsukamoto",
            // Tsukamoto needs monotone terms; these are triangles.
            "weighted_average and weighted_sum are for Sugeno systems (t.fll:8:16)",
        ),
        (
            "a Triangle 0 0 1",
            "a Function x + 1",
            "a function term cannot be used in a system with an input named `x` (t.fll:10:20)",
        ),
    ] {
        let e = first_error(from, to);
        assert!(e.contains(want), "{to}: want {want:?} in\n{e}");
    }
}

#[test]
fn malformed_files_get_located_errors() {
    for (from, to, want) in [
        ("then y is a", "y is a", "expected `and`, `or` or `then`, found `y` (t.fll:14:20)"),
        ("if x is lo", "if x lo", "expected `is`, found `lo` (t.fll:14:14)"),
        ("then y is a", "then y is a with", "expected a weight, found the end of the rule (t.fll:14:36)"),
        ("then y is a", "then y is a or", "expected `and`, `with` or the end of the rule, found `or` (t.fll:14:32)"),
        ("x is lo then", "(x is lo then", "expected `)`, `and` or `or`, found `then` (t.fll:14:21)"),
        ("x is lo then", "x is lx then", "unknown term `lx` of input `x` (t.fll:14:17)"),
        ("range: 0 1\n  term: lo", "range: 0\n  term: lo", "a range is two numbers, got 1 (t.fll:3:10)"),
        ("range: 0 1\n  term: lo", "range: 0 one\n  term: lo", "`one` is not a number (t.fll:3:12)"),
        ("range: 0 1\n  term: lo", "rnage: 0 1\n  term: lo", "`rnage` is not a key of InputVariable (t.fll:3:3)"),
        ("lo Triangle 0 0 1", "lo Triangel 0 0 1", "`Triangel` is not a fuzzylite term (t.fll:4:12)"),
        ("lo Triangle 0 0 1", "lo Triangle 0 1", "takes 3 parameters"),
        ("lo Triangle 0 0 1", "lo Triangle 1 0 0", "t.fll:4:"),
        ("Centroid 100", "Centroid 1.5", "the resolution `1.5` is not a whole number of samples (t.fll:8:25)"),
        ("Centroid 100", "Centre", "`Centre` is not a defuzzifier (t.fll:8:16)"),
        ("implication: Minimum", "implication: Minimal", "`Minimal` is not a T-norm (t.fll:13:16)"),
        ("Engine: mini", "Engine: mini\nEngine: two", "a second `Engine:` in one file (t.fll:2:1)"),
        ("Engine: mini", "", "the file has no `Engine:` line"),
        ("  term: hi Triangle 0 1 1\n", "  term hi\n", "expected `key: value` (t.fll:5:3)"),
        ("a Triangle 0 0 1", "a Function sin(x", "expected `)`, `,`, `and`, `or`, a comparison or an operator, found the end of the expression (t.fll:10:25)"),
        ("a Triangle 0 0 1", "a Function foo(x)", "unknown function `foo` (t.fll:10:20)"),
    ] {
        let e = first_error(from, to);
        assert!(e.contains(want), "{to}: want {want:?} in\n{e}");
    }
}

#[test]
fn different_settings_per_output_are_each_outputs_own() {
    // A defuzzifier and an aggregation per output (fuzzylite's OutputVariable keys).
    let two = MINI.replace(
        "RuleBlock:",
        "OutputVariable: z\n  range: 0 1\n  aggregation: AlgebraicSum\n  defuzzifier: Bisector\n  term: c Triangle 0 0 1\nRuleBlock:",
    )
    .replace("then y is b", "then y is b and z is c");
    let m = fll(&two);
    let s = &m.systems[0];
    assert_eq!(s.output_ops(0).defuzzifier, Defuzzifier::Centroid(None));
    assert_eq!(s.output_ops(1).defuzzifier, Defuzzifier::Bisector(None));
    assert_eq!(s.output_ops(0).aggregation, Aggregation::Max);
    assert_eq!(s.output_ops(1).aggregation, Aggregation::ProbSum);
    // .fz -> model -> FLL -> model keeps each output's operators.
    let ops = |s: &System| s.outputs.iter().map(|o| o.ops).collect::<Vec<_>>();
    let back = fll(&export(&m, Format::Fll).unwrap());
    assert_eq!(ops(&back.systems[0]), ops(s));
    // Rule blocks of different implications: each output takes its block's.
    let blocks = MINI
        .replace(
            "  rule: if x is hi then y is b\n",
            "RuleBlock: second\n  implication: AlgebraicProduct\n  rule: if x is hi then z is c\n",
        )
        .replace(
            "RuleBlock:\n",
            "OutputVariable: z\n  range: 0 1\n  term: c Triangle 0 0 1\nRuleBlock:\n",
        );
    let m = fll(&blocks);
    let s = &m.systems[0];
    assert_eq!(s.output_ops(0).implication, Implication::Min);
    assert_eq!(s.output_ops(1).implication, Implication::Product);
    let text = export(&m, Format::Fll).unwrap();
    // The blocks stay blocks (the unnamed one named after its place).
    assert!(text.contains("RuleBlock: block1"), "{text}");
    assert!(text.contains("RuleBlock: second"), "{text}");
    assert_eq!(ops(&fll(&text).systems[0]), ops(s));
    // ... but one output concluded by blocks of different implications is refused.
    let e = fll_err(&blocks.replace("then z is c", "then y is b"));
    assert!(
        e.contains("rule blocks `block1` and `second` imply `y` differently"),
        "{e}"
    );
    // A weighted output's aggregation becomes its own where a term is concluded twice ...
    let sugeno = data("mixer.fll").replace("if flow is large then pump is ramp", "if flow is large then pump is on");
    let sugeno = sugeno.replacen("aggregation: none", "aggregation: Maximum", 2);
    let m = fll(&sugeno);
    let pump = m.systems[0].output_index("pump").unwrap();
    assert_eq!(m.systems[0].sugeno_aggregation(pump), Some(Aggregation::Max));
    // ... and is left out where it changes nothing, so the system keeps one set of operators.
    let m = fll(&data("mixer.fll").replacen("aggregation: none", "aggregation: Maximum", 2));
    assert!(!m.systems[0].has_output_ops());
}

#[test]
fn fz_commands_read_fll_by_extension() {
    let path = crate_dir().join("tests/data/fll/heater.fll");
    let (m, _) = load_path(&path.display().to_string(), data("heater.fll").as_bytes(), exact()).unwrap();
    assert_eq!(m.systems[0].name, "heater");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["eval", &path.display().to_string(), "--at", "error=-1,rate=0.1"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = String::from_utf8(out.stdout).unwrap();
    let want = evaluate(&m.systems[0], &[-1.0, 0.1]).unwrap()[0];
    assert_eq!(csv, format!("error,rate,valve\n-1,0.1,{want}\n"));
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-fll-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("heater.fz");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["convert", &path.display().to_string(), &target.display().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    same_outputs(
        &m.systems[0],
        &fz(&std::fs::read_to_string(&target).unwrap()).systems[0],
        500,
    );
    let back = dir.join("again.fll");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(["convert", &target.display().to_string(), &back.display().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    // The file's comment survives both conversions (FLL -> .fz -> FLL) above the engine.
    let comment = std::fs::read_to_string(&path).unwrap();
    let comment = comment.lines().next().unwrap();
    assert!(comment.starts_with("# A room heater"), "{comment}");
    assert_eq!(
        std::fs::read_to_string(&back).unwrap(),
        format!("{comment}\n{}", export(&m, Format::Fll).unwrap())
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fuzzy_macro_expands_fll_files() {
    let path = crate_dir().join("tests/data/fll/heater.fll");
    let tokens = fuzzy_dsl::codegen::expand(
        "tests/data/fll/heater.fll",
        &path.display().to_string(),
        std::fs::read(&path),
        proc_macro2::Span::call_site(),
    )
    .to_string();
    assert!(!tokens.contains("compile_error"), "{tokens}");
    assert!(
        tokens.contains("pub mod heater"),
        "{}",
        &tokens[..tokens.len().min(400)]
    );
}

// ---- robustness ------------------------------------------------------------------------

fn never_panics(text: &str) -> Result<(), TestCaseError> {
    if let Err(e) = load_as(Format::Fll, "m.fll", text.as_bytes(), exact()) {
        prop_assert!(e.has_errors());
        for d in &e.items {
            prop_assert!(
                d.span.start <= d.span.end && d.span.end <= text.len(),
                "{:?} in {} bytes",
                d.span,
                text.len()
            );
        }
    }
    Ok(())
}

#[test]
fn every_truncation_gets_a_result_or_located_errors() {
    for name in ["heater.fll", "mixer.fll"] {
        let text = data(name);
        for cut in (0..=text.len()).filter(|&i| text.is_char_boundary(i)) {
            never_panics(&text[..cut]).unwrap();
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn mutated_fixtures_never_panic(
        which in 0usize..5,
        at in 0usize..2000,
        len in 0usize..12,
        insert in prop::sample::select(vec!["", "(", ")", " and ", " or ", " very ", "#", ":", "\n", "nan", "-", "1e999", "é", "term: t Function (x", "RuleBlock:", "Engine: e"]),
    ) {
        let reads = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/function_reads_outputs.fll")).unwrap();
        let blocks = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/rule_blocks.fll")).unwrap();
        let text = [data("heater.fll"), data("mixer.fll"), MINI.to_string(), reads, blocks][which].clone();
        let mut at = at.min(text.len());
        while !text.is_char_boundary(at) { at -= 1; }
        let mut end = (at + len).min(text.len());
        while !text.is_char_boundary(end) { end -= 1; }
        let mutated = format!("{}{insert}{}", &text[..at], &text[end..]);
        never_panics(&mutated)?;
    }
}

/// fuzzylite's Ramp, Rectangle, Cosine, Spike and Concave terms, on inputs and on the output
/// (`tests/data/fuzzylite/fuzzylite_terms.fll`, our own engine), against pyfuzzylite 8.0.6
/// at a resolution of 1,000,000 (`python3 tools/fuzzylite_reference.py
/// fuzzy-dsl/tests/data/fuzzylite/fuzzylite_terms.fll`): 281 points, measured within
/// 1.0e-12 of the output range.
#[test]
fn fuzzylite_terms_match_pyfuzzylite() {
    assert_matches_pyfuzzylite("fuzzylite_terms", 281, 1e-9);
}

/// fuzzylite's `Binary` (steps written with an infinite direction) on both inputs and the
/// output (`tests/data/fuzzylite/fuzzylite_binary.fll`, our own engine), against pyfuzzylite
/// 8.0.6 at a resolution of 1,000,000 (`python3 tools/fuzzylite_reference.py
/// fuzzy-dsl/tests/data/fuzzylite/fuzzylite_binary.fll`): 281 points.
#[test]
fn fuzzylite_binary_matches_pyfuzzylite() {
    assert_matches_pyfuzzylite("fuzzylite_binary", 281, 1e-9);
}

/// Several outputs, each with its own aggregation and defuzzifier, from two rule blocks
/// with different implications (fuzzylite's hybrid engines).
#[test]
fn hybrid_outputs_match_pyfuzzylite() {
    let m = fll(&std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/hybrid_outputs.fll")).unwrap());
    let s = &m.systems[0];
    assert_eq!(s.output_ops(1).implication, Implication::Product);
    assert_eq!(s.output_ops(1).aggregation, Aggregation::ProbSum);
    assert_eq!(s.output_ops(2).defuzzifier, Defuzzifier::WeightedAverage);
    assert_matches_pyfuzzylite("hybrid_outputs", 281, 1e-9);
}

/// Sugeno outputs whose terms several rules conclude, each output with its own aggregation
/// (`Maximum`, `AlgebraicSum`, `EinsteinSum`; constant, linear and function terms, hedged
/// conclusions, weighted average and sum): pyfuzzylite 8 groups each term's activations with
/// it before the weighted average (`Aggregated.grouped_terms`), and so does the model
/// (`tests/data/fuzzylite/sugeno_aggregation.fll`, our own engine; reference values from
/// `python3 tools/fuzzylite_reference.py`): 281 points, measured within 1.8e-16 of the range.
#[test]
fn grouped_sugeno_terms_match_pyfuzzylite() {
    let text = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/sugeno_aggregation.fll")).unwrap();
    let m = fll(&text);
    let s = &m.systems[0];
    let aggs: Vec<_> = (0..3).map(|o| s.sugeno_aggregation(o)).collect();
    assert_eq!(
        aggs,
        [
            Some(Aggregation::Max),
            Some(Aggregation::ProbSum),
            Some(Aggregation::EinsteinSum)
        ]
    );
    assert_matches_pyfuzzylite("sugeno_aggregation", 281, 1e-12);
    // Grouping matters here: the plain weighted average over rules differs.
    let plain = fll(&text.replace("aggregation: Maximum", "aggregation: none"));
    let differs = points(s, 40).iter().any(|p| {
        let (a, b) = (evaluate(s, p).unwrap()[0], evaluate(&plain.systems[0], p).unwrap()[0]);
        (a - b).abs() > 1e-3
    });
    assert!(
        differs,
        "the fixture should conclude a term twice where max and sum differ"
    );
    // FLL export writes each output's aggregation, and reads back the same; so does .fz.
    let back = export(&m, Format::Fll).unwrap();
    for want in [
        "aggregation: Maximum",
        "aggregation: AlgebraicSum",
        "aggregation: EinsteinSum",
    ] {
        assert!(back.contains(want), "{want}:\n{back}");
    }
    same_outputs(s, &fll(&back).systems[0], 300);
    let fz_text = fuzzy_dsl::show::model_text(&m);
    assert!(
        fz_text.contains("output mx in [0, 10] default nan with aggregation = max {"),
        "{fz_text}"
    );
    same_outputs(s, &fz(&fz_text).systems[0], 300);
}

/// Rules reading earlier outputs (fuzzylite's chained engines), across rule blocks, with a
/// disabled block skipped: the activation degrees of the read terms, as pyfuzzylite.
#[test]
fn chained_outputs_match_pyfuzzylite() {
    let text = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/chained_outputs.fll")).unwrap();
    let (m, _) = fll_with(&text, exact()).unwrap();
    let s = &m.systems[0];
    assert!(s.reads_outputs());
    assert_eq!(s.rules.len(), 8, "the disabled block's rule is not evaluated");
    assert!(
        s.blocks.iter().any(|b| !b.enabled && b.disabled_rules.len() == 1),
        "kept"
    );
    assert_matches_pyfuzzylite("chained_outputs", 281, 1e-9);
    // The FLL export writes the rules in an order fuzzylite evaluates the same way.
    let back = fll(&export(&m, Format::Fll).unwrap());
    same_outputs(s, &back.systems[0], 300);
    // A rule reading an output above a rule concluding it reads less in fuzzylite: refused.
    let moved = text
        .replace("  rule: if a is low then first is big with 0.300\n", "")
        .replace(
            "  rule: if first is small then second is down\n",
            "  rule: if first is small then second is down\n  rule: if a is low then first is big with 0.300\n",
        );
    let e = fll_err(&moved);
    assert!(e.contains("reading `first` above a rule that concludes it"), "{e}");
}

/// A rule reading terms that blocks with activation methods conclude reads them after the
/// methods (fuzzylite evaluates each block, its activation method included, before the
/// next): `tests/data/fuzzylite/gated_chain.fll` (our own), where `warning` reads `force is
/// firm` (concluded by a `Proportional` block and a `Highest 1` one) and `force is hard`;
/// reference values from pyfuzzylite 8.0.6 (centroids on 10⁶ samples), 281 points. At
/// `speed = 90, gap = 15` Highest keeps only `hard` in `braking` and Proportional makes the
/// one firing `cruise` rule 1: `force is firm` reads 1, where the rules' strengths say 0.28.
#[test]
fn chained_reads_follow_the_activation_methods_as_in_pyfuzzylite() {
    let text = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/gated_chain.fll")).unwrap();
    let m = fll(&text);
    let s = &m.systems[0];
    let order = s.rule_order();
    let warning = s.blocks.iter().find(|b| b.name == "warning").unwrap();
    let braking = s.blocks.iter().find(|b| b.name == "braking").unwrap();
    let first_reader = order.iter().position(|r| warning.rules.contains(r)).unwrap();
    let last_braking = order.iter().rposition(|r| braking.rules.contains(r)).unwrap();
    assert!(last_braking < first_reader, "{order:?}");
    let points = s.activation_points();
    assert_eq!(points.len(), 2, "{points:?}");
    assert_matches_pyfuzzylite("gated_chain", 281, 1e-9);
    // The generated code's general strategy and the interpreter's agree on it too
    // (`blocks` in tests/codegen_agree.rs); here, the strengths the reader sees.
    let mut ev = fuzzy_dsl::interpret::Evaluator::new(s);
    let w = ev.firing_strengths(&[90.0, 15.0]).unwrap().to_vec();
    let r = warning.rules.start; // `if force is firm then alarm is on with 0.5`
    assert!((w[r] - 0.5).abs() < 1e-12, "{w:?}");
}

/// A rule reading a term that hedged conclusions make reads the hedged strengths, as
/// fuzzylite reads its activated terms (`tests/data/fuzzylite/hedged_chain.fll`, our own:
/// `very`, `somewhat`, `not` and `extremely` conclusions in a `Proportional` and a `Highest
/// 1` block, `seldom` in a `General` one, read by a later block); reference values from
/// pyfuzzylite 8.0.6, 281 points. At `speed = 60, gap = 5` `braking`'s Highest 1 chooses
/// `if speed is medium and gap is close then force is not firm` (strength 0.8), so `force is
/// firm` reads `not` of it, 0.2 (pyfuzzylite's `activation_degree`), where the bare strength
/// would read 0.8.
#[test]
fn chained_reads_see_the_conclusions_hedges_as_in_pyfuzzylite() {
    let text = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/hedged_chain.fll")).unwrap();
    let m = fll(&text);
    let s = &m.systems[0];
    assert!(s.reads_outputs());
    assert!(s
        .rules
        .iter()
        .any(|r| r.consequents.iter().any(|c| !c.hedges.is_empty())));
    assert_matches_pyfuzzylite("hedged_chain", 281, 1e-9);
    let warning = s.blocks.iter().find(|b| b.name == "warning").unwrap();
    let mut ev = fuzzy_dsl::interpret::Evaluator::new(s);
    let w = ev.firing_strengths(&[60.0, 5.0]).unwrap().to_vec();
    let r = warning.rules.start; // `if force is firm then alarm is on with 0.5`
    assert!((w[r] - 0.1).abs() < 1e-12, "{w:?}");
    let back = fll(&export(&m, Format::Fll).unwrap());
    same_outputs(s, &back.systems[0], 300);
    // The C emitter folds the hedged strengths where a rule reads the term (f64, f32);
    // fixed point reads bare strengths and refuses, naming the read.
    assert!(fuzzy_dsl::emit_c::emit_system(s, fuzzy_dsl::emit_c::Number::F64).is_ok());
    let Err(e) = fuzzy_dsl::emit_c::emit_system(s, fuzzy_dsl::emit_c::Number::Q15) else {
        panic!("fixed point refuses it")
    };
    let e = e.to_string();
    assert!(
        e.contains("the read of `force is firm` in `if force is firm then alarm is on"),
        "{e}"
    );
}

/// Rule blocks with operators of their own (`tests/data/fuzzylite/rule_blocks.fll`, our own
/// engine): conjunction, disjunction, implication and activation per block (`General`,
/// `Highest 2`, `Proportional`), two blocks concluding one output, a later block reading an
/// output, a disabled block kept and never evaluated. Against pyfuzzylite 8.0.6 (`python3
/// tools/fuzzylite_reference.py`): 281 points, measured within 6.5e-13 of the range.
#[test]
fn rule_blocks_match_pyfuzzylite() {
    let text = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/rule_blocks.fll")).unwrap();
    let (m, _) = fll_with(&text, exact()).unwrap();
    let s = &m.systems[0];
    let names: Vec<(&str, bool)> = s.blocks.iter().map(|b| (b.name.as_str(), b.enabled)).collect();
    assert_eq!(
        names,
        [("cruise", true), ("braking", true), ("warning", true), ("spare", false)]
    );
    assert_eq!(s.blocks[1].and, AndOp::Product);
    assert_eq!(s.blocks[1].activation, Activation::Highest { n: 2 });
    assert_eq!(s.output_ops(1).implication, Implication::Product, "the warning block's");
    assert_eq!(s.rules.len(), 10);
    assert_matches_pyfuzzylite("rule_blocks", 281, 1e-9);
    // FLL and .fz keep the blocks: the same outputs bit for bit after a round trip.
    let back = export(&m, Format::Fll).unwrap();
    assert!(back.contains("RuleBlock: spare\n  enabled: false"), "{back}");
    let again = fll(&back);
    let shape = |s: &System| {
        s.blocks
            .iter()
            .map(|b| {
                (
                    b.name.clone(),
                    b.and,
                    b.or,
                    b.implication,
                    b.activation,
                    b.enabled,
                    b.rules.clone(),
                    b.disabled_rules.len(),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(shape(&again.systems[0]), shape(s), "FLL round trip");
    let fz_text = fuzzy_dsl::show::model_text(&m);
    assert!(
        fz_text.contains("rules spare disabled with implication = min {"),
        "{fz_text}"
    );
    let from_fz = fz(&fz_text);
    for p in points(s, 300) {
        assert_eq!(
            evaluate(s, &p).unwrap(),
            evaluate(&from_fz.systems[0], &p).unwrap(),
            "{p:?}"
        );
        assert_eq!(
            evaluate(s, &p).unwrap(),
            evaluate(&again.systems[0], &p).unwrap(),
            "{p:?}"
        );
    }
    // The blocks matter: the braking rules in the first block, with its operators, give
    // other values.
    let merged = fll(&text.replace(
        "RuleBlock: braking\n  enabled: true\n  conjunction: AlgebraicProduct\n  disjunction: AlgebraicSum\n  implication: Minimum\n  activation: Highest 2\n",
        "",
    ));
    let differs = points(s, 40).iter().any(|p| {
        let (a, b) = (evaluate(s, p).unwrap(), evaluate(&merged.systems[0], p).unwrap());
        (a[0] - b[0]).abs() > 1e-3
    });
    assert!(differs, "merging the blocks should change the outputs");
    // One rule list cannot say it: .fis and .fcl refuse by name.
    for f in [Format::Fis, Format::Fcl] {
        let e = export(&m, f).unwrap_err().to_string();
        assert!(e.contains("rule block `braking`"), "{e}");
    }
}

/// `lock-previous`, `lock-range` and `default: nan` on outputs, evaluated row after row by
/// one evaluator (its state: each output's previous value) as pyfuzzylite's engine was.
#[test]
fn output_options_match_pyfuzzylite() {
    let m = fll(&std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/output_options.fll")).unwrap());
    let s = &m.systems[0];
    let flags: Vec<(bool, bool)> = s
        .outputs
        .iter()
        .map(|o| (o.ops.lock_previous, o.ops.lock_range))
        .collect();
    assert_eq!(flags, [(true, false), (false, true), (false, false), (true, true)]);
    assert!(s.outputs[2].default.is_nan());
    assert_matches_pyfuzzylite("output_options", 281, 1e-9);
    // The flags and the NaN default survive FLL -> model -> FLL and .fz text.
    let back = fll(&export(&m, Format::Fll).unwrap());
    let ops = |s: &System| s.outputs.iter().map(|o| o.ops).collect::<Vec<_>>();
    assert_eq!(ops(&back.systems[0]), ops(s));
    let text = fuzzy_dsl::show::model_text(&m);
    assert!(
        text.contains("default nan with defuzzifier = weighted_average, lock_previous, lock_range"),
        "{text}"
    );
    let again = fz(&text);
    assert_eq!(ops(&again.systems[0]), ops(s));
    assert!(again.systems[0].outputs[2].default.is_nan());
}

/// Tsukamoto inference (weighted defuzzifiers on monotone terms), with each term's
/// repeated conclusions grouped by the output's aggregation (`none`: the sum).
#[test]
fn tsukamoto_terms_match_pyfuzzylite() {
    let m = fll(&std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/tsukamoto_terms.fll")).unwrap());
    let s = &m.systems[0];
    assert!((0..3).all(|o| s.is_tsukamoto(o)));
    assert_eq!(
        s.output_ops(0).aggregation,
        Aggregation::Sum,
        "`aggregation: none` groups by the sum"
    );
    assert_matches_pyfuzzylite("tsukamoto_terms", 281, 1e-9);
    // FLL export writes the Tsukamoto type, which reads back the same.
    let text = export(&m, Format::Fll).unwrap();
    assert!(text.contains("WeightedAverage Tsukamoto"), "{text}");
    same_outputs(s, &fll(&text).systems[0], 300);
    // `TakagiSugeno` on such terms is fuzzylite's inverse Tsukamoto (z = μ(w)).
    let inverse = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/tsukamoto_terms.fll"))
        .unwrap()
        .replace("WeightedAverage Tsukamoto", "WeightedAverage TakagiSugeno");
    let inverse = fll(&inverse);
    assert!(inverse.systems[0].is_inverse_tsukamoto(0) && !inverse.systems[0].is_tsukamoto(0));
}

/// fuzzylite's `Function` terms as Sugeno outputs (`tests/data/fuzzylite/function_terms.fll`,
/// our own engine): formulas of the inputs and of `x` (the activation degree), 0/0 at
/// `a = 0` (NaN, so the output's `default: nan`), against pyfuzzylite 8.0.6
/// (`python3 tools/fuzzylite_reference.py fuzzy-dsl/tests/data/fuzzylite/function_terms.fll`):
/// 281 points within 1e-15 of the range (the README's number; measured 1.1e-16, printed).
#[test]
fn function_terms_match_pyfuzzylite() {
    let text = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/function_terms.fll")).unwrap();
    let m = fll(&text);
    let s = &m.systems[0];
    assert!(s.outputs[0]
        .var
        .terms
        .iter()
        .take(4)
        .all(|t| matches!(t.shape, fuzzy_dsl::model::Shape::Function { .. })));
    assert_matches_pyfuzzylite("function_terms", 281, 1e-15);
    // The formulas survive .fz text.
    let fz_text = fuzzy_dsl::show::model_text(&m);
    assert!(fz_text.contains(r#"sinc  = function("sin(a) / a")"#), "{fz_text}");
    same_outputs(s, &fz(&fz_text).systems[0], 300);
    same_outputs(s, &fll(&export(&m, Format::Fll).unwrap()).systems[0], 300);
}

/// fuzzylite's `Function` terms as membership functions
/// (`tests/data/fuzzylite/function_memberships.fll`, our own engine): `x` is the variable's
/// value; on an input, on two Mamdani outputs (max and sum aggregation), one reading an input,
/// one whose values leave [0, 1] (used as they come, as fuzzylite does), against pyfuzzylite
/// 8.0.6 (`python3 tools/fuzzylite_reference.py
/// fuzzy-dsl/tests/data/fuzzylite/function_memberships.fll`, centroids on 10⁶ samples): 281
/// points within 1e-11 of the range (measured 7.9e-13, printed). The formulas survive `.fz` text and the FLL,
/// FIS and FCL exports.
#[test]
fn function_memberships_match_pyfuzzylite() {
    let text = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/function_memberships.fll")).unwrap();
    let m = fll(&text);
    let s = &m.systems[0];
    let memberships =
        |v: &fuzzy_dsl::model::Variable| v.terms.iter().filter(|t| t.shape.is_function_membership()).count();
    assert_eq!(memberships(&s.inputs[0]), 1);
    assert_eq!(memberships(&s.outputs[0].var), 4);
    assert!(!s.is_sugeno());
    assert_matches_pyfuzzylite("function_memberships", 281, 1e-11);
    let fz_text = fuzzy_dsl::show::model_text(&m);
    assert!(fz_text.contains(r#"over    = function("(x - 2) / 4")"#), "{fz_text}");
    same_outputs(s, &fz(&fz_text).systems[0], 300);
    same_outputs(s, &fll(&export(&m, Format::Fll).unwrap()).systems[0], 300);
    // FIS and FCL write one aggregation per system: without `z`'s own.
    let one = fz(&fz_text
        .replace(" with aggregation = sum", "")
        .replace("default nan", "default 0"));
    for format in [Format::Fis, Format::Fcl] {
        let text = export(&one, format).unwrap();
        assert!(text.contains("(x - 2) / 4"), "{text}");
        let (again, _) = load_as(format, "f", text.as_bytes(), exact()).unwrap_or_else(|e| panic!("{}", e.render()));
        same_outputs(&one.systems[0], &again.systems[0], 300);
    }
}

/// `Function` terms reading the values of outputs declared before them
/// (`tests/data/fuzzylite/function_reads_outputs.fll`, our own engine; fuzzylite's
/// `approximation` does it): the outputs settled in declaration order, a `lock-previous`
/// output kept, a `lock-range` one clipped before later ones read it, a Mamdani output's
/// membership function reading two outputs, a chained rule. Against pyfuzzylite 8.0.6 (`python3
/// tools/fuzzylite_reference.py fuzzy-dsl/tests/data/fuzzylite/function_reads_outputs.fll`,
/// centroids on 10⁶ samples, row after row with one engine): 281 points within 5e-11 of the
/// range (measured 1.1e-11, `level` reading `base`'s centroid; printed). The formulas survive
/// `.fz` text and FLL export; the FIS and FCL exports of a stateless variant read back the same.
#[test]
fn function_terms_reading_outputs_match_pyfuzzylite() {
    let text = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/function_reads_outputs.fll")).unwrap();
    let m = fll(&text);
    let s = &m.systems[0];
    let reads: Vec<Vec<usize>> = (0..s.outputs.len()).map(|o| s.formula_reads(o)).collect();
    assert_eq!(reads, [vec![], vec![0], vec![0, 1], vec![0, 1, 2]]);
    assert!(s.reads_outputs(), "a rule reads `base is small`");
    assert_matches_pyfuzzylite("function_reads_outputs", 281, 5e-11);
    let fz_text = fuzzy_dsl::show::model_text(&m);
    assert!(
        fz_text.contains(r#"follow = function("base / 8 + x / 2")"#),
        "{fz_text}"
    );
    let csv =
        std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/function_reads_outputs.expected.csv")).unwrap();
    matches_csv(&fz(&fz_text).systems[0], &csv, 281, 5e-11);
    let exported = export(&m, Format::Fll).unwrap();
    assert!(
        exported.contains("term: gapped Function fabs(base - a) / 4"),
        "{exported}"
    );
    matches_csv(&fll(&exported).systems[0], &csv, 281, 5e-11);
    // FIS and FCL have neither state, chained rules nor outputs with their own operators:
    // fuzzylite's approximation without them.
    let plain = fz(r#"
system approximation {
    input v in [0, 10] {
        low  = triangle(0, 0, 5)
        mid  = triangle(0, 5, 10)
        high = triangle(5, 10, 10)
        all  = triangle(-1, 5, 11)
    }
    output fx in [-1, 1] default 0 {
        f1 = constant(0.84)
        f2 = constant(-0.19)
        f3 = constant(0.04)
    }
    output truth in [-1, 1] default 0 { fx = function("sin(v) / v") }
    output diff in [-1, 1] default 0 { d = function("abs(fx - truth)") }
    if v is low then fx is f1
    if v is mid then fx is f2
    if v is high then fx is f3
    if v is all then truth is fx, diff is d
}
"#);
    assert_eq!(plain.systems[0].formula_reads(2), [0, 1]);
    for format in [Format::Fis, Format::Fcl] {
        let text = export(&plain, format).unwrap();
        assert!(text.contains("fabs(fx - truth)"), "{text}");
        let (again, _) = load_as(format, "f", text.as_bytes(), exact()).unwrap_or_else(|e| panic!("{}", e.render()));
        same_outputs(&plain.systems[0], &again.systems[0], 300);
    }
    // A formula reading an output declared after its own is refused, located.
    let later = text.replace(
        "term: follow Function base / 8 + x / 2",
        "term: follow Function gap / 8 + x / 2",
    );
    let e = fll_err(&later);
    assert!(
        e.contains("a function term of `level` cannot read `gap`, declared after it (t.fll:42:"),
        "{e}"
    );
    assert!(e.contains("declare `gap` before `level`"), "{e}");
}

/// A Sugeno output whose only terms are Function terms is a Sugeno output (its rule
/// block's implication does not apply to it), as in fuzzylite's `approximation` example.
#[test]
fn an_output_of_function_terms_only_is_sugeno() {
    let text = "Engine: e\nInputVariable: v\n  range: 0 10\n  term: all Triangle -1 5 11\nOutputVariable: y\n  range: -1 1\n  aggregation: none\n  defuzzifier: WeightedAverage\n  default: nan\n  term: f Function sin(v) / v\nRuleBlock:\n  conjunction: Minimum\n  implication: Minimum\n  rule: if v is all then y is f\n";
    let m = fll(text);
    let y = evaluate(&m.systems[0], &[2.0]).unwrap()[0];
    assert_eq!(y, 2.0f64.sin() / 2.0);
}

/// Function terms written in `.fz` (`tests/data/fuzzylite/function_export.fz`), exported to
/// FLL in fuzzylite's dialect of formulas and evaluated there by pyfuzzylite 8.0.6
/// (`function_export.expected.csv`, the commands in the file's header): the `.fz` model and
/// its FLL export both agree within 1e-15 of the range on 281 points; the FIS and FCL
/// exports (fuzzylite's `'function',[...]` and `Function ...` forms) read back to the same
/// outputs; a function fuzzylite lacks is refused by name.
#[test]
fn function_terms_export_in_fuzzylites_dialect() {
    let dir = crate_dir().join("tests/data/fuzzylite");
    let m = fz(&std::fs::read_to_string(dir.join("function_export.fz")).unwrap());
    let csv = std::fs::read_to_string(dir.join("function_export.expected.csv")).unwrap();
    let worst = matches_csv(&m.systems[0], &csv, 281, 1e-15);
    eprintln!("function_export (.fz): worst difference {worst:.1e} of the range");
    let text = export(&m, Format::Fll).unwrap();
    assert!(
        text.contains("term: tail Function ((!neq(b, 0)) + (max(a, 2 * b) / 10)) - (fabs(b) ^ 0.5)"),
        "{text}"
    );
    let back = fll(&text);
    let worst = matches_csv(&back.systems[0], &csv, 281, 1e-15);
    eprintln!("function_export (FLL export): worst difference {worst:.1e} of the range");
    // (`default nan` is left out here: the FIS export writes it as a `% fz: default = NaN`
    // comment its importer does not read back, a limitation of its own.)
    let m = fz(&std::fs::read_to_string(dir.join("function_export.fz"))
        .unwrap()
        .replace("default nan", "default 0"));
    for format in [Format::Fis, Format::Fcl] {
        let text = export(&m, format).unwrap();
        assert!(text.contains("fmod((~exp(~(b ^ 2))) * cos(a / 3), 0.7)"), "{text}");
        let (again, _) = load_as(format, "f", text.as_bytes(), exact()).unwrap_or_else(|e| panic!("{}", e.render()));
        same_outputs(&m.systems[0], &again.systems[0], 300);
    }
    let hypot = std::fs::read_to_string(dir.join("function_export.fz"))
        .unwrap()
        .replace("max(a, 2 * b)", "hypot(a, 2 * b)");
    let e = export(&fz(&hypot), Format::Fll).unwrap_err().to_string();
    assert!(
        e.contains("the function term `tail` of `y`: fuzzylite has no `hypot`"),
        "{e}"
    );
}

/// Expression norms and hedges (fuzzylite's `NormFunction`, `HedgeFunction`) written in
/// `.fz` (`tests/data/fuzzylite/expression_norms.fz`: formula AND, OR, implication and
/// aggregations, two expression hedges, one of which gives strengths above 1) agree with
/// pyfuzzylite 8.0.6 on the same engine built by hand
/// (`tools/fuzzylite_expression_reference.py`, `expression_norms.expected.csv`) within 1e-9
/// of the range on 281 points (the exact centroid of `u` against fuzzylite's 10^6 samples;
/// `v`, sampled at 200 as fuzzylite, bit for bit up to rounding); FLL cannot write them, so
/// the export refuses them by name.
#[test]
fn expression_norms_and_hedges_match_pyfuzzylite() {
    let dir = crate_dir().join("tests/data/fuzzylite");
    let m = fz(&std::fs::read_to_string(dir.join("expression_norms.fz")).unwrap());
    let csv = std::fs::read_to_string(dir.join("expression_norms.expected.csv")).unwrap();
    let worst = matches_csv(&m.systems[0], &csv, 281, 1e-9);
    eprintln!("expression_norms: worst difference {worst:.1e} of the range");
    let e = export(&m, Format::Fll).unwrap_err().to_string();
    assert!(
        e.contains("the expression norm `function(\"a * b / (a + b - a * b + 0.000001)\")`"),
        "{e}"
    );
}

/// Expression hedges in conclusions (`then u is barely down`, fuzzylite's `HedgeFunction`
/// on a consequent: applied to the rule's strength, the last written first), chained with
/// built-in ones and `not`, on Mamdani outputs and a Sugeno one
/// (`tests/data/fuzzylite/conclusion_hedges.fz`), agree with pyfuzzylite 8.0.6 on the same
/// engine built by hand (`tools/fuzzylite_conclusion_hedges_reference.py`, which writes the
/// rules fuzzylite's way, each conclusion's hedges on top of the previous one's) within
/// 1e-12 of the range on 281 points; the rule under `not half` also shows fuzzylite's
/// `General` activation hedging a rule that does not fire (`not` of 0 is 1).
#[test]
fn conclusion_expression_hedges_match_pyfuzzylite() {
    let dir = crate_dir().join("tests/data/fuzzylite");
    let m = fz(&std::fs::read_to_string(dir.join("conclusion_hedges.fz")).unwrap());
    let s = &m.systems[0];
    assert!(
        s.rules
            .iter()
            .any(|r| r.consequents.iter().any(|c| c.hedges.first_function().is_some())),
        "the fixture has expression hedges in conclusions"
    );
    let csv = std::fs::read_to_string(dir.join("conclusion_hedges.expected.csv")).unwrap();
    let worst = matches_csv(s, &csv, 281, 1e-12);
    eprintln!("conclusion_hedges: worst difference {worst:.1e} of the range");
    for format in [Format::Fll, Format::Fis, Format::Fcl] {
        let e = export(&m, format).unwrap_err().to_string();
        assert!(e.contains("the expression hedge `barely`"), "{format:?}: {e}");
    }
    // The C emitter applies them in f64 and f32 (`tests/emit_c.rs` compares it on
    // `conclusion_hedges.fz`); fixed point refuses, naming the hedge.
    assert!(fuzzy_dsl::emit_c::emit_system(s, fuzzy_dsl::emit_c::Number::F64).is_ok());
    let Err(e) = fuzzy_dsl::emit_c::emit_system(s, fuzzy_dsl::emit_c::Number::Q15) else {
        panic!("fixed point refuses it")
    };
    let e = e.to_string();
    assert!(
        e.contains("the expression hedge `barely` in the conclusion of `if e is neg and de is neg then v is high, u is barely down`"),
        "{e}"
    );
    // A word before a conclusion's term that is no hedge is located; the next item after a
    // conclusion's term is not taken for a hedge.
    let src = std::fs::read_to_string(dir.join("conclusion_hedges.fz")).unwrap();
    let bad = src.replace("u is barely down", "u is hardly down");
    let e = fuzzy_dsl::load("c.fz", &bad).unwrap_err().to_string();
    assert!(e.contains("unknown hedge `hardly`"), "{e}");
    let next = src.replace(
        "\n}\n",
        "\n    rules extra {\n        if e is zero then v is low\n    }\n}\n",
    );
    let (again, _) = fuzzy_dsl::load("c.fz", &next).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(again.systems[0].rules.len(), 6);
}

/// Evaluate `sys` at every row of a pyfuzzylite CSV (the inputs, then every output) in row
/// order with one evaluator; assert every output within `tol` of its range (NaN equals NaN)
/// on `rows` rows, and return the worst difference.
fn matches_csv(sys: &System, csv: &str, rows: usize, tol: f64) -> f64 {
    let n = sys.inputs.len();
    let mut ev = fuzzy_dsl::interpret::Evaluator::new(sys);
    let mut worst: f64 = 0.0;
    let mut seen = 0;
    for line in csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        let got = ev.evaluate(&v[..n]).unwrap();
        for (o, out) in sys.outputs.iter().enumerate() {
            let range = out.var.universe.hi - out.var.universe.lo;
            let (g, w) = (got[o], v[n + o]);
            if g.is_nan() && w.is_nan() {
                continue;
            }
            worst = worst.max((g - w).abs() / range);
            assert!(
                (g - w).abs() <= tol * range,
                "at {:?}: `{}` is {g} in fz, {w} in pyfuzzylite",
                &v[..n],
                out.var.name
            );
        }
        seen += 1;
    }
    assert_eq!(seen, rows);
    worst
}

/// Evaluate `tests/data/fuzzylite/NAME.fll` at every row of `NAME.expected.csv` (written
/// by `tools/fuzzylite_reference.py`: the inputs, then every output), in row order with one
/// evaluator, and assert every output within `tol` of its range (NaN equals NaN) on `rows`
/// rows.
fn assert_matches_pyfuzzylite(name: &str, rows: usize, tol: f64) {
    let dir = crate_dir().join("tests/data/fuzzylite");
    let m = fll(&std::fs::read_to_string(dir.join(format!("{name}.fll"))).unwrap());
    let csv = std::fs::read_to_string(dir.join(format!("{name}.expected.csv"))).unwrap();
    let sys = &m.systems[0];
    let n = sys.inputs.len();
    let mut ev = fuzzy_dsl::interpret::Evaluator::new(sys);
    let mut seen = 0;
    let mut worst: f64 = 0.0;
    for line in csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        assert_eq!(v.len(), n + sys.outputs.len(), "{name}: {line}");
        let got = ev.evaluate(&v[..n]).unwrap();
        for (o, out) in sys.outputs.iter().enumerate() {
            let range = out.var.universe.hi - out.var.universe.lo;
            let want = v[n + o];
            if !(got[o].is_nan() && want.is_nan()) {
                worst = worst.max((got[o] - want).abs() / range);
            }
            assert!(
                (got[o] - want).abs() <= tol * range || (got[o].is_nan() && want.is_nan()),
                "{name} at {:?}: `{}` is {} in fz, {want} in pyfuzzylite",
                &v[..n],
                out.var.name,
                got[o]
            );
        }
        seen += 1;
    }
    assert_eq!(seen, rows);
    eprintln!("{name}: worst difference {worst:.1e} of the range");
}

/// `text` with the settings of one `tools/fuzzylite_variants.py` variant replaced (the
/// script's `apply`): `key: value` replaces every line with that key, `rule N: text` the N-th
/// rule.
fn apply_variant(text: &str, variant: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for setting in variant.split(';').map(str::trim).filter(|s| !s.is_empty()) {
        let (key, value) = setting.split_once(':').unwrap();
        let (key, value) = (key.trim(), value.trim());
        if let Some(n) = key.strip_prefix("rule ") {
            let n: usize = n.trim().parse().unwrap();
            let i = lines
                .iter()
                .enumerate()
                .filter(|(_, l)| l.trim_start().starts_with("rule:"))
                .nth(n - 1)
                .unwrap()
                .0;
            lines[i] = format!("  rule: {value}");
            continue;
        }
        let mut hit = false;
        for l in lines.iter_mut() {
            if l.trim_start().starts_with(&format!("{key}:")) {
                *l = format!("  {key}: {value}");
                hit = true;
            }
        }
        assert!(hit, "variant `{variant}`: no `{key}:` line");
    }
    lines.join("\n") + "\n"
}

/// Every variant of `tests/data/fuzzylite/NAME.fll` (its `.variants` file) against
/// pyfuzzylite 8.0.6's outputs in `NAME.expected.csv` (`python3 tools/fuzzylite_variants.py
/// ...`): imported with fuzzylite's sampling (`centroid(1000, midpoint)`), every point within
/// `sampled_tol` of the output range; imported exact, within `exact_tol` of the sampled
/// result for the variants not listed in `loose`; exported to FLL and read back with the same
/// operators (whose aggregates jump, so the midpoint rule
/// on 1000 samples is only within about a sample width of the exact centroid), and within
/// `loose_tol` for those. Returns the number of (variant, point) pairs compared.
fn variants_match_pyfuzzylite(name: &str, sampled_tol: f64, exact_tol: f64, loose: &[&str], loose_tol: f64) -> usize {
    let dir = crate_dir().join("tests/data/fuzzylite");
    let text = std::fs::read_to_string(dir.join(format!("{name}.fll"))).unwrap();
    let csv = std::fs::read_to_string(dir.join(format!("{name}.expected.csv"))).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|s| s.parse().unwrap()).collect())
        .collect();
    let sampled = ImportOptions { native_sampling: true };
    let mut compared = 0;
    for (k, variant) in header.iter().enumerate().skip(2) {
        let v = apply_variant(&text, variant);
        let s = fll_with(&v, sampled).unwrap_or_else(|e| panic!("{variant}: {e}")).0;
        let e = fll(&v);
        // Written back as FLL, read again: the same model.
        let again = fll(&export(&e, Format::Fll).unwrap());
        assert_eq!(again.systems[0].ops, e.systems[0].ops, "{variant}");
        assert_eq!(again.systems[0].rules.len(), e.systems[0].rules.len(), "{variant}");
        let (s, e) = (&s.systems[0], &e.systems[0]);
        let range = s.outputs[0].var.universe.hi - s.outputs[0].var.universe.lo;
        let tol = if loose.iter().any(|l| variant.contains(l)) {
            loose_tol
        } else {
            exact_tol
        };
        for row in &rows {
            let got = evaluate(s, &row[..2]).unwrap()[0];
            assert!(
                (got - row[k]).abs() <= sampled_tol * range,
                "{variant} at {:?}: fz {got}, pyfuzzylite {}",
                &row[..2],
                row[k]
            );
            let exact = evaluate(e, &row[..2]).unwrap()[0];
            assert!(
                (exact - got).abs() <= tol * range,
                "{variant} at {:?}: exact {exact}, sampled {got}",
                &row[..2]
            );
            compared += 1;
        }
    }
    compared
}

/// Every T-norm (as conjunction and implication) and S-norm (as disjunction and
/// aggregation) of fuzzylite on `tests/data/fuzzylite/norms.fll`: 16 variants × 281 points,
/// measured within 5.6e-15 of the output range of pyfuzzylite 8.0.6 with the same sampling
/// (1000 midpoints); the exact centroid within 5.0e-6 of that (the midpoint rule's error),
/// 5.3e-4 where the nilpotent norms make the aggregate jump.
#[test]
fn norms_match_pyfuzzylite() {
    assert_eq!(
        variants_match_pyfuzzylite("norms", 1e-14, 1e-5, &["Nilpotent"], 1e-3),
        16 * 281
    );
}

/// Every hedge of fuzzylite (`not`, `very`, `somewhat`, `extremely`, `seldom`, `any`), in
/// conditions and conclusions, on `tests/data/fuzzylite/hedges.fll` under 3 operator
/// variants × 281 points: measured within 2.5e-15 of the output range of pyfuzzylite 8.0.6
/// with the same sampling; the exact centroid within 1.3e-6 of that.
#[test]
fn hedges_match_pyfuzzylite() {
    assert_eq!(variants_match_pyfuzzylite("hedges", 1e-14, 1e-5, &[], 0.0), 3 * 281);
}

/// A term may be called `very` or `any` (a hedge word followed by `then`, `and`, ... is the
/// term), and `x is any` means fuzzylite's `any` only when `x` has no term so named.
#[test]
fn hedge_words_stay_usable_as_term_names() {
    let m = fz("system s {
    input x in [0, 1] { very = triangle(0, 0, 1)  any = triangle(0, 1, 1) }
    input z in [0, 1] = triangles(lo, hi)
    output y in [0, 1] default 0.5 = triangles(a, b)
    if x is very very and z is any then y is a
    if x is any or z is very lo then y is b
}");
    let s = &m.systems[0];
    assert_eq!(
        fuzzy_dsl::show::rule_text(s, &s.rules[0]),
        "if x is very very and z is any then y is a"
    );
    assert_eq!(
        s.rules[0].antecedent,
        Antecedent::And(vec![
            Antecedent::Hedge(Hedge::Very, Box::new(Antecedent::Is { input: 0, term: 0 })),
            Antecedent::Any { input: 1 },
        ])
    );
    // `x is any` is x's term `any` here.
    assert!(matches!(&s.rules[1].antecedent, Antecedent::Or(ps) if ps[0] == Antecedent::Is { input: 0, term: 1 }));
}

/// A `not` on a conclusion applies to the firing strength, as in fuzzylite: a rule that does
/// not fire concludes `not` its term with strength 1.
#[test]
fn a_negated_conclusion_fires_where_its_rule_does_not() {
    let m = fz("system s {
    input x in [0, 1] = triangles(lo, hi)
    output y in [0, 1] default 0.5 { a = triangle(0, 0, 0.5)  b = triangle(0.5, 1, 1) }
    if x is lo then y is not a
}");
    let s = &m.systems[0];
    // At x = 1 the rule's strength is 0: `not a` at 1, the centroid of `a`, 1/6.
    let y = evaluate(s, &[1.0]).unwrap()[0];
    assert!((y - 1.0 / 6.0).abs() < 1e-12, "{y}");
    // At x = 0 the strength is 1: `not a` at 0, nothing fires, the default.
    assert_eq!(evaluate(s, &[0.0]).unwrap()[0], 0.5);
}

/// Every activation method of fuzzylite (General, First, Last, Highest, Lowest,
/// Proportional, Threshold with `>=` and `<`) on `tests/data/fuzzylite/activation.fll`
/// (including a `not` conclusion, which a zero-strength rule chosen by `Threshold < 0.5`
/// fires at 1): 8 variants × 281 points, measured within 1.0e-14 of the output range of
/// pyfuzzylite 8.0.6 with the same sampling; the exact centroid within 3.1e-6 of that
/// (9.2e-5 for `Lowest`, whose weakest rules clip thin sets: the midpoint rule's error).
#[test]
fn activation_methods_match_pyfuzzylite() {
    assert_eq!(
        variants_match_pyfuzzylite("activation", 1e-13, 1e-5, &["Lowest"], 1e-3),
        8 * 281
    );
}

/// fuzzylite applies a conclusion's hedges to the strength the previous conclusion left
/// (`then y is very a and z is b`: `z` gets the `very` too, in C++ and pyfuzzylite alike);
/// the importer writes that out, and the exporter writes only what each conclusion adds.
#[test]
fn conclusion_hedges_carry_on_as_in_fuzzylite() {
    let text = MINI
        .replace("RuleBlock:", "OutputVariable: z\n  range: 0 1\n  defuzzifier: Centroid 100\n  default: 0\n  term: lo Triangle 0 0 1\nRuleBlock:")
        .replace("if x is hi then y is b", "if x is hi then y is very b and z is somewhat lo");
    let m = fll(&text);
    let s = &m.systems[0];
    let r = s.rules.iter().find(|r| r.consequents.len() == 2).unwrap();
    assert_eq!(
        fuzzy_dsl::show::rule_text(s, r),
        "if x is hi then y is very b, z is somewhat very lo"
    );
    let back = export(&m, Format::Fll).unwrap();
    assert!(back.contains("then y is very b and z is somewhat lo"), "{back}");
    // A later conclusion whose hedges do not end with the earlier one's cannot be written.
    let fz_text = "system s {
    input x in [0, 1] = triangles(lo, hi)
    output y in [0, 1] = triangles(a, b)
    output z in [0, 1] = triangles(a, b)
    if x is hi then y is very b, z is somewhat a
}";
    let e = export(&fz(fz_text), Format::Fll).unwrap_err().to_string();
    assert!(e.contains("on top of the previous conclusion's"), "{e}");
}

/// fuzzylite's `.fis` types that MATLAB lacks, read from the project's own files
/// (`tests/data/fis/valve_tsukamoto.fis`, `Type='tsukamoto'`; `tests/data/fis/tipper_hybrid.fis`,
/// `Type='hybrid'`, a Mamdani bisector output and a Sugeno output), against pyfuzzylite 8.0.6
/// on the engines they state (`tests/data/fuzzylite/fis_*.fll`, fuzzylite 6.0's own reading
/// of the files, the hybrid's Sugeno defuzzifier set by hand; CSVs from
/// `python3 tools/fuzzylite_reference.py`): 281 points each, Tsukamoto within 1e-15 of the
/// range, the hybrid within 2e-6 (measured 1.0e-6; pyfuzzylite's bisector on 10⁶ samples; fz's is exact).
/// Both export back to the same `.fis` type and the same model.
#[test]
fn fuzzylites_fis_types_match_pyfuzzylite() {
    let dir = crate_dir().join("tests/data");
    for (name, tol) in [("valve_tsukamoto", 1e-15), ("tipper_hybrid", 2e-6)] {
        let path = format!("tests/data/fis/{name}.fis");
        let bytes = std::fs::read(dir.join(format!("fis/{name}.fis"))).unwrap();
        let (m, warnings) = load_path(&path, &bytes, Default::default()).unwrap_or_else(|e| panic!("{e}"));
        let s = &m.systems[0];
        if name == "tipper_hybrid" {
            let w = warnings.render();
            assert!(
                w.contains("DefuzzMethod does not suit its Sugeno output `rating`"),
                "{w}"
            );
            assert_eq!(s.output_ops(0).defuzzifier, Defuzzifier::Bisector(None));
            assert_eq!(s.output_ops(1).defuzzifier, Defuzzifier::WeightedAverage);
        } else {
            assert!(warnings.items.is_empty(), "{warnings}");
            assert!(s.is_tsukamoto(0) && s.is_tsukamoto(1));
        }
        let csv = std::fs::read_to_string(dir.join(format!("fuzzylite/fis_{name}.expected.csv"))).unwrap();
        let worst = matches_csv(s, &csv, 281, tol);
        eprintln!("{name}: worst difference {worst:.1e} of the range");
        let text = export(&m, Format::Fis).unwrap();
        let kind = if name == "tipper_hybrid" { "hybrid" } else { "tsukamoto" };
        assert!(text.contains(&format!("Type='{kind}'")), "{text}");
        let back = load_as(Format::Fis, "back.fis", text.as_bytes(), Default::default())
            .unwrap()
            .0;
        assert_eq!(
            fuzzy_dsl::show::model_text(&back),
            fuzzy_dsl::show::model_text(&m),
            "{name}: the export reads back to the same model"
        );
    }
}

/// Mean of maximum over separate plateaus (`tests/data/fuzzylite/mean_of_maximum.fll`, the
/// project's own engine): the mean of the maximising set by length, against pyfuzzylite
/// 8.0.6's mean of maximising samples at 10⁶ samples (`python3 tools/fuzzylite_reference.py`),
/// 209 points within 2e-6 of the range; at `x = 0.5` the plateaus [1, 3] and [4.5, 9] give
/// (2 · 2 + 4.5 · 6.75) / 6.5 exactly.
#[test]
fn mean_of_maximum_matches_pyfuzzylite() {
    assert_matches_pyfuzzylite("mean_of_maximum", 209, 2e-6);
    let text = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/mean_of_maximum.fll")).unwrap();
    let m = fll(&text);
    let y = evaluate(&m.systems[0], &[0.5]).unwrap()[0];
    assert!((y - (2.0 * 2.0 + 4.5 * 6.75) / 6.5).abs() < 1e-14, "{y}");
}

/// fuzzylite's inverse Tsukamoto (`WeightedAverage TakagiSugeno`, `WeightedSum TakagiSugeno`
/// and `Automatic` on membership functions that are not Constant, Linear or Function: each
/// concluded term's grouped degree `w` gives `z = μ(w)`) is read as
/// `weighted_average(inverse_tsukamoto)` (`tests/data/fuzzylite/inverse_tsukamoto.fll`, our
/// own engine: triangle, gaussian, bell, ramp, trapezoid, cosine, s_shape, spike and
/// semi-ellipse terms under Maximum, none and AlgebraicSum grouping, hedged conclusions; reference values from
/// `python3 tools/fuzzylite_reference.py`): 281 points, measured within 3.3e-16 of the range.
/// The FLL export writes `TakagiSugeno` back and reads the same; `.fis` and FCL refuse it.
#[test]
fn inverse_tsukamoto_matches_pyfuzzylite() {
    let text = std::fs::read_to_string(crate_dir().join("tests/data/fuzzylite/inverse_tsukamoto.fll")).unwrap();
    let m = fll(&text);
    let s = &m.systems[0];
    assert!((0..3).all(|o| s.is_inverse_tsukamoto(o)));
    assert_matches_pyfuzzylite("inverse_tsukamoto", 281, 1e-12);
    // The hedged conclusions matter: their hedges apply to the terms' degrees.
    let unhedged = fll(&text
        .replace("auto is very b", "auto is b")
        .replace("somewhat peak", "peak"));
    let differs = points(s, 40).iter().any(|p| {
        let (a, b) = (evaluate(s, p).unwrap(), evaluate(&unhedged.systems[0], p).unwrap());
        (a[1] - b[1]).abs() > 1e-3 && (a[2] - b[2]).abs() > 1e-3
    });
    assert!(
        differs,
        "the fixture's hedged conclusions should change `total` and `auto`"
    );
    let back = export(&m, Format::Fll).unwrap();
    assert_eq!(back.matches("TakagiSugeno").count(), 3, "{back}");
    same_outputs(s, &fll(&back).systems[0], 300);
    let fz_text = fuzzy_dsl::show::model_text(&m);
    assert!(fz_text.contains("weighted_sum(inverse_tsukamoto)"), "{fz_text}");
    same_outputs(s, &fz(&fz_text).systems[0], 300);
    for f in [Format::Fis, Format::Fcl] {
        let e = export(&m, f).unwrap_err().to_string();
        assert!(e.contains("inverse Tsukamoto inference (output `avg`"), "{e}");
    }
    // Monotone terms under `TakagiSugeno` are inverse Tsukamoto too; under `Automatic` or
    // `Tsukamoto`, Tsukamoto's method.
    let ramps = text
        .replace("term: small Triangle 0.000 0.200 0.600", "term: small Ramp 0.000 0.600")
        .replace("term: wide Gaussian 0.700 0.200", "term: wide Sigmoid 0.500 10.000")
        .replace("term: bump Bell 0.500 0.300 2.000", "term: bump ZShape 0.200 0.700");
    assert!(fll(&ramps).systems[0].is_inverse_tsukamoto(0));
    let automatic = ramps.replace("WeightedAverage TakagiSugeno", "WeightedAverage Automatic");
    let a = &fll(&automatic).systems[0];
    assert!(a.is_tsukamoto(0) && !a.is_inverse_tsukamoto(0));
}
