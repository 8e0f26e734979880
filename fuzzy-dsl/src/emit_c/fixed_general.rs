//! Fixed point outside the grid: the general strategy in integers (`q15`, `q31`).
//!
//! The scaling, the membership arithmetic and the output types are those of [`super::fixed`]
//! (read its module doc first); what differs is that nothing here relies on a partition, so
//! the bound of a divided output is stated **per point**, as a function of one exact
//! quantity there (see [`super::fixed::PerPoint`]).
//!
//! # Memberships
//!
//! Every input term a rule reads must be piecewise linear and continuous inside its
//! universe (`triangle`, `trapezoid`, `ramp`, `points`; a vertical edge only at or beyond
//! the universe's ends). Its breakpoints, in the input's integer coordinates, become
//! segments `[T_k, T_k+1)` (starts rounded up: `q >= ceil(p)` iff `q >= p`) with a signed
//! slope `R_k` and the value `O_k` at `T_k`, both at scale `2^(F+S)`; the membership is
//! `(d R_k + O_k + 2^(S-1)) >> S` (`d = q - T_k`, negative sums first set to 0), clamped to
//! `[0, 2^F]`. Its error is `e_μ = 1/2 + (d_max / 2 + 1/2) / 2^S` units of `2^-F` (the
//! shift's rounding, then `R`'s over the longest segment and `O`'s), `S` as large as keeps
//! `d R + O` below `2^62`.
//!
//! A smooth term whose second derivative is bounded by its analytic form (`gaussian`:
//! `1/σ²`; `sigmoid`: `a²/(6√3)`, the peak of `s(1-s)(1-2s)`; `s_shape`, `z_shape`:
//! `4/(b-a)²`; `pi_shape` with `b <= c` and `gauss2` with `mean1 <= mean2`: the larger of
//! its flanks'; `gauss2` with `mean1 > mean2`: `1/σ1² + 1/σ2² + 2/(e σ1 σ2)`; `cosine`:
//! `2π²/w²`; `psigmoid`: `(a1² + a2²)/(6√3) + |a1 a2|/8`, from
//! `(s1 s2)'' = s1'' s2 + 2 s1' s2' + s1 s2''` and `|s'| <= |a|/4`; `bell` with `b >= 1`:
//! `n (n+1) α^α (2-α)^(2-α) / (4a²)`, `n = 2b`, `α = 1 - 2/n`; on each side of a kink,
//! `spike`: `100/w²`, `dsigmoid`: `(a1² + a2²)/(6√3)`, `concave`: `2/(end - inflection)²`;
//! the derivations are at `curvature`) becomes a table of `1025` values at every `2^k`-th
//! integer (`k = B + 1 - 10`), rounded to `F` bits, interpolated linearly and rounded:
//! error `h²/8 max|μ''|` (`h` the knots' spacing in the input's units) plus one unit. The
//! bound needs `μ` continuously differentiable on each cell; where the slope jumps (a
//! `spike`'s centre, where a `dsigmoid`'s sigmoids cross, a `concave`'s end) the table is
//! split: one table left of the kink anchored at the integer below it, read at the
//! distance from there, one right of it anchored at the integer above, so no cell straddles
//! it. Refused by name: shapes with an unbounded slope or second derivative (`semi_ellipse`,
//! `arc`, `bell` with `b < 1`), discontinuous ones (`rectangle`, `binary`, vertical edges:
//! a rounding of one unit of the input can move the membership by a finite jump), and
//! `function` terms.
//!
//! # Strengths
//!
//! The condition is written as it is: `min`/`max` are exact and keep the larger error,
//! `product` adds the errors (`|ãb̃ - ab| <= e_a + e_b + e_a e_b`) and half a unit,
//! `probor` (`a + b - ab`, 1-Lipschitz in each argument on `[0, 1]²`) adds the errors and
//! half a unit, `bounded_difference` (`max(0, a + b - 1)`) and `bounded_sum`
//! (`min(1, a + b)`) are exact and 1-Lipschitz in each argument (they add the errors),
//! `einstein_product` (`ab / (2 - (a + b - ab))`, the kernel's form) and `einstein_sum`
//! (`(a + b) / (1 + ab)`) are 1-Lipschitz in each argument on `[0, 1]²` (`∂/∂a` is
//! `b(2 - b) / D²` resp. `(1 - b²) / (1 + ab)²`, the denominators `D = 1 + (1-a)(1-b)` and
//! `1 + ab` at least 1), and computed as one rounded product and one rounded division by a
//! denominator of at least 1 (the product's half unit moves the quotient by at most half a
//! unit, as `(D - P) / D <= 1` resp. `S / D <= 1`), clamped to 1 (the exact value is at
//! most 1, so the clamp only brings it nearer): they add the errors and one unit. The
//! Hamacher product `H = ab / (a + b - ab)` (0 at `a = b = 0`, its limit: `H <= min(a, b)`)
//! is 1-Lipschitz in each argument on `[0, 1]²`: `∂H/∂a = b² / (a + b - ab)²` and
//! `a + b - ab = a(1 - b) + b >= b`; along `b = 0` it is constant 0. It is computed as the
//! exact product `p = AB` over the exact denominator `d = (A + B) 2^F - AB` (no rounding
//! before the one of the quotient, by a long division: half a unit; `d = 0` only at the
//! corner, written as 0). The Hamacher sum is its dual, `1 - H(1 - a, 1 - b)` (the
//! kernel's `1 - (1-a)(1-b) / (1 - ab)`, 1 at `a = b = 1`), so the same: both add the
//! errors and half a unit. `not` keeps it, `any` is exact, `very` (`x²`) doubles it (`2e + e²`) and
//! adds half a unit; a weight other than 1 adds one unit (its rounding and the product's).
//! The other built-in hedges (fuzzylite's, as `fuzzy_kernel::Hedge::apply` defines them),
//! with an input error `e`:
//!
//! - `extremely` (`2x²` up to 1/2, `1 - 2(1-x)²` above): continuous and 2-Lipschitz on
//!   `[0, 1]` (slope `4x` resp. `4(1-x)`, at most 2), computed as `2 fz_mul(x, x)` resp.
//!   `1 - 2 fz_mul(1-x, 1-x)`: `2e` plus one unit (twice a product's half unit);
//! - `somewhat` (`√x`): not Lipschitz at 0, but `√(x + e) <= √x + √e` (and `√x - √(x-e)
//!   <= √e`), so the error is `√e` plus half a unit for the rounded integer square root
//!   (`fz_isqrt(x << F)`, rounded to nearest);
//! - `seldom` (`√(x/2)` up to 1/2, `1 - √((1-x)/2)` above): within one branch `√(e/2)`;
//!   across 1/2 the two branches' moves add, `√(a/2) + √(b/2) <= √e` for `a + b <= e` (the
//!   square root's concavity), so `√e` plus half a unit (`x/2` is exact as `x << (F-1)`).
//!
//! A conclusion's hedges apply to the rule's strength (the last written first, as
//! `Hedges::apply`), each adding its error as above; expression hedges are refused by
//! name (`emit_c::emit_system`).
//!
//! # Mamdani outputs: the centroid on samples
//!
//! An output's aggregate is evaluated at `N` points `u_k` of the normalised universe from
//! constant tables `MU[t][k] = round(μ_t(y_k) 2^F)` (computed by the interpreter's own
//! membership function, so any shape may be an output term), then `Ã = Σ v_k`, `M̃ = Σ v_k U_k`
//! with `U_k = round(u_k 2^U)`, and one rounded division `M̃ / Ã` (a long division, so no
//! product overflows). The normalised area is `A = (2/N) Σ agg(y_k)` and moment
//! `M = (2/N) Σ u_k agg(y_k)`:
//!
//! - `centroid(N)` (the interpreter's own samples, midpoint or linspace): the C sums the
//!   very samples the interpreter does, so only roundings differ. With `e_v` the error of
//!   one sample (the levels' `e_s`, plus half a unit for the table, plus the
//!   implication's rounding: half a unit for product and Hamacher, one for Einstein, each
//!   1-Lipschitz in both arguments; `max` keeps it, `sum`, `probor` and `einstein_sum` add
//!   it per set, with their rounding: half a unit, one), `E_A = 2 e_v` and
//!   `E_M = 2 e_v + (2/N) Σ v_k |U_k 2^-U - u_k|` (`e_v` the aggregate's).
//! - `centroid` (exact): `N = 1024` midpoints, and the discretisation on top. On a cell of
//!   width `h = 2/N` the midpoint rule errs by at most `h²/8` times the total variation of
//!   `f'` there (`f(x) - f(m) - c (x - m)` with `c` the midrange of `f'` on the cell is at
//!   most `|x - m|` times half that variation), and by at most `J h/2` more where `f` jumps
//!   by `J` (`J h/2 (1 + h)` for the moment). Two bounds, the smaller taken:
//!   - *kinks* (continuous piecewise-linear terms, `max` or `sum`): `f` is `L`-Lipschitz in
//!     `u` (`L` the largest slope of a used term, times the number of sets for `sum`) and
//!     `f'` jumps (by at most `2L`) only at its `K` kinks, `K` at most `P + (P + 1)(m - 1)`
//!     for `max` of `m` sets and `P` for `sum`, with `P` the sets' breakpoints and level
//!     crossings (one per straight piece of a term, min implication). So
//!     `|A_N - A| <= K L h²/4` and, `u f` having `(u f)'' = 2 f'` between kinks,
//!     `|M_N - M| <= (2K + 4) L h²/8`;
//!   - *variation* (any term whose slope has a bounded variation: piecewise linear, with
//!     vertical edges or not, or a smooth shape of the table list above): a bound `tv` on
//!     the variation of `f'` and `l` on `|f'|` ([`term_variation`]: a smooth term's from
//!     its curvature bound `C`, `tv = 2C`, `l = √(2C)`), carried through the implication
//!     ([`implied_variation`]: `min` adds the slope jumps where a term crosses its level,
//!     at most `tv/2 + l` plus `l` per jump) and the aggregation
//!     ([`aggregate_variation`]: `sum` adds; `max` switches upwards only, so at most
//!     `2 Σ tv + 2 l` plus `4 l` per jump; `probor` adds `l_a TV(b) + l_b TV(a)`); then
//!     `|A_N - A| <= h²/8 tv + J h/2` and `|M_N - M| <= h²/8 (tv + 4 l + J) + J h/2 (1 + h)`
//!     (`(u f)' = f + u f'`).
//!
//!   Both are added to `E_A`, `E_M`; a unit test checks them against the kernel's
//!   quadrature in exact arithmetic.
//!
//! Then, `c = M / A` lying in `[-1, 1]` and `Ã >= A - E_A`,
//! `|M̃/Ã - M/A| <= (E_M + E_A) / (A - E_A)`, plus one unit of the last place (the
//! quotient's rounding, the saturation at `hi`): the bound is
//! `hw ((E_M + E_A) / (A - E_A) + 2^-B)` where `A > E_A`, and none where the exact area is
//! that small (nothing, or almost nothing, fires). The header states `E_A` and `E_M`;
//! [`super::fixed::mass_at`] gives `A` at a point.
//!
//! The exact bisector (piecewise-linear aggregates: min or product implication, max, sum or
//! bounded_sum aggregation, piecewise-linear terms, vertical edges included) runs over the
//! same 1024 midpoints twice: the area, then the cell where twice the running area passes
//! it, the position in it linear (one rounded division). With `F` the exact running area
//! and `E_F = E_A + h (l h + J)` a bound on the C's (the cells' errors add up to at most
//! `E_A`; inside the last cell the C's running area is linear, off by at most `h` times the
//! aggregate's oscillation there), `|F(b̃) - F(b)| <= E_F + E_A/2 <= 1.5 E_F`; where the
//! aggregate is at least `m` within `BISECTOR_WINDOW` of `b`, and `1.5 E_F / m` is inside
//! that window, `|b̃ - b| <= 1.5 E_F / m`. So the per-point bound reads `m`
//! ([`super::fixed::mass_at`]): `e_num = 1.5 E_F`, `e_den = 1.5 E_F / BISECTOR_WINDOW`.
//!
//! # Sugeno outputs
//!
//! The term values are those of the grid path (`fixed::sugeno_fixed`, the same tables and
//! error `e_z`), summed over the rules instead of the cells: with `R` rules concluding the
//! output, the weighted sum's bound `R e_w max|Z| + (D_max + R e_w) e_z` (plus roundings)
//! holds everywhere (`D_max` the sum of their weights); the weighted average's is
//! `e_z + R e_w S / (D - R e_w)` at a point whose exact `Σ w` is `D > R e_w`.
//!
//! `activation = proportional` (each strength divided by the sum over every rule) on a
//! Sugeno output where every rule concludes it once, unhedged: `Σ (w_i / S) z_i` is then
//! the weighted average of the rules' values (and a weighted average is unchanged by the
//! division), so it is written and bounded as one, per point from the exact `Σ w` before
//! the division ([`super::fixed::mass_at`]); on a Mamdani output it is refused.
//!
//! # State (`lock_previous`)
//!
//! The C API has `S_state`, `S_init` and `S_step` (as the float C's); where nothing fires
//! (the integer area or `Σ w` is 0) an output with `lock_previous` keeps its previous
//! value (`fz_set_<output>` says whether there is one; none before the first step or after
//! a NaN default), else takes its default, as the interpreter's `settle`. Where every
//! strength concluding it is 0 wherever the exact one is, the C keeps its value wherever
//! the interpreter does (where the C keeps and the interpreter does not, the exact area or
//! `Σ w` is at most its error, where the step has no bound anyway), and the value kept is
//! within the bound of the step that computed it (none where that step had none). Two
//! sufficient conditions, either: every such strength within one unit (`e_s < 2^-F`, so
//! its rounding cannot leave 0), or every one 0 by construction ([`Extremes`]): built from
//! segments whose integer value is 0 (`FZ_ONE`) at every integer where the exact
//! membership is 0 (1), checked at each segment's ends, by norms and hedges that map 0 to
//! 0 and 1 to 1 exactly, `not` swapping the two. Else it is refused, with that reason.
//!
//! Refused by name: rule blocks, rules reading outputs, Tsukamoto outputs, defuzzifiers
//! other than the centroid, the exact bisector and the Sugeno ones, implications other than
//! min, product, einstein_product and hamacher_product, aggregations other than max, sum,
//! probor, einstein_sum and bounded_sum, with the exact centroid output terms whose slope has no bounded
//! variation (`semi_ellipse`, `arc`, `bell` with `b < 1`, `binary`, singletons, function
//! terms) and `dsigmoid` under an Einstein or Hamacher implication (its monotone pieces
//! are not known), and what the grid path refuses. The discontinuous constructs are refused with that reason
//! (`emit_c::discontinuity`): the drastic and nilpotent norms, the maximum-based
//! defuzzifiers (`mom`, `som`, `lom`), and the activation methods that choose rules by
//! comparing strengths (`highest`, `lowest`, `first`, `last`, `threshold`: where two
//! strengths tie or one crosses the threshold, a rule's strength jumps to or from 0),
//! where a rounding of one unit can move the result by a finite jump, so no bound in units
//! of the last place can hold.

use super::fixed::{norm, sugeno_fixed, Fx, PerPoint, Refusal, Stated, SumWeights};
use super::{Number, OutPlan};
use crate::model::*;
use std::fmt::Write as _;

/// Midpoint samples of an exact centroid or bisector.
const EXACT_SAMPLES: u32 = 1024;

/// The half-width, in normalised units, of the window around the exact bisector whose
/// smallest aggregate value its per-point bound reads ([`super::fixed::mass_at`]).
pub(crate) const BISECTOR_WINDOW: f64 = 1.0 / 32.0;

/// One input term's integer segments (see the module doc).
pub(crate) struct TermFixed {
    pub(crate) t: Vec<i64>,
    pub(crate) r: Vec<i64>,
    pub(crate) o: Vec<i64>,
    pub(crate) s: u32,
    /// Error in units of 1.
    pub(crate) e: f64,
    /// A smooth term instead: its tables (one, or one each side of a kink) and `k`, the
    /// knots every `2^k`-th integer, interpolated linearly.
    pub(crate) lut: Option<(Vec<LutPiece>, u32)>,
}

/// One table of a smooth input term: the integers on one side of its kink (or all of
/// them), read at the distance `z = |q - anchor|` from `anchor` towards `left`'s side;
/// `tab[j]` is the membership at `anchor ± j 2^k` (scale 2^F), every knot on that side.
pub(crate) struct LutPiece {
    pub(crate) anchor: i64,
    /// The piece lies left of `anchor` (`z = anchor - q`), else right (`z = q - anchor`).
    pub(crate) left: bool,
    pub(crate) tab: Vec<u64>,
}

/// Knots of a smooth input term's table (one more than this).
const LUT_CELLS: u32 = 1024;

/// The largest `|μ''|` of a smooth shape over the line, from its analytic form, where `μ`
/// is continuously differentiable with a bounded second derivative on each side of its
/// [`kink`] (what linear interpolation's `h²/8 max|μ''|` needs on a cell that does not
/// straddle the kink).
fn curvature(shape: &Shape) -> Option<f64> {
    let sig2 = |a: f64| a * a / (6.0 * 3f64.sqrt());
    Some(match *shape {
        Shape::Gaussian { sigma, .. } => 1.0 / (sigma * sigma),
        // s(1 - s)(1 - 2s) peaks at 1 / (6 sqrt 3).
        Shape::Sigmoid { slope, .. } => sig2(slope),
        Shape::SShape { a, b } | Shape::ZShape { a, b } => 4.0 / ((b - a) * (b - a)),
        Shape::PiShape { a, b, c, d } if b <= c => (4.0 / ((b - a) * (b - a))).max(4.0 / ((d - c) * (d - c))),
        Shape::Gauss2 {
            mean1,
            sigma1,
            mean2,
            sigma2,
        } if mean1 <= mean2 => (1.0 / (sigma1 * sigma1)).max(1.0 / (sigma2 * sigma2)),
        // mean1 > mean2: both flanks at once between the means, (g1 g2)'' = g1'' g2 +
        // 2 g1' g2' + g1 g2'' with |g''| <= 1/σ² and |g'| <= e^(-1/2)/σ; C¹ at the means,
        // where each flank's slope is 0.
        Shape::Gauss2 { sigma1, sigma2, .. } => {
            1.0 / (sigma1 * sigma1) + 1.0 / (sigma2 * sigma2) + 2.0 * (-1f64).exp() / (sigma1 * sigma2)
        }
        // 1/2 (1 + cos(2π (x - c) / w)) on the support, 0 outside: continuously
        // differentiable (its slope vanishes at the support's ends), |μ''| <= 2π² / w².
        Shape::Cosine { width, .. } => 2.0 * std::f64::consts::PI.powi(2) / (width * width),
        // s1 s2: (s1 s2)'' = s1'' s2 + 2 s1' s2' + s1 s2'', with |s| <= 1, |s'| <= |a| / 4
        // and |s''| <= a² / (6√3) for each sigmoid.
        Shape::ProdSigmoid { slope1, slope2, .. } => sig2(slope1) + sig2(slope2) + (slope1 * slope2).abs() / 8.0,
        // |s1 - s2|: on each side of the kink ±(s1'' - s2''), at most the sum of the two.
        Shape::DiffSigmoid { slope1, slope2, .. } => sig2(slope1) + sig2(slope2),
        // exp(-10 |x - c| / w): on each side of the kink at c, μ'' = (10/w)² μ.
        Shape::Spike { width, .. } => 100.0 / (width * width),
        // (e - i) / (2e - i - x) on the inflection's side of `end` (1 beyond, the kink):
        // μ'' = 2 (e - i) / (2e - i - x)³ with |2e - i - x| >= |e - i| there.
        Shape::Concave { inflection, end } => 2.0 / ((end - inflection) * (end - inflection)),
        // 1 / (1 + u), u = t^n, t = |x - c| / a, n = 2b: a² μ'' = n u^α / (1 + u)² ·
        // ((n + 1) u - (n - 1)) / (1 + u) with α = 1 - 2/n; the last factor increases from
        // -(n - 1) to n + 1, and u^α / (1 + u)² peaks at u = α / (2 - α) at
        // α^α (2 - α)^(2 - α) / 4. So |μ''| <= n (n + 1) α^α (2 - α)^(2 - α) / (4 a²), for
        // b >= 1 (`untabled` refuses a smaller b: μ'' is unbounded at c).
        Shape::Bell { a, b, .. } if b >= 1.0 => {
            let n = 2.0 * b;
            let al = 1.0 - 2.0 / n;
            n * (n + 1.0) * al.powf(al) * (2.0 - al).powf(2.0 - al) / (4.0 * a * a)
        }
        _ => return None,
    })
}

/// Where a tabled shape is continuous but not differentiable (its slope jumps there), so
/// its table is split there (see [`term_lut`]): a spike's centre, the point where a
/// dsigmoid's two sigmoids cross (`slope1 (x - center1) = slope2 (x - center2)`), a
/// concave's end.
fn kink(shape: &Shape) -> Option<f64> {
    match *shape {
        Shape::Spike { center, .. } => Some(center),
        Shape::DiffSigmoid {
            slope1,
            center1,
            slope2,
            center2,
        } if slope1 != slope2 => Some((slope1 * center1 - slope2 * center2) / (slope1 - slope2)),
        Shape::Concave { end, .. } => Some(end),
        _ => None,
    }
}

/// Why a smooth shape has no table with an error bound: where its slope or its second
/// derivative is unbounded, so linear interpolation errs by more than any `h²` term there.
fn untabled(shape: &Shape) -> Option<&'static str> {
    Some(match *shape {
        Shape::Bell { b, .. } if b < 1.0 => {
            "`bell` with a slope exponent below 1 has an unbounded second derivative at its centre"
        }
        Shape::SemiEllipse { .. } => "`semi_ellipse` has vertical tangents at its ends (an unbounded slope)",
        Shape::Arc { .. } => "`arc` has a vertical tangent at its start (an unbounded slope)",
        _ => return None,
    })
}

/// A smooth input term as tables with linear interpolation (see the module doc): one
/// anchored at `-2^B`, or with a kink at (real, normalised) `p`, one left of it anchored at
/// `floor(p)` and one right of it anchored at `floor(p) + 1`, so that no cell straddles
/// the kink (each piece's knots all lie on its side, some beyond the integer range).
fn term_lut(v: &Variable, term: usize, m2: f64, kink: Option<f64>, fx: Fx) -> TermFixed {
    let u = v.universe;
    let k = fx.b + 1 - LUT_CELLS.trailing_zeros();
    let one = fx_one(fx);
    let top = 1i64 << fx.b;
    let shape = &v.terms[term].shape;
    // (anchor, left, the largest z of the piece's integers).
    let pieces: Vec<(i64, bool, i64)> = match kink.map(|x| norm(u, x, fx.b)) {
        Some(p) if p >= -(top as f64) && p < (top - 1) as f64 => {
            let q0 = p.floor() as i64;
            vec![(q0, true, q0 + top), (q0 + 1, false, top - 1 - (q0 + 1))]
        }
        Some(p) if p >= (top - 1) as f64 => vec![(top - 1, true, 2 * top - 1)],
        _ => vec![(-top, false, 2 * top - 1)],
    };
    let lut = pieces
        .into_iter()
        .map(|(anchor, left, zmax)| {
            let tab = (0..(zmax >> k) + 2)
                .map(|j| {
                    let q = anchor + if left { -(j << k) } else { j << k };
                    let x = 0.5 * (u.lo + u.hi) + 0.5 * u.width() * q as f64 / top as f64;
                    (crate::interpret::membership(shape, x).clamp(0.0, 1.0) * one).round() as u64
                })
                .collect();
            LutPiece { anchor, left, tab }
        })
        .collect();
    let h = u.width() / f64::from(LUT_CELLS);
    TermFixed {
        t: vec![],
        r: vec![],
        o: vec![],
        s: 0,
        e: h * h / 8.0 * m2 + (1.0 + 1e-6) / one,
        lut: Some((lut, k)),
    }
}

/// Why a shape has no continuous piecewise-linear form (the text names the shape).
enum NotPwl {
    /// It jumps (a vertical edge inside the universe, a step, a point).
    Jumps(String),
    /// It is curved.
    Curved(String),
}

impl std::fmt::Display for NotPwl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotPwl::Jumps(why) | NotPwl::Curved(why) => f.write_str(why),
        }
    }
}

/// The breakpoints `(x, μ)` of a continuous piecewise-linear shape over `[lo, hi]`, with
/// the value held constant before the first and after the last, or why there are none.
fn breakpoints(shape: &Shape, lo: f64, hi: f64) -> Result<Vec<(f64, f64)>, NotPwl> {
    let pts: Vec<(f64, f64)> = match shape {
        Shape::Triangle { a, b, c } => vec![(*a, 0.0), (*b, 1.0), (*c, 0.0)],
        Shape::Trapezoid { a, b, c, d } => vec![(*a, 0.0), (*b, 1.0), (*c, 1.0), (*d, 0.0)],
        Shape::Ramp { start, end } if start < end => vec![(*start, 0.0), (*end, 1.0)],
        Shape::Ramp { start, end } => vec![(*end, 1.0), (*start, 0.0)],
        Shape::Points { points } => points.clone(),
        Shape::Rectangle { .. } | Shape::Binary { .. } | Shape::Singleton { .. } => {
            return Err(NotPwl::Jumps(format!("`{}` is discontinuous", shape.keyword())))
        }
        other => return Err(NotPwl::Curved(format!("`{}` is not piecewise linear", other.keyword()))),
    };
    // A vertical edge (two points at one x) is allowed at or beyond the universe's ends.
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (x, y) in pts {
        if let Some(&(px, py)) = out.last() {
            if x == px {
                if y != py && x > lo && x < hi {
                    return Err(NotPwl::Jumps(format!(
                        "`{}` has a vertical edge inside the universe",
                        shape.keyword()
                    )));
                }
                // Keep the value the shape takes on the universe's side.
                if x <= lo {
                    out.pop();
                    out.push((x, y));
                }
                continue;
            }
        }
        out.push((x, y));
    }
    // Outside a triangle's or trapezoid's feet the membership is 0: its first and last
    // values; a foot at a universe end with a vertical edge was handled above.
    Ok(out)
}

/// The integer segments of one input term.
fn term_fixed(v: &Variable, term: usize, fx: Fx) -> Result<TermFixed, Refusal> {
    let t = &v.terms[term];
    let u = v.universe;
    let refuse = |why: String| format!("the input term `{} is {}`: {why}", v.name, t.name);
    if let Some(why) = untabled(&t.shape) {
        return Err(refuse(format!(
            "{why}, so linear interpolation states no error bound there and fixed point cannot evaluate it"
        )));
    }
    if let Some(m2) = curvature(&t.shape) {
        return Ok(term_lut(v, term, m2, kink(&t.shape), fx));
    }
    let pts = breakpoints(&t.shape, u.lo, u.hi).map_err(|why| {
        refuse(match why {
            NotPwl::Jumps(why) => format!("{why} (a rounding of one unit of the input can move the membership by a finite jump), so fixed point states no error bound for it"),
            NotPwl::Curved(why) => format!("{why}, which fixed point cannot evaluate yet"),
        })
    })?;
    let top = 1i64 << fx.b;
    let xs: Vec<f64> = pts.iter().map(|p| norm(u, p.0, fx.b)).collect();
    // Segments: (start as real x, value there, slope per integer unit).
    let mut segs: Vec<(f64, f64, f64)> = vec![(f64::NEG_INFINITY, pts[0].1, 0.0)];
    for k in 0..pts.len() - 1 {
        let slope = (pts[k + 1].1 - pts[k].1) / (xs[k + 1] - xs[k]);
        segs.push((xs[k], pts[k].1, slope));
    }
    segs.push((xs[pts.len() - 1], pts[pts.len() - 1].1, 0.0));
    // Integer starts, clamped to the domain; a later segment with the same start wins.
    let mut kept: Vec<(i64, f64, f64, f64)> = Vec::new();
    for &(x, y, slope) in &segs {
        let st = if x.is_finite() {
            (x.ceil() as i64).max(-top)
        } else {
            -top
        };
        if st >= top {
            break;
        }
        while kept.last().is_some_and(|k| k.0 >= st) {
            kept.pop();
        }
        kept.push((st, x, y, slope));
    }
    let ends: Vec<i64> = (0..kept.len()).map(|k| kept.get(k + 1).map_or(top, |n| n.0)).collect();
    let dmax = (0..kept.len())
        .map(|k| (ends[k] - kept[k].0) as f64)
        .fold(0.0, f64::max);
    let f = fx.f as i32;
    let mut s: u32 = if fx.b == 15 { 40 } else { 30 };
    loop {
        let sc = 2f64.powi(f + s as i32);
        let r: Vec<f64> = kept.iter().map(|k| (k.3 * sc).round()).collect();
        let o: Vec<f64> = kept
            .iter()
            .map(|k| {
                let at = if k.1.is_finite() {
                    k.2 + k.3 * (k.0 as f64 - k.1)
                } else {
                    k.2
                };
                (at * sc).round()
            })
            .collect();
        let worst = (0..kept.len())
            .map(|k| (ends[k] - kept[k].0) as f64 * r[k].abs() + o[k].abs() + 2f64.powi(s as i32))
            .fold(0.0, f64::max);
        if worst < 2f64.powi(62) {
            let e = (0.5 + (0.5 * dmax + 0.5) / 2f64.powi(s as i32) + 1e-6) / fx_one(fx);
            return Ok(TermFixed {
                t: kept.iter().map(|k| k.0).collect(),
                r: r.iter().map(|&x| x as i64).collect(),
                o: o.iter().map(|&x| x as i64).collect(),
                s,
                e,
                lut: None,
            });
        }
        if s <= 8 {
            return Err(format!(
                "the input term `{} is {}` is too steep for fixed point",
                v.name, t.name
            ));
        }
        s -= 1;
    }
}

fn fx_one(fx: Fx) -> f64 {
    2f64.powi(fx.f as i32)
}

/// A condition as C text over the memberships `m_i_t` and its error (units of 1).
fn condition(
    sys: &System,
    a: &Antecedent,
    terms: &mut Vec<(usize, usize)>,
    errs: &dyn Fn(usize, usize) -> Result<f64, Refusal>,
    lsb: f64,
) -> Result<(String, f64), Refusal> {
    Ok(match a {
        Antecedent::Is { input, term } => {
            if !terms.contains(&(*input, *term)) {
                terms.push((*input, *term));
            }
            (format!("m_{input}_{term}"), errs(*input, *term)?)
        }
        Antecedent::Any { .. } => ("FZ_ONE".into(), 0.0),
        Antecedent::Not(x) => {
            let (c, e) = condition(sys, x, terms, errs, lsb)?;
            (format!("(FZ_ONE - {c})"), e)
        }
        Antecedent::Hedge(h, x) => {
            let (c, e) = condition(sys, x, terms, errs, lsb)?;
            hedged(*h, c, e, lsb)
        }
        Antecedent::HedgeFunction(..) => return Err("an expression hedge has no fixed-point form".into()),
        Antecedent::Output { .. } => {
            return Err("a rule reading an output (a chained system) has no fixed-point form yet".into())
        }
        Antecedent::And(ps) | Antecedent::Or(ps) => {
            let and = matches!(a, Antecedent::And(_));
            let (f, prod) = if and {
                use fuzzy_kernel::TNorm as T;
                match sys.ops.and.named() {
                    Some(T::Min) => ("fz_min", Fold::Exact),
                    Some(T::Product) => ("fz_mul", Fold::Product),
                    Some(T::BoundedDifference) => ("fz_bdiff", Fold::Sum),
                    Some(T::EinsteinProduct) => ("fz_eprod", Fold::Quotient),
                    Some(T::HamacherProduct) => ("fz_hprod", Fold::Hamacher),
                    _ => return Err("the system's `and` has no fixed-point form yet (min, product, bounded_difference, einstein_product or hamacher_product)".into()),
                }
            } else {
                use fuzzy_kernel::SNorm as S;
                match sys.ops.or.named() {
                    Some(S::Max) => ("fz_max", Fold::Exact),
                    Some(S::ProbSum) => ("fz_probor", Fold::Probor),
                    Some(S::BoundedSum) => ("fz_bsum", Fold::Sum),
                    Some(S::EinsteinSum) => ("fz_esum", Fold::Quotient),
                    Some(S::HamacherSum) => ("fz_hsum", Fold::Hamacher),
                    _ => return Err("the system's `or` has no fixed-point form yet (max, probor, bounded_sum, einstein_sum or hamacher_sum)".into()),
                }
            };
            let mut acc: Option<(String, f64)> = None;
            for p in ps {
                let (c, e) = condition(sys, p, terms, errs, lsb)?;
                acc = Some(match acc {
                    None => (c, e),
                    Some((ac, ae)) => {
                        let err = match prod {
                            Fold::Exact => ae.max(e),
                            Fold::Product => ae + e + ae * e + 0.5 * lsb,
                            Fold::Probor => ae + e + 0.5 * lsb,
                            Fold::Sum => ae + e,
                            Fold::Quotient => ae + e + lsb * (1.0 + 1e-6),
                            Fold::Hamacher => ae + e + 0.5 * lsb * (1.0 + 1e-6),
                        };
                        (format!("{f}({ac}, {c})"), err)
                    }
                });
            }
            acc.unwrap_or_else(|| ("FZ_ONE".into(), 0.0))
        }
    })
}

/// A strength as C text and its error (units of 1).
type Strength = (String, f64);

/// How a norm's error grows (see the module doc, "Strengths").
#[derive(Clone, Copy)]
enum Fold {
    /// `min`, `max`: the larger error.
    Exact,
    /// `product`: `e_a + e_b + e_a e_b` and half a unit.
    Product,
    /// `probor`: the sum and half a unit.
    Probor,
    /// The bounded norms: the sum (exact integer arithmetic).
    Sum,
    /// The Einstein norms: the sum and one unit.
    Quotient,
    /// The Hamacher norms: the sum and half a unit (one exact quotient, rounded).
    Hamacher,
}

/// `c` (error `e`, units of 1) under the built-in hedge `h`, as C text and its error (see
/// the module doc, "Strengths").
fn hedged(h: Hedge, c: String, e: f64, lsb: f64) -> (String, f64) {
    match h {
        Hedge::Not => (format!("(FZ_ONE - {c})"), e),
        Hedge::Very => (format!("fz_sq({c})"), 2.0 * e + e * e + 0.5 * lsb),
        Hedge::Extremely => (format!("fz_extremely({c})"), 2.0 * e + lsb),
        Hedge::Somewhat => (format!("fz_somewhat({c})"), e.sqrt() + 0.5 * lsb),
        Hedge::Seldom => (format!("fz_seldom({c})"), e.sqrt() + 0.5 * lsb),
    }
}

/// A conclusion's strength: rule `r`'s strength `s_r` under the conclusion's hedges (the
/// last written first), as C text and its error; an expression hedge is refused.
fn concluded(r: usize, hedges: &Hedges, rules: &[RuleFixed], lsb: f64) -> Result<(String, f64), Refusal> {
    hedges
        .as_slice()
        .iter()
        .rev()
        .try_fold((format!("s_{r}"), rules[r].e), |(c, e), h| match h {
            HedgeOp::Named(h) => Ok(hedged(*h, c, e, lsb)),
            HedgeOp::Function(_) => Err("an expression hedge has no fixed-point form".to_string()),
        })
}

/// One rule: its strength's C text (weight included) and error.
pub(crate) struct RuleFixed {
    pub(crate) text: String,
    pub(crate) e: f64,
    /// Its integer strength is 0 wherever the exact one is, and `FZ_ONE` wherever the
    /// exact one is 1 ([`Extremes`]).
    pub(crate) kept: Extremes,
}

/// Whether an integer value is exactly 0 wherever the exact value is (`zero`), and exactly
/// `FZ_ONE` wherever the exact value is 1 (`one`): what `lock_previous` needs of the
/// strengths concluding an output whose errors reach a unit (see the module doc, "State").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Extremes {
    pub(crate) zero: bool,
    pub(crate) one: bool,
}

impl Extremes {
    const BOTH: Extremes = Extremes { zero: true, one: true };
    const NEITHER: Extremes = Extremes {
        zero: false,
        one: false,
    };

    /// `1 - x`: a 0 where `x` is 1 and the reverse.
    fn not(self) -> Extremes {
        Extremes {
            zero: self.one,
            one: self.zero,
        }
    }

    fn and(self, other: Extremes) -> Extremes {
        Extremes {
            zero: self.zero && other.zero,
            one: self.one && other.one,
        }
    }
}

/// [`Extremes`] of an input term's integer membership: a table's are not known (linear
/// interpolation across a cell where the exact membership reaches 0 or 1 need not); a
/// segment's are checked at its first and last integers, the only ones where a linear
/// piece can be 0 or 1 without being constant (a constant one is exact): where the
/// interpreter's membership is within `2^-(F+10)` of 0 (of 1) the integer must be 0
/// (`FZ_ONE`).
fn term_extremes(v: &Variable, term: usize, tf: &TermFixed, fx: Fx) -> Extremes {
    if tf.lut.is_some() {
        return Extremes::NEITHER;
    }
    let top = 1i64 << fx.b;
    let one = 1u64 << fx.f;
    let u = v.universe;
    // Far below a unit, above the few rounding errors of the interpreter at the point.
    let tiny = 1.0 / (1024.0 * one as f64);
    let mut kept = Extremes::BOTH;
    for k in 0..tf.t.len() {
        let end = tf.t.get(k + 1).copied().unwrap_or(top);
        for q in [tf.t[k], end - 1] {
            let x = 0.5 * (u.lo + u.hi) + 0.5 * u.width() * q as f64 / top as f64;
            let mu = crate::interpret::membership(&v.terms[term].shape, x);
            let m = pwl_at(tf, k, q, one);
            kept.zero &= mu > tiny || m == 0;
            kept.one &= mu < 1.0 - tiny || m == one;
        }
    }
    kept
}

/// [`Extremes`] of a condition's integer value, from its terms' (`term`): `not` swaps
/// them; `any` and the hedges other than `not` keep both (each maps 0 to 0 and 1 to 1, in
/// the C as exactly); an `and` whose value is 0 iff an argument is (min, product, Einstein,
/// Hamacher) keeps `zero` where every argument does, and `one` (1 iff every argument is);
/// `bounded_difference` (0 also where `a + b <= 1`) only `one`; an `or` that is 0 iff
/// every argument is and 1 iff one is (max, probor, Einstein, Hamacher) keeps both,
/// `bounded_sum` (1 also where `a + b >= 1`) only `zero`.
fn condition_extremes(sys: &System, a: &Antecedent, term: &dyn Fn(usize, usize) -> Extremes) -> Extremes {
    use fuzzy_kernel::{SNorm as S, TNorm as T};
    let all = |ps: &[Antecedent]| {
        ps.iter()
            .fold(Extremes::BOTH, |k, p| k.and(condition_extremes(sys, p, term)))
    };
    match a {
        Antecedent::Is { input, term: t } => term(*input, *t),
        Antecedent::Any { .. } => Extremes::BOTH,
        Antecedent::Not(x) | Antecedent::Hedge(Hedge::Not, x) => condition_extremes(sys, x, term).not(),
        Antecedent::Hedge(_, x) => condition_extremes(sys, x, term),
        Antecedent::And(ps) => match sys.ops.and.named() {
            Some(T::Min | T::Product | T::EinsteinProduct | T::HamacherProduct) => all(ps),
            Some(T::BoundedDifference) => Extremes { zero: false, ..all(ps) },
            _ => Extremes::NEITHER,
        },
        Antecedent::Or(ps) => match sys.ops.or.named() {
            Some(S::Max | S::ProbSum | S::EinsteinSum | S::HamacherSum) => all(ps),
            Some(S::BoundedSum) => Extremes { one: false, ..all(ps) },
            _ => Extremes::NEITHER,
        },
        _ => Extremes::NEITHER,
    }
}

/// The C's `fz_pwl` at `q` in segment `k`: `(d R + O + 2^(S-1)) >> S`, clamped to `[0, 1]`.
fn pwl_at(tf: &TermFixed, k: usize, q: i64, one: u64) -> u64 {
    let v = i128::from(q - tf.t[k]) * i128::from(tf.r[k]) + i128::from(tf.o[k]) + (1i128 << (tf.s - 1));
    if v <= 0 {
        return 0;
    }
    ((v >> tf.s) as u64).min(one)
}

/// The implication of a sampled centroid, as the C writes it per sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ImpOp {
    Min,
    Product,
    Einstein,
    Hamacher,
}

impl ImpOp {
    fn of(i: Implication) -> Option<ImpOp> {
        use fuzzy_kernel::TNorm as T;
        Some(match i.named()? {
            T::Min => ImpOp::Min,
            T::Product => ImpOp::Product,
            T::EinsteinProduct => ImpOp::Einstein,
            T::HamacherProduct => ImpOp::Hamacher,
            _ => return None,
        })
    }

    /// The rounding one implied sample adds (units of 1; see the module doc, "Strengths").
    fn rounding(self, lsb: f64) -> f64 {
        match self {
            ImpOp::Min => 0.0,
            ImpOp::Product => 0.5 * lsb,
            ImpOp::Einstein => lsb * (1.0 + 1e-6),
            ImpOp::Hamacher => 0.5 * lsb * (1.0 + 1e-6),
        }
    }
}

/// The aggregation of a sampled centroid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AggOp {
    Max,
    Sum,
    Probor,
    Einstein,
    /// `bounded_sum`: `min(1, a + b)`, exact in integers.
    Bounded,
}

impl AggOp {
    fn of(a: Aggregation) -> Option<AggOp> {
        use fuzzy_kernel::SNorm as S;
        Some(match a.named()? {
            S::Max => AggOp::Max,
            S::Sum => AggOp::Sum,
            S::ProbSum => AggOp::Probor,
            S::EinsteinSum => AggOp::Einstein,
            S::BoundedSum => AggOp::Bounded,
            _ => return None,
        })
    }

    /// The rounding one fold adds (units of 1).
    fn rounding(self, lsb: f64) -> f64 {
        match self {
            AggOp::Max | AggOp::Sum | AggOp::Bounded => 0.0,
            AggOp::Probor => 0.5 * lsb,
            AggOp::Einstein => lsb * (1.0 + 1e-6),
        }
    }
}

/// One Mamdani output's sampled centroid.
pub(crate) struct SampledFixed {
    /// Per set: the term, and the (hedged) strengths it takes, as C text (max of them for
    /// `max`).
    pub(crate) sets: Vec<(usize, Vec<String>)>,
    /// Per used term: the tabled memberships at the samples (scale 2^F).
    pub(crate) mu: Vec<(usize, Vec<u64>)>,
    /// The samples' normalised positions at scale 2^U.
    pub(crate) u: Vec<i64>,
    pub(crate) u_bits: u32,
    pub(crate) imp: ImpOp,
    /// The aggregation.
    pub(crate) agg: AggOp,
    /// The exact bisector instead of the centroid.
    pub(crate) bisector: bool,
}

/// How one output is computed.
pub(crate) enum GenOut {
    Constant,
    Sampled(SampledFixed),
    Sugeno(Box<super::fixed::OutFixed>, Vec<String>),
}

/// The whole integer plan of a general system.
pub(crate) struct GenPlan {
    pub(crate) terms: Vec<((usize, usize), TermFixed)>,
    pub(crate) rules: Vec<RuleFixed>,
    pub(crate) outputs: Vec<(GenOut, Stated)>,
}

/// The plan, or why fixed point cannot cover `sys` (the reason names what is missing).
pub(crate) fn plan(sys: &System, number: Number) -> Result<GenPlan, Refusal> {
    let fx = Fx::of(number);
    let lsb = 1.0 / fx_one(fx);
    if sys.blocks.len() > 1 || sys.blocks.iter().any(|b| !b.name.is_empty()) {
        return Err("rule blocks have no fixed-point form yet".into());
    }
    if let Some(why) = super::discontinuity(sys) {
        return Err(why);
    }
    let mut cache: std::collections::BTreeMap<(usize, usize), TermFixed> = Default::default();
    let mut used_terms: Vec<(usize, usize)> = Vec::new();
    let mut rules = Vec::new();
    for r in &sys.rules {
        let errs = |i: usize, t: usize| -> Result<f64, Refusal> { term_fixed(&sys.inputs[i], t, fx).map(|p| p.e) };
        let (mut text, mut e) = condition(sys, &r.antecedent, &mut used_terms, &errs, lsb)?;
        let ext = |i: usize, t: usize| {
            term_fixed(&sys.inputs[i], t, fx).map_or(Extremes::NEITHER, |tf| term_extremes(&sys.inputs[i], t, &tf, fx))
        };
        let mut kept = condition_extremes(sys, &r.antecedent, &ext);
        if r.weight != 1.0 {
            let w = (r.weight * fx_one(fx)).round() as u64;
            text = format!("fz_mul({text}, {w}u)");
            e += lsb + 1e-9 * lsb;
            // w s is 0 where s is, never 1.
            kept.one = false;
        }
        rules.push(RuleFixed { text, e, kept });
    }
    for &(i, t) in &used_terms {
        cache.insert((i, t), term_fixed(&sys.inputs[i], t, fx)?);
    }
    let mut outputs = Vec::new();
    for (o, out) in sys.outputs.iter().enumerate() {
        outputs.push(out_plan(sys, o, out, &rules, fx, number)?);
    }
    Ok(GenPlan {
        terms: used_terms
            .iter()
            .map(|k| (*k, cache.remove(k).expect("planned above")))
            .collect(),
        rules,
        outputs,
    })
}

fn out_plan(
    sys: &System,
    o: usize,
    out: &Output,
    rules: &[RuleFixed],
    fx: Fx,
    number: Number,
) -> Result<(GenOut, Stated), Refusal> {
    let name = &out.var.name;
    let lsb = 1.0 / fx_one(fx);
    let ops = sys.output_ops(o);
    // (rule, term) of every conclusion about the output, and its strength (hedged).
    let (concl, strengths): (Vec<(usize, usize)>, Vec<Strength>) = sys
        .rules
        .iter()
        .enumerate()
        .flat_map(|(r, rule)| rule.consequents.iter().filter(|c| c.output == o).map(move |c| (r, c)))
        .map(|(r, c)| Ok(((r, c.term), concluded(r, &c.hedges, rules, lsb)?)))
        .collect::<Result<Vec<_>, Refusal>>()?
        .into_iter()
        .unzip();
    let e_s = strengths.iter().map(|s| s.1).fold(0.0, f64::max);
    // An integer strength 0 wherever the exact one is: within a unit, or by structure.
    let zeros_kept = || {
        sys.rules.iter().enumerate().all(|(r, rule)| {
            rule.consequents.iter().filter(|c| c.output == o).all(|c| {
                let nots = c
                    .hedges
                    .as_slice()
                    .iter()
                    .filter(|h| matches!(h, HedgeOp::Named(Hedge::Not)))
                    .count();
                let k = if nots % 2 == 1 {
                    rules[r].kept.not()
                } else {
                    rules[r].kept
                };
                k.zero
            })
        })
    };
    if out.ops.lock_previous && e_s >= lsb && !zeros_kept() {
        return Err(format!("output `{name}`: `lock_previous` keeps the previous value where nothing fires, and a strength concluding it may be off by {:.2} units and is not 0 by construction wherever the exact one is (a table, a `bounded_difference` or `bounded_sum` where a `not` reads it, or a segment end where the integer misses 0 or 1), so the C could compute a value where the interpreter keeps its own, and fixed point states no bound for the value kept", e_s / lsb));
    }
    if sys.is_tsukamoto(o) || sys.is_inverse_tsukamoto(o) {
        return Err(format!("output `{name}`: a Tsukamoto output (a weighted mean of where its monotone terms reach the strengths: the terms' inverses) has no fixed-point form yet"));
    }
    let proportional = sys.ops.activation == fuzzy_kernel::Activation::Proportional;
    if ops.defuzzifier.is_sugeno() {
        let plan = super::plan_output(sys, out, number).map_err(|e| e.to_string())?;
        let OutPlan::Sugeno {
            consts,
            coeffs,
            mut average,
        } = plan
        else {
            return Ok((GenOut::Constant, Stated::Global(Some(0.0))));
        };
        if proportional {
            // Σ (w_i / S) z_i with S = Σ w_i over every rule is the weighted average of the
            // rules' values when each rule concludes the output once, unhedged (and the
            // weighted average is unchanged by the division): per point from the exact Σ w.
            let once = sys.rules.iter().all(|r| {
                let on_o: Vec<_> = r.consequents.iter().filter(|c| c.output == o).collect();
                on_o.len() == 1 && on_o[0].hedges.as_slice().is_empty()
            });
            if !once {
                return Err(format!("output `{name}`: `activation = proportional` divides each strength by the sum over every rule, which fixed point writes as a weighted average only where every rule concludes the output once, without hedges"));
            }
            average = true;
        }
        let mut used: Vec<usize> = concl.iter().map(|c| c.1).collect();
        used.sort_unstable();
        used.dedup();
        let sw = SumWeights {
            used,
            nc: concl.len() as f64,
            d_max: concl.iter().map(|&(r, _)| sys.rules[r].weight).sum(),
            d_min: None,
        };
        let (of, stated) = sugeno_fixed(sys, o, &consts, coeffs.as_deref(), average, e_s, &sw, fx)?;
        return Ok((
            GenOut::Sugeno(Box::new(of), strengths.into_iter().map(|s| s.0).collect()),
            stated,
        ));
    }
    if out.var.terms.iter().any(|t| t.shape.is_sugeno()) {
        return Ok((GenOut::Constant, Stated::Global(Some(0.0))));
    }
    let refuse = |why: &str| Err(format!("output `{name}`: {why}"));
    if proportional {
        return refuse("`activation = proportional` divides each strength by the sum over every rule, which fixed point writes only for a Sugeno output (as a weighted average)");
    }
    let (res, bisector) = match ops.defuzzifier {
        Defuzzifier::Centroid(res) => (res, false),
        Defuzzifier::Bisector(None) => (None, true),
        _ => {
            return refuse(
                "only the centroid, the exact bisector and the Sugeno defuzzifiers have a fixed-point form yet",
            )
        }
    };
    let Some(imp) = ImpOp::of(ops.implication) else {
        return refuse(
            "only min, product, einstein_product and hamacher_product implication have a fixed-point form yet",
        );
    };
    let Some(agg) = AggOp::of(ops.aggregation) else {
        return refuse("only max, sum, probor and einstein_sum aggregation have a fixed-point form yet");
    };
    let (max, bounded) = (
        agg == AggOp::Max,
        matches!(agg, AggOp::Probor | AggOp::Einstein | AggOp::Bounded),
    );
    if bisector {
        if out.ops.lock_previous {
            return refuse("the bisector's bound reads the aggregate near the bisector, not its area, so `lock_previous` (which keeps the value where the area is 0) has no fixed-point form with it yet");
        }
        let pwl = matches!(imp, ImpOp::Min | ImpOp::Product)
            && matches!(agg, AggOp::Max | AggOp::Sum | AggOp::Bounded)
            && out.var.terms.iter().all(|t| {
                matches!(t.shape, Shape::Points { .. } | Shape::Rectangle { .. })
                    || breakpoints(&t.shape, out.var.universe.lo, out.var.universe.hi).is_ok()
            });
        if !pwl {
            return refuse("the exact bisector in fixed point needs a piecewise-linear aggregate (piecewise-linear terms, min or product implication, max, sum or bounded_sum aggregation): its bound reads the aggregate's smallest value near the bisector");
        }
    }
    let u = out.var.universe;
    let (n, grid) = match res {
        Some(s) => (s.n, s.grid.kernel()),
        None => (EXACT_SAMPLES, fuzzy_kernel::Grid::Midpoint),
    };
    if n == 0 || n > 4096 {
        return refuse("more than 4096 samples");
    }
    let ys: Vec<f64> = (0..n).map(|k| grid.point(u.lo, u.hi, n, k)).collect();
    let us: Vec<f64> = ys.iter().map(|&y| norm(u, y, 0)).collect();
    // Sets: one per term for max (its level the max of the strengths), one per rule for sum.
    let sets: Vec<(usize, Vec<String>)> = if max {
        let mut ts: Vec<usize> = concl.iter().map(|c| c.1).collect();
        ts.sort_unstable();
        ts.dedup();
        ts.iter()
            .map(|&t| {
                let on_t = concl.iter().zip(&strengths).filter(|(c, _)| c.1 == t);
                (t, on_t.map(|(_, s)| s.0.clone()).collect())
            })
            .collect()
    } else {
        concl
            .iter()
            .zip(&strengths)
            .map(|(&(_, t), s)| (t, vec![s.0.clone()]))
            .collect()
    };
    let mut terms: Vec<usize> = sets.iter().map(|s| s.0).collect();
    terms.sort_unstable();
    terms.dedup();
    let one = fx_one(fx);
    let mu: Vec<(usize, Vec<u64>)> = terms
        .iter()
        .map(|&t| {
            let sh = &out.var.terms[t].shape;
            let v = ys
                .iter()
                .map(|&y| (crate::interpret::membership(sh, y).clamp(0.0, 1.0) * one).round() as u64)
                .collect();
            (t, v)
        })
        .collect();
    let nsets = if max { 1.0 } else { sets.len() as f64 };
    // probor and einstein_sum stay in [0, 1].
    let agg_max = if bounded { 1.0 } else { nsets } * (1.0 + 4.0 * lsb);
    // U: as many bits as keep N · agg_max · 2^F · 2^U below 2^62.
    let u_bits = (61 - fx.f as i32 - (n as f64 * agg_max).log2().ceil() as i32).min(fx.b as i32 + 8);
    if u_bits < 8 {
        return refuse("too many samples and sets for 64-bit sums");
    }
    let u_bits = u_bits as u32;
    let ui: Vec<i64> = us
        .iter()
        .map(|&x| (x * 2f64.powi(u_bits as i32)).round() as i64)
        .collect();
    let u_err = us
        .iter()
        .zip(&ui)
        .map(|(&x, &q)| (q as f64 * 2f64.powi(-(u_bits as i32)) - x).abs())
        .fold(0.0, f64::max)
        + 1e-15;
    // The table's half unit, and the implication's rounding (each 1-Lipschitz in both
    // arguments on [0, 1]², see "Strengths").
    let e_v = e_s + 0.5 * lsb + imp.rounding(lsb);
    // max keeps the error; sum adds it per set; probor and einstein_sum too (1-Lipschitz in
    // each argument on [0, 1]²), plus their rounding per set.
    let e_agg = nsets * e_v + nsets * agg.rounding(lsb);
    let mut e_a = 2.0 * e_agg;
    let mut e_m = 2.0 * e_agg + 2.0 * agg_max * u_err;
    let mut e_f = 0.0;
    if res.is_none() {
        let (d_a, d_m, f) = discretisation(out, &sets, imp, agg, n)?;
        e_a += d_a;
        e_m += d_m;
        // The running area inside a cell: linear in the C, off by at most h (l h + jump).
        let h = 2.0 / f64::from(n);
        e_f = e_a + h * (f.l * h + f.jump);
    }
    let stated = Stated::PerPoint(if bisector {
        // |F(b̃) - F(b)| <= E_F + E_A/2 <= 1.5 E_F; where the aggregate is at least m within
        // BISECTOR_WINDOW of b (and 1.5 E_F / m below that window), |b̃ - b| <= 1.5 E_F / m.
        PerPoint {
            e_const: 2f64.powi(-(fx.b as i32)) + 1e-12,
            e_num: 1.5 * e_f,
            e_den: 1.5 * e_f / BISECTOR_WINDOW,
            hw: 0.5 * u.width(),
        }
    } else {
        PerPoint {
            e_const: 2f64.powi(-(fx.b as i32)) + 1e-12,
            e_num: e_m + e_a,
            e_den: e_a,
            hw: 0.5 * u.width(),
        }
    });
    Ok((
        GenOut::Sampled(SampledFixed {
            sets,
            mu,
            u: ui,
            u_bits,
            imp,
            agg,
            bisector,
        }),
        stated,
    ))
}

/// The midpoint rule's errors `(|A_N - A|, |M_N - M|)` for the exact centroid of output `o`
/// (see the module doc): the smaller of the kink count's bound (piecewise-linear terms,
/// `max` or `sum`) and the total variation's (any term [`term_variation`] bounds).
fn discretisation(
    out: &Output,
    sets: &[(usize, Vec<String>)],
    imp: ImpOp,
    agg: AggOp,
    n: u32,
) -> Result<(f64, f64, Variation), Refusal> {
    let name = &out.var.name;
    let u = out.var.universe;
    let h = 2.0 / f64::from(n);
    let mut vars = Vec::with_capacity(sets.len());
    for &(t, _) in sets {
        let shape = &out.var.terms[t].shape;
        let v = term_variation(shape, u)
            .map_err(|why| format!("output `{name}`: the exact centroid needs terms whose slope has a bounded variation ({why}); `centroid(N)` samples any"))?;
        if v.mono.is_infinite() && matches!(imp, ImpOp::Einstein | ImpOp::Hamacher) {
            return Err(format!("output `{name}`: the exact centroid with `implication = {}` needs the number of monotone pieces of each term, which fixed point does not know for `{}`; `centroid(N)` samples it", if imp == ImpOp::Einstein { "einstein_product" } else { "hamacher_product" }, shape.keyword()));
        }
        vars.push(implied_variation(v, imp));
    }
    let f = aggregate_variation(&vars, agg);
    // A jump J inside a cell moves the midpoint rule by at most J h/2 (J h/2 (1 + h) for
    // the moment); the rest is the continuous part's `h²/8` times its slope's variation
    // (`(u f)' = f + u f'` varies by at most `tv + 4 l + jump`).
    let by_variation = (
        h * h / 8.0 * f.tv + f.jump * h / 2.0,
        h * h / 8.0 * (f.tv + 4.0 * f.l + f.jump) + f.jump * h / 2.0 * (1.0 + h),
    );
    let pwl = matches!(imp, ImpOp::Min | ImpOp::Product) && matches!(agg, AggOp::Max | AggOp::Sum);
    let by_kinks = pwl.then(|| kink_bound(out, sets, agg == AggOp::Max, h)).flatten();
    Ok(match by_kinks {
        Some((a, m)) => (a.min(by_variation.0), m.min(by_variation.1), f),
        None => (by_variation.0, by_variation.1, f),
    })
}

/// The kink count's bound `(K L h²/4, (2K + 4) L h²/8)` where every term of the sets is
/// continuous piecewise linear (`None` where one is not).
fn kink_bound(out: &Output, sets: &[(usize, Vec<String>)], max: bool, h: f64) -> Option<(f64, f64)> {
    let u = out.var.universe;
    let (mut l, mut p) = (0.0f64, 0.0f64);
    for &(t, _) in sets {
        let pts = breakpoints(&out.var.terms[t].shape, u.lo, u.hi).ok()?;
        let slope = pwl_variation(&pts, u).l;
        l = if max { l.max(slope) } else { l + slope };
        p += (2 * pts.len()) as f64;
    }
    let m = sets.len() as f64;
    let k = if max { p + (p + 1.0) * (m - 1.0).max(0.0) } else { p };
    Some((k * l * h * h / 4.0, (2.0 * k + 4.0) * l * h * h / 8.0))
}

/// Bounds on a function's slope over the normalised universe `[-1, 1]`: `tv` on the total
/// variation of `f'` (its jumps included), `l` on `|f'|`; `jump` on the sum of the jumps of
/// `f` itself inside the universe, `n` on their number (a `points` term's vertical edges,
/// a `rectangle`'s sides).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Variation {
    tv: f64,
    l: f64,
    jump: f64,
    n: f64,
    /// The number of pieces on which `f` is monotone (infinite: not known).
    mono: f64,
}

/// [`Variation`] of an output term over its universe: a piecewise-linear term's slope
/// changes, largest slope and vertical edges; a smooth term's `∫|μ''| <= 2 C` (`C` its
/// [`curvature`] in normalised units) plus a jump of at most `2 l` at its [`kink`], and
/// `l = √(2C)` (a slope `s` with `|μ''| <= C` keeps `|μ'| >= s - C |x - x0|` on one side,
/// where `μ` would move by `s²/(2C)`, which the range `[0, 1]` caps at 1), and its
/// [`monotone_pieces`].
fn term_variation(shape: &Shape, u: Universe) -> Result<Variation, String> {
    match breakpoints(shape, u.lo, u.hi) {
        Ok(pts) => Ok(pwl_variation(&pts, u)),
        Err(NotPwl::Jumps(why)) => match shape {
            Shape::Points { points } => Ok(pwl_variation(points, u)),
            Shape::Rectangle { start, end } => Ok(pwl_variation(
                &[(*start, 0.0), (*start, 1.0), (*end, 1.0), (*end, 0.0)],
                u,
            )),
            _ => Err(why),
        },
        Err(NotPwl::Curved(why)) => {
            if let Some(why) = untabled(shape) {
                return Err(why.into());
            }
            let c = curvature(shape).ok_or(why)? * (0.5 * u.width()).powi(2);
            let l = (2.0 * c).sqrt();
            let inside = kink(shape).is_some_and(|x| x > u.lo && x < u.hi);
            Ok(Variation {
                tv: 2.0 * c + if inside { 2.0 * l } else { 0.0 },
                l,
                jump: 0.0,
                n: 0.0,
                mono: monotone_pieces(shape),
            })
        }
    }
}

/// [`Variation`] of the piecewise-linear function through `pts` (sorted by `x`, constant
/// before the first and after the last; two points at one `x` a vertical edge).
fn pwl_variation(pts: &[(f64, f64)], u: Universe) -> Variation {
    let mut slopes = vec![0.0];
    let (mut jump, mut n) = (0.0, 0.0);
    for w in pts.windows(2) {
        let dx = norm(u, w[1].0, 0) - norm(u, w[0].0, 0);
        if dx > 0.0 {
            slopes.push((w[1].1 - w[0].1) / dx);
        } else if w[0].0 > u.lo && w[0].0 < u.hi && w[1].1 != w[0].1 {
            jump += (w[1].1 - w[0].1).abs();
            n += 1.0;
        }
    }
    slopes.push(0.0);
    // Direction changes of the values (vertical edges included), flat parts skipped.
    let steps: Vec<f64> = pts.windows(2).map(|w| w[1].1 - w[0].1).filter(|d| *d != 0.0).collect();
    let turns = steps.windows(2).filter(|w| (w[0] > 0.0) != (w[1] > 0.0)).count();
    Variation {
        tv: slopes.windows(2).map(|w| (w[1] - w[0]).abs()).sum(),
        l: slopes.iter().fold(0.0, |a: f64, s| a.max(s.abs())),
        jump,
        n,
        mono: (turns + 1) as f64,
    }
}

/// On how many pieces a smooth shape is monotone over the line: one for the sigmoids, the
/// s and z shapes and concave; two for the bumps (gaussian, bell, cosine, pi_shape, spike,
/// gauss2: a nondecreasing flank times a nonincreasing one, both log-concave, and psigmoid:
/// two sigmoids, log-concave, so unimodal); not known for dsigmoid.
fn monotone_pieces(shape: &Shape) -> f64 {
    match shape {
        Shape::Sigmoid { .. } | Shape::SShape { .. } | Shape::ZShape { .. } | Shape::Concave { .. } => 1.0,
        Shape::Gaussian { .. }
        | Shape::Bell { .. }
        | Shape::Cosine { .. }
        | Shape::PiShape { .. }
        | Shape::Spike { .. }
        | Shape::Gauss2 { .. }
        | Shape::ProdSigmoid { .. } => 2.0,
        _ => f64::INFINITY,
    }
}

/// [`Variation`] of one implied set from its term's: `w μ` (product) scales all by
/// `w <= 1`; `min(w, μ)` keeps `l` and the jumps, and its slope jumps by `|μ'|` where `μ`
/// crosses `w`: between consecutive crossings with no jump of `μ` between them `μ'`
/// changes sign, so `|μ'(z_i)| + |μ'(z_i+1)|` is at most the variation of `μ'` there, and
/// `Σ |μ'(z_i)| <= (tv + 2 l + 2 n l) / 2`. The Einstein and Hamacher products `T(w, μ)`:
/// `(T(w, μ))' = T_μ μ'` with `T_μ` in `[0, 1]` and monotone in `μ` (`w (2 - w) / D²`,
/// `D = 1 + (1 - w)(1 - μ)`; `w² / (w + μ (1 - w))²`), so `T_μ(w, μ(x))` varies by at most
/// 1 on each monotone piece of `μ`: `tv + l mono`.
fn implied_variation(v: Variation, imp: ImpOp) -> Variation {
    match imp {
        ImpOp::Product => v,
        ImpOp::Min => Variation {
            tv: 1.5 * v.tv + v.l * (1.0 + v.n),
            ..v
        },
        ImpOp::Einstein | ImpOp::Hamacher => Variation {
            tv: v.tv + v.l * v.mono,
            ..v
        },
    }
}

/// [`Variation`] of the aggregate. `sum` adds all. `max` switches between sets only
/// upwards where it is continuous (the new set's slope is the larger), so its slope's
/// upward moves are the sets' own, the switches' and at most `2 l` at each jump, and its
/// downward ones the sets' and at most `2 l` at each jump; as they differ by
/// `f'(1) - f'(-1) <= 2 l`, `tv <= 2 Σ tv + 2 l + 4 n l`. `probor` (`a + b - ab`, folded as
/// the C does): `a'(1 - b) + b'(1 - a)` varies by at most `tv_a + tv_b + l_a TV(b) + l_b
/// TV(a)`, with `TV(b) <= 2 l_b + jump_b`; `einstein_sum`: `S_a a' + S_b b'` with `S_a`,
/// `S_b` in `[0, 1]` and Lipschitz in `(a, b)` ([`EINSTEIN_SA_A`], 4), so
/// `tv_a + tv_b + l_a (0.77 TV(a) + 4 TV(b)) + l_b (0.77 TV(b) + 4 TV(a))`. Jumps add
/// (every aggregation here is 1-Lipschitz in each set, or their sum). `bounded_sum` folds to
/// `min(1, Σ)`: the sum's, clipped at 1 as [`implied_variation`] clips at a level.
fn aggregate_variation(sets: &[Variation], agg: AggOp) -> Variation {
    let total = |f: fn(&Variation) -> f64| sets.iter().map(f).sum::<f64>();
    if agg == AggOp::Max {
        let l = sets.iter().fold(0.0, |a: f64, v| a.max(v.l));
        let n = total(|v| v.n);
        return Variation {
            tv: 2.0 * total(|v| v.tv) + 2.0 * l + 4.0 * n * l,
            l,
            jump: total(|v| v.jump),
            n,
            mono: f64::INFINITY,
        };
    }
    let zero = Variation {
        tv: 0.0,
        l: 0.0,
        jump: 0.0,
        n: 0.0,
        mono: f64::INFINITY,
    };
    // The variation of the function itself.
    let var = |v: &Variation| 2.0 * v.l + v.jump;
    let sum = sets.iter().fold(zero, |a, b| Variation {
        tv: a.tv
            + b.tv
            + match agg {
                AggOp::Probor => a.l * var(b) + b.l * var(&a),
                AggOp::Einstein => {
                    a.l * (EINSTEIN_SA_A * var(&a) + 4.0 * var(b)) + b.l * (EINSTEIN_SA_A * var(b) + 4.0 * var(&a))
                }
                AggOp::Max | AggOp::Sum | AggOp::Bounded => 0.0,
            },
        l: a.l + b.l,
        jump: a.jump + b.jump,
        n: a.n + b.n,
        mono: f64::INFINITY,
    });
    // bounded_sum folds to min(1, Σ): the sum clipped at 1, as `min` implication clips.
    if agg == AggOp::Bounded {
        implied_variation(sum, ImpOp::Min)
    } else {
        sum
    }
}

/// `max |∂S_a/∂a|` of the Einstein sum `S = (a + b) / (1 + ab)` on `[0, 1]²`:
/// `S_a = (1 - b²) / (1 + ab)²`, `∂S_a/∂a = -2b (1 - b²) / (1 + ab)³`, at most
/// `2 max b (1 - b²) = 4 / (3√3)`; `|∂S_a/∂b| = 2 (a + b) / (1 + ab)³ <= 4`.
const EINSTEIN_SA_A: f64 = 0.769_800_358_919_501_4;

/// The stated bounds of a general system's outputs.
pub(crate) fn bounds(sys: &System, number: Number) -> Result<Vec<Stated>, Refusal> {
    Ok(plan(sys, number)?.outputs.into_iter().map(|(_, s)| s).collect())
}

/// The header's lines on the outputs' bounds.
pub(crate) fn header_doc(sys: &System, number: Number) -> String {
    let mut h = String::new();
    let Ok(p) = plan(sys, number) else { return h };
    let _ = writeln!(
        h,
        " * General strategy (not a grid): the bound of a divided output holds per point,\n *   |error| <= hw * (E_CONST + E_NUM / (A - E_DEN))  where A > E_DEN,\n * A the exact normalised area of the aggregate (centroid: (2/N) * sum of the samples, or\n * the integral over the normalised universe [-1, 1]) or the exact sum of the weights\n * (weighted average); no bound where A <= E_DEN (almost nothing fires)."
    );
    for (o, (out, (_, s))) in sys.outputs.iter().zip(&p.outputs).enumerate() {
        let _ = match s {
            Stated::Global(Some(b)) => writeln!(h, " * {:<10} error <= {b:.3e} everywhere", out.var.name),
            Stated::Global(None) => writeln!(h, " * {:<10} no error bound", out.var.name),
            Stated::PerPoint(pp) => writeln!(
                h,
                " * {:<10} E_CONST = {:.3e}, E_NUM = {:.3e}, E_DEN = {:.3e}",
                out.var.name, pp.e_const, pp.e_num, pp.e_den
            ),
        };
        if matches!(sys.output_ops(o).defuzzifier, Defuzzifier::Bisector(None)) {
            let _ = writeln!(
                h,
                " * {:<10} (the exact bisector: A is the aggregate's smallest value within {BISECTOR_WINDOW}\n *            of the exact bisector, both normalised)",
                ""
            );
        }
        if out.ops.lock_previous {
            let _ = writeln!(
                h,
                " * {:<10} where nothing fires: the value kept, within the bound of the step that
 *            computed it (the integer strengths are 0 exactly where the exact ones are)",
                ""
            );
        }
    }
    h
}

/// The lines writing output `out` from `value` (its integer, `dflt` where `mass <= 0`:
/// nothing fired), as the interpreter's `settle` does for `lock_previous`: where nothing
/// fired, the previous value if the state has one, else the default (which gives the state
/// a value unless it is NaN). Without `lock_previous`, the value as it is.
fn settle(out: &Output, mass: &str, value: &str, dflt: &str) -> String {
    let name = &out.var.name;
    if !out.ops.lock_previous {
        return format!("        fz_out->{name} = {value};\n");
    }
    let finite = u8::from(out.default.is_finite());
    format!(
        "        if ({mass} > 0) {{\n            fz_s->{name} = {value};\n            fz_s->fz_set_{name} = 1;\n        }} else if (!fz_s->fz_set_{name}) {{\n            fz_s->{name} = {dflt};\n            fz_s->fz_set_{name} = {finite};\n        }}\n        fz_out->{name} = fz_s->{name};\n"
    )
}

/// The C source of a general system in fixed point.
pub(crate) fn source(sys: &System, number: Number) -> Result<String, Refusal> {
    let fx = Fx::of(number);
    let p = plan(sys, number)?;
    let sfx = number.suffix();
    let io = number.c_type();
    let name = &sys.name;
    let one = 1u64 << fx.f;
    let top = 1i64 << fx.b;
    let il = |x: i64| format!("{x}LL");
    let uty = fx.uty;
    let mut tables = String::new();
    let mut body = String::new();
    let params: String = sys.inputs.iter().map(|v| format!("{io} {}, ", v.name)).collect();
    let state = super::general::has_state(sys);
    if state {
        let _ = writeln!(body, "void {name}_init{sfx}({name}_state{sfx} *fz_s)\n{{");
        for out in sys.outputs.iter().filter(|o| o.ops.lock_previous) {
            let _ = writeln!(body, "    fz_s->{0} = 0;\n    fz_s->fz_set_{0} = 0;", out.var.name);
        }
        body.push_str("}\n\n");
        let _ = writeln!(
            body,
            "void {name}_step{sfx}({name}_state{sfx} *fz_s, {params}{name}_output{sfx} *fz_out)\n{{"
        );
    } else {
        let _ = writeln!(body, "void {name}_infer{sfx}({params}{name}_output{sfx} *fz_out)\n{{");
    }
    for ((i, t), tf) in &p.terms {
        let v = &sys.inputs[*i];
        let id = format!("IN_{i}_{t}");
        if let Some((pieces, k)) = &tf.lut {
            let mut reads = Vec::new();
            for (j, pc) in pieces.iter().enumerate() {
                let tab_id = if pieces.len() == 1 {
                    format!("{id}_TAB")
                } else {
                    format!("{id}_TAB{j}")
                };
                let (dir, z) = if pc.left {
                    ("-", format!("{}LL - (int64_t){}", pc.anchor, v.name))
                } else if pc.anchor < 0 {
                    ("+", format!("(int64_t){} + {}LL", v.name, -pc.anchor))
                } else {
                    ("+", format!("(int64_t){} - {}LL", v.name, pc.anchor))
                };
                let _ = writeln!(
                    tables,
                    "/* `{} is {}` at {} {dir} j 2^{k} (scale 2^F). */\nstatic const uint32_t {tab_id}[{}] = {{{}}};",
                    v.name,
                    v.terms[*t].name,
                    pc.anchor,
                    pc.tab.len(),
                    pc.tab.iter().map(|x| format!("{x}u")).collect::<Vec<_>>().join(", ")
                );
                reads.push(format!("fz_lut({z}, {tab_id}, {k})"));
            }
            let read = match &pieces[..] {
                [l, _] => format!("(int64_t){} <= {}LL ? {} : {}", v.name, l.anchor, reads[0], reads[1]),
                _ => reads.join(""),
            };
            let _ = writeln!(body, "    const {uty} m_{i}_{t} = ({uty})({read});");
            continue;
        }
        let list = |x: &[i64]| x.iter().map(|&y| il(y)).collect::<Vec<_>>().join(", ");
        let _ = writeln!(
            tables,
            "/* `{} is {}`: segment starts, slopes and values there (scale 2^(F + {})). */\nstatic const int64_t {id}_T[{n}] = {{{}}};\nstatic const int64_t {id}_R[{n}] = {{{}}};\nstatic const int64_t {id}_O[{n}] = {{{}}};",
            v.name,
            v.terms[*t].name,
            tf.s,
            list(&tf.t),
            list(&tf.r),
            list(&tf.o),
            n = tf.t.len()
        );
        let _ = writeln!(
            body,
            "    const {uty} m_{i}_{t} = ({uty})fz_pwl((int64_t){}, {id}_T, {id}_R, {id}_O, {}, {});",
            v.name,
            tf.t.len(),
            tf.s
        );
    }
    for (r, rule) in p.rules.iter().enumerate() {
        let _ = writeln!(body, "    const {uty} s_{r} = {};", rule.text);
    }
    for (o, (out, (g, _))) in sys.outputs.iter().zip(&p.outputs).enumerate() {
        let oname = &out.var.name;
        let qd = norm(out.var.universe, out.default, fx.b)
            .round()
            .clamp(-(top as f64), (top - 1) as f64) as i64;
        match g {
            GenOut::Constant => {
                let _ = writeln!(body, "    fz_out->{oname} = ({io}){};", qd);
            }
            GenOut::Sampled(sf) => {
                let n = sf.u.len();
                if !sf.bisector {
                    let _ = writeln!(
                        tables,
                        "/* `{oname}`: the samples' normalised positions (scale 2^{}). */\nstatic const int64_t OUT_{o}_U[{n}] = {{{}}};",
                        sf.u_bits,
                        sf.u.iter().map(|&x| il(x)).collect::<Vec<_>>().join(", ")
                    );
                }
                for (t, mu) in &sf.mu {
                    let _ = writeln!(
                        tables,
                        "/* `{oname} is {}` at the samples (scale 2^F). */\nstatic const uint32_t OUT_{o}_MU_{t}[{n}] = {{{}}};",
                        out.var.terms[*t].name,
                        mu.iter().map(|x| format!("{x}u")).collect::<Vec<_>>().join(", ")
                    );
                }
                let _ = writeln!(body, "    {{\n        int64_t area = 0, moment = 0;\n        int k;");
                for (j, (_, rs)) in sf.sets.iter().enumerate() {
                    let lv = rs
                        .iter()
                        .cloned()
                        .reduce(|a, b| format!("fz_max({a}, {b})"))
                        .unwrap_or_else(|| "0u".into());
                    let _ = writeln!(body, "        const {uty} l{j} = {lv};");
                }
                let mut sample = format!("            {uty} v = 0;\n");
                for (j, (t, _)) in sf.sets.iter().enumerate() {
                    let f = match sf.imp {
                        ImpOp::Min => "fz_min",
                        ImpOp::Product => "fz_mul",
                        ImpOp::Einstein => "fz_eprod",
                        ImpOp::Hamacher => "fz_hprod",
                    };
                    let set = format!("{f}(l{j}, ({uty})OUT_{o}_MU_{t}[k])");
                    let agg = match sf.agg {
                        AggOp::Max => format!("v = fz_max(v, {set});"),
                        AggOp::Probor => format!("v = fz_probor(v, {set});"),
                        AggOp::Einstein => format!("v = fz_esum(v, {set});"),
                        AggOp::Sum => format!("v += {set};"),
                        AggOp::Bounded => format!("v = fz_bsum(v, {set});"),
                    };
                    let _ = writeln!(sample, "            {agg}");
                }
                if sf.bisector {
                    // The cell where twice the running area passes the whole, and the
                    // position in it: u = (2kv + area - 2 cum - N v) / (N v), N = 2^10.
                    let _ = writeln!(
                        body,
                        "        int64_t cum = 0, num = 0, vk = 0;\n        (void)moment;\n        for (k = 0; k < {n}; k++) {{\n{sample}            area += (int64_t)v;\n        }}\n        for (k = 0; k < {n} && vk == 0; k++) {{\n{sample}            if (2 * (cum + (int64_t)v) > area) {{\n                vk = (int64_t)v;\n                num = 2 * (int64_t)k * vk + area - 2 * cum - {n}LL * vk;\n            }} else {{\n                cum += (int64_t)v;\n            }}\n        }}\n{}    }}",
                        settle(
                            out,
                            "area",
                            &format!("fz_quot(num, vk, {}, ({io}){qd})", fx.b as i32 - 10),
                            &format!("({io}){qd}")
                        )
                    );
                } else {
                    let _ = writeln!(
                        body,
                        "        for (k = 0; k < {n}; k++) {{\n{sample}            area += (int64_t)v;\n            moment += (int64_t)v * OUT_{o}_U[k];\n        }}\n{}    }}",
                        settle(
                            out,
                            "area",
                            &format!("fz_quot(moment, area, {}, ({io}){qd})", fx.b as i32 - sf.u_bits as i32),
                            &format!("({io}){qd}")
                        )
                    );
                }
            }
            GenOut::Sugeno(of, rs) => {
                let sg = of.sugeno.as_ref().expect("a Sugeno plan");
                let n_in = sys.inputs.len();
                let k0: Vec<String> = sg.k0.iter().map(|&x| il(x)).collect();
                let _ = writeln!(
                    tables,
                    "/* Each term of `{oname}` (and the empty slot): constant part. */\nstatic const int64_t OUT_{o}_K0[{}] = {{{}}};",
                    k0.len(),
                    k0.join(", ")
                );
                if let Some(k) = &sg.k {
                    let rows: Vec<String> = k
                        .iter()
                        .map(|r| format!("{{{}}}", r.iter().map(|&x| il(x)).collect::<Vec<_>>().join(", ")))
                        .collect();
                    let _ = writeln!(
                        tables,
                        "/* Input coefficients of each term of `{oname}`. */\nstatic const int64_t OUT_{o}_K[{}][{n_in}] = {{{}}};",
                        k.len(),
                        rows.join(", ")
                    );
                }
                let _ = writeln!(body, "    {{\n        int64_t num = 0, den = 0, w;");
                let concl: Vec<usize> = sys
                    .rules
                    .iter()
                    .flat_map(|rule| rule.consequents.iter().filter(|c| c.output == o).map(|c| c.term))
                    .collect();
                for (r, t) in rs.iter().zip(&concl) {
                    let z = if sg.k.is_some() {
                        let terms: String = sys
                            .inputs
                            .iter()
                            .enumerate()
                            .map(|(i, v)| format!(" + OUT_{o}_K[{t}][{i}] * (int64_t){}", v.name))
                            .collect();
                        format!("fz_rshift(OUT_{o}_K0[{t}]{terms}, {})", sg.shift)
                    } else {
                        format!("OUT_{o}_K0[{t}]")
                    };
                    let _ = writeln!(
                        body,
                        "        w = (int64_t){r};\n        num += w * {z};\n        den += w;"
                    );
                }
                if sg.average {
                    let v = format!("fz_wavg(num, den, {}, ({io}){qd})", sg.g);
                    let _ = writeln!(body, "{}    }}", settle(out, "den", &v, &format!("({io}){qd}")));
                } else {
                    let v = format!("fz_wsum(num, den, {}LL, {}, ({io}){qd})", sg.offset, fx.f as i32 + sg.g);
                    let _ = writeln!(body, "{}    }}", settle(out, "den", &v, &format!("({io}){qd}")));
                }
            }
        }
    }
    body.push_str("}\n");
    if state {
        let args: String = sys.inputs.iter().map(|v| format!("{}, ", v.name)).collect();
        let _ = writeln!(
            body,
            "\nvoid {name}_infer{sfx}({params}{name}_output{sfx} *fz_out)\n{{\n    {name}_state{sfx} fz_s;\n    {name}_init{sfx}(&fz_s);\n    {name}_step{sfx}(&fz_s, {args}fz_out);\n}}"
        );
    }
    let mut src = String::new();
    let _ = writeln!(
        src,
        "/* {name}{sfx}.c: fuzzy system `{name}` in fixed point ({}), general strategy, generated by\n * `fz emit c`. Do not edit. Integer-only; see {name}{sfx}.h for the scaling and the error bound. */",
        number.name()
    );
    let _ = writeln!(src, "#include \"{name}{sfx}.h\"\n");
    let _ = writeln!(src, "#define FZ_ONE {one}u");
    let all = body.clone();
    // `fz_sq`, `fz_extremely`, `fz_probor` and the Einstein norms are written with `fz_mul`.
    let needs = if ["fz_sq(", "fz_probor(", "fz_extremely(", "fz_eprod(", "fz_esum("]
        .iter()
        .any(|f| all.contains(f))
    {
        format!("{all} fz_mul(")
    } else {
        all.clone()
    };
    src.push_str(&super::fixed::helpers(&needs, fx, io));
    if all.contains("fz_pwl(") {
        let _ = writeln!(
            src,
            "/* A piecewise-linear membership at q (scale 2^F): the segment by comparisons, then\n * (d R + O + 2^(s-1)) >> s, clamped to [0, 1]. */\nstatic uint64_t fz_pwl(int64_t q, const int64_t *t, const int64_t *r, const int64_t *o, int n, int s)\n{{\n    int k = 0;\n    int64_t v;\n    while (k + 1 < n && q >= t[k + 1]) {{\n        k++;\n    }}\n    v = (q - t[k]) * r[k] + o[k] + ((int64_t)1 << (s - 1));\n    if (v <= 0) {{\n        return 0u;\n    }}\n    v >>= s;\n    return v > (int64_t)FZ_ONE ? FZ_ONE : (uint64_t)v;\n}}\n"
        );
    }
    if all.contains("fz_lut(") {
        let _ = writeln!(
            src,
            "/* A smooth membership at the distance z >= 0 from its table's anchor (scale 2^F): the\n * two neighbouring knots (every 2^k-th integer), interpolated linearly, rounded. */\nstatic uint64_t fz_lut(int64_t z, const uint32_t *tab, int k)\n{{\n    const int64_t i = z >> k;\n    const int64_t d = z - (i << k);\n    return (uint64_t)(((int64_t)tab[i] * (((int64_t)1 << k) - d) + (int64_t)tab[i + 1] * d + ((int64_t)1 << (k - 1))) >> k);\n}}\n"
        );
    }
    if all.contains("fz_sq(") {
        let _ = writeln!(src, "static {uty} fz_sq({uty} a) {{ return fz_mul(a, a); }}");
    }
    let sqrt_of = all.contains("fz_somewhat(") || all.contains("fz_seldom(");
    // The norms' and hedges' helpers, each where the code calls it (`fz_isqrt` before the
    // hedges written with it).
    let sections = [
        (all.contains("fz_bdiff("), format!("/* max(0, a + b - 1), exact. */\nstatic {uty} fz_bdiff({uty} a, {uty} b) {{ return a + b > FZ_ONE ? a + b - FZ_ONE : 0u; }}")),
        (all.contains("fz_bsum("), format!("/* min(1, a + b), exact. */\nstatic {uty} fz_bsum({uty} a, {uty} b) {{ return a + b < FZ_ONE ? a + b : FZ_ONE; }}")),
        (all.contains("fz_eprod("), format!("/* a b / (2 - (a + b - a b)), the product and the quotient rounded (the denominator is\n * at least 1). */\nstatic {uty} fz_eprod({uty} a, {uty} b)\n{{\n    const uint64_t p = (uint64_t)fz_mul(a, b);\n    const uint64_t d = 2u * (uint64_t)FZ_ONE - ((uint64_t)a + (uint64_t)b - p);\n    const uint64_t q = ((p << {f}) + d / 2u) / d;\n    return ({uty})(q < (uint64_t)FZ_ONE ? q : (uint64_t)FZ_ONE);\n}}", f = fx.f)),
        (all.contains("fz_esum("), format!("/* (a + b) / (1 + a b), the product and the quotient rounded (the denominator is at\n * least 1). */\nstatic {uty} fz_esum({uty} a, {uty} b)\n{{\n    const uint64_t d = (uint64_t)FZ_ONE + (uint64_t)fz_mul(a, b);\n    const uint64_t q = ((((uint64_t)a + (uint64_t)b) << {f}) + d / 2u) / d;\n    return ({uty})(q < (uint64_t)FZ_ONE ? q : (uint64_t)FZ_ONE);\n}}", f = fx.f)),
        (all.contains("fz_hprod(") || all.contains("fz_hsum("), format!("/* a b / (a + b - a b), 0 at a = b = 0 (its limit there): the exact product over the exact\n * denominator (both at scale 2^(2F), p <= d), rounded to nearest by a long division. */\nstatic {uty} fz_hprod({uty} a, {uty} b)\n{{\n    const uint64_t p = (uint64_t)a * (uint64_t)b;\n    const uint64_t d = (((uint64_t)a + (uint64_t)b) << {f}) - p;\n    uint64_t q, r;\n    int i;\n    if (d == 0u) {{\n        return 0u;\n    }}\n    q = p >= d ? 1u : 0u;\n    r = p - q * d;\n    for (i = 0; i < {f}; i++) {{\n        r <<= 1;\n        q <<= 1;\n        if (r >= d) {{\n            r -= d;\n            q |= 1u;\n        }}\n    }}\n    return ({uty})(2u * r >= d ? q + 1u : q);\n}}", f = fx.f)),
        (all.contains("fz_hsum("), format!("/* (a + b - 2 a b) / (1 - a b) = 1 - H(1 - a, 1 - b), H the Hamacher product (1 at\n * a = b = 1, its limit there). */\nstatic {uty} fz_hsum({uty} a, {uty} b) {{ return FZ_ONE - fz_hprod(FZ_ONE - a, FZ_ONE - b); }}")),
        (all.contains("fz_extremely("), format!("/* fuzzylite's extremely: 2 x^2 up to 1/2, else 1 - 2 (1 - x)^2, products rounded. */\nstatic {uty} fz_extremely({uty} a)\n{{\n    return a <= FZ_ONE / 2u ? 2u * fz_mul(a, a) : FZ_ONE - 2u * fz_mul(FZ_ONE - a, FZ_ONE - a);\n}}")),
        (sqrt_of, "/* round(sqrt(n)), digit by digit. */\nstatic uint64_t fz_isqrt(uint64_t n)\n{\n    uint64_t r = 0u, bit = (uint64_t)1 << 62;\n    while (bit > n) {\n        bit >>= 2;\n    }\n    while (bit != 0u) {\n        if (n >= r + bit) {\n            n -= r + bit;\n            r = (r >> 1) + bit;\n        } else {\n            r >>= 1;\n        }\n        bit >>= 2;\n    }\n    return n > r ? r + 1u : r;\n}".to_string()),
        (all.contains("fz_somewhat("), format!("/* fuzzylite's somewhat: sqrt(x), rounded. */\nstatic {uty} fz_somewhat({uty} a) {{ return ({uty})fz_isqrt((uint64_t)a << {f}); }}", f = fx.f)),
        (all.contains("fz_seldom("), format!("/* fuzzylite's seldom: sqrt(x / 2) up to 1/2, else 1 - sqrt((1 - x) / 2), rounded. */\nstatic {uty} fz_seldom({uty} a)\n{{\n    return a <= FZ_ONE / 2u ? ({uty})fz_isqrt((uint64_t)a << {g}) : FZ_ONE - ({uty})fz_isqrt((uint64_t)(FZ_ONE - a) << {g});\n}}", g = fx.f - 1)),
    ];
    for (used, text) in sections {
        if used {
            let _ = writeln!(src, "{text}");
        }
    }
    if all.contains("fz_probor(") {
        let _ = writeln!(
            src,
            "/* a + b - a b, rounded. */\nstatic {uty} fz_probor({uty} a, {uty} b) {{ return a + b - fz_mul(a, b); }}"
        );
    }
    if all.contains("fz_quot(") {
        let maxq = top - 1;
        let minq = -top;
        let _ = writeln!(
            src,
            "/* round(num * 2^sh / den) as an output integer (den > 0, else dflt), saturated: a long\n * division, so no product overflows. */\nstatic {io} fz_quot(int64_t num, int64_t den, int sh, {io} dflt)\n{{\n    int64_t a, q, r, f;\n    if (den <= 0) {{\n        return dflt;\n    }}\n    a = num < 0 ? -num : num;\n    if (sh >= 0) {{\n        q = a / den;\n        r = a % den;\n        f = ((r << sh) * 2 + den) / (2 * den);\n        q = (q << sh) + f;\n    }} else {{\n        const int64_t d = den << -sh;\n        q = (2 * a + d) / (2 * d);\n    }}\n    q = num < 0 ? -q : q;\n    return ({io})(q > {maxq}LL ? {maxq}LL : (q < {minq}LL ? {minq}LL : q));\n}}\n"
        );
    }
    src.push_str(&tables);
    src.push('\n');
    src.push_str(&body);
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

    #[test]
    fn general_conditions_and_outputs_get_per_point_bounds() {
        let sys = system(
            "system s { input a in [0, 10] { lo = trapezoid(0, 0, 2, 6)\n hi = ramp(4, 10) }\n input b in [-1, 1] = triangles(n, p)\n output y in [0, 1] default 0.5 { l = triangle(0, 0.2, 0.5)\n h = points(0.4, 0, 0.9, 1) }\n output z in [0, 2] default 0 with defuzzifier = weighted_average { k = linear(0.1, 0.2, 0.3) c = constant(1) }\n and = product\n or = probor\n if a is lo or not b is p then y is l, z is c\n if a is very hi and b is p then y is h, z is k with 0.5 }",
        );
        for number in [Number::Q15, Number::Q31] {
            let f = emit_system(&sys, number).unwrap();
            assert!(f.source.contains("fz_probor(m_0_0, (FZ_ONE - m_1_1))"), "{}", f.source);
            assert!(f.source.contains("fz_sq(m_0_1)"), "{}", f.source);
            assert!(f.header.contains("E_NUM = "), "{}", f.header);
            let b = super::bounds(&sys, number).unwrap();
            for s in &b {
                let Stated::PerPoint(p) = s else { panic!("{b:?}") };
                assert!(
                    p.at(p.e_den).is_none() && p.at(1.0).is_some_and(|x| x > 0.0 && x < 1e-2),
                    "{p:?}"
                );
            }
        }
    }

    #[test]
    fn hedges_in_conditions_and_conclusions() {
        let sys = system(
            "system s { input a in [0, 1] = triangles(lo, mid, hi)\n output y in [0, 1] default 0 = triangles(l, h)\n if a is extremely lo or a is seldom hi then y is somewhat l\n if a is somewhat mid then y is very seldom h }",
        );
        for number in [Number::Q15, Number::Q31] {
            let f = emit_system(&sys, number).unwrap();
            for want in [
                "fz_max(fz_extremely(m_0_0), fz_seldom(m_0_2))",
                "fz_somewhat(m_0_1)",
                "const uint",
                "l0 = fz_somewhat(s_0);",
                "l1 = fz_sq(fz_seldom(s_1));",
                "static uint64_t fz_isqrt(uint64_t n)",
            ] {
                assert!(f.source.contains(want), "{want}\n{}", f.source);
            }
            // The square roots' error: at least sqrt of the memberships' error.
            let [Stated::PerPoint(p)] = super::bounds(&sys, number).unwrap()[..] else {
                panic!()
            };
            let e_mu = 2f64.powi(-(Fx::of(number).f as i32)) / 2.0;
            assert!(p.e_den >= 2.0 * e_mu.sqrt(), "{p:?}");
        }
    }

    #[test]
    fn cosine_and_psigmoid_are_tables() {
        let sys = system(
            "system s { input a in [0, 4] { c = cosine(2, 3) p = psigmoid(4, 1, -4, 3) }\n output y in [0, 1] default 0 = triangles(l, h)\n if a is c then y is l\n if a is p then y is h }",
        );
        for number in [Number::Q15, Number::Q31] {
            let fx = Fx::of(number);
            let v = &sys.inputs[0];
            for (t, m2) in [
                (0, 2.0 * std::f64::consts::PI.powi(2) / 9.0),
                (1, 32.0 / (6.0 * 3f64.sqrt()) + 2.0),
            ] {
                assert_eq!(curvature(&v.terms[t].shape), Some(m2));
                let tf = term_fixed(v, t, fx).unwrap();
                assert!(tf.lut.is_some());
                // Linear interpolation on the knots (4 / 1024 apart) against the shape.
                let h = 4.0 / 1024.0;
                assert!(tf.e >= h * h / 8.0 * m2, "{}", tf.e);
            }
            assert!(emit_system(&sys, number).unwrap().source.contains("fz_lut("));
        }
    }

    /// The C's `fz_lut` on a term's tables at integer `q` (the piece left of a kink up to
    /// its anchor).
    fn lut_at(pieces: &[LutPiece], k: u32, q: i64) -> u64 {
        let pc = match pieces {
            [l, r] => {
                if q <= l.anchor {
                    l
                } else {
                    r
                }
            }
            _ => &pieces[0],
        };
        let z = if pc.left { pc.anchor - q } else { q - pc.anchor };
        let (i, d) = ((z >> k) as usize, z & ((1 << k) - 1));
        ((pc.tab[i] as i64 * ((1 << k) - d) + pc.tab[i + 1] as i64 * d + (1 << (k - 1))) >> k) as u64
    }

    #[test]
    fn kinked_and_curved_terms_are_split_tables_within_their_bound() {
        let sys = system(
            "system s { input a in [-1, 3] { sp = spike(0.3, 2) ds = dsigmoid(3, 0.5, 8, 2) cv = concave(1, 2.2) cx = concave(1, -0.5) b = bell(0.7, 3, 1) g = gauss2(1.5, 0.4, 0.5, 0.3) }\n output y in [0, 1] default 0 = triangles(l, h)\n if a is sp or a is ds or a is cv or a is cx then y is l\n if a is b or a is g then y is h }",
        );
        let v = &sys.inputs[0];
        let fx = Fx::of(Number::Q15);
        let one = fx_one(fx);
        for t in 0..v.terms.len() {
            let tf = term_fixed(v, t, fx).unwrap();
            let Some((pieces, k)) = &tf.lut else {
                panic!("{t}: a table")
            };
            assert_eq!(pieces.len(), if t < 4 { 2 } else { 1 }, "{t}");
            let mut worst = 0.0f64;
            for q in -32768i64..32768 {
                let x = 1.0 + 2.0 * q as f64 / 32768.0;
                let want = crate::interpret::membership(&v.terms[t].shape, x);
                let got = lut_at(pieces, *k, q) as f64 / one;
                worst = worst.max((got - want).abs());
            }
            assert!(worst <= tf.e, "{}: {worst:e} > {:e}", v.terms[t].name, tf.e);
            // Not a loose bound: within a factor of a hundred.
            assert!(worst * 100.0 > tf.e, "{}: {worst:e} vs {:e}", v.terms[t].name, tf.e);
        }
        let f = emit_system(&sys, Number::Q31).unwrap();
        assert!(f.source.contains("IN_0_0_TAB1"), "{}", f.source);
    }

    #[test]
    fn proportional_sugeno_is_a_weighted_average() {
        let src = |concl: &str| {
            format!(
                "system s {{ input a in [0, 1] = triangles(lo, hi)\n output y in [0, 10] default 5 with defuzzifier = weighted_sum {{ c = constant(1) k = linear(2, 3) }}\n activation = proportional\n if a is lo then y is c\n if a is hi then y is {concl} }}"
            )
        };
        for number in [Number::Q15, Number::Q31] {
            let f = emit_system(&system(&src("k")), number).unwrap();
            assert!(f.source.contains("fz_wavg("), "{}", f.source);
            let e = emit_system(&system(&src("very k")), number).unwrap_err().to_string();
            assert!(
                e.contains("every rule concludes the output once, without hedges"),
                "{e}"
            );
        }
    }

    #[test]
    fn activations_choosing_every_positive_rule_are_general() {
        let src = |act: &str| {
            format!(
                "system s {{ input a in [0, 1] = triangles(lo, hi)\n output y in [0, 1] default 0 = triangles(l, h)\n activation = {act}\n if a is lo then y is l\n if a is hi then y is h }}"
            )
        };
        for act in [
            "threshold(> 0)",
            "threshold(>= -1)",
            "first(2, 0)",
            "last(3, 0)",
            "highest(2)",
        ] {
            assert!(emit_system(&system(&src(act)), Number::Q15).is_ok(), "{act}");
        }
        for act in ["threshold(> 0.1)", "first(1, 0)", "last(2, 0.3)", "lowest(1)"] {
            let e = emit_system(&system(&src(act)), Number::Q15).unwrap_err().to_string();
            assert!(e.contains("is discontinuous"), "{act}: {e}");
        }
    }

    #[test]
    fn bounded_and_einstein_norms() {
        for (and, or, f_and, f_or) in [
            ("einstein_product", "einstein_sum", "fz_eprod(", "fz_esum("),
            ("bounded_difference", "bounded_sum", "fz_bdiff(", "fz_bsum("),
        ] {
            let sys = system(&format!(
                "system s {{ input a in [0, 1] = triangles(lo, mid, hi)\n input b in [0, 1] = triangles(lo, hi)\n output y in [0, 1] default 0 = triangles(l, h)\n and = {and}\n or = {or}\n if a is lo and b is hi then y is l\n if a is hi or b is lo then y is h }}"
            ));
            for number in [Number::Q15, Number::Q31] {
                let f = emit_system(&sys, number).unwrap();
                for want in [f_and, f_or, "general strategy"] {
                    assert!(f.source.contains(want), "{want}\n{}", f.source);
                }
            }
        }
        // The Hamacher norms: the corner a = b = 0 (resp. 1) by its limit, written apart.
        let sys = system(
            "system s { input a in [0, 1] = triangles(lo, hi)\n output y in [0, 1] default 0 = triangles(l, h)\n and = hamacher_product\n or = hamacher_sum\n if a is lo and a is hi then y is l\n if a is lo or a is hi then y is h }",
        );
        for number in [Number::Q15, Number::Q31] {
            let f = emit_system(&sys, number).unwrap();
            for want in ["fz_hprod(m_0_0, m_0_1)", "fz_hsum(m_0_0, m_0_1)", "if (d == 0u) {"] {
                assert!(f.source.contains(want), "{want}\n{}", f.source);
            }
        }
    }

    /// The midpoint rule's errors against [`discretisation`]'s bound, in exact arithmetic:
    /// for smooth, kinked, stepped and piecewise-linear terms under min, product, Einstein
    /// and Hamacher implication and max, sum, probor and einstein_sum aggregation, at
    /// seeded strengths, the 1024 midpoints' area against the kernel's quadrature (to
    /// 1e-10) and their moment against 65,536 midpoints' (whose own error, by the same
    /// bound, is at most 1/64 of the one checked: `h` is 64 times smaller).
    #[test]
    fn the_midpoint_rule_errs_within_the_discretisation_bound() {
        use fuzzy_kernel::{SNormOp as _, TNormOp as _};
        let terms = "g = gaussian(0.2, 0.05)\n s = sigmoid(30, 0.6)\n k = spike(0.7, 0.2)\n p = points(0.1, 0, 0.4, 1, 0.4, 0.6, 0.9, 0)\n r = rectangle(0.55, 0.8)\n t = triangle(0.3, 0.5, 0.9)\n b = bell(0.1, 2, 0.45)\n d = dsigmoid(20, 0.3, 25, 0.5)";
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0.0f64;
        for (imp, agg) in [
            ("min", "max"),
            ("product", "sum"),
            ("min", "probor"),
            ("product", "max"),
            ("hamacher_product", "einstein_sum"),
            ("einstein_product", "probor"),
            ("hamacher_product", "max"),
        ] {
            let sys = system(&format!(
                "system s {{ input a in [0, 1] = triangles(lo, hi)\n output y in [0, 1] default 0 {{ {terms} }}\n implication = {imp}\n aggregation = {agg}\n if a is lo then y is g\n if a is hi then y is s }}"
            ));
            let (out, n) = (&sys.outputs[0], EXACT_SAMPLES);
            let u = out.var.universe;
            let mf: Vec<fuzzy_kernel::Mf<'_, f64>> = out.var.terms.iter().map(|t| t.shape.to_mf()).collect();
            let (ops, aggs) = (
                ImpOp::of(sys.ops.implication).unwrap(),
                AggOp::of(sys.ops.aggregation).unwrap(),
            );
            let (ti, tn) = (sys.tnorm_op(sys.ops.implication), sys.snorm_op(sys.ops.aggregation));
            let (Some(ti), Some(tn)) = (ti.named_t(), tn.named_s()) else {
                panic!("named norms")
            };
            let mut checked = 0;
            for trial in 0..40 {
                // A random subset of the terms (two at least), each at a random level.
                let picked: Vec<usize> = (0..mf.len()).filter(|&t| t < 2 + trial % 3 || next() < 0.5).collect();
                let sets: Vec<fuzzy_kernel::ImpliedSet<f64>> = picked
                    .iter()
                    .map(|&t| fuzzy_kernel::ImpliedSet {
                        term: t,
                        strength: 0.05 + 0.95 * next(),
                    })
                    .collect();
                let names: Vec<(usize, Vec<String>)> = picked.iter().map(|&t| (t, vec![])).collect();
                let (d_a, d_m) = match discretisation(out, &names, ops, aggs, n) {
                    Ok((a, m, _)) => (a, m),
                    // dsigmoid's monotone pieces are not known: refused for these two.
                    Err(why) if why.contains("does not know for `dsigmoid`") => continue,
                    Err(why) => panic!("{why}"),
                };
                let at = |y: f64| fuzzy_kernel::aggregate_at(&mf, &sets, ti, tn, y);
                let (mut a_n, mut m_n) = (0.0, 0.0);
                for k in 0..n {
                    let y = fuzzy_kernel::Grid::Midpoint.point(u.lo, u.hi, n, k);
                    a_n += 2.0 / f64::from(n) * at(y);
                    m_n += 2.0 / f64::from(n) * norm(u, y, 0) * at(y);
                }
                let sizes = crate::interpret::scratch_sizes(out, sys.ops, sets.len());
                let (mut points, mut pieces) = (vec![0.0; sizes.points], vec![fuzzy_kernel::Piece::ZERO; sizes.pieces]);
                let mut scratch = fuzzy_kernel::defuzzify::SmoothScratch {
                    points: &mut points,
                    pieces: &mut pieces,
                };
                // Normalised: dy = hw du, and ∫ y f = mid A + hw ∫ u f.
                let hw = 0.5 * u.width();
                let area = fuzzy_kernel::defuzzify::smooth_area(&mf, &sets, ti, tn, u.lo, u.hi, &mut scratch) / hw;
                let moment = {
                    // ∫ u f du by the same midpoints at 64 times the resolution (its own
                    // bound, at most 1/64 of the one checked, covers the rest).
                    let fine = 64 * n;
                    (0..fine)
                        .map(|k| {
                            let y = fuzzy_kernel::Grid::Midpoint.point(u.lo, u.hi, fine, k);
                            2.0 / f64::from(fine) * norm(u, y, 0) * at(y)
                        })
                        .sum::<f64>()
                };
                let (ea, em) = ((a_n - area).abs(), (m_n - moment).abs());
                assert!(
                    ea <= d_a,
                    "{imp}/{agg} trial {trial}: area error {ea:e} > bound {d_a:e}"
                );
                assert!(
                    em <= d_m + d_m / 64.0,
                    "{imp}/{agg} trial {trial}: moment error {em:e} > bound {d_m:e}"
                );
                worst = worst.max(ea / d_a).max(em / d_m);
                checked += 1;
            }
            assert!(checked >= 10, "{imp}/{agg}: {checked} trials checked");
        }
        // The bound is not vacuous: some error reaches a visible part of it.
        eprintln!("largest error/bound {worst:e}");
        assert!(worst > 1e-3, "largest error/bound {worst:e}");
    }

    /// `lock_previous` where a strength's error reaches a unit (q31): emitted where every
    /// strength concluding the output is 0 by construction wherever the exact one is,
    /// refused where a table, or a `not` over a `bounded_sum`, could make it positive.
    #[test]
    fn lock_previous_in_q31_needs_strengths_zero_by_construction() {
        let src = |b_terms: &str, or: &str, cond: &str| {
            format!(
                "system s {{ input a in [0, 10] {{ lo = triangle(0, 1, 3)\n hi = triangle(6, 8, 9) }}\n input b in [-1, 1] {{ {b_terms} }}\n output y in [0, 10] default 5 with lock_previous {{ l = triangle(0, 2, 5)\n h = ramp(5, 10) }}\n or = {or}\n if a is lo then y is l\n if {cond} then y is h }}"
            )
        };
        let ramps = "n = ramp(0, -1)\n p = ramp(0.2, 1)";
        for (b_terms, or, cond, ok) in [
            (ramps, "max", "a is hi and b is p", true),
            (ramps, "probor", "not (a is lo or b is n)", true),
            (ramps, "bounded_sum", "a is hi or b is p", true),
            (ramps, "bounded_sum", "not (a is lo or b is n)", false),
            (
                "n = ramp(0, -1)\n p = gaussian(0.6, 0.2)",
                "max",
                "a is hi and b is p",
                false,
            ),
        ] {
            let sys = system(&src(b_terms, or, cond));
            let r = emit_system(&sys, Number::Q31);
            match (ok, r) {
                (true, Ok(f)) => assert!(f.source.contains("fz_set_y"), "{cond}: {}", f.source),
                (false, Err(e)) => assert!(e.to_string().contains("is not 0 by construction"), "{cond}: {e}"),
                (ok, r) => panic!(
                    "{or}, {cond}: expected ok = {ok}, got {:?}",
                    r.map(|_| ()).map_err(|e| e.to_string())
                ),
            }
        }
    }

    #[test]
    fn what_is_not_covered_is_refused_by_name() {
        let src = |cond: &str, defuzz: &str| {
            format!(
                "system s {{ input a in [0, 1] {{ lo = triangle(0, 0, 1) g = bell(0.2, 0.8, 0.5) r = rectangle(0.2, 0.6) e = semi_ellipse(0.1, 0.9) }}\n output y in [0, 1] default 0 = triangles(l, h)\n defuzzifier = {defuzz}\n if {cond} then y is h }}"
            )
        };
        for (cond, defuzz, why) in [
            ("a is g", "centroid", "`bell` with a slope exponent below 1 has an unbounded second derivative"),
            ("a is e", "centroid", "`semi_ellipse` has vertical tangents at its ends"),
            (
                "a is r",
                "centroid",
                "`rectangle` is discontinuous (a rounding of one unit of the input can move the membership by a finite jump)",
            ),
            (
                "a is lo",
                "bisector(100)",
                "only the centroid, the exact bisector and the Sugeno defuzzifiers",
            ),
            ("a is lo", "mom", "output `y`: the defuzzifier `mom` is discontinuous"),
            ("a is lo", "lom(100)", "the defuzzifier `lom` is discontinuous"),
            (
                "a is lo",
                "centroid\n and = drastic_product",
                "`and = drastic_product` is discontinuous",
            ),
            (
                "a is lo",
                "centroid\n aggregation = nilpotent_max",
                "`aggregation = nilpotent_maximum` is discontinuous",
            ),
            (
                "a is lo",
                "centroid\n activation = first(1, 0.3)",
                "`activation = first(1, 0.3)` is discontinuous (it keeps the first rule whose strength is positive and at least 0.3: where a strength crosses that",
            ),
            (
                "a is lo",
                "centroid\n activation = threshold(< 0.5)",
                "`activation = threshold(< 0.5)` is discontinuous (a rule fires only while its strength satisfies the comparison: where a strength crosses 0.5",
            ),
            (
                "a is lo",
                "centroid(100)\n activation = proportional",
                "output `y`: `activation = proportional` divides each strength by the sum over every rule, which fixed point writes only for a Sugeno output",
            ),
            (
                "a is lo",
                "centroid\n implication = bounded_difference",
                "output `y`: only min, product, einstein_product and hamacher_product implication have a fixed-point form yet",
            ),
            (
                "a is lo",
                "centroid\n aggregation = hamacher_sum",
                "output `y`: only max, sum, probor and einstein_sum aggregation have a fixed-point form yet",
            ),
        ] {
            let e = emit_system(&system(&src(cond, defuzz)), Number::Q15)
                .unwrap_err()
                .to_string();
            assert!(e.contains(why), "{cond}, {defuzz}: {e}");
        }
    }
}
