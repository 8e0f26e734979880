//! `fz diff OLD NEW`: what changed between two versions of a rule file, in words, and how
//! much the behaviour changed.
//!
//! - **Structure**: systems, variables (universe, defaults), terms (shapes and parameters),
//!   operators and rules, matched by name and by condition, so reordering, comments and
//!   spacing are no change; a rule from a table cell is named by its table, row and column.
//! - **Behaviour**, per output of a system present in both with the same inputs: the largest
//!   `|new - old|` over the input box, by a stated search: a product grid of every breakpoint
//!   of both versions' input terms plus equally spaced points between them ([`BUDGET`] points
//!   in all), then a local refinement (compass search) around the largest difference found;
//!   where it occurs; and the bounding box of the grid points where the outputs differ.

use crate::model::{Antecedent, RuleOrigin, System};
use crate::{interpret, show, Model};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Grid points per output for the behaviour search.
pub const BUDGET: usize = 40_000;
/// Differences at or below this are no change.
pub const TOL: f64 = 1e-12;

/// The behaviour change of one output.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputDelta {
    /// System name.
    pub system: String,
    /// Output name.
    pub output: String,
    /// The largest `|new - old|` found.
    pub max: f64,
    /// Where (one value per input).
    pub at: Vec<f64>,
    /// Old and new values there.
    pub values: (f64, f64),
    /// Bounding box `(lo, hi)` per input of the grid points where the outputs differ.
    pub region: Option<Vec<(f64, f64)>>,
    /// Grid points searched.
    pub points: usize,
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Structural changes, in words.
    pub changes: Vec<String>,
    /// Per compared output.
    pub deltas: Vec<OutputDelta>,
    /// Whether some behaviour could not be compared (inputs or outputs differ).
    pub incomparable: bool,
}

impl Report {
    /// Whether the behaviour differs (or could not be compared).
    pub fn behaviour_differs(&self) -> bool {
        self.incomparable || self.deltas.iter().any(|d| d.max > TOL)
    }

    /// The report as text.
    pub fn text(&self, old_name: &str, new_name: &str, inputs_of: impl Fn(&str) -> Vec<String>) -> String {
        let mut s = format!("fz diff {old_name} {new_name}\n");
        if self.changes.is_empty() {
            s.push_str("\nno structural change (comments, spacing and rule order aside)\n");
        } else {
            s.push_str("\nchanges:\n");
            for c in &self.changes {
                let _ = writeln!(s, "  {c}");
            }
        }
        s.push_str("\nbehaviour:\n");
        for d in &self.deltas {
            let names = inputs_of(&d.system);
            let at = |xs: &[f64]| {
                names
                    .iter()
                    .zip(xs)
                    .map(|(n, x)| format!("{n} = {}", show::number(*x)))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            if d.max <= TOL {
                let _ = writeln!(
                    s,
                    "  {}.{}: no behaviour change (max |Δ| = {:e} by a dense search of {} points, refined)",
                    d.system, d.output, d.max, d.points
                );
                continue;
            }
            let _ = writeln!(
                s,
                "  {}.{}: max |Δ| = {} at {} (old {}, new {}); dense search of {} points, refined locally",
                d.system,
                d.output,
                show::number(d.max),
                at(&d.at),
                show::number(d.values.0),
                show::number(d.values.1),
                d.points
            );
            if let Some(r) = &d.region {
                let text: Vec<String> = names
                    .iter()
                    .zip(r)
                    .map(|(n, (lo, hi))| format!("{n} in [{}, {}]", show::number(*lo), show::number(*hi)))
                    .collect();
                let _ = writeln!(s, "    outputs differ within {}", text.join(", "));
            }
        }
        if self.incomparable {
            s.push_str("  some systems or outputs cannot be compared point by point (see the changes above)\n");
        }
        if !self.behaviour_differs() {
            s.push_str("\nno behaviour change\n");
        }
        s
    }
}

/// Compare two models.
pub fn diff(old: &Model, new: &Model) -> Report {
    let mut r = Report::default();
    for o in &old.systems {
        if new.system(&o.name).is_none() {
            r.changes.push(format!("system `{}` removed", o.name));
            r.incomparable = true;
        }
    }
    for n in &new.systems {
        let Some(o) = old.system(&n.name) else {
            r.changes.push(format!("system `{}` added", n.name));
            r.incomparable = true;
            continue;
        };
        structure(o, n, &mut r);
        behaviour(o, n, &mut r);
    }
    trees(old, new, &mut r);
    r
}

/// Trees added, removed, or with connections added or removed (by the names they connect).
/// A changed tree evaluates its members differently: its behaviour is not compared.
fn trees(old: &Model, new: &Model, r: &mut Report) {
    let connections = |m: &Model, t: &crate::model::Tree| -> Vec<String> {
        show::tree_text(m, t)
            .lines()
            .filter_map(|l| l.trim().strip_prefix("connect ").map(str::to_string))
            .collect()
    };
    for o in &old.trees {
        if new.tree(&o.name).is_none() {
            r.changes.push(format!("tree `{}` removed", o.name));
            r.incomparable = true;
        }
    }
    for n in &new.trees {
        let Some(o) = old.tree(&n.name) else {
            r.changes.push(format!("tree `{}` added", n.name));
            r.incomparable = true;
            continue;
        };
        let (was, is) = (connections(old, o), connections(new, n));
        for c in was.iter().filter(|c| !is.contains(c)) {
            r.changes.push(format!("tree `{}`: connection `{c}` removed", n.name));
            r.incomparable = true;
        }
        for c in is.iter().filter(|c| !was.contains(c)) {
            r.changes.push(format!("tree `{}`: connection `{c}` added", n.name));
            r.incomparable = true;
        }
    }
}

fn structure(o: &System, n: &System, r: &mut Report) {
    let sys = &o.name;
    let vars = |s: &System| -> BTreeMap<String, String> {
        s.inputs
            .iter()
            .map(|v| (format!("input `{}`", v.name), v))
            .chain(s.outputs.iter().map(|v| (format!("output `{}`", v.var.name), &v.var)))
            .map(|(k, v)| {
                (
                    k,
                    format!("in [{}, {}]", show::number(v.universe.lo), show::number(v.universe.hi)),
                )
            })
            .collect()
    };
    diff_maps(&format!("system `{sys}`: "), &vars(o), &vars(n), &mut r.changes);
    let terms = |s: &System| -> BTreeMap<String, String> {
        s.inputs
            .iter()
            .map(|v| ("input", v))
            .chain(s.outputs.iter().map(|v| ("output", &v.var)))
            .flat_map(|(role, v)| {
                v.terms.iter().map(move |t| {
                    (
                        format!("term `{}` of {role} `{}`", t.name, v.name),
                        format!("{}({})", t.shape.keyword(), t.shape.args_text(show::number)),
                    )
                })
            })
            .collect()
    };
    diff_maps(&format!("system `{sys}`: "), &terms(o), &terms(n), &mut r.changes);
    let defaults = |s: &System| -> BTreeMap<String, String> {
        s.outputs
            .iter()
            .map(|v| (format!("default of `{}`", v.var.name), show::number(v.default)))
            .collect()
    };
    diff_maps(&format!("system `{sys}`: "), &defaults(o), &defaults(n), &mut r.changes);
    let ops = |s: &System| -> BTreeMap<String, String> {
        show::operator_settings(&s.ops, &s.norms)
            .into_iter()
            .chain([("activation", crate::norms::activation_text(s.ops.activation).0)])
            .map(|(k, v)| (format!("`{k}`"), v))
            .collect()
    };
    diff_maps(&format!("system `{sys}`: "), &ops(o), &ops(n), &mut r.changes);
    let (ro, rn) = (rules(o), rules(n));
    for (key, (text_n, place_n)) in &rn {
        match ro.get(key) {
            None => r.changes.push(format!("system `{sys}`: rule added{place_n}: {text_n}")),
            Some((text_o, _)) if text_o != text_n => r.changes.push(format!(
                "system `{sys}`: {}: `{}` → `{}`",
                place_n.trim_start_matches(", ").trim_start_matches(' '),
                conclusion(text_o),
                conclusion(text_n)
            )),
            _ => {}
        }
    }
    for (key, (text_o, place_o)) in &ro {
        if !rn.contains_key(key) {
            r.changes
                .push(format!("system `{sys}`: rule removed{place_o}: {text_o}"));
        }
    }
}

fn conclusion(rule_text: &str) -> &str {
    rule_text.split(" then ").nth(1).unwrap_or(rule_text)
}

/// Rules keyed by (condition, weight, concluded outputs): value = (text, where).
fn rules(s: &System) -> BTreeMap<String, (String, String)> {
    let mut out = BTreeMap::new();
    for r in &s.rules {
        let outs: Vec<String> = r
            .consequents
            .iter()
            .map(|c| s.outputs[c.output].var.name.clone())
            .collect();
        let key = format!(
            "{} with {} → {}",
            canonical_text(&r.antecedent, s),
            r.weight,
            outs.join(",")
        );
        let place = match r.origin {
            RuleOrigin::Table { table, row, col } => {
                let t = &s.tables[table];
                let rv = &s.inputs[t.row_input];
                let cv = &s.inputs[t.col_input];
                format!(
                    " table `{}`, row {} ({}), column {} ({}) — {}",
                    s.outputs[t.output].var.name,
                    rv.terms[t.row_terms[row]].name,
                    rv.name,
                    cv.terms[t.col_terms[col]].name,
                    cv.name,
                    show::condition_text(&r.antecedent, &s.inputs, &show::output_vars(s))
                )
            }
            RuleOrigin::Single => format!(
                " rule `if {}`",
                show::condition_text(&r.antecedent, &s.inputs, &show::output_vars(s))
            ),
        };
        out.insert(key, (show::rule_text(s, r), place));
    }
    out
}

/// A condition's text with `and`/`or` operands sorted, so operand order is no change.
fn canonical_text(a: &Antecedent, s: &System) -> String {
    match a {
        Antecedent::Is { input, term } => {
            let v = &s.inputs[*input];
            format!("{} is {}", v.name, v.terms[*term].name)
        }
        Antecedent::Output { output, term } => {
            let v = &s.outputs[*output].var;
            format!("{} is {}", v.name, v.terms[*term].name)
        }
        Antecedent::Not(x) => format!("not ({})", canonical_text(x, s)),
        Antecedent::Hedge(h, x) => format!("{} ({})", crate::norms::hedge_name(*h), canonical_text(x, s)),
        Antecedent::HedgeFunction(h, x) => format!(
            "{} ({})",
            s.hedges.get(*h).map_or("?", |f| f.name.as_str()),
            canonical_text(x, s)
        ),
        Antecedent::Any { input } => format!("{} is any", s.inputs[*input].name),
        Antecedent::And(ps) | Antecedent::Or(ps) => {
            let mut parts: Vec<String> = ps.iter().map(|p| canonical_text(p, s)).collect();
            parts.sort();
            let op = if matches!(a, Antecedent::And(_)) {
                " and "
            } else {
                " or "
            };
            format!("({})", parts.join(op))
        }
    }
}

fn diff_maps(prefix: &str, o: &BTreeMap<String, String>, n: &BTreeMap<String, String>, out: &mut Vec<String>) {
    for (k, v) in n {
        match o.get(k) {
            None => out.push(format!("{prefix}{k} added: {v}")),
            Some(old) if old != v => out.push(format!("{prefix}{k}: {old} → {v}")),
            _ => {}
        }
    }
    for (k, v) in o {
        if !n.contains_key(k) {
            out.push(format!("{prefix}{k} removed (was {v})"));
        }
    }
}

fn behaviour(o: &System, n: &System, r: &mut Report) {
    let same_inputs = o.inputs.len() == n.inputs.len()
        && o.inputs
            .iter()
            .zip(&n.inputs)
            .all(|(a, b)| a.name == b.name && a.universe == b.universe);
    if !same_inputs {
        r.incomparable = true;
        return;
    }
    let axes = grid_axes(o, n, BUDGET);
    let points: usize = axes.iter().map(Vec::len).product();
    let mut eo = interpret::Evaluator::new(o);
    let mut en = interpret::Evaluator::new(n);
    for (k, out) in n.outputs.iter().enumerate() {
        let Some(ko) = o.output_index(&out.var.name) else {
            r.incomparable = true;
            continue;
        };
        let mut delta = |x: &[f64]| -> (f64, f64, f64) {
            let a = eo.evaluate_output(ko, x).unwrap_or(f64::NAN);
            let b = en.evaluate_output(k, x).unwrap_or(f64::NAN);
            ((b - a).abs(), a, b)
        };
        let mut best = (-1.0, vec![0.0; axes.len()], (0.0, 0.0));
        let mut region: Option<Vec<(f64, f64)>> = None;
        let mut x = vec![0.0; axes.len()];
        for idx in 0..points {
            let mut rest = idx;
            for (xi, a) in x.iter_mut().zip(&axes) {
                *xi = a[rest % a.len()];
                rest /= a.len();
            }
            let (d, a, b) = delta(&x);
            if d > best.0 {
                best = (d, x.clone(), (a, b));
            }
            if d > TOL {
                let reg = region.get_or_insert_with(|| x.iter().map(|&v| (v, v)).collect());
                for (rg, &v) in reg.iter_mut().zip(&x) {
                    rg.0 = rg.0.min(v);
                    rg.1 = rg.1.max(v);
                }
            }
        }
        // Compass search around the best point, within the box.
        if best.0 > TOL {
            let mut step: Vec<f64> = axes.iter().map(|a| (a[a.len() - 1] - a[0]) / a.len() as f64).collect();
            for _ in 0..60 {
                let mut improved = false;
                for i in 0..x.len() {
                    for dir in [-1.0, 1.0] {
                        let mut y = best.1.clone();
                        let (lo, hi) = (axes[i][0], axes[i][axes[i].len() - 1]);
                        y[i] = (y[i] + dir * step[i]).clamp(lo, hi);
                        let (d, a, b) = delta(&y);
                        if d > best.0 {
                            best = (d, y, (a, b));
                            improved = true;
                        }
                    }
                }
                if !improved {
                    step.iter_mut().for_each(|s| *s *= 0.5);
                }
            }
        }
        r.deltas.push(OutputDelta {
            system: n.name.clone(),
            output: out.var.name.clone(),
            max: best.0.max(0.0),
            at: best.1,
            values: best.2,
            region,
            points,
        });
    }
    for out in &o.outputs {
        if n.output_index(&out.var.name).is_none() {
            r.incomparable = true;
        }
    }
}

/// Per input: the breakpoints of both versions' terms and equally spaced points between
/// them, as many as `budget` allows over the product.
fn grid_axes(o: &System, n: &System, budget: usize) -> Vec<Vec<f64>> {
    let bps: Vec<Vec<f64>> = o
        .inputs
        .iter()
        .zip(&n.inputs)
        .map(|(a, b)| {
            let (lo, hi) = (a.universe.lo, a.universe.hi);
            let mut v: Vec<f64> = a
                .terms
                .iter()
                .chain(&b.terms)
                .flat_map(|t| t.shape.params())
                .filter(|x| x.is_finite() && lo < *x && *x < hi)
                .collect();
            v.push(lo);
            v.push(hi);
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        })
        .collect();
    let size = |k: usize| {
        bps.iter()
            .map(|b| (b.len() - 1).checked_mul(k).and_then(|n| n.checked_add(1)))
            .try_fold(1usize, |acc, n| acc.checked_mul(n?))
    };
    let (mut lo, mut hi) = (1usize, budget.max(1));
    while lo < hi {
        let mid = lo + (hi - lo).div_ceil(2);
        if size(mid).is_some_and(|n| n <= budget) {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    bps.iter()
        .map(|b| {
            let mut out = vec![b[0]];
            for w in b.windows(2) {
                for j in 1..lo {
                    out.push(w[0] + (w[1] - w[0]) * j as f64 / lo as f64);
                }
                out.push(w[1]);
            }
            out
        })
        .collect()
}
