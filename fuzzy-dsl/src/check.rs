//! Parse tree → checked model.
//!
//! The checker resolves every name, validates every number and shape, expands rule tables
//! into rules, and looks for conflicting and duplicate rules. It never stops at the first
//! problem: every error and warning in the file is collected. Warnings (coverage gaps,
//! unused terms, outputs no rule concludes) do not prevent a model from being built.

use crate::ast::{self, Condition, Ident, Item, Number, TermSet};
use crate::diagnostic::{Diagnostic, Diagnostics, SourceFile};
use crate::model::*;
use crate::shapes::{self, Broken, Params, ShapeInfo};
use std::collections::HashMap;

/// Check a parse tree. On success returns the model and the warnings; on failure every
/// error (and warning) found.
pub fn check(file: &SourceFile, tree: &ast::File) -> Result<(Model, Diagnostics), Diagnostics> {
    let mut ck = Checker {
        file,
        diags: Vec::new(),
        broken: Vec::new(),
        kind_unknown: false,
        scope: Scope::default(),
        owner: None,
        norm_formulas: Vec::new(),
        hedge_formulas: Vec::new(),
        failed_hedges: Vec::new(),
    };
    let mut systems: Vec<System> = Vec::new();
    let mut failed: Vec<String> = Vec::new();
    let mut seen: HashMap<&str, Span> = HashMap::new();
    for decl in &tree.systems {
        if let Some(first) = seen.insert(&decl.name.name, decl.name.span) {
            ck.duplicate("system", &decl.name, first);
        }
        if let Some(sys) = ck.system(decl) {
            let (_, property_errors) = crate::properties::resolve(decl, &sys, systems.len(), file);
            ck.diags.extend(property_errors);
            systems.push(sys);
        } else {
            failed.push(decl.name.name.clone());
        }
    }
    // A tree names a module beside the systems': its name is unique among both.
    for decl in &tree.trees {
        if let Some(first) = seen.insert(&decl.name.name, decl.name.span) {
            ck.duplicate("name", &decl.name, first);
        }
        ck.rust_name("tree", &decl.name);
    }
    let (trees, tree_diags) = crate::tree::check(file, &tree.trees, &systems, &failed);
    ck.diags.extend(tree_diags);
    if tree.systems.is_empty() {
        let end = file.text().len();
        ck.diags.push(
            Diagnostic::error("the file declares no system", Span::new(end, end))
                .with_hint("a .fz file holds one or more `system NAME { ... }` blocks"),
        );
    }
    let diags = Diagnostics::new(file.clone(), ck.diags);
    if diags.has_errors() {
        Err(diags)
    } else {
        Ok((Model { systems, trees }, diags))
    }
}

/// The errors the checker finds in each variable declaration on its own (universe, default,
/// terms), `true` marking an output. For an importer whose file has errors elsewhere: the
/// whole file cannot be checked, but what the checker says about the variables that did
/// import is reported with the importer's errors rather than after they are fixed.
pub fn variable_errors(file: &SourceFile, vars: &[(ast::VarDecl, bool)]) -> Vec<Diagnostic> {
    let mut ck = Checker {
        file,
        diags: Vec::new(),
        broken: Vec::new(),
        kind_unknown: false,
        scope: Scope::of(vars.iter().map(|(d, o)| (&d.name.name, *o))),
        owner: None,
        norm_formulas: Vec::new(),
        hedge_formulas: Vec::new(),
        failed_hedges: Vec::new(),
    };
    for (decl, is_output) in vars {
        ck.variable(decl, *is_output);
    }
    ck.diags.retain(Diagnostic::is_error);
    ck.diags
}

use crate::keywords::RUST as RUST_KEYWORDS;

struct Checker<'a> {
    file: &'a SourceFile,
    diags: Vec<Diagnostic>,
    /// Variables of the current system that are declared but invalid: references to them
    /// are not reported again (one mistake, one error).
    broken: Vec<String>,
    /// Some output of the current system failed to check, so its kind (Mamdani or Sugeno)
    /// is unknown.
    kind_unknown: bool,
    /// The names a function term's formula may read, and those it may not.
    scope: Scope,
    /// The output whose terms are being checked (`None` on an input): its formulas may
    /// read the outputs declared before it.
    owner: Option<String>,
    /// The current system's norm formulas (`and = function("...")`), in order of first use.
    norm_formulas: Vec<NormFormula>,
    /// The current system's expression hedges (`hedge NAME = function("...")`).
    hedge_formulas: Vec<NormFormula>,
    /// The names of the current system's expression hedges whose definitions failed to
    /// check: their uses are not reported again.
    failed_hedges: Vec<String>,
}

/// The variable names of the current system, for function terms' formulas.
#[derive(Default)]
struct Scope {
    /// The inputs, in declaration order (a formula's scope: these, then `x`).
    inputs: Vec<String>,
    /// The outputs, in declaration order (after `x` in a formula's scope: an output's
    /// formula may read those declared before it).
    outputs: Vec<String>,
}

impl Scope {
    /// The scope of variables `(name, is_output)` in declaration order (the first of a
    /// duplicated name only, as the checker keeps it).
    fn of<'n>(vars: impl Iterator<Item = (&'n String, bool)>) -> Scope {
        let mut s = Scope::default();
        for (name, is_output) in vars {
            if s.inputs.contains(name) || s.outputs.contains(name) {
                continue;
            }
            if is_output {
                s.outputs.push(name.clone());
            } else {
                s.inputs.push(name.clone());
            }
        }
        s
    }
}

/// A variable being checked, before it is known whether the whole system is valid.
struct VarInfo {
    var: Variable,
    default: Option<f64>,
    /// `with ...`: the output's own operator settings, as written.
    settings: Vec<ast::Setting>,
}

impl Checker<'_> {
    fn error(&mut self, msg: impl Into<String>, span: Span, label: &str, hint: impl Into<String>) {
        self.diags
            .push(Diagnostic::error(msg, span).with_label(label).with_hint(hint));
    }

    fn warning(&mut self, msg: impl Into<String>, span: Span, label: &str, hint: impl Into<String>) {
        self.diags
            .push(Diagnostic::warning(msg, span).with_label(label).with_hint(hint));
    }

    /// The source text of `span` (empty when out of the file).
    fn written(&self, span: Span) -> &str {
        self.file.text().get(span.start..span.end).unwrap_or("")
    }

    fn line_of(&self, span: Span) -> usize {
        self.file.line_col(span.start).0
    }

    fn duplicate(&mut self, what: &str, id: &Ident, first: Span) {
        let line = self.line_of(first);
        self.error(
            format!("duplicate {what} `{}`", id.name),
            id.span,
            "declared again here",
            format!("`{}` is first declared on line {line}; names must be unique", id.name),
        );
    }

    fn rust_name(&mut self, what: &str, id: &Ident) {
        if RUST_KEYWORDS.contains(&id.name.as_str()) {
            self.error(
                format!(
                    "`{}` cannot name {} {what}: it is a Rust keyword",
                    id.name,
                    article(what)
                ),
                id.span,
                "reserved word",
                format!("the generated code uses the {what}'s name as a Rust identifier; rename it"),
            );
        }
    }

    fn system(&mut self, decl: &ast::SystemDecl) -> Option<System> {
        let errors_before = self.error_count();
        if !self.within_rule_limit(decl) {
            return None;
        }
        self.broken.clear();
        self.norm_formulas.clear();
        self.hedge_formulas.clear();
        self.failed_hedges.clear();
        self.hedge_defs(decl);
        self.scope = Scope::of(decl.items.iter().filter_map(|i| match i {
            Item::Input(v) => Some((&v.name.name, false)),
            Item::Output(v) => Some((&v.name.name, true)),
            _ => None,
        }));
        self.rust_name("system", &decl.name);
        let mut names: HashMap<String, Span> = HashMap::new();
        let mut inputs = Vec::new();
        let mut outputs = Vec::new();
        for item in &decl.items {
            let (decl_var, is_output) = match item {
                Item::Input(v) => (v, false),
                Item::Output(v) => (v, true),
                _ => continue,
            };
            if let Some(first) = names.insert(decl_var.name.name.clone(), decl_var.name.span) {
                self.duplicate("variable", &decl_var.name, first);
                continue;
            }
            self.rust_name(if is_output { "output" } else { "input" }, &decl_var.name);
            match self.variable(decl_var, is_output) {
                Some(v) if is_output => outputs.push(v),
                Some(v) => inputs.push(v),
                None => self.broken.push(decl_var.name.name.clone()),
            }
        }
        if inputs.is_empty() && !decl.items.iter().any(|i| matches!(i, Item::Input(_))) {
            self.error(
                format!("system `{}` has no inputs", decl.name.name),
                decl.name.span,
                "declared here",
                "declare at least one `input NAME in [lo, hi] ...`",
            );
        }
        if outputs.is_empty() && !decl.items.iter().any(|i| matches!(i, Item::Output(_))) {
            self.error(
                format!("system `{}` has no outputs", decl.name.name),
                decl.name.span,
                "declared here",
                "declare at least one `output NAME in [lo, hi] ...`",
            );
        }
        function_kinds(&mut inputs, &mut outputs, decl);
        for v in inputs.iter().chain(&outputs) {
            self.membership_range(&v.var);
        }
        let sugeno = self.sugeno_kind(&inputs, &outputs, decl);
        // With an output that failed to check, whether the system is Sugeno is unknown: the
        // defuzzifier's kind is then not judged (one mistake, one error).
        let declared_outputs = decl.items.iter().filter(|i| matches!(i, Item::Output(_))).count();
        self.kind_unknown = outputs.len() < declared_outputs;
        let ops = self.operators(decl, sugeno);
        let output_ops = self.output_operators(decl, &outputs, ops);
        let mut ctx = RuleCtx {
            inputs: &inputs,
            outputs: &outputs,
            rules: Vec::new(),
            tables: Vec::new(),
        };
        for item in &decl.items {
            match item {
                Item::Table(t) => self.table(t, &mut ctx),
                Item::Rule(r) => self.single_rule(r, &mut ctx),
                _ => {}
            }
        }
        let blocks = self.blocks(decl, &mut ctx, ops);
        let (rules, tables) = (ctx.rules, ctx.tables);
        let written = |items: &[Item]| items.iter().any(|i| matches!(i, Item::Table(_) | Item::Rule(_)));
        let in_blocks = decl
            .items
            .iter()
            .any(|i| matches!(i, Item::Block(b) if written(&b.items)));
        if rules.is_empty() && !written(&decl.items) && !in_blocks {
            self.error(
                format!("system `{}` has no rules", decl.name.name),
                decl.name.span,
                "declared here",
                "add a `table OUTPUT { ... }` or rules `if VAR is TERM then OUTPUT is TERM`",
            );
        } else if rules.is_empty() && self.error_count() == errors_before {
            self.error(
                format!("every rule of system `{}` is in a disabled rule block", decl.name.name),
                decl.name.span,
                "nothing to evaluate",
                "enable a block (remove `disabled`), or add rules outside the disabled blocks",
            );
        }
        let mut output_ops = output_ops;
        let implied = Implied {
            blocks: &blocks,
            rules: &rules,
            outputs: &outputs,
            sys: ops,
        };
        self.block_implications(decl, &implied, &mut output_ops);
        self.conflicts(&rules, &inputs, &outputs);
        self.cycles(&rules, &outputs);
        self.own_gated_reads(&blocks, &rules, &outputs);
        if self.error_count() > errors_before {
            return None;
        }
        self.coverage_warnings(&inputs, &outputs, &rules);
        self.usage_warnings(&inputs, &outputs, &rules, sugeno);
        let outputs = outputs
            .into_iter()
            .zip(output_ops)
            .map(|(o, ops)| {
                let mid = 0.5 * (o.var.universe.lo + o.var.universe.hi);
                Output {
                    default: o.default.unwrap_or(mid),
                    var: o.var,
                    ops,
                }
            })
            .collect();
        Some(System {
            name: decl.name.name.clone(),
            inputs: inputs.into_iter().map(|v| v.var).collect(),
            outputs,
            ops,
            rules,
            tables,
            blocks,
            norms: std::mem::take(&mut self.norm_formulas),
            hedges: std::mem::take(&mut self.hedge_formulas),
            span: decl.span,
        })
    }

    /// The named rule blocks (`rules NAME ... { ... }`), their rules checked into `ctx`
    /// (enabled blocks, after the rules written outside any block) or kept aside (disabled
    /// ones). Empty when the system has no named block.
    fn blocks(&mut self, decl: &ast::SystemDecl, ctx: &mut RuleCtx, sys: Operators) -> Vec<RuleBlock> {
        let named: Vec<&ast::BlockDecl> = decl
            .items
            .iter()
            .filter_map(|i| match i {
                Item::Block(b) => Some(b),
                _ => None,
            })
            .collect();
        if named.is_empty() {
            return Vec::new();
        }
        let mut blocks = Vec::new();
        if !ctx.rules.is_empty() {
            blocks.push(RuleBlock {
                name: String::new(),
                and: sys.and,
                or: sys.or,
                implication: None,
                activation: sys.activation,
                enabled: true,
                rules: 0..ctx.rules.len(),
                disabled_rules: Vec::new(),
                span: decl.span,
            });
        }
        let mut names: HashMap<&str, Span> = HashMap::new();
        for b in named {
            if let Some(first) = names.insert(&b.name.name, b.name.span) {
                self.duplicate("rule block", &b.name, first);
            }
            let mut ops = sys;
            let mut implication = None;
            let mut seen: HashMap<&str, Span> = HashMap::new();
            for s in &b.settings {
                if let Some(first) = seen.insert(&s.key.name, s.span) {
                    self.duplicate("setting", &s.key, first);
                    continue;
                }
                if matches!(s.key.name.as_str(), "aggregation" | "defuzzifier") {
                    self.error(
                        format!("`{}` is an output's operator, not a rule block's", s.key.name),
                        s.key.span,
                        "not a rule block's operator",
                        format!(
                            "a rule block sets `and`, `or`, `implication` and `activation`; write `{}` as a system setting or in an output's `with ...`",
                            s.key.name
                        ),
                    );
                    continue;
                }
                self.setting(s, &mut ops);
                if s.key.name == "implication" {
                    implication = Some(ops.implication);
                }
            }
            let start = ctx.rules.len();
            let mut aside = RuleCtx {
                inputs: ctx.inputs,
                outputs: ctx.outputs,
                rules: Vec::new(),
                tables: Vec::new(),
            };
            let target = if b.disabled.is_some() { &mut aside } else { &mut *ctx };
            for item in &b.items {
                match item {
                    Item::Table(t) => self.table(t, target),
                    Item::Rule(r) => self.single_rule(r, target),
                    _ => {}
                }
            }
            if b.items.is_empty() {
                self.warning(
                    format!("rule block `{}` has no rules", b.name.name),
                    b.name.span,
                    "empty block",
                    "add rules or tables between its braces, or remove the block",
                );
            }
            let mut disabled_rules = aside.rules;
            for r in &mut disabled_rules {
                r.origin = RuleOrigin::Single;
            }
            blocks.push(RuleBlock {
                name: b.name.name.clone(),
                and: ops.and,
                or: ops.or,
                implication,
                activation: ops.activation,
                enabled: b.disabled.is_none(),
                rules: start..ctx.rules.len(),
                disabled_rules,
                span: b.span,
            });
        }
        blocks
    }

    /// The implication of each Mamdani output some block with an implication of its own
    /// concludes about: an output has one. Its own (`with implication = ...`) comes first,
    /// then the blocks' (which must agree with it and with each other), then the system's;
    /// a block without an implication takes the output's.
    fn block_implications(&mut self, decl: &ast::SystemDecl, ctx: &Implied, output_ops: &mut [OutputOps]) {
        let Implied {
            blocks,
            rules,
            outputs,
            sys,
        } = *ctx;
        // Where each block writes `implication = ...`.
        let written = |b: &RuleBlock| {
            decl.items.iter().find_map(|i| match i {
                Item::Block(d) if d.span == b.span => d
                    .settings
                    .iter()
                    .find(|s| s.key.name == "implication")
                    .map(|s| s.value.span),
                _ => None,
            })
        };
        for (o, info) in outputs.iter().enumerate() {
            if info.var.terms.iter().any(|t| t.shape.is_sugeno()) {
                continue;
            }
            let name = &info.var.name;
            let own = info.settings.iter().find(|s| s.key.name == "implication");
            let own_imp = output_ops.get(o).and_then(|x| x.implication).unwrap_or(sys.implication);
            let mut first: Option<(&RuleBlock, Implication)> = None;
            for b in blocks.iter().filter(|b| b.enabled) {
                let Some(imp) = b.implication else { continue };
                let concludes = rules
                    .get(b.rules.clone())
                    .unwrap_or(&[])
                    .iter()
                    .any(|r| r.consequents.iter().any(|c| c.output == o));
                if !concludes {
                    continue;
                }
                let at = written(b).unwrap_or(b.span);
                let imp_name = crate::norms::tnorm(imp).fz;
                let clash = match (own, first) {
                    (Some(s), _) if own_imp != imp => Some((
                        format!("rule block `{}` implies `{name}` with `{imp_name}`, but `{name}` sets an implication of its own", b.name),
                        format!(
                            "an output has one implication: `{name}` sets `{}` on line {}; give the block the same, or remove one of the two",
                            s.value.name,
                            self.line_of(s.span)
                        ),
                    )),
                    (None, Some((fb, fi))) if fi != imp => Some((
                        format!("rule blocks `{}` and `{}` imply `{name}` differently", fb.name, b.name),
                        format!(
                            "an output has one implication (fuzzylite sets it per block): `{}` on line {} sets `{}`; give both blocks the same, or set it once on the output (`output {name} ... with implication = ...`)",
                            fb.name,
                            self.line_of(fb.span),
                            crate::norms::tnorm(fi).fz
                        ),
                    )),
                    _ => None,
                };
                if let Some((msg, hint)) = clash {
                    self.error(msg, at, "another implication", hint);
                    break;
                }
                if first.is_none() {
                    first = Some((b, imp));
                }
            }
            if let (None, Some((_, imp)), Some(x)) = (own, first, output_ops.get_mut(o)) {
                x.implication = (imp != sys.implication).then_some(imp);
            }
        }
    }

    /// Refuse a system with more than [`crate::limits::MAX_RULES`] rules (filled table cells
    /// included) before any is built.
    fn within_rule_limit(&mut self, decl: &ast::SystemDecl) -> bool {
        let count = |i: &Item| match i {
            Item::Rule(_) => 1,
            Item::Table(t) => t
                .rows
                .iter()
                .map(|r| r.cells.iter().filter(|c| c.term.is_some()).count())
                .sum(),
            _ => 0,
        };
        let rules: usize = decl
            .items
            .iter()
            .map(|i| match i {
                Item::Block(b) => b.items.iter().map(count).sum(),
                other => count(other),
            })
            .sum();
        let limit = crate::limits::MAX_RULES;
        if rules > limit {
            self.error(
                format!(
                    "system `{}` has {rules} rules, more than the limit of {limit}",
                    decl.name.name
                ),
                decl.name.span,
                "too many rules",
                "split the system into smaller systems (fuzzy-dsl/README.md lists the limits)",
            );
        }
        rules <= limit
    }

    fn error_count(&self) -> usize {
        self.diags.iter().filter(|d| d.is_error()).count()
    }

    // ---- variables and terms ----------------------------------------------------------

    fn finite(&mut self, n: &Number, what: &str) -> bool {
        if n.value.abs() <= crate::limits::MAX_MAGNITUDE {
            return true;
        }
        if n.value.is_finite() {
            let (lim, m) = (crate::limits::MAX_MAGNITUDE, n.value);
            self.error(
                format!("{what} ({m:e}) is beyond the limit of ±{lim:e}"),
                n.span,
                "too large",
                "every number must lie within ±1e100, so that widths, slopes and centroid moments stay finite; rescale the variable",
            );
            return false;
        }
        self.error(
            format!("{what} is not a finite number"),
            n.span,
            "not finite",
            "numbers must be finite (check for a division by zero or an exponent that is too large)",
        );
        false
    }

    fn variable(&mut self, d: &ast::VarDecl, is_output: bool) -> Option<VarInfo> {
        let before = self.error_count();
        self.owner = is_output.then(|| d.name.name.clone());
        let ok_bounds = self.finite(&d.lo, "the lower bound") & self.finite(&d.hi, "the upper bound");
        // A single point `[x, x]` is MATLAB's (juggler's output): allowed where no set over
        // the universe is defuzzified, decided once the terms are known.
        let point = ok_bounds && d.lo.value == d.hi.value;
        if ok_bounds && d.lo.value > d.hi.value {
            self.error(
                format!(
                    "the universe of `{}` is empty: [{}, {}]",
                    d.name.name, d.lo.value, d.hi.value
                ),
                d.universe_span,
                "lower bound must be below upper bound",
                "write the universe as `in [lo, hi]` with lo < hi",
            );
        }
        if !is_output {
            if let Some(def) = d.default {
                self.error(
                    "an input cannot have a default",
                    def.span,
                    "only outputs have defaults",
                    "`default` gives an output's value when no rule fires; remove it from the input",
                );
            }
        }
        let default = match d.default {
            // `default nan` (fuzzylite's "no value") as written, not a NaN from `0/0`.
            Some(n) if n.value.is_nan() && self.written(n.span).eq_ignore_ascii_case("nan") => Some(f64::NAN),
            Some(n) if self.finite(&n, "the default") => Some(n.value),
            _ => None,
        };
        if self.error_count() > before {
            return None;
        }
        let universe = Universe {
            lo: d.lo.value,
            hi: d.hi.value,
        };
        let count = match &d.terms {
            TermSet::Triangles { names, .. } => names.len(),
            TermSet::Explicit(defs) => defs.len(),
        };
        if count > crate::limits::MAX_TERMS {
            self.error(
                format!(
                    "`{}` has {count} terms, more than the limit of {}",
                    d.name.name,
                    crate::limits::MAX_TERMS
                ),
                d.name.span,
                "too many terms",
                "use fewer terms (fuzzy-dsl/README.md lists the limits)",
            );
            return None;
        }
        let terms = match &d.terms {
            TermSet::Triangles { names, span } => self.triangles(names, *span, universe),
            TermSet::Explicit(defs) => self.explicit_terms(&d.name, defs, universe),
        }?;
        if terms.is_empty() && is_output {
            self.error(
                format!("`{}` has no terms", d.name.name),
                d.name.span,
                "declared here",
                "give the terms as `= triangles(A, B, C)` or in a `{ NAME = shape(...) }` block",
            );
            return None;
        }
        if terms.is_empty() {
            // MATLAB's `NumMFs=0` on an unused input (slcp1, sltbu_fl).
            self.warning(
                format!("`{}` has no terms", d.name.name),
                d.name.span,
                "no rule can test it",
                "the input is taken and ignored; give it terms to use it in rules, or remove it",
            );
        }
        if point && !self.point_universe(d, &terms, is_output) {
            return None;
        }
        Some(VarInfo {
            var: Variable {
                name: d.name.name.clone(),
                universe,
                terms,
                span: d.span,
            },
            default,
            settings: d.settings.clone(),
        })
    }

    fn triangles(&mut self, names: &[Ident], span: Span, u: Universe) -> Option<Vec<Term>> {
        if names.len() < 2 {
            self.error(
                "`triangles` needs at least two terms",
                span,
                "too few terms",
                "the end terms sit on the universe bounds, so at least two names are needed",
            );
            return None;
        }
        if !self.unique_terms(names.iter()) {
            return None;
        }
        Some(
            triangle_partition(u, names.len())
                .into_iter()
                .zip(names)
                .map(|(shape, n)| Term {
                    name: n.name.clone(),
                    shape,
                    span: n.span,
                })
                .collect(),
        )
    }

    fn unique_terms<'n>(&mut self, names: impl Iterator<Item = &'n Ident>) -> bool {
        let mut seen: HashMap<&str, Span> = HashMap::new();
        let mut ok = true;
        for n in names {
            if let Some(first) = seen.insert(&n.name, n.span) {
                self.duplicate("term", n, first);
                ok = false;
            }
        }
        ok
    }

    /// A universe `[x, x]`: a warning on an input (every value is clipped to `x`) and on a
    /// Sugeno output (whose universe only gives the default); an error on a Mamdani output,
    /// which has no set to defuzzify. Whether it may stand.
    fn point_universe(&mut self, d: &ast::VarDecl, terms: &[Term], is_output: bool) -> bool {
        let msg = format!(
            "the universe of `{}` is a single point: [{}, {}]",
            d.name.name, d.lo.value, d.hi.value
        );
        // Singletons, constants and linear terms: Sugeno conclusions (FCL writes Sugeno
        // constants as singletons).
        let sugeno = !terms.is_empty() && terms.iter().all(|t| t.shape.is_sugeno());
        if is_output && !sugeno {
            self.error(
                msg,
                d.universe_span,
                "lower bound must be below upper bound",
                "a Mamdani output's set is defuzzified over its universe; write `in [lo, hi]` with lo < hi",
            );
            return false;
        }
        let hint = if is_output {
            "a Sugeno output's universe gives only its default; write `in [lo, hi]` with lo < hi"
        } else {
            "every value of the input is clipped to this point; write `in [lo, hi]` with lo < hi"
        };
        self.warning(msg, d.universe_span, "a single point", hint);
        true
    }

    fn explicit_terms(&mut self, var: &Ident, defs: &[ast::TermDecl], u: Universe) -> Option<Vec<Term>> {
        let unique = self.unique_terms(defs.iter().map(|d| &d.name));
        let terms: Vec<Option<Term>> = defs.iter().map(|d| self.term(var, d, u)).collect();
        let terms: Option<Vec<Term>> = terms.into_iter().collect();
        if unique {
            terms
        } else {
            None
        }
    }

    fn term(&mut self, var: &Ident, d: &ast::TermDecl, u: Universe) -> Option<Term> {
        if d.formula.is_some() || d.shape.name == "function" {
            return self.function_term(d);
        }
        let Some(info) = shapes::lookup(&d.shape.name) else {
            self.error(
                format!("unknown shape `{}`", d.shape.name),
                d.shape.span,
                "not a shape",
                format!("shapes are {}", shapes::keyword_list()),
            );
            return None;
        };
        let mut ps: Vec<f64> = d.params.iter().map(|n| n.value).collect();
        self.param_count(d, info, ps.len())?;
        for (i, n) in d.params.iter().enumerate() {
            if n.value.is_infinite() && info.direction_of(i).is_some() {
                continue;
            }
            if !self.finite(n, "a parameter") {
                return None;
            }
        }
        info.resolve_directions(&mut ps);
        self.shape_rules(var, d, info, &ps, u)?;
        Some(Term {
            name: d.name.name.clone(),
            shape: (info.build)(&ps),
            span: d.span,
        })
    }

    /// `NAME = function("formula")`: the formula parsed with the inputs, `x` and the outputs
    /// in scope. An output's formula may read the outputs declared before it (fuzzylite
    /// reads their values settled in this evaluation); a later output, its own, or any
    /// output from an input's formula is refused with its own message (fuzzylite would
    /// read a value from the previous evaluation), and so is an input named `x` (fuzzylite
    /// refuses it too: `x` is the term's own variable).
    fn function_term(&mut self, d: &ast::TermDecl) -> Option<Term> {
        let Some(f) = &d.formula else {
            self.error(
                "`function` takes a quoted formula",
                d.params_span,
                "not a formula",
                "write the formula in double quotes: `function(\"sin(e) / e\")`",
            );
            return None;
        };
        let mut scope: Vec<&str> = self.scope.inputs.iter().map(String::as_str).collect();
        scope.push("x");
        let n_in = scope.len();
        scope.extend(self.scope.outputs.iter().map(String::as_str));
        // The outputs this formula may read: those declared before its own (none on an input).
        let owner = self.owner.clone();
        let before = owner
            .as_ref()
            .map_or(0, |o| self.scope.outputs.iter().position(|n| n == o).unwrap_or(0));
        let list = |names: &[String]| names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ");
        let expr = match crate::expr::parse(&f.text, f.span.start, &scope) {
            Ok(e) => e,
            Err(mut ds) => {
                for d in &mut ds {
                    if d.message.starts_with("unknown name") {
                        let earlier = if before > 0 {
                            format!(
                                ", and the outputs declared before this one ({})",
                                list(&self.scope.outputs[..before])
                            )
                        } else {
                            String::new()
                        };
                        d.hint = Some(format!(
                            "a formula reads the inputs ({}) and `x` (a Sugeno term's firing strength, a membership function's variable){earlier}",
                            list(&self.scope.inputs)
                        ));
                    }
                }
                self.diags.append(&mut ds);
                return None;
            }
        };
        if self.scope.inputs.iter().any(|n| n == "x") {
            self.error(
                "a function term cannot be used in a system with an input named `x`",
                f.span,
                "`x` is ambiguous here",
                "in a formula `x` is the term's own variable (a Sugeno term's firing strength, a membership function's variable); rename the input (fuzzylite refuses it too)",
            );
            return None;
        }
        let mut ok = true;
        for (index, name, span) in expr.names() {
            let Some(j) = index.checked_sub(n_in).filter(|&j| j >= before) else {
                continue;
            };
            ok = false;
            match owner.as_deref() {
                None => self.error(
                    format!("an input's function term cannot read the output `{name}`"),
                    span,
                    "an output",
                    "the inputs are known before any output: a formula on an input reads the inputs and `x` (its value)",
                ),
                Some(own) if self.scope.outputs.get(j).is_some_and(|n| n == own) => self.error(
                    format!("a function term of `{own}` cannot read `{own}` itself"),
                    span,
                    "its own output",
                    "a formula reads the inputs, `x` and the outputs declared before its own; fuzzylite would read this output's value from the previous evaluation",
                ),
                Some(own) => self.error(
                    format!("a function term of `{own}` cannot read `{name}`, declared after it"),
                    span,
                    "a later output",
                    format!(
                        "a formula reads the outputs declared before its own (settled in this evaluation, as fuzzylite computes outputs in declaration order); declare `{name}` before `{own}`"
                    ),
                ),
            }
        }
        ok.then(|| Term {
            name: d.name.name.clone(),
            shape: Shape::Function {
                formula: shapes::Formula { expr },
                membership: false,
            },
            span: d.span,
        })
    }

    /// Whether a term has as many parameters as its shape takes.
    fn param_count(&mut self, d: &ast::TermDecl, info: &ShapeInfo, n: usize) -> Option<()> {
        let kw = info.keyword;
        let (msg, label) = match info.params {
            Params::Named(names) if n != names.len() => (
                format!("`{kw}` takes {} parameters, got {n}", names.len()),
                "wrong number of parameters",
            ),
            Params::Pairs if n % 2 != 0 => (
                format!("`{kw}` takes (x, membership) pairs, got {n} numbers"),
                "odd number of parameters",
            ),
            Params::Pairs if n < 4 => (
                format!("`{kw}` needs at least two points, got {}", n / 2),
                "too few points",
            ),
            Params::Coefficients if n == 0 => (format!("`{kw}` needs coefficients"), "no coefficients"),
            _ => return Some(()),
        };
        self.error(msg, d.params_span, label, info.signature);
        None
    }

    /// The shape's rules on its parameters (order, memberships, positivity) and whether
    /// its peak meets the universe.
    fn shape_rules(&mut self, var: &Ident, d: &ast::TermDecl, info: &ShapeInfo, ps: &[f64], u: Universe) -> Option<()> {
        if let Some(broken) = info.rules.iter().find_map(|r| r.broken(ps)) {
            let name = &d.name.name;
            let (msg, label, hint) = match broken {
                Broken::Order(hint) => (format!("the points of `{name}` are out of order"), "out of order", hint),
                Broken::Membership(hint) => (
                    format!("a membership of `{name}` is outside [0, 1]"),
                    "membership out of range",
                    hint,
                ),
                Broken::Degenerate(hint) => (format!("degenerate shape for `{name}`"), "degenerate", hint),
            };
            self.error(msg, d.params_span, label, hint);
            return None;
        }
        if let Some((lo, hi)) = info.peak.interval(ps) {
            if hi < u.lo || lo > u.hi {
                // MATLAB allows it (invkine1/2, membrn1): a warning, not a refusal.
                self.warning(
                    format!("`{}` lies outside the universe of `{}`", d.name.name, var.name),
                    d.params_span,
                    "peak outside the universe",
                    format!(
                        "the universe is [{}, {}]; inside it the term never reaches its peak, so rules on it fire at most partially",
                        u.lo, u.hi
                    ),
                );
            }
        }
        Some(())
    }

    /// Warn about a function term used as a membership function whose values leave
    /// `[0, 1]` (or are NaN) on its variable's universe, sampled at 1001 evenly spaced points
    /// (only formulas of `x` alone: the others depend on the inputs), naming the farthest
    /// value. Such values are used as they come, as fuzzylite does, except NaN, which counts
    /// as 0.
    fn membership_range(&mut self, var: &Variable) {
        let n_in = self.scope.inputs.len();
        let inputs = vec![f64::NAN; n_in];
        for t in &var.terms {
            let Shape::Function {
                formula,
                membership: true,
            } = &t.shape
            else {
                continue;
            };
            if formula.expr.names().iter().any(|(i, _, _)| *i != n_in) {
                continue;
            }
            let u = var.universe;
            // The farthest value from [0, 1] (a NaN first), the first where several tie.
            let distance = |m: f64| if m.is_nan() { f64::INFINITY } else { (-m).max(m - 1.0) };
            let outside = (0..=1000)
                .map(|i| {
                    if i == 1000 {
                        u.hi
                    } else {
                        u.lo + i as f64 * (u.hi - u.lo) / 1000.0
                    }
                })
                .map(|x| (x, formula.eval(&inputs, x, &[])))
                .filter(|&(_, m)| distance(m) > 0.0)
                .fold(None, |worst: Option<(f64, f64)>, (x, m)| match worst {
                    Some((_, w)) if distance(w) >= distance(m) => worst,
                    _ => Some((x, m)),
                });
            if let Some((x, m)) = outside {
                self.warning(
                    format!(
                        "the membership function `{}` of `{}` is {} at x = {}, outside [0, 1]",
                        t.name,
                        var.name,
                        crate::show::number(m),
                        crate::show::number(x)
                    ),
                    formula.expr.span,
                    "leaves [0, 1]",
                    "fuzzylite uses a formula's values as they are, and so does .fz (a NaN counts as 0): below 0 it lowers a sum aggregation, above 1 it passes the firing strength under product implication; clamp it if that is not meant: `max(0, min(1, ...))`",
                );
            }
        }
    }

    /// Whether the system is Sugeno; reports mixed or misplaced Sugeno terms (function terms
    /// are sorted by [`function_kinds`] first).
    fn sugeno_kind(&mut self, inputs: &[VarInfo], outputs: &[VarInfo], decl: &ast::SystemDecl) -> bool {
        for v in inputs {
            for t in &v.var.terms {
                if t.shape.is_function_membership() {
                    // A membership function of the input's value.
                } else if !t.shape.info().membership {
                    self.error(
                        format!("input term `{}` is a Sugeno output shape", t.name),
                        t.span,
                        "not a membership function",
                        "`constant` and `linear` are for Sugeno outputs; inputs need membership functions",
                    );
                }
            }
        }
        let is_sugeno = |t: &Term| t.shape.is_sugeno();
        // The system's defuzzifier is Sugeno by default when every output is; a hybrid
        // system's Sugeno outputs get their own (see `output_operators`).
        let sugeno = !outputs.is_empty() && outputs.iter().all(|o| o.var.terms.iter().any(is_sugeno));
        for o in outputs {
            let this = o.var.terms.iter().any(is_sugeno);
            for t in &o.var.terms {
                if is_sugeno(t) != this {
                    self.error(
                        format!("`{}` mixes Sugeno and Mamdani output terms", o.var.name),
                        t.span,
                        if this { "a membership function" } else { "a Sugeno term" },
                        "an output's terms are either all Mamdani sets or all Sugeno terms (singleton, constant, linear, function); different outputs may differ",
                    );
                }
                if let Shape::Linear { coeffs } = &t.shape {
                    if coeffs.len() != inputs.len() + 1 {
                        self.error(
                            format!(
                                "`linear` for `{}` needs {} coefficients, got {}",
                                t.name,
                                inputs.len() + 1,
                                coeffs.len()
                            ),
                            t.span,
                            "wrong number of coefficients",
                            "one coefficient per input, in declaration order, then the constant",
                        );
                    }
                }
            }
        }
        let _ = decl;
        sugeno
    }

    // ---- operators --------------------------------------------------------------------

    fn operators(&mut self, decl: &ast::SystemDecl, sugeno: bool) -> Operators {
        let mut ops = Operators::default();
        if sugeno {
            ops.defuzzifier = Defuzzifier::WeightedAverage;
        }
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for item in &decl.items {
            let Item::Setting(s) = item else { continue };
            if let Some(first) = seen.insert(&s.key.name, s.span) {
                self.duplicate("setting", &s.key, first);
                continue;
            }
            self.setting(s, &mut ops);
        }
        ops
    }

    /// Each output's own operators (`with ...`), and the defuzzifier kind of every output:
    /// an output without a defuzzifier of its own whose kind (Mamdani or Sugeno) differs
    /// from the system's takes its kind's default (centroid, weighted average) when the
    /// system's is not written, and is an error when it is. Settings equal to the
    /// system's are dropped, so a model has overrides only where they differ.
    fn output_operators(&mut self, decl: &ast::SystemDecl, outputs: &[VarInfo], sys: Operators) -> Vec<OutputOps> {
        let written = decl.items.iter().find_map(|i| match i {
            Item::Setting(s) if s.key.name == "defuzzifier" => Some(s),
            _ => None,
        });
        let hybrid = outputs.iter().any(|o| o.var.terms.iter().any(|t| t.shape.is_sugeno()))
            && outputs.iter().any(|o| !o.var.terms.iter().any(|t| t.shape.is_sugeno()));
        let mut all = Vec::with_capacity(outputs.len());
        for o in outputs {
            let sugeno = o.var.terms.iter().any(|t| t.shape.is_sugeno());
            let mut own = sys;
            let mut seen: HashMap<&str, Span> = HashMap::new();
            let (mut lock_previous, mut lock_range) = (false, false);
            for s in &o.settings {
                if let Some(first) = seen.insert(&s.key.name, s.span) {
                    self.duplicate("setting", &s.key, first);
                    continue;
                }
                match s.key.name.as_str() {
                    "lock_previous" => lock_previous = true,
                    "lock_range" => lock_range = true,
                    _ => {}
                }
                if s.value.name.is_empty() {
                    continue;
                }
                if matches!(s.key.name.as_str(), "and" | "or" | "activation") {
                    self.error(
                        format!("`{}` is set for the whole system, not per output", s.key.name),
                        s.key.span,
                        "not an output's operator",
                        format!("an output sets its implication, aggregation and defuzzifier; write `{}` as a system setting", s.key.name),
                    );
                    continue;
                }
                self.setting(s, &mut own);
            }
            let set = |key: &str| seen.contains_key(key);
            let mut ops = OutputOps {
                implication: set("implication").then_some(own.implication),
                aggregation: set("aggregation").then_some(own.aggregation),
                defuzzifier: set("defuzzifier").then_some(own.defuzzifier),
                lock_previous,
                lock_range,
            };
            let d = own.defuzzifier;
            // A weighted defuzzifier on monotone terms is Tsukamoto's method.
            let monotone = !o.var.terms.is_empty() && o.var.terms.iter().all(|t| t.shape.to_mf().is_monotone());
            // Inverse Tsukamoto (`weighted_average(inverse_tsukamoto)`) on membership functions.
            let fits = |d: Defuzzifier| match d {
                Defuzzifier::InverseTsukamoto { .. } => !sugeno,
                _ => d.is_sugeno() == sugeno || (d.is_sugeno() && monotone),
            };
            match o.settings.iter().find(|s| s.key.name == "defuzzifier") {
                Some(s) if !fits(d) => {
                    self.defuzzifier_kind_error(s, sugeno, Some(&o.var.name));
                }
                Some(_) => {}
                None if fits(d) || self.kind_unknown => {}
                None => match written {
                    Some(s) => self.defuzzifier_kind_error(s, sugeno, hybrid.then_some(&o.var.name)),
                    None if sugeno => ops.defuzzifier = Some(Defuzzifier::WeightedAverage),
                    None => ops.defuzzifier = Some(Defuzzifier::Centroid(None)),
                },
            }
            if ops.implication == Some(sys.implication) {
                ops.implication = None;
            }
            // A Sugeno output's own aggregation groups its terms' activations; the system's
            // does not apply to it, so it is kept even when the two agree.
            if ops.aggregation == Some(sys.aggregation) && !sugeno {
                ops.aggregation = None;
            }
            if ops.defuzzifier == Some(sys.defuzzifier) {
                ops.defuzzifier = None;
            }
            all.push(ops);
        }
        all
    }

    /// A defuzzifier `s` of the wrong kind for an output (named when the system mixes kinds).
    fn defuzzifier_kind_error(&mut self, s: &ast::Setting, sugeno: bool, output: Option<&str>) {
        let inverse = s.arg.is_none() && s.grid.as_ref().is_some_and(|k| k.name == "inverse_tsukamoto");
        if sugeno && inverse {
            let what = output.map_or("the system's outputs have".to_string(), |o| format!("`{o}` has"));
            self.error(
                format!("inverse Tsukamoto is for membership functions, and {what} Sugeno terms"),
                Span::new(
                    s.value.span.start,
                    s.grid.as_ref().map_or(s.value.span.end, |k| k.span.end + 1),
                ),
                "not for Sugeno terms",
                format!(
                    "write `{}` alone: singleton, constant, linear and function terms are weighted by their values",
                    s.value.name
                ),
            );
            return;
        }
        let (msg, hint) = match (sugeno, output) {
            (true, None) => (
                "a Sugeno system needs weighted_average or weighted_sum".to_string(),
                "its outputs are singleton, constant, linear or function terms".to_string(),
            ),
            (false, None) => (
                "weighted_average and weighted_sum are for Sugeno systems".to_string(),
                "Mamdani outputs need centroid, bisector, mom, som or lom; for fuzzylite's inverse Tsukamoto (z = μ(w), `TakagiSugeno` on membership functions) write `weighted_average(inverse_tsukamoto)`".to_string(),
            ),
            (true, Some(o)) => (
                format!("the Sugeno output `{o}` needs weighted_average or weighted_sum"),
                format!("its terms are Sugeno terms; write `with defuzzifier = weighted_average` in the declaration of `{o}`"),
            ),
            (false, Some(o)) => (
                format!("the Mamdani output `{o}` needs centroid, bisector, mom, som or lom"),
                format!("its terms are membership functions; write e.g. `with defuzzifier = centroid` in the declaration of `{o}`, or `weighted_average(inverse_tsukamoto)` for fuzzylite's inverse Tsukamoto (z = μ(w))"),
            ),
        };
        self.error(msg, s.value.span, "wrong kind of defuzzifier", hint);
    }

    /// The index in [`System::norms`] of the formula of setting `s` (`KEY = function("...")`),
    /// parsed with `a` and `b` in scope; the same setting read again (for an output, a block)
    /// gets the same index. `None` after reporting an error in it.
    fn norm_formula(&mut self, s: &ast::Setting, key: &str) -> Option<usize> {
        let f = s.formula.as_ref()?;
        if let Some(i) = self.norm_formulas.iter().position(|n| n.span == f.span) {
            return Some(i);
        }
        let family = if matches!(key, "and" | "implication") {
            "T-norm"
        } else {
            "S-norm"
        };
        let expr = self.formula_of(
            f,
            &["a", "b"],
            &format!("a {family}'s formula reads `a` and `b` (the two values it combines), constants and functions; not the system's variables"),
        )?;
        self.norm_formulas.push(NormFormula {
            name: String::new(),
            text: f.text.clone(),
            expr,
            span: f.span,
        });
        Some(self.norm_formulas.len() - 1)
    }

    /// A norm's or hedge's formula parsed with `scope` (its errors located in the file,
    /// unknown names with `hint`).
    fn formula_of(&mut self, f: &ast::Formula, scope: &[&str], hint: &str) -> Option<crate::expr::Expr> {
        match crate::expr::parse(&f.text, f.span.start, scope) {
            Ok(e) => Some(e),
            Err(mut ds) => {
                for d in &mut ds {
                    if d.message.starts_with("unknown name") {
                        d.hint = Some(hint.to_string());
                    }
                }
                self.diags.append(&mut ds);
                None
            }
        }
    }

    /// The system's expression hedges (`hedge NAME = function("...")`), into
    /// `hedge_formulas`: a name must be new (not a built-in hedge, `any`, nor another
    /// expression hedge) and the formula read `x` only.
    fn hedge_defs(&mut self, decl: &ast::SystemDecl) {
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for item in &decl.items {
            let Item::Hedge(h) = item else { continue };
            let name = h.name.name.as_str();
            if crate::norms::hedge_named(name).is_some() || name == "any" {
                self.error(
                    format!("`{name}` is a built-in hedge"),
                    h.name.span,
                    "already a hedge",
                    format!(
                        "an expression hedge needs a name of its own (the built-in ones are {}, and `any`)",
                        crate::norms::hedge_list()
                    ),
                );
                continue;
            }
            if let Some(first) = seen.insert(name, h.name.span) {
                self.duplicate("hedge", &h.name, first);
                continue;
            }
            let Some(f) = &h.formula else {
                self.failed_hedges.push(name.to_string());
                self.error(
                    format!("the hedge `{name}` has no formula"),
                    h.span,
                    "no formula",
                    "write the formula in double quotes: `hedge barely = function(\"x ^ 1.3\")`",
                );
                continue;
            };
            let Some(expr) = self.formula_of(
                f,
                &["x"],
                "a hedge's formula reads `x` (the membership it modifies), constants and functions; not the system's variables",
            ) else {
                self.failed_hedges.push(name.to_string());
                continue;
            };
            self.hedge_formulas.push(NormFormula {
                name: name.to_string(),
                text: f.text.clone(),
                expr,
                span: f.span,
            });
        }
    }

    fn setting(&mut self, s: &ast::Setting, ops: &mut Operators) {
        if s.key.name == "activation" {
            if let Some(a) = self.activation(s) {
                ops.activation = a;
            }
            return;
        }
        if s.formula.is_some() {
            match s.key.name.as_str() {
                key @ ("and" | "or" | "implication" | "aggregation") => {
                    if let Some(i) = self.norm_formula(s, key) {
                        match key {
                            "and" => ops.and = Norm::Function(i),
                            "or" => ops.or = Norm::Function(i),
                            "implication" => ops.implication = Norm::Function(i),
                            _ => ops.aggregation = Norm::Function(i),
                        }
                    }
                }
                key => self.error(
                    format!("`{key}` cannot be a formula"),
                    s.value.span,
                    "a formula",
                    "only the norms are formulas: `and`, `or`, `implication` and `aggregation` take `function(\"...\")` of `a` and `b` (fuzzylite's NormFunction)",
                ),
            }
            return;
        }
        let v = s.value.name.as_str();
        let choices = match s.key.name.as_str() {
            "and" => crate::norms::tnorm_named(v)
                .map(|t| ops.and = t.into())
                .ok_or_else(|| format!("a T-norm: {}", crate::norms::tnorm_list())),
            "or" => crate::norms::snorm_named(v)
                .map(|t| ops.or = t.into())
                .ok_or_else(|| format!("an S-norm: {}", crate::norms::snorm_list())),
            "implication" => crate::norms::tnorm_named(v)
                .map(|t| ops.implication = t.into())
                .ok_or_else(|| format!("a T-norm: {}", crate::norms::tnorm_list())),
            "aggregation" => crate::norms::snorm_named(v)
                .map(|t| ops.aggregation = t.into())
                .ok_or_else(|| format!("an S-norm: {}", crate::norms::snorm_list())),
            _ => self.defuzzifier(s, ops).map_err(str::to_string),
        };
        if let Err(expected) = choices {
            let key = s.key.name.as_str();
            let wrong_family = match key {
                "and" | "implication" => crate::norms::snorm_named(v).map(|_| ("an S-norm", "`or` and `aggregation`")),
                "or" | "aggregation" => crate::norms::tnorm_named(v).map(|_| ("a T-norm", "`and` and `implication`")),
                _ => None,
            };
            match wrong_family {
                Some((family, keys)) => self.error(
                    format!("`{v}` is {family}, which {keys} take, not `{key}`"),
                    s.value.span,
                    family,
                    format!("`{key}` takes {expected}"),
                ),
                None => self.error(
                    format!("unknown {key} operator `{v}`"),
                    s.value.span,
                    "not an operator",
                    format!("`{key}` takes {expected}"),
                ),
            }
            return;
        }
        if s.key.name != "defuzzifier" {
            if let Some(arg) = &s.arg {
                self.error(
                    format!("`{}` takes no argument", s.key.name),
                    arg.span,
                    "unexpected argument",
                    "only the defuzzifier takes an argument (a sample count)",
                );
            }
        }
    }

    /// `activation = general | proportional | first(N, T) | last(N, T) | highest(N) |
    /// lowest(N) | threshold(OP T)` (fuzzylite's defaults for what is left out: `N = 1`,
    /// `T = 0`, `OP` `>`).
    fn activation(&mut self, s: &ast::Setting) -> Option<Activation> {
        let v = s.value.name.as_str();
        let Some(&(_, fuzzylite, takes)) = crate::norms::ACTIVATIONS.iter().find(|(n, _, _)| *n == v) else {
            self.error(
                format!("unknown activation method `{v}`"),
                s.value.span,
                "not an activation method",
                format!(
                    "`activation` takes {}",
                    crate::norms::ACTIVATIONS
                        .iter()
                        .map(|(n, _, t)| format!("{n}{t}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
            return None;
        };
        let bad = |me: &mut Self, span: Span, what: &str| {
            me.error(
                format!("`{v}` {what}"),
                span,
                "unexpected",
                format!("write `activation = {v}{takes}` (fuzzylite's `{fuzzylite}`)"),
            );
        };
        if let Some(c) = &s.comparator {
            if v != "threshold" {
                {
                    bad(self, c.span, "takes no comparison (only `threshold` does)");
                    return None;
                }
            }
        }
        let count = |me: &mut Self, n: Option<Number>| -> Option<u32> {
            match n {
                None => Some(1),
                Some(n) if n.value.fract() == 0.0 && n.value >= 1.0 && n.value <= 1e9 => Some(n.value as u32),
                Some(n) => {
                    bad(me, n.span, "takes a whole number of rules, at least 1");
                    None
                }
            }
        };
        let level = |me: &mut Self, t: Option<Number>| -> Option<f64> {
            match t {
                None => Some(0.0),
                Some(t) if t.value.is_finite() => Some(t.value),
                Some(t) => {
                    bad(me, t.span, "takes a finite threshold");
                    None
                }
            }
        };
        match v {
            "general" | "proportional" => {
                if let Some(a) = s.arg {
                    {
                        bad(self, a.span, "takes no argument");
                        return None;
                    }
                }
                Some(if v == "general" {
                    Activation::General
                } else {
                    Activation::Proportional
                })
            }
            "first" | "last" => {
                let n = count(self, s.arg)?;
                let threshold = level(self, s.arg2)?;
                Some(if v == "first" {
                    Activation::First { n, threshold }
                } else {
                    Activation::Last { n, threshold }
                })
            }
            "highest" | "lowest" => {
                if let Some(t) = s.arg2 {
                    {
                        bad(self, t.span, "takes one argument, the number of rules");
                        return None;
                    }
                }
                let n = count(self, s.arg)?;
                Some(if v == "highest" {
                    Activation::Highest { n }
                } else {
                    Activation::Lowest { n }
                })
            }
            _ => {
                if let Some(t) = s.arg2 {
                    {
                        bad(self, t.span, "takes one threshold");
                        return None;
                    }
                }
                let op = match s.comparator.as_ref().map(|c| (c.name.as_str(), c.span)) {
                    None | Some((">", _)) => Comparator::Greater,
                    Some((">=", _)) => Comparator::GreaterEqual,
                    Some(("<", _)) => Comparator::Less,
                    Some(("<=", _)) => Comparator::LessEqual,
                    Some(("==", _)) => Comparator::Equal,
                    Some(("!=", _)) => Comparator::NotEqual,
                    Some((_, span)) => {
                        bad(self, span, "takes a comparison: >=, >, <=, <, == or !=");
                        return None;
                    }
                };
                let threshold = level(self, s.arg)?;
                Some(Activation::Threshold { op, threshold })
            }
        }
    }

    fn defuzzifier(&mut self, s: &ast::Setting, ops: &mut Operators) -> Result<(), &'static str> {
        let v = s.value.name.as_str();
        // A name alone in the parentheses is a weighted defuzzifier's kind, read below.
        let grid = match s.arg.and(s.grid.as_ref()) {
            None => Grid::Midpoint,
            Some(g) if g.name == "midpoint" => Grid::Midpoint,
            Some(g) if g.name == "linspace" => Grid::Linspace,
            Some(g) => {
                self.error(
                    format!("unknown sample grid `{}`", g.name),
                    g.span,
                    "not a grid",
                    "the grid is `midpoint` (n midpoints, the default) or `linspace` (n points including both bounds, as MATLAB)",
                );
                Grid::Midpoint
            }
        };
        let res = match s.arg {
            None => None,
            Some(n) if n.value.fract() == 0.0 && n.value >= 1.0 && n.value <= 1e8 => {
                if grid == Grid::Linspace && n.value < 2.0 {
                    self.error(
                        "a `linspace` grid needs at least 2 samples",
                        n.span,
                        "too few samples",
                        "the samples include both bounds of the universe; MATLAB uses `centroid(101, linspace)`",
                    );
                }
                Some(Sampling {
                    n: n.value as u32,
                    grid,
                })
            }
            Some(n) => {
                self.error(
                    "the sample count must be a whole number from 1 to 100000000",
                    n.span,
                    "not a sample count",
                    "write e.g. `centroid(100)` for the midpoint rule on 100 samples, or `centroid` for the exact centroid",
                );
                None
            }
        };
        let d = match v {
            "centroid" | "cog" => Defuzzifier::Centroid(res),
            "bisector" => Defuzzifier::Bisector(res),
            "mom" | "mean_of_maximum" => Defuzzifier::MeanOfMaximum(res),
            "som" | "smallest_of_maximum" => Defuzzifier::SmallestOfMaximum(res),
            "lom" | "largest_of_maximum" => Defuzzifier::LargestOfMaximum(res),
            "weighted_average" | "wtaver" | "weighted_sum" | "wtsum" => {
                let average = matches!(v, "weighted_average" | "wtaver");
                match (&s.grid, s.arg) {
                    (Some(k), None) if k.name == "inverse_tsukamoto" => Defuzzifier::InverseTsukamoto { average },
                    (Some(k), None) => {
                        self.error(
                            format!("unknown kind of weighted defuzzifier `{}`", k.name),
                            k.span,
                            "not a kind",
                            format!("the kind is `inverse_tsukamoto` (fuzzylite's `TakagiSugeno` on membership functions: z = μ(w)), as in `{v}(inverse_tsukamoto)`; without it, `{v}` alone"),
                        );
                        return Ok(());
                    }
                    _ if average => Defuzzifier::WeightedAverage,
                    _ => Defuzzifier::WeightedSum,
                }
            }
            _ => return Err("centroid, bisector, mom, som, lom, weighted_average or weighted_sum"),
        };
        if s.arg.is_none() {
            if let (Some(g), false) = (&s.grid, matches!(d, Defuzzifier::InverseTsukamoto { .. })) {
                self.error(
                    format!("`{v}` takes no kind"),
                    g.span,
                    "unexpected argument",
                    "only weighted_average and weighted_sum take a kind: `weighted_average(inverse_tsukamoto)`; centroid, bisector, mom, som and lom take a sample count, as `centroid(100, linspace)`",
                );
            }
        }
        if d.is_sugeno() && s.arg.is_some() {
            self.error(
                format!("`{v}` takes no argument"),
                s.arg.map_or(s.span, |a| a.span),
                "unexpected argument",
                "only centroid, bisector, mom, som and lom take a sample count",
            );
        }
        ops.defuzzifier = d;
        Ok(())
    }

    // ---- rules ------------------------------------------------------------------------

    fn resolve_var<'v>(
        &mut self,
        id: &Ident,
        vars: &'v [VarInfo],
        other: &[VarInfo],
        role: &str,
    ) -> Option<(usize, &'v VarInfo)> {
        if let Some(i) = vars.iter().position(|v| v.var.name == id.name) {
            return Some((i, &vars[i]));
        }
        if self.broken.contains(&id.name) {
            return None; // already reported where it is declared
        }
        let names = vars.iter().map(|v| v.var.name.as_str()).collect::<Vec<_>>().join(", ");
        if other.iter().any(|v| v.var.name == id.name) {
            let other_role = if role == "input" { "output" } else { "input" };
            self.error(
                format!("`{}` is an {other_role}, not an {role}", id.name),
                id.span,
                format!("expected an {role}").as_str(),
                format!("the {role}s are {names}"),
            );
        } else {
            self.error(
                format!("unknown {role} `{}`", id.name),
                id.span,
                format!("no such {role}").as_str(),
                if names.is_empty() {
                    format!("the system declares no {role}s")
                } else {
                    format!("the {role}s are {names}")
                },
            );
        }
        None
    }

    fn resolve_term(&mut self, name: &str, span: Span, v: &VarInfo, role: &str) -> Option<usize> {
        if let Some(i) = v.var.term_index(name) {
            return Some(i);
        }
        let names = v
            .var
            .terms
            .iter()
            .map(|t| t.name.as_str())
            .collect::<Vec<_>>()
            .join(", ");
        self.error(
            format!("unknown term `{name}` of {role} `{}`", v.var.name),
            span,
            format!("not a term of `{}`", v.var.name).as_str(),
            format!("the terms of `{}` are {names}", v.var.name),
        );
        None
    }

    fn table(&mut self, t: &ast::TableDecl, ctx: &mut RuleCtx) {
        if t.row_var.name.is_empty() || t.columns.is_empty() {
            self.error(
                "a table must start with a header naming its inputs and column terms",
                t.header_span,
                "not a header",
                "write the first line as `ROW_INPUT \\ COLUMN_INPUT | TERM TERM ...`",
            );
            return;
        }
        let before = self.error_count();
        let out = self.resolve_var(&t.output, ctx.outputs, ctx.inputs, "output");
        let row = self.resolve_var(&t.row_var, ctx.inputs, ctx.outputs, "input");
        let col = self.resolve_var(&t.col_var, ctx.inputs, ctx.outputs, "input");
        let (Some((oi, ov)), Some((ri, rv)), Some((ci, cv))) = (out, row, col) else {
            return;
        };
        if ri == ci {
            self.error(
                "a table's rows and columns must be different inputs",
                t.col_var.span,
                "same as the row variable",
                "write the header as `ROW_INPUT \\ COLUMN_INPUT | terms ...`",
            );
            return;
        }
        if !self.unique_terms(t.columns.iter()) {
            return;
        }
        let col_terms: Vec<Option<usize>> = t
            .columns
            .iter()
            .map(|c| self.resolve_term(&c.name, c.span, cv, "input"))
            .collect();
        let mut row_seen: HashMap<&str, Span> = HashMap::new();
        let mut row_terms = Vec::new();
        let mut cells = Vec::new();
        for r in &t.rows {
            if let Some(first) = row_seen.insert(&r.term.name, r.term.span) {
                self.duplicate("row", &r.term, first);
            }
            row_terms.push(self.resolve_term(&r.term.name, r.term.span, rv, "input"));
            self.row_shape(r, t);
            let row_cells: Vec<Option<usize>> = r
                .cells
                .iter()
                .take(t.columns.len())
                .map(|c| {
                    c.term
                        .as_ref()
                        .and_then(|name| self.resolve_term(name, c.span, ov, "output"))
                })
                .collect();
            cells.push(row_cells);
        }
        if t.rows.is_empty() {
            self.error(
                "the table has no rows",
                t.header_span,
                "header only",
                "add one row per row term: `TERM | cell cell ...`",
            );
        }
        if self.error_count() > before {
            return;
        }
        let table_index = ctx.tables.len();
        let col_terms: Vec<usize> = col_terms.into_iter().flatten().collect();
        let row_terms: Vec<usize> = row_terms.into_iter().flatten().collect();
        for (r, row) in t.rows.iter().enumerate() {
            for (c, cell) in row.cells.iter().enumerate() {
                let Some(term) = cells[r][c] else { continue };
                ctx.rules.push(Rule {
                    antecedent: Antecedent::And(vec![
                        Antecedent::Is {
                            input: ri,
                            term: row_terms[r],
                        },
                        Antecedent::Is {
                            input: ci,
                            term: col_terms[c],
                        },
                    ]),
                    consequents: vec![Consequent::new(oi, term)],
                    weight: 1.0,
                    origin: RuleOrigin::Table {
                        table: table_index,
                        row: r,
                        col: c,
                    },
                    span: cell.span,
                });
            }
        }
        ctx.tables.push(Table {
            output: oi,
            row_input: ri,
            col_input: ci,
            row_terms,
            col_terms,
            cells,
            span: t.span,
        });
    }

    /// A row must have exactly one cell per column.
    fn row_shape(&mut self, r: &ast::TableRow, t: &ast::TableDecl) {
        let (n, want) = (r.cells.len(), t.columns.len());
        let header_line = self.line_of(t.header_span);
        if n < want {
            let end = r.span.end;
            self.error(
                format!("row `{}` has {n} cells, the header has {want} columns", r.term.name),
                Span::new(end, end),
                format!("{} missing here", plural(want - n, "cell")).as_str(),
                format!("the header on line {header_line} lists {want} column terms; write `-` for an empty cell"),
            );
        } else if n > want {
            let first_extra = r.cells[want].span.start;
            let last = r.cells[n - 1].span.end;
            self.error(
                format!("row `{}` has {n} cells, the header has {want} columns", r.term.name),
                Span::new(first_extra, last),
                format!("{} too many", plural(n - want, "cell")).as_str(),
                format!("the header on line {header_line} lists {want} column terms"),
            );
        }
    }

    fn single_rule(&mut self, r: &ast::RuleDecl, ctx: &mut RuleCtx) {
        let before = self.error_count();
        let antecedent = self.condition(&r.condition, ctx);
        let mut consequents = Vec::new();
        let mut seen_outputs: HashMap<usize, Span> = HashMap::new();
        for c in &r.consequents {
            let (v, t) = (&c.output, &c.term);
            let Some((oi, ov)) = self.resolve_var(v, ctx.outputs, ctx.inputs, "output") else {
                continue;
            };
            let Some(ti) = self.resolve_term(&t.name, t.span, ov, "output") else {
                continue;
            };
            if seen_outputs.insert(oi, v.span).is_some() {
                self.error(
                    format!("the rule concludes about `{}` twice", v.name),
                    v.span,
                    "second conclusion",
                    "a rule concludes at most one term per output",
                );
            }
            let Some(hedges) = self.condition_hedges(&c.hedges) else {
                continue;
            };
            let Some(hedges) = Hedges::of(&hedges) else {
                let first = c.hedges[0].span;
                let last = c.hedges[c.hedges.len() - 1].span;
                self.error(
                    format!("{} hedges on one conclusion", c.hedges.len()),
                    Span::new(first.start, last.end),
                    "too many hedges",
                    format!("a conclusion takes at most {} hedges", Hedges::MAX),
                );
                continue;
            };
            consequents.push(Consequent {
                output: oi,
                term: ti,
                hedges,
            });
        }
        let weight = match r.weight {
            None => 1.0,
            Some(w) if w.value.is_finite() && (0.0..=1.0).contains(&w.value) => w.value,
            Some(w) => {
                self.error(
                    "a rule weight must be between 0 and 1",
                    w.span,
                    "out of range",
                    "write `with 0.5`, or leave the weight out for 1",
                );
                1.0
            }
        };
        if self.error_count() > before {
            return;
        }
        if let Some(antecedent) = antecedent {
            ctx.rules.push(Rule {
                antecedent,
                consequents,
                weight,
                origin: RuleOrigin::Single,
                span: r.span,
            });
        }
    }

    fn condition(&mut self, c: &Condition, ctx: &RuleCtx) -> Option<Antecedent> {
        match c {
            Condition::Is {
                var,
                negated,
                hedges,
                term,
                ..
            } if !ctx.inputs.iter().any(|v| v.var.name == var.name)
                && ctx.outputs.iter().any(|v| v.var.name == var.name) =>
            {
                let oi = ctx.outputs.iter().position(|v| v.var.name == var.name)?;
                let v = &ctx.outputs[oi];
                if v.var.terms.iter().any(|t| t.shape.is_sugeno()) {
                    self.error(
                        format!("reading the Sugeno output `{}` in a condition is not supported", var.name),
                        var.span,
                        "a Sugeno output",
                        "a condition may read a Mamdani output (the activation degree of its term); Sugeno terms have none",
                    );
                    return None;
                }
                let ti = self.resolve_term(&term.name, term.span, v, "output")?;
                let mut a = Antecedent::Output { output: oi, term: ti };
                for h in self.condition_hedges(hedges)?.into_iter().rev() {
                    a = hedge_over(h, a);
                }
                Some(if *negated { Antecedent::Not(Box::new(a)) } else { a })
            }
            Condition::Is {
                var,
                negated,
                hedges,
                term,
                ..
            } => {
                let (vi, v) = self.resolve_var(var, ctx.inputs, ctx.outputs, "input")?;
                let hedges = self.condition_hedges(hedges);
                // `any` in place of the term (fuzzylite's hedge), unless a term is so named.
                let any = term.name == "any" && v.var.term_index("any").is_none();
                let ti = if any {
                    None
                } else {
                    Some(self.resolve_term(&term.name, term.span, v, "input")?)
                };
                let mut a = match ti {
                    Some(ti) => Antecedent::Is { input: vi, term: ti },
                    None => Antecedent::Any { input: vi },
                };
                for h in hedges?.into_iter().rev() {
                    a = hedge_over(h, a);
                }
                Some(if *negated { Antecedent::Not(Box::new(a)) } else { a })
            }
            Condition::Not(inner) => Some(Antecedent::Not(Box::new(self.condition(inner, ctx)?))),
            Condition::And(parts) | Condition::Or(parts) => {
                let resolved: Vec<Option<Antecedent>> = parts.iter().map(|p| self.condition(p, ctx)).collect();
                let resolved: Vec<Antecedent> = resolved.into_iter().collect::<Option<_>>()?;
                Some(if matches!(c, Condition::And(_)) {
                    Antecedent::And(resolved)
                } else {
                    Antecedent::Or(resolved)
                })
            }
        }
    }

    /// The hedges of a condition or a conclusion named by `words`: the built-in ones and
    /// the system's expression hedges (reported, located, when one is neither).
    fn condition_hedges(&mut self, words: &[Ident]) -> Option<Vec<HedgeOp>> {
        let mut out = Vec::with_capacity(words.len());
        let mut ok = true;
        for w in words {
            if let Some(h) = crate::norms::hedge_named(&w.name) {
                out.push(HedgeOp::Named(h));
            } else if let Some(i) = self.hedge_formulas.iter().position(|f| f.name == w.name) {
                out.push(HedgeOp::Function(i));
            } else if self.failed_hedges.contains(&w.name) {
                // Its definition was reported.
                ok = false;
            } else {
                ok = false;
                let defined: Vec<String> = self.hedge_formulas.iter().map(|f| format!("`{}`", f.name)).collect();
                let hint = if w.name == "any" {
                    "`any` takes the place of the term (`x is any`, `x is not any`)".to_string()
                } else if defined.is_empty() {
                    format!(
                        "the hedges are {} (and `any` in place of the term); define one with `hedge {} = function(\"x ^ 1.3\")`",
                        crate::norms::hedge_list(),
                        w.name
                    )
                } else {
                    format!(
                        "the hedges are {}, the system's {} (and `any` in place of the term)",
                        crate::norms::hedge_list(),
                        defined.join(", ")
                    )
                };
                self.error(format!("unknown hedge `{}`", w.name), w.span, "not a hedge", hint);
            }
        }
        ok.then_some(out)
    }

    /// A rule may not read a term its own block concludes when the block has an activation
    /// method other than `general`: what fuzzylite reads then is how the method interleaves
    /// choosing the rules and concluding them (pyfuzzylite 8 and C++ fuzzylite:
    /// `Highest`, `Lowest` and `Proportional` compute every strength before concluding any,
    /// so the reader sees none of its block's conclusions; `First` and `Threshold` conclude
    /// as they go, so it sees the chosen rules above it; `Last` the chosen rules below it),
    /// not a meaning the language gives. Reported at the rule.
    fn own_gated_reads(&mut self, blocks: &[RuleBlock], rules: &[Rule], outputs: &[VarInfo]) {
        for b in blocks
            .iter()
            .filter(|b| b.enabled && b.activation != Activation::General)
        {
            let concluded: Vec<(usize, usize)> = rules
                .get(b.rules.clone())
                .into_iter()
                .flatten()
                .flat_map(|r| r.consequents.iter().map(|c| (c.output, c.term)))
                .collect();
            for r in rules.get(b.rules.clone()).into_iter().flatten() {
                let Some((o, t)) = r.antecedent.output_reads().into_iter().find(|k| concluded.contains(k)) else {
                    continue;
                };
                let (name, term) = outputs.get(o).map_or(("?", "?"), |v| {
                    (v.var.name.as_str(), v.var.terms.get(t).map_or("?", |t| t.name.as_str()))
                });
                let block = if b.name.is_empty() {
                    "the system's rules"
                } else {
                    b.name.as_str()
                };
                self.error(
                    format!("the rule reads `{name} is {term}`, which its own block `{block}` concludes under an activation method"),
                    r.span,
                    "reads its own block's conclusion",
                    "fuzzylite's answer depends on how the method interleaves choosing and concluding (highest, lowest, proportional: none of the block's conclusions; first, threshold: the chosen rules above; last: those below); move the rule to a block of its own after this one",
                );
            }
        }
    }

    /// Two rules with the same condition must not conclude different terms for the same
    /// output (conflict), nor the same term (duplicate).
    /// An output a rule reads is evaluated after every rule concluding it, so no output may
    /// depend on itself: report the first cycle, at the rule that closes it.
    fn cycles(&mut self, rules: &[Rule], outputs: &[VarInfo]) {
        let n = outputs.len();
        // edges[x]: (y, rule) for a rule reading x and concluding y.
        let mut edges: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
        for (r, rule) in rules.iter().enumerate() {
            for (x, _) in rule.antecedent.output_reads() {
                for c in &rule.consequents {
                    if x < n && !edges[x].contains(&(c.output, r)) {
                        edges[x].push((c.output, r));
                    }
                }
            }
        }
        // Depth-first search from each output; `state`: 0 new, 1 on the path, 2 done.
        let mut state = vec![0u8; n];
        for start in 0..n {
            let mut path: Vec<(usize, usize)> = Vec::new();
            if let Some((cycle, rule)) = find_cycle(start, &edges, &mut state, &mut path) {
                let names: Vec<String> = cycle.iter().map(|&o| format!("`{}`", outputs[o].var.name)).collect();
                self.error(
                    format!("the outputs form a cycle: {}", names.join(" → ")),
                    rules[rule].span,
                    "closes the cycle",
                    "a rule that reads an output is evaluated after every rule concluding it, so an output cannot depend on itself; break the cycle",
                );
                return;
            }
        }
    }

    fn conflicts(&mut self, rules: &[Rule], inputs: &[VarInfo], outputs: &[VarInfo]) {
        let mut seen: HashMap<(String, usize), (usize, Hedges, &Rule)> = HashMap::new();
        for rule in rules {
            let key = rule.antecedent.canonical();
            for c in &rule.consequents {
                let Some(&(term, hedges, first)) = seen.get(&(key.clone(), c.output)) else {
                    seen.insert((key.clone(), c.output), (c.term, c.hedges, rule));
                    continue;
                };
                let out = &outputs[c.output].var;
                let line = self.line_of(first.span);
                let cond = crate::show::condition_text(&rule.antecedent, &inputs_vars(inputs), &inputs_vars(outputs));
                if term == c.term && hedges == c.hedges {
                    self.error(
                        format!(
                            "duplicate rule: `if {cond} then {} is {}`",
                            out.name, out.terms[term].name
                        ),
                        rule.span,
                        "said before",
                        format!("the same rule is on line {line}; remove one of them"),
                    );
                } else {
                    self.error(
                        format!("conflicting rules for `{}` when {cond}", out.name),
                        rule.span,
                        format!("concludes `{}`", out.terms[c.term].name).as_str(),
                        format!(
                            "the rule on line {line} concludes `{} is {}` for the same condition",
                            out.name, out.terms[term].name
                        ),
                    );
                }
            }
        }
    }

    // ---- warnings ---------------------------------------------------------------------

    /// Whole-space coverage ([`crate::coverage`]): for each output some rule concludes
    /// about, the boxes of the input space where none of those rules fires.
    fn coverage_warnings(&mut self, inputs: &[VarInfo], outputs: &[VarInfo], rules: &[Rule]) {
        const LISTED: usize = 8;
        let vars = inputs_vars(inputs);
        for (o, out) in outputs.iter().enumerate() {
            if !rules.iter().any(|r| r.consequents.iter().any(|c| c.output == o)) {
                continue; // "no rule concludes about output" says it already
            }
            let crate::coverage::Coverage::Gaps { regions, more } = crate::coverage::uncovered(&vars, rules, o) else {
                continue;
            };
            let u = out.var.universe;
            let default = out.default.unwrap_or(0.5 * (u.lo + u.hi));
            let name = &out.var.name;
            for r in regions.iter().take(LISTED) {
                self.warning(
                    format!("no rule for `{name}` fires where {}", r.text(&vars)),
                    out.var.span,
                    &format!("`{name}` takes its default ({default}) there"),
                    "add a rule that fires there, or widen the terms of the inputs",
                );
            }
            if regions.len() > LISTED || more {
                let count = if more {
                    format!("more than {}", regions.len() - LISTED.min(regions.len()))
                } else {
                    (regions.len() - LISTED).to_string()
                };
                self.warning(
                    format!("no rule for `{name}` fires in {count} further regions of the input space"),
                    out.var.span,
                    &format!("`{name}` takes its default ({default}) there"),
                    "the first regions are listed above; add rules that fire there, or widen the terms of the inputs",
                );
            }
        }
    }

    fn usage_warnings(&mut self, inputs: &[VarInfo], outputs: &[VarInfo], rules: &[Rule], sugeno: bool) {
        let mut used_in: Vec<Vec<bool>> = inputs.iter().map(|v| vec![false; v.var.terms.len()]).collect();
        let mut used_out: Vec<Vec<bool>> = outputs.iter().map(|v| vec![false; v.var.terms.len()]).collect();
        for r in rules {
            mark_used(&r.antecedent, &mut used_in);
            for c in &r.consequents {
                used_out[c.output][c.term] = true;
            }
        }
        let _ = sugeno;
        for (vars, used, role) in [(inputs, &used_in, "input"), (outputs, &used_out, "output")] {
            for (v, used) in vars.iter().zip(used) {
                if role == "output" && !used.iter().any(|&u| u) {
                    self.warning(
                        format!("no rule concludes about output `{}`", v.var.name),
                        v.var.span,
                        "never concluded",
                        "it always takes its default",
                    );
                    continue;
                }
                for (t, _) in v.var.terms.iter().zip(used).filter(|(_, &u)| !u) {
                    self.warning(
                        format!("term `{}` of {role} `{}` is not used by any rule", t.name, v.var.name),
                        t.span,
                        "unused",
                        "remove it, or add a rule that uses it",
                    );
                }
            }
        }
    }
}

/// `a` under the hedge `h` (a condition's hedge: `not`, a built-in one or an expression
/// hedge).
fn hedge_over(h: HedgeOp, a: Antecedent) -> Antecedent {
    match h {
        HedgeOp::Named(Hedge::Not) => Antecedent::Not(Box::new(a)),
        HedgeOp::Named(h) => Antecedent::Hedge(h, Box::new(a)),
        HedgeOp::Function(i) => Antecedent::HedgeFunction(i, Box::new(a)),
    }
}

/// Names and resolved variables the rules of a system are checked against.
/// What [`Checker::block_implications`] reads.
#[derive(Clone, Copy)]
struct Implied<'a> {
    blocks: &'a [RuleBlock],
    rules: &'a [Rule],
    outputs: &'a [VarInfo],
    sys: Operators,
}

struct RuleCtx<'v> {
    inputs: &'v [VarInfo],
    outputs: &'v [VarInfo],
    rules: Vec<Rule>,
    tables: Vec<Table>,
}

fn inputs_vars(inputs: &[VarInfo]) -> Vec<Variable> {
    inputs.iter().map(|v| v.var.clone()).collect()
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

/// A cycle reachable from output `x` in `edges` (see `Checker::cycles`): its outputs, first
/// repeated at the end, and the rule of its last edge.
fn find_cycle(
    x: usize,
    edges: &[Vec<(usize, usize)>],
    state: &mut [u8],
    path: &mut Vec<(usize, usize)>,
) -> Option<(Vec<usize>, usize)> {
    if state[x] == 2 {
        return None;
    }
    state[x] = 1;
    for &(y, rule) in &edges[x] {
        if y >= state.len() {
            continue;
        }
        if state[y] == 1 {
            let from = path.iter().position(|&(o, _)| o == y).unwrap_or(path.len());
            let mut cycle: Vec<usize> = path[from..].iter().map(|&(o, _)| o).collect();
            cycle.push(x);
            cycle.push(y);
            return Some((cycle, rule));
        }
        path.push((x, rule));
        if let Some(found) = find_cycle(y, edges, state, path) {
            return Some(found);
        }
        path.pop();
    }
    state[x] = 2;
    None
}

fn mark_used(a: &Antecedent, used: &mut [Vec<bool>]) {
    match a {
        Antecedent::Is { input, term } => used[*input][*term] = true,
        // Reading an output is not concluding it: its terms' use is counted from the rules'
        // conclusions.
        Antecedent::Output { .. } => {}
        Antecedent::Not(inner) | Antecedent::Hedge(_, inner) | Antecedent::HedgeFunction(_, inner) => {
            mark_used(inner, used)
        }
        Antecedent::Any { .. } => {}
        Antecedent::And(parts) | Antecedent::Or(parts) => parts.iter().for_each(|p| mark_used(p, used)),
    }
}

/// Decide what each function term is (fuzzylite's `Function` is both): on an input, a
/// membership function of the input's value; on an output, a membership function when the
/// output is Mamdani — it has other membership functions, or only function terms and a
/// Mamdani defuzzifier written (its own, else the system's) — and a Sugeno term otherwise
/// (beside singleton, constant or linear terms, or with no Mamdani defuzzifier written).
fn function_kinds(inputs: &mut [VarInfo], outputs: &mut [VarInfo], decl: &ast::SystemDecl) {
    let set = |terms: &mut [Term], membership: bool| {
        for t in terms {
            if let Shape::Function { membership: m, .. } = &mut t.shape {
                *m = membership;
            }
        }
    };
    for v in inputs {
        set(&mut v.var.terms, true);
    }
    fn mamdani_written<'s>(mut settings: impl Iterator<Item = &'s ast::Setting>) -> Option<bool> {
        settings.find(|s| s.key.name == "defuzzifier").map(|s| {
            !matches!(
                s.value.name.as_str(),
                "weighted_average" | "weighted_sum" | "wtaver" | "wtsum"
            ) || s.grid.as_ref().is_some_and(|k| k.name == "inverse_tsukamoto")
        })
    }
    let system_settings = || {
        decl.items.iter().filter_map(|i| match i {
            Item::Setting(s) => Some(s),
            _ => None,
        })
    };
    for o in outputs {
        let others = o
            .var
            .terms
            .iter()
            .filter(|t| !matches!(t.shape, Shape::Function { .. }));
        let mut others = others.peekable();
        let membership = if others.peek().is_some() {
            others.any(|t| !t.shape.is_sugeno())
        } else {
            mamdani_written(o.settings.iter())
                .or_else(|| mamdani_written(system_settings()))
                .unwrap_or(false)
        };
        set(&mut o.var.terms, membership);
    }
}
