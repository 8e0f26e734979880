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
    if let Some(what) = s.formula_refusal("MATLAB's FIS has no formula norms or hedges") {
        return Err(refuse(what));
    }
    if let Some(flat) = s.merged_blocks().map_err(refuse)? {
        return system(&flat);
    }
    let kind = system_kind(s).map_err(refuse)?;
    let ops = shared_ops(s, kind).map_err(refuse)?;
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
    let t = crate::norms::tnorm(ops.implication);
    let a = crate::norms::snorm(ops.aggregation);
    let (imp, agg) = match kind {
        // MATLAB's Sugeno systems always use prod and sum; neither affects the result.
        FisKind::Sugeno => ("prod", "sum"),
        // A Tsukamoto system's implication has no effect; its aggregation groups each term's
        // degrees.
        FisKind::Tsukamoto => ("min", matlab("aggregation", a.fz, a.matlab, "max, sum or probor")?),
        FisKind::Mamdani | FisKind::Hybrid => (
            matlab("implication", t.fz, t.matlab, "min or prod")?,
            matlab("aggregation", a.fz, a.matlab, "max, sum or probor")?,
        ),
    };
    if ops.activation != Activation::General {
        return Err(refuse(format!(
            "`activation = {}` (MATLAB fires every rule; .fll has it)",
            crate::norms::activation_text(ops.activation).0
        )));
    }
    let defuzz = defuzzifier(ops.defuzzifier).map_err(refuse)?;
    let sugeno = kind == FisKind::Sugeno;
    let type_name = match kind {
        FisKind::Mamdani => "mamdani",
        FisKind::Sugeno => "sugeno",
        FisKind::Tsukamoto => "tsukamoto",
        FisKind::Hybrid => "hybrid",
    };

    let mut out = String::new();
    let _ = writeln!(out, "[System]");
    let _ = writeln!(out, "Name='{}'", s.name);
    let _ = writeln!(out, "Type='{type_name}'");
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
        let sugeno_output = sugeno || (kind == FisKind::Hybrid && o.is_sugeno());
        variable(
            &mut out,
            &format!("Output{}", i + 1),
            &o.var,
            Some(o.default),
            sugeno_output,
        )
        .map_err(refuse)?;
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

/// The `Type` a system is written with: MATLAB's `mamdani` and `sugeno`, or fuzzylite's
/// `tsukamoto` (every output Tsukamoto) and `hybrid` (Mamdani and Sugeno outputs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FisKind {
    Mamdani,
    Sugeno,
    Tsukamoto,
    Hybrid,
}

fn system_kind(s: &System) -> Result<FisKind, String> {
    let n = s.outputs.len();
    if let Some(o) = (0..n).find(|&o| s.is_inverse_tsukamoto(o)) {
        return Err(format!(
            "inverse Tsukamoto inference (output `{}`: `{}`, z = μ(w); .fll has it)",
            s.outputs[o].var.name,
            crate::show::defuzzifier_text(s.output_ops(o).defuzzifier)
        ));
    }
    let tsukamoto = (0..n).filter(|&o| s.is_tsukamoto(o)).count();
    let sugeno = s.outputs.iter().filter(|o| o.is_sugeno()).count();
    match (tsukamoto, sugeno) {
        (0, 0) => Ok(FisKind::Mamdani),
        (0, k) if k == n => Ok(FisKind::Sugeno),
        (0, _) => Ok(FisKind::Hybrid),
        (k, _) if k == n => Ok(FisKind::Tsukamoto),
        _ => {
            let o = (0..n).find(|&o| s.is_tsukamoto(o)).unwrap_or(0);
            Err(format!(
                "Tsukamoto output `{}` beside outputs of another kind (a .fis system has one type; .fll has it)",
                s.outputs.get(o).map_or("", |o| o.var.name.as_str())
            ))
        }
    }
}

/// The one set of operators the `[System]` section states: every output's own must be
/// these (the outputs of a hybrid system's second kind: their kind's default defuzzifier,
/// which is what the importer gives them). `lock_previous` and `lock_range` have no `.fis`
/// form.
fn shared_ops(s: &System, kind: FisKind) -> Result<Operators, String> {
    if let Some(o) = s.outputs.iter().find(|o| o.ops.lock_previous || o.ops.lock_range) {
        return Err(format!(
            "`lock_previous`/`lock_range` on output `{}` (.fis has neither; .fll has both)",
            o.var.name
        ));
    }
    let per_output = |o: usize| s.output_ops(o);
    let Some(first) = (0..s.outputs.len()).next().map(per_output) else {
        return Ok(s.ops);
    };
    if kind != FisKind::Hybrid {
        if let Some(o) = (0..s.outputs.len()).find(|&o| per_output(o) != first) {
            return Err(format!(
                "the operators of output `{}` alone (`with ...`; a .fis file has one implication, aggregation and defuzzifier per system)",
                s.outputs[o].var.name
            ));
        }
        return Ok(first);
    }
    // Hybrid: the Mamdani outputs share implication, aggregation and defuzzifier; the Sugeno
    // outputs their defuzzifier; the kind of the first output states `DefuzzMethod`.
    let mamdani: Vec<usize> = (0..s.outputs.len()).filter(|&o| !s.outputs[o].is_sugeno()).collect();
    let sugeno: Vec<usize> = (0..s.outputs.len()).filter(|&o| s.outputs[o].is_sugeno()).collect();
    let m = per_output(mamdani[0]);
    let w = per_output(sugeno[0]).defuzzifier;
    let differs = mamdani
        .iter()
        .find(|&&o| {
            let x = per_output(o);
            (x.implication, x.aggregation, x.defuzzifier) != (m.implication, m.aggregation, m.defuzzifier)
        })
        .or_else(|| sugeno.iter().find(|&&o| per_output(o).defuzzifier != w));
    if let Some(&o) = differs {
        return Err(format!(
            "the operators of output `{}` alone (`with ...`; a hybrid .fis file states one implication, aggregation and defuzzifier for its Mamdani outputs and one defuzzifier for its Sugeno outputs)",
            s.outputs[o].var.name
        ));
    }
    let first_sugeno = s.outputs[0].is_sugeno();
    let (other, default, other_kind) = if first_sugeno {
        (m.defuzzifier, Defuzzifier::Centroid(None), "Mamdani")
    } else {
        (w, Defuzzifier::WeightedAverage, "Sugeno")
    };
    if other != default {
        return Err(format!(
            "the {other_kind} outputs' defuzzifier `{}` (a hybrid .fis file states the first output's defuzzifier only; the others read as `{}`)",
            crate::show::defuzzifier_text(other),
            crate::show::defuzzifier_text(default)
        ));
    }
    Ok(Operators {
        defuzzifier: if first_sugeno { w } else { m.defuzzifier },
        ..m
    })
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
        Defuzzifier::InverseTsukamoto { .. } => {
            return Err(format!(
                "the defuzzifier `{}` (fuzzylite's inverse Tsukamoto, z = μ(w); a .fis file cannot say it)",
                crate::show::defuzzifier_text(d)
            ))
        }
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
        Antecedent::Hedge(..) | Antecedent::HedgeFunction(..) | Antecedent::Any { .. } => return None,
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
