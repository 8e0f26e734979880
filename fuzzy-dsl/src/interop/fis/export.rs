//! Model → `.fis` text. See the parent module for the mapping.

use crate::interop::ExportError;
use crate::model::*;
use crate::show::{number, rule_text};
use std::fmt::Write;

/// The system's text, or what it uses that `.fis` cannot express.
pub fn system(s: &System) -> Result<String, ExportError> {
    let refuse = |what: String| ExportError::Unsupported {
        format: "FIS",
        system: s.name.clone(),
        what,
    };
    if let Some(o) = (0..s.outputs.len()).find(|&o| s.is_tsukamoto(o)) {
        return Err(refuse(format!(
            "Tsukamoto inference (output `{}`: a weighted defuzzifier on monotone terms)",
            s.outputs[o].var.name
        )));
    }
    if let Some(o) = s.outputs.iter().find(|o| o.ops != OutputOps::default()) {
        return Err(refuse(format!(
            "the operators of output `{}` alone (`with ...`; MATLAB's .fis has one implication, aggregation and defuzzifier per system)",
            o.var.name
        )));
    }
    let sugeno = s.is_sugeno();
    let ops = s.ops;
    // MATLAB's names; the norms MATLAB lacks are refused (fuzzylite's `.fis` exporter
    // writes their `.fz` names, which MATLAB would take for custom functions; the importer
    // reads them).
    let matlab = |setting: &str, fz: &str, name: Option<&'static str>, has: &str| {
        name.ok_or_else(|| refuse(format!("{fz} {setting} (MATLAB's {setting} is {has}; .fll has it)")))
    };
    let and = matlab(
        "and",
        crate::norms::tnorm(ops.and).fz,
        crate::norms::tnorm(ops.and).matlab,
        "min or prod",
    )?;
    let or = matlab(
        "or",
        crate::norms::snorm(ops.or).fz,
        crate::norms::snorm(ops.or).matlab,
        "max or probor",
    )?;
    let (imp, agg) = if sugeno {
        // MATLAB's Sugeno systems always use prod and sum; neither affects the result.
        ("prod", "sum")
    } else {
        let t = crate::norms::tnorm(ops.implication);
        let a = crate::norms::snorm(ops.aggregation);
        (
            matlab("implication", t.fz, t.matlab, "min or prod")?,
            matlab("aggregation", a.fz, a.matlab, "max, sum or probor")?,
        )
    };
    if ops.activation != Activation::General {
        return Err(refuse(format!(
            "`activation = {}` (MATLAB fires every rule; .fll has it)",
            crate::norms::activation_text(ops.activation).0
        )));
    }
    let defuzz = defuzzifier(ops.defuzzifier).map_err(refuse)?;

    let mut out = String::new();
    let _ = writeln!(out, "[System]");
    let _ = writeln!(out, "Name='{}'", s.name);
    let _ = writeln!(out, "Type='{}'", if sugeno { "sugeno" } else { "mamdani" });
    let _ = writeln!(out, "Version=2.0");
    let _ = writeln!(out, "NumInputs={}", s.inputs.len());
    let _ = writeln!(out, "NumOutputs={}", s.outputs.len());
    let _ = writeln!(out, "NumRules={}", s.rules.len());
    let _ = writeln!(out, "AndMethod='{and}'");
    let _ = writeln!(out, "OrMethod='{or}'");
    let _ = writeln!(out, "ImpMethod='{imp}'");
    let _ = writeln!(out, "AggMethod='{agg}'");
    let _ = writeln!(out, "DefuzzMethod='{defuzz}'");
    for (i, v) in s.inputs.iter().enumerate() {
        out.push('\n');
        variable(&mut out, &format!("Input{}", i + 1), v, None, false).map_err(refuse)?;
    }
    for (i, o) in s.outputs.iter().enumerate() {
        out.push('\n');
        variable(&mut out, &format!("Output{}", i + 1), &o.var, Some(o.default), sugeno).map_err(refuse)?;
    }
    out.push_str("\n[Rules]\n");
    for r in &s.rules {
        let line = rule(s, r).ok_or_else(|| {
            let why = if r.has_hedges() {
                "MATLAB has no hedges; .fll has them"
            } else {
                "a .fis rule is a flat `and` or `or` of at most one test per input"
            };
            refuse(format!("the rule `{}` ({why})", rule_text(s, r)))
        })?;
        let _ = writeln!(out, "{line}");
    }
    Ok(out)
}

fn defuzzifier(d: Defuzzifier) -> Result<&'static str, String> {
    let (name, sampling) = match d {
        Defuzzifier::Centroid(s) => ("centroid", s),
        Defuzzifier::Bisector(s) => ("bisector", s),
        Defuzzifier::MeanOfMaximum(s) => ("mom", s),
        Defuzzifier::SmallestOfMaximum(s) => ("som", s),
        Defuzzifier::LargestOfMaximum(s) => ("lom", s),
        Defuzzifier::WeightedAverage => return Ok("wtaver"),
        Defuzzifier::WeightedSum => return Ok("wtsum"),
    };
    match sampling {
        None => Ok(name),
        Some(s) if super::sampling::is_matlab(s) => Ok(name),
        Some(_) => Err(format!(
            "the defuzzifier `{}` (MATLAB samples the output range at {} evenly spaced points including both bounds: use `{name}` or `{name}({}, linspace)`)",
            crate::show::defuzzifier_text(d),
            super::import::MATLAB_SAMPLES,
            super::import::MATLAB_SAMPLES,
        )),
    }
}

fn variable(out: &mut String, section: &str, v: &Variable, default: Option<f64>, sugeno: bool) -> Result<(), String> {
    let _ = writeln!(out, "[{section}]");
    let _ = writeln!(out, "Name='{}'", v.name);
    let _ = writeln!(out, "Range=[{} {}]", number(v.universe.lo), number(v.universe.hi));
    let _ = writeln!(out, "NumMFs={}", v.terms.len());
    if let Some(d) = default {
        let mid = 0.5 * (v.universe.lo + v.universe.hi);
        if d.to_bits() != mid.to_bits() {
            let _ = writeln!(
                out,
                "% fz: default = {}\n% (MATLAB ignores the line above and returns the middle of the range when no rule fires)",
                number(d)
            );
        }
    }
    for (k, t) in v.terms.iter().enumerate() {
        if let Shape::Function { formula, .. } = &t.shape {
            // fuzzylite's FisExporter's form (MATLAB has no such type).
            let text = crate::interop::function_text(formula, &t.name, &v.name)?;
            let _ = writeln!(out, "MF{}='{}':'function',[{text}]", k + 1, t.name);
            continue;
        }
        let (ty, params) = mf(&t.shape, sugeno).ok_or_else(|| {
            format!(
                "the term `{}` of `{}`: {} has no MATLAB membership function",
                t.name,
                v.name,
                describe(&t.shape)
            )
        })?;
        let ps: Vec<String> = params.into_iter().map(number).collect();
        let _ = writeln!(out, "MF{}='{}':'{ty}',[{}]", k + 1, t.name, ps.join(" "));
    }
    Ok(())
}

fn describe(shape: &Shape) -> String {
    let ps: Vec<String> = shape.params().into_iter().map(number).collect();
    format!("`{}({})`", shape.keyword(), ps.join(", "))
}

/// A shape as a MATLAB MF type and its parameters in MATLAB's order.
fn mf(shape: &Shape, sugeno_output: bool) -> Option<(&'static str, Vec<f64>)> {
    match shape {
        Shape::Points { points } => match points.as_slice() {
            [(a, y0), (b, y1)] if *y0 == 0.0 && *y1 == 1.0 && a < b => Some(("linsmf", vec![*a, *b])),
            [(a, y0), (b, y1)] if *y0 == 1.0 && *y1 == 0.0 && a < b => Some(("linzmf", vec![*a, *b])),
            _ => table(shape),
        },
        // A Sugeno singleton is MATLAB's constant output.
        Shape::Singleton { x } if sugeno_output => mf(&Shape::Constant { c: *x }, true),
        _ => table(shape),
    }
}

/// The shape as the table's MATLAB type.
fn table(shape: &Shape) -> Option<(&'static str, Vec<f64>)> {
    let fis = shape.info().fis?;
    Some((fis.name, fis.from_fz(&shape.params())))
}

/// The rule in index notation, if it can be written so.
fn rule(s: &System, r: &Rule) -> Option<String> {
    if r.has_hedges() {
        return None;
    }
    let mut ants = vec![0i64; s.inputs.len()];
    let (tests, connective): (Vec<&Antecedent>, u8) = match &r.antecedent {
        a @ (Antecedent::Is { .. } | Antecedent::Not(_)) => (vec![a], 1),
        // MATLAB rules test inputs only (a FIS tree connects systems instead).
        Antecedent::Output { .. } => return None,
        Antecedent::And(ps) => (ps.iter().collect(), 1),
        Antecedent::Or(ps) => (ps.iter().collect(), 2),
        Antecedent::Hedge(..) | Antecedent::Any { .. } => return None,
    };
    if tests.is_empty() {
        return None;
    }
    for t in tests {
        let (input, term, negated) = match t {
            Antecedent::Is { input, term } => (*input, *term, false),
            Antecedent::Not(inner) => match **inner {
                Antecedent::Is { input, term } => (input, term, true),
                _ => return None,
            },
            _ => return None,
        };
        let slot = ants.get_mut(input)?;
        if *slot != 0 {
            return None; // two tests on one input
        }
        let k = term as i64 + 1;
        *slot = if negated { -k } else { k };
    }
    let mut cons = vec![0usize; s.outputs.len()];
    for c in &r.consequents {
        *cons.get_mut(c.output)? = c.term + 1;
    }
    let ants: Vec<String> = ants.iter().map(i64::to_string).collect();
    let cons: Vec<String> = cons.iter().map(usize::to_string).collect();
    Some(format!(
        "{}, {} ({}) : {connective}",
        ants.join(" "),
        cons.join(" "),
        number(r.weight)
    ))
}
