//! `fz diff` (issue 13): the README's edit of one cell of Table 1 is named (table, row,
//! column, rule) and its max |Δ| equals an independent dense evaluation with `fz eval` to
//! 1e-9; a pure reformatting (comments, spacing, reordered tables and rules) is "no
//! behaviour change" with exit status 0.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

fn fz(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("fz runs");
    child.stdin.take().unwrap().write_all(stdin.as_bytes()).unwrap();
    child.wait_with_output().unwrap()
}

fn temp(name: &str, text: &str) -> String {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-diff-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn paper() -> String {
    std::fs::read_to_string(root().join("rules/self_tuning.fz")).unwrap()
}

/// The README's edit: Table 1, row Z, column PS, from NS to NM (or back, should the file
/// already carry it).
fn edited() -> String {
    let src = paper();
    let row = src
        .lines()
        .find(|l| l.trim_start().starts_with("Z      |"))
        .expect("row Z of Table 1");
    let mut cells: Vec<&str> = row.split_whitespace().collect();
    cells[6] = if cells[6] == "NS" { "NM" } else { "NS" };
    let new = format!("        Z      | {}", cells[2..].join(" "));
    src.replacen(row, &new, 1)
}

fn column(csv: &[u8], k: usize) -> Vec<f64> {
    String::from_utf8_lossy(csv)
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn one_cell_edit_is_named_and_measured() {
    let old = temp("old.fz", &paper());
    let new = temp("new.fz", &edited());
    let out = fz(&["diff", &old, &new], "");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("table `u`, row Z (de), column PS (e) — de is Z and e is PS: `u is N"),
        "{text}"
    );
    assert!(text.contains("self_tuning.alpha: no behaviour change"), "{text}");
    let line = text
        .lines()
        .find(|l| l.contains("self_tuning.u: max |Δ| = "))
        .expect("a u line");
    let reported: f64 = line
        .split("max |Δ| = ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // Independent: fz eval of both files on a 301 x 301 grid.
    let mut csv = String::from("e,de\n");
    for i in 0..=300 {
        for j in 0..=300 {
            let _ = std::fmt::Write::write_fmt(
                &mut csv,
                format_args!("{},{}\n", -1.0 + i as f64 / 150.0, -1.0 + j as f64 / 150.0),
            );
        }
    }
    let a = column(&fz(&["eval", &old], &csv).stdout, 2);
    let b = column(&fz(&["eval", &new], &csv).stdout, 2);
    let dense = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!((reported - dense).abs() < 1e-9, "fz diff {reported} vs dense {dense}");
    // The README's figure: 1/3 at the edited cell's peak, e = 1/3, de = 0.
    assert!((reported - 1.0 / 3.0).abs() < 1e-9, "{line}");
    assert!(line.contains(" at e = 0.333333333333333"), "{line}");
    // The local refinement may stop a rounding error away from de = 0.
    let de: f64 = line
        .split(", de = ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN);
    assert!(de.abs() < 1e-9, "{line}");
}

#[test]
fn reformatting_is_no_behaviour_change() {
    let src = paper();
    // Swap the two tables, respace a setting, add comments.
    let t1 = src.find("    # Table 1: u").unwrap();
    let t2 = src.find("    # Table 2: alpha").unwrap();
    let end = src.find("    # The paper's readings").unwrap();
    let reformatted = format!(
        "# reformatted\n{}{}\n{}{}",
        &src[..t1].replace("and         = min", "and = min   # comment"),
        &src[t2..end],
        &src[t1..t2],
        &src[end..]
    );
    let old = temp("a.fz", &src);
    let new = temp("b.fz", &reformatted);
    let out = fz(&["diff", &old, &new], "");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(text.contains("no structural change"), "{text}");
    assert!(text.trim_end().ends_with("no behaviour change"), "{text}");
    // Reordered single rules.
    let rules_a = "system s { input x in [0, 1] = triangles(a, b) output y in [0, 1] = triangles(l, h)
        if x is a then y is l
        if x is b then y is h }";
    let rules_b = "system s { input x in [0, 1] = triangles(a, b) output y in [0, 1] = triangles(l, h)
        if x is b then y is h   # swapped
        if x is a then y is l }";
    let out = fz(&["diff", &temp("c.fz", rules_a), &temp("d.fz", rules_b)], "");
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stdout));
}

#[test]
fn git_diff_driver_arguments() {
    let old = temp("old2.fz", &paper());
    let new = temp("new2.fz", &edited());
    let out = fz(
        &[
            "diff",
            "rules/self_tuning.fz",
            &old,
            "0000000",
            "100644",
            &new,
            "1111111",
            "100644",
        ],
        "",
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.starts_with("fz diff rules/self_tuning.fz rules/self_tuning.fz"),
        "{text}"
    );
}
