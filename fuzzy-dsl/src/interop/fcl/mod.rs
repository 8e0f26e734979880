//! IEC 61131-7 Fuzzy Control Language (`.fcl`) import and export.
//!
//! # Import
//!
//! The grammar is `fcl/fcl.pest`. [`parse`] turns a file into the parse tree of the equivalent
//! `.fz` file, every span pointing at the FCL text, and the ordinary checker does the rest;
//! so an unknown term in a rule is reported on the `.fcl` line with a caret, exactly as in a
//! `.fz` file.
//!
//! | FCL | `.fz` |
//! | --- | --- |
//! | `FUNCTION_BLOCK name ... END_FUNCTION_BLOCK` (several allowed) | one `system` each |
//! | `VAR_INPUT x : REAL; END_VAR`, `VAR_OUTPUT` | inputs and outputs, in declaration order; other types are refused |
//! | `FUZZIFY x ... END_FUZZIFY`, `DEFUZZIFY y ... END_DEFUZZIFY` | the variable's terms |
//! | `RANGE := (lo .. hi);` (jFuzzyLogic, fuzzylite) | the universe `in [lo, hi]` |
//! | no `RANGE` | the universe from the smallest to the largest x the terms mention: point-list x's, singleton values, `trian`/`trape` corners, and centre ± 3 widths (`sigma`, `a`, `1/|slope|`) of smooth shapes |
//! | `TERM t := (x1, y1) (x2, y2) ...;` | `triangle`/`trapezoid` when the points are exactly `(a,0)(b,1)(c,0)` / `(a,0)(b,1)(c,1)(d,0)` or a shoulder (`(b,1)(c,0)`, `(a,0)(b,1)`, `(a,1)(b,1)(c,0)`, ...) that is equal on the universe; anything else `points(x1, y1, x2, y2, ...)` (IEC semantics: linear between points, constant beyond the end points) |
//! | `TERM t := trian a b c;` `trape a b c d;` `gauss mean sigma;` `gbell a b mean;` `sigm slope center;` (jFuzzyLogic shorthands) | `triangle`, `trapezoid`, `gaussian`, `bell`, `sigmoid` |
//! | `gauss2 mean1 sigma1 mean2 sigma2;` `dsigm slope1 center1 slope2 center2;` (jFuzzyLogic), `psigm ...` (same order), `sshape a b;` `zshape a b;` `pishape a b c d;` | `gauss2`, `dsigmoid`, `psigmoid`, `s_shape`, `z_shape`, `pi_shape` (parameters in the `.fz` = MATLAB order) |
//! | fuzzylite's class names in fuzzylite's parameter order: `Triangle`, `Trapezoid`, `Gaussian`, `GaussianProduct`, `SShape`, `ZShape`, `PiShape` (same order), `Bell center width slope`, `Sigmoid inflection slope`, `SigmoidDifference`/`SigmoidProduct left rising falling right` | reordered into the `.fz` shapes |
//! | `TERM t := value;` | `singleton(value)` (for outputs: Sugeno singletons) |
//! | `METHOD : COG / COGS / COA / LM / RM / MM;` | `centroid` / `weighted_average` / `bisector` / `som` / `lom` / `mom` |
//! | `DEFAULT := x;` | `default x`; without it, the `.fz` default (middle of the universe) |
//! | `AND : MIN / PROD / BDIF;` `OR : MAX / ASUM / BSUM;` | `and = min / product / bounded_difference`, `or = max / probor / bounded_sum`; one given alone implies its De Morgan dual (MIN–MAX, PROD–ASUM, BDIF–BSUM, ...), as in jFuzzyLogic |
//! | fuzzylite's `AND`/`ACT : DPROD / EPROD / HPROD / NMIN;` `OR`/`ACCU : DSUM / ESUM / HSUM / NMAX;`, `OR : NSUM;` | `drastic_product`, `einstein_product`, `hamacher_product`, `nilpotent_minimum`; `drastic_sum`, `einstein_sum`, `hamacher_sum`, `nilpotent_maximum`; `or = normalized_sum` (fuzzylite's `NormalizedSum`, pairwise the bounded sum) |
//! | `ACT : MIN / PROD;` | `implication = min / product` |
//! | `ACCU : MAX / BSUM / NSUM;` (in `RULEBLOCK` per the standard, or in `DEFUZZIFY` as fuzzylite writes it; a block's applies to every output without its own, and the two must agree) | each output's aggregation: `aggregation = max / bounded_sum / sum` for the system when the Mamdani outputs agree, else `with aggregation = ...` per output; also jFuzzyLogic's `SUM` (`sum`) and `PROBOR` (`probor`). Written back the same; `aggregation = normalized_sum` is written `BSUM` (the same values), `or = sum` is refused (FCL's OR has no unbounded sum) |
//! | no `ACCU` | `MAX` (IEC 61131-7's default) on a Mamdani output; on a `COGS` output none, as fuzzylite's FclImporter leaves the aggregation unset: the activations add up, the plain weighted average (`sum` on a Tsukamoto output) |
//! | several `RULEBLOCK name ... END_RULEBLOCK`s, or one with `ENABLED : FALSE;` (fuzzylite's FclImporter reads it) | one rule block each, `rules name with and = ..., or = ..., implication = ... { ... }` (fuzzylite's `RuleBlock`s, as the FLL importer keeps them): its own `AND` and `OR` (the De Morgan dual of the one given alone), its `ACT` as the block's implication (none without `ACT`), `ENABLED : FALSE` as `disabled`; a block without a name, or named by a `.fz` keyword, is `blockN`. An output concluded by blocks of different `ACT` is an error at the later `ACT` (an output has one implication) |
//! | `ACT` of the one rule block | the implication of the Mamdani outputs its rules conclude (COGS outputs take none) |
//! | `WITH w` after the last conclusion | the rule's weight (jFuzzyLogic's and fuzzylite's reading; the same `WITH` on every conclusion is accepted too) |
//! | `RULE 1 : IF a IS x AND (b IS NOT y OR NOT c IS z) THEN o IS t, p IS u WITH w;` | `if ... then o is t, p is u with w` (`AND` binds tighter than `OR`; the block's name, the `RULE n :` label and the closing `;` may be left out, as fuzzylite does) |
//!
//! Why `NSUM` is exact: the normalised sum divides the summed sets by `max(1, height)`, a
//! constant for given inputs, and every defuzzifier here (COG, COA, LM, RM, MM, COGS) gives
//! the same value for a set and a positive multiple of it. For the same reason `COGS` equals
//! the plain weighted average when accumulation is `NSUM`/`SUM`, or when no singleton is
//! concluded by two rules; with `MAX`/`BSUM` (or another S-norm) and a singleton concluded
//! twice, the activations of each singleton are first combined by that norm, as pyfuzzylite
//! 8 groups them (`Aggregated.grouped_terms`): the output's own aggregation
//! ([`crate::model::System::sugeno_aggregation`]), placed only on such outputs.
//!
//! fuzzylite's FclExporter writes its own class names for shapes IEC 61131-7 lacks; they are
//! read in fuzzylite's parameter order, including the Sugeno terms `Linear c1 ... cn c0` and
//! `Constant c` (an output with one is a Sugeno output).
//!
//! `DEFAULT := NaN` (fuzzylite's "none") is read as no default (the middle of the range, as
//! FLL's `default: nan`), with a located warning.
//!
//! Refused with a located error saying what is not supported: other variable types, plain
//! `VAR` blocks, `OPTION` blocks, `DEFAULT := NC`, `AND : BDIF`, `OR : BSUM`, unknown
//! operators and methods, `COG` on singleton outputs (write `COGS`), an output whose own
//! `ACCU` differs from its rule blocks' (or rule blocks whose `ACCU` differ), different
//! weights for the conclusions of one rule, an output concluded by rule blocks of
//! different `ACT` (by the checker), `ENABLED : FALSE` on a variable, `ENABLED` other than
//! `TRUE`/`FALSE` on a rule block, `LOCK` other than `NONE`, unknown shapes. Everything
//! else the model cannot express is reported by the checker.
//!
//! Not meaningful for FCL: [`ImportOptions::native_sampling`] — the standard fixes no sample
//! count for its defuzzifiers, so the exact defuzzifiers are always used (tools such as
//! jFuzzyLogic discretise, so their results differ from the exact ones in the last digits).
//! Names are case-sensitive (IEC 61131-3 identifiers are not; FCL tools differ), and inputs
//! are clipped to their universe as in `.fz`.
//!
//! # Export
//!
//! [`export`] writes one `FUNCTION_BLOCK` per system: every variable with its `RANGE`,
//! triangles, trapezoids and point lists as point lists (shoulders on a universe bound as
//! two- or three-point lists), singletons and Sugeno constants as singletons with
//! `METHOD : COGS`, the output defaults as `DEFAULT`, the operators, and every rule (tables
//! expanded, one `RULE` per cell) with its weight as `WITH`, `or = probor` as `OR : ASUM`,
//! `aggregation = sum` as `ACCU : NSUM` (exact, see above) and `probor` as jFuzzyLogic's
//! `ACCU : PROBOR`. Smooth terms are written with the shorthands the importer reads
//! (`gauss`, `gbell`, `sigm`, `gauss2`, `dsigm`, `psigm`, `sshape`, `zshape`, `pishape`) —
//! common extensions (jFuzzyLogic, fuzzylite), not IEC. A Sugeno system with a singleton
//! concluded by two rules gets `ACCU : NSUM`, which keeps COGS equal to its weighted
//! average; one whose outputs group their terms' activations by their own aggregation
//! ([`crate::model::System::sugeno_aggregation`]) gets each output's `ACCU` in its
//! `DEFUZZIFY` block (`NSUM` for those without) and none in the `RULEBLOCK`. Other operators
//! of one output alone (hybrid systems, per-output implications) are refused.
//!
//! A system with named rule blocks is written as fuzzylite's FclExporter writes an engine
//! with several `RuleBlock`s: one `RULEBLOCK` per block, in order (the rules outside any
//! block as `RULEBLOCK rules`), each with its `AND`, `OR` and `ACT` (the block's
//! implication, else that of the Mamdani outputs it concludes about, which must agree; no
//! `ACT` for a block about Sugeno outputs only) and `ENABLED : FALSE;` when disabled; each
//! output's `METHOD` and `ACCU` in its `DEFUZZIFY` block (fuzzylite's place for the
//! aggregation, so outputs may differ in both; `ASUM` for `probor`, as fuzzylite writes it;
//! no `ACCU` on a Sugeno output without an aggregation of its own: its activations add up).
//! Refused there, by block name: an activation method other than `general` (FCL fires
//! every rule of a block; fuzzylite's FclImporter sets `General`), `or = sum`.
//!
//! Refused with an [`ExportError`]: linear Sugeno terms, the weighted sum, sampled
//! defuzzifiers such as `centroid(101, linspace)` (FCL has no sample count), and names that
//! are FCL keywords.

mod export;
mod import;

use super::{ExportError, ImportOptions};

pub use export::export;
pub use import::parse;
pub(super) use import::parse_warned;

/// The FCL word of a T-norm (`AND`, `ACT`): IEC 61131-7's `MIN`, `PROD`, `BDIF`, and
/// fuzzylite's `DPROD`, `EPROD`, `HPROD`, `NMIN`.
/// A formula (refused before any word is written) is fuzzylite's class name.
pub(crate) fn tnorm_word(t: impl Into<crate::model::Norm<fuzzy_kernel::TNorm>>) -> &'static str {
    use fuzzy_kernel::TNorm::*;
    let t = match t.into() {
        crate::model::Norm::Named(t) => t,
        crate::model::Norm::Function(_) => return "NormFunction",
    };
    match t {
        Min => "MIN",
        Product => "PROD",
        BoundedDifference => "BDIF",
        DrasticProduct => "DPROD",
        EinsteinProduct => "EPROD",
        HamacherProduct => "HPROD",
        NilpotentMin => "NMIN",
    }
}

/// The FCL word of an S-norm as an `OR` (and, but for the sum, as an `ACCU`): IEC's `MAX`,
/// `ASUM`, `BSUM` and fuzzylite's `DSUM`, `ESUM`, `HSUM`, `NMAX`. The normalized sum is
/// written `BSUM` (the same values on memberships in `[0, 1]`: fuzzylite's `NSUM` is not
/// IEC's, which this crate reads as the sum); the unbounded sum has no `OR` word.
pub(crate) fn snorm_word(s: impl Into<crate::model::Norm<fuzzy_kernel::SNorm>>) -> Option<&'static str> {
    use fuzzy_kernel::SNorm::*;
    let crate::model::Norm::Named(s) = s.into() else {
        return None;
    };
    Some(match s {
        Max => "MAX",
        ProbSum => "ASUM",
        BoundedSum | NormalizedSum => "BSUM",
        DrasticSum => "DSUM",
        EinsteinSum => "ESUM",
        HamacherSum => "HSUM",
        NilpotentMax => "NMAX",
        Sum => return None,
    })
}

/// The `.fz` name of the T-norm FCL calls `word` (upper case).
pub(crate) fn tnorm_of_word(word: &str) -> Option<&'static str> {
    crate::norms::TNORMS
        .iter()
        .find(|n| tnorm_word(n.norm) == word)
        .map(|n| n.fz)
}

/// The `.fz` name of the S-norm FCL calls `word` (upper case) as an `OR`.
pub(crate) fn snorm_of_word(word: &str) -> Option<&'static str> {
    crate::norms::SNORMS
        .iter()
        .find(|n| n.norm != fuzzy_kernel::SNorm::NormalizedSum && snorm_word(n.norm) == Some(word))
        .map(|n| n.fz)
}
