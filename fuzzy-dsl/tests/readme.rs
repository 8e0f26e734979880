//! The examples in fuzzy-dsl/README.md are real: they parse, check and evaluate.

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).expect("README.md")
}

/// The first fenced `text` block after `heading`.
fn block_after(text: &str, heading: &str) -> String {
    let start = text.find(heading).expect("heading");
    let rest = &text[start..];
    let open = rest.find("```text\n").expect("fenced block") + "```text\n".len();
    let close = rest[open..].find("```").expect("closing fence");
    rest[open..open + close].to_string()
}

#[test]
fn complete_example_checks_clean_and_evaluates() {
    let src = block_after(&readme(), "## A complete example");
    let (model, warnings) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "{warnings}");
    let sys = model.system("tipper").expect("tipper");
    assert_eq!(sys.rules.len(), 8 + 2, "8 filled cells and 2 single rules");
    let great = fuzzy_dsl::interpret::evaluate(sys, &[10.0, 10.0]).expect("two inputs")[0];
    let awful = fuzzy_dsl::interpret::evaluate(sys, &[0.0, 0.0]).expect("two inputs")[0];
    assert!(
        great > 20.0 && awful < 10.0,
        "great service and food tip more: {great} vs {awful}"
    );
}

#[test]
fn markdown_table_pastes_in() {
    let table = block_after(&readme(), "pastes in unchanged");
    let rows = "      | PM   | PB | Z  | NM | NM | NM | NM | NB |\n";
    let table = table.replace("      ...\n", rows);
    let src = format!(
        "system s {{\n input e in [-1, 1] = triangles(NB, NM, NS, Z, PS, PM, PB)\n input de in [-1, 1] = triangles(NB, NM, NS, Z, PS, PM, PB)\n output u in [-1, 1] = triangles(NB, NM, NS, Z, PS, PM, PB)\n{table}}}\n"
    );
    let (model, _) = fuzzy_dsl::load("md.fz", &src).unwrap_or_else(|e| panic!("{e}\n{src}"));
    let t = &model.systems[0].tables[0];
    assert_eq!(t.cells.len(), 2);
    assert_eq!(t.cells[0].len(), 7);
}

#[test]
fn hybrid_example_gives_the_stated_values() {
    let src = block_after(&readme(), "### Outputs with their own operators");
    let (model, warnings) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "{warnings}");
    let sys = model.system("tipper").expect("tipper");
    assert_eq!(
        sys.output_ops(1).defuzzifier,
        fuzzy_dsl::model::Defuzzifier::WeightedAverage
    );
    let out = fuzzy_dsl::interpret::evaluate(sys, &[8.0, 7.0]).expect("two inputs");
    assert_eq!(out, [21.779661016949152, 23.666666666666668]);
    // pyfuzzylite 8.0.6 (hybrid/tipper.fll, centroid on 10^6 samples), as the guide says.
    assert!((out[0] - 21.779661016919864).abs() < 1e-9);
}

#[test]
fn chained_example_gives_the_stated_values() {
    let src = block_after(&readme(), "### Chained outputs");
    let (model, _) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    let sys = model.system("dimmer").expect("dimmer");
    assert!(sys.reads_outputs());
    let out = fuzzy_dsl::interpret::evaluate(sys, &[0.3]).expect("one input");
    assert_eq!(out, [0.689655172413793, 0.27416881507011825]);
    // pyfuzzylite 8.0.6 (centroid on 10^6 samples), as the guide says.
    assert!((out[0] - 0.6896551724137929).abs() < 1e-12);
    assert!((out[1] - 0.2741688150699243).abs() < 1e-10);
}

#[test]
fn tree_example_gives_the_stated_values() {
    let src = block_after(&readme(), "### Trees of systems");
    let (model, warnings) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "{warnings}");
    let tree = model.tree("room").expect("room");
    let inputs: Vec<&str> = tree.inputs.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(inputs, ["Ambient", "sun"]);
    assert_eq!(tree.outputs[0].name, "angle");
    let out = fuzzy_dsl::interpret::evaluate_tree(&model, tree, &[0.3, 6.0]).expect("two inputs");
    assert_eq!(out, [30.904347826086955]);
    let power = fuzzy_dsl::interpret::evaluate(model.system("dimmer").unwrap(), &[0.3]).unwrap()[0];
    assert_eq!(power, 0.5376811594202898);
    let alone = fuzzy_dsl::interpret::evaluate(model.system("blind").unwrap(), &[power, 6.0]).unwrap();
    assert_eq!(alone, out, "the tree is its members in order");
}

#[test]
fn expression_norms_example_gives_the_stated_values() {
    let src = block_after(&readme(), "### Expression norms and hedges");
    let (model, warnings) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "{warnings}");
    let sys = model.system("tip").expect("tip");
    assert_eq!((sys.norms.len(), sys.hedges.len()), (4, 1));
    let out = fuzzy_dsl::interpret::evaluate(sys, &[3.3]).expect("one input");
    assert_eq!(out, [12.708612671023415]);
    // pyfuzzylite 8.0.6 on the same engine, as the guide says.
    assert!((out[0] - 12.708612671023412).abs() < 1e-12);
    assert_eq!(fuzzy_dsl::fmt::format_source("README.md", &src).unwrap(), src);
}

#[test]
fn conclusion_hedges_example_gives_the_stated_values() {
    let src = block_after(&readme(), "#### Expression hedges in conclusions");
    let (model, warnings) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "{warnings}");
    let sys = model.system("fan").expect("fan");
    assert!(sys
        .rules
        .iter()
        .any(|r| r.consequents.iter().any(|c| c.hedges.first_function().is_some())));
    let out = fuzzy_dsl::interpret::evaluate(sys, &[27.0]).expect("one input");
    assert_eq!(out, [50.11751070467386]);
    // pyfuzzylite 8.0.6 on the same engine, as the guide says.
    assert!((out[0] - 50.11751070467384).abs() < 1e-12);
    assert_eq!(fuzzy_dsl::fmt::format_source("README.md", &src).unwrap(), src);
}

#[test]
fn rule_blocks_example_gives_the_stated_values() {
    let src = block_after(&readme(), "### Rule blocks");
    let (model, _) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    let sys = model.system("brake").expect("brake");
    let names: Vec<(&str, bool)> = sys.blocks.iter().map(|b| (b.name.as_str(), b.enabled)).collect();
    assert_eq!(
        names,
        [("", true), ("braking", true), ("warning", true), ("spare", false)]
    );
    let out = fuzzy_dsl::interpret::evaluate(sys, &[80.0, 10.0]).expect("two inputs");
    assert_eq!(out, [0.575695067264574, 0.6666666666666666]);
    // pyfuzzylite 8.0.6 (centroid on 10^6 samples), as the guide says.
    assert!((out[0] - 0.575695067264462).abs() < 1e-9);
    assert!((out[1] - 0.6666666666665).abs() < 1e-9);
    // `fz fmt` keeps the blocks as written.
    assert_eq!(fuzzy_dsl::fmt::format_source("README.md", &src).unwrap(), src);
}

#[test]
fn output_options_example_gives_the_stated_values() {
    let src = block_after(&readme(), "### Output options");
    let (model, _) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    let sys = model.system("level").expect("level");
    let mut ev = fuzzy_dsl::interpret::Evaluator::new(sys);
    let rows: Vec<Vec<f64>> = [1.0, 4.0, 8.0, 5.0]
        .iter()
        .map(|&e| ev.evaluate(&[e]).expect("one input").to_vec())
        .collect();
    let column = |o: usize| rows.iter().map(|r| r[o]).collect::<Vec<f64>>();
    let (third, two_thirds) = (3.3333333333333335, 6.666666666666667);
    assert_eq!(column(0), [third, third, two_thirds, two_thirds]);
    let gap = column(1);
    assert_eq!((gap[0], gap[2]), (third, two_thirds));
    assert!(gap[1].is_nan() && gap[3].is_nan());
    assert_eq!(column(2), [0.6, 1.0, 1.0, 1.0]);
    // `evaluate` starts afresh: the default where nothing fires.
    assert_eq!(fuzzy_dsl::interpret::evaluate(sys, &[4.0]).unwrap()[0], 5.0);
}

#[test]
fn grouped_sugeno_example_gives_the_stated_values() {
    let src = block_after(&readme(), "### Sugeno outputs grouping their terms");
    let (model, warnings) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "{warnings}");
    let sys = model.system("fan").expect("fan");
    assert_eq!(sys.sugeno_aggregation(0), Some(fuzzy_dsl::model::Aggregation::Max));
    let out = fuzzy_dsl::interpret::evaluate(sys, &[10.0]).expect("one input")[0];
    assert_eq!(out, 43.333333333333336);
    let plain = src.replace(" with aggregation = max", "");
    let (model, _) = fuzzy_dsl::load("README.md", &plain).unwrap_or_else(|e| panic!("{e}"));
    let out = fuzzy_dsl::interpret::evaluate(&model.systems[0], &[10.0]).expect("one input")[0];
    assert_eq!(out, 34.0);
}

#[test]
fn tsukamoto_example_gives_the_stated_value() {
    let src = block_after(&readme(), "### Tsukamoto inference");
    let (model, _) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    let sys = model.system("valve").expect("valve");
    assert!(sys.is_tsukamoto(0));
    let out = fuzzy_dsl::interpret::evaluate(sys, &[2.5]).expect("one input")[0];
    assert!((out - 0.725).abs() < 1e-15, "{out}");
}

/// The inverse Tsukamoto example: `z = μ(w)` gives the stated values (pyfuzzylite 8.0.6's
/// digits on the FLL export).
#[test]
fn inverse_tsukamoto_example_gives_the_stated_values() {
    let text = readme();
    let src = block_after(&text, "### Inverse Tsukamoto");
    let (model, _) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    let sys = model.system("sensor").expect("sensor");
    assert!(sys.is_inverse_tsukamoto(0));
    for (x, want) in [(2.5, "0.6246761043886481"), (7.0, "0.4083342178803905")] {
        let out = fuzzy_dsl::interpret::evaluate(sys, &[x]).expect("one input")[0];
        assert_eq!(out.to_string(), want, "level = {x}");
        assert!(text.contains(want), "{want}");
    }
    let by_hand = (0.5 * 1.0 + 0.5 * (-0.25f64 / 0.18).exp()) / 1.0;
    assert!((by_hand - 0.6246761043886481).abs() < 1e-15, "{by_hand}");
}

/// The fuzzylite shapes example: it checks clean, and at `h = 9` only `full` holds (the
/// binary step at 8), so the valve is the centroid of `closed` = `rectangle(0, 0.2)`: 0.1.
#[test]
fn fuzzylite_shapes_example_checks_and_evaluates() {
    let src = block_after(&readme(), "fuzzylite's shapes in a system");
    let (model, warnings) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "{warnings}");
    let sys = model.system("level").expect("level");
    let at = |h: f64| fuzzy_dsl::interpret::evaluate(sys, &[h]).expect("one input")[0];
    assert!((at(9.0) - 0.1).abs() < 1e-12, "{}", at(9.0));
    assert!(at(0.5) > 0.6, "low level opens the valve: {}", at(0.5));
}

/// The function terms example: the values the guide states, and the default where the
/// formula is NaN.
#[test]
fn function_terms_example_gives_the_stated_values() {
    let src = block_after(&readme(), "### Function terms");
    let (model, warnings) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "{warnings}");
    let sys = model.system("approximation").expect("approximation");
    let at = |v: f64| fuzzy_dsl::interpret::evaluate(sys, &[v]).expect("one input")[0];
    assert_eq!(at(2.5), -0.005305571179208712);
    assert!((at(7.0) - 0.244).abs() < 1e-15, "{}", at(7.0));
    assert_eq!(at(0.0), 0.0);
    let text = readme();
    assert!(text.contains("`fz eval FILE --at v=2.5` prints −0.005305571179208712"));
}

/// The example of formulas reading earlier outputs: the values the guide states, the
/// outputs each formula reads, and the error for a later output.
#[test]
fn function_terms_reading_outputs_example_gives_the_stated_values() {
    let src = block_after(&readme(), "### Function terms reading earlier outputs");
    let (model, warnings) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "{warnings}");
    let sys = model.system("approximation").expect("approximation");
    assert_eq!(sys.formula_reads(2), [0, 1]);
    let at = |v: f64| fuzzy_dsl::interpret::evaluate(sys, &[v]).expect("one input");
    assert_eq!(at(2.5), [0.32499999999999996, 0.23938885764158258, 0.08561114235841738]);
    let zero = at(0.0);
    assert_eq!(zero[0], 0.84);
    assert!(zero[1].is_nan() && zero[2].is_nan(), "{zero:?}");
    let text = readme();
    assert!(text.contains(
        "`fz eval FILE --at v=2.5` prints `approx` = 0.32499999999999996, `exact` =\n0.23938885764158258 and `error` = 0.08561114235841738"
    ));
    // Reading a later output is refused at the name.
    let later = src.replace(
        r#"sinc = function("sin(v) / v")"#,
        r#"sinc = function("sin(v) / v + 0 * error")"#,
    );
    let e = fuzzy_dsl::load("README.md", &later).unwrap_err().to_string();
    assert!(
        e.contains("a function term of `exact` cannot read `error`, declared after it"),
        "{e}"
    );
}

/// The function-membership example: the values the guide states.
#[test]
fn function_membership_example_gives_the_stated_values() {
    let src = block_after(&readme(), "### Function terms as membership functions");
    let (model, warnings) = fuzzy_dsl::load("README.md", &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "{warnings}");
    let sys = model.system("steer").expect("steer");
    assert!(sys.outputs[0]
        .var
        .terms
        .iter()
        .all(|t| t.shape.is_function_membership()));
    let at = |v: f64| fuzzy_dsl::interpret::evaluate(sys, &[v]).expect("one input")[0];
    assert_eq!(at(0.2), 0.7094271796671046);
    assert_eq!(at(0.9), 0.1696428571428571);
    let text = readme();
    assert!(text.contains("`fz eval FILE --at obstacle=0.2` prints 0.7094271796671046"));
    assert!(text.contains("0.16964285714307514 where fz prints 0.1696428571428571"));
}

/// The guide's vocabulary table has one row per shape of the table of shapes, with the names
/// fuzzylite, MATLAB and FCL files use for it (the importers read and the exporters write
/// exactly these), so the table cannot fall behind the code.
#[test]
fn the_vocabulary_table_lists_every_shape_with_its_foreign_names() {
    let text = readme();
    let name =
        |f: Option<fuzzy_dsl::shapes::Foreign>| f.map_or("–".to_string(), |f| format!("`{}` {}", f.name, f.written));
    let mut missing = Vec::new();
    for s in fuzzy_dsl::shapes::SHAPES {
        let row = format!(
            "| `{}` | {} | {} | {} |",
            s.signature.split(':').next().unwrap_or(s.keyword),
            name(s.fll),
            name(s.fis),
            name(s.fcl)
        );
        if !text.contains(&row) {
            missing.push(row);
        }
    }
    assert!(
        missing.is_empty(),
        "rows missing from fuzzy-dsl/README.md's vocabulary table:\n{}",
        missing.join("\n")
    );
}
