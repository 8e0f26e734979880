//! Hostile input through the `fz` binary (issue 10): every reproducer ends with a located
//! error or a correct result, exit status 0 or 1, never a panic (101), an abort (134), a
//! signal or a hang. Large reproducers are generated here, not committed.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

/// Far above what any of these inputs needs: only a hang reaches it.
const HANG: Duration = Duration::from_secs(600);

fn scratch(name: &str) -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir.join(name)
}

fn write(name: &str, text: &[u8]) -> PathBuf {
    let path = scratch(name);
    std::fs::write(&path, text).expect("write reproducer");
    path
}

/// Run `fz` with `args` and `stdin`; fail on a hang, a signal or an exit status other than
/// 0 or 1.
fn fz(args: &[&str], stdin: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .env("NO_COLOR", "1")
        .spawn()
        .expect("fz runs");
    let mut input = child.stdin.take().expect("stdin");
    let stdin = stdin.to_vec();
    let feeder = std::thread::spawn(move || {
        // fz may stop reading early (an error in the header): a broken pipe is fine.
        let _ = input.write_all(&stdin);
    });
    // Read the pipes while waiting (a full pipe would block fz), up to HANG.
    let pid = child.id();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(child.wait_with_output());
    });
    let out = match rx.recv_timeout(HANG) {
        Ok(out) => out.expect("fz finishes"),
        Err(_) => {
            let _ = Command::new("kill").args(["-9", &pid.to_string()]).status();
            panic!("fz {args:?} hung");
        }
    };
    let _ = feeder.join();
    let code = out.status.code();
    assert!(
        matches!(code, Some(0) | Some(1)),
        "fz {args:?}: status {:?}\n{}",
        out.status,
        text(&out.stderr)
    );
    out
}

/// A report's words joined by single spaces, without miette's `│` frame: a message reads
/// the same wherever the renderer wrapped it.
fn unwrapped(report: &str) -> String {
    report
        .split_whitespace()
        .filter(|w| *w != "│")
        .collect::<Vec<_>>()
        .join(" ")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temp path")
}

/// `fz check` on `src` fails with an error whose message contains `expect` and which is
/// located at `line:col`; the output stays short however large the input.
fn check_fails(name: &str, src: &[u8], expect: &str, at: &str) {
    let path = write(name, src);
    let out = fz(&["check", path_str(&path)], b"");
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(unwrapped(&err).contains(expect), "{name}: {err}");
    assert!(err.contains(&format!("{name}:{at}")), "{name}: located at {at}: {err}");
    assert!(err.len() < 4_000, "{name}: {} bytes of diagnostics", err.len());
}

const HEAD: &str =
    "system s {\n  input e in [-1, 1] = triangles(NB, Z, PB)\n  output u in [-1, 1] = triangles(NB, Z, PB)\n";

fn rule_file(condition: &str) -> Vec<u8> {
    format!("{HEAD}  if {condition} then u is Z\n}}\n").into_bytes()
}

// ---- item 1: diagnostics at any column ------------------------------------------------

#[test]
fn diagnostics_at_huge_columns() {
    let src = format!("{HEAD}{}%\n}}\n", " ".repeat(65_530));
    check_fails("col.fz", src.as_bytes(), "found `%`", "4:65531");
    let name = "x".repeat(1 << 20);
    check_fails(
        "ident.fz",
        &rule_file(&format!("e is {name}")),
        "unknown term `xxx",
        "4:11",
    );
    let far = format!("{HEAD}{}if e is {name} then u is Z\n}}\n", " ".repeat(70_000));
    check_fails("far_ident.fz", far.as_bytes(), "unknown term", "4:70009");
    let number = "9".repeat(1 << 20);
    let src = format!("{HEAD}  input x in [0, {number}] = triangles(a, b)\n}}\n");
    check_fails("number.fz", src.as_bytes(), "not a finite number", "4:18");
    let nots = rule_file(&format!("{}e is NB", "not ".repeat(100_000)));
    check_fails("nots.fz", &nots, "nests deeper than the limit of 64 levels", "4:262");
}

/// Found by `cli_mutations`: `fz show` padded names with `{:width$}`, which panics for
/// widths of 65,536 and more.
#[test]
fn show_prints_names_longer_than_any_format_width() {
    let name = "t".repeat(70_000);
    let src = format!(
        "system s {{\n  input e in [0, 1] {{ {name} = triangle(0, 0, 1)\n a = triangle(0, 1, 1) }}\n  input d in [0, 1] = triangles(N, P)\n  output u in [-1, 1] = triangles(NB, Z, PB)\n  table u {{\n d \\ e | {name} a\n N | Z NB\n P | PB Z\n }}\n}}\n"
    );
    let path = write("names.fz", src.as_bytes());
    let out = fz(&["show", path_str(&path)], b"");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains(&format!("d \\ e | {name} a")),
        "the table's header"
    );
}

#[test]
fn long_lines_in_fis_and_fcl_are_located() {
    let fis = format!("[System]\nName='s'\n{}%\n", " ".repeat(70_000));
    let path = write("long.fis", fis.as_bytes());
    let out = fz(&["check", path_str(&path)], b"");
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).len() < 20_000);
    let fcl = format!("FUNCTION_BLOCK f\n{}%\nEND_FUNCTION_BLOCK\n", " ".repeat(70_000));
    let path = write("long.fcl", fcl.as_bytes());
    let out = fz(&["check", path_str(&path)], b"");
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("long.fcl:2:70001"), "{}", text(&out.stderr));
}

// ---- item 2: nesting ------------------------------------------------------------------

#[test]
fn deep_nesting_is_a_located_error() {
    let deep = rule_file(&format!("{}e is NB{}", "(".repeat(5_000), ")".repeat(5_000)));
    check_fails("parens.fz", &deep, "nests deeper than the limit of 64 levels", "4:70");
    let not_paren = rule_file(&format!("{}e is NB{}", "not (".repeat(3_500), ")".repeat(3_500)));
    check_fails("not_paren.fz", &not_paren, "limit of 64 levels", "4:166");
    let at_limit = rule_file(&format!("{}e is NB{}", "(".repeat(64), ")".repeat(64)));
    let path = write("at_limit.fz", &at_limit);
    let out = fz(&["eval", path_str(&path), "--at", "e=-1"], b"");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let fcl = format!(
        "FUNCTION_BLOCK f\nVAR_INPUT e : REAL; END_VAR\nVAR_OUTPUT u : REAL; END_VAR\nFUZZIFY e\n TERM a := (0, 0) (1, 1);\nEND_FUZZIFY\nDEFUZZIFY u\n TERM b := (0, 0) (1, 1);\n METHOD : COG;\nEND_DEFUZZIFY\nRULEBLOCK r\n RULE 1 : IF {}e IS a{} THEN u IS b;\nEND_RULEBLOCK\nEND_FUNCTION_BLOCK\n",
        "NOT (".repeat(3_500),
        ")".repeat(3_500)
    );
    check_fails("deep.fcl", fcl.as_bytes(), "limit of 64 levels", "12:174");
}

/// A function term's formula nesting 5,000 levels deep, or chaining 100,000 operations, is
/// one located error through the CLI renderer (in `.fz` and in FLL), not a stack overflow.
#[test]
fn deep_formulas_are_located_errors() {
    let fz_file = |formula: &str| {
        format!(
            "system s {{\n  input e in [0, 1] = triangles(lo, hi)\n  output u in [-1, 1] {{\n    f = function(\"{formula}\")\n  }}\n  defuzzifier = weighted_average\n  if e is hi then u is f\n}}\n"
        )
        .into_bytes()
    };
    let deep = format!("{}e{}", "(".repeat(5_000), ")".repeat(5_000));
    check_fails(
        "deep_formula.fz",
        &fz_file(&deep),
        "the expression nests more than 64 levels deep",
        "4:83",
    );
    let long = vec!["e"; 100_000].join(" + ");
    check_fails("long_formula.fz", &fz_file(&long), "1024", "4:");
    let fll = format!(
        "Engine: s\nInputVariable: e\n  range: 0 1\n  term: hi Ramp 0 1\nOutputVariable: u\n  range: -1 1\n  defuzzifier: WeightedAverage\n  term: f Function {}\nRuleBlock:\n  rule: if e is hi then u is f\n",
        "~".repeat(3_000) + "e"
    );
    check_fails(
        "deep_formula.fll",
        fll.as_bytes(),
        "nests more than 64 levels deep",
        "8:",
    );
}

// ---- item 3: large files --------------------------------------------------------------

#[test]
fn ten_thousand_triangles_print_a_capped_report() {
    let names: Vec<String> = (0..10_000).map(|i| format!("t{i}")).collect();
    let src = format!(
        "system s {{\n  input e in [0, 1] = triangles({})\n  output u in [-1, 1] = triangles(NB, Z, PB)\n  if e is t0 then u is Z\n}}\n",
        names.join(", ")
    );
    let path = write("tri.fz", src.as_bytes());
    let out = fz(&["check", path_str(&path)], b"");
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        unwrapped(&err).contains("… and 9,989 more warnings of this kind in"),
        "{}",
        &err[err.len().saturating_sub(2000)..]
    );
    // 10 of t1.., the output's NB and PB, and the line counting the rest.
    assert_eq!(err.matches("is not used by any rule").count(), 13);
    let all = fz(&["check", "--all-diagnostics", path_str(&path)], b"");
    assert_eq!(text(&all.stderr).matches("is not used by any rule").count(), 10_001);
}

#[test]
fn hundred_thousand_points_check_and_evaluate() {
    let pts: Vec<String> = (0..100_000)
        .map(|i| format!("{}, {}", i as f64 / 100_000.0, i % 2))
        .collect();
    let src = format!(
        "system s {{\n  input e in [0, 1] {{ a = points({}) }}\n  output u in [-1, 1] = triangles(NB, Z, PB)\n  if e is a then u is PB\n}}\n",
        pts.join(", ")
    );
    let path = write("points.fz", src.as_bytes());
    let out = fz(&["eval", path_str(&path), "--at", "e=0.000015"], b"");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    // e = 0.000015 lies halfway up the segment (0.00001, 1) → (0.00002, 0): membership 0.5.
    let row = text(&out.stdout).lines().nth(1).map(str::to_string).expect("a row");
    let u: f64 = row.split(',').nth(1).expect("u").parse().expect("number");
    assert!(u > 0.0 && u < 1.0, "{row}");
}

#[test]
fn hundred_thousand_fcl_rules_check() {
    // Two inputs of 400 and 250 terms: 100,000 different rules.
    let terms = |prefix: &str, n: usize| -> String {
        (0..n)
            .map(|k| format!(" TERM {prefix}{k} := ({}, 0) ({}, 1) ({}, 0);\n", k, k + 1, k + 2))
            .collect()
    };
    let mut fcl = format!(
        "FUNCTION_BLOCK f\nVAR_INPUT a : REAL; b : REAL; END_VAR\nVAR_OUTPUT u : REAL; END_VAR\nFUZZIFY a\n RANGE := (0 .. 401);\n{}END_FUZZIFY\nFUZZIFY b\n RANGE := (0 .. 251);\n{}END_FUZZIFY\nDEFUZZIFY u\n RANGE := (0 .. 1);\n TERM c := (0, 0) (1, 1);\n METHOD : COG;\n DEFAULT := 0;\nEND_DEFUZZIFY\nRULEBLOCK r\n",
        terms("a", 400),
        terms("b", 250)
    );
    for i in 0..100_000 {
        fcl.push_str(&format!(
            " RULE {i} : IF a IS a{} AND b IS b{} THEN u IS c;\n",
            i / 250,
            i % 250
        ));
    }
    fcl.push_str("END_RULEBLOCK\nEND_FUNCTION_BLOCK\n");
    let path = write("rules.fcl", fcl.as_bytes());
    let out = fz(&["eval", path_str(&path), "--at", "a=1.5,b=2"], b"");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).starts_with("a,b,u\n1.5,2,"), "{}", text(&out.stdout));
}

// ---- item 4: derived numbers ----------------------------------------------------------

#[test]
fn universes_whose_numbers_overflow_are_refused() {
    let src = "system s {\n  input x in [-1e308, 1e308] = triangles(a, b)\n  output u in [-1, 1] = triangles(NB, Z, PB)\n  if x is a then u is Z\n}\n";
    check_fails("wide.fz", src.as_bytes(), "beyond the limit of ±1e100", "2:15");
    let plot = scratch("plots");
    let path = write("wide2.fz", src.as_bytes());
    let out = fz(&["plot", path_str(&path), "--out", path_str(&plot)], b"");
    assert_eq!(out.status.code(), Some(1));
}

// ---- item 5: what is read -------------------------------------------------------------

#[test]
fn only_regular_files_under_the_limit_are_read() {
    let out = fz(&["check", "/dev/zero"], b"");
    assert_eq!(out.status.code(), Some(1));
    assert!(
        unwrapped(&text(&out.stderr)).contains("not a regular file"),
        "{}",
        text(&out.stderr)
    );
    let link = scratch("zero.fz");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink("/dev/zero", &link).expect("symlink");
    let out = fz(&["show", path_str(&link)], b"");
    assert!(
        unwrapped(&text(&out.stderr)).contains("not a regular file"),
        "{}",
        text(&out.stderr)
    );
    let fifo = scratch("fifo.fz");
    let _ = std::fs::remove_file(&fifo);
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs");
    assert!(made.success());
    let out = fz(&["check", path_str(&fifo)], b"");
    assert!(
        unwrapped(&text(&out.stderr)).contains("not a regular file"),
        "{}",
        text(&out.stderr)
    );
    let big = write("big.fz", &vec![b' '; 9 << 20]);
    let out = fz(&["check", path_str(&big)], b"");
    assert!(
        unwrapped(&text(&out.stderr)).contains("larger than the limit of 8 MiB"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn rule_and_term_limits_are_checked_before_building() {
    let rules = "  if e is NB then u is Z\n".repeat(100_001);
    let src = format!("{HEAD}{rules}}}\n");
    check_fails(
        "rules.fz",
        src.as_bytes(),
        "has 100001 rules, more than the limit of 100000",
        "1:8",
    );
    let names: Vec<String> = (0..20_001).map(|i| format!("t{i}")).collect();
    let src = format!(
        "system s {{\n  input e in [0, 1] = triangles({})\n  output u in [-1, 1] = triangles(NB, Z, PB)\n  if e is t0 then u is Z\n}}\n",
        names.join(", ")
    );
    check_fails(
        "terms.fz",
        src.as_bytes(),
        "`e` has 20001 terms, more than the limit of 20000",
        "2:9",
    );
}

/// A system at the rule limit (316 × 316 = 99,856 rules, a 4.4 MB file) is checked with a
/// bounded peak: under 1 GB of resident memory for every `fz` this test
/// binary has run so far (`getrusage(RUSAGE_CHILDREN)` is the maximum over all of them).
/// Measured: 296 MB (≈3 KB per rule, two thirds of it pest's token queue).
#[test]
fn a_file_at_the_rule_limit_stays_under_a_gigabyte() {
    let n = 316;
    let names: Vec<String> = (0..n).map(|i| format!("t{i}")).collect();
    let terms = names.join(", ");
    let mut src = format!(
        "system s {{\n  input e in [-1, 1] = triangles({terms})\n  input de in [-1, 1] = triangles({terms})\n  output u in [-1, 1] = triangles({terms})\n"
    );
    for i in 0..n {
        for j in 0..n {
            src.push_str(&format!("  if e is t{i} and de is t{j} then u is t{}\n", (i + j) % n));
        }
    }
    src.push_str("}\n");
    let path = write("rule_limit.fz", src.as_bytes());
    let out = fz(&["check", path_str(&path)], b"");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    // SAFETY: `getrusage` fills the struct it is given; a zeroed `rusage` is a valid value.
    let peak_kb = unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        assert_eq!(libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage), 0);
        usage.ru_maxrss
    };
    assert!(
        peak_kb > 0 && peak_kb < 1_000_000,
        "peak resident set of a child: {peak_kb} kB"
    );
}

// ---- item 6: the CSV input of `fz eval` -----------------------------------------------

fn eval(args: &[&str], stdin: &[u8]) -> (Option<i32>, String, String) {
    let mut all = vec!["eval", "rules/self_tuning.fz"];
    all.extend_from_slice(args);
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let rules = format!("{root}/rules/self_tuning.fz");
    all[1] = &rules;
    let out = fz(&all, stdin);
    (out.status.code(), text(&out.stdout), text(&out.stderr))
}

#[test]
fn csv_errors_are_located_and_write_nothing() {
    let (code, out, err) = eval(&[], b"e,de\n0.1,0.2\n0.5,\xff\n");
    assert_eq!((code, out.as_str()), (Some(1), ""), "{err}");
    assert!(
        unwrapped(&err).contains("line 3, column `de`: not valid UTF-8"),
        "{err}"
    );
    let (code, out, err) = eval(&[], b"e,de,e\n1,2,3\n");
    assert_eq!((code, out.as_str()), (Some(1), ""));
    assert!(
        unwrapped(&err).contains("line 1, column `e`: the header names this column twice"),
        "{err}"
    );
    let (code, out, err) = eval(&[], b"e,de\n0.1,0.2\n0.3\n");
    assert_eq!((code, out.as_str()), (Some(1), ""));
    assert!(err.contains("line 3"), "{err}");
    let (code, _, err) = eval(&["--at", "e=1,e=2,de=0"], b"");
    assert_eq!(code, Some(1));
    assert!(unwrapped(&err).contains("--at gives input `e` twice"), "{err}");
}

#[test]
fn csv_from_a_file_argument() {
    let input = write("in.csv", b"de,e\n0.1,0.2\n");
    let (code, out, err) = eval(&[path_str(&input)], b"");
    assert_eq!(code, Some(0), "{err}");
    assert!(out.starts_with("e,de,u,alpha\n0.2,0.1,"), "{out}");
    let (_, from_stdin, _) = eval(&["-"], b"de,e\n0.1,0.2\n");
    assert_eq!(from_stdin, out);
}

// ---- item 9: a .fis file with several errors -------------------------------------------

/// Every error of a `.fis` file at once: two import errors (an unknown MF type, a rule
/// naming a term that does not exist), and an import error with a checker error (a bad
/// MF line and an empty range), each located.
#[test]
fn every_error_of_a_fis_file_is_reported() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/load_fis");
    let cases: [(&str, &[(&str, &str)]); 2] = [
        (
            "repro_two_errors.fis",
            &[("18:13", "`gaussmff` is not supported"), ("40:3", "has no term 7")],
        ),
        (
            "repro_import_and_check_errors.fis",
            &[
                ("26:24", "`trapmf` takes 4 parameters, got 3"),
                ("31:7", "the universe of `tip` is empty"),
            ],
        ),
    ];
    for (name, errors) in cases {
        let src = std::fs::read(corpus.join(name)).expect("corpus file");
        let path = write(name, &src);
        let out = fz(&["check", path_str(&path)], b"");
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(&format!("{} error(s)", errors.len())), "{name}: {err}");
        for (at, words) in errors {
            assert!(err.contains(&format!("{name}:{at}")), "{name}: nothing at {at}: {err}");
            assert!(unwrapped(&err).contains(words), "{name}: `{words}` not in {err}");
        }
    }
}

// ---- found by fuzzing: prints that nest deeper than their source -----------------------

/// `not not … A` is printed without parentheses (the print of a file at the nesting limit
/// reads back); an FCL export whose parenthesised `AND`s would pass the limit is refused
/// with a clear error instead of writing a file no importer reads.
#[test]
fn converted_conditions_stay_within_the_nesting_limit() {
    let nots = rule_file(&format!("{}e is NB", "not ".repeat(60)));
    let path = write("nots.fz", &nots);
    for target in ["nots_out.fz", "nots_out.fcl", "nots_out.fis"] {
        let out_path = scratch(target);
        let out = fz(&["convert", path_str(&path), path_str(&out_path)], b"");
        let err = text(&out.stderr);
        if target.ends_with(".fis") {
            // MATLAB's rule lines have no `not` of a condition: refused, never a panic.
            assert_eq!(out.status.code(), Some(1), "{err}");
            continue;
        }
        assert_eq!(out.status.code(), Some(0), "{target}: {err}");
        let back = fz(&["check", path_str(&out_path)], b"");
        assert_eq!(back.status.code(), Some(0), "{target}: {}", text(&back.stderr));
    }
    // Each level is one `(` in .fz and two in FCL (`(… AND (…))`).
    let mut cond = "e is NB".to_string();
    for _ in 0..40 {
        cond = format!("(e is Z or e is PB and {cond})");
    }
    let path = write("alternating.fz", &rule_file(&cond));
    let check = fz(&["check", path_str(&path)], b"");
    assert_eq!(check.status.code(), Some(0), "{}", text(&check.stderr));
    let out = fz(
        &["convert", path_str(&path), path_str(&scratch("alternating.fcl"))],
        b"",
    );
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        unwrapped(&err).contains("nests deeper than the limit of 64 levels"),
        "{err}"
    );
    assert!(!scratch("alternating.fcl").exists());
}
