//! `fz trace` (issue 13): at the paper's grid points and at seeded random points, the
//! trace's own listed values reproduce `fz eval`: each firing rule's strength is the min of
//! the listed memberships of its two tests, each implied set's strength the max over the
//! rules concluding its term, and the centroid recomputed from the listed implied sets
//! (term shape, parameters, strength; min implication, max aggregation) by a 20,000-point
//! midpoint rule equals the crisp value `fz eval` prints, to 1e-6.

use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

fn fz(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_fz"))
        .args(args)
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap())
        .output()
        .expect("fz runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn tri(p: &[f64], y: f64) -> f64 {
    let (a, b, c) = (p[0], p[1], p[2]);
    if y == b {
        1.0
    } else if a < y && y < b {
        (y - a) / (b - a)
    } else if b < y && y < c {
        (c - y) / (c - b)
    } else {
        0.0
    }
}

/// The centroid of `max_i min(w_i, μ_i(y))` over `[lo, hi]`, by the midpoint rule.
fn centroid(implied: &[(Vec<f64>, f64)], lo: f64, hi: f64) -> Option<f64> {
    let n = 20_000;
    let h = (hi - lo) / n as f64;
    let (mut area, mut moment) = (0.0, 0.0);
    for i in 0..n {
        let y = lo + (i as f64 + 0.5) * h;
        let m = implied.iter().map(|(p, w)| w.min(tri(p, y))).fold(0.0, f64::max);
        area += m * h;
        moment += y * m * h;
    }
    (area > 0.0).then(|| moment / area)
}

fn check_point(e: f64, de: f64) {
    let at = format!("e={e},de={de}");
    let json: Value = serde_json::from_str(&fz(&["trace", "rules/self_tuning.fz", "--at", &at, "--json"])).unwrap();
    let eval = fz(&["eval", "rules/self_tuning.fz", "--at", &at]);
    let row: Vec<f64> = eval
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    // Memberships as listed.
    let mut mu: HashMap<(String, String), f64> = HashMap::new();
    for i in json["inputs"].as_array().unwrap() {
        for m in i["memberships"].as_array().unwrap() {
            let key = (
                i["name"].as_str().unwrap().to_string(),
                m["term"].as_str().unwrap().to_string(),
            );
            mu.insert(key, m["membership"].as_f64().unwrap());
        }
    }
    // Rules: "if de is A and e is B then u is C" (the table cells).
    let mut by_term: HashMap<(String, String), f64> = HashMap::new();
    for r in json["rules"].as_array().unwrap() {
        let text = r["text"].as_str().unwrap();
        let w: Vec<&str> = text.split_whitespace().collect();
        assert_eq!(
            (w[0], w[2], w[4], w[6], w[8]),
            ("if", "is", "and", "is", "then"),
            "{text}"
        );
        let strength = mu[&(w[1].to_string(), w[3].to_string())].min(mu[&(w[5].to_string(), w[7].to_string())]);
        assert!(
            (strength - r["strength"].as_f64().unwrap()).abs() < 1e-15,
            "{at}: {text}"
        );
        let e = by_term.entry((w[9].to_string(), w[11].to_string())).or_insert(0.0);
        *e = e.max(strength);
    }
    for (k, o) in json["outputs"].as_array().unwrap().iter().enumerate() {
        let name = o["name"].as_str().unwrap();
        let implied: Vec<(Vec<f64>, f64)> = o["implied"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| {
                assert_eq!(i["shape"], "triangle");
                let w = i["strength"].as_f64().unwrap();
                let key = (name.to_string(), i["term"].as_str().unwrap().to_string());
                assert!((by_term[&key] - w).abs() < 1e-15, "{at}: {key:?}");
                let p = i["params"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect();
                (p, w)
            })
            .collect();
        let u = o["universe"].as_array().unwrap();
        let value = o["value"].as_f64().unwrap();
        let recomputed = centroid(&implied, u[0].as_f64().unwrap(), u[1].as_f64().unwrap()).unwrap();
        assert!(
            (recomputed - row[2 + k]).abs() < 1e-6,
            "{at} {name}: {recomputed} vs fz eval {}",
            row[2 + k]
        );
        assert!((value - row[2 + k]).abs() < 1e-12, "{at} {name}");
    }
}

#[test]
fn trace_reproduces_eval_at_grid_and_random_points() {
    let grid: Vec<f64> = (0..7).map(|i| -1.0 + i as f64 / 3.0).collect();
    for &e in &grid {
        for &de in &grid {
            check_point(e, de);
        }
    }
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        -1.0 + 2.0 * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    for _ in 0..30 {
        let (e, de) = (next(), next());
        check_point(e, de);
    }
}

#[test]
fn text_trace_lists_every_stage() {
    let text = fz(&["trace", "rules/self_tuning.fz", "--at", "e=0.3,de=-0.1"]);
    for part in [
        "system self_tuning at e = 0.3, de = -0.1",
        "e = 0.3: Z 0.09999999999999984, PS 0.9000000000000001",
        "rules that fire (8; and = min, or = max",
        "  if de is Z and e is PS then u is N",
        "output u (implication = min, aggregation = max, defuzzifier = centroid):",
        "implied: ",
        "(centroid of the aggregated set)",
    ] {
        assert!(text.contains(part), "missing `{part}` in:\n{text}");
    }
}

#[test]
fn no_rule_fires_says_default() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fz-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("gap.fz");
    std::fs::write(
        &f,
        "system s { input x in [0, 10] { low = triangle(0, 0, 4) } output u in [0, 1] default 0.25 = triangles(a, b)
         if x is low then u is a }",
    )
    .unwrap();
    let text = fz(&["trace", f.to_str().unwrap(), "--at", "x=7"]);
    assert!(text.contains("u = 0.25  (no rule fires: the default 0.25)"), "{text}");
}
