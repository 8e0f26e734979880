//! The names of the T-norms and S-norms, in `.fz`, fuzzylite and MATLAB: the one table the
//! checker, the printer and the importers and exporters read.

use crate::model::{Activation, Aggregation, AndOp, Comparator, Norm, Operators};
use fuzzy_kernel::{Hedge, SNorm, TNorm};

/// One norm's names.
#[derive(Debug, Clone, Copy)]
pub struct Names<N> {
    /// The norm.
    pub norm: N,
    /// Its `.fz` name, as the printer writes it.
    pub fz: &'static str,
    /// Other spellings the checker accepts.
    pub aliases: &'static [&'static str],
    /// fuzzylite's class name (`.fll`).
    pub fuzzylite: &'static str,
    /// MATLAB's name (`.fis`), where MATLAB has the norm.
    pub matlab: Option<&'static str>,
}

const fn names<N>(
    norm: N,
    fz: &'static str,
    aliases: &'static [&'static str],
    fuzzylite: &'static str,
    matlab: Option<&'static str>,
) -> Names<N> {
    Names {
        norm,
        fz,
        aliases,
        fuzzylite,
        matlab,
    }
}

/// Every T-norm (`and`, `implication`).
pub const TNORMS: [Names<TNorm>; 7] = [
    names(TNorm::Min, "min", &["minimum"], "Minimum", Some("min")),
    names(
        TNorm::Product,
        "product",
        &["prod", "algebraic_product"],
        "AlgebraicProduct",
        Some("prod"),
    ),
    names(
        TNorm::BoundedDifference,
        "bounded_difference",
        &[],
        "BoundedDifference",
        None,
    ),
    names(TNorm::DrasticProduct, "drastic_product", &[], "DrasticProduct", None),
    names(TNorm::EinsteinProduct, "einstein_product", &[], "EinsteinProduct", None),
    names(TNorm::HamacherProduct, "hamacher_product", &[], "HamacherProduct", None),
    names(
        TNorm::NilpotentMin,
        "nilpotent_minimum",
        &["nilpotent_min"],
        "NilpotentMinimum",
        None,
    ),
];

/// Every S-norm (`or`, `aggregation`).
pub const SNORMS: [Names<SNorm>; 9] = [
    names(SNorm::Max, "max", &["maximum"], "Maximum", Some("max")),
    names(
        SNorm::ProbSum,
        "probor",
        &["probsum", "prob_sum", "algebraic_sum"],
        "AlgebraicSum",
        Some("probor"),
    ),
    names(SNorm::BoundedSum, "bounded_sum", &[], "BoundedSum", None),
    names(SNorm::DrasticSum, "drastic_sum", &[], "DrasticSum", None),
    names(SNorm::EinsteinSum, "einstein_sum", &[], "EinsteinSum", None),
    names(SNorm::HamacherSum, "hamacher_sum", &[], "HamacherSum", None),
    names(
        SNorm::NilpotentMax,
        "nilpotent_maximum",
        &["nilpotent_max"],
        "NilpotentMaximum",
        None,
    ),
    names(SNorm::NormalizedSum, "normalized_sum", &[], "NormalizedSum", None),
    names(SNorm::Sum, "sum", &["unbounded_sum"], "UnboundedSum", Some("sum")),
];

/// The `.fz` names of [`TNORMS`], in order (what completion offers for `and`, `implication`).
pub const TNORM_NAMES: [&str; TNORMS.len()] = {
    let mut names = [""; TNORMS.len()];
    let mut i = 0;
    while i < TNORMS.len() {
        names[i] = TNORMS[i].fz;
        i += 1;
    }
    names
};

/// The `.fz` names of [`SNORMS`], in order (for `or`, `aggregation`).
pub const SNORM_NAMES: [&str; SNORMS.len()] = {
    let mut names = [""; SNORMS.len()];
    let mut i = 0;
    while i < SNORMS.len() {
        names[i] = SNORMS[i].fz;
        i += 1;
    }
    names
};

fn find<N: Copy + PartialEq>(table: &'static [Names<N>], norm: N) -> &'static Names<N> {
    // Every variant has a row (the tests check it), so the first row is only a fallback.
    table.iter().find(|n| n.norm == norm).unwrap_or(&table[0])
}

/// The names of a T-norm formula (`and = function("...")`): `function` in `.fz`,
/// fuzzylite's `NormFunction` (which its FLL writes but cannot read back: the exporters
/// refuse formulas before they get here); `norm` is only a placeholder.
pub const TNORM_FUNCTION: Names<TNorm> = names(TNorm::Min, "function", &[], "NormFunction", None);

/// The names of an S-norm formula (see [`TNORM_FUNCTION`]).
pub const SNORM_FUNCTION: Names<SNorm> = names(SNorm::Max, "function", &[], "NormFunction", None);

/// The names of `t` ([`TNORM_FUNCTION`] for a formula).
pub fn tnorm(t: impl Into<Norm<TNorm>>) -> &'static Names<TNorm> {
    match t.into() {
        Norm::Named(t) => find(&TNORMS, t),
        Norm::Function(_) => &TNORM_FUNCTION,
    }
}

/// The names of `s` ([`SNORM_FUNCTION`] for a formula).
pub fn snorm(s: impl Into<Norm<SNorm>>) -> &'static Names<SNorm> {
    match s.into() {
        Norm::Named(s) => find(&SNORMS, s),
        Norm::Function(_) => &SNORM_FUNCTION,
    }
}

/// The T-norm called `name` in `.fz` (its name or an alias).
pub fn tnorm_named(name: &str) -> Option<TNorm> {
    TNORMS
        .iter()
        .find(|n| n.fz == name || n.aliases.contains(&name))
        .map(|n| n.norm)
}

/// The S-norm called `name` in `.fz` (its name or an alias).
pub fn snorm_named(name: &str) -> Option<SNorm> {
    SNORMS
        .iter()
        .find(|n| n.fz == name || n.aliases.contains(&name))
        .map(|n| n.norm)
}

/// The T-norm of fuzzylite class `name`.
pub fn tnorm_fuzzylite(name: &str) -> Option<TNorm> {
    TNORMS.iter().find(|n| n.fuzzylite == name).map(|n| n.norm)
}

/// The S-norm of fuzzylite class `name`.
pub fn snorm_fuzzylite(name: &str) -> Option<SNorm> {
    SNORMS.iter().find(|n| n.fuzzylite == name).map(|n| n.norm)
}

/// The `.fis` name of a norm: MATLAB's, else fuzzylite's (its `.fis` exporter writes the
/// `.fz` name, e.g. `AndMethod='einstein_product'`).
pub fn fis_name<N>(n: &Names<N>) -> &'static str {
    n.matlab.unwrap_or(n.fz)
}

/// `(.fis name, .fz name)` of every norm of `table`, for the `.fis` importer.
pub fn fis_choices<N>(table: &[Names<N>]) -> Vec<(&'static str, &'static str)> {
    table.iter().map(|n| (fis_name(n), n.fz)).collect()
}

/// Every `.fz` name of a T-norm, comma-separated, for messages.
pub fn tnorm_list() -> String {
    TNORMS.iter().map(|n| n.fz).collect::<Vec<_>>().join(", ")
}

/// Every `.fz` name of an S-norm, comma-separated, for messages.
pub fn snorm_list() -> String {
    SNORMS.iter().map(|n| n.fz).collect::<Vec<_>>().join(", ")
}

/// The De Morgan dual S-norm of a T-norm, `1 - T(1 - a, 1 - b)`.
pub fn dual_snorm(t: TNorm) -> SNorm {
    match t {
        TNorm::Min => SNorm::Max,
        TNorm::Product => SNorm::ProbSum,
        TNorm::BoundedDifference => SNorm::BoundedSum,
        TNorm::DrasticProduct => SNorm::DrasticSum,
        TNorm::EinsteinProduct => SNorm::EinsteinSum,
        TNorm::HamacherProduct => SNorm::HamacherSum,
        TNorm::NilpotentMin => SNorm::NilpotentMax,
    }
}

/// The De Morgan dual T-norm of an S-norm (`None` for the normalized and unbounded sums,
/// which are not duals of a T-norm).
pub fn dual_tnorm(s: SNorm) -> Option<TNorm> {
    TNORMS.iter().map(|n| n.norm).find(|&t| dual_snorm(t) == s)
}

/// Every activation method: `.fz` name, fuzzylite's class name, and how the arguments are
/// written (for messages).
pub const ACTIVATIONS: [(&str, &str, &str); 7] = [
    ("general", "General", ""),
    ("first", "First", "(N, T)"),
    ("last", "Last", "(N, T)"),
    ("highest", "Highest", "(N)"),
    ("lowest", "Lowest", "(N)"),
    ("proportional", "Proportional", ""),
    ("threshold", "Threshold", "(>= T)"),
];

/// The `.fz` name of a comparator.
pub fn comparator_text(c: Comparator) -> &'static str {
    match c {
        Comparator::Less => "<",
        Comparator::LessEqual => "<=",
        Comparator::Equal => "==",
        Comparator::NotEqual => "!=",
        Comparator::GreaterEqual => ">=",
        Comparator::Greater => ">",
    }
}

/// The activation as `.fz` writes it (`highest(2)`, `threshold(>= 0.5)`), and as fuzzylite
/// writes it (`Highest 2`, `Threshold >= 0.5`).
pub fn activation_text(a: Activation) -> (String, String) {
    let n = crate::show::number;
    match a {
        Activation::General => ("general".into(), "General".into()),
        Activation::Proportional => ("proportional".into(), "Proportional".into()),
        Activation::First { n: k, threshold } => (
            format!("first({k}, {})", n(threshold)),
            format!("First {k} {}", n(threshold)),
        ),
        Activation::Last { n: k, threshold } => (
            format!("last({k}, {})", n(threshold)),
            format!("Last {k} {}", n(threshold)),
        ),
        Activation::Highest { n: k } => (format!("highest({k})"), format!("Highest {k}")),
        Activation::Lowest { n: k } => (format!("lowest({k})"), format!("Lowest {k}")),
        Activation::Threshold { op, threshold } => {
            let c = comparator_text(op);
            (
                format!("threshold({c} {})", n(threshold)),
                format!("Threshold {c} {}", n(threshold)),
            )
        }
    }
}

/// Every hedge with its `.fz` name (fuzzylite's, lower case).
pub const HEDGES: [(Hedge, &str); 5] = [
    (Hedge::Not, "not"),
    (Hedge::Very, "very"),
    (Hedge::Somewhat, "somewhat"),
    (Hedge::Extremely, "extremely"),
    (Hedge::Seldom, "seldom"),
];

/// The hedge called `name`.
pub fn hedge_named(name: &str) -> Option<Hedge> {
    HEDGES.iter().find(|(_, n)| *n == name).map(|(h, _)| *h)
}

/// The name of `h`.
pub fn hedge_name(h: Hedge) -> &'static str {
    HEDGES.iter().find(|(g, _)| *g == h).map_or("not", |(_, n)| n)
}

/// Every hedge's name, comma-separated, for messages.
pub fn hedge_list() -> String {
    HEDGES.iter().map(|(_, n)| *n).collect::<Vec<_>>().join(", ")
}

/// The first setting of `ops` outside the classic operators (`min`/`product` AND and
/// implication; `max`/`sum`/`bounded_sum`/`probor` aggregation), as `(setting, .fz name)`;
/// `("and", "min")` when there is none.
pub fn unusual_operator(ops: &Operators) -> (&'static str, &'static str) {
    let classic_t = |t: AndOp| matches!(t, AndOp::Min | AndOp::Product);
    if !classic_t(ops.and) {
        return ("and", tnorm(ops.and).fz);
    }
    if !classic_t(ops.implication) {
        return ("implication", tnorm(ops.implication).fz);
    }
    if !matches!(
        ops.aggregation,
        Aggregation::Max | Aggregation::Sum | Aggregation::BoundedSum | Aggregation::ProbSum
    ) {
        return ("aggregation", snorm(ops.aggregation).fz);
    }
    if ops.activation != Activation::General {
        let name = ACTIVATIONS
            .iter()
            .find(|(n, _, _)| activation_text(ops.activation).0.starts_with(n))
            .map_or("general", |(n, _, _)| n);
        return ("activation", name);
    }
    ("and", "min")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_norm_has_one_row_and_distinct_names() {
        for (i, n) in TNORMS.iter().enumerate() {
            assert_eq!(tnorm(n.norm).fz, n.fz);
            assert_eq!(tnorm_named(n.fz), Some(n.norm));
            assert_eq!(tnorm_fuzzylite(n.fuzzylite), Some(n.norm));
            assert!(TNORMS[i + 1..].iter().all(|m| m.norm != n.norm));
        }
        for (i, n) in SNORMS.iter().enumerate() {
            assert_eq!(snorm(n.norm).fz, n.fz);
            assert_eq!(snorm_named(n.fz), Some(n.norm));
            assert_eq!(snorm_fuzzylite(n.fuzzylite), Some(n.norm));
            assert!(SNORMS[i + 1..].iter().all(|m| m.norm != n.norm));
        }
    }
}
