//! Fixed-point C (`q15`, `q31`): integer-only code for MCUs without an FPU.
//!
//! # Scaling
//!
//! Each variable with universe `[lo, hi]` is normalised to `[-1, 1]` around its middle
//! `mid = (lo + hi) / 2` with half-width `hw = (hi - lo) / 2`; the integer `q` (`int16_t`
//! for `q15`, `int32_t` for `q31`, `B` = 15 or 31 fractional bits) stands for
//!
//! ```text
//! x = mid + hw * q / 2^B
//! ```
//!
//! so the most negative integer is `lo` and `hi` itself is just out of reach (the largest
//! integer is `hi - hw / 2^B`). For a universe `[-1, 1]` this is the ordinary Q15 / Q31
//! format. There is nothing to clip and no NaN: every integer is a value in the universe;
//! converting a physical value, the caller saturates it to the integer range (that is the
//! clipping of the floating-point versions). Outputs use the same scaling; a centroid at
//! `hi` saturates to `2^B - 1`. The header of each generated file lists `mid` and `hw` of
//! every variable.
//!
//! # Arithmetic
//!
//! Memberships and firing strengths are unsigned integers with `F` fractional bits (`F` = 15
//! for q15, 30 for q31). An input's segment is found by comparisons with the peaks rounded
//! up to the integer grid (exact: `q >= ceil(p)` iff `q >= p`), and its upper membership is
//! `(d R + O + 2^(S-1)) >> S` with `d` the distance to the segment's start and `R`, `O`
//! precomputed (no division); the lower one is `2^F` minus it, so the two sum to one
//! exactly. `min` is exact, products round to nearest. The closed-form centroid (see
//! `docs/codegen.md`) accumulates integer coefficients times its pieces in `int64_t`; the
//! one division per output is the centroid's `moment / area`. Every intermediate is
//! range-checked by the generator (no overflow for any input; the checks are in this
//! module), every final value saturated. q15 needs 32-bit multiplies and a 64-bit
//! accumulator and divide; q31 64-bit multiplies.
//!
//! # The error bound
//!
//! Against the exact result (the f64 interpreter, to its rounding), at any input, each
//! output is within the bound the generator states in the header, derived here from the
//! structure (see [`bound`]):
//!
//! 1. membership error `e_μ` (the rounding of `R`, `O` and of the shift), then the firing
//!    strengths `e_s` (`min` keeps it, each product and weight adds to it) and the levels
//!    (`max` keeps it);
//! 2. the pieces of the closed form are Lipschitz in the levels (`|d/dl| ≤ 2`, `3`, `1`),
//!    which bounds the error of the computed area `E_A` and moment `E_M` (with the
//!    coefficients' and the prescaling's rounding);
//! 3. in a triangular partition the larger of an input's two memberships is at least 1/2,
//!    so if every cell has a rule for the output, some rule fires with strength
//!    `L ≥ w_min / 2` (min AND) or `w_min / 2^n` (product), and the exact area is at least
//!    the area `A_min` of one such implied set; the normalised centroid `c = M / A` lies
//!    in `[-1, 1]`, so `|M̃/Ã - M/A| ≤ (E_M + E_A) / (A_min - E_A)`;
//! 4. plus one unit of the output's last place (rounding of the quotient, saturation at
//!    `hi`), all scaled by `hw`.
//!
//! Where a cell has no rule for an output (or weight 0) the output jumps to its default
//! where nothing fires, and no bound holds near that boundary; the header says so.

use super::{corner_terms, Number, OutPlan, Piece};
use crate::model::*;
use crate::plan::{peaks, Grid};
use std::fmt::Write as _;

/// The parameters of one fixed-point type.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fx {
    /// Fractional bits of inputs and outputs.
    pub(crate) b: u32,
    /// Fractional bits of memberships and strengths.
    pub(crate) f: u32,
    /// The unsigned type of membership arithmetic.
    uty: &'static str,
    /// The signed type holding an input as an integer.
    ity: &'static str,
    /// Largest value of `uty` plus one, as f64 (for the range checks).
    umax: f64,
}

impl Fx {
    pub(crate) fn of(number: Number) -> Fx {
        match number {
            Number::Q15 => Fx {
                b: 15,
                f: 15,
                uty: "uint32_t",
                ity: "int32_t",
                umax: 2f64.powi(32),
            },
            _ => Fx {
                b: 31,
                f: 30,
                uty: "uint64_t",
                ity: "int64_t",
                umax: 2f64.powi(64),
            },
        }
    }
    fn one(self) -> f64 {
        2f64.powi(self.f as i32)
    }
}

/// Normalised coordinate of `x` in the universe, times `2^b`.
pub(crate) fn norm(u: Universe, x: f64, b: u32) -> f64 {
    let mid = 0.5 * (u.lo + u.hi);
    let hw = 0.5 * (u.hi - u.lo);
    (x - mid) / hw * 2f64.powi(b as i32)
}

/// The integer tables of one input: segment starts `T`, slopes `R`, offsets `O`, the shift
/// `S`, and the membership error in units of `2^-F`.
pub(crate) struct InputPlan {
    pub(crate) t: Vec<i64>,
    pub(crate) r: Vec<u64>,
    pub(crate) o: Vec<u64>,
    pub(crate) s: u32,
    e_mu: f64,
}

/// Why a fixed-point plan is impossible.
pub(crate) type Refusal = String;

fn input_plan(v: &Variable, fx: Fx) -> Result<InputPlan, Refusal> {
    let p: Vec<f64> = peaks(v).iter().map(|&x| norm(v.universe, x, fx.b)).collect();
    let m = p.len();
    let top = 2f64.powi(fx.b as i32);
    let mut t: Vec<i64> = p[..m - 1].iter().map(|&x| x.ceil() as i64).collect();
    t[0] = -(top as i64);
    let ends: Vec<i64> = (0..m - 1)
        .map(|k| if k + 2 < m { t[k + 1] } else { top as i64 })
        .collect();
    for k in 0..m - 1 {
        if ends[k] - t[k] < 4 {
            return Err(format!(
                "the peaks of `{}` are closer than 4 units of the last place",
                v.name
            ));
        }
    }
    let f = fx.f as i32;
    let mut s = if fx.b == 15 { 16 } else { 30 };
    loop {
        let sc = 2f64.powi(f + s as i32);
        let r: Vec<f64> = (0..m - 1).map(|k| (sc / (p[k + 1] - p[k])).round()).collect();
        let o: Vec<f64> = (0..m - 1)
            .map(|k| ((t[k] as f64 - p[k]) * sc / (p[k + 1] - p[k])).round())
            .collect();
        let worst = (0..m - 1)
            .map(|k| (ends[k] - t[k] - 1) as f64 * r[k] + o[k] + 2f64.powi(s as i32 - 1))
            .fold(0.0, f64::max);
        if worst < fx.umax / 2.0 {
            let dmax = (0..m - 1).map(|k| (ends[k] - t[k]) as f64).fold(0.0, f64::max);
            // Shift rounding, R and O rounding, and a margin for the f64 peaks.
            let e_mu = 0.5 + (dmax * 0.5 + 0.5) / 2f64.powi(s as i32) + 1e-6;
            return Ok(InputPlan {
                t,
                r: r.iter().map(|&x| x as u64).collect(),
                o: o.iter().map(|&x| x as u64).collect(),
                s,
                e_mu,
            });
        }
        if s <= 8 {
            return Err(format!("the terms of `{}` need too large a slope", v.name));
        }
        s -= 1;
    }
}

/// The integer form of one output's closed-form centroid.
pub(crate) struct OutFixed {
    /// Pieces with their coefficient (integer, scale `2^c`) for the area and the moment.
    pub(crate) area: Vec<(i64, Piece)>,
    pub(crate) moment: Vec<(i64, Piece)>,
    /// Sum aggregation: per-term integer tables (area, moment, skew) instead.
    pub(crate) sum: Option<(Vec<i64>, Vec<i64>, Vec<i64>)>,
    /// Right shift from scale `2^(c + F)` to the division's scale.
    pub(crate) pre: u32,
    /// The stated bound in output units, if one holds.
    pub(crate) bound: Option<f64>,
}

/// The largest coefficient scale `2^c` with `|K| < 2^31` and no overflow of the sum.
fn coeff_scale(max_coef: f64, sum_coef: f64, n: usize, fx: Fx) -> u32 {
    let mut c = 30u32;
    while c > 0 {
        let k = max_coef * 2f64.powi(c as i32) + 0.5;
        let acc = (sum_coef * 2f64.powi(c as i32) + n as f64) * 2f64.powi(fx.f as i32 + 1);
        if k < 2f64.powi(31) && acc < 2f64.powi(62) {
            break;
        }
        c -= 1;
    }
    c
}

/// The error bound of one output (in output units), or `None` if a cell has no rule.
fn bound(sys: &System, grid: &Grid, o: usize, fx: Fx, e_a_m: impl Fn(f64) -> (f64, f64, f64)) -> Option<f64> {
    let cells = &grid.by_output[o];
    let w_min = cells
        .iter()
        .map(|c| c.map_or(0.0, |(_, w)| w))
        .fold(f64::INFINITY, f64::min);
    if w_min.is_nan() || w_min <= 0.0 {
        return None;
    }
    let n = sys.inputs.len() as i32;
    let l_min = match sys.ops.and {
        AndOp::Min => w_min / 2.0,
        _ => w_min / 2f64.powi(n),
    };
    let (e_a, e_m, a_min) = e_a_m(l_min);
    if a_min.is_nan() || a_min <= e_a {
        return None;
    }
    let hw = 0.5 * sys.outputs[o].var.universe.width();
    let _ = fx;
    Some(((e_m + e_a) / (a_min - e_a) + 2f64.powi(-(fx.b as i32))) * hw)
}

/// The error of the strengths in units of 1, from the inputs' membership errors.
fn strength_error(sys: &System, inputs: &[InputPlan], weighted: bool, fx: Fx) -> f64 {
    let lsb = 1.0 / fx.one();
    let e: Vec<f64> = inputs.iter().map(|p| p.e_mu * lsb).collect();
    let mut s = match sys.ops.and {
        AndOp::Min => e.iter().copied().fold(0.0, f64::max),
        _ => e.iter().sum::<f64>() + (e.len() as f64 - 1.0) * 0.5 * lsb,
    };
    if weighted {
        s += lsb; // the weight's rounding and the product's
    }
    s
}

fn out_fixed(
    sys: &System,
    grid: &Grid,
    o: usize,
    plan: &OutPlan,
    inputs: &[InputPlan],
    fx: Fx,
) -> Result<Option<OutFixed>, Refusal> {
    let out = &sys.outputs[o];
    let u = out.var.universe;
    let hw = 0.5 * u.width();
    let lsb = 1.0 / fx.one();
    let weighted = super::weighted(sys, grid, o);
    let e_s = strength_error(sys, inputs, weighted, fx);
    let q: Vec<f64> = peaks(&out.var).iter().map(|&x| norm(u, x, 0)).collect();
    let nt = q.len();
    let h: Vec<f64> = q.windows(2).map(|w| w[1] - w[0]).collect();
    let top = 60 - fx.b;
    match plan {
        OutPlan::Constant => Ok(None),
        OutPlan::MaxCentroid { imp, sm, .. } => {
            if *imp != Implication::Min {
                return Err("max aggregation with product implication has no fixed-point form yet".into());
            }
            // Normalised coefficients of a' = l(2 - l), sm' = l(3 - l²), c' = c(1 - c).
            let (mut area, mut moment) = (vec![], vec![]);
            for j in 0..nt {
                let hl = if j > 0 { h[j - 1] } else { 0.0 };
                let hr = if j + 1 < nt { h[j] } else { 0.0 };
                let ql = if j > 0 { q[j - 1] } else { 0.0 };
                area.push(((hl + hr) / 2.0, Piece::A(j)));
                moment.push(((hl * ql + hr * q[j] + hr * hr) / 2.0, Piece::A(j)));
                if sm[j] {
                    moment.push(((hl * hl - hr * hr) / 6.0, Piece::Sm(j)));
                }
            }
            for k in 0..nt - 1 {
                area.push((-h[k], Piece::C(k)));
                moment.push((-h[k] * (q[k] + 0.5 * h[k]), Piece::C(k)));
            }
            let all = area.iter().chain(&moment);
            let max_coef = all.clone().map(|(c, _)| c.abs()).fold(0.0, f64::max);
            let sum_coef = area
                .iter()
                .map(|(c, _)| c.abs())
                .sum::<f64>()
                .max(moment.iter().map(|(c, _)| c.abs()).sum::<f64>());
            let c = coeff_scale(max_coef, sum_coef, area.len().max(moment.len()), fx);
            let k = |v: &[(f64, Piece)]| -> Vec<(i64, Piece)> {
                v.iter()
                    .map(|(x, p)| ((x * 2f64.powi(c as i32)).round() as i64, *p))
                    .filter(|(x, _)| *x != 0)
                    .collect()
            };
            let pre = (c + fx.f).saturating_sub(top);
            let quant = 2f64.powi(-(c as i32)) + 0.5 * 2f64.powi(-((c + fx.f - pre) as i32));
            let piece_err = |p: &Piece| match p {
                Piece::A(_) => 2.0 * e_s + 0.5 * lsb,
                Piece::Sm(_) => 3.0 * e_s + lsb,
                _ => e_s + 0.5 * lsb,
            };
            let e_of = |v: &[(f64, Piece)]| v.iter().map(|(x, p)| x.abs() * piece_err(p) + quant).sum::<f64>();
            let (e_a, e_m) = (e_of(&area), e_of(&moment));
            let bound = bound(sys, grid, o, fx, |l| {
                // One implied set at level l: (hl + hr)(l - l²/2), the smallest over terms.
                let a_min = (0..nt)
                    .map(|j| {
                        let hl = if j > 0 { h[j - 1] } else { 0.0 };
                        let hr = if j + 1 < nt { h[j] } else { 0.0 };
                        (hl + hr) * (l - 0.5 * l * l)
                    })
                    .fold(f64::INFINITY, f64::min);
                (e_a, e_m, a_min)
            });
            let _ = hw;
            Ok(Some(OutFixed {
                area: k(&area),
                moment: k(&moment),
                sum: None,
                pre,
                bound,
            }))
        }
        OutPlan::SumCentroid { imp, .. } => {
            // Per term, normalised: area and moment of the implied set per piece.
            let (mut ca, mut cm, mut cs) = (vec![], vec![], vec![]);
            for j in 0..nt {
                let hl = if j > 0 { h[j - 1] } else { 0.0 };
                let hr = if j + 1 < nt { h[j] } else { 0.0 };
                let ql = if j > 0 { q[j - 1] } else { 0.0 };
                match *imp {
                    Implication::Min => {
                        ca.push((hl + hr) / 2.0);
                        cm.push((hl * ql + hr * q[j] + hr * hr) / 2.0);
                        cs.push((hl * hl - hr * hr) / 6.0);
                    }
                    _ => {
                        ca.push(0.5 * (hl + hr));
                        cm.push(hl * (0.5 * ql + hl / 3.0) + hr * (0.5 * q[j] + hr / 6.0));
                        cs.push(0.0);
                    }
                }
            }
            let nc = grid.corners();
            let max_coef = ca.iter().chain(&cm).chain(&cs).map(|x| x.abs()).fold(0.0, f64::max);
            let c = coeff_scale(max_coef, 2.0 * max_coef * nc as f64, 2 * nc, fx);
            let ki = |v: &[f64]| -> Vec<i64> {
                v.iter()
                    .map(|x| (x * 2f64.powi(c as i32)).round() as i64)
                    .chain([0])
                    .collect()
            };
            // The sum of the sets can reach `nc` times one set: keep `moment * 2^B` in range.
            let top = top - (nc as f64).log2().ceil() as u32 - 1;
            let pre = (c + fx.f).saturating_sub(top);
            let quant = 2f64.powi(-(c as i32)) + 0.5 * 2f64.powi(-((c + fx.f - pre) as i32)) / nc as f64;
            let (pa, ps) = match *imp {
                Implication::Min => (2.0 * e_s + 0.5 * lsb, 3.0 * e_s + lsb),
                _ => (e_s, 0.0),
            };
            let ma = ca.iter().map(|x| x.abs()).fold(0.0, f64::max);
            let mm = cm.iter().map(|x| x.abs()).fold(0.0, f64::max);
            let ms = cs.iter().map(|x| x.abs()).fold(0.0, f64::max);
            let e_a = nc as f64 * (ma * pa + quant);
            let e_m = nc as f64 * (mm * pa + ms * ps + 2.0 * quant);
            let bound = bound(sys, grid, o, fx, |l| {
                let piece = match *imp {
                    Implication::Min => l * (2.0 - l),
                    _ => l,
                };
                let a_min = ca.iter().map(|x| x * piece).fold(f64::INFINITY, f64::min);
                (e_a, e_m, a_min)
            });
            Ok(Some(OutFixed {
                area: vec![],
                moment: vec![],
                sum: Some((ki(&ca), ki(&cm), ki(&cs))),
                pre,
                bound,
            }))
        }
        OutPlan::Sugeno { .. } => Err("Sugeno outputs have no fixed-point form yet".into()),
    }
}

/// Everything the fixed-point code needs, or why it cannot be had.
pub(crate) struct FixedPlan {
    pub(crate) inputs: Vec<InputPlan>,
    pub(crate) outputs: Vec<Option<OutFixed>>,
}

pub(crate) fn fixed_plan(sys: &System, grid: &Grid, plans: &[OutPlan], number: Number) -> Result<FixedPlan, Refusal> {
    let fx = Fx::of(number);
    let inputs = sys
        .inputs
        .iter()
        .map(|v| input_plan(v, fx))
        .collect::<Result<Vec<_>, _>>()?;
    let outputs = plans
        .iter()
        .enumerate()
        .map(|(o, p)| out_fixed(sys, grid, o, p, &inputs, fx))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(FixedPlan { inputs, outputs })
}

/// Whether `sys` can be emitted in fixed point, and the stated error bound of each output
/// (`None`: no bound holds, because a cell has no rule for it), in the output's units.
pub fn error_bounds(sys: &System, number: Number) -> Result<Vec<Option<f64>>, super::EmitCError> {
    let (grid, plans) = super::prepare(sys, number)?;
    let p = fixed_plan(sys, &grid, &plans, number).map_err(|why| super::refusal(sys, number, why))?;
    Ok(p.outputs
        .iter()
        .map(|o| o.as_ref().map_or(Some(0.0), |o| o.bound))
        .collect())
}

/// The scaling and the bounds, for the header comment.
pub(crate) fn header_doc(sys: &System, number: Number, plans: &[OutPlan]) -> String {
    let fx = Fx::of(number);
    let mut h = String::new();
    let _ = writeln!(
        h,
        " * Fixed point ({}): an integer q stands for x = mid + hw * q / 2^{} (mid, hw below);\n * every integer is inside the universe (nothing to clip, no NaN); a centroid at the\n * upper bound saturates to 2^{} - 1. Integer-only; one 64-bit division per output.\n *",
        number.name(),
        fx.b,
        fx.b
    );
    for v in &sys.inputs {
        let u = v.universe;
        let _ = writeln!(
            h,
            " * {:<10} mid = {}, hw = {}",
            v.name,
            crate::show::number(0.5 * (u.lo + u.hi)),
            crate::show::number(0.5 * (u.hi - u.lo))
        );
    }
    let grid = Grid::detect(sys);
    let bounds = grid.and_then(|g| fixed_plan(sys, &g, plans, number).ok());
    for (o, out) in sys.outputs.iter().enumerate() {
        let u = out.var.universe;
        let b = match bounds.as_ref().and_then(|p| p.outputs[o].as_ref()) {
            Some(OutFixed { bound: Some(b), .. }) => {
                format!("error <= {b:.3e} (stated bound against the exact result)")
            }
            Some(OutFixed { bound: None, .. }) => {
                "no error bound: a cell has no rule for it, so it jumps to its default".into()
            }
            None => "always its default".into(),
        };
        let _ = writeln!(
            h,
            " * {:<10} mid = {}, hw = {}; {b}",
            out.var.name,
            crate::show::number(0.5 * (u.lo + u.hi)),
            crate::show::number(0.5 * (u.hi - u.lo))
        );
    }
    h
}

/// The C source of a grid system in fixed point.
pub(crate) fn source(sys: &System, grid: &Grid, plans: &[OutPlan], number: Number) -> Result<String, Refusal> {
    let fx = Fx::of(number);
    let plan = fixed_plan(sys, grid, plans, number)?;
    let sfx = number.suffix();
    let io = number.c_type();
    let name = &sys.name;
    let (uty, ity) = (fx.uty, fx.ity);
    let one = 1u64 << fx.f;
    let top = 1i64 << fx.b;
    let n = grid.m.len();
    let nc = grid.corners();
    let ul = |x: u64| format!("{x}u");
    let il = |x: i64| {
        if x == i64::MIN {
            "INT64_MIN".to_string()
        } else if x < 0 && fx.b == 31 {
            format!("-{}LL", -(x as i128))
        } else if fx.b == 31 {
            format!("{x}LL")
        } else {
            format!("{x}")
        }
    };
    let mut tables = String::new();
    let mut fire = String::new();
    for (i, (v, p)) in sys.inputs.iter().zip(&plan.inputs).enumerate() {
        let ts: Vec<String> = p.t.iter().map(|&x| il(x)).collect();
        let rs: Vec<String> = p.r.iter().map(|&x| ul(x)).collect();
        let os: Vec<String> = p.o.iter().map(|&x| ul(x)).collect();
        let _ = writeln!(
            tables,
            "/* `{}`: segment starts (peaks rounded up), slopes and offsets (shift {}). */",
            v.name, p.s
        );
        let _ = writeln!(
            tables,
            "static const {ity} IN_{}_T[{}] = {{{}}};",
            v.name,
            ts.len(),
            ts.join(", ")
        );
        let _ = writeln!(
            tables,
            "static const {uty} IN_{}_R[{}] = {{{}}};",
            v.name,
            rs.len(),
            rs.join(", ")
        );
        let _ = writeln!(
            tables,
            "static const {uty} IN_{}_O[{}] = {{{}}};",
            v.name,
            os.len(),
            os.join(", ")
        );
        let cmps: Vec<String> = p.t[1..].iter().map(|&t| format!("(fz_x{i} >= {})", il(t))).collect();
        let k = if cmps.is_empty() {
            "0".to_string()
        } else {
            cmps.join(" + ")
        };
        let a = &v.name;
        let _ = writeln!(
            fire,
            "    fz_x{i} = ({ity}){a};\n    fz_k{i} = {k};\n    fz_u = (({uty})(fz_x{i} - IN_{a}_T[fz_k{i}]) * IN_{a}_R[fz_k{i}] + IN_{a}_O[fz_k{i}] + {half}) >> {s};\n    fz_m{i}[1] = fz_u > {one} ? {one} : fz_u;\n    fz_m{i}[0] = {one} - fz_m{i}[1];",
            half = ul(1u64 << (p.s - 1)),
            s = p.s,
            one = ul(one),
        );
    }
    let base: Vec<String> = (0..n)
        .map(|i| {
            if grid.strides[i] == 1 {
                format!("fz_k{i}")
            } else {
                format!("fz_k{i} * {}", grid.strides[i])
            }
        })
        .collect();
    let _ = writeln!(fire, "    fz_f.base = {};", base.join(" + "));
    let half_f = ul(one / 2);
    let mul = |a: &str, b: &str| format!("fz_mul({a}, {b})");
    for j in 0..nc {
        let terms: Vec<String> = corner_terms(grid, j)
            .into_iter()
            .map(|(i, b)| format!("fz_m{i}[{b}]"))
            .collect();
        let s = match sys.ops.and {
            AndOp::Min => terms[1..]
                .iter()
                .fold(terms[0].clone(), |acc, t| format!("fz_min({acc}, {t})")),
            _ => terms[1..].iter().fold(terms[0].clone(), |acc, t| mul(&acc, t)),
        };
        let _ = writeln!(fire, "    fz_f.s[{j}] = {s};");
    }

    let mut body = String::new();
    for (o, out) in sys.outputs.iter().enumerate() {
        let oname = &out.var.name;
        let u = out.var.universe;
        let qd = norm(u, out.default, fx.b)
            .round()
            .clamp(-(top as f64), (top - 1) as f64) as i64;
        let _ = writeln!(body, "/* `{oname}`. */\nstatic {io} out_{oname}(const fz_fired *f)\n{{");
        let Some(of) = &plan.outputs[o] else {
            let _ = writeln!(body, "    (void)f;\n    return ({io}){};\n}}\n", il(qd));
            continue;
        };
        let cells = &grid.by_output[o];
        let nt = out.var.terms.len();
        let cty = if nt < 256 { "unsigned char" } else { "unsigned short" };
        let tv: Vec<String> = cells.iter().map(|c| c.map_or(nt, |(t, _)| t).to_string()).collect();
        let _ = writeln!(
            tables,
            "/* Consequent term of `{oname}` in each cell ({nt}: no rule). */\nstatic const {cty} OUT_{oname}_TERM[{}] = {{{}}};",
            cells.len(),
            tv.join(", ")
        );
        let weighted = super::weighted(sys, grid, o);
        if weighted {
            let wv: Vec<String> = cells
                .iter()
                .map(|c| ul((c.map_or(0.0, |(_, w)| w) * one as f64).round() as u64))
                .collect();
            let _ = writeln!(
                tables,
                "static const {uty} OUT_{oname}_WEIGHT[{}] = {{{}}};",
                cells.len(),
                wv.join(", ")
            );
        }
        let corner = |j: usize| -> (String, String) {
            let off = grid.offset(j);
            let cell = if off == 0 {
                "f->base".to_string()
            } else {
                format!("f->base + {off}")
            };
            let s = if weighted {
                mul(&format!("f->s[{j}]"), &format!("OUT_{oname}_WEIGHT[{cell}]"))
            } else {
                format!("f->s[{j}]")
            };
            (format!("OUT_{oname}_TERM[{cell}]"), s)
        };
        let pieces_a = |w: &str| {
            format!(
                "(({w}) * ({two} - ({w})) + {half_f}) >> {f}",
                two = ul(2 * one),
                f = fx.f
            )
        };
        let pieces_sm = |w: &str| {
            format!(
                "(({w}) * ({three} - ((({w}) * ({w}) + {half_f}) >> {f})) + {half_f}) >> {f}",
                three = ul(3 * one),
                f = fx.f
            )
        };
        let kl = |k: i64| format!("{k}LL");
        let _ = writeln!(body, "    int64_t area = 0, moment = 0;\n    int t;");
        if let Some((ka, km, ks)) = &of.sum {
            let tab = |sx: &str, v: &[i64]| {
                let vs: Vec<String> = v.iter().map(|&x| x.to_string()).collect();
                format!(
                    "static const int32_t OUT_{oname}_{sx}[{}] = {{{}}};\n",
                    v.len(),
                    vs.join(", ")
                )
            };
            tables.push_str(&tab("AREA", ka));
            tables.push_str(&tab("MOMENT", km));
            let min_imp = sys.ops.implication == Implication::Min;
            if min_imp {
                tables.push_str(&tab("SKEW", ks));
            }
            let _ = writeln!(body, "    {uty} w, a;");
            for j in 0..nc {
                let (t, s) = corner(j);
                let _ = writeln!(body, "    t = {t};\n    w = {s};");
                if min_imp {
                    let _ = writeln!(
                        body,
                        "    a = {};\n    area += (int64_t)OUT_{oname}_AREA[t] * (int64_t)a;\n    moment += (int64_t)OUT_{oname}_MOMENT[t] * (int64_t)a + (int64_t)OUT_{oname}_SKEW[t] * (int64_t)({});",
                        pieces_a("w"),
                        pieces_sm("w")
                    );
                } else {
                    let _ = writeln!(
                        body,
                        "    area += (int64_t)OUT_{oname}_AREA[t] * (int64_t)w;\n    moment += (int64_t)OUT_{oname}_MOMENT[t] * (int64_t)w;"
                    );
                }
            }
        } else {
            let _ = writeln!(body, "    {uty} l[{}] = {{0}};", nt + 1);
            for j in 0..nc {
                let (t, s) = corner(j);
                let _ = writeln!(body, "    t = {t};\n    l[t] = fz_max(l[t], {s});");
            }
            let mut used = std::collections::BTreeSet::new();
            for (_, p) in of.area.iter().chain(&of.moment) {
                used.insert(*p);
            }
            for p in &used {
                let e = match p {
                    Piece::A(j) => format!("const int64_t a{j} = (int64_t)({});", pieces_a(&format!("l[{j}]"))),
                    Piece::Sm(j) => format!("const int64_t sm{j} = (int64_t)({});", pieces_sm(&format!("l[{j}]"))),
                    Piece::C(k) => format!(
                        "const {uty} cc{k} = fz_min(fz_min(l[{k}], l[{}]), {half_f});\n    const int64_t c{k} = (int64_t)((cc{k} * ({one} - cc{k}) + {half_f}) >> {f});",
                        k + 1,
                        one = ul(one),
                        f = fx.f
                    ),
                    Piece::Cm(_) => unreachable!("product implication is refused"),
                };
                let _ = writeln!(body, "    {e}");
            }
            let name_of = |p: &Piece| match p {
                Piece::A(j) => format!("a{j}"),
                Piece::Sm(j) => format!("sm{j}"),
                Piece::C(k) => format!("c{k}"),
                Piece::Cm(k) => format!("cm{k}"),
            };
            let sum = |v: &[(i64, Piece)]| -> String {
                v.iter()
                    .map(|(k, p)| format!("{} * {}", kl(*k), name_of(p)))
                    .collect::<Vec<_>>()
                    .join("\n        + ")
            };
            let _ = writeln!(
                body,
                "    (void)t;\n    area = {};\n    moment = {};",
                sum(&of.area),
                sum(&of.moment)
            );
        }
        let _ = writeln!(
            body,
            "    return fz_centroid(area, moment, {pre}, {d});\n}}\n",
            pre = of.pre,
            d = il(qd)
        );
    }

    let mut src = String::new();
    let _ = writeln!(
        src,
        "/* {name}{sfx}.c: fuzzy system `{name}` in fixed point ({}), generated by `fz emit c`.\n * Do not edit. Integer-only; see {name}{sfx}.h for the scaling and the error bound. */",
        number.name()
    );
    let _ = writeln!(src, "#include \"{name}{sfx}.h\"\n");
    let all = format!("{fire}{body}");
    if all.contains("fz_min(") {
        let _ = writeln!(src, "static {uty} fz_min({uty} a, {uty} b) {{ return a < b ? a : b; }}");
    }
    if all.contains("fz_max(") {
        let _ = writeln!(src, "static {uty} fz_max({uty} a, {uty} b) {{ return a > b ? a : b; }}");
    }
    if all.contains("fz_mul(") {
        let _ = writeln!(
            src,
            "/* a * b of two values with {f} fractional bits, rounded to nearest. */\nstatic {uty} fz_mul({uty} a, {uty} b) {{ return (a * b + {half_f}) >> {f}; }}",
            f = fx.f
        );
    }
    let maxq = il(top - 1);
    let minq = il(-top);
    let _ = writeln!(
        src,
        "/* moment / area (both scaled by the same power of two, area > 0 unless nothing fired),\n * as an output integer: the one division, rounded to nearest, saturated. */\nstatic {io} fz_centroid(int64_t area, int64_t moment, int pre, {io} dflt)\n{{\n    int64_t num, q;\n    if (pre > 0) {{\n        const int64_t h = (int64_t)1 << (pre - 1);\n        area = (area + h) >> pre;\n        moment = moment >= 0 ? (moment + h) >> pre : -((-moment + h) >> pre);\n    }}\n    if (area <= 0) {{\n        return dflt;\n    }}\n    num = moment * ((int64_t)1 << {b});\n    q = (2 * num + (num >= 0 ? area : -area)) / (2 * area);\n    return ({io})(q > {maxq} ? {maxq} : (q < {minq} ? {minq} : q));\n}}\n",
        b = fx.b
    );
    src.push_str(&tables);
    src.push_str("\n/* What the outputs need from the inputs. */\ntypedef struct {\n    int base;\n");
    let _ = writeln!(src, "    {uty} s[{nc}];\n}} fz_fired;\n");
    src.push_str(&body);
    let params: Vec<String> = sys.inputs.iter().map(|v| format!("{io} {}", v.name)).collect();
    let _ = writeln!(
        src,
        "void {name}_infer{sfx}({}, {name}_output{sfx} *fz_out)\n{{",
        params.join(", ")
    );
    let xs: Vec<String> = (0..n).map(|i| format!("fz_x{i}")).collect();
    let ks: Vec<String> = (0..n).map(|i| format!("fz_k{i}")).collect();
    let ms: Vec<String> = (0..n).map(|i| format!("fz_m{i}[2]")).collect();
    let _ = writeln!(
        src,
        "    fz_fired fz_f;\n    {ity} {};\n    int {};\n    {uty} fz_u, {};",
        xs.join(", "),
        ks.join(", "),
        ms.join(", ")
    );
    src.push_str(&fire);
    for o in &sys.outputs {
        let _ = writeln!(src, "    fz_out->{0} = out_{0}(&fz_f);", o.var.name);
    }
    src.push_str("}\n");
    Ok(src)
}
