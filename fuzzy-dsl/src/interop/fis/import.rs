//! `.fis` text → `.fz` parse tree. See the parent module for the mapping.

use super::sanitize_name;
use crate::ast::{self, Condition, Ident, Item, Number};
use crate::diagnostic::{Diagnostic, SourceFile};
use crate::interop::ImportOptions;
use crate::model::Span;
use crate::shapes::{Foreign, SHAPES};
use std::collections::HashMap;

/// The sample count MATLAB uses for its discretised defuzzifiers (`NumSamplePoints`).
pub const MATLAB_SAMPLES: u32 = 101;

/// Parse `file` as a `.fis` file.
pub fn parse(file: &SourceFile, options: ImportOptions) -> Result<ast::File, Vec<Diagnostic>> {
    parse_warned(file, options).map(|(tree, _)| tree)
}

/// [`parse`], with the warnings about what was read leniently.
pub(crate) fn parse_warned(
    file: &SourceFile,
    options: ImportOptions,
) -> Result<(ast::File, Vec<Diagnostic>), Vec<Diagnostic>> {
    let mut p = Importer {
        text: file.text(),
        diags: Vec::new(),
        variables: Vec::new(),
    };
    let sections = p.sections();
    let tree = p.file(&sections, options);
    if p.diags.iter().any(Diagnostic::is_error) {
        // The checker's findings on the variables that did import come with the
        // importer's errors (a bad MF line and an empty range: both at once).
        p.diags.extend(crate::check::variable_errors(file, &p.variables));
        p.diags.sort_by_key(|d| d.span.start);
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

// ---- lines and sections -----------------------------------------------------------------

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

    /// `self.text[from..to]` as a piece.
    fn sub(&self, from: usize, to: usize) -> Piece<'t> {
        Piece {
            text: &self.text[from..to],
            start: self.start + from,
        }
    }

    /// Without surrounding whitespace.
    fn trim(&self) -> Piece<'t> {
        let lead = self.text.len() - self.text.trim_start().len();
        let body = self.text.trim();
        Piece {
            text: body,
            start: self.start + lead,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Kind {
    System,
    Input(usize),
    Output(usize),
    Rules,
}

/// `KEY=VALUE`.
#[derive(Debug)]
struct Entry<'t> {
    key: Piece<'t>,
    value: Piece<'t>,
    line: Span,
}

#[derive(Debug)]
struct Section<'t> {
    kind: Kind,
    /// The `[...]` header.
    header: Span,
    /// From the header to the end of the last line with content.
    span: Span,
    entries: Vec<Entry<'t>>,
    /// Lines of the `[Rules]` section.
    lines: Vec<Piece<'t>>,
    /// `% fz: ...` comments: the text after `fz:`.
    pragmas: Vec<Piece<'t>>,
}

struct Importer<'t> {
    text: &'t str,
    diags: Vec<Diagnostic>,
    /// Every variable that imported without error, `true` marking an output.
    variables: Vec<(ast::VarDecl, bool)>,
}

/// Where the comment of `line` starts (`%` or `#` outside single quotes), if anywhere.
pub(crate) fn comment_start(line: &str) -> Option<usize> {
    let mut quoted = false;
    for (i, c) in line.char_indices() {
        match c {
            '\'' => quoted = !quoted,
            '%' | '#' if !quoted => return Some(i),
            _ => {}
        }
    }
    None
}

impl<'t> Importer<'t> {
    fn error(&mut self, msg: impl Into<String>, span: Span, label: &str, hint: impl Into<String>) {
        self.diags
            .push(Diagnostic::error(msg, span).with_label(label).with_hint(hint));
    }

    /// Split the text into sections of entries, comments and blank lines removed.
    fn sections(&mut self) -> Vec<Section<'t>> {
        let text = self.text;
        let mut sections: Vec<Section<'t>> = Vec::new();
        let mut seen: HashMap<Kind, Span> = HashMap::new();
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
            let (content, comment) = match comment_start(line.text) {
                Some(c) => (line.sub(0, c), Some(line.sub(c + 1, line.text.len()))),
                None => (line, None),
            };
            if let Some(comment) = comment {
                let body = comment.trim();
                if let Some(rest) = body.text.strip_prefix("fz:") {
                    let pragma = body.sub(body.text.len() - rest.len(), body.text.len()).trim();
                    match sections.last_mut() {
                        Some(s) => s.pragmas.push(pragma),
                        None => self.error(
                            "a `% fz:` comment outside a section",
                            body.span(),
                            "not in a section",
                            "`% fz: default = X` belongs in an [OutputN] section",
                        ),
                    }
                }
            }
            let content = content.trim();
            if content.text.is_empty() {
                continue;
            }
            if content.text.starts_with('[') {
                let Some(kind) = self.section_kind(content) else {
                    continue;
                };
                if let Some(first) = seen.insert(kind, content.span()) {
                    let line_no = SourceFile::new("", text).line_col(first.start).0;
                    self.error(
                        format!("duplicate section {}", content.text),
                        content.span(),
                        "declared again here",
                        format!("the section is first declared on line {line_no}"),
                    );
                }
                sections.push(Section {
                    kind,
                    header: content.span(),
                    span: content.span(),
                    entries: Vec::new(),
                    lines: Vec::new(),
                    pragmas: Vec::new(),
                });
                continue;
            }
            let Some(section) = sections.last_mut() else {
                self.error(
                    "text before the first section",
                    content.span(),
                    "outside any section",
                    "a .fis file starts with `[System]`",
                );
                continue;
            };
            section.span.end = content.span().end;
            if section.kind == Kind::Rules {
                section.lines.push(content);
                continue;
            }
            match content.text.find('=') {
                Some(eq) => section.entries.push(Entry {
                    key: content.sub(0, eq).trim(),
                    value: content.sub(eq + 1, content.text.len()).trim(),
                    line: content.span(),
                }),
                None => self.error(
                    "expected `KEY=VALUE`",
                    content.span(),
                    "not a key-value line",
                    "lines of [System], [InputN] and [OutputN] read `Key=value`, e.g. `Range=[0 10]`",
                ),
            }
        }
        sections
    }

    fn section_kind(&mut self, header: Piece<'t>) -> Option<Kind> {
        let inner = header.text.strip_prefix('[').and_then(|s| s.strip_suffix(']'));
        let name = inner.map(|s| s.trim().to_ascii_lowercase());
        let numbered = |name: &str, prefix: &str| {
            name.strip_prefix(prefix)
                .filter(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|&n| n >= 1)
        };
        let kind = match name.as_deref() {
            Some("system") => Some(Kind::System),
            Some("rules") => Some(Kind::Rules),
            Some(n) => numbered(n, "input")
                .map(Kind::Input)
                .or_else(|| numbered(n, "output").map(Kind::Output)),
            None => None,
        };
        if kind.is_none() {
            self.error(
                format!("unknown section `{}`", header.text),
                header.span(),
                "not a .fis section",
                "the sections are [System], [Input1] ... [InputN], [Output1] ... [OutputM] and [Rules]",
            );
        }
        kind
    }

    /// The entries of `s` by lower-case key; duplicates are reported.
    fn keys<'s>(&mut self, s: &'s Section<'t>) -> HashMap<String, &'s Entry<'t>> {
        let mut map: HashMap<String, &'s Entry<'t>> = HashMap::new();
        for e in &s.entries {
            let k = e.key.text.to_ascii_lowercase();
            if let Some(first) = map.insert(k, e) {
                let line_no = SourceFile::new("", self.text).line_col(first.line.start).0;
                self.error(
                    format!("duplicate key `{}`", e.key.text),
                    e.key.span(),
                    "given again here",
                    format!("`{}` is first given on line {line_no}", first.key.text),
                );
            }
        }
        map
    }

    fn unknown_keys(&mut self, s: &Section<'t>, known: &[&str], what: &str) {
        for e in &s.entries {
            let k = e.key.text.to_ascii_lowercase();
            let is_mf = k
                .strip_prefix("mf")
                .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
            if known.contains(&k.as_str()) || (is_mf && what != "System") {
                continue;
            }
            self.error(
                format!("the key `{}` is not supported", e.key.text),
                e.key.span(),
                "not supported",
                format!(
                    "[{what}] sections may hold {}; anything else cannot be imported",
                    known_list(known, what)
                ),
            );
        }
    }

    // ---- values ---------------------------------------------------------------------

    /// A quoted string `'...'` (doubled quotes inside stand for one), as its content and
    /// the content's span.
    fn string(&mut self, v: Piece<'t>, what: &str) -> Option<(String, Span)> {
        let mut cur = Cursor { p: v, pos: 0 };
        let got = cur.quoted();
        match got {
            Some(s) if cur.rest().trim().is_empty() => Some(s),
            _ => {
                self.error(
                    format!("{what} must be a quoted string"),
                    v.span(),
                    "expected '...'",
                    format!("write it as {what}='text'"),
                );
                None
            }
        }
    }

    /// A number token.
    fn number(&mut self, tok: Piece<'t>) -> Option<Number> {
        match parse_number(tok.text) {
            Some(value) => Some(Number {
                value,
                span: tok.span(),
            }),
            None => {
                self.error(
                    format!("`{}` is not a number", tok.text),
                    tok.span(),
                    "not a number",
                    "numbers read like 1, -0.5, .25 or 2.5e-3",
                );
                None
            }
        }
    }

    /// A non-negative whole number (a count).
    fn count(&mut self, v: Piece<'t>, what: &str) -> Option<(usize, Span)> {
        let n = self.number(v)?;
        if n.value.fract() == 0.0 && n.value >= 0.0 && n.value < 1e9 {
            Some((n.value as usize, n.span))
        } else {
            self.error(
                format!("{what} must be a whole number"),
                n.span,
                "not a count",
                format!("{what} counts items, e.g. {what}=2"),
            );
            None
        }
    }

    /// `[n n ...]` (spaces or commas between the numbers): the numbers and the span inside
    /// the brackets.
    fn vector(&mut self, v: Piece<'t>, what: &str) -> Option<(Vec<Number>, Span)> {
        let inner = v.text.strip_prefix('[').and_then(|s| s.strip_suffix(']'));
        let Some(inner) = inner else {
            self.error(
                format!("{what} must be a list of numbers in brackets"),
                v.span(),
                "expected [...]",
                "write e.g. [0 10]",
            );
            return None;
        };
        let inner = v.sub(1, 1 + inner.len());
        let mut nums = Vec::new();
        let mut ok = true;
        for tok in tokens(inner, |c| c.is_whitespace() || c == ',' || c == ';') {
            match self.number(tok) {
                Some(n) => nums.push(n),
                None => ok = false,
            }
        }
        ok.then_some((nums, inner.span()))
    }

    // ---- the file -------------------------------------------------------------------

    fn file(&mut self, sections: &[Section<'t>], options: ImportOptions) -> Option<ast::File> {
        let Some(sys) = sections.iter().find(|s| s.kind == Kind::System) else {
            let at = sections.first().map_or(Span::new(0, 0), |s| s.header);
            self.error(
                "the file has no [System] section",
                at,
                "expected [System] first",
                "a .fis file starts with [System]: Name, Type, NumInputs, NumOutputs, methods",
            );
            return None;
        };
        let keys = self.keys(sys);
        self.unknown_keys(sys, SYSTEM_KEYS, "System");
        for p in &sys.pragmas {
            self.bad_pragma(*p, "[System]");
        }
        let get = |k: &str| keys.get(k).copied();
        let required = |me: &mut Self, k: &str, shown: &str| {
            let e = get(k);
            if e.is_none() {
                me.error(
                    format!("[System] has no `{shown}`"),
                    sys.header,
                    "in this section",
                    format!("add a line `{shown}=...`"),
                );
            }
            e
        };
        let name = required(self, "name", "Name").and_then(|e| self.string(e.value, "Name"));
        let kind = required(self, "type", "Type").and_then(|e| self.system_type(e));
        // `Version` is accepted and ignored: the classic text format is the same in all.
        let declared = |me: &mut Self, k: &str, shown: &str| get(k).and_then(|e| me.count(e.value, shown));
        let n_inputs = declared(self, "numinputs", "NumInputs");
        let n_outputs = declared(self, "numoutputs", "NumOutputs");
        let n_rules = declared(self, "numrules", "NumRules");
        let k = kind.map(|(k, _)| k);

        let mut items = Vec::new();
        // Operators.
        let and = required(self, "andmethod", "AndMethod");
        let or = required(self, "ormethod", "OrMethod");
        let imp = required(self, "impmethod", "ImpMethod");
        let agg = required(self, "aggmethod", "AggMethod");
        let defuzz = required(self, "defuzzmethod", "DefuzzMethod");
        let mut settings = Vec::new();
        // MATLAB's names, and fuzzylite's `.fis` names for the norms MATLAB lacks.
        let tnorms = crate::norms::fis_choices(&crate::norms::TNORMS);
        let snorms = crate::norms::fis_choices(&crate::norms::SNORMS);
        settings.push(self.method(and, "and", "AndMethod", &tnorms));
        settings.push(self.method(or, "or", "OrMethod", &snorms));
        let imp = self.method(imp, "implication", "ImpMethod", &tnorms);
        let agg = self.method(agg, "aggregation", "AggMethod", &snorms);
        // A Sugeno system's implication and aggregation have no effect (the model ignores
        // them, as MATLAB does): they are checked but not carried over. A Tsukamoto system's
        // aggregation groups the degrees of each term; its implication has no effect. A
        // hybrid system's are its Mamdani outputs' own (placed below).
        let (mut hybrid_imp, mut hybrid_agg) = (None, None);
        match k {
            Some(SysType::Sugeno) => {}
            Some(SysType::Tsukamoto) => settings.push(agg),
            Some(SysType::Hybrid) => (hybrid_imp, hybrid_agg) = (imp, agg),
            Some(SysType::Mamdani) | None => {
                settings.push(imp);
                settings.push(agg);
            }
        }
        let defuzz_setting = self.method(
            defuzz,
            "defuzzifier",
            "DefuzzMethod",
            &[
                ("centroid", "centroid"),
                ("bisector", "bisector"),
                ("mom", "mom"),
                ("lom", "lom"),
                ("som", "som"),
                ("wtaver", "weighted_average"),
                ("wtsum", "weighted_sum"),
            ],
        );
        let mut hybrid_defuzz = None;
        if let (Some(mut s), Some((k, type_span))) = (defuzz_setting, kind) {
            let is_sugeno_defuzz = matches!(s.value.name.as_str(), "weighted_average" | "weighted_sum");
            if k == SysType::Hybrid {
                // fuzzylite writes the first output's defuzzifier; the outputs of the other
                // kind get their kind's default (placed with the outputs, below).
                hybrid_defuzz = Some(s.clone());
            } else if is_sugeno_defuzz != k.weighted() {
                let (what, want) = match k {
                    SysType::Sugeno => ("a Sugeno", "wtaver or wtsum"),
                    SysType::Tsukamoto => ("a Tsukamoto", "wtaver or wtsum"),
                    _ => ("a Mamdani", "centroid, bisector, mom, lom or som"),
                };
                let line = SourceFile::new("", self.text).line_col(type_span.start).0;
                self.error(
                    format!(
                        "DefuzzMethod `{}` does not suit {what} system",
                        self.slice(s.value.span)
                    ),
                    s.value.span,
                    "wrong kind of defuzzifier",
                    format!("the Type on line {line} makes this {what} system: use {want}"),
                );
            } else if options.native_sampling && !is_sugeno_defuzz {
                s.arg = Some(Number {
                    value: f64::from(MATLAB_SAMPLES),
                    span: s.value.span,
                });
                super::sampling::set_linspace(&mut s);
            }
            if k != SysType::Hybrid {
                settings.push(Some(s));
            }
        }

        // Variables.
        let inputs = self.variables(sections, true, n_inputs);
        let outputs = self.variables(sections, false, n_outputs);
        let term_counts_in: Vec<Option<usize>> = inputs.iter().map(|v| v.as_ref().map(|v| v.1)).collect();
        let term_counts_out: Vec<Option<usize>> = outputs.iter().map(|v| v.as_ref().map(|v| v.1)).collect();
        // Output kinds against the system type.
        let mut outputs = outputs;
        if let Some((k, type_span)) = kind {
            for v in outputs.iter().flatten() {
                self.output_kinds(&v.0, k, type_span);
            }
            if k == SysType::Hybrid {
                let ops = HybridOps {
                    implication: hybrid_imp,
                    aggregation: hybrid_agg,
                    defuzzifier: hybrid_defuzz,
                    native_sampling: options.native_sampling,
                };
                for v in outputs.iter_mut().flatten() {
                    self.hybrid_output(&mut v.0, &ops);
                }
            }
        }
        let input_names: Vec<Option<Ident>> = inputs.iter().map(|v| v.as_ref().map(|v| v.0.name.clone())).collect();
        let output_names: Vec<Option<Ident>> = outputs.iter().map(|v| v.as_ref().map(|v| v.0.name.clone())).collect();
        let in_terms: Vec<Vec<String>> = inputs.iter().map(|v| term_names(v.as_ref())).collect();
        let out_terms: Vec<Vec<String>> = outputs.iter().map(|v| term_names(v.as_ref())).collect();
        for v in inputs.into_iter().flatten() {
            items.push(Item::Input(v.0));
        }
        for v in outputs.into_iter().flatten() {
            items.push(Item::Output(v.0));
        }
        items.extend(settings.into_iter().flatten().map(Item::Setting));

        // Rules.
        let rules_sections: Vec<&Section<'t>> = sections.iter().filter(|s| s.kind == Kind::Rules).collect();
        let mut n_rule_lines = 0;
        for s in &rules_sections {
            for p in &s.pragmas {
                self.bad_pragma(*p, "[Rules]");
            }
        }
        if let Some(rs) = rules_sections.first() {
            let ctx = RuleCtx {
                inputs: &input_names,
                outputs: &output_names,
                in_terms: &in_terms,
                out_terms: &out_terms,
                in_counts: &term_counts_in,
                out_counts: &term_counts_out,
            };
            for line in &rs.lines {
                n_rule_lines += 1;
                if let Some(r) = self.rule(*line, &ctx) {
                    items.push(Item::Rule(r));
                }
            }
        }
        if let (Some((n, span)), Some(rs)) = (n_rules, rules_sections.first()) {
            if n != n_rule_lines {
                let line = SourceFile::new("", self.text).line_col(rs.header.start).0;
                self.error(
                    format!("NumRules is {n}, but [Rules] has {}", plural(n_rule_lines, "rule")),
                    span,
                    "does not match",
                    format!("the [Rules] section starts on line {line}; correct NumRules or the rules"),
                );
            }
        } else if let (Some((n, span)), None) = (n_rules, rules_sections.first()) {
            if n > 0 {
                self.error(
                    format!("NumRules is {n}, but the file has no [Rules] section"),
                    span,
                    "no rules follow",
                    "add a [Rules] section with one rule per line",
                );
            }
        }

        let (name, name_span) = name?;
        let system = ast::SystemDecl {
            name: Ident {
                name: sanitize_name(&name),
                span: name_span,
            },
            items,
            span: Span::new(0, self.text.len()),
        };
        Some(ast::File {
            systems: vec![system],
            trees: Vec::new(),
        })
    }

    fn slice(&self, span: Span) -> &'t str {
        self.text.get(span.start..span.end).unwrap_or("")
    }

    fn bad_pragma(&mut self, p: Piece<'t>, place: &str) {
        self.error(
            format!("`% fz: {}` is not understood in {place}", p.text),
            p.span(),
            "unknown fz comment",
            "the only `% fz:` comment is `% fz: default = X`, in an [OutputN] section",
        );
    }

    fn system_type(&mut self, e: &Entry<'t>) -> Option<(SysType, Span)> {
        let (t, span) = self.string(e.value, "Type")?;
        match t.to_ascii_lowercase().as_str() {
            "mamdani" => Some((SysType::Mamdani, span)),
            "sugeno" => Some((SysType::Sugeno, span)),
            "tsukamoto" => Some((SysType::Tsukamoto, span)),
            "hybrid" => Some((SysType::Hybrid, span)),
            _ => {
                self.error(
                    format!("the system type `{t}` is not supported"),
                    span,
                    "not supported",
                    "type-1 'mamdani' and 'sugeno' systems (MATLAB) and fuzzylite's 'tsukamoto' and 'hybrid' can be imported",
                );
                None
            }
        }
    }

    /// One output of a `Type='hybrid'` system (fuzzylite's exporter: one engine with
    /// Mamdani and Sugeno outputs): a Mamdani output takes the file's implication and
    /// aggregation as its own, and `DefuzzMethod` when that is of its kind; a Sugeno output
    /// the weighted defuzzifier when `DefuzzMethod` is one. fuzzylite writes the first
    /// output's defuzzifier only, so an output of the other kind gets its kind's default
    /// (`centroid`, `weighted_average`), with a warning at `DefuzzMethod`. A Sugeno output
    /// takes no aggregation: fuzzylite 6, which writes these files, ignores aggregation in
    /// weighted defuzzifiers.
    fn hybrid_output(&mut self, v: &mut ast::VarDecl, ops: &HybridOps) {
        let ast::TermSet::Explicit(terms) = &v.terms else {
            return;
        };
        let is_sugeno = |t: &ast::TermDecl| crate::shapes::lookup(&t.shape.name).is_some_and(|s| !s.membership);
        let sugeno = terms.iter().any(is_sugeno);
        if sugeno && !terms.iter().all(is_sugeno) {
            return; // mixed kinds: an error already (`output_kinds`)
        }
        let given = ops.defuzzifier.as_ref();
        let given_weighted = given.is_some_and(|s| s.value.name.starts_with("weighted"));
        if !sugeno {
            v.settings.extend(ops.implication.iter().cloned());
            v.settings.extend(ops.aggregation.iter().cloned());
        }
        let own = match given {
            Some(s) if given_weighted == sugeno => {
                let mut s = s.clone();
                if ops.native_sampling && !sugeno {
                    s.arg = Some(Number {
                        value: f64::from(MATLAB_SAMPLES),
                        span: s.value.span,
                    });
                    super::sampling::set_linspace(&mut s);
                }
                s
            }
            Some(s) => {
                let default = if sugeno { "weighted_average" } else { "centroid" };
                let kind = if sugeno { "Sugeno" } else { "Mamdani" };
                self.diags.push(
                    Diagnostic::warning(
                        format!(
                            "the hybrid system's DefuzzMethod does not suit its {kind} output `{}`: it takes `{default}`",
                            v.name.name
                        ),
                        s.value.span,
                    )
                    .with_label("the first output's defuzzifier")
                    .with_hint(format!(
                        "a .fis file has one DefuzzMethod; fuzzylite writes the first output's, so the {kind} outputs' is not in the file"
                    )),
                );
                hybrid_setting("defuzzifier", default, s.span, s.value.span)
            }
            None => return,
        };
        v.settings.push(own);
    }

    /// An operator key: its `.fz` setting, or a located error.
    fn method(
        &mut self,
        e: Option<&Entry<'t>>,
        key: &str,
        shown: &str,
        choices: &[(&str, &str)],
    ) -> Option<ast::Setting> {
        let e = e?;
        let (v, span) = self.string(e.value, shown)?;
        let lower = v.to_ascii_lowercase();
        let Some(&(_, fz)) = choices.iter().find(|(m, _)| *m == lower) else {
            let names: Vec<&str> = choices.iter().map(|(m, _)| *m).collect();
            self.error(
                format!("{shown} `{v}` is not supported"),
                span,
                "not supported",
                format!(
                    "{shown} may be {}; custom functions cannot be imported",
                    or_list(&names)
                ),
            );
            return None;
        };
        Some(ast::Setting {
            formula: None,
            key: Ident {
                name: key.to_string(),
                span: e.key.span(),
            },
            value: Ident {
                name: fz.to_string(),
                span,
            },
            arg: None,
            grid: None,
            comparator: None,
            arg2: None,
            span: e.line,
        })
    }

    /// Every [InputN] (or [OutputN]) section in order: the declaration and its term count,
    /// `None` for a broken one.
    fn variables(
        &mut self,
        sections: &[Section<'t>],
        input: bool,
        declared: Option<(usize, Span)>,
    ) -> Vec<Option<(ast::VarDecl, usize)>> {
        let (word, key) = if input {
            ("Input", "NumInputs")
        } else {
            ("Output", "NumOutputs")
        };
        let mut found: Vec<(usize, &Section<'t>)> = sections
            .iter()
            .filter_map(|s| match s.kind {
                Kind::Input(i) if input => Some((i, s)),
                Kind::Output(i) if !input => Some((i, s)),
                _ => None,
            })
            .collect();
        found.sort_by_key(|(i, _)| *i);
        found.dedup_by_key(|(i, _)| *i);
        match declared {
            Some((n, span)) if n != found.len() => {
                self.error(
                    format!(
                        "{key} is {n}, but the file has {}",
                        plural(found.len(), &format!("[{word}N] section"))
                    ),
                    span,
                    "does not match",
                    format!("correct {key} or add/remove [{word}N] sections"),
                );
            }
            _ => {}
        }
        for (k, (i, s)) in found.iter().enumerate() {
            if *i != k + 1 {
                self.error(
                    format!("[{word}{i}] without [{word}{}]", k + 1),
                    s.header,
                    "numbering gap",
                    format!("{word} sections are numbered [{word}1], [{word}2], ... without gaps"),
                );
                break;
            }
        }
        found.iter().map(|(_, s)| self.variable(s, input)).collect()
    }

    fn variable(&mut self, s: &Section<'t>, input: bool) -> Option<(ast::VarDecl, usize)> {
        let before = self.error_count();
        let keys = self.keys(s);
        let section_name = self.slice(s.header).trim_matches(['[', ']']).to_string();
        self.unknown_keys(s, VAR_KEYS, &section_name);
        let get = |k: &str| keys.get(k).copied();
        let missing = |me: &mut Self, k: &str| {
            me.error(
                format!("{} has no `{k}`", me.slice(s.header)),
                s.header,
                "in this section",
                format!("add a line `{k}=...`"),
            );
        };
        let name = match get("name") {
            Some(e) => self.string(e.value, "Name"),
            None => {
                missing(self, "Name");
                None
            }
        };
        let range = match get("range") {
            Some(e) => self.vector(e.value, "Range").and_then(|(nums, span)| {
                if nums.len() == 2 {
                    Some((nums[0], nums[1], e.value.span()))
                } else {
                    self.error(
                        format!("Range needs 2 numbers, got {}", nums.len()),
                        span,
                        "expected [lo hi]",
                        "write the range as [lo hi]",
                    );
                    None
                }
            }),
            None => {
                missing(self, "Range");
                None
            }
        };
        let declared = get("nummfs").and_then(|e| self.count(e.value, "NumMFs"));
        // Membership functions by number.
        let mut mfs: Vec<(usize, &Entry<'t>)> = Vec::new();
        for e in &s.entries {
            let k = e.key.text.to_ascii_lowercase();
            if let Some(n) = k.strip_prefix("mf").and_then(|n| n.parse::<usize>().ok()) {
                if n == 0 {
                    self.error(
                        "membership functions are numbered from MF1",
                        e.key.span(),
                        "MF0",
                        "rename it MF1, MF2, ...",
                    );
                    continue;
                }
                mfs.push((n, e));
            }
        }
        mfs.sort_by_key(|(n, _)| *n);
        mfs.dedup_by_key(|(n, _)| *n); // duplicates are reported by `keys`
        for (k, (n, e)) in mfs.iter().enumerate() {
            if *n != k + 1 {
                self.error(
                    format!("MF{n} without MF{}", k + 1),
                    e.key.span(),
                    "numbering gap",
                    "membership functions are numbered MF1, MF2, ... without gaps (rules refer to them by number)",
                );
                break;
            }
        }
        if let Some((n, span)) = declared {
            if n != mfs.len() {
                self.error(
                    format!("NumMFs is {n}, but the section has {}", plural(mfs.len(), "MF line")),
                    span,
                    "does not match",
                    "correct NumMFs or the MFk lines",
                );
            }
        }
        let mut terms = Vec::new();
        for (_, e) in &mfs {
            if let Some(t) = self.mf(e) {
                terms.push(t);
            }
        }
        let mut default = None;
        for p in &s.pragmas {
            match p.text.strip_prefix("default").map(str::trim_start) {
                Some(rest) if !input && rest.starts_with('=') => {
                    let body = p.sub(p.text.len() - rest.len() + 1, p.text.len()).trim();
                    // `nan` too: what the exporter writes for `default nan`.
                    default = if body.text.eq_ignore_ascii_case("nan") {
                        Some(Number {
                            value: f64::NAN,
                            span: body.span(),
                        })
                    } else {
                        self.number(body)
                    };
                }
                _ => self.bad_pragma(*p, &format!("[{section_name}]")),
            }
        }
        if self.error_count() > before {
            return None;
        }
        let (name, name_span) = name?;
        let (lo, hi, universe_span) = range?;
        super::super::rename_duplicate_terms(
            &mut terms,
            "the rules refer to terms by number, so each keeps its own (MATLAB's meaning; fuzzylite reads them by name, as the first)",
            &mut self.diags,
        );
        let n_terms = terms.len();
        let decl = ast::VarDecl {
            name: Ident {
                name: sanitize_name(&name),
                span: name_span,
            },
            lo,
            hi,
            universe_span,
            default,
            settings: Vec::new(),
            terms: ast::TermSet::Explicit(terms),
            span: s.span,
        };
        self.variables.push((decl.clone(), !input));
        Some((decl, n_terms))
    }

    fn error_count(&self) -> usize {
        self.diags.iter().filter(|d| d.is_error()).count()
    }

    /// fuzzylite 6.0's `.fis` exporter writes `'binarymf,[...]` without the type's closing
    /// quote: read `'type,` as `'type',` (with a warning) when a `,[` follows a type name.
    fn unclosed_type(&mut self, cur: &mut Cursor<'t>) -> Option<(String, Span)> {
        let rest = cur.rest().strip_prefix('\'')?;
        let end = rest.find(",[")?;
        let ty = &rest[..end];
        if ty.is_empty() || !ty.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return None;
        }
        let span = Span::new(cur.p.start + cur.pos + 1, cur.p.start + cur.pos + 1 + end);
        cur.pos += 1 + end;
        self.diags.push(
            Diagnostic::warning(format!("the type `{ty}` has no closing quote"), span)
                .with_label("read as if quoted")
                .with_hint(format!(
                    "write '{ty}' (fuzzylite 6.0 writes its binarymf lines without the quote)"
                )),
        );
        Some((ty.to_string(), span))
    }

    /// `MFk='name':'type',[params]`.
    fn mf(&mut self, e: &Entry<'t>) -> Option<ast::TermDecl> {
        let mut cur = Cursor { p: e.value, pos: 0 };
        let bad = |me: &mut Self, at: Span| {
            me.error(
                format!("`{}` is not a membership function", e.value.text),
                at,
                "expected 'name':'type',[params]",
                "an MF line reads MF1='name':'trimf',[0 5 10]",
            );
        };
        let Some((name, name_span)) = cur.quoted() else {
            bad(self, e.value.span());
            return None;
        };
        cur.ws();
        let colon = cur.eat(':');
        cur.ws();
        let at_type = cur.pos;
        let ty = match colon.then(|| cur.quoted()).flatten() {
            Some(ty) => Some(ty),
            None if colon => {
                cur.pos = at_type;
                self.unclosed_type(&mut cur)
            }
            None => None,
        };
        cur.ws();
        let comma = cur.eat(',');
        cur.ws();
        let (Some((ty, ty_span)), true) = (ty, comma) else {
            let at = cur.here();
            bad(self, at);
            return None;
        };
        let params = cur.remaining();
        if ty.eq_ignore_ascii_case("function") {
            return self.function_mf(&name, name_span, ty_span, params, e.line);
        }
        let (ps, params_span) = self.vector(params, "the parameters")?;
        let lower = ty.to_ascii_lowercase();
        let Some(ty_info) = mf_type(&lower) else {
            self.error(
                format!("the membership function type `{ty}` is not supported"),
                ty_span,
                "not supported",
                format!(
                    "supported: {} (custom MF functions cannot be imported)",
                    mf_types().map(|m| m.name).collect::<Vec<_>>().join(", ")
                ),
            );
            return None;
        };
        if let Some(n) = ty_info.arity {
            if ps.len() != n {
                self.error(
                    format!("`{ty}` takes {n} parameters, got {}", ps.len()),
                    params_span,
                    "wrong number of parameters",
                    format!("{ty} {}", ty_info.foreign.written),
                );
                return None;
            }
        }
        let synth = |value: f64| Number {
            value,
            span: params_span,
        };
        let params = match lower.as_str() {
            "linsmf" => vec![ps[0], synth(0.0), ps[1], synth(1.0)],
            "linzmf" => vec![ps[0], synth(1.0), ps[1], synth(0.0)],
            _ => ty_info.foreign.to_fz(&ps),
        };
        Some(ast::TermDecl {
            name: Ident {
                name: sanitize_name(&name),
                span: name_span,
            },
            shape: Ident {
                name: ty_info.fz.to_string(),
                span: ty_span,
            },
            params,
            params_span,
            formula: None,
            span: e.line,
        })
    }

    /// `MFk='name':'function',[formula]`: fuzzylite's FisExporter writes a `Function` term
    /// so, its formula in the brackets (the checker parses it, located in this file).
    fn function_mf(
        &mut self,
        name: &str,
        name_span: Span,
        ty_span: Span,
        params: Piece<'t>,
        line: Span,
    ) -> Option<ast::TermDecl> {
        let inner = params.text.strip_prefix('[').and_then(|s| s.strip_suffix(']'));
        let Some(inner) = inner else {
            self.error(
                "a function's formula must be in brackets",
                params.span(),
                "expected [formula]",
                "fuzzylite writes MF1='f':'function',[sin(x)/x]",
            );
            return None;
        };
        let formula = params.sub(1, 1 + inner.len()).trim();
        Some(ast::TermDecl {
            name: Ident {
                name: sanitize_name(name),
                span: name_span,
            },
            shape: Ident {
                name: "function".to_string(),
                span: ty_span,
            },
            params: Vec::new(),
            params_span: formula.span(),
            formula: Some(ast::Formula {
                text: formula.text.to_string(),
                span: formula.span(),
            }),
            span: line,
        })
    }

    /// Sugeno outputs need constant/linear terms, Mamdani outputs membership functions,
    /// Tsukamoto outputs monotone ones; a hybrid system's outputs are each of one kind
    /// (fuzzylite's `function` is either: a membership function of `x` in a Mamdani system).
    fn output_kinds(&mut self, v: &ast::VarDecl, kind: SysType, type_span: Span) {
        let ast::TermSet::Explicit(terms) = &v.terms else {
            return;
        };
        let line = SourceFile::new("", self.text).line_col(type_span.start).0;
        let first_sugeno = terms
            .first()
            .map(|t| crate::shapes::lookup(&t.shape.name).is_some_and(|s| !s.membership));
        for t in terms {
            if t.formula.is_some() {
                continue;
            }
            let sugeno_term = crate::shapes::lookup(&t.shape.name).is_some_and(|s| !s.membership);
            if kind == SysType::Hybrid {
                if Some(sugeno_term) != first_sugeno {
                    self.error(
                        format!(
                            "output `{}` mixes Sugeno and Mamdani terms: `{}`",
                            v.name.name,
                            self.slice(t.shape.span)
                        ),
                        t.shape.span,
                        "of the other kind",
                        "in a hybrid system each output is Mamdani (membership functions) or Sugeno (constant, linear, function)",
                    );
                }
                continue;
            }
            if kind == SysType::Tsukamoto {
                if !TSUKAMOTO_SHAPES.contains(&t.shape.name.as_str()) {
                    self.error(
                        format!(
                            "a Tsukamoto output needs a monotone term, not `{}`",
                            self.slice(t.shape.span)
                        ),
                        t.shape.span,
                        "not monotone",
                        format!(
                            "the Type on line {line} is 'tsukamoto'; its outputs' terms are rampmf, sigmf, smf, zmf, concavemf or arcmf"
                        ),
                    );
                }
                continue;
            }
            if sugeno_term && kind == SysType::Mamdani {
                self.error(
                    format!(
                        "`{}` is a Sugeno output type, but the system is Mamdani",
                        self.slice(t.shape.span)
                    ),
                    t.shape.span,
                    "Sugeno output",
                    format!("the Type on line {line} is 'mamdani'; Mamdani outputs need membership functions"),
                );
            } else if !sugeno_term && kind == SysType::Sugeno {
                self.error(
                    format!(
                        "a Sugeno output needs a constant or linear term, not `{}`",
                        self.slice(t.shape.span)
                    ),
                    t.shape.span,
                    "not a Sugeno output",
                    format!("the Type on line {line} is 'sugeno'; its outputs are 'constant' or 'linear'"),
                );
            }
        }
    }

    // ---- rules ----------------------------------------------------------------------

    /// One line of [Rules]: `i1 ... in, o1 ... om (w) : c`, or the older form without
    /// punctuation `i1 ... in o1 ... om w c`.
    fn rule(&mut self, line: Piece<'t>, ctx: &RuleCtx) -> Option<ast::RuleDecl> {
        let (n_in, n_out) = (ctx.inputs.len(), ctx.outputs.len());
        let bad = |me: &mut Self, at: Span, label: &str, msg: String| {
            me.error(
                msg,
                at,
                label,
                format!(
                    "a rule reads `{}, {} (weight) : connective` — one term index per input, then per output; 0 = none, -k = not term k; connective 1 = and, 2 = or",
                    vec!["i"; n_in].join(" "),
                    vec!["o"; n_out].join(" ")
                ),
            );
        };
        let toks: Vec<Piece<'t>> = rule_tokens(line);
        let is_punct = |p: &Piece| matches!(p.text, "," | "(" | ")" | ":");
        let (ants, cons, weight, conn);
        if toks.iter().any(is_punct) {
            // i..., o... (w) : c
            let texts: Vec<&str> = toks.iter().map(|t| t.text).collect();
            let comma = texts.iter().position(|t| *t == ",");
            let open = texts.iter().position(|t| *t == "(");
            let close = texts.iter().position(|t| *t == ")");
            let colon = texts.iter().position(|t| *t == ":");
            let (Some(open), Some(close), Some(colon)) = (open, close, colon) else {
                bad(
                    self,
                    line.span(),
                    "malformed rule",
                    format!("`{}` is not a rule", line.text),
                );
                return None;
            };
            let commas = texts.iter().filter(|t| **t == ",").count();
            let comma_ok = commas <= 1 && comma.is_none_or(|c| c < open);
            if !(comma_ok && close == open + 2 && colon == close + 1 && toks.len() == colon + 2) {
                bad(
                    self,
                    line.span(),
                    "malformed rule",
                    format!("`{}` is not a rule", line.text),
                );
                return None;
            }
            let numbers_before: Vec<Piece<'t>> = toks[..open].iter().filter(|t| t.text != ",").copied().collect();
            let split = match comma {
                Some(c) => c,
                None => n_in,
            };
            if numbers_before.len() != n_in + n_out || split != n_in {
                let (what, got, want) = match comma {
                    Some(c) if c != n_in => ("input", c, n_in),
                    Some(_) => ("output", numbers_before.len() - n_in, n_out),
                    None => ("input and output", numbers_before.len(), n_in + n_out),
                };
                let at = Span::new(line.start, toks[open].start);
                bad(
                    self,
                    at,
                    "wrong number of indices",
                    format!("the rule has {got} {what} indices; the system needs {want}"),
                );
                return None;
            }
            ants = numbers_before[..n_in].to_vec();
            cons = numbers_before[n_in..].to_vec();
            weight = toks[open + 1];
            conn = toks[colon + 1];
        } else {
            if toks.len() != n_in + n_out + 2 {
                bad(
                    self,
                    line.span(),
                    "wrong number of fields",
                    format!(
                        "the rule has {} numbers; without punctuation it needs {} ({n_in} inputs, {n_out} outputs, weight, connective)",
                        toks.len(),
                        n_in + n_out + 2
                    ),
                );
                return None;
            }
            ants = toks[..n_in].to_vec();
            cons = toks[n_in..n_in + n_out].to_vec();
            weight = toks[n_in + n_out];
            conn = toks[n_in + n_out + 1];
        }
        let before = self.error_count();
        let weight = self.number(weight);
        let connective = self.number(conn).and_then(|n| {
            if n.value == 1.0 || n.value == 2.0 {
                Some(n.value == 1.0)
            } else {
                self.error(
                    format!("connective `{}` is not 1 (and) or 2 (or)", conn.text),
                    n.span,
                    "not a connective",
                    "the number after `:` is 1 for and, 2 for or",
                );
                None
            }
        });
        let mut tests = Vec::new();
        for (i, tok) in ants.iter().enumerate() {
            let Some((k, hedges)) = self.index(*tok, ctx.inputs[i].as_ref(), ctx.in_counts[i], "input", i) else {
                continue;
            };
            let any = hedges == ["any"];
            // Index 0 is no test, but `0.99` is fuzzylite's `VAR is any` (its FisExporter
            // writes it, its FisImporter reads it so).
            if k == 0 && !any {
                continue;
            }
            let word = |w: &str| Ident {
                name: w.to_string(),
                span: tok.span(),
            };
            let term = match k.unsigned_abs() as usize {
                0 => Some("any"),
                n => ctx.in_terms[i].get(n - 1).map(String::as_str),
            };
            let (Some(var), Some(term)) = (ctx.inputs[i].as_ref(), term) else {
                continue;
            };
            tests.push(Condition::Is {
                var: Ident {
                    name: var.name.clone(),
                    span: tok.span(),
                },
                negated: k < 0,
                hedges: if any {
                    Vec::new()
                } else {
                    hedges.iter().map(|h| word(h)).collect()
                },
                term: word(if any { "any" } else { term }),
                span: tok.span(),
            });
        }
        let mut consequents = Vec::new();
        for (o, tok) in cons.iter().enumerate() {
            let Some((k, hedges)) = self.index(*tok, ctx.outputs[o].as_ref(), ctx.out_counts[o], "output", o) else {
                continue;
            };
            if k < 0 {
                self.error(
                    "a negated consequent is not supported",
                    tok.span(),
                    "NOT in a conclusion",
                    "a rule can conclude `output is term` but not `output is not term`; rewrite the rule without the minus sign",
                );
                continue;
            }
            if k == 0 {
                continue;
            }
            let (Some(var), Some(term)) = (ctx.outputs[o].as_ref(), ctx.out_terms[o].get(k as usize - 1)) else {
                continue;
            };
            let word = |w: &str| Ident {
                name: w.to_string(),
                span: tok.span(),
            };
            consequents.push(ast::Conclusion {
                output: word(&var.name),
                // `any` is no hedge of a conclusion: the checker reports the unknown term.
                hedges: hedges.iter().filter(|h| **h != "any").map(|h| word(h)).collect(),
                term: word(if hedges == ["any"] { "any" } else { term }),
            });
        }
        // fuzzylite's FisImporter makes the rule `then a is very A and b is B`, read as fuzzylite does.
        ast::carry_conclusion_hedges(&mut consequents);
        if self.error_count() > before {
            return None;
        }
        let all_known = ctx.inputs.iter().chain(ctx.outputs).all(Option::is_some);
        if tests.is_empty() && all_known {
            let at = Span::new(line.start, ants.last().map_or(line.start, |t| t.span().end));
            self.error(
                "a rule with every input index 0 has no condition",
                at,
                "no condition",
                "a rule needs at least one input term; an always-true rule is not supported",
            );
            return None;
        }
        if consequents.is_empty() && all_known {
            let at = Span::new(cons[0].start, cons.last().map_or(line.start, |t| t.span().end));
            self.error(
                "a rule with every output index 0 concludes nothing",
                at,
                "no conclusion",
                "give at least one output a term index",
            );
            return None;
        }
        let condition = if tests.len() == 1 {
            tests.remove(0)
        } else if connective? {
            Condition::And(tests)
        } else {
            Condition::Or(tests)
        };
        Some(ast::RuleDecl {
            condition,
            consequents,
            weight,
            span: line.span(),
        })
    }

    /// A term index (0, k or -k) for variable `v` with `count` terms.
    /// A term index with fuzzylite's hedge code in its fraction (`2.2` = term 2 `very`;
    /// the sign is `not`): the signed whole index and the hedges, as written (outermost
    /// first; `any` alone for `.99`).
    fn index(
        &mut self,
        tok: Piece<'t>,
        v: Option<&Ident>,
        count: Option<usize>,
        role: &str,
        i: usize,
    ) -> Option<(i64, &'static [&'static str])> {
        let n = self.number(tok)?;
        let frac = n.value.abs().fract();
        let Some(&(_, hedges)) = FIS_HEDGES.iter().find(|(code, _)| (frac - code).abs() < 1e-6) else {
            self.error(
                format!("`{}` is not a whole term index", tok.text),
                n.span,
                "not a term index",
                "term indices are whole numbers, or fuzzylite's hedge codes: .01 seldom, .05 somewhat, .2 very, .3 extremely, .4 very very, .99 any",
            );
            return None;
        };
        let (Some(v), Some(count)) = (v, count) else {
            return None;
        };
        if n.value.abs().trunc() > count as f64 {
            self.error(
                format!("{role} {} (`{}`) has no term {}", i + 1, v.name, n.value.abs().trunc()),
                n.span,
                "no such term",
                format!("`{}` has {}", v.name, plural(count, "membership function")),
            );
            return None;
        }
        Some((n.value.trunc() as i64, hedges))
    }
}

/// fuzzylite's `.fis` hedge codes (the fraction of a term index, as its FisExporter writes
/// them and its FisImporter reads them) and the hedges they stand for.
const FIS_HEDGES: [(f64, &[&str]); 7] = [
    (0.0, &[]),
    (0.01, &["seldom"]),
    (0.05, &["somewhat"]),
    (0.2, &["very"]),
    (0.3, &["extremely"]),
    (0.4, &["very", "very"]),
    (0.99, &["any"]),
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SysType {
    Mamdani,
    Sugeno,
    /// fuzzylite's: weighted defuzzifiers over monotone output terms.
    Tsukamoto,
    /// fuzzylite's: Mamdani and Sugeno outputs in one system.
    Hybrid,
}

impl SysType {
    /// Whether `DefuzzMethod` must be a weighted one (`wtaver`, `wtsum`).
    fn weighted(self) -> bool {
        matches!(self, SysType::Sugeno | SysType::Tsukamoto)
    }
}

/// The `.fz` shapes of a Tsukamoto output's terms (monotone, so each level has one point).
const TSUKAMOTO_SHAPES: [&str; 6] = ["ramp", "sigmoid", "s_shape", "z_shape", "concave", "arc"];

/// A hybrid system's operators, as read from `[System]`, for its outputs.
struct HybridOps {
    implication: Option<ast::Setting>,
    aggregation: Option<ast::Setting>,
    defuzzifier: Option<ast::Setting>,
    native_sampling: bool,
}

/// A setting `key = value` placed at `span` (`value_span`: its value), for an output.
fn hybrid_setting(key: &str, value: &str, span: Span, value_span: Span) -> ast::Setting {
    ast::Setting {
        formula: None,
        key: Ident {
            name: key.to_string(),
            span,
        },
        value: Ident {
            name: value.to_string(),
            span: value_span,
        },
        arg: None,
        arg2: None,
        comparator: None,
        grid: None,
        span,
    }
}

struct RuleCtx<'a> {
    inputs: &'a [Option<Ident>],
    outputs: &'a [Option<Ident>],
    in_terms: &'a [Vec<String>],
    out_terms: &'a [Vec<String>],
    in_counts: &'a [Option<usize>],
    out_counts: &'a [Option<usize>],
}

fn term_names(v: Option<&(ast::VarDecl, usize)>) -> Vec<String> {
    match v.map(|v| &v.0.terms) {
        Some(ast::TermSet::Explicit(ts)) => ts.iter().map(|t| t.name.name.clone()).collect(),
        _ => Vec::new(),
    }
}

const SYSTEM_KEYS: &[&str] = &[
    "name",
    "type",
    "version",
    "numinputs",
    "numoutputs",
    "numrules",
    "andmethod",
    "ormethod",
    "impmethod",
    "aggmethod",
    "defuzzmethod",
];

const VAR_KEYS: &[&str] = &["name", "range", "nummfs"];

fn known_list(known: &[&str], what: &str) -> String {
    let proper = |k: &str| match k {
        "name" => "Name",
        "type" => "Type",
        "version" => "Version",
        "numinputs" => "NumInputs",
        "numoutputs" => "NumOutputs",
        "numrules" => "NumRules",
        "andmethod" => "AndMethod",
        "ormethod" => "OrMethod",
        "impmethod" => "ImpMethod",
        "aggmethod" => "AggMethod",
        "defuzzmethod" => "DefuzzMethod",
        "range" => "Range",
        _ => "NumMFs",
    };
    let mut names: Vec<&str> = known.iter().map(|k| proper(k)).collect();
    if what != "System" {
        names.push("MF1, MF2, ...");
    }
    names.join(", ")
}

/// A MATLAB MF type the importer reads.
struct MfType {
    /// MATLAB's name.
    name: &'static str,
    /// Its parameter count, if fixed.
    arity: Option<usize>,
    /// The `.fz` shape it becomes.
    fz: &'static str,
    /// Its parameter order and MATLAB's parameter list.
    foreign: Foreign,
}

/// MATLAB's two-point `linsmf`/`linzmf`, read as `points` (the table has no single MATLAB
/// name for a point list).
const LIN_MFS: [Foreign; 2] = [
    Foreign {
        name: "linsmf",
        order: &[],
        written: "[a b]",
    },
    Foreign {
        name: "linzmf",
        order: &[],
        written: "[a b]",
    },
];

/// Every MATLAB MF type the importer reads: the table's, then `linsmf` and `linzmf`.
fn mf_types() -> impl Iterator<Item = MfType> {
    let table = SHAPES.iter().filter_map(|s| {
        s.fis.map(|foreign| MfType {
            name: foreign.name,
            arity: s.params.count(),
            fz: s.keyword,
            foreign,
        })
    });
    table.chain(LIN_MFS.into_iter().map(|foreign| MfType {
        name: foreign.name,
        arity: Some(2),
        fz: "points",
        foreign,
    }))
}

fn mf_type(name: &str) -> Option<MfType> {
    mf_types().find(|m| m.name == name)
}

fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

fn or_list(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// A decimal number as MATLAB writes it: `1`, `-0.5`, `.25`, `2.5e-3`, `+1`, `-0`.
fn parse_number(s: &str) -> Option<f64> {
    // MATLAB and fuzzylite write infinities as `Inf` / `inf` (e.g. a binarymf's direction).
    match s.to_ascii_lowercase().as_str() {
        "inf" | "+inf" => return Some(f64::INFINITY),
        "-inf" => return Some(f64::NEG_INFINITY),
        _ => {}
    }
    let b = s.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let int_start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let mut digits = i - int_start;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        let frac_start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        digits += i - frac_start;
    }
    if digits == 0 {
        return None;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        let exp_start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        if i == exp_start {
            return None;
        }
    }
    if i != b.len() {
        return None;
    }
    s.strip_prefix('+').unwrap_or(s).parse().ok()
}

/// The pieces of `p` between separators.
fn tokens<'t>(p: Piece<'t>, sep: impl Fn(char) -> bool) -> Vec<Piece<'t>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in p.text.char_indices() {
        if sep(c) {
            if let Some(s) = start.take() {
                out.push(p.sub(s, i));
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

/// A rule line's tokens: numbers (any run of other characters) and the punctuation
/// `,`, `(`, `)`, `:` as single tokens.
fn rule_tokens(line: Piece<'_>) -> Vec<Piece<'_>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in line.text.char_indices() {
        let punct = matches!(c, ',' | '(' | ')' | ':');
        if c.is_whitespace() || punct {
            if let Some(s) = start.take() {
                out.push(line.sub(s, i));
            }
            if punct {
                out.push(line.sub(i, i + 1));
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push(line.sub(s, line.text.len()));
    }
    out
}

/// A cursor over a value.
struct Cursor<'t> {
    p: Piece<'t>,
    pos: usize,
}

impl<'t> Cursor<'t> {
    fn rest(&self) -> &'t str {
        &self.p.text[self.pos..]
    }

    fn here(&self) -> Span {
        let end = self.p.text[self.pos..]
            .char_indices()
            .nth(1)
            .map_or(self.p.text.len(), |(i, _)| self.pos + i);
        Span::new(self.p.start + self.pos, self.p.start + end.max(self.pos))
    }

    fn remaining(&self) -> Piece<'t> {
        self.p.sub(self.pos, self.p.text.len()).trim()
    }

    fn ws(&mut self) {
        let rest = self.rest();
        self.pos += rest.len() - rest.trim_start().len();
    }

    fn eat(&mut self, c: char) -> bool {
        if self.rest().starts_with(c) {
            self.pos += c.len_utf8();
            true
        } else {
            false
        }
    }

    /// `'...'` with `''` for a quote inside: the content and its span.
    fn quoted(&mut self) -> Option<(String, Span)> {
        self.ws();
        if !self.eat('\'') {
            return None;
        }
        let start = self.pos;
        let mut out = String::new();
        loop {
            let rest = self.rest();
            let c = rest.chars().next()?;
            if c == '\'' {
                if rest[1..].starts_with('\'') {
                    out.push('\'');
                    self.pos += 2;
                    continue;
                }
                let span = Span::new(self.p.start + start, self.p.start + self.pos);
                self.pos += 1;
                return Some((out, span));
            }
            out.push(c);
            self.pos += c.len_utf8();
        }
    }
}
