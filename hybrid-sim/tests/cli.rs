//! The `hybrid-sim run` binary end to end.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hybrid-sim"))
}

#[test]
fn run_writes_csv_and_prints_metrics() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("hybrid-sim-cli-{}", std::process::id()));
    let scen = format!("{}/scenarios/nominal.toml", env!("CARGO_MANIFEST_DIR"));
    let o = bin()
        .args([
            "run",
            "--scenario",
            &scen,
            "--controller",
            "pd",
            "--force",
            "step",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("max_tangent_error_m = "), "{stdout}");
    assert!(stdout.contains("contact_lost = false"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("nominal_pd_step.csv")).unwrap();
    assert_eq!(csv.lines().count(), 6002); // header + 6001 samples at 1 kHz over 6 s
    assert!(csv.lines().next().unwrap().starts_with("t,q1,q2,"));
    assert!(out.join("nominal_pd_step_metrics.toml").exists());
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn bad_scenario_reports_field() {
    let dir =
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("hybrid-sim-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("bad.toml");
    std::fs::write(&p, "[wall]\nk_ee = 3.0\n").unwrap();
    let o = bin()
        .args(["run", "--force", "exp", "--scenario"])
        .arg(&p)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("k_ee"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The options and help of every subcommand (shared option groups are flattened into
/// several subcommands; their help must read as before).
#[test]
fn subcommand_help_is_pinned() {
    for cmd in ["run", "compare", "sweep", "tune"] {
        let o = bin().args([cmd, "--help"]).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        insta::assert_snapshot!(format!("help_{cmd}"), String::from_utf8_lossy(&o.stdout));
    }
}
