//! Located errors and warnings, and their plain-text rendering.
//!
//! Every problem found in a `.fz` file is a [`Diagnostic`]: a severity, a one-line message,
//! the [`Span`] of the offending text, an optional label shown under the caret and a
//! one-line hint. A [`Diagnostics`] bundles them with the [`SourceFile`] they refer to so
//! they can be rendered as
//!
//! ```text
//! error: unknown term `NX` of input `e`
//!   --> rules/self_tuning.fz:12:9
//!    |
//! 12 |     PB  NX  NB
//!    |         ^^ not a term of `e`
//!    = hint: the terms of `e` are NB, NM, NS, Z, PS, PM, PB
//! ```
//!
//! The same text is used by `fz check` (through miette), by the `fuzzy!` macro's
//! `compile_error!`, and by the diagnostics snapshots.

use crate::model::Span;
use std::fmt;
use std::sync::Arc;

/// How bad a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    /// The model is usable; something looks unintended.
    Warning,
    /// The file cannot be turned into a model.
    Error,
}

/// One located problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// One-line description, e.g. "unknown term `NX` of input `e`".
    pub message: String,
    /// The offending text.
    pub span: Span,
    /// Short text shown under the caret.
    pub label: Option<String>,
    /// One-line advice.
    pub hint: Option<String>,
}

impl Diagnostic {
    /// An error at `span`.
    pub fn error(message: impl Into<String>, span: Span) -> Self {
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            span,
            label: None,
            hint: None,
        }
    }

    /// A warning at `span`.
    pub fn warning(message: impl Into<String>, span: Span) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            message: message.into(),
            span,
            label: None,
            hint: None,
        }
    }

    /// Add the text shown under the caret.
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    /// Add a one-line hint.
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// Whether this is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// A named source text with a line index, shared cheaply between diagnostics.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceFile {
    inner: Arc<SourceInner>,
}

#[derive(Debug, PartialEq, Eq)]
struct SourceInner {
    path: String,
    text: String,
    line_starts: Vec<usize>,
    /// Whether the text is ASCII (then a column is a byte offset: O(1), not O(line)).
    ascii: bool,
}

impl SourceFile {
    /// A source file named `path` (as it should appear in messages) holding `text`.
    pub fn new(path: &str, text: &str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        SourceFile {
            inner: Arc::new(SourceInner {
                path: path.to_string(),
                text: text.to_string(),
                line_starts,
                ascii: text.is_ascii(),
            }),
        }
    }

    /// The name used in messages.
    pub fn path(&self) -> &str {
        &self.inner.path
    }

    /// The whole text.
    pub fn text(&self) -> &str {
        &self.inner.text
    }

    /// The text of `span` (empty if the span is out of range).
    pub fn slice(&self, span: Span) -> &str {
        self.text().get(span.start..span.end).unwrap_or("")
    }

    /// 1-based line and column (in characters) of byte offset `at`.
    pub fn line_col(&self, at: usize) -> (usize, usize) {
        let at = self.clamp(at);
        let line = match self.inner.line_starts.binary_search(&at) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = self.inner.line_starts[line];
        let col = if self.inner.ascii {
            at - start + 1
        } else {
            self.text()[start..at].chars().count() + 1
        };
        (line + 1, col)
    }

    /// The text of 1-based line `line`, without its line ending.
    pub fn line_text(&self, line: usize) -> &str {
        let starts = &self.inner.line_starts;
        let Some(&start) = starts.get(line.wrapping_sub(1)) else {
            return "";
        };
        let end = starts.get(line).map_or(self.text().len(), |&e| e);
        self.text()[start..end].trim_end_matches(['\n', '\r'])
    }

    /// Clamp a byte offset into the text, onto a character boundary.
    fn clamp(&self, at: usize) -> usize {
        let mut at = at.min(self.text().len());
        while !self.text().is_char_boundary(at) {
            at -= 1;
        }
        at
    }
}

/// Every diagnostic for one source file.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostics {
    /// The file the spans refer to.
    pub file: SourceFile,
    /// The diagnostics, in source order.
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    /// Bundle `items` with their file, sorted by position (errors first at equal positions).
    pub fn new(file: SourceFile, mut items: Vec<Diagnostic>) -> Self {
        items.sort_by(|a, b| {
            (a.span.start, std::cmp::Reverse(a.severity)).cmp(&(b.span.start, std::cmp::Reverse(b.severity)))
        });
        Diagnostics { file, items }
    }

    /// Whether any item is an error.
    pub fn has_errors(&self) -> bool {
        self.items.iter().any(Diagnostic::is_error)
    }

    /// Number of errors.
    pub fn error_count(&self) -> usize {
        self.items.iter().filter(|d| d.is_error()).count()
    }

    /// Render one diagnostic as plain text (no colour), in the style of rustc.
    pub fn render_one(&self, d: &Diagnostic) -> String {
        render(&self.file, d)
    }

    /// Render every diagnostic, separated by blank lines.
    pub fn render(&self) -> String {
        self.items
            .iter()
            .map(|d| render(&self.file, d))
            .collect::<Vec<_>>()
            .join("\n")
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render())
    }
}

/// Render `d` against `file`: header, `--> path:line:col`, the source line(s) and a caret
/// line under the offending text, then the hint. A very long line is shown as a window
/// around the span (see [`SourceFile::excerpt`]).
pub fn render(file: &SourceFile, d: &Diagnostic) -> String {
    let kind = match d.severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    };
    let (line, col) = file.line_col(d.span.start);
    let shown = file.excerpt(d.span);
    let gutter = line.to_string().len();
    let pad = " ".repeat(gutter);
    let mut out = format!(
        "{kind}: {}\n{pad}--> {}:{line}:{col}\n{pad} |\n",
        shorten(&d.message),
        file.path()
    );
    out.push_str(&format!("{line} | {}\n", shown.text.replace('\t', " ")));
    // The caret covers the span on its first line (at least one character).
    let before = shown.text[..shown.start].chars().count();
    let width = shown.text[shown.start..shown.end].chars().count();
    let carets = "^".repeat(width.max(1));
    let label = d
        .label
        .as_deref()
        .map(|l| format!(" {}", shorten(l)))
        .unwrap_or_default();
    out.push_str(&format!("{pad} | {}{carets}{label}\n", " ".repeat(before)));
    if let Some(h) = &d.hint {
        out.push_str(&format!("{pad} = hint: {}\n", shorten(h)));
    }
    out
}

/// Lines longer than this many bytes are shown as a window around the span.
pub const MAX_SHOWN_LINE: usize = 160;

/// The part of one source line shown under a diagnostic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Excerpt {
    /// The shown text: the whole line, or a window of it with `…` where it was cut.
    pub text: String,
    /// Byte range of the span's first line within `text`.
    pub start: usize,
    /// End of that range (at most the end of `text`, before any trailing `…`).
    pub end: usize,
}

impl SourceFile {
    /// The line holding `span.start`, cut to a window of about [`MAX_SHOWN_LINE`] bytes
    /// around the span when it is longer, so a diagnostic on a megabyte-long line stays
    /// short (and renderers with column limits never see a huge column).
    pub fn excerpt(&self, span: Span) -> Excerpt {
        let start = self.clamp(span.start);
        let end = self.clamp(span.end).max(start);
        let (line, _) = self.line_col(start);
        let line_start = self.inner.line_starts[line - 1];
        let text = self.line_text(line);
        let rel_start = (start - line_start).min(text.len());
        let rel_end = (end - line_start).min(text.len());
        if text.len() <= MAX_SHOWN_LINE {
            return Excerpt {
                text: text.to_string(),
                start: rel_start,
                end: rel_end,
            };
        }
        let floor = |mut i: usize| {
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            i
        };
        let from = floor(rel_start.saturating_sub(MAX_SHOWN_LINE / 2));
        let to = floor((from + MAX_SHOWN_LINE).min(text.len()));
        let prefix = if from > 0 { "…" } else { "" };
        let suffix = if to < text.len() { "…" } else { "" };
        let clip = |i: usize| prefix.len() + i.clamp(from, to) - from;
        Excerpt {
            text: format!("{prefix}{}{suffix}", &text[from..to]),
            start: clip(rel_start),
            end: clip(rel_end),
        }
    }
}

/// Quoted parts (`` `…` ``) longer than this many characters are elided in messages.
pub const MAX_QUOTED: usize = 48;
/// Messages and hints are cut after this many characters.
pub const MAX_MESSAGE: usize = 400;

/// `text` fit for one diagnostic line: each quoted part longer than [`MAX_QUOTED`]
/// characters keeps its start and end around a `…`, and the whole is cut after
/// [`MAX_MESSAGE`] characters (a megabyte-long name must not make a megabyte-long message).
pub fn shorten(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(MAX_MESSAGE + 8));
    for (i, part) in text.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        let n = part.chars().count();
        if i % 2 == 1 && n > MAX_QUOTED {
            let head: String = part.chars().take(MAX_QUOTED / 2).collect();
            let tail: String = part.chars().skip(n - MAX_QUOTED / 4).collect();
            out.push_str(&format!("{head}…{tail}"));
        } else {
            out.push_str(part);
        }
        if out.len() > 4 * MAX_MESSAGE {
            break;
        }
    }
    match out.char_indices().nth(MAX_MESSAGE) {
        Some((i, _)) => format!("{}…", &out[..i]),
        None => out,
    }
}

/// The kind of a diagnostic: its severity and its message with every `quoted` part
/// replaced by `…`, so "term `t1` is never used" and "term `t2` is never used" are one kind.
pub fn kind_of(d: &Diagnostic) -> (Severity, String) {
    let mut out = String::with_capacity(d.message.len());
    for (i, part) in d.message.split('`').enumerate() {
        if i % 2 == 0 {
            out.push_str(&without_numbers(part));
        } else {
            out.push_str("`…`");
        }
    }
    (d.severity, out)
}

/// `text` with each number (a run of digits, `.`, `e`, `+`, `-` holding a digit) as `…`.
fn without_numbers(text: &str) -> String {
    let numeric = |c: char| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-');
    let mut out = String::with_capacity(text.len());
    let mut run = String::new();
    let flush = |run: &mut String, out: &mut String| {
        if run.chars().any(|c| c.is_ascii_digit()) {
            out.push('…');
        } else {
            out.push_str(run);
        }
        run.clear();
    };
    for c in text.chars() {
        if numeric(c) {
            run.push(c);
        } else {
            flush(&mut run, &mut out);
            out.push(c);
        }
    }
    flush(&mut run, &mut out);
    out
}

/// The diagnostics to print when at most `cap` of each kind ([`kind_of`]) are shown, in
/// order, and for each kind with more, its severity, message pattern and how many were left
/// out (in order of first appearance).
pub fn cap_by_kind(items: &[Diagnostic], cap: usize) -> (Vec<&Diagnostic>, Vec<(Severity, String, usize)>) {
    let mut counts: std::collections::HashMap<(Severity, String), usize> = std::collections::HashMap::new();
    let mut order = Vec::new();
    let mut shown = Vec::new();
    for d in items {
        let key = kind_of(d);
        let n = counts.entry(key.clone()).or_insert(0);
        *n += 1;
        if Some(*n) == cap.checked_add(1) {
            order.push(key);
        }
        if *n <= cap {
            shown.push(d);
        }
    }
    let hidden = order
        .into_iter()
        .map(|k| {
            let left = counts[&k] - cap;
            (k.0, k.1, left)
        })
        .collect();
    (shown, hidden)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_caret_under_span() {
        let f = SourceFile::new("a.fz", "line one\n  bad here\n");
        let d = Diagnostic::error("oops", Span::new(11, 14))
            .with_label("this")
            .with_hint("fix it");
        let r = render(&f, &d);
        assert_eq!(
            r,
            "error: oops\n --> a.fz:2:3\n  |\n2 |   bad here\n  |   ^^^ this\n  = hint: fix it\n"
        );
    }

    #[test]
    fn line_col_handles_end_and_multibyte() {
        let f = SourceFile::new("a.fz", "é\nx");
        assert_eq!(f.line_col(0), (1, 1));
        assert_eq!(f.line_col(2), (1, 2));
        assert_eq!(f.line_col(3), (2, 1));
        assert_eq!(f.line_col(1), (1, 1)); // inside 'é': clamped back
        assert_eq!(f.line_col(99), (2, 2));
    }

    #[test]
    fn long_lines_are_windowed_around_the_span() {
        let text = format!("{}bad{}\n", " ".repeat(100_000), "x".repeat(100_000));
        let f = SourceFile::new("a.fz", &text);
        let d = Diagnostic::error("oops", Span::new(100_000, 100_003));
        let e = f.excerpt(d.span);
        assert!(e.text.len() <= MAX_SHOWN_LINE + 2 * "…".len(), "{}", e.text.len());
        assert_eq!(&e.text[e.start..e.end], "bad");
        assert!(e.text.starts_with('…') && e.text.ends_with('…'));
        let r = render(&f, &d);
        assert!(r.contains("a.fz:1:100001"), "{r}");
        let long = format!("unknown term `{}` of `e`, {}", "x".repeat(1_000_000), "y ".repeat(1000));
        let short = shorten(&long);
        assert!(
            short.starts_with("unknown term `xxx") && short.contains("x…x") && short.contains("` of `e`"),
            "{short}"
        );
        assert!(short.chars().count() <= MAX_MESSAGE + 1, "{short}");
        assert!(r.len() < 600, "{r}");
    }

    #[test]
    fn caps_each_kind() {
        let items: Vec<Diagnostic> = (0..25)
            .map(|i| Diagnostic::warning(format!("term `t{i}` is never used"), Span::new(i, i)))
            .chain([Diagnostic::error("other", Span::new(0, 0))])
            .collect();
        let (shown, hidden) = cap_by_kind(&items, 10);
        assert_eq!(shown.len(), 11);
        assert_eq!(
            hidden,
            vec![(Severity::Warning, "term `…` is never used".to_string(), 15)]
        );
        let gap = Diagnostic::warning("no term of `e` covers at -1.5e-05 or [2, 3]", Span::new(0, 0));
        assert_eq!(kind_of(&gap).1, "no term of `…` covers at … or […, …]");
    }
}
