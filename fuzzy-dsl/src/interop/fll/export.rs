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
    // fuzzylite's FLL names a norm by its class alone (`conjunction: NormFunction`, which
    // no importer can construct: `NormFunction` and `HedgeFunction` are registered in no
    // factory) and has no way to define a hedge.
    if let Some(what) = s.formula_refusal("fuzzylite's FLL cannot write a formula norm or hedge") {
        return Err(refuse(what));
    }
    check_names(s).map_err(refuse)?;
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
    for (i, o) in s.outputs.iter().enumerate() {
        let own = s.output_ops(i);
        let sugeno = o.is_sugeno();
        // A Sugeno output's own aggregation groups its terms' activations, as pyfuzzylite
        // 8 reads `aggregation:` on a weighted output; without one, `none` (their sum).
        let aggregation = match s.sugeno_aggregation(i) {
            Some(a) => crate::norms::snorm(a).fuzzylite,
            None if sugeno => "none",
            None => crate::norms::snorm(own.aggregation).fuzzylite,
        };
        let mut defuzzifier = defuzzifier(own.defuzzifier).map_err(refuse)?;
        if s.is_tsukamoto(i) {
            defuzzifier = defuzzifier.replace("TakagiSugeno", "Tsukamoto");
        }
        let _ = writeln!(out, "OutputVariable: {}", o.var.name);
        let _ = writeln!(out, "  enabled: true");
        let _ = writeln!(
            out,
            "  range: {} {}",
            number(o.var.universe.lo),
            number(o.var.universe.hi)
        );
        let _ = writeln!(out, "  lock-range: {}", o.ops.lock_range);
        let _ = writeln!(out, "  aggregation: {aggregation}");
        let _ = writeln!(out, "  defuzzifier: {defuzzifier}");
        let _ = writeln!(out, "  default: {}", number(o.default));
        let _ = writeln!(out, "  lock-previous: {}", o.ops.lock_previous);
        terms(&mut out, &o.var, sugeno).map_err(refuse)?;
    }
    if s.has_blocks() {
        named_blocks(s, &mut out).map_err(refuse)?;
        return Ok(out);
    }
    let and = crate::norms::tnorm(ops.and).fuzzylite;
    let or = crate::norms::snorm(ops.or).fuzzylite;
    let blocks = rule_blocks(s).map_err(refuse)?;
    let several = blocks.len() > 1;
    for (imp, rules) in blocks {
        let implication = imp.map_or("none", |i| crate::norms::tnorm(i).fuzzylite);
        if several {
            let _ = writeln!(out, "RuleBlock: rules_{}", implication.to_ascii_lowercase());
        } else {
            let _ = writeln!(out, "RuleBlock: rules");
        }
        let _ = writeln!(out, "  enabled: true");
        let _ = writeln!(out, "  conjunction: {and}");
        let _ = writeln!(out, "  disjunction: {or}");
        let _ = writeln!(out, "  implication: {implication}");
        let _ = writeln!(out, "  activation: {}", crate::norms::activation_text(ops.activation).1);
        for r in rules {
            let line = rule(s, r).map_err(refuse)?;
            let _ = writeln!(out, "  rule: {line}");
        }
    }
    Ok(out)
}

/// The rule blocks of a system with named blocks, one FLL `RuleBlock` each (the rules
/// outside any block as `RuleBlock: rules`), in order; a block without an implication of its
/// own takes its Mamdani outputs' (which must agree). fuzzylite evaluates the blocks in
/// order, so a rule reading an output a later block concludes cannot be written.
fn named_blocks(s: &System, out: &mut String) -> Result<(), String> {
    let order = s.rule_order();
    let taken: Vec<&str> = s.blocks.iter().map(|b| b.name.as_str()).collect();
    let default_name = ["rules", "rules_", "rules__"]
        .into_iter()
        .find(|n| !taken.contains(n))
        .unwrap_or("rules");
    for (k, b) in s.blocks.iter().enumerate() {
        let mine = s.rules.get(b.rules.clone()).unwrap_or(&[]);
        // Rules reading an output the block itself concludes come after the rules
        // concluding it; otherwise the block's rules stay in their order.
        let inner = mine.iter().any(|r| {
            r.antecedent
                .output_reads()
                .iter()
                .any(|&(o, _)| mine.iter().any(|q| q.consequents.iter().any(|c| c.output == o)))
        });
        let rules: Vec<&Rule> = if b.enabled && inner {
            order
                .iter()
                .filter(|r| b.rules.contains(r))
                .map(|&r| &s.rules[r])
                .collect()
        } else if b.enabled {
            mine.iter().collect()
        } else {
            b.disabled_rules.iter().collect()
        };
        for r in &rules {
            for (o, _) in r.antecedent.output_reads() {
                let later = s.blocks[k + 1..].iter().filter(|l| l.enabled).find(|l| {
                    s.rules
                        .get(l.rules.clone())
                        .unwrap_or(&[])
                        .iter()
                        .any(|q| q.consequents.iter().any(|c| c.output == o))
                });
                if let Some(l) = later {
                    return Err(format!(
                        "the rule `{}` of block `{}` reading `{}`, which the later block `{}` concludes (fuzzylite evaluates blocks in order)",
                        crate::show::rule_text(s, r),
                        b.name,
                        s.outputs[o].var.name,
                        l.name
                    ));
                }
            }
        }
        let mut imps = rules
            .iter()
            .flat_map(|r| r.consequents.iter())
            .filter(|c| !s.outputs[c.output].is_sugeno())
            .map(|c| s.output_ops(c.output).implication);
        let imp = match b.implication {
            Some(i) => Some(i),
            None => {
                let first = imps.next();
                if imps.any(|i| Some(i) != first) {
                    return Err(format!(
                        "the rule block `{}` (its outputs have different implications; FLL sets one per rule block)",
                        b.name
                    ));
                }
                first
            }
        };
        let name = if b.name.is_empty() {
            default_name
        } else {
            b.name.as_str()
        };
        let _ = writeln!(out, "RuleBlock: {name}");
        let _ = writeln!(out, "  enabled: {}", b.enabled);
        let _ = writeln!(out, "  conjunction: {}", crate::norms::tnorm(b.and).fuzzylite);
        let _ = writeln!(out, "  disjunction: {}", crate::norms::snorm(b.or).fuzzylite);
        let _ = writeln!(
            out,
            "  implication: {}",
            imp.map_or("none", |i| crate::norms::tnorm(i).fuzzylite)
        );
        let _ = writeln!(out, "  activation: {}", crate::norms::activation_text(b.activation).1);
        for r in rules {
            let _ = writeln!(out, "  rule: {}", rule(s, r)?);
        }
    }
    Ok(())
}

/// The rules grouped into FLL rule blocks by implication (`None`: rules about Sugeno
/// outputs only, `implication: none`), in order of first appearance; one block when no
/// output sets its own implication. A rule whose Mamdani outputs differ in implication
/// cannot be written.
#[allow(clippy::type_complexity)]
fn rule_blocks(s: &System) -> Result<Vec<(Option<Implication>, Vec<&Rule>)>, String> {
    let mamdani_imp = |o: usize| (!s.outputs[o].is_sugeno()).then(|| s.output_ops(o).implication);
    if !s.outputs.iter().any(|o| o.ops.implication.is_some()) {
        let imp = (0..s.outputs.len()).find_map(mamdani_imp);
        // fuzzylite evaluates rules in file order: rules concluding an output come before
        // the rules reading it.
        return Ok(vec![(imp, s.rule_order().into_iter().map(|r| &s.rules[r]).collect())]);
    }
    let mut blocks: Vec<(Option<Implication>, Vec<&Rule>)> = Vec::new();
    for r in s.rule_order().into_iter().map(|r| &s.rules[r]) {
        let mut imps = r.consequents.iter().filter_map(|c| mamdani_imp(c.output));
        let imp = imps.next();
        if imps.any(|i| Some(i) != imp) {
            return Err(format!(
                "the rule `{}` (its outputs have different implications; FLL sets one per rule block)",
                crate::show::rule_text(s, r)
            ));
        }
        match blocks.iter_mut().find(|(i, _)| *i == imp) {
            Some((_, rules)) => rules.push(r),
            None => blocks.push((imp, vec![r])),
        }
    }
    Ok(blocks)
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
        // fuzzylite reads `TakagiSugeno` on membership functions as inverse Tsukamoto.
        Defuzzifier::InverseTsukamoto { average: true } => return Ok("WeightedAverage TakagiSugeno".into()),
        Defuzzifier::InverseTsukamoto { average: false } => return Ok("WeightedSum TakagiSugeno".into()),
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
        if let Shape::Function { formula, .. } = &t.shape {
            let text = crate::interop::function_text(formula, &t.name, &v.name)?;
            let _ = writeln!(out, "  term: {} Function {text}", t.name);
            continue;
        }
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
    let mut before: &[HedgeOp] = &[];
    for c in &r.consequents {
        let own = c.hedges.as_slice();
        let Some(added) = own.strip_suffix(before) else {
            return Err(format!(
                "the rule `{}` (fuzzylite applies each conclusion's hedges on top of the previous conclusion's: write the hedges of a later conclusion ending with the earlier one's, or split the rule)",
                crate::show::rule_text(s, r)
            ));
        };
        let o = &s.outputs[c.output].var;
        let words: String = added
            .iter()
            .map(|h| format!("{} ", crate::show::hedge_op_name(s, *h)))
            .collect();
        consequents.push(format!("{} is {words}{}", o.name, o.terms[c.term].name));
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
        Antecedent::Output { output, term } => {
            let v = &s.outputs[*output].var;
            format!("{} is {}", v.name, v.terms[*term].name)
        }
        Antecedent::Not(inner) => match &**inner {
            Antecedent::Is { input, term } => {
                let v = &s.inputs[*input];
                format!("{} is not {}", v.name, v.terms[*term].name)
            }
            Antecedent::Output { output, term } => {
                let v = &s.outputs[*output].var;
                format!("{} is not {}", v.name, v.terms[*term].name)
            }
            _ => return None,
        },
        Antecedent::Hedge(..) | Antecedent::HedgeFunction(..) | Antecedent::Any { .. } => return None,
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
