//! Diagnostics as the `fz` CLI prints them, through miette.
//!
//! Whatever the size of the file and of its lines, miette is handed a few short lines: the
//! span's line cut to a window around the span ([`SourceFile::excerpt`]) and its neighbours
//! cut short, with the file's own line and column numbers. Messages and hints are shortened
//! ([`shorten`]), and at most a few diagnostics of each kind are printed.
//!
//! [`SourceFile::excerpt`]: crate::diagnostic::SourceFile::excerpt

use crate::diagnostic::{cap_by_kind, shorten, Diagnostic, Diagnostics, Severity, MAX_SHOWN_LINE};
use miette::LabeledSpan;
use std::io::{self, Write};

/// How many diagnostics of one kind `fz` prints by default.
pub const SHOWN_PER_KIND: usize = 10;

/// A diagnostic of ours, in miette's terms, so the CLI renders it with colour and arrows.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Report {
    message: String,
    severity: Severity,
    src: Excerpt,
    label: LabeledSpan,
    hint: Option<String>,
}

impl miette::Diagnostic for Report {
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.src)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(std::iter::once(self.label.clone())))
    }
    fn help<'a>(&'a self) -> Option<Box<dyn std::fmt::Display + 'a>> {
        self.hint.as_ref().map(|h| Box::new(h) as Box<dyn std::fmt::Display>)
    }
}

/// The lines around a diagnostic, each cut to a short window (see
/// `SourceFile::excerpt`), reporting the file's own line and column numbers to miette. The
/// renderer sees a few short lines however long the file and its lines are.
#[derive(Debug)]
struct Excerpt {
    name: String,
    /// The line before (if any), the span's line and the line after (if any).
    text: String,
    /// 0-based line number of the first line of `text` in the file.
    first_line: usize,
    /// 0-based index in `text` of the span's line.
    span_line: usize,
    /// Add to a (byte) column on the span's line to get the file's column.
    column_shift: isize,
}

impl miette::SourceCode for Excerpt {
    fn read_span<'a>(
        &'a self,
        span: &miette::SourceSpan,
        before: usize,
        after: usize,
    ) -> Result<Box<dyn miette::SpanContents<'a> + 'a>, miette::MietteError> {
        let inner = self.text.read_span(span, before, after)?;
        let column = if inner.line() == self.span_line {
            inner.column().saturating_add_signed(self.column_shift)
        } else {
            inner.column()
        };
        Ok(Box::new(miette::MietteSpanContents::new_named(
            self.name.clone(),
            inner.data(),
            *inner.span(),
            inner.line() + self.first_line,
            column,
            inner.line_count(),
        )))
    }
}

/// `d` in miette's terms, showing a short excerpt of `ds.file` around it.
pub fn report(ds: &Diagnostics, d: &Diagnostic) -> Report {
    let file = &ds.file;
    let (line, col) = file.line_col(d.span.start);
    let shown = file.excerpt(d.span);
    // Neighbouring lines give context; they are cut short too.
    let clip = |l: usize| {
        let t = file.line_text(l);
        match t.char_indices().nth(MAX_SHOWN_LINE) {
            Some((i, _)) => format!("{}…", &t[..i]),
            None => t.to_string(),
        }
    };
    let mut text = String::new();
    let mut first_line = line - 1;
    if line > 1 {
        text.push_str(&clip(line - 1));
        text.push('\n');
        first_line -= 1;
    }
    let offset = text.len();
    text.push_str(&shown.text);
    let last_line = file.line_col(file.text().len()).0;
    if line < last_line {
        text.push('\n');
        text.push_str(&clip(line + 1));
    }
    let column_shift = (col - 1) as isize - shown.start as isize;
    let len = shown.end - shown.start;
    Report {
        // The location is in the message too, so it survives any rendering (and grep).
        message: format!("{} ({}:{line}:{col})", shorten(&d.message), file.path()),
        severity: d.severity,
        src: Excerpt {
            name: file.path().to_string(),
            text,
            first_line,
            span_line: line - 1 - first_line,
            column_shift,
        },
        label: LabeledSpan::new(d.label.as_deref().map(shorten), offset + shown.start, len),
        hint: d.hint.as_deref().map(shorten),
    }
}

/// Write `ds` to `w` as the CLI shows them: at most `cap` diagnostics of each kind
/// ([`crate::diagnostic::kind_of`]), then one line per kind saying how many were left out.
pub fn write_diagnostics(w: &mut impl Write, ds: &Diagnostics, cap: usize) -> io::Result<()> {
    let (shown, hidden) = cap_by_kind(&ds.items, cap);
    for d in shown {
        writeln!(w, "{:?}", miette::Report::new(report(ds, d)))?;
    }
    for (severity, pattern, left) in hidden {
        let what = match (severity, left) {
            (Severity::Error, 1) => "error",
            (Severity::Error, _) => "errors",
            (Severity::Warning, 1) => "warning",
            (Severity::Warning, _) => "warnings",
        };
        writeln!(
            w,
            "… and {} more {what} of this kind in {}: {pattern} (--all-diagnostics prints them all)",
            thousands(left),
            ds.file.path()
        )?;
    }
    Ok(())
}

/// `9000` as `9,000`.
fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}
