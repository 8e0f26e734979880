//! Text → parse tree.
//!
//! The grammar lives in `fz.pest`. This module runs it and converts pest's pairs into the
//! typed [`ast`] (one function per grammar rule), and turns pest's errors into a
//! [`Diagnostic`] that says, in words, what was expected where.

use crate::ast::{self, Cell, Condition, Ident, Item, Number, TermSet};
use crate::diagnostic::{Diagnostic, SourceFile};
use crate::model::Span;
use condition::{condition_grammar, disjunction};
use pest::error::{ErrorVariant, InputLocation};
use pest::iterators::Pair;
use pest::Parser;

pub(crate) mod condition;

#[derive(pest_derive::Parser)]
#[grammar = "fz.pest"]
struct FzParser;

type P<'i> = Pair<'i, Rule>;

/// Parse a whole file into its parse tree, or the first syntax error.
pub fn parse(file: &SourceFile) -> Result<ast::File, Diagnostic> {
    crate::limits::check_nesting(file.text(), crate::limits::Syntax::Fz)?;
    let mut pairs = FzParser::parse(Rule::file, file.text()).map_err(|e| syntax_error(file, e))?;
    if let Some(d) = pairs.clone().next().and_then(|f| unclosed_table(file, f)) {
        return Err(d);
    }
    let mut systems = Vec::new();
    let mut trees = Vec::new();
    if let Some(file_pair) = pairs.next() {
        for p in file_pair.into_inner() {
            match p.as_rule() {
                Rule::system => systems.push(system(p)),
                Rule::tree => trees.push(tree(p)),
                _ => {}
            }
        }
    }
    Ok(ast::File { systems, trees })
}

fn tree(p: P) -> ast::TreeDecl {
    let sp = span(&p);
    let mut name = None;
    let mut connections = Vec::new();
    for c in p.into_inner() {
        match c.as_rule() {
            Rule::ident => name = Some(ident(c)),
            Rule::connection => {
                let csp = span(&c);
                let mut ports = c.into_inner().filter(|q| q.as_rule() == Rule::port).map(|q| {
                    let qs = span(&q);
                    let mut ids = q.into_inner().map(ident);
                    let blank = || Ident {
                        name: String::new(),
                        span: qs,
                    };
                    (ids.next().unwrap_or_else(blank), ids.next().unwrap_or_else(blank))
                });
                let blank = || {
                    let i = Ident {
                        name: String::new(),
                        span: csp,
                    };
                    (i.clone(), i)
                };
                let from = ports.next().unwrap_or_else(blank);
                let to = ports.next().unwrap_or_else(blank);
                connections.push(ast::ConnectionDecl { from, to, span: csp });
            }
            _ => {}
        }
    }
    let name = name.unwrap_or(Ident {
        name: String::new(),
        span: sp,
    });
    ast::TreeDecl {
        name,
        connections,
        span: sp,
    }
}

fn span(p: &P) -> Span {
    Span::new(p.as_span().start(), p.as_span().end())
}

fn ident(p: P) -> Ident {
    Ident {
        name: p.as_str().to_string(),
        span: span(&p),
    }
}

/// Children of `p` that carry meaning (keywords are dropped).
fn children(p: P) -> impl Iterator<Item = P> {
    p.into_inner().filter(|c| !is_keyword(c.as_rule()))
}

fn is_keyword(r: Rule) -> bool {
    matches!(
        r,
        Rule::kw_system
            | Rule::kw_input
            | Rule::kw_output
            | Rule::kw_in
            | Rule::kw_default
            | Rule::kw_triangles
            | Rule::kw_table
            | Rule::kw_hedge
            | Rule::kw_if
            | Rule::kw_then
            | Rule::kw_is
            | Rule::kw_and
            | Rule::kw_or
            | Rule::kw_with
    )
}

fn system(p: P) -> ast::SystemDecl {
    let sp = span(&p);
    let mut it = children(p);
    let name = it.next().map(ident).unwrap_or_else(|| Ident {
        name: String::new(),
        span: sp,
    });
    let items = it.filter_map(item).collect();
    ast::SystemDecl { name, items, span: sp }
}

fn item(p: P) -> Option<Item> {
    Some(match p.as_rule() {
        Rule::input_decl => Item::Input(var_decl(p)),
        Rule::output_decl => Item::Output(var_decl(p)),
        Rule::op_setting => Item::Setting(setting(p)),
        Rule::activation_setting => Item::Setting(activation_setting(p)),
        Rule::table => Item::Table(table(p)),
        Rule::rule => Item::Rule(rule(p)),
        Rule::rule_block => Item::Block(rule_block(p)),
        Rule::hedge_def => {
            let sp = span(&p);
            let mut name = Ident {
                name: String::new(),
                span: sp,
            };
            let mut formula = None;
            for c in children(p) {
                match c.as_rule() {
                    Rule::ident => name = ident(c),
                    Rule::function_term => formula = function_term(name.clone(), c, sp).formula,
                    _ => {}
                }
            }
            Item::Hedge(ast::HedgeDecl {
                name,
                formula,
                span: sp,
            })
        }
        Rule::properties => {
            let sp = span(&p);
            let props = p
                .into_inner()
                .filter(|c| c.as_rule() == Rule::property)
                .map(property)
                .collect();
            Item::Properties(props, sp)
        }
        _ => return None,
    })
}

/// `rules NAME [disabled] [with ...] { ... }`.
fn rule_block(p: P) -> ast::BlockDecl {
    let sp = span(&p);
    let mut name = Ident {
        name: String::new(),
        span: sp,
    };
    let (mut disabled, mut settings, mut items) = (None, Vec::new(), Vec::new());
    for c in p.into_inner() {
        match c.as_rule() {
            Rule::ident => name = ident(c),
            Rule::kw_disabled => disabled = Some(span(&c)),
            Rule::block_ops => {
                for s in children(c) {
                    match s.as_rule() {
                        Rule::op_setting => settings.push(setting(s)),
                        Rule::activation_setting => settings.push(activation_setting(s)),
                        _ => {}
                    }
                }
            }
            _ => items.extend(item(c)),
        }
    }
    ast::BlockDecl {
        name,
        disabled,
        settings,
        items,
        span: sp,
    }
}

fn number(p: P) -> Number {
    let sp = span(&p);
    let mut parts = p.into_inner();
    let num = parts
        .next()
        .map_or(f64::NAN, |n| n.as_str().parse::<f64>().unwrap_or(f64::NAN));
    let value = match parts.next() {
        Some(den) => num / den.as_str().parse::<f64>().unwrap_or(f64::NAN),
        None => num,
    };
    Number { value, span: sp }
}

fn var_decl(p: P) -> ast::VarDecl {
    let sp = span(&p);
    let mut name = None;
    let (mut lo, mut hi) = (
        Number {
            value: f64::NAN,
            span: sp,
        },
        Number {
            value: f64::NAN,
            span: sp,
        },
    );
    let mut universe_span = sp;
    let mut default = None;
    let mut settings = Vec::new();
    let mut terms = TermSet::Explicit(Vec::new());
    for c in children(p) {
        match c.as_rule() {
            Rule::ident => name = Some(ident(c)),
            Rule::universe => {
                universe_span = span(&c);
                let mut nums = children(c).map(number);
                if let (Some(a), Some(b)) = (nums.next(), nums.next()) {
                    (lo, hi) = (a, b);
                }
            }
            Rule::default_clause => {
                default = children(c).next().map(|n| match n.as_rule() {
                    Rule::kw_nan => Number {
                        value: f64::NAN,
                        span: span(&n),
                    },
                    _ => number(n),
                })
            }
            Rule::output_ops => {
                settings = children(c)
                    .map(|s| match s.as_rule() {
                        Rule::output_flag => flag(s),
                        _ => setting(s),
                    })
                    .collect()
            }
            Rule::triangles => {
                let tsp = span(&c);
                terms = TermSet::Triangles {
                    names: children(c).map(ident).collect(),
                    span: tsp,
                };
            }
            Rule::term_block => terms = TermSet::Explicit(children(c).map(term_decl).collect()),
            _ => {}
        }
    }
    let name = name.unwrap_or(Ident {
        name: String::new(),
        span: sp,
    });
    ast::VarDecl {
        name,
        lo,
        hi,
        universe_span,
        default,
        settings,
        terms,
        span: sp,
    }
}

fn term_decl(p: P) -> ast::TermDecl {
    let sp = span(&p);
    let mut it = children(p);
    let empty = || Ident {
        name: String::new(),
        span: sp,
    };
    let name = it.next().map(ident).unwrap_or_else(empty);
    let Some(next) = it.next() else {
        return ast::TermDecl {
            name,
            shape: empty(),
            params: Vec::new(),
            params_span: sp,
            formula: None,
            span: sp,
        };
    };
    if next.as_rule() == Rule::function_term {
        return function_term(name, next, sp);
    }
    let shape = ident(next);
    let (params, params_span) = match it.next() {
        Some(ps) => {
            let psp = span(&ps);
            (children(ps).map(number).collect(), psp)
        }
        None => (Vec::new(), sp),
    };
    ast::TermDecl {
        name,
        shape,
        params,
        params_span,
        formula: None,
        span: sp,
    }
}

/// `NAME = function("formula")`.
fn function_term(name: Ident, p: P, sp: Span) -> ast::TermDecl {
    let mut shape = Ident {
        name: "function".to_string(),
        span: sp,
    };
    let mut text = None;
    for c in p.into_inner() {
        match c.as_rule() {
            Rule::kw_function => shape = ident(c),
            Rule::formula => text = c.into_inner().next(),
            _ => {}
        }
    }
    let formula = text.map(|t| ast::Formula {
        text: t.as_str().to_string(),
        span: span(&t),
    });
    let params_span = formula.as_ref().map_or(sp, |f| f.span);
    ast::TermDecl {
        name,
        shape,
        params: Vec::new(),
        params_span,
        formula,
        span: sp,
    }
}

/// `lock_previous` / `lock_range`: a setting with the flag as key and an empty value.
fn flag(p: P) -> ast::Setting {
    let sp = span(&p);
    ast::Setting {
        formula: None,
        key: Ident {
            name: p.as_str().to_string(),
            span: sp,
        },
        value: Ident {
            name: String::new(),
            span: sp,
        },
        arg: None,
        arg2: None,
        comparator: None,
        grid: None,
        span: sp,
    }
}

fn setting(p: P) -> ast::Setting {
    let sp = span(&p);
    let mut it = children(p);
    let empty = || Ident {
        name: String::new(),
        span: sp,
    };
    let key = it.next().map(ident).unwrap_or_else(empty);
    let mut value = empty();
    let mut formula = None;
    match it.next() {
        // `KEY = function("...")`: the value is `function`, the formula beside it.
        Some(c) if c.as_rule() == Rule::function_term => {
            let t = function_term(empty(), c, sp);
            value = t.shape;
            formula = t.formula;
        }
        Some(c) => value = ident(c),
        None => {}
    }
    let (mut arg, mut grid) = (None, None);
    for c in it {
        match c.as_rule() {
            Rule::number => arg = Some(number(c)),
            _ => grid = Some(ident(c)),
        }
    }
    ast::Setting {
        formula,
        key,
        value,
        arg,
        grid,
        comparator: None,
        arg2: None,
        span: sp,
    }
}

/// `activation = NAME`, `NAME(N)`, `NAME(N, T)`, `NAME(OP T)` as a setting keyed `activation`.
fn activation_setting(p: P) -> ast::Setting {
    let sp = span(&p);
    let mut key = Ident {
        name: "activation".to_string(),
        span: sp,
    };
    let mut value = Ident {
        name: String::new(),
        span: sp,
    };
    let (mut comparator, mut numbers) = (None, Vec::new());
    for c in children(p) {
        match c.as_rule() {
            Rule::kw_activation => key.span = span(&c),
            Rule::ident => value = ident(c),
            Rule::comparator => {
                comparator = Some(Ident {
                    name: c.as_str().to_string(),
                    span: span(&c),
                })
            }
            Rule::number => numbers.push(number(c)),
            _ => {}
        }
    }
    let mut numbers = numbers.into_iter();
    ast::Setting {
        formula: None,
        key,
        value,
        arg: numbers.next(),
        grid: None,
        comparator,
        arg2: numbers.next(),
        span: sp,
    }
}

fn table(p: P) -> ast::TableDecl {
    let sp = span(&p);
    let mut it = children(p);
    let empty = Ident {
        name: String::new(),
        span: sp,
    };
    let output = it.next().map(ident).unwrap_or_else(|| empty.clone());
    let mut decl = ast::TableDecl {
        output,
        row_var: empty.clone(),
        col_var: empty,
        columns: Vec::new(),
        rows: Vec::new(),
        header_span: sp,
        span: sp,
    };
    let lines = it.next().into_iter().flat_map(|body| body.into_inner());
    let mut header_seen = false;
    for line in lines {
        let line_span = span(&line);
        let words: Vec<Ident> = line.into_inner().map(ident).collect();
        if is_separator(&words) {
            continue;
        }
        if !header_seen {
            header_seen = true;
            decl.header_span = line_span;
            header(&mut decl, words, line_span);
            continue;
        }
        let mut words = words.into_iter();
        let Some(term) = words.next() else { continue };
        let cells = words
            .map(|w| {
                let term = (w.name != "-" && w.name != ".").then_some(w.name);
                Cell { term, span: w.span }
            })
            .collect();
        decl.rows.push(ast::TableRow {
            term,
            cells,
            span: line_span,
        });
    }
    decl
}

/// A line such as `-------+------` or `|---|:--:|`.
fn is_separator(words: &[Ident]) -> bool {
    !words.is_empty()
        && words
            .iter()
            .all(|w| w.name.chars().all(|c| matches!(c, '-' | ':' | '+' | '=')))
}

/// Split the header's corner `ROW \ COLUMN` (also `ROW/COLUMN`, with or without spaces)
/// from its column terms. A header without a separator leaves the variables empty, which
/// the checker reports.
fn header(decl: &mut ast::TableDecl, words: Vec<Ident>, line: Span) {
    let Some(k) = words.iter().position(|w| w.name.contains(['\\', '/'])) else {
        decl.row_var = Ident {
            name: String::new(),
            span: line,
        };
        decl.columns = words;
        return;
    };
    let w = &words[k];
    let cut = w.name.find(['\\', '/']).unwrap_or(0);
    let (before, after) = (&w.name[..cut], &w.name[cut + 1..]);
    let part = |text: &str, start: usize| Ident {
        name: text.to_string(),
        span: Span::new(start, start + text.len()),
    };
    let row = if before.is_empty() {
        words[..k].last().cloned()
    } else if k == 0 {
        Some(part(before, w.span.start))
    } else {
        None // words before the corner as well as text before the separator
    };
    let (col, rest) = if after.is_empty() {
        (words.get(k + 1).cloned(), k + 2)
    } else {
        (Some(part(after, w.span.start + cut + 1)), k + 1)
    };
    match (row, col) {
        (Some(r), Some(c)) if k <= 1 && (k == 0 || before.is_empty()) => {
            decl.row_var = r;
            decl.col_var = c;
            decl.columns = words.into_iter().skip(rest).collect();
        }
        _ => {
            decl.row_var = Ident {
                name: String::new(),
                span: line,
            }
        }
    }
}

fn rule(p: P) -> ast::RuleDecl {
    let sp = span(&p);
    let mut condition = Condition::And(Vec::new());
    let mut consequents = Vec::new();
    let mut weight = None;
    for c in children(p) {
        match c.as_rule() {
            Rule::disjunction => condition = disjunction(c),
            Rule::consequent => {
                let (v, negated, mut hedges, t) = crate::parse::condition::test_parts(c);
                if let (Some(output), Some(term)) = (v, t) {
                    if let Some(span) = negated {
                        let not = Ident {
                            name: "not".to_string(),
                            span,
                        };
                        hedges.insert(0, not);
                    }
                    consequents.push(ast::Conclusion { output, hedges, term });
                }
            }
            Rule::weight => weight = children(c).next().map(number),
            _ => {}
        }
    }
    ast::RuleDecl {
        condition,
        consequents,
        weight,
        span: sp,
    }
}

condition_grammar!(Rule, c_hedge);

// ---- properties -----------------------------------------------------------------------

fn property(p: P) -> ast::PropertyDecl {
    let sp = span(&p);
    let mut slow = false;
    let mut body = None;
    for c in p.into_inner() {
        match c.as_rule() {
            Rule::kw_slow => slow = true,
            _ => body = Some(c),
        }
    }
    let body = body.expect("the grammar gives a property body");
    let kind_rule = body.as_rule();
    let mut output = None;
    let mut numbers = Vec::new();
    let mut at = Vec::new();
    let mut region = Vec::new();
    let mut words = Vec::new();
    for c in body.into_inner() {
        match c.as_rule() {
            Rule::ident if output.is_none() => output = Some(ident(c)),
            Rule::ident => words.push(ident(c)),
            Rule::number => numbers.push(number(c)),
            Rule::assignment => {
                let mut it = c.into_inner();
                let (Some(n), Some(v)) = (it.next(), it.next()) else {
                    continue;
                };
                at.push((ident(n), number(v)));
            }
            Rule::parity | Rule::direction => words.push(ident(c)),
            Rule::region => {
                region = c
                    .into_inner()
                    .filter(|r| r.as_rule() == Rule::range)
                    .map(range)
                    .collect()
            }
            _ => {}
        }
    }
    let output = output.expect("the grammar gives the output");
    let kind = match kind_rule {
        Rule::example => ast::PropertyKind::Example {
            at,
            value: numbers[0],
            tolerance: numbers.get(1).copied(),
        },
        Rule::symmetry => ast::PropertyKind::Symmetry {
            odd: words[0].name == "odd",
        },
        Rule::monotone => ast::PropertyKind::Monotone {
            increasing: words[0].name == "increasing",
            input: words[1].clone(),
            tolerance: numbers.first().copied(),
        },
        _ => ast::PropertyKind::Bounds {
            lo: numbers[0],
            hi: numbers[1],
        },
    };
    ast::PropertyDecl {
        output,
        kind,
        slow,
        region,
        span: sp,
    }
}

fn range(p: P) -> ast::RangeDecl {
    let sp = span(&p);
    let mut it = p.into_inner().filter(|c| c.as_rule() != Rule::kw_in);
    let var = it.next().map(ident).expect("the grammar gives the variable");
    let lo = it.next().map(number).expect("the grammar gives lo");
    let hi = it.next().map(number).expect("the grammar gives hi");
    ast::RangeDecl { var, lo, hi, span: sp }
}

/// The comments of `text`, in order, or `None` if it does not parse. Comments are silent in
/// the grammar, so they are found in the gaps between the parse's tokens (where only
/// whitespace, punctuation and comments can be); used by [`crate::fmt`].
pub(crate) fn comment_spans(text: &str) -> Option<Vec<Span>> {
    fn leaves(p: P, out: &mut Vec<(usize, usize)>) {
        // Only real tokens: a childless pair such as an empty `term_block` spans its
        // comments too.
        if matches!(
            p.as_rule(),
            Rule::number
                | Rule::ident
                | Rule::hedge_word
                | Rule::word
                | Rule::op_key
                | Rule::kw_not
                | Rule::kw_activation
                | Rule::comparator
                | Rule::formula
                | Rule::kw_function
        ) || is_keyword(p.as_rule())
        {
            out.push((p.as_span().start(), p.as_span().end()));
            return;
        }
        for c in p.into_inner() {
            leaves(c, out);
        }
    }
    let mut tokens = Vec::new();
    for p in FzParser::parse(Rule::file, text).ok()? {
        leaves(p, &mut tokens);
    }
    let mut comments = Vec::new();
    let mut at = 0;
    for (start, end) in tokens.into_iter().chain([(text.len(), text.len())]) {
        let gap = text.get(at..start).unwrap_or("");
        let mut i = 0;
        while let Some(k) = gap[i..].find(['#', '/']) {
            let c = i + k;
            let line_end = gap[c..].find('\n').map_or(gap.len(), |n| c + n);
            comments.push(Span::new(at + c, at + line_end));
            i = line_end;
        }
        at = at.max(end);
    }
    Some(comments)
}

// ---- syntax errors in words -----------------------------------------------------------

/// A table whose `}` is missing swallows the items after it as rows (up to the next `}`),
/// which would give one "unknown term" per cell. A row cannot start with a keyword, so the
/// first such row is reported as one error at the table's opening brace.
fn unclosed_table(file: &SourceFile, file_pair: P) -> Option<Diagnostic> {
    let starts_item = |words: &[&str]| {
        matches!(
            words,
            ["table" | "input" | "output" | "if" | "system", ..]
                | ["and" | "or" | "implication" | "aggregation" | "defuzzifier", "=", ..]
        )
    };
    let tables = file_pair
        .into_inner()
        .filter(|p| p.as_rule() == Rule::system)
        .flat_map(|s| s.into_inner().filter(|p| p.as_rule() == Rule::table));
    for t in tables {
        let mut parts = children(t);
        let (name, body) = (parts.next()?, parts.next()?);
        let brace = file.text()[name.as_span().end()..body.as_span().start()]
            .find('{')
            .map_or(name.as_span().end(), |k| name.as_span().end() + k);
        let mut last_row = brace;
        for line in body.into_inner() {
            let words: Vec<&str> = line.clone().into_inner().map(|w| w.as_str()).collect();
            if !starts_item(&words) {
                last_row = line.as_span().end();
                continue;
            }
            let (row_line, _) = file.line_col(last_row);
            let (item_line, _) = file.line_col(line.as_span().start());
            return Some(
                Diagnostic::error(
                    format!("table `{}` is not closed", name.as_str()),
                    Span::new(brace, brace + 1),
                )
                .with_label("this `{` has no matching `}`")
                .with_hint(format!(
                    "add `}}` after the table's last row (line {row_line}): `{}` on line {item_line} starts a new item",
                    words[0]
                )),
            );
        }
    }
    None
}

/// What a person would call the thing a grammar rule matches, or `None` for rules that
/// should not be mentioned (their alternatives are listed instead).
fn describe(r: Rule) -> Option<&'static str> {
    Some(match r {
        Rule::EOI => "end of file",
        Rule::system | Rule::kw_system => "`system`",
        Rule::tree | Rule::kw_tree => "`tree`",
        Rule::connection | Rule::kw_connect => "a connection `connect SYSTEM.OUTPUT -> SYSTEM.INPUT`",
        Rule::port => "`SYSTEM.VARIABLE`",
        Rule::arrow => "`->`",
        Rule::input_decl | Rule::kw_input => "`input`",
        Rule::output_decl | Rule::kw_output => "`output`",
        Rule::op_setting | Rule::op_key | Rule::activation_setting | Rule::kw_activation => {
            "an operator setting (`and = min`, `defuzzifier = centroid`, ...)"
        }
        Rule::comparator => "a comparison (`>=`, `>`, `<=`, `<`, `==`, `!=`)",
        Rule::table | Rule::kw_table => "`table`",
        Rule::rule | Rule::kw_if => "a rule (`if ... then ...`)",
        Rule::universe | Rule::kw_in => "a universe `in [lo, hi]`",
        Rule::default_clause | Rule::kw_default => "`default`",
        Rule::output_ops | Rule::output_flag => {
            "an output's operators (`with defuzzifier = centroid, ...`, `lock_previous`, `lock_range`)"
        }
        Rule::kw_nan => "`nan`",
        Rule::triangles => "`= triangles(...)`",
        Rule::kw_triangles => "`triangles`",
        Rule::term_block => "a term block `{ NAME = shape(...) ... }`",
        Rule::term_def => "a term definition `NAME = shape(...)`",
        Rule::params => "parameters",
        Rule::function_term | Rule::kw_function => "`function(\"formula\")`",
        Rule::hedge_def | Rule::kw_hedge => "an expression hedge `hedge NAME = function(\"x ^ 2\")`",
        Rule::formula => "a quoted formula `\"sin(e) / e\"`",
        Rule::table_body | Rule::table_line | Rule::word => "a table line",
        Rule::disjunction | Rule::conjunction | Rule::negation => "a condition (`VAR is TERM`)",
        Rule::is_test => "a test `VAR is TERM`",
        Rule::consequent => "a conclusion `OUTPUT is TERM`",
        Rule::weight | Rule::kw_with => "`with`",
        Rule::ident => "a name",
        Rule::kw_then => "`then`",
        Rule::kw_is => "`is`",
        Rule::kw_not => "`not`",
        Rule::hedge | Rule::c_hedge | Rule::hedge_word => "a hedge (`very`, `somewhat`, `extremely`, `seldom`)",
        Rule::kw_and => "`and`",
        Rule::kw_or => "`or`",
        Rule::number | Rule::signed | Rule::unsigned => "a number",
        Rule::properties | Rule::kw_properties => "`properties`",
        Rule::property | Rule::example | Rule::symmetry | Rule::monotone | Rule::bound => {
            "a property (`u(e = 0) ≈ 0 ± 0.01`, `u is odd`, `u is decreasing in e`, `u in [lo, hi]`)"
        }
        Rule::approx => "`≈` (or `~=`)",
        Rule::plus_minus => "`±` (or `+-`)",
        Rule::parity => "`odd` or `even`",
        Rule::direction => "`increasing` or `decreasing`",
        Rule::region | Rule::kw_where => "`where`",
        Rule::file | Rule::item => return None,
        _ => return None,
    })
}

/// Turn a pest error into a located diagnostic that lists what was expected, in words.
fn syntax_error(file: &SourceFile, e: pest::error::Error<Rule>) -> Diagnostic {
    worded_error(
        file.text(),
        &e,
        describe,
        hint_for,
        "the file ends too early: is a closing `}` missing?",
    )
}

/// A pest syntax error as a located diagnostic in words, shared by every grammar of the
/// crate: `describe` names what each expected rule matches (`None` leaves it out), `hint`
/// picks the one-line hint from those names, `eof_hint` is the hint when the text ends early.
pub(crate) fn worded_error<R: pest::RuleType>(
    text: &str,
    e: &pest::error::Error<R>,
    describe: impl Fn(R) -> Option<&'static str>,
    hint: impl Fn(&[&str]) -> &'static str,
    eof_hint: &'static str,
) -> Diagnostic {
    let at = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let mut expected: Vec<&str> = match &e.variant {
        ErrorVariant::ParsingError { positives, .. } => positives.iter().filter_map(|r| describe(*r)).collect(),
        ErrorVariant::CustomError { .. } => Vec::new(),
    };
    expected.sort_unstable();
    expected.dedup();
    let found = found_text(text, at);
    let message = match expected.as_slice() {
        [] => format!("unexpected {found}"),
        list => format!("expected {}, found {found}", join_or(list)),
    };
    let hint = if at >= text.len() { eof_hint } else { hint(&expected) };
    let label = if expected.is_empty() {
        "not understood here"
    } else {
        "unexpected here"
    };
    Diagnostic::error(message, Span::new(at, at + token_len(text, at)))
        .with_label(label)
        .with_hint(hint)
}

fn join_or(items: &[&str]) -> String {
    match items {
        [one] => one.to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
        [] => String::new(),
    }
}

/// A short description of the text at `at`: `` `word` ``, "end of line" or "end of file".
fn found_text(text: &str, at: usize) -> String {
    let rest = text.get(at..).unwrap_or("");
    match rest.chars().next() {
        None => "end of file".to_string(),
        Some('\n') | Some('\r') => "end of line".to_string(),
        Some(_) => format!("`{}`", &rest[..token_len(text, at)]),
    }
}

/// Length in bytes of the token starting at `at` (a word, or one character).
pub(crate) fn token_len(text: &str, at: usize) -> usize {
    let rest = text.get(at..).unwrap_or("");
    let word: usize = rest
        .char_indices()
        .take_while(|(_, c)| c.is_alphanumeric() || *c == '_')
        .last()
        .map_or(0, |(i, c)| i + c.len_utf8());
    if word > 0 {
        word
    } else {
        rest.chars().next().map_or(0, char::len_utf8)
    }
}

fn hint_for(expected: &[&str]) -> &'static str {
    let has = |s: &str| expected.iter().any(|e| e.contains(s));
    if has("table line") {
        "each table row is the row term followed by one cell per column, on one line"
    } else if has("a universe") {
        "declare variables as `input NAME in [lo, hi] = triangles(A, B, C)` or with a `{ ... }` term block"
    } else if has("a quoted formula") {
        "a function term's formula is written in double quotes, on one line: `f = function(\"sin(e) / e\")`"
    } else if has("a number") {
        "numbers are written like 1, -0.5, 2.5e-3 or 2/3"
    } else if has("`then`") {
        "a rule reads `if VAR is TERM and ... then OUTPUT is TERM`"
    } else if has("`->`") || has("`SYSTEM.VARIABLE`") || has("a connection") {
        "a tree connects systems with lines `connect SYSTEM.OUTPUT -> SYSTEM.INPUT`"
    } else if has("`system`") {
        "a file holds `system NAME { ... }` blocks"
    } else {
        "see fuzzy-dsl/README.md for the syntax"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(src: &str) -> Result<ast::File, Diagnostic> {
        parse(&SourceFile::new("t.fz", src))
    }

    #[test]
    fn parses_table_with_and_without_pipes() {
        let src = "system s {\n table u {\n  de \\ e | NB Z\n  -----+-----\n  NB | Z - # c\n  Z  | Z NB\n }\n table v {\n | de/e | NB | Z |\n |---|---|---|\n | NB | Z | . |\n }\n}\n";
        let f = p(src).unwrap();
        let items = &f.systems[0].items;
        let Item::Table(t) = &items[0] else { panic!() };
        assert_eq!(t.row_var.name, "de");
        assert_eq!(t.columns.len(), 2);
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.rows[0].cells[1].term, None);
        let Item::Table(v) = &items[1] else { panic!() };
        assert_eq!(v.rows[0].cells.len(), 2);
        assert_eq!(v.rows[0].cells[0].term.as_deref(), Some("Z"));
    }

    #[test]
    fn parses_fractions_and_rules() {
        let src = "system s { input e in [-2/3, 1e0] { a = triangle(-2/3, 0, .5) }\n if e is not a and (e is a or not e is a) then u is b, v is c with 0.5 }";
        let f = p(src).unwrap();
        let Item::Input(v) = &f.systems[0].items[0] else {
            panic!()
        };
        assert!((v.lo.value + 2.0 / 3.0).abs() < 1e-15);
        let Item::Rule(r) = &f.systems[0].items[1] else {
            panic!()
        };
        assert_eq!(r.consequents.len(), 2);
        assert_eq!(r.weight.map(|w| w.value), Some(0.5));
        let Condition::And(parts) = &r.condition else {
            panic!("{:?}", r.condition)
        };
        assert!(matches!(parts[0], Condition::Is { negated: true, .. }));
        assert!(matches!(parts[1], Condition::Or(_)));
    }

    #[test]
    fn syntax_error_is_worded() {
        let e = p("system s { input e [0, 1] }").unwrap_err();
        assert!(e.message.contains("a universe `in [lo, hi]`"), "{}", e.message);
        assert_eq!(e.span.start, 19);
    }
}
