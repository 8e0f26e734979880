//! `hybrid-sim sweep`: the summary of a small seeded sweep (snapshot), determinism across
//! thread counts, every output file, failed runs recorded without aborting, and errors
//! naming the field of a malformed `[sweep]` section or range option.

use std::process::Command;

use hybrid_sim::scenario::Scenario;
use hybrid_sim::sweep::{run_sweep, runs_csv, summary_markdown, SweepConfig, SweepStatus};

fn uncertain() -> Scenario {
    Scenario::from_toml_str(include_str!("../scenarios/uncertain.toml")).unwrap()
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("hybrid-sim-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn summary_snapshot_8_draws() {
    let base = uncertain();
    let cfg = SweepConfig::new(8, 42);
    let runs = run_sweep(&base, &cfg, &|| {});
    assert_eq!(runs.len(), 8 * 2 * 3);
    insta::assert_snapshot!("summary_8_draws_seed_42", summary_markdown(&base, &cfg, &runs, 4));
}

#[test]
fn deterministic_across_thread_counts() {
    let mut base = uncertain();
    base.sim.t_end = 3.0;
    let cfg = SweepConfig::new(6, 7);
    let with = |n: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| run_sweep(&base, &cfg, &|| {}))
    };
    let one = with(1);
    let two = with(2);
    // Shortest round-trip formatting: equal text means bit-identical numbers.
    assert_eq!(runs_csv(&one), runs_csv(&two));
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(a.draw, b.draw);
        assert_eq!(a.status, b.status);
        assert_eq!(a.t_end.to_bits(), b.t_end.to_bits());
        let (ma, mb) = (a.metrics.unwrap(), b.metrics.unwrap());
        for (x, y) in [
            (ma.rms_tangent_error_m, mb.rms_tangent_error_m),
            (ma.max_tangent_error_m, mb.max_tangent_error_m),
            (ma.rms_force_error_n, mb.rms_force_error_n),
            (ma.max_force_error_n, mb.max_force_error_n),
            (ma.force_overshoot_n, mb.force_overshoot_n),
        ] {
            assert_eq!(x.to_bits(), y.to_bits());
        }
    }
    // Every controller and profile of a draw sees the same parameters.
    for chunk in one.chunks(6) {
        assert!(chunk.iter().all(|r| r.draw == chunk[0].draw));
    }
    // A different seed gives different draws.
    let other = run_sweep(&base, &SweepConfig::new(1, 8), &|| {});
    assert_ne!(other[0].draw, one[0].draw);
}

#[test]
fn failed_runs_are_recorded_and_do_not_abort() {
    // An unreachable start pose: every run fails at setup, the sweep still finishes.
    let mut base = Scenario::from_toml_str("[task]\nstart = [-3.0, 0.0]\n").unwrap();
    base.sim.t_end = 0.5;
    let cfg = SweepConfig::new(3, 1);
    let runs = run_sweep(&base, &cfg, &|| {});
    assert_eq!(runs.len(), 18);
    for r in &runs {
        assert!(
            matches!(&r.status, SweepStatus::Failed(m) if m.contains("task.start")),
            "{:?}",
            r.status
        );
        assert!(r.metrics.is_none());
    }
    let csv = runs_csv(&runs);
    assert_eq!(csv.lines().count(), 19);
    assert!(csv.lines().nth(1).unwrap().contains(",failed,"));
    let md = summary_markdown(&base, &cfg, &runs, 4);
    assert!(
        md.contains("| exp | pd | 3 | 0.0 % | 0.0 % | 0.0 % | 100.0 % |"),
        "{md}"
    );
    // The printed eq. (24) diverges under the default ranges; those runs are kept with
    // their parameters and the metrics until the stop.
    let mut base = uncertain();
    base.sim.t_end = 4.0;
    let runs = run_sweep(&base, &SweepConfig::new(2, 1), &|| {});
    let diverged: Vec<_> = runs
        .iter()
        .filter(|r| matches!(r.status, SweepStatus::Diverged(_)))
        .collect();
    assert!(!diverged.is_empty());
    for r in diverged {
        assert!(r.t_end < 4.0 && r.metrics.is_some());
        assert!(r.status.message().contains("diverged at t ="));
    }
}

#[test]
fn cli_writes_every_file() {
    let out = tmp("cli");
    let o = Command::new(env!("CARGO_BIN_EXE_hybrid-sim"))
        .args(["sweep", "--runs", "3", "--seed", "5", "--duration", "2.5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    // stderr is not a terminal here: no progress bar, only the start and end lines.
    assert!(!stderr.contains("ETA"), "{stderr}");
    assert!(stderr.contains("18 runs in"), "{stderr}");
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert!(csv.starts_with("draw,payload_kg,viscous_friction,k_e,ke_hat,force_n,overshoot_mm,"));
    assert_eq!(csv.lines().count(), 1 + 3 * 2 * 3);
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert_eq!(md, String::from_utf8_lossy(&o.stdout));
    assert!(md.contains("3 draws, seed 5"));
    for f in ["sweep_errors", "sweep_vs_stiffness"] {
        let png = std::fs::read(out.join(format!("{f}.png"))).unwrap();
        assert!(png.len() > 10_000 && png.starts_with(b"\x89PNG\r\n\x1a\n"), "{f}.png");
        let svg = std::fs::read_to_string(out.join(format!("{f}.svg"))).unwrap();
        assert!(svg.len() > 10_000 && svg.contains("<svg"), "{f}.svg");
    }
    let svg = std::fs::read_to_string(out.join("sweep_errors.svg")).unwrap();
    assert!(svg.contains("ECDF") && svg.contains("rms e_f (N)"));
    // The range options and the controller selection.
    let out2 = tmp("cli2");
    let o = Command::new(env!("CARGO_BIN_EXE_hybrid-sim"))
        .args([
            "sweep",
            "--runs",
            "2",
            "--duration",
            "0.5",
            "--no-figures",
            "--controller",
            "pd",
            "--force",
            "step",
            "--payload-kg",
            "1.5",
            "--k-e",
            "2000,2000",
            "--out",
        ])
        .arg(&out2)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out2.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3);
    for line in csv.lines().skip(1) {
        assert!(
            line.contains(",1.5,") && line.contains(",2000,1000,") && line.contains(",step,pd,"),
            "{line}"
        );
    }
    assert!(!out2.join("sweep_errors.png").exists());
    std::fs::remove_dir_all(&out).ok();
    std::fs::remove_dir_all(&out2).ok();
}

#[test]
fn malformed_sweep_settings_name_the_field() {
    let dir = tmp("bad");
    let cases: [(&str, &[&str], &str); 6] = [
        ("[sweep]\npayload_kg = [3.0, 1.0]\n", &[], "sweep.payload_kg"),
        ("[sweep]\nk_e = \"stiff\"\n", &[], "k_e"),
        ("[sweep]\nk_e = [0.0, 100.0]\n", &[], "sweep.k_e"),
        ("[sweep]\nstiffness = [300.0, 5000.0]\n", &[], "stiffness"),
        ("[sweep]\nk_e_distribution = \"normal\"\n", &[], "normal"),
        ("", &["--force-n", "20,5"], "sweep.force_n"),
    ];
    for (i, (text, extra, needle)) in cases.iter().enumerate() {
        let p = dir.join(format!("bad{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_hybrid-sim"))
            .args(["sweep", "--runs", "1", "--out"])
            .arg(dir.join("out"))
            .arg("--scenario")
            .arg(&p)
            .args(*extra)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "case {i} succeeded");
        assert!(stderr.contains(needle), "case {i}: no `{needle}` in {stderr}");
        assert!(!dir.join("out").join("runs.csv").exists());
    }
    let o = Command::new(env!("CARGO_BIN_EXE_hybrid-sim"))
        .args(["sweep", "--payload-kg", "heavy"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("--payload-kg") && stderr.contains("heavy"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
