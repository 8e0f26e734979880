//! IEC 61131-7 FCL import and export through the public API.

use fuzzy_dsl::interop::{export, load_as, load_path, Format, ImportOptions};
use fuzzy_dsl::interpret::evaluate;
use fuzzy_dsl::model::*;
use fuzzy_dsl::{Diagnostics, Model};

fn data(name: &str) -> String {
    let path = format!("{}/tests/data/fcl/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn fcl(name: &str, text: &str) -> Model {
    match load_as(Format::Fcl, name, text.as_bytes(), ImportOptions::default()) {
        Ok((m, _)) => m,
        Err(e) => panic!("{e}"),
    }
}

fn fcl_err(text: &str) -> Diagnostics {
    match load_as(Format::Fcl, "bad.fcl", text.as_bytes(), ImportOptions::default()) {
        Ok((m, _)) => panic!("expected an error, got {m:?}"),
        Err(e) => e,
    }
}

fn fz(text: &str) -> Model {
    match fuzzy_dsl::load("t.fz", text) {
        Ok((m, _)) => m,
        Err(e) => panic!("{e}\n{text}"),
    }
}

/// The model without spans (the texts differ), for comparison.
fn strip_spans(m: &Model) -> String {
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
        for b in &mut s.blocks {
            b.span = zero;
            b.disabled_rules.iter_mut().for_each(|r| r.span = zero);
        }
    }
    format!("{m:?}")
}

/// Like [`strip_spans`], with rule tables expanded into single rules (FCL has no tables).
fn without_tables(m: &Model) -> String {
    let mut m = m.clone();
    for s in &mut m.systems {
        s.tables.clear();
        s.rules.iter_mut().for_each(|r| r.origin = RuleOrigin::Single);
    }
    strip_spans(&m)
}

fn shapes(v: &Variable) -> Vec<Shape> {
    v.terms.iter().map(|t| t.shape.clone()).collect()
}

const TIPPER_FZ: &str = "system tipper {
    input service in [0, 10] {
        poor = triangle(0, 0, 4)
        good = trapezoid(1, 4, 6, 9)
        excellent = trapezoid(6, 9, 10, 10)
    }
    input food in [0, 10] {
        rancid = trapezoid(0, 0, 1, 3)
        delicious = trapezoid(7, 9, 10, 10)
    }
    output tip in [0, 30] default 0 {
        cheap = triangle(0, 5, 10)
        average = triangle(10, 15, 20)
        generous = triangle(20, 25, 30)
    }
    and = min
    or = max
    implication = min
    aggregation = max
    defuzzifier = centroid
    if service is poor or food is rancid then tip is cheap
    if service is good then tip is average
    if service is excellent and food is delicious then tip is generous
}";

// ---- parsing ----------------------------------------------------------------------------

#[test]
fn tipper_is_the_equivalent_fz_system() {
    let (m, warnings) = load_path("tipper.fcl", data("tipper.fcl").as_bytes(), ImportOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(!warnings.has_errors());
    assert_eq!(strip_spans(&m), strip_spans(&fz(TIPPER_FZ)));
}

#[test]
fn tipper_evaluates() {
    let m = fcl("tipper.fcl", &data("tipper.fcl"));
    let s = &m.systems[0];
    let at = |service: f64, food: f64| evaluate(s, &[service, food]).unwrap()[0];
    // Only rule 1 fires, fully: the centroid of `cheap`.
    assert!((at(0.0, 0.0) - 5.0).abs() < 1e-9);
    // Only rule 2: the centroid of `average`.
    assert!((at(5.0, 5.0) - 15.0).abs() < 1e-9);
    // Rule 1 at 0.5 (service is poor), rule 2 at 1/3 (service is good): two clipped
    // triangles of base 10 with disjoint supports; area of one clipped at h is 10 h (1 - h/2).
    let area = |h: f64| 10.0 * h * (1.0 - h / 2.0);
    let (a1, a2) = (area(0.5), area(1.0 / 3.0));
    let want = (a1 * 5.0 + a2 * 15.0) / (a1 + a2);
    assert!((at(2.0, 9.0) - want).abs() < 1e-9, "{} vs {want}", at(2.0, 9.0));
    // A NaN input: DEFAULT := 0.
    assert_eq!(at(f64::NAN, 1.0), 0.0);
}

#[test]
fn crlf_line_endings_read_the_same() {
    let lf = fcl("tipper.fcl", &data("tipper.fcl"));
    let crlf = fcl("tipper.fcl", &data("tipper.fcl").replace('\n', "\r\n"));
    assert_eq!(strip_spans(&lf), strip_spans(&crlf));
}

#[test]
fn lower_case_keywords_shorthands_and_derived_universe() {
    let m = fcl("heater.fcl", &data("lowercase_no_range.fcl"));
    let s = &m.systems[0];
    assert_eq!(s.name, "heater");
    let temp = &s.inputs[0];
    // No RANGE: from the smallest to the largest x of the terms.
    assert_eq!((temp.universe.lo, temp.universe.hi), (-10.0, 30.0));
    assert_eq!(
        shapes(temp),
        vec![
            Shape::Triangle {
                a: -10.0,
                b: 0.0,
                c: 10.0
            },
            Shape::Trapezoid {
                a: 5.0,
                b: 15.0,
                c: 20.0,
                d: 25.0
            },
            Shape::Triangle {
                a: 20.0,
                b: 30.0,
                c: 30.0
            },
        ]
    );
    let power = &s.outputs[0];
    assert_eq!((power.var.universe.lo, power.var.universe.hi), (0.0, 100.0));
    assert_eq!(power.default, 10.0);
    assert_eq!(
        shapes(&power.var),
        vec![
            Shape::Triangle {
                a: 0.0,
                b: 0.0,
                c: 50.0
            },
            Shape::Triangle {
                a: 50.0,
                b: 100.0,
                c: 100.0
            },
        ]
    );
    assert_eq!(s.ops.and, AndOp::Product);
    assert_eq!(s.ops.or, OrOp::ProbSum, "OR follows AND : PROD as its dual ASUM");
    assert_eq!(s.ops.implication, Implication::Product);
    assert_eq!(s.ops.aggregation, Aggregation::BoundedSum);
    assert!(matches!(s.ops.defuzzifier, Defuzzifier::Bisector(_)));
    assert_eq!(s.rules[1].weight, 0.5);
    assert!(matches!(s.rules[1].antecedent, Antecedent::Or(_)));
}

#[test]
fn singleton_outputs_are_sugeno() {
    let m = fcl("fan.fcl", &data("singletons.fcl"));
    let s = &m.systems[0];
    assert!(s.is_sugeno());
    assert_eq!(s.ops.defuzzifier, Defuzzifier::WeightedAverage);
    assert_eq!(s.ops.or, OrOp::ProbSum);
    assert_eq!(
        shapes(&s.outputs[0].var),
        vec![
            Shape::Singleton { x: 0.0 },
            Shape::Singleton { x: 300.0 },
            Shape::Singleton { x: 1000.0 }
        ]
    );
    assert_eq!(
        shapes(&s.inputs[1])[0],
        Shape::Gaussian {
            mean: 20.0,
            sigma: 15.0
        }
    );
    assert_eq!(
        shapes(&s.inputs[1])[1],
        Shape::Sigmoid {
            slope: 0.2,
            center: 60.0
        }
    );
    // t = 20: cool = hot = 0.2; h = 50: dry = exp(-2), humid = 1 / (1 + e^2).
    let (cool, hot) = (0.2, 0.2);
    let dry = (-(30.0f64 * 30.0) / (2.0 * 225.0)).exp();
    let humid = 1.0 / (1.0 + (-0.2f64 * (50.0 - 60.0)).exp());
    let w = [cool * dry, hot * (1.0 - humid), hot * humid];
    let want = (0.0 * w[0] + 300.0 * w[1] + 1000.0 * w[2]) / (w[0] + w[1] + w[2]);
    let got = evaluate(s, &[20.0, 50.0]).unwrap()[0];
    assert!((got - want).abs() < 1e-9, "{got} vs {want}");
}

#[test]
fn several_blocks_rule_blocks_and_conclusions() {
    let m = fcl("two.fcl", &data("two_blocks.fcl"));
    assert_eq!(m.systems.len(), 2);
    let first = &m.systems[0];
    assert!(matches!(first.ops.defuzzifier, Defuzzifier::MeanOfMaximum(_)));
    assert_eq!(first.outputs[0].default, 0.0, "no DEFAULT: the middle of the universe");
    let second = &m.systems[1];
    assert!(matches!(second.ops.defuzzifier, Defuzzifier::LargestOfMaximum(_)));
    assert_eq!(second.outputs[0].default, 0.25);
    assert_eq!(second.rules[0].consequents.len(), 2);
    assert_eq!(second.rules[1].consequents.len(), 2);
    assert_eq!(second.rules[1].weight, 0.8);
    assert!(matches!(&second.rules[1].antecedent, Antecedent::Not(_)));
    let Antecedent::And(parts) = &second.rules[0].antecedent else {
        panic!("{:?}", second.rules[0].antecedent)
    };
    assert!(matches!(parts[1], Antecedent::Or(_)));
    // A point list that is no triangle or trapezoid stays a point list, with the IEC
    // semantics: constant beyond the end points.
    assert_eq!(
        second.inputs[1].terms[2].shape,
        Shape::Points {
            points: vec![(0.0, 0.2), (0.3, 0.9), (0.7, 0.1), (1.0, 0.4)]
        }
    );
    assert_eq!(
        second.inputs[1].terms[3].shape,
        Shape::Trapezoid {
            a: 0.2,
            b: 0.3,
            c: 0.5,
            d: 0.7
        }
    );
    assert_eq!(second.rules.len(), 4);
}

// ---- located errors ---------------------------------------------------------------------

fn rendered(d: &Diagnostics) -> String {
    d.render()
}

#[test]
fn syntax_error_is_located_and_worded() {
    let text = data("tipper.fcl").replace("TERM good      := (1, 0) (4, 1)", "TERM good      := (1, 0) (4 1)");
    let e = fcl_err(&text);
    let r = rendered(&e);
    assert!(r.contains("bad.fcl:20:"), "{r}");
    assert!(r.contains("expected `,`, found `1`"), "{r}");
    assert!(r.contains("20 |     TERM good      := (1, 0) (4 1)"), "{r}");
    assert!(r.contains("^ unexpected here"), "{r}");
    // A missing END_FUZZIFY.
    let e = fcl_err("FUNCTION_BLOCK f\nFUZZIFY x\n  TERM a := 1;\n");
    let r = rendered(&e);
    assert!(r.contains("bad.fcl:4:1"), "{r}");
    assert!(r.contains("`END_FUZZIFY`"), "{r}");
}

/// IEC 61131-7's bounded difference and bounded sum, and fuzzylite's names of its other
/// norms, are read (and written back the same).
#[test]
fn every_norm_of_fuzzylite_is_read_and_written() {
    for (from, to, setting) in [
        ("AND : MIN;", "AND : BDIF;", "and = bounded_difference"),
        ("AND : MIN;", "AND : EPROD;", "and = einstein_product"),
        ("AND : MIN;", "AND : HPROD;", "and = hamacher_product"),
        ("AND : MIN;", "AND : DPROD;", "and = drastic_product"),
        ("AND : MIN;", "AND : NMIN;", "and = nilpotent_minimum"),
        ("ACT : MIN;", "ACT : EPROD;", "implication = einstein_product"),
        ("ACCU : MAX;", "OR : BSUM;\n    ACCU : MAX;", "or = bounded_sum"),
        ("ACCU : MAX;", "OR : NMAX;\n    ACCU : MAX;", "or = nilpotent_maximum"),
        ("ACCU : MAX;", "ACCU : ESUM;", "aggregation = einstein_sum"),
        ("ACCU : MAX;", "ACCU : HSUM;", "aggregation = hamacher_sum"),
        ("ACCU : MAX;", "ACCU : DSUM;", "aggregation = drastic_sum"),
    ] {
        let text = data("tipper.fcl").replace(from, to);
        assert_ne!(text, data("tipper.fcl"), "{from}");
        let m = load_as(Format::Fcl, "t.fcl", text.as_bytes(), Default::default())
            .unwrap_or_else(|e| panic!("{to}: {e}"))
            .0;
        let shown = fuzzy_dsl::show::model_text(&m);
        assert!(shown.contains(setting), "{to}: want {setting} in\n{shown}");
        let back = export(&m, Format::Fcl).unwrap();
        let word = to.rsplit(": ").next().unwrap();
        assert!(back.contains(word), "{to}: want {word} in\n{back}");
    }
}

#[test]
fn unsupported_operators_are_located() {
    let text = data("tipper.fcl").replace("AND : MIN;", "AND : XPROD;");
    let r = rendered(&fcl_err(&text));
    assert!(r.contains("the AND operator `XPROD` is not supported"), "{r}");
    assert!(r.contains("BDIF (or fuzzylite's DPROD"), "{r}");
    assert!(r.contains("bad.fcl:40:11"), "{r}");
    let text = data("tipper.fcl").replace("METHOD : COG;", "METHOD : COGF;");
    let r = rendered(&fcl_err(&text));
    assert!(r.contains("method `COGF` is not supported"), "{r}");
    assert!(r.contains("bad.fcl:35:14"), "{r}");
}

#[test]
fn no_change_default_is_located() {
    let text = data("tipper.fcl").replace("DEFAULT := 0;", "DEFAULT := NC;");
    let r = rendered(&fcl_err(&text));
    assert!(r.contains("`DEFAULT := NC` (no change) is not supported"), "{r}");
    assert!(r.contains("bad.fcl:36:16"), "{r}");
    assert!(r.contains("36 |     DEFAULT := NC;"), "{r}");
}

#[test]
fn other_refusals_are_located() {
    let tipper = data("tipper.fcl");
    let cases: &[(&str, &str, &str)] = &[
        (
            "food    : REAL;",
            "food    : INT;",
            "variables of type `INT` are not supported",
        ),
        (
            "TERM cheap    := (0, 0) (5, 1) (10, 0);",
            "TERM cheap := blob 1 2;",
            "the shape `blob` is not supported",
        ),
        (
            "END_VAR\n\nFUZZIFY",
            "END_VAR\nVAR x : REAL; END_VAR\nFUZZIFY",
            "local variables",
        ),
        (
            "THEN tip IS generous;",
            "THEN tip IS generous WITH 0.5, tip IS cheap WITH 0.4;",
            "different weights",
        ),
        (
            "METHOD : COG;",
            "METHOD : COG;\n    ACCU : BSUM;",
            "different accumulation methods",
        ),
        (
            "FUZZIFY food",
            "FUZZIFY fod",
            "`FUZZIFY fod` names an undeclared variable",
        ),
    ];
    for (from, to, want) in cases {
        assert!(tipper.contains(from), "{from}");
        let r = rendered(&fcl_err(&tipper.replace(from, to)));
        assert!(r.contains(want), "{want}:\n{r}");
        assert!(r.contains("--> bad.fcl:"), "{r}");
    }
}

#[test]
fn singletons_need_cogs_and_exact_accumulation() {
    let fan = data("singletons.fcl");
    let r = rendered(&fcl_err(&fan.replace("METHOD : COGS;", "METHOD : COG;")));
    assert!(r.contains("`METHOD : COG` on singleton terms is not supported"), "{r}");
    // Two rules concluding the same singleton without ACCU: their activations add up (as
    // fuzzylite's FclImporter leaves the aggregation unset), the plain weighted average.
    let twice = fan.replace("THEN speed IS fast;", "THEN speed IS slow;");
    let s = fcl("t.fcl", &twice).systems.remove(0);
    assert_eq!(s.sugeno_aggregation(0), None);
    assert!(!s.has_output_ops());
    // With `ACCU : MAX` they are grouped by MAX first, the output's own aggregation.
    let max = fcl(
        "t.fcl",
        &twice.replace("METHOD : COGS;", "METHOD : COGS;\n    ACCU : MAX;"),
    );
    assert_eq!(max.systems[0].sugeno_aggregation(0), Some(Aggregation::Max));
    let differs = [[20.0, 60.0], [22.0, 50.0], [18.0, 55.0], [24.0, 65.0]]
        .iter()
        .any(|x| {
            let (a, b) = (evaluate(&s, x).unwrap()[0], evaluate(&max.systems[0], x).unwrap()[0]);
            (a - b).abs() > 1e-6
        });
    assert!(differs, "grouping by MAX changes the weighted average somewhere");
    // FCL export writes that accumulation in the output's DEFUZZIFY block; it reads back.
    let text = export(&max, Format::Fcl).unwrap();
    assert!(text.contains("METHOD : COGS;\n    ACCU : MAX;"), "{text}");
    let back = fcl("back.fcl", &text);
    assert_eq!(back.systems[0].sugeno_aggregation(0), Some(Aggregation::Max));
    for x in [[20.0, 60.0], [22.0, 50.0], [18.0, 55.0], [24.0, 65.0]] {
        assert_eq!(
            evaluate(&max.systems[0], &x).unwrap(),
            evaluate(&back.systems[0], &x).unwrap()
        );
    }
    // ... and `ACCU : NSUM` in the rule block is the sum: nothing to group.
    let m = fcl("t.fcl", &twice.replace("OR : ASUM;", "OR : ASUM;\n    ACCU : NSUM;"));
    assert_eq!(m.systems[0].ops.aggregation, Aggregation::Sum);
    assert_eq!(m.systems[0].sugeno_aggregation(0), None);
}

/// Two rule blocks with different `ACT`, each concluding about its own Mamdani output (the
/// implication becomes each output's own, as the FLL importer places fuzzylite's per-block
/// implications), Mamdani outputs with different `ACCU`, and COGS outputs both blocks
/// conclude: one with `ACCU : MAX` (each term's activations grouped by it), one without
/// (no aggregation in fuzzylite: they add up). Reference values: pyfuzzylite 8.0.6 on the
/// same engine in FLL (`tests/data/fuzzylite/fcl_blocks.fll`, centroids on 10⁶ samples,
/// `tools/fuzzylite_reference.py`), 281 points; the FLL import agrees with the FCL one.
#[test]
fn rule_blocks_and_accumulations_match_pyfuzzylite() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzzylite");
    let m = fcl(
        "fcl_blocks.fcl",
        &std::fs::read_to_string(dir.join("fcl_blocks.fcl")).unwrap(),
    );
    let s = &m.systems[0];
    let [mx, sm, clipped, scaled] = ["mx", "sm", "clipped", "scaled"].map(|n| s.output_index(n).unwrap());
    assert_eq!(s.sugeno_aggregation(mx), Some(Aggregation::Max));
    assert_eq!(s.sugeno_aggregation(sm), None);
    assert_eq!(s.output_ops(clipped).implication, Implication::Min);
    assert_eq!(s.output_ops(scaled).implication, Implication::Product);
    assert_eq!(s.output_ops(scaled).aggregation, Aggregation::ProbSum);
    let csv = std::fs::read_to_string(dir.join("fcl_blocks.expected.csv")).unwrap();
    let mut rows = 0;
    let mut worst = 0.0f64;
    for line in csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let got = evaluate(s, &v[..2]).unwrap();
        for (o, out) in s.outputs.iter().enumerate() {
            let (want, range) = (v[2 + o], out.var.universe.hi - out.var.universe.lo);
            if want.is_nan() {
                continue;
            }
            worst = worst.max((got[o] - want).abs() / range);
            assert!(
                (got[o] - want).abs() <= 1e-9 * range,
                "at {:?}: `{}` is {} in fz, {want} in pyfuzzylite",
                &v[..2],
                out.var.name,
                got[o]
            );
        }
        rows += 1;
    }
    assert_eq!(rows, 281);
    eprintln!("fcl_blocks: worst difference {worst:.1e} of the range");
}

#[test]
fn checker_errors_point_into_the_fcl_text() {
    let text = data("tipper.fcl").replace("THEN tip IS average;", "THEN tip IS avrage;");
    let r = rendered(&fcl_err(&text));
    assert!(r.contains("unknown term `avrage`"), "{r}");
    assert!(r.contains("bad.fcl:45:"), "{r}");
    assert!(
        r.contains("45 |     RULE 2 : IF service IS good THEN tip IS avrage;"),
        "{r}"
    );
    // A term peak outside RANGE: a warning (MATLAB and fuzzylite files have such terms).
    let text = data("tipper.fcl").replace("RANGE := (0 .. 30);", "RANGE := (0 .. 20);");
    let (_, warnings) = load_as(Format::Fcl, "bad.fcl", text.as_bytes(), ImportOptions::default()).expect("imports");
    let r = rendered(&warnings);
    assert!(r.contains("`generous` lies outside the universe of `tip`"), "{r}");
    assert!(r.contains("bad.fcl:34:"), "{r}");
}

// ---- round trips ------------------------------------------------------------------------

fn self_tuning() -> Model {
    let path = format!("{}/../rules/self_tuning.fz", env!("CARGO_MANIFEST_DIR"));
    fz(&std::fs::read_to_string(path).unwrap())
}

#[test]
fn self_tuning_round_trips_through_fcl() {
    let model = self_tuning();
    let text = export(&model, Format::Fcl).unwrap();
    let again = fcl("self_tuning.fcl", &text);
    assert_eq!(without_tables(&model), without_tables(&again), "{text}");
    let (a, b) = (&model.systems[0], &again.systems[0]);
    let n = 60;
    for i in 0..=n {
        for j in 0..=n {
            let x = [-1.2 + 2.4 * i as f64 / n as f64, -1.2 + 2.4 * j as f64 / n as f64];
            assert_eq!(evaluate(a, &x).unwrap(), evaluate(b, &x).unwrap(), "at {x:?}");
        }
    }
}

#[test]
fn fcl_to_fz_text_gives_the_same_model() {
    for name in [
        "tipper.fcl",
        "lowercase_no_range.fcl",
        "singletons.fcl",
        "two_blocks.fcl",
    ] {
        let m = fcl(name, &data(name));
        let text = fuzzy_dsl::show::model_text(&m);
        assert_eq!(strip_spans(&m), strip_spans(&fz(&text)), "{name}:\n{text}");
    }
}

#[test]
fn fixtures_round_trip_through_export() {
    for name in [
        "tipper.fcl",
        "lowercase_no_range.fcl",
        "singletons.fcl",
        "two_blocks.fcl",
    ] {
        let m = fcl(name, &data(name));
        let text = export(&m, Format::Fcl).unwrap();
        let again = fcl(name, &text);
        assert_eq!(strip_spans(&acts_written(&m)), strip_spans(&again), "{name}:\n{text}");
    }
}

/// `m` with every rule block's implication set as the FCL export writes it: `ACT` on every
/// block concluding about Mamdani outputs (their implication), which reads back as set.
fn acts_written(m: &Model) -> Model {
    let mut m = m.clone();
    for s in &mut m.systems {
        let sys = s.clone();
        for b in &mut s.blocks {
            let rules = if b.enabled {
                sys.rules.get(b.rules.clone()).unwrap_or(&[])
            } else {
                &b.disabled_rules[..]
            };
            let imp = rules
                .iter()
                .flat_map(|r| &r.consequents)
                .find(|c| !sys.outputs[c.output].is_sugeno())
                .map(|c| sys.output_ops(c.output).implication);
            b.implication = b.implication.or(imp);
        }
    }
    m
}

fn reference_rows(name: &str) -> Vec<Vec<f64>> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzzylite");
    let csv = std::fs::read_to_string(dir.join(name)).unwrap();
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// Several RULEBLOCKs, each a rule block of its own (`rules NAME with ...`): AND, OR and
/// ACT per block, a block without ACT about a Sugeno output, a disabled block
/// (`ENABLED : FALSE`), a Mamdani output two blocks conclude. Reference values: pyfuzzylite
/// 8.0.6 on C++ fuzzylite 6's FLL export of the file (`tests/data/fuzzylite/
/// fcl_rule_blocks.fll`, centroids on 10⁶ samples, `tools/fuzzylite_reference.py`), 281
/// points. The export writes one RULEBLOCK per block and reads back to the same model and
/// values.
#[test]
fn several_rule_blocks_keep_their_operators_and_match_pyfuzzylite() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzzylite");
    let text = std::fs::read_to_string(dir.join("fcl_rule_blocks.fcl")).unwrap();
    let m = fcl("fcl_rule_blocks.fcl", &text);
    let s = &m.systems[0];
    let names: Vec<&str> = s.blocks.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["cruise", "braking", "spare", "gentle"]);
    let [cruise, braking, spare, gentle] = [0, 1, 2, 3].map(|k| &s.blocks[k]);
    assert_eq!((cruise.and, cruise.or), (AndOp::Min, OrOp::Max));
    assert_eq!((braking.and, braking.or), (AndOp::Product, OrOp::ProbSum));
    assert_eq!((gentle.and, gentle.or), (AndOp::EinsteinProduct, OrOp::EinsteinSum));
    assert_eq!(braking.implication, Some(Implication::Min));
    assert_eq!(gentle.implication, None, "no ACT: the block sets no implication");
    assert!(!spare.enabled && spare.disabled_rules.len() == 1 && spare.rules.is_empty());
    assert_eq!(s.rules.len(), 8);
    let check = |s: &System, what: &str| {
        let mut worst = 0.0f64;
        let rows = reference_rows("fcl_rule_blocks.expected.csv");
        for v in &rows {
            let got = evaluate(s, &v[..2]).unwrap();
            for (o, out) in s.outputs.iter().enumerate() {
                let range = out.var.universe.hi - out.var.universe.lo;
                let d = (got[o] - v[2 + o]).abs() / range;
                worst = worst.max(d);
                assert!(
                    d <= 1e-9,
                    "{what} at {:?}: `{}` is {} in fz, {} in pyfuzzylite",
                    &v[..2],
                    out.var.name,
                    got[o],
                    v[2 + o]
                );
            }
        }
        assert_eq!(rows.len(), 281);
        eprintln!("fcl_rule_blocks ({what}): worst difference {worst:.1e} of the range");
    };
    check(s, "imported");
    let out = export(&m, Format::Fcl).unwrap();
    for want in [
        "RULEBLOCK cruise\n    AND : MIN;\n    OR : MAX;\n    ACT : MIN;",
        "RULEBLOCK braking\n    AND : PROD;\n    OR : ASUM;\n    ACT : MIN;",
        "RULEBLOCK spare\n    ENABLED : FALSE;\n",
        "RULEBLOCK gentle\n    AND : EPROD;\n    OR : ESUM;\n\n",
        "METHOD : COG;\n    ACCU : MAX;",
        "METHOD : COGS;\n    DEFAULT := 5;",
    ] {
        assert!(out.contains(want), "{want}\n{out}");
    }
    let again = fcl("again.fcl", &out);
    assert_eq!(strip_spans(&acts_written(&m)), strip_spans(&again), "{out}");
    check(&again.systems[0], "exported and read back");
}

/// `.fz` → `.fcl` → `.fz`: a system with named rule blocks of different operators, a
/// disabled block, rules outside any block, and outputs with their own methods and
/// accumulations gives the same values; what FCL cannot express is refused by name.
#[test]
fn fz_rule_blocks_round_trip_through_fcl() {
    let src = "system hybrid {
        input a in [0, 10] = triangles(lo, mid, hi)
        input b in [0, 10] = triangles(lo, mid, hi)
        output y in [0, 1] default 0 with aggregation = probor {
            small = triangle(0, 0, 0.6)
            big = triangle(0.4, 1, 1)
        }
        output z in [0, 100] default 50 with defuzzifier = weighted_average {
            low = singleton(10)
            high = singleton(90)
        }
        output w in [0, 1] default 0 with defuzzifier = bisector {
            small = triangle(0, 0, 0.6)
            big = triangle(0.4, 1, 1)
        }
        if a is lo then y is small
        rules sharp with and = product, or = probor, implication = product {
            if a is hi and b is hi then y is big, w is big
            if a is mid or b is lo then z is high with 0.7
        }
        rules soft with and = einstein_product, or = bounded_sum {
            if a is lo and b is not hi then z is low, w is small
            if b is mid then y is big with 0.5
        }
        rules off disabled {
            if b is hi then w is small
        }
    }";
    let m = fz(src);
    let text = export(&m, Format::Fcl).unwrap();
    // `sharp` implies `y` and `w` with the product: so does the block of the other rules.
    assert!(
        text.contains("RULEBLOCK rules\n    AND : MIN;\n    OR : MAX;\n    ACT : PROD;"),
        "{text}"
    );
    assert!(text.contains("RULEBLOCK off\n    ENABLED : FALSE;"), "{text}");
    assert!(text.contains("METHOD : COA;\n    ACCU : MAX;"), "{text}");
    assert!(text.contains("METHOD : COG;\n    ACCU : ASUM;"), "{text}");
    let back = fcl("hybrid.fcl", &text);
    let again = fz(&fuzzy_dsl::show::model_text(&back));
    let (a, b) = (&m.systems[0], &again.systems[0]);
    let names = |s: &System| {
        s.blocks
            .iter()
            .map(|b| (b.name.clone(), b.and, b.or, b.enabled))
            .collect::<Vec<_>>()
    };
    assert_eq!(names(b)[1..], names(a)[1..]);
    assert_eq!(
        b.blocks[0].name, "rules",
        "the rules outside any block: `RULEBLOCK rules`"
    );
    let n = 20;
    for i in 0..=n {
        for j in 0..=n {
            let x = [10.0 * i as f64 / n as f64, 10.0 * j as f64 / n as f64];
            assert_eq!(evaluate(a, &x).unwrap(), evaluate(b, &x).unwrap(), "at {x:?}");
        }
    }
    // FCL fires every rule of a block: another activation method is refused by name.
    let gated = src.replace("rules soft with", "rules soft with activation = highest(1),");
    let e = export(&fz(&gated), Format::Fcl).unwrap_err().to_string();
    assert!(
        e.contains("the activation method `highest(1)` of rule block `soft`"),
        "{e}"
    );
    let unbounded = src.replace("or = bounded_sum", "or = sum");
    let e = export(&fz(&unbounded), Format::Fcl).unwrap_err().to_string();
    assert!(e.contains("`or = sum` of rule block `soft`"), "{e}");
}

#[test]
fn export_writes_shoulders_defaults_weights_and_asum() {
    let m = fz("system s {
        input x in [0, 10] {
            left = trapezoid(0, 0, 2, 4)
            mid = triangle(2, 5, 8)
            edge = triangle(3, 3, 6)
            right = triangle(6, 10, 10)
        }
        output y in [0, 1] default 0.3 = triangles(lo, hi)
        or = probor
        if x is left or x is edge then y is lo with 0.25
        if x is mid and not x is right then y is hi
    }");
    let text = export(&m, Format::Fcl).unwrap();
    for want in [
        "TERM left := (0, 1) (2, 1) (4, 0);",
        "TERM mid := (2, 0) (5, 1) (8, 0);",
        // A vertical edge inside the universe: two points at the same x.
        "TERM edge := (3, 0) (3, 1) (6, 0);",
        "TERM right := (6, 0) (10, 1);",
        "DEFAULT := 0.3;",
        "OR : ASUM;",
        "RULE 1 : IF x IS left OR x IS edge THEN y IS lo WITH 0.25;",
        "RULE 2 : IF x IS mid AND x IS NOT right THEN y IS hi;",
    ] {
        assert!(text.contains(want), "{want}:\n{text}");
    }
    let again = fcl("s.fcl", &text);
    assert_eq!(strip_spans(&m), strip_spans(&again));
}

#[test]
fn export_refuses_what_fcl_cannot_express() {
    let linear = fz("system s {
        input x in [0, 1] = triangles(a, b)
        output y in [0, 1] { k = linear(2, 1) }
        if x is a then y is k
    }");
    let e = export(&linear, Format::Fcl).unwrap_err().to_string();
    assert!(e.contains("the linear term `k` of `y`"), "{e}");
    let sampled = fz("system s {
        input x in [0, 1] = triangles(a, b)
        output y in [0, 1] = triangles(a, b)
        defuzzifier = centroid(100)
        if x is a then y is b
    }");
    let e = export(&sampled, Format::Fcl).unwrap_err().to_string();
    assert!(e.contains("sampled defuzzifier `centroid(100)`"), "{e}");
    let wsum = fz("system s {
        input x in [0, 1] = triangles(a, b)
        output y in [0, 1] { k = constant(2) }
        defuzzifier = weighted_sum
        if x is a then y is k
    }");
    let e = export(&wsum, Format::Fcl).unwrap_err().to_string();
    assert!(e.contains("weighted-sum"), "{e}");
}

#[test]
fn comments_labels_and_tool_extras() {
    let text = "\u{feff}(* BOM, comments between tokens *) FUNCTION_BLOCK q // trailing
    VAR_INPUT x (* the input *) : REAL ; END_VAR
    VAR_OUTPUT y : REAL; END_VAR
    FUZZIFY x RANGE := ( 0..1 ); ENABLED : TRUE; TERM a := (0,1)(1,0); TERM b := (0,0)(1,1); END_FUZZIFY
    DEFUZZIFY y RANGE := (0 .. 1); TERM lo := (0, 1) (1, 0); TERM hi := (0, 0) (1, 1);
        LOCK : NONE; Method : Cog; END_DEFUZZIFY
    RuleBlock r
        If x Is a Then y Is lo;               // no `RULE n :` label
        RULE r2 : IF x IS b THEN y IS hi;    (* a named label *)
    End_RuleBlock
    END_FUNCTION_BLOCK // no newline at the end";
    let m = fcl("q.fcl", text);
    let s = &m.systems[0];
    assert_eq!(s.rules.len(), 2);
    assert_eq!(s.inputs[0].universe, Universe { lo: 0.0, hi: 1.0 });
    let r = rendered(&fcl_err(""));
    assert!(r.contains("declares no function block"), "{r}");
}

#[test]
fn sugeno_constants_export_as_singletons() {
    let m = fz("system s {
        input x in [0, 1] = triangles(a, b)
        output y in [0, 10] { k = constant(2) m = singleton(7) }
        if x is a then y is k
        if x is b then y is m
    }");
    let text = export(&m, Format::Fcl).unwrap();
    assert!(
        text.contains("TERM k := 2;") && text.contains("METHOD : COGS;"),
        "{text}"
    );
    let again = fcl("s.fcl", &text);
    for i in 0..=100 {
        let x = [i as f64 / 100.0];
        assert_eq!(
            evaluate(&m.systems[0], &x).unwrap(),
            evaluate(&again.systems[0], &x).unwrap()
        );
    }
}

#[test]
fn smooth_and_spline_shapes_round_trip_through_export() {
    let m = fz("system s {
        input x in [0, 10] {
            g = gaussian(2, 1)
            b = bell(1, 2, 5)
            g2 = gauss2(3, 0.5, 4, 1)
            d = dsigmoid(2, 3, 2, 7)
            p = psigmoid(2, 3, -2, 7)
            sg = sigmoid(-1, 5)
            ss = s_shape(6, 9)
            zs = z_shape(1, 4)
            pi = pi_shape(2, 4, 6, 8)
            pts = points(0, 0.5, 2, 1, 2, 0.25, 10, 0)
        }
        output y in [0, 1] = triangles(lo, mid, hi)
        aggregation = probor
        if x is g or x is b or x is g2 then y is lo
        if x is d or x is p or x is sg then y is mid
        if x is ss or x is zs or x is pi or x is pts then y is hi
    }");
    let text = export(&m, Format::Fcl).unwrap();
    for want in [
        "TERM g := gauss 2 1;",
        "TERM g2 := gauss2 3 0.5 4 1;",
        "TERM p := psigm 2 3 -2 7;",
        "TERM ss := sshape 6 9;",
        "TERM pts := (0, 0.5) (2, 1) (2, 0.25) (10, 0);",
        "ACCU : PROBOR;",
    ] {
        assert!(text.contains(want), "{want}:\n{text}");
    }
    let again = fcl("s.fcl", &text);
    assert_eq!(strip_spans(&m), strip_spans(&again), "{text}");
}

/// fuzzylite's FCL dialect: its class names take its own parameter orders, the rule block
/// may be anonymous and rules may lack their `;`. Reference values from pyfuzzylite 8.0.6
/// (`tests/data/fuzzylite/bell_sigmoid_order.fcl`).
#[test]
fn fuzzylite_dialect() {
    let text = "FUNCTION_BLOCK order
VAR_INPUT
  x: REAL;
  y: REAL;
END_VAR
VAR_OUTPUT
  out: REAL;
END_VAR
FUZZIFY x
  RANGE := (0.000 .. 10.000);
  TERM mid := Bell 5.000 2.000 3.000;
END_FUZZIFY
FUZZIFY y
  RANGE := (0.000 .. 10.000);
  TERM high := Sigmoid 5.000 2.000;
END_FUZZIFY
DEFUZZIFY out
  RANGE := (0.000 .. 10.000);
  TERM a := 2.000;
  TERM b := 8.000;
  METHOD : COGS;
  ACCU : MAX;
END_DEFUZZIFY
RULEBLOCK
  AND : MIN;
  OR : MAX;
  RULE 1 : if x is mid then out is a
  RULE 2 : if y is high then out is b
END_RULEBLOCK
END_FUNCTION_BLOCK
";
    let m = fcl("order.fcl", text);
    let s = &m.systems[0];
    assert_eq!(s.inputs[0].terms[0].shape, Shape::Bell { a: 2.0, b: 3.0, c: 5.0 });
    assert_eq!(
        s.inputs[1].terms[0].shape,
        Shape::Sigmoid {
            slope: 2.0,
            center: 5.0
        }
    );
    for (x, y, want) in [
        (4.0, 7.0, 4.996031390242238),
        (5.0, 5.0, 4.0),
        (3.0, 6.0, 5.8273418680800155),
    ] {
        let got = evaluate(s, &[x, y]).unwrap()[0];
        assert!((got - want).abs() < 1e-12, "({x}, {y}): {got} vs {want}");
    }
    // `DEFAULT := NaN` (fuzzylite's "no value") is read as no default, with a located warning.
    let nan = text.replace("  ACCU : MAX;", "  DEFAULT := nan;");
    let (m, warnings) = load_as(Format::Fcl, "bad.fcl", nan.as_bytes(), ImportOptions::default()).unwrap();
    let r = warnings.render();
    assert!(r.contains("`DEFAULT := NaN` (no default) is not supported yet"), "{r}");
    assert!(r.contains("bad.fcl:22:14"), "{r}");
    let out = &m.systems[0].outputs[0];
    assert_eq!(out.default, 0.5 * (out.var.universe.lo + out.var.universe.hi));
}

/// fuzzylite's FCL dialect for Sugeno outputs (what its FclExporter writes): `Linear c1 ...
/// cn c0` and `Constant c` terms, `METHOD : COGS`, `DEFAULT := nan`. Read as the `.fz`
/// system below (the terms' values checked by hand at one point).
#[test]
fn fuzzylites_linear_and_constant_terms_are_read() {
    let text = "FUNCTION_BLOCK sg
VAR_INPUT
  a: REAL;
  b: REAL;
END_VAR
VAR_OUTPUT
  y: REAL;
END_VAR
FUZZIFY a
  RANGE := (0.000 .. 10.000);
  TERM lo := Ramp 10.000 0.000;
  TERM hi := Ramp 0.000 10.000;
END_FUZZIFY
FUZZIFY b
  RANGE := (-1.000 .. 1.000);
  TERM n := Triangle -1.000 -1.000 1.000;
  TERM p := Triangle -1.000 1.000 1.000;
END_FUZZIFY
DEFUZZIFY y
  RANGE := (-50.000 .. 50.000);
  TERM plane := Linear 2.000 -3.000 0.500;
  TERM flat := Constant 4.000;
  METHOD : COGS;
  DEFAULT := nan;
END_DEFUZZIFY
RULEBLOCK
  AND : MIN;
  RULE 1 : if a is lo and b is n then y is plane
  RULE 2 : if a is hi or b is p then y is flat
END_RULEBLOCK
END_FUNCTION_BLOCK
";
    let (m, warnings) = load_as(Format::Fcl, "sg.fcl", text.as_bytes(), ImportOptions::default()).unwrap();
    assert!(warnings.render().contains("`DEFAULT := NaN`"), "{}", warnings.render());
    let want = fz("system sg {
        input a in [0, 10] { lo = ramp(10, 0)  hi = ramp(0, 10) }
        input b in [-1, 1] { n = triangle(-1, -1, 1)  p = triangle(-1, 1, 1) }
        output y in [-50, 50] { plane = linear(2, -3, 0.5)  flat = constant(4) }
        defuzzifier = weighted_average
        if a is lo and b is n then y is plane
        if a is hi or b is p then y is flat
    }");
    let (got, want) = (&m.systems[0], &want.systems[0]);
    assert_eq!(got.ops, want.ops);
    for i in 0..=20 {
        for j in 0..=20 {
            let x = [0.5 * f64::from(i), -1.0 + 0.1 * f64::from(j)];
            assert_eq!(evaluate(got, &x).unwrap(), evaluate(want, &x).unwrap(), "at {x:?}");
        }
    }
    // At a = 2, b = -0.5: rule 1 fires min(0.8, 0.75) = 0.75 with 2·2 - 3·(-0.5) + 0.5 = 6,
    // rule 2 max(0.2, 0.25) = 0.25 with 4: (0.75·6 + 0.25·4) / (0.75 + 0.25) = 5.5.
    assert!((evaluate(got, &[2.0, -0.5]).unwrap()[0] - 5.5).abs() < 1e-12);
}

/// fuzzylite's FclExporter writes hedges in conditions and conclusions; they are read
/// (IEC 61131-7 has none, so they are written to `.fll` only).
#[test]
fn fuzzylite_hedges_are_read() {
    let text = data("tipper.fcl").replace(
        "IF service IS poor OR food IS rancid THEN tip IS cheap;",
        "IF service IS very poor OR food IS NOT somewhat rancid THEN tip IS extremely cheap;",
    );
    let m = load_as(Format::Fcl, "t.fcl", text.as_bytes(), Default::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .0;
    let shown = fuzzy_dsl::show::model_text(&m);
    assert!(
        shown.contains("if service is very poor or food is not somewhat rancid then tip is extremely cheap"),
        "{shown}"
    );
    let e = export(&m, Format::Fcl).unwrap_err().to_string();
    assert!(e.contains("IEC 61131-7 has none"), "{e}");
}

/// Each `DEFUZZIFY` block's own `METHOD`: outputs with different methods get their own
/// defuzzifier (as `output … with defuzzifier = …` in `.fz`), and evaluate as that system.
#[test]
fn outputs_with_different_methods_keep_their_own() {
    let m = fcl(
        "methods.fcl",
        "FUNCTION_BLOCK methods
VAR_INPUT a : REAL; END_VAR
VAR_OUTPUT y : REAL; z : REAL; END_VAR
FUZZIFY a
  RANGE := (0 .. 1);
  TERM lo := (0, 1) (1, 0);
  TERM hi := (0, 0) (1, 1);
END_FUZZIFY
DEFUZZIFY y
  RANGE := (0 .. 1);
  TERM s := (0, 1) (0.5, 0);
  TERM l := (0.5, 0) (1, 1);
  METHOD : COG;
  DEFAULT := 0;
END_DEFUZZIFY
DEFUZZIFY z
  RANGE := (0 .. 1);
  TERM s := (0, 1) (0.5, 0);
  TERM l := (0.5, 0) (1, 1);
  METHOD : LM;
  DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK rules
  AND : MIN;
  ACT : MIN;
  ACCU : MAX;
  RULE 1 : IF a IS lo THEN y IS s, z IS s;
  RULE 2 : IF a IS hi THEN y IS l, z IS l;
END_RULEBLOCK
END_FUNCTION_BLOCK
",
    );
    let sys = &m.systems[0];
    assert_eq!(sys.output_ops(0).defuzzifier, Defuzzifier::Centroid(None));
    assert_eq!(sys.output_ops(1).defuzzifier, Defuzzifier::SmallestOfMaximum(None)); // LM: left-most maximum
    let want = fz("system methods {
    input a in [0, 1] {
        lo = points(0, 1, 1, 0)
        hi = points(0, 0, 1, 1)
    }
    output y in [0, 1] default 0 with defuzzifier = centroid {
        s = points(0, 1, 0.5, 0)
        l = points(0.5, 0, 1, 1)
    }
    output z in [0, 1] default 0 with defuzzifier = som {
        s = points(0, 1, 0.5, 0)
        l = points(0.5, 0, 1, 1)
    }
    if a is lo then y is s, z is s
    if a is hi then y is l, z is l
}");
    for a in [0.0, 0.2, 0.5, 0.7, 1.0] {
        let got = evaluate(sys, &[a]).unwrap();
        let exp = evaluate(&want.systems[0], &[a]).unwrap();
        assert_eq!(got, exp, "at a = {a}");
    }
}
