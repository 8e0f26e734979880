//! Pins the behaviour of every rule of every file in `rules/`.
//!
//! For each system and output the snapshot lists every rule: its text, the point where it
//! fires with strength 1 (its terms' peaks), which rules fire there and how strongly, and
//! the crisp output there; then the output on a 13 × 13 grid. Editing one cell of a table
//! changes exactly the lines that depend on it, so the snapshot diff is the review.

use fuzzy_dsl::model::{Antecedent, Shape, System};
use fuzzy_dsl::{interpret, show};
use integration_tests::{fmt6, relative};
use std::fmt::Write;

const GRID: usize = 13;

/// One snapshot per file, `rule_snapshots__rules_behaviour@FILE.snap`, named by the file
/// alone so that adding a rule file adds one snapshot and renames none (`insta::glob!`
/// names a lone match without the suffix). Every file is checked even when one fails.
#[test]
fn rules_behaviour() {
    let dir = integration_tests::workspace_root().join("rules");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("rules/ is readable")
        .map(|e| e.expect("rules/ entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "fz"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no rule files in {}", dir.display());
    let failed: Vec<String> = files
        .iter()
        .filter(|path| std::panic::catch_unwind(|| snapshot_file(path)).is_err())
        .map(|path| relative(path))
        .collect();
    assert!(
        failed.is_empty(),
        "behaviour snapshots changed or missing for: {}",
        failed.join(", ")
    );
}

fn snapshot_file(path: &std::path::Path) {
    let src = std::fs::read_to_string(path).expect("readable rule file");
    let (model, warnings) = fuzzy_dsl::load(&relative(path), &src).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.items.is_empty(), "rule files should check clean:\n{warnings}");
    let mut out = String::new();
    for sys in &model.systems {
        for o in 0..sys.outputs.len() {
            out.push_str(&output_report(sys, o));
        }
    }
    let name = path.file_name().expect("a file name").to_string_lossy().into_owned();
    insta::with_settings!({ snapshot_suffix => name, input_file => path }, {
        insta::assert_snapshot!("rules_behaviour", out);
    });
}

/// The point where a term is fully true (or as close as the shape gets): the middle of the
/// table of shapes' peak interval, its finite end when it runs to infinity; a Sugeno term's
/// constant (0 for a linear one).
fn peak(shape: &Shape) -> f64 {
    let ps = shape.params();
    match shape.info().peak.interval(&ps) {
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() => 0.5 * (lo + hi),
        Some((lo, _)) if lo.is_finite() => lo,
        Some((_, hi)) if hi.is_finite() => hi,
        _ => match *shape {
            Shape::Constant { c } => c,
            _ => 0.0,
        },
    }
}

/// The input point at which a rule's positive tests sit on their terms' peaks; inputs the
/// rule does not test (or tests only under `not`) sit at their universe's midpoint.
fn rule_point(sys: &System, a: &Antecedent) -> Vec<f64> {
    fn visit(sys: &System, a: &Antecedent, at: &mut [Option<f64>]) {
        match a {
            Antecedent::Is { input, term } => {
                at[*input].get_or_insert(peak(&sys.inputs[*input].terms[*term].shape));
            }
            Antecedent::Not(_)
            | Antecedent::Output { .. }
            | Antecedent::Hedge(..)
            | Antecedent::HedgeFunction(..)
            | Antecedent::Any { .. } => {}
            Antecedent::And(ps) | Antecedent::Or(ps) => ps.iter().for_each(|p| visit(sys, p, at)),
        }
    }
    let mut at = vec![None; sys.inputs.len()];
    visit(sys, a, &mut at);
    at.iter()
        .zip(&sys.inputs)
        .map(|(x, v)| x.unwrap_or(0.5 * (v.universe.lo + v.universe.hi)))
        .collect()
}

fn output_report(sys: &System, o: usize) -> String {
    let out = &sys.outputs[o].var;
    let rules: Vec<(usize, &fuzzy_dsl::model::Rule)> = sys
        .rules
        .iter()
        .enumerate()
        .filter(|(_, r)| r.consequents.iter().any(|c| c.output == o))
        .collect();
    let names: Vec<&str> = sys.inputs.iter().map(|v| v.name.as_str()).collect();
    let mut s = format!(
        "## system `{}`, output `{}` ({} rules; defuzzifier {})\n\n",
        sys.name,
        out.name,
        rules.len(),
        show::defuzzifier_text(sys.ops.defuzzifier)
    );
    let mut table: Vec<[String; 5]> = vec![[
        "rule".into(),
        "text".into(),
        format!("at ({})", names.join(", ")),
        "fires there".into(),
        out.name.clone(),
    ]];
    for (i, r) in &rules {
        let at = rule_point(sys, &r.antecedent);
        let strengths = interpret::firing_strengths(sys, &at).expect("arity");
        let firing: Vec<String> = strengths
            .iter()
            .enumerate()
            .filter(|(j, w)| **w > 0.0 && sys.rules[*j].consequents.iter().any(|c| c.output == o))
            .map(|(j, w)| {
                if *w == 1.0 {
                    format!("#{}", j + 1)
                } else {
                    format!("#{}={}", j + 1, fmt6(*w))
                }
            })
            .collect();
        let value = interpret::evaluate(sys, &at).expect("arity")[o];
        let at: Vec<String> = at.iter().map(|x| show::number(round6(*x))).collect();
        table.push([
            format!("#{}", i + 1),
            show::rule_text(sys, r),
            format!("({})", at.join(", ")),
            firing.join(" "),
            fmt6(value),
        ]);
    }
    let widths: Vec<usize> = (0..5)
        .map(|c| table.iter().map(|row| row[c].len()).max().unwrap_or(0))
        .collect();
    for row in &table {
        let line: Vec<String> = row.iter().zip(&widths).map(|(cell, w)| format!("{cell:w$}")).collect();
        let _ = writeln!(s, "{}", line.join("  ").trim_end());
    }
    s.push('\n');
    s.push_str(&grid_report(sys, o));
    s.push('\n');
    s
}

fn round6(x: f64) -> f64 {
    let r = (x * 1e6).round() / 1e6;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// The output on a 13 × 13 grid over the first two inputs (rows: the second input from
/// high to low, as the paper's tables; columns: the first input from low to high). Other
/// inputs sit at their midpoints. A one-input system gets one row.
fn grid_report(sys: &System, o: usize) -> String {
    let axis = |i: usize| -> Vec<f64> {
        let u = sys.inputs[i].universe;
        (0..GRID)
            .map(|k| u.lo + (u.hi - u.lo) * k as f64 / (GRID - 1) as f64)
            .collect()
    };
    let mid: Vec<f64> = sys
        .inputs
        .iter()
        .map(|v| 0.5 * (v.universe.lo + v.universe.hi))
        .collect();
    let cols = axis(0);
    let rows: Vec<Option<f64>> = if sys.inputs.len() > 1 {
        axis(1).into_iter().rev().map(Some).collect()
    } else {
        vec![None]
    };
    let row_name = sys.inputs.get(1).map_or("", |v| v.name.as_str());
    let mut s = format!(
        "`{}` on a {GRID} x {GRID} grid (rows: {row_name}, columns: {})\n",
        sys.outputs[o].var.name, sys.inputs[0].name
    );
    let _ = writeln!(
        s,
        "{:>10} {}",
        "",
        cols.iter()
            .map(|c| format!("{:>9}", fmt6(*c)))
            .collect::<Vec<_>>()
            .join(" ")
    );
    for r in rows {
        let cells: Vec<String> = cols
            .iter()
            .map(|&c| {
                let mut at = mid.clone();
                at[0] = c;
                if let Some(r) = r {
                    at[1] = r;
                }
                format!("{:>9}", fmt6(interpret::evaluate(sys, &at).expect("arity")[o]))
            })
            .collect();
        let label = r.map(fmt6).unwrap_or_default();
        let _ = writeln!(s, "{label:>10} {}", cells.join(" "));
    }
    s
}
