//! Hostile input (issue 10, items 11–14): every reproducer is a fixture in
//! `tests/fixtures/hostile/` and gives a clear, located error (or a correct result) in
//! bounded time and memory, through the library and through the binary; nothing is
//! written outside `--out`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use hybrid_sim::compare::{run_one, ControllerKind};
use hybrid_sim::scenario::{file_stem, Scenario, ScenarioError};
use hybrid_sim::sim::{Divergence, RunStatus};
use hybrid_sim::trajectory::ForceShape;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/hostile")
        .join(name)
}

fn bin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hybrid-sim"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A fresh empty directory `<tmp>/hybrid-sim-hostile-<tag>-<pid>/a/b/out`, and its root.
fn nested_out(tag: &str) -> (PathBuf, PathBuf) {
    let root = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("hybrid-sim-hostile-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let out = root.join("a/b/out");
    std::fs::create_dir_all(&out).unwrap();
    (root, out)
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            v.extend(files_under(&p));
        } else {
            v.push(p);
        }
    }
    v
}

/// The process failed cleanly: exit status 1 (miette's error), no panic (101) or abort.
/// Returns stderr with whitespace and miette's frame characters removed, so that a
/// message wrapped at a different column (a longer checkout path) still matches `has`.
fn assert_clean_failure(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    squash(&err)
}

/// `text` without whitespace and without miette's `│`/`×` frame characters.
fn squash(text: &str) -> String {
    text.chars()
        .filter(|c| !c.is_whitespace() && !matches!(c, '│' | '×'))
        .collect()
}

/// Whether the squashed report `err` holds `needle`, wherever the renderer wrapped it.
fn has(err: &str, needle: &str) -> bool {
    err.contains(&squash(needle))
}

#[test]
fn names_are_sanitised_into_out() {
    assert_eq!(file_stem("../../escaped").as_deref(), Some("escaped"));
    assert_eq!(file_stem("/tmp/x").as_deref(), Some("tmp_x"));
    assert_eq!(file_stem("C:\\win\\..\\evil").as_deref(), Some("C__win_evil"));
    assert_eq!(file_stem("my scenario (v2)").as_deref(), Some("my_scenario__v2_"));
    assert_eq!(file_stem(".hidden").as_deref(), Some("hidden"));
    assert_eq!(file_stem(&"x".repeat(1000)).map(|s| s.len()), Some(100));
    for bad in ["..", "../..", "/", "", "...", "_-"] {
        assert_eq!(file_stem(bad), None, "{bad}");
    }
    for (fixture_name, tag) in [("name_parent_dirs.toml", "parent"), ("name_absolute.toml", "abs")] {
        let (root, out) = nested_out(tag);
        let abs_target = Path::new("/tmp/hybrid-sim-absolute-escape_pd_exp.csv");
        let _ = std::fs::remove_file(abs_target);
        let scen = fixture(fixture_name);
        let o = bin(&[
            "run",
            "--scenario",
            scen.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let written = files_under(&root);
        assert_eq!(written.len(), 2, "{written:?}");
        assert!(written.iter().all(|p| p.starts_with(&out)), "{written:?}");
        assert!(!abs_target.exists());
        let o = bin(&[
            "compare",
            "--duration",
            "0.02",
            "--scenario",
            scen.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(files_under(&root).iter().all(|p| p.starts_with(&out)));
        std::fs::remove_dir_all(&root).ok();
    }
    // A name with nothing usable: a located error naming the field.
    let scen = fixture("name_only_dots.toml");
    let e = Scenario::load(&scen).unwrap_err();
    assert!(matches!(e, ScenarioError::At { line: 2, column: 8, .. }), "{e}");
    assert_eq!(e.field(), Some("name"));
    let (root, out) = nested_out("dots");
    let o = bin(&[
        "run",
        "--scenario",
        scen.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = assert_clean_failure(&o);
    assert!(
        has(&err, "name_only_dots.toml:2:8") && has(&err, "cannot be made a file name"),
        "{err}"
    );
    assert!(files_under(&root).is_empty());
    std::fs::remove_dir_all(&root).ok();
}

/// Each fixture: (file, field, location, words the message must contain).
const REFUSED: [(&str, &str, &str, &[&str]); 7] = [
    (
        "stiff_wall.toml",
        "wall.k_e",
        ":3:7:",
        &["unstable", "|λ|·dt", "reduce sim.dt below"],
    ),
    ("tiny_dt.toml", "sim.dt", ":3:6:", &["RK4 steps", "limit"]),
    ("huge_t_end.toml", "sim.t_end", ":3:9:", &["1.000e10 RK4 steps"]),
    (
        "extra_elements.toml",
        "",
        ":3:36:",
        &["invalid type: string \"junk\", expected f64"],
    ),
    ("extra_numbers.toml", "", ":3:9:", &["invalid length 3", "exactly 2"]),
    (
        "control_rate_tiny.toml",
        "sim.control_rate_hz",
        ":3:19:",
        &["longer than the run"],
    ),
    (
        "start_inside_wall.toml",
        "task.start",
        ":3:9:",
        &["0.5000 m inside the wall", "500.0000 N at t = 0"],
    ),
];

#[test]
fn degenerate_setups_are_refused_with_located_errors() {
    for (file, field, at, words) in REFUSED {
        let path = fixture(file);
        let t0 = std::time::Instant::now();
        let e = Scenario::load(&path).unwrap_err();
        assert!(t0.elapsed().as_secs() < 2, "{file}: took {:?}", t0.elapsed());
        let msg = e.to_string();
        if !field.is_empty() {
            assert_eq!(e.field(), Some(field), "{file}: {msg}");
        }
        assert!(msg.contains(&format!("{file}{at}")), "{file}: not at {at}: {msg}");
        for w in words {
            assert!(msg.contains(w), "{file}: `{w}` not in {msg}");
        }
        let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("hybrid-sim-hostile-refused-{}", std::process::id()));
        let o = bin(&[
            "run",
            "--scenario",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = assert_clean_failure(&o);
        assert!(has(&err, &format!("{file}{at}")), "{file}: {err}");
        assert!(!out.exists(), "{file}: nothing is written for a refused scenario");
    }
}

#[test]
fn counts_from_the_command_line_are_checked() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("hybrid-sim-hostile-counts-{}", std::process::id()));
    let o = bin(&["compare", "--duration", "1e15", "--out", out.to_str().unwrap()]);
    let err = assert_clean_failure(&o);
    assert!(has(&err, "RK4 steps"), "{err}");
    for runs in ["3074457345618258603", "18446744073709551615", "0"] {
        let o = bin(&["sweep", "--runs", runs, "--out", out.to_str().unwrap()]);
        let err = assert_clean_failure(&o);
        assert!(has(&err, "number of draws must be 1 to 1000000"), "{runs}: {err}");
    }
    let o = bin(&[
        "sweep",
        "--runs",
        "2",
        "--duration",
        "1e-300",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = assert_clean_failure(&o);
    assert!(has(&err, "sim.control_rate_hz"), "{err}");
    std::fs::remove_dir_all(&out).ok();
    // compare keeps traces in memory for its figures: a documented cap, a clear error.
    let sc = Scenario::from_toml_str("[sim]\nt_end = 2000.0\n").unwrap();
    let setup = sc.build(hybrid_sim::trajectory::ForceShape::Step).unwrap();
    let e = hybrid_sim::compare::run_one(&setup, "long", hybrid_sim::compare::ControllerKind::Pd).unwrap_err();
    assert!(e.to_string().contains("in-memory trace limit of 1000000"), "{e}");
}

#[test]
fn warnings_are_located() {
    let (_, w) = Scenario::parse(
        "[task]\nstart = [1.2002, 0.2]\nnormal_target_x = 1.1\n[wall]\nk_e = 3e5\n",
        "w.toml",
    )
    .unwrap();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].starts_with("w.toml:2:9: `task.start`") && w[0].contains("0.0002 m inside"),
        "{w:?}"
    );
    assert!(w[1].starts_with("w.toml:3:19: `task.normal_target_x`"), "{w:?}");
    let (_, w) = Scenario::parse("[wall]\nk_e = 1e8\n", "k.toml").unwrap();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("k.toml:2:7: `wall.k_e`") && w[0].contains("stable but inaccurate"),
        "{w:?}"
    );
    let (_, none) = Scenario::parse(include_str!("../scenarios/uncertain.toml"), "u").unwrap();
    assert!(none.is_empty(), "{none:?}");
}

#[test]
fn energy_guard_stops_an_unstable_integration() {
    // The reproducer, `[wall] k_e = 1e12`, with the stability check bypassed (the set-up
    // edited after the check): before the guard the fuzzy run "completed", its end
    // effector leaping from x = 1.199 m to −1.07 m.
    let sc = Scenario::from_toml_str("[sim]\nt_end = 3.0\n").unwrap();
    for kind in [ControllerKind::Pd, ControllerKind::Fuzzy] {
        let mut setup = sc.build(ForceShape::Exponential).unwrap();
        let fine = run_one(&setup, "fine", kind).unwrap();
        assert!(fine.outcome.status.is_completed(), "{}", fine.outcome.status);
        setup.plant.wall.k_e = 1e12;
        let r = run_one(&setup, "stiff", kind).unwrap();
        match &r.outcome.status {
            RunStatus::Diverged { reason, .. } => {
                assert!(matches!(reason, Divergence::EnergyGain { .. }), "{reason}");
            }
            s => panic!("{kind:?}: {s}"),
        }
        assert!(r.outcome.final_state.is_finite());
        let xs: Vec<f64> = r.trace.rows.iter().map(|row| row.x).collect();
        assert!(
            xs.iter().all(|&x| x > 1.0 && x < 1.21),
            "no leap through the wall: {xs:?}"
        );
    }
}
