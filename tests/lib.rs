//! Shared helpers for the integration tests.

use std::path::{Path, PathBuf};

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

/// A path relative to the workspace root, as it should appear in diagnostics.
pub fn relative(path: &Path) -> String {
    let root = workspace_root();
    path.strip_prefix(&root)
        .unwrap_or(path)
        .display()
        .to_string()
        .replace('\\', "/")
}

/// Round to 6 decimals for snapshots, printing `-0` as `0`.
pub fn fmt6(x: f64) -> String {
    let s = format!("{x:.6}");
    if s == "-0.000000" {
        "0.000000".to_string()
    } else {
        s
    }
}

/// Parse the reference CSV `e,de,u,alpha` rows.
pub fn reference_grid() -> Vec<[f64; 4]> {
    let text = include_str!("data/self_tuning_grid.csv");
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .map(|f| f.trim().parse().expect("reference CSV holds numbers"))
                .collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

/// The seeded test points shared by the tests that compare compiled code with the
/// interpreter (`codegen_agree`, `codegen_f32`, `codegen_fixed`, `emit_c`): one generator
/// and one sampling of the inputs, so every number type is checked at the same points.
/// The generated code against the interpreter (`tests/codegen_agree.rs`,
/// `tests/codegen_interop.rs`).
pub mod agree {
    use crate::points::{self, Rng};
    use fuzzy_dsl::interop::{load_path, ImportOptions};
    use fuzzy_dsl::interpret::Evaluator;

    /// `generated` (a system's `infer`, outputs in order) against the interpreter on
    /// [`points::count`] seeded points of `system` in `file` (a path relative to this crate,
    /// any format `fz` reads): bit for bit when `tol` is 0 (the general strategy), within
    /// `tol` otherwise (the grid strategy, whose systems and only they take the interpreter's
    /// fast path, itself checked against the general path).
    pub fn check(file: &str, system: &str, tol: f64, generated: impl Fn(&[f64]) -> Vec<f64>) {
        check_n(file, system, tol, points::count(system), generated);
    }

    /// [`check`] on `n` points.
    pub fn check_n(file: &str, system: &str, tol: f64, n: usize, generated: impl Fn(&[f64]) -> Vec<f64>) {
        let path = format!("{}/{file}", env!("CARGO_MANIFEST_DIR"));
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let (model, _) = load_path(file, &bytes, ImportOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let sys = model.system(system).unwrap();
        let mut ev = Evaluator::new(sys);
        // The general path; for grid systems `ev` takes the fast path, checked against it too.
        let mut general = Evaluator::general(sys);
        assert_eq!(
            ev.has_fast_path(),
            tol > 0.0,
            "{system}: the grid systems, and only they, take the fast path"
        );
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ system.len() as u64);
        let mut worst = 0.0f64;
        let mut x = vec![0.0; sys.inputs.len()];
        for k in 0..n {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi = points::input(&mut rng, sys, i);
            }
            let want = ev.evaluate(&x).unwrap().to_vec();
            let got = generated(&x);
            if ev.has_fast_path() {
                let slow = general.evaluate(&x).unwrap();
                for (o, (w, s)) in want.iter().zip(slow).enumerate() {
                    assert!(
                        (w - s).abs() <= tol,
                        "{system}.{} at point {k} {x:?}: fast path {w:e}, general path {s:e}",
                        sys.outputs[o].var.name
                    );
                }
            }
            for (o, (g, w)) in got.iter().zip(&want).enumerate() {
                let d = (g - w).abs();
                assert!(
                    if tol == 0.0 {
                        g.to_bits() == w.to_bits()
                    } else {
                        d <= tol
                    },
                    "{system}.{} at point {k} {x:?}: generated {g:e}, interpreter {w:e} (diff {d:e})",
                    sys.outputs[o].var.name
                );
                worst = worst.max(d);
            }
        }
        eprintln!("{system}: {n} points, largest difference {worst:e}");
    }
}

pub mod points {
    use fuzzy_dsl::model::{Shape, System};

    /// xorshift64*: a small seeded generator, so a failure reproduces from its seed.
    pub struct Rng(pub u64);

    impl Rng {
        /// The next 64 random bits.
        pub fn bits(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
        }
        /// Uniform in `[0, 1)`, 53 bits.
        pub fn unit(&mut self) -> f64 {
            (self.bits() >> 11) as f64 / (1u64 << 53) as f64
        }
        /// Uniform in `0..n` (`n > 0`).
        pub fn below(&mut self, n: usize) -> usize {
            (self.bits() % n as u64) as usize
        }
    }

    /// Points per system (override with `FUZZY_AGREE_POINTS`): 100,000, but fewer in a
    /// debug build for the systems whose evaluation goes through the adaptive smooth
    /// quadrature or maximum search, which take minutes per 10,000 points unoptimised
    /// (measured in a debug build on the shared 2-core machine: `smooth_som` 88 s for
    /// 5,000 points, `shapes_smooth` 37 s for 20,000). An optimised build (`cargo test
    /// --release -p integration-tests --test …`) runs 100,000 for every system.
    pub fn count(system: &str) -> usize {
        if let Some(n) = std::env::var("FUZZY_AGREE_POINTS").ok().and_then(|s| s.parse().ok()) {
            return n;
        }
        if cfg!(debug_assertions) {
            reduced(system)
        } else {
            100_000
        }
    }

    /// [`count`], at most `debug` in a debug build (`FUZZY_AGREE_POINTS` aside): for the
    /// systems of a test that sets its own debug budget.
    pub fn count_at_most(system: &str, debug: usize) -> usize {
        let n = count(system);
        if cfg!(debug_assertions) && std::env::var_os("FUZZY_AGREE_POINTS").is_none() {
            n.min(debug)
        } else {
            n
        }
    }

    /// The debug build's [`count`] (in every build; `FUZZY_AGREE_POINTS` aside): for tests
    /// whose snapshot must not depend on the build.
    pub fn reduced(system: &str) -> usize {
        if let Some(n) = std::env::var("FUZZY_AGREE_POINTS").ok().and_then(|s| s.parse().ok()) {
            return n;
        }
        match system {
            "smooth_som" | "function_memberships" | "function_outputs" => 5_000,
            "shapes_smooth" => 20_000,
            "hybrid" | "chained" => 20_000,
            "fuzzylite_smooth" | "einstein_hamacher" | "hedged_smooth" => 10_000,
            _ => 100_000,
        }
    }

    /// One input value for input `i` of `sys`: 40 % uniform in the universe, 20 % uniform
    /// over it widened by a quarter on each side, 20 % a term parameter (a Gaussian's mean
    /// and mean ± sigma), 10 % a bound, 3 % NaN, 4 % ±inf, the rest on a grid of eighths.
    pub fn input(rng: &mut Rng, sys: &System, i: usize) -> f64 {
        let v = &sys.inputs[i];
        let (lo, hi) = (v.universe.lo, v.universe.hi);
        let w = hi - lo;
        match rng.below(100) {
            0..=39 => lo + rng.unit() * w,
            40..=59 => lo - 0.25 * w + rng.unit() * 1.5 * w,
            60..=79 => {
                let specials: Vec<f64> = v
                    .terms
                    .iter()
                    .flat_map(|t| match &t.shape {
                        Shape::Gaussian { mean, sigma } => vec![*mean, mean - sigma, mean + sigma],
                        s => s.params(),
                    })
                    .collect();
                if specials.is_empty() {
                    lo + rng.unit() * w
                } else {
                    specials[rng.below(specials.len())]
                }
            }
            80..=89 => {
                if rng.below(2) == 0 {
                    lo
                } else {
                    hi
                }
            }
            90..=92 => f64::NAN,
            93..=94 => f64::INFINITY,
            95..=96 => f64::NEG_INFINITY,
            _ => lo + (rng.below(9) as f64) * w / 8.0,
        }
    }
}

/// The bound of an `f32` result against the `f64` interpreter, `K · 2⁻²⁴ · W` (derived in
/// `tests/codegen_f32.rs`'s docs), shared by the `fuzzy!(.., float = f32)` test and the C
/// emitter's.
pub mod f32_bound {
    use fuzzy_dsl::model::{Aggregation, Defuzzifier, System};

    /// The unit roundoff of `f32`.
    pub const U32: f64 = 1.0 / (1u64 << 24) as f64;

    /// `K` of an output's bound `K · 2⁻²⁴ · W` (see `tests/codegen_f32.rs`), `None` when the bound is
    /// the whole width (maximum-based defuzzifiers).
    pub fn f32_factor(sys: &System, o: usize) -> Option<f64> {
        let (ops, out) = (sys.output_ops(o), &sys.outputs[o]);
        let d = ops.defuzzifier;
        match d {
            Defuzzifier::MeanOfMaximum(_) | Defuzzifier::SmallestOfMaximum(_) | Defuzzifier::LargestOfMaximum(_) => {
                None
            }
            _ => {
                let smooth = ops.aggregation == Aggregation::ProbSum
                    || out.var.terms.iter().any(|t| !t.shape.is_piecewise_linear());
                let quadrature = !d.is_sugeno() && d.resolution().is_none() && smooth;
                Some(if quadrature { 1024.0 } else { 256.0 })
            }
        }
    }

    /// The absolute error of an `f32` rule strength against the `f64` one, at most: a
    /// membership in [0, 1] (a few roundings), one or two norms, `not`, the weight; 8 u.
    pub const STRENGTH_ERROR: f64 = 8.0 * U32;

    /// The absolute error one `f32` hedge or S-norm adds to a value in [0, 1] (two
    /// roundings, `1 - 2 (1 - x)²` and the like): 2 u.
    pub const STEP_ERROR: f64 = 2.0 * U32;

    /// What the strength errors ([`STRENGTH_ERROR`]) of a Tsukamoto output become at one
    /// point, `strengths` the `f64` firing strengths there (every rule chosen); 0 for other
    /// outputs. A degree is its rules' hedged strengths folded by the aggregation, and the
    /// output `Σ d z(d) / Σ d` (or `Σ d z(d)`), `z` a term's inverse; both a hedge (`seldom`
    /// near 1, `somewhat` near 0: square roots) and an inverse (`s_shape` near its top, where
    /// its slope vanishes) can turn an error `e` of their argument into one near `√e`, far
    /// above `K u W` (`1 - 2·10⁻⁸`, `extremely` of a strength 0.9999, is 1 in `f32`, where
    /// the inverse of `s_shape(0.2, 0.9)` moves by 7·10⁻⁵). So each strength is moved by `±e`
    /// (within [0, 1]), the interval carried through its hedges (each named hedge monotone,
    /// each widening it by [`STEP_ERROR`]; an expression hedge, which need not be monotone,
    /// makes the bound infinite) and the aggregation (monotone, as the named ones) into the degree's interval
    /// `[d⁻, d⁺]`, and the output's first-order change is `Σ (d Δz + |z - R| Δd) / Σ d`
    /// (`Σ (d Δz + |z| Δd)` for the sum), `Δd = d⁺ - d⁻`, `Δz` the larger move of `z` over
    /// `[d⁻, d⁺]`; infinite where an inverse is not finite there (the caller caps at `W`).
    pub fn tsukamoto_amplification(sys: &System, o: usize, strengths: &[f64]) -> f64 {
        if !sys.is_tsukamoto(o) {
            return 0.0;
        }
        let ops = sys.output_ops(o);
        let agg = sys.snorm_op(ops.aggregation);
        let terms = &sys.outputs[o].var.terms;
        // (term, [d⁻, d, d⁺]) in order of first conclusion.
        let mut degrees: Vec<(usize, [f64; 3])> = Vec::new();
        for (r, rule) in sys.rules.iter().enumerate() {
            for c in rule
                .consequents
                .iter()
                .filter(|c| c.output == o && c.term < terms.len())
            {
                let w = strengths.get(r).copied().unwrap_or(0.0);
                let mut v = [(w - STRENGTH_ERROR).max(0.0), w, (w + STRENGTH_ERROR).min(1.0)];
                for h in c.hedges.as_slice().iter().rev() {
                    if matches!(h, fuzzy_dsl::model::HedgeOp::Function(_)) {
                        // An expression hedge need not be monotone: the endpoints of the
                        // interval do not bound its image, so no bound short of `W`.
                        return f64::INFINITY;
                    }
                    let [lo, mid, hi] = v.map(|x| h.apply(x, &sys.hedges));
                    // `not` reverses the interval; the hedge's own roundings widen it.
                    v = [lo.min(hi) - STEP_ERROR, mid, lo.max(hi) + STEP_ERROR].map(|x| x.clamp(0.0, 1.0));
                }
                let k = match degrees.iter().position(|(t, _)| *t == c.term) {
                    Some(k) => k,
                    None => {
                        degrees.push((c.term, [0.0; 3]));
                        degrees.len() - 1
                    }
                };
                let d = &mut degrees[k].1;
                for (d, x) in d.iter_mut().zip(v) {
                    *d = fuzzy::kernel::accumulate(agg, *d, x);
                }
                // The S-norm's own roundings.
                d[0] = (d[0] - STEP_ERROR).max(0.0);
                d[2] = (d[2] + STEP_ERROR).min(1.0);
            }
        }
        let z = |t: usize, d: f64| terms[t].shape.to_mf().tsukamoto(d).unwrap_or(f64::NAN);
        let sw: f64 = degrees.iter().map(|(_, d)| d[1]).sum();
        if sw.is_nan() || sw <= 0.0 {
            return 0.0;
        }
        let average = ops.defuzzifier == Defuzzifier::WeightedAverage;
        let r = if average {
            degrees.iter().map(|&(t, d)| d[1] * z(t, d[1])).sum::<f64>() / sw
        } else {
            0.0
        };
        let mut change = 0.0;
        for &(t, [lo, d, hi]) in &degrees {
            // A term at degree 0 weighs at most `d⁺` in f32, at its inverse there.
            let c = if d > 0.0 {
                let zd = z(t, d);
                let dz = [lo, hi]
                    .iter()
                    .filter(|&&e| e > 0.0)
                    .map(|&e| (z(t, e) - zd).abs())
                    .fold(0.0f64, f64::max);
                d * dz + (zd - r).abs() * (hi - lo)
            } else if hi > 0.0 {
                (z(t, hi) - r).abs() * hi
            } else {
                0.0
            };
            if !c.is_finite() {
                return f64::INFINITY;
            }
            change += c;
        }
        if average {
            change / sw
        } else {
            change
        }
    }

    /// Output `o`'s own `f32` bound at `x` (not counting the outputs its formulas read):
    /// `K u W / min(1, s)` ([`f32_factor`]), `s` the largest strength concluding the output,
    /// plus the sampled bisector's step ([`sample_step`]) and a Tsukamoto output's
    /// [`tsukamoto_amplification`], at most `W` (`W` for the maximum-based defuzzifiers).
    /// `sets` is an evaluator of `sys` (`Evaluator::general`).
    pub fn own_bound_at(sys: &System, sets: &mut fuzzy_dsl::interpret::Evaluator, o: usize, x: &[f64]) -> f64 {
        let w = sys.outputs[o].var.universe.width();
        let Some(k) = f32_factor(sys, o) else { return w };
        let s = sets
            .implied_sets(o, x)
            .unwrap()
            .iter()
            .fold(0.0f64, |m, set| m.max(set.strength));
        let amp = tsukamoto_amplification(sys, o, sets.firing_strengths(x).unwrap());
        (k * U32 * w / s.min(1.0) + sample_step(sys, o) + amp).min(w)
    }

    /// One sample spacing of a sampled bisector's grid (`W / (N - 1)`), else 0: how far an
    /// `f32` rounding can move a result that is one of the samples (see `tests/codegen_f32.rs`).
    pub fn sample_step(sys: &System, o: usize) -> f64 {
        match sys.output_ops(o).defuzzifier {
            Defuzzifier::Bisector(Some(sampling)) if sampling.n > 1 => {
                sys.outputs[o].var.universe.width() / f64::from(sampling.n - 1)
            }
            _ => 0.0,
        }
    }
}
