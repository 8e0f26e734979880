//! `fuzzy_fixed!`: the integer-only Rust of `fuzzy_dsl::codegen::fixed` agrees with the
//! interpreter within the bound it states (`ERROR_BOUNDS`, the same as the C emitter's), on
//! 100,000 seeded points per system over the whole integer range, the peaks' integer
//! neighbourhoods and the two ends.

use fuzzy_dsl::emit_c::{fixed, Number};
use fuzzy_dsl::interpret::Evaluator;
use integration_tests::points::Rng;

mod q15 {
    fuzzy_macros::fuzzy_fixed!("../rules/self_tuning.fz", q15);
    fuzzy_macros::fuzzy_fixed!("fixtures/grid3.fz", q15);
    pub mod variants {
        fuzzy_macros::fuzzy_fixed!("fixtures/grid_sum.fz", q15);
    }
    pub mod more {
        fuzzy_macros::fuzzy_fixed!("fixtures/grid_fixed.fz", q15);
        fuzzy_macros::fuzzy_fixed!("fixtures/grid_wsum.fz", q15);
    }
}
mod q31 {
    fuzzy_macros::fuzzy_fixed!("../rules/self_tuning.fz", q31);
    pub mod variants {
        fuzzy_macros::fuzzy_fixed!("fixtures/grid_sum.fz", q31);
    }
    pub mod more {
        fuzzy_macros::fuzzy_fixed!("fixtures/grid_fixed.fz", q31);
        fuzzy_macros::fuzzy_fixed!("fixtures/grid_wsum.fz", q31);
    }
}

/// Check `infer` (integers in, integers out) against the interpreter.
fn check(
    file: &str,
    system: &str,
    b: u32,
    bounds: &[Option<f64>],
    in_scaling: &[(f64, f64)],
    out_scaling: &[(f64, f64)],
    infer: impl Fn(&[i64]) -> Vec<i64>,
) {
    let path = format!("{}/{file}", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&path).unwrap();
    let (model, _) = fuzzy_dsl::load(file, &src).unwrap();
    let sys = model.system(system).unwrap();
    let number = if b == 15 { Number::Q15 } else { Number::Q31 };
    assert_eq!(
        fixed::error_bounds(sys, number).unwrap(),
        bounds,
        "the stated bounds are the C emitter's"
    );
    let top = 1i64 << b;
    let mut ev = Evaluator::new(sys);
    let mut rng = Rng(0x2545_f491_4f6c_dd1d ^ u64::from(b));
    let mut worst = vec![0.0f64; bounds.len()];
    for _ in 0..100_000 {
        let q: Vec<i64> = (0..sys.inputs.len())
            .map(|i| match rng.bits() % 10 {
                0..=5 => (rng.bits() % (2 * top as u64)) as i64 - top,
                6..=8 => {
                    let (mid, hw) = in_scaling[i];
                    let terms = &sys.inputs[i].terms;
                    let p = terms[(rng.bits() % terms.len() as u64) as usize].shape.params()[1];
                    let c = ((p - mid) / hw * top as f64).round() as i64 + (rng.bits() % 5) as i64 - 2;
                    c.clamp(-top, top - 1)
                }
                _ => [-top, top - 1][(rng.bits() % 2) as usize],
            })
            .collect();
        let x: Vec<f64> = q
            .iter()
            .zip(in_scaling)
            .map(|(&q, &(mid, hw))| mid + hw * q as f64 / top as f64)
            .collect();
        let want = ev.evaluate(&x).unwrap().to_vec();
        let got = infer(&q);
        for (o, ((&g, &w), &(mid, hw))) in got.iter().zip(&want).zip(out_scaling).enumerate() {
            let g = mid + hw * g as f64 / top as f64;
            let d = (g - w).abs();
            if let Some(bound) = bounds[o] {
                assert!(
                    d <= bound + 1e-12,
                    "{system} output {o} at {q:?}: {g} vs {w} (error {d:e} > {bound:e})"
                );
            }
            worst[o] = worst[o].max(d);
        }
    }
    eprintln!("{system} q{b}: worst {worst:?}, bounds {bounds:?}");
}

#[test]
fn self_tuning_q15() {
    use q15::self_tuning as m;
    check(
        "../rules/self_tuning.fz",
        "self_tuning",
        15,
        &m::ERROR_BOUNDS,
        &m::INPUT_SCALING,
        &m::OUTPUT_SCALING,
        |q| {
            let o = m::infer(q[0] as i16, q[1] as i16);
            vec![o.u.into(), o.alpha.into()]
        },
    );
}

#[test]
fn self_tuning_q31() {
    use q31::self_tuning as m;
    check(
        "../rules/self_tuning.fz",
        "self_tuning",
        31,
        &m::ERROR_BOUNDS,
        &m::INPUT_SCALING,
        &m::OUTPUT_SCALING,
        |q| {
            let o = m::infer(q[0] as i32, q[1] as i32);
            vec![o.u.into(), o.alpha.into()]
        },
    );
}

#[test]
fn grid3_q15() {
    use q15::grid3 as m;
    check(
        "fixtures/grid3.fz",
        "grid3",
        15,
        &m::ERROR_BOUNDS,
        &m::INPUT_SCALING,
        &m::OUTPUT_SCALING,
        |q| vec![m::infer(q[0] as i16, q[1] as i16, q[2] as i16).y.into()],
    );
}

#[test]
fn grid_sum_q15_and_q31() {
    use q15::variants::grid_sum as m;
    check(
        "fixtures/grid_sum.fz",
        "grid_sum",
        15,
        &m::ERROR_BOUNDS,
        &m::INPUT_SCALING,
        &m::OUTPUT_SCALING,
        |q| {
            let o = m::infer(q[0] as i16, q[1] as i16);
            vec![o.y.into(), o.z.into()]
        },
    );
    use q31::variants::grid_sum as n;
    check(
        "fixtures/grid_sum.fz",
        "grid_sum",
        31,
        &n::ERROR_BOUNDS,
        &n::INPUT_SCALING,
        &n::OUTPUT_SCALING,
        |q| {
            let o = n::infer(q[0] as i32, q[1] as i32);
            vec![o.y.into(), o.z.into()]
        },
    );
}

/// The systems of `fixtures/grid_fixed.fz` and `fixtures/grid_wsum.fz`: max aggregation
/// with product implication, Sugeno weighted average and sum (linear terms, `lock_range`),
/// per-output operators.
#[test]
fn grid_fixed_systems_q15_and_q31() {
    macro_rules! both {
        ($file:literal, $sys:ident, |$o:ident| $outs:expr) => {{
            use q15::more::$sys as m;
            check(
                $file,
                stringify!($sys),
                15,
                &m::ERROR_BOUNDS,
                &m::INPUT_SCALING,
                &m::OUTPUT_SCALING,
                |q| {
                    let $o = m::infer(q[0] as i16, q[1] as i16);
                    $outs.iter().map(|&v: &i16| i64::from(v)).collect()
                },
            );
            use q31::more::$sys as n;
            check(
                $file,
                stringify!($sys),
                31,
                &n::ERROR_BOUNDS,
                &n::INPUT_SCALING,
                &n::OUTPUT_SCALING,
                |q| {
                    let $o = n::infer(q[0] as i32, q[1] as i32);
                    $outs.iter().map(|&v: &i32| i64::from(v)).collect()
                },
            );
        }};
    }
    both!("fixtures/grid_fixed.fz", grid_product, |o| [o.y]);
    both!("fixtures/grid_fixed.fz", grid_sugeno, |o| [o.y]);
    both!("fixtures/grid_fixed.fz", grid_own_ops, |o| [o.u, o.v]);
    both!("fixtures/grid_wsum.fz", grid_wsum, |o| [o.s, o.c, o.y]);
    // Every output of these has a bound but grid_product's (an empty cell).
    assert_eq!(q15::more::grid_product::ERROR_BOUNDS, [None]);
    for b in q15::more::grid_wsum::ERROR_BOUNDS
        .iter()
        .chain(&q31::more::grid_sugeno::ERROR_BOUNDS)
    {
        assert!(b.is_some_and(|b| b > 0.0 && b < 1e-2), "{b:?}");
    }
}
