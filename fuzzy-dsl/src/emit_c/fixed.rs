//! Fixed-point C (`q15`, `q31`): integer-only code for MCUs without an FPU.
//!
//! This module is the grid strategy (and what both strategies share: the scaling, the
//! types, the Sugeno tables, the stated bounds [`stated_bounds`] and [`mass_at`]); systems
//! outside the grid go through the general one, `fixed_general.rs`, whose bounds hold per
//! point ([`PerPoint`]).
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
//! one division per output is the centroid's `moment / area` (product implication with
//! max aggregation adds one per pair of neighbouring output terms, the apex of their
//! overlap; a Sugeno weighted sum needs none, a weighted average one). Every intermediate is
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
//! Product implication (max aggregation): the pieces are the levels `l_j` (error `e_s`) and,
//! per pair of neighbours, the overlap `r = l_k l_k+1 / (l_k + l_k+1)` and `r t` with
//! `t = l_k / (l_k + l_k+1)`; both are 1-Lipschitz in the levels in the max norm (the
//! partial derivatives' magnitudes sum to `(a² + b²) / (a + b)² ≤ 1`, resp. at most 1), and
//! computing them (`t` rounded, `r = l_k+1 t`, `r t`, each product rounded) adds one and two
//! units of `2^-F`. One implied set at level `l` has area `(h_j-1 + h_j) l / 2`.
//!
//! Every output may set its own implication, aggregation and defuzzifier (`with ...`), each
//! planned as above; `lock_range` is the saturation (Mamdani values lie in the universe
//! anyway); an output with `lock_previous` (state) makes the system general
//! ([`super::fixed_general`] keeps the state), Sugeno outputs with an aggregation of their
//! own are refused by name.
//!
//! # Sugeno outputs
//!
//! Each term's value, in units of the output's half-width `hw` (for the weighted average
//! also minus its middle), is linear in the normalised inputs `u_i = q_i / 2^B`:
//! `Z_t = K0_t + Σ K_ti u_i`. The generator stores `K0_t` at scale `2^(B+c)` and `K_ti` at
//! `2^c` (`c` as large as keeps `Σ` below `2^62`) and rounds the sum to the values' scale
//! `2^(B+g)` (`g` guard bits, as many as keep `Σ w Z` below `2^61`; negative for q31), so
//! `|Z̃_t - Z_t| ≤ e_z = 2^-(B+c)/2 + n 2^-c / 2 + 2^-(B+g) / 2`. The weights `w_j` are
//! the firing strengths times the rule weights (error `e_w = e_s`, F bits).
//!
//! - **Weighted average** `y = Σ w Z / Σ w`: `ỹ - y = Σ w̃ (Z̃ - y) / Σ w̃`, and since
//!   `Σ w (Z - y) = 0`, `|ỹ - y| ≤ e_z + 2^n e_w S / (D - 2^n e_w)`, with `S` the spread of
//!   the used terms' values over the inputs' box (at its corners) and `D` the lower bound of
//!   the exact `Σ w` from the partition argument: `w_min / 2` (min AND), `w_min` (product
//!   AND: the corners' products sum to 1). Plus the quotient's rounding and the saturation.
//! - **Weighted sum** `y = Σ w Z - mid / hw`: no division, a rounding shift;
//!   `|ỹ - y| ≤ 2^n e_w max|Z| + (D_max + 2^n e_w) e_z` plus the roundings, with
//!   `D_max = w_max` (product AND) or `2^(n-1) w_max` (min AND, each corner's min is at
//!   most the first input's membership).
//!
//! The exact value must lie in the universe for saturation not to change it: the generator
//! checks the terms' reach (the average is a convex combination of them; the sum within
//! `[D_max min(0, Z), D_max max(0, Z)]`) and refuses an output that can leave it, naming
//! the value, unless it sets `lock_range` (the interpreter then clips, as saturation does).
//!
//! Where a cell has no rule for an output (or weight 0) the output jumps to its default
//! where nothing fires: the limit of the centroid as the strengths go to 0 is that of the
//! last sets firing, not the default (`grid_product` in `grid_variants.fz`: at `a = 5`,
//! `b = -1` only the empty cell `(N, M)` fires, the default is 0.5, and just left of
//! `a = 5` the set `S` alone fires, centroid 1/6). No bound holds for every input there; a
//! quotient's bound of step 3 holds per point with the exact area `A` of the point
//! instead of `A_min` ([`PerPoint`]: `hw ((E_M + E_A) / (A - E_A) + 2^-B)`, none where
//! `A <= E_A`, the neighbourhood of the jump, where a strength that is exact but of the
//! order of its rounding error decides between the default and a centroid). The header
//! states it.

use super::{corner_terms, EmitCError, Number, OutPlan};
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
    pub(crate) uty: &'static str,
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

/// One piece of the integer closed form of a max aggregate (scale `2^F`, values in
/// `[0, 2]`), per term `j` or neighbour pair `k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum FPiece {
    /// Min implication: `a' = l (2 - l)` of term `j`.
    A(usize),
    /// Min implication: `sm' = l (3 - l²)` of term `j`.
    Sm(usize),
    /// Min implication: `c' = c (1 - c)`, `c = min(l_k, l_k+1, 1/2)`.
    C(usize),
    /// Product implication: the level `l_j` itself.
    L(usize),
    /// Product implication: `r = l_k l_k+1 / (l_k + l_k+1)` (the overlap's area / (h_k / 2)),
    /// computed as `l_k+1 t` with `t = l_k / (l_k + l_k+1)`, the pair's one division.
    R(usize),
    /// Product implication: `r t` (the overlap's moment about its segment's start, with `r`).
    Rt(usize),
}

/// The integer form of one output's closed-form centroid.
pub(crate) struct OutFixed {
    /// Pieces with their coefficient (integer, scale `2^c`) for the area and the moment.
    pub(crate) area: Vec<(i64, FPiece)>,
    pub(crate) moment: Vec<(i64, FPiece)>,
    /// Sum aggregation: per-term integer tables (area, moment, skew) instead.
    pub(crate) sum: Option<(Vec<i64>, Vec<i64>, Vec<i64>)>,
    /// The output's implication.
    pub(crate) imp: Implication,
    /// Right shift from scale `2^(c + F)` to the division's scale.
    pub(crate) pre: u32,
    /// A Sugeno output: its integer tables instead of the centroid's.
    pub(crate) sugeno: Option<SugenoFixed>,
    /// The stated bound in output units, if one holds for every input.
    pub(crate) bound: Option<f64>,
    /// The bound at each point from the exact area (or `Σ w`) there, for a quotient
    /// (centroid, weighted average): what holds where a cell without a rule leaves no bound
    /// for every input ([`PerPoint`]; none at the points where the exact area is at most
    /// its computed error, the neighbourhood of the jump to the default).
    pub(crate) per_point: Option<PerPoint>,
}

/// The integer form of a Sugeno output (weighted average or weighted sum). Each term's value
/// `z_t(x) = c_t + Σ a_ti x_i`, over the output's half-width `hw` (and, for the average,
/// minus its middle: the average of normalised values is the normalised average), is
/// `K0_t + Σ K_ti u_i` in the inputs' normalised coordinates `u_i = q_i / 2^B`.
pub(crate) struct SugenoFixed {
    /// Per term (plus the empty slot): `K0_t` at scale `2^(B + c)`, or (no linear term) the
    /// whole value at scale `2^(B + g)`.
    pub(crate) k0: Vec<i64>,
    /// Per term (plus the empty slot), per input: `K_ti` at scale `2^c`, if a term is linear.
    pub(crate) k: Option<Vec<Vec<i64>>>,
    /// `c - g`: the rounding right shift from a linear term's sum to scale `2^(B + g)`.
    pub(crate) shift: u32,
    /// Guard bits `g` of the term values (scale `2^(B + g)`; negative: coarser than `2^-B`).
    pub(crate) g: i32,
    /// Weighted average (else weighted sum).
    pub(crate) average: bool,
    /// Weighted sum: `-mid / hw` at scale `2^(B + g + F)`, added before the final shift.
    pub(crate) offset: i64,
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
    centroid_per_point(sys, o, fx, e_a, e_m).at(a_min)
}

/// The centroid's bound at a point whose exact normalised area is `A`:
/// `hw ((E_M + E_A) / (A - E_A) + 2^-B)` (module doc, steps 3 and 4, with the area at the
/// point instead of its lower bound `A_min`).
fn centroid_per_point(sys: &System, o: usize, fx: Fx, e_a: f64, e_m: f64) -> PerPoint {
    PerPoint {
        e_const: 2f64.powi(-(fx.b as i32)),
        e_num: e_m + e_a,
        e_den: e_a,
        hw: 0.5 * sys.outputs[o].var.universe.width(),
    }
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

/// Whether output `o`'s cells carry weights (any weight other than 1, or Sugeno), with the
/// output's own defuzzifier.
pub(crate) fn weighted(sys: &System, grid: &Grid, o: usize) -> bool {
    sys.output_ops(o).defuzzifier.is_sugeno()
        || grid.by_output[o].iter().any(|c| matches!(c, Some((_, w)) if *w != 1.0))
}

/// The `EmitCError::Output` of output `o` with reason `why`.
fn output_error(sys: &System, o: usize, number: Number, why: &str) -> EmitCError {
    EmitCError::Output {
        system: sys.name.clone(),
        output: sys.outputs[o].var.name.clone(),
        number: number.name(),
        why: why.into(),
    }
}

/// The output settings fixed point refuses, by name (before the grid is looked for).
pub(crate) fn check_output_ops(sys: &System, number: Number) -> Result<(), EmitCError> {
    if let Some(o) = (0..sys.outputs.len()).find(|&o| sys.sugeno_aggregation(o).is_some()) {
        return Err(output_error(sys, o, number, "a Sugeno output with an aggregation of its own (terms grouped before the weighted mean) has no fixed-point form yet"));
    }
    Ok(())
}

/// An output with `lock_previous` (a state) sends the system to the general strategy
/// ([`EmitCError::OutsideGrid`], see [`super::general_fixed`]), which keeps the state;
/// checked after the refusals both strategies share (function terms).
pub(crate) fn check_state(sys: &System, number: Number) -> Result<(), EmitCError> {
    match sys.outputs.iter().position(|out| out.ops.lock_previous) {
        Some(o) => Err(EmitCError::OutsideGrid {
            system: sys.name.clone(),
            output: sys.outputs[o].var.name.clone(),
            number: number.name(),
            why: "only the general strategy keeps a state (`lock_previous`)".into(),
        }),
        None => Ok(()),
    }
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
    let lsb = 1.0 / fx.one();
    let weighted = weighted(sys, grid, o);
    let e_s = strength_error(sys, inputs, weighted, fx);
    let top = 60 - fx.b;
    match plan {
        OutPlan::Constant => Ok(None),
        OutPlan::Sugeno {
            consts,
            coeffs,
            average,
        } => {
            let sw = SumWeights::of_grid(sys, grid, o);
            sugeno_fixed(sys, o, consts, coeffs.as_deref(), *average, e_s, &sw, fx).map(|(f, _)| Some(f))
        }
        OutPlan::MaxCentroid { imp, sm, .. } => {
            let q: Vec<f64> = peaks(&out.var).iter().map(|&x| norm(u, x, 0)).collect();
            let nt = q.len();
            let h: Vec<f64> = q.windows(2).map(|w| w[1] - w[0]).collect();
            let (mut area, mut moment) = (vec![], vec![]);
            let min_imp = *imp == Implication::Min;
            for j in 0..nt {
                let hl = if j > 0 { h[j - 1] } else { 0.0 };
                let hr = if j + 1 < nt { h[j] } else { 0.0 };
                let ql = if j > 0 { q[j - 1] } else { 0.0 };
                if min_imp {
                    // Normalised coefficients of a' = l(2 - l), sm' = l(3 - l²), c' = c(1 - c).
                    area.push(((hl + hr) / 2.0, FPiece::A(j)));
                    moment.push(((hl * ql + hr * q[j] + hr * hr) / 2.0, FPiece::A(j)));
                    if sm[j] {
                        moment.push(((hl * hl - hr * hr) / 6.0, FPiece::Sm(j)));
                    }
                } else {
                    // The scaled triangle l·T_j: area (hl + hr) l / 2, its moment.
                    area.push((0.5 * (hl + hr), FPiece::L(j)));
                    moment.push((hl * (0.5 * ql + hl / 3.0) + hr * (0.5 * q[j] + hr / 6.0), FPiece::L(j)));
                }
            }
            for k in 0..nt - 1 {
                if min_imp {
                    area.push((-h[k], FPiece::C(k)));
                    moment.push((-h[k] * (q[k] + 0.5 * h[k]), FPiece::C(k)));
                } else {
                    // The overlap min(a T_k, b T_k+1) is a triangle on the segment of height
                    // a b / (a + b) = r, apex at t = a / (a + b): area h r / 2, moment
                    // h r (q_k + h (1 + t) / 3) / 2.
                    area.push((-0.5 * h[k], FPiece::R(k)));
                    moment.push((-(0.5 * h[k] * q[k] + h[k] * h[k] / 6.0), FPiece::R(k)));
                    moment.push((-(h[k] * h[k] / 6.0), FPiece::Rt(k)));
                }
            }
            let all = area.iter().chain(&moment);
            let max_coef = all.clone().map(|(c, _)| c.abs()).fold(0.0, f64::max);
            let sum_coef = area
                .iter()
                .map(|(c, _)| c.abs())
                .sum::<f64>()
                .max(moment.iter().map(|(c, _)| c.abs()).sum::<f64>());
            let c = coeff_scale(max_coef, sum_coef, area.len().max(moment.len()), fx);
            let k = |v: &[(f64, FPiece)]| -> Vec<(i64, FPiece)> {
                v.iter()
                    .map(|(x, p)| ((x * 2f64.powi(c as i32)).round() as i64, *p))
                    .filter(|(x, _)| *x != 0)
                    .collect()
            };
            let pre = (c + fx.f).saturating_sub(top);
            let quant = 2f64.powi(-(c as i32)) + 0.5 * 2f64.powi(-((c + fx.f - pre) as i32));
            // Each piece's error: the levels' (`max` keeps e_s) times its Lipschitz constant
            // (a': 2, sm': 3, c', l, r and r t: 1, see the module doc), plus its own rounding.
            let piece_err = |p: &FPiece| match p {
                FPiece::A(_) => 2.0 * e_s + 0.5 * lsb,
                FPiece::Sm(_) => 3.0 * e_s + lsb,
                FPiece::C(_) => e_s + 0.5 * lsb,
                FPiece::L(_) => e_s,
                FPiece::R(_) => e_s + lsb,
                FPiece::Rt(_) => e_s + 2.0 * lsb,
            };
            let e_of = |v: &[(f64, FPiece)]| v.iter().map(|(x, p)| x.abs() * piece_err(p) + quant).sum::<f64>();
            let (e_a, e_m) = (e_of(&area), e_of(&moment));
            let bound = bound(sys, grid, o, fx, |l| {
                // One implied set at level l, the smallest over terms: (hl + hr)(l - l²/2)
                // clipped, (hl + hr) l / 2 scaled.
                let a_min = (0..nt)
                    .map(|j| {
                        let hl = if j > 0 { h[j - 1] } else { 0.0 };
                        let hr = if j + 1 < nt { h[j] } else { 0.0 };
                        if min_imp {
                            (hl + hr) * (l - 0.5 * l * l)
                        } else {
                            0.5 * (hl + hr) * l
                        }
                    })
                    .fold(f64::INFINITY, f64::min);
                (e_a, e_m, a_min)
            });
            Ok(Some(OutFixed {
                area: k(&area),
                moment: k(&moment),
                sum: None,
                imp: *imp,
                pre,
                sugeno: None,
                bound,
                per_point: Some(centroid_per_point(sys, o, fx, e_a, e_m)),
            }))
        }
        OutPlan::SumCentroid { imp, .. } => {
            let q: Vec<f64> = peaks(&out.var).iter().map(|&x| norm(u, x, 0)).collect();
            let nt = q.len();
            let h: Vec<f64> = q.windows(2).map(|w| w[1] - w[0]).collect();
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
                imp: *imp,
                pre,
                sugeno: None,
                bound,
                per_point: Some(centroid_per_point(sys, o, fx, e_a, e_m)),
            }))
        }
    }
}

/// What a Sugeno output's bound needs of its weights: the terms they select, how many are
/// summed (`nc`), the largest exact `Σ w` (`d_max`) and a lower bound of it where one holds
/// for every input (`d_min`, the grid's partition argument; `None`: per point only).
pub(crate) struct SumWeights {
    pub(crate) used: Vec<usize>,
    pub(crate) nc: f64,
    pub(crate) d_max: f64,
    pub(crate) d_min: Option<f64>,
}

impl SumWeights {
    /// The grid's: `2^n` corners, `Σ w` at most `w_max` (product AND: the corners' products
    /// sum to 1) or `2^(n-1) w_max` (min), at least `w_min` resp. `w_min / 2`.
    fn of_grid(sys: &System, grid: &Grid, o: usize) -> SumWeights {
        let cells = &grid.by_output[o];
        let mut used: Vec<usize> = cells.iter().filter_map(|c| c.map(|(t, _)| t)).collect();
        used.sort_unstable();
        used.dedup();
        let n = sys.inputs.len();
        let w_max = cells.iter().map(|c| c.map_or(0.0, |(_, w)| w)).fold(0.0, f64::max);
        let d_max = w_max
            * match sys.ops.and {
                AndOp::Min => 2f64.powi(n as i32 - 1),
                _ => 1.0,
            };
        let w_min = cells
            .iter()
            .map(|c| c.map_or(0.0, |(_, w)| w))
            .fold(f64::INFINITY, f64::min);
        let d_min = match sys.ops.and {
            AndOp::Min => w_min / 2.0,
            _ => w_min,
        };
        SumWeights {
            used,
            nc: grid.corners() as f64,
            d_max,
            d_min: (w_min > 0.0).then_some(d_min),
        }
    }
}

/// A bound that depends on the point through one exact quantity `a` (the aggregate's area,
/// or `Σ w`): `|err| <= hw (e_const + e_num / (a - e_den))` where `a > e_den`, none else.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerPoint {
    /// Added whatever `a` (roundings of the quotient, saturation), in normalised units.
    pub e_const: f64,
    /// The numerator's error, normalised.
    pub e_num: f64,
    /// The error of the computed `a` (the bound holds where `a > e_den`).
    pub e_den: f64,
    /// The output's half-width (the normalised unit).
    pub hw: f64,
}

impl PerPoint {
    /// The bound at exact `a`, in output units, if it holds there.
    pub fn at(&self, a: f64) -> Option<f64> {
        (a > self.e_den).then(|| self.hw * (self.e_const + self.e_num / (a - self.e_den)))
    }
}

/// The stated error bound of one output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stated {
    /// For every input, in output units (`None`: none holds, e.g. a grid cell without a
    /// rule).
    Global(Option<f64>),
    /// At each input, from the exact area of the aggregate (or `Σ w`) there ([`mass_at`]).
    PerPoint(PerPoint),
}

impl Stated {
    /// The bound at a point whose exact area (or `Σ w`) is `a` (ignored by a global one).
    pub fn at(&self, a: f64) -> Option<f64> {
        match self {
            Stated::Global(b) => *b,
            Stated::PerPoint(p) => p.at(a),
        }
    }
}

/// The integer plan of a Sugeno output and its bound (see the module doc, "Sugeno"): the
/// bound for every input if `w.d_min` holds one, and the per-point form of the weighted
/// average.
#[allow(clippy::too_many_arguments)]
pub(crate) fn sugeno_fixed(
    sys: &System,
    o: usize,
    consts: &[f64],
    coeffs: Option<&[Vec<f64>]>,
    average: bool,
    e_w: f64,
    w: &SumWeights,
    fx: Fx,
) -> Result<(OutFixed, Stated), Refusal> {
    let out = &sys.outputs[o];
    let name = &out.var.name;
    let u = out.var.universe;
    let (mid_o, hw_o) = (0.5 * (u.lo + u.hi), 0.5 * u.width());
    let n = sys.inputs.len();
    let nc = w.nc;
    let b = fx.b as i32;
    let f = fx.f as i32;
    // Each term's normalised constant and input coefficients.
    let shift_mid = if average { mid_o / hw_o } else { 0.0 };
    let rows: Vec<(f64, Vec<f64>)> = consts
        .iter()
        .enumerate()
        .map(|(t, &c0)| {
            let a = coeffs.map_or(vec![0.0; n], |c| c[t].clone());
            let k0 = (c0
                + a.iter()
                    .zip(&sys.inputs)
                    .map(|(a, v)| a * 0.5 * (v.universe.lo + v.universe.hi))
                    .sum::<f64>())
                / hw_o
                - shift_mid;
            let k = a
                .iter()
                .zip(&sys.inputs)
                .map(|(a, v)| a * 0.5 * v.universe.width() / hw_o)
                .collect();
            (k0, k)
        })
        .collect();
    let reach = |(k0, k): &(f64, Vec<f64>)| {
        let r: f64 = k.iter().map(|x| x.abs()).sum();
        (k0 - r, k0 + r)
    };
    if rows
        .iter()
        .any(|(k0, k)| !k0.is_finite() || k.iter().any(|x| !x.is_finite()))
    {
        return Err(format!(
            "the terms of `{name}` have coefficients too large for fixed point"
        ));
    }
    // The values the used terms reach over the inputs' box (linear: at its corners).
    let used = &w.used;
    let (zmin, zmax) = used
        .iter()
        .map(|&t| reach(&rows[t]))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (lo, hi)| {
            (a.min(lo), b.max(hi))
        });
    let (zmin, zmax) = if used.is_empty() { (0.0, 0.0) } else { (zmin, zmax) };
    let d_max = w.d_max;
    let (lo, hi) = if average {
        (zmin, zmax)
    } else {
        (
            (d_max * zmin).min(0.0) - mid_o / hw_o,
            (d_max * zmax).max(0.0) - mid_o / hw_o,
        )
    };
    if (lo < -1.0 - 1e-9 || hi > 1.0 + 1e-9) && !out.ops.lock_range {
        let reach = if lo < -1.0 - 1e-9 { lo } else { hi };
        return Err(format!(
            "the {} of `{name}` can reach {} outside its universe [{}, {}], which fixed point cannot represent; widen the universe or set `lock_range` (saturation is then the clip)",
            if average { "terms" } else { "weighted sum" },
            crate::show::number(mid_o + hw_o * reach),
            crate::show::number(u.lo),
            crate::show::number(u.hi)
        ));
    }
    // Scales: term values at 2^(B + g), weights at 2^F, Σ w z < 2^61.
    let r_used = zmin.abs().max(zmax.abs()).max(1.0);
    let acc = nc * r_used + (mid_o / hw_o).abs() * f64::from(!average as u8);
    let g = (61 - b - f - acc.log2().ceil() as i32).min(16);
    if g < -8 {
        return Err(format!(
            "the terms of `{name}` reach values too large for {}-bit accumulation",
            64
        ));
    }
    let r_all = rows
        .iter()
        .map(|(k0, k)| k0.abs() + k.iter().map(|x| x.abs()).sum::<f64>())
        .fold(2f64.powi(-20), f64::max);
    let c = (61 - b - r_all.log2().ceil() as i32).min(50);
    if c <= g {
        return Err(format!("the terms of `{name}` reach values too large for fixed point"));
    }
    let linear = coeffs.is_some();
    let k0: Vec<i64> = rows
        .iter()
        .map(|(k0, _)| (k0 * 2f64.powi(b + if linear { c } else { g })).round() as i64)
        .collect();
    let k = coeffs.map(|_| {
        rows.iter()
            .map(|(_, k)| k.iter().map(|x| (x * 2f64.powi(c)).round() as i64).collect())
            .collect()
    });
    let offset = if average {
        0
    } else {
        (-mid_o / hw_o * 2f64.powi(b + g + f)).round() as i64
    };
    // The error of a term value: the coefficients' rounding and the shift's.
    let e_z = if linear {
        0.5 * 2f64.powi(-(b + c)) + n as f64 * 0.5 * 2f64.powi(-c) + 0.5 * 2f64.powi(-(b + g))
    } else {
        0.5 * 2f64.powi(-(b + g))
    } + 1e-12 * r_all;
    let ulp = 2f64.powi(-b);
    let per_point = PerPoint {
        e_const: e_z + 0.5 * 2f64.powi(-(b + g.min(0))) + ulp,
        e_num: nc * e_w * (zmax - zmin),
        e_den: nc * e_w,
        hw: hw_o,
    };
    // The weighted sum's bound holds for every input (nothing divides).
    let sum_bound = {
        let p = used
            .iter()
            .map(|&t| {
                let (lo, hi) = reach(&rows[t]);
                lo.abs().max(hi.abs())
            })
            .fold(0.0, f64::max);
        (nc * e_w * p + (d_max + nc * e_w) * e_z + 0.5 * 2f64.powi(-(b + g + f)) + 0.5 * ulp + ulp) * hw_o
    };
    let bound = w.d_min.and_then(|d_min| {
        if d_min - nc * e_w <= 0.0 {
            None
        } else if average {
            per_point.at(d_min)
        } else {
            Some(sum_bound)
        }
    });
    let out = OutFixed {
        area: vec![],
        moment: vec![],
        sum: None,
        imp: Implication::Min,
        pre: 0,
        sugeno: Some(SugenoFixed {
            k0,
            k,
            shift: (c - g) as u32,
            g,
            average,
            offset,
        }),
        bound,
        per_point: average.then_some(per_point),
    };
    Ok((
        out,
        if average {
            Stated::PerPoint(per_point)
        } else {
            Stated::Global(Some(sum_bound))
        },
    ))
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

/// Whether `sys` can be emitted in fixed point (grid or general strategy), and the stated
/// error bound of each output: for every input, or per point (see [`PerPoint`]).
pub fn stated_bounds(sys: &System, number: Number) -> Result<Vec<Stated>, super::EmitCError> {
    match super::prepare(sys, number) {
        Ok((grid, plans)) => {
            let p = fixed_plan(sys, &grid, &plans, number).map_err(|why| super::refusal(sys, number, why))?;
            Ok(p.outputs.iter().map(grid_stated).collect())
        }
        Err(e) if super::general_fixed(&e) => {
            super::fixed_general::bounds(sys, number).map_err(|why| super::refusal(sys, number, why))
        }
        Err(e) => Err(e),
    }
}

/// The stated bound of a grid output: for every input where one holds; else (a cell without
/// a rule, where the output jumps to its default) per point, from the exact area there.
fn grid_stated(o: &Option<OutFixed>) -> Stated {
    match o {
        None => Stated::Global(Some(0.0)),
        Some(OutFixed { bound: Some(b), .. }) => Stated::Global(Some(*b)),
        Some(OutFixed { per_point: Some(p), .. }) => Stated::PerPoint(*p),
        Some(_) => Stated::Global(None),
    }
}

/// The exact quantity a [`PerPoint`] bound of output `o` reads at the inputs `x`, from the
/// interpreter's implied sets and the kernel: a Sugeno output's `Σ w` (before a
/// proportional activation divides it out); a Mamdani output's
/// normalised area, `(2/N) Σ_k agg(y_k)` over the interpreter's `N` samples for
/// `centroid(N)`, else `∫ agg(y) dy / hw` over the universe (piecewise-linear terms and
/// norms: the kernel's segments of the aggregate; else its adaptive quadrature, to within
/// `1e-10`); for the exact bisector, the aggregate's smallest value within
/// `BISECTOR_WINDOW` (normalised) of the interpreter's bisector; 0 where an input is NaN.
pub fn mass_at(sys: &System, o: usize, x: &[f64]) -> f64 {
    let ops = sys.output_ops(o);
    let mut eval = crate::interpret::Evaluator::new(sys);
    // A proportional activation divides a Sugeno output's strengths by their sum: the bound
    // reads the sum before it (the general strategy's weighted average, `fixed_general`).
    if ops.defuzzifier.is_sugeno()
        && sys.blocks.is_empty()
        && sys.ops.activation == fuzzy_kernel::Activation::Proportional
    {
        eval = eval.ungated();
    }
    let bisector = matches!(ops.defuzzifier, crate::model::Defuzzifier::Bisector(None));
    // The exact bisector's bound reads the aggregate around the interpreter's bisector.
    let at = match bisector.then(|| eval.evaluate(x).map(|v| v[o])) {
        Some(Ok(b)) => b,
        Some(Err(_)) => return 0.0,
        None => f64::NAN,
    };
    let Ok(sets) = eval.implied_sets(o, x) else {
        return 0.0;
    };
    if ops.defuzzifier.is_sugeno() {
        return sets.iter().map(|s| s.strength).sum();
    }
    let out = &sys.outputs[o];
    let u = out.var.universe;
    let (imp, agg) = (sys.tnorm_op(ops.implication), sys.snorm_op(ops.aggregation));
    let mf: Vec<fuzzy_kernel::Mf<'_, f64>> = out.var.terms.iter().map(|t| t.shape.to_mf()).collect();
    if let Some(s) = ops.defuzzifier.resolution() {
        let n = s.n;
        let sum: f64 = (0..n)
            .map(|k| fuzzy_kernel::aggregate_at(&mf, sets, imp, agg, s.grid.kernel().point(u.lo, u.hi, n, k)))
            .sum();
        return 2.0 * sum / n as f64;
    }
    use fuzzy_kernel::{SNormOp as _, TNormOp as _};
    if !crate::interpret::closed_form(out, ops.implication, ops.aggregation) {
        let sizes = crate::interpret::scratch_sizes(out, ops, sets.len());
        let (mut points, mut pieces) = (vec![0.0; sizes.points], vec![fuzzy_kernel::Piece::ZERO; sizes.pieces]);
        let mut scratch = fuzzy_kernel::defuzzify::SmoothScratch {
            points: &mut points,
            pieces: &mut pieces,
        };
        let area = fuzzy_kernel::defuzzify::smooth_area(&mf, sets, imp, agg, u.lo, u.hi, &mut scratch);
        return area / (0.5 * u.width());
    }
    let (Some(imp), Some(agg)) = (imp.named_t(), agg.named_s()) else {
        return 0.0;
    };
    // The exact bisector's window (physical units).
    let half = super::fixed_general::BISECTOR_WINDOW * 0.5 * u.width();
    let window = bisector.then(|| ((at - half).max(u.lo), (at + half).min(u.hi)));
    let cap = 64 * (out.var.terms.len() + sets.len() + 4) * (sets.len() + 4);
    let (mut points, mut lines, mut splits) = (vec![0.0; cap], vec![(0.0, 0.0); cap], vec![0.0; cap]);
    let mut scratch = fuzzy_kernel::defuzzify::PwlScratch {
        points: &mut points,
        lines: &mut lines,
        splits: &mut splits,
    };
    if let Some((a, b)) = window {
        return window_min(&mf, sets, imp, agg, u, a, b, &mut scratch);
    }
    let mut area = 0.0;
    fuzzy_kernel::defuzzify::segments(&mf, sets, imp, agg, u.lo, u.hi, &mut scratch, |g| {
        area += 0.5 * (g.x1 - g.x0) * (g.f0 + g.f1);
    });
    area / (0.5 * u.width())
}

/// The smallest value of a piecewise-linear aggregate on `[a, b]`: 0 where its nonzero
/// segments leave a gap there, else the least of their values at the ends of their overlaps
/// with `[a, b]` (a line's minimum on an interval is at an end).
#[allow(clippy::too_many_arguments)]
fn window_min(
    mf: &[fuzzy_kernel::Mf<'_, f64>],
    sets: &[fuzzy_kernel::ImpliedSet<f64>],
    imp: fuzzy_kernel::TNorm,
    agg: fuzzy_kernel::SNorm,
    u: Universe,
    a: f64,
    b: f64,
    scratch: &mut fuzzy_kernel::defuzzify::PwlScratch<'_, f64>,
) -> f64 {
    let (mut least, mut reached) = (f64::INFINITY, a);
    let mut gap = false;
    fuzzy_kernel::defuzzify::segments(mf, sets, imp, agg, u.lo, u.hi, scratch, |g| {
        let (x0, x1) = (g.x0.max(a), g.x1.min(b));
        if x1 < x0 || g.x1 <= g.x0 {
            return;
        }
        let at = |x: f64| g.f0 + (g.f1 - g.f0) * (x - g.x0) / (g.x1 - g.x0);
        gap |= x0 > reached + 1e-12 * u.width();
        reached = reached.max(x1);
        least = least.min(at(x0)).min(at(x1));
    });
    if gap || reached < b - 1e-12 * u.width() || !least.is_finite() {
        0.0
    } else {
        least
    }
}

/// The scaling and the bounds, for the header comment.
pub(crate) fn header_doc(sys: &System, number: Number, plans: &[OutPlan], general: bool) -> String {
    let fx = Fx::of(number);
    let mut h = String::new();
    let _ = writeln!(
        h,
        " * Fixed point ({}): an integer q stands for x = mid + hw * q / 2^{} (mid, hw below);\n * every integer is inside the universe (nothing to clip, no NaN); a centroid at the\n * upper bound saturates to 2^{} - 1. Integer-only; at most one 64-bit division per output\n * (plus one per neighbouring pair of terms with product implication and max aggregation).\n *",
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
    let grid = Grid::detect_per_output(sys).filter(|_| !general);
    let bounds = grid.and_then(|g| fixed_plan(sys, &g, plans, number).ok());
    for (o, out) in sys.outputs.iter().enumerate() {
        let u = out.var.universe;
        if general {
            let _ = writeln!(
                h,
                " * {:<10} mid = {}, hw = {}",
                out.var.name,
                crate::show::number(0.5 * (u.lo + u.hi)),
                crate::show::number(0.5 * (u.hi - u.lo))
            );
            continue;
        }
        let b = match bounds.as_ref().and_then(|p| p.outputs[o].as_ref()) {
            Some(OutFixed { bound: Some(b), .. }) => {
                format!("error <= {b:.3e} (stated bound against the exact result)")
            }
            Some(OutFixed {
                bound: None,
                per_point: Some(p),
                ..
            }) => format!(
                "a cell has no rule for it, so it jumps to its default where nothing fires; at a point of exact normalised area A > {:.3e}, error <= hw ({:.3e} + {:.3e} / (A - {:.3e}))",
                p.e_den, p.e_const, p.e_num, p.e_den
            ),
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

/// The C literal of `x` for the integer type of `fx`: `LL` for Q31's 64-bit constants
/// (negative ones written as a negated positive), `INT64_MIN` by name.
fn c_int(x: i64, fx: Fx) -> String {
    if x == i64::MIN {
        "INT64_MIN".to_string()
    } else if x < 0 && fx.b == 31 {
        format!("-{}LL", -(x as i128))
    } else if fx.b == 31 {
        format!("{x}LL")
    } else {
        format!("{x}")
    }
}

/// The helper functions the code `all` calls, as `static` C functions over `fx`'s types
/// (shared by the grid and the general fixed-point sources).
pub(crate) fn helpers(all: &str, fx: Fx, io: &str) -> String {
    let mut src = String::new();
    let uty = fx.uty;
    let one = 1u64 << fx.f;
    let top = 1i64 << fx.b;
    let half_f = format!("{}u", one / 2);
    let il = |x: i64| c_int(x, fx);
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
    let sat = format!("({io})(q > {maxq} ? {maxq} : (q < {minq} ? {minq} : q))");
    if all.contains("fz_rshift(") || all.contains("fz_wsum(") {
        let _ = writeln!(
            src,
            "/* v / 2^s rounded to nearest (ties away from zero), without shifting a negative value. */\nstatic int64_t fz_rshift(int64_t v, int s)\n{{\n    const int64_t h = (int64_t)1 << (s - 1);\n    return v >= 0 ? (v + h) >> s : -((-v + h) >> s);\n}}\n"
        );
    }
    if all.contains("fz_wavg(") {
        let _ = writeln!(
            src,
            "/* The weighted average num / den (values at scale 2^(B + g), weights at 2^F) as an\n * output integer: the one division, rounded to nearest, saturated; den 0: nothing fired. */\nstatic {io} fz_wavg(int64_t num, int64_t den, int g, {io} dflt)\n{{\n    int64_t d, q;\n    if (den <= 0) {{\n        return dflt;\n    }}\n    d = g > 0 ? den * ((int64_t)1 << g) : den;\n    q = (2 * num + (num >= 0 ? d : -d)) / (2 * d);\n    if (g < 0) {{\n        q *= (int64_t)1 << -g;\n    }}\n    return {sat};\n}}\n"
        );
    }
    if all.contains("fz_wsum(") {
        let _ = writeln!(
            src,
            "/* The weighted sum num (scale 2^(B + s)) plus the offset of the output's middle, as an\n * output integer: a rounding shift, no division; den 0: nothing fired. */\nstatic {io} fz_wsum(int64_t num, int64_t den, int64_t off, int s, {io} dflt)\n{{\n    int64_t q;\n    if (den <= 0) {{\n        return dflt;\n    }}\n    q = fz_rshift(num + off, s);\n    return {sat};\n}}\n"
        );
    }
    if all.contains("fz_centroid(") {
        let _ = writeln!(
        src,
        "/* moment / area (both scaled by the same power of two, area > 0 unless nothing fired),\n * as an output integer: the one division, rounded to nearest, saturated. */\nstatic {io} fz_centroid(int64_t area, int64_t moment, int pre, {io} dflt)\n{{\n    int64_t num, q;\n    if (pre > 0) {{\n        const int64_t h = (int64_t)1 << (pre - 1);\n        area = (area + h) >> pre;\n        moment = moment >= 0 ? (moment + h) >> pre : -((-moment + h) >> pre);\n    }}\n    if (area <= 0) {{\n        return dflt;\n    }}\n    num = moment * ((int64_t)1 << {b});\n    q = (2 * num + (num >= 0 ? area : -area)) / (2 * area);\n    return ({io})(q > {maxq} ? {maxq} : (q < {minq} ? {minq} : q));\n}}\n",
        b = fx.b
    );
    }
    src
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
    let il = |x: i64| c_int(x, fx);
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
    // The inputs themselves, for the linear Sugeno terms.
    let linear_x = plan.outputs.iter().any(|o| {
        matches!(
            o,
            Some(OutFixed {
                sugeno: Some(SugenoFixed { k: Some(_), .. }),
                ..
            })
        )
    });
    if linear_x {
        for i in 0..n {
            let _ = writeln!(fire, "    fz_f.x[{i}] = fz_x{i};");
        }
    }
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
        let weighted = weighted(sys, grid, o);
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
        if let Some(sg) = &of.sugeno {
            let i64s = |v: &[i64]| v.iter().map(|&x| kl(x)).collect::<Vec<_>>().join(", ");
            let _ = writeln!(
                tables,
                "/* Each term of `{oname}` (and the empty slot): constant part, scale 2^{}. */\nstatic const int64_t OUT_{oname}_K0[{}] = {{{}}};",
                fx.b as i32 + sg.g + sg.shift as i32,
                sg.k0.len(),
                i64s(&sg.k0)
            );
            if let Some(k) = &sg.k {
                let rows: Vec<String> = k.iter().map(|r| format!("{{{}}}", i64s(r))).collect();
                let _ = writeln!(
                    tables,
                    "/* Input coefficients of each term of `{oname}`, scale 2^{}. */\nstatic const int64_t OUT_{oname}_K[{}][{n}] = {{{}}};",
                    sg.shift as i32 + sg.g,
                    k.len(),
                    rows.join(", ")
                );
            }
            let _ = writeln!(body, "    int64_t num = 0, den = 0, z, w;\n    int t;");
            for j in 0..nc {
                let (t, st) = corner(j);
                let z = if sg.k.is_some() {
                    let terms: String = (0..n)
                        .map(|i| format!(" + OUT_{oname}_K[t][{i}] * f->x[{i}]"))
                        .collect();
                    format!("fz_rshift(OUT_{oname}_K0[t]{terms}, {})", sg.shift)
                } else {
                    format!("OUT_{oname}_K0[t]")
                };
                let _ = writeln!(
                    body,
                    "    t = {t};\n    w = (int64_t)({st});\n    z = {z};\n    num += w * z;\n    den += w;"
                );
            }
            if sg.average {
                let _ = writeln!(body, "    return fz_wavg(num, den, {}, {});\n}}\n", sg.g, il(qd));
            } else {
                let _ = writeln!(
                    body,
                    "    return fz_wsum(num, den, {}, {}, {});\n}}\n",
                    kl(sg.offset),
                    fx.f as i32 + sg.g,
                    il(qd)
                );
            }
            continue;
        }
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
            let min_imp = of.imp == Implication::Min;
            if min_imp {
                tables.push_str(&tab("SKEW", ks));
            }
            let _ = writeln!(body, "    {uty} w{};", if min_imp { ", a" } else { "" });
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
            let mut pairs = std::collections::BTreeSet::new();
            for p in &used {
                if let FPiece::R(k) | FPiece::Rt(k) = p {
                    if pairs.insert(*k) {
                        // The pair's one division: t = l_k / (l_k + l_k+1), rounded.
                        let _ = writeln!(
                            body,
                            "    const {uty} ts{k} = l[{k}] + l[{k1}];\n    const {uty} tt{k} = ts{k} ? ((l[{k}] << {f}) + (ts{k} >> 1)) / ts{k} : 0u;\n    const {uty} rr{k} = fz_mul(l[{k1}], tt{k});",
                            k1 = k + 1,
                            f = fx.f
                        );
                    }
                }
                let e = match p {
                    FPiece::A(j) => format!("const int64_t a{j} = (int64_t)({});", pieces_a(&format!("l[{j}]"))),
                    FPiece::Sm(j) => format!("const int64_t sm{j} = (int64_t)({});", pieces_sm(&format!("l[{j}]"))),
                    FPiece::C(k) => format!(
                        "const {uty} cc{k} = fz_min(fz_min(l[{k}], l[{}]), {half_f});\n    const int64_t c{k} = (int64_t)((cc{k} * ({one} - cc{k}) + {half_f}) >> {f});",
                        k + 1,
                        one = ul(one),
                        f = fx.f
                    ),
                    FPiece::L(j) => format!("const int64_t l{j} = (int64_t)l[{j}];"),
                    FPiece::R(k) => format!("const int64_t r{k} = (int64_t)rr{k};"),
                    FPiece::Rt(k) => format!("const int64_t rt{k} = (int64_t)fz_mul(rr{k}, tt{k});"),
                };
                let _ = writeln!(body, "    {e}");
            }
            let name_of = |p: &FPiece| match p {
                FPiece::A(j) => format!("a{j}"),
                FPiece::Sm(j) => format!("sm{j}"),
                FPiece::C(k) => format!("c{k}"),
                FPiece::L(j) => format!("l{j}"),
                FPiece::R(k) => format!("r{k}"),
                FPiece::Rt(k) => format!("rt{k}"),
            };
            let sum = |v: &[(i64, FPiece)]| -> String {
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
    src.push_str(&helpers(&all, fx, io));
    src.push_str(&tables);
    src.push_str("\n/* What the outputs need from the inputs. */\ntypedef struct {\n    int base;\n");
    let _ = writeln!(src, "    {uty} s[{nc}];");
    if linear_x {
        let _ = writeln!(src, "    {ity} x[{n}];");
    }
    src.push_str("} fz_fired;\n\n");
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emit_c::emit_system;

    fn system(src: &str) -> System {
        let (model, _) = crate::load("t.fz", src).unwrap();
        model.systems[0].clone()
    }

    const GRID: &str = "input a in [0, 10] = triangles(L, H)\n input b in [-1, 1] = triangles(N, P)\n";

    #[test]
    fn a_sugeno_output_leaving_its_universe_is_refused_unless_clipped() {
        let src = |opts: &str| {
            format!(
                "system s {{ {GRID} output y in [0, 1] default 0 {opts} {{ k = linear(1, 0, 0) z = constant(0.5) }}\n defuzzifier = weighted_average\n if a is L and b is N then y is z\n if a is L and b is P then y is z\n if a is H and b is N then y is k\n if a is H and b is P then y is k }}"
            )
        };
        let e = emit_system(&system(&src("")), Number::Q15).unwrap_err().to_string();
        assert!(
            e.contains("the terms of `y` can reach 10 outside its universe [0, 1]") && e.contains("`lock_range`"),
            "{e}"
        );
        let f = emit_system(&system(&src("with lock_range")), Number::Q31).unwrap();
        assert!(f.source.contains("fz_wavg(num, den, "), "{}", f.source);
        assert!(f.source.contains("OUT_y_K[t][0] * f->x[0]"), "{}", f.source);
        assert!(
            f.header.contains("y          mid = 0.5, hw = 0.5; error <= "),
            "{}",
            f.header
        );
    }

    #[test]
    fn a_weighted_sum_needs_no_division_and_product_implication_one_per_pair() {
        let sys = system(&format!(
            "system s {{ {GRID} output y in [-2, 2] default 0 with defuzzifier = weighted_sum {{ n = constant(-1) p = constant(1) }}\n output m in [0, 1] default 0 with implication = product = triangles(lo, mid, hi)\n and = product\n if a is L and b is N then y is n, m is lo\n if a is L and b is P then y is p, m is mid\n if a is H and b is N then y is n, m is mid\n if a is H and b is P then y is p, m is hi }}"
        ));
        let f = emit_system(&sys, Number::Q15).unwrap();
        let y = &f.source[f.source.find("static int16_t out_y(").unwrap()..];
        let y = &y[..y.find("\n}\n").unwrap()];
        assert!(!y.contains(" / "), "{y}");
        assert!(y.contains("fz_wsum(num, den, "), "{y}");
        let m = &f.source[f.source.find("static int16_t out_m(").unwrap()..];
        // Two neighbouring pairs: two divisions for the overlaps, one for the centroid.
        assert_eq!(m.matches(") / ts").count(), 2, "{m}");
        let bounds = error_bounds(&sys, Number::Q15).unwrap();
        assert!(
            bounds.iter().all(|b| b.is_some_and(|b| b > 0.0 && b < 1e-2)),
            "{bounds:?}"
        );
    }

    #[test]
    fn state_is_general_and_grouped_sugeno_outputs_are_refused_by_name() {
        let held = system(&format!(
            "system s {{ {GRID} output y in [0, 1] default 0 with lock_previous = triangles(l, h)\n if a is L and b is N then y is l }}"
        ));
        // The general strategy keeps the state: the value kept where nothing fires.
        let f = emit_system(&held, Number::Q15).unwrap();
        assert!(f.header.contains("unsigned char fz_set_y;"), "{}", f.header);
        assert!(
            f.header.contains("void s_step_q15(s_state_q15 *state, "),
            "{}",
            f.header
        );
        assert!(
            f.source.contains("if (area > 0) {") && f.source.contains("fz_out->y = fz_s->y;"),
            "{}",
            f.source
        );
        assert!(matches!(
            stated_bounds(&held, Number::Q15).unwrap()[..],
            [Stated::PerPoint(_)]
        ));
        // A strength off by a unit or more (a table) need not be 0 where the exact one is.
        let smooth = system(
            "system s { input a in [0, 1] { p = gaussian(0.5, 0.1) }\n output y in [0, 1] default 0 with lock_previous = triangles(l, h)\n if a is p then y is l }",
        );
        let e = emit_system(&smooth, Number::Q31).unwrap_err().to_string();
        assert!(
            e.contains("output `y`: `lock_previous` keeps the previous value where nothing fires, and a strength concluding it may be off by"),
            "{e}"
        );
        let grouped = system(&format!(
            "system s {{ {GRID} output y in [0, 1] default 0 with defuzzifier = weighted_average, aggregation = max {{ z = constant(0.5) }}\n if a is L and b is N then y is z }}"
        ));
        let e = emit_system(&grouped, Number::Q31).unwrap_err().to_string();
        assert!(e.contains("an aggregation of its own"), "{e}");
        // The floating-point C keeps refusing per-output operators on the grid path only.
        assert!(emit_system(&held, Number::F64).is_ok());
    }
}
