//! Model → `.fz` text.
//!
//! [`model_text`] prints a model back in the language, rule tables as aligned grids; the
//! result parses and checks to the same model (a property the tests check). The smaller
//! functions print single rules and conditions for messages, snapshots and generated docs.

mod grid;

use crate::model::triangle_partition;
use crate::model::*;
use std::fmt::Write;

/// A number as the language writes it: the shortest text that reads back to the same `f64`.
pub fn number(x: f64) -> String {
    format!("{x}")
}

/// `(input, term, hedges)` of a test under hedges other than only `not`s: `e is very NB`
/// gives `(e, Some(NB), [very])`, `e is not any` gives `(e, None, [not])`; the hedges as
/// written, outermost first. `None` for anything else, and for a test under `not`s only
/// (which prints as before: `e is not NB`, `not e is not NB`).
pub fn hedged_test(a: &Antecedent) -> Option<(usize, Option<usize>, Vec<Hedge>)> {
    let mut hedges = Vec::new();
    let mut at = a;
    loop {
        match at {
            Antecedent::Not(x) => {
                hedges.push(Hedge::Not);
                at = x;
            }
            Antecedent::Hedge(h, x) => {
                hedges.push(*h);
                at = x;
            }
            Antecedent::Is { input, term } if hedges.iter().any(|h| *h != Hedge::Not) => {
                return Some((*input, Some(*term), hedges))
            }
            Antecedent::Any { input } => return Some((*input, None, hedges)),
            _ => return None,
        }
    }
}

/// `VAR is HEDGES TERM` (`any` for no term).
pub fn hedged_text(var: &Variable, term: Option<usize>, hedges: &[Hedge]) -> String {
    let words: String = hedges
        .iter()
        .map(|h| format!("{} ", crate::norms::hedge_name(*h)))
        .collect();
    let term = term.map_or("any", |t| var.terms[t].name.as_str());
    format!("{} is {words}{term}", var.name)
}

/// A conclusion as text: `u is very PB`.
pub fn consequent_text(sys: &System, c: &Consequent) -> String {
    let o = &sys.outputs[c.output].var;
    let words: String = c
        .hedges
        .as_slice()
        .iter()
        .map(|h| format!("{} ", hedge_op_name(sys, *h)))
        .collect();
    format!("{} is {words}{}", o.name, o.terms[c.term].name)
}

/// The name of a conclusion's hedge: `very`, or an expression hedge's (`barely`; `?` for
/// an index the system does not have).
pub fn hedge_op_name(sys: &System, h: HedgeOp) -> &str {
    match h {
        HedgeOp::Named(h) => crate::norms::hedge_name(h),
        HedgeOp::Function(i) => sys.hedges.get(i).map_or("?", |f| f.name.as_str()),
    }
}

/// `(output, term, hedges)` of a read of an output under hedges other than only `not`s
/// (`y is very HIGH`), as [`hedged_test`] for inputs.
fn hedged_output(a: &Antecedent) -> Option<(usize, usize, Vec<Hedge>)> {
    let mut hedges = Vec::new();
    let mut at = a;
    loop {
        match at {
            Antecedent::Not(x) => {
                hedges.push(Hedge::Not);
                at = x;
            }
            Antecedent::Hedge(h, x) => {
                hedges.push(*h);
                at = x;
            }
            Antecedent::Output { output, term } if hedges.iter().any(|h| *h != Hedge::Not) => {
                return Some((*output, *term, hedges))
            }
            _ => return None,
        }
    }
}

/// A condition as text, e.g. `de is PB and e is NB` (a condition on inputs only; see
/// [`condition_text`] for one that reads outputs).
pub fn antecedent_text(a: &Antecedent, inputs: &[Variable]) -> String {
    condition_text(a, inputs, &[])
}

/// A condition as text, naming inputs from `inputs` and outputs it reads
/// ([`Antecedent::Output`]) from `outputs` (`?` for an index past them).
pub fn condition_text(a: &Antecedent, inputs: &[Variable], outputs: &[Variable]) -> String {
    condition_text_with(a, inputs, outputs, &[])
}

/// [`condition_text`] naming expression hedges from `hedges` (a system's
/// [`System::hedges`]; `?` for an index past them).
pub fn condition_text_with(
    a: &Antecedent,
    inputs: &[Variable],
    outputs: &[Variable],
    hedges: &[NormFormula],
) -> String {
    fn is(v: Option<&Variable>, term: usize, not: &str) -> String {
        match v {
            Some(v) => format!(
                "{} is {not}{}",
                v.name,
                v.terms.get(term).map_or("?", |t| t.name.as_str())
            ),
            None => format!("? is {not}?"),
        }
    }
    fn go(a: &Antecedent, vars: (&[Variable], &[Variable], &[NormFormula]), top: bool) -> String {
        if let Some((input, term, hedges)) = hedged_test(a) {
            return match vars.0.get(input) {
                Some(v) => hedged_text(v, term, &hedges),
                None => "? is ?".to_string(),
            };
        }
        if let Some((output, term, hedges)) = hedged_output(a) {
            return match vars.1.get(output) {
                Some(v) => hedged_text(v, Some(term), &hedges),
                None => "? is ?".to_string(),
            };
        }
        match a {
            Antecedent::Is { input, term } => is(vars.0.get(*input), *term, ""),
            Antecedent::Output { output, term } => is(vars.1.get(*output), *term, ""),
            Antecedent::Not(inner) => match &**inner {
                Antecedent::Is { input, term } => is(vars.0.get(*input), *term, "not "),
                Antecedent::Output { output, term } => is(vars.1.get(*output), *term, "not "),
                // `not not A` needs no parentheses: the print nests no deeper than the
                // source did (a `(` is a level of the nesting limit, as a `not` is).
                inner @ Antecedent::Not(_) => format!("not {}", go(inner, vars, true)),
                other => format!("not ({})", go(other, vars, true)),
            },
            // Reached only for a hedge over a compound condition, which the language cannot
            // write; printed as a call for display.
            Antecedent::Hedge(h, inner) => format!("{} ({})", crate::norms::hedge_name(*h), go(inner, vars, true)),
            // An expression hedge by its index (the condition's text has no system to name it).
            Antecedent::HedgeFunction(..) => {
                // A chain of hedges over one test, as written: `e is barely very lo`.
                let mut words = Vec::new();
                let mut at = a;
                loop {
                    match at {
                        Antecedent::HedgeFunction(h, x) => {
                            words.push(vars.2.get(*h).map_or("?", |f| f.name.as_str()));
                            at = x;
                        }
                        Antecedent::Hedge(h, x) => {
                            words.push(crate::norms::hedge_name(*h));
                            at = x;
                        }
                        Antecedent::Not(x) => {
                            words.push("not");
                            at = x;
                        }
                        _ => break,
                    }
                }
                let hedges: String = words.iter().map(|w| format!("{w} ")).collect();
                match at {
                    Antecedent::Is { input, term } => is(vars.0.get(*input), *term, &hedges),
                    Antecedent::Output { output, term } => is(vars.1.get(*output), *term, &hedges),
                    Antecedent::Any { input } => {
                        format!("{} is {hedges}any", vars.0.get(*input).map_or("?", |v| v.name.as_str()))
                    }
                    other => format!("{hedges}({})", go(other, vars, true)),
                }
            }
            Antecedent::Any { input } => format!("{} is any", vars.0.get(*input).map_or("?", |v| v.name.as_str())),
            Antecedent::And(ps) => ps.iter().map(|p| go(p, vars, false)).collect::<Vec<_>>().join(" and "),
            Antecedent::Or(ps) => {
                let s = ps.iter().map(|p| go(p, vars, false)).collect::<Vec<_>>().join(" or ");
                if top {
                    s
                } else {
                    format!("({s})")
                }
            }
        }
    }
    go(a, (inputs, outputs, hedges), true)
}

/// A rule as one line of text: `if de is PB and e is NB then u is Z`.
pub fn rule_text(sys: &System, r: &Rule) -> String {
    let cons: Vec<String> = r.consequents.iter().map(|c| consequent_text(sys, c)).collect();
    let mut s = format!(
        "if {} then {}",
        condition_text_with(&r.antecedent, &sys.inputs, &output_vars(sys), &sys.hedges),
        cons.join(", ")
    );
    if r.weight != 1.0 {
        let _ = write!(s, " with {}", number(r.weight));
    }
    s
}

/// The outputs' variables (for naming the outputs a condition reads).
pub fn output_vars(sys: &System) -> Vec<Variable> {
    sys.outputs.iter().map(|o| o.var.clone()).collect()
}

/// The whole model as `.fz` text.
pub fn model_text(m: &Model) -> String {
    let systems = m.systems.iter().map(system_text);
    let trees = m.trees.iter().map(|t| tree_text(m, t));
    systems.chain(trees).collect::<Vec<_>>().join("\n")
}

/// One tree as `.fz` text: its connections as written.
pub fn tree_text(m: &Model, t: &Tree) -> String {
    let port = |s: usize, name: Option<&str>| {
        let sys = m.systems.get(s).map_or("", |s| s.name.as_str());
        format!("{sys}.{}", name.unwrap_or(""))
    };
    let mut out = format!("tree {} {{\n", t.name);
    for c in &t.connections {
        let sys = |s: usize| m.systems.get(s);
        let from = port(
            c.from.0,
            sys(c.from.0)
                .and_then(|s| s.outputs.get(c.from.1))
                .map(|o| o.var.name.as_str()),
        );
        let to = port(
            c.to.0,
            sys(c.to.0).and_then(|s| s.inputs.get(c.to.1)).map(|v| v.name.as_str()),
        );
        let _ = writeln!(out, "    connect {from} -> {to}");
    }
    out.push_str("}\n");
    out
}

/// One system as `.fz` text.
pub fn system_text(s: &System) -> String {
    let mut out = format!("system {} {{\n", s.name);
    for v in &s.inputs {
        out.push_str(&variable_text("input", v, None));
    }
    for (i, o) in s.outputs.iter().enumerate() {
        let own = output_ops_text(s, i);
        out.push_str(&variable_text("output", &o.var, Some((o.default, own))));
    }
    out.push('\n');
    for h in &s.hedges {
        let _ = writeln!(out, "    hedge {} = function(\"{}\")", h.name, h.text);
    }
    out.push_str(&operators_text(&s.ops, &s.norms));
    if s.has_blocks() {
        out.push_str(&blocks_text(s));
        out.push_str("}\n");
        return out;
    }
    for (i, t) in s.tables.iter().enumerate() {
        out.push('\n');
        out.push_str(&table_text(s, i, t));
    }
    let singles: Vec<&Rule> = s.rules.iter().filter(|r| r.origin == RuleOrigin::Single).collect();
    let (grids, singles) = grid::tables(s, singles);
    for (i, t) in grids.iter().enumerate() {
        out.push('\n');
        out.push_str(&table_text(s, s.tables.len() + i, t));
    }
    if !singles.is_empty() {
        out.push('\n');
    }
    for r in singles {
        let _ = writeln!(out, "    {}", rule_text(s, r));
    }
    out.push_str("}\n");
    out
}

/// The rule blocks of `s` (which has some): the unnamed block's tables and rules at the
/// system's level, then `rules NAME [disabled] [with ...] { ... }` for each named block, its
/// tables as tables and its other rules one per line.
fn blocks_text(s: &System) -> String {
    let mut out = String::new();
    let indent = |text: &str| -> String {
        text.lines()
            .map(|l| {
                if l.is_empty() {
                    "\n".to_string()
                } else {
                    format!("    {l}\n")
                }
            })
            .collect()
    };
    for b in &s.blocks {
        let rules: Vec<&Rule> = if b.enabled {
            s.rules.get(b.rules.clone()).unwrap_or(&[]).iter().collect()
        } else {
            b.disabled_rules.iter().collect()
        };
        let mut body = String::new();
        let mut printed = Vec::new();
        for r in &rules {
            if let RuleOrigin::Table { table, .. } = r.origin {
                if let (false, Some(t)) = (printed.contains(&table), s.tables.get(table)) {
                    printed.push(table);
                    body.push('\n');
                    body.push_str(&table_text(s, table, t));
                }
            }
        }
        let singles: Vec<&&Rule> = rules.iter().filter(|r| r.origin == RuleOrigin::Single).collect();
        if !singles.is_empty() {
            body.push('\n');
        }
        for r in singles {
            let _ = writeln!(body, "    {}", rule_text(s, r));
        }
        if b.name.is_empty() {
            out.push_str(&body);
            continue;
        }
        let mut settings = Vec::new();
        if b.and != s.ops.and {
            settings.push(format!("and = {}", tnorm_text(b.and, &s.norms)));
        }
        if b.or != s.ops.or {
            settings.push(format!("or = {}", snorm_text(b.or, &s.norms)));
        }
        if let Some(i) = b.implication {
            settings.push(format!("implication = {}", tnorm_text(i, &s.norms)));
        }
        if b.activation != s.ops.activation {
            settings.push(format!(
                "activation = {}",
                crate::norms::activation_text(b.activation).0
            ));
        }
        let disabled = if b.enabled { "" } else { " disabled" };
        let with = if settings.is_empty() {
            String::new()
        } else {
            format!(" with {}", settings.join(", "))
        };
        let _ = writeln!(out, "\n    rules {}{disabled}{with} {{", b.name);
        out.push_str(&indent(body.trim_start_matches('\n')));
        out.push_str("    }\n");
    }
    out
}

/// ` with implication = ..., aggregation = ..., defuzzifier = ...`: the operators output `o`
/// sets for itself (empty when none).
pub fn output_ops_text(s: &System, o: usize) -> String {
    let Some(out) = s.outputs.get(o) else {
        return String::new();
    };
    let all = operator_settings(&s.output_ops(o), &s.norms);
    let own = out.ops;
    let set = [
        own.implication.is_some(),
        own.aggregation.is_some(),
        own.defuzzifier.is_some(),
    ];
    let mut parts: Vec<String> = all[2..]
        .iter()
        .zip(set)
        .filter(|(_, set)| *set)
        .map(|((k, v), _)| format!("{k} = {v}"))
        .collect();
    if own.lock_previous {
        parts.push("lock_previous".into());
    }
    if own.lock_range {
        parts.push("lock_range".into());
    }
    if parts.is_empty() {
        String::new()
    } else {
        format!(" with {}", parts.join(", "))
    }
}

/// An output's declaration head carries its default and its own operators (`with ...`).
fn variable_text(kind: &str, v: &Variable, output: Option<(f64, String)>) -> String {
    let u = v.universe;
    let mut head = format!("    {kind} {} in [{}, {}]", v.name, number(u.lo), number(u.hi));
    if let Some((d, own)) = output {
        let d = if d.is_nan() { "nan".to_string() } else { number(d) };
        let _ = write!(head, " default {d}{own}");
    }
    let shapes: Vec<Shape> = v.terms.iter().map(|t| t.shape.clone()).collect();
    if v.terms.len() >= 2 && shapes == triangle_partition(u, v.terms.len()) {
        let names: Vec<&str> = v.terms.iter().map(|t| t.name.as_str()).collect();
        return format!("{head} = triangles({})\n", names.join(", "));
    }
    let width = v.terms.iter().map(|t| t.name.len()).max().unwrap_or(0);
    let mut out = format!("{head} {{\n");
    for t in &v.terms {
        let ps = t.shape.args_text(number);
        let _ = writeln!(out, "        {} = {}({ps})", pad(&t.name, width), t.shape.keyword());
    }
    out.push_str("    }\n");
    out
}

fn operators_text(ops: &Operators, norms: &[NormFormula]) -> String {
    let mut text: String = operator_settings(ops, norms)
        .iter()
        .map(|(key, value)| format!("    {key} = {value}\n"))
        .collect();
    if ops.activation != Activation::General {
        let _ = writeln!(
            text,
            "    activation = {}",
            crate::norms::activation_text(ops.activation).0
        );
    }
    text
}

/// The five operator settings as the language writes them: `("and", "min")`, ...,
/// `("defuzzifier", "centroid")`; a formula (`norms`: its system's [`System::norms`]) as
/// `function("...")`.
pub fn operator_settings(ops: &Operators, norms: &[NormFormula]) -> [(&'static str, String); 5] {
    [
        ("and", tnorm_text(ops.and, norms)),
        ("or", snorm_text(ops.or, norms)),
        ("implication", tnorm_text(ops.implication, norms)),
        ("aggregation", snorm_text(ops.aggregation, norms)),
        ("defuzzifier", defuzzifier_text(ops.defuzzifier)),
    ]
}

/// A T-norm as the language writes it: its name, or `function("...")` (from `norms`).
pub fn tnorm_text(t: AndOp, norms: &[NormFormula]) -> String {
    match t {
        Norm::Named(_) => crate::norms::tnorm(t).fz.to_string(),
        Norm::Function(i) => formula_setting(norms.get(i)),
    }
}

/// An S-norm as the language writes it (see [`tnorm_text`]).
pub fn snorm_text(s: OrOp, norms: &[NormFormula]) -> String {
    match s {
        Norm::Named(_) => crate::norms::snorm(s).fz.to_string(),
        Norm::Function(i) => formula_setting(norms.get(i)),
    }
}

fn formula_setting(f: Option<&NormFormula>) -> String {
    format!("function(\"{}\")", f.map_or("nan", |f| f.text.as_str()))
}

/// The defuzzifier as the language writes it, e.g. `centroid`, `centroid(100)` or
/// `centroid(101, linspace)`.
pub fn defuzzifier_text(d: Defuzzifier) -> String {
    let name = match d {
        Defuzzifier::Centroid(_) => "centroid",
        Defuzzifier::Bisector(_) => "bisector",
        Defuzzifier::MeanOfMaximum(_) => "mom",
        Defuzzifier::SmallestOfMaximum(_) => "som",
        Defuzzifier::LargestOfMaximum(_) => "lom",
        Defuzzifier::WeightedAverage => "weighted_average",
        Defuzzifier::WeightedSum => "weighted_sum",
        Defuzzifier::InverseTsukamoto { average: true } => "weighted_average(inverse_tsukamoto)",
        Defuzzifier::InverseTsukamoto { average: false } => "weighted_sum(inverse_tsukamoto)",
    };
    match d.resolution() {
        Some(Sampling {
            n,
            grid: Grid::Midpoint,
        }) => format!("{name}({n})"),
        Some(Sampling {
            n,
            grid: Grid::Linspace,
        }) => format!("{name}({n}, linspace)"),
        None => name.to_string(),
    }
}

/// A rule table as an aligned grid inside `table OUTPUT { ... }`.
pub fn table_text(s: &System, _index: usize, t: &Table) -> String {
    let rv = &s.inputs[t.row_input];
    let cv = &s.inputs[t.col_input];
    let ov = &s.outputs[t.output].var;
    let corner = format!("{} \\ {}", rv.name, cv.name);
    let cell = |c: &Option<usize>| c.map_or("-".to_string(), |i| ov.terms[i].name.clone());
    let first_w = t
        .row_terms
        .iter()
        .map(|&r| rv.terms[r].name.len())
        .chain([corner.len()])
        .max()
        .unwrap_or(0);
    let col_w = t
        .col_terms
        .iter()
        .map(|&c| cv.terms[c].name.len())
        .chain(t.cells.iter().flatten().map(|c| cell(c).len()))
        .max()
        .unwrap_or(1);
    let mut out = format!("    table {} {{\n", ov.name);
    let header: Vec<String> = t.col_terms.iter().map(|&c| pad(&cv.terms[c].name, col_w)).collect();
    let _ = writeln!(
        out,
        "        {} | {}",
        pad(&corner, first_w),
        header.join(" ").trim_end()
    );
    let rule_w = t.col_terms.len() * (col_w + 1);
    let _ = writeln!(
        out,
        "        {}-+-{}",
        "-".repeat(first_w),
        "-".repeat(rule_w.saturating_sub(1))
    );
    for (r, row) in t.cells.iter().enumerate() {
        let cells: Vec<String> = row.iter().map(|c| pad(&cell(c), col_w)).collect();
        let _ = writeln!(
            out,
            "        {} | {}",
            pad(&rv.terms[t.row_terms[r]].name, first_w),
            cells.join(" ").trim_end()
        );
    }
    out.push_str("    }\n");
    out
}

/// `s` padded with spaces to `width` characters (`format!("{:width$}")` panics for widths
/// of 65,536 and more, and names can be that long).
fn pad(s: &str, width: usize) -> String {
    let n = s.chars().count();
    let mut out = String::with_capacity(s.len() + width.saturating_sub(n));
    out.push_str(s);
    out.extend(std::iter::repeat_n(' ', width.saturating_sub(n)));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The newer shapes, probor and a linspace grid print and read back unchanged.
    #[test]
    fn new_shapes_round_trip() {
        let src = "system s {
            input x in [0, 10] {
                a = gauss2(2, 1, 3, 0.5)
                b = dsigmoid(3, 4, 2, 6)
                c = psigmoid(2, 5, -4, 8)
                d = s_shape(6, 9)
                e = z_shape(1, 4)
                f = pi_shape(3, 4.5, 5.5, 7)
                g = points(0, 1, 2, 1, 2, 0.5, 10, 0)
            }
            output y in [0, 1] { lo = points(0, 1, 1, 0)  hi = points(0, 0, 1, 1) }
            aggregation = probor
            defuzzifier = bisector(101, linspace)
            if x is a or x is b or x is c then y is lo
            if x is d or x is e or x is f or x is g then y is hi
        }";
        let (m, _) = crate::load("s.fz", src).unwrap();
        let text = model_text(&m);
        assert!(text.contains("g = points(0, 1, 2, 1, 2, 0.5, 10, 0)"), "{text}");
        assert!(text.contains("aggregation = probor"), "{text}");
        assert!(text.contains("defuzzifier = bisector(101, linspace)"), "{text}");
        let (back, _) = crate::load("back.fz", &text).unwrap();
        let (s, t) = (&m.systems[0], &back.systems[0]);
        assert_eq!(s.ops, t.ops);
        let shapes = |s: &System| -> Vec<Shape> {
            s.inputs
                .iter()
                .chain(s.outputs.iter().map(|o| &o.var))
                .flat_map(|v| v.terms.iter().map(|t| t.shape.clone()))
                .collect()
        };
        assert_eq!(shapes(s), shapes(t));
        let midpoint = Defuzzifier::Centroid(Some(Sampling::midpoint(100)));
        assert_eq!(defuzzifier_text(midpoint), "centroid(100)");
    }
}
