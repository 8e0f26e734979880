//! The interpreter against independent reference data, and robustness of the front end.

use fuzzy_dsl::interpret;
use integration_tests::{reference_grid, workspace_root};
use rayon::prelude::*;

fn paper_source() -> String {
    std::fs::read_to_string(workspace_root().join("rules/self_tuning.fz")).expect("rules/self_tuning.fz")
}

/// Said by every failure of the reference tests.
const PAPER_NOTE: &str = "this file is the paper's Tables 1 and 2 as printed, and the reference is computed from the printed tables, so an edited table fails here by design (README: Editing rules and reviewing the change)";

/// `rules/self_tuning.fz` against `tests/data/self_tuning_grid.csv` (numpy trapezoid rule on
/// 1,000,001 points, cross-checked with pyfuzzylite): every row to 1e-9.
#[test]
fn paper_system_matches_reference_grid() {
    let (model, _) = fuzzy_dsl::load("rules/self_tuning.fz", &paper_source()).expect("valid");
    let sys = model.system("self_tuning").expect("system");
    let rows = reference_grid();
    assert_eq!(rows.len(), 25 * 25 + 49);
    for [e, de, u, alpha] in rows {
        let out = interpret::evaluate(sys, &[e, de]).expect("two inputs");
        assert!(
            (out[0] - u).abs() < 1e-9,
            "rules/self_tuning.fz: u({e}, {de}) = {}, expected {u} (tests/data/self_tuning_grid.csv); {PAPER_NOTE}",
            out[0]
        );
        assert!(
            (out[1] - alpha).abs() < 1e-9,
            "rules/self_tuning.fz: alpha({e}, {de}) = {}, expected {alpha} (tests/data/self_tuning_grid.csv); {PAPER_NOTE}",
            out[1]
        );
    }
}

/// An independent brute-force evaluation of the paper's system (its own membership
/// functions and a midpoint-rule centroid on 2,000,000 samples), at points nobody chose:
/// a seeded generator draws them.
#[test]
fn paper_system_matches_brute_force_at_random_points() {
    let (model, _) = fuzzy_dsl::load("rules/self_tuning.fz", &paper_source()).expect("valid");
    let sys = model.system("self_tuning").expect("system");
    let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let points: Vec<(f64, f64)> = (0..20).map(|_| (next() * 2.4 - 1.2, next() * 2.4 - 1.2)).collect();
    // The brute force takes most of this binary's time unoptimised: the points in parallel.
    let wants: Vec<[f64; 2]> = points.par_iter().map(|&(e, de)| brute_force(e, de)).collect();
    for (&(e, de), want) in points.iter().zip(wants) {
        let got = interpret::evaluate(sys, &[e, de]).expect("two inputs");
        assert!(
            (got[0] - want[0]).abs() < 1e-9,
            "rules/self_tuning.fz: u({e}, {de}) = {}, expected {} (brute force from the printed Table 1); {PAPER_NOTE}",
            got[0],
            want[0]
        );
        assert!(
            (got[1] - want[1]).abs() < 1e-9,
            "rules/self_tuning.fz: alpha({e}, {de}) = {}, expected {} (brute force from the printed Table 2); {PAPER_NOTE}",
            got[1],
            want[1]
        );
    }
}

/// The paper's tables, independently of the rule file: rows de PB..NB, columns e NB..PB,
/// entries as term indices (0 = NB/Z ... 6 = PB/VB).
const TABLE_U: [[usize; 7]; 7] = [
    [3, 0, 0, 0, 0, 0, 0],
    [6, 3, 1, 1, 1, 1, 0],
    [6, 4, 3, 2, 2, 1, 0],
    [6, 4, 4, 3, 2, 2, 0],
    [6, 5, 4, 4, 3, 2, 0],
    [6, 5, 5, 5, 5, 3, 0],
    [6, 6, 6, 6, 6, 6, 3],
];
const TABLE_ALPHA: [[usize; 7]; 7] = [
    [0, 2, 3, 5, 6, 6, 6],
    [1, 2, 4, 5, 5, 6, 6],
    [1, 2, 1, 6, 5, 4, 6],
    [2, 3, 4, 0, 4, 3, 2],
    [6, 4, 5, 6, 1, 2, 1],
    [6, 6, 5, 5, 4, 2, 1],
    [6, 6, 6, 5, 3, 2, 0],
];

fn tri(x: f64, peak: f64, half: f64) -> f64 {
    (1.0 - (x - peak).abs() / half).max(0.0)
}

fn brute_force(e: f64, de: f64) -> [f64; 2] {
    let (e, de) = (e.clamp(-1.0, 1.0), de.clamp(-1.0, 1.0));
    let peaks: Vec<f64> = (0..7).map(|k| -1.0 + k as f64 / 3.0).collect();
    let mu_e: Vec<f64> = peaks.iter().map(|&p| tri(e, p, 1.0 / 3.0)).collect();
    let mu_de: Vec<f64> = peaks.iter().map(|&p| tri(de, p, 1.0 / 3.0)).collect();
    let mut out = [0.0; 2];
    for (k, (table, lo, hi)) in [(&TABLE_U, -1.0, 1.0), (&TABLE_ALPHA, 0.0, 1.0)]
        .into_iter()
        .enumerate()
    {
        let mut level = [0.0f64; 7];
        for (r, row) in table.iter().enumerate() {
            for (c, &t) in row.iter().enumerate() {
                // Row r is de's term 6 - r (PB at the top).
                level[t] = level[t].max(mu_de[6 - r].min(mu_e[c]));
            }
        }
        let half = (hi - lo) / 6.0;
        let n = 2_000_000;
        let h = (hi - lo) / n as f64;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            let y = lo + (i as f64 + 0.5) * h;
            let mut mu = 0.0f64;
            for (t, l) in level.iter().enumerate() {
                mu = mu.max(l.min(tri(y, lo + t as f64 * half, half)));
            }
            num += y * mu;
            den += mu;
        }
        out[k] = num / den;
    }
    out
}

/// Truncating the rule file at every byte, and random single-byte edits, never panic and
/// always produce either a model or an error located inside the text.
#[test]
fn mutated_rule_file_never_panics() {
    let src = paper_source();
    let bytes = src.as_bytes();
    let check = |b: &[u8]| {
        if let Err(d) = fuzzy_dsl::load_bytes("m.fz", b) {
            assert!(d.has_errors());
            for item in &d.items {
                let (line, col) = d.file.line_col(item.span.start);
                assert!(line >= 1 && col >= 1);
                assert!(d.render().contains("m.fz:"));
            }
        }
    };
    for cut in 0..bytes.len() {
        check(&bytes[..cut]);
    }
    let mut seed = 12345u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let alphabet = b" \n\t{}[]()|\\/,=-.#0123456789abzNBPSZ\xff\x00";
    for _ in 0..3000 {
        let mut m = bytes.to_vec();
        let at = next() % m.len();
        match next() % 3 {
            0 => {
                m.remove(at);
            }
            1 => m.insert(at, alphabet[next() % alphabet.len()]),
            _ => m[at] = alphabet[next() % alphabet.len()],
        }
        check(&m);
    }
}

/// Binary garbage never panics.
#[test]
fn garbage_never_panics() {
    let mut seed = 7u64;
    for len in [0usize, 1, 2, 10, 100, 1000] {
        let bytes: Vec<u8> = (0..len)
            .map(|_| {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
                (seed >> 56) as u8
            })
            .collect();
        let _ = fuzzy_dsl::load_bytes("g.fz", &bytes);
    }
}

/// `show` prints a model that reads back to the same model.
#[test]
fn show_round_trips() {
    let (model, _) = fuzzy_dsl::load("rules/self_tuning.fz", &paper_source()).expect("valid");
    let text = fuzzy_dsl::show::model_text(&model);
    let (again, _) = fuzzy_dsl::load("shown.fz", &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(strip_spans(&model), strip_spans(&again));
}

fn strip_spans(m: &fuzzy_dsl::Model) -> String {
    // Spans differ between the two texts; everything else must be equal.
    let mut m = m.clone();
    let zero = fuzzy_dsl::model::Span::default();
    for s in &mut m.systems {
        s.span = zero;
        for v in s.inputs.iter_mut().chain(s.outputs.iter_mut().map(|o| &mut o.var)) {
            v.span = zero;
            v.terms.iter_mut().for_each(|t| t.span = zero);
        }
        s.rules.iter_mut().for_each(|r| r.span = zero);
        s.tables.iter_mut().for_each(|t| t.span = zero);
    }
    format!("{m:?}")
}
