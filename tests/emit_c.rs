//! `fz emit c`: the generated C compiles with the system compiler, warnings as errors
//! (`-std=c99 -Wall -Wextra -pedantic -Werror`), and agrees with the interpreter on 100,000
//! seeded points per system of every codegen fixture, for every number type it supports:
//!
//! - `f64` to 1e-12, at points inside and outside the universes, the terms' parameters,
//!   the bounds, ±inf and NaN (as `codegen_agree`);
//! - `f32` (inputs rounded to `float`, compared with the interpreter at those inputs) within
//!   the bound `fuzzy!(.., float = f32)` meets (`integration_tests::f32_bound`, derived in
//!   `tests/codegen_f32.rs`: `K · 2⁻²⁴ · W`, divided by the largest strength where it is
//!   below 1, plus what a Tsukamoto output's hedges and inverses make of the strengths'
//!   errors, `W` for maximum-based defuzzifiers, plus the bounds of the outputs an output's
//!   formulas read);
//! - `q15` and `q31` within the bound the generator states for each output (see
//!   `fuzzy_dsl::emit_c::fixed`), over the whole integer range: for every input, or per
//!   point from the exact area (or `Σ w`) there, on the general strategy and on a grid with
//!   cells without a rule (`grid_product`: the output jumps to its default where nothing
//!   fires, so no bound holds for every input). A per-point bound holds where the exact
//!   area exceeds its computed error; the snapshot counts the points where it does not
//!   (the integer neighbourhood of the jump, which the sampler visits on purpose). A
//!   `lock_previous` output steps one state through the points in order: where nothing
//!   fires, the value kept is checked against the bound of the step that computed it.
//!
//! The worst error measured per system, number type and output is snapshotted
//! (`tests/snapshots/emit_c__worst_errors.snap`; the README quotes it). Systems the C emitter
//! refuses are listed there with the reason.

use fuzzy_dsl::emit_c::fixed::{self, Stated};
use fuzzy_dsl::emit_c::{emit_system, Number};
use fuzzy_dsl::interpret::Evaluator;
use fuzzy_dsl::model::System;
use integration_tests::f32_bound::{f32_factor, own_bound_at, sample_step, U32};
use integration_tests::points::{self, Rng};
use integration_tests::workspace_root;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The codegen fixtures (those of `codegen_agree`), and one for fixed point.
const FIXTURES: &[&str] = &[
    "rules/self_tuning.fz",
    "tests/fixtures/grid_variants.fz",
    "tests/fixtures/general.fz",
    "tests/fixtures/shapes.fz",
    "tests/fixtures/structure.fz",
    "tests/fixtures/norms.fz",
    "tests/fixtures/hedges.fz",
    "tests/fixtures/conclusion_hedges.fz",
    "tests/fixtures/activation.fz",
    "tests/fixtures/functions.fz",
    "tests/fixtures/grid3.fz",
    "tests/fixtures/grid4.fz",
    // Not a codegen_agree fixture: the fixed-point scheme's per-output operators.
    "tests/fixtures/grid_wsum.fz",
];

/// The C compiler (`CC`, else `cc`), if one runs here.
fn compiler() -> Option<String> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let ok = Command::new(&cc)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    ok.then_some(cc)
}

fn compile(cc: &str, dir: &Path, sources: &[&str], exe: &str) {
    let out = Command::new(cc)
        .current_dir(dir)
        .args(["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2"])
        .args(sources)
        .args(["-o", exe, "-lm"])
        .output()
        .expect("the C compiler runs");
    assert!(
        out.status.success(),
        "{}: {}",
        sources.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// One fixed-point input (`2^b` the scale): uniform over the integers, the peaks' integer
/// neighbourhoods, and the two ends.
fn sample_fixed(rng: &mut Rng, sys: &System, i: usize, b: u32) -> i64 {
    let top = 1i64 << b;
    let v = &sys.inputs[i];
    match rng.below(10) {
        0..=5 => (rng.bits() % (2 * top as u64)) as i64 - top,
        6..=8 => {
            let u = v.universe;
            let (mid, hw) = (0.5 * (u.lo + u.hi), 0.5 * (u.hi - u.lo));
            let p = v.terms[rng.below(v.terms.len())].shape.params()[1];
            let q = ((p - mid) / hw * top as f64).round() as i64 + rng.below(5) as i64 - 2;
            q.clamp(-top, top - 1)
        }
        _ => {
            if rng.below(2) == 0 {
                -top
            } else {
                top - 1
            }
        }
    }
}

/// The physical value of integer `q` of a variable with universe `(lo, hi)`.
fn phys(lo: f64, hi: f64, q: f64, b: u32) -> f64 {
    0.5 * (lo + hi) + 0.5 * (hi - lo) * q / 2f64.powi(b as i32)
}

/// A harness reading inputs as doubles from stdin and writing outputs as doubles.
fn harness(sys: &System, number: Number) -> String {
    let s = &sys.name;
    let sfx = number.suffix();
    let ty = number.c_type();
    let ni = sys.inputs.len();
    let args: Vec<String> = (0..ni).map(|i| format!("({ty})in[{i}]")).collect();
    let outs: Vec<String> = sys
        .outputs
        .iter()
        .map(|o| format!("(double)o.{}", o.var.name))
        .collect();
    // A system with state (`lock_previous`) steps one state through the points in order, as
    // the test's one `Evaluator` does.
    let (state, call) = if sys.outputs.iter().any(|o| o.ops.lock_previous) {
        (
            format!("    {s}_state{sfx} st;\n    {s}_init{sfx}(&st);\n"),
            format!("{s}_step{sfx}(&st, "),
        )
    } else {
        (String::new(), format!("{s}_infer{sfx}("))
    };
    format!(
        "#include <stdio.h>\n#include \"{s}{sfx}.h\"\nint main(void)\n{{\n    double in[{ni}];\n    {s}_output{sfx} o;\n{state}    while (fread(in, sizeof(double), {ni}, stdin) == {ni}) {{\n        double r[{no}];\n        {call}{args}, &o);\n        {{ const double t[{no}] = {{{outs}}}; int i; for (i = 0; i < {no}; i++) r[i] = t[i]; }}\n        fwrite(r, sizeof(double), {no}, stdout);\n    }}\n    return 0;\n}}\n",
        no = sys.outputs.len(),
        args = args.join(", "),
        outs = outs.join(", "),
    )
}

fn run(exe: &Path, input: &[f64], n_out: usize) -> Vec<f64> {
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("the harness runs");
    let bytes: Vec<u8> = input.iter().flat_map(|x| x.to_le_bytes()).collect();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || stdin.write_all(&bytes));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(out.status.success());
    let v: Vec<f64> = out
        .stdout
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(v.len() % n_out.max(1), 0);
    v
}

/// Compare one system in one number type; returns the worst error per output and the
/// stated bound per output.
fn agree(cc: &str, dir: &Path, sys: &System, number: Number) -> Result<(Vec<f64>, Vec<String>), String> {
    let files = emit_system(sys, number).map_err(|e| e.to_string())?;
    std::fs::write(dir.join(&files.header_name), &files.header).unwrap();
    std::fs::write(dir.join(&files.source_name), &files.source).unwrap();
    let main = format!("main_{}{}.c", sys.name, number.suffix());
    std::fs::write(dir.join(&main), harness(sys, number)).unwrap();
    let exe = format!("agree_{}{}", sys.name, number.suffix());
    compile(cc, dir, &[&main, &files.source_name], &exe);

    let ni = sys.inputs.len();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ sys.name.len() as u64);
    // 100,000 points, fewer for the systems on the interpreter's slow smooth paths
    // (`points::reduced`, in every build so the snapshot does not depend on it).
    let n_points = points::reduced(&sys.name);
    let mut c_in = Vec::with_capacity(n_points * ni);
    let mut phys_in = Vec::with_capacity(n_points * ni);
    for _ in 0..n_points {
        for i in 0..ni {
            let u = sys.inputs[i].universe;
            match number {
                Number::F64 => {
                    let x = points::input(&mut rng, sys, i);
                    c_in.push(x);
                    phys_in.push(x);
                }
                Number::F32 => {
                    let x = points::input(&mut rng, sys, i) as f32 as f64;
                    c_in.push(x);
                    phys_in.push(x);
                }
                Number::Q15 | Number::Q31 => {
                    let b = if number == Number::Q15 { 15 } else { 31 };
                    let q = sample_fixed(&mut rng, sys, i, b) as f64;
                    c_in.push(q);
                    phys_in.push(phys(u.lo, u.hi, q, b));
                }
            }
        }
    }
    let no = sys.outputs.len();
    let got = run(&dir.join(&exe), &c_in, no);
    assert_eq!(got.len(), n_points * no, "{}: one result per point", sys.name);
    // The earlier outputs each output's formulas read: for f32 their bounds are added to its
    // own (as `codegen_f32` does).
    let reads: Vec<Vec<usize>> = (0..no).map(|o| sys.formula_reads(o)).collect();
    // Fixed point: the stated bound, for every input or per point (from the exact area or
    // Σ w there, `fixed::mass_at`).
    let stated: Vec<Stated> = match number {
        Number::Q15 | Number::Q31 => fixed::stated_bounds(sys, number).map_err(|e| e.to_string())?,
        _ => vec![],
    };
    // Per output: points without a bound (per point), the largest error / bound.
    let mut unbound = vec![0usize; no];
    let mut ratio = vec![0.0f64; no];
    let bounds: Vec<Option<f64>> = match number {
        Number::F64 => vec![Some(1e-12); no],
        Number::F32 => {
            let mut b: Vec<f64> = Vec::with_capacity(no);
            for (o, read) in reads.iter().enumerate() {
                let w = sys.outputs[o].var.universe.width();
                let own = f32_factor(sys, o).map_or(w, |k| k * U32 * w + sample_step(sys, o));
                let read: f64 = read.iter().map(|&j| b[j]).sum();
                b.push(own + read);
            }
            b.into_iter().map(Some).collect()
        }
        Number::Q15 | Number::Q31 => stated.iter().map(|b| b.at(f64::INFINITY)).collect(),
    };
    let mut ev = Evaluator::new(sys);
    let mut sets = Evaluator::general(sys);
    let mut worst = vec![0.0f64; no];
    // A `lock_previous` output (per point): where nothing fires (exact mass 0) the value kept
    // is within the bound of the step that computed it (none before the first, or where
    // that step had none).
    let mut kept: Vec<Option<f64>> = vec![None; no];
    for k in 0..n_points {
        let x = &phys_in[k * ni..(k + 1) * ni];
        let want = ev.evaluate(x).unwrap().to_vec();
        let mut at: Option<Vec<f64>> = None;
        for o in 0..no {
            let u = sys.outputs[o].var.universe;
            let g = got[k * no + o];
            let g = match number {
                Number::Q15 => phys(u.lo, u.hi, g, 15),
                Number::Q31 => phys(u.lo, u.hi, g, 31),
                _ => g,
            };
            let d = (g - want[o]).abs();
            let d = if d.is_nan() && g.is_nan() == want[o].is_nan() {
                0.0
            } else {
                d
            };
            let per_point = matches!(stated.get(o), Some(Stated::PerPoint(_)));
            let b = if per_point {
                let mass = fixed::mass_at(sys, o, x);
                let b = if sys.outputs[o].ops.lock_previous && mass == 0.0 {
                    kept[o]
                } else {
                    stated[o].at(mass)
                };
                if sys.outputs[o].ops.lock_previous && mass != 0.0 {
                    kept[o] = b;
                }
                if b.is_none() {
                    unbound[o] += 1;
                }
                b
            } else {
                bounds[o]
            };
            if let Some(b) = b {
                if per_point {
                    ratio[o] = ratio[o].max(d / b);
                }
                // f32: where the plain bound is exceeded, the bound at this point (divided
                // by the largest strength concluding the output when it is below 1).
                let b = if number == Number::F32 && d > b {
                    at.get_or_insert_with(|| f32_bounds_at(sys, &mut sets, x, &reads))[o]
                } else {
                    b
                };
                assert!(
                    d <= b + 1e-12,
                    "{} ({}) output {} at {x:?} (C inputs {:?}): C {g:e}, interpreter {:e}, error {d:e} > bound {b:e}",
                    sys.name,
                    number.name(),
                    sys.outputs[o].var.name,
                    &c_in[k * ni..(k + 1) * ni],
                    want[o]
                );
            }
            worst[o] = worst[o].max(d);
        }
    }
    let notes = (0..no)
        .map(|o| match (number, stated.get(o)) {
            (Number::F64 | Number::F32, _) => String::new(),
            (_, Some(Stated::PerPoint(_))) => format!(
                " (per-point bound: error/bound <= {}, {} of {n_points} points without)",
                ratio_text(ratio[o]),
                unbound[o]
            ),
            (_, _) => match bounds[o] {
                Some(b) => format!(" (bound {b:.1e})"),
                None => " (no bound: empty cells)".into(),
            },
        })
        .collect();
    Ok((worst, notes))
}

/// A measured error/bound ratio: two decimals, one significant digit below 0.01 (so a loose
/// bound does not read as 0).
fn ratio_text(r: f64) -> String {
    if r < 0.01 && r > 0.0 {
        format!("{r:.0e}")
    } else {
        format!("{r:.2}")
    }
}

/// Every output's f32 bound at `x` (as `codegen_f32`): its own (`own_bound_at`: `K u W /
/// min(1, s)`, `s` the largest strength concluding the output, plus for a Tsukamoto output
/// what its hedges and inverses make of the strengths' errors, at most `W`), plus the
/// bounds of the outputs its formulas read.
fn f32_bounds_at(sys: &System, sets: &mut Evaluator, x: &[f64], reads: &[Vec<usize>]) -> Vec<f64> {
    let mut b: Vec<f64> = Vec::with_capacity(sys.outputs.len());
    for (o, read) in reads.iter().enumerate() {
        let own = own_bound_at(sys, sets, o, x);
        let read: f64 = read.iter().map(|&j| b[j]).sum();
        b.push(own + read);
    }
    b
}

fn out_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The snapshot's lines for one system: its worst errors per number type, then one line
/// per reason for the types the emitter refuses.
fn rows_of(cc: &str, dir: &Path, sys: &System) -> String {
    let mut table = String::new();
    let mut refused: Vec<(&str, String)> = Vec::new();
    for number in Number::ALL {
        match agree(cc, dir, sys, number) {
            Ok((worst, notes)) => {
                let line = sys
                    .outputs
                    .iter()
                    .zip(worst.iter().zip(&notes))
                    .map(|(o, (w, b))| format!("{} {w:.1e}{b}", o.var.name))
                    .collect::<Vec<_>>()
                    .join(", ");
                let _ = writeln!(table, "{:<20} {:<4} {line}", sys.name, number.name());
            }
            Err(why) => {
                // Without the number type, so the reasons of the types can be merged.
                let why = why.replace(&format!(" as {}:", number.name()), ":");
                refused.push((number.name(), why));
            }
        }
    }
    // One line per reason: the refusals of a system are usually the same for all types.
    let mut reasons: Vec<&String> = refused.iter().map(|(_, w)| w).collect();
    reasons.dedup();
    for why in reasons {
        let types: Vec<&str> = refused.iter().filter(|(_, w)| w == why).map(|(n, _)| *n).collect();
        let _ = writeln!(table, "{:<20} {} refused: {why}", sys.name, types.join("/"));
    }
    table
}

#[test]
fn c_agrees_with_the_interpreter_on_every_fixture() {
    let Some(cc) = compiler() else {
        eprintln!("SKIPPED: no C compiler (set CC or install cc); the C emitter is not tested here");
        return;
    };
    let dir = out_dir("emit_c_agree");
    let mut models = Vec::new();
    for file in FIXTURES {
        let path = workspace_root().join(file);
        let src = std::fs::read_to_string(&path).unwrap();
        let (model, _) = fuzzy_dsl::load(file, &src).unwrap_or_else(|d| panic!("{}", d.render()));
        models.push(model);
    }
    // Every system on its own (in its fixture's directory, as names recur across files), in
    // parallel: each compiles four programs and evaluates the interpreter on their points.
    let systems: Vec<(usize, &System)> = models
        .iter()
        .enumerate()
        .flat_map(|(f, m)| m.systems.iter().map(move |s| (f, s)))
        .collect();
    let rows: Vec<String> = systems
        .par_iter()
        .map(|&(f, sys)| {
            let dir = dir.join(f.to_string());
            std::fs::create_dir_all(&dir).unwrap();
            rows_of(&cc, &dir, sys)
        })
        .collect();
    let table: String = rows.concat();
    eprintln!("{table}");
    insta::assert_snapshot!("worst_errors", table);
}

/// The hand-written program of `tests/c/` against the documented API, on the paper's
/// controller in f64, f32 and q15 (the files `fz emit c` writes: `fuzzy-dsl/tests/cli_emit_c.rs`
/// checks the CLI writes exactly these).
#[test]
fn api_program_builds_and_passes() {
    let Some(cc) = compiler() else {
        eprintln!("SKIPPED: no C compiler (set CC or install cc)");
        return;
    };
    let dir = out_dir("emit_c_api");
    let root = workspace_root();
    let src = std::fs::read_to_string(root.join("rules/self_tuning.fz")).unwrap();
    let (model, _) = fuzzy_dsl::load("rules/self_tuning.fz", &src).unwrap();
    let sys = model.system("self_tuning").unwrap();
    for number in [Number::F64, Number::F32, Number::Q15] {
        let f = emit_system(sys, number).unwrap();
        std::fs::write(dir.join(&f.header_name), &f.header).unwrap();
        std::fs::write(dir.join(&f.source_name), &f.source).unwrap();
    }
    std::fs::copy(root.join("tests/c/self_tuning_api.c"), dir.join("self_tuning_api.c")).unwrap();
    compile(
        &cc,
        &dir,
        &[
            "self_tuning_api.c",
            "self_tuning.c",
            "self_tuning_f32.c",
            "self_tuning_q15.c",
        ],
        "self_tuning_api",
    );
    let run = Command::new(dir.join("self_tuning_api")).output().unwrap();
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{text}");
    assert!(text.contains("all checks passed"), "{text}");
}

/// The README quotes the snapshot's rows and the firmware's pinned figures.
#[test]
fn readme_figures_are_the_measured_ones() {
    let readme = std::fs::read_to_string(workspace_root().join("README.md")).unwrap();
    let snap = std::fs::read_to_string(workspace_root().join("tests/snapshots/emit_c__worst_errors.snap")).unwrap();
    let start = readme.find("Worst error against the interpreter").expect("the section");
    let rest = &readme[start..];
    let open = rest.find("```text\n").unwrap() + "```text\n".len();
    let close = rest[open..].find("```").unwrap();
    let rows: Vec<&str> = rest[open..open + close].lines().collect();
    assert!(rows.len() >= 4);
    for row in rows {
        assert!(snap.lines().any(|l| l == row), "README row not in the snapshot: {row}");
    }
    let figures = std::fs::read_to_string(workspace_root().join("examples/firmware/figures.txt")).unwrap();
    for line in figures.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
        let f: Vec<&str> = line.split_whitespace().collect();
        let row = readme
            .lines()
            .find(|l| l.starts_with(&format!("| {} ", f[0])))
            .unwrap_or_else(|| panic!("no README row for {}", f[0]));
        for (what, v) in [("instructions", f[3]), ("function", f[2]), (".text", f[1])] {
            assert!(
                row.contains(&format!(" {v} ")),
                "README row for {} lacks {what} {v}: {row}",
                f[0]
            );
        }
    }
}

/// Hedged conclusions on a Tsukamoto output (no codegen fixture has one): the hedges apply
/// to each rule's strength before the term's degree is folded, as `System::term_degrees`.
#[test]
fn hedged_tsukamoto_agrees() {
    let Some(cc) = compiler() else {
        eprintln!("SKIPPED: no C compiler (set CC or install cc)");
        return;
    };
    let dir = out_dir("emit_c_hedged_tsukamoto");
    let src = "system hedged_tsukamoto {
        input a in [0, 10] = triangles(low, mid, high)
        input b in [-1, 1] = triangles(neg, zero, pos)
        output y in [0, 1] default 0.5 with aggregation = max, defuzzifier = weighted_average {
            up   = ramp(0, 1)
            down = ramp(1, 0.2)
            bend = s_shape(0.2, 0.9)
        }
        and = product
        if a is low               then y is very up
        if a is mid and b is zero then y is somewhat down with 0.7
        if a is high or b is pos  then y is extremely bend
        if b is neg               then y is not up
        if b is neg and a is low  then y is seldom bend
        if a is mid               then y is down
    }";
    let (model, _) = fuzzy_dsl::load("hedged_tsukamoto.fz", src).unwrap_or_else(|d| panic!("{}", d.render()));
    let sys = &model.systems[0];
    assert!(sys.is_tsukamoto(0));
    for number in [Number::F64, Number::F32] {
        let (worst, _) = agree(&cc, &dir, sys, number).unwrap();
        eprintln!("hedged_tsukamoto {} y {:.1e}", number.name(), worst[0]);
    }
}

/// Formula norms and expression hedges wherever they apply, beyond the fixtures
/// (`expression_norms`, `table_expression`): a rule block's own `and` and `or`, an output's
/// implication and aggregation, a Sugeno output grouping its terms by a formula, a rule
/// reading an output's degree (folded by that output's formula), a Tsukamoto output's
/// degrees; formulas giving NaN (`0 / 0`, `sqrt` of a negative) and values above 1. The C
/// compiles with `-std=c99 -Wall -Wextra -pedantic -Werror` and agrees with the interpreter
/// (f64 to 1e-12, f32 within its bound, both asserted by `agree`); fixed point refuses the
/// system, naming the first formula. (At `b = 0.6`, `b is not pos` fires at 7e-23 in `f64`
/// and at 0 in `f32`: `t` is then its default in `f32`, 0.3 away, the capped bound `W` of
/// a strength that small; see `tests/codegen_f32.rs`.)
#[test]
fn expression_norms_everywhere_agree() {
    let Some(cc) = compiler() else {
        eprintln!("SKIPPED: no C compiler (set CC or install cc)");
        return;
    };
    let dir = out_dir("emit_c_expression_norms");
    let src = r#"system formulas_everywhere {
        input a in [0, 1] = triangles(lo, mid, hi)
        input b in [-1, 1] { neg = ramp(0.2, -1)  pos = gaussian(0.6, 0.4) }
        output y in [0, 1] default 0.5 with implication = function("a * b * (2 - b)"), aggregation = function("max(a, b) + 0.05 * a * b") {
            s = triangle(0, 0, 0.6)
            l = trapezoid(0.3, 0.7, 1, 1)
        }
        output g in [0, 10] default 0 with aggregation = function("a + b - a * b"), defuzzifier = weighted_average {
            small = constant(1)
            big   = linear(2, 3, 4)
        }
        output t in [0, 1] default 0.5 with aggregation = function("(a + b) / (1 + a * b)"), defuzzifier = weighted_average {
            up   = ramp(0, 1)
            bend = s_shape(0.2, 0.9)
        }
        hedge half = function("x / (x + (1 - x) * 2)")
        hedge over = function("1.2 * x")
        hedge odd  = function("sqrt(x - 0.1)")
        and = function("a * b / (a + b - a * b)")
        or  = function("min(1, a + b)")
        if a is half lo and b is neg then y is s, g is small, t is up
        if a is over mid or b is pos then y is l, g is big
        if a is odd hi               then t is bend, g is small
        if y is l and a is hi        then t is up with 0.7
        rules extra with and = function("min(a, b) ^ 1.5"), or = function("max(a, b)") {
            if a is hi or b is neg       then y is s
            if a is mid and b is not pos then t is bend
        }
    }"#;
    let (model, _) = fuzzy_dsl::load("formulas_everywhere.fz", src).unwrap_or_else(|d| panic!("{}", d.render()));
    let sys = &model.systems[0];
    assert!(sys.reads_outputs() && sys.has_blocks() && sys.is_tsukamoto(2));
    assert!(sys.sugeno_aggregation(1).is_some());
    for number in [Number::F64, Number::F32] {
        let (worst, _) = agree(&cc, &dir, sys, number).unwrap();
        let w: Vec<String> = worst.iter().map(|e| format!("{e:.1e}")).collect();
        eprintln!("formulas_everywhere {} {}", number.name(), w.join(", "));
    }
    for number in [Number::Q15, Number::Q31] {
        let e = emit_system(sys, number).unwrap_err().to_string();
        assert!(
            e.contains(
                "the expression norm `function(\"a * b / (a + b - a * b)\")` (fixed point cannot write a formula"
            ),
            "{e}"
        );
    }
}

/// The fixed-point general strategy's tabled inputs beyond the fixtures (`cosine`,
/// `psigmoid`; `spike`, `dsigmoid`, `concave`, split at their kinks; `bell`, `gauss2` with
/// crossed means: their `h²/8·max|μ''|`, see `fuzzy_dsl::emit_c::fixed_general`), and its
/// Einstein, bounded and Hamacher norms and `extremely`/`somewhat`/`seldom` hedges
/// together: q15 and q31 within the per-point bound at every one of the 100,000 points
/// where it holds (asserted by `agree`), and it holds at most of them.
#[test]
fn fixed_general_tables_norms_and_hedges_agree() {
    let Some(cc) = compiler() else {
        eprintln!("SKIPPED: no C compiler (set CC or install cc)");
        return;
    };
    let dir = out_dir("emit_c_fixed_general_more");
    let einstein = "system fixed_general_more {
        input a in [0, 4] { c = cosine(2, 3)  p = psigmoid(4, 1, -4, 3)  lo = ramp(1, 0) }
        input b in [-1, 1] = triangles(neg, zero, pos)
        output y in [0, 1] default 0.5 = triangles(s, m, l)
        and = einstein_product
        or  = bounded_sum
        if a is c and b is somewhat neg           then y is s
        if a is extremely p or b is seldom zero   then y is seldom m
        if a is lo or b is pos                    then y is extremely l
    }";
    // The kinks inside the universes, the spike's at an integer of neither q15 nor q31.
    let hamacher = "system fixed_general_hamacher {
        input a in [0, 4] { sp = spike(1.3, 2)  ds = dsigmoid(3, 1, 6, 2.5)  b = bell(0.8, 2, 2.5)  cv = concave(3, 3.6) }
        input b in [-1, 1] { g = gauss2(0.2, 0.3, -0.1, 0.4)  cx = concave(0.2, -0.4)  n = ramp(0, -1) }
        output y in [0, 1] default 0.5 = triangles(s, m, l)
        and = hamacher_product
        or  = hamacher_sum
        if a is sp and b is g                     then y is s
        if a is ds or b is cx                     then y is m
        if a is b and b is not n or a is cv       then y is l with 0.8
        if a is very sp and b is n                then y is m
    }";
    for src in [einstein, hamacher] {
        let (model, _) = fuzzy_dsl::load("fixed_general_more.fz", src).unwrap_or_else(|d| panic!("{}", d.render()));
        let sys = &model.systems[0];
        for number in [Number::Q15, Number::Q31] {
            let (worst, notes) = agree(&cc, &dir, sys, number).unwrap();
            eprintln!("{} {} y {:.1e}{}", sys.name, number.name(), worst[0], notes[0]);
            // Points without a bound: where almost nothing fires (the exact area at most its
            // error, which the square roots' `√e` widen); the bound must cover most points.
            let without: usize = notes[0]
                .split(", ")
                .nth(1)
                .and_then(|t| t.split(' ').next())
                .and_then(|n| n.parse().ok())
                .expect("a per-point note");
            assert!(without < 5_000, "{}", notes[0]);
        }
    }
}
