//! FCL text → `.fz` parse tree. See the parent module for the mapping.

use super::ImportOptions;
use crate::ast::{self, Condition, Ident, Item, Number, TermSet};
use crate::diagnostic::{Diagnostic, SourceFile};
use crate::model::*;
use crate::parse::condition::{condition_grammar, disjunction};
use crate::shapes::{self, Foreign, ShapeInfo, SHAPES};
use pest::iterators::Pair;
use pest::Parser;
use std::collections::HashMap;

#[derive(pest_derive::Parser)]
#[grammar = "interop/fcl/fcl.pest"]
struct FclParser;

type P<'i> = Pair<'i, Rule>;

/// Parse a FCL file into the parse tree of the equivalent `.fz` file.
///
/// `options` is ignored: see the [module docs](self).
pub fn parse(file: &SourceFile, options: ImportOptions) -> Result<ast::File, Vec<Diagnostic>> {
    parse_warned(file, options).map(|(tree, _)| tree)
}

/// [`parse`], with the importer's warnings (what is read leniently, e.g. `DEFAULT := NaN`).
pub(crate) fn parse_warned(
    file: &SourceFile,
    options: ImportOptions,
) -> Result<(ast::File, Vec<Diagnostic>), Vec<Diagnostic>> {
    crate::limits::check_nesting(file.text(), crate::limits::Syntax::Fcl).map_err(|d| vec![d])?;
    let _ = options;
    let mut pairs = FclParser::parse(Rule::file, file.text()).map_err(|e| vec![syntax_error(file, e)])?;
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    let mut systems = Vec::new();
    if let Some(top) = pairs.next() {
        for fb in top.into_inner().filter(|p| p.as_rule() == Rule::function_block) {
            let mut b = Block::default();
            b.read(fb);
            let sys = b.system();
            errors.append(&mut b.errors);
            warnings.append(&mut b.warnings);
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
        Ok((
            ast::File {
                systems,
                trees: Vec::new(),
            },
            warnings,
        ))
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
    /// `Function formula` (fuzzylite's), with the keyword.
    Formula(Ident, ast::Formula),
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
    /// `ENABLED : FALSE;`: where `FALSE` is written.
    disabled: Option<Span>,
    /// The `RULEBLOCK` keyword.
    span: Span,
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
    /// Settings of one output each (its own defuzzifier), set by `operators`.
    per_output: Vec<(String, Item)>,
    errors: Vec<Diagnostic>,
    warnings: Vec<Diagnostic>,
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
                        // As FLL's `default: nan`: read as no default (the middle of the range).
                        self.warnings.push(
                            Diagnostic::warning(
                                "`DEFAULT := NaN` (no default) is not supported yet: fz returns the middle of the range when no rule fires",
                                span(&n),
                            )
                            .with_label("fuzzylite returns NaN here")
                            .with_hint("write the value the controller should give when no rule fires, e.g. `DEFAULT := 0;`, to silence this"),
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
        let mut rb = RuleBlock {
            span: keyword_span(&p),
            ..RuleBlock::default()
        };
        for c in children(p) {
            match c.as_rule() {
                Rule::ident => rb.name = Some(ident(&c)),
                Rule::enabled_def => {
                    if let Some(n) = children(c).next() {
                        if n.as_str().eq_ignore_ascii_case("FALSE") {
                            rb.disabled = Some(span(&n));
                        } else if !n.as_str().eq_ignore_ascii_case("TRUE") {
                            self.error(
                                format!("`ENABLED : {}` is not a boolean", n.as_str()),
                                span(&n),
                                "expected TRUE or FALSE",
                                "write `ENABLED : TRUE;` or `ENABLED : FALSE;` (a disabled rule block is kept, never evaluated)",
                            );
                        }
                    }
                }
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
                    let mut hedges = Vec::new();
                    for x in children(c) {
                        match x.as_rule() {
                            Rule::ident if var.is_none() => var = Some(ident(&x)),
                            Rule::ident => term = Some(ident(&x)),
                            Rule::hedge => hedges.extend(children(x).next().map(|w| ident(&w))),
                            Rule::weight => weight = children(x).next().map(|n| number(&n)),
                            _ => {}
                        }
                    }
                    if let (Some(v), Some(t)) = (var, term) {
                        consequents.push(ast::Conclusion {
                            output: v,
                            hedges,
                            term: t,
                        });
                        weights.push(weight);
                    }
                }
                _ => {}
            }
        }
        // fuzzylite reads `THEN a IS very x AND b IS y` with the hedges carried on.
        ast::carry_conclusion_hedges(&mut consequents);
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
        let rule_blocks = std::mem::take(&mut self.rule_blocks);
        // Several rule blocks (or a disabled one): each stays a block of its own, with its
        // AND, OR and ACT, as fuzzylite's FclImporter reads them.
        let named = rule_blocks.len() > 1 || rule_blocks.iter().any(|b| b.disabled.is_some());
        let block_settings = self.operators(&rule_blocks, &defuzzify, name.span, named, &mut items);
        for (output, item) in std::mem::take(&mut self.per_output) {
            if let (Some(v), Item::Setting(s)) = (super::super::output_decl(&mut items, &output), item) {
                v.settings.push(s);
            }
        }
        if named {
            let mut names: Vec<String> = Vec::new();
            for (k, (rb, settings)) in rule_blocks.into_iter().zip(block_settings).enumerate() {
                let at = rb.name.as_ref().map_or(rb.span, |n| n.span);
                let mut block_name = match &rb.name {
                    Some(n) if !crate::keywords::is_fz(&n.name) => n.name.clone(),
                    _ => format!("block{}", k + 1),
                };
                while names.contains(&block_name) {
                    block_name.push('_');
                }
                names.push(block_name.clone());
                items.push(Item::Block(ast::BlockDecl {
                    name: Ident {
                        name: block_name,
                        span: at,
                    },
                    disabled: rb.disabled,
                    settings: settings
                        .into_iter()
                        .filter_map(|i| match i {
                            Item::Setting(s) => Some(s),
                            _ => None,
                        })
                        .collect(),
                    items: rb.rules.into_iter().map(Item::Rule).collect(),
                    span: at,
                }));
            }
        } else {
            for rb in rule_blocks {
                items.extend(rb.rules.into_iter().map(Item::Rule));
            }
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
        let mut terms: Vec<ast::TermDecl> = b
            .terms
            .iter()
            .filter_map(|t| self.term(t, lo.value, hi.value))
            .collect();
        super::super::rename_duplicate_terms(
            &mut terms,
            "rules naming it mean the first, as in C++ fuzzylite",
            &mut self.warnings,
        );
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
            settings: Vec::new(),
            terms: TermSet::Explicit(terms),
            span: b.span,
        }
    }

    fn term(&mut self, t: &RawTerm, lo: f64, hi: f64) -> Option<ast::TermDecl> {
        let (keyword, params, params_span, shape_span) = match &t.body {
            Body::Singleton(n) => ("singleton", vec![*n], n.span, n.span),
            Body::Formula(kw, f) => {
                return Some(ast::TermDecl {
                    name: t.name.clone(),
                    shape: Ident {
                        name: "function".to_string(),
                        span: kw.span,
                    },
                    params: Vec::new(),
                    params_span: f.span,
                    formula: Some(f.clone()),
                    span: t.span,
                })
            }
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
                        supported_shapes(),
                    );
                    return None;
                };
                (k, order.to_fz(ps), *sp, name.span)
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
            formula: None,
            span: t.span,
        })
    }

    /// The system's operator settings: the rule blocks' `AND` and `OR` (which must agree),
    /// their `ACT` (one system implication when the blocks agree on the Mamdani outputs
    /// they conclude, else each output's own), and each output's method and accumulation.
    /// `items` holds the variables already; settings of one output go into its declaration.
    /// With `named` blocks, each block keeps its own `AND`, `OR` and `ACT`: they are
    /// returned, one list of settings per block, and the system gets none of them.
    fn operators(
        &mut self,
        blocks: &[RuleBlock],
        outs: &[VarBlock],
        at: Span,
        named: bool,
        items: &mut Vec<Item>,
    ) -> Vec<Vec<Item>> {
        let mut per_block = Vec::new();
        // (fz key, value, span) per block, effective values with duals and defaults applied.
        let mut chosen: Vec<(&'static str, &'static str, Span, String)> = Vec::new();
        let mut block_accu: Option<(Ident, &'static str)> = None;
        // (output, implication, span of the ACT or of the block) for every Mamdani output a
        // block concludes about.
        let mut acts: Vec<(String, &'static str, Span)> = Vec::new();
        let weighted = |b: &VarBlock| match &b.method {
            Some(m) => m.name.eq_ignore_ascii_case("COGS"),
            None => b.terms.iter().any(|t| is_sugeno_term(&t.body)),
        };
        let weighted_outputs: Vec<&str> = outs
            .iter()
            .filter(|b| weighted(b))
            .filter_map(|b| b.name.as_ref().map(|n| n.name.as_str()))
            .collect();
        for rb in blocks {
            let here = rb.name.as_ref().map_or(at, |n| n.span);
            let and = rb.and.as_ref().and_then(|v| self.op(OpKind::And, v));
            let or = rb.or.as_ref().and_then(|v| self.op(OpKind::Or, v));
            let act = rb.act.as_ref().and_then(|v| self.op(OpKind::Act, v));
            let accu = rb.accu.as_ref().and_then(|v| self.op(OpKind::Accu, v));
            use crate::norms::{dual_snorm, dual_tnorm, snorm, snorm_named, tnorm, tnorm_named};
            let sp = |o: &Option<Ident>| o.as_ref().map_or(here, |i| i.span);
            let and_of_or = |v: &str| snorm_named(v).and_then(dual_tnorm).map(|t| tnorm(t).fz);
            let or_of_and = |v: &str| tnorm_named(v).map(|t| snorm(dual_snorm(t)).fz);
            let eff_and = and.or_else(|| or.and_then(and_of_or)).unwrap_or("min");
            let eff_or = or.or_else(|| and.and_then(or_of_and)).unwrap_or("max");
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
            ];
            if named {
                let mut own: Vec<Item> = entries.iter().map(|e| setting(e.0, e.1, e.2)).collect();
                if let (Some(v), Some(id)) = (act, &rb.act) {
                    own.push(setting("implication", v, id.span));
                }
                per_block.push(own);
            }
            for (key, value, span, fcl) in entries.into_iter().filter(|_| !named) {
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
            // A block's ACT implies the sets of the Mamdani outputs it concludes about
            // (weighted outputs take no implication); without ACT, MIN.
            let act_value = act.unwrap_or("min");
            for r in &rb.rules {
                for c in &r.consequents {
                    let o = c.output.name.as_str();
                    if weighted_outputs.contains(&o) || acts.iter().any(|(n, v, _)| n == o && *v == act_value) {
                        continue;
                    }
                    acts.push((o.to_string(), act_value, sp(&rb.act)));
                }
            }
            if let (Some(id), Some(v)) = (&rb.accu, accu) {
                self.same_accu(&mut block_accu, id, v);
            }
        }
        for (key, value, span, _) in &chosen {
            items.push(setting(key, value, *span));
        }
        if !named && !chosen.iter().any(|c| c.0 == "and") {
            items.push(setting("and", "min", at));
            items.push(setting("or", "max", at));
        }
        if !named {
            self.implications(&acts, blocks, at, items);
        }
        self.accumulations(outs, &weighted_outputs, block_accu, blocks, items);
        // One system setting when every output's METHOD agrees, else each output's own
        // (`output y ... with defuzzifier = ...`).
        let mut methods: Vec<(String, Span, &'static str)> = Vec::new();
        for b in outs {
            let (Some(m), Some(name)) = (&b.method, &b.name) else {
                continue;
            };
            if let Some(d) = self.method(m, b) {
                methods.push((name.name.clone(), m.span, d));
            }
        }
        if methods.windows(2).all(|w| w[0].2 == w[1].2) {
            if let Some((_, span, d)) = methods.first() {
                items.push(setting("defuzzifier", d, *span));
            }
        } else {
            self.per_output.extend(
                methods
                    .into_iter()
                    .map(|(name, span, d)| (name, setting("defuzzifier", d, span))),
            );
        }
        per_block
    }

    /// The implication: one system setting when every rule block concluding about Mamdani
    /// outputs has the same `ACT`, else each output's own (fuzzylite's implication per rule
    /// block, as the FLL importer places it). An output concluded by blocks of different
    /// `ACT` is refused at the later one: an output has one implication.
    fn implications(
        &mut self,
        acts: &[(String, &'static str, Span)],
        blocks: &[RuleBlock],
        at: Span,
        items: &mut Vec<Item>,
    ) {
        let first = acts.first().map(|a| (a.1, a.2)).or_else(|| {
            let v = blocks.first()?.act.as_ref()?;
            Some((super::tnorm_of_word(&v.name.to_ascii_uppercase())?, v.span))
        });
        let (value, span) = first.unwrap_or(("min", at));
        items.push(setting("implication", value, span));
        if acts.iter().all(|a| a.1 == value) {
            return;
        }
        for (k, (o, v, sp)) in acts.iter().enumerate() {
            if let Some((_, first_v, _)) = acts[..k].iter().find(|(n, _, _)| n == o) {
                self.error(
                    format!("rule blocks with different `ACT` operators concluding about `{o}` are not supported"),
                    *sp,
                    format!("`{v}` here").as_str(),
                    format!("an output has one implication, and an earlier rule block implies `{o}` with `{first_v}`; conclude about `{o}` in blocks of one ACT"),
                );
                continue;
            }
            if *v != value {
                self.per_output.push((o.clone(), setting("implication", v, *sp)));
            }
        }
    }

    /// Each output's accumulation: its DEFUZZIFY block's `ACCU`, else the rule blocks'
    /// (IEC 61131-7 puts it there; they must agree, and agree with the output's own), else
    /// `MAX` for a Mamdani output and none for a `COGS` one (fuzzylite's FclImporter leaves
    /// the aggregation unset, and pyfuzzylite's weighted average then adds the activations
    /// of a term). The Mamdani outputs' accumulation is the system's when they agree, else
    /// each one's own; a weighted output's groups the activations of each of its terms
    /// ([`crate::model::System::sugeno_aggregation`]), placed on it where it changes
    /// something (a term concluded twice, an accumulation other than the sum; always on a
    /// Tsukamoto output, whose degrees it folds).
    fn accumulations(
        &mut self,
        outs: &[VarBlock],
        weighted: &[&str],
        block_accu: Option<(Ident, &'static str)>,
        blocks: &[RuleBlock],
        items: &mut Vec<Item>,
    ) {
        let mut mamdani: Vec<(String, &'static str, Span)> = Vec::new();
        for b in outs {
            let Some(name) = &b.name else { continue };
            let own = b
                .accu
                .as_ref()
                .and_then(|id| self.op(OpKind::Accu, id).map(|v| (id.clone(), v)));
            if let (Some((id, v)), Some(_)) = (&own, &block_accu) {
                let mut seen = block_accu.clone();
                self.same_accu(&mut seen, id, v);
            }
            let is_weighted = weighted.contains(&name.name.as_str());
            let (value, span) = match own.as_ref().or(block_accu.as_ref()) {
                Some((id, v)) => (*v, id.span),
                None if is_weighted => ("sum", name.span),
                None => ("max", name.span),
            };
            if !is_weighted {
                mamdani.push((name.name.clone(), value, span));
                continue;
            }
            let monotone = super::super::is_monotone_output(items, &name.name);
            let mut terms: Vec<&str> = Vec::new();
            let mut twice = false;
            for c in blocks.iter().flat_map(|rb| &rb.rules).flat_map(|r| &r.consequents) {
                if c.output.name == name.name {
                    twice |= terms.contains(&c.term.name.as_str());
                    terms.push(c.term.name.as_str());
                }
            }
            if monotone || (twice && value != "sum") {
                self.per_output
                    .push((name.name.clone(), setting("aggregation", value, span)));
            }
        }
        // The system's: the Mamdani outputs' when they agree (the first one's otherwise, the
        // others' set on them), else the rule blocks'.
        let system = mamdani
            .first()
            .map(|(_, v, sp)| (*v, *sp))
            .or_else(|| block_accu.as_ref().map(|(id, v)| (*v, id.span)));
        if let Some((value, span)) = system {
            items.push(setting("aggregation", value, span));
            for (o, v, sp) in mamdani {
                if v != value {
                    self.per_output.push((o, setting("aggregation", v, sp)));
                }
            }
        }
    }

    fn same_accu(&mut self, seen: &mut Option<(Ident, &'static str)>, id: &Ident, v: &'static str) {
        match seen {
            Some((first, fv)) if *fv != v => {
                let first_text = first.name.clone();
                self.error(
                    "different accumulation methods in one block are not supported",
                    id.span,
                    "differs",
                    format!("`ACCU : {first_text}` is given earlier (in a rule block, or another one); an output has one accumulation"),
                );
            }
            Some(_) => {}
            None => *seen = Some((id.clone(), v)),
        }
    }

    fn op(&mut self, kind: OpKind, v: &Ident) -> Option<&'static str> {
        let upper = v.name.to_ascii_uppercase();
        let (key, found, supported) = match kind {
            OpKind::And | OpKind::Act => (
                if matches!(kind, OpKind::And) { "AND" } else { "ACT" },
                super::tnorm_of_word(&upper),
                "MIN, PROD, BDIF (or fuzzylite's DPROD, EPROD, HPROD, NMIN)",
            ),
            OpKind::Or => (
                "OR",
                match upper.as_str() {
                    // fuzzylite's NormalizedSum: the bounded sum, pairwise.
                    "NSUM" => Some("normalized_sum"),
                    _ => super::snorm_of_word(&upper),
                },
                "MAX, ASUM, BSUM (or fuzzylite's DSUM, ESUM, HSUM, NMAX, NSUM)",
            ),
            OpKind::Accu => (
                "ACCU",
                match upper.as_str() {
                    "NSUM" | "SUM" => Some("sum"),
                    // ASUM: the algebraic sum (fuzzylite's FclExporter writes it for AlgebraicSum).
                    "PROBOR" | "ASUM" => Some("probor"),
                    _ => super::snorm_of_word(&upper),
                },
                "MAX, BSUM, NSUM, ASUM (or jFuzzyLogic's SUM, PROBOR, or fuzzylite's DSUM, ESUM, HSUM, NMAX)",
            ),
        };
        if found.is_some() {
            return found;
        }
        let msg = format!("the {key} operator `{}` is not supported", v.name);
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
        formula: None,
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
        comparator: None,
        arg2: None,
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
        Some(b) if b.as_rule() == Rule::function_call => {
            let mut parts = b.into_inner();
            let kw = parts.next().map_or(name.clone(), |n| ident(&n));
            let (text, fsp) = parts.next().map_or((String::new(), kw.span), |f| {
                let t = f.as_str();
                let start = f.as_span().start();
                (t.trim_end().to_string(), Span::new(start, start + t.trim_end().len()))
            });
            Body::Formula(kw, ast::Formula { text, span: fsp })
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

/// The `.fz` keyword for an FCL shape shorthand, and its parameter order: the table's FCL
/// names (jFuzzyLogic's lower-case shorthands, in the `.fz` = MATLAB order) in any case,
/// and fuzzylite's class names of membership functions in fuzzylite's order (`Bell center
/// width slope`, `Sigmoid inflection slope`, `SigmoidDifference`/`SigmoidProduct left
/// rising falling right`): exact where that order differs from the `.fz` one, in any case
/// where it does not.
fn shape_spec(name: &str) -> Option<(&'static str, Foreign)> {
    SHAPES.iter().find_map(|s| {
        let fcl = s.fcl.filter(|f| f.name.eq_ignore_ascii_case(name));
        let fll = fll_class(s).filter(|f| {
            if f.same_order() {
                f.name.eq_ignore_ascii_case(name)
            } else {
                f.name == name
            }
        });
        fcl.or(fll).map(|f| (s.keyword, f))
    })
}

/// The fuzzylite class the importer reads for a shape: membership functions with a fixed
/// parameter count, and the Sugeno-only terms (`Linear c1 ... cn c0`, `Constant c`, as
/// fuzzylite's FclExporter writes them).
fn fll_class(s: &ShapeInfo) -> Option<Foreign> {
    s.fll.filter(|_| !s.membership || s.params.count().is_some())
}

/// Whether an output term makes its system Sugeno: a singleton, or a Sugeno-only shape.
fn is_sugeno_term(body: &Body) -> bool {
    match body {
        Body::Singleton(_) | Body::Formula(..) => true,
        Body::Shape(name, ..) => shape_spec(&name.name)
            .and_then(|(keyword, _)| crate::shapes::lookup(keyword))
            .is_some_and(|s| !s.membership),
        Body::Points(..) => false,
    }
}

/// The hint for an unknown shape.
fn supported_shapes() -> String {
    let fcl: Vec<&str> = SHAPES.iter().filter_map(|s| s.fcl.map(|f| f.name)).collect();
    let fll: Vec<&str> = SHAPES.iter().filter_map(|s| fll_class(s).map(|f| f.name)).collect();
    format!(
        "supported: point lists `(x, y) ...`, singletons `TERM t := value;`, {}, and fuzzylite's {}",
        fcl.join(", "),
        fll.join(", ")
    )
}

/// The universe of a variable without `RANGE` (see the module docs).
fn derived_universe(terms: &[RawTerm]) -> (f64, f64) {
    let mut xs: Vec<f64> = Vec::new();
    for t in terms {
        match &t.body {
            Body::Points(pts, _) => xs.extend(pts.iter().map(|p| p.0.value)),
            Body::Singleton(n) => xs.push(n.value),
            Body::Formula(..) => {}
            Body::Shape(name, ps, _) => {
                let spec = shape_spec(&name.name);
                let ps: Vec<f64> = ps.iter().map(|n| n.value).collect();
                let ps = spec.map_or(ps.clone(), |(_, order)| order.to_fz(&ps));
                // Centre ± 3 widths for smooth shapes, else the parameters themselves.
                match spec.and_then(|(kw, _)| shapes::lookup(kw)) {
                    Some(info) if !info.spread.is_empty() && info.params.count() == Some(ps.len()) => {
                        xs.extend(info.spread.iter().flat_map(|sp| sp.around(&ps, 3.0)))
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

condition_grammar!(Rule);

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
        Rule::function_call | Rule::kw_function => "a function (`Function sin(x) / x`)",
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
        "see the FCL section of fuzzy-dsl/src/interop/fcl/mod.rs for what is read"
    }
}
