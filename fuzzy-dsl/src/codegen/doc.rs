//! Doc comments of the generated items: the system as the `.fz` file states it.

use crate::model::*;
use crate::show::{number, rule_text, table_text};

/// At most this many single rules are quoted in the module docs.
const MAX_QUOTED_RULES: usize = 40;

fn var_line(v: &Variable) -> String {
    let terms: Vec<&str> = v.terms.iter().map(|t| t.name.as_str()).collect();
    format!(
        "`{}` in [{}, {}]: {}",
        v.name,
        number(v.universe.lo),
        number(v.universe.hi),
        terms.join(", ")
    )
}

/// The module docs: what the system is, its variables, operators and rules.
pub(crate) fn system_doc(sys: &System) -> String {
    let mut s = format!(
        " Fuzzy system `{}`, compiled from its `.fz` file by `fuzzy!`.\n\n",
        sys.name
    );
    s.push_str(" Inputs (the arguments of [`infer`], in order; clipped to their universe):\n\n");
    for v in &sys.inputs {
        s.push_str(&format!(" - {}\n", var_line(v)));
    }
    s.push_str("\n Outputs (the fields of [`Output`]):\n\n");
    for o in &sys.outputs {
        s.push_str(&format!(" - {}; default {}\n", var_line(&o.var), number(o.default)));
    }
    let mut ops: Vec<String> = crate::show::operator_settings(&sys.ops, &sys.norms)
        .iter()
        .map(|(key, value)| format!("{key} = {value}"))
        .collect();
    if sys.ops.activation != Activation::General {
        ops.push(format!(
            "activation = {}",
            crate::norms::activation_text(sys.ops.activation).0
        ));
    }
    s.push_str(&format!("\n Operators: {}.\n", ops.join(", ")));
    let strategy = if super::grid::Grid::detect(sys).is_some() {
        format!(
            "grid: the active terms of each input are located by comparisons, only the {} firing cells are evaluated",
            1usize << sys.inputs.len()
        )
    } else {
        "general: every rule is evaluated in straight-line code".to_string()
    };
    s.push_str(&format!("\n Generated strategy: {strategy}.\n"));
    for (i, t) in sys.tables.iter().enumerate() {
        s.push_str("\n ```text\n");
        for line in table_text(sys, i, t).lines() {
            s.push_str(&format!(" {}\n", line.strip_prefix("    ").unwrap_or(line)));
        }
        s.push_str(" ```\n");
    }
    let singles: Vec<&Rule> = sys.rules.iter().filter(|r| r.origin == RuleOrigin::Single).collect();
    if !singles.is_empty() {
        s.push_str(&format!(
            "\n {} single rule{}:\n\n ```text\n",
            singles.len(),
            if singles.len() == 1 { "" } else { "s" }
        ));
        for r in singles.iter().take(MAX_QUOTED_RULES) {
            s.push_str(&format!(" {}\n", rule_text(sys, r)));
        }
        if singles.len() > MAX_QUOTED_RULES {
            s.push_str(&format!(" ... and {} more\n", singles.len() - MAX_QUOTED_RULES));
        }
        s.push_str(" ```\n");
    }
    s
}

/// The docs of `infer`.
pub(crate) fn infer_doc(sys: &System) -> String {
    let args: Vec<String> = sys.inputs.iter().map(|v| format!("`{}`", v.name)).collect();
    let outs: Vec<String> = sys.outputs.iter().map(|o| format!("`{}`", o.var.name)).collect();
    format!(
        " Every output ({}) at the inputs {}.\n\n Inputs outside their universe are clipped to it; if any input is NaN every output is its default ([`DEFAULT`]).",
        outs.join(", "),
        args.join(", ")
    )
}
