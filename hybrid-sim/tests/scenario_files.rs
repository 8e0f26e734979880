//! Scenario-file parsing: shipped files, malformed files.

use hybrid_sim::scenario::{Scenario, ScenarioError};
use hybrid_sim::trajectory::ForceShape;

fn path(name: &str) -> String {
    format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn shipped_scenarios_have_documented_values() {
    let n = Scenario::load(path("nominal.toml")).unwrap();
    assert_eq!(n.name, "nominal");
    assert_eq!(n.plant.payload_kg, 0.0);
    assert_eq!(n.controller.ke_hat, n.wall.k_e);
    let u = Scenario::load(path("uncertain.toml")).unwrap();
    assert_eq!(u.plant.payload_kg, 1.0);
    assert_eq!(u.plant.viscous_friction, [2.0, 2.0]);
    assert_eq!(u.controller.viscous_friction, [0.0, 0.0]);
    assert_eq!(u.controller.payload_kg, 0.0);
    assert_eq!(u.controller.ke_hat, 800.0);
    assert_eq!(u.wall.k_e, 1000.0);
    assert_eq!(u.sensor.noise_std_n, 0.0);
    assert!(u.controller.fuzzy_force_inv_ke);
    assert_eq!(u.sweep, hybrid_sim::sweep::SweepSection::default());
    assert_eq!(n.sweep, hybrid_sim::sweep::SweepSection::default());
    for s in [&n, &u] {
        assert_eq!(s.task.start, [1.0, 0.2]);
        assert_eq!(s.task.normal_target_x, 1.201);
        assert_eq!(s.sim.t_end, 6.0);
        assert_eq!(s.sim.dt, 1e-4);
        assert_eq!(s.sim.control_rate_hz, 1000.0);
        for shape in [ForceShape::Exponential, ForceShape::Step] {
            let setup = s.build(shape).unwrap();
            assert_eq!(setup.reference.force.shape(), shape);
        }
    }
    // Every non-comment line of the shipped files is preceded by a comment line.
    for f in ["nominal.toml", "uncertain.toml"] {
        let text = std::fs::read_to_string(path(f)).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let l = l.trim();
            if l.is_empty() || l.starts_with('#') || l.starts_with('[') {
                continue;
            }
            assert!(
                i > 0 && lines[i - 1].trim().starts_with('#'),
                "{f}: field line `{l}` has no comment"
            );
        }
    }
}

#[test]
fn malformed_file_errors_name_the_field() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("hybrid-sim-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("[controller]\nke_hat = 800.0\nkp_gain = 3.0\n", "kp_gain"),
        ("[task]\nforce_n = \"ten\"\n", "force_n"),
        ("[task]\nelbow = \"sideways\"\n", "sideways"),
        ("[sim]\ndt = -1.0\n", "sim.dt"),
        ("[sensor]\nnoise_std_n = -0.1\n", "sensor.noise_std_n"),
        ("[wall\nk_e = 3\n", "wall"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let p = dir.join(format!("bad{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let e = Scenario::load(&p).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(needle), "case {i}: `{needle}` not in: {msg}");
    }
    let e = Scenario::load(dir.join("missing.toml")).unwrap_err();
    assert!(matches!(e, ScenarioError::Io { .. }));
    std::fs::remove_dir_all(&dir).ok();
}
