//! The self-tuning fuzzy controller: the generated rule base against the interpreter, the
//! symmetries the sign convention relies on, and closed-loop decay from an initial error
//! in the tangent and the force channel (with the sign-flipped law diverging instead).

use hybrid_sim::control::fuzzy::SelfTuningRules;
use hybrid_sim::control::Mode;
use hybrid_sim::rules::{self_tuning, PaperRules};
use hybrid_sim::scenario::{Scenario, Setup};
use hybrid_sim::sim::Trace;
use hybrid_sim::trajectory::ForceShape;
use nalgebra::Vector2;

fn interpreter_system() -> fuzzy_dsl::System {
    let path = format!("{}/rules/self_tuning.fz", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&path).unwrap();
    let (model, _) = fuzzy_dsl::load(&path, &src).expect("rule file checks");
    model.system("self_tuning").expect("system self_tuning").clone()
}

/// Deterministic points in [-1.2, 1.2]² (some outside the universe, which both clip).
fn points() -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for i in 0..=16 {
        for j in 0..=16 {
            v.push((-1.2 + 2.4 * i as f64 / 16.0, -1.2 + 2.4 * j as f64 / 16.0));
        }
    }
    let mut s: u64 = 12345;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..200 {
        v.push((next(), next()));
    }
    v
}

#[test]
fn generated_rules_agree_with_interpreter() {
    let sys = interpreter_system();
    let pts = points();
    assert!(pts.len() > 400);
    for (e, de) in pts {
        let out = self_tuning::infer(e, de);
        let r = fuzzy_dsl::interpret::evaluate(&sys, &[e, de]).unwrap();
        assert!((out.u - r[0]).abs() < 1e-9, "u at ({e}, {de}): {} vs {}", out.u, r[0]);
        assert!(
            (out.alpha - r[1]).abs() < 1e-9,
            "alpha at ({e}, {de}): {} vs {}",
            out.alpha,
            r[1]
        );
        assert_eq!(PaperRules.infer(e, de), (out.u, out.alpha));
    }
}

#[test]
fn table_symmetries_behind_the_sign_convention() {
    for (e, de) in points() {
        let (u, a) = PaperRules.infer(e, de);
        let (um, am) = PaperRules.infer(-e, -de);
        assert!((u + um).abs() < 1e-12, "u odd at ({e}, {de})");
        assert!((a - am).abs() < 1e-12, "alpha even at ({e}, {de})");
        assert!((0.0..=1.0).contains(&a) && (-1.0..=1.0).contains(&u));
    }
    // Table 1 as printed is u ≈ −(e + de): negative for positive inputs
    assert!(PaperRules.infer(0.5, 0.0).0 < 0.0);
    assert!(PaperRules.infer(0.0, 0.5).0 < 0.0);
    assert!(PaperRules.infer(1.0 / 3.0, -1.0 / 3.0).0.abs() < 1e-12);
    assert!(PaperRules.infer(-2.0 / 3.0, 2.0 / 3.0).0.abs() < 1e-12);
}

/// The rule base with the table's sign flipped, i.e. the tables fed `e = x_d − x` as in
/// eq. (13) without the controller's negation (odd symmetry: same thing).
fn unflipped(e: f64, de: f64) -> (f64, f64) {
    let (u, a) = PaperRules.infer(e, de);
    (-u, a)
}

/// Regulation in free space: constant references at (1.0, 0.2), wall out of reach, the
/// arm starting `dy` off in the tangent direction.
fn tangent_setup(dy: f64) -> Setup {
    let sc = Scenario::from_toml_str(
        "[sim]\nt_end = 3.0\n[wall]\nx_e = 5.0\n[task]\nstart = [1.0, 0.2]\nnormal_target_x = 1.0\ntangent_target_y = 0.2\n",
    )
    .unwrap();
    let mut setup = sc.build(ForceShape::Step).unwrap();
    setup.initial.q = setup
        .plant
        .arm
        .inverse_kinematics(&Vector2::new(1.0, 0.2 + dy), hybrid_sim::dynamics::Elbow::Down)
        .unwrap();
    setup
}

#[test]
fn tangent_channel_decays_from_initial_error() {
    let setup = tangent_setup(0.02);
    let mut c = setup.fuzzy_controller();
    let mut tr = Trace::default();
    let out = setup.run(&mut c, &mut tr).unwrap();
    assert!(out.status.is_completed(), "{}", out.status);
    let e0 = tr.rows[0].e_t;
    assert!((e0 + 0.02).abs() < 1e-9, "{e0}");
    let late = tr
        .rows
        .iter()
        .filter(|r| r.t >= 2.0)
        .map(|r| r.e_t.abs())
        .fold(0.0, f64::max);
    assert!(late < 0.01 * e0.abs(), "tangent error after 2 s: {late} (start {e0})");
    // the error shrinks over each half second
    let at = |t: f64| tr.rows.iter().find(|r| r.t >= t).unwrap().e_t.abs();
    assert!(at(0.5) < 0.5 * e0.abs() && at(1.0) < at(0.5).max(1e-6));
    // α is logged for both channels
    assert!(tr.rows.iter().all(|r| r.alpha_t.is_some() && r.alpha_n.is_some()));
    assert!(tr.rows.iter().all(|r| r.mode == Mode::Free));

    // without the negation of the inputs the same loop runs away
    let mut bad = setup.fuzzy_controller_with(unflipped);
    let mut tr = Trace::default();
    let _ = setup.run(&mut bad, &mut tr).unwrap();
    let worst = tr.rows.iter().map(|r| r.e_t.abs()).fold(0.0, f64::max);
    assert!(
        worst > 10.0 * e0.abs(),
        "unflipped tables should diverge, max |e_T| = {worst}"
    );
}

/// In contact from the start (5 mm into the 1000 N/m wall: 5 N), step force reference 10 N.
fn force_setup(inv_ke: bool) -> Setup {
    let sc = Scenario::from_toml_str(&format!(
        "[sim]\nt_end = 3.0\n[controller]\nfuzzy_force_inv_ke = {inv_ke}\n[task]\nstart = [1.205, 0.3]\nnormal_target_x = 1.205\ntangent_target_y = 0.3\nforce_n = 10.0\n"
    ))
    .unwrap();
    sc.build(ForceShape::Step).unwrap()
}

#[test]
fn force_channel_decays_from_initial_error() {
    for inv_ke in [true, false] {
        let setup = force_setup(inv_ke);
        let mut c = setup.fuzzy_controller();
        let mut tr = Trace::default();
        let out = setup.run(&mut c, &mut tr).unwrap();
        assert!(out.status.is_completed(), "{}", out.status);
        assert_eq!(tr.rows[0].mode, Mode::Contact, "contact latched at t = 0");
        let e0 = tr.rows[0].e_f;
        assert!((e0 - 5.0).abs() < 1e-6, "{e0}");
        let late = tr
            .rows
            .iter()
            .filter(|r| r.t >= 2.0)
            .map(|r| r.e_f.abs())
            .fold(0.0, f64::max);
        // Eq. (24) as printed settles into the 2 % band. Without the 1/k̂_e the fuzzy term
        // reaches ±G_uf α u_f ≈ ±420 m/s², which at 1 kHz is a bang-bang limit cycle of
        // about ±0.3 N around f_d: decayed, but not into 2 %.
        let band = if inv_ke { 0.02 * 10.0 } else { 0.1 * e0 };
        assert!(late < band, "inv_ke = {inv_ke}: force error after 2 s: {late}");
        assert!(tr.rows.iter().all(|r| r.f > 0.0), "inv_ke = {inv_ke}: contact kept");

        let mut bad = setup.fuzzy_controller_with(unflipped);
        let mut tr = Trace::default();
        let _ = setup.run(&mut bad, &mut tr).unwrap();
        let worst = tr.rows.iter().map(|r| r.e_f.abs()).fold(0.0, f64::max);
        let lost = tr.rows.iter().any(|r| r.f <= 0.0);
        assert!(
            lost || worst > 2.0 * e0,
            "inv_ke = {inv_ke}: unflipped tables should run away (max |e_f| = {worst})"
        );
    }
}
