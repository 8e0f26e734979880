//! `fz lsp` end to end: the server runs as a child process and the test speaks the protocol
//! over its stdin/stdout. Every wait is for a specific response id or notification, with one
//! generous deadline per wait; nothing sleeps.

use serde_json::{json, Value};
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

const DEADLINE: Duration = Duration::from_secs(60);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

struct Client {
    child: Child,
    stdin: ChildStdin,
    rx: Receiver<Value>,
    /// Notifications received while waiting for something else.
    pending: VecDeque<Value>,
    next_id: i64,
}

impl Client {
    fn start() -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_fz"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("fz lsp starts");
        let stdin = child.stdin.take().expect("stdin");
        let mut out = BufReader::new(child.stdout.take().expect("stdout"));
        let (tx, rx) = channel();
        std::thread::spawn(move || loop {
            let mut len = None;
            loop {
                let mut line = String::new();
                if out.read_line(&mut line).unwrap_or(0) == 0 {
                    return;
                }
                let line = line.trim_end();
                if line.is_empty() {
                    break;
                }
                if let Some(n) = line.strip_prefix("Content-Length: ") {
                    len = n.parse::<usize>().ok();
                }
            }
            let mut body = vec![0; len.expect("Content-Length header")];
            if out.read_exact(&mut body).is_err() {
                return;
            }
            let msg: Value = serde_json::from_slice(&body).expect("JSON from the server");
            if tx.send(msg).is_err() {
                return;
            }
        });
        Client {
            child,
            stdin,
            rx,
            pending: VecDeque::new(),
            next_id: 1,
        }
    }

    fn send(&mut self, msg: Value) {
        let body = msg.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).expect("write to the server");
        self.stdin.flush().expect("flush");
    }

    fn recv(&mut self, what: &str, start: Instant) -> Value {
        let left = DEADLINE.checked_sub(start.elapsed()).unwrap_or_default();
        self.rx
            .recv_timeout(left)
            .unwrap_or_else(|e| panic!("no {what} from the server within {DEADLINE:?}: {e}"))
    }

    /// Send a request and wait for its response; returns `result` (or panics on `error`).
    fn request(&mut self, method: &str, params: Value) -> Value {
        let resp = self.request_raw(method, params);
        assert!(resp.get("error").is_none(), "{method}: {resp}");
        resp["result"].clone()
    }

    fn request_raw(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        let start = Instant::now();
        loop {
            let msg = self.recv(&format!("response to {method}"), start);
            if msg.get("id") == Some(&json!(id)) {
                return msg;
            }
            self.pending.push_back(msg);
        }
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// Wait for the next diagnostics published for `uri`.
    fn diagnostics(&mut self, uri: &str) -> Vec<Value> {
        let is_ours = |m: &Value| m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri;
        if let Some(k) = self.pending.iter().position(is_ours) {
            let m = self.pending.remove(k).expect("present");
            return m["params"]["diagnostics"].as_array().cloned().unwrap_or_default();
        }
        let start = Instant::now();
        loop {
            let msg = self.recv("diagnostics", start);
            if is_ours(&msg) {
                return msg["params"]["diagnostics"].as_array().cloned().unwrap_or_default();
            }
            self.pending.push_back(msg);
        }
    }

    fn open(&mut self, uri: &str, text: &str) -> Vec<Value> {
        self.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "fz", "version": 1, "text": text}}),
        );
        self.diagnostics(uri)
    }

    fn change(&mut self, uri: &str, version: i64, changes: Value) -> Vec<Value> {
        self.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": uri, "version": version}, "contentChanges": changes}),
        );
        self.diagnostics(uri)
    }

    fn shutdown(mut self) {
        self.request("shutdown", Value::Null);
        self.notify("exit", Value::Null);
        let (tx, rx) = channel();
        let mut child = self.child;
        std::thread::spawn(move || {
            let _ = tx.send(child.wait());
        });
        let status = rx.recv_timeout(DEADLINE).expect("the server exits").expect("wait");
        assert!(status.success(), "{status}");
    }
}

fn initialize() -> Client {
    let mut c = Client::start();
    let caps = c.request(
        "initialize",
        json!({"processId": null, "rootUri": null, "capabilities": {}}),
    );
    for cap in [
        "hoverProvider",
        "definitionProvider",
        "referencesProvider",
        "completionProvider",
        "renameProvider",
        "documentSymbolProvider",
        "documentFormattingProvider",
        "codeActionProvider",
    ] {
        assert!(caps["capabilities"].get(cap).is_some(), "{cap} missing: {caps}");
    }
    c.notify("initialized", json!({}));
    c
}

/// (line, character) of the `nth` occurrence of `needle` in `text` (ASCII text).
fn pos(text: &str, needle: &str, nth: usize) -> (u32, u32) {
    let at = text.match_indices(needle).nth(nth).expect("needle").0;
    let line = text[..at].matches('\n').count();
    let col = at - text[..at].rfind('\n').map_or(0, |i| i + 1);
    (line as u32, col as u32)
}

fn position(p: (u32, u32)) -> Value {
    json!({"line": p.0, "character": p.1})
}

fn range(p: (u32, u32), len: u32) -> Value {
    json!({"start": position(p), "end": position((p.0, p.1 + len))})
}

/// Apply LSP text edits (from one response) to `text`.
fn apply(text: &str, edits: &[Value]) -> String {
    let offset = |p: &Value| -> usize {
        let line = p["line"].as_u64().expect("line") as usize;
        let ch = p["character"].as_u64().expect("character") as usize;
        let start: usize = text.split_inclusive('\n').take(line).map(str::len).sum();
        start + ch
    };
    let mut spans: Vec<(usize, usize, String)> = edits
        .iter()
        .map(|e| {
            (
                offset(&e["range"]["start"]),
                offset(&e["range"]["end"]),
                e["newText"].as_str().expect("newText").to_string(),
            )
        })
        .collect();
    spans.sort_by_key(|s| std::cmp::Reverse(s.0));
    let mut out = text.to_string();
    for (s, e, t) in spans {
        out.replace_range(s..e, &t);
    }
    out
}

#[test]
fn a_session_on_the_papers_rule_file() {
    let text = std::fs::read_to_string(root().join("rules/self_tuning.fz")).expect("rules");
    let uri = "file:///work/rules/self_tuning.fz";
    let mut c = initialize();
    assert_eq!(c.open(uri, &text), Vec::<Value>::new(), "the paper's file is clean");

    // Edit the cell (PB, NM) of table u into an unknown term: a located error with its hint.
    let cell = pos(&text, "PB     | Z  NB", 0);
    let cell = (cell.0, cell.1 + "PB     | Z  ".len() as u32);
    let diags = c.change(uri, 2, json!([{"range": range(cell, 2), "text": "NX"}]));
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0]["range"], range(cell, 2));
    assert_eq!(diags[0]["severity"], 1);
    let message = diags[0]["message"].as_str().expect("message");
    assert!(message.starts_with("unknown term `NX` of output `u`"), "{message}");
    assert!(message.contains("hint: "), "{message}");
    let edited = text.replacen("PB     | Z  NB", "PB     | Z  NX", 1);

    // The quick fix replaces it with the nearest name, and the error goes away.
    let actions = c.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": uri}, "range": range(cell, 2), "context": {"diagnostics": diags}}),
    );
    let fix = &actions[0];
    assert_eq!(fix["title"], "replace `NX` with `NB`");
    assert_eq!(fix["kind"], "quickfix");
    let edits = fix["edit"]["changes"][uri].as_array().expect("edits").clone();
    let fixed = apply(&edited, &edits);
    assert_eq!(fixed, text);
    assert_eq!(c.change(uri, 3, json!([{"text": fixed}])), Vec::<Value>::new());

    // Hover on that cell: its rule in words and the term.
    let hover = c.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": uri}, "position": position(cell)}),
    );
    let md = hover["contents"]["value"].as_str().expect("markdown");
    assert!(md.contains("if de is PB and e is NM then u is NB"), "{md}");
    assert!(md.contains("**term `NB`** of output `u`"), "{md}");
    assert!(md.contains("peaks at x = -1"), "{md}");
    assert!(md.contains("used by 11 rule(s)"), "{md}");

    // Hover on a variable.
    let var = pos(&text, "alpha in", 0);
    let hover = c.request(
        "textDocument/hover",
        json!({"textDocument": {"uri": uri}, "position": position(var)}),
    );
    let md = hover["contents"]["value"].as_str().expect("markdown");
    assert!(md.contains("**output `alpha`** in [0, 1], default 0"), "{md}");

    // Go to definition: a cell of table alpha → `VB` in alpha's triangles(...).
    let vb = pos(&text, "VB VB VB\n", 0);
    let def = c.request(
        "textDocument/definition",
        json!({"textDocument": {"uri": uri}, "position": position(vb)}),
    );
    assert_eq!(def["uri"], uri);
    assert_eq!(def["range"], range(pos(&text, "VB)", 0), 2));

    // References and rename of that term cover every `VB` (they are all alpha's).
    let refs = c.request(
        "textDocument/references",
        json!({"textDocument": {"uri": uri}, "position": position(vb), "context": {"includeDeclaration": true}}),
    );
    let count = text.matches("VB").count();
    assert_eq!(refs.as_array().expect("locations").len(), count);
    let rename = c.request(
        "textDocument/rename",
        json!({"textDocument": {"uri": uri}, "position": position(vb), "newName": "HUGE"}),
    );
    let edits = rename["changes"][uri].as_array().expect("edits").clone();
    assert_eq!(edits.len(), count);
    let renamed = apply(&text, &edits);
    assert!(!renamed.contains("VB") && renamed.matches("HUGE").count() == count);
    let bad = c.request_raw(
        "textDocument/rename",
        json!({"textDocument": {"uri": uri}, "position": position(vb), "newName": "two words"}),
    );
    assert!(
        bad["error"]["message"].as_str().expect("error").contains("not a name"),
        "{bad}"
    );

    // Completion in a cell of table u offers u's terms.
    let items = c.request(
        "textDocument/completion",
        json!({"textDocument": {"uri": uri}, "position": position(cell)}),
    );
    let labels: Vec<&str> = items
        .as_array()
        .expect("items")
        .iter()
        .filter_map(|i| i["label"].as_str())
        .collect();
    assert_eq!(labels, ["NB", "NM", "NS", "Z", "PS", "PM", "PB"]);

    // Document symbols: the system, its variables and tables.
    let symbols = c.request("textDocument/documentSymbol", json!({"textDocument": {"uri": uri}}));
    assert_eq!(symbols[0]["name"], "self_tuning");
    let children: Vec<&str> = symbols[0]["children"]
        .as_array()
        .expect("children")
        .iter()
        .filter_map(|s| s["name"].as_str())
        .collect();
    assert_eq!(children, ["e", "de", "u", "alpha", "table u", "table alpha"]);

    // Formatting a formatted file changes nothing.
    let edits = c.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert_eq!(edits, json!([]));
    c.shutdown();
}

#[test]
fn formatting_a_messy_document_and_a_missing_cell_fix() {
    let uri = "file:///work/messy.fz";
    let messy = "system s { # the system\ninput e in [0,1]=triangles(lo,hi)\ninput d in [0,1]=triangles(lo,hi)\noutput u in [0,1] = triangles(a,b)\ntable u {\nd \\ e | lo hi\nlo | a\nhi | b a }\n}\n";
    let mut c = initialize();
    let diags = c.open(uri, messy);
    assert!(
        diags[0]["message"]
            .as_str()
            .expect("message")
            .starts_with("row `lo` has 1 cells"),
        "{diags:?}"
    );
    let at = pos(messy, "lo | a", 0);
    let actions = c.request(
        "textDocument/codeAction",
        json!({"textDocument": {"uri": uri}, "range": range(at, 6), "context": {"diagnostics": diags}}),
    );
    assert_eq!(actions[0]["title"], "fill the row with 1 empty cell(s) `-`");
    let edits = actions[0]["edit"]["changes"][uri].as_array().expect("edits").clone();
    let filled = apply(messy, &edits);
    assert!(filled.contains("lo | a -\n"), "{filled}");
    let diags = c.change(uri, 2, json!([{"text": filled}]));
    assert!(diags.iter().all(|d| d["severity"] != 1), "{diags:?}");

    let edits = c.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    let formatted = apply(&filled, edits.as_array().expect("edits"));
    assert_eq!(
        formatted,
        "system s { # the system\n    input e in [0, 1] = triangles(lo, hi)\n    input d in [0, 1] = triangles(lo, hi)\n    output u in [0, 1] = triangles(a, b)\n    table u {\n        d \\ e | lo hi\n        ------+------\n        lo    | a  -\n        hi    | b  a\n    }\n}\n"
    );
    c.shutdown();
}

#[test]
fn fis_and_fcl_documents_get_diagnostics() {
    let mut c = initialize();
    let fis = std::fs::read_to_string(root().join("fuzzy-dsl/tests/data/fis/tipper.fis")).expect("fis");
    let errors = |ds: &[Value]| ds.iter().filter(|d| d["severity"] == 1).count();
    assert_eq!(errors(&c.open("file:///work/tipper.fis", &fis)), 0);
    let broken = fis.replacen("NumInputs=2", "NumInputs=two", 1);
    let diags = c.change("file:///work/tipper.fis", 2, json!([{"text": broken}]));
    assert!(!diags.is_empty() && diags[0]["severity"] == 1, "{diags:?}");
    let fcl = std::fs::read_to_string(root().join("fuzzy-dsl/tests/data/fcl/tipper.fcl")).expect("fcl");
    assert_eq!(errors(&c.open("file:///work/tipper.fcl", &fcl)), 0);
    let diags = c.change(
        "file:///work/tipper.fcl",
        2,
        json!([{"text": fcl.replacen("END_VAR", "", 1)}]),
    );
    assert!(!diags.is_empty() && diags[0]["severity"] == 1, "{diags:?}");
    c.shutdown();
}

/// The mutation corpus of `tests/reference.rs` (truncations and random single-byte edits of
/// the paper's rule file), sent as edits: every one gets its diagnostics and the server keeps
/// answering.
#[test]
fn malformed_documents_never_stop_the_server() {
    let text = std::fs::read_to_string(root().join("rules/self_tuning.fz")).expect("rules");
    let uri = "file:///work/m.fz";
    let mut c = initialize();
    c.open(uri, &text);
    let mut version = 1;
    let mut send = |c: &mut Client, doc: String| {
        version += 1;
        let diags = c.change(uri, version, json!([{"text": doc}]));
        for d in &diags {
            assert!(d["range"]["start"]["line"].is_u64() && d["message"].is_string(), "{d}");
        }
    };
    for cut in (0..text.len()).step_by(7) {
        // Cut at a character boundary at or before `cut` (the file holds `≈` and `±`).
        let cut = (0..=cut).rev().find(|&i| text.is_char_boundary(i)).unwrap_or(0);
        send(&mut c, text[..cut].to_string());
    }
    let bytes = text.as_bytes();
    let mut seed = 12345u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let alphabet = b" \n\t{}[]()|\\/,=-.#0123456789abzNBPSZ\xff\x00";
    for _ in 0..3000 {
        let mut m = bytes.to_vec();
        let at = next() % m.len();
        match next() % 3 {
            0 => {
                m.remove(at);
            }
            1 => m.insert(at, alphabet[next() % alphabet.len()]),
            _ => m[at] = alphabet[next() % alphabet.len()],
        }
        send(&mut c, String::from_utf8_lossy(&m).into_owned());
    }
    // Incremental edits with ranges past the end of the text are clamped, not a crash.
    let diags = c.change(
        uri,
        10_000,
        json!([{"range": {"start": {"line": 999, "character": 5}, "end": {"line": 1000, "character": 0}}, "text": "}}"}]),
    );
    assert!(!diags.is_empty());
    // Still answering: hover, completion and formatting on the last (broken) text.
    for method in ["textDocument/hover", "textDocument/completion"] {
        let r = c.request_raw(
            method,
            json!({"textDocument": {"uri": uri}, "position": position((30, 10))}),
        );
        assert!(r.get("error").is_none(), "{r}");
    }
    let r = c.request_raw(
        "textDocument/formatting",
        json!({"textDocument": {"uri": uri}, "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert!(r.get("error").is_none(), "{r}");
    c.shutdown();
}

/// A file with the constructs added after the first server: two systems chained by a tree,
/// an expression hedge, a function term reading the inputs, rule blocks (one disabled).
const CHAINED: &str = "system sensor {
    input ambient in [0, 1] = triangles(dark, bright)
    output power in [0, 1] = triangles(low, high)
    if ambient is dark   then power is high
    if ambient is bright then power is low
}

system fan {
    input power in [0, 1]  = triangles(low, high)
    input load  in [0, 10] = triangles(light, heavy)
    output speed in [0, 100] {
        slow = constant(10)
        fast = function(\"50 + 5 * load - 20 * power * power\")
    }
    defuzzifier = weighted_average
    hedge barely = function(\"x ^ 1.3\")
    rules normal with and = product, activation = highest(2) {
        if power is barely low and load is light then speed is slow
        if power is high or load is not barely heavy then speed is fast
    }
    rules spare disabled {
        if load is heavy then speed is fast
    }
}

tree plant {
    connect sensor.power -> fan.power
}
";

const CHAINED_URI: &str = "file:///work/chained.fz";

fn errors(diags: &[Value]) -> Vec<&Value> {
    diags.iter().filter(|d| d["severity"] == 1).collect()
}

fn at(c: &mut Client, method: &str, p: (u32, u32), extra: Value) -> Value {
    let mut params = json!({"textDocument": {"uri": CHAINED_URI}, "position": position(p)});
    if let (Some(o), Some(e)) = (params.as_object_mut(), extra.as_object()) {
        o.extend(e.clone());
    }
    c.request(method, params)
}

fn labels(items: &Value) -> Vec<String> {
    items
        .as_array()
        .expect("items")
        .iter()
        .filter_map(|i| i["label"].as_str().map(str::to_string))
        .collect()
}

#[test]
fn outline_of_rule_blocks_hedges_and_trees() {
    let mut c = initialize();
    let diags = c.open(CHAINED_URI, CHAINED);
    assert!(errors(&diags).is_empty(), "{diags:?}");
    let symbols = c.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": CHAINED_URI}}),
    );
    let names = |v: &Value| -> Vec<String> {
        v.as_array()
            .expect("symbols")
            .iter()
            .map(|s| {
                format!(
                    "{} ({})",
                    s["name"].as_str().unwrap_or(""),
                    s["detail"].as_str().unwrap_or("")
                )
            })
            .collect()
    };
    assert_eq!(names(&symbols), ["sensor (system)", "fan (system)", "plant (tree)"]);
    assert_eq!(
        names(&symbols[1]["children"]),
        [
            "power (input)",
            "load (input)",
            "speed (output)",
            "barely (hedge)",
            "normal (rules)",
            "spare (disabled rules)"
        ]
    );
    // LSP symbol kinds: function 12, namespace 3, package 4, event 24.
    assert_eq!(symbols[1]["children"][3]["kind"], 12);
    assert_eq!(symbols[1]["children"][4]["kind"], 3);
    assert_eq!(
        symbols[1]["children"][4]["selectionRange"],
        range(pos(CHAINED, "normal", 0), 6)
    );
    assert_eq!(symbols[2]["kind"], 4);
    assert_eq!(names(&symbols[2]["children"]), ["sensor.power -> fan.power (connect)"]);
    assert_eq!(symbols[2]["children"][0]["kind"], 24);
    c.shutdown();
}

#[test]
fn rename_of_an_expression_hedge_renames_its_uses() {
    let mut c = initialize();
    c.open(CHAINED_URI, CHAINED);
    let refs = at(
        &mut c,
        "textDocument/references",
        pos(CHAINED, "barely heavy", 0),
        json!({"context": {"includeDeclaration": true}}),
    );
    let starts: Vec<&Value> = refs
        .as_array()
        .expect("locations")
        .iter()
        .map(|l| &l["range"])
        .collect();
    assert_eq!(
        starts,
        [
            &range(pos(CHAINED, "barely", 0), 6),
            &range(pos(CHAINED, "barely", 1), 6),
            &range(pos(CHAINED, "barely", 2), 6)
        ]
    );
    let def = at(
        &mut c,
        "textDocument/definition",
        pos(CHAINED, "barely low", 0),
        json!({}),
    );
    assert_eq!(def["range"], range(pos(CHAINED, "barely =", 0), 6));

    let rename = at(
        &mut c,
        "textDocument/rename",
        pos(CHAINED, "barely low", 0),
        json!({"newName": "slightly"}),
    );
    let edits = rename["changes"][CHAINED_URI].as_array().expect("edits").clone();
    let renamed = apply(CHAINED, &edits);
    assert_eq!(renamed, CHAINED.replace("barely", "slightly"));
    assert!(errors(&c.change(CHAINED_URI, 2, json!([{"text": renamed}]))).is_empty());

    // A built-in hedge's name is refused, with the reason.
    let bad = c.request_raw(
        "textDocument/rename",
        json!({"textDocument": {"uri": CHAINED_URI}, "position": position(pos(&renamed, "slightly", 0)), "newName": "very"}),
    );
    let message = bad["error"]["message"].as_str().expect("error");
    assert!(message.contains("`very` is already a built-in hedge"), "{message}");
    c.shutdown();
}

#[test]
fn rename_of_an_input_edits_inside_a_function_string() {
    let mut c = initialize();
    c.open(CHAINED_URI, CHAINED);
    // From its use inside the formula: the declaration, the formula, the three rules.
    let in_formula = pos(CHAINED, "load - 20", 0);
    let def = at(&mut c, "textDocument/definition", in_formula, json!({}));
    assert_eq!(def["range"], range(pos(CHAINED, "load  in", 0), 4));
    let rename = at(&mut c, "textDocument/rename", in_formula, json!({"newName": "demand"}));
    let edits = rename["changes"][CHAINED_URI].as_array().expect("edits").clone();
    assert_eq!(edits.len(), 5, "{edits:?}");
    let renamed = apply(CHAINED, &edits);
    assert_eq!(renamed, CHAINED.replace("load", "demand"));
    assert!(renamed.contains("function(\"50 + 5 * demand - 20 * power * power\")"));
    assert!(errors(&c.change(CHAINED_URI, 2, json!([{"text": renamed}]))).is_empty());

    // `power` of fan: its declaration, twice in the formula, two rules and the tree's port
    // `fan.power`; sensor's output `power` (and the port `sensor.power`) is another name.
    let p = pos(&renamed, "power * power", 0);
    let rename = c.request(
        "textDocument/rename",
        json!({"textDocument": {"uri": CHAINED_URI}, "position": position(p), "newName": "level"}),
    );
    let edits = rename["changes"][CHAINED_URI].as_array().expect("edits").clone();
    assert_eq!(edits.len(), 6, "{edits:?}");
    let renamed2 = apply(&renamed, &edits);
    assert!(
        renamed2.contains("function(\"50 + 5 * demand - 20 * level * level\")"),
        "{renamed2}"
    );
    assert!(renamed2.contains("connect sensor.power -> fan.level"), "{renamed2}");
    assert!(renamed2.contains("output power in [0, 1]"), "{renamed2}");
    assert!(errors(&c.change(CHAINED_URI, 3, json!([{"text": renamed2}]))).is_empty());

    // `x` is a formula's own variable: refused.
    let bad = c.request_raw(
        "textDocument/rename",
        json!({"textDocument": {"uri": CHAINED_URI}, "position": position(pos(&renamed2, "level *", 0)), "newName": "x"}),
    );
    assert!(
        bad["error"]["message"].as_str().expect("error").contains("`x`"),
        "{bad}"
    );
    c.shutdown();
}

#[test]
fn tree_ports_lead_to_the_systems_and_their_variables() {
    let mut c = initialize();
    c.open(CHAINED_URI, CHAINED);
    // `sensor.power`: the output of sensor; `fan.power`: the input of fan; `fan`: the system.
    let from = pos(CHAINED, "power -> fan", 0);
    let def = at(&mut c, "textDocument/definition", from, json!({}));
    assert_eq!(def["range"], range(pos(CHAINED, "power in [0, 1] =", 0), 5));
    let to = pos(CHAINED, "fan.power\n", 0);
    let def = at(&mut c, "textDocument/definition", (to.0, to.1 + 4), json!({}));
    assert_eq!(def["range"], range(pos(CHAINED, "power in [0, 1]  =", 0), 5));
    let def = at(&mut c, "textDocument/definition", to, json!({}));
    assert_eq!(def["range"], range(pos(CHAINED, "fan {", 0), 3));

    // Hover on either end says what the connection does.
    let hover = at(&mut c, "textDocument/hover", from, json!({}));
    let md = hover["contents"]["value"].as_str().expect("markdown");
    assert!(
        md.contains("**output `power`**") && md.contains("feeds `fan.power` (tree `plant`)"),
        "{md}"
    );
    let hover = at(
        &mut c,
        "textDocument/hover",
        pos(CHAINED, "power is barely", 0),
        json!({}),
    );
    let md = hover["contents"]["value"].as_str().expect("markdown");
    assert!(
        md.contains("**input `power`**") && md.contains("fed by `sensor.power` (tree `plant`)"),
        "{md}"
    );
    let hover = at(&mut c, "textDocument/hover", to, json!({}));
    let md = hover["contents"]["value"].as_str().expect("markdown");
    assert!(
        md.contains(
            "**system `fan`**: 2 input(s) (power, load), 1 output(s) (speed), 2 rule(s) (and 1 in disabled blocks)"
        ),
        "{md}"
    );
    assert!(md.contains("member of tree `plant`"), "{md}");

    // Renaming a system renames the ports naming it.
    let rename = at(
        &mut c,
        "textDocument/rename",
        pos(CHAINED, "sensor {", 0),
        json!({"newName": "eye"}),
    );
    let edits = rename["changes"][CHAINED_URI].as_array().expect("edits").clone();
    assert_eq!(apply(CHAINED, &edits), CHAINED.replace("sensor", "eye"));
    c.shutdown();
}

#[test]
fn hover_and_completion_know_hedges_and_blocks() {
    let mut c = initialize();
    c.open(CHAINED_URI, CHAINED);
    let hover = at(&mut c, "textDocument/hover", pos(CHAINED, "barely heavy", 0), json!({}));
    let md = hover["contents"]["value"].as_str().expect("markdown");
    assert!(
        md.contains("**hedge `barely`**") && md.contains("`barely(x) = x ^ 1.3`"),
        "{md}"
    );
    // 0.5 ^ 1.3 = 0.40612...
    assert!(md.contains("0.5 → 0.4061"), "{md}");
    assert!(md.contains("used in 2 condition(s)"), "{md}");

    let hover = at(&mut c, "textDocument/hover", pos(CHAINED, "normal", 0), json!({}));
    let md = hover["contents"]["value"].as_str().expect("markdown");
    assert!(md.contains("**rules `normal`** (enabled)"), "{md}");
    assert!(md.contains("with `and = product`, `activation = highest(2)`"), "{md}");
    assert!(md.contains("2 rule(s)"), "{md}");
    let hover = at(&mut c, "textDocument/hover", pos(CHAINED, "spare", 0), json!({}));
    let md = hover["contents"]["value"].as_str().expect("markdown");
    assert!(
        md.contains("(disabled: checked, never evaluated)") && md.contains("the system's operators"),
        "{md}"
    );

    // After `is` in a condition: the terms, the built-in hedges and the system's.
    let cond = pos(CHAINED, "barely low", 0);
    let items = at(&mut c, "textDocument/completion", cond, json!({}));
    assert_eq!(
        labels(&items),
        [
            "low",
            "high",
            "not",
            "very",
            "somewhat",
            "extremely",
            "seldom",
            "barely"
        ]
    );
    // After a hedge, still the terms and hedges.
    let items = at(
        &mut c,
        "textDocument/completion",
        pos(CHAINED, "heavy then", 0),
        json!({}),
    );
    assert_eq!(labels(&items)[..2], ["light", "heavy"]);
    assert!(labels(&items).contains(&"barely".to_string()));
    // A conclusion takes the built-in hedges only.
    let concl = pos(CHAINED, "slow\n", 0);
    let items = at(&mut c, "textDocument/completion", concl, json!({}));
    assert_eq!(
        labels(&items),
        ["slow", "fast", "not", "very", "somewhat", "extremely", "seldom"]
    );
    c.shutdown();
}

/// The checker's errors about the new constructs arrive at the word they are about: an
/// unknown hedge in a block's rule, an unknown name inside a formula's string, an unknown
/// variable in a tree's port.
#[test]
fn diagnostics_of_the_new_constructs_are_located() {
    let mut c = initialize();
    c.open(CHAINED_URI, CHAINED);
    let cases = [
        ("is barely low", "is barly low", "barly", "unknown hedge"),
        ("5 * load", "5 * lode", "lode", "unknown name `lode`"),
        ("-> fan.power", "-> fan.pwr", "pwr", "pwr"),
    ];
    for (version, (from, to, word, message)) in cases.into_iter().enumerate() {
        let text = CHAINED.replacen(from, to, 1);
        let diags = c.change(CHAINED_URI, version as i64 + 2, json!([{"text": text}]));
        let errs = errors(&diags);
        assert_eq!(errs.len(), 1, "{to}: {diags:?}");
        assert_eq!(
            errs[0]["range"],
            range(pos(&text, word, 0), word.len() as u32),
            "{to}: {diags:?}"
        );
        let m = errs[0]["message"].as_str().expect("message");
        assert!(m.contains(message), "{to}: {m}");
        if word == "barly" {
            // The quick fix: the nearest hedge.
            let actions = c.request(
                "textDocument/codeAction",
                json!({"textDocument": {"uri": CHAINED_URI}, "range": errs[0]["range"], "context": {"diagnostics": diags}}),
            );
            assert_eq!(actions[0]["title"], "replace `barly` with `barely`", "{actions}");
            let edits = actions[0]["edit"]["changes"][CHAINED_URI]
                .as_array()
                .expect("edits")
                .clone();
            assert_eq!(apply(&text, &edits), CHAINED);
        }
    }
    c.shutdown();
}
