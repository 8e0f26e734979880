//! Model → FCL text. See the parent module for what is written and what is refused.

use super::ExportError;
use crate::model::*;
use std::fmt::Write;

/// Words that structure an FCL file and so cannot name anything in it.
const FCL_KEYWORDS: &[&str] = &[
    "FUNCTION_BLOCK",
    "END_FUNCTION_BLOCK",
    "VAR",
    "VAR_INPUT",
    "VAR_OUTPUT",
    "END_VAR",
    "FUZZIFY",
    "END_FUZZIFY",
    "DEFUZZIFY",
    "END_DEFUZZIFY",
    "RULEBLOCK",
    "END_RULEBLOCK",
    "OPTION",
    "END_OPTION",
    "TERM",
    "RANGE",
    "METHOD",
    "DEFAULT",
    "ACCU",
    "LOCK",
    "ENABLED",
    "RULE",
    "IF",
    "THEN",
    "IS",
    "NOT",
    "AND",
    "OR",
    "WITH",
    "NC",
];

/// `model` as FCL text (see the [module docs](self) for what is refused).
pub fn export(model: &Model) -> Result<String, ExportError> {
    let mut out = String::new();
    for (i, s) in model.systems.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(&system_fcl(s)?);
    }
    Ok(out)
}

fn num(x: f64) -> String {
    crate::show::number(x)
}

fn system_fcl(s: &System) -> Result<String, ExportError> {
    let refuse = |what: String| ExportError::Unsupported {
        format: "FCL",
        system: s.name.clone(),
        what,
    };
    if let Some(what) = s.formula_refusal("FCL has no formula norms or hedges") {
        return Err(refuse(what));
    }
    // Named rule blocks: one RULEBLOCK each (fuzzylite's FCL), see `blocks_fcl`.
    let named = s.has_blocks();
    let names = std::iter::once(&s.name)
        .chain(s.blocks.iter().map(|b| &b.name))
        .chain(s.inputs.iter().map(|v| &v.name))
        .chain(s.outputs.iter().map(|o| &o.var.name))
        .chain(s.inputs.iter().flat_map(|v| v.terms.iter().map(|t| &t.name)))
        .chain(s.outputs.iter().flat_map(|o| o.var.terms.iter().map(|t| &t.name)));
    for n in names {
        if FCL_KEYWORDS.iter().any(|k| k.eq_ignore_ascii_case(n)) {
            return Err(refuse(format!("the name `{n}` (an FCL keyword)")));
        }
    }
    if let Some(b) = s.blocks.iter().find(|b| b.activation != Activation::General) {
        return Err(refuse(format!(
            "the activation method `{}` of rule block `{}` (FCL fires every rule of a block, as fuzzylite's FclImporter reads it; .fll has activation methods)",
            crate::norms::activation_text(b.activation).0,
            block_name(s, b)
        )));
    }
    let every_rule = || s.rules.iter().chain(s.blocks.iter().flat_map(|b| &b.disabled_rules));
    if let Some(r) = every_rule().find(|r| !r.antecedent.output_reads().is_empty()) {
        return Err(refuse(format!(
            "the rule `{}` (it reads an output; this exporter writes rules on inputs only)",
            crate::show::rule_text(s, r)
        )));
    }
    if let Some(o) = (0..s.outputs.len()).find(|&o| s.is_tsukamoto(o)) {
        return Err(refuse(format!(
            "Tsukamoto inference (output `{}`: a weighted defuzzifier on monotone terms)",
            s.outputs[o].var.name
        )));
    }
    if let Some(o) = (0..s.outputs.len()).find(|&o| s.is_inverse_tsukamoto(o)) {
        return Err(refuse(format!(
            "inverse Tsukamoto inference (output `{}`: `{}`, z = μ(w); .fll has it)",
            s.outputs[o].var.name,
            crate::show::defuzzifier_text(s.output_ops(o).defuzzifier)
        )));
    }
    // A Sugeno output's own aggregation (the grouping of its terms' activations) is its
    // DEFUZZIFY block's `ACCU`; any other operator of an output alone is refused.
    let own_accu = |o: usize| s.sugeno_aggregation(o);
    let grouping = (0..s.outputs.len()).any(|o| own_accu(o).is_some());
    let other_own = |o: usize, out: &Output| {
        let ops = OutputOps {
            aggregation: if own_accu(o).is_some() {
                None
            } else {
                out.ops.aggregation
            },
            ..out.ops
        };
        // With named blocks, each output's METHOD and ACCU are in its DEFUZZIFY block, and
        // its implication is its blocks' ACT (checked in `blocks_fcl`).
        let ops = if named {
            OutputOps {
                aggregation: None,
                defuzzifier: None,
                implication: None,
                ..ops
            }
        } else {
            ops
        };
        ops != OutputOps::default()
    };
    if let Some((_, o)) = s.outputs.iter().enumerate().find(|&(i, o)| other_own(i, o)) {
        return Err(refuse(format!(
            "the operators of output `{}` alone (`with ...`; this exporter writes one method, accumulation and activation per function block)",
            o.var.name
        )));
    }
    if let Some(r) = every_rule().find(|r| r.has_hedges()) {
        return Err(refuse(format!(
            "the hedges of `{}` (IEC 61131-7 has none; .fll has them)",
            crate::show::rule_text(s, r)
        )));
    }
    let sugeno = s.is_sugeno();
    let ops = s.ops;
    if !named && ops.activation != Activation::General {
        return Err(refuse(format!(
            "`activation = {}` (IEC 61131-7 fires every rule; .fll has it)",
            crate::norms::activation_text(ops.activation).0
        )));
    }
    let method_of = |d: Defuzzifier| {
        Ok(match d {
            Defuzzifier::Centroid(None) => "COG",
            Defuzzifier::Bisector(None) => "COA",
            Defuzzifier::SmallestOfMaximum(None) => "LM",
            Defuzzifier::LargestOfMaximum(None) => "RM",
            Defuzzifier::MeanOfMaximum(None) => "MM",
            Defuzzifier::WeightedAverage => "COGS",
            Defuzzifier::WeightedSum => return Err(refuse("the weighted-sum defuzzifier".into())),
            d => {
                return Err(refuse(format!(
                    "the sampled defuzzifier `{}` (FCL fixes no sample count)",
                    crate::show::defuzzifier_text(d)
                )))
            }
        })
    };
    let method = method_of(ops.defuzzifier)?;
    let mut out = format!("FUNCTION_BLOCK {}\n\n", s.name);
    out.push_str("VAR_INPUT\n");
    for v in &s.inputs {
        let _ = writeln!(out, "    {} : REAL;", v.name);
    }
    out.push_str("END_VAR\n\nVAR_OUTPUT\n");
    for o in &s.outputs {
        let _ = writeln!(out, "    {} : REAL;", o.var.name);
    }
    out.push_str("END_VAR\n");
    for v in &s.inputs {
        let _ = write!(out, "\nFUZZIFY {}\n", v.name);
        variable_fcl(&mut out, v, &refuse)?;
        out.push_str("END_FUZZIFY\n");
    }
    let accu = match ops.aggregation {
        // COGS with MAX/BSUM equals the weighted average only when no singleton is
        // concluded twice; NSUM always does (see the module docs).
        _ if sugeno && (ops.aggregation == Aggregation::Sum || concludes_twice(s)) => "NSUM",
        Aggregation::Sum => "NSUM",
        Aggregation::ProbSum => "PROBOR",
        other => super::snorm_word(other).unwrap_or("BSUM"),
    };
    let accu_word = |a: Aggregation| match a {
        Aggregation::Sum => "NSUM",
        Aggregation::ProbSum => "PROBOR",
        other => super::snorm_word(other).unwrap_or("BSUM"),
    };
    for (i, o) in s.outputs.iter().enumerate() {
        let _ = write!(out, "\nDEFUZZIFY {}\n", o.var.name);
        variable_fcl(&mut out, &o.var, &refuse)?;
        if named {
            // As fuzzylite's FclExporter: each output's METHOD and ACCU in its DEFUZZIFY
            // block; a Sugeno output without an aggregation of its own gets none (the
            // activations add up: the plain weighted average).
            let own = s.output_ops(i);
            let _ = writeln!(out, "    METHOD : {};", method_of(own.defuzzifier)?);
            let accu = if o.is_sugeno() {
                own_accu(i)
            } else {
                Some(own.aggregation)
            };
            if let Some(a) = accu {
                // fuzzylite's word for the algebraic sum (its FclImporter has no PROBOR).
                let word = if a == Aggregation::ProbSum {
                    "ASUM"
                } else {
                    accu_word(a)
                };
                let _ = writeln!(out, "    ACCU : {word};");
            }
            let _ = writeln!(out, "    DEFAULT := {};", num(o.default));
            out.push_str("END_DEFUZZIFY\n");
            continue;
        }
        let _ = writeln!(out, "    METHOD : {method};");
        // With some output's own ACCU, every output's is in its block (NSUM: the sum).
        if grouping {
            let _ = writeln!(out, "    ACCU : {};", own_accu(i).map_or("NSUM", accu_word));
        }
        let _ = writeln!(out, "    DEFAULT := {};", num(o.default));
        out.push_str("END_DEFUZZIFY\n");
    }
    if named {
        blocks_fcl(s, &mut out).map_err(refuse)?;
        out.push_str("\nEND_FUNCTION_BLOCK\n");
        return Ok(out);
    }
    let and = super::tnorm_word(ops.and);
    let or = super::snorm_word(ops.or).ok_or_else(|| {
        refuse(format!(
            "`or = {}` (FCL's OR has no unbounded sum)",
            crate::norms::snorm(ops.or).fz
        ))
    })?;
    let act = super::tnorm_word(ops.implication);
    let accu = if grouping {
        String::new()
    } else {
        format!("    ACCU : {accu};\n")
    };
    let _ = write!(
        out,
        "\nRULEBLOCK rules\n    AND : {and};\n    OR : {or};\n    ACT : {act};\n{accu}\n"
    );
    rules_fcl(s, &s.rules, &mut out).map_err(refuse)?;
    out.push_str("END_RULEBLOCK\n\nEND_FUNCTION_BLOCK\n");
    Ok(out)
}

/// The `RULE` lines of `rules`, numbered from 1.
fn rules_fcl(s: &System, rules: &[Rule], out: &mut String) -> Result<(), String> {
    for (i, r) in rules.iter().enumerate() {
        let cond = condition_fcl(&r.antecedent, &s.inputs, true);
        // FCL parenthesises an AND inside an OR, which `.fz` need not: the print can nest
        // deeper than its source, and past the limit no importer reads it back.
        if crate::limits::check_nesting(&format!("IF {cond} THEN"), crate::limits::Syntax::Fcl).is_err() {
            return Err(format!(
                "rule {}: as FCL its condition nests deeper than the limit of {} levels",
                i + 1,
                crate::limits::MAX_NESTING
            ));
        }
        let cons: Vec<String> = r
            .consequents
            .iter()
            .map(|c| {
                let o = &s.outputs[c.output].var;
                format!("{} IS {}", o.name, o.terms[c.term].name)
            })
            .collect();
        let weight = if r.weight != 1.0 {
            format!(" WITH {}", num(r.weight))
        } else {
            String::new()
        };
        let _ = writeln!(out, "    RULE {} : IF {cond} THEN {}{weight};", i + 1, cons.join(", "));
    }
    Ok(())
}

/// A block's FCL name: its own, or for the rules outside any block the first of `rules`,
/// `rules_`, ... no block takes.
fn block_name<'s>(s: &'s System, b: &'s RuleBlock) -> &'s str {
    if !b.name.is_empty() {
        return &b.name;
    }
    let taken = |n: &str| s.blocks.iter().any(|b| b.name == n);
    ["rules", "rules_", "rules__"]
        .into_iter()
        .find(|n| !taken(n))
        .unwrap_or("rules___")
}

/// One `RULEBLOCK` per rule block, as fuzzylite's FclExporter writes them: its name, `AND`,
/// `OR`, `ACT` (the block's implication, else that of the Mamdani outputs it concludes
/// about, which must agree; none for a block about Sugeno outputs only), `ENABLED : FALSE`
/// for a disabled block (fuzzylite's FclImporter reads it), and its rules. The
/// accumulation is each output's (`ACCU` in its DEFUZZIFY block).
fn blocks_fcl(s: &System, out: &mut String) -> Result<(), String> {
    for b in &s.blocks {
        let name = block_name(s, b);
        let rules: &[Rule] = if b.enabled {
            s.rules.get(b.rules.clone()).unwrap_or(&[])
        } else {
            &b.disabled_rules
        };
        let mut imps = rules
            .iter()
            .flat_map(|r| r.consequents.iter())
            .filter(|c| !s.outputs[c.output].is_sugeno())
            .map(|c| s.output_ops(c.output).implication);
        let act = match b.implication {
            Some(i) => Some(i),
            None => {
                let first = imps.next();
                if imps.any(|i| Some(i) != first) {
                    return Err(format!(
                        "the rule block `{name}` (its outputs have different implications; FCL sets one ACT per rule block)"
                    ));
                }
                first
            }
        };
        let or = super::snorm_word(b.or).ok_or_else(|| {
            format!(
                "`or = {}` of rule block `{name}` (FCL's OR has no unbounded sum)",
                crate::norms::snorm(b.or).fz
            )
        })?;
        let _ = write!(out, "\nRULEBLOCK {name}\n");
        if !b.enabled {
            out.push_str("    ENABLED : FALSE;\n");
        }
        let _ = writeln!(out, "    AND : {};\n    OR : {or};", super::tnorm_word(b.and));
        if let Some(i) = act {
            let _ = writeln!(out, "    ACT : {};", super::tnorm_word(i));
        }
        out.push('\n');
        rules_fcl(s, rules, out)?;
        out.push_str("END_RULEBLOCK\n");
    }
    Ok(())
}

/// Whether some rule concludes the same (output, term) as an earlier one.
fn concludes_twice(s: &System) -> bool {
    let mut seen = std::collections::HashSet::new();
    s.rules
        .iter()
        .flat_map(|r| &r.consequents)
        .any(|c| !seen.insert((c.output, c.term)))
}

fn variable_fcl(out: &mut String, v: &Variable, refuse: &dyn Fn(String) -> ExportError) -> Result<(), ExportError> {
    let u = v.universe;
    let _ = writeln!(out, "    RANGE := ({} .. {});", num(u.lo), num(u.hi));
    for t in &v.terms {
        if let Shape::Function { formula, .. } = &t.shape {
            // fuzzylite's FclExporter's form (IEC 61131-7 has no such term).
            let text = crate::interop::function_text(formula, &t.name, &v.name).map_err(refuse)?;
            let _ = writeln!(out, "    TERM {} := Function {text};", t.name);
            continue;
        }
        let body = term_fcl(&t.shape, u)
            .ok_or_else(|| refuse(format!("the {} term `{}` of `{}`", t.shape.keyword(), t.name, v.name)))?;
        let _ = writeln!(out, "    TERM {} := {body};", t.name);
    }
    Ok(())
}

/// A term's FCL text, or `None` if FCL cannot express it: piecewise-linear shapes as point
/// lists, singletons and constants as bare values, smooth shapes with the table's FCL
/// shorthands.
fn term_fcl(shape: &Shape, u: Universe) -> Option<String> {
    let pts = |ps: &[(f64, f64)]| {
        ps.iter()
            .map(|(x, y)| format!("({}, {})", num(*x), num(*y)))
            .collect::<Vec<_>>()
            .join(" ")
    };
    Some(match *shape {
        Shape::Triangle { a, b, c } if a == b && a <= u.lo => pts(&[(b, 1.0), (c, 0.0)]),
        Shape::Triangle { a, b, c } if b == c && c >= u.hi => pts(&[(a, 0.0), (b, 1.0)]),
        Shape::Triangle { a, b, c } => pts(&[(a, 0.0), (b, 1.0), (c, 0.0)]),
        Shape::Trapezoid { a, b, c, d } => {
            let left = a == b && a <= u.lo;
            let right = c == d && d >= u.hi;
            match (left, right) {
                (true, true) => pts(&[(b, 1.0), (c, 1.0)]),
                (true, false) => pts(&[(b, 1.0), (c, 1.0), (d, 0.0)]),
                (false, true) => pts(&[(a, 0.0), (b, 1.0), (c, 1.0)]),
                (false, false) => pts(&[(a, 0.0), (b, 1.0), (c, 1.0), (d, 0.0)]),
            }
        }
        Shape::Points { ref points } => pts(points),
        Shape::Singleton { x } => num(x),
        Shape::Constant { c } => num(c),
        _ => {
            let fcl = shape.info().fcl?;
            let ps: Vec<String> = fcl.from_fz(&shape.params()).into_iter().map(num).collect();
            format!("{} {}", fcl.name, ps.join(" "))
        }
    })
}

fn condition_fcl(a: &Antecedent, inputs: &[Variable], top: bool) -> String {
    match a {
        // Refused before any rule is written (see `system`).
        Antecedent::Output { .. } => String::new(),
        Antecedent::Is { input, term } => {
            let v = &inputs[*input];
            format!("{} IS {}", v.name, v.terms[*term].name)
        }
        Antecedent::Not(inner) => match &**inner {
            Antecedent::Is { input, term } => {
                let v = &inputs[*input];
                format!("{} IS NOT {}", v.name, v.terms[*term].name)
            }
            inner @ Antecedent::Not(_) => format!("NOT {}", condition_fcl(inner, inputs, true)),
            other => format!("NOT ({})", condition_fcl(other, inputs, true)),
        },
        // Refused before any rule is written (see `system`).
        Antecedent::HedgeFunction(..) => String::new(),
        // Refused before (`has_hedges`); written as fuzzylite's FCL exporter would.
        Antecedent::Hedge(h, inner) => format!(
            "{} {}",
            crate::norms::hedge_name(*h),
            condition_fcl(inner, inputs, false)
        ),
        Antecedent::Any { input } => format!("{} IS any", inputs[*input].name),
        Antecedent::And(ps) => {
            let s = ps
                .iter()
                .map(|p| condition_fcl(p, inputs, false))
                .collect::<Vec<_>>()
                .join(" AND ");
            if top || ps.len() < 2 {
                s
            } else {
                format!("({s})")
            }
        }
        Antecedent::Or(ps) => {
            let s = ps
                .iter()
                .map(|p| condition_fcl(p, inputs, false))
                .collect::<Vec<_>>()
                .join(" OR ");
            if top || ps.len() < 2 {
                s
            } else {
                format!("({s})")
            }
        }
    }
}
