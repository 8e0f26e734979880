//! `hybrid-sim compare`: every output file for a short run, and a snapshot of the metrics
//! table of the full default comparison (2 scenarios × 2 force profiles × PD/fuzzy).

use std::process::Command;

use hybrid_sim::compare::{metrics_markdown, run_compare, ControllerKind};
use hybrid_sim::scenario::Scenario;
use hybrid_sim::trajectory::ForceShape;

#[test]
fn compare_writes_every_file() {
    let out =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("hybrid-sim-compare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_hybrid-sim"))
        .args(["compare", "--duration", "0.3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    // Every run completes in 0.3 s: exit status 0 (2 when one diverges, see below).
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.starts_with("| scenario | force | controller | rms_tangent_error_m |"),
        "{stdout}"
    );
    assert_eq!(stdout.lines().count(), 2 + 8, "{stdout}");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("8 runs"), "{stderr}");
    for sc in ["nominal", "uncertain"] {
        for f in ["exp", "step"] {
            for c in ["pd", "fuzzy"] {
                let stem = format!("{sc}_{c}_{f}");
                let csv = std::fs::read_to_string(out.join(format!("{stem}.csv"))).unwrap();
                let header = csv.lines().next().unwrap();
                for col in [
                    "t", "q1", "qd1", "x", "y", "x_d", "y_d", "f", "f_d", "e_t", "e_f", "alpha_n", "alpha_t", "mode",
                ] {
                    assert!(header.split(',').any(|h| h == col), "{stem}: no column {col}");
                }
                assert_eq!(csv.lines().count(), 1 + 301, "{stem}");
                for ext in ["png", "svg"] {
                    let p = out.join(format!("{stem}.{ext}"));
                    assert!(
                        std::fs::metadata(&p).map(|m| m.len() > 1000).unwrap_or(false),
                        "{}",
                        p.display()
                    );
                }
            }
            for ext in ["png", "svg"] {
                let p = out.join(format!("compare_{sc}_{f}.{ext}"));
                assert!(
                    std::fs::metadata(&p).map(|m| m.len() > 1000).unwrap_or(false),
                    "{}",
                    p.display()
                );
            }
        }
    }
    let png = std::fs::read(out.join("compare_uncertain_exp.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(out.join("compare_uncertain_exp.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("tracking position error"));
    // panel a's unit suits each figure: millimetres of PD lag under the uncertain
    // scenario, micrometres on the nominal one (0.3 s runs)
    assert!(svg.contains("e_T (mm)"), "uncertain: e_T in mm");
    let nominal = std::fs::read_to_string(out.join("compare_nominal_exp.svg")).unwrap();
    assert!(nominal.contains("e_T (µm)"), "nominal: e_T in µm");
    let metrics = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert!(metrics.starts_with(
        "scenario,force,controller,rms_tangent_error_m,max_tangent_error_m,rms_force_error_n,\
         max_force_error_n,force_overshoot_n,settling_time_s,contact_lost"
    ));
    assert_eq!(metrics.lines().count(), 9);
    let md = std::fs::read_to_string(out.join("metrics.md")).unwrap();
    assert_eq!(md, stdout);
    std::fs::remove_dir_all(&out).ok();
    // The printed eq. (24) diverges on the uncertain scenario: the runs are carried out,
    // their status written, and the exit status is 2.
    let o = Command::new(env!("CARGO_BIN_EXE_hybrid-sim"))
        .args(["compare", "--controller", "fuzzy", "--force", "step", "--scenario"])
        .arg(format!("{}/scenarios/uncertain.toml", env!("CARGO_MANIFEST_DIR")))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let metrics = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert!(
        metrics.contains("uncertain,step,fuzzy,") && metrics.contains(",false,3.684"),
        "{metrics}"
    );
    std::fs::remove_dir_all(&out).ok();
}

/// The shipped scenarios as `compare` loads them by default.
fn shipped() -> Vec<(String, Scenario)> {
    hybrid_sim::cli::SHIPPED
        .iter()
        .map(|(path, text)| {
            let sc = Scenario::from_toml_str(text).unwrap();
            (sc.file_stem(path), sc)
        })
        .collect()
}

#[test]
fn metrics_table_snapshot() {
    // The same function `hybrid-sim compare` calls, on its defaults.
    let results = run_compare(&shipped(), &ForceShape::ALL, &ControllerKind::DEFAULT).unwrap();
    insta::assert_snapshot!("metrics_table", metrics_markdown(&results, 4));
}

/// `hybrid-sim compare --controller fuzzy_no_inv_ke`: eq. (24) without `1/K_e` on the
/// fuzzy term, on both shipped scenarios and profiles.
#[test]
fn metrics_table_no_inv_ke_snapshot() {
    let results = run_compare(&shipped(), &ForceShape::ALL, &[ControllerKind::FuzzyNoInvKe]).unwrap();
    insta::assert_snapshot!("metrics_table_no_inv_ke", metrics_markdown(&results, 4));
}

/// The READMEs quote the two snapshots verbatim (the crate's README always; the
/// workspace's, when the crate is built inside the workspace).
#[test]
fn readme_tables_are_the_snapshots() {
    let table = |name: &str| {
        let path = format!("{}/tests/snapshots/compare__{name}.snap", env!("CARGO_MANIFEST_DIR"));
        let snap = std::fs::read_to_string(path).unwrap();
        let body = snap.splitn(3, "---\n").nth(2).unwrap().to_string();
        assert!(body.starts_with("| scenario |"), "{body}");
        body
    };
    let crate_readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    for name in ["metrics_table", "metrics_table_no_inv_ke"] {
        assert!(
            crate_readme.contains(&table(name)),
            "hybrid-sim/README.md does not quote {name}"
        );
    }
    match std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md")) {
        Ok(root) if root.contains("# fuzzy-hybrid") => {
            assert!(
                root.contains(&table("metrics_table")),
                "README.md does not quote metrics_table"
            );
        }
        _ => eprintln!("workspace README.md not found (packaged crate): checked the crate's README only"),
    }
}
