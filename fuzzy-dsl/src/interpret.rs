//! The interpreter: evaluates a checked [`System`] on crisp inputs.
//!
//! [`evaluate`] gives every output of a system; [`Evaluator`] does the same while reusing
//! its buffers between calls (no allocation per evaluation), which is what a control loop
//! should use. [`firing_strengths`], [`implied_sets`] and [`aggregated_set`] expose the
//! intermediate stages for display and plotting.
//!
//! # Example
//!
//! The classic tipper, built in code (a `.fz` file with the same content is shown
//! below):
//!
//! ```
//! use fuzzy_dsl::interpret::{evaluate, Evaluator};
//! use fuzzy_dsl::model::*;
//!
//! fn tri(name: &str, a: f64, b: f64, c: f64) -> Term {
//!     Term { name: name.into(), shape: Shape::Triangle { a, b, c }, span: Span::default() }
//! }
//! fn var(name: &str, lo: f64, hi: f64, terms: Vec<Term>) -> Variable {
//!     Variable { name: name.into(), universe: Universe { lo, hi }, terms, span: Span::default() }
//! }
//! let rule = |i: usize| Rule {
//!     antecedent: Antecedent::Is { input: 0, term: i },
//!     consequents: vec![Consequent::new(0, i)],
//!     weight: 1.0,
//!     origin: RuleOrigin::Single,
//!     span: Span::default(),
//! };
//! let system = System {
//!     name: "tip".into(),
//!     inputs: vec![var("service", 0.0, 10.0, vec![
//!         tri("poor", 0.0, 0.0, 5.0), tri("good", 0.0, 5.0, 10.0), tri("excellent", 5.0, 10.0, 10.0),
//!     ])],
//!     outputs: vec![Output {
//!         var: var("tip", 0.0, 30.0, vec![
//!             tri("low", 0.0, 0.0, 15.0), tri("medium", 0.0, 15.0, 30.0), tri("high", 15.0, 30.0, 30.0),
//!         ]),
//!         default: 15.0,
//!         ops: Default::default(),
//!     }],
//!     ops: Operators::default(), // min, max, min, max, exact centroid
//!     rules: (0..3).map(rule).collect(),
//!     tables: vec![],
//!     blocks: vec![], // one block: the system's operators for every rule
//!     norms: vec![],  // no norm formulas
//!     hedges: vec![], // no expression hedges
//!     span: Span::default(),
//! };
//!
//! // Good service: only `medium` fires, and its centroid is 15.
//! assert_eq!(evaluate(&system, &[5.0])?, vec![15.0]);
//! // 2.5: `poor` and `good` both fire at 0.5. The aggregate is 0.5 on [0, 22.5], then
//! // falls to 0 at 30: area 105/8, moment 2775/16, centroid 185/14.
//! let tip = evaluate(&system, &[2.5])?[0];
//! assert!((tip - 185.0 / 14.0).abs() < 1e-12);
//! // NaN in, default out; out-of-range inputs are clipped.
//! let mut ev = Evaluator::new(&system);
//! assert_eq!(ev.evaluate(&[f64::NAN])?, &[15.0]);
//! let clipped = ev.evaluate(&[f64::INFINITY])?.to_vec();
//! assert_eq!(clipped, ev.evaluate(&[10.0])?);
//! # Ok::<(), fuzzy_dsl::interpret::EvalError>(())
//! ```
//!
//! The same system written in the language:
//!
//! ```
//! let (model, _warnings) = fuzzy_dsl::load("tip.fz", r#"
//! system tip {
//!     input service in [0, 10] = triangles(poor, good, excellent)
//!     output tip in [0, 30] default 15 = triangles(low, medium, high)
//!     and = min
//!     implication = min
//!     aggregation = max
//!     defuzzifier = centroid
//!     if service is poor then tip is low
//!     if service is good then tip is medium
//!     if service is excellent then tip is high
//! }
//! "#).unwrap();
//! let tip = fuzzy_dsl::interpret::evaluate(model.system("tip").unwrap(), &[2.5]).unwrap()[0];
//! assert!((tip - 185.0 / 14.0).abs() < 1e-12);
//! ```
//!
//! # Semantics
//!
//! This section is the specification the code generator replicates.
//!
//! ## Inputs
//!
//! The number of inputs must equal the system's ([`EvalError::Arity`] otherwise). If *any*
//! input is NaN, every firing strength is 0 and every output is its `default`. Otherwise
//! each input is clipped to its universe with [`Universe::clip`](crate::model::Universe::clip)
//! (so `±inf` become the bounds); everything below uses the clipped values.
//!
//! ## Membership functions
//!
//! With `x` the clipped input (formulas evaluated exactly as written, in `f64`):
//!
//! | shape | membership |
//! | --- | --- |
//! | `Triangle(a, b, c)` | `1` if `x == b`; `(x - a) / (b - a)` if `a < x < b`; `(c - x) / (c - b)` if `b < x < c`; else `0` |
//! | `Trapezoid(a, b, c, d)` | `1` if `b <= x <= c`; `(x - a) / (b - a)` if `a < x < b`; `(d - x) / (d - c)` if `c < x < d`; else `0` |
//! | `Gaussian(mean, sigma)` | `z = (x - mean) / sigma`; `exp(-0.5 * z * z)` |
//! | `Bell(a, b, c)` | `1 / (1 + powf(abs((x - c) / a), 2 * b))` |
//! | `Sigmoid(slope, center)` | `1 / (1 + exp(-slope * (x - center)))` |
//! | `Gauss2(m1, s1, m2, s2)` | `f1 * f2`: `f1 = exp(-0.5 z1²)`, `z1 = (x - m1) / s1` if `x < m1`, else 1; `f2` likewise with `m2`, `s2` if `x > m2`, else 1 |
//! | `DiffSigmoid(s1, c1, s2, c2)` | `abs(sig(s1, c1) - sig(s2, c2))`, `sig` the sigmoid above |
//! | `ProdSigmoid(s1, c1, s2, c2)` | `sig(s1, c1) * sig(s2, c2)` |
//! | `SShape(a, b)` | `0` if `x <= a`; `1` if `x >= b`; with `mid = 0.5 a + 0.5 b`, `2 t²`, `t = (x - a) / (b - a)` if `x <= mid`, else `1 - 2 t²`, `t = (x - b) / (b - a)` |
//! | `ZShape(a, b)` | `1` if `x <= a`; `0` if `x >= b`; `1 - 2 t²`, `t = (x - a) / (b - a)` if `x <= mid`, else `2 t²`, `t = (x - b) / (b - a)` |
//! | `PiShape(a, b, c, d)` | `SShape(a, b) * ZShape(c, d)` |
//! | `Points(p)` | `m_0` if `x < x_0`; `m_last` if `x > x_last`; the largest `m_i` with `x_i == x`; else on the segment `x_i < x < x_{i+1}`, `m_i + (m_{i+1} - m_i) * ((x - x_i) / (x_{i+1} - x_i))` |
//! | `Singleton(x0)` | `1` if `x == x0`, else `0` |
//! | `Constant`, `Linear` | `0` (Sugeno output terms have no membership function) |
//!
//! So `a == b` or `b == c` gives a shoulder (value 1 at the peak, a vertical edge there),
//! and `a == b == c` is 1 at one point only. A NaN result (only possible from extreme
//! parameters, or a NaN `x` passed directly to [`membership`]) is replaced by 0.
//!
//! ## Rules
//!
//! A rule's antecedent is evaluated recursively: `Is` is the membership of the input in
//! the term; `Not(a)` is `1 - a`; `And([a, b, ...])` folds left from `a` with the system's
//! AND, a T-norm (`min(p, q)`, `p * q`, ...: [`fuzzy_kernel::TNorm::apply`]); `Or([...])`
//! folds left from its first operand with the OR, an S-norm (`max(p, q)`,
//! `p + q - p * q`, ...: [`fuzzy_kernel::SNorm::apply`]), as fuzzylite evaluates its
//! left-associative tree (an empty `And` is 1, an empty `Or` is 0). The firing
//! strength is that value times the rule's `weight`. A rule contributes to an output once
//! for each of its consequents on that output.
//!
//! ## Activation
//!
//! Each rule is evaluated with its rule block's AND and OR ([`System::rule_norms`]: the
//! system's, unless the rule is in a named block that sets its own). Each enabled block's
//! activation method ([`fuzzy_kernel::activate`], fuzzylite's `Activation`s, on the
//! block's own rules; one block, the system's, with every rule when there are no named
//! blocks; [`System::activations`]) then decides which of its rules fire: `general` every rule with its
//! strength; `first(n, t)` / `last(n, t)` the first / last `n` rules in rule order with a
//! strength `> 0` and `>= t`; `highest(n)` / `lowest(n)` the `n` rules with the largest /
//! smallest positive strengths (ties to the earlier rule); `proportional` every rule with a
//! positive strength, divided by their sum; `threshold(OP t)` every rule whose strength
//! satisfies `w OP t`. A rule not chosen has strength 0 and concludes nothing, whatever the
//! hedges of its conclusions; a chosen rule's conclusion `OUT is H... T` has the strength
//! under those hedges (the last written first).
//!
//! ## Mamdani outputs
//!
//! Each rule `r` with a consequent `o is t` and strength `w_r > 0` gives an *implied set*
//! `T(w_r, μ_t(y))` with the implication T-norm: `min(w_r, μ_t(y))` ([`Implication::Min`]),
//! `w_r * μ_t(y)` ([`Implication::Product`]), and so on (as fuzzylite's `Activated` term).
//! They are aggregated pointwise with the aggregation S-norm folded from 0 in rule order
//! (as fuzzylite's `Aggregated` term): [`Aggregation::Max`] `max`, [`Aggregation::Sum`]
//! the sum, [`Aggregation::BoundedSum`] `min(1, acc + v)`, [`Aggregation::ProbSum`]
//! `acc + v - acc * v`, and so on. With `Max`, implied sets on
//! the same term are first merged into one with the largest strength (exactly equivalent,
//! since every T-norm is monotone: `max(T(w1, μ), T(w2, μ)) = T(max(w1, w2), μ)`).
//!
//! If no rule has `w_r > 0` for the output, the output is its `default`. The defuzzifier
//! works on the output universe `[lo, hi]` only (terms may extend beyond it). It gives the
//! `default` when the aggregate has zero area (centroid, bisector) or zero maximum
//! (maxima). A set that is non-zero only on a set of measure zero (an `a == b == c`
//! triangle) has zero area and, for the exact methods, zero maximum. The result is finally
//! clamped to `[lo, hi]` (against rounding), and a non-finite result (only possible when
//! the universe is so wide that `hi - lo` overflows) is replaced by the `default`.
//!
//! ### Exact piecewise-linear defuzzification
//!
//! When every term of the output is a triangle, trapezoid or points shape, the implication
//! is `min` or `product` and the aggregation `max`, `sum`, `bounded_sum` or `normalized_sum`
//! (the same as `bounded_sum` on values in `[0, 1]`), the `None` (exact) defuzzifiers work
//! in closed form. The aggregate is linear between consecutive *breakpoints*: `lo`, `hi`, and,
//! inside `(lo, hi)`, every foot, peak and plateau end of an active term (every `x_i` of a
//! points shape), plus for `Min` implication with `w < 1` the points where the term
//! crosses `w` (`a + w (b - a)` on a rising edge `[a, b]`, `c - w (c - b)` on a falling
//! edge `[b, c]`; on a points segment whose ends lie strictly on either side of `w`,
//! `x_i + (w - m_i) / (m_{i+1} - m_i) * (x_{i+1} - x_i)`). On each interval between breakpoints every implied set is a line,
//! evaluated at the ends as one-sided limits (so vertical edges are zero-width and
//! contribute nothing). The aggregate on the interval is then made of straight
//! *segments*: for `Sum` one; for `BoundedSum` one, or two split where the sum crosses 1;
//! for `Max` the upper envelope, split at every pairwise crossing of the lines inside the
//! interval. Over the segments `[a, b]`, `h = b - a`, with end values `f0`, `f1`:
//!
//! - area `∫ μ = Σ h (f0 + f1) / 2`, moment `∫ y μ = Σ h / 6 (f0 (2a + b) + f1 (a + 2b))`;
//!   **centroid** = moment / area;
//! - **bisector**: the smallest `y` with `∫_lo^y μ = area / 2`: the first segment where the
//!   running area reaches half, then `y = a + 2t / (f0 + sqrt(f0² + 2kt))` with `t` the
//!   area still missing and `k = (f1 - f0) / h` (the stable root of the quadratic);
//! - **maxima**: `m` is the largest segment end value; the maximising points are the
//!   segment ends whose value is `>= m - 1e-12 max(1, m)`; **smallest of maximum** is the
//!   smallest of them, **largest of maximum** the largest, and **mean of maximum** is the
//!   mean of the maximising set by length: the segments at the maximum at both ends are the
//!   plateaus, and MOM = `Σ h (x0 + x1) / 2 / Σ h` over them (two separate plateaus weigh by
//!   their lengths), as fuzzylite 7, pyfuzzylite 8 and MATLAB average their maximising
//!   samples; where the set has no length (isolated peaks), `(SOM + LOM) / 2`. fuzzylite 6
//!   took `(SOM + LOM) / 2` always.
//!
//! ### Smooth sets
//!
//! When some term of the output is smooth (any shape but triangle, trapezoid and points),
//! or the implication or aggregation is another norm ([`Aggregation::ProbSum`], the
//! Einstein and Hamacher norms: a product or quotient of lines is not a line; the drastic
//! and nilpotent norms and the bounded difference: kinks and jumps the closed form does not
//! track), the exact defuzzifiers are numeric. *Special points* are `lo`, `hi` and, inside, the
//! breakpoints above for piecewise-linear terms, plus for smooth terms the centre and the
//! points one width away (`mean ± sigma`, `c ± a`, `center ± 2 / slope`) and, for `Min`
//! implication, where the term crosses `w`. For the newer shapes: `gauss2` gives `m1`, `m2`,
//! `m1 - s1`, `m2 + s2` and the crossings `m1 - s1 t`, `m2 + s2 t`, `t = sqrt(-2 ln w)`;
//! `dsigmoid` / `psigmoid` each centre and `center ± 2 / slope` (no crossings: the
//! quadrature finds those kinks adaptively), and for `dsigmoid` with different slopes the
//! zero `(s1 c1 - s2 c2) / (s1 - s2)`; the splines `a`, `mid`, `b` (for `pi_shape` of both
//! halves) and their crossings (`a + (b - a) sqrt(v / 2)` for `v <= 1/2`, else
//! `b - (b - a) sqrt((1 - v) / 2)`, with `v = w` rising and `v = 1 - w` falling).
//! With `Max` aggregation the kinks where the largest implied set changes, and with the
//! aggregations that saturate (`bounded_sum`, `normalized_sum`, `nilpotent_maximum`,
//! `drastic_sum`) where the aggregate reaches 1, are added too: each interval between special points is
//! sampled at 9 equally spaced points (ends included), and each change between
//! neighbouring samples is located by bisection down to adjacent floats (one point per
//! sample step; a change that reverts within one step, an eighth of the interval, is not
//! seen). `Sum` and `ProbSum` of smooth sets have no such kinks.
//!
//! - **Centroid**: globally adaptive Gauss–Kronrod 7-15 quadrature of `∫ μ` and `∫ y μ`
//!   at once, started on the intervals between special points; the interval with the
//!   largest `|Kronrod - Gauss|` error (relative to the tolerance) is bisected until both
//!   total errors are within `max(1e-10, 1e-13 |integral|)` (the relative floor only matters
//!   for integrals above 1000) or 2000 intervals exist (so it always terminates).
//! - **Bisector**: the same quadrature, then bisection on `y` inside the interval where the
//!   running area reaches half, each step one Gauss–Kronrod integral from the interval's
//!   start to `y`, until the bracket stops shrinking (at most 200 steps).
//! - **Maxima**: the candidates are the special points, 10,001 equally spaced samples
//!   `lo + i (hi - lo) / 10000` (the last exactly `hi`), and, for each sample that is a
//!   strict local maximum among its neighbours (at most 256 of them), a golden-section
//!   search for the maximum between its two neighbours (ties keep the left part, at most
//!   100 steps). Then as above with the candidates in place of the segment ends, except
//!   that the smallest (largest) maximising candidate is then moved left (right) by
//!   bisection, within one sample step, to the end of the region where `μ` stays `>=` its
//!   value; this makes plateau ends exact (e.g. where a bounded sum reaches 1) and leaves
//!   strict peaks in place. The
//!   location of a smooth peak is accurate to about `1e-8` of the universe width (the
//!   limit of locating a maximum from `f64` values); clip plateaus are exact since their
//!   ends are special points. MOM: each run of samples at the maximum is a plateau, its
//!   ends moved outwards the same way, and MOM is their mean by length (a plateau narrower
//!   than a sample step that no sample hits is left out); `(SOM + LOM) / 2` when no run has
//!   length.
//!
//! ### Discretised defuzzifiers (`Some(sampling)`)
//!
//! These sample the aggregate at `n` points `y_i`, `i = 0..n` (for piecewise-linear and
//! smooth sets alike), summing in order of `i`. [`Grid::Midpoint`](crate::model::Grid) takes
//! the midpoints `y_i = lo + (i + 0.5) * ((hi - lo) / n)` (fuzzylite's convention);
//! [`Grid::Linspace`](crate::model::Grid) takes `y_0 = lo`, `y_{n-1} = hi` and
//! `y_i = lo + i * (hi - lo) / (n - 1)` between (MATLAB's `linspace`; `n < 2` gives the
//! `default`). See [`Sampling::point`](crate::model::Sampling::point).
//!
//! - centroid: `Σ y_i μ(y_i) / Σ μ(y_i)`;
//! - bisector: the first `y_i` where the running sum `Σ_{j <= i} μ(y_j)` is `>= total / 2`;
//! - maxima: `m = max μ(y_i)`, the maximising samples are those `>= m - 1e-12 max(1, m)`,
//!   SOM / LOM the first and last of them, MOM their mean (fuzzylite 7, pyfuzzylite 8,
//!   MATLAB);
//! - `n == 0`, zero sum or zero maximum give the `default`.
//!
//! ## Sugeno outputs
//!
//! With [`Defuzzifier::WeightedAverage`] or [`Defuzzifier::WeightedSum`] every term of
//! the output must be a singleton, constant or linear term. Rule `r` with a consequent on
//! the output and `w_r > 0` gives `z_r`: `x` for `Singleton { x }`, `c` for
//! `Constant { c }`, and for `Linear { coeffs }` with `n` inputs
//! `coeffs[0] * x_0 + ... + coeffs[n-1] * x_{n-1}` (accumulated left to right from 0,
//! clipped inputs) `+ coeffs[n]` (missing coefficients count as 0), and for
//! `Function { formula }` the formula's [`Expr::eval`](crate::expr::Expr::eval) with the
//! clipped inputs, `x = w_r` and the values of the outputs declared before this one
//! (outputs are computed in declaration order, each settled — default, `lock_previous`,
//! `lock_range` — before the next; fuzzylite's order) (IEEE arithmetic: `1/0` is `inf`, `0/0` NaN; a non-finite
//! result makes the output its `default`, as below). Weighted average is
//! `Σ w_r z_r / Σ w_r`, weighted sum `Σ w_r z_r` (sums in rule order); both give the
//! `default` when `Σ w_r == 0` or the result is not finite. Sugeno results are *not*
//! clipped to the output universe. An output with an aggregation of its own
//! ([`System::sugeno_aggregation`]) first groups the activations of each term: the
//! (hedged) strengths of the rules concluding term `t` folded with
//! [`fuzzy_kernel::accumulate`] give its degree `d_t`, `z_t` is computed with `x = d_t`,
//! and the sums run over the concluded terms in order of first conclusion,
//! `Σ d_t z_t / Σ d_t` (pyfuzzylite 8's `Aggregated.grouped_terms`).
//!
//! ## Mismatches
//!
//! The checker rejects a Mamdani defuzzifier on an output with Sugeno terms and a Sugeno
//! defuzzifier on an output with other terms; the interpreter still never panics and
//! returns the output's `default` for such outputs. Out-of-range indices in a model built
//! by hand are ignored (an antecedent on a missing term has membership 0, a consequent on
//! a missing output or term is skipped).

#[doc(hidden)]
pub mod examples;

mod grid;
mod tree;
pub use tree::{evaluate_tree, TreeEvaluator};
#[cfg(test)]
mod membership_tests;
#[cfg(test)]
mod tests;

use crate::model::Aggregation;
use crate::model::{
    Activation, Antecedent, Defuzzifier, Hedge, Hedges, Implication, NormFormula, NormOp, Output, Shape, System, Term,
    Universe,
};
use fuzzy_kernel::defuzzify::{self, PwlScratch, SmoothScratch};
use fuzzy_kernel::{Method, Mf, Piece, SNormOp, Sizes, TNormOp};

/// One straight piece of a piecewise-linear aggregate (the kernel's).
pub type Seg = fuzzy_kernel::Seg<f64>;

/// One rule's (or, with max aggregation, one term's) contribution to an output: the
/// consequent term (`term`, its index within the output) and the strength it is implied
/// with (`strength`, weight included, `> 0`). The kernel's type.
pub type ImpliedSet = fuzzy_kernel::ImpliedSet<f64>;

/// Membership of `x` in `shape` (see the [module documentation](self#membership-functions)),
/// computed by the kernel.
///
/// `x` is used as given (callers clip inputs to their universe first). NaN `x`, and any
/// NaN that a formula produces from extreme parameters, give 0. Sugeno-only shapes
/// ([`Shape::Constant`], [`Shape::Linear`]) have no membership function and give 0.
///
/// ```
/// use fuzzy_dsl::interpret::membership;
/// use fuzzy_dsl::model::Shape;
/// let t = Shape::Triangle { a: 0.0, b: 1.0, c: 3.0 };
/// assert_eq!(membership(&t, 0.5), 0.5);
/// assert_eq!(membership(&t, 2.0), 0.5);
/// assert_eq!(membership(&t, f64::NAN), 0.0);
/// ```
#[inline]
pub fn membership(shape: &Shape, x: f64) -> f64 {
    shape.to_mf().at(x)
}

/// Why an evaluation could not be done.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EvalError {
    /// The number of inputs given does not match the system's inputs.
    #[error("system `{system}` takes {expected} inputs, got {got}")]
    Arity {
        /// The system's name.
        system: String,
        /// How many inputs it declares.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// An output index past the system's outputs.
    #[error("system `{system}` has {count} outputs, there is no output {index}")]
    NoSuchOutput {
        /// The system's name.
        system: String,
        /// How many outputs it declares.
        count: usize,
        /// The index asked for.
        index: usize,
    },
}

/// How one output is evaluated, decided once per system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Mamdani, every term piecewise linear: exact closed forms.
    Pwl,
    /// Mamdani with some smooth term: numeric.
    Smooth,
    /// Sugeno terms and defuzzifier.
    Sugeno,
    /// A weighted defuzzifier on monotone terms ([`System::is_tsukamoto`]).
    Tsukamoto,
    /// fuzzylite's inverse Tsukamoto, `z = μ(w)` ([`System::is_inverse_tsukamoto`]).
    InverseTsukamoto,
    /// Terms and defuzzifier do not match (rejected by the checker): always the default.
    Invalid,
}

/// Whether the exact defuzzifiers of Mamdani output `out` work in closed form: its terms
/// and the implied sets' implication and aggregation are all piecewise linear.
pub(crate) fn closed_form(out: &Output, implication: Implication, aggregation: Aggregation) -> bool {
    implication.is_piecewise_linear()
        && aggregation.is_piecewise_linear()
        && out.var.terms.iter().all(|t| t.shape.is_piecewise_linear())
}

fn mode_of(output: &Output, defuzzifier: Defuzzifier, implication: Implication, aggregation: Aggregation) -> Mode {
    let terms = &output.var.terms;
    let all_sugeno = terms.iter().all(|t| t.shape.is_sugeno());
    let any_sugeno = terms.iter().any(|t| t.shape.is_sugeno());
    if defuzzifier.is_sugeno() {
        if all_sugeno {
            Mode::Sugeno
        } else {
            Mode::Invalid
        }
    } else if any_sugeno {
        Mode::Invalid
    } else if closed_form(output, implication, aggregation) {
        Mode::Pwl
    } else {
        Mode::Smooth
    }
}

/// What a term's degree read folds: the output's aggregation and the conclusions of the
/// term, `(rule, hedges)` ([`System::conclusions_of`]).
type DegreeRead<'s> = (NormOp<'s, fuzzy_kernel::SNorm>, Vec<(usize, Hedges)>);

/// Evaluates one system repeatedly, reusing its buffers (no allocation per evaluation
/// once the buffers have grown, except on the smooth-set maximum search).
#[derive(Debug, Clone)]
pub struct Evaluator<'s> {
    system: &'s System,
    modes: Vec<Mode>,
    /// Per output: `(rule index, term index)` of every consequent on it, in rule order.
    by_output: Vec<Vec<(usize, usize, Hedges)>>,
    /// Every rule's antecedent compiled to postfix operations, concatenated.
    program: Vec<Op>,
    /// Per rule: how to compute its antecedent, and its weight.
    compiled: Vec<(Compiled, f64)>,
    /// Evaluation stack of `program`.
    stack: Vec<f64>,
    /// The order rules are evaluated in ([`System::rule_order`]).
    order: Vec<usize>,
    /// Every `(output, term)` some rule reads: the output's aggregation and the rules
    /// concluding the term, whose strengths make its activation degree.
    reads: Vec<DegreeRead<'s>>,
    /// Per rule: the indices into `reads` its antecedent reads.
    rule_reads: Vec<Vec<usize>>,
    /// The activation degree of each of `reads`, computed before the first rule reading it.
    deg: Vec<f64>,
    /// Every output's last value (NaN before the first evaluation): what a `lock_previous`
    /// output keeps when it would take its default.
    previous: Vec<f64>,
    mu: Vec<f64>,
    x: Vec<f64>,
    nan: bool,
    strengths: Vec<f64>,
    /// Per rule: whether it fires (the activation method's choice; all with `general`).
    on: Vec<bool>,
    /// Per rule: the AND and OR of its block ([`System::rule_norms`]).
    norms: Vec<(NormOp<'s, fuzzy_kernel::TNorm>, NormOp<'s, fuzzy_kernel::SNorm>)>,
    /// Each block's rules with its activation method, for the methods other than `general`,
    /// and the rule after which it applies ([`System::activation_points`]).
    activations: Vec<(usize, std::ops::Range<usize>, Activation)>,
    act: Vec<f64>,
    sets: Vec<ImpliedSet>,
    /// Every input's terms as the kernel evaluates them, in the order of `mu`.
    in_mf: Vec<Mf<'s, f64>>,
    /// Every output's terms as the kernel evaluates them ([`Mf::None`] in place of a
    /// function term, whose membership depends on the inputs: see [`Evaluator::with_terms`]).
    out_mf: Vec<Vec<Mf<'s, f64>>>,
    /// The function terms of the inputs: `(index in mu, input, formula)`.
    in_fn: Vec<(usize, usize, &'s crate::shapes::Formula)>,
    /// Per output: whether it has function terms (membership functions).
    out_fn: Vec<bool>,
    /// Per output: whether its function terms read earlier outputs' values
    /// ([`System::formula_reads`]), which are then computed first.
    reads_earlier: Vec<bool>,
    /// The kernel's scratch space, sized once for the most demanding output.
    points: Vec<f64>,
    lines: Vec<(f64, f64)>,
    splits: Vec<f64>,
    pieces: Vec<Piece<f64>>,
    out: Vec<f64>,
    /// The fast path of a grid system (what the generator specialises), for [`Evaluator::evaluate`]
    /// and [`Evaluator::evaluate_output`].
    grid: Option<grid::FastGrid<'s>>,
}

/// The scratch space the kernel needs for `out` with at most `sets` implied sets at once
/// (the interpreter and the generator size it with this one function).
pub(crate) fn scratch_sizes(out: &Output, ops: crate::model::Operators, sets: usize) -> Sizes {
    let terms = &out.var.terms;
    let per_set = terms
        .iter()
        .map(|t| t.shape.to_mf().special_point_capacity())
        .max()
        .unwrap_or(6);
    let smooth = !closed_form(out, ops.implication, ops.aggregation);
    let method = if ops.defuzzifier.resolution().is_some() {
        Method::Sampled
    } else {
        Method::Exact
    };
    let mut sizes = Sizes::of(per_set, sets, smooth, method);
    if !matches!(
        ops.defuzzifier.kind(),
        Some(fuzzy_kernel::Kind::Centroid | fuzzy_kernel::Kind::Bisector)
    ) {
        // The maximum search needs no quadrature.
        sizes.pieces = 0;
    }
    sizes
}

impl<'s> Evaluator<'s> {
    /// An evaluator for `system`.
    pub fn new(system: &'s System) -> Self {
        let n_out = system.outputs.len();
        let modes = system
            .outputs
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let ops = system.output_ops(i);
                if system.is_tsukamoto(i) {
                    return Mode::Tsukamoto;
                }
                if system.is_inverse_tsukamoto(i) {
                    let sugeno = o.var.terms.iter().any(|t| t.shape.is_sugeno());
                    return if sugeno { Mode::Invalid } else { Mode::InverseTsukamoto };
                }
                mode_of(o, ops.defuzzifier, ops.implication, ops.aggregation)
            })
            .collect();
        let mut by_output = vec![Vec::new(); n_out];
        for (r, rule) in system.rules.iter().enumerate() {
            for c in &rule.consequents {
                if let Some(list) = by_output.get_mut(c.output) {
                    if c.term < system.outputs[c.output].var.terms.len() {
                        list.push((r, c.term, c.hedges));
                    }
                }
            }
        }
        let mut mu_start = Vec::with_capacity(system.inputs.len() + 1);
        let mut n = 0;
        for v in &system.inputs {
            mu_start.push(n);
            n += v.terms.len();
        }
        mu_start.push(n);
        let max_terms = system.outputs.iter().map(|o| o.var.terms.len()).max().unwrap_or(0);
        let mut program = Vec::new();
        let mut compiled = Vec::with_capacity(system.rules.len());
        let mut read_keys: Vec<(usize, usize)> = Vec::new();
        let mut rule_reads = Vec::with_capacity(system.rules.len());
        for rule in &system.rules {
            let start = program.len();
            let mut ctx = CompileCtx {
                mu_start: &mu_start,
                outputs: &system.outputs,
                reads: &mut read_keys,
            };
            compile(&rule.antecedent, &mut ctx, &mut program);
            let mine: Vec<usize> = program[start..]
                .iter()
                .filter_map(|op| match op {
                    Op::Deg(k) => Some(*k),
                    _ => None,
                })
                .collect();
            rule_reads.push(mine);
            let how = match program[start..] {
                [Op::Mu(i), Op::Mu(j), Op::And(2)] => {
                    program.truncate(start);
                    Compiled::And2(i, j)
                }
                _ => Compiled::Program(start, program.len()),
            };
            compiled.push((how, rule.weight));
        }
        let reads: Vec<DegreeRead<'s>> = read_keys
            .iter()
            .map(|&(o, t)| {
                (
                    system.snorm_op(system.output_ops(o).aggregation),
                    system.conclusions_of(o, t),
                )
            })
            .collect();
        let in_mf = system
            .inputs
            .iter()
            .flat_map(|v| &v.terms)
            .map(|t| t.shape.to_mf())
            .collect();
        let out_mf = system
            .outputs
            .iter()
            .map(|o| o.var.terms.iter().map(|t| t.shape.to_mf()).collect())
            .collect();
        let mut in_fn = Vec::new();
        let mut k = 0;
        for (i, v) in system.inputs.iter().enumerate() {
            for t in &v.terms {
                if let Shape::Function { formula, .. } = &t.shape {
                    in_fn.push((k, i, formula));
                }
                k += 1;
            }
        }
        let out_fn = system
            .outputs
            .iter()
            .map(|o| o.var.terms.iter().any(|t| t.shape.is_function_membership()))
            .collect();
        let sizes: Vec<Sizes> = system
            .outputs
            .iter()
            .enumerate()
            .map(|(o, out)| {
                // At most one implied set per term with max aggregation, else one per consequent.
                let ops = system.output_ops(o);
                let sets = if ops.aggregation == Aggregation::Max {
                    out.var.terms.len()
                } else {
                    by_output[o].len()
                };
                scratch_sizes(out, ops, sets)
            })
            .collect();
        let most = |f: fn(&Sizes) -> usize| sizes.iter().map(f).max().unwrap_or(0);
        Evaluator {
            system,
            modes,
            by_output,
            program,
            compiled,
            stack: Vec::new(),
            order: system.rule_order(),
            previous: vec![f64::NAN; n_out],
            deg: vec![0.0; reads.len()],
            reads,
            rule_reads,
            mu: vec![0.0; n],
            x: vec![0.0; system.inputs.len()],
            nan: false,
            strengths: vec![0.0; system.rules.len()],
            on: vec![true; system.rules.len()],
            norms: (0..system.rules.len())
                .map(|r| {
                    let (and, or) = system.rule_norms(r);
                    (system.tnorm_op(and), system.snorm_op(or))
                })
                .collect(),
            activations: system.activation_points(),
            act: vec![0.0; max_terms],
            sets: Vec::with_capacity(system.rules.len()),
            in_mf,
            out_mf,
            in_fn,
            out_fn,
            reads_earlier: (0..n_out).map(|o| !system.formula_reads(o).is_empty()).collect(),
            points: vec![0.0; most(|s| s.points)],
            lines: vec![(0.0, 0.0); most(|s| s.lines)],
            splits: vec![0.0; most(|s| s.splits)],
            pieces: vec![Piece::ZERO; most(|s| s.pieces)],
            grid: grid::FastGrid::new(system),
            out: vec![0.0; n_out],
        }
    }

    /// An evaluator for `system` without the grid fast path: every evaluation goes through
    /// the kernel as the generated code's general strategy does (for cross-checks).
    pub fn general(system: &'s System) -> Self {
        Evaluator {
            grid: None,
            ..Evaluator::new(system)
        }
    }

    /// This evaluator with every block's activation method taken as `general`: each rule's
    /// strength as its antecedent and weight give it (none divided by their sum, none left
    /// out), as the system with `activation = general` everywhere evaluates, without a copy
    /// of it. (A gated system has no grid fast path, so none is left to bypass.)
    pub fn ungated(self) -> Self {
        Evaluator {
            activations: Vec::new(),
            ..self
        }
    }

    /// Whether [`Evaluator::evaluate`] takes the grid fast path (the rules of the system
    /// form a grid over triangular partitions, as the generator's specialised strategy
    /// requires).
    pub fn has_fast_path(&self) -> bool {
        self.grid.is_some()
    }

    /// The system being evaluated.
    pub fn system(&self) -> &'s System {
        self.system
    }

    /// Every output at `inputs`, in output order (see the [module docs](self)).
    pub fn evaluate(&mut self, inputs: &[f64]) -> Result<&[f64], EvalError> {
        if self.fast_path(inputs)? {
            if let Some(g) = &mut self.grid {
                g.evaluate(inputs, &mut self.out);
            }
            return Ok(&self.out);
        }
        self.load(inputs)?;
        for o in 0..self.out.len() {
            self.out[o] = self.output_value(o);
        }
        Ok(&self.out)
    }

    /// Output number `output` only at `inputs` (with the outputs declared before it first
    /// when its function terms read them, [`System::formula_reads`]: then their previous
    /// values, for `lock_previous`, move on as with [`Evaluator::evaluate`]).
    pub fn evaluate_output(&mut self, output: usize, inputs: &[f64]) -> Result<f64, EvalError> {
        self.check_output(output)?;
        if self.fast_path(inputs)? {
            if let Some(g) = &mut self.grid {
                return Ok(g.evaluate_output(output, inputs));
            }
        }
        self.load(inputs)?;
        if self.reads_earlier[output] {
            // Its formulas read earlier outputs: those first, as `evaluate` computes them.
            for o in 0..output {
                self.out[o] = self.output_value(o);
            }
        }
        Ok(self.output_value(output))
    }

    /// Whether `inputs` go through the grid fast path (a grid system, no NaN); checks the
    /// arity first.
    fn fast_path(&self, inputs: &[f64]) -> Result<bool, EvalError> {
        if self.grid.is_none() {
            return Ok(false);
        }
        self.check_arity(inputs)?;
        Ok(!inputs.iter().any(|x| x.is_nan()))
    }

    fn check_arity(&self, inputs: &[f64]) -> Result<(), EvalError> {
        let sys = self.system;
        if inputs.len() != sys.inputs.len() {
            return Err(EvalError::Arity {
                system: sys.name.clone(),
                expected: sys.inputs.len(),
                got: inputs.len(),
            });
        }
        Ok(())
    }

    /// Firing strength of every rule (weight included, after the activation method: 0 for a
    /// rule it does not choose) at `inputs`, in rule order.
    pub fn firing_strengths(&mut self, inputs: &[f64]) -> Result<&[f64], EvalError> {
        self.load(inputs)?;
        Ok(&self.strengths)
    }

    /// The implied sets of output `output` at `inputs`: one per rule consequent on it with
    /// strength `> 0`, in rule order; with [`Aggregation::Max`] merged to one per term
    /// (largest strength), in term order. Empty when any input is NaN.
    pub fn implied_sets(&mut self, output: usize, inputs: &[f64]) -> Result<&[ImpliedSet], EvalError> {
        self.check_output(output)?;
        self.load(inputs)?;
        self.collect_sets(output);
        Ok(&self.sets)
    }

    fn check_output(&self, output: usize) -> Result<(), EvalError> {
        if output < self.system.outputs.len() {
            Ok(())
        } else {
            Err(EvalError::NoSuchOutput {
                system: self.system.name.clone(),
                count: self.system.outputs.len(),
                index: output,
            })
        }
    }

    /// Check arity, clip the inputs, and compute every membership and firing strength.
    fn load(&mut self, inputs: &[f64]) -> Result<(), EvalError> {
        let sys = self.system;
        self.check_arity(inputs)?;
        self.nan = inputs.iter().any(|x| x.is_nan());
        if self.nan {
            self.strengths.iter_mut().for_each(|w| *w = 0.0);
            return Ok(());
        }
        let mut k = 0;
        for (i, v) in sys.inputs.iter().enumerate() {
            let x = v.universe.clip(inputs[i]);
            self.x[i] = x;
            for m in &self.in_mf[k..k + v.terms.len()] {
                self.mu[k] = m.at(x);
                k += 1;
            }
        }
        // Function terms read every (clipped) input, so they come once all are known.
        for &(k, i, formula) in &self.in_fn {
            let at = formula.at(&self.x, &[]);
            self.mu[k] = Mf::Fn(fuzzy_kernel::Formula(&at)).at(self.x[i]);
        }
        let mu = &self.mu[..];
        for &r in &self.order {
            for &k in &self.rule_reads[r] {
                let (agg, rules) = &self.reads[k];
                self.deg[k] = rules.iter().fold(0.0, |acc, (q, h)| {
                    let w = hedged(self.strengths[*q], self.on[*q], h, &sys.hedges);
                    fuzzy_kernel::accumulate(*agg, acc, w)
                });
            }
            let (how, weight) = self.compiled[r];
            let (and, or) = self.norms[r];
            let value = match how {
                // The common case, `a and b` on two memberships, without the stack; the
                // same operation as the general fold.
                Compiled::And2(i, j) => and.t(mu[i], mu[j]),
                Compiled::Program(start, end) => run(
                    &self.program[start..end],
                    (mu, &self.deg),
                    (and, or, &self.system.hedges),
                    &mut self.stack,
                ),
            };
            self.strengths[r] = value * weight;
            // A gated block's method, once its last rule is known: the rules evaluated
            // after read the degrees it leaves (fuzzylite's block order).
            for (_, rules, act) in self.activations.iter().filter(|a| a.0 == r) {
                if let (Some(w), Some(on)) = (self.strengths.get_mut(rules.clone()), self.on.get_mut(rules.clone())) {
                    fuzzy_kernel::activate(*act, w, on);
                }
            }
        }
        Ok(())
    }

    /// Fill `self.sets` with the implied sets of output `o` (strengths already loaded).
    fn collect_sets(&mut self, o: usize) {
        self.sets.clear();
        let Some(list) = self.by_output.get(o) else { return };
        if self.nan {
            return;
        }
        if self.system.output_ops(o).aggregation == Aggregation::Max {
            let n_terms = self.system.outputs[o].var.terms.len();
            let act = &mut self.act[..n_terms];
            act.iter_mut().for_each(|a| *a = 0.0);
            for &(r, t, ref h) in list {
                let w = hedged(self.strengths[r], self.on[r], h, &self.system.hedges);
                if w > act[t] {
                    act[t] = w;
                }
            }
            for (term, &strength) in act.iter().enumerate() {
                if strength > 0.0 {
                    self.sets.push(ImpliedSet { term, strength });
                }
            }
        } else {
            for &(r, term, ref h) in list {
                let strength = hedged(self.strengths[r], self.on[r], h, &self.system.hedges);
                if strength > 0.0 {
                    self.sets.push(ImpliedSet { term, strength });
                }
            }
        }
    }

    /// Forget every output's previous value (what `lock_previous` outputs keep), as before
    /// the first evaluation.
    pub fn reset(&mut self) {
        self.previous.iter_mut().for_each(|p| *p = f64::NAN);
    }

    /// Output `o` (inputs already loaded).
    fn output_value(&mut self, o: usize) -> f64 {
        let sys = self.system;
        let out = &sys.outputs[o];
        let value = if self.nan {
            None
        } else {
            match self.modes[o] {
                Mode::Invalid => None,
                Mode::Sugeno => match sys.sugeno_aggregation(o) {
                    Some(agg) => self.sugeno_grouped(o, agg),
                    None => self.sugeno(o),
                },
                Mode::Tsukamoto => {
                    let degrees = sys.term_degrees(o, &self.strengths, &self.on);
                    let average = sys.output_ops(o).defuzzifier == Defuzzifier::WeightedAverage;
                    Some(fuzzy_kernel::tsukamoto(&self.out_mf[o], &degrees, average))
                }
                Mode::InverseTsukamoto => {
                    let degrees = sys.term_degrees(o, &self.strengths, &self.on);
                    let average = sys.output_ops(o).defuzzifier == Defuzzifier::InverseTsukamoto { average: true };
                    Some(with_terms(
                        sys,
                        o,
                        &self.out_mf[o],
                        self.out_fn[o],
                        (&self.x, &self.out[..o]),
                        |terms| fuzzy_kernel::inverse_tsukamoto(terms, &degrees, average),
                    ))
                }
                mode => self.mamdani(o, mode).map(|v| clamp_to(v, out.var.universe)),
            }
        };
        let v = settle(out, value.filter(|v| v.is_finite()), self.previous[o]);
        self.previous[o] = v;
        v
    }

    fn sugeno(&self, o: usize) -> Option<f64> {
        let terms = &self.system.outputs[o].var.terms;
        let (mut sw, mut swz) = (0.0, 0.0);
        for &(r, t, ref h) in &self.by_output[o] {
            let w = hedged(self.strengths[r], self.on[r], h, &self.system.hedges);
            if !positive(w) {
                continue;
            }
            let z = sugeno_value(&terms[t].shape, &self.x, w, &self.out[..o]);
            sw += w;
            swz += w * z;
        }
        if !positive(sw) {
            return None;
        }
        match self.system.output_ops(o).defuzzifier {
            Defuzzifier::WeightedAverage => Some(swz / sw),
            Defuzzifier::WeightedSum => Some(swz),
            _ => None,
        }
    }

    /// A Sugeno output whose activations of one term are grouped with `agg` first
    /// ([`System::sugeno_aggregation`]): each concluded term's degree is its (hedged)
    /// strengths folded with [`fuzzy_kernel::accumulate`], and `z` is the term's value at
    /// that degree; the weighted average or sum runs over the terms in order of first
    /// conclusion.
    fn sugeno_grouped(&mut self, o: usize, agg: Aggregation) -> Option<f64> {
        let terms = &self.system.outputs[o].var.terms;
        let degree = &mut self.act[..terms.len()];
        degree.fill(0.0);
        self.sets.clear();
        for &(r, t, ref h) in &self.by_output[o] {
            let w = hedged(self.strengths[r], self.on[r], h, &self.system.hedges);
            if !positive(w) {
                continue;
            }
            if !positive(degree[t]) {
                self.sets.push(ImpliedSet { term: t, strength: 0.0 });
            }
            degree[t] = fuzzy_kernel::accumulate(self.system.snorm_op(agg), degree[t], w);
        }
        let (mut sw, mut swz) = (0.0, 0.0);
        for s in &self.sets {
            let d = degree[s.term];
            let z = sugeno_value(&terms[s.term].shape, &self.x, d, &self.out[..o]);
            sw += d;
            swz += d * z;
        }
        if !positive(sw) {
            return None;
        }
        match self.system.output_ops(o).defuzzifier {
            Defuzzifier::WeightedAverage => Some(swz / sw),
            Defuzzifier::WeightedSum => Some(swz),
            _ => None,
        }
    }

    fn mamdani(&mut self, o: usize, mode: Mode) -> Option<f64> {
        self.collect_sets(o);
        if self.sets.is_empty() {
            return None;
        }
        let ops = self.system.output_ops(o);
        let u = self.system.outputs[o].var.universe;
        let kind = ops.defuzzifier.kind()?;
        let (imp, agg) = (
            self.system.tnorm_op(ops.implication),
            self.system.snorm_op(ops.aggregation),
        );
        let sets = &self.sets[..];
        let (points, lines, splits, pieces) = (&mut self.points, &mut self.lines, &mut self.splits, &mut self.pieces);
        let earlier = &self.out[..o];
        with_terms(
            self.system,
            o,
            &self.out_mf[o],
            self.out_fn[o],
            (&self.x, earlier),
            |terms| {
                if let Some(s) = ops.defuzzifier.resolution() {
                    let f = |y: f64| fuzzy_kernel::aggregate_at(terms, sets, imp, agg, y);
                    return defuzzify::sampled(&f, u.lo, u.hi, s.n, s.grid.kernel(), kind);
                }
                if mode == Mode::Pwl {
                    let mut scratch = PwlScratch { points, lines, splits };
                    // Named norms only (`closed_form`); a formula never gets here.
                    let (Some(imp), Some(agg)) = (imp.named_t(), agg.named_s()) else {
                        return None;
                    };
                    defuzzify::pwl(terms, sets, imp, agg, u.lo, u.hi, kind, &mut scratch)
                } else {
                    let mut scratch = SmoothScratch { points, pieces };
                    defuzzify::smooth(terms, sets, imp, agg, u.lo, u.hi, kind, &mut scratch)
                }
            },
        )
    }
}

/// Call `f` with the terms of output `o` as the kernel evaluates them: `mf` (built once),
/// with each function term (when `has_fn`) as [`Mf::Fn`] over its formula at the clipped
/// inputs `x` and the earlier outputs' values `outputs` (built for this call: its
/// membership depends on them).
fn with_terms<R>(
    sys: &System,
    o: usize,
    mf: &[Mf<'_, f64>],
    has_fn: bool,
    (x, outputs): (&[f64], &[f64]),
    f: impl FnOnce(&[Mf<'_, f64>]) -> R,
) -> R {
    if !has_fn {
        return f(mf);
    }
    let terms = &sys.outputs[o].var.terms;
    let ats: Vec<Option<crate::shapes::FormulaAt<'_>>> = terms
        .iter()
        .map(|t| match &t.shape {
            Shape::Function { formula, .. } => Some(formula.at(x, outputs)),
            _ => None,
        })
        .collect();
    let all: Vec<Mf<'_, f64>> = mf
        .iter()
        .zip(&ats)
        .map(|(m, at)| match at {
            Some(at) => Mf::Fn(fuzzy_kernel::Formula(at)),
            None => *m,
        })
        .collect();
    f(&all)
}

/// How one rule's antecedent is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Compiled {
    /// `mu[i] AND mu[j]` (the shape of every table cell).
    And2(usize, usize),
    /// The postfix program `program[start..end]`.
    Program(usize, usize),
}

/// One postfix operation of a compiled antecedent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    /// Push `mu[i]`.
    Mu(usize),
    /// Push 0 (an antecedent on a missing input or term).
    Zero,
    /// Push `deg[k]`: the activation degree of an output term a rule reads.
    Deg(usize),
    /// Replace the top `a` by `1 - a`.
    Not,
    /// Replace the top by its hedge.
    Hedge(Hedge),
    /// Replace the top by the expression hedge of [`System::hedges`] at this index.
    HedgeFunction(usize),
    /// Push 1 (`any`).
    One,
    /// Replace the top `n` values by their AND, folded left from the first.
    And(usize),
    /// Replace the top `n` values by their OR, folded left from the first.
    Or(usize),
}

/// What compiling an antecedent needs: `mu_start[i]` is where input `i`'s memberships
/// start in the membership buffer (one extra entry at the end); `reads` collects the
/// `(output, term)` pairs read so far (an [`Op::Deg`] indexes it).
struct CompileCtx<'a> {
    mu_start: &'a [usize],
    outputs: &'a [Output],
    reads: &'a mut Vec<(usize, usize)>,
}

/// Append the postfix form of `a` to `program`.
fn compile(a: &Antecedent, ctx: &mut CompileCtx<'_>, program: &mut Vec<Op>) {
    match a {
        Antecedent::Is { input, term } => {
            let mu_start = ctx.mu_start;
            program.push(match (mu_start.get(*input), mu_start.get(input.wrapping_add(1))) {
                (Some(&start), Some(&end)) if *term < end - start => Op::Mu(start + *term),
                _ => Op::Zero,
            })
        }
        Antecedent::Output { output, term } => {
            if ctx.outputs.get(*output).is_some_and(|o| *term < o.var.terms.len()) {
                let key = (*output, *term);
                let k = match ctx.reads.iter().position(|&r| r == key) {
                    Some(k) => k,
                    None => {
                        ctx.reads.push(key);
                        ctx.reads.len() - 1
                    }
                };
                program.push(Op::Deg(k));
            } else {
                program.push(Op::Zero);
            }
        }
        Antecedent::Not(a) => {
            compile(a, ctx, program);
            program.push(Op::Not);
        }
        Antecedent::Hedge(h, a) => {
            compile(a, ctx, program);
            program.push(Op::Hedge(*h));
        }
        Antecedent::HedgeFunction(h, a) => {
            compile(a, ctx, program);
            program.push(Op::HedgeFunction(*h));
        }
        Antecedent::Any { .. } => program.push(Op::One),
        Antecedent::And(list) => {
            list.iter().for_each(|a| compile(a, ctx, program));
            program.push(Op::And(list.len()));
        }
        Antecedent::Or(list) => {
            list.iter().for_each(|a| compile(a, ctx, program));
            program.push(Op::Or(list.len()));
        }
    }
}

/// Evaluate a compiled antecedent (see the module docs for the connectives).
#[inline]
fn run(
    program: &[Op],
    (mu, deg): (&[f64], &[f64]),
    (and, or, hedges): (
        NormOp<'_, fuzzy_kernel::TNorm>,
        NormOp<'_, fuzzy_kernel::SNorm>,
        &[NormFormula],
    ),
    stack: &mut Vec<f64>,
) -> f64 {
    stack.clear();
    for op in program {
        match *op {
            Op::Mu(i) => stack.push(mu[i]),
            Op::Deg(k) => stack.push(deg[k]),
            Op::Zero => stack.push(0.0),
            Op::One => stack.push(1.0),
            Op::Hedge(h) => {
                if let Some(top) = stack.last_mut() {
                    *top = h.apply(*top);
                }
            }
            Op::HedgeFunction(h) => {
                if let (Some(top), Some(f)) = (stack.last_mut(), hedges.get(h)) {
                    *top = f.hedge(*top);
                }
            }
            Op::Not => {
                if let Some(top) = stack.last_mut() {
                    *top = 1.0 - *top;
                }
            }
            Op::And(n) => {
                let from = stack.len().saturating_sub(n);
                let v = fold(stack[from..].iter().copied(), 1.0, |a, b| and.t(a, b));
                stack.truncate(from);
                stack.push(v);
            }
            Op::Or(n) => {
                let from = stack.len().saturating_sub(n);
                let v = fold(stack[from..].iter().copied(), 0.0, |a, b| or.s(a, b));
                stack.truncate(from);
                stack.push(v);
            }
        }
    }
    stack.last().copied().unwrap_or(0.0)
}

/// `v_0 ∘ v_1 ∘ ...` folded left from the first value (as fuzzylite's left-associative tree
/// computes `a and b and c`, [`fuzzy_kernel::TNorm::fold`]); `empty` for no values.
#[inline]
fn fold(values: impl IntoIterator<Item = f64>, empty: f64, op: impl Fn(f64, f64) -> f64) -> f64 {
    let mut it = values.into_iter();
    match it.next() {
        Some(first) => it.fold(first, op),
        None => empty,
    }
}

/// The value of `out` given what inference made of it (`None`: no value, so the default)
/// and its previous value: fuzzylite's cascade (`OutputVariable.defuzzify`) — a
/// `lock_previous` output without a value keeps `previous` unless that is NaN; then the
/// default; then `lock_range` clips to the universe (NaN stays NaN).
pub(crate) fn settle(out: &Output, value: Option<f64>, previous: f64) -> f64 {
    let v = match value {
        Some(v) => v,
        None if out.ops.lock_previous && !previous.is_nan() => previous,
        None => out.default,
    };
    if out.ops.lock_range {
        clamp_to(v, out.var.universe)
    } else {
        v
    }
}

/// A rule's strength `w` under a consequent's hedges (unchanged without); 0 for a rule the
/// activation method did not choose (`on` false), whatever its hedges.
#[inline]
fn hedged(w: f64, on: bool, hedges: &Hedges, functions: &[NormFormula]) -> f64 {
    if hedges.is_empty() {
        w
    } else if on {
        hedges.apply(w, functions)
    } else {
        0.0
    }
}

/// `x > 0`, false for NaN (the test that decides "nothing fired").
#[inline]
pub(crate) fn positive(x: f64) -> bool {
    x > 0.0
}

/// `v` clamped into the universe (NaN-safe, never panics).
fn clamp_to(v: f64, u: Universe) -> f64 {
    if v < u.lo {
        u.lo
    } else if v > u.hi {
        u.hi
    } else {
        v
    }
}

/// The crisp value `z` of a Sugeno term at the clipped inputs `x`, concluded with firing
/// strength `w` (a function term's `x`), the earlier outputs' values `outputs` (what a
/// function term may read).
fn sugeno_value(shape: &Shape, inputs: &[f64], w: f64, outputs: &[f64]) -> f64 {
    match shape {
        Shape::Singleton { x } => *x,
        Shape::Constant { c } => *c,
        Shape::Linear { coeffs } => {
            let mut acc = 0.0;
            for (c, xi) in coeffs.iter().zip(inputs) {
                acc += c * xi;
            }
            acc + coeffs.get(inputs.len()).copied().unwrap_or(0.0)
        }
        Shape::Function { formula, .. } => formula.eval(inputs, w, outputs),
        _ => f64::NAN,
    }
}

/// The aggregated membership at `y` of implied sets on `terms` (see the module docs),
/// computed by the kernel. Sets whose term index is out of range are ignored.
pub fn aggregate_at(
    terms: &[Term],
    sets: &[ImpliedSet],
    implication: impl fuzzy_kernel::TNormOp<f64>,
    aggregation: impl fuzzy_kernel::SNormOp<f64>,
    y: f64,
) -> f64 {
    let mf: Vec<Mf<'_, f64>> = terms.iter().map(|t| t.shape.to_mf()).collect();
    fuzzy_kernel::aggregate_at(&mf, sets, implication, aggregation, y)
}

/// Firing strength of every rule (weight included) at `inputs`, in rule order. All zero
/// when any input is NaN.
pub fn firing_strengths(system: &System, inputs: &[f64]) -> Result<Vec<f64>, EvalError> {
    Evaluator::new(system).firing_strengths(inputs).map(<[f64]>::to_vec)
}

/// Crisp value of every output at `inputs`, in output order (see the [module docs](self)).
///
/// This builds an [`Evaluator`] (compiling the rules, allocating its buffers) on every
/// call; to evaluate the same system repeatedly, keep an [`Evaluator`] instead (several
/// times faster).
pub fn evaluate(system: &System, inputs: &[f64]) -> Result<Vec<f64>, EvalError> {
    Evaluator::new(system).evaluate(inputs).map(<[f64]>::to_vec)
}

/// Crisp value of output number `output` at `inputs`.
pub fn evaluate_output(system: &System, output: usize, inputs: &[f64]) -> Result<f64, EvalError> {
    Evaluator::new(system).evaluate_output(output, inputs)
}

/// The implied sets of output `output` at `inputs` (see [`Evaluator::implied_sets`]).
pub fn implied_sets(system: &System, output: usize, inputs: &[f64]) -> Result<Vec<ImpliedSet>, EvalError> {
    Evaluator::new(system)
        .implied_sets(output, inputs)
        .map(<[ImpliedSet]>::to_vec)
}

/// The aggregated set of output `output` at `inputs`, sampled at `samples` equally spaced
/// points `lo + i (hi - lo) / (samples - 1)` of its universe (the last exactly `hi`), as
/// `(y, μ(y))` pairs, for plotting. One sample gives `lo`, zero an empty vector. Sugeno
/// outputs, and any NaN input, give membership 0 everywhere.
pub fn aggregated_set(
    system: &System,
    output: usize,
    inputs: &[f64],
    samples: usize,
) -> Result<Vec<(f64, f64)>, EvalError> {
    let mut ev = Evaluator::new(system);
    ev.implied_sets(output, inputs)?;
    if ev.reads_earlier[output] {
        // Its memberships read earlier outputs' values: those first (they reuse `sets`).
        for o in 0..output {
            ev.out[o] = ev.output_value(o);
        }
        ev.collect_sets(output);
    }
    let ops = system.output_ops(output);
    let var = &system.outputs[output].var;
    let u = var.universe;
    let (imp, agg) = (system.tnorm_op(ops.implication), system.snorm_op(ops.aggregation));
    let step = if samples > 1 {
        u.width() / (samples - 1) as f64
    } else {
        0.0
    };
    Ok((0..samples)
        .map(|i| {
            let y = if i + 1 == samples && samples > 1 {
                u.hi
            } else {
                u.lo + i as f64 * step
            };
            let earlier = (&ev.x[..], &ev.out[..output]);
            let mu = with_terms(
                system,
                output,
                &ev.out_mf[output],
                ev.out_fn[output],
                earlier,
                |terms| fuzzy_kernel::aggregate_at(terms, &ev.sets, imp, agg, y),
            );
            (y, mu)
        })
        .collect())
}
