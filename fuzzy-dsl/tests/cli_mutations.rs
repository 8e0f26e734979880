//! Mutation tests of the diagnostics path through the `fz` binary (issue 10): the panics
//! the mutation fuzzer found were in the CLI's renderer, which library tests do not reach.
//!
//! Each case mutates a real file (deterministically: a fixed-seed xorshift generator) with
//! the edits that broke us — long runs of spaces, deep nesting, stray bytes, huge numbers,
//! deleted and duplicated lines — and runs `fz check`, `fz show` and `fz eval` on it. Every run
//! exits 0 or 1 (never 101, 134 or a signal); a failed `check` names the file and a
//! `line:col` location for each error.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Cases per seed file.
const CASES: usize = 40;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// One mutation of `src`.
fn mutate(src: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut out = src.to_vec();
    let at = rng.below(out.len() + 1);
    let insert = |out: &mut Vec<u8>, bytes: &[u8]| {
        out.splice(at..at, bytes.iter().copied());
    };
    match rng.below(10) {
        0 => insert(&mut out, &vec![b' '; 66_000 + rng.below(10_000)]),
        1 => insert(&mut out, "(".repeat(70 + rng.below(5_000)).as_bytes()),
        2 => insert(&mut out, "not ".repeat(70 + rng.below(5_000)).as_bytes()),
        3 => insert(
            &mut out,
            &[b"%", b"}", b"{", b"\xff", b"\0", b"|", b"\\"][rng.below(7)][..],
        ),
        4 => insert(
            &mut out,
            [&b"1e999"[..], b"-1e308", b"NaN", b"0/0", b"1e-320"][rng.below(5)],
        ),
        5 => insert(&mut out, "x".repeat(70_000).as_bytes()),
        6 => {
            let end = (at + 1 + rng.below(200)).min(out.len());
            out.drain(at.min(end)..end);
        }
        7 => out.truncate(at),
        8 => {
            // Duplicate a line.
            let start = out[..at].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            let end = out[at..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(out.len(), |i| at + i + 1);
            let line = out[start..end].to_vec();
            out.splice(end..end, line);
        }
        _ => {
            // Flip one byte.
            if let Some(b) = out.get_mut(at) {
                *b = (rng.next() & 0xff) as u8;
            }
        }
    }
    out
}

/// The byte ranges of the expressions in `src`: the strings of `.fz`'s `function("...")` and
/// the rest of the line after FLL's `Function`.
fn expression_spans(src: &[u8]) -> Vec<(usize, usize)> {
    let text = String::from_utf8_lossy(src);
    let mut spans = Vec::new();
    for (marker, end) in [("function(\"", '"'), (" Function ", '\n')] {
        for (at, _) in text.match_indices(marker) {
            let start = at + marker.len();
            let len = text[start..].find(end).unwrap_or(text.len() - start);
            spans.push((start, start + len));
        }
    }
    spans
}

/// One edit inside one of the expressions of `src` (unchanged if it has none): an inserted
/// operator, bracket, name, quote or huge number, a deleted byte, or the file cut inside it.
fn mutate_expression(src: &[u8], rng: &mut Rng) -> Vec<u8> {
    let spans = expression_spans(src);
    let mut out = src.to_vec();
    if spans.is_empty() {
        return out;
    }
    let (start, end) = spans[rng.below(spans.len())];
    let at = start + rng.below(end - start + 1);
    const INSERTS: [&str; 12] = [
        "(", ")", "^", "^^", "1e999", "/0", "nosuch", "\"", "\\", "sqrt(-1)", "é", "max(1,",
    ];
    match rng.below(4) {
        0 => out.truncate(at),
        1 if at < end => {
            out.remove(at);
        }
        _ => {
            out.splice(at..at, INSERTS[rng.below(INSERTS.len())].bytes());
        }
    }
    out
}

fn fz(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("fz runs")
}

fn exits_cleanly(out: &Output, what: &str) {
    assert!(
        matches!(out.status.code(), Some(0) | Some(1)),
        "{what}: {:?}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Whether `stderr` points into `path` at a `path:line:col` location.
fn located(stderr: &str, path: &str) -> bool {
    let prefix = format!("{path}:");
    stderr.match_indices(&prefix).any(|(at, _)| {
        let rest = &stderr[at + prefix.len()..];
        let line = rest.bytes().take_while(u8::is_ascii_digit).count();
        let col = rest[line..]
            .strip_prefix(':')
            .map_or(0, |r| r.bytes().take_while(u8::is_ascii_digit).count());
        line > 0 && col > 0
    })
}

fn run_mutations(seed_file: &str, ext: &str, seed: u64, eval_at: &str) {
    let failed_checks = run_mutations_n(seed_file, ext, seed, eval_at, None, CASES, mutate);
    assert!(
        failed_checks > CASES / 4,
        "the mutations break most files: {failed_checks}"
    );
}

/// [`run_mutations`] with `cases` cases made by `mutator`, evaluating `system` (`fz eval
/// --system`) if given; the number of cases whose `fz check` failed.
fn run_mutations_n(
    seed_file: &str,
    ext: &str,
    seed: u64,
    eval_at: &str,
    system: Option<&str>,
    cases: usize,
    mutator: fn(&[u8], &mut Rng) -> Vec<u8>,
) -> usize {
    let src = std::fs::read(root().join(seed_file)).expect("seed file");
    let dir =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-mutations-{}-{seed}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let mut rng = Rng(seed);
    let mut failed_checks = 0;
    for case in 0..cases {
        let mut text = mutator(&src, &mut rng);
        if rng.below(3) == 0 {
            text = mutator(&text, &mut rng);
        }
        let path = dir.join(format!("case{case}.{ext}"));
        std::fs::write(&path, &text).expect("write case");
        let p = path.to_str().expect("UTF-8 path");
        let what = format!("{seed_file} case {case} ({})", path.display());
        let check = fz(&["check", p]);
        exits_cleanly(&check, &what);
        let stderr = String::from_utf8_lossy(&check.stderr);
        if check.status.code() == Some(1) {
            failed_checks += 1;
            assert!(stderr.contains(&format!("{p}: ")), "{what}: a summary line\n{stderr}");
            assert!(located(&stderr, p), "{what}: located\n{stderr}");
            assert!(stderr.len() < 200_000, "{what}: {} bytes of diagnostics", stderr.len());
        }
        exits_cleanly(&fz(&["show", p]), &what);
        let mut eval = vec!["eval", p, "--at", eval_at];
        if let Some(name) = system {
            eval.extend(["--system", name]);
        }
        exits_cleanly(&fz(&eval), &what);
    }
    failed_checks
}

#[test]
fn mutated_fz_files() {
    run_mutations("rules/self_tuning.fz", "fz", 0x9e37_79b9_7f4a_7c15, "e=0.1,de=-0.2");
}

#[test]
fn mutated_function_terms() {
    run_mutations("tests/fixtures/functions.fz", "fz", 0x5851_f42d_4c95_7f2d, "a=3,b=-0.5");
    run_mutations(
        "fuzzy-dsl/tests/data/fuzzylite/function_terms.fll",
        "fll",
        0x1405_7b7e_f767_814f,
        "a=3,b=-0.5",
    );
}

#[test]
fn mutated_fis_files() {
    run_mutations(
        "fuzzy-dsl/tests/data/fis/tipper.fis",
        "fis",
        0x2545_f491_4f6c_dd1d,
        "service=3,food=7",
    );
}

/// fuzzylite's `.fis` types `tsukamoto` and `hybrid`.
#[test]
fn mutated_fuzzylite_fis_types() {
    run_mutations(
        "fuzzy-dsl/tests/data/fis/valve_tsukamoto.fis",
        "fis",
        0x6a09_e667_f3bc_c908,
        "level=4,inflow=2",
    );
    run_mutations(
        "fuzzy-dsl/tests/data/fis/tipper_hybrid.fis",
        "fis",
        0xbb67_ae85_84ca_a73b,
        "service=3,food=7",
    );
}

/// Rule blocks (`rules NAME [disabled] with ... { ... }`, FLL's several `RuleBlock`s).
#[test]
fn mutated_rule_blocks() {
    run_mutations(
        "fuzzy-dsl/tests/data/blocks/rule_blocks.fz",
        "fz",
        0x3c6e_f372_fe94_f82b,
        "speed=80,gap=10",
    );
    run_mutations(
        "fuzzy-dsl/tests/data/fuzzylite/rule_blocks.fll",
        "fll",
        0xa54f_f53a_5f1d_36f1,
        "speed=80,gap=10",
    );
}

#[test]
fn mutated_fcl_files() {
    run_mutations(
        "fuzzy-dsl/tests/data/fcl/tipper.fcl",
        "fcl",
        0x1234_5678_9abc_def1,
        "service=3,food=7",
    );
}

/// Cases per file of [`mutated_vocabulary_fixtures`].
const VOCABULARY_CASES: usize = 24;

/// Every regression fixture of the language's vocabulary (issue 11: the `.fz` fixtures of
/// `tests/fixtures`, fuzzylite's constructs in `fuzzy-dsl/tests/data/fuzzylite`): mutated
/// and truncated, each gets a clean exit and located errors from `check`, `show` and `eval`
/// (of its first system, or tree, at the middle of each input's universe). Files with
/// expressions (`function("...")`, FLL's `Function`) get as many cases again that edit inside
/// an expression.
#[test]
fn mutated_vocabulary_fixtures() {
    let mut files = Vec::new();
    for dir in ["tests/fixtures", "fuzzy-dsl/tests/data/fuzzylite"] {
        let mut in_dir: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
            .expect("fixture directory")
            .map(|e| e.expect("directory entry").path())
            .filter(|p| {
                matches!(
                    p.extension().and_then(|e| e.to_str()),
                    Some("fz" | "fll" | "fcl" | "fis")
                )
            })
            .collect();
        in_dir.sort();
        files.extend(in_dir);
    }
    assert!(files.len() > 30, "the fixtures: {files:?}");
    let (mut failed_checks, mut with_expressions) = (0, 0);
    for (i, path) in files.iter().enumerate() {
        let rel = path
            .strip_prefix(root())
            .expect("under the root")
            .to_str()
            .expect("UTF-8 path");
        let bytes = std::fs::read(path).expect("fixture");
        let (model, _) = fuzzy_dsl::interop::load_path(rel, &bytes, Default::default())
            .unwrap_or_else(|e| panic!("{rel} loads: {e:?}"));
        let (name, inputs): (String, Vec<(String, f64)>) = match model.trees.first() {
            Some(t) => (
                t.name.clone(),
                t.inputs
                    .iter()
                    .map(|i| (i.name.clone(), 0.5 * (i.universe.lo + i.universe.hi)))
                    .collect(),
            ),
            None => {
                let s = &model.systems[0];
                (
                    s.name.clone(),
                    s.inputs
                        .iter()
                        .map(|v| (v.name.clone(), 0.5 * (v.universe.lo + v.universe.hi)))
                        .collect(),
                )
            }
        };
        let at: Vec<String> = inputs.iter().map(|(n, x)| format!("{n}={x}")).collect();
        let ext = path.extension().and_then(|e| e.to_str()).expect("an extension");
        let seed = 0x9e37_79b9_7f4a_7c15u64.wrapping_mul(i as u64 + 1) | 1;
        let at = at.join(",");
        failed_checks += run_mutations_n(rel, ext, seed, &at, Some(&name), VOCABULARY_CASES, mutate);
        if !expression_spans(&bytes).is_empty() {
            with_expressions += 1;
            run_mutations_n(
                rel,
                ext,
                seed ^ 0xff,
                &at,
                Some(&name),
                VOCABULARY_CASES,
                mutate_expression,
            );
        }
    }
    assert!(with_expressions >= 5, "fixtures with expressions: {with_expressions}");
    let cases = files.len() * VOCABULARY_CASES;
    eprintln!(
        "{} files ({with_expressions} with expressions), {cases} cases, {failed_checks} failed checks",
        files.len()
    );
    assert!(
        failed_checks > cases / 4,
        "the mutations break most files: {failed_checks} of {cases}"
    );
}
