//! Model → FLL text. See the parent module for the mapping.

use super::FLL_WORDS;
use crate::interop::ExportError;
use crate::model::*;
use crate::show::number;
use std::fmt::Write;

/// The system's text, or what it uses that FLL (or this exporter) cannot express.
pub fn system(s: &System) -> Result<String, ExportError> {
    let refuse = |what: String| ExportError::Unsupported {
        format: "FLL",
        system: s.name.clone(),
        what,
    };
    check_names(s).map_err(refuse)?;
    let sugeno = s.is_sugeno();
    let ops = s.ops;
    let mut out = String::new();
    let _ = writeln!(out, "Engine: {}", s.name);
    for v in &s.inputs {
        let _ = writeln!(out, "InputVariable: {}", v.name);
        let _ = writeln!(out, "  enabled: true");
        let _ = writeln!(out, "  range: {} {}", number(v.universe.lo), number(v.universe.hi));
        // fz clips inputs to their range; in fuzzylite that is `lock-range: true`.
        let _ = writeln!(out, "  lock-range: true");
        terms(&mut out, v, false).map_err(refuse)?;
    }
    let (aggregation, implication) = if sugeno {
        ("none", "none")
    } else {
        let agg = crate::norms::snorm(ops.aggregation).fuzzylite;
        let imp = crate::norms::tnorm(ops.implication).fuzzylite;
        (agg, imp)
    };
    let defuzzifier = defuzzifier(ops.defuzzifier).map_err(refuse)?;
    for o in &s.outputs {
        let _ = writeln!(out, "OutputVariable: {}", o.var.name);
        let _ = writeln!(out, "  enabled: true");
        let _ = writeln!(
            out,
            "  range: {} {}",
            number(o.var.universe.lo),
            number(o.var.universe.hi)
        );
        let _ = writeln!(out, "  lock-range: false");
        let _ = writeln!(out, "  aggregation: {aggregation}");
        let _ = writeln!(out, "  defuzzifier: {defuzzifier}");
        let _ = writeln!(out, "  default: {}", number(o.default));
        let _ = writeln!(out, "  lock-previous: false");
        terms(&mut out, &o.var, sugeno).map_err(refuse)?;
    }
    let and = crate::norms::tnorm(ops.and).fuzzylite;
    let or = crate::norms::snorm(ops.or).fuzzylite;
    let _ = writeln!(out, "RuleBlock: rules");
    let _ = writeln!(out, "  enabled: true");
    let _ = writeln!(out, "  conjunction: {and}");
    let _ = writeln!(out, "  disjunction: {or}");
    let _ = writeln!(out, "  implication: {implication}");
    let _ = writeln!(out, "  activation: {}", crate::norms::activation_text(ops.activation).1);
    for r in &s.rules {
        let line = rule(s, r).map_err(refuse)?;
        let _ = writeln!(out, "  rule: {line}");
    }
    Ok(out)
}

fn check_names(s: &System) -> Result<(), String> {
    let vars = s.inputs.iter().chain(s.outputs.iter().map(|o| &o.var));
    for v in vars {
        for name in std::iter::once(&v.name).chain(v.terms.iter().map(|t| &t.name)) {
            if FLL_WORDS.contains(&name.as_str()) {
                return Err(format!("the name `{name}` (a word of FLL rules; rename it)"));
            }
        }
    }
    Ok(())
}

fn defuzzifier(d: Defuzzifier) -> Result<String, String> {
    let (name, sampling) = match d {
        Defuzzifier::Centroid(s) => ("Centroid", s),
        Defuzzifier::Bisector(s) => ("Bisector", s),
        Defuzzifier::MeanOfMaximum(s) => ("MeanOfMaximum", s),
        Defuzzifier::SmallestOfMaximum(s) => ("SmallestOfMaximum", s),
        Defuzzifier::LargestOfMaximum(s) => ("LargestOfMaximum", s),
        Defuzzifier::WeightedAverage => return Ok("WeightedAverage TakagiSugeno".into()),
        Defuzzifier::WeightedSum => return Ok("WeightedSum TakagiSugeno".into()),
    };
    match sampling {
        None => Ok(name.to_string()),
        Some(Sampling {
            n,
            grid: Grid::Midpoint,
        }) => Ok(format!("{name} {n} # fz: sampled")),
        Some(_) => Err(format!(
            "the defuzzifier `{}` (fuzzylite samples midpoints: use `centroid(N)` or the exact `centroid`)",
            crate::show::defuzzifier_text(d)
        )),
    }
}

fn terms(out: &mut String, v: &Variable, sugeno_output: bool) -> Result<(), String> {
    for t in &v.terms {
        let (class, params) = term(&t.shape, sugeno_output).ok_or_else(|| {
            format!(
                "the term `{}` of `{}`: `{}` has no fuzzylite term",
                t.name,
                v.name,
                t.shape.keyword()
            )
        })?;
        let ps: Vec<String> = params.into_iter().map(number).collect();
        let _ = writeln!(out, "  term: {} {class} {}", t.name, ps.join(" "));
    }
    Ok(())
}

/// A shape as a fuzzylite class and its parameters in fuzzylite's order.
fn term(shape: &Shape, sugeno_output: bool) -> Option<(&'static str, Vec<f64>)> {
    if let Shape::Singleton { x } = shape {
        return sugeno_output.then(|| ("Constant", vec![*x]));
    }
    let fll = shape.info().fll?;
    Some((fll.name, fll.from_fz(&shape.params())))
}

/// The rule in FLL, if it can be written so.
fn rule(s: &System, r: &Rule) -> Result<String, String> {
    let condition = antecedent(s, &r.antecedent, false).ok_or_else(|| {
        format!(
            "the rule `{}` (fuzzylite negates propositions only: `x is not T`, not `not (...)`)",
            crate::show::rule_text(s, r)
        )
    })?;
    // fuzzylite applies a conclusion's hedges on top of the previous conclusions' (the
    // hedged strength carries on): each conclusion writes only what it adds, which needs
    // every conclusion's hedges to end with the previous one's.
    let mut consequents = Vec::with_capacity(r.consequents.len());
    let mut before: &[Hedge] = &[];
    for c in &r.consequents {
        let own = c.hedges.as_slice();
        let Some(added) = own.strip_suffix(before) else {
            return Err(format!(
                "the rule `{}` (fuzzylite applies each conclusion's hedges on top of the previous conclusion's: write the hedges of a later conclusion ending with the earlier one's, or split the rule)",
                crate::show::rule_text(s, r)
            ));
        };
        let o = &s.outputs[c.output].var;
        consequents.push(crate::show::hedged_text(o, Some(c.term), added));
        before = own;
    }
    let mut line = format!("if {condition} then {}", consequents.join(" and "));
    if r.weight != 1.0 {
        let _ = write!(line, " with {}", number(r.weight));
    }
    Ok(line)
}

fn antecedent(s: &System, a: &Antecedent, in_and: bool) -> Option<String> {
    // fuzzylite writes hedges as `.fz` does: `x is not very A`, `x is any`.
    if let Some((input, term, hedges)) = crate::show::hedged_test(a) {
        return Some(crate::show::hedged_text(&s.inputs[input], term, &hedges));
    }
    Some(match a {
        Antecedent::Is { input, term } => {
            let v = &s.inputs[*input];
            format!("{} is {}", v.name, v.terms[*term].name)
        }
        Antecedent::Not(inner) => match &**inner {
            Antecedent::Is { input, term } => {
                let v = &s.inputs[*input];
                format!("{} is not {}", v.name, v.terms[*term].name)
            }
            _ => return None,
        },
        Antecedent::Hedge(..) | Antecedent::Any { .. } => return None,
        Antecedent::And(ps) => ps
            .iter()
            .map(|p| antecedent(s, p, true))
            .collect::<Option<Vec<_>>>()?
            .join(" and "),
        Antecedent::Or(ps) => {
            let text = ps
                .iter()
                .map(|p| antecedent(s, p, false))
                .collect::<Option<Vec<_>>>()?
                .join(" or ");
            if in_and {
                format!("({text})")
            } else {
                text
            }
        }
    })
}
