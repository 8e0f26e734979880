//! IEC 61131-7 Fuzzy Control Language (`.fcl`) import and export.
//!
//! # Import
//!
//! The grammar is `fcl.pest`. [`parse`] turns a file into the parse tree of the equivalent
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
//! | `AND : MIN / PROD;` `OR : MAX / ASUM;` | `and = min / product`, `or = max / probor`; one given alone implies its De Morgan dual (MIN–MAX, PROD–ASUM), as in jFuzzyLogic |
//! | `ACT : MIN / PROD;` | `implication = min / product` |
//! | `ACCU : MAX / BSUM / NSUM;` (in `RULEBLOCK` per the standard, or in `DEFUZZIFY`) | `aggregation = max / bounded_sum / sum`; also jFuzzyLogic's `SUM` (`sum`) and `PROBOR` (`probor`) |
//! | `WITH w` after the last conclusion | the rule's weight (jFuzzyLogic's and fuzzylite's reading; the same `WITH` on every conclusion is accepted too) |
//! | `RULE 1 : IF a IS x AND (b IS NOT y OR NOT c IS z) THEN o IS t, p IS u WITH w;` | `if ... then o is t, p is u with w` (`AND` binds tighter than `OR`; several rule blocks are merged when their operators agree; the block's name, the `RULE n :` label and the closing `;` may be left out, as fuzzylite does) |
//!
//! Why `NSUM` is exact: the normalised sum divides the summed sets by `max(1, height)`, a
//! constant for given inputs, and every defuzzifier here (COG, COA, LM, RM, MM, COGS) gives
//! the same value for a set and a positive multiple of it. For the same reason `COGS` equals
//! the model's weighted average when accumulation is `NSUM`/`SUM`, or when no singleton is
//! concluded by two rules; with `MAX`/`BSUM` and a singleton concluded twice the result
//! would differ, so such a file is refused (located at the second conclusion).
//!
//! Refused with a located error saying what is not supported: other variable types, plain
//! `VAR` blocks, `OPTION` blocks, `DEFAULT := NC`, `DEFAULT := NaN` (fuzzylite's "none"), `AND : BDIF`, `OR : BSUM`, unknown
//! operators and methods, `COG` on singleton outputs (write `COGS`), different methods or
//! accumulations for the outputs of one block (the model has one per system), different
//! weights for the conclusions of one rule, rule blocks whose operators differ,
//! `ENABLED : FALSE`, `LOCK` other than `NONE`, unknown shapes. Everything else the model
//! cannot express is reported by the checker.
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
//! average. Refused with an [`ExportError`]: linear Sugeno terms, the weighted sum, sampled
//! defuzzifiers such as `centroid(101, linspace)` (FCL has no sample count), and names that
//! are FCL keywords.

use super::{ExportError, ImportOptions};
use crate::ast::{self, Condition, Ident, Item, Number, TermSet};
use crate::diagnostic::{Diagnostic, SourceFile};
use crate::model::*;
use pest::iterators::Pair;
use pest::Parser;
use std::collections::HashMap;
use std::fmt::Write;

#[derive(pest_derive::Parser)]
#[grammar = "interop/fcl.pest"]
struct FclParser;

type P<'i> = Pair<'i, Rule>;

/// Parse a FCL file into the parse tree of the equivalent `.fz` file.
///
/// `options` is ignored: see the [module docs](self).
pub fn parse(file: &SourceFile, options: ImportOptions) -> Result<ast::File, Vec<Diagnostic>> {
    crate::limits::check_nesting(file.text(), crate::limits::Syntax::Fcl).map_err(|d| vec![d])?;
    let _ = options;
    let mut pairs = FclParser::parse(Rule::file, file.text()).map_err(|e| vec![syntax_error(file, e)])?;
    let mut errors = Vec::new();
    let mut systems = Vec::new();
    if let Some(top) = pairs.next() {
        for fb in top.into_inner().filter(|p| p.as_rule() == Rule::function_block) {
            let mut b = Block::default();
            b.read(fb);
            let sys = b.system();
            errors.append(&mut b.errors);
            systems.push(sys);
        }
    }
    if systems.is_empty() && errors.is_empty() {
        let end = file.text().len();
        errors.push(
            Diagnostic::error("the file declares no function block", Span::new(end, end))
                .with_label("end of file")
                .with_hint("an FCL file holds `FUNCTION_BLOCK name ... END_FUNCTION_BLOCK` blocks"),
        );
    }
    if errors.is_empty() {
        Ok(ast::File { systems })
    } else {
        Err(errors)
    }
}

// ---- reading one function block ---------------------------------------------------------

fn span(p: &P) -> Span {
    Span::new(p.as_span().start(), p.as_span().end())
}

fn ident(p: &P) -> Ident {
    Ident {
        name: p.as_str().to_string(),
        span: span(p),
    }
}

fn number(p: &P) -> Number {
    Number {
        value: p.as_str().parse::<f64>().unwrap_or(f64::NAN),
        span: span(p),
    }
}

/// Children of `p` that carry meaning (keywords are dropped).
fn children<'i>(p: P<'i>) -> impl Iterator<Item = P<'i>> {
    p.into_inner().filter(|c| !is_keyword(c.as_rule()))
}

fn is_keyword(r: Rule) -> bool {
    matches!(
        r,
        Rule::semi
            | Rule::comma
            | Rule::colon
            | Rule::assign
            | Rule::lpar
            | Rule::rpar
            | Rule::dots
            | Rule::kw_function_block
            | Rule::kw_end_function_block
            | Rule::kw_var_input
            | Rule::kw_var_output
            | Rule::kw_var
            | Rule::kw_end_var
            | Rule::kw_fuzzify
            | Rule::kw_end_fuzzify
            | Rule::kw_defuzzify
            | Rule::kw_end_defuzzify
            | Rule::kw_ruleblock
            | Rule::kw_end_ruleblock
            | Rule::kw_option
            | Rule::kw_end_option
            | Rule::kw_term
            | Rule::kw_range
            | Rule::kw_method
            | Rule::kw_default
            | Rule::kw_accu
            | Rule::kw_lock
            | Rule::kw_enabled
            | Rule::kw_rule
            | Rule::kw_if
            | Rule::kw_then
            | Rule::kw_is
            | Rule::kw_and
            | Rule::kw_or
            | Rule::kw_with
    )
}

/// A term as written.
struct RawTerm {
    name: Ident,
    body: Body,
    span: Span,
}

enum Body {
    /// `(x, y) ...`, with the text of the list.
    Points(Vec<(Number, Number)>, Span),
    /// `name p1 p2 ...`, with the text of the parameters (or of the name when there are none).
    Shape(Ident, Vec<Number>, Span),
    /// `value`.
    Singleton(Number),
}

/// A `FUZZIFY` or `DEFUZZIFY` block.
#[derive(Default)]
struct VarBlock {
    name: Option<Ident>,
    span: Span,
    range: Option<(Number, Number, Span)>,
    terms: Vec<RawTerm>,
    method: Option<Ident>,
    default: Option<Number>,
    accu: Option<Ident>,
}

/// The operators of one `RULEBLOCK`, as written.
#[derive(Default)]
struct RuleBlock {
    name: Option<Ident>,
    and: Option<Ident>,
    or: Option<Ident>,
    act: Option<Ident>,
    accu: Option<Ident>,
    rules: Vec<ast::RuleDecl>,
}

#[derive(Default)]
struct Block {
    name: Option<Ident>,
    span: Span,
    inputs: Vec<Ident>,
    outputs: Vec<Ident>,
    fuzzify: Vec<VarBlock>,
    defuzzify: Vec<VarBlock>,
    rule_blocks: Vec<RuleBlock>,
    errors: Vec<Diagnostic>,
}

impl Block {
    fn error(&mut self, msg: impl Into<String>, span: Span, label: &str, hint: impl Into<String>) {
        self.errors
            .push(Diagnostic::error(msg, span).with_label(label).with_hint(hint));
    }

    fn read(&mut self, fb: P) {
        self.span = span(&fb);
        for c in children(fb) {
            match c.as_rule() {
                Rule::ident if self.name.is_none() => self.name = Some(ident(&c)),
                Rule::var_input => self.vars(c, false),
                Rule::var_output => self.vars(c, true),
                Rule::var_other => self.error(
                    "local variables (`VAR ... END_VAR`) are not supported",
                    keyword_span(&c),
                    "not supported",
                    "only VAR_INPUT and VAR_OUTPUT variables of type REAL can be imported",
                ),
                Rule::option_block => self.error(
                    "`OPTION` blocks are not supported",
                    keyword_span(&c),
                    "not supported",
                    "remove the OPTION block; its contents are implementation-specific",
                ),
                Rule::fuzzify => {
                    let v = self.var_block(c);
                    self.fuzzify.push(v);
                }
                Rule::defuzzify => {
                    let v = self.var_block(c);
                    self.defuzzify.push(v);
                }
                Rule::rule_block => {
                    let rb = self.rule_block(c);
                    self.rule_blocks.push(rb);
                }
                _ => {}
            }
        }
    }

    fn vars(&mut self, p: P, output: bool) {
        for line in children(p) {
            let mut it = children(line);
            let (Some(name), Some(ty)) = (it.next(), it.next()) else {
                continue;
            };
            if !ty.as_str().eq_ignore_ascii_case("REAL") {
                self.error(
                    format!("variables of type `{}` are not supported", ty.as_str()),
                    span(&ty),
                    "not supported",
                    "fuzzy inputs and outputs are declared as `NAME : REAL;`",
                );
            }
            if let Some(init) = it.next() {
                self.error(
                    "initial values of variables are not supported",
                    span(&init),
                    "not supported",
                    "remove `:= value`; give an output's value when no rule fires with `DEFAULT := value;` in its DEFUZZIFY block",
                );
            }
            let id = ident(&name);
            if output {
                self.outputs.push(id);
            } else {
                self.inputs.push(id);
            }
        }
    }

    fn var_block(&mut self, p: P) -> VarBlock {
        let mut v = VarBlock {
            span: span(&p),
            ..VarBlock::default()
        };
        for c in children(p) {
            match c.as_rule() {
                Rule::ident => v.name = Some(ident(&c)),
                Rule::range_def => {
                    let sp = span(&c);
                    let nums: Vec<Number> = children(c).map(|n| number(&n)).collect();
                    if let [lo, hi] = nums[..] {
                        if v.range.is_some() {
                            self.error(
                                "`RANGE` is given twice",
                                sp,
                                "second RANGE",
                                "give one RANGE per variable",
                            );
                        }
                        v.range = Some((lo, hi, sp));
                    }
                }
                Rule::term_def => v.terms.push(raw_term(c)),
                Rule::method_def => {
                    if let Some(n) = children(c).next() {
                        v.method = Some(ident(&n));
                    }
                }
                Rule::accu_def => {
                    if let Some(n) = children(c).next() {
                        v.accu = Some(ident(&n));
                    }
                }
                Rule::default_def => {
                    let Some(n) = c
                        .into_inner()
                        .find(|x| matches!(x.as_rule(), Rule::kw_nc | Rule::kw_nan | Rule::number))
                    else {
                        continue;
                    };
                    if n.as_rule() == Rule::kw_nc {
                        self.error(
                            "`DEFAULT := NC` (no change) is not supported",
                            span(&n),
                            "not supported",
                            "the model has no memory of the previous output; give a number, e.g. `DEFAULT := 0;`",
                        );
                    } else if n.as_rule() == Rule::kw_nan {
                        self.error(
                            "`DEFAULT := NaN` (no default) is not supported",
                            span(&n),
                            "not supported",
                            "the model gives a number when no rule fires; write one, e.g. `DEFAULT := 0;`",
                        );
                    } else {
                        v.default = Some(number(&n));
                    }
                }
                Rule::lock_def => {
                    if let Some(n) = children(c).next() {
                        if !n.as_str().eq_ignore_ascii_case("NONE") {
                            self.error(
                                format!("`LOCK : {}` is not supported", n.as_str()),
                                span(&n),
                                "not supported",
                                "the model does not limit outputs beyond their universe; remove the LOCK line",
                            );
                        }
                    }
                }
                Rule::enabled_def => {
                    if let Some(n) = children(c).next() {
                        if !n.as_str().eq_ignore_ascii_case("TRUE") {
                            self.error(
                                format!("`ENABLED : {}` is not supported", n.as_str()),
                                span(&n),
                                "not supported",
                                "every imported variable is enabled; remove the variable or the ENABLED line",
                            );
                        }
                    }
                }
                _ => {}
            }
        }
        v
    }

    fn rule_block(&mut self, p: P) -> RuleBlock {
        let mut rb = RuleBlock::default();
        for c in children(p) {
            match c.as_rule() {
                Rule::ident => rb.name = Some(ident(&c)),
                Rule::operator_def => {
                    let mut it = children(c);
                    let (Some(key), Some(val)) = (it.next(), it.next()) else {
                        continue;
                    };
                    let key_text = key.as_str().to_ascii_uppercase();
                    let slot = match key_text.as_str() {
                        "AND" => &mut rb.and,
                        "OR" => &mut rb.or,
                        "ACT" => &mut rb.act,
                        _ => &mut rb.accu,
                    };
                    if slot.is_some() {
                        self.error(
                            format!("`{key_text}` is given twice in one rule block"),
                            span(&key),
                            "given again",
                            "give each operator once per RULEBLOCK",
                        );
                    }
                    *slot = Some(ident(&val));
                }
                Rule::rule => {
                    let r = self.rule(c);
                    rb.rules.push(r);
                }
                _ => {}
            }
        }
        rb
    }

    fn rule(&mut self, p: P) -> ast::RuleDecl {
        let sp = span(&p);
        let mut condition = Condition::And(Vec::new());
        let mut consequents = Vec::new();
        let mut weights: Vec<Option<Number>> = Vec::new();
        for c in children(p) {
            match c.as_rule() {
                Rule::disjunction => condition = disjunction(c),
                Rule::conclusion => {
                    let mut var = None;
                    let mut term = None;
                    let mut weight = None;
                    for x in children(c) {
                        match x.as_rule() {
                            Rule::ident if var.is_none() => var = Some(ident(&x)),
                            Rule::ident => term = Some(ident(&x)),
                            Rule::weight => weight = children(x).next().map(|n| number(&n)),
                            _ => {}
                        }
                    }
                    if let (Some(v), Some(t)) = (var, term) {
                        consequents.push((v, t));
                        weights.push(weight);
                    }
                }
                _ => {}
            }
        }
        // The model has one weight per rule. A single `WITH` after the last conclusion is
        // the rule's weight (as jFuzzyLogic and fuzzylite read it); otherwise every
        // conclusion must carry the same one.
        let given: Vec<Number> = weights.iter().flatten().copied().collect();
        let weight = given.first().copied();
        let last_only = given.len() == 1 && weights.last().is_some_and(Option::is_some);
        let all_same = given.len() == weights.len() && given.iter().all(|w| w.value == given[0].value);
        if !(given.is_empty() || last_only || all_same) {
            let at = given
                .iter()
                .find(|w| w.value != given[0].value)
                .unwrap_or(&given[0])
                .span;
            self.error(
                "different weights for the conclusions of one rule are not supported",
                at,
                "not supported",
                "the model has one weight per rule: split the rule, or write one `WITH` at its end",
            );
        }
        ast::RuleDecl {
            condition,
            consequents,
            weight,
            span: sp,
        }
    }

    // ---- building the system ------------------------------------------------------------

    fn system(&mut self) -> ast::SystemDecl {
        let name = self.name.clone().unwrap_or(Ident {
            name: String::new(),
            span: self.span,
        });
        let mut items = Vec::new();
        let fuzzify = std::mem::take(&mut self.fuzzify);
        let defuzzify = std::mem::take(&mut self.defuzzify);
        self.unique_blocks(&fuzzify, &defuzzify);
        let inputs = self.inputs.clone();
        let outputs = self.outputs.clone();
        for (decls, blocks, output) in [(&inputs, &fuzzify, false), (&outputs, &defuzzify, true)] {
            for id in decls.iter() {
                let Some(b) = blocks
                    .iter()
                    .find(|b| b.name.as_ref().is_some_and(|n| n.name == id.name))
                else {
                    let (kind, block) = if output {
                        ("output", "DEFUZZIFY")
                    } else {
                        ("input", "FUZZIFY")
                    };
                    self.error(
                        format!("{kind} `{}` has no {block} block", id.name),
                        id.span,
                        "declared here",
                        format!("give its terms in `{block} {} ... END_{block}`", id.name),
                    );
                    continue;
                };
                let decl = self.var_decl(id, b, output);
                items.push(if output { Item::Output(decl) } else { Item::Input(decl) });
            }
        }
        let sugeno = defuzzify
            .iter()
            .any(|b| b.terms.iter().any(|t| matches!(t.body, Body::Singleton(_))));
        let rule_blocks = std::mem::take(&mut self.rule_blocks);
        items.extend(self.operators(&rule_blocks, &defuzzify, sugeno, name.span));
        for rb in rule_blocks {
            items.extend(rb.rules.into_iter().map(Item::Rule));
        }
        ast::SystemDecl {
            name,
            items,
            span: self.span,
        }
    }

    /// Every FUZZIFY/DEFUZZIFY block names a declared variable of the right kind, once.
    fn unique_blocks(&mut self, fuzzify: &[VarBlock], defuzzify: &[VarBlock]) {
        let mut seen: HashMap<String, Span> = HashMap::new();
        for (blocks, kind, own, other, other_kind) in [
            (
                fuzzify,
                "FUZZIFY",
                &self.inputs.clone(),
                &self.outputs.clone(),
                "VAR_OUTPUT",
            ),
            (
                defuzzify,
                "DEFUZZIFY",
                &self.outputs.clone(),
                &self.inputs.clone(),
                "VAR_INPUT",
            ),
        ] {
            for b in blocks {
                let Some(n) = &b.name else { continue };
                if let Some(first) = seen.insert(n.name.clone(), n.span) {
                    let _ = first;
                    self.error(
                        format!("`{}` is fuzzified or defuzzified twice", n.name),
                        n.span,
                        "second block",
                        "give each variable's terms in one block",
                    );
                } else if !own.iter().any(|v| v.name == n.name) {
                    let (msg, hint) = if other.iter().any(|v| v.name == n.name) {
                        (
                            format!("`{}` is declared in {other_kind}, not fuzzified here", n.name),
                            format!(
                                "inputs take FUZZIFY blocks, outputs DEFUZZIFY blocks; `{kind}` does not fit `{}`",
                                n.name
                            ),
                        )
                    } else {
                        (
                            format!("`{kind} {}` names an undeclared variable", n.name),
                            format!(
                                "declare it first: `{} {} : REAL; END_VAR`",
                                if kind == "FUZZIFY" { "VAR_INPUT" } else { "VAR_OUTPUT" },
                                n.name
                            ),
                        )
                    };
                    self.error(msg, n.span, "not declared here", hint);
                }
            }
        }
    }

    fn var_decl(&mut self, id: &Ident, b: &VarBlock, output: bool) -> ast::VarDecl {
        let block_name_span = b.name.as_ref().map_or(b.span, |n| n.span);
        let (lo, hi, universe_span) = match b.range {
            Some((lo, hi, sp)) => (lo, hi, sp),
            None => {
                let (lo, hi) = derived_universe(&b.terms);
                let at = |value| Number {
                    value,
                    span: block_name_span,
                };
                (at(lo), at(hi), block_name_span)
            }
        };
        let terms = b
            .terms
            .iter()
            .filter_map(|t| self.term(t, lo.value, hi.value))
            .collect();
        if !output {
            for (what, item) in [("METHOD", &b.method), ("ACCU", &b.accu)] {
                if let Some(i) = item {
                    self.error(
                        format!("`{what}` belongs in a DEFUZZIFY block"),
                        i.span,
                        "input block",
                        "inputs are fuzzified; methods and accumulation are for outputs",
                    );
                }
            }
        }
        ast::VarDecl {
            name: id.clone(),
            lo,
            hi,
            universe_span,
            default: if output { b.default } else { None },
            terms: TermSet::Explicit(terms),
            span: b.span,
        }
    }

    fn term(&mut self, t: &RawTerm, lo: f64, hi: f64) -> Option<ast::TermDecl> {
        let (keyword, params, params_span, shape_span) = match &t.body {
            Body::Singleton(n) => ("singleton", vec![*n], n.span, n.span),
            Body::Points(pts, sp) => {
                let (k, ps) = point_shape(pts, lo, hi, *sp);
                (k, ps, *sp, *sp)
            }
            Body::Shape(name, ps, sp) => {
                let Some((k, order)) = shape_spec(&name.name) else {
                    self.error(
                        format!("the shape `{}` is not supported", name.name),
                        name.span,
                        "not supported",
                        "supported: point lists `(x, y) ...`, singletons `TERM t := value;`, trian, trape, gauss, gbell, sigm, gauss2, dsigm, psigm, sshape, zshape, pishape, and fuzzylite's Triangle, Trapezoid, Gaussian, Bell, Sigmoid, GaussianProduct, SigmoidDifference, SigmoidProduct, SShape, ZShape, PiShape",
                    );
                    return None;
                };
                (k, reorder(ps, order), *sp, name.span)
            }
        };
        Some(ast::TermDecl {
            name: t.name.clone(),
            shape: Ident {
                name: keyword.to_string(),
                span: shape_span,
            },
            params,
            params_span,
            span: t.span,
        })
    }

    /// The system's operator settings: the rule blocks' operators (which must agree), the
    /// outputs' methods and accumulations (which must agree too).
    fn operators(&mut self, blocks: &[RuleBlock], outs: &[VarBlock], sugeno: bool, at: Span) -> Vec<Item> {
        let mut items = Vec::new();
        // (fz key, value, span) per block, effective values with duals and defaults applied.
        let mut chosen: Vec<(&'static str, &'static str, Span, String)> = Vec::new();
        let mut accu_seen: Option<(Ident, &'static str)> = None;
        for rb in blocks {
            let here = rb.name.as_ref().map_or(at, |n| n.span);
            let and = rb.and.as_ref().and_then(|v| self.op(OpKind::And, v));
            let or = rb.or.as_ref().and_then(|v| self.op(OpKind::Or, v));
            let act = rb.act.as_ref().and_then(|v| self.op(OpKind::Act, v));
            let accu = rb.accu.as_ref().and_then(|v| self.op(OpKind::Accu, v));
            let dual = |v: &str| match v {
                "min" => "max",
                "max" => "min",
                "product" => "probor",
                _ => "product",
            };
            let sp = |o: &Option<Ident>| o.as_ref().map_or(here, |i| i.span);
            let eff_and = and.or_else(|| or.map(dual)).unwrap_or("min");
            let eff_or = or.or_else(|| and.map(dual)).unwrap_or("max");
            let entries = [
                (
                    "and",
                    eff_and,
                    if rb.and.is_some() { sp(&rb.and) } else { sp(&rb.or) },
                    "AND",
                ),
                (
                    "or",
                    eff_or,
                    if rb.or.is_some() { sp(&rb.or) } else { sp(&rb.and) },
                    "OR",
                ),
                ("implication", act.unwrap_or("min"), sp(&rb.act), "ACT"),
            ];
            for (key, value, span, fcl) in entries {
                match chosen.iter().find(|c| c.0 == key) {
                    Some(first) if first.1 != value => {
                        let (first_value, first_fcl) = (first.1, first.3.clone());
                        self.error(
                            format!("rule blocks with different `{fcl}` operators are not supported"),
                            span,
                            format!("`{value}` here").as_str(),
                            format!(
                                "an earlier rule block uses `{first_value}` ({first_fcl}); the model has one operator per function block"
                            ),
                        );
                    }
                    Some(_) => {}
                    None => chosen.push((key, value, span, fcl.to_string())),
                }
            }
            if let (Some(id), Some(v)) = (&rb.accu, accu) {
                self.same_accu(&mut accu_seen, id, v);
            }
        }
        for b in outs {
            if let Some(id) = &b.accu {
                if let Some(v) = self.op(OpKind::Accu, id) {
                    self.same_accu(&mut accu_seen, id, v);
                }
            }
        }
        for (key, value, span, _) in &chosen {
            items.push(setting(key, value, *span));
        }
        if !chosen.iter().any(|c| c.0 == "and") {
            items.push(setting("and", "min", at));
            items.push(setting("or", "max", at));
            items.push(setting("implication", "min", at));
        }
        let accu = accu_seen.as_ref().map_or("max", |a| a.1);
        items.push(setting(
            "aggregation",
            accu,
            accu_seen.as_ref().map_or(at, |a| a.0.span),
        ));
        // One defuzzifier for every output.
        let mut method: Option<(Ident, &'static str)> = None;
        for b in outs {
            let Some(m) = &b.method else { continue };
            let Some(d) = self.method(m, b) else { continue };
            match &method {
                Some((first, fd)) if *fd != d => {
                    let first_text = first.name.clone();
                    self.error(
                        "different defuzzification methods for the outputs of one block are not supported",
                        m.span,
                        "differs",
                        format!(
                            "an earlier output uses `METHOD : {first_text}`; the model has one defuzzifier per system"
                        ),
                    );
                }
                Some(_) => {}
                None => method = Some((m.clone(), d)),
            }
        }
        if let Some((m, d)) = &method {
            items.push(setting("defuzzifier", d, m.span));
        }
        if sugeno && !matches!(accu, "sum") {
            self.singletons_once(
                blocks,
                outs,
                accu_seen.as_ref().map(|a| a.0.name.as_str()).unwrap_or("MAX"),
            );
        }
        items
    }

    fn same_accu(&mut self, seen: &mut Option<(Ident, &'static str)>, id: &Ident, v: &'static str) {
        match seen {
            Some((first, fv)) if *fv != v => {
                let first_text = first.name.clone();
                self.error(
                    "different accumulation methods in one block are not supported",
                    id.span,
                    "differs",
                    format!("`ACCU : {first_text}` is given earlier; the model has one accumulation per system"),
                );
            }
            Some(_) => {}
            None => *seen = Some((id.clone(), v)),
        }
    }

    /// With COGS and an accumulation other than (N)SUM, each singleton may be concluded by
    /// one rule only (see the module docs).
    fn singletons_once(&mut self, blocks: &[RuleBlock], outs: &[VarBlock], accu: &str) {
        let singleton_outputs: Vec<&str> = outs
            .iter()
            .filter(|b| b.terms.iter().all(|t| matches!(t.body, Body::Singleton(_))))
            .filter_map(|b| b.name.as_ref().map(|n| n.name.as_str()))
            .collect();
        let mut seen: HashMap<(String, String), Span> = HashMap::new();
        let mut errors = Vec::new();
        for r in blocks.iter().flat_map(|b| &b.rules) {
            for (v, t) in &r.consequents {
                if !singleton_outputs.contains(&v.name.as_str()) {
                    continue;
                }
                if seen.insert((v.name.clone(), t.name.clone()), t.span).is_some() {
                    errors.push((v.name.clone(), t.name.clone(), t.span));
                }
            }
        }
        for (v, t, sp) in errors {
            self.error(
                format!("with `ACCU : {accu}`, two rules concluding `{v} IS {t}` are not supported"),
                sp,
                "concluded again",
                format!(
                    "COGS would combine them by {accu}, the model's weighted average adds them; use `ACCU : NSUM;` (exact) or merge the rules"
                ),
            );
        }
    }

    fn op(&mut self, kind: OpKind, v: &Ident) -> Option<&'static str> {
        let upper = v.name.to_ascii_uppercase();
        let (key, found, known, supported) = match kind {
            OpKind::And => (
                "AND",
                match upper.as_str() {
                    "MIN" => Some("min"),
                    "PROD" => Some("product"),
                    _ => None,
                },
                &[("BDIF", "the bounded difference")][..],
                "MIN or PROD",
            ),
            OpKind::Or => (
                "OR",
                match upper.as_str() {
                    "MAX" => Some("max"),
                    "ASUM" => Some("probor"),
                    _ => None,
                },
                &[("BSUM", "the bounded sum")][..],
                "MAX or ASUM",
            ),
            OpKind::Act => (
                "ACT",
                match upper.as_str() {
                    "MIN" => Some("min"),
                    "PROD" => Some("product"),
                    _ => None,
                },
                &[][..],
                "MIN or PROD",
            ),
            OpKind::Accu => (
                "ACCU",
                match upper.as_str() {
                    "MAX" => Some("max"),
                    "BSUM" => Some("bounded_sum"),
                    "NSUM" | "SUM" => Some("sum"),
                    "PROBOR" => Some("probor"),
                    _ => None,
                },
                &[][..],
                "MAX, BSUM, NSUM (or jFuzzyLogic's SUM, PROBOR)",
            ),
        };
        if found.is_some() {
            return found;
        }
        let msg = match known.iter().find(|(k, _)| *k == upper) {
            Some((k, what)) => format!("`{key} : {k}` ({what}) is not supported"),
            None => format!("the {key} operator `{}` is not supported", v.name),
        };
        self.error(msg, v.span, "not supported", format!("`{key}` takes {supported}"));
        None
    }

    fn method(&mut self, m: &Ident, b: &VarBlock) -> Option<&'static str> {
        let upper = m.name.to_ascii_uppercase();
        let singletons = !b.terms.is_empty() && b.terms.iter().all(|t| matches!(t.body, Body::Singleton(_)));
        let d = match upper.as_str() {
            "COG" => "centroid",
            "COGS" => "weighted_average",
            "COA" => "bisector",
            "LM" => "som",
            "RM" => "lom",
            "MM" => "mom",
            _ => {
                self.error(
                    format!("the defuzzification method `{}` is not supported", m.name),
                    m.span,
                    "not supported",
                    "METHOD takes COG, COGS, COA, LM, RM or MM",
                );
                return None;
            }
        };
        if singletons && d != "weighted_average" {
            self.error(
                format!("`METHOD : {}` on singleton terms is not supported", m.name),
                m.span,
                "singleton output",
                "the centre of gravity of singletons is `METHOD : COGS;`",
            );
            return None;
        }
        Some(d)
    }
}

#[derive(Clone, Copy)]
enum OpKind {
    And,
    Or,
    Act,
    Accu,
}

fn setting(key: &str, value: &str, span: Span) -> Item {
    Item::Setting(ast::Setting {
        key: Ident {
            name: key.to_string(),
            span,
        },
        value: Ident {
            name: value.to_string(),
            span,
        },
        arg: None,
        grid: None,
        span,
    })
}

/// The span of a block's opening keyword.
fn keyword_span(p: &P) -> Span {
    p.clone().into_inner().next().map_or(span(p), |k| span(&k))
}

fn raw_term(p: P) -> RawTerm {
    let sp = span(&p);
    let mut it = children(p);
    let name = it.next().map_or(
        Ident {
            name: String::new(),
            span: sp,
        },
        |n| ident(&n),
    );
    let body = match it.next() {
        Some(b) if b.as_rule() == Rule::point_list => {
            let bsp = span(&b);
            let pts = b
                .into_inner()
                .filter_map(|pt| {
                    let mut xy = pt.into_inner().filter(|x| x.as_rule() == Rule::number);
                    Some((number(&xy.next()?), number(&xy.next()?)))
                })
                .collect();
            Body::Points(pts, bsp)
        }
        Some(b) if b.as_rule() == Rule::shape_call => {
            let mut parts = b.into_inner();
            let shape = parts.next().map_or(name.clone(), |n| ident(&n));
            let params: Vec<Number> = parts.map(|n| number(&n)).collect();
            let psp = match (params.first(), params.last()) {
                (Some(a), Some(z)) => Span::new(a.span.start, z.span.end),
                _ => shape.span,
            };
            Body::Shape(shape, params, psp)
        }
        Some(n) => Body::Singleton(number(&n)),
        None => Body::Singleton(Number {
            value: f64::NAN,
            span: sp,
        }),
    };
    RawTerm { name, body, span: sp }
}

/// The `.fz` keyword for an FCL shape shorthand, and where each `.fz` parameter is among
/// the written ones. jFuzzyLogic's lower-case shorthands take the `.fz` (MATLAB) order;
/// fuzzylite's class names take fuzzylite's: `Bell center width slope`, `Sigmoid inflection
/// slope`, `SigmoidDifference`/`SigmoidProduct left rising falling right`.
fn shape_spec(name: &str) -> Option<(&'static str, &'static [usize])> {
    const SAME2: &[usize] = &[0, 1];
    const SAME3: &[usize] = &[0, 1, 2];
    const SAME4: &[usize] = &[0, 1, 2, 3];
    Some(match name {
        "Bell" => ("bell", &[1, 2, 0]),
        "Sigmoid" => ("sigmoid", &[1, 0]),
        "SigmoidDifference" => ("dsigmoid", &[1, 0, 2, 3]),
        "SigmoidProduct" => ("psigmoid", &[1, 0, 2, 3]),
        _ => match name.to_ascii_lowercase().as_str() {
            "trian" | "triangle" => ("triangle", SAME3),
            "trape" | "trapezoid" => ("trapezoid", SAME4),
            "gauss" | "gaussian" => ("gaussian", SAME2),
            "gbell" => ("bell", SAME3),
            "sigm" => ("sigmoid", SAME2),
            "gauss2" | "gaussianproduct" => ("gauss2", SAME4),
            "dsigm" => ("dsigmoid", SAME4),
            "psigm" => ("psigmoid", SAME4),
            "sshape" => ("s_shape", SAME2),
            "zshape" => ("z_shape", SAME2),
            "pishape" => ("pi_shape", SAME4),
            "singleton" => ("singleton", &[0]),
            _ => return None,
        },
    })
}

/// The written parameters in the `.fz` order (as written when the count is wrong, for the
/// checker to report).
fn reorder<T: Copy>(ps: &[T], order: &[usize]) -> Vec<T> {
    if ps.len() == order.len() {
        order.iter().map(|&i| ps[i]).collect()
    } else {
        ps.to_vec()
    }
}

/// The universe of a variable without `RANGE` (see the module docs).
fn derived_universe(terms: &[RawTerm]) -> (f64, f64) {
    let mut xs: Vec<f64> = Vec::new();
    for t in terms {
        match &t.body {
            Body::Points(pts, _) => xs.extend(pts.iter().map(|p| p.0.value)),
            Body::Singleton(n) => xs.push(n.value),
            Body::Shape(name, ps, _) => {
                let spec = shape_spec(&name.name);
                let ps: Vec<f64> = ps.iter().map(|n| n.value).collect();
                let ps = spec.map_or(ps.clone(), |(_, order)| reorder(&ps, order));
                let around = |c: f64, w: f64| [c - 3.0 * w.abs(), c + 3.0 * w.abs()];
                match (spec.map(|s| s.0), &ps[..]) {
                    (Some("gaussian"), [m, s]) => xs.extend(around(*m, *s)),
                    (Some("bell"), [a, _, c]) => xs.extend(around(*c, *a)),
                    (Some("sigmoid"), [s, c]) => xs.extend(around(*c, 1.0 / s)),
                    (Some("gauss2"), [m1, s1, m2, s2]) => {
                        xs.extend(around(*m1, *s1).into_iter().chain(around(*m2, *s2)))
                    }
                    (Some("dsigmoid" | "psigmoid"), [s1, c1, s2, c2]) => {
                        xs.extend(around(*c1, 1.0 / s1).into_iter().chain(around(*c2, 1.0 / s2)))
                    }
                    _ => xs.extend(ps),
                }
            }
        }
    }
    let xs = xs.into_iter().filter(|x| x.is_finite());
    let lo = xs.clone().fold(f64::INFINITY, f64::min);
    let hi = xs.fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() {
        (lo, hi)
    } else {
        (f64::NAN, f64::NAN)
    }
}

/// A point list as the `.fz` shape that equals it on `[lo, hi]`: a triangle or trapezoid
/// for the exact patterns and shoulders, otherwise `points`.
fn point_shape(pts: &[(Number, Number)], lo: f64, hi: f64, list: Span) -> (&'static str, Vec<Number>) {
    let xs: Vec<f64> = pts.iter().map(|p| p.0.value).collect();
    let ys: Vec<f64> = pts.iter().map(|p| p.1.value).collect();
    let ordered = xs.windows(2).all(|w| w[0] <= w[1]);
    let at = |value: f64| Number { value, span: list };
    let xn: Vec<Number> = pts.iter().map(|p| p.0).collect();
    let fallback = || ("points", pts.iter().flat_map(|p| [p.0, p.1]).collect::<Vec<Number>>());
    if !ordered || lo.is_nan() || hi.is_nan() {
        return fallback();
    }
    // Shoulders: membership 1 from the universe bound to `p`, then linear to 0 at `q`.
    let left = |p: f64, q: f64| {
        if p == lo {
            Some(("triangle", vec![at(lo), at(lo), at(q)]))
        } else if p > lo {
            Some(("trapezoid", vec![at(lo), at(lo), at(p), at(q)]))
        } else {
            None
        }
    };
    let right = |q: f64, p: f64| {
        if p == hi {
            Some(("triangle", vec![at(q), at(hi), at(hi)]))
        } else if p < hi {
            Some(("trapezoid", vec![at(q), at(p), at(hi), at(hi)]))
        } else {
            None
        }
    };
    let shape = match ys[..] {
        [0.0, 1.0, 0.0] => Some(("triangle", xn.clone())),
        [0.0, 1.0, 1.0, 0.0] => Some(("trapezoid", xn.clone())),
        [1.0, 0.0] => left(xs[0], xs[1]),
        [1.0, 1.0, 0.0] => left(xs[1], xs[2]),
        [0.0, 1.0] => right(xs[0], xs[1]),
        [0.0, 1.0, 1.0] => right(xs[0], xs[1]),
        [1.0, 1.0] => Some(("trapezoid", vec![at(lo), at(lo), at(hi), at(hi)])),
        _ => None,
    };
    // Keep the written numbers' own spans where they appear unchanged.
    shape
        .map(|(k, ps)| {
            let ps = ps
                .into_iter()
                .map(|n| xn.iter().find(|x| x.value == n.value).copied().unwrap_or(n))
                .collect();
            (k, ps)
        })
        .unwrap_or_else(fallback)
}

fn disjunction(p: P) -> Condition {
    let mut parts: Vec<Condition> = children(p).map(conjunction).collect();
    if parts.len() == 1 {
        parts.remove(0)
    } else {
        Condition::Or(parts)
    }
}

fn conjunction(p: P) -> Condition {
    let mut parts: Vec<Condition> = children(p).map(negation).collect();
    if parts.len() == 1 {
        parts.remove(0)
    } else {
        Condition::And(parts)
    }
}

fn negation(p: P) -> Condition {
    let sp = span(&p);
    let mut inner = p
        .into_inner()
        .filter(|c| !matches!(c.as_rule(), Rule::lpar | Rule::rpar));
    match inner.next() {
        Some(first) if first.as_rule() == Rule::kw_not => {
            let rest = inner.next().map_or(Condition::And(Vec::new()), negation);
            Condition::Not(Box::new(rest))
        }
        Some(first) if first.as_rule() == Rule::disjunction => disjunction(first),
        Some(first) if first.as_rule() == Rule::is_test => is_test(first),
        _ => {
            let empty = Ident {
                name: String::new(),
                span: sp,
            };
            Condition::Is {
                var: empty.clone(),
                negated: false,
                term: empty,
                span: sp,
            }
        }
    }
}

fn is_test(p: P) -> Condition {
    let sp = span(&p);
    let mut negated = false;
    let mut ids = Vec::new();
    for c in p.into_inner() {
        match c.as_rule() {
            Rule::kw_not => negated = true,
            Rule::ident => ids.push(ident(&c)),
            _ => {}
        }
    }
    let empty = Ident {
        name: String::new(),
        span: sp,
    };
    let mut ids = ids.into_iter();
    let var = ids.next().unwrap_or_else(|| empty.clone());
    let term = ids.next().unwrap_or(empty);
    Condition::Is {
        var,
        negated,
        term,
        span: sp,
    }
}

// ---- syntax errors in words -----------------------------------------------------------

/// What a person would call the thing a grammar rule matches, or `None` for rules whose
/// alternatives are listed instead.
fn describe(r: Rule) -> Option<&'static str> {
    Some(match r {
        Rule::EOI => "end of file",
        Rule::function_block | Rule::kw_function_block => "`FUNCTION_BLOCK`",
        Rule::kw_end_function_block => "`END_FUNCTION_BLOCK`",
        Rule::var_input | Rule::kw_var_input => "`VAR_INPUT`",
        Rule::var_output | Rule::kw_var_output => "`VAR_OUTPUT`",
        Rule::var_other | Rule::kw_var => "`VAR`",
        Rule::kw_end_var => "`END_VAR`",
        Rule::var_line => "a declaration `NAME : REAL;`",
        Rule::type_name => "a type (`REAL`)",
        Rule::fuzzify | Rule::kw_fuzzify => "`FUZZIFY`",
        Rule::kw_end_fuzzify => "`END_FUZZIFY`",
        Rule::defuzzify | Rule::kw_defuzzify => "`DEFUZZIFY`",
        Rule::kw_end_defuzzify => "`END_DEFUZZIFY`",
        Rule::rule_block | Rule::kw_ruleblock => "`RULEBLOCK`",
        Rule::kw_end_ruleblock => "`END_RULEBLOCK`",
        Rule::option_block | Rule::kw_option => "`OPTION`",
        Rule::kw_end_option => "`END_OPTION`",
        Rule::term_def | Rule::kw_term => "`TERM`",
        Rule::range_def | Rule::kw_range => "`RANGE := (lo .. hi);`",
        Rule::method_def | Rule::kw_method => "`METHOD`",
        Rule::default_def | Rule::kw_default => "`DEFAULT`",
        Rule::kw_nc => "`NC`",
        Rule::kw_nan => "`NaN`",
        Rule::accu_def | Rule::kw_accu => "`ACCU`",
        Rule::lock_def | Rule::kw_lock => "`LOCK`",
        Rule::enabled_def | Rule::kw_enabled => "`ENABLED`",
        Rule::point_list | Rule::point => "a point `(x, y)`",
        Rule::shape_call => "a shape (`trian 0 5 10`)",
        Rule::operator_def | Rule::operator_key => "an operator (`AND : MIN;`)",
        Rule::rule | Rule::kw_rule => "a rule (`RULE 1 : IF ... THEN ...;`)",
        Rule::rule_label => "a rule number",
        Rule::kw_if => "`IF`",
        Rule::disjunction | Rule::conjunction | Rule::negation => "a condition (`VAR IS TERM`)",
        Rule::is_test => "a test `VAR IS TERM`",
        Rule::conclusion => "a conclusion `OUTPUT IS TERM`",
        Rule::weight | Rule::kw_with => "`WITH`",
        Rule::ident => "a name",
        Rule::name => "a name",
        Rule::kw_then => "`THEN`",
        Rule::kw_is => "`IS`",
        Rule::kw_not => "`NOT`",
        Rule::kw_and => "`AND`",
        Rule::kw_or => "`OR`",
        Rule::number => "a number",
        Rule::semi => "`;`",
        Rule::comma => "`,`",
        Rule::colon => "`:`",
        Rule::assign => "`:=`",
        Rule::lpar => "`(`",
        Rule::rpar => "`)`",
        Rule::dots => "`..`",
        _ => return None,
    })
}

/// Turn a pest error into a located diagnostic that lists what was expected, in words.
fn syntax_error(file: &SourceFile, e: pest::error::Error<Rule>) -> Diagnostic {
    crate::parse::worded_error(
        file.text(),
        &e,
        describe,
        hint_for,
        "the file ends too early: is an `END_...` missing?",
    )
}

fn hint_for(expected: &[&str]) -> &'static str {
    let has = |s: &str| expected.iter().any(|e| e.contains(s));
    if has("a point") || has("a shape") {
        "a term is `TERM name := (x1, y1) (x2, y2) ...;`, `TERM name := trian a b c;` or `TERM name := value;`"
    } else if has("`THEN`") {
        "a rule reads `RULE 1 : IF VAR IS TERM AND ... THEN OUTPUT IS TERM;`"
    } else if has("a declaration") {
        "declare variables as `VAR_INPUT name : REAL; END_VAR`"
    } else if has("a number") {
        "numbers are written like 1, -0.5 or 2.5e-3"
    } else if has("`FUNCTION_BLOCK`") {
        "an FCL file holds `FUNCTION_BLOCK name ... END_FUNCTION_BLOCK` blocks"
    } else if expected.iter().any(|e| e.starts_with("`END_")) {
        "every block ends with its `END_...` keyword, and each statement with `;`"
    } else {
        "see the FCL section of fuzzy-dsl/src/interop/fcl.rs for what is read"
    }
}

// ---- export ---------------------------------------------------------------------------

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
    let names = std::iter::once(&s.name)
        .chain(s.inputs.iter().map(|v| &v.name))
        .chain(s.outputs.iter().map(|o| &o.var.name))
        .chain(s.inputs.iter().flat_map(|v| v.terms.iter().map(|t| &t.name)))
        .chain(s.outputs.iter().flat_map(|o| o.var.terms.iter().map(|t| &t.name)));
    for n in names {
        if FCL_KEYWORDS.iter().any(|k| k.eq_ignore_ascii_case(n)) {
            return Err(refuse(format!("the name `{n}` (an FCL keyword)")));
        }
    }
    let sugeno = s.is_sugeno();
    let ops = s.ops;
    let method = match ops.defuzzifier {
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
    };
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
        Aggregation::Max => "MAX",
        Aggregation::BoundedSum => "BSUM",
        Aggregation::Sum => "NSUM",
        Aggregation::ProbSum => "PROBOR",
    };
    for o in &s.outputs {
        let _ = write!(out, "\nDEFUZZIFY {}\n", o.var.name);
        variable_fcl(&mut out, &o.var, &refuse)?;
        let _ = writeln!(out, "    METHOD : {method};");
        let _ = writeln!(out, "    DEFAULT := {};", num(o.default));
        out.push_str("END_DEFUZZIFY\n");
    }
    let and = match ops.and {
        AndOp::Min => "MIN",
        AndOp::Product => "PROD",
    };
    let or = match ops.or {
        OrOp::Max => "MAX",
        OrOp::ProbSum => "ASUM",
    };
    let act = match ops.implication {
        Implication::Min => "MIN",
        Implication::Product => "PROD",
    };
    let _ = write!(
        out,
        "\nRULEBLOCK rules\n    AND : {and};\n    OR : {or};\n    ACT : {act};\n    ACCU : {accu};\n\n"
    );
    for (i, r) in s.rules.iter().enumerate() {
        let cond = condition_fcl(&r.antecedent, &s.inputs, true);
        // FCL parenthesises an AND inside an OR, which `.fz` need not: the print can nest
        // deeper than its source, and past the limit no importer reads it back.
        if crate::limits::check_nesting(&format!("IF {cond} THEN"), crate::limits::Syntax::Fcl).is_err() {
            return Err(refuse(format!(
                "rule {}: as FCL its condition nests deeper than the limit of {} levels",
                i + 1,
                crate::limits::MAX_NESTING
            )));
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
    out.push_str("END_RULEBLOCK\n\nEND_FUNCTION_BLOCK\n");
    Ok(out)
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
        let body = term_fcl(&t.shape, u)
            .ok_or_else(|| refuse(format!("the {} term `{}` of `{}`", t.shape.keyword(), t.name, v.name)))?;
        let _ = writeln!(out, "    TERM {} := {body};", t.name);
    }
    Ok(())
}

/// A term's FCL text, or `None` if FCL cannot express it.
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
        Shape::Gaussian { mean, sigma } => format!("gauss {} {}", num(mean), num(sigma)),
        Shape::Bell { a, b, c } => format!("gbell {} {} {}", num(a), num(b), num(c)),
        Shape::Sigmoid { slope, center } => format!("sigm {} {}", num(slope), num(center)),
        Shape::Singleton { x } => num(x),
        Shape::Constant { c } => num(c),
        Shape::Points { ref points } => pts(points),
        Shape::Gauss2 {
            mean1,
            sigma1,
            mean2,
            sigma2,
        } => format!("gauss2 {} {} {} {}", num(mean1), num(sigma1), num(mean2), num(sigma2)),
        Shape::DiffSigmoid {
            slope1,
            center1,
            slope2,
            center2,
        } => format!(
            "dsigm {} {} {} {}",
            num(slope1),
            num(center1),
            num(slope2),
            num(center2)
        ),
        Shape::ProdSigmoid {
            slope1,
            center1,
            slope2,
            center2,
        } => format!(
            "psigm {} {} {} {}",
            num(slope1),
            num(center1),
            num(slope2),
            num(center2)
        ),
        Shape::SShape { a, b } => format!("sshape {} {}", num(a), num(b)),
        Shape::ZShape { a, b } => format!("zshape {} {}", num(a), num(b)),
        Shape::PiShape { a, b, c, d } => format!("pishape {} {} {} {}", num(a), num(b), num(c), num(d)),
        Shape::Linear { .. } => return None,
    })
}

fn condition_fcl(a: &Antecedent, inputs: &[Variable], top: bool) -> String {
    match a {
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
