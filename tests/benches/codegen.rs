//! Cost of one evaluation of `u` and `alpha` of rules/self_tuning.fz, side by side on the
//! same 10,000 random inputs:
//!
//! 1. `generated`: the `fuzzy!` expansion;
//! 2. `hand_written`: an independent, hand-specialised implementation of the same two
//!    tables with the same exact semantics (the zero-overhead reference);
//! 3. `interpreter`: `fuzzy_dsl::interpret::Evaluator` (no allocation per call);
//! 4. `discretised_100`: the way common fuzzy libraries defuzzify: all 49 rules fired,
//!    the aggregate sampled at 100 midpoints (hand-written, no allocation).
//!
//! Then the scaling of the generated code with the number of inputs (`grid3`, `grid4`:
//! 7^3 and 7^4 rules), the grid path in `f32` (`fuzzy!(.., float = f32)`) beside the same
//! code in `f64` on the same inputs (group `f32_vs_f64_10k`), and the macro's expansion
//! time (parse + check + generate + print).
//!
//! Run: `cargo bench -p integration-tests --bench codegen`. Each criterion "time" is for
//! the whole set of 10,000 inputs, so ns per evaluation = time / 10,000 (printed at the end).

use criterion::{black_box, criterion_group, Criterion};
use std::time::{Duration, Instant};

mod paper {
    fuzzy::fuzzy!("../rules/self_tuning.fz");
}
mod grids {
    fuzzy::fuzzy!("fixtures/grid3.fz");
    fuzzy::fuzzy!("fixtures/grid4.fz");
}
/// The same three systems generated in `f32`.
mod single {
    fuzzy::fuzzy!("../rules/self_tuning.fz", float = f32);
    fuzzy::fuzzy!("fixtures/grid3.fz", float = f32);
    fuzzy::fuzzy!("fixtures/grid4.fz", float = f32);
}

const N: usize = 10_000;

/// The hand-written reference: the paper's two tables, seven evenly spaced triangles on
/// every variable, min / max / exact centroid, written directly.
mod hand {
    const STEP: f64 = 2.0 / 6.0;
    /// Input peaks as the checker computes them (`lo + k step`, the last exactly `hi`).
    const P: [f64; 7] = [
        -1.0,
        -1.0 + STEP,
        -1.0 + 2.0 * STEP,
        -1.0 + 3.0 * STEP,
        -1.0 + 4.0 * STEP,
        -1.0 + 5.0 * STEP,
        1.0,
    ];
    // Term indices: u NB NM NS Z PS PM PB = 0..6; alpha Z VS S SB MB B VB = 0..6.
    // Rows as printed in the paper: de = PB (top) ... NB; columns e = NB ... PB.
    #[rustfmt::skip]
    const U: [[u8; 7]; 7] = [
        [3, 0, 0, 0, 0, 0, 0],
        [6, 3, 1, 1, 1, 1, 0],
        [6, 4, 3, 2, 2, 1, 0],
        [6, 4, 4, 3, 2, 2, 0],
        [6, 5, 4, 4, 3, 2, 0],
        [6, 5, 5, 5, 5, 3, 0],
        [6, 6, 6, 6, 6, 6, 3],
    ];
    #[rustfmt::skip]
    const A: [[u8; 7]; 7] = [
        [0, 2, 3, 5, 6, 6, 6],
        [1, 2, 4, 5, 5, 6, 6],
        [1, 2, 1, 6, 5, 4, 6],
        [2, 3, 4, 0, 4, 3, 2],
        [6, 4, 5, 6, 1, 2, 1],
        [6, 6, 5, 5, 4, 2, 1],
        [6, 6, 6, 5, 3, 2, 0],
    ];

    /// Segment index and the memberships of the two active terms.
    #[inline(always)]
    fn locate(x: f64) -> (usize, f64, f64) {
        let x = x.clamp(-1.0, 1.0);
        let k = (((x + 1.0) * 3.0) as usize).min(5);
        let t = (x - P[k]) / (P[k + 1] - P[k]);
        (k, 1.0 - t, t)
    }

    /// Exact centroid of max_j min(l_j, T_j) for seven evenly spaced triangles from `lo`
    /// with spacing `h`: on each segment [a, b] levels of the falling and rising term,
    /// ∫ max(min(a, 1-t), min(b, t)) = G(a) + S(b) - C(min(a, b, 1/2)).
    #[inline(always)]
    fn centroid(l: &[f64; 8], lo: f64, h: f64) -> f64 {
        let (mut area, mut moment) = (0.0, 0.0);
        for k in 0..6 {
            let (a, b) = (l[k], l[k + 1]);
            let c = a.min(b).min(0.5);
            let cc = c - c * c;
            let ar = a - 0.5 * a * a + b - 0.5 * b * b - cc;
            let m = 0.5 * a - 0.5 * a * a + a * a * a / 6.0 + 0.5 * b - b * b * b / 6.0 - 0.5 * cc;
            area += ar;
            moment += (lo + k as f64 * h) * ar + h * m;
        }
        if area > 0.0 {
            (moment / area).clamp(lo, lo + 6.0 * h)
        } else {
            0.0
        }
    }

    #[inline]
    pub fn infer(e: f64, de: f64) -> (f64, f64) {
        if e.is_nan() || de.is_nan() {
            return (0.0, 0.0);
        }
        let (ke, e0, e1) = locate(e);
        let (kd, d0, d1) = locate(de);
        let cells = [
            (ke, kd, e0.min(d0)),
            (ke, kd + 1, e0.min(d1)),
            (ke + 1, kd, e1.min(d0)),
            (ke + 1, kd + 1, e1.min(d1)),
        ];
        let (mut lu, mut la) = ([0.0f64; 8], [0.0f64; 8]);
        for (ie, id, w) in cells {
            let tu = U[6 - id][ie] as usize;
            let ta = A[6 - id][ie] as usize;
            lu[tu] = lu[tu].max(w);
            la[ta] = la[ta].max(w);
        }
        (centroid(&lu, -1.0, 1.0 / 3.0), centroid(&la, 0.0, 1.0 / 6.0))
    }

    /// The discretised variant: every rule fired with a general triangle membership, the
    /// aggregate sampled at 100 midpoints of the output universe.
    pub fn infer_discretised(e: f64, de: f64) -> (f64, f64) {
        if e.is_nan() || de.is_nan() {
            return (0.0, 0.0);
        }
        fn tri(a: f64, b: f64, c: f64, x: f64) -> f64 {
            if x == b {
                1.0
            } else if a < x && x < b {
                (x - a) / (b - a)
            } else if b < x && x < c {
                (c - x) / (c - b)
            } else {
                0.0
            }
        }
        let term = |lo: f64, h: f64, j: usize, y: f64| {
            let b = lo + j as f64 * h;
            tri(b - h, b, b + h, y)
        };
        let (e, de) = (e.clamp(-1.0, 1.0), de.clamp(-1.0, 1.0));
        let (mut lu, mut la) = ([0.0f64; 7], [0.0f64; 7]);
        for id in 0..7 {
            let md = term(-1.0, STEP, id, de);
            for ie in 0..7 {
                let w = md.min(term(-1.0, STEP, ie, e));
                let tu = U[6 - id][ie] as usize;
                let ta = A[6 - id][ie] as usize;
                lu[tu] = lu[tu].max(w);
                la[ta] = la[ta].max(w);
            }
        }
        let cog = |l: &[f64; 7], lo: f64, h: f64| {
            let step = 6.0 * h / 100.0;
            let (mut s, mut sy) = (0.0, 0.0);
            for i in 0..100 {
                let y = lo + (i as f64 + 0.5) * step;
                let mut m = 0.0f64;
                for (j, &lj) in l.iter().enumerate() {
                    m = m.max(lj.min(term(lo, h, j, y)));
                }
                s += m;
                sy += y * m;
            }
            if s > 0.0 {
                sy / s
            } else {
                0.0
            }
        };
        (cog(&lu, -1.0, STEP), cog(&la, 0.0, 1.0 / 6.0))
    }
}

struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn inputs(n_in: usize) -> Vec<Vec<f64>> {
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    (0..N)
        .map(|_| (0..n_in).map(|_| -1.1 + 2.2 * rng.unit()).collect())
        .collect()
}

fn load(path: &str, src: &str) -> fuzzy_dsl::Model {
    fuzzy_dsl::load(path, src)
        .unwrap_or_else(|d| panic!("{}", d.render()))
        .0
}

const PAPER: &str = include_str!("../../rules/self_tuning.fz");
const GRID3: &str = include_str!("../fixtures/grid3.fz");
const GRID4: &str = include_str!("../fixtures/grid4.fz");

fn paper_bench(c: &mut Criterion) {
    let xs = inputs(2);
    let pairs: Vec<(f64, f64)> = xs.iter().map(|v| (v[0], v[1])).collect();
    let model = load("rules/self_tuning.fz", PAPER);
    let sys = &model.systems[0];
    // The three exact versions agree (the generated one is tested to 1e-12 elsewhere).
    let mut ev = fuzzy_dsl::interpret::Evaluator::new(sys);
    for &(e, de) in &pairs {
        let g = paper::self_tuning::infer(e, de);
        let h = hand::infer(e, de);
        let i = ev.evaluate(&[e, de]).unwrap();
        assert!(
            (g.u - h.0).abs() < 1e-12 && (g.alpha - h.1).abs() < 1e-12,
            "hand-written differs at {e} {de}"
        );
        assert!((g.u - i[0]).abs() < 1e-12 && (g.alpha - i[1]).abs() < 1e-12);
    }
    let mut group = c.benchmark_group("self_tuning_10k");
    group.bench_function("generated", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(e, de) in black_box(&pairs) {
                let o = paper::self_tuning::infer(e, de);
                acc += o.u + o.alpha;
            }
            acc
        })
    });
    group.bench_function("hand_written", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(e, de) in black_box(&pairs) {
                let (u, a) = hand::infer(e, de);
                acc += u + a;
            }
            acc
        })
    });
    group.bench_function("interpreter", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(e, de) in black_box(&pairs) {
                let o = ev.evaluate(&[e, de]).unwrap();
                acc += o[0] + o[1];
            }
            acc
        })
    });
    group.bench_function("discretised_100", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(e, de) in black_box(&pairs) {
                let (u, a) = hand::infer_discretised(e, de);
                acc += u + a;
            }
            acc
        })
    });
    group.finish();
}

fn scaling_bench(c: &mut Criterion) {
    let x3 = inputs(3);
    let x4 = inputs(4);
    let mut group = c.benchmark_group("scaling_10k");
    group.bench_function("grid3_generated", |b| {
        b.iter(|| {
            black_box(&x3)
                .iter()
                .map(|v| grids::grid3::infer(v[0], v[1], v[2]).y)
                .sum::<f64>()
        })
    });
    group.bench_function("grid4_generated", |b| {
        b.iter(|| {
            black_box(&x4)
                .iter()
                .map(|v| grids::grid4::infer(v[0], v[1], v[2], v[3]).y)
                .sum::<f64>()
        })
    });
    let m3 = load("grid3.fz", GRID3);
    let m4 = load("grid4.fz", GRID4);
    let mut e3 = fuzzy_dsl::interpret::Evaluator::new(&m3.systems[0]);
    let mut e4 = fuzzy_dsl::interpret::Evaluator::new(&m4.systems[0]);
    group.bench_function("grid3_interpreter", |b| {
        b.iter(|| black_box(&x3).iter().map(|v| e3.evaluate(v).unwrap()[0]).sum::<f64>())
    });
    group.bench_function("grid4_interpreter", |b| {
        b.iter(|| black_box(&x4).iter().map(|v| e4.evaluate(v).unwrap()[0]).sum::<f64>())
    });
    group.finish();
}

/// The grid path in `f32` and in `f64`, side by side on the same inputs (the `f32` inputs
/// are the `f64` ones rounded, converted before timing).
fn f32_bench(c: &mut Criterion) {
    let x2 = inputs(2);
    let x3 = inputs(3);
    let x4 = inputs(4);
    let single =
        |xs: &[Vec<f64>]| -> Vec<Vec<f32>> { xs.iter().map(|v| v.iter().map(|&x| x as f32).collect()).collect() };
    let (y2, y3, y4) = (single(&x2), single(&x3), single(&x4));
    let mut group = c.benchmark_group("f32_vs_f64_10k");
    group.bench_function("self_tuning_f64", |b| {
        b.iter(|| {
            black_box(&x2)
                .iter()
                .map(|v| {
                    let o = paper::self_tuning::infer(v[0], v[1]);
                    o.u + o.alpha
                })
                .sum::<f64>()
        })
    });
    group.bench_function("self_tuning_f32", |b| {
        b.iter(|| {
            black_box(&y2)
                .iter()
                .map(|v| {
                    let o = single::self_tuning::infer(v[0], v[1]);
                    o.u + o.alpha
                })
                .sum::<f32>()
        })
    });
    group.bench_function("grid3_f64", |b| {
        b.iter(|| {
            black_box(&x3)
                .iter()
                .map(|v| grids::grid3::infer(v[0], v[1], v[2]).y)
                .sum::<f64>()
        })
    });
    group.bench_function("grid3_f32", |b| {
        b.iter(|| {
            black_box(&y3)
                .iter()
                .map(|v| single::grid3::infer(v[0], v[1], v[2]).y)
                .sum::<f32>()
        })
    });
    group.bench_function("grid4_f64", |b| {
        b.iter(|| {
            black_box(&x4)
                .iter()
                .map(|v| grids::grid4::infer(v[0], v[1], v[2], v[3]).y)
                .sum::<f64>()
        })
    });
    group.bench_function("grid4_f32", |b| {
        b.iter(|| {
            black_box(&y4)
                .iter()
                .map(|v| single::grid4::infer(v[0], v[1], v[2], v[3]).y)
                .sum::<f32>()
        })
    });
    group.finish();
}

fn expansion_bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("expansion");
    for (name, path, src) in [
        ("self_tuning", "rules/self_tuning.fz", PAPER),
        ("grid3", "grid3.fz", GRID3),
        ("grid4", "grid4.fz", GRID4),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                fuzzy_dsl::codegen::generate(&load(path, black_box(src)))
                    .to_string()
                    .len()
            })
        });
    }
    group.finish();
}

/// A plain summary in ns per evaluation, from a simple timing loop (the criterion figures
/// above are the careful ones; this table is what docs/codegen.md quotes next to them).
fn summary() {
    fn time<F: FnMut() -> f64>(mut f: F) -> f64 {
        let mut best = f64::INFINITY;
        for _ in 0..15 {
            let t = Instant::now();
            black_box(f());
            best = best.min(t.elapsed().as_secs_f64());
        }
        best * 1e9 / N as f64
    }
    let xs = inputs(2);
    let pairs: Vec<(f64, f64)> = xs.iter().map(|v| (v[0], v[1])).collect();
    let model = load("rules/self_tuning.fz", PAPER);
    let mut ev = fuzzy_dsl::interpret::Evaluator::new(&model.systems[0]);
    let g = time(|| {
        pairs
            .iter()
            .map(|&(e, d)| {
                let o = paper::self_tuning::infer(e, d);
                o.u + o.alpha
            })
            .sum()
    });
    let h = time(|| {
        pairs
            .iter()
            .map(|&(e, d)| {
                let o = hand::infer(e, d);
                o.0 + o.1
            })
            .sum()
    });
    let i = time(|| {
        pairs
            .iter()
            .map(|&(e, d)| {
                let o = ev.evaluate(&[e, d]).unwrap();
                o[0] + o[1]
            })
            .sum()
    });
    let s = time(|| {
        pairs
            .iter()
            .map(|&(e, d)| {
                let o = hand::infer_discretised(e, d);
                o.0 + o.1
            })
            .sum()
    });
    let x3 = inputs(3);
    let x4 = inputs(4);
    let g3 = time(|| x3.iter().map(|v| grids::grid3::infer(v[0], v[1], v[2]).y).sum());
    let g4 = time(|| x4.iter().map(|v| grids::grid4::infer(v[0], v[1], v[2], v[3]).y).sum());
    let gu = time(|| pairs.iter().map(|&(e, d)| paper::self_tuning::infer_u(e, d)).sum());
    let p32: Vec<(f32, f32)> = pairs.iter().map(|&(e, d)| (e as f32, d as f32)).collect();
    let y3: Vec<Vec<f32>> = x3.iter().map(|v| v.iter().map(|&x| x as f32).collect()).collect();
    let y4: Vec<Vec<f32>> = x4.iter().map(|v| v.iter().map(|&x| x as f32).collect()).collect();
    let g32 = time(|| {
        p32.iter()
            .map(|&(e, d)| {
                let o = single::self_tuning::infer(e, d);
                f64::from(o.u + o.alpha)
            })
            .sum()
    });
    let g3_32 = time(|| {
        y3.iter()
            .map(|v| f64::from(single::grid3::infer(v[0], v[1], v[2]).y))
            .sum()
    });
    let g4_32 = time(|| {
        y4.iter()
            .map(|v| f64::from(single::grid4::infer(v[0], v[1], v[2], v[3]).y))
            .sum()
    });
    let expand = |path: &str, src: &str| {
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let t = Instant::now();
            black_box(fuzzy_dsl::codegen::generate(&load(path, src)).to_string().len());
            best = best.min(t.elapsed().as_secs_f64());
        }
        best * 1e3
    };
    println!("\nns per evaluation (best of 15 passes over {N} inputs):");
    println!(
        "  self_tuning u+alpha  generated {g:7.1}  hand-written {h:7.1}  interpreter {i:7.1}  discretised(100) {s:7.1}"
    );
    println!("  generated / hand-written = {:.3}", g / h);
    println!("  self_tuning u only   generated {gu:7.1}");
    println!("  grid3 (343 rules)    generated {g3:7.1}");
    println!("  grid4 (2401 rules)   generated {g4:7.1}");
    println!("  f32 (float = f32)    self_tuning {g32:7.1}  grid3 {g3_32:7.1}  grid4 {g4_32:7.1}");
    println!(
        "expansion (load + generate + print), ms: self_tuning {:.2}  grid3 {:.2}  grid4 {:.2}",
        expand("rules/self_tuning.fz", PAPER),
        expand("grid3.fz", GRID3),
        expand("grid4.fz", GRID4)
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = paper_bench, scaling_bench, f32_bench, expansion_bench
}

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    summary();
}
