//! Comments carried across `fz convert`.
//!
//! The model keeps no comments, so they are taken from the source text: each comment is
//! anchored to the model item it belongs to (the system, variable or rule it precedes, or
//! the item whose line it ends), the model is exported, the export is read back (every
//! exporter is tested to round-trip, so the structure is the same and the spans now point
//! into the export), and each comment is written on its own line before its item's line in
//! the target's comment syntax. A comment after the last item of a system follows the
//! system. Pragmas (`% fz: …`, `(* fz: … *)`) are not comments: the exporters write their own.

use super::{load_as, Format, ImportOptions};
use crate::model::{Model, RuleOrigin, Span};

/// Where a comment goes: before an item of a system, or after the system.
#[derive(Debug, Clone, PartialEq)]
enum Anchor {
    System(usize),
    Input(usize, usize),
    Output(usize, usize),
    /// A rule, by content (rules may be regrouped into tables on the way).
    Rule(usize, String),
    End(usize),
}

/// One comment of the source: its text (markers removed, one entry per line) and anchor.
#[derive(Debug, Clone)]
struct Note {
    lines: Vec<String>,
    anchor: Anchor,
}

/// `exported` (the text `model` exported as `target`) with the comments of `source` (the
/// text `model` was read from, as `from`) written back before their items. `Err` when the
/// export does not read back, so the comments cannot be placed (the caller keeps the export
/// without them and says so).
pub fn carry(model: &Model, source: &str, from: Format, exported: &str, target: Format) -> Result<String, String> {
    let notes = notes(model, source, from);
    if notes.is_empty() {
        return Ok(exported.to_string());
    }
    let (back, _) = load_as(target, "exported", exported.as_bytes(), ImportOptions::default())
        .map_err(|d| format!("the export does not read back ({} error(s))", d.items.len()))?;
    let mut inserts: Vec<(usize, usize, String)> = Vec::new(); // (offset, order, text)
    let mut rules = RuleIndex::new(&back);
    for (order, note) in notes.iter().enumerate() {
        let (at, after) = place(&back, &note.anchor, &mut rules);
        let offset = if after {
            line_after(exported, at)
        } else {
            line_start(exported, at)
        };
        let indent = indentation(exported, offset);
        let text: String = note
            .lines
            .iter()
            .map(|l| format!("{indent}{}\n", comment_line(target, l)))
            .collect();
        inserts.push((offset, order, text));
    }
    inserts.sort_by_key(|(offset, order, _)| (*offset, *order));
    let mut out = String::with_capacity(exported.len() + inserts.iter().map(|i| i.2.len()).sum::<usize>());
    let mut at = 0;
    for (offset, _, text) in inserts {
        out.push_str(&exported[at..offset]);
        out.push_str(&text);
        at = offset;
    }
    out.push_str(&exported[at..]);
    Ok(out)
}

/// The comments of `source` with their anchors in `model`, in source order.
fn notes(model: &Model, source: &str, from: Format) -> Vec<Note> {
    let comments = comment_spans(source, from);
    let mut items: Vec<(Span, Anchor)> = items(model)
        .into_iter()
        .map(|(span, a)| (trimmed(span, source, &comments), a))
        .collect();
    // Sorted by start once (stable, so equal starts keep the model's order), for the binary
    // searches of `anchor`.
    items.sort_by_key(|(s, _)| s.start);
    let leading = leading_comments(source, &comments);
    comments
        .iter()
        .copied()
        .enumerate()
        .filter_map(|(k, c)| {
            let lines = comment_text(&source[c.start..c.end], from);
            if lines.is_empty() || lines[0].trim_start().starts_with("fz:") {
                return None;
            }
            let own_line = source[line_start(source, c.start)..c.start].trim().is_empty();
            let anchor = if k < leading {
                Anchor::System(0)
            } else {
                anchor(model, &items, c, own_line)
            };
            Some(Note { lines, anchor })
        })
        .collect()
}

/// How many of `comments` (in source order) head the file: only whitespace and comments
/// precede them (they go to the head of the converted file, whatever span an importer gives
/// the first system).
fn leading_comments(source: &str, comments: &[Span]) -> usize {
    let mut at = 0;
    comments
        .iter()
        .take_while(|k| {
            let lead = source[at.min(k.start)..k.start].trim().is_empty();
            at = k.end;
            lead
        })
        .count()
}

/// Every anchorable item of `model` with its span.
fn items(model: &Model) -> Vec<(Span, Anchor)> {
    let mut items = Vec::new();
    for (si, s) in model.systems.iter().enumerate() {
        items.push((s.span, Anchor::System(si)));
        for (vi, v) in s.inputs.iter().enumerate() {
            items.push((v.span, Anchor::Input(si, vi)));
        }
        for (vi, o) in s.outputs.iter().enumerate() {
            items.push((o.var.span, Anchor::Output(si, vi)));
        }
        for r in &s.rules {
            items.push((r.span, Anchor::Rule(si, rule_key(r))));
        }
    }
    items
}

/// `span` without the whitespace and comments a parser's span may end with.
fn trimmed(span: Span, text: &str, comments: &[Span]) -> Span {
    let mut end = span.end.min(text.len());
    while end > span.start {
        // The comments are in source order and disjoint: the one that could hold `end` is the
        // first ending at or after it.
        let holder = comments.get(comments.partition_point(|c| c.end < end));
        if let Some(c) = holder.filter(|c| c.start < end && end <= c.end) {
            end = c.start;
        } else if text[..end].ends_with(char::is_whitespace) {
            end -= text[..end].chars().next_back().map_or(1, char::len_utf8);
        } else {
            break;
        }
    }
    Span::new(span.start, end.max(span.start))
}

/// The anchor of the comment at `c`: a trailing comment belongs to the item on its line (the
/// last one starting before it); an own-line comment to the variable or rule it sits inside,
/// else to the next item of its system, else to the end of its system.
/// `items` are sorted by start.
fn anchor(model: &Model, items: &[(Span, Anchor)], c: Span, own_line: bool) -> Anchor {
    let before = items[..items.partition_point(|(s, _)| s.start <= c.start)].last();
    if !own_line {
        if let Some((_, a)) = before {
            return a.clone();
        }
    }
    if let Some((_, a)) = before.filter(|(s, a)| c.start < s.end && !matches!(a, Anchor::System(_))) {
        return a.clone();
    }
    let next = items.get(items.partition_point(|(s, _)| s.start < c.end));
    let system = model
        .systems
        .iter()
        .position(|s| s.span.start <= c.start && c.start < s.span.end);
    match (next, system) {
        (Some((s, a)), Some(si)) if s.start < model.systems[si].span.end => a.clone(),
        (_, Some(si)) => Anchor::End(si),
        (Some((_, a)), None) => a.clone(),
        (None, None) => Anchor::End(model.systems.len().saturating_sub(1)),
    }
}

/// A rule's identity across formats: its condition (flattened, sorted), conclusions and weight.
fn rule_key(r: &crate::model::Rule) -> String {
    let mut cons: Vec<String> = r
        .consequents
        .iter()
        .map(|c| format!("{}:{}", c.output, c.term))
        .collect();
    cons.sort();
    format!(
        "{} => {} @{}",
        r.antecedent.canonical(),
        cons.join(","),
        r.weight.to_bits()
    )
}

/// Where `anchor` is in the read-back export: an offset, and whether the comment goes after
/// that offset's line (the end of a system) rather than before it.
fn place(back: &Model, anchor: &Anchor, rules: &mut RuleIndex) -> (usize, bool) {
    let sys = |si: usize| back.systems.get(si).or(back.systems.last());
    let end = |si: usize| sys(si).map_or((0, false), |s| (last_offset(s), true));
    match anchor {
        // The first system's comments head the file (an importer's system span may start
        // after a header, as FCL's does after its VAR blocks).
        Anchor::System(0) => (0, false),
        Anchor::System(si) => sys(*si).map_or((0, false), |s| {
            let first = s.inputs.first().map_or(s.span.start, |v| v.span.start);
            (s.span.start.min(first), false)
        }),
        Anchor::Input(si, vi) => sys(*si)
            .and_then(|s| s.inputs.get(*vi))
            .map_or(end(*si), |v| (v.span.start, false)),
        Anchor::Output(si, vi) => sys(*si)
            .and_then(|s| s.outputs.get(*vi))
            .map_or(end(*si), |o| (o.var.span.start, false)),
        Anchor::Rule(si, key) => {
            let Some(s) = back.systems.get(*si) else {
                return end(*si);
            };
            match rules.take(*si, key).map(|ri| &s.rules[ri]) {
                Some(r) => match r.origin {
                    RuleOrigin::Table { table, .. } => (s.tables[table].span.start, false),
                    RuleOrigin::Single => (r.span.start, false),
                },
                None => end(*si),
            }
        }
        Anchor::End(si) => end(*si),
    }
}

/// The rules of the read-back export by system and [`rule_key`], each list in rule order
/// with a cursor: a comment goes to the first rule with its key not yet given one, else to
/// the first rule with its key (built once, so placing n comments is linear).
struct RuleIndex {
    by_key: std::collections::HashMap<(usize, String), (Vec<usize>, usize)>,
}

impl RuleIndex {
    fn new(back: &Model) -> Self {
        let mut by_key: std::collections::HashMap<(usize, String), (Vec<usize>, usize)> =
            std::collections::HashMap::new();
        for (si, s) in back.systems.iter().enumerate() {
            for (ri, r) in s.rules.iter().enumerate() {
                by_key.entry((si, rule_key(r))).or_default().0.push(ri);
            }
        }
        RuleIndex { by_key }
    }

    /// The index of the rule of system `si` the next comment with `key` goes before.
    fn take(&mut self, si: usize, key: &str) -> Option<usize> {
        let (list, next) = self.by_key.get_mut(&(si, key.to_string()))?;
        let ri = list.get(*next).or(list.first()).copied();
        *next += 1;
        ri
    }
}

/// The last offset of `s` in its text: past every variable, rule and table (an importer's
/// system span may cover only its header section).
fn last_offset(s: &crate::model::System) -> usize {
    let vars = s
        .inputs
        .iter()
        .chain(s.outputs.iter().map(|o| &o.var))
        .map(|v| v.span.end);
    let rules = s
        .rules
        .iter()
        .map(|r| r.span.end)
        .chain(s.tables.iter().map(|t| t.span.end));
    vars.chain(rules)
        .chain([s.span.end])
        .max()
        .unwrap_or(0)
        .saturating_sub(1)
}

/// The spans of the comments of `text` in `format`, markers included.
fn comment_spans(text: &str, format: Format) -> Vec<Span> {
    match format {
        Format::Fz => crate::parse::comment_spans(text).unwrap_or_default(),
        Format::Fis => line_comments(text, super::fis::comment_start),
        Format::Fll => line_comments(text, |line| line.find('#')),
        Format::Fcl => fcl_comments(text),
    }
}

/// Comments that run from `start(line)` to the end of the line.
fn line_comments(text: &str, start: impl Fn(&str) -> Option<usize>) -> Vec<Span> {
    let mut out = Vec::new();
    let mut at = 0;
    for line in text.split_inclusive('\n') {
        let body = line.trim_end_matches(['\n', '\r']);
        if let Some(k) = start(body) {
            out.push(Span::new(at + k, at + body.len()));
        }
        at += line.len();
    }
    out
}

/// FCL's `(* … *)` (across lines) and `// …` comments.
fn fcl_comments(text: &str) -> Vec<Span> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let rest = &text[i..];
        if let Some(body) = rest.strip_prefix("(*") {
            let end = body.find("*)").map_or(text.len(), |k| i + 2 + k + 2);
            out.push(Span::new(i, end));
            i = end;
        } else if rest.starts_with("//") {
            let end = rest.find('\n').map_or(text.len(), |k| i + k);
            out.push(Span::new(i, end));
            i = end;
        } else {
            i += rest.chars().next().map_or(1, char::len_utf8);
        }
    }
    out
}

/// A comment's text without its markers: one entry per line. A line comment keeps its inner
/// indentation (after one space) and an empty line comment stays an empty line; a block
/// comment's lines are trimmed and empty ones dropped.
fn comment_text(raw: &str, format: Format) -> Vec<String> {
    let line = |body: &str| vec![body.strip_prefix(' ').unwrap_or(body).trim_end().to_string()];
    match format {
        Format::Fcl if raw.starts_with("(*") && !raw.contains('\n') => {
            line(raw.trim_start_matches("(*").trim_end_matches("*)"))
        }
        Format::Fcl if raw.starts_with("(*") => raw
            .trim_start_matches("(*")
            .trim_end_matches("*)")
            .lines()
            .map(|l| l.trim().trim_start_matches('*').trim().to_string())
            .filter(|l| !l.is_empty())
            .collect(),
        Format::Fcl | Format::Fz if raw.starts_with("//") => line(&raw[2..]),
        Format::Fz | Format::Fll => line(raw.trim_start_matches('#')),
        Format::Fis => line(raw.trim_start_matches(['%', '#'])),
        Format::Fcl => line(raw),
    }
}

/// One line of comment in `format`'s syntax.
fn comment_line(format: Format, text: &str) -> String {
    match format {
        _ if text.is_empty() => comment_marker(format).to_string(),
        Format::Fz | Format::Fll => format!("# {text}"),
        Format::Fis => format!("% {text}"),
        Format::Fcl => format!("(* {} *)", text.replace("*)", "* )")),
    }
}

fn comment_marker(format: Format) -> &'static str {
    match format {
        Format::Fz | Format::Fll => "#",
        Format::Fis => "%",
        Format::Fcl => "(**)",
    }
}

fn line_start(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].rfind('\n').map_or(0, |k| k + 1)
}

fn line_after(text: &str, at: usize) -> usize {
    let at = at.min(text.len());
    text[at..].find('\n').map_or(text.len(), |k| at + k + 1)
}

/// The leading whitespace of the line at `offset` (a line start).
fn indentation(text: &str, offset: usize) -> String {
    text[offset..].chars().take_while(|c| *c == ' ' || *c == '\t').collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interop::export;

    const SOURCE: &str = "\
# The header comment.
system s {
    # The error.
    input e in [-1, 1] = triangles(N, Z, P)
    output u in [-1, 1] = triangles(N, Z, P) # the command

    # Push back.
    if e is N then u is P
    if e is Z then u is Z # at rest
    if e is P then u is N
    # The end.
}
";

    fn converted(target: Format) -> String {
        let (model, _) = crate::load("s.fz", SOURCE).expect("the source checks");
        let exported = export(&model, target).expect("exports");
        carry(&model, SOURCE, Format::Fz, &exported, target).expect("comments placed")
    }

    /// Every comment arrives, in order, in each format's syntax, and the result reads back.
    #[test]
    fn every_comment_arrives_in_every_format() {
        let words = [
            "The header comment.",
            "The error.",
            "the command",
            "Push back.",
            "at rest",
            "The end.",
        ];
        for target in [Format::Fz, Format::Fis, Format::Fcl, Format::Fll] {
            let text = converted(target);
            let mut at = 0;
            for w in words {
                let k = text[at..]
                    .find(w)
                    .unwrap_or_else(|| panic!("{target:?}: `{w}` missing or out of order:\n{text}"));
                at += k + w.len();
            }
            let back = load_as(target, "back", text.as_bytes(), ImportOptions::default());
            assert!(back.is_ok(), "{target:?} does not read back:\n{text}");
            let spans = comment_spans(&text, target);
            assert_eq!(spans.len(), words.len(), "{target:?}:\n{text}");
        }
    }

    /// A comment goes before its item: the header before the system, the input's before the
    /// input, a rule's before that rule, the last one after the last rule.
    #[test]
    fn comments_precede_their_items() {
        let fis = converted(Format::Fis);
        let pos = |w: &str| fis.find(w).unwrap_or_else(|| panic!("`{w}` in\n{fis}"));
        assert!(pos("% The header comment.") < pos("[System]"));
        assert!(pos("% The error.") < pos("[Input1]") && pos("[System]") < pos("% The error."));
        assert!(pos("% the command") < pos("[Output1]"));
        assert!(pos("% at rest") < pos("2, 2 (1)"), "{fis}");
        assert!(pos("% The end.") > pos("3, 1 (1)"), "{fis}");
    }

    #[test]
    fn pragmas_are_not_carried_and_fcl_blocks_split_into_lines() {
        assert!(comment_text("% fz: default = 0", Format::Fis)[0].starts_with("fz:"));
        assert_eq!(comment_text("(* one\n * two *)", Format::Fcl), ["one", "two"]);
        assert_eq!(comment_line(Format::Fcl, "a *) b"), "(* a * ) b *)");
        assert_eq!(
            fcl_comments("A (* x *) B // y\nC"),
            [Span::new(2, 9), Span::new(12, 16)]
        );
    }
}
