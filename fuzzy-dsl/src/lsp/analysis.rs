//! What the language server knows about one document, in byte offsets: diagnostics, the
//! names in it and where each is declared and used, hover text, completions, renames,
//! symbols and quick fixes. No protocol types here except in [`super`]'s conversions.

use crate::ast::{self, Condition, Item, TermSet};
use crate::diagnostic::{Diagnostic, SourceFile};
use crate::interop::{self, Format, ImportOptions};
use crate::model::{Antecedent, Model, RuleOrigin, Span};
use crate::show;

/// A name of the language: a system, or a variable, a term of a variable, an expression
/// hedge or a rule block within one system.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Symbol {
    /// A system (declared by `system NAME`, named in the ports of trees).
    System {
        /// Index of the system in the file.
        system: usize,
    },
    /// An expression hedge (`hedge NAME = function("...")`, used in conditions).
    Hedge {
        /// Index of the system in the file.
        system: usize,
        /// The hedge's name.
        name: String,
    },
    /// A rule block (`rules NAME ... { ... }`; only declared).
    Block {
        /// Index of the system in the file.
        system: usize,
        /// The block's name.
        name: String,
    },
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
    /// `system`, `input`, `output`, `term`, `table`, `rules` (a rule block; `disabled
    /// rules` when disabled), `hedge` (an expression hedge), `tree` or `connect` (one of a
    /// tree's connections).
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

/// The words that open the other constructs (not reserved: a name may be one).
const CONSTRUCTS: &[&str] = &[
    "rules",
    "disabled",
    "hedge",
    "function",
    "properties",
    "tree",
    "connect",
];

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
        let Some(sym) = self.occurrence_at(at).map(|o| o.symbol.clone()) else {
            return Err("no name here (a system, variable, term, hedge or rule block)".to_string());
        };
        if let Some(why) = self.rename_conflict(&sym, new_name) {
            return Err(why);
        }
        let spans = self.references(at, true);
        Ok(spans
            .into_iter()
            .map(|span| Edit {
                span,
                text: new_name.to_string(),
            })
            .collect())
    }

    /// Why `sym` may not be renamed to `new_name`: the name is taken by another name of
    /// its kind, or means something else where the symbol is written.
    fn rename_conflict(&self, sym: &Symbol, new_name: &str) -> Option<String> {
        let tree = self.tree.as_ref()?;
        let taken = |what: &str| Some(format!("`{new_name}` is already {what}"));
        match sym {
            Symbol::System { .. } => {
                if tree.systems.iter().any(|s| s.name.name == new_name) {
                    return taken("a system of this file");
                }
            }
            Symbol::Var { system, name } => {
                let sys = tree.systems.get(*system)?;
                if name != new_name && var_decl(tree, *system, new_name).is_some() {
                    return taken(&format!("a variable of system `{}`", sys.name.name));
                }
                let has_formula = sys.items.iter().any(|it| match it {
                    Item::Input(v) | Item::Output(v) => {
                        matches!(&v.terms, TermSet::Explicit(ts) if ts.iter().any(|t| t.formula.is_some()))
                    }
                    _ => false,
                });
                if new_name == "x" && has_formula {
                    return Some(
                        "in a formula `x` is the term's own variable, not a variable of the system".to_string(),
                    );
                }
            }
            Symbol::Term { system, var, name } => {
                if name != new_name && self.terms_of(*system, var).iter().any(|t| t == new_name) {
                    return taken(&format!("a term of `{var}`"));
                }
            }
            Symbol::Hedge { system, name } => {
                if crate::norms::hedge_named(new_name).is_some() || new_name == "any" {
                    return taken(&format!(
                        "a built-in hedge (they are {}, and `any`)",
                        crate::norms::hedge_list()
                    ));
                }
                if name != new_name && self.expression_hedges(*system).iter().any(|h| h.name.name == new_name) {
                    return taken("a hedge of this system");
                }
            }
            Symbol::Block { system, name } => {
                let blocks = tree.systems.get(*system)?.items.iter().filter_map(|it| match it {
                    Item::Block(b) => Some(&b.name.name),
                    _ => None,
                });
                if name != new_name && blocks.into_iter().any(|b| b == new_name) {
                    return taken("a rule block of this system");
                }
            }
        }
        None
    }

    /// The expression hedges (`hedge NAME = function("...")`) of system `system`, as
    /// declared (in the last parse tree, while the text does not parse).
    fn expression_hedges(&self, system: usize) -> Vec<&ast::HedgeDecl> {
        let Some(sys) = self.names().and_then(|t| t.systems.get(system)) else {
            return Vec::new();
        };
        sys.items
            .iter()
            .filter_map(|it| match it {
                Item::Hedge(h) => Some(h),
                _ => None,
            })
            .collect()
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
            Symbol::Var { system, name } => {
                let mut s = self.hover_var(*system, name)?;
                s.push_str(&self.tree_links(*system, name));
                s
            }
            Symbol::System { system } => self.hover_system(*system)?,
            Symbol::Hedge { system, name } => self.hover_hedge(*system, name)?,
            Symbol::Block { system, name } => self.hover_block(*system, name)?,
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

    /// The trees' connections reading or feeding variable `name` of system `system`, one
    /// line each ("" when none).
    fn tree_links(&self, system: usize, name: &str) -> String {
        let Some(tree) = self.tree.as_ref() else {
            return String::new();
        };
        let Some(sys) = tree.systems.get(system).map(|s| &s.name.name) else {
            return String::new();
        };
        let port = |(s, v): &(ast::Ident, ast::Ident)| format!("{}.{}", s.name, v.name);
        let mut lines = String::new();
        for t in &tree.trees {
            for c in &t.connections {
                let tree_name = &t.name.name;
                if &c.from.0.name == sys && c.from.1.name == name {
                    lines.push_str(&format!("\n\nfeeds `{}` (tree `{tree_name}`)", port(&c.to)));
                }
                if &c.to.0.name == sys && c.to.1.name == name {
                    lines.push_str(&format!("\n\nfed by `{}` (tree `{tree_name}`)", port(&c.from)));
                }
            }
        }
        lines
    }

    /// A system: its variables, its rules and the trees it is a member of.
    fn hover_system(&self, system: usize) -> Option<String> {
        let tree = self.tree.as_ref()?;
        let sys = tree.systems.get(system)?;
        let list = |kind: &str| {
            let names = self.variables(system, Some(kind));
            format!("{} {kind}(s) ({})", names.len(), names.join(", "))
        };
        let mut s = format!("**system `{}`**: {}, {}", sys.name.name, list("input"), list("output"));
        if let Some(m) = self.model.as_ref().and_then(|m| m.systems.get(system)) {
            s.push_str(&format!(", {} rule(s)", m.rules.len()));
            let disabled: usize = m.blocks.iter().map(|b| b.disabled_rules.len()).sum();
            if disabled > 0 {
                s.push_str(&format!(" (and {disabled} in disabled blocks)"));
            }
        }
        let trees: Vec<String> = tree
            .trees
            .iter()
            .filter(|t| {
                t.connections
                    .iter()
                    .any(|c| c.from.0.name == sys.name.name || c.to.0.name == sys.name.name)
            })
            .map(|t| format!("`{}`", t.name.name))
            .collect();
        if !trees.is_empty() {
            s.push_str(&format!("\n\nmember of tree {}", trees.join(", ")));
        }
        Some(s)
    }

    /// An expression hedge: its formula, a few of its values and how often conditions use it.
    fn hover_hedge(&self, system: usize, name: &str) -> Option<String> {
        let decl = self
            .expression_hedges(system)
            .into_iter()
            .find(|h| h.name.name == name)?;
        let mut s = format!("**hedge `{name}`** (an expression hedge)");
        if let Some(f) = &decl.formula {
            s.push_str(&format!("\n\n`{name}(x) = {}`", f.text));
        }
        let formula = self
            .model
            .as_ref()
            .and_then(|m| m.systems.get(system))
            .and_then(|sys| sys.hedges.iter().find(|h| h.name == name));
        if let Some(f) = formula {
            let values: Vec<String> = [0.25, 0.5, 0.75]
                .iter()
                .map(|&x| format!("{x} → {}", crate::fmt::shortest((f.hedge(x) * 1e4).round() / 1e4)))
                .collect();
            s.push_str(&format!(", x = {}", values.join(", ")));
        }
        let uses = self
            .occurrences
            .iter()
            .filter(|o| {
                !o.is_declaration
                    && matches!(&o.symbol, Symbol::Hedge { system: s, name: n } if *s == system && n == name)
            })
            .count();
        s.push_str(&format!("\n\nused in {uses} condition(s)"));
        Some(s)
    }

    /// A rule block: enabled or not, its own operators and its rules.
    fn hover_block(&self, system: usize, name: &str) -> Option<String> {
        let sys = self.tree.as_ref()?.systems.get(system)?;
        let b = sys.items.iter().find_map(|it| match it {
            Item::Block(b) if b.name.name == name => Some(b),
            _ => None,
        })?;
        let state = if b.disabled.is_some() {
            "disabled: checked, never evaluated"
        } else {
            "enabled"
        };
        let mut s = format!("**rules `{name}`** ({state})");
        if b.settings.is_empty() {
            s.push_str("\n\nthe system's operators");
        } else {
            let own: Vec<String> = b
                .settings
                .iter()
                .map(|st| {
                    format!(
                        "`{}`",
                        self.slice(st.span).split_whitespace().collect::<Vec<_>>().join(" ")
                    )
                })
                .collect();
            s.push_str(&format!(
                "\n\nwith {}; the system's operators otherwise",
                own.join(", ")
            ));
        }
        let model_block = self
            .model
            .as_ref()
            .and_then(|m| m.systems.get(system))
            .and_then(|m| m.blocks.iter().find(|mb| mb.name == name));
        let tables = b.items.iter().filter(|it| matches!(it, Item::Table(_))).count();
        s.push_str(&match model_block {
            Some(mb) if tables > 0 => format!(
                "\n\n{} rule(s), its {tables} table(s) expanded",
                mb.rules.len() + mb.disabled_rules.len()
            ),
            Some(mb) => format!("\n\n{} rule(s)", mb.rules.len() + mb.disabled_rules.len()),
            None => format!("\n\n{} rule(s), {tables} table(s)", b.items.len() - tables),
        });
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

    /// What may be written at `at`: term names in table cells; after `is` (and its hedges)
    /// the variable's terms and the hedges (in a condition the system's expression hedges
    /// too); variable names in rules, shapes after `NAME =` in a term block, operators after
    /// a setting key, otherwise keywords and variables.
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
            let expression_hedges = self.expression_hedges(system);
            let is_hedge = |w: &str, in_condition: bool| {
                crate::norms::hedge_named(w).is_some()
                    || in_condition && expression_hedges.iter().any(|h| h.name.name == w)
            };
            // `VAR is [HEDGES]`: the words after the last `is` are all hedges (a conclusion
            // takes the built-in ones only).
            if let Some(i) = rule.iter().rposition(|w| *w == "is").filter(|&i| i >= 1) {
                let in_condition = !rule[..i].contains(&"then");
                if rule[i + 1..].iter().all(|w| is_hedge(w, in_condition)) {
                    let mut all = terms(rule[i - 1]);
                    all.extend(crate::norms::HEDGES.iter().map(|(_, h)| item(h, "hedge")));
                    if in_condition {
                        all.extend(expression_hedges.iter().map(|h| {
                            let formula = h.formula.as_ref().map_or("", |f| f.text.as_str());
                            item(&h.name.name, &format!("expression hedge `{formula}`"))
                        }));
                    }
                    return all;
                }
            }
            match rule.last().copied() {
                Some("then") => return vars("output"),
                Some("if") | Some("and") | Some("or") | Some("not") if !then => return vars("input"),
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
        all.extend(CONSTRUCTS.iter().map(|k| item(k, "keyword")));
        all.extend(OPERATORS.iter().map(|(k, _)| item(k, "operator setting")));
        all.extend(self.variables(system, None).iter().map(|v| item(v, "variable")));
        all
    }

    /// The outline, in source order: systems, with their variables (with terms), tables,
    /// expression hedges and rule blocks (with their tables); trees, with their connections.
    pub fn outline(&self) -> Vec<Outline> {
        let Some(tree) = &self.tree else { return Vec::new() };
        let systems = tree.systems.iter().map(|s| Outline {
            name: s.name.name.clone(),
            kind: "system",
            span: s.span,
            name_span: s.name.span,
            children: s.items.iter().filter_map(outline_item).collect(),
        });
        let trees = tree.trees.iter().map(|t| Outline {
            name: t.name.name.clone(),
            kind: "tree",
            span: t.span,
            name_span: t.name.span,
            children: t
                .connections
                .iter()
                .map(|c| Outline {
                    name: format!("{}.{} -> {}.{}", c.from.0.name, c.from.1.name, c.to.0.name, c.to.1.name),
                    kind: "connect",
                    span: c.span,
                    name_span: c.span,
                    children: Vec::new(),
                })
                .collect(),
        });
        let mut all: Vec<Outline> = systems.chain(trees).collect();
        all.sort_by_key(|o| o.span.start);
        all
    }

    /// Quick fixes for what lies in `range`: an unknown term or hedge → the nearest declared
    /// name (a hedge: built-in or the system's);
    /// a table row with cells missing → `-` for each; a row with cells too many → drop them.
    pub fn fixes(&self, range: Span) -> Vec<Fix> {
        let mut fixes = Vec::new();
        let overlaps = |s: Span| s.start <= range.end && range.start <= s.end;
        for o in self.occurrences.iter().filter(|o| overlaps(o.span)) {
            let (known, name) = match &o.symbol {
                Symbol::Term { system, var, name } => (self.terms_of(*system, var), name),
                Symbol::Hedge { system, name } => {
                    let mut known: Vec<String> = crate::norms::HEDGES.iter().map(|(_, h)| h.to_string()).collect();
                    known.extend(self.expression_hedges(*system).iter().map(|h| h.name.name.clone()));
                    (known, name)
                }
                _ => continue,
            };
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
        let items = self.tree.iter().flat_map(|t| &t.systems).flat_map(|s| &s.items);
        let tables = items.flat_map(|it| match it {
            Item::Table(t) => vec![t],
            Item::Block(b) => b
                .items
                .iter()
                .filter_map(|it| match it {
                    Item::Table(t) => Some(t),
                    _ => None,
                })
                .collect(),
            _ => Vec::new(),
        });
        for t in tables {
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
        Item::Block(b) => Some(Outline {
            name: b.name.name.clone(),
            kind: if b.disabled.is_some() {
                "disabled rules"
            } else {
                "rules"
            },
            span: b.span,
            name_span: b.name.span,
            children: b.items.iter().filter_map(outline_item).collect(),
        }),
        Item::Hedge(h) => Some(Outline {
            name: h.name.name.clone(),
            kind: "hedge",
            span: h.span,
            name_span: h.name.span,
            children: Vec::new(),
        }),
        Item::Setting(_) | Item::Rule(_) | Item::Properties(..) => None,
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

/// Every name written in `tree`: systems, variables (in rules, tables, properties, the
/// formulas of function terms and the ports of trees), terms, expression hedges and rule
/// blocks, in source order.
fn occurrences(tree: &ast::File) -> Vec<Occurrence> {
    let mut out = Vec::new();
    for (system, sys) in tree.systems.iter().enumerate() {
        out.push(Occurrence {
            span: sys.name.span,
            symbol: Symbol::System { system },
            is_declaration: true,
        });
        system_occurrences(system, sys, &mut out);
    }
    for t in &tree.trees {
        tree_occurrences(tree, t, &mut out);
    }
    out.retain(|o| o.span.start < o.span.end);
    out.sort_by_key(|o| o.span.start);
    out
}

/// The names written in system `system` (`sys`), its rule blocks' rules and tables included.
fn system_occurrences(system: usize, sys: &ast::SystemDecl, out: &mut Vec<Occurrence>) {
    let scope = formula_scope(sys);
    for it in &sys.items {
        item_occurrences(system, it, &scope, out);
    }
}

/// The names written in item `it` of system `system`, whose function terms' formulas read
/// the names of `scope`.
fn item_occurrences(system: usize, it: &Item, scope: &[String], out: &mut Vec<Occurrence>) {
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
    let hedge = |id: &ast::Ident, decl: bool| Occurrence {
        span: id.span,
        symbol: Symbol::Hedge {
            system,
            name: id.name.clone(),
        },
        is_declaration: decl,
    };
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
            if let TermSet::Explicit(ts) = &v.terms {
                for f in ts.iter().filter_map(|t| t.formula.as_ref()) {
                    out.extend(formula_names(f, scope).iter().map(|id| var(id, false)));
                }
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
            condition_occurrences(&r.condition, &mut |v, hedges, t| {
                out.push(var(v, false));
                for h in hedges.iter().filter(|h| is_expression_hedge_word(&h.name)) {
                    out.push(hedge(h, false));
                }
                out.push(term(&v.name, &t.name, t.span, false));
            });
            for ast::Conclusion { output: v, term: t, .. } in &r.consequents {
                out.push(var(v, false));
                out.push(term(&v.name, &t.name, t.span, false));
            }
        }
        Item::Hedge(h) => out.push(hedge(&h.name, true)),
        Item::Block(b) => {
            out.push(Occurrence {
                span: b.name.span,
                symbol: Symbol::Block {
                    system,
                    name: b.name.name.clone(),
                },
                is_declaration: true,
            });
            for it in &b.items {
                item_occurrences(system, it, scope, out);
            }
        }
        Item::Setting(_) => {}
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

/// The ports of tree `t`: `SYSTEM.VARIABLE` names system `SYSTEM` and its variable (a port
/// naming no system of the file names nothing).
fn tree_occurrences(file: &ast::File, t: &ast::TreeDecl, out: &mut Vec<Occurrence>) {
    for c in &t.connections {
        for (sys, var) in [&c.from, &c.to] {
            let Some(system) = file.systems.iter().position(|s| s.name.name == sys.name) else {
                continue;
            };
            out.push(Occurrence {
                span: sys.span,
                symbol: Symbol::System { system },
                is_declaration: false,
            });
            out.push(Occurrence {
                span: var.span,
                symbol: Symbol::Var {
                    system,
                    name: var.name.clone(),
                },
                is_declaration: false,
            });
        }
    }
}

/// Whether a hedge word of a condition names an expression hedge (not `not`, nor a
/// built-in hedge).
fn is_expression_hedge_word(word: &str) -> bool {
    word != "not" && crate::norms::hedge_named(word).is_none()
}

/// The names a function term's formula may read in `sys`: its inputs, `x`, its outputs (the
/// checker says which of them a given formula may read; here every variable is a name).
fn formula_scope(sys: &ast::SystemDecl) -> Vec<String> {
    let vars = |input: bool| {
        sys.items.iter().filter_map(move |it| match it {
            Item::Input(v) if input => Some(v.name.name.clone()),
            Item::Output(v) if !input => Some(v.name.name.clone()),
            _ => None,
        })
    };
    let mut scope: Vec<String> = vars(true).collect();
    scope.push("x".to_string());
    scope.extend(vars(false));
    scope
}

/// The variables formula `f` reads (not `x`), located in the host file; none when the
/// formula does not parse (the checker reports why).
fn formula_names(f: &ast::Formula, scope: &[String]) -> Vec<ast::Ident> {
    let scope: Vec<&str> = scope.iter().map(String::as_str).collect();
    let Ok(expr) = crate::expr::parse(&f.text, f.span.start, &scope) else {
        return Vec::new();
    };
    expr.names()
        .into_iter()
        .filter(|(_, name, _)| name != "x")
        .map(|(_, name, span)| ast::Ident { name, span })
        .collect()
}

/// Calls `f` with the variable, hedges and term of every `VAR is [HEDGES] TERM` of `c`.
fn condition_occurrences(c: &Condition, f: &mut impl FnMut(&ast::Ident, &[ast::Ident], &ast::Ident)) {
    match c {
        Condition::Is { var, hedges, term, .. } => f(var, hedges, term),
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
        assert_eq!(
            labels(at(src, "if e is ", 0) + 8),
            ["lo", "hi", "not", "very", "somewhat", "extremely", "seldom"]
        );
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

    const BLOCKS: &str = include_str!("../../tests/data/blocks/rule_blocks.fz");

    /// The names in rule blocks' rules are occurrences like any rule's, a block's name is
    /// declared, and the outline lists the blocks.
    #[test]
    fn rule_blocks_names_and_outline() {
        let a = Analysis::new("rule_blocks.fz", BLOCKS);
        assert!(a.model.is_some(), "{:?}", a.diagnostics);
        let refs = a.references(at(BLOCKS, "gap is close   then force", 0), true);
        let n = BLOCKS.matches("gap is").count();
        assert_eq!(refs.len(), 1 + n, "the declaration and every rule's `gap`");
        let block = a.occurrence_at(at(BLOCKS, "braking", 0)).map(|o| o.symbol.clone());
        assert_eq!(
            block,
            Some(Symbol::Block {
                system: 0,
                name: "braking".into()
            })
        );
        assert!(a
            .rename(at(BLOCKS, "braking", 0), "cruise")
            .unwrap_err()
            .contains("already a rule block"));
        let o = a.outline();
        let kinds: Vec<(&str, &str)> = o[0].children.iter().map(|c| (c.name.as_str(), c.kind)).collect();
        assert_eq!(
            kinds[4..],
            [
                ("cruise", "rules"),
                ("braking", "rules"),
                ("warning", "rules"),
                ("spare", "disabled rules")
            ]
        );
    }

    /// A formula's variables are located inside the string; `x` and unknown names are not
    /// occurrences, and a formula that does not parse gives none (the checker says why).
    #[test]
    fn formula_names_are_located_in_the_string() {
        let src = "system s {\n    input a in [0, 1] = triangles(lo, hi)\n    output u in [0, 1] {\n        f = function(\"a * x + sin(a)\")\n    }\n    if a is lo then u is f\n}\n";
        let a = Analysis::new("t.fz", src);
        assert!(a.model.is_some(), "{:?}", a.diagnostics);
        let refs = a.references(at(src, "input a", 0) + 6, true);
        let texts: Vec<(usize, &str)> = refs.iter().map(|s| (s.start, &src[s.start..s.end])).collect();
        assert_eq!(
            texts,
            [
                (at(src, "a in", 0), "a"),
                (at(src, "a * x", 0), "a"),
                (at(src, "a)", 0), "a"),
                (at(src, "a is", 0), "a")
            ]
        );
        assert!(a.occurrence_at(at(src, "x +", 0)).is_none());
        let broken = src.replace("sin(a)", "sin(a");
        let b = Analysis::new("t.fz", &broken);
        assert_eq!(b.references(at(&broken, "input a", 0) + 6, true).len(), 2);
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
