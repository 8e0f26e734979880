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
