//! `fz fmt`: on every `.fz` file of the repository, on generated files and on the mutation
//! corpus, formatting is idempotent, keeps every comment in order and keeps the model
//! (spans aside); a file that does not check keeps its errors. The CLI's `--check`, stdin
//! and in-place modes.

use fuzzy_dsl::fmt::{comments, format_source};
use proptest::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every `.fz` file under the repository (not `target/`), sorted.
fn repo_fz_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries.flatten() {
            let p = e.path();
            let name = e.file_name();
            if p.is_dir() && name != "target" && name != ".git" && name != "node_modules" {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "fz") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(&root(), &mut out);
    out.sort();
    out
}

/// The model with every span zeroed, as text; or the error messages (without locations).
fn meaning(text: &str) -> String {
    match fuzzy_dsl::load("f.fz", text) {
        Ok((m, w)) => {
            let mut m = m.clone();
            let zero = fuzzy_dsl::model::Span::default();
            for s in &mut m.systems {
                s.span = zero;
                for v in s.inputs.iter_mut().chain(s.outputs.iter_mut().map(|o| &mut o.var)) {
                    v.span = zero;
                    v.terms.iter_mut().for_each(|t| t.span = zero);
                }
                s.rules.iter_mut().for_each(|r| r.span = zero);
                s.tables.iter_mut().for_each(|t| t.span = zero);
                s.blocks.iter_mut().for_each(|b| b.span = zero);
                s.norms
                    .iter_mut()
                    .chain(s.hedges.iter_mut())
                    .for_each(|f| f.span = zero);
            }
            for t in &mut m.trees {
                t.span = zero;
                t.connections.iter_mut().for_each(|c| c.span = zero);
            }
            let warnings: Vec<&str> = w.items.iter().map(|d| d.message.as_str()).collect();
            format!("{m:?}\nwarnings: {warnings:?}")
        }
        Err(e) => {
            let mut messages: Vec<&str> = e.items.iter().map(|d| d.message.as_str()).collect();
            messages.sort_unstable();
            format!("errors: {messages:?}")
        }
    }
}

/// The three properties, for a text that parses.
fn assert_formats_faithfully(name: &str, text: &str) {
    let once = format_source(name, text).unwrap_or_else(|e| panic!("{name}: {}", e.message));
    let twice = format_source(name, &once).unwrap_or_else(|e| panic!("{name} formatted: {}\n{once}", e.message));
    assert_eq!(once, twice, "{name}: formatting is not idempotent");
    assert_eq!(
        comments(text),
        comments(&once),
        "{name}: comments lost or reordered:\n{once}"
    );
    assert_eq!(meaning(text), meaning(&once), "{name}: the meaning changed:\n{once}");
}

#[test]
fn every_repo_file_formats_faithfully() {
    // The fuzzing corpus holds deliberately malformed seeds; it is replayed by its own test.
    let files: Vec<_> = repo_fz_files()
        .into_iter()
        .filter(|p| !p.to_string_lossy().replace('\\', "/").contains("/fuzz/corpus/"))
        .collect();
    assert!(files.len() >= 60, "found only {} .fz files", files.len());
    let mut formatted = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap_or_default();
        let name = f.display().to_string();
        if fuzzy_dsl::fmt::format_source(&name, &text).is_ok() {
            assert_formats_faithfully(&name, &text);
            formatted += 1;
        }
    }
    // Only the deliberate syntax errors of tests/broken and fuzzy/tests/ui do not parse.
    assert!(formatted + 7 >= files.len(), "{formatted} of {} formatted", files.len());
}

/// The files CI checks with `fz fmt --check` are formatted.
#[test]
fn the_repositorys_rule_files_are_formatted() {
    for f in formatted_files() {
        let text = std::fs::read_to_string(&f).expect("readable");
        let out = format_source("f.fz", &text).expect("parses");
        assert!(
            out == text,
            "{} is not formatted: run `fz fmt {}`",
            f.display(),
            f.display()
        );
    }
}

/// The rule files of the repository that are kept formatted: all but the deliberately
/// broken fixtures (their diagnostics snapshots point at their lines as written) and the
/// editor grammar's test files (their `^` markers point at columns). `.ci/run` checks the
/// same set with `fz fmt --check`.
fn formatted_files() -> Vec<PathBuf> {
    repo_fz_files()
        .into_iter()
        .filter(|p| {
            let s = p.to_string_lossy().replace('\\', "/");
            !["/tests/broken/", "/tests/ui/", "/editors/tests/", "/fuzz/corpus/"]
                .iter()
                .any(|d| s.contains(d))
        })
        .collect()
}

/// The corpus `tests/reference.rs` throws at the checker: every truncation of the paper's
/// rule file and random single-byte edits (every 20th truncation and the first 400 edits,
/// to keep debug-build test time down). Formatting never panics, and whatever
/// parses formats faithfully.
#[test]
fn mutation_corpus_formats_faithfully_or_is_refused() {
    let src = std::fs::read_to_string(root().join("rules/self_tuning.fz")).expect("rules");
    let bytes = src.as_bytes();
    let try_one = |b: &[u8]| {
        if let Ok(text) = std::str::from_utf8(b) {
            if format_source("m.fz", text).is_ok() {
                assert_formats_faithfully("m.fz", text);
            }
        }
    };
    for cut in (0..bytes.len()).step_by(20) {
        try_one(&bytes[..cut]);
    }
    for m in mutations(bytes, 400) {
        try_one(&m);
    }
}

/// The random single-byte edits of `tests/reference.rs` (same generator, seed and alphabet).
pub fn mutations(bytes: &[u8], n: usize) -> Vec<Vec<u8>> {
    let mut seed = 12345u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let alphabet = b" \n\t{}[]()|\\/,=-.#0123456789abzNBPSZ\xff\x00";
    (0..n)
        .map(|_| {
            let mut m = bytes.to_vec();
            let at = next() % m.len();
            match next() % 3 {
                0 => {
                    m.remove(at);
                }
                1 => m.insert(at, alphabet[next() % alphabet.len()]),
                _ => m[at] = alphabet[next() % alphabet.len()],
            }
            m
        })
        .collect()
}

// ---- generated files ------------------------------------------------------------------

/// Pieces of a generated file: tokens, and the layout between them.
#[derive(Debug, Clone)]
enum Gap {
    Space,
    Spaces(usize),
    Newline,
    BlankLine,
    Comment(u8),
}

fn gap() -> impl Strategy<Value = Gap> {
    prop_oneof![
        6 => Just(Gap::Space),
        1 => (2usize..5).prop_map(Gap::Spaces),
        2 => Just(Gap::Newline),
        1 => Just(Gap::BlankLine),
        1 => any::<u8>().prop_map(Gap::Comment),
    ]
}

fn number() -> impl Strategy<Value = (f64, String)> {
    prop_oneof![
        (0u32..=10).prop_map(|k| (f64::from(k) / 10.0, format!("{}", f64::from(k) / 10.0))),
        (0u32..=10).prop_map(|k| (f64::from(k) / 10.0, format!("{:.3}", f64::from(k) / 10.0))),
        (1u32..=4).prop_map(|k| (f64::from(k) / 4.0, format!("{k}/4"))),
        (1u32..=4).prop_map(|k| (f64::from(k) / 4.0, format!("{}e-2", k * 25))),
        Just((0.5, ".5".to_string())),
    ]
}

fn cond(depth: u32) -> BoxedStrategy<String> {
    let leaf = (0usize..2, 0usize..3, any::<bool>())
        .prop_map(|(v, t, neg)| {
            format!(
                "{} is {}{}",
                ["x", "y"][v],
                if neg { "not " } else { "" },
                ["lo", "mid", "hi"][t]
            )
        })
        .boxed();
    if depth == 0 {
        return leaf;
    }
    prop_oneof![
        3 => leaf,
        1 => (cond(depth - 1), cond(depth - 1)).prop_map(|(a, b)| format!("{a} and {b}")),
        1 => (cond(depth - 1), cond(depth - 1)).prop_map(|(a, b)| format!("({a} or {b})")),
        1 => cond(depth - 1).prop_map(|a| format!("not ({a})")),
    ]
    .boxed()
}

/// A generated system: two inputs, one output, settings, a table and rules, in words,
/// with a layout gap after each word.
fn words() -> impl Strategy<Value = Vec<String>> {
    let explicit = prop::collection::vec((number(), number(), number()), 3).prop_map(|ts| {
        let mut w: Vec<String> = vec!["{".into()];
        for (name, ((a, sa), (b, sb), (c, sc))) in ["lo", "mid", "hi"].iter().zip(ts) {
            let mut v = [(a, sa), (b, sb), (c, sc)];
            v.sort_by(|p, q| p.0.total_cmp(&q.0));
            w.extend([name.to_string(), "=".into(), "triangle(".into()]);
            w.extend([
                format!("{},", v[0].1),
                format!("{},", v[1].1),
                v[2].1.clone(),
                ")".into(),
            ]);
        }
        w.push("}".into());
        w
    });
    let triangles = Just(vec![
        "=".to_string(),
        "triangles(lo,".into(),
        "mid,".into(),
        "hi)".into(),
    ]);
    let terms = prop_oneof![triangles, explicit];
    let cells = prop::collection::vec(prop::option::of(0usize..2), 9);
    let rules = prop::collection::vec((cond(2), 0usize..2, prop::option::of(number())), 0..4);
    let settings = prop::collection::vec((0usize..3, any::<bool>()), 0..3);
    (terms.clone(), terms, cells, rules, settings, any::<bool>()).prop_map(|(tx, ty, cells, rules, settings, pipes)| {
        let mut w: Vec<String> = "system s {".split(' ').map(String::from).collect();
        w.extend(["input", "x", "in", "[0,", "1]"].map(String::from));
        w.extend(tx);
        w.extend(["input", "y", "in", "[0,", "1]"].map(String::from));
        w.extend(ty);
        w.extend(
            [
                "output",
                "u",
                "in",
                "[0,",
                "1]",
                "default",
                "0",
                "=",
                "triangles(a,",
                "b)",
            ]
            .map(String::from),
        );
        for (k, alt) in settings {
            let (key, a, b) = [
                ("and", "min", "product"),
                ("or", "max", "probor"),
                ("aggregation", "max", "sum"),
            ][k];
            w.extend([key, "=", if alt { a } else { b }].map(String::from));
        }
        // The table: each row is one word (a line break ends a row, so no gaps inside).
        w.extend(["table", "u", "{\n"].map(String::from));
        let sep = if pipes { " | " } else { "  " };
        w.push(format!("y\\x{sep}lo mid hi\n"));
        for (r, row) in ["lo", "mid", "hi"].iter().enumerate() {
            let cs: Vec<&str> = cells[3 * r..3 * r + 3]
                .iter()
                .map(|c| c.map_or("-", |i| ["a", "b"][i]))
                .collect();
            w.push(format!("{row}{sep}{}\n", cs.join(" ")));
        }
        w.push("}".into());
        for (c, t, weight) in rules {
            w.push(format!("if {c} then u is {}", ["a", "b"][t]));
            if let Some((_, s)) = weight {
                w.push(format!("with {s}"));
            }
        }
        w.push("}".into());
        w
    })
}

fn render(words: &[String], gaps: &[Gap]) -> String {
    let mut out = String::new();
    for (i, w) in words.iter().enumerate() {
        out.push_str(w);
        if w.ends_with('\n') {
            continue; // inside a table: the row's own line break
        }
        match gaps.get(i).unwrap_or(&Gap::Space) {
            Gap::Space => out.push(' '),
            Gap::Spaces(n) => out.push_str(&" ".repeat(*n)),
            Gap::Newline => out.push('\n'),
            Gap::BlankLine => out.push_str("\n\n"),
            Gap::Comment(k) => out.push_str(&format!(" # note {k}\n")),
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn generated_files_format_faithfully(w in words(), gaps in prop::collection::vec(gap(), 200)) {
        let text = render(&w, &gaps);
        prop_assume!(format_source("g.fz", &text).is_ok());
        assert_formats_faithfully("g.fz", &text);
    }
}

// ---- the command ----------------------------------------------------------------------

fn fz(args: &[&str], dir: &Path, stdin: &str) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .env("NO_COLOR", "1")
        .spawn()
        .expect("fz runs");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(stdin.as_bytes())
        .expect("stdin");
    child.wait_with_output().expect("fz finishes")
}

const MESSY: &str = "system s { # the system\ninput e in [0,1]=triangles(lo,hi)\noutput u in [0,1] = triangles(a,b)\nif e is lo then u is a\nif e is hi then u is b with .5 }\n";
const TIDY: &str = "system s { # the system\n    input e in [0, 1] = triangles(lo, hi)\n    output u in [0, 1] = triangles(a, b)\n    if e is lo then u is a\n    if e is hi then u is b with 0.5\n}\n";

#[test]
fn check_mode_prints_a_diff_and_fails_then_formatting_in_place_fixes_it() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-fmt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    std::fs::write(dir.join("a.fz"), MESSY).expect("write");
    std::fs::write(dir.join("b.fz"), TIDY).expect("write");

    let out = fz(&["fmt", "--check", "a.fz", "b.fz"], &dir, "");
    assert_eq!(out.status.code(), Some(1));
    let diff = String::from_utf8_lossy(&out.stdout);
    assert!(diff.starts_with("--- a.fz\n+++ a.fz (formatted)\n"), "{diff}");
    assert!(diff.contains("-if e is hi then u is b with .5 }\n"), "{diff}");
    assert!(diff.contains("+    if e is hi then u is b with 0.5\n"), "{diff}");
    assert!(!diff.contains("b.fz"), "b.fz is formatted: {diff}");

    let out = fz(&["fmt", "a.fz"], &dir, "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_to_string(dir.join("a.fz")).expect("read"), TIDY);
    let out = fz(&["fmt", "--check", "a.fz", "b.fz"], &dir, "");
    assert_eq!(out.status.code(), Some(0));
    assert!(out.stdout.is_empty());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn stdin_to_stdout_and_a_syntax_error() {
    let out = fz(&["fmt"], &root(), MESSY);
    assert!(out.status.success());
    assert_eq!(String::from_utf8_lossy(&out.stdout), TIDY);

    let out = fz(&["fmt", "-"], &root(), "system s { input e }");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("expected a universe `in [lo, hi]`"), "{err}");
    assert!(err.contains("<stdin>:1:20"), "{err}");
    assert!(out.stdout.is_empty());
}
