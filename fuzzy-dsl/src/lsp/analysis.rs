//! What the language server knows about one document, in byte offsets: diagnostics, the
//! names in it and where each is declared and used, hover text, completions, renames,
//! symbols and quick fixes. No protocol types here except in [`super`]'s conversions.

use crate::ast::{self, Condition, Item, TermSet};
use crate::diagnostic::{Diagnostic, SourceFile};
use crate::interop::{self, Format, ImportOptions};
use crate::model::{Antecedent, Model, RuleOrigin, Span};
use crate::show;

/// A name of the language: a variable, or a term of a variable, within one system.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Symbol {
    /// A variable.
    Var {
        /// Index of the system in the file.
        system: usize,
        /// The variable's name.
        name: String,
    },
    /// A term.
    Term {
        /// Index of the system in the file.
        system: usize,
        /// The variable the term belongs to.
        var: String,
        /// The term's name.
        name: String,
    },
}

/// One place a [`Symbol`] is written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Occurrence {
    /// Where.
    pub span: Span,
    /// What it names.
    pub symbol: Symbol,
    /// Whether this is its declaration.
    pub is_declaration: bool,
}

/// A document analysed: its text, parse tree (if it parses), model (if it checks) and every
/// diagnostic.
pub struct Analysis {
    /// The text.
    pub text: String,
    /// The parse tree, when the text parses (`.fz` only).
    pub tree: Option<ast::File>,
    /// The checked model, when it checks.
    pub model: Option<Model>,
    /// Errors and warnings, as `fz check` reports them.
    pub diagnostics: Vec<Diagnostic>,
    /// Every name written in the file, in source order.
    pub occurrences: Vec<Occurrence>,
    /// The last parse tree of this document that parsed, while the text does not (names
    /// for completion as the user types).
    pub previous: Option<ast::File>,
}

/// What completion offers at a position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Completion {
    /// The text inserted.
    pub label: String,
    /// What it is ("term of `e`", "shape", ...).
    pub detail: String,
}

/// One text replacement.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Edit {
    /// The text replaced.
    pub span: Span,
    /// The new text.
    pub text: String,
}

/// A quick fix: a title and its edits.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fix {
    /// What it does, e.g. "replace `NX` with `NB`".
    pub title: String,
    /// The edits.
    pub edits: Vec<Edit>,
}

/// A document symbol: name, kind, span and children.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// The name shown.
    pub name: String,
    /// `system`, `input`, `output`, `term` or `table`.
    pub kind: &'static str,
    /// The whole item.
    pub span: Span,
    /// Its name.
    pub name_span: Span,
    /// What it holds.
    pub children: Vec<Outline>,
}

/// The values each operator setting accepts (tested against the checker).
pub const OPERATORS: &[(&str, &[&str])] = &[
    ("and", &crate::norms::TNORM_NAMES),
    ("or", &crate::norms::SNORM_NAMES),
    ("implication", &crate::norms::TNORM_NAMES),
    ("aggregation", &crate::norms::SNORM_NAMES),
    (
        "activation",
        &[
            "general",
            "first",
            "last",
            "highest",
            "lowest",
            "proportional",
            "threshold",
        ],
    ),
    (
        "defuzzifier",
        &[
            "centroid",
            "bisector",
            "mom",
            "som",
            "lom",
            "weighted_average",
            "weighted_sum",
        ],
    ),
];

/// The `.fz` keywords (completion offers them; names may not be one).
const KEYWORDS: &[&str] = crate::keywords::FZ;

impl Analysis {
    /// Analyse `text`, named `path` (its extension picks the format: `.fis` and `.fcl` get
    /// diagnostics only).
    pub fn new(path: &str, text: &str) -> Self {
        let mut a = Analysis {
            text: text.to_string(),
            tree: None,
            model: None,
            diagnostics: Vec::new(),
            occurrences: Vec::new(),
            previous: None,
        };
        match Format::from_path(path) {
            Some(Format::Fz) | None => {
                let file = SourceFile::new(path, text);
                match crate::parse::parse(&file) {
                    Err(d) => a.diagnostics.push(d),
                    Ok(tree) => {
                        match crate::check::check(&file, &tree) {
                            Ok((m, w)) => {
                                a.model = Some(m);
                                a.diagnostics = w.items;
                            }
                            Err(ds) => a.diagnostics = ds.items,
                        }
                        a.occurrences = occurrences(&tree);
                        a.tree = Some(tree);
                    }
                }
            }
            Some(_) => match interop::load_path(path, text.as_bytes(), ImportOptions::default()) {
                Ok((m, w)) => {
                    a.model = Some(m);
                    a.diagnostics = w.items;
                }
                Err(ds) => a.diagnostics = ds.items,
            },
        }
        a
    }

    /// Like [`Analysis::new`], remembering the names of `before` (the document's previous
    /// analysis) if `text` does not parse.
    pub fn after(path: &str, text: &str, before: Option<Analysis>) -> Self {
        let mut a = Analysis::new(path, text);
        if a.tree.is_none() {
            a.previous = before.and_then(|b| b.tree.or(b.previous));
        }
        a
    }

    /// The parse tree to take names from: this text's, or the last one that parsed.
    fn names(&self) -> Option<&ast::File> {
        self.tree.as_ref().or(self.previous.as_ref())
    }

    /// The occurrence under byte offset `at` (its end counts, for a cursor after a name).
    pub fn occurrence_at(&self, at: usize) -> Option<&Occurrence> {
        self.occurrences
            .iter()
            .find(|o| o.span.start <= at && at <= o.span.end && o.span.start < o.span.end)
    }

    /// Where the symbol under `at` is declared.
    pub fn definition(&self, at: usize) -> Option<Span> {
        let sym = &self.occurrence_at(at)?.symbol;
        self.occurrences
            .iter()
            .find(|o| o.is_declaration && &o.symbol == sym)
            .map(|o| o.span)
    }

    /// Every place the symbol under `at` is written (declaration first if wanted).
    pub fn references(&self, at: usize, include_declaration: bool) -> Vec<Span> {
        let Some(sym) = self.occurrence_at(at).map(|o| o.symbol.clone()) else {
            return Vec::new();
        };
        self.occurrences
            .iter()
            .filter(|o| o.symbol == sym && (include_declaration || !o.is_declaration))
            .map(|o| o.span)
            .collect()
    }

    /// The edits renaming the symbol under `at` to `new_name`, or why not.
    pub fn rename(&self, at: usize, new_name: &str) -> Result<Vec<Edit>, String> {
        if !is_identifier(new_name) {
            return Err(format!(
                "`{new_name}` is not a name (letters, digits and `_`, not a keyword)"
            ));
        }
        let spans = self.references(at, true);
        if spans.is_empty() {
            return Err("no variable or term here".to_string());
        }
        Ok(spans
            .into_iter()
            .map(|span| Edit {
                span,
                text: new_name.to_string(),
            })
            .collect())
    }

    fn var_decl(&self, system: usize, name: &str) -> Option<(&'static str, &ast::VarDecl)> {
        var_decl(self.tree.as_ref()?, system, name)
    }

    /// The term names of variable `name` of system `system`, as declared.
    pub fn terms_of(&self, system: usize, name: &str) -> Vec<String> {
        let decl = self.names().and_then(|t| var_decl(t, system, name));
        match decl.map(|(_, v)| &v.terms) {
            Some(TermSet::Triangles { names, .. }) => names.iter().map(|n| n.name.clone()).collect(),
            Some(TermSet::Explicit(ts)) => ts.iter().map(|t| t.name.name.clone()).collect(),
            None => Vec::new(),
        }
    }

    fn variables(&self, system: usize, kind: Option<&str>) -> Vec<String> {
        let Some(sys) = self.names().and_then(|t| t.systems.get(system)) else {
            return Vec::new();
        };
        sys.items
            .iter()
            .filter_map(|it| match it {
                Item::Input(v) if kind != Some("output") => Some(v.name.name.clone()),
                Item::Output(v) if kind != Some("input") => Some(v.name.name.clone()),
                _ => None,
            })
            .collect()
    }

    /// The system whose text holds `at` (the last one before it, when between systems).
    fn system_at(&self, at: usize) -> usize {
        let Some(tree) = self.names() else { return 0 };
        tree.systems.iter().rposition(|s| s.span.start <= at).unwrap_or(0)
    }

    /// Markdown for the symbol or table cell under `at`.
    pub fn hover(&self, at: usize) -> Option<(String, Span)> {
        let occ = self.occurrence_at(at)?;
        let text = match &occ.symbol {
            Symbol::Var { system, name } => self.hover_var(*system, name)?,
            Symbol::Term { system, var, name } => {
                let mut s = String::new();
                if let Some(rule) = self.cell_rule(occ.span) {
                    s.push_str(&format!("```fz\n{rule}\n```\n\n"));
                }
                s.push_str(&self.hover_term(*system, var, name)?);
                s
            }
        };
        Some((text, occ.span))
    }

    fn hover_var(&self, system: usize, name: &str) -> Option<String> {
        let (kind, v) = self.var_decl(system, name)?;
        let u = format!(
            "[{}, {}]",
            crate::fmt::number_text(self.slice(v.lo.span)),
            crate::fmt::number_text(self.slice(v.hi.span))
        );
        let mut s = format!("**{kind} `{name}`** in {u}");
        if let Some(d) = &v.default {
            s.push_str(&format!(", default {}", crate::fmt::number_text(self.slice(d.span))));
        }
        let terms = self.terms_of(system, name);
        s.push_str(&format!("\n\n{} terms: {}", terms.len(), terms.join(", ")));
        if matches!(v.terms, TermSet::Triangles { .. }) {
            s.push_str(" (evenly spaced triangles)");
        }
        Some(s)
    }

    fn hover_term(&self, system: usize, var: &str, name: &str) -> Option<String> {
        let (kind, _) = self.var_decl(system, var)?;
        let mut s = format!("**term `{name}`** of {kind} `{var}`");
        let Some(m) = &self.model else {
            return Some(s);
        };
        let sys = m.systems.get(system)?;
        let (vi, is_input) = match sys.input_index(var) {
            Some(i) => (i, true),
            None => (sys.output_index(var)?, false),
        };
        let v = if is_input {
            &sys.inputs[vi]
        } else {
            &sys.outputs[vi].var
        };
        let ti = v.term_index(name)?;
        let shape = &v.terms[ti].shape;
        s.push_str(&format!("\n\n`{}({})`", shape.keyword(), shape.args_text(show::number)));
        if let Some(peak) = peak(v, ti) {
            s.push_str(&format!(", {peak}"));
        }
        let uses: Vec<String> = sys
            .rules
            .iter()
            .filter(|r| {
                if is_input {
                    mentions(&r.antecedent, vi, ti)
                } else {
                    r.consequents.iter().any(|c| c.output == vi && c.term == ti)
                }
            })
            .map(|r| {
                let line = SourceFile::new("", &self.text).line_col(r.span.start).0;
                format!("- line {line}: `{}`", show::rule_text(sys, r))
            })
            .collect();
        s.push_str(&format!("\n\nused by {} rule(s)", uses.len()));
        const SHOWN: usize = 8;
        for u in uses.iter().take(SHOWN) {
            s.push_str(&format!("\n{u}"));
        }
        if uses.len() > SHOWN {
            s.push_str(&format!("\n- … and {} more", uses.len() - SHOWN));
        }
        Some(s)
    }

    /// The rule of the table cell at `span`, in words.
    fn cell_rule(&self, span: Span) -> Option<String> {
        let m = self.model.as_ref()?;
        m.systems.iter().find_map(|sys| {
            sys.rules
                .iter()
                .find(|r| matches!(r.origin, RuleOrigin::Table { .. }) && r.span == span)
                .map(|r| show::rule_text(sys, r))
        })
    }

    fn slice(&self, span: Span) -> &str {
        self.text.get(span.start..span.end).unwrap_or("")
    }

    /// What may be written at `at`: term names in table cells and after `is`, variable
    /// names in rules, shapes after `NAME =` in a term block, operators after a setting key,
    /// otherwise keywords and variables.
    pub fn completions(&self, at: usize) -> Vec<Completion> {
        let at = at.min(self.text.len());
        let line_start = self.text[..at].rfind('\n').map_or(0, |i| i + 1);
        let before = &self.text[line_start..at];
        let words: Vec<&str> = before
            .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '\\' || c == '|'))
            .filter(|w| !w.is_empty())
            .collect();
        let typing = !before.ends_with(|c: char| !(c.is_alphanumeric() || c == '_'));
        let done: &[&str] = if typing {
            &words[..words.len().saturating_sub(1)]
        } else {
            &words
        };
        let system = self.system_at(at);
        let item = |label: &str, detail: &str| Completion {
            label: label.to_string(),
            detail: detail.to_string(),
        };
        let terms = |var: &str| -> Vec<Completion> {
            self.terms_of(system, var)
                .iter()
                .map(|t| item(t, &format!("term of `{var}`")))
                .collect()
        };
        let vars = |kind: &str| -> Vec<Completion> {
            self.variables(system, Some(kind))
                .iter()
                .map(|v| item(v, kind))
                .collect()
        };
        if let Some((key, values)) = OPERATORS
            .iter()
            .find(|(k, _)| done.first() == Some(k) && before.contains('='))
        {
            return values.iter().map(|v| item(v, &format!("`{key}` operator"))).collect();
        }
        if let Some(t) = table_context(&self.text, line_start) {
            return match t {
                TableLine::Header { col_var } => terms(&col_var),
                TableLine::Row { row_var, .. } if done.is_empty() || done == ["|"] => terms(&row_var),
                TableLine::Row { output, .. } => terms(&output),
            };
        }
        let trimmed = before.trim_start();
        if done.len() == 1 && trimmed.contains('=') && !trimmed.starts_with("input") && !trimmed.starts_with("output") {
            return crate::shapes::SHAPES.iter().map(|s| item(s.keyword, "shape")).collect();
        }
        if let Some(k) = done.iter().rposition(|w| *w == "if") {
            let rule = &done[k..];
            let then = rule.contains(&"then");
            match rule.last().copied() {
                Some("is") | Some("not") if rule.len() >= 2 => {
                    let var = rule[..rule.len() - 1]
                        .iter()
                        .rev()
                        .find(|w| !matches!(**w, "is" | "not"))
                        .copied()
                        .unwrap_or("");
                    return terms(var);
                }
                Some("then") => return vars("output"),
                Some("if") | Some("and") | Some("or") if !then => return vars("input"),
                Some("and") if then => return vars("output"),
                Some(_) if then && before.trim_end().ends_with(',') => return vars("output"),
                _ => {}
            }
            if before.trim_end().ends_with('(') {
                return vars("input");
            }
            return ["and", "or", "then", "is", "not", "with"]
                .iter()
                .map(|k| item(k, "keyword"))
                .collect();
        }
        let mut all: Vec<Completion> = KEYWORDS.iter().map(|k| item(k, "keyword")).collect();
        all.extend(OPERATORS.iter().map(|(k, _)| item(k, "operator setting")));
        all.extend(self.variables(system, None).iter().map(|v| item(v, "variable")));
        all
    }

    /// The outline: systems, their variables (with terms) and tables.
    pub fn outline(&self) -> Vec<Outline> {
        let Some(tree) = &self.tree else { return Vec::new() };
        tree.systems
            .iter()
            .map(|s| Outline {
                name: s.name.name.clone(),
                kind: "system",
                span: s.span,
                name_span: s.name.span,
                children: s.items.iter().filter_map(outline_item).collect(),
            })
            .collect()
    }

    /// Quick fixes for what lies in `range`: an unknown term → the nearest declared name;
    /// a table row with cells missing → `-` for each; a row with cells too many → drop them.
    pub fn fixes(&self, range: Span) -> Vec<Fix> {
        let mut fixes = Vec::new();
        let overlaps = |s: Span| s.start <= range.end && range.start <= s.end;
        for o in self.occurrences.iter().filter(|o| overlaps(o.span)) {
            let Symbol::Term { system, var, name } = &o.symbol else {
                continue;
            };
            let known = self.terms_of(*system, var);
            if known.is_empty() || known.contains(name) {
                continue;
            }
            let best = known
                .iter()
                .min_by(|a, b| strsim::damerau_levenshtein(name, a).cmp(&strsim::damerau_levenshtein(name, b)));
            if let Some(best) = best {
                fixes.push(Fix {
                    title: format!("replace `{name}` with `{best}`"),
                    edits: vec![Edit {
                        span: o.span,
                        text: best.clone(),
                    }],
                });
            }
        }
        let tables = self.tree.iter().flat_map(|t| &t.systems).flat_map(|s| &s.items);
        for t in tables.filter_map(|it| match it {
            Item::Table(t) => Some(t),
            _ => None,
        }) {
            let n = t.columns.len();
            for r in t.rows.iter().filter(|r| overlaps(r.span) && r.cells.len() != n) {
                let end = r.cells.last().map_or(r.term.span.end, |c| c.span.end);
                if r.cells.len() < n {
                    let k = n - r.cells.len();
                    fixes.push(Fix {
                        title: format!("fill the row with {k} empty cell(s) `-`"),
                        edits: vec![Edit {
                            span: Span::new(end, end),
                            text: " -".repeat(k),
                        }],
                    });
                } else {
                    let keep = if n == 0 {
                        r.term.span.end
                    } else {
                        r.cells[n - 1].span.end
                    };
                    fixes.push(Fix {
                        title: format!("remove the {} extra cell(s)", r.cells.len() - n),
                        edits: vec![Edit {
                            span: Span::new(keep, end),
                            text: String::new(),
                        }],
                    });
                }
            }
        }
        fixes
    }
}

/// Where a line of a table is, worked out from the text alone (it may not parse as
/// the user types).
enum TableLine {
    /// The header: its cells are terms of the column variable.
    Header { col_var: String },
    /// A row: the row term, then terms of the output.
    Row { output: String, row_var: String },
}

/// Whether the line starting at `line_start` is inside a `table OUTPUT { ... }`, and which line.
fn table_context(text: &str, line_start: usize) -> Option<TableLine> {
    let code = |l: &str| -> String {
        let cut = [l.find('#'), l.find("//")]
            .into_iter()
            .flatten()
            .min()
            .unwrap_or(l.len());
        l[..cut].trim().to_string()
    };
    let above: Vec<String> = text[..line_start].lines().map(code).collect();
    let mut header = None;
    for (i, l) in above.iter().enumerate().rev() {
        let words: Vec<&str> = l.split_whitespace().collect();
        if let ["table", out, "{"] | ["table", out, "{", ..] = words.as_slice() {
            let output = out.trim_end_matches('{').to_string();
            let Some(h) = header.or_else(|| above[i + 1..].iter().find(|l| !l.is_empty())) else {
                // The cursor is on the header.
                let cursor_line = code(text[line_start..].lines().next().unwrap_or(""));
                let col_var = corner(&cursor_line).map(|(_, c)| c).unwrap_or_default();
                return Some(TableLine::Header { col_var });
            };
            let (row_var, _) = corner(h)?;
            return Some(TableLine::Row { output, row_var });
        }
        if words
            .first()
            .is_some_and(|w| matches!(*w, "}" | "if" | "input" | "output" | "system"))
            || l.contains('}')
        {
            return None;
        }
        if !l.is_empty() {
            header = Some(l);
        }
    }
    None
}

/// The variables of a header's corner `ROW \ COL` (or `ROW/COL`).
fn corner(header: &str) -> Option<(String, String)> {
    let head = header.trim_start_matches('|');
    let cut = head.find(['\\', '/'])?;
    let row = head[..cut].split_whitespace().last()?.to_string();
    let col = head[cut + 1..]
        .split(|c: char| c.is_whitespace() || c == '|')
        .find(|w| !w.is_empty())?;
    Some((row, col.to_string()))
}

fn var_decl<'t>(tree: &'t ast::File, system: usize, name: &str) -> Option<(&'static str, &'t ast::VarDecl)> {
    tree.systems.get(system)?.items.iter().find_map(|it| match it {
        Item::Input(v) if v.name.name == name => Some(("input", v)),
        Item::Output(v) if v.name.name == name => Some(("output", v)),
        _ => None,
    })
}

fn outline_item(it: &Item) -> Option<Outline> {
    match it {
        Item::Input(v) | Item::Output(v) => {
            let kind = if matches!(it, Item::Input(_)) {
                "input"
            } else {
                "output"
            };
            let children = match &v.terms {
                TermSet::Triangles { names, .. } => names
                    .iter()
                    .map(|n| Outline {
                        name: n.name.clone(),
                        kind: "term",
                        span: n.span,
                        name_span: n.span,
                        children: Vec::new(),
                    })
                    .collect(),
                TermSet::Explicit(ts) => ts
                    .iter()
                    .map(|t| Outline {
                        name: t.name.name.clone(),
                        kind: "term",
                        span: t.span,
                        name_span: t.name.span,
                        children: Vec::new(),
                    })
                    .collect(),
            };
            Some(Outline {
                name: v.name.name.clone(),
                kind,
                span: v.span,
                name_span: v.name.span,
                children,
            })
        }
        Item::Table(t) => Some(Outline {
            name: format!("table {}", t.output.name),
            kind: "table",
            span: t.span,
            name_span: t.output.span,
            children: Vec::new(),
        }),
        _ => None,
    }
}

/// Where term `ti` of `v` reaches its largest membership, sampled on 1001 points of the
/// universe: "peaks at x = 0" or "at its peak on [a, b]".
fn peak(v: &crate::model::Variable, ti: usize) -> Option<String> {
    let shape = &v.terms[ti].shape;
    if shape.is_sugeno() {
        return None;
    }
    let (lo, hi) = (v.universe.lo, v.universe.hi);
    const N: usize = 1000;
    let xs: Vec<f64> = (0..=N).map(|i| lo + (hi - lo) * i as f64 / N as f64).collect();
    let mu: Vec<f64> = xs.iter().map(|&x| crate::interpret::membership(shape, x)).collect();
    let top = mu.iter().copied().fold(0.0f64, f64::max);
    let first = mu.iter().position(|&m| m >= top - 1e-12)?;
    let last = mu.iter().rposition(|&m| m >= top - 1e-12)?;
    let n = |x: f64| crate::fmt::shortest((x * 1e6).round() / 1e6);
    let height = if (top - 1.0).abs() < 1e-12 {
        String::new()
    } else {
        format!(" (height {})", n(top))
    };
    Some(if first == last {
        format!("peaks at x = {}{height}", n(xs[first]))
    } else {
        format!("at its peak on [{}, {}]{height}", n(xs[first]), n(xs[last]))
    })
}

fn mentions(a: &Antecedent, input: usize, term: usize) -> bool {
    match a {
        Antecedent::Is { input: i, term: t } => *i == input && *t == term,
        Antecedent::Output { .. } | Antecedent::Any { .. } => false,
        Antecedent::Not(x) | Antecedent::Hedge(_, x) | Antecedent::HedgeFunction(_, x) => mentions(x, input, term),
        Antecedent::And(xs) | Antecedent::Or(xs) => xs.iter().any(|x| mentions(x, input, term)),
    }
}

/// Whether `s` can be written as a name.
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !KEYWORDS.contains(&s)
}

/// Every variable and term name written in `tree`.
fn occurrences(tree: &ast::File) -> Vec<Occurrence> {
    let mut out = Vec::new();
    for (system, sys) in tree.systems.iter().enumerate() {
        let var = |id: &ast::Ident, decl: bool| Occurrence {
            span: id.span,
            symbol: Symbol::Var {
                system,
                name: id.name.clone(),
            },
            is_declaration: decl,
        };
        let term = |v: &str, name: &str, span: Span, decl: bool| Occurrence {
            span,
            symbol: Symbol::Term {
                system,
                var: v.to_string(),
                name: name.to_string(),
            },
            is_declaration: decl,
        };
        let items = sys.items.iter().flat_map(|it| match it {
            Item::Block(b) => b.items.iter().collect::<Vec<_>>(),
            other => vec![other],
        });
        for it in items {
            match it {
                Item::Input(v) | Item::Output(v) => {
                    out.push(var(&v.name, true));
                    let names: Vec<&ast::Ident> = match &v.terms {
                        TermSet::Triangles { names, .. } => names.iter().collect(),
                        TermSet::Explicit(ts) => ts.iter().map(|t| &t.name).collect(),
                    };
                    for n in names {
                        out.push(term(&v.name.name, &n.name, n.span, true));
                    }
                }
                Item::Table(t) => {
                    for id in [&t.output, &t.row_var, &t.col_var] {
                        if !id.name.is_empty() {
                            out.push(var(id, false));
                        }
                    }
                    for c in &t.columns {
                        out.push(term(&t.col_var.name, &c.name, c.span, false));
                    }
                    for r in &t.rows {
                        out.push(term(&t.row_var.name, &r.term.name, r.term.span, false));
                        for c in &r.cells {
                            if let Some(name) = &c.term {
                                out.push(term(&t.output.name, name, c.span, false));
                            }
                        }
                    }
                }
                Item::Rule(r) => {
                    condition_occurrences(&r.condition, &mut |v, t| {
                        out.push(var(v, false));
                        out.push(term(&v.name, &t.name, t.span, false));
                    });
                    for ast::Conclusion { output: v, term: t, .. } in &r.consequents {
                        out.push(var(v, false));
                        out.push(term(&v.name, &t.name, t.span, false));
                    }
                }
                Item::Setting(_) | Item::Block(_) | Item::Hedge(_) => {}
                Item::Properties(ps, _) => {
                    for p in ps {
                        out.push(var(&p.output, false));
                        match &p.kind {
                            ast::PropertyKind::Example { at, .. } => {
                                at.iter().for_each(|(id, _)| out.push(var(id, false)));
                            }
                            ast::PropertyKind::Monotone { input, .. } => out.push(var(input, false)),
                            _ => {}
                        }
                        p.region.iter().for_each(|r| out.push(var(&r.var, false)));
                    }
                }
            }
        }
    }
    out.sort_by_key(|o| o.span.start);
    out
}

fn condition_occurrences(c: &Condition, f: &mut impl FnMut(&ast::Ident, &ast::Ident)) {
    match c {
        Condition::Is { var, term, .. } => f(var, term),
        Condition::Not(x) => condition_occurrences(x, f),
        Condition::And(xs) | Condition::Or(xs) => xs.iter().for_each(|x| condition_occurrences(x, f)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = include_str!("../../rules/self_tuning.fz");

    fn at(text: &str, needle: &str, nth: usize) -> usize {
        text.match_indices(needle).nth(nth).map(|(i, _)| i).unwrap()
    }

    #[test]
    fn definition_references_and_rename_of_a_term() {
        let a = Analysis::new("self_tuning.fz", SRC);
        assert!(a.diagnostics.is_empty(), "{:?}", a.diagnostics);
        // `VB` in the alpha table → its declaration in `triangles(...)` of alpha.
        let cell = at(SRC, "VB VB VB\n", 0);
        let def = a.definition(cell).unwrap();
        assert_eq!(&SRC[def.start..def.end], "VB");
        assert!(SRC[..def.start].ends_with("triangles(Z, VS, S, SB, MB, B, "));
        let refs = a.references(cell, true);
        assert_eq!(refs.len(), 1 + SRC.matches("VB").count() - 1, "every VB is alpha's");
        let edits = a.rename(cell, "HUGE").unwrap();
        assert_eq!(edits.len(), refs.len());
        assert!(a.rename(cell, "not a name").is_err());
        assert!(a.rename(cell, "table").is_err());
    }

    #[test]
    fn hover_on_a_cell_says_its_rule_and_the_term() {
        let a = Analysis::new("self_tuning.fz", SRC);
        let cell = at(SRC, "PB     | Z  NB NB", 0) + "PB     | ".len();
        let (text, _) = a.hover(cell).unwrap();
        assert!(text.contains("if de is PB and e is NB then u is Z"), "{text}");
        assert!(text.contains("term `Z`** of output `u`"), "{text}");
        assert!(
            text.contains("`triangle(-0.33333333333333337, 0, 0.33333333333333326)`, peaks at x = 0"),
            "{text}"
        );
        let var = at(SRC, "input de", 0) + "input ".len();
        let (text, _) = a.hover(var).unwrap();
        assert!(text.contains("**input `de`** in [-1, 1]"), "{text}");
        assert!(text.contains("7 terms: NB, NM, NS, Z, PS, PM, PB"), "{text}");
    }

    #[test]
    fn completion_by_context() {
        let src = "system s {\n    input e in [0, 1] = triangles(lo, hi)\n    output u in [0, 1] { a = triangle(0, 0, 1)\n b = \n }\n    and = \n    if e is \n    table u {\n        e \\ e | lo hi\n        lo     | a \n    }\n}\n";
        let parses = src
            .replace(" b = \n", " b = triangle(0, 1, 1)\n")
            .replace("and = \n", "")
            .replace("if e is \n", "");
        let a = Analysis::after("t.fz", src, Some(Analysis::new("t.fz", &parses)));
        assert!(a.tree.is_none(), "{:?}", a.diagnostics);
        let labels = |at: usize| -> Vec<String> { a.completions(at).into_iter().map(|c| c.label).collect() };
        assert!(labels(at(src, " b = ", 0) + 5).contains(&"gaussian".to_string()));
        assert_eq!(labels(at(src, "and = ", 0) + 6), crate::norms::TNORM_NAMES);
        assert_eq!(labels(at(src, "if e is ", 0) + 8), ["lo", "hi"]);
        assert_eq!(labels(at(src, "if e", 0) + 3), ["e"]);
        assert_eq!(labels(at(src, "| a ", 0) + 4), ["a", "b"]);
        assert_eq!(labels(at(src, "lo     |", 0)), ["lo", "hi"]);
    }

    #[test]
    fn quick_fixes_for_unknown_terms_and_ragged_rows() {
        let src = "system s {\n    input e in [0, 1] = triangles(lo, hi)\n    output u in [0, 1] = triangles(small, big)\n    table u {\n        e \\ e | lo hi\n        lo     | smal\n        hi     | big big big\n    }\n}\n";
        let a = Analysis::new("t.fz", src);
        let row1 = at(src, "lo     | smal", 0);
        let fixes = a.fixes(Span::new(row1 + 9, row1 + 13));
        let titles: Vec<&str> = fixes.iter().map(|f| f.title.as_str()).collect();
        assert_eq!(
            titles,
            ["replace `smal` with `small`", "fill the row with 1 empty cell(s) `-`"]
        );
        let row2 = at(src, "hi     | big", 0);
        let fixes = a.fixes(Span::new(row2, row2 + 1));
        assert_eq!(fixes[0].title, "remove the 1 extra cell(s)");
        let e = &fixes[0].edits[0];
        assert_eq!(&src[e.span.start..e.span.end], " big");
    }

    /// The completion vocabulary is what the checker accepts.
    #[test]
    fn shapes_and_operators_are_the_checkers() {
        for shape in crate::shapes::SHAPES.iter().map(|s| s.keyword) {
            let src = format!("system s {{ input e in [0, 1] {{ a = {shape}(0.5) }} output u in [0, 1] = triangles(x, y) if e is a then u is x }}");
            let a = Analysis::new("t.fz", &src);
            assert!(
                !a.diagnostics.iter().any(|d| d.message.contains("unknown shape")),
                "{shape}: {:?}",
                a.diagnostics
            );
        }
        for (key, values) in OPERATORS {
            for v in *values {
                let src = format!("system s {{ input e in [0, 1] = triangles(a, b) output u in [0, 1] = triangles(x, y) {key} = {v} if e is a then u is x }}");
                let a = Analysis::new("t.fz", &src);
                assert!(
                    !a.diagnostics.iter().any(|d| d.message.contains("unknown")),
                    "{key} = {v}: {:?}",
                    a.diagnostics
                );
            }
        }
    }

    #[test]
    fn outline_lists_systems_variables_terms_and_tables() {
        let a = Analysis::new("self_tuning.fz", SRC);
        let o = a.outline();
        assert_eq!(o.len(), 1);
        let names: Vec<&str> = o[0].children.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["e", "de", "u", "alpha", "table u", "table alpha"]);
        assert_eq!(o[0].children[0].children.len(), 7);
    }
}
