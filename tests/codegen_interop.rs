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
    ($test:ident, $module:ident, $file:literal, $sys:ident, [$($i:tt),*], [$($o:ident),*], $debug:expr) => {
        #[test]
        fn $test() {
            use $module::$sys as m;
            let n = integration_tests::points::count_at_most(stringify!($sys), $debug);
            integration_tests::agree::check_n(concat!("../fuzzy-dsl/tests/data/fuzzylite/", $file), stringify!($sys), 0.0, n, |x: &[f64]| {
                let out = m::infer($(x[$i]),*);
                vec![$(out.$o),*]
            });
        }
    };
    (state $test:ident, $module:ident, $file:literal, $sys:ident, [$($i:tt),*], [$($o:ident),*], $debug:expr) => {
        #[test]
        fn $test() {
            use $module::$sys as m;
            let state = std::cell::RefCell::new(m::State::new());
            let n = integration_tests::points::count_at_most(stringify!($sys), $debug);
            integration_tests::agree::check_n(concat!("../fuzzy-dsl/tests/data/fuzzylite/", $file), stringify!($sys), 0.0, n, |x: &[f64]| {
                let out = state.borrow_mut().infer($(x[$i]),*);
                vec![$(out.$o),*]
            });
        }
    };
}

mod fl_activation_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/activation.fll");
}
fuzzylite_agrees!(
    activation_fll,
    fl_activation_fll,
    "activation.fll",
    activation,
    [0, 1],
    [u],
    20_000
);
mod fl_bell_sigmoid_order_fcl {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/bell_sigmoid_order.fcl");
}
fuzzylite_agrees!(
    bell_sigmoid_order_fcl,
    fl_bell_sigmoid_order_fcl,
    "bell_sigmoid_order.fcl",
    order,
    [0, 1],
    [out],
    100_000
);
mod fl_chained_outputs_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/chained_outputs.fll");
}
fuzzylite_agrees!(
    chained_outputs_fll,
    fl_chained_outputs_fll,
    "chained_outputs.fll",
    chained_outputs,
    [0, 1],
    [first, second, third],
    50_000
);
mod fl_conclusion_hedges_fz {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/conclusion_hedges.fz");
}
fuzzylite_agrees!(
    conclusion_hedges_fz,
    fl_conclusion_hedges_fz,
    "conclusion_hedges.fz",
    conclusion_hedges,
    [0, 1],
    [u, v, w],
    100_000
);
mod fl_expression_norms_fz {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/expression_norms.fz");
}
fuzzylite_agrees!(
    expression_norms_fz,
    fl_expression_norms_fz,
    "expression_norms.fz",
    expression_norms,
    [0, 1],
    [u, v],
    10_000
);
mod fl_fcl_blocks_fcl {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/fcl_blocks.fcl");
}
fuzzylite_agrees!(
    fcl_blocks_fcl,
    fl_fcl_blocks_fcl,
    "fcl_blocks.fcl",
    blocks,
    [0, 1],
    [mx, sm, clipped, scaled],
    100_000
);
mod fl_fcl_blocks_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/fcl_blocks.fll");
}
fuzzylite_agrees!(
    fcl_blocks_fll,
    fl_fcl_blocks_fll,
    "fcl_blocks.fll",
    blocks,
    [0, 1],
    [mx, sm, clipped, scaled],
    100_000
);
mod fl_fcl_rule_blocks_fcl {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/fcl_rule_blocks.fcl");
}
fuzzylite_agrees!(
    fcl_rule_blocks_fcl,
    fl_fcl_rule_blocks_fcl,
    "fcl_rule_blocks.fcl",
    rule_blocks,
    [0, 1],
    [force, level],
    100_000
);
mod fl_fcl_rule_blocks_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/fcl_rule_blocks.fll");
}
fuzzylite_agrees!(
    fcl_rule_blocks_fll,
    fl_fcl_rule_blocks_fll,
    "fcl_rule_blocks.fll",
    rule_blocks,
    [0, 1],
    [force, level],
    100_000
);
mod fl_fis_tipper_hybrid_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/fis_tipper_hybrid.fll");
}
fuzzylite_agrees!(
    fis_tipper_hybrid_fll,
    fl_fis_tipper_hybrid_fll,
    "fis_tipper_hybrid.fll",
    tips,
    [0, 1],
    [tip, rating],
    20_000
);
mod fl_fis_valve_tsukamoto_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/fis_valve_tsukamoto.fll");
}
fuzzylite_agrees!(
    fis_valve_tsukamoto_fll,
    fl_fis_valve_tsukamoto_fll,
    "fis_valve_tsukamoto.fll",
    valve,
    [0, 1],
    [opening, pump],
    100_000
);
mod fl_function_export_fz {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/function_export.fz");
}
fuzzylite_agrees!(
    function_export_fz,
    fl_function_export_fz,
    "function_export.fz",
    function_export,
    [0, 1],
    [y],
    100_000
);
mod fl_function_memberships_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/function_memberships.fll");
}
fuzzylite_agrees!(
    function_memberships_fll,
    fl_function_memberships_fll,
    "function_memberships.fll",
    function_memberships,
    [0, 1],
    [y, z],
    5_000
);
mod fl_function_reads_outputs_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/function_reads_outputs.fll");
}
fuzzylite_agrees!(state function_reads_outputs_fll, fl_function_reads_outputs_fll, "function_reads_outputs.fll", function_reads_outputs, [0, 1], [base, level, spread, gap], 10_000);
mod fl_function_terms_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/function_terms.fll");
}
fuzzylite_agrees!(
    function_terms_fll,
    fl_function_terms_fll,
    "function_terms.fll",
    function_terms,
    [0, 1],
    [wave, total],
    100_000
);
mod fl_fuzzylite_binary_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/fuzzylite_binary.fll");
}
fuzzylite_agrees!(
    fuzzylite_binary_fll,
    fl_fuzzylite_binary_fll,
    "fuzzylite_binary.fll",
    fuzzylite_binary,
    [0, 1],
    [y],
    100_000
);
mod fl_fuzzylite_terms_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/fuzzylite_terms.fll");
}
fuzzylite_agrees!(
    fuzzylite_terms_fll,
    fl_fuzzylite_terms_fll,
    "fuzzylite_terms.fll",
    fuzzylite_terms,
    [0, 1],
    [y],
    20_000
);
mod fl_gated_chain_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/gated_chain.fll");
}
fuzzylite_agrees!(
    gated_chain_fll,
    fl_gated_chain_fll,
    "gated_chain.fll",
    gated_chain,
    [0, 1],
    [force, alarm],
    100_000
);
mod fl_hedged_chain_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/hedged_chain.fll");
}
fuzzylite_agrees!(
    hedged_chain_fll,
    fl_hedged_chain_fll,
    "hedged_chain.fll",
    hedged_chain,
    [0, 1],
    [force, alarm],
    100_000
);
mod fl_hedges_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/hedges.fll");
}
fuzzylite_agrees!(hedges_fll, fl_hedges_fll, "hedges.fll", hedges, [0, 1], [u], 20_000);
mod fl_hybrid_outputs_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/hybrid_outputs.fll");
}
fuzzylite_agrees!(
    hybrid_outputs_fll,
    fl_hybrid_outputs_fll,
    "hybrid_outputs.fll",
    hybrid_outputs,
    [0, 1],
    [clipped, scaled, weighted],
    100_000
);
mod fl_inverse_tsukamoto_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/inverse_tsukamoto.fll");
}
fuzzylite_agrees!(
    inverse_tsukamoto_fll,
    fl_inverse_tsukamoto_fll,
    "inverse_tsukamoto.fll",
    inverse_tsukamoto,
    [0, 1],
    [avg, total, auto],
    100_000
);
mod fl_mam21_exact_centroid_fz {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/mam21_exact_centroid.fz");
}
fuzzylite_agrees!(
    mam21_exact_centroid_fz,
    fl_mam21_exact_centroid_fz,
    "mam21_exact_centroid.fz",
    mam21,
    [0, 1],
    [force],
    5_000
);
mod fl_mean_of_maximum_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/mean_of_maximum.fll");
}
fuzzylite_agrees!(
    mean_of_maximum_fll,
    fl_mean_of_maximum_fll,
    "mean_of_maximum.fll",
    plateaus,
    [0],
    [y],
    100_000
);
mod fl_norms_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/norms.fll");
}
fuzzylite_agrees!(norms_fll, fl_norms_fll, "norms.fll", norms, [0, 1], [u], 20_000);
mod fl_output_options_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/output_options.fll");
}
fuzzylite_agrees!(state output_options_fll, fl_output_options_fll, "output_options.fll", output_options, [0, 1], [held, clipped, missing, both], 100_000);
mod fl_rule_blocks_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/rule_blocks.fll");
}
fuzzylite_agrees!(
    rule_blocks_fll,
    fl_rule_blocks_fll,
    "rule_blocks.fll",
    rule_blocks,
    [0, 1],
    [force, alarm],
    100_000
);
mod fl_sugeno_aggregation_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/sugeno_aggregation.fll");
}
fuzzylite_agrees!(
    sugeno_aggregation_fll,
    fl_sugeno_aggregation_fll,
    "sugeno_aggregation.fll",
    grouped,
    [0, 1],
    [mx, ps, es],
    100_000
);
mod fl_tsukamoto_terms_fll {
    fuzzy::fuzzy!("../fuzzy-dsl/tests/data/fuzzylite/tsukamoto_terms.fll");
}
fuzzylite_agrees!(
    tsukamoto_terms_fll,
    fl_tsukamoto_terms_fll,
    "tsukamoto_terms.fll",
    tsukamoto_terms,
    [0, 1],
    [linear, curved, summed],
    100_000
);
