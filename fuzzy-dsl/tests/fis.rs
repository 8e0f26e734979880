//! MATLAB `.fis` import and export through the public interop API.

use fuzzy_dsl::interop::{export, load_as, load_path, Format, ImportOptions};
use fuzzy_dsl::interpret::evaluate;
use fuzzy_dsl::model::*;
use std::path::PathBuf;

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn data(name: &str) -> (String, Vec<u8>) {
    let path = crate_dir().join("tests/data/fis").join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (format!("tests/data/fis/{name}"), bytes)
}

fn exact() -> ImportOptions {
    ImportOptions::default()
}

fn native() -> ImportOptions {
    ImportOptions { native_sampling: true }
}

/// Load a fixture; panic with the rendered diagnostics on error.
fn load_fixture(name: &str, options: ImportOptions) -> Model {
    let (path, bytes) = data(name);
    match load_path(&path, &bytes, options) {
        Ok((m, _warnings)) => m,
        Err(d) => panic!("{d}"),
    }
}

/// Import `.fis` text.
fn fis(text: &str) -> Result<Model, String> {
    load_as(Format::Fis, "t.fis", text.as_bytes(), exact())
        .map(|(m, _)| m)
        .map_err(|d| d.render())
}

/// Import `.fis` text that must fail; the rendered diagnostics.
fn fis_err(text: &str) -> String {
    match fis(text) {
        Ok(m) => panic!("expected an error, got {m:?}"),
        Err(e) => e,
    }
}

fn fz(text: &str) -> Model {
    fuzzy_dsl::load("t.fz", text).unwrap_or_else(|d| panic!("{d}")).0
}

/// The model with every span zeroed, tables dropped (a `.fis` file has single rules only),
/// every rule marked single and the operands of each and/or in input order (index
/// notation has no order of tests).
fn normalise(m: &Model) -> String {
    fn sort(a: &mut Antecedent) {
        let key = |a: &Antecedent| match a {
            Antecedent::Is { input, term } => (*input, *term),
            Antecedent::Not(inner) => match **inner {
                Antecedent::Is { input, term } => (input, term),
                _ => (usize::MAX, 0),
            },
            _ => (usize::MAX, 0),
        };
        match a {
            Antecedent::And(ps) | Antecedent::Or(ps) => {
                ps.iter_mut().for_each(sort);
                ps.sort_by_key(key);
            }
            Antecedent::Not(inner) | Antecedent::Hedge(_, inner) | Antecedent::HedgeFunction(_, inner) => sort(inner),
            Antecedent::Is { .. } | Antecedent::Output { .. } | Antecedent::Any { .. } => {}
        }
    }
    let mut m = strip(m);
    for s in &mut m.systems {
        s.tables.clear();
        for r in &mut s.rules {
            r.origin = RuleOrigin::Single;
            sort(&mut r.antecedent);
        }
    }
    format!("{m:?}")
}

/// As `tests/reference.rs`: spans differ between texts, everything else must be equal.
fn strip(m: &Model) -> Model {
    let mut m = m.clone();
    let zero = Span::default();
    for s in &mut m.systems {
        s.span = zero;
        for v in s.inputs.iter_mut().chain(s.outputs.iter_mut().map(|o| &mut o.var)) {
            v.span = zero;
            v.terms.iter_mut().for_each(|t| t.span = zero);
        }
        s.rules.iter_mut().for_each(|r| r.span = zero);
        s.tables.iter_mut().for_each(|t| t.span = zero);
    }
    m
}

fn strip_text(m: &Model) -> String {
    format!("{:?}", strip(m))
}

/// A one-input Mamdani system around `mfs` (MF lines of Input1 on [0, 10]) with one rule
/// per MF.
fn one_input(mfs: &[&str]) -> String {
    let mut s = String::from(
        "[System]\nName='t'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nAndMethod='min'\nOrMethod='max'\n\
         ImpMethod='min'\nAggMethod='max'\nDefuzzMethod='centroid'\n\n[Input1]\nName='x'\nRange=[0 10]\n",
    );
    for (k, mf) in mfs.iter().enumerate() {
        s.push_str(&format!("MF{}='m{}':{mf}\n", k + 1, k + 1));
    }
    s.push_str("\n[Output1]\nName='y'\nRange=[0 1]\nMF1='lo':'trimf',[0 0 1]\nMF2='hi':'trimf',[0 1 1]\n\n[Rules]\n");
    for k in 0..mfs.len() {
        s.push_str(&format!("{}, {} (1) : 1\n", k + 1, 1 + k % 2));
    }
    s
}

fn shapes_of(text: &str) -> Vec<Shape> {
    let m = fis(text).unwrap_or_else(|e| panic!("{e}"));
    m.systems[0].inputs[0].terms.iter().map(|t| t.shape.clone()).collect()
}

// ---- membership functions ---------------------------------------------------------------

#[test]
fn classic_mf_types_map_to_fz_shapes() {
    let shapes = shapes_of(&one_input(&[
        "'trimf',[0 2 4]",
        "'trapmf',[1 2 3 4]",
        "'gaussmf',[1.5 5]",
        "'gbellmf',[2 4 6]",
        "'sigmf',[-3 7]",
    ]));
    assert_eq!(
        shapes,
        vec![
            Shape::Triangle { a: 0.0, b: 2.0, c: 4.0 },
            Shape::Trapezoid {
                a: 1.0,
                b: 2.0,
                c: 3.0,
                d: 4.0
            },
            Shape::Gaussian { mean: 5.0, sigma: 1.5 },
            Shape::Bell { a: 2.0, b: 4.0, c: 6.0 },
            Shape::Sigmoid {
                slope: -3.0,
                center: 7.0
            },
        ]
    );
}

#[test]
fn extended_mf_types_map_to_fz_shapes() {
    let shapes = shapes_of(&one_input(&[
        "'gauss2mf',[1 3 2 6]",
        "'dsigmf',[5 2 5 7]",
        "'psigmf',[2 3 -5 8]",
        "'pimf',[1 4 5 10]",
        "'smf',[1 8]",
        "'zmf',[3 7]",
        "'linsmf',[2 6]",
        "'linzmf',[4 9]",
    ]));
    assert_eq!(
        shapes,
        vec![
            Shape::Gauss2 {
                mean1: 3.0,
                sigma1: 1.0,
                mean2: 6.0,
                sigma2: 2.0
            },
            Shape::DiffSigmoid {
                slope1: 5.0,
                center1: 2.0,
                slope2: 5.0,
                center2: 7.0
            },
            Shape::ProdSigmoid {
                slope1: 2.0,
                center1: 3.0,
                slope2: -5.0,
                center2: 8.0
            },
            Shape::PiShape {
                a: 1.0,
                b: 4.0,
                c: 5.0,
                d: 10.0
            },
            Shape::SShape { a: 1.0, b: 8.0 },
            Shape::ZShape { a: 3.0, b: 7.0 },
            Shape::Points {
                points: vec![(2.0, 0.0), (6.0, 1.0)]
            },
            Shape::Points {
                points: vec![(4.0, 1.0), (9.0, 0.0)]
            },
        ]
    );
}

#[test]
fn sugeno_constant_and_linear_outputs() {
    let m = load_fixture("tipper_sugeno.fis", exact());
    let s = &m.systems[0];
    assert!(s.is_sugeno());
    assert_eq!(
        s.outputs[0]
            .var
            .terms
            .iter()
            .map(|t| t.shape.clone())
            .collect::<Vec<_>>(),
        vec![
            Shape::Constant { c: 5.0 },
            Shape::Linear {
                coeffs: vec![0.5, 0.5, 10.0]
            },
            Shape::Constant { c: 25.0 },
        ]
    );
    assert_eq!(s.ops.and, AndOp::Product);
    assert_eq!(s.ops.or, OrOp::ProbSum);
    assert_eq!(s.ops.defuzzifier, Defuzzifier::WeightedAverage);
    assert_eq!(s.rules[2].weight, 0.5);
    // Service 5, food 5: only `good` (1) and a trace of poor/excellent fire.
    let gauss = |x: f64, c: f64| (-(x - c).powi(2) / (2.0 * 1.5 * 1.5)).exp();
    let (s_in, f_in) = (3.0, 8.0);
    let w1 = gauss(s_in, 0.0); // or with rancid(8) = 0
    let w2 = gauss(s_in, 5.0);
    let delicious = 0.5; // trapmf [7 9 10 10] at 8
    let w3 = 0.5 * (gauss(s_in, 10.0) + delicious - gauss(s_in, 10.0) * delicious);
    let z2 = 0.5 * s_in + 0.5 * f_in + 10.0;
    let want = (w1 * 5.0 + w2 * z2 + w3 * 25.0) / (w1 + w2 + w3);
    let got = evaluate(s, &[s_in, f_in]).unwrap()[0];
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
}

#[test]
fn wtsum_and_operator_names() {
    let text = std::str::from_utf8(&data("tipper_sugeno.fis").1)
        .unwrap()
        .replace("'wtaver'", "'wtsum'");
    assert_eq!(fis(&text).unwrap().systems[0].ops.defuzzifier, Defuzzifier::WeightedSum);
    let base = std::str::from_utf8(&data("tipper.fis").1).unwrap().to_string();
    for (from, to, check) in [
        ("AndMethod='min'", "AndMethod='prod'", "and"),
        ("OrMethod='max'", "OrMethod='probor'", "or"),
        ("ImpMethod='min'", "ImpMethod='prod'", "imp"),
        ("AggMethod='max'", "AggMethod='sum'", "sum"),
        ("AggMethod='max'", "AggMethod='probor'", "probor"),
    ] {
        let ops = fis(&base.replace(from, to)).unwrap().systems[0].ops;
        let ok = match check {
            "and" => ops.and == AndOp::Product,
            "or" => ops.or == OrOp::ProbSum,
            "imp" => ops.implication == Implication::Product,
            "sum" => ops.aggregation == Aggregation::Sum,
            _ => ops.aggregation == Aggregation::ProbSum,
        };
        assert!(ok, "{to}: {ops:?}");
    }
}

#[test]
fn defuzzifiers_exact_and_native() {
    let base = std::str::from_utf8(&data("tipper.fis").1).unwrap().to_string();
    let linspace = Some(Sampling {
        n: 101,
        grid: Grid::Linspace,
    });
    for (name, exact_d, native_d) in [
        ("centroid", Defuzzifier::Centroid(None), Defuzzifier::Centroid(linspace)),
        ("bisector", Defuzzifier::Bisector(None), Defuzzifier::Bisector(linspace)),
        (
            "mom",
            Defuzzifier::MeanOfMaximum(None),
            Defuzzifier::MeanOfMaximum(linspace),
        ),
        (
            "som",
            Defuzzifier::SmallestOfMaximum(None),
            Defuzzifier::SmallestOfMaximum(linspace),
        ),
        (
            "lom",
            Defuzzifier::LargestOfMaximum(None),
            Defuzzifier::LargestOfMaximum(linspace),
        ),
    ] {
        let text = base.replace("'centroid'", &format!("'{name}'"));
        let e = load_as(Format::Fis, "t.fis", text.as_bytes(), exact()).unwrap().0;
        let n = load_as(Format::Fis, "t.fis", text.as_bytes(), native()).unwrap().0;
        assert_eq!(e.systems[0].ops.defuzzifier, exact_d);
        assert_eq!(n.systems[0].ops.defuzzifier, native_d);
    }
}

// ---- the tipper -------------------------------------------------------------------------

fn gauss(x: f64, sigma: f64, c: f64) -> f64 {
    (-(x - c).powi(2) / (2.0 * sigma * sigma)).exp()
}

fn trap(x: f64, a: f64, b: f64, c: f64, d: f64) -> f64 {
    if x < a || x > d {
        0.0
    } else if (b..=c).contains(&x) {
        1.0
    } else if x < b {
        (x - a) / (b - a)
    } else {
        (d - x) / (d - c)
    }
}

/// The tipper by hand: the aggregated output set, and its centroid on `n` points of
/// `ys(i)`.
fn tipper_by_hand(service: f64, food: f64, n: usize, ys: impl Fn(usize) -> f64) -> f64 {
    let w1 = gauss(service, 1.5, 0.0).max(trap(food, 0.0, 0.0, 1.0, 3.0));
    let w2 = gauss(service, 1.5, 5.0);
    let w3 = gauss(service, 1.5, 10.0).max(trap(food, 7.0, 9.0, 10.0, 10.0));
    let tri = |y: f64, a: f64, b: f64, c: f64| trap(y, a, b, b, c);
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..n {
        let y = ys(i);
        let mu = w1
            .min(tri(y, 0.0, 5.0, 10.0))
            .max(w2.min(tri(y, 10.0, 15.0, 20.0)))
            .max(w3.min(tri(y, 20.0, 25.0, 30.0)));
        num += y * mu;
        den += mu;
    }
    num / den
}

#[test]
fn tipper_evaluates_like_the_definition() {
    let m = load_fixture("tipper.fis", exact());
    let s = m.system("tipper").expect("system tipper");
    assert_eq!(
        s.inputs.iter().map(|v| v.name.as_str()).collect::<Vec<_>>(),
        ["service", "food"]
    );
    assert_eq!(s.outputs[0].default, 15.0, "midpoint of [0, 30]");
    assert_eq!(s.rules.len(), 3);
    assert_eq!(
        fuzzy_dsl::show::rule_text(s, &s.rules[0]),
        "if service is poor or food is rancid then tip is cheap"
    );
    assert_eq!(
        fuzzy_dsl::show::rule_text(s, &s.rules[1]),
        "if service is good then tip is average"
    );
    assert!((evaluate(s, &[5.0, 5.0]).unwrap()[0] - 15.0).abs() < 1e-12);
    // Exact centroid against a fine midpoint rule.
    let n = 300_000;
    for (sv, fd) in [(1.0, 2.0), (2.0, 1.0), (3.0, 5.0), (8.0, 9.0), (0.0, 10.0), (7.3, 4.1)] {
        let got = evaluate(s, &[sv, fd]).unwrap()[0];
        let want = tipper_by_hand(sv, fd, n, |i| 30.0 * (i as f64 + 0.5) / n as f64);
        assert!((got - want).abs() < 1e-6, "tip({sv}, {fd}) = {got}, by hand {want}");
    }
}

/// With MATLAB's own sampling the tipper gives MATLAB's documented numbers
/// (`evalfis(fis, [1 2])` = 5.5586, `[2 1]` = 7.0169, `[3 5]` = 12.2184).
#[test]
fn tipper_native_sampling_matches_matlab() {
    let m = load_fixture("tipper.fis", native());
    let s = &m.systems[0];
    for (sv, fd, matlab) in [(1.0, 2.0, 5.5586), (2.0, 1.0, 7.0169), (3.0, 5.0, 12.2184)] {
        let got = evaluate(s, &[sv, fd]).unwrap()[0];
        let by_hand = tipper_by_hand(sv, fd, 101, |i| 30.0 * i as f64 / 100.0);
        assert!(
            (got - by_hand).abs() < 1e-12,
            "tip({sv}, {fd}) = {got}, by hand {by_hand}"
        );
        assert!((got - matlab).abs() < 5e-5, "tip({sv}, {fd}) = {got}, MATLAB {matlab}");
    }
}

// ---- quirks -----------------------------------------------------------------------------

#[test]
fn quirks_file_equals_its_fz_translation() {
    let m = load_fixture("quirks.fis", exact());
    let want = fz(r"
system Tip_Calculator__v2_ {
    input service in [0, 10] {
        poor = triangle(0, 0, 5)
        good = triangle(0, 5, 10)
        excellent = triangle(5, 10, 10)
    }
    input food_quality in [0, 10] {
        rancid = trapezoid(-0, 0, 1, 3)
        de_licious = trapezoid(7, 9, 10, 10)
    }
    output tip in [0, 30] {
        low = triangle(0, 0, 15)
        medium = triangle(0, 15, 30)
        high = triangle(15, 30, 30)
    }
    and = product
    or = probor
    implication = product
    aggregation = sum
    defuzzifier = bisector
    if service is poor or food_quality is rancid then tip is low
    if service is good then tip is medium with 0.5
    if service is excellent and food_quality is not rancid then tip is high
    if service is poor and food_quality is de_licious then tip is medium
}
");
    assert_eq!(strip_text(&m), strip_text(&want));
    // `-0` stays negative zero, as written.
    let rancid = &m.systems[0].inputs[1].terms[0].shape;
    assert!(matches!(rancid, Shape::Trapezoid { a, .. } if a.to_bits() == (-0.0f64).to_bits()));
}

#[test]
fn crlf_spans_point_at_the_text() {
    // A checker error in a CRLF file still shows the right line and column.
    let (_, bytes) = data("quirks.fis");
    let text = String::from_utf8(bytes).unwrap().replace("[0 0 5]", "[5 0 0]");
    let e = load_as(Format::Fis, "q.fis", text.as_bytes(), exact())
        .unwrap_err()
        .render();
    assert!(e.contains("the points of `poor` are out of order"), "{e}");
    assert!(e.contains("--> q.fis:28:21"), "{e}");
    assert!(e.contains("28 | MF1='poor':'trimf',[5 0 0]\n"), "{e}");
}

#[test]
fn names_are_sanitised() {
    let text = one_input(&["'trimf',[0 0 10]", "'trimf',[0 10 10]"])
        .replace("Name='t'", "Name='2 fast'")
        .replace("Name='x'", "Name='type'")
        .replace("'m1'", "'very low!'");
    let m = fis(&text).unwrap();
    let s = &m.systems[0];
    assert_eq!(s.name, "_2_fast");
    assert_eq!(s.inputs[0].name, "type_");
    assert_eq!(s.inputs[0].terms[0].name, "very_low_");
}

#[test]
fn quoted_percent_and_doubled_quotes() {
    let text = one_input(&["'trimf',[0 0 10]", "'trimf',[0 10 10]"])
        .replace("'m1'", "'50% off'")
        .replace("'m2'", "'it''s # full'");
    let m = fis(&text).unwrap();
    let names: Vec<&str> = m.systems[0].inputs[0].terms.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["_50__off", "it_s___full"]);
}

// ---- located errors ---------------------------------------------------------------------

#[test]
fn bad_mf_type_is_located() {
    let text = one_input(&["'trimf',[0 0 10]", "'mymf',[0 10 10]"]);
    let e = fis_err(&text);
    assert!(
        e.contains("error: the membership function type `mymf` is not supported"),
        "{e}"
    );
    assert!(e.contains("--> t.fis:16:11\n"), "{e}");
    assert!(
        e.contains("   | MF2='m2':'mymf',[0 10 10]\n") || e.contains("16 | MF2='m2':'mymf',[0 10 10]\n"),
        "{e}"
    );
    assert!(e.contains("          ^^^^ not supported"), "{e}");
}

#[test]
fn wrong_counts_are_located() {
    let base = std::str::from_utf8(&data("tipper.fis").1).unwrap().to_string();
    let e = fis_err(&base.replace("NumMFs=2", "NumMFs=3"));
    assert!(e.contains("NumMFs is 3, but the section has 2 MF lines"), "{e}");
    assert!(e.contains("--> t.fis:25:8"), "{e}");
    let e = fis_err(&base.replace("NumInputs=2", "NumInputs=3"));
    assert!(
        e.contains("NumInputs is 3, but the file has 2 [InputN] sections"),
        "{e}"
    );
    assert!(e.contains("--> t.fis:5:11"), "{e}");
    let e = fis_err(&base.replace("NumRules=3", "NumRules=4"));
    assert!(e.contains("NumRules is 4, but [Rules] has 3 rules"), "{e}");
    assert!(e.contains("--> t.fis:7:10"), "{e}");
    let e = fis_err(&base.replace("[0 0 1 3]", "[0 0 1]"));
    assert!(e.contains("`trapmf` takes 4 parameters, got 3"), "{e}");
    assert!(e.contains("--> t.fis:26:24"), "{e}");
}

#[test]
fn bad_rule_lines_are_located() {
    let base = std::str::from_utf8(&data("tipper.fis").1).unwrap().to_string();
    // Too many input indices.
    let e = fis_err(&base.replace("2 0, 2 (1) : 1", "2 0 1, 2 (1) : 1"));
    assert!(e.contains("the rule has 3 input indices; the system needs 2"), "{e}");
    assert!(e.contains("--> t.fis:39:1"), "{e}");
    // A term index out of range.
    let e = fis_err(&base.replace("3 2, 3 (1) : 2", "3 4, 3 (1) : 2"));
    assert!(e.contains("input 2 (`food`) has no term 4"), "{e}");
    assert!(e.contains("--> t.fis:40:3"), "{e}");
    // Garbage.
    let e = fis_err(&base.replace("3 2, 3 (1) : 2", "3 2, 3 (1) : x"));
    assert!(e.contains("`x` is not a number"), "{e}");
    assert!(e.contains("--> t.fis:40:14"), "{e}");
    let e = fis_err(&base.replace("3 2, 3 (1) : 2", "3 2, 3 : 2"));
    assert!(e.contains("`3 2, 3 : 2` is not a rule"), "{e}");
    // A bad connective.
    let e = fis_err(&base.replace("3 2, 3 (1) : 2", "3 2, 3 (1) : 3"));
    assert!(e.contains("connective `3` is not 1 (and) or 2 (or)"), "{e}");
}

#[test]
fn negated_consequent_is_refused() {
    let base = std::str::from_utf8(&data("tipper.fis").1).unwrap().to_string();
    let e = fis_err(&base.replace("2 0, 2 (1) : 1", "2 0, -2 (1) : 1"));
    assert!(e.contains("error: a negated consequent is not supported"), "{e}");
    assert!(e.contains("--> t.fis:39:6"), "{e}");
    assert!(
        e.contains("39 | 2 0, -2 (1) : 1\n   |      ^^ NOT in a conclusion"),
        "{e}"
    );
}

#[test]
fn unsupported_constructs_are_refused() {
    let base = std::str::from_utf8(&data("tipper.fis").1).unwrap().to_string();
    let cases = [
        (
            "Type='mamdani'",
            "Type='mamdanitype2'",
            "the system type `mamdanitype2` is not supported",
        ),
        (
            "AndMethod='min'",
            "AndMethod='myand'",
            "AndMethod `myand` is not supported",
        ),
        (
            "DefuzzMethod='centroid'",
            "DefuzzMethod='mydefuzz'",
            "DefuzzMethod `mydefuzz` is not supported",
        ),
        ("Version=2.0", "DisN=101", "the key `DisN` is not supported"),
        (
            "DefuzzMethod='centroid'",
            "DefuzzMethod='wtaver'",
            "does not suit a Mamdani system",
        ),
        (
            "MF1='cheap':'trimf',[0 5 10]",
            "MF1='cheap':'constant',[5]",
            "is a Sugeno output type",
        ),
        ("2 0, 2 (1) : 1", "0 0, 2 (1) : 1", "has no condition"),
        ("2 0, 2 (1) : 1", "2 0, 0 (1) : 1", "concludes nothing"),
        ("2 0, 2 (1) : 1", "2.5 0, 2 (1) : 1", "is not a whole term index"),
        ("[Input2]", "[Input3]", "[Input3] without [Input2]"),
        ("[Rules]", "[Regeln]", "unknown section `[Regeln]`"),
        ("Range=[0 30]", "Range=[0 30 40]", "Range needs 2 numbers, got 3"),
        ("Name='tip'", "Name=tip", "Name must be a quoted string"),
        ("Range=[0 10]", "Range=[0 1O]", "`1O` is not a number"),
    ];
    for (from, to, msg) in cases {
        let text = base.replacen(from, to, 1);
        let e = fis_err(&text);
        assert!(e.contains(msg), "{to}: {e}");
        assert!(e.contains("--> t.fis:"), "{e}");
    }
    // The checker's own errors point at the .fis text too.
    let e = fis_err(&base.replace("[1.5 5]", "[-1.5 5]"));
    assert!(
        e.contains("degenerate shape for `good`") && e.contains("--> t.fis:19:23"),
        "{e}"
    );
}

// ---- export and round trips -------------------------------------------------------------

fn paper() -> Model {
    let path = crate_dir().join("../rules/self_tuning.fz");
    let text = std::fs::read_to_string(path).unwrap();
    fz(&text)
}

#[test]
fn self_tuning_round_trips_through_fis() {
    let model = paper();
    let text = export(&model, Format::Fis).unwrap();
    assert!(text.contains("NumRules=98\n"), "{text}");
    assert!(
        text.contains("% fz: default = 0\n"),
        "alpha's default is not the midpoint:\n{text}"
    );
    let (again, _) =
        load_as(Format::Fis, "self_tuning.fis", text.as_bytes(), exact()).unwrap_or_else(|d| panic!("{d}"));
    assert_eq!(normalise(&model), normalise(&again));
    // Identical outputs on a few thousand points (inside and outside the universes).
    let (a, b) = (&model.systems[0], &again.systems[0]);
    let mut seed = 0x2545_F491_4F6C_DD1D_u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.4 - 1.2
    };
    for _ in 0..3000 {
        let x = [next(), next()];
        assert_eq!(evaluate(a, &x).unwrap(), evaluate(b, &x).unwrap(), "at {x:?}");
    }
    // Exporting the imported model gives the same text.
    assert_eq!(export(&again, Format::Fis).unwrap(), text);
}

#[test]
fn fis_to_fz_text_round_trips() {
    for name in ["tipper.fis", "tipper_sugeno.fis", "quirks.fis"] {
        for options in [exact(), native()] {
            let m = load_fixture(name, options);
            let text = fuzzy_dsl::show::model_text(&m);
            let again = fz(&text);
            assert_eq!(strip_text(&m), strip_text(&again), "{name}:\n{text}");
        }
    }
}

#[test]
fn fis_export_round_trips_every_fixture() {
    for name in ["tipper.fis", "tipper_sugeno.fis", "quirks.fis"] {
        let m = load_fixture(name, exact());
        let text = export(&m, Format::Fis).unwrap();
        let (again, _) = load_as(Format::Fis, "again.fis", text.as_bytes(), exact()).unwrap_or_else(|d| panic!("{d}"));
        assert_eq!(normalise(&m), normalise(&again), "{name}:\n{text}");
    }
    // The tipper's export reads like MATLAB's own file.
    let m = load_fixture("tipper.fis", exact());
    let text = export(&m, Format::Fis).unwrap();
    let original = String::from_utf8(data("tipper.fis").1).unwrap();
    assert_eq!(text, original);
}

#[test]
fn every_shape_exports_and_reads_back() {
    let m = fz(r"
system shapes {
    input x in [0, 10] {
        a = triangle(0, 2, 4)
        b = trapezoid(1, 2, 3, 4)
        c = gaussian(5, 1.5)
        d = bell(2, 4, 6)
        e = sigmoid(-3, 7)
        f = gauss2(3, 1, 6, 2)
        g = dsigmoid(5, 2, 5, 7)
        h = psigmoid(2, 3, -5, 8)
        i = pi_shape(1, 4, 5, 10)
        j = s_shape(1, 8)
        k = z_shape(3, 7)
        l = points(2, 0, 6, 1)
        m = points(4, 1, 9, 0)
    }
    output y in [0, 1] = triangles(lo, hi)
    aggregation = probor
    defuzzifier = centroid(101, linspace)
    if x is a then y is lo
    if x is b then y is hi
    if x is c then y is lo
    if x is d then y is hi
    if x is e then y is lo
    if x is f then y is hi
    if x is not g then y is lo with 0.25
    if x is h then y is hi with 0.75
    if x is i then y is lo
    if x is j then y is hi with 0.5
    if x is k then y is lo with 0.5
    if x is l then y is hi
    if x is m then y is lo with 0.125
}
");
    let text = export(&m, Format::Fis).unwrap();
    for mf in [
        "'gauss2mf',[1 3 2 6]",
        "'dsigmf',[5 2 5 7]",
        "'psigmf',[2 3 -5 8]",
        "'pimf',[1 4 5 10]",
        "'smf',[1 8]",
        "'zmf',[3 7]",
        "'linsmf',[2 6]",
        "'linzmf',[4 9]",
        "'gaussmf',[1.5 5]",
        "'gbellmf',[2 4 6]",
        "'sigmf',[-3 7]",
    ] {
        assert!(text.contains(mf), "{mf} in\n{text}");
    }
    assert!(text.contains("AggMethod='probor'"), "{text}");
    assert!(text.contains("\n-7, 1 (0.25) : 1\n"), "{text}");
    let (again, _) = load_as(Format::Fis, "s.fis", text.as_bytes(), native()).unwrap_or_else(|d| panic!("{d}"));
    assert_eq!(normalise(&m), normalise(&again));
}

#[test]
fn export_refuses_what_fis_cannot_say() {
    let base = "system s {
    input x in [0, 10] = triangles(lo, mid, hi)
    input z in [0, 10] = triangles(lo, hi)
    output y in [0, 1] = triangles(lo, hi)
    RULES
}";
    let cases = [
        (
            "if x is lo then y is lo",
            "aggregation = bounded_sum",
            "bounded_sum aggregation",
        ),
        (
            "if x is lo then y is lo",
            "defuzzifier = centroid(100)",
            "the defuzzifier `centroid(100)`",
        ),
        (
            "if x is lo and z is hi then y is lo",
            "and = einstein_product",
            "einstein_product and (MATLAB's and is min or prod; .fll has it)",
        ),
        (
            "if x is lo or z is hi then y is lo",
            "or = hamacher_sum",
            "hamacher_sum or",
        ),
        (
            "if x is lo then y is lo",
            "implication = drastic_product",
            "drastic_product implication",
        ),
        (
            "if x is lo then y is lo",
            "activation = highest(2)",
            "`activation = highest(2)` (MATLAB fires every rule; .fll has it)",
        ),
        (
            "if x is very lo then y is lo",
            "",
            "the rule `if x is very lo then y is lo` (MATLAB has no hedges; .fll has them)",
        ),
        (
            "if x is lo and (x is mid or z is hi) then y is lo",
            "",
            "the rule `if x is lo and (x is mid or z is hi) then y is lo`",
        ),
        (
            "if x is lo and x is mid then y is lo",
            "",
            "the rule `if x is lo and x is mid then y is lo`",
        ),
        (
            "if not (x is lo and z is hi) then y is lo",
            "",
            "the rule `if not (x is lo and z is hi)",
        ),
        ("if x is lo then y is lo", "", ""),
    ];
    for (rule, setting, msg) in cases {
        let m = fz(&base.replace("RULES", &format!("{setting}\n    {rule}")));
        match export(&m, Format::Fis) {
            Ok(text) => assert!(msg.is_empty(), "{rule} / {setting}: expected a refusal, got\n{text}"),
            Err(e) => {
                assert!(!msg.is_empty(), "{rule}: {e}");
                assert!(e.to_string().contains(msg), "{e}");
                assert!(e.to_string().starts_with("FIS cannot express"), "{e}");
            }
        }
    }
    // Points that are not linsmf/linzmf go out as fuzzylite's `discretemf` and come back.
    let m = fz("system s {
    input x in [0, 10] { a = points(0, 0, 5, 1, 10, 0) }
    output y in [0, 1] = triangles(lo, hi)
    if x is a then y is hi
}");
    let text = export(&m, Format::Fis).expect("points export as discretemf");
    assert!(text.contains("'a':'discretemf',[0 0 5 1 10 0]"), "{text}");
    let back = fuzzy_dsl::interop::load_as(Format::Fis, "s.fis", text.as_bytes(), Default::default())
        .expect("reads back")
        .0;
    assert_eq!(
        back.systems[0].inputs[0].terms[0].shape,
        m.systems[0].inputs[0].terms[0].shape
    );
    // Two systems in one file.
    let two = fz(&format!(
        "{}\n{}",
        base.replace("RULES", "if x is lo then y is lo"),
        base.replace("system s", "system t")
            .replace("RULES", "if x is lo then y is lo")
    ));
    let e = export(&two, Format::Fis).unwrap_err().to_string();
    assert!(e.contains("2 systems in one file"), "{e}");
    assert!(fuzzy_dsl::interop::fis::export_system(&two.systems[1]).is_ok());
}

/// fuzzylite 6.0's `.fis` dialect: `binarymf` lines without the type's closing quote and with
/// an infinite direction, and two terms with one name (MATLAB's juggler). Both are read with
/// a located warning; the rules keep referring to terms by number, so the renamed duplicate
/// keeps its own conclusion.
#[test]
fn fuzzylites_binarymf_lines_and_duplicate_names_are_read_with_warnings() {
    let text = "[System]\nName='b'\nType='sugeno'\nNumInputs=1\nNumOutputs=1\nNumRules=2\nAndMethod='min'\nOrMethod='max'\nImpMethod='prod'\nAggMethod='sum'\nDefuzzMethod='wtaver'\n\n[Input1]\nName='x'\nRange=[0 1]\nNumMFs=2\nMF1='low':'binarymf,[0.5 -inf]\nMF2='high':'binarymf,[0.5 inf]\n\n[Output1]\nName='y'\nRange=[0 10]\nNumMFs=2\nMF1='z':'constant',[2]\nMF2='z':'constant',[8]\n\n[Rules]\n1, 1 (1) : 1\n2, 2 (1) : 1\n";
    let (m, warnings) = load_as(Format::Fis, "t.fis", text.as_bytes(), exact()).expect("imports");
    let w = warnings.render();
    assert!(w.contains("the type `binarymf` has no closing quote"), "{w}");
    assert!(w.contains("t.fis:17:"), "located on the first binarymf line: {w}");
    assert!(w.contains("a second term named `z`, read as `z_2`"), "{w}");
    let s = &m.systems[0];
    assert_eq!(
        s.inputs[0].terms[0].shape,
        Shape::Binary {
            start: 0.5,
            direction: -0.5
        },
        "-inf read as start - 1"
    );
    assert_eq!(evaluate(s, &[0.25]).unwrap(), vec![2.0]);
    assert_eq!(
        evaluate(s, &[0.75]).unwrap(),
        vec![8.0],
        "rule 2 concludes the second `z`"
    );
    // At the step both hold (x <= 0.5 and x >= 0.5).
    assert_eq!(evaluate(s, &[0.5]).unwrap(), vec![5.0]);
}

/// fuzzylite's `.fis` exporter names the norms MATLAB lacks by their `.fz` names
/// (`AndMethod='einstein_product'`); they are read.
#[test]
fn fuzzylite_norm_names_are_read() {
    let (_, bytes) = data("tipper.fis");
    let text = String::from_utf8(bytes).unwrap();
    for (from, to, want) in [
        (
            "AndMethod='min'",
            "AndMethod='einstein_product'",
            "and = einstein_product",
        ),
        (
            "OrMethod='max'",
            "OrMethod='nilpotent_maximum'",
            "or = nilpotent_maximum",
        ),
        (
            "ImpMethod='min'",
            "ImpMethod='hamacher_product'",
            "implication = hamacher_product",
        ),
        (
            "AggMethod='max'",
            "AggMethod='normalized_sum'",
            "aggregation = normalized_sum",
        ),
        ("AggMethod='max'", "AggMethod='sum'", "aggregation = sum"),
    ] {
        let changed = text.replace(from, to);
        assert_ne!(changed, text, "{from}");
        let m = fis(&changed).unwrap_or_else(|e| panic!("{to}: {e}"));
        let shown = fuzzy_dsl::show::model_text(&m);
        assert!(shown.contains(want), "{to}: want {want} in\n{shown}");
    }
}

/// fuzzylite's `.fis` exporter writes hedges as the fraction of a term index (`.2` very,
/// `.3` extremely, `.05` somewhat, `.01` seldom, `.4` very very, `.99` any, `0.99` alone
/// `VAR is any`; the sign is `not`); they are read, and a conclusion's hedges carry on to the next as fuzzylite reads
/// them.
#[test]
fn fuzzylite_hedge_codes_are_read() {
    let (_, bytes) = data("tipper.fis");
    let text = String::from_utf8(bytes).unwrap();
    for (from, to, want) in [
        (
            "1 1, 1 (1) : 2",
            "-1.3 1.2, 1 (1) : 2",
            "if service is not extremely poor or food is very rancid then tip is cheap",
        ),
        (
            "1 1, 1 (1) : 2",
            "1.05 1.4, 1.01 (1) : 2",
            "if service is somewhat poor or food is very very rancid then tip is seldom cheap",
        ),
        (
            "1 1, 1 (1) : 2",
            "1.99 1, 1 (1) : 2",
            "if service is any or food is rancid then tip is cheap",
        ),
        // Index 0 with `.99` is how fuzzylite's FisExporter writes `VAR is any`
        // (approximation.fll's `if inputX is any then ...`).
        (
            "1 1, 1 (1) : 2",
            "0.99 0, 1 (1) : 2",
            "if service is any then tip is cheap",
        ),
    ] {
        let changed = text.replace(from, to);
        assert_ne!(changed, text, "{from}");
        let m = fis(&changed).unwrap_or_else(|e| panic!("{to}: {e}"));
        let shown = fuzzy_dsl::show::model_text(&m);
        assert!(shown.contains(want), "{to}: want {want} in\n{shown}");
    }
}

/// `default nan` goes out as the structured comment `% fz: default = NaN` and reads back
/// (it did not: the comment's value was read as a number only).
#[test]
fn a_nan_default_round_trips() {
    let m = fz("system s {
    input x in [0, 10] = triangles(lo, hi)
    output y in [0, 1] default nan = triangles(lo, hi)
    if x is lo then y is lo
    if x is hi then y is hi
}");
    let text = export(&m, Format::Fis).unwrap();
    assert!(text.contains("% fz: default = NaN\n"), "{text}");
    let back = load_as(Format::Fis, "s.fis", text.as_bytes(), exact())
        .unwrap_or_else(|d| panic!("{d}"))
        .0;
    assert!(back.systems[0].outputs[0].default.is_nan());
    assert_eq!(export(&back, Format::Fis).unwrap(), text);
}
