//! The `fz` binary end to end.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn fz(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(args)
        .current_dir(root())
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
        .expect("write stdin");
    child.wait_with_output().expect("fz finishes")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `fz eval rules/self_tuning.fz` on the reference inputs reproduces every reference output
/// to 1e-9 (the reference: numpy trapezoid rule on 1,000,001 points, see tests/data).
#[test]
fn eval_matches_reference_csv() {
    let reference = std::fs::read_to_string(root().join("tests/data/self_tuning_grid.csv")).expect("reference");
    let rows: Vec<Vec<f64>> = reference
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|f| f.parse().expect("number")).collect())
        .collect();
    let input: String = std::iter::once("e,de".to_string())
        .chain(rows.iter().map(|r| format!("{},{}", r[0], r[1])))
        .collect::<Vec<_>>()
        .join("\n");
    let out = fz(&["eval", "rules/self_tuning.fz"], &input);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let mut lines = stdout.lines();
    assert_eq!(lines.next(), Some("e,de,u,alpha"));
    let got: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().expect("number")).collect())
        .collect();
    assert_eq!(got.len(), rows.len());
    for (g, r) in got.iter().zip(&rows) {
        assert_eq!((g[0], g[1]), (r[0], r[1]), "inputs echoed exactly");
        assert!(
            (g[2] - r[2]).abs() < 1e-9,
            "fz eval rules/self_tuning.fz: u at ({}, {}) = {}, expected {} (tests/data/self_tuning_grid.csv); this file is the paper's Tables 1 and 2 as printed, and the reference is computed from the printed tables, so an edited table fails here by design (README: Editing rules and reviewing the change)",
            r[0],
            r[1],
            g[2],
            r[2]
        );
        assert!(
            (g[3] - r[3]).abs() < 1e-9,
            "fz eval rules/self_tuning.fz: alpha at ({}, {}) = {}, expected {} (tests/data/self_tuning_grid.csv); this file is the paper's Tables 1 and 2 as printed, and the reference is computed from the printed tables, so an edited table fails here by design (README: Editing rules and reviewing the change)",
            r[0],
            r[1],
            g[3],
            r[3]
        );
    }
}

#[test]
fn eval_at_one_point_and_column_order() {
    let a = fz(&["eval", "rules/self_tuning.fz", "--at", "de=-0.5,e=0.3"], "");
    assert!(a.status.success(), "{}", text(&a.stderr));
    let b = fz(&["eval", "rules/self_tuning.fz"], "de,e\n-0.5,0.3\n");
    assert!(b.status.success(), "{}", text(&b.stderr));
    assert_eq!(text(&a.stdout), text(&b.stdout));
    let line = text(&a.stdout).lines().nth(1).map(str::to_string).unwrap_or_default();
    assert!(line.starts_with("0.3,-0.5,"), "{line}");
}

#[test]
fn eval_prints_round_trip_precision_and_nan_defaults() {
    let out = fz(
        &["eval", "rules/self_tuning.fz"],
        "e,de\n0.123456789012345,0.1\nNaN,0\n",
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    let rows: Vec<&str> = stdout.lines().collect();
    let u: f64 = rows[1].split(',').nth(2).and_then(|f| f.parse().ok()).expect("u");
    assert!(rows[1].starts_with("0.123456789012345,"));
    assert!(u.to_string().len() > 10, "full precision: {u}");
    assert_eq!(rows[2], "NaN,0,0,0", "NaN input gives every output its default");
}

#[test]
fn eval_rejects_bad_csv() {
    let out = fz(&["eval", "rules/self_tuning.fz"], "e,x\n1,2\n");
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("line 1, column `x`: not an input"),
        "{}",
        text(&out.stderr)
    );
    let out = fz(&["eval", "rules/self_tuning.fz"], "e,de\n1,abc\n");
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("line 2, column `de`: `abc` is not a number"),
        "{}",
        text(&out.stderr)
    );
    let out = fz(&["eval", "rules/self_tuning.fz", "--at", "e=1"], "");
    assert!(
        text(&out.stderr).contains("no value for input `de`"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn check_exit_codes_and_located_messages() {
    let ok = fz(&["check", "rules/self_tuning.fz"], "");
    assert_eq!(ok.status.code(), Some(0), "{}", text(&ok.stderr));
    let warn = fz(&["check", "tests/broken/warning_unused_term.fz"], "");
    assert_eq!(warn.status.code(), Some(0), "warnings do not fail");
    let bad = fz(
        &["check", "rules/self_tuning.fz", "tests/broken/table_missing_cell.fz"],
        "",
    );
    assert_eq!(bad.status.code(), Some(1));
    let err = text(&bad.stderr);
    assert!(err.contains("tests/broken/table_missing_cell.fz:8:21"), "{err}");
    assert!(err.contains("row `Z` has 2 cells"), "{err}");
    assert!(err.contains("1 cell missing here"), "{err}");
    let missing = fz(&["check", "no/such/file.fz"], "");
    assert_eq!(missing.status.code(), Some(1));
    assert!(text(&missing.stderr).contains("cannot read no/such/file.fz"));
}

#[test]
fn show_prints_tables_as_grids() {
    let out = fz(&["show", "rules/self_tuning.fz"], "");
    assert!(out.status.success());
    let s = text(&out.stdout);
    assert!(s.contains("        de \\ e | NB NM NS Z  PS PM PB\n"), "{s}");
    assert!(s.contains("        PM     | PB Z  NM NM NM NM NB\n"), "{s}");
}

/// A unique scratch directory under the system's temp dir.
fn scratch(name: &str) -> PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// `fz convert` to .fis and .fcl, then `fz eval` on the converted files gives exactly the
/// outputs of the original.
#[test]
fn convert_round_trips_through_fis_and_fcl() {
    let dir = scratch("convert");
    let points = "e,de\n0.3,-0.5\n-1.2,0.7\n0.05,0.95\n1,1\n";
    let original = fz(&["eval", "rules/self_tuning.fz"], points);
    assert!(original.status.success(), "{}", text(&original.stderr));
    for ext in ["fis", "fcl", "fll", "fz"] {
        let target = dir.join(format!("self_tuning.{ext}"));
        let target = target.to_str().expect("utf-8 path");
        let conv = fz(&["convert", "rules/self_tuning.fz", target], "");
        assert!(conv.status.success(), "{ext}: {}", text(&conv.stderr));
        let again = fz(&["eval", target], points);
        assert!(again.status.success(), "{ext}: {}", text(&again.stderr));
        assert_eq!(text(&again.stdout), text(&original.stdout), "{ext} changes the outputs");
    }
    let bad = fz(
        &[
            "convert",
            "rules/self_tuning.fz",
            dir.join("x.txt").to_str().expect("path"),
        ],
        "",
    );
    assert_eq!(bad.status.code(), Some(1));
    // The message wraps where the path makes it long: compare its words.
    let err = text(&bad.stderr);
    let words: Vec<&str> = err.split_whitespace().filter(|w| *w != "│").collect();
    assert!(
        words.join(" ").contains("is not a .fz, .fis, .fcl or .fll file"),
        "{err}"
    );
}

/// Export refuses what the target cannot express, with a message.
#[test]
fn convert_refuses_what_the_target_cannot_express() {
    let dir = scratch("refuse");
    let src = dir.join("bounded.fz");
    std::fs::write(
        &src,
        "system s {\n input e in [0, 1] = triangles(a, b)\n output u in [0, 1] = triangles(x, y)\n aggregation = bounded_sum\n if e is a then u is x\n if e is b then u is y\n}\n",
    )
    .expect("write");
    let out = dir.join("bounded.fis");
    let r = fz(
        &["convert", src.to_str().expect("path"), out.to_str().expect("path")],
        "",
    );
    assert_eq!(r.status.code(), Some(1));
    assert!(
        text(&r.stderr).to_lowercase().contains("bounded"),
        "{}",
        text(&r.stderr)
    );
    assert!(!out.exists(), "nothing is written on a refusal");
}

/// `.fis` and `.fcl` files work in every command; `--native-sampling` switches a .fis to
/// MATLAB's 101-point centroid, which differs slightly from the exact one (the comparison
/// with MATLAB's published numbers is in `tests/fis.rs`).
#[test]
fn fis_and_fcl_files_in_every_command() {
    for file in [
        "fuzzy-dsl/tests/data/fis/tipper.fis",
        "fuzzy-dsl/tests/data/fcl/tipper.fcl",
    ] {
        let check = fz(&["check", file], "");
        assert_eq!(check.status.code(), Some(0), "{file}: {}", text(&check.stderr));
        let show = fz(&["show", file], "");
        assert!(
            show.status.success() && text(&show.stdout).contains("system "),
            "{file}"
        );
    }
    let exact = fz(
        &[
            "eval",
            "fuzzy-dsl/tests/data/fis/tipper.fis",
            "--at",
            "service=3,food=8",
        ],
        "",
    );
    let native = fz(
        &[
            "--native-sampling",
            "eval",
            "fuzzy-dsl/tests/data/fis/tipper.fis",
            "--at",
            "service=3,food=8",
        ],
        "",
    );
    assert!(exact.status.success() && native.status.success());
    let value = |o: &Output| -> f64 {
        text(&o.stdout)
            .lines()
            .nth(1)
            .and_then(|l| l.split(',').nth(2))
            .and_then(|v| v.parse().ok())
            .expect("tip")
    };
    let (a, b) = (value(&exact), value(&native));
    assert!(a != b && (a - b).abs() < 0.5, "exact {a} vs 101-point {b}");
    assert!((5.0..25.0).contains(&a));
}

/// A broken .fis gets the same located diagnostics, pointing at the .fis text.
#[test]
fn broken_fis_is_located() {
    let dir = scratch("brokenfis");
    let good = std::fs::read_to_string(root().join("fuzzy-dsl/tests/data/fis/tipper.fis")).expect("fixture");
    let bad = good.replacen("'trapmf',[0 0 1 3]", "'trapmf',[3 0 1 0]", 1);
    assert_ne!(good, bad, "the fixture has the term to break");
    let path = dir.join("broken.fis");
    std::fs::write(&path, &bad).expect("write");
    let r = fz(&["check", path.to_str().expect("path")], "");
    assert_eq!(r.status.code(), Some(1));
    let err = text(&r.stderr);
    let line = bad.lines().position(|l| l.contains("[3 0 1 0]")).expect("line") + 1;
    assert!(err.contains(&format!("broken.fis:{line}:")), "{err}");
    assert!(err.contains("out of order"), "{err}");
}

/// Every broken `.fis` of `tests/broken/fis/` through `fz check`: exit status 1 with a located
/// error (0 with a located warning for `warning_*`), the caret under the text.
#[test]
fn broken_fis_files_through_the_cli() {
    let dir = root().join("tests/broken/fis");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).expect("tests/broken/fis") {
        let path = entry.expect("entry").path();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        let rel = format!("tests/broken/fis/{name}");
        let r = fz(&["check", &rel], "");
        let err = text(&r.stderr);
        let want = if name.starts_with("warning_") { 0 } else { 1 };
        assert_eq!(r.status.code(), Some(want), "{name}: {err}");
        assert!(
            err.contains(&format!("{rel}:")) && (err.contains('^') || err.contains('─')),
            "{name}: {err}"
        );
        seen += 1;
    }
    assert!(seen >= 5, "{seen} files");
}
