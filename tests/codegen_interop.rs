//! `fuzzy!` compiles MATLAB `.fis` and IEC 61131-7 `.fcl` files with the same contract as
//! `.fz` files, and the generated code agrees with the interpreter on the imported model.

use fuzzy_dsl::interop::{load_path, ImportOptions};
use fuzzy_dsl::interpret::Evaluator;

mod fis {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fis/tipper.fis");
}
mod fcl {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fcl/tipper.fcl");
}

fn model(path: &str) -> fuzzy_dsl::Model {
    let full = integration_tests::workspace_root().join(path);
    let bytes = std::fs::read(&full).expect("fixture");
    load_path(path, &bytes, ImportOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

#[test]
fn fis_and_fcl_compile_and_agree_with_the_interpreter() {
    let fis_model = model("fuzzy-dsl/tests/data/fis/tipper.fis");
    let fcl_model = model("fuzzy-dsl/tests/data/fcl/tipper.fcl");
    let mut fis_eval = Evaluator::new(&fis_model.systems[0]);
    let mut fcl_eval = Evaluator::new(&fcl_model.systems[0]);
    assert_eq!(fis::tipper::INPUTS, ["service", "food"]);
    for i in 0..=20 {
        for j in 0..=20 {
            let (a, b) = (i as f64 * 0.6 - 1.0, j as f64 * 0.6 - 1.0);
            let generated = fis::tipper::infer(a, b).tip;
            let interpreted = fis_eval.evaluate(&[a, b]).expect("two inputs")[0];
            assert!(
                (generated - interpreted).abs() < 1e-12,
                "fis ({a}, {b}): {generated} vs {interpreted}"
            );
            let generated = fcl::tipper::infer(a, b).tip;
            let interpreted = fcl_eval.evaluate(&[a, b]).expect("two inputs")[0];
            assert!(
                (generated - interpreted).abs() < 1e-12,
                "fcl ({a}, {b}): {generated} vs {interpreted}"
            );
        }
    }
}

/// Every fixture of fuzzylite's vocabulary (`fuzzy-dsl/tests/data/fuzzylite`: each checked
/// against pyfuzzylite by the interpreter's tests) compiled by `fuzzy!`: the generated code
/// agrees with the interpreter on the imported model, bit for bit (the general strategy) or
/// to 1e-12 (the grid strategy), on 100,000 seeded points each (in a debug build at most the
/// number given, measured to keep each test to a few seconds: the adaptive quadrature of
/// smooth sets and the expression interpreter are slow unoptimised). A system with state is
/// stepped through the points as one interpreter walks them.
macro_rules! fuzzylite_agrees {
    ($($(#[$state:ident])? $test:ident: $file:literal, $sys:ident, [$($i:tt),*], [$($o:ident),*], debug $debug:expr;)*) => {
        $(
            #[test]
            fn $test() {
                mod generated {
                    fuzzy::fuzzy!($file);
                }
                use generated::$sys as m;
                let n = integration_tests::points::count_at_most(stringify!($sys), $debug);
                let infer = fuzzylite_agrees!(@infer $($state)? m, [$($i),*], [$($o),*]);
                integration_tests::agree::check_n($file, stringify!($sys), 0.0, n, infer);
            }
        )*
    };
    // A system with state: one `State` stepped through the points.
    (@infer state $m:ident, [$($i:tt),*], [$($o:ident),*]) => {{
        let state = std::cell::RefCell::new($m::State::new());
        move |x: &[f64]| {
            let out = state.borrow_mut().infer($(x[$i]),*);
            vec![$(out.$o),*]
        }
    }};
    (@infer $m:ident, [$($i:tt),*], [$($o:ident),*]) => {
        |x: &[f64]| {
            let out = $m::infer($(x[$i]),*);
            vec![$(out.$o),*]
        }
    };
}

fuzzylite_agrees! {
    activation_fll: "../fuzzy-dsl/tests/data/fuzzylite/activation.fll", activation, [0, 1], [u], debug 20_000;
    bell_sigmoid_order_fcl: "../fuzzy-dsl/tests/data/fuzzylite/bell_sigmoid_order.fcl", order, [0, 1], [out], debug 100_000;
    chained_outputs_fll: "../fuzzy-dsl/tests/data/fuzzylite/chained_outputs.fll", chained_outputs, [0, 1], [first, second, third], debug 50_000;
    conclusion_hedges_fz: "../fuzzy-dsl/tests/data/fuzzylite/conclusion_hedges.fz", conclusion_hedges, [0, 1], [u, v, w], debug 100_000;
    expression_norms_fz: "../fuzzy-dsl/tests/data/fuzzylite/expression_norms.fz", expression_norms, [0, 1], [u, v], debug 10_000;
    fcl_blocks_fcl: "../fuzzy-dsl/tests/data/fuzzylite/fcl_blocks.fcl", blocks, [0, 1], [mx, sm, clipped, scaled], debug 100_000;
    fcl_blocks_fll: "../fuzzy-dsl/tests/data/fuzzylite/fcl_blocks.fll", blocks, [0, 1], [mx, sm, clipped, scaled], debug 100_000;
    fcl_rule_blocks_fcl: "../fuzzy-dsl/tests/data/fuzzylite/fcl_rule_blocks.fcl", rule_blocks, [0, 1], [force, level], debug 100_000;
    fcl_rule_blocks_fll: "../fuzzy-dsl/tests/data/fuzzylite/fcl_rule_blocks.fll", rule_blocks, [0, 1], [force, level], debug 100_000;
    fis_tipper_hybrid_fll: "../fuzzy-dsl/tests/data/fuzzylite/fis_tipper_hybrid.fll", tips, [0, 1], [tip, rating], debug 20_000;
    fis_valve_tsukamoto_fll: "../fuzzy-dsl/tests/data/fuzzylite/fis_valve_tsukamoto.fll", valve, [0, 1], [opening, pump], debug 100_000;
    function_export_fz: "../fuzzy-dsl/tests/data/fuzzylite/function_export.fz", function_export, [0, 1], [y], debug 100_000;
    function_memberships_fll: "../fuzzy-dsl/tests/data/fuzzylite/function_memberships.fll", function_memberships, [0, 1], [y, z], debug 5_000;
    #[state] function_reads_outputs_fll: "../fuzzy-dsl/tests/data/fuzzylite/function_reads_outputs.fll", function_reads_outputs, [0, 1], [base, level, spread, gap], debug 10_000;
    function_terms_fll: "../fuzzy-dsl/tests/data/fuzzylite/function_terms.fll", function_terms, [0, 1], [wave, total], debug 100_000;
    fuzzylite_binary_fll: "../fuzzy-dsl/tests/data/fuzzylite/fuzzylite_binary.fll", fuzzylite_binary, [0, 1], [y], debug 100_000;
    fuzzylite_terms_fll: "../fuzzy-dsl/tests/data/fuzzylite/fuzzylite_terms.fll", fuzzylite_terms, [0, 1], [y], debug 20_000;
    gated_chain_fll: "../fuzzy-dsl/tests/data/fuzzylite/gated_chain.fll", gated_chain, [0, 1], [force, alarm], debug 100_000;
    hedged_chain_fll: "../fuzzy-dsl/tests/data/fuzzylite/hedged_chain.fll", hedged_chain, [0, 1], [force, alarm], debug 100_000;
    hedges_fll: "../fuzzy-dsl/tests/data/fuzzylite/hedges.fll", hedges, [0, 1], [u], debug 20_000;
    hybrid_outputs_fll: "../fuzzy-dsl/tests/data/fuzzylite/hybrid_outputs.fll", hybrid_outputs, [0, 1], [clipped, scaled, weighted], debug 100_000;
    inverse_tsukamoto_fll: "../fuzzy-dsl/tests/data/fuzzylite/inverse_tsukamoto.fll", inverse_tsukamoto, [0, 1], [avg, total, auto], debug 100_000;
    mam21_exact_centroid_fz: "../fuzzy-dsl/tests/data/fuzzylite/mam21_exact_centroid.fz", mam21, [0, 1], [force], debug 5_000;
    mean_of_maximum_fll: "../fuzzy-dsl/tests/data/fuzzylite/mean_of_maximum.fll", plateaus, [0], [y], debug 100_000;
    norms_fll: "../fuzzy-dsl/tests/data/fuzzylite/norms.fll", norms, [0, 1], [u], debug 20_000;
    #[state] output_options_fll: "../fuzzy-dsl/tests/data/fuzzylite/output_options.fll", output_options, [0, 1], [held, clipped, missing, both], debug 100_000;
    rule_blocks_fll: "../fuzzy-dsl/tests/data/fuzzylite/rule_blocks.fll", rule_blocks, [0, 1], [force, alarm], debug 100_000;
    sugeno_aggregation_fll: "../fuzzy-dsl/tests/data/fuzzylite/sugeno_aggregation.fll", grouped, [0, 1], [mx, ps, es], debug 100_000;
    tsukamoto_terms_fll: "../fuzzy-dsl/tests/data/fuzzylite/tsukamoto_terms.fll", tsukamoto_terms, [0, 1], [linear, curved, summed], debug 100_000;
}

/// A new fixture in `fuzzy-dsl/tests/data/fuzzylite` cannot be left out of the list above.
#[test]
fn every_fuzzylite_fixture_is_compiled() {
    let dir = integration_tests::workspace_root().join("fuzzy-dsl/tests/data/fuzzylite");
    let this = include_str!("codegen_interop.rs");
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("the fixture directory") {
        let name = entry.expect("an entry").file_name().to_string_lossy().into_owned();
        let is_system = [".fz", ".fll", ".fcl", ".fis"].iter().any(|e| name.ends_with(e));
        if is_system && !this.contains(&format!("/fuzzylite/{name}\"")) {
            missing.push(name);
        }
    }
    assert!(missing.is_empty(), "not compiled by fuzzylite_agrees!: {missing:?}");
}
