//! `fz lsp`: the language server, over stdin/stdout.
//!
//! The protocol layer is `lsp-server` (the JSON-RPC transport rust-analyzer uses) with
//! `lsp-types`; everything the server knows about a document is in [`analysis`], in byte
//! offsets, and this module converts to and from the protocol's UTF-16 positions. Documents
//! are synchronised incrementally and re-analysed on every change (parse and check take well
//! under a millisecond for a typical file; see `benches/lsp.rs`), and their diagnostics
//! published at once.

pub mod analysis;

use analysis::{Analysis, Edit};
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types as lt;
use lsp_types::notification::Notification as _;
use lsp_types::request::Request as _;
use std::collections::HashMap;

/// Serve the protocol on stdin/stdout until the client says `exit`.
pub fn run_stdio() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let (connection, io_threads) = Connection::stdio();
    let caps = serde_json::to_value(capabilities())?;
    connection.initialize(caps)?;
    Server::default().serve(&connection)?;
    drop(connection);
    io_threads.join()?;
    Ok(())
}

/// What the server offers.
pub fn capabilities() -> lt::ServerCapabilities {
    lt::ServerCapabilities {
        text_document_sync: Some(lt::TextDocumentSyncCapability::Kind(
            lt::TextDocumentSyncKind::INCREMENTAL,
        )),
        hover_provider: Some(lt::HoverProviderCapability::Simple(true)),
        definition_provider: Some(lt::OneOf::Left(true)),
        references_provider: Some(lt::OneOf::Left(true)),
        completion_provider: Some(lt::CompletionOptions {
            trigger_characters: Some(vec![" ".into(), "|".into(), "(".into()]),
            ..Default::default()
        }),
        rename_provider: Some(lt::OneOf::Left(true)),
        document_symbol_provider: Some(lt::OneOf::Left(true)),
        document_formatting_provider: Some(lt::OneOf::Left(true)),
        code_action_provider: Some(lt::CodeActionProviderCapability::Simple(true)),
        ..Default::default()
    }
}

/// The open documents.
#[derive(Default)]
pub struct Server {
    docs: HashMap<String, Doc>,
}

/// One open document: its text, analysis and line index.
pub struct Doc {
    uri: lt::Uri,
    analysis: Analysis,
    lines: LineIndex,
}

impl Doc {
    /// Analyse `text` as the document at `uri`.
    pub fn new(uri: lt::Uri, text: String) -> Self {
        let analysis = Analysis::new(uri.path().as_str(), &text);
        let lines = LineIndex::new(&text);
        Doc { uri, analysis, lines }
    }

    /// Like [`Doc::new`], keeping the names of the document's previous analysis while the
    /// new text does not parse.
    pub fn after(uri: lt::Uri, text: String, before: Option<Analysis>) -> Self {
        let analysis = Analysis::after(uri.path().as_str(), &text, before);
        let lines = LineIndex::new(&text);
        Doc { uri, analysis, lines }
    }

    /// The diagnostics as the protocol sends them.
    pub fn diagnostics(&self) -> Vec<lt::Diagnostic> {
        self.analysis
            .diagnostics
            .iter()
            .map(|d| lt::Diagnostic {
                range: self.lines.range(&self.analysis.text, d.span),
                severity: Some(match d.severity {
                    crate::Severity::Error => lt::DiagnosticSeverity::ERROR,
                    crate::Severity::Warning => lt::DiagnosticSeverity::WARNING,
                }),
                source: Some("fz".into()),
                message: match (&d.label, &d.hint) {
                    (_, Some(h)) => format!("{}\nhint: {h}", d.message),
                    _ => d.message.clone(),
                },
                ..Default::default()
            })
            .collect()
    }

    fn offset(&self, p: lt::Position) -> usize {
        self.lines.offset(&self.analysis.text, p)
    }

    fn range(&self, s: crate::model::Span) -> lt::Range {
        self.lines.range(&self.analysis.text, s)
    }

    fn text_edits(&self, edits: Vec<Edit>) -> Vec<lt::TextEdit> {
        edits
            .into_iter()
            .map(|e| lt::TextEdit {
                range: self.range(e.span),
                new_text: e.text,
            })
            .collect()
    }

    fn workspace_edit(&self, edits: Vec<Edit>) -> lt::WorkspaceEdit {
        lt::WorkspaceEdit {
            changes: Some(HashMap::from([(self.uri.clone(), self.text_edits(edits))])),
            ..Default::default()
        }
    }
}

/// Apply one change from `didChange` (a range replaced, or the whole text).
fn apply(text: &mut String, change: lt::TextDocumentContentChangeEvent) {
    match change.range {
        None => *text = change.text,
        Some(r) => {
            let lines = LineIndex::new(text);
            let (s, e) = (lines.offset(text, r.start), lines.offset(text, r.end));
            text.replace_range(s..e.max(s), &change.text);
        }
    }
}

type Handled = Result<serde_json::Value, (ErrorCode, String)>;

impl Server {
    /// Answer requests and follow notifications until `shutdown` and `exit`.
    pub fn serve(&mut self, c: &Connection) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        for msg in &c.receiver {
            match msg {
                Message::Request(req) => {
                    if c.handle_shutdown(&req)? {
                        return Ok(());
                    }
                    let id = req.id.clone();
                    let resp = match self.request(req) {
                        Ok(v) => Response::new_ok(id, v),
                        Err((code, m)) => Response::new_err(id, code as i32, m),
                    };
                    c.sender.send(Message::Response(resp))?;
                }
                Message::Notification(n) => {
                    for out in self.notification(n) {
                        c.sender.send(Message::Notification(out))?;
                    }
                }
                Message::Response(_) => {}
            }
        }
        Ok(())
    }

    /// Follow a notification; returns the notifications to send back (diagnostics).
    pub fn notification(&mut self, n: Notification) -> Vec<Notification> {
        use lt::notification as nt;
        let uri = match n.method.as_str() {
            nt::DidOpenTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<lt::DidOpenTextDocumentParams>(n.params) else {
                    return Vec::new();
                };
                let key = p.text_document.uri.as_str().to_string();
                self.docs
                    .insert(key.clone(), Doc::new(p.text_document.uri, p.text_document.text));
                key
            }
            nt::DidChangeTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<lt::DidChangeTextDocumentParams>(n.params) else {
                    return Vec::new();
                };
                let key = p.text_document.uri.as_str().to_string();
                let Some(doc) = self.docs.get(&key) else {
                    return Vec::new();
                };
                let mut text = doc.analysis.text.clone();
                for change in p.content_changes {
                    apply(&mut text, change);
                }
                let before = self.docs.remove(&key).map(|d| d.analysis);
                self.docs
                    .insert(key.clone(), Doc::after(p.text_document.uri, text, before));
                key
            }
            nt::DidCloseTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<lt::DidCloseTextDocumentParams>(n.params) {
                    self.docs.remove(p.text_document.uri.as_str());
                }
                return Vec::new();
            }
            _ => return Vec::new(),
        };
        let doc = &self.docs[&uri];
        let params = lt::PublishDiagnosticsParams {
            uri: doc.uri.clone(),
            diagnostics: doc.diagnostics(),
            version: None,
        };
        vec![Notification::new(nt::PublishDiagnostics::METHOD.to_string(), params)]
    }

    fn doc(&self, uri: &lt::Uri) -> Result<&Doc, (ErrorCode, String)> {
        self.docs
            .get(uri.as_str())
            .ok_or((ErrorCode::InvalidParams, format!("{} is not open", uri.as_str())))
    }

    /// Answer one request.
    pub fn request(&mut self, req: Request) -> Handled {
        use lt::request as rq;
        fn params<P: serde::de::DeserializeOwned>(req: Request) -> Result<P, (ErrorCode, String)> {
            serde_json::from_value(req.params).map_err(|e| (ErrorCode::InvalidParams, e.to_string()))
        }
        fn json<T: serde::Serialize>(v: T) -> Handled {
            serde_json::to_value(v).map_err(|e| (ErrorCode::InternalError, e.to_string()))
        }
        match req.method.as_str() {
            rq::HoverRequest::METHOD => {
                let p: lt::HoverParams = params(req)?;
                let doc = self.doc(&p.text_document_position_params.text_document.uri)?;
                let at = doc.offset(p.text_document_position_params.position);
                json(doc.analysis.hover(at).map(|(text, span)| lt::Hover {
                    contents: lt::HoverContents::Markup(lt::MarkupContent {
                        kind: lt::MarkupKind::Markdown,
                        value: text,
                    }),
                    range: Some(doc.range(span)),
                }))
            }
            rq::GotoDefinition::METHOD => {
                let p: lt::GotoDefinitionParams = params(req)?;
                let doc = self.doc(&p.text_document_position_params.text_document.uri)?;
                let at = doc.offset(p.text_document_position_params.position);
                json(doc.analysis.definition(at).map(|s| {
                    lt::GotoDefinitionResponse::Scalar(lt::Location {
                        uri: doc.uri.clone(),
                        range: doc.range(s),
                    })
                }))
            }
            rq::References::METHOD => {
                let p: lt::ReferenceParams = params(req)?;
                let doc = self.doc(&p.text_document_position.text_document.uri)?;
                let at = doc.offset(p.text_document_position.position);
                let spans = doc.analysis.references(at, p.context.include_declaration);
                json(
                    spans
                        .into_iter()
                        .map(|s| lt::Location {
                            uri: doc.uri.clone(),
                            range: doc.range(s),
                        })
                        .collect::<Vec<_>>(),
                )
            }
            rq::Completion::METHOD => {
                let p: lt::CompletionParams = params(req)?;
                let doc = self.doc(&p.text_document_position.text_document.uri)?;
                let at = doc.offset(p.text_document_position.position);
                let items: Vec<lt::CompletionItem> = doc
                    .analysis
                    .completions(at)
                    .into_iter()
                    .map(|c| lt::CompletionItem {
                        label: c.label,
                        detail: Some(c.detail),
                        ..Default::default()
                    })
                    .collect();
                json(lt::CompletionResponse::Array(items))
            }
            rq::Rename::METHOD => {
                let p: lt::RenameParams = params(req)?;
                let doc = self.doc(&p.text_document_position.text_document.uri)?;
                let at = doc.offset(p.text_document_position.position);
                let edits = doc
                    .analysis
                    .rename(at, &p.new_name)
                    .map_err(|m| (ErrorCode::InvalidParams, m))?;
                json(doc.workspace_edit(edits))
            }
            rq::DocumentSymbolRequest::METHOD => {
                let p: lt::DocumentSymbolParams = params(req)?;
                let doc = self.doc(&p.text_document.uri)?;
                let symbols: Vec<lt::DocumentSymbol> =
                    doc.analysis.outline().iter().map(|o| document_symbol(doc, o)).collect();
                json(lt::DocumentSymbolResponse::Nested(symbols))
            }
            rq::Formatting::METHOD => {
                let p: lt::DocumentFormattingParams = params(req)?;
                let doc = self.doc(&p.text_document.uri)?;
                let text = &doc.analysis.text;
                if doc.analysis.tree.is_none() {
                    return json(None::<Vec<lt::TextEdit>>);
                }
                let formatted = crate::fmt::format_source(doc.uri.as_str(), text)
                    .map_err(|d| (ErrorCode::RequestFailed, d.message))?;
                let edits = if &formatted == text {
                    Vec::new()
                } else {
                    vec![Edit {
                        span: crate::model::Span::new(0, text.len()),
                        text: formatted,
                    }]
                };
                json(doc.text_edits(edits))
            }
            rq::CodeActionRequest::METHOD => {
                let p: lt::CodeActionParams = params(req)?;
                let doc = self.doc(&p.text_document.uri)?;
                let span = crate::model::Span::new(doc.offset(p.range.start), doc.offset(p.range.end));
                let actions: Vec<lt::CodeActionOrCommand> = doc
                    .analysis
                    .fixes(span)
                    .into_iter()
                    .map(|f| {
                        lt::CodeActionOrCommand::CodeAction(lt::CodeAction {
                            title: f.title,
                            kind: Some(lt::CodeActionKind::QUICKFIX),
                            edit: Some(doc.workspace_edit(f.edits)),
                            is_preferred: Some(true),
                            ..Default::default()
                        })
                    })
                    .collect();
                json(actions)
            }
            other => Err((ErrorCode::MethodNotFound, format!("`{other}` is not supported"))),
        }
    }
}

fn document_symbol(doc: &Doc, o: &analysis::Outline) -> lt::DocumentSymbol {
    let kind = match o.kind {
        "system" => lt::SymbolKind::MODULE,
        "input" | "output" => lt::SymbolKind::VARIABLE,
        "term" => lt::SymbolKind::ENUM_MEMBER,
        "rules" | "disabled rules" => lt::SymbolKind::NAMESPACE,
        "hedge" => lt::SymbolKind::FUNCTION,
        "tree" => lt::SymbolKind::PACKAGE,
        "connect" => lt::SymbolKind::EVENT,
        _ => lt::SymbolKind::STRUCT,
    };
    #[allow(deprecated)] // `deprecated` is a required field of the struct
    lt::DocumentSymbol {
        name: o.name.clone(),
        detail: Some(o.kind.to_string()),
        kind,
        tags: None,
        deprecated: None,
        range: doc.range(o.span),
        selection_range: doc.range(o.name_span),
        children: Some(o.children.iter().map(|c| document_symbol(doc, c)).collect()),
    }
}

/// Byte offsets ↔ protocol positions (line, UTF-16 column).
pub struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    /// The line starts of `text`.
    pub fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }

    /// The position of byte `at` of `text`.
    pub fn position(&self, text: &str, at: usize) -> lt::Position {
        let at = floor_char_boundary(text, at);
        let line = self.starts.partition_point(|&s| s <= at).saturating_sub(1);
        let col = text[self.starts[line]..at].encode_utf16().count();
        lt::Position::new(line as u32, col as u32)
    }

    /// The byte offset of `p` in `text` (clamped to the line and the text).
    pub fn offset(&self, text: &str, p: lt::Position) -> usize {
        let Some(&start) = self.starts.get(p.line as usize) else {
            return text.len();
        };
        let end = self.starts.get(p.line as usize + 1).map_or(text.len(), |&e| e - 1);
        let mut units = 0;
        for (i, c) in text[start..end].char_indices() {
            if units >= p.character as usize {
                return start + i;
            }
            units += c.len_utf16();
        }
        end
    }

    /// The range of `span` in `text`.
    pub fn range(&self, text: &str, span: crate::model::Span) -> lt::Range {
        lt::Range::new(self.position(text, span.start), self.position(text, span.end))
    }
}

fn floor_char_boundary(text: &str, at: usize) -> usize {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}
