//! `fz trace`: what happens at one input point, as MATLAB's rule viewer shows it.
//!
//! Built on the interpreter's public API only ([`interpret::firing_strengths`],
//! [`interpret::implied_sets`], [`interpret::aggregated_set`], [`interpret::evaluate`] and
//! [`interpret::membership`]): each input's clipped value and memberships, every rule that
//! fires with its strength (weight included), per output the implied sets (term, shape,
//! strength), the operators, a sampled picture of the aggregated set, and the crisp value
//! with the defuzzifier that computed it (or the default, and why).

use crate::diagnostic::SourceFile;
use crate::interpret::{self, EvalError};
use crate::model::System;
use crate::show;
use std::fmt::Write;

/// Samples of the aggregated set listed per output.
pub const SAMPLES: usize = 101;

/// Everything `fz trace` shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The system's name.
    pub system: String,
    /// One entry per input.
    pub inputs: Vec<InputTrace>,
    /// The rules that fire (strength > 0), in rule order.
    pub rules: Vec<RuleTrace>,
    /// One entry per output.
    pub outputs: Vec<OutputTrace>,
    /// `and` and `or` as the file writes them.
    pub connectives: (String, String),
}

/// An input at the traced point.
#[derive(Debug, Clone, PartialEq)]
pub struct InputTrace {
    /// Its name.
    pub name: String,
    /// The value given.
    pub value: f64,
    /// The value used (clipped to the universe).
    pub clipped: f64,
    /// `(term, membership)` for every term.
    pub memberships: Vec<(String, f64)>,
}

/// A firing rule.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleTrace {
    /// Index in the system's rules.
    pub index: usize,
    /// Line in the source file.
    pub line: usize,
    /// The rule as text.
    pub text: String,
    /// Its weight.
    pub weight: f64,
    /// Its firing strength, weight included.
    pub strength: f64,
}

/// An output at the traced point.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputTrace {
    /// Its name.
    pub name: String,
    /// Universe `(lo, hi)`.
    pub universe: (f64, f64),
    /// The implied sets: term name, shape keyword, shape parameters, strength.
    pub implied: Vec<ImpliedTrace>,
    /// `implication`, `aggregation`, `defuzzifier` as the file writes them.
    pub operators: [(String, String); 3],
    /// The aggregated set at [`SAMPLES`] equally spaced points of the universe.
    pub aggregated: Vec<(f64, f64)>,
    /// The crisp value.
    pub value: f64,
    /// How it was obtained, in words.
    pub how: String,
}

/// One implied set.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpliedTrace {
    /// The term.
    pub term: String,
    /// Its shape keyword.
    pub shape: String,
    /// Its parameters, as the language writes them.
    pub params: Vec<f64>,
    /// What the language writes in its parentheses (the parameters, or a quoted formula).
    pub args: String,
    /// The strength it is implied with.
    pub strength: f64,
}

/// Trace `sys` at `inputs` (in the system's input order). `file` locates the rules.
pub fn trace(sys: &System, file: &SourceFile, inputs: &[f64]) -> Result<Trace, EvalError> {
    let strengths = interpret::firing_strengths(sys, inputs)?;
    let values = interpret::evaluate(sys, inputs)?;
    let any_nan = inputs.iter().any(|x| x.is_nan());
    let ins = sys
        .inputs
        .iter()
        .zip(inputs)
        .map(|(v, &x)| {
            let clipped = v.universe.clip(x);
            InputTrace {
                name: v.name.clone(),
                value: x,
                clipped,
                memberships: v
                    .terms
                    .iter()
                    .map(|t| {
                        let m = if any_nan {
                            0.0
                        } else {
                            interpret::membership(&t.shape, clipped)
                        };
                        (t.name.clone(), m)
                    })
                    .collect(),
            }
        })
        .collect();
    let rules = sys
        .rules
        .iter()
        .zip(&strengths)
        .enumerate()
        .filter(|(_, (_, &s))| s > 0.0)
        .map(|(index, (r, &strength))| RuleTrace {
            index,
            line: file.line_col(r.span.start).0,
            text: show::rule_text(sys, r),
            weight: r.weight,
            strength,
        })
        .collect();
    let settings = show::operator_settings(&sys.ops, &sys.norms);
    let setting = |key: &str| {
        settings
            .iter()
            .find(|(k, _)| *k == key)
            .map_or_else(String::new, |(_, v)| v.clone())
    };
    let mut outputs = Vec::new();
    for (o, out) in sys.outputs.iter().enumerate() {
        let sets = interpret::implied_sets(sys, o, inputs)?;
        let implied: Vec<ImpliedTrace> = sets
            .iter()
            .map(|s| {
                let t = &out.var.terms[s.term];
                ImpliedTrace {
                    term: t.name.clone(),
                    shape: t.shape.keyword().to_string(),
                    params: t.shape.params(),
                    args: t.shape.args_text(show::number),
                    strength: s.strength,
                }
            })
            .collect();
        let own = show::operator_settings(&sys.output_ops(o), &sys.norms);
        let own = |key: &str| {
            own.iter()
                .find(|(k, _)| *k == key)
                .map_or_else(String::new, |(_, v)| v.clone())
        };
        let defuzz = own("defuzzifier");
        let how = if any_nan {
            format!("an input is NaN: the default {}", show::number(out.default))
        } else if implied.is_empty() {
            format!("no rule fires: the default {}", show::number(out.default))
        } else if values[o] == out.default && !out.is_sugeno() && zero_area(sys, o, inputs)? {
            format!(
                "the aggregated set has zero area: the default {}",
                show::number(out.default)
            )
        } else {
            format!("{defuzz} of the aggregated set")
        };
        outputs.push(OutputTrace {
            name: out.var.name.clone(),
            universe: (out.var.universe.lo, out.var.universe.hi),
            implied,
            operators: [
                ("implication".into(), own("implication")),
                ("aggregation".into(), own("aggregation")),
                ("defuzzifier".into(), defuzz),
            ],
            aggregated: interpret::aggregated_set(sys, o, inputs, SAMPLES)?,
            value: values[o],
            how,
        });
    }
    Ok(Trace {
        system: sys.name.clone(),
        inputs: ins,
        rules,
        outputs,
        connectives: (setting("and"), setting("or")),
    })
}

fn zero_area(sys: &System, o: usize, inputs: &[f64]) -> Result<bool, EvalError> {
    Ok(interpret::aggregated_set(sys, o, inputs, SAMPLES)?
        .iter()
        .all(|&(_, m)| m == 0.0))
}

impl Trace {
    /// The trace as text, one section per stage.
    pub fn text(&self) -> String {
        let n = show::number;
        let mut s = String::new();
        let point: Vec<String> = self
            .inputs
            .iter()
            .map(|i| format!("{} = {}", i.name, n(i.value)))
            .collect();
        let _ = writeln!(s, "system {} at {}", self.system, point.join(", "));
        let _ = writeln!(s, "\ninputs (clipped to their universes), memberships > 0:");
        for i in &self.inputs {
            let ms: Vec<String> = i
                .memberships
                .iter()
                .filter(|(_, m)| *m > 0.0)
                .map(|(t, m)| format!("{t} {}", n(*m)))
                .collect();
            let clip = if i.clipped != i.value {
                format!(" (clipped to {})", n(i.clipped))
            } else {
                String::new()
            };
            let ms = if ms.is_empty() {
                "none".to_string()
            } else {
                ms.join(", ")
            };
            let _ = writeln!(s, "  {} = {}{clip}: {ms}", i.name, n(i.clipped));
        }
        let _ = writeln!(
            s,
            "\nrules that fire ({}; and = {}, or = {}, strength = weight x condition):",
            self.rules.len(),
            self.connectives.0,
            self.connectives.1
        );
        for r in &self.rules {
            let _ = writeln!(s, "  line {:>4}  {}  strength {}", r.line, r.text, n(r.strength));
        }
        for o in &self.outputs {
            let ops: Vec<String> = o.operators.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            let _ = writeln!(s, "\noutput {} ({}):", o.name, ops.join(", "));
            for i in &o.implied {
                let ps = if i.params.is_empty() {
                    i.args.clone()
                } else {
                    i.params.iter().map(|p| n(*p)).collect::<Vec<_>>().join(", ")
                };
                let _ = writeln!(
                    s,
                    "  implied: {} = {}({ps}) at strength {}",
                    i.term,
                    i.shape,
                    n(i.strength)
                );
            }
            let _ = writeln!(s, "  {} = {}  ({})", o.name, n(o.value), o.how);
        }
        s
    }

    /// The trace as JSON (for tools).
    #[cfg(feature = "cli")]
    pub fn json(&self) -> serde_json::Value {
        use serde_json::json;
        json!({
            "system": self.system,
            "inputs": self.inputs.iter().map(|i| json!({
                "name": i.name,
                "value": i.value,
                "clipped": i.clipped,
                "memberships": i.memberships.iter().map(|(t, m)| json!({"term": t, "membership": m})).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "rules": self.rules.iter().map(|r| json!({
                "index": r.index,
                "line": r.line,
                "text": r.text,
                "weight": r.weight,
                "strength": r.strength,
            })).collect::<Vec<_>>(),
            "outputs": self.outputs.iter().map(|o| json!({
                "name": o.name,
                "universe": [o.universe.0, o.universe.1],
                "implication": o.operators[0].1,
                "aggregation": o.operators[1].1,
                "defuzzifier": o.operators[2].1,
                "implied": o.implied.iter().map(|i| json!({
                    "term": i.term,
                    "shape": i.shape,
                    "params": i.params,
                    "strength": i.strength,
                })).collect::<Vec<_>>(),
                "aggregated": o.aggregated.iter().map(|(y, m)| [*y, *m]).collect::<Vec<_>>(),
                "value": o.value,
                "how": o.how,
            })).collect::<Vec<_>>(),
        })
    }
}
