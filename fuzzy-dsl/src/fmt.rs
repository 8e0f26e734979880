//! Parse tree → the canonical layout of a `.fz` file (`fz fmt`, the language server's
//! formatting, and what `fz convert` writes).
//!
//! The layout: four spaces per level; one item per line; consecutive declarations, settings
//! and rules aligned in columns; rule tables as aligned grids with a separator line under the
//! header; numbers in the shortest spelling that reads back to the same `f64`; at most one
//! blank line where the writer left one. Comments are silent in the grammar, so they are
//! recovered from the gaps between the parse's tokens and put back where the writer put them:
//! an own-line comment stays before what follows it (at that item's indentation), a trailing
//! comment stays at the end of its line. The result parses and checks to the same model and
//! formatting it again changes nothing (both are tested on every file of the repository and
//! on generated files).

use crate::ast::{self, Condition, Item, Number, TermSet};
use crate::diagnostic::{Diagnostic, SourceFile};
use crate::model::Span;

const INDENT: &str = "    ";

/// Format `text` (named `path` in the error), or the syntax error that stops it.
pub fn format_source(path: &str, text: &str) -> Result<String, Diagnostic> {
    let file = SourceFile::new(path, text);
    let tree = crate::parse::parse(&file)?;
    let comments = crate::parse::comment_spans(text).unwrap_or_default();
    let mut p = Printer::new(text, comments);
    // Systems and trees in source order.
    let mut at: Vec<(usize, Option<&ast::SystemDecl>, Option<&ast::TreeDecl>)> = tree
        .systems
        .iter()
        .map(|s| (s.span.start, Some(s), None))
        .chain(tree.trees.iter().map(|t| (t.span.start, None, Some(t))))
        .collect();
    at.sort_by_key(|(start, ..)| *start);
    for (_, s, t) in at {
        if let Some(s) = s {
            p.system(s);
        }
        if let Some(t) = t {
            p.tree(t);
        }
    }
    p.finish();
    Ok(p.into_text())
}

/// The comments of `text` (a file that parses), trimmed, in order; empty if it does not parse.
pub fn comments(text: &str) -> Vec<String> {
    crate::parse::comment_spans(text)
        .unwrap_or_default()
        .into_iter()
        .map(|c| text[c.start..c.end].trim_end().to_string())
        .collect()
}

/// A number as written, respelled without changing its value: the shortest decimal that reads
/// back to the same `f64` (an exponent only where that is much shorter), a fraction `a/b`
/// kept as a fraction. Text that does not read as a finite number is kept as written.
pub fn number_text(written: &str) -> String {
    match written.split_once('/') {
        Some((num, den)) => format!("{}/{}", literal(num.trim()), literal(den.trim())),
        None => literal(written.trim()),
    }
}

fn literal(s: &str) -> String {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => shortest(v),
        _ => s.to_string(),
    }
}

/// The shortest spelling of `v` that reads back to it: Rust's `{}` (shortest round trip, no
/// exponent), or `{:e}` when the plain form is long and the exponent form shorter.
pub fn shortest(v: f64) -> String {
    let plain = format!("{v}");
    let exp = format!("{v:e}");
    if plain.len() > 8 && exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

/// A unified diff from `old` to `new`, headed with `path` (what `fz fmt --check` prints).
#[cfg(feature = "cli")]
pub fn diff(path: &str, old: &str, new: &str) -> String {
    similar::TextDiff::from_lines(old, new)
        .unified_diff()
        .context_radius(2)
        .header(path, &format!("{path} (formatted)"))
        .to_string()
}

/// Lines being written, with the comments of the source still to place.
struct Printer<'s> {
    src: &'s str,
    comments: Vec<Span>,
    /// The next comment not yet written.
    next: usize,
    lines: Vec<String>,
    /// Source offset up to which everything has been written (for blank lines).
    done: usize,
    /// Whether the last line opened a block (no blank line may follow it).
    opened: bool,
    /// Levels added to every item's depth (1 inside a rule block).
    nest: usize,
}

impl<'s> Printer<'s> {
    fn new(src: &'s str, comments: Vec<Span>) -> Self {
        Printer {
            src,
            comments,
            next: 0,
            lines: Vec::new(),
            done: 0,
            opened: true,
            nest: 0,
        }
    }

    fn into_text(self) -> String {
        let mut out = self.lines.join("\n");
        out.push('\n');
        out
    }

    /// A blank line if the writer left one between what was written last and `at`.
    fn blank_before(&mut self, at: usize) {
        if !self.opened && at > self.done && has_blank_line(&self.src[self.done..at]) {
            self.lines.push(String::new());
        }
    }

    /// Write the own-line comments that start before `before`, at `depth`.
    fn comments_before(&mut self, before: usize, depth: usize) {
        while let Some(&c) = self.comments.get(self.next) {
            if c.start >= before {
                break;
            }
            self.blank_before(c.start);
            let text = self.src[c.start..c.end].trim_end();
            self.lines.push(format!("{}{text}", INDENT.repeat(depth)));
            self.next += 1;
            self.done = self.done.max(c.end);
            self.opened = false;
        }
    }

    /// Write `text` as a line at `depth` standing for the source `span`: the comments before
    /// and inside it first, then the line, then the comment that trails it on its source line.
    fn line(&mut self, depth: usize, text: &str, span: Span) {
        let depth = depth + self.nest;
        let span = Span::new(span.start, self.tight_end(span));
        self.comments_before(span.end, depth);
        self.blank_before(span.start);
        let mut line = format!("{}{}", INDENT.repeat(depth), text.trim_end());
        self.done = self.done.max(span.end);
        self.trailing(&mut line);
        self.lines.push(line);
        self.opened = text.ends_with('{');
    }

    /// The end of `span` without the white space and comments that a pest span takes in
    /// after its last token (when an optional part at its end is absent).
    fn tight_end(&self, span: Span) -> usize {
        let mut end = span.end;
        loop {
            let text = &self.src[span.start..end];
            end = span.start + text.trim_end().len();
            match self
                .comments
                .iter()
                .find(|c| c.start >= span.start && c.start < end && c.end >= end)
            {
                Some(c) => end = c.start,
                None => return end,
            }
        }
    }

    /// A line with no source of its own (a table's separator).
    fn plain_line(&mut self, depth: usize, text: &str) {
        let depth = depth + self.nest;
        self.lines.push(format!("{}{}", INDENT.repeat(depth), text.trim_end()));
    }

    /// Append the comment that follows on the same source line, after as many spaces as the
    /// writer put before it.
    fn trailing(&mut self, line: &mut String) {
        let Some(&c) = self.comments.get(self.next) else {
            return;
        };
        let between = &self.src[self.done.min(c.start)..c.start];
        if c.start < self.done
            || !between
                .chars()
                .all(|ch| ch == '|' || (ch.is_whitespace() && ch != '\n'))
        {
            return;
        }
        let before = &self.src[..c.start];
        let gap = before.len() - before.trim_end_matches([' ', '\t']).len();
        line.push_str(&" ".repeat(gap.max(1)));
        line.push_str(self.src[c.start..c.end].trim_end());
        self.next += 1;
        self.done = c.end;
    }

    /// The `}` at byte `at`, closing a block whose items are at `depth + 1`.
    fn close(&mut self, depth: usize, at: usize) {
        let depth = depth + self.nest;
        self.comments_before(at, depth + 1);
        let mut line = format!("{}}}", INDENT.repeat(depth));
        self.done = self.done.max(at + 1);
        self.trailing(&mut line);
        self.lines.push(line);
        self.opened = false;
    }

    /// The source text of `span` as it is (for what the formatter does not lay out itself).
    fn verbatim(&mut self, depth: usize, span: Span) {
        let depth = depth + self.nest;
        self.comments_before(span.start, depth);
        self.blank_before(span.start);
        let text = &self.src[span.start..span.end];
        while self.comments.get(self.next).is_some_and(|c| c.start < span.end) {
            self.next += 1;
        }
        for (i, l) in text.lines().enumerate() {
            let indent = if i == 0 { INDENT.repeat(depth) } else { String::new() };
            self.lines.push(format!("{indent}{}", l.trim_end()));
        }
        self.done = span.end;
        let mut last = self.lines.pop().unwrap_or_default();
        self.trailing(&mut last);
        self.lines.push(last);
        self.opened = false;
    }

    /// The rest of the comments, at the top level.
    fn finish(&mut self) {
        self.comments_before(usize::MAX, 0);
    }

    /// Where the first `ch` at or after `from` is, outside comments (the end if none).
    fn find(&self, from: usize, ch: char) -> usize {
        let mut at = from;
        while at < self.src.len() {
            if let Some(c) = self.comments.iter().find(|c| c.start <= at && at < c.end) {
                at = c.end;
                continue;
            }
            let Some(c) = self.src[at..].chars().next() else { break };
            if c == ch {
                return at;
            }
            at += c.len_utf8();
        }
        self.src.len()
    }

    fn num(&self, n: &Number) -> String {
        number_text(&self.src[n.span.start..n.span.end])
    }

    fn system(&mut self, sys: &ast::SystemDecl) {
        let open = self.find(sys.name.span.end, '{');
        self.line(
            0,
            &format!("system {} {{", sys.name.name),
            Span::new(sys.span.start, open + 1),
        );
        self.body(&sys.items);
        self.close(0, sys.span.end.saturating_sub(1));
    }

    /// Items laid out in runs.
    fn body(&mut self, items: &[Item]) {
        let mut i = 0;
        while i < items.len() {
            let run = self.run(&items[i..]);
            self.items(&items[i..i + run]);
            i += run;
        }
    }

    /// `rules NAME [disabled] [with KEY = VALUE, ...] { ... }`, its items one level deeper.
    fn block(&mut self, b: &ast::BlockDecl) {
        let open = self.find(b.settings.last().map_or(b.name.span.end, |s| s.span.end), '{');
        let mut head = format!("rules {}", b.name.name);
        if b.disabled.is_some() {
            head.push_str(" disabled");
        }
        if !b.settings.is_empty() {
            let settings: Vec<String> = b.settings.iter().map(|s| self.setting_text(s, 0)).collect();
            head.push_str(&format!(" with {}", settings.join(", ")));
        }
        head.push_str(" {");
        self.line(1, &head, Span::new(b.span.start, open + 1));
        self.nest += 1;
        self.body(&b.items);
        self.nest -= 1;
        self.close(1, b.span.end.saturating_sub(1));
    }

    /// `tree NAME { connect a.x -> b.y ... }`, the arrows aligned.
    fn tree(&mut self, t: &ast::TreeDecl) {
        let open = self.find(t.name.span.end, '{');
        self.line(
            0,
            &format!("tree {} {{", t.name.name),
            Span::new(t.span.start, open + 1),
        );
        let from = |c: &ast::ConnectionDecl| format!("{}.{}", c.from.0.name, c.from.1.name);
        let width = t.connections.iter().map(|c| from(c).len()).max().unwrap_or(0);
        for c in &t.connections {
            let text = format!("connect {:<width$} -> {}.{}", from(c), c.to.0.name, c.to.1.name);
            self.line(1, &text, c.span);
        }
        self.close(0, t.span.end.saturating_sub(1));
    }

    /// How many items from the start of `items` are laid out together (aligned): the same
    /// kind of item, one after another without a blank line between them.
    fn run(&self, items: &[Item]) -> usize {
        let kind = |it: &Item| match it {
            Item::Input(_) => 0,
            Item::Output(_) => 1,
            Item::Setting(_) => 2,
            Item::Table(_) => 3,
            Item::Rule(_) => 4,
            Item::Properties(..) => 5,
            Item::Block(_) => 6,
            Item::Hedge(_) => 7,
        };
        let first = kind(&items[0]);
        if first == 3 || first >= 5 {
            return 1;
        }
        let mut n = 1;
        while let Some(next) = items.get(n) {
            let gap = &self.src[item_span(&items[n - 1]).end..item_span(next).start];
            if kind(next) != first || has_blank_line(gap) {
                break;
            }
            n += 1;
        }
        n
    }

    fn items(&mut self, run: &[Item]) {
        match &run[0] {
            Item::Input(_) | Item::Output(_) => self.variables(run),
            Item::Setting(_) => {
                let settings: Vec<&ast::Setting> = run
                    .iter()
                    .filter_map(|it| match it {
                        Item::Setting(s) => Some(s),
                        _ => None,
                    })
                    .collect();
                let width = settings.iter().map(|s| s.key.name.len()).max().unwrap_or(0);
                for s in settings {
                    self.setting(s, width);
                }
            }
            Item::Table(t) => self.table(t),
            Item::Properties(ps, span) => self.properties(ps, *span),
            Item::Block(b) => self.block(b),
            Item::Hedge(h) => {
                let text = match &h.formula {
                    Some(f) => format!("hedge {} = function(\"{}\")", h.name.name, f.text.trim()),
                    None => format!("hedge {} = function()", h.name.name),
                };
                self.line(1, &text, h.span);
            }
            Item::Rule(_) => {
                let conds: Vec<String> = run
                    .iter()
                    .map(|it| match it {
                        Item::Rule(r) => condition(&r.condition, true),
                        _ => String::new(),
                    })
                    .collect();
                let width = conds.iter().map(|c| c.len()).max().unwrap_or(0);
                for (it, cond) in run.iter().zip(&conds) {
                    if let Item::Rule(r) = it {
                        self.rule(r, cond, width);
                    }
                }
            }
        }
    }

    fn variables(&mut self, run: &[Item]) {
        let decls: Vec<(&str, &ast::VarDecl)> = run
            .iter()
            .filter_map(|it| match it {
                Item::Input(v) => Some(("input", v)),
                Item::Output(v) => Some(("output", v)),
                _ => None,
            })
            .collect();
        let universes: Vec<String> = decls
            .iter()
            .map(|(_, v)| format!("in [{}, {}]", self.num(&v.lo), self.num(&v.hi)))
            .collect();
        let name_w = decls.iter().map(|(_, v)| v.name.name.len()).max().unwrap_or(0);
        let uni_w = universes.iter().map(String::len).max().unwrap_or(0);
        for ((kw, v), uni) in decls.iter().zip(&universes) {
            let mut head = format!("{kw} {:name_w$} {uni:uni_w$}", v.name.name);
            if let Some(d) = &v.default {
                head = format!("{head} default {}", self.num(d));
            }
            if !v.settings.is_empty() {
                let own: Vec<String> = v.settings.iter().map(|s| self.setting_text(s, 0)).collect();
                head = format!("{head} with {}", own.join(", "));
            }
            match &v.terms {
                TermSet::Triangles { names, .. } => {
                    let names: Vec<&str> = names.iter().map(|n| n.name.as_str()).collect();
                    self.line(1, &format!("{head} = triangles({})", names.join(", ")), v.span);
                }
                TermSet::Explicit(terms) => {
                    let after = v.default.as_ref().map_or(v.universe_span.end, |d| d.span.end);
                    let after = v.settings.last().map_or(after, |s| s.span.end);
                    let open = self.find(after, '{');
                    let close = v.span.end.saturating_sub(1);
                    let inner_comment = self.comments.iter().any(|c| c.start > open && c.end <= close);
                    if terms.is_empty() && !inner_comment {
                        self.line(1, &format!("{head} {{}}"), v.span);
                        continue;
                    }
                    self.line(1, &format!("{head} {{"), Span::new(v.span.start, open + 1));
                    let w = terms.iter().map(|t| t.name.name.len()).max().unwrap_or(0);
                    for t in terms {
                        let ps = match &t.formula {
                            Some(f) => format!("\"{}\"", f.text.trim()),
                            None => t.params.iter().map(|n| self.num(n)).collect::<Vec<_>>().join(", "),
                        };
                        let text = format!("{:w$} = {}({ps})", t.name.name, t.shape.name);
                        self.line(2, &text, t.span);
                    }
                    self.close(1, close);
                }
            }
        }
    }

    fn setting(&mut self, s: &ast::Setting, width: usize) {
        let text = self.setting_text(s, width);
        self.line(1, &text, s.span);
    }

    /// `KEY = VALUE[(N[, GRID])]` or `KEY = VALUE(KIND)`, the key padded to `width`.
    fn setting_text(&self, s: &ast::Setting, width: usize) -> String {
        if s.value.name.is_empty() {
            return s.key.name.clone();
        }
        let mut text = format!("{:width$} = {}", s.key.name, s.value.name);
        if let Some(f) = &s.formula {
            text.push_str(&format!("(\"{}\")", f.text.trim()));
            return text;
        }
        let comparator = s.comparator.as_ref().map_or(String::new(), |c| format!("{} ", c.name));
        match (&s.arg, &s.grid, &s.arg2) {
            (Some(n), Some(g), _) => text.push_str(&format!("({}, {})", self.num(n), g.name)),
            (Some(n), None, Some(t)) => text.push_str(&format!("({comparator}{}, {})", self.num(n), self.num(t))),
            (Some(n), None, None) => text.push_str(&format!("({comparator}{})", self.num(n))),
            (None, Some(g), _) => text.push_str(&format!("({})", g.name)),
            _ => {}
        }
        text
    }

    fn rule(&mut self, r: &ast::RuleDecl, cond: &str, width: usize) {
        let cons: Vec<String> = r
            .consequents
            .iter()
            .map(|c| {
                let hedges: String = c.hedges.iter().map(|h| format!("{} ", h.name)).collect();
                format!("{} is {hedges}{}", c.output.name, c.term.name)
            })
            .collect();
        let mut text = format!("if {cond:width$} then {}", cons.join(", "));
        if let Some(w) = &r.weight {
            text.push_str(&format!(" with {}", self.num(w)));
        }
        self.line(1, &text, r.span);
    }

    /// `properties { ... }`: one property per line, its words as written, single-spaced.
    fn properties(&mut self, ps: &[ast::PropertyDecl], span: Span) {
        let open = self.find(span.start, '{');
        self.line(1, "properties {", Span::new(span.start, open + 1));
        for p in ps {
            let end = self.tight_end(p.span);
            let text = self.src[p.span.start..end]
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            self.line(2, &text, p.span);
        }
        self.close(1, span.end.saturating_sub(1));
    }

    fn table(&mut self, t: &ast::TableDecl) {
        if t.row_var.name.is_empty() || t.col_var.name.is_empty() {
            // A header the checker will reject: leave the table as written.
            return self.verbatim(1, t.span);
        }
        let open = self.find(t.output.span.end, '{');
        self.line(
            1,
            &format!("table {} {{", t.output.name),
            Span::new(t.span.start, open + 1),
        );
        let corner = format!("{} \\ {}", t.row_var.name, t.col_var.name);
        let cell = |c: &ast::Cell| c.term.clone().unwrap_or_else(|| "-".to_string());
        let ncols = t
            .rows
            .iter()
            .map(|r| r.cells.len())
            .chain([t.columns.len()])
            .max()
            .unwrap_or(0);
        let mut widths = vec![1; ncols];
        for (j, c) in t.columns.iter().enumerate() {
            widths[j] = widths[j].max(c.name.len());
        }
        for r in &t.rows {
            for (j, c) in r.cells.iter().enumerate() {
                widths[j] = widths[j].max(cell(c).len());
            }
        }
        let first = t.rows.iter().map(|r| r.term.name.len()).chain([corner.len()]).max();
        let first = first.unwrap_or(0);
        let grid = |words: Vec<String>| -> String {
            let padded: Vec<String> = words.iter().zip(&widths).map(|(w, &n)| format!("{w:n$}")).collect();
            padded.join(" ")
        };
        let header = grid(t.columns.iter().map(|c| c.name.clone()).collect());
        self.line(2, &format!("{corner:first$} | {header}"), t.header_span);
        let rule_w = widths.iter().sum::<usize>() + ncols.saturating_sub(1);
        self.plain_line(2, &format!("{}+{}", "-".repeat(first + 1), "-".repeat(rule_w + 1)));
        for r in &t.rows {
            let cells = grid(r.cells.iter().map(cell).collect());
            self.line(2, &format!("{:first$} | {cells}", r.term.name), r.span);
        }
        self.close(1, t.span.end.saturating_sub(1));
    }
}

/// A condition with the fewest parentheses that keep its parse tree: `and` binds tighter
/// than `or`; a nested `and` in `and` (or `or` in `or`) keeps its parentheses.
fn condition(c: &Condition, top: bool) -> String {
    match c {
        Condition::Is {
            var,
            negated,
            hedges,
            term,
            ..
        } => {
            let not = if *negated { "not " } else { "" };
            let hedges: String = hedges.iter().map(|h| format!("{} ", h.name)).collect();
            format!("{} is {not}{hedges}{}", var.name, term.name)
        }
        Condition::Not(inner) => match &**inner {
            Condition::And(_) | Condition::Or(_) => format!("not ({})", condition(inner, true)),
            other => format!("not {}", condition(other, false)),
        },
        Condition::And(parts) => {
            let s = parts
                .iter()
                .map(|x| match x {
                    Condition::And(_) | Condition::Or(_) => format!("({})", condition(x, true)),
                    _ => condition(x, false),
                })
                .collect::<Vec<_>>()
                .join(" and ");
            if top {
                s
            } else {
                format!("({s})")
            }
        }
        Condition::Or(parts) => {
            let s = parts
                .iter()
                .map(|x| match x {
                    Condition::Or(_) => format!("({})", condition(x, true)),
                    Condition::And(_) => condition(x, true),
                    _ => condition(x, false),
                })
                .collect::<Vec<_>>()
                .join(" or ");
            if top {
                s
            } else {
                format!("({s})")
            }
        }
    }
}

fn item_span(it: &Item) -> Span {
    match it {
        Item::Input(v) | Item::Output(v) => v.span,
        Item::Setting(s) => s.span,
        Item::Table(t) => t.span,
        Item::Rule(r) => r.span,
        Item::Properties(_, span) => *span,
        Item::Block(b) => b.span,
        Item::Hedge(h) => h.span,
    }
}

/// Whether `gap` holds a line with nothing but white space on it.
fn has_blank_line(gap: &str) -> bool {
    let pieces: Vec<&str> = gap.split('\n').collect();
    pieces.len() > 2 && pieces[1..pieces.len() - 1].iter().any(|l| l.trim().is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(s: &str) -> String {
        format_source("t.fz", s).unwrap()
    }

    #[test]
    fn numbers_keep_their_value_in_the_shortest_spelling() {
        assert_eq!(number_text(".5"), "0.5");
        assert_eq!(number_text("+1.000"), "1");
        assert_eq!(number_text("2.50E-3"), "0.0025");
        assert_eq!(number_text("1e-10"), "1e-10");
        assert_eq!(number_text("100000"), "100000");
        assert_eq!(number_text("-2 / 3"), "-2/3");
        assert_eq!(number_text("0.33333333333333326"), "0.33333333333333326");
        assert_eq!(number_text("1e999"), "1e999");
        for s in ["0.1", "1e300", "5e-324", "123456789.125", "-0"] {
            let v: f64 = s.parse().unwrap();
            let back: f64 = number_text(s).parse().unwrap();
            assert_eq!(v.to_bits(), back.to_bits(), "{s}");
        }
    }

    #[test]
    fn lays_out_a_messy_system() {
        let src = "# top\nsystem s{input e in[ -1,1]=triangles(N,Z,P) # trail\n\n\n output uu in [0,.5] default 0 {lo=triangle(0,0,.25) hi = triangle(.25,.5,.5)}\nand=min\n  defuzzifier=centroid(101,linspace)\ntable uu{\ne\\e|N Z P\nN|lo - hi # row\n # own line\nZ|hi hi lo\n}\nif e is N and (e is Z or not e is P) then uu is lo with .5\n}\n// end\n";
        let out = fmt(src);
        insta::assert_snapshot!(out, @r"
        # top
        system s {
            input e in [-1, 1] = triangles(N, Z, P) # trail

            output uu in [0, 0.5] default 0 {
                lo = triangle(0, 0, 0.25)
                hi = triangle(0.25, 0.5, 0.5)
            }
            and         = min
            defuzzifier = centroid(101, linspace)
            table uu {
                e \ e | N  Z  P
                ------+---------
                N     | lo -  hi # row
                # own line
                Z     | hi hi lo
            }
            if e is N and (e is Z or not e is P) then uu is lo with 0.5
        }
        // end
        ");
        assert_eq!(fmt(&out), out);
    }

    #[test]
    fn comments_inside_a_line_move_before_it() {
        let src = "system s {\n    input e in [0, 1] = triangles(a, # first\n        b)\n}\n";
        let out = fmt(src);
        assert_eq!(
            out,
            "system s {\n    # first\n    input e in [0, 1] = triangles(a, b)\n}\n"
        );
        assert_eq!(comments(&out), comments(src));
    }

    #[test]
    fn empty_blocks_and_comment_only_blocks() {
        let src = "system s { input e in [0, 1] { # none yet\n } }";
        let out = fmt(src);
        assert_eq!(out, "system s {\n    input e in [0, 1] { # none yet\n    }\n}\n");
        assert_eq!(fmt(&out), out);
        assert_eq!(
            fmt("system s { input e in [0,1] {} }"),
            "system s {\n    input e in [0, 1] {}\n}\n"
        );
    }

    #[test]
    fn a_syntax_error_is_reported_not_formatted() {
        assert!(format_source("t.fz", "system s { input }").is_err());
    }
}
