//! Language-server latency on the paper's rule file: the time from a `didChange` (one table
//! cell edited, incrementally) to the `publishDiagnostics` notification built for it, which
//! is everything the server does per keystroke (apply the edit, parse, check, convert the
//! diagnostics to protocol positions). Alternates between an unknown term (one error) and
//! the original cell (no diagnostics).

use criterion::{criterion_group, criterion_main, Criterion};
use fuzzy_dsl::lsp::Server;
use lsp_server::Notification;
use serde_json::json;
use std::hint::black_box;

const URI: &str = "file:///bench/rules/self_tuning.fz";

fn change(version: i32, line: u32, col: u32, text: &str) -> Notification {
    Notification::new(
        "textDocument/didChange".into(),
        json!({
            "textDocument": {"uri": URI, "version": version},
            "contentChanges": [{
                "range": {"start": {"line": line, "character": col}, "end": {"line": line, "character": col + 2}},
                "text": text,
            }],
        }),
    )
}

fn diagnostics_after_an_edit(c: &mut Criterion) {
    let text = include_str!("../../rules/self_tuning.fz");
    let mut server = Server::default();
    let open = Notification::new(
        "textDocument/didOpen".into(),
        json!({"textDocument": {"uri": URI, "languageId": "fz", "version": 1, "text": text}}),
    );
    assert_eq!(server.notification(open).len(), 1);
    // The cell (PB, NM) of table u.
    let at = text.find("PB     | Z  NB").expect("row PB of table u");
    let line = text[..at].matches('\n').count() as u32;
    let col = (at - text[..at].rfind('\n').map_or(0, |i| i + 1) + "PB     | Z  ".len()) as u32;
    let mut version = 1;
    c.bench_function("lsp/diagnostics after a cell edit (self_tuning.fz)", |b| {
        b.iter(|| {
            version += 1;
            let term = if version % 2 == 0 { "NX" } else { "NB" };
            let out = server.notification(change(version, line, col, term));
            black_box(out)
        })
    });
}

criterion_group!(benches, diagnostics_after_an_edit);
criterion_main!(benches);
