//! FLL text → `.fz` parse tree. See the parent module for the mapping.

use super::{activation_is_general, and_name, defuzzifier_name, or_name, term_spec, HEDGES, SNORMS, TNORMS};
use crate::ast::{self, Condition, Ident, Item, Number};
use crate::diagnostic::{Diagnostic, SourceFile};
use crate::interop::fis::sanitize_name;
use crate::interop::ImportOptions;
use crate::model::Span;
use crate::shapes::Params;

/// Parse `file` as an FLL file: the parse tree and the importer's warnings, or every error.
pub fn parse(file: &SourceFile, options: ImportOptions) -> Result<(ast::File, Vec<Diagnostic>), Vec<Diagnostic>> {
    let mut p = Importer {
        text: file.text(),
        diags: Vec::new(),
        options,
    };
    let blocks = p.blocks();
    let tree = p.file(&blocks);
    if p.diags.iter().any(Diagnostic::is_error) {
        Err(p.diags)
    } else {
        Ok((
            tree.unwrap_or(ast::File {
                systems: Vec::new(),
                trees: Vec::new(),
            }),
            p.diags,
        ))
    }
}

// ---- lines and blocks -------------------------------------------------------------------

/// A piece of text with its byte offset in the file.
#[derive(Debug, Clone, Copy)]
struct Piece<'t> {
    text: &'t str,
    start: usize,
}

impl<'t> Piece<'t> {
    fn span(&self) -> Span {
        Span::new(self.start, self.start + self.text.len())
    }

    fn sub(&self, from: usize, to: usize) -> Piece<'t> {
        Piece {
            text: &self.text[from..to],
            start: self.start + from,
        }
    }

    fn trim(&self) -> Piece<'t> {
        let lead = self.text.len() - self.text.trim_start().len();
        Piece {
            text: self.text.trim(),
            start: self.start + lead,
        }
    }

    /// The whitespace-separated words.
    fn words(&self) -> Vec<Piece<'t>> {
        let mut out = Vec::new();
        let mut start = None;
        for (i, c) in self.text.char_indices() {
            if c.is_whitespace() {
                if let Some(s) = start.take() {
                    out.push(self.sub(s, i));
                }
            } else if start.is_none() {
                start = Some(i);
            }
        }
        if let Some(s) = start {
            out.push(self.sub(s, self.text.len()));
        }
        out
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Engine,
    Input,
    Output,
    RuleBlock,
}

/// `key: value`, comment removed.
#[derive(Debug, Clone, Copy)]
struct Line<'t> {
    key: Piece<'t>,
    value: Piece<'t>,
    /// The whole line without its comment.
    line: Piece<'t>,
    /// `# fz: ...` after the value: the text after `fz:`.
    pragma: Option<Piece<'t>>,
}

#[derive(Debug)]
struct Block<'t> {
    kind: Kind,
    head: Line<'t>,
    lines: Vec<Line<'t>>,
    span: Span,
}

struct Importer<'t> {
    text: &'t str,
    diags: Vec<Diagnostic>,
    options: ImportOptions,
}

impl<'t> Importer<'t> {
    fn error(&mut self, msg: impl Into<String>, span: Span, label: &str, hint: impl Into<String>) {
        self.diags
            .push(Diagnostic::error(msg, span).with_label(label).with_hint(hint));
    }

    /// A "not supported yet" error naming the construct.
    fn unsupported(&mut self, what: impl Into<String>, span: Span, hint: impl Into<String>) {
        let what = what.into();
        self.error(format!("{what} is not supported yet"), span, "not supported yet", hint);
    }

    fn error_count(&self) -> usize {
        self.diags.iter().filter(|d| d.is_error()).count()
    }

    fn blocks(&mut self) -> Vec<Block<'t>> {
        let text = self.text;
        let mut blocks: Vec<Block<'t>> = Vec::new();
        let mut offset = 0;
        for raw in text.split_inclusive('\n') {
            let start = offset;
            offset += raw.len();
            let mut line = Piece {
                text: raw.trim_end_matches(['\n', '\r']),
                start,
            };
            if start == 0 {
                if let Some(rest) = line.text.strip_prefix('\u{feff}') {
                    line = line.sub(line.text.len() - rest.len(), line.text.len());
                }
            }
            let (content, comment) = match line.text.find('#') {
                Some(c) => (line.sub(0, c), Some(line.sub(c + 1, line.text.len()).trim())),
                None => (line, None),
            };
            let pragma = comment.and_then(|c| {
                c.text
                    .strip_prefix("fz:")
                    .map(|rest| c.sub(c.text.len() - rest.len(), c.text.len()).trim())
            });
            let content = content.trim();
            if content.text.is_empty() {
                continue;
            }
            let Some(colon) = content.text.find(':') else {
                self.error(
                    "expected `key: value`",
                    content.span(),
                    "not a key-value line",
                    "every FLL line reads `key: value`, e.g. `range: 0.000 1.000`",
                );
                continue;
            };
            let l = Line {
                key: content.sub(0, colon).trim(),
                value: content.sub(colon + 1, content.text.len()).trim(),
                line: content,
                pragma,
            };
            let kind = match l.key.text {
                "Engine" => Some(Kind::Engine),
                "InputVariable" => Some(Kind::Input),
                "OutputVariable" => Some(Kind::Output),
                "RuleBlock" => Some(Kind::RuleBlock),
                _ => None,
            };
            if let Some(kind) = kind {
                blocks.push(Block {
                    kind,
                    head: l,
                    lines: Vec::new(),
                    span: content.span(),
                });
                continue;
            }
            match blocks.last_mut() {
                Some(b) => {
                    b.span.end = content.span().end;
                    b.lines.push(l);
                }
                None => self.error(
                    format!("`{}` outside any block", l.key.text),
                    l.key.span(),
                    "before the first block",
                    "an FLL file starts with `Engine: name`, then `InputVariable:`, `OutputVariable:` and `RuleBlock:` blocks",
                ),
            }
        }
        blocks
    }

    fn unknown_key(&mut self, l: &Line<'t>, block: &str, known: &[&str]) {
        self.error(
            format!("`{}` is not a key of {block}", l.key.text),
            l.key.span(),
            "unknown key",
            format!("{block} takes {}", known.join(", ")),
        );
    }

    // ---- values ---------------------------------------------------------------------

    fn number(&mut self, p: Piece<'t>) -> Option<Number> {
        match parse_number(p.text) {
            Some(value) => Some(Number { value, span: p.span() }),
            None => {
                self.error(
                    format!("`{}` is not a number", p.text),
                    p.span(),
                    "not a number",
                    "numbers read like 1, -0.5, .25, 2.5e-3, nan or inf",
                );
                None
            }
        }
    }

    fn boolean(&mut self, p: Piece<'t>) -> Option<bool> {
        match p.text {
            "true" => Some(true),
            "false" => Some(false),
            _ => {
                self.error(
                    format!("`{}` is not `true` or `false`", p.text),
                    p.span(),
                    "not a boolean",
                    "write true or false",
                );
                None
            }
        }
    }

    /// `enabled: false` (of anything) is not supported; `true` is the default.
    fn enabled(&mut self, l: &Line<'t>, what: &str) {
        if self.boolean(l.value) == Some(false) {
            self.unsupported(
                format!("a disabled {what} (`enabled: false`)"),
                l.line.span(),
                "remove the disabled part, or enable it",
            );
        }
    }

    fn ident(&self, p: Piece<'t>) -> Ident {
        Ident {
            name: sanitize_name(p.text),
            span: p.span(),
        }
    }

    // ---- the file -------------------------------------------------------------------

    fn file(&mut self, blocks: &[Block<'t>]) -> Option<ast::File> {
        let engines: Vec<&Block<'t>> = blocks.iter().filter(|b| b.kind == Kind::Engine).collect();
        if let [_, second, ..] = engines.as_slice() {
            self.error(
                "a second `Engine:` in one file",
                second.head.key.span(),
                "second engine",
                "an FLL file holds one engine; split the file",
            );
        }
        let (name, span) = match engines.first() {
            Some(e) => {
                for l in &e.lines {
                    if l.key.text != "description" {
                        self.unknown_key(l, "Engine", &["description"]);
                    }
                }
                let name = if e.head.value.text.is_empty() {
                    Ident {
                        name: "engine".to_string(),
                        span: e.head.key.span(),
                    }
                } else {
                    self.ident(e.head.value)
                };
                (name, Span::new(e.span.start, self.text.len()))
            }
            None => {
                let at = blocks.first().map_or(Span::new(0, 0), |b| b.head.key.span());
                self.error(
                    "the file has no `Engine:` line",
                    at,
                    "expected `Engine: name` first",
                    "an FLL file starts with `Engine: name`",
                );
                return None;
            }
        };
        if let Some(first) = blocks.first() {
            if first.kind != Kind::Engine {
                self.error(
                    format!("`{}:` before `Engine:`", first.head.key.text),
                    first.head.key.span(),
                    "before the engine",
                    "an FLL file starts with `Engine: name`",
                );
            }
        }
        let mut items = Vec::new();
        let inputs: Vec<String> = blocks
            .iter()
            .filter(|b| b.kind == Kind::Input)
            .map(|b| sanitize_name(b.head.value.text))
            .collect();
        let outputs: Vec<String> = blocks
            .iter()
            .filter(|b| b.kind == Kind::Output)
            .map(|b| sanitize_name(b.head.value.text))
            .collect();
        let mut out_settings = Vec::new();
        for b in blocks {
            match b.kind {
                Kind::Input => {
                    if let Some(v) = self.variable(b, true) {
                        items.push(Item::Input(v.0));
                    }
                }
                Kind::Output => {
                    if let Some((v, agg, defuzz)) = self.variable(b, false) {
                        out_settings.push((v.name.name.clone(), agg, defuzz));
                        items.push(Item::Output(v));
                    }
                }
                Kind::Engine | Kind::RuleBlock => {}
            }
        }
        let rule_blocks: Vec<&Block<'t>> = blocks.iter().filter(|b| b.kind == Kind::RuleBlock).collect();
        let disabled = |b: &Block<'t>| {
            b.lines
                .iter()
                .find(|l| l.key.text == "enabled" && l.value.text == "false")
                .map(|l| l.value.span())
        };
        if rule_blocks.len() > 1 || rule_blocks.iter().any(|b| disabled(b).is_some()) {
            // Several blocks (or a disabled one): each stays a block, `rules NAME { ... }`.
            let mut rules_in_order = Vec::new();
            let mut names: Vec<String> = Vec::new();
            for (k, b) in rule_blocks.iter().enumerate() {
                let (settings, rules) = self.rule_block(b);
                if disabled(b).is_none() {
                    rules_in_order.extend(rules.iter().cloned().map(Item::Rule));
                }
                let written = b.head.value.text.trim();
                let fits = written
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                    && written.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                    && !crate::keywords::is_fz(written);
                let mut name = if fits {
                    written.to_string()
                } else {
                    format!("block{}", k + 1)
                };
                while names.contains(&name) {
                    name.push('_');
                }
                names.push(name.clone());
                let at = b.head.key.span();
                items.push(Item::Block(ast::BlockDecl {
                    name: Ident { name, span: at },
                    disabled: disabled(b),
                    settings,
                    items: rules.into_iter().map(Item::Rule).collect(),
                    span: at,
                }));
            }
            self.reads_in_order(&rules_in_order, &inputs, &outputs);
            self.place_output_settings(out_settings, &mut items);
            return Some(ast::File {
                systems: vec![ast::SystemDecl { name, items, span }],
                trees: Vec::new(),
            });
        }
        let mut block_ops = BlockOps::default();
        for b in rule_blocks {
            if let Some(off) = b
                .lines
                .iter()
                .find(|l| l.key.text == "enabled" && l.value.text == "false")
            {
                // fuzzylite skips a disabled block (`Engine.process`): so does the import.
                self.diags.push(
                    Diagnostic::warning("a disabled rule block is left out", off.line.span())
                        .with_label("`enabled: false`")
                        .with_hint("fuzzylite skips disabled rule blocks; enable it to import its rules"),
                );
                continue;
            }
            let (ops, rules) = self.rule_block(b);
            self.merge_block_ops(&mut block_ops, ops, &rules, b.head.key.span());
            items.extend(rules.into_iter().map(Item::Rule));
        }
        self.reads_in_order(&items, &inputs, &outputs);
        self.place_block_ops(block_ops, &mut items);
        self.place_output_settings(out_settings, &mut items);
        Some(ast::File {
            systems: vec![ast::SystemDecl { name, items, span }],
            trees: Vec::new(),
        })
    }

    /// fuzzylite evaluates rules in file order, so a rule reading an output sees only the
    /// rules above it; the model evaluates every rule concluding the output first. They
    /// agree when no rule concluding an output comes after a rule reading it: refuse the
    /// others.
    fn reads_in_order(&mut self, items: &[Item], inputs: &[String], outputs: &[String]) {
        fn vars<'c>(c: &'c Condition, out: &mut Vec<&'c Ident>) {
            match c {
                Condition::Is { var, .. } => out.push(var),
                Condition::Not(x) => vars(x, out),
                Condition::And(ps) | Condition::Or(ps) => ps.iter().for_each(|p| vars(p, out)),
            }
        }
        let rules: Vec<&ast::RuleDecl> = items
            .iter()
            .filter_map(|i| match i {
                Item::Rule(r) => Some(r),
                _ => None,
            })
            .collect();
        for (i, r) in rules.iter().enumerate() {
            let mut read = Vec::new();
            vars(&r.condition, &mut read);
            for v in read {
                if inputs.contains(&v.name) || !outputs.contains(&v.name) {
                    continue;
                }
                let later = rules[i + 1..]
                    .iter()
                    .find(|q| q.consequents.iter().any(|c| c.output.name == v.name));
                if let Some(q) = later {
                    let line = SourceFile::new("", self.text).line_col(q.span.start).0;
                    self.unsupported(
                        format!("reading `{}` above a rule that concludes it (line {line})", v.name),
                        v.span,
                        format!("fuzzylite reads only the rules above; fz evaluates every rule concluding `{}` first: move this rule below line {line}", v.name),
                    );
                    return;
                }
            }
        }
    }

    /// The operators of one more rule block: its conjunction and disjunction must be the
    /// earlier blocks' (the model has one of each per system; `none` agrees with anything);
    /// its implication is recorded for every output its rules conclude about.
    fn merge_block_ops(&mut self, acc: &mut BlockOps, ops: Vec<ast::Setting>, rules: &[ast::RuleDecl], at: Span) {
        for s in ops {
            if s.key.name == "implication" {
                for r in rules {
                    for ast::Conclusion { output: o, .. } in &r.consequents {
                        acc.implication.push((o.name.clone(), s.clone()));
                    }
                }
                continue;
            }
            let slot = match s.key.name.as_str() {
                "and" => &mut acc.and,
                "activation" => &mut acc.activation,
                _ => &mut acc.or,
            };
            match slot {
                None => *slot = Some((s, at)),
                Some((first, first_at)) if first.value.name != s.value.name => {
                    let line = SourceFile::new("", self.text).line_col(first_at.start).0;
                    let what = match s.key.name.as_str() {
                        "and" => "conjunction",
                        "activation" => "activation",
                        _ => "disjunction",
                    };
                    self.unsupported(
                        format!("a {what} differing between rule blocks"),
                        s.value.span,
                        format!(
                            "the model has one `{}` per system; the block on line {line} sets it",
                            s.key.name
                        ),
                    );
                }
                Some(_) => {}
            }
        }
    }

    /// The blocks' operators as settings: conjunction and disjunction for the system; the
    /// implication for the system when every block that sets one agrees, else for each
    /// output (an output concluded by blocks of different implications is refused).
    fn place_block_ops(&mut self, ops: BlockOps, items: &mut Vec<Item>) {
        let BlockOps {
            and,
            or,
            activation,
            mut implication,
        } = ops;
        items.extend(
            and.into_iter()
                .chain(or)
                .chain(activation)
                .map(|(s, _)| Item::Setting(s)),
        );
        // Weighted (Sugeno) outputs take no implication.
        implication.retain(|(o, _)| !super::super::is_sugeno_output(items, o));
        let Some((_, first)) = implication.first() else { return };
        if implication.iter().all(|(_, s)| s.value.name == first.value.name) {
            items.push(Item::Setting(first.clone()));
            return;
        }
        let mut per_output: Vec<(String, ast::Setting)> = Vec::new();
        for (o, s) in implication {
            match per_output.iter().find(|(name, _)| *name == o) {
                None => per_output.push((o, s)),
                Some((_, first)) if first.value.name != s.value.name => {
                    let line = SourceFile::new("", self.text).line_col(first.span.start).0;
                    self.unsupported(
                        format!("an implication differing between the rule blocks concluding about `{o}`"),
                        s.value.span,
                        format!("an output has one implication; line {line} sets another for `{o}`"),
                    );
                    return;
                }
                Some(_) => {}
            }
        }
        for (o, s) in per_output {
            if let Some(v) = super::super::output_decl(items, &o) {
                v.settings.push(s);
            }
        }
    }

    /// Each output's aggregation and defuzzifier: system settings when every output has
    /// the same, else each output's own (`with ...`).
    fn place_output_settings(&mut self, outs: Vec<OutputSettings>, items: &mut Vec<Item>) {
        let text = |s: &Option<ast::Setting>| {
            s.as_ref().map(|s| {
                let kind = s.grid.as_ref().map(|g| g.name.clone());
                (s.value.name.clone(), s.arg.map(|a| a.value.to_bits()), kind)
            })
        };
        // Inverse Tsukamoto (`weighted_average(inverse_tsukamoto)`) groups each term's
        // degrees as Tsukamoto does.
        let inverse = |d: &Option<ast::Setting>| {
            d.as_ref()
                .and_then(|d| d.grid.as_ref())
                .is_some_and(|g| g.name == "inverse_tsukamoto")
        };
        let same = outs
            .windows(2)
            .all(|w| text(&w[0].1) == text(&w[1].1) && text(&w[0].2) == text(&w[1].2));
        if same {
            let all_monotone = outs.iter().all(|(n, _, _)| super::super::is_monotone_output(items, n));
            let names: Vec<String> = outs.iter().map(|(n, _, _)| n.clone()).collect();
            let Some((_, agg, defuzz)) = outs.into_iter().next() else {
                return;
            };
            let weighted = defuzz.as_ref().is_some_and(|d| d.value.name.starts_with("weighted"));
            match agg {
                _ if weighted && (all_monotone || inverse(&defuzz)) => {
                    items.extend(tsukamoto_aggregation(agg, defuzz.as_ref()).map(Item::Setting))
                }
                Some(a) if weighted => {
                    for name in &names {
                        weighted_aggregation(&a, items, name);
                    }
                }
                Some(a) => items.push(Item::Setting(a)),
                None => {}
            }
            items.extend(defuzz.map(Item::Setting));
            return;
        }
        for (name, agg, defuzz) in outs {
            let weighted = defuzz.as_ref().is_some_and(|d| d.value.name.starts_with("weighted"));
            let mut own: Vec<ast::Setting> = Vec::new();
            match agg {
                _ if weighted && (inverse(&defuzz) || super::super::is_monotone_output(items, &name)) => {
                    own.extend(tsukamoto_aggregation(agg, defuzz.as_ref()))
                }
                Some(a) if weighted => weighted_aggregation(&a, items, &name),
                Some(a) => own.push(a),
                None => {}
            }
            own.extend(defuzz);
            if let Some(v) = super::super::output_decl(items, &name) {
                v.settings.extend(own);
            }
        }
    }

    /// `WeightedAverage TakagiSugeno` (or `WeightedSum`) on terms that are not Constant,
    /// Linear or Function is fuzzylite's inverse Tsukamoto (`z = μ(w)`), and so is
    /// `Automatic` on terms none of which is monotone (pyfuzzylite's `infer_type`): the
    /// defuzzifier `defuzz` becomes `weighted_average(inverse_tsukamoto)` (or
    /// `weighted_sum(...)`). `Automatic` on monotone terms beside others is refused
    /// (fuzzylite's type then depends on which terms are concluded).
    fn inverse_tsukamoto(&mut self, b: &Block<'t>, terms: &[ast::TermDecl], defuzz: &mut Option<ast::Setting>) {
        let sugeno = terms
            .iter()
            .any(|t| matches!(t.shape.name.as_str(), "constant" | "linear" | "function"));
        if sugeno || terms.is_empty() {
            return;
        }
        let monotone = |t: &ast::TermDecl| {
            matches!(
                t.shape.name.as_str(),
                "ramp" | "sigmoid" | "s_shape" | "z_shape" | "concave" | "arc"
            )
        };
        let (all, none) = (terms.iter().all(monotone), !terms.iter().any(monotone));
        for l in b.lines.iter().filter(|l| l.key.text == "defuzzifier") {
            let words = l.value.words();
            let ty = match words.as_slice() {
                [name, ty] if name.text.starts_with("Weighted") => Some(*ty),
                [name] if name.text.starts_with("Weighted") => None,
                _ => continue,
            };
            let inverse = match ty.map(|t| t.text) {
                Some("TakagiSugeno") => true,
                Some("Automatic") | None if none => true,
                Some("Automatic") | None if !all => {
                    let span = ty.map_or(l.value.span(), |t| t.span());
                    self.unsupported(
                        "an `Automatic` weighted defuzzifier on monotone and other terms (fuzzylite infers Tsukamoto or inverse Tsukamoto from the terms concluded)",
                        span,
                        "write `TakagiSugeno` for inverse Tsukamoto (z = μ(w)), or give the output only monotone terms for `Tsukamoto`",
                    );
                    false
                }
                _ => false,
            };
            if let (true, Some(d)) = (inverse, defuzz.as_mut()) {
                d.grid = Some(Ident {
                    name: "inverse_tsukamoto".to_string(),
                    span: ty.map_or(d.value.span, |t| t.span()),
                });
            }
        }
    }

    /// An input or output block: the declaration, and for outputs the aggregation and
    /// defuzzifier settings.
    #[allow(clippy::type_complexity)]
    fn variable(
        &mut self,
        b: &Block<'t>,
        input: bool,
    ) -> Option<(ast::VarDecl, Option<ast::Setting>, Option<ast::Setting>)> {
        let before = self.error_count();
        let block = if input { "InputVariable" } else { "OutputVariable" };
        let known: &[&str] = if input {
            &["description", "enabled", "range", "lock-range", "term"]
        } else {
            &[
                "description",
                "enabled",
                "range",
                "lock-range",
                "aggregation",
                "defuzzifier",
                "default",
                "lock-previous",
                "term",
            ]
        };
        if b.head.value.text.is_empty() {
            self.error(
                format!("`{block}:` without a name"),
                b.head.line.span(),
                "no name",
                format!("write `{block}: name`"),
            );
        }
        let name = self.ident(b.head.value);
        let mut range = None;
        let mut default = None;
        let mut terms = Vec::new();
        let (mut agg, mut defuzz) = (None, None);
        let mut flags = Vec::new();
        for l in &b.lines {
            match l.key.text {
                "description" => {}
                "enabled" => self.enabled(l, if input { "input" } else { "output" }),
                "range" => range = self.range(l),
                "lock-range" => {
                    // fz always clips inputs to their range (fuzzylite: `lock-range: true`);
                    // an output's is the flag `lock_range`.
                    if self.boolean(l.value) == Some(true) && !input {
                        flags.push(self.flag("lock_range", l));
                    }
                }
                "lock-previous" if !input => {
                    if self.boolean(l.value) == Some(true) {
                        flags.push(self.flag("lock_previous", l));
                    }
                }
                "default" if !input => default = self.default(l),
                "aggregation" if !input => agg = self.norm(l, "aggregation", false),
                "defuzzifier" if !input => defuzz = self.defuzzifier(l),
                "term" => {
                    if let Some(t) = self.term(l) {
                        terms.push(t);
                    }
                }
                _ => self.unknown_key(l, block, known),
            }
        }
        if !input {
            self.inverse_tsukamoto(b, &terms, &mut defuzz);
        }
        if self.error_count() > before {
            return None;
        }
        let Some((lo, hi, universe_span)) = range else {
            self.error(
                format!("`{}` has no `range`", b.head.value.text),
                b.head.line.span(),
                "no range",
                "add a line `range: lo hi`",
            );
            return None;
        };
        super::super::rename_duplicate_terms(
            &mut terms,
            "rules naming it mean the first, as in C++ fuzzylite (pyfuzzylite takes the last)",
            &mut self.diags,
        );
        let decl = ast::VarDecl {
            name,
            lo,
            hi,
            universe_span,
            default,
            settings: flags,
            terms: ast::TermSet::Explicit(terms),
            span: b.span,
        };
        Some((decl, agg, defuzz))
    }

    fn range(&mut self, l: &Line<'t>) -> Option<(Number, Number, Span)> {
        let words = l.value.words();
        if words.len() != 2 {
            self.error(
                format!("a range is two numbers, got {}", words.len()),
                l.value.span(),
                "expected `lo hi`",
                "write `range: 0.000 1.000`",
            );
            return None;
        }
        let lo = self.number(words[0])?;
        let hi = self.number(words[1])?;
        Some((lo, hi, l.value.span()))
    }

    /// `default: X`, `nan` (fuzzylite's "no value") included.
    fn default(&mut self, l: &Line<'t>) -> Option<Number> {
        self.number(l.value)
    }

    /// An output flag (`lock_previous`, `lock_range`) read from line `l`.
    fn flag(&self, key: &str, l: &Line<'t>) -> ast::Setting {
        let mut s = self.setting(key, l, "", l.value.span());
        s.key.name = key.to_string();
        s
    }

    fn setting(&self, key: &str, l: &Line<'t>, value: &str, span: Span) -> ast::Setting {
        ast::Setting {
            formula: None,
            key: Ident {
                name: key.to_string(),
                span: l.key.span(),
            },
            value: Ident {
                name: value.to_string(),
                span,
            },
            arg: None,
            grid: None,
            comparator: None,
            arg2: None,
            span: l.line.span(),
        }
    }

    /// A T-norm or S-norm line as a setting (`none` gives none).
    fn norm(&mut self, l: &Line<'t>, key: &str, tnorm: bool) -> Option<ast::Setting> {
        let words = l.value.words();
        let name = words.first().copied()?;
        if name.text == "none" {
            return None;
        }
        let mapped = if tnorm { and_name(name.text) } else { or_name(name.text) };
        let family = if tnorm { TNORMS } else { SNORMS };
        match mapped {
            Some(v) if words.len() == 1 => Some(self.setting(key, l, v, name.span())),
            _ if family.contains(&name.text) || name.text.ends_with("Function") => {
                let kind = if tnorm { "T-norm" } else { "S-norm" };
                self.unsupported(
                    format!("the {kind} `{}` as {}", l.value.text, l.key.text),
                    l.value.span(),
                    format!("supported as {}: {}", l.key.text, supported_norms(tnorm)),
                );
                None
            }
            _ => {
                let kind = if tnorm { "T-norm" } else { "S-norm" };
                let other = if tnorm { SNORMS } else { TNORMS };
                let (msg, label) = if other.contains(&name.text) {
                    let other_kind = if tnorm { "an S-norm" } else { "a T-norm" };
                    (
                        format!(
                            "`{}` is {other_kind}, but {} takes {}",
                            name.text,
                            l.key.text,
                            if tnorm { "a T-norm" } else { "an S-norm" }
                        ),
                        other_kind,
                    )
                } else {
                    (format!("`{}` is not a {kind}", name.text), "unknown norm")
                };
                self.error(
                    msg,
                    name.span(),
                    label,
                    format!("fuzzylite's {kind}s are {}", family.join(", ")),
                );
                None
            }
        }
    }

    /// `defuzzifier: Centroid [resolution]`, `WeightedAverage [type]`, ...
    fn defuzzifier(&mut self, l: &Line<'t>) -> Option<ast::Setting> {
        let words = l.value.words();
        let name = words.first().copied()?;
        if name.text == "none" {
            return None;
        }
        let Some((fz, integral)) = defuzzifier_name(name.text) else {
            self.error(
                format!("`{}` is not a defuzzifier", name.text),
                name.span(),
                "unknown defuzzifier",
                "fuzzylite's defuzzifiers are Centroid, Bisector, MeanOfMaximum, SmallestOfMaximum, LargestOfMaximum, WeightedAverage, WeightedSum",
            );
            return None;
        };
        let mut s = self.setting("defuzzifier", l, fz, name.span());
        match (integral, words.get(1), words.get(2)) {
            (_, _, Some(extra)) => {
                self.error(
                    format!("unexpected `{}`", extra.text),
                    extra.span(),
                    "one parameter at most",
                    "write e.g. `defuzzifier: Centroid 100` or `defuzzifier: WeightedAverage TakagiSugeno`",
                );
                return None;
            }
            (true, Some(res), None) => {
                let n = self.number(*res)?;
                if !(n.value >= 1.0 && n.value.fract() == 0.0 && n.value <= f64::from(u32::MAX)) {
                    self.error(
                        format!("the resolution `{}` is not a whole number of samples", res.text),
                        res.span(),
                        "not a resolution",
                        "the resolution is how many samples fuzzylite takes, e.g. 100",
                    );
                    return None;
                }
                let sampled = l.pragma.is_some_and(|p| p.text == "sampled");
                if self.options.native_sampling || sampled {
                    s.arg = Some(n);
                    s.grid = Some(Ident {
                        name: "midpoint".to_string(),
                        span: n.span,
                    });
                }
            }
            (false, Some(ty), None) => match ty.text {
                "Automatic" | "TakagiSugeno" => {}
                // Tsukamoto: the model's weighted defuzzifiers on monotone terms.
                "Tsukamoto" => {}
                other => {
                    self.error(
                        format!("`{other}` is not a weighted-defuzzifier type"),
                        ty.span(),
                        "unknown type",
                        "the types are Automatic, TakagiSugeno and Tsukamoto",
                    );
                    return None;
                }
            },
            (true, None, None) if self.options.native_sampling => {
                // No resolution written: fuzzylite's default. pyfuzzylite 8 (whose
                // FllExporter leaves the default out) uses 1000; C++ fuzzylite 6/7 uses 100.
                let n = Number {
                    value: f64::from(PYFUZZYLITE_RESOLUTION),
                    span: name.span(),
                };
                s.arg = Some(n);
                s.grid = Some(Ident {
                    name: "midpoint".to_string(),
                    span: n.span,
                });
            }
            (_, None, None) => {}
        }
        if let Some(p) = l.pragma.filter(|p| p.text != "sampled") {
            self.error(
                format!("`# fz: {}` is not understood here", p.text),
                p.span(),
                "unknown fz comment",
                "the only `# fz:` comment of a defuzzifier line is `# fz: sampled`",
            );
        }
        Some(s)
    }

    /// `term: name Class parameters...`.
    fn term(&mut self, l: &Line<'t>) -> Option<ast::TermDecl> {
        let words = l.value.words();
        let (Some(name), Some(class)) = (words.first().copied(), words.get(1).copied()) else {
            self.error(
                format!("`{}` is not a term", l.value.text),
                l.value.span(),
                "expected `name Class parameters`",
                "a term reads `term: LOW Triangle 0.000 0.250 0.500`",
            );
            return None;
        };
        let rest = l
            .value
            .sub(class.start + class.text.len() - l.value.start, l.value.text.len())
            .trim();
        if class.text == "Function" {
            // The checker parses the formula (inputs and `x` in scope), located in this file.
            return Some(ast::TermDecl {
                name: self.ident(name),
                shape: Ident {
                    name: "function".to_string(),
                    span: class.span(),
                },
                params: Vec::new(),
                params_span: if rest.text.is_empty() {
                    class.span()
                } else {
                    rest.span()
                },
                formula: Some(ast::Formula {
                    text: rest.text.to_string(),
                    span: rest.span(),
                }),
                span: l.line.span(),
            });
        }
        let Some((shape, order)) = term_spec(class.text) else {
            let known = super::TERMS.contains(&class.text);
            if known {
                self.unsupported(
                    format!("the term `{}`", class.text),
                    class.span(),
                    format!("supported terms: {}", super::supported_terms()),
                );
            } else {
                self.error(
                    format!("`{}` is not a fuzzylite term", class.text),
                    class.span(),
                    "unknown term",
                    format!("supported terms: {}", super::supported_terms()),
                );
            }
            return None;
        };
        let mut params = Vec::new();
        let mut ok = true;
        for w in rest.words() {
            match self.number(w) {
                Some(n) => params.push(n),
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        // An extra last parameter is the term's height.
        if let Some(n) = order.map(<[usize]>::len) {
            if params.len() == n + 1 {
                let h = params[n];
                if h.value != 1.0 {
                    self.unsupported(
                        format!("a term height other than 1 (`{}`)", rest.words()[n].text),
                        h.span,
                        "drop the height, or scale the consequent with the rule's `with` weight",
                    );
                    return None;
                }
                params.pop();
            }
        } else if crate::shapes::lookup(shape).is_some_and(|s| s.params == Params::Pairs) && params.len() % 2 == 1 {
            let h = params[params.len() - 1];
            if h.value != 1.0 {
                self.unsupported(
                    "a term height other than 1",
                    h.span,
                    "drop the height, or scale the consequent with the rule's `with` weight",
                );
                return None;
            }
            params.pop();
        }
        let params = match order {
            Some(order) if params.len() == order.len() => order.iter().map(|&i| params[i]).collect(),
            _ => params,
        };
        Some(ast::TermDecl {
            name: self.ident(name),
            shape: Ident {
                name: shape.to_string(),
                span: class.span(),
            },
            params,
            params_span: if rest.text.is_empty() {
                class.span()
            } else {
                rest.span()
            },
            formula: None,
            span: l.line.span(),
        })
    }

    // ---- rule blocks ----------------------------------------------------------------

    fn rule_block(&mut self, b: &Block<'t>) -> (Vec<ast::Setting>, Vec<ast::RuleDecl>) {
        let mut ops = Vec::new();
        let mut rules = Vec::new();
        for l in &b.lines {
            match l.key.text {
                "description" => {}
                "enabled" => {} // `false`: a disabled block, kept as one (`rules NAME disabled`)
                "conjunction" => ops.extend(self.norm(l, "and", true)),
                "disjunction" => ops.extend(self.norm(l, "or", false)),
                "implication" => ops.extend(self.norm(l, "implication", true)),
                "activation" => ops.extend(self.activation(l)),
                "rule" => {
                    if let Some(r) = self.rule(l) {
                        rules.push(r);
                    }
                }
                _ => self.unknown_key(
                    l,
                    "RuleBlock",
                    &[
                        "description",
                        "enabled",
                        "conjunction",
                        "disjunction",
                        "implication",
                        "activation",
                        "rule",
                    ],
                ),
            }
        }
        (ops, rules)
    }

    /// `activation: Highest 2`, `First 1 0.5`, `Threshold >= 0.5`, ... as the setting
    /// `activation = highest(2)`, ...; `General` and `none` give none (the `.fz` default).
    fn activation(&mut self, l: &Line<'t>) -> Option<ast::Setting> {
        let words = l.value.words();
        let name = words.first().copied()?;
        if activation_is_general(name.text) {
            return None;
        }
        let Some(&(fz, _, _)) = crate::norms::ACTIVATIONS.iter().find(|(_, f, _)| *f == name.text) else {
            self.error(
                format!("`{}` is not an activation method", name.text),
                name.span(),
                "unknown activation method",
                format!(
                    "fuzzylite's activation methods are {}",
                    crate::norms::ACTIVATIONS
                        .iter()
                        .map(|a| a.1)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
            return None;
        };
        let mut setting = self.setting("activation", l, fz, name.span());
        let mut rest = words[1..].iter().copied();
        if fz == "threshold" {
            if let Some(c) = rest.next() {
                if !matches!(c.text, ">=" | ">" | "<=" | "<" | "==" | "!=") {
                    self.error(
                        format!("`{}` is not a comparison", c.text),
                        c.span(),
                        "not a comparison",
                        "Threshold takes one of >=, >, <=, <, ==, != and a threshold: `Threshold >= 0.5`",
                    );
                    return None;
                }
                setting.comparator = Some(Ident {
                    name: c.text.to_string(),
                    span: c.span(),
                });
            }
        }
        let mut numbers = Vec::new();
        for w in rest {
            numbers.push(self.number(w)?);
        }
        let mut numbers = numbers.into_iter();
        setting.arg = numbers.next();
        setting.arg2 = numbers.next();
        if let Some(extra) = numbers.next() {
            self.error(
                format!("too many parameters for `{}`", name.text),
                extra.span,
                "unexpected",
                "First and Last take a rule count and a threshold, Highest and Lowest a rule count, Threshold a comparison and a threshold",
            );
            return None;
        }
        Some(setting)
    }

    fn rule(&mut self, l: &Line<'t>) -> Option<ast::RuleDecl> {
        let toks = rule_tokens(l.value);
        let mut r = RuleParser {
            toks: &toks,
            pos: 0,
            end: l.value.span(),
            imp: self,
        };
        let out = r.rule();
        out.map(|(condition, consequents, weight)| ast::RuleDecl {
            condition,
            consequents,
            weight,
            span: l.line.span(),
        })
    }
}

/// An output's name, aggregation and defuzzifier settings as read.
type OutputSettings = (String, Option<ast::Setting>, Option<ast::Setting>);

/// The operators of the rule blocks read so far: the first conjunction and disjunction
/// (with the block that set it), and each `(output, implication)` a block concludes with.
#[derive(Default)]
struct BlockOps {
    and: Option<(ast::Setting, Span)>,
    or: Option<(ast::Setting, Span)>,
    activation: Option<(ast::Setting, Span)>,
    implication: Vec<(String, ast::Setting)>,
}

/// A Tsukamoto output's aggregation, which groups the activation degrees of each term:
/// the one given, or for `none` fuzzylite's default for grouping, the unbounded sum.
fn tsukamoto_aggregation(agg: Option<ast::Setting>, defuzz: Option<&ast::Setting>) -> Option<ast::Setting> {
    agg.or_else(|| {
        defuzz.map(|d| ast::Setting {
            formula: None,
            key: Ident {
                name: "aggregation".to_string(),
                span: d.span,
            },
            value: Ident {
                name: "sum".to_string(),
                span: d.value.span,
            },
            arg: None,
            arg2: None,
            comparator: None,
            grid: None,
            span: d.span,
        })
    })
}

/// A weighted output's aggregation `agg`: pyfuzzylite 8 groups the activations of one term
/// with it before the weighted average (`Aggregated.grouped_terms`), which the model does
/// with the output's own aggregation ([`crate::model::System::sugeno_aggregation`]). It is
/// placed on Sugeno output `name` (`with aggregation = ...`) only where it changes
/// something: when a term of `name` is concluded twice and `agg` is not the plain sum (the
/// model's weighted average without one).
fn weighted_aggregation(agg: &ast::Setting, items: &mut [Item], name: &str) {
    if agg.value.name == "sum" || !super::super::is_sugeno_output(items, name) {
        return;
    }
    let mut seen: Vec<&str> = Vec::new();
    let mut twice = false;
    for item in items.iter() {
        let Item::Rule(r) = item else { continue };
        for c in r.consequents.iter().filter(|c| c.output.name == name) {
            twice |= seen.contains(&c.term.name.as_str());
            seen.push(c.term.name.as_str());
        }
    }
    if twice {
        if let Some(v) = super::super::output_decl(items, name) {
            v.settings.push(agg.clone());
        }
    }
}

/// The tokens of a rule: words and `(`, `)`.
fn rule_tokens(p: Piece<'_>) -> Vec<Piece<'_>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in p.text.char_indices() {
        let paren = c == '(' || c == ')';
        if c.is_whitespace() || paren {
            if let Some(s) = start.take() {
                out.push(p.sub(s, i));
            }
            if paren {
                out.push(p.sub(i, i + 1));
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push(p.sub(s, p.text.len()));
    }
    out
}

/// pyfuzzylite 8's default resolution of integral defuzzifiers (`IntegralDefuzzifier.default_resolution`).
pub const PYFUZZYLITE_RESOLUTION: u32 = 1000;

/// At most this many parentheses inside one another in a rule.
const MAX_RULE_NESTING: usize = 64;

/// `if A is x and (B is not y or C is z) then D is w and E is v with 0.5`.
struct RuleParser<'a, 't, 'i> {
    toks: &'a [Piece<'t>],
    pos: usize,
    /// The rule's text, for errors at its end.
    end: Span,
    imp: &'i mut Importer<'t>,
}

type Parsed = (Condition, Vec<ast::Conclusion>, Option<Number>);

impl<'t> RuleParser<'_, 't, '_> {
    fn peek(&self) -> Option<Piece<'t>> {
        self.toks.get(self.pos).copied()
    }

    fn here(&self) -> Span {
        self.peek().map_or(Span::new(self.end.end, self.end.end), |t| t.span())
    }

    /// A located "expected ..." error; always `None`.
    fn expected<T>(&mut self, what: &str) -> Option<T> {
        let found = self
            .peek()
            .map_or("the end of the rule".to_string(), |t| format!("`{}`", t.text));
        let at = self.here();
        self.imp.error(
            format!("expected {what}, found {found}"),
            at,
            "unexpected here",
            "a rule reads `if VAR is [not] TERM and|or ...` then `OUT is TERM [and OUT2 is TERM] [with W]`",
        );
        None
    }

    fn eat(&mut self, word: &str) -> bool {
        if self.peek().is_some_and(|t| t.text == word) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn rule(&mut self) -> Option<Parsed> {
        if !self.eat("if") {
            return self.expected("`if`");
        }
        let condition = self.disjunction(0)?;
        if !self.eat("then") {
            return self.expected("`and`, `or` or `then`");
        }
        let mut consequents = vec![self.consequent()?];
        while self.eat("and") {
            consequents.push(self.consequent()?);
        }
        ast::carry_conclusion_hedges(&mut consequents);
        let weight = if self.eat("with") {
            let Some(w) = self.peek() else {
                return self.expected("a weight");
            };
            self.pos += 1;
            Some(self.imp.number(w)?)
        } else {
            None
        };
        if self.peek().is_some() {
            return self.expected("`and`, `with` or the end of the rule");
        }
        Some((condition, consequents, weight))
    }

    fn disjunction(&mut self, depth: usize) -> Option<Condition> {
        let mut parts = vec![self.conjunction(depth)?];
        while self.eat("or") {
            parts.push(self.conjunction(depth)?);
        }
        Some(if parts.len() == 1 {
            parts.remove(0)
        } else {
            Condition::Or(parts)
        })
    }

    fn conjunction(&mut self, depth: usize) -> Option<Condition> {
        let mut parts = vec![self.atom(depth)?];
        while self.eat("and") {
            parts.push(self.atom(depth)?);
        }
        Some(if parts.len() == 1 {
            parts.remove(0)
        } else {
            Condition::And(parts)
        })
    }

    fn atom(&mut self, depth: usize) -> Option<Condition> {
        if self.peek().is_some_and(|t| t.text == "(") {
            if depth >= MAX_RULE_NESTING {
                let at = self.here();
                self.imp.error(
                    format!("the rule nests more than {MAX_RULE_NESTING} parentheses deep"),
                    at,
                    "too deep",
                    "simplify the condition",
                );
                return None;
            }
            self.pos += 1;
            let inner = self.disjunction(depth + 1)?;
            if !self.eat(")") {
                return self.expected("`)`, `and` or `or`");
            }
            return Some(inner);
        }
        let (var, hedges, term) = self.proposition()?;
        let span = Span::new(var.span.start, term.span.end);
        let is = Condition::Is {
            var,
            negated: false,
            hedges,
            term,
            span,
        };
        Some(is)
    }

    /// `VAR is [hedges] TERM` (or `VAR is [hedges] any`): the names, the hedges as written.
    fn proposition(&mut self) -> Option<(Ident, Vec<Ident>, Ident)> {
        let Some(var) = self.peek().filter(|t| is_name(t.text)) else {
            return self.expected("a variable");
        };
        self.pos += 1;
        if !self.eat("is") {
            return self.expected("`is`");
        }
        let mut hedges = Vec::new();
        while let Some(h) = self.peek().filter(|t| HEDGES.contains(&t.text)) {
            self.pos += 1;
            if h.text == "any" {
                // fuzzylite: `any` ends the proposition, in place of the term.
                return Some((self.imp.ident(var), hedges, self.imp.ident(h)));
            }
            hedges.push(self.imp.ident(h));
        }
        let Some(term) = self.peek().filter(|t| is_name(t.text)) else {
            return self.expected("a term");
        };
        self.pos += 1;
        Some((self.imp.ident(var), hedges, self.imp.ident(term)))
    }

    fn consequent(&mut self) -> Option<ast::Conclusion> {
        let (output, hedges, term) = self.proposition()?;
        Some(ast::Conclusion { output, hedges, term })
    }
}

fn is_name(s: &str) -> bool {
    !matches!(s, "(" | ")" | "if" | "then" | "and" | "or" | "with" | "is") && !HEDGES.contains(&s)
}

/// A number as fuzzylite writes it, including `nan`, `inf` and `-inf`.
pub(super) fn parse_number(s: &str) -> Option<f64> {
    match s {
        "nan" | "NaN" => return Some(f64::NAN),
        "inf" | "+inf" => return Some(f64::INFINITY),
        "-inf" => return Some(f64::NEG_INFINITY),
        _ => {}
    }
    let ok = !s.is_empty()
        && s.bytes()
            .all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E'))
        && s.bytes().any(|b| b.is_ascii_digit());
    if ok {
        s.parse().ok()
    } else {
        None
    }
}

fn supported_norms(tnorm: bool) -> String {
    if tnorm {
        TNORMS.join(", ")
    } else {
        SNORMS.join(", ")
    }
}
