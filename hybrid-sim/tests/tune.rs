//! `hybrid-sim tune`: a test-sized tune (determinism across thread counts, tuned cost ≤ the
//! base factors' cost, the held-out report, the written scenario file loading in `compare`
//! and `sweep`), and the README's held-out table recomputed from the committed
//! `scenarios/uncertain_tuned.toml`.

use std::process::Command;
use std::sync::{Arc, Mutex};

use hybrid_sim::compare::{run_compare, sig_digits, ControllerKind};
use hybrid_sim::report::{chosen_line, held_out_markdown, tune_markdown, write_tune};
use hybrid_sim::scenario::Scenario;
use hybrid_sim::sweep::{run_sweep, runs_csv, FuzzyOverride, SweepConfig, SweepController};
use hybrid_sim::trajectory::ForceShape;
use hybrid_sim::tune::{held_out, run_tune, Cost, Reading, TuneConfig, TuneProgress, TuneResult};

const UNCERTAIN: &str = include_str!("../scenarios/uncertain.toml");

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hybrid-sim"))
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("hybrid-sim-tune-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// 3 training and 3 test draws, the exponential profile, 3 s runs, 4 iterations per reading.
fn tiny() -> (Scenario, TuneConfig) {
    let mut base = Scenario::from_toml_str(UNCERTAIN).unwrap();
    base.sim.t_end = 3.0;
    let cfg = TuneConfig {
        train_draws: 3,
        test_draws: 3,
        forces: vec![ForceShape::Exponential],
        max_iters: 4,
        ..TuneConfig::new(5)
    };
    (base, cfg)
}

/// The tune on a pool of `threads`, and the progress reports it made.
fn tune_on(threads: usize, base: &Scenario, cfg: &TuneConfig) -> (TuneResult, Vec<TuneProgress>) {
    let seen = Arc::new(Mutex::new(Vec::new()));
    let log = seen.clone();
    let r = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| run_tune(base, cfg, Arc::new(move |p| log.lock().unwrap().push(p))))
        .unwrap();
    let seen = seen.lock().unwrap().clone();
    (r, seen)
}

#[test]
fn tiny_tune_is_deterministic_improves_and_writes_a_loadable_scenario() {
    let (base, cfg) = tiny();
    let (one, progress) = tune_on(1, &base, &cfg);
    let (two, _) = tune_on(2, &base, &cfg);
    // One progress report per iteration and reading, the best cost never rising.
    for (i, r) in one.readings.iter().enumerate() {
        let mine: Vec<&TuneProgress> = progress.iter().filter(|p| p.reading_index == i).collect();
        assert_eq!(mine.len() as u64, r.iterations, "{progress:?}");
        assert_eq!(mine.last().unwrap().best, r.tuned_cost.penalised);
        assert!(mine.windows(2).all(|w| w[1].best <= w[0].best), "{progress:?}");
    }
    // Bit-identical factors, costs and held-out runs whatever the thread count.
    assert_eq!(one.readings.len(), 2);
    for (a, b) in one.readings.iter().zip(&two.readings) {
        assert_eq!(format!("{:?}", a.factors), format!("{:?}", b.factors));
        assert_eq!(a.tuned_cost.penalised.to_bits(), b.tuned_cost.penalised.to_bits());
        assert_eq!(a.evaluations, b.evaluations);
    }
    assert_eq!(one.best, two.best);
    assert_eq!(runs_csv(&one.held_out.runs), runs_csv(&two.held_out.runs));

    // The tuned training cost is never above the base (paper's) factors' cost.
    for r in &one.readings {
        assert!(r.evaluations > 7, "{} evaluations", r.evaluations);
        assert!(r.tuned_cost.penalised <= r.base_cost.penalised, "{r:?}");
        assert!(r.tuned_cost.stated <= r.base_cost.stated, "{r:?}");
    }
    let printed = &one.readings[0];
    assert_eq!(printed.reading, Reading::Printed);
    assert_ne!(printed.factors, base.fuzzy, "four iterations moved nothing");

    // The held-out report: 3 test draws (indices 3 to 5) × 4 controllers, tuned included.
    assert_eq!(one.held_out.runs.len(), 3 * 4);
    assert!(one.held_out.runs.iter().all(|r| (3..6).contains(&r.draw.index)));
    let md = tune_markdown(&base, &cfg, &one, 4);
    assert!(md.contains("## Held-out draws"), "{md}");
    assert!(md.contains("| tuned median | tuned p95 | tuned worst |"), "{md}");
    assert!(md.contains("| exp | tuned | 3 |"), "{md}");
    insta::assert_snapshot!("tiny_tune_summary", md);

    // The written scenario file loads, carries the tuned factors, and runs in compare and sweep.
    let dir = tmp("files");
    write_tune(UNCERTAIN, &base, &cfg, &one, &dir).unwrap();
    assert!(std::fs::read_to_string(dir.join("runs.csv"))
        .unwrap()
        .contains(",tuned,"));
    let path = dir.join("tuned.toml");
    let tuned = Scenario::load(&path).unwrap();
    assert_eq!(tuned.fuzzy, one.best.factors);
    assert_eq!(tuned.controller.fuzzy_force_inv_ke, one.best.inv_ke);
    assert_eq!(tuned.name, "uncertain_tuned");
    assert_eq!(tuned.plant, Scenario::from_toml_str(UNCERTAIN).unwrap().plant);
    let mut short = tuned.clone();
    short.sim.t_end = 0.5;
    let res = run_compare(
        &[("t".into(), short.clone())],
        &[ForceShape::Step],
        &[ControllerKind::Fuzzy],
    )
    .unwrap();
    assert_eq!(res.len(), 1);
    let cfg1 = SweepConfig {
        controllers: vec![ControllerKind::Fuzzy.into()],
        ..SweepConfig::new(1, 1)
    };
    assert_eq!(run_sweep(&short, &cfg1, &|| {}).len(), 2);
    // And through the command line.
    for args in [
        vec![
            "compare",
            "--duration",
            "0.5",
            "--controller",
            "fuzzy",
            "--force",
            "exp",
        ],
        vec!["sweep", "--runs", "1", "--duration", "0.5", "--no-figures"],
    ] {
        let o = bin()
            .args(&args)
            .arg("--scenario")
            .arg(&path)
            .arg("--out")
            .arg(dir.join(args[0]))
            .output()
            .unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cli_tune_writes_its_files_and_rejects_bad_options() {
    let dir = tmp("cli");
    let o = bin()
        .args([
            "tune",
            "--train-draws",
            "2",
            "--test-draws",
            "2",
            "--max-iters",
            "2",
            "--duration",
            "2.5",
            "--force",
            "exp",
            "--reading",
            "no_inv_ke",
            "--threads",
            "2",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.starts_with("# Tuning summary"), "{stdout}");
    assert!(stdout.contains("| no_inv_ke | tuned |"), "{stdout}");
    for f in ["summary.md", "runs.csv", "tuned.toml"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    Scenario::load(dir.join("tuned.toml")).unwrap();
    let o = bin()
        .args(["tune", "--bound", "1", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--bound"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The README's table: the held-out comparison of the committed tuned file, recomputed
/// (100 test draws × 2 profiles × 4 controllers of 6 s) and compared with the snapshot,
/// which the README quotes, with the chosen-factors line.
#[test]
fn readme_held_out_table_is_recomputed_from_the_committed_file() {
    let base = Scenario::from_toml_str(UNCERTAIN).unwrap();
    let tuned = Scenario::load(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/uncertain_tuned.toml")).unwrap();
    let best = FuzzyOverride {
        factors: tuned.fuzzy,
        inv_ke: tuned.controller.fuzzy_force_inv_ke,
    };
    let cfg = TuneConfig::new(1);
    let held = held_out(&base, &cfg, best, &|| {});
    let md = held_out_markdown(&base, &cfg, &held, 4);
    insta::assert_snapshot!("held_out_default", md);
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    // Every table of the held-out report (costs, both profiles' statistics, outcomes, vs PD).
    let tables = tables_of(&md);
    assert_eq!(tables.len(), 6, "{md}");
    for t in &tables {
        assert!(readme.contains(t.as_str()), "hybrid-sim/README.md does not quote:\n{t}");
    }
    // The training costs of the paper's factors (both readings) and of the tuned ones.
    let train = |o: FuzzyOverride| {
        let runs = run_sweep(&base, &cfg.training(SweepController::tuned(o)), &|| {});
        Cost::of(&runs, &cfg, base.sim.t_end).stated
    };
    let paper = |inv_ke| FuzzyOverride {
        factors: base.fuzzy,
        inv_ke,
    };
    let fmt = |c: f64| if c.is_finite() { sig_digits(c, 4) } else { "∞".into() };
    let line = format!(
        "training cost: paper's factors {} (printed) and {} (no_inv_ke), tuned {}",
        fmt(train(paper(true))),
        fmt(train(paper(false))),
        fmt(train(best))
    );
    assert!(readme.contains(&line), "hybrid-sim/README.md does not say: {line}");
    assert!(
        readme.contains(&chosen_line(&best, 4)),
        "hybrid-sim/README.md does not quote the chosen factors: {}",
        chosen_line(&best, 4)
    );
}

/// The Markdown tables of a text (runs of lines starting with `|`).
fn tables_of(md: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for line in md.lines() {
        if line.starts_with('|') {
            cur.push_str(line);
            cur.push('\n');
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}
