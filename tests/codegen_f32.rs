//! `fuzzy!(path, float = f32)`: every codegen fixture compiled in single precision agrees
//! with the `f64` interpreter within a stated bound per output, on 100,000 seeded points
//! per system (the points of `codegen_agree`: uniform inside and outside the universes, the
//! terms' parameters, the bounds, ±inf and NaN), each rounded to `f32` first and the
//! interpreter evaluated at the rounded inputs, so the difference is the f32 arithmetic
//! alone.
//!
//! The bound of an output is `K · 2⁻²⁴ · W`, `W` its universe width and `2⁻²⁴` the unit
//! roundoff of `f32`, with `K` from the output's defuzzifier ([`f32_factor`]):
//!
//! - continuous defuzzifiers computed exactly or by sampling (closed-form and
//!   piecewise-linear centroid and bisector, `centroid(N)`, weighted average / sum):
//!   `K = 256`. Each is a short chain of roundings (a membership, one or two t-norms, the
//!   area and moment sums of a few dozen terms, one division); the closed-form centroid
//!   loses a few bits more to cancellation where the area is small, so `K` allows 8 bits
//!   where the measured worst is at most 4 (16 u·W, the snapshot).
//! - the same through the adaptive quadrature (smooth terms or probor aggregation, exact
//!   centroid or bisector): `K = 1024`. The quadrature stops when its error estimate is
//!   within 16 ε of the integrals (`fuzzy_kernel`'s tolerance for `f32`), and the kinks of
//!   clipped smooth sets are located in `f32`; the measured worst is 235 u·W
//!   (`shapes_smooth`), so `K` is four times that, rounded up to a power of two.
//! - a weighted mean is ill-conditioned when every strength is small: `f32` computes a
//!   strength to an absolute error of a few ε (`not x = 1 - x` cancels near 1; a
//!   membership far in a tail underflows), so where the largest strength `s` concluding
//!   the output is below 1 the bound is divided by `s` (capped at `W`: where nothing fires
//!   in `f64` but a strength of a few ε does in `f32`, the `f64` default and an `f32`
//!   centroid differ by up to the width). `shapes_pwl.w` shows it: at `a = 5.5` every
//!   strength concluding `w` is below 1e-6.
//! - a Tsukamoto output weighs each term's inverse at its degree, and a hedge on the
//!   conclusion (`seldom` near 1, `somewhat` near 0) or the inverse (`s_shape` near its top,
//!   where its slope vanishes) is a square root of its argument's error there: an error of
//!   one rounding can move the result by `√u`, far above `K u W` (`hedged_tsukamoto` in
//!   `tests/emit_c.rs`: `extremely` of a strength 0.9999 is 1 − 2·10⁻⁸ in `f64`, 1 in `f32`,
//!   and the inverse of `s_shape(0.2, 0.9)` moves by 7·10⁻⁵ between them). Its bound at a
//!   point adds what the strengths' errors (8 u each, 2 u more per hedge and S-norm) become
//!   through its hedges, aggregation and inverses, to first order in the degrees
//!   (`f32_bound::tsukamoto_amplification`).
//! - a sampled bisector (`bisector(N)`) returns one of its samples: where the half area
//!   falls on a sample boundary, an `f32` rounding moves the result to the neighbouring
//!   sample, so its bound is the one above plus one sample spacing (`W / (N - 1)`, the
//!   wider of the two grids). `sampled_norms` (bisector(300) over a drastic sum) shows it:
//!   its worst is one spacing of 300 samples.
//! - maximum-based defuzzifiers (`mom`, `som`, `lom`, exact or sampled): the result jumps
//!   where two maxima tie, and a tie decided differently in `f32` moves it by up to the
//!   whole universe. `f32` cannot promise more than `W` there; the bound is `W`, and the
//!   snapshot shows how far the measured worst is from it.
//!
//! - an output whose function terms read earlier outputs (`function_outputs`,
//!   `function_outputs_held` in `functions.fz`) computes its formulas from their `f32`
//!   values, so it carries their errors too: its bound adds the bounds of the outputs it
//!   reads (the fixtures' formulas move by at most as much as the outputs they read,
//!   `|∂f/∂y| ≤ 1`; at `e` just below 3 `held` fires at a few 1e-4, and `offset` and
//!   `scaled` inherit its widened bound).
//!
//! NaN and out-of-range inputs behave as in `f64` (checked on every sampled point, and
//! directly below): NaN gives `DEFAULT`, `±inf` and values outside the universe are clipped.
//! The measured worst error per output is snapshotted
//! (`tests/snapshots/codegen_f32__f32_worst_errors.snap`; the README quotes it).

use fuzzy_dsl::interpret::Evaluator;
use integration_tests::f32_bound::{f32_factor, own_bound_at, sample_step, U32};
use integration_tests::points::{self, Rng};
use rayon::prelude::*;
use std::fmt::Write as _;

mod paper {
    fuzzy::fuzzy!("../rules/self_tuning.fz", float = f32);
}
mod variants {
    fuzzy::fuzzy!("fixtures/grid_variants.fz", float = f32);
}
mod general {
    fuzzy::fuzzy!("fixtures/general.fz", float = f32);
}
mod shapes {
    fuzzy::fuzzy!("fixtures/shapes.fz", float = f32);
}
mod grids {
    fuzzy::fuzzy!("fixtures/grid3.fz", float = f32);
    fuzzy::fuzzy!("fixtures/grid4.fz", float = f32);
    fuzzy::fuzzy!("fixtures/grid_sum.fz", float = f32);
}
mod structure {
    fuzzy::fuzzy!("fixtures/structure.fz", float = f32);
}
mod norms {
    fuzzy::fuzzy!("fixtures/norms.fz", float = f32);
}
mod hedges {
    fuzzy::fuzzy!("fixtures/hedges.fz", float = f32);
}
mod conclusion_hedges {
    fuzzy::fuzzy!("fixtures/conclusion_hedges.fz", float = f32);
}
mod activation {
    fuzzy::fuzzy!("fixtures/activation.fz", float = f32);
}
mod functions {
    fuzzy::fuzzy!("fixtures/functions.fz", float = f32);
}
mod trees {
    fuzzy::fuzzy!("fixtures/tree.fz", float = f32);
}

/// One system: its file, its name, and its f32 `infer` on a slice.
struct Case {
    file: &'static str,
    system: &'static str,
    infer: fn(&[f32]) -> Vec<f32>,
}

macro_rules! case {
    ($file:literal, $m:path, $name:literal, [$($i:tt),*], [$($o:ident),*]) => {
        Case {
            file: $file,
            system: $name,
            infer: |x: &[f32]| {
                use $m as m;
                let out = m::infer($(x[$i]),*);
                vec![$(out.$o),*]
            },
        }
    };
}

const CASES: &[Case] = &[
    case!(
        "../rules/self_tuning.fz",
        paper::self_tuning,
        "self_tuning",
        [0, 1],
        [u, alpha]
    ),
    case!(
        "fixtures/grid_variants.fz",
        variants::grid_product,
        "grid_product",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/grid_variants.fz",
        variants::grid_sum,
        "grid_sum",
        [0, 1],
        [y, z]
    ),
    case!(
        "fixtures/grid_variants.fz",
        variants::grid_general_out,
        "grid_general_out",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/grid_variants.fz",
        variants::grid_sugeno,
        "grid_sugeno",
        [0, 1],
        [y]
    ),
    case!("fixtures/grid3.fz", grids::grid3, "grid3", [0, 1, 2], [y]),
    case!("fixtures/grid4.fz", grids::grid4, "grid4", [0, 1, 2, 3], [y]),
    case!("fixtures/grid_sum.fz", grids::grid_sum, "grid_sum", [0, 1], [y, z]),
    case!("fixtures/general.fz", general::tipper, "tipper", [0, 1], [tip]),
    case!("fixtures/general.fz", general::logic, "logic", [0, 1], [y, z]),
    case!("fixtures/general.fz", general::sampled, "sampled", [0, 1], [y]),
    case!("fixtures/general.fz", general::smooth_out, "smooth_out", [0], [y]),
    case!("fixtures/general.fz", general::smooth_som, "smooth_som", [0], [y]),
    case!("fixtures/general.fz", general::sugeno, "sugeno", [0, 1], [y]),
    case!("fixtures/shapes.fz", shapes::shapes_pwl, "shapes_pwl", [0, 1], [y, w]),
    case!(
        "fixtures/shapes.fz",
        shapes::shapes_bisector,
        "shapes_bisector",
        [0],
        [y]
    ),
    case!("fixtures/shapes.fz", shapes::shapes_probor, "shapes_probor", [0], [y]),
    case!("fixtures/shapes.fz", shapes::shapes_smooth, "shapes_smooth", [0], [y]),
    case!(
        "fixtures/shapes.fz",
        shapes::shapes_linspace,
        "shapes_linspace",
        [0],
        [y]
    ),
    case!(
        "fixtures/shapes.fz",
        shapes::shapes_linspace_mom,
        "shapes_linspace_mom",
        [0],
        [y]
    ),
    case!(
        "fixtures/shapes.fz",
        shapes::fuzzylite_pwl,
        "fuzzylite_pwl",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/shapes.fz",
        shapes::fuzzylite_smooth,
        "fuzzylite_smooth",
        [0],
        [y]
    ),
    case!(
        "fixtures/structure.fz",
        structure::hybrid,
        "hybrid",
        [0, 1],
        [clipped, scaled, weighted]
    ),
    case!(
        "fixtures/structure.fz",
        structure::grid_own_ops,
        "grid_own_ops",
        [0, 1],
        [u, v]
    ),
    case!(
        "fixtures/structure.fz",
        structure::tsukamoto,
        "tsukamoto",
        [0, 1],
        [linear, curved, summed]
    ),
    case!(
        "fixtures/structure.fz",
        structure::inverse,
        "inverse",
        [0, 1],
        [avg, total]
    ),
    case!(
        "fixtures/structure.fz",
        structure::chained,
        "chained",
        [0, 1],
        [third, second, first]
    ),
    case!(
        "fixtures/structure.fz",
        structure::blocks,
        "blocks",
        [0, 1],
        [force, alarm]
    ),
    case!(
        "fixtures/structure.fz",
        structure::grouped,
        "grouped",
        [0, 1],
        [mx, ps, es]
    ),
    case!(
        "fixtures/norms.fz",
        norms::einstein_hamacher,
        "einstein_hamacher",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/norms.fz",
        norms::drastic_nilpotent,
        "drastic_nilpotent",
        [0, 1],
        [y]
    ),
    case!("fixtures/norms.fz", norms::sampled_norms, "sampled_norms", [0, 1], [y]),
    case!(
        "fixtures/norms.fz",
        norms::table_einstein,
        "table_einstein",
        [0, 1],
        [u]
    ),
    case!(
        "fixtures/norms.fz",
        norms::expression_norms,
        "expression_norms",
        [0, 1],
        [y, z]
    ),
    case!(
        "fixtures/norms.fz",
        norms::table_expression,
        "table_expression",
        [0, 1],
        [u]
    ),
    case!("fixtures/hedges.fz", hedges::hedged_pwl, "hedged_pwl", [0, 1], [y]),
    case!(
        "fixtures/hedges.fz",
        hedges::hedged_smooth,
        "hedged_smooth",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/hedges.fz",
        hedges::hedged_sampled,
        "hedged_sampled",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/conclusion_hedges.fz",
        conclusion_hedges::conclusion_hedges,
        "conclusion_hedges",
        [0, 1],
        [y, z, q]
    ),
    case!(
        "fixtures/activation.fz",
        activation::act_highest,
        "act_highest",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/activation.fz",
        activation::act_first,
        "act_first",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/activation.fz",
        activation::act_last_lowest,
        "act_last_lowest",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/activation.fz",
        activation::act_proportional,
        "act_proportional",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/activation.fz",
        activation::act_threshold,
        "act_threshold",
        [0, 1],
        [y]
    ),
    case!(
        "fixtures/functions.fz",
        functions::functions,
        "functions",
        [0, 1],
        [wave, total]
    ),
    case!(
        "fixtures/functions.fz",
        functions::function_memberships,
        "function_memberships",
        [0, 1],
        [y, z]
    ),
    case!(
        "fixtures/functions.fz",
        functions::function_outputs,
        "function_outputs",
        [0, 1],
        [base, level, spread, gap]
    ),
    // Outputs with state: `State::infer` step after step, as the one interpreter
    // `Evaluator` of `check` walks the same points (each thread its own state).
    Case {
        file: "fixtures/structure.fz",
        system: "options",
        infer: |x: &[f32]| {
            use structure::options as m;
            thread_local! {
                static STATE: std::cell::RefCell<m::State> = const { std::cell::RefCell::new(m::State::new()) };
            }
            STATE.with(|s| {
                let out = s.borrow_mut().infer(x[0], x[1]);
                vec![out.held, out.clipped, out.missing, out.both]
            })
        },
    },
    Case {
        file: "fixtures/functions.fz",
        system: "function_outputs_held",
        infer: |x: &[f32]| {
            use functions::function_outputs_held as m;
            thread_local! {
                static STATE: std::cell::RefCell<m::State> = const { std::cell::RefCell::new(m::State::new()) };
            }
            STATE.with(|s| {
                let out = s.borrow_mut().infer(x[0]);
                vec![out.held, out.offset, out.scaled]
            })
        },
    },
];

/// One row of the table: the worst error of each output and its bound.
fn check(case: &Case) -> String {
    let path = format!("{}/{}", env!("CARGO_MANIFEST_DIR"), case.file);
    let src = std::fs::read_to_string(&path).unwrap();
    let (model, _) = fuzzy_dsl::load(case.file, &src).unwrap_or_else(|d| panic!("{}", d.render()));
    let sys = model.system(case.system).unwrap();
    let mut ev = Evaluator::new(sys);
    let mut sets = Evaluator::general(sys);
    let widths: Vec<f64> = sys.outputs.iter().map(|o| o.var.universe.width()).collect();
    let factors: Vec<Option<f64>> = (0..sys.outputs.len()).map(|o| f32_factor(sys, o)).collect();
    // The earlier outputs each output's formulas read: their errors are added to its bound.
    let reads: Vec<Vec<usize>> = (0..sys.outputs.len()).map(|o| sys.formula_reads(o)).collect();
    // Every output's bound at one point (see the crate docs): `K u W / min(1, s)` (and a
    // Tsukamoto output's amplification), at most `W`, plus the bounds of the outputs its
    // formulas read.
    let mut bounds_at = |x: &[f64]| -> Vec<f64> {
        let mut b: Vec<f64> = Vec::with_capacity(widths.len());
        for (o, read) in reads.iter().enumerate() {
            let own = own_bound_at(sys, &mut sets, o, x);
            let read: f64 = read.iter().map(|&j| b[j]).sum();
            b.push(own + read);
        }
        b
    };
    // The bound where every strength is at least 1, as the table shows it.
    let mut bounds: Vec<f64> = Vec::with_capacity(widths.len());
    for o in 0..widths.len() {
        let own = factors[o].map_or(widths[o], |k| k * U32 * widths[o] + sample_step(sys, o));
        let read: f64 = reads[o].iter().map(|&j| bounds[j]).sum();
        bounds.push(own + read);
    }
    // Points where the error exceeded that plain bound (allowed by small strengths).
    let mut widened = vec![0usize; sys.outputs.len()];
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ case.system.len() as u64);
    let n = points::count(case.system);
    let start = std::time::Instant::now();
    let mut worst = vec![0.0f64; sys.outputs.len()];
    // Every point is checked; the first few violations are reported together.
    let mut violations: Vec<String> = Vec::new();
    let mut x32 = vec![0.0f32; sys.inputs.len()];
    let mut x = vec![0.0f64; sys.inputs.len()];
    for k in 0..n {
        for i in 0..x.len() {
            x32[i] = points::input(&mut rng, sys, i) as f32;
            x[i] = f64::from(x32[i]);
        }
        let want = ev.evaluate(&x).unwrap().to_vec();
        let got = (case.infer)(&x32);
        let mut at: Option<Vec<f64>> = None;
        for (o, (&g, &w)) in got.iter().zip(&want).enumerate() {
            let g = f64::from(g);
            let d = (g - w).abs();
            let d = if d.is_nan() && g.is_nan() == w.is_nan() { 0.0 } else { d };
            let b = if d <= bounds[o] {
                bounds[o]
            } else {
                widened[o] += 1;
                at.get_or_insert_with(|| bounds_at(&x))[o]
            };
            if (d.is_nan() || d > b) && violations.len() < 5 {
                violations.push(format!(
                    "{}.{} at point {k} {x:?}: f32 {g:e}, interpreter {w:e} (error {d:e} > bound {b:e})",
                    case.system, sys.outputs[o].var.name
                ));
            }
            worst[o] = worst[o].max(d);
        }
    }
    let cols: Vec<String> = sys
        .outputs
        .iter()
        .zip(worst.iter().zip(&bounds))
        .zip(&widened)
        .map(|((o, (w, b)), &n)| {
            let small = if n > 0 {
                format!("; {n} points above it, all within it / s")
            } else {
                String::new()
            };
            format!("{} {w:.1e} (bound {b:.1e}{small})", o.var.name)
        })
        .collect();
    let row = format!("{:<20} {:>7} points  {}", case.system, n, cols.join(", "));
    eprintln!("{row}  [{:.1} s]", start.elapsed().as_secs_f64());
    assert!(violations.is_empty(), "{row}\n{}", violations.join("\n"));
    row
}

#[test]
fn f32_agrees_with_the_f64_interpreter_on_every_fixture() {
    // In parallel (rayon), in the table's order.
    let rows: Vec<String> = CASES.par_iter().map(check).collect();
    let mut table = String::new();
    for r in rows {
        let _ = writeln!(table, "{r}");
    }
    eprintln!("{table}");
    // Debug builds run fewer points for three systems (see `points`), so each profile has
    // its own snapshot.
    let name = if cfg!(debug_assertions) {
        "f32_worst_errors"
    } else {
        "f32_worst_errors_release"
    };
    insta::assert_snapshot!(name, table);
}

/// The same API shape as `f64`: `infer`, `Output`, per-output functions and the constants,
/// in `f32`; NaN gives `DEFAULT`, out-of-range inputs are clipped.
#[test]
fn the_f32_module_has_the_f64_api() {
    use paper::self_tuning as st;
    let out: st::Output = st::infer(0.3f32, -0.2f32);
    let u: f32 = st::infer_u(0.3, -0.2);
    let alpha: f32 = st::infer_alpha(0.3, -0.2);
    assert_eq!(out.u.to_bits(), u.to_bits());
    assert_eq!(out.alpha.to_bits(), alpha.to_bits());
    assert_eq!(st::INPUTS, ["e", "de"]);
    assert_eq!(st::OUTPUTS, ["u", "alpha"]);
    let universes: [(f32, f32); 2] = st::INPUT_UNIVERSES;
    assert_eq!(universes, [(-1.0, 1.0), (-1.0, 1.0)]);
    assert_eq!(st::OUTPUT_UNIVERSES, [(-1.0f32, 1.0f32), (0.0, 1.0)]);
    assert_eq!(st::infer(f32::NAN, 0.0), st::DEFAULT);
    assert_eq!(st::infer_u(0.0, f32::NAN), st::DEFAULT.u);
    assert_eq!(st::infer(f32::INFINITY, f32::NEG_INFINITY), st::infer(1.0, -1.0));
    assert_eq!(st::infer(7.0, -3.5), st::infer(1.0, -1.0));
    // The general strategy too (kernel at f32).
    use general::tipper as t;
    assert_eq!(t::infer(f32::NAN, 3.0), t::DEFAULT);
    assert_eq!(t::infer(-4.0, 12.0), t::infer(0.0, 10.0));
}

/// The README quotes rows of the optimised build's snapshot (100,000 points per system).
#[test]
fn readme_rows_are_in_the_snapshot() {
    let root = integration_tests::workspace_root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let snap =
        std::fs::read_to_string(root.join("tests/snapshots/codegen_f32__f32_worst_errors_release.snap")).unwrap();
    let start = readme
        .find("Worst error of `fuzzy!(.., float = f32)`")
        .expect("the README section");
    let rest = &readme[start..];
    let open = rest.find("```text\n").unwrap() + "```text\n".len();
    let close = rest[open..].find("```").unwrap();
    let rows: Vec<&str> = rest[open..open + close].lines().collect();
    assert!(rows.len() >= 4);
    for row in rows {
        assert!(snap.lines().any(|l| l == row), "README row not in the snapshot: {row}");
    }
}

/// The bound of output `o` of `sys` at `x` (as [`check`]'s): `own_bound_at`.
fn member_bound(sys: &fuzzy_dsl::System, o: usize, x: &[f64]) -> f64 {
    own_bound_at(sys, &mut Evaluator::general(sys), o, x)
}

/// A tree in `f32` (`plant` of `tree.fz`: `sensor` feeding `fan` and `lamp`) on 20,000 seeded
/// points in every build: the tree's `infer` is its members' `f32` functions called in order
/// (bit for bit), and each member is within its own bound of the `f64` interpreter evaluated
/// at the `f32` values it received (its inputs rounded to `f32`, the upstream `power` as the
/// `f32` `sensor` computed it): the error of a member is its own arithmetic. End to end, the
/// error of `sensor`'s `power` also travels through `fan` and `lamp`; the snapshot records
/// the measured worst of both (`tests/snapshots/codegen_f32__f32_tree_worst_errors.snap`).
#[test]
fn f32_trees_are_their_members_in_order() {
    let path = format!("{}/fixtures/tree.fz", env!("CARGO_MANIFEST_DIR"));
    let (model, _) = fuzzy_dsl::load("tree.fz", &std::fs::read_to_string(path).unwrap()).unwrap();
    let tree = model.tree("plant").unwrap();
    let (sensor, fan, lamp) = (
        model.system("sensor").unwrap(),
        model.system("fan").unwrap(),
        model.system("lamp").unwrap(),
    );
    let mut ev = fuzzy_dsl::interpret::TreeEvaluator::new(&model, tree);
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ 5);
    let n = 20_000;
    // Worst member errors (power, speed, glow) and end-to-end errors (speed, glow), in u·W.
    let mut member = [0.0f64; 3];
    let mut end = [0.0f64; 2];
    let widths = [1.0, 100.0, 1.0];
    for k in 0..n {
        let a32 = points::input(&mut rng, sensor, 0) as f32;
        let l32 = points::input(&mut rng, fan, 1) as f32;
        let (a, l) = (f64::from(a32), f64::from(l32));
        let out = trees::plant::infer(a32, l32);
        let p32 = trees::sensor::infer(a32).power;
        let speed32 = trees::fan::infer(p32, l32).speed;
        let glow32 = trees::lamp::infer(p32, l32).glow;
        assert_eq!(out.speed.to_bits(), speed32.to_bits(), "at {k} ({a}, {l})");
        assert_eq!(out.glow.to_bits(), glow32.to_bits(), "at {k} ({a}, {l})");
        assert_eq!(trees::plant::infer_speed(a32, l32).to_bits(), speed32.to_bits());
        let p = f64::from(p32);
        let checks = [
            (sensor, vec![a], f64::from(p32), 0),
            (fan, vec![p, l], f64::from(speed32), 1),
            (lamp, vec![p, l], f64::from(glow32), 2),
        ];
        for (sys, x, got, slot) in checks {
            let want = fuzzy_dsl::interpret::evaluate(sys, &x).unwrap()[0];
            let d = if got.is_nan() && want.is_nan() {
                0.0
            } else {
                (got - want).abs()
            };
            let b = member_bound(sys, 0, &x);
            assert!(
                d <= b,
                "{}: at {k} {x:?}: f32 {got:e}, interpreter {want:e} (error {d:e} > bound {b:e})",
                sys.name
            );
            member[slot] = member[slot].max(d / (U32 * widths[slot]));
        }
        let want = ev.evaluate(&[a, l]).unwrap();
        for (o, got) in [f64::from(out.speed), f64::from(out.glow)].into_iter().enumerate() {
            let d = if got.is_nan() && want[o].is_nan() {
                0.0
            } else {
                (got - want[o]).abs()
            };
            end[o] = end[o].max(d / (U32 * widths[o + 1]));
        }
    }
    let table = format!(
        "plant {n} points, worst error in u·W (u = 2⁻²⁴, W the output's width)\n  members at the f32 values they receive: sensor.power {:.1}, fan.speed {:.1}, lamp.glow {:.1} (bounds {:?} where every strength is 1)\n  end to end against the f64 tree: speed {:.1}, glow {:.1}\n",
        member[0],
        member[1],
        member[2],
        [sensor, fan, lamp].map(|s| f32_factor(s, 0).unwrap_or(f64::INFINITY)),
        end[0],
        end[1]
    );
    eprintln!("{table}");
    insta::assert_snapshot!("f32_tree_worst_errors", table);
}
