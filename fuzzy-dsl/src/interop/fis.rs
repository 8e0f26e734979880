//! MATLAB Fuzzy Logic Toolbox `.fis` files (the classic text format written by `writefis`).
//!
//! # Import
//!
//! [`parse`] reads the sections `[System]`, `[Input1]` ... `[InputN]`, `[Output1]` ...
//! `[OutputM]` and `[Rules]` into the parse tree of the equivalent `.fz` file, with every
//! span pointing at the `.fis` text, so the ordinary checker's diagnostics show the `.fis`
//! line with a caret. Keys may come in any order within a section and are matched
//! case-insensitively; `%` and `#` start comments (outside quotes); blank lines, extra
//! spaces, Windows line endings and a UTF-8 byte-order mark are accepted; numbers read like
//! `1`, `-0`, `.5`, `1e-3`, `+2`.
//!
//! | `.fis` | `.fz` |
//! | --- | --- |
//! | `Name='tipper'` | `system tipper` (name sanitised, see [`sanitize_name`]) |
//! | `Type='mamdani'` / `'sugeno'` | (Mamdani sets / Sugeno `constant`, `linear` outputs) |
//! | fuzzylite's `Type='tsukamoto'` | weighted `DefuzzMethod` on monotone output terms (`rampmf`, `sigmf`, `smf`, `zmf`, `concavemf`, `arcmf`); `AggMethod` groups each term's degrees, `ImpMethod` has no effect |
//! | fuzzylite's `Type='hybrid'` | Mamdani and Sugeno outputs side by side: each Mamdani output takes `ImpMethod`, `AggMethod` and (when of its kind) `DefuzzMethod` as its own `with ...` settings, each Sugeno output the weighted `DefuzzMethod` or else `weighted_average`; fuzzylite writes the first output's defuzzifier only, so the other kind takes its default with a located warning. Written back the same way, refused when the outputs' operators differ beyond that |
//! | `Version=...` | ignored |
//! | `NumInputs`, `NumOutputs`, `NumRules`, `NumMFs` | cross-checked against the sections, MF lines and rule lines; optional |
//! | `AndMethod='min'` / `'prod'` | `and = min` / `product` |
//! | `OrMethod='max'` / `'probor'` | `or = max` / `probor` |
//! | `ImpMethod='min'` / `'prod'` | `implication = min` / `product` (Mamdani only) |
//! | `AggMethod='max'` / `'sum'` / `'probor'` | `aggregation = max` / `sum` / `probor` (Mamdani only) |
//! | `DefuzzMethod='centroid'`, `bisector`, `mom`, `lom`, `som` | the same, exact — or with [`ImportOptions::native_sampling`] `centroid(101, linspace)` etc., MATLAB's 101 samples including both bounds |
//! | `DefuzzMethod='wtaver'` / `'wtsum'` | `weighted_average` / `weighted_sum` |
//! | `Range=[lo hi]` | `in [lo, hi]`; outputs get no `default`, so the checker's midpoint applies — MATLAB's value when no rule fires |
//! | `trimf [a b c]` | `triangle(a, b, c)` |
//! | `trapmf [a b c d]` | `trapezoid(a, b, c, d)` |
//! | `gaussmf [sigma c]` | `gaussian(c, sigma)` |
//! | `gauss2mf [sig1 c1 sig2 c2]` | `gauss2(c1, sig1, c2, sig2)` |
//! | `gbellmf [a b c]` | `bell(a, b, c)` |
//! | `sigmf [a c]` | `sigmoid(a, c)` |
//! | `dsigmf [a1 c1 a2 c2]` / `psigmf [...]` | `dsigmoid(a1, c1, a2, c2)` / `psigmoid(a1, c1, a2, c2)` |
//! | `pimf [a b c d]`, `smf [a b]`, `zmf [a b]` | `pi_shape(a, b, c, d)`, `s_shape(a, b)`, `z_shape(a, b)` |
//! | `linsmf [a b]` / `linzmf [a b]` | `points(a, 0, b, 1)` / `points(a, 1, b, 0)` |
//! | `discretemf [x1 y1 x2 y2 ...]` (fuzzylite's `.fis` dialect; MATLAB has no such type) | `points(x1, y1, x2, y2, ...)` |
//! | `constant [c]` / `linear [c1 ... cn c0]` | `constant(c)` / `linear(c1, ..., cn, c0)` |
//! | rule `1 -2, 3 0 (0.5) : 1` | `if in1 is T1 and in2 is not T2 then out1 is T3 with 0.5` |
//!
//! Rules are in index notation: one term index per input (0 = not tested, `-k` = NOT term
//! k), a comma, one per output (0 = no conclusion about that output), the weight in
//! parentheses, then `:` and the connective (1 = and, 2 = or). The older form without
//! punctuation, `i1 ... in o1 ... om weight connective`, is read as well. A rule testing a
//! single input becomes a plain test (the connective does not matter then).
//!
//! A Sugeno system's `ImpMethod` and `AggMethod` must be known names but are not carried
//! over: neither MATLAB nor the model uses them for Sugeno outputs.
//!
//! Known semantic differences that remain: inputs outside their range are clipped (as in
//! every `.fz` model); duplicate rules, which MATLAB lets fire twice, are refused by the
//! checker. (`mom` is the mean of the maximising set by length, as MATLAB averages all
//! maximising samples.)
//!
//! Refused with a located error, never approximated: other `Type`s (type-2 systems,
//! fuzzylite's `'inverse tsukamoto'` and the like), custom AND/OR/implication/aggregation/defuzzification functions, custom
//! or unknown MF types, keys the format above does not have (e.g. `DisN`, `DisT`), a
//! negated consequent (MATLAB's `output is not term` complements the set, which `.fz`
//! cannot say), a rule with every input index 0 (no condition) or every output index 0 (no
//! conclusion), fractional indices other than fuzzylite's hedge codes, count mismatches, and
//! numbering gaps.
//!
//! fuzzylite's exporter writes hedges as the fraction of a term index (`.01` seldom, `.05`
//! somewhat, `.2` very, `.3` extremely, `.4` very very, `.99` any; the sign is `not`): they
//! are read as those hedges, a conclusion's carried on to the next as fuzzylite reads them
//! ([`crate::ast::carry_conclusion_hedges`]). The AND/OR/implication/aggregation names
//! fuzzylite writes for the norms MATLAB lacks (`einstein_product`, ...) are read too.
//!
//! # Export
//!
//! [`export`] writes the model's only system ([`export_system`] writes any one system):
//! the reverse of the table above, plus `singleton(x)` as a Sugeno output → `constant [x]`.
//! A two-point `points` list of the `linsmf`/`linzmf` pattern is written as that MATLAB type,
//! any other as fuzzylite's `discretemf` (which MATLAB itself does not read).
//! It refuses (with an [`ExportError`]) a model with several systems, `bounded_sum`
//! aggregation, sampled defuzzifiers other than MATLAB's 101 linspace samples, singleton
//! input terms, and rules that are
//! not a flat `and` or `or` of (possibly negated) tests with at most one test per input
//! (tables are flat ands). Rules in `.fis` have no order of tests: re-importing writes each
//! rule's tests in input order, and rule tables come back as single rules.
//!
//! MATLAB has no per-output default. An output whose `default` is not the middle of its
//! range is written with a structured comment `% fz: default = X` in its section, which
//! [`parse`] reads back (so `.fz` → `.fis` → model is exact) and MATLAB ignores — MATLAB
//! itself returns the middle of the range when no rule fires. Names are written as they
//! are (model names are already identifiers).

mod export;
pub(crate) mod import;

pub(crate) use import::comment_start;

use super::{ExportError, ImportOptions};
use crate::ast;
use crate::diagnostic::{Diagnostic, SourceFile};
use crate::model::{Model, System};

/// Parse a FIS file into the parse tree of the equivalent `.fz` file.
pub fn parse(file: &SourceFile, options: ImportOptions) -> Result<ast::File, Vec<Diagnostic>> {
    import::parse(file, options)
}

/// `model` as FIS text: its one system (a `.fis` file holds exactly one).
pub fn export(model: &Model) -> Result<String, ExportError> {
    match model.systems.as_slice() {
        [only] => export_system(only),
        systems => Err(ExportError::Unsupported {
            format: "FIS",
            system: systems.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", "),
            what: format!(
                "{} systems in one file (a .fis file holds exactly one; export them one by one with `interop::fis::export_system`)",
                systems.len()
            ),
        }),
    }
}

/// One system as FIS text.
pub fn export_system(system: &System) -> Result<String, ExportError> {
    export::system(system)
}

/// A `.fis` name as a `.fz` identifier: every character other than an ASCII letter, digit
/// or `_` becomes `_` (so `'Service quality'` → `Service_quality`, `'food-1'` → `food_1`);
/// a leading digit gets a `_` in front (`'2nd'` → `_2nd`); a Rust keyword gets a `_`
/// appended (`'type'` → `type_`, `'_'` → `__`); an empty name is `__`. Names that clash after
/// this are reported by the checker as duplicates, at the `.fis` text.
pub fn sanitize_name(name: &str) -> String {
    let mut out: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' })
        .collect();
    if out.is_empty() {
        out.push('_');
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    if crate::keywords::is_rust(&out) {
        out.push('_');
    }
    out
}

/// MATLAB's sampling grid in the model and the parse tree.
mod sampling {
    use crate::ast;
    use crate::model::Sampling;

    /// Make a defuzzifier setting (whose argument is already 101) use the linspace grid.
    pub fn set_linspace(s: &mut ast::Setting) {
        s.grid = Some(ast::Ident {
            name: "linspace".to_string(),
            span: s.value.span,
        });
    }

    /// Whether `s` is MATLAB's grid (101 points including both bounds).
    pub fn is_matlab(s: Sampling) -> bool {
        s == Sampling::linspace(super::import::MATLAB_SAMPLES)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sanitises_names() {
        assert_eq!(sanitize_name("service"), "service");
        assert_eq!(sanitize_name("Service quality"), "Service_quality");
        assert_eq!(sanitize_name("food-1 (raw)"), "food_1__raw_");
        assert_eq!(sanitize_name("2nd"), "_2nd");
        assert_eq!(sanitize_name("type"), "type_");
        assert_eq!(sanitize_name(""), "__");
        assert_eq!(sanitize_name("_"), "__");
        assert_eq!(sanitize_name("très"), "tr_s");
    }
}
