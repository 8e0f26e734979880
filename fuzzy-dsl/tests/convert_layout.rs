//! `fz convert` writes `.fz` files that read like hand-written ones: single rules forming a
//! complete grid over two inputs come back as a table, laid out as `fz fmt` does.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn convert(input: &PathBuf, output: &PathBuf) {
    let out = Command::new(env!("CARGO_BIN_EXE_fz"))
        .arg("convert")
        .arg(input)
        .arg(output)
        .output()
        .expect("fz runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// The `table NAME { ... }` block of `text`.
fn table<'t>(text: &'t str, name: &str) -> &'t str {
    let start = text.find(&format!("table {name} {{")).expect("table");
    let end = start + text[start..].find("\n    }").expect("end of table");
    &text[start..end]
}

#[test]
fn the_papers_tables_survive_a_round_trip_through_fis_and_fcl() {
    let dir =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-convert-layout-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let original_path = root().join("rules/self_tuning.fz");
    let original = std::fs::read_to_string(&original_path).expect("rules");
    for ext in ["fis", "fcl"] {
        let there = dir.join(format!("self_tuning.{ext}"));
        let back = dir.join(format!("back_from_{ext}.fz"));
        convert(&original_path, &there);
        convert(&there, &back);
        let text = std::fs::read_to_string(&back).expect("converted");
        assert_eq!(table(&text, "u"), table(&original, "u"), "{ext}:\n{text}");
        assert_eq!(table(&text, "alpha"), table(&original, "alpha"), "{ext}:\n{text}");
        assert!(!text.contains("if "), "{ext}: no single rules left:\n{text}");
        assert_eq!(
            fuzzy_dsl::fmt::format_source("b.fz", &text).expect("parses"),
            text,
            "formatted"
        );
        // Same behaviour on a grid of points.
        let (a, _) = fuzzy_dsl::load("a.fz", &original).expect("original checks");
        let (b, _) = fuzzy_dsl::load("b.fz", &text).expect("converted checks");
        for i in 0..=20 {
            for j in 0..=20 {
                let x = [-1.0 + 0.1 * f64::from(i), -1.0 + 0.1 * f64::from(j)];
                let ya = fuzzy_dsl::interpret::evaluate(&a.systems[0], &x).expect("eval");
                let yb = fuzzy_dsl::interpret::evaluate(&b.systems[0], &x).expect("eval");
                assert_eq!(ya, yb, "{ext} at {x:?}");
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn rules_that_are_not_a_complete_grid_stay_single() {
    let dir =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-convert-single-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let fis = root().join("fuzzy-dsl/tests/data/fis/tipper.fis");
    let back = dir.join("tipper.fz");
    convert(&fis, &back);
    let text = std::fs::read_to_string(&back).expect("converted");
    assert!(!text.contains("table "), "{text}");
    assert!(
        text.lines().filter(|l| l.trim_start().starts_with("if ")).count() >= 3,
        "{text}"
    );
    assert_eq!(fuzzy_dsl::fmt::format_source("t.fz", &text).expect("parses"), text);
    std::fs::remove_dir_all(&dir).ok();
}

/// The comment lines of `text` (`#`, `%` or `(* … *)`), without markers and indentation.
fn comment_lines(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let body = l
                .strip_prefix('#')
                .or_else(|| l.strip_prefix('%'))
                .or_else(|| l.strip_prefix("(*").and_then(|b| b.strip_suffix("*)")))?;
            Some(body.trim().to_string())
        })
        .collect()
}

#[test]
fn comments_survive_a_chain_of_conversions() {
    let dir =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-convert-comments-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let original_path = root().join("rules/self_tuning.fz");
    let original = std::fs::read_to_string(&original_path).expect("rules");
    // .fz -> .fis -> .fcl -> .fll -> .fz
    let chain = ["st.fis", "st.fcl", "st.fll", "back.fz"].map(|f| dir.join(f));
    let mut from = original_path.clone();
    for to in &chain {
        convert(&from, to);
        from = to.clone();
    }
    let back = std::fs::read_to_string(&chain[3]).expect("converted");
    let got = comment_lines(&back);
    // The file's header, in order and with its inner layout, heads the converted file.
    let header: Vec<&str> = original.lines().take_while(|l| l.starts_with('#')).collect();
    assert!(header.len() > 10, "{header:?}");
    for (k, line) in header.iter().enumerate() {
        assert_eq!(back.lines().nth(k), Some(*line), "header line {k}:\n{back}");
    }
    // Every other comment of the original arrives too (inside, beside or after its item).
    for want in comment_lines(&original) {
        assert!(got.contains(&want), "lost {want:?}:\n{back}");
    }
    // The table comments stay above their tables.
    let at = |s: &str| back.find(s).expect(s);
    assert!(at("# Table 1: u") < at("table u {"), "{back}");
    assert!(at("# Table 2: alpha") < at("table alpha {"), "{back}");
    assert_eq!(
        fuzzy_dsl::fmt::format_source("b.fz", &back).expect("parses"),
        back,
        "formatted"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Carrying comments is linear in their number: 20,000 rules with a comment each convert
/// through the CLI to every format and back with every comment in place (a quadratic carrier
/// took minutes here; the test has no clock, the suite's time shows it).
#[test]
fn twenty_thousand_commented_rules_convert_with_their_comments() {
    let (na, nb) = (200, 100);
    let names = |p: &str, n: usize| (0..n).map(|k| format!("{p}{k}")).collect::<Vec<_>>().join(", ");
    let mut src = format!(
        "# {} rules, one comment each.\nsystem big {{\n    input a in [0, 1] = triangles({})\n    input b in [0, 1] = triangles({})\n    output u in [0, 1] = triangles(L, M, H)\n\n",
        na * nb,
        names("A", na),
        names("B", nb)
    );
    for i in 0..na {
        for j in 0..nb {
            let out = ["L", "M", "H"][(i + j) % 3];
            src.push_str(&format!(
                "    # rule {i}/{j}\n    if a is A{i} and b is B{j} then u is {out}\n"
            ));
        }
    }
    src.push_str("}\n");
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-convert-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let original = dir.join("big.fz");
    std::fs::write(&original, &src).expect("write");
    let mut from = original.clone();
    for ext in ["fll", "fcl", "fis", "fz"] {
        let to = dir.join(format!(
            "big_from_{}.{ext}",
            from.extension().unwrap().to_string_lossy()
        ));
        convert(&from, &to);
        let text = std::fs::read_to_string(&to).expect("converted");
        let mut at = 0;
        for (i, j) in [(0, 0), (0, 1), (na / 2, nb / 2), (na - 1, nb - 1)] {
            let w = format!("rule {i}/{j}");
            at += text[at..]
                .find(&w)
                .unwrap_or_else(|| panic!("{ext}: `{w}` missing or out of order"))
                + w.len();
        }
        assert_eq!(text.matches("rule ").count(), na * nb, "{ext}: every comment, once");
        from = to;
    }
    std::fs::remove_dir_all(&dir).ok();
}
