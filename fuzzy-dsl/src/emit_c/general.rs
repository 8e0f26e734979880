//! The general strategy in `double` and `float` C: every membership and every rule's firing
//! strength in straight-line code (as the Rust generator's general strategy, see
//! `codegen/general.rs`), then a C port of the kernel's algorithms (`fuzzy-kernel`).
//!
//! # The runtime
//!
//! The kernel's algorithms are written once in C, in `runtime.c` next to this file, in
//! sections (`/*@ name */`, each defining the function `name` and what only it needs):
//! the T- and S-norms, the hedges, the shapes' helpers, `kernel::activate`, the
//! piecewise-linear closed-form defuzzifiers (`pwl.rs`: special points, segments, upper
//! envelope, centroid, bisector, maxima) and the sampled ones (`sampled.rs`). Each `.c`
//! file gets, as `static` functions over its element type `fz_real`, exactly the sections
//! its code calls (transitively), so it stays self-contained (the API is still `S.h`, `S.c`)
//! and warning-free; four functions are written per system, with a `case` for each shape
//! the system uses only: `fz_mf_at` (`Mf::at`), `fz_mf_piece` (`Mf::linear_piece`),
//! `fz_mf_special` (`Mf::special_points`) and `fz_mf_tsukamoto` (`Mf::tsukamoto`). `<math.h>` (and so `-lm`) is included only when
//! the code calls a `libm` function: `sqrt` for the `somewhat`/`seldom` hedges and the
//! exact bisector, `exp`, `pow`, `cos`, `log`, `acos` for the smooth shapes that need them.
//!
//! The C follows the kernel operation for operation (the same folds, comparisons and
//! order of sums), so with IEEE arithmetic and no contraction (`-std=c99` does not
//! contract; do not use `-ffast-math`) `double` gives the interpreter's bits, up to the
//! last-bit differences of the C library's `exp`/`pow`/`cos` against the `libm` crate.
//!
//! The smooth path (`smooth.rs`) is ported too: special points of every shape, the kinks
//! of `max` and the saturating aggregations found by sampling and bisection, adaptive
//! Gauss–Kronrod 7-15 quadrature for centroid and bisector, the sampled-plus-golden-section
//! maximum search; scratch arrays on the stack, sized as the interpreter sizes them.
//!
//! # Not yet in C
//!
//! Chained systems (rules reading outputs: the activation degrees folded before the rules
//! that read them, in `rule_order`) and Tsukamoto outputs (`Mf::tsukamoto`) are covered.
//! Function terms are written by [`crate::expr::Expr::c`] in `double` over `<math.h>`
//! (for `f32` from the widened inputs, then rounded, as `fuzzy!` does): a Sugeno term's
//! value inline, a membership function's (`Mf::Fn`) as a case of `fz_formula(k, c, x)`, `c`
//! what the formula reads (the clipped inputs `f->x`); an output with such terms builds its
//! term table in its function (`FZ_MF_FN` entries pointing at `f->x`), and the smooth path
//! cuts the universe into `FN_SPLITS` parts and looks for where each function set becomes
//! positive and crosses its strength, as the kernel. Formula norms (`and = function("a * b")`,
//! and `or`, `implication`, `aggregation` of the system, an output or a rule block) and
//! expression hedges (`hedge barely = function("x ^ 1.3")`) are written by the same
//! [`crate::expr::Expr::c`], each as a `static` function, `fz_norm_<i>(a, b)` and
//! `fz_hedge_<h>(x)`, their values as written (not clipped, NaN included: the interpreter's
//! `NormFormula`): the rules call them directly, and a formula norm passed to the runtime
//! (implication, aggregation) is the code `FZ_N_<i>`, which `fz_tnorm` and `fz_snorm` send
//! to its function; it equals no named norm, so the runtime's comparisons (`imp ==
//! FZ_T_MIN`, `agg == FZ_S_MAX`, ...) see what the kernel's `named_t()`, `named_s()` see
//! (`None`: no clip crossings, no known kinks, the smooth or sampled path). Refused,
//! naming the construct: see `check`.

use super::{EmitCError, Number};
use crate::model::*;
use std::collections::BTreeSet;
use std::fmt::Write as _;

/// The C runtime, in sections (see the module docs).
const RUNTIME: &str = include_str!("runtime.c");

/// A literal of the element type; NaN (a `default nan`) as `0 / 0`.
fn lit(x: f64, number: Number) -> String {
    if x.is_nan() {
        "(FZ_C(0) / FZ_C(0))".into()
    } else {
        super::float::lit(x, number)
    }
}

/// The sections of [`RUNTIME`], in order: `(name, text)`.
fn sections() -> Vec<(&'static str, &'static str)> {
    let mut out = Vec::new();
    let mut rest = RUNTIME;
    while let Some(start) = rest.find("/*@ ") {
        let after = &rest[start + 4..];
        let Some(end) = after.find(" */") else { break };
        let name = &after[..end];
        let body = &after[end + 3..];
        let next = body.find("/*@ ").unwrap_or(body.len());
        out.push((name, &body[..next]));
        rest = &body[next..];
    }
    out
}

/// Whether `text` calls `name` (the name followed by `(`, not part of a longer name).
pub(crate) fn calls(text: &str, name: &str) -> bool {
    let pat = format!("{name}(");
    text.match_indices(&pat).any(|(i, _)| {
        i == 0 || {
            let c = text.as_bytes()[i - 1];
            !(c.is_ascii_alphanumeric() || c == b'_')
        }
    })
}

/// The C code of a T-norm: its `FZ_T_` enumerator, or a formula's `FZ_N_<i>` (see
/// [`formula_code`]).
fn tnorm(t: crate::model::AndOp) -> String {
    use fuzzy_kernel::TNorm::*;
    let t = match t {
        Norm::Named(t) => t,
        Norm::Function(i) => return formula_code(i),
    };
    String::from(match t {
        Min => "FZ_T_MIN",
        Product => "FZ_T_PRODUCT",
        BoundedDifference => "FZ_T_BOUNDED_DIFFERENCE",
        DrasticProduct => "FZ_T_DRASTIC_PRODUCT",
        EinsteinProduct => "FZ_T_EINSTEIN_PRODUCT",
        HamacherProduct => "FZ_T_HAMACHER_PRODUCT",
        NilpotentMin => "FZ_T_NILPOTENT_MIN",
    })
}

/// The C code of an S-norm: its `FZ_S_` enumerator, or a formula's `FZ_N_<i>` (see
/// [`formula_code`]).
fn snorm(s: crate::model::OrOp) -> String {
    use fuzzy_kernel::SNorm::*;
    let s = match s {
        Norm::Named(s) => s,
        Norm::Function(i) => return formula_code(i),
    };
    String::from(match s {
        Max => "FZ_S_MAX",
        ProbSum => "FZ_S_PROBSUM",
        BoundedSum => "FZ_S_BOUNDED_SUM",
        DrasticSum => "FZ_S_DRASTIC_SUM",
        EinsteinSum => "FZ_S_EINSTEIN_SUM",
        HamacherSum => "FZ_S_HAMACHER_SUM",
        NilpotentMax => "FZ_S_NILPOTENT_MAX",
        NormalizedSum => "FZ_S_NORMALIZED_SUM",
        Sum => "FZ_S_SUM",
    })
}

/// The first code of the formula norms: past every `FZ_T_` and `FZ_S_` enumerator, so a
/// formula is neither `FZ_T_MIN` nor `FZ_S_MAX` (nor any named norm) wherever the runtime
/// compares (the kernel's `named_t()`/`named_s()` being `None`).
const FORMULA_BASE: usize = 16;

/// The C code of the formula norm `i` of [`System::norms`]: `FZ_N_<i>`, an enumerator
/// `FORMULA_BASE + i` that `fz_tnorm` and `fz_snorm` send to `fz_norm_<i>`.
fn formula_code(i: usize) -> String {
    format!("FZ_N_{i}")
}

fn kind(k: fuzzy_kernel::Kind) -> &'static str {
    use fuzzy_kernel::Kind::*;
    match k {
        Centroid => "FZ_K_CENTROID",
        Bisector => "FZ_K_BISECTOR",
        Smallest => "FZ_K_SMALLEST",
        Largest => "FZ_K_LARGEST",
        Mean => "FZ_K_MEAN",
    }
}

/// The types and enumerators every general `.c` file starts with.
const TYPES: &str = "enum { FZ_T_MIN, FZ_T_PRODUCT, FZ_T_BOUNDED_DIFFERENCE, FZ_T_DRASTIC_PRODUCT, FZ_T_EINSTEIN_PRODUCT, FZ_T_HAMACHER_PRODUCT, FZ_T_NILPOTENT_MIN };
enum { FZ_S_MAX, FZ_S_PROBSUM, FZ_S_BOUNDED_SUM, FZ_S_DRASTIC_SUM, FZ_S_EINSTEIN_SUM, FZ_S_HAMACHER_SUM, FZ_S_NILPOTENT_MAX, FZ_S_NORMALIZED_SUM, FZ_S_SUM };
enum { FZ_K_CENTROID, FZ_K_BISECTOR, FZ_K_SMALLEST, FZ_K_LARGEST, FZ_K_MEAN };
enum { FZ_G_MIDPOINT, FZ_G_LINSPACE };
enum { FZ_A_FIRST, FZ_A_LAST, FZ_A_HIGHEST, FZ_A_LOWEST, FZ_A_PROPORTIONAL, FZ_A_THRESHOLD };
/* A term: its shape (FZ_MF_...), parameters in the kernel's order, and for `points` the
 * n (x, membership) pairs; for a function term (FZ_MF_FN) pts is what its formula reads
 * (the clipped inputs, then the earlier outputs' values) and n its number in fz_formula. */
typedef struct { int kind; fz_real p[4]; const fz_real *pts; int n; } fz_mf;
/* An implied set: the consequent term and its strength (kernel::ImpliedSet). */
typedef struct { int term; fz_real strength; } fz_set;
";

/// The C of `Mf::at` for one shape (parameters `p[0..4]`, input `x`), setting `v`.
fn at_case(name: &str) -> &'static str {
    match name {
        "Tri" => "v = fz_triangle(p[0], p[1], p[2], x);",
        "Trap" => "if (p[1] <= x && x <= p[2]) v = FZ_C(1);\n        else if (p[0] < x && x < p[1]) v = (x - p[0]) / (p[1] - p[0]);\n        else if (p[2] < x && x < p[3]) v = (p[3] - x) / (p[3] - p[2]);\n        else v = FZ_C(0);",
        "Gauss" => "v = fz_gauss(p[0], p[1], x);",
        "Bell" => "v = FZ_C(1) / (FZ_C(1) + FZ_POW(fz_abs((x - p[2]) / p[0]), FZ_C(2) * p[1]));",
        "Sig" => "v = fz_sigmoid(p[0], p[1], x);",
        "Gauss2" => "v = (x < p[0] ? fz_gauss(p[0], p[1], x) : FZ_C(1)) * (x > p[2] ? fz_gauss(p[2], p[3], x) : FZ_C(1));",
        "DSig" => "v = fz_abs(fz_sigmoid(p[0], p[1], x) - fz_sigmoid(p[2], p[3], x));",
        "PSig" => "v = fz_sigmoid(p[0], p[1], x) * fz_sigmoid(p[2], p[3], x);",
        "S" => "v = fz_s_shape(p[0], p[1], x);",
        "Z" => "v = fz_z_shape(p[0], p[1], x);",
        "Pi" => "v = fz_s_shape(p[0], p[1], x) * fz_z_shape(p[2], p[3], x);",
        "Ramp" => "v = fz_ramp(p[0], p[1], x);",
        "Rect" => "v = p[0] <= x && x <= p[1] ? FZ_C(1) : FZ_C(0);",
        "Binary" => "v = (p[1] > p[0] && x >= p[0]) || (p[1] < p[0] && x <= p[0]) ? FZ_C(1) : FZ_C(0);",
        "Cos" => "v = fz_abs(x - p[0]) <= FZ_C(0.5) * p[1] ? FZ_C(0.5) * (FZ_C(1) + FZ_COS(FZ_C(2) * FZ_PI * (x - p[0]) / p[1])) : FZ_C(0);",
        "Spike" => "v = FZ_EXP(-fz_abs(FZ_C(10) * (x - p[0]) / p[1]));",
        "Concave" => "if (p[0] <= p[1] && x < p[1]) v = (p[1] - p[0]) / (FZ_C(2) * p[1] - p[0] - x);\n        else if (p[0] > p[1] && x > p[1]) v = (p[0] - p[1]) / (p[0] - FZ_C(2) * p[1] + x);\n        else v = FZ_C(1);",
        "SemiEllipse" => "{\n            fz_real r = FZ_C(0.5) * (p[1] - p[0]), t = x - (p[0] + r);\n            v = p[0] <= x && x <= p[1] ? FZ_SQRT(r * r - t * t) / r : FZ_C(0);\n        }",
        "Arc" => "{\n            fz_real r = p[1] - p[0], t = x - p[1];\n            int on = (p[0] < p[1] && p[0] <= x && x <= p[1]) || (p[0] > p[1] && p[1] <= x && x <= p[0]);\n            if (on) v = FZ_SQRT(r * r - t * t) / fz_abs(r);\n            else if ((p[0] < p[1] && x > p[1]) || (p[0] > p[1] && x < p[1])) v = FZ_C(1);\n            else v = FZ_C(0);\n        }",
        "Pts" => "v = fz_points_at(m->pts, m->n, x);",
        "Single" => "v = x == p[0] ? FZ_C(1) : FZ_C(0);",
        "Fn" => "v = fz_formula(m->n, m->pts, x);",
        _ => "v = FZ_C(0);",
    }
}

/// The C of `Mf::linear_piece` for a piecewise-linear shape (setting `a`, `b` and
/// returning early for the constant pieces), `None` for the others.
fn piece_case(name: &str) -> Option<&'static str> {
    Some(match name {
        "Tri" => "if (p[0] < mid && mid < p[2]) {\n            if (mid <= p[1]) { a = (lo - p[0]) / (p[1] - p[0]); b = (hi - p[0]) / (p[1] - p[0]); }\n            else { a = (p[2] - lo) / (p[2] - p[1]); b = (p[2] - hi) / (p[2] - p[1]); }\n        }",
        "Trap" => "if (p[0] < mid && mid < p[3]) {\n            if (mid < p[1]) { a = (lo - p[0]) / (p[1] - p[0]); b = (hi - p[0]) / (p[1] - p[0]); }\n            else if (mid <= p[2]) { *f0 = FZ_C(1); *f1 = FZ_C(1); return; }\n            else { a = (p[3] - lo) / (p[3] - p[2]); b = (p[3] - hi) / (p[3] - p[2]); }\n        }",
        "Ramp" => "if ((p[0] < mid && mid < p[1]) || (p[1] < mid && mid < p[0])) { a = (lo - p[0]) / (p[1] - p[0]); b = (hi - p[0]) / (p[1] - p[0]); }\n        else if ((p[0] < p[1] && mid > p[1]) || (p[0] > p[1] && mid < p[1])) { *f0 = FZ_C(1); *f1 = FZ_C(1); return; }\n        else { *f0 = FZ_C(0); *f1 = FZ_C(0); return; }",
        "Rect" => "if (p[0] < mid && mid < p[1]) { *f0 = FZ_C(1); *f1 = FZ_C(1); return; }",
        "Binary" => "if ((p[1] > p[0] && mid > p[0]) || (p[1] < p[0] && mid < p[0])) { *f0 = FZ_C(1); *f1 = FZ_C(1); return; }",
        "Pts" => "fz_points_piece(m->pts, m->n, lo, hi, &a, &b);",
        _ => return None,
    })
}

/// The C of `Mf::special_points` for a piecewise-linear shape (`FZ_PUSH(y)`; `clip` is
/// set), `None` for the others.
fn special_case(name: &str) -> Option<&'static str> {
    Some(match name {
        "Tri" => "FZ_PUSH(p[0]); FZ_PUSH(p[1]); FZ_PUSH(p[2]);\n        if (clip) {\n            if (p[1] > p[0]) FZ_PUSH(p[0] + w * (p[1] - p[0]));\n            if (p[2] > p[1]) FZ_PUSH(p[2] - w * (p[2] - p[1]));\n        }",
        "Trap" => "FZ_PUSH(p[0]); FZ_PUSH(p[1]); FZ_PUSH(p[2]); FZ_PUSH(p[3]);\n        if (clip) {\n            if (p[1] > p[0]) FZ_PUSH(p[0] + w * (p[1] - p[0]));\n            if (p[3] > p[2]) FZ_PUSH(p[3] - w * (p[3] - p[2]));\n        }",
        "Ramp" => "FZ_PUSH(p[0]); FZ_PUSH(p[1]);\n        if (clip) FZ_PUSH(p[0] + w * (p[1] - p[0]));",
        "Rect" => "FZ_PUSH(p[0]); FZ_PUSH(p[1]);",
        "Binary" => "FZ_PUSH(p[0]);",
        "Pts" => "{\n            int i;\n            for (i = 0; i < m->n; i++) FZ_PUSH(m->pts[2 * i]);\n            if (clip) {\n                for (i = 0; i + 1 < m->n; i++) {\n                    fz_real x0 = m->pts[2 * i], y0 = m->pts[2 * i + 1], x1 = m->pts[2 * i + 2], y1 = m->pts[2 * i + 3];\n                    if (x0 < x1 && ((y0 < w && y1 > w) || (y0 > w && y1 < w))) FZ_PUSH(x0 + (w - y0) / (y1 - y0) * (x1 - x0));\n                }\n            }\n        }",
        "Gauss" => "FZ_PUSH(p[0]); FZ_PUSH(p[0] - p[1]); FZ_PUSH(p[0] + p[1]);\n        if (clip) {\n            fz_real t = p[1] * FZ_SQRT(-FZ_C(2) * FZ_LOG(w));\n            FZ_PUSH(p[0] - t);\n            FZ_PUSH(p[0] + t);\n        }",
        "Bell" => "FZ_PUSH(p[2]); FZ_PUSH(p[2] - p[0]); FZ_PUSH(p[2] + p[0]);\n        if (clip) {\n            fz_real t = p[0] * FZ_POW(FZ_C(1) / w - FZ_C(1), FZ_C(1) / (FZ_C(2) * p[1]));\n            FZ_PUSH(p[2] - t);\n            FZ_PUSH(p[2] + t);\n        }",
        "Sig" => "FZ_PUSH(p[1]);\n        if (p[0] != FZ_C(0)) {\n            FZ_PUSH(p[1] - FZ_C(2) / p[0]);\n            FZ_PUSH(p[1] + FZ_C(2) / p[0]);\n            if (clip) FZ_PUSH(p[1] - FZ_LOG(FZ_C(1) / w - FZ_C(1)) / p[0]);\n        }",
        "Gauss2" => "FZ_PUSH(p[0]); FZ_PUSH(p[2]); FZ_PUSH(p[0] - p[1]); FZ_PUSH(p[2] + p[3]);\n        if (clip) {\n            fz_real t = FZ_SQRT(-FZ_C(2) * FZ_LOG(w));\n            FZ_PUSH(p[0] - p[1] * t);\n            FZ_PUSH(p[2] + p[3] * t);\n        }",
        "DSig" => "FZ_PUSH(p[1]);\n        if (p[0] != FZ_C(0)) { FZ_PUSH(p[1] - FZ_C(2) / p[0]); FZ_PUSH(p[1] + FZ_C(2) / p[0]); }\n        FZ_PUSH(p[3]);\n        if (p[2] != FZ_C(0)) { FZ_PUSH(p[3] - FZ_C(2) / p[2]); FZ_PUSH(p[3] + FZ_C(2) / p[2]); }\n        if (p[0] != p[2]) FZ_PUSH((p[0] * p[1] - p[2] * p[3]) / (p[0] - p[2]));",
        "PSig" => "FZ_PUSH(p[1]);\n        if (p[0] != FZ_C(0)) { FZ_PUSH(p[1] - FZ_C(2) / p[0]); FZ_PUSH(p[1] + FZ_C(2) / p[0]); }\n        FZ_PUSH(p[3]);\n        if (p[2] != FZ_C(0)) { FZ_PUSH(p[3] - FZ_C(2) / p[2]); FZ_PUSH(p[3] + FZ_C(2) / p[2]); }",
        "S" => "fz_spline_points(p[0], p[1], 0, clip, w, out, cap, n);",
        "Z" => "fz_spline_points(p[0], p[1], 1, clip, w, out, cap, n);",
        "Pi" => "fz_spline_points(p[0], p[1], 0, clip, w, out, cap, n);\n        fz_spline_points(p[2], p[3], 1, clip, w, out, cap, n);",
        "Cos" => "FZ_PUSH(p[0]); FZ_PUSH(p[0] - FZ_C(0.5) * p[1]); FZ_PUSH(p[0] + FZ_C(0.5) * p[1]);\n        if (clip) {\n            fz_real t = p[1] * FZ_ACOS(FZ_C(2) * w - FZ_C(1)) / (FZ_C(2) * FZ_PI);\n            FZ_PUSH(p[0] - t);\n            FZ_PUSH(p[0] + t);\n        }",
        "Spike" => "{\n            fz_real tenth = p[1] / FZ_C(10);\n            FZ_PUSH(p[0]); FZ_PUSH(p[0] - tenth); FZ_PUSH(p[0] + tenth);\n            if (clip) {\n                fz_real t = -FZ_LOG(w) * tenth;\n                FZ_PUSH(p[0] - t);\n                FZ_PUSH(p[0] + t);\n            }\n        }",
        "Concave" => "FZ_PUSH(p[1]); FZ_PUSH(p[0]); FZ_PUSH(FZ_C(2) * p[0] - p[1]);\n        if (clip) FZ_PUSH(FZ_C(2) * p[1] - p[0] - (p[1] - p[0]) / w);",
        "SemiEllipse" => "{\n            fz_real r = FZ_C(0.5) * (p[1] - p[0]);\n            FZ_PUSH(p[0]); FZ_PUSH(p[0] + r); FZ_PUSH(p[1]);\n            if (clip) {\n                fz_real t = r * FZ_SQRT(FZ_C(1) - w * w);\n                FZ_PUSH(p[0] + r - t);\n                FZ_PUSH(p[0] + r + t);\n            }\n        }",
        "Arc" => "FZ_PUSH(p[0]); FZ_PUSH(p[1]);\n        if (clip) FZ_PUSH(p[1] - (p[1] - p[0]) * FZ_SQRT(FZ_C(1) - w * w));",
        "Single" => "FZ_PUSH(p[0]);",
        _ => return None,
    })
}

/// The C of `Mf::tsukamoto` for a monotone shape (returning), `None` for the others.
fn tsukamoto_case(name: &str) -> Option<&'static str> {
    Some(match name {
        "Ramp" => "return p[0] + (p[1] - p[0]) * w;",
        "Sig" => "return p[1] + FZ_LOG(FZ_C(1) / w - FZ_C(1)) / -p[0];",
        "S" => "if (w <= FZ_C(0.5)) return p[0] + (p[1] - p[0]) * FZ_SQRT(w / FZ_C(2));\n        return p[1] - (p[1] - p[0]) * FZ_SQRT((FZ_C(1) - w) / FZ_C(2));",
        "Z" => "if (w <= FZ_C(0.5)) return p[1] - (p[1] - p[0]) * FZ_SQRT(w / FZ_C(2));\n        return p[0] + (p[1] - p[0]) * FZ_SQRT((FZ_C(1) - w) / FZ_C(2));",
        "Concave" => "return (p[0] - p[1]) / w + FZ_C(2) * p[1] - p[0];",
        "Arc" => "{\n            fz_real r = p[1] - p[0], root = FZ_SQRT(r * r - (w * r) * (w * r));\n            return p[0] < p[1] ? p[1] - root : p[1] + root;\n        }",
        _ => return None,
    })
}

fn mf_enum(name: &str) -> String {
    format!("FZ_MF_{}", name.to_uppercase())
}

/// The shapes' enumerator (every shape of the kernel, in the order of `Mf`).
const SHAPES: &[&str] = &[
    "Tri",
    "Trap",
    "Gauss",
    "Bell",
    "Sig",
    "Gauss2",
    "DSig",
    "PSig",
    "S",
    "Z",
    "Pi",
    "Ramp",
    "Rect",
    "Binary",
    "Cos",
    "Spike",
    "Concave",
    "SemiEllipse",
    "Arc",
    "Pts",
    "Single",
    "Fn",
    "None",
];

/// `fz_formula` over the membership formulas `formulas` (in their numbering), then
/// `fz_mf_at`, `fz_mf_piece`, `fz_mf_special`, `fz_mf_tsukamoto` over the shapes `used`, as
/// runtime sections.
fn mf_functions(used: &BTreeSet<&'static str>, formulas: &[String]) -> [(&'static str, String); 5] {
    let mut s = String::new();
    s.push_str("/* The function terms' formulas as membership functions of x (Mf::Fn): c holds the clipped\n * inputs, then the earlier outputs' values; NaN becomes 0 (Mf::at). */\nstatic fz_real fz_formula(int k, const fz_real *c, fz_real x)\n{\n    fz_real v;\n    (void)c;\n    (void)x;\n    switch (k) {\n");
    for (k, f) in formulas.iter().enumerate() {
        let _ = writeln!(s, "    case {k}:\n        v = {f};\n        break;");
    }
    s.push_str("    default:\n        v = FZ_C(0);\n        break;\n    }\n    return v != v ? FZ_C(0) : v;\n}\n");
    let formula = std::mem::take(&mut s);
    s.push_str("/* Membership of x (Mf::at; NaN becomes 0). */\nstatic fz_real fz_mf_at(const fz_mf *m, fz_real x)\n{\n    const fz_real *p = m->p;\n    fz_real v;\n    (void)p;\n    (void)x;\n    switch (m->kind) {\n");
    for n in used {
        let _ = writeln!(s, "    case {}:\n        {}\n        break;", mf_enum(n), at_case(n));
    }
    s.push_str("    default:\n        v = FZ_C(0);\n        break;\n    }\n    return v != v ? FZ_C(0) : v;\n}\n");
    let at = std::mem::take(&mut s);
    let pieces: Vec<(&str, &str)> = used.iter().filter_map(|n| Some((*n, piece_case(n)?))).collect();
    s.push_str("/* The values just right of lo and just left of hi on the straight piece over (lo, hi)\n * (Mf::linear_piece), clamped into [0, 1]. */\nstatic void fz_mf_piece(const fz_mf *m, fz_real lo, fz_real hi, fz_real *f0, fz_real *f1)\n{\n    const fz_real *p = m->p;\n    fz_real mid = FZ_C(0.5) * (lo + hi), a = FZ_C(0), b = FZ_C(0);\n    (void)p;\n    (void)mid;\n    switch (m->kind) {\n");
    for (n, c) in &pieces {
        let _ = writeln!(s, "    case {}:\n        {c}\n        break;", mf_enum(n));
    }
    s.push_str("    default:\n        break;\n    }\n    *f0 = fz_clamp01(a);\n    *f1 = fz_clamp01(b);\n}\n");
    let piece = std::mem::take(&mut s);
    s.push_str("/* Push the special points of the implied set T(w, m) (Mf::special_points). */\nstatic void fz_mf_special(const fz_mf *m, int imp, fz_real w, fz_real *out, int cap, int *n)\n{\n    const fz_real *p = m->p;\n    int clip = imp == FZ_T_MIN && w < FZ_C(1) && w > FZ_C(0);\n    (void)p;\n    (void)clip;\n    (void)out;\n    (void)cap;\n    (void)n;\n#define FZ_PUSH(y) fz_push(out, cap, n, (y))\n    switch (m->kind) {\n");
    for n in used {
        if let Some(c) = special_case(n) {
            let _ = writeln!(s, "    case {}:\n        {c}\n        break;", mf_enum(n));
        }
    }
    s.push_str("    default:\n        break;\n    }\n#undef FZ_PUSH\n}\n");
    let special = std::mem::take(&mut s);
    s.push_str("/* Where a monotone term reaches membership w (Mf::tsukamoto); NaN for the others. */\nstatic fz_real fz_mf_tsukamoto(const fz_mf *m, fz_real w)\n{\n    const fz_real *p = m->p;\n    switch (m->kind) {\n");
    for n in used {
        if let Some(c) = tsukamoto_case(n) {
            let _ = writeln!(s, "    case {}:\n        {c}", mf_enum(n));
        }
    }
    s.push_str("    default:\n        (void)p;\n        (void)w;\n        return FZ_C(0) / FZ_C(0);\n    }\n}\n");
    [
        ("fz_formula", formula),
        ("fz_mf_at", at),
        ("fz_mf_piece", piece),
        ("fz_mf_special", special),
        ("fz_mf_tsukamoto", s),
    ]
}

/// Whether `sys` keeps state between inferences (an output with `lock_previous`): the C API
/// then has `S_state`, `S_init` and `S_step` besides `S_infer`.
pub(crate) fn has_state(sys: &System) -> bool {
    sys.outputs.iter().any(|o| o.ops.lock_previous)
}

/// Whether output `out`'s value is settled after its core function (`lock_previous`,
/// `lock_range`): the core function then returns NaN for "no value".
fn settled(out: &Output) -> bool {
    out.ops.lock_previous || out.ops.lock_range
}

/// What an output's core function returns where the output takes its default: the default,
/// or NaN (no value) for a [`settled`] output (as `codegen::general::core_default`).
fn core_default(out: &Output, number: Number) -> String {
    lit(if settled(out) { f64::NAN } else { out.default }, number)
}

/// The lines settling a [`settled`] output from its core `value` (NaN: no value), as the
/// interpreter's `settle`: the previous value (`lock_previous`, unless NaN), else the
/// default; then `lock_range` clips to the universe (NaN stays NaN); the state keeps it.
fn settle(out: &Output, value: &str, number: Number, indent: &str) -> String {
    let l = |x: f64| lit(x, number);
    let name = &out.var.name;
    let mut s = format!("{indent}v = {value};\n");
    if out.ops.lock_previous {
        let _ = writeln!(
            s,
            "{indent}if (v != v) v = fz_s->{name} == fz_s->{name} ? fz_s->{name} : {};",
            l(out.default)
        );
    } else {
        let _ = writeln!(s, "{indent}if (v != v) v = {};", l(out.default));
    }
    if out.ops.lock_range {
        let (lo, hi) = (l(out.var.universe.lo), l(out.var.universe.hi));
        let _ = writeln!(s, "{indent}v = v < {lo} ? {lo} : (v > {hi} ? {hi} : v);");
    }
    if out.ops.lock_previous {
        let _ = writeln!(s, "{indent}fz_s->{name} = v;");
    }
    let _ = writeln!(s, "{indent}fz_out->{name} = v;");
    s
}

/// Refuse the constructs the C general path does not have yet: none at the moment (every
/// construct of a checked system is emitted); the place for a new construct's refusal
/// ([`EmitCError::Construct`]).
fn check(_sys: &System, _number: Number) -> Result<(), EmitCError> {
    Ok(())
}

/// `(rule, term, hedges)` of every consequent on output `o`, in rule order.
fn consequents(sys: &System, o: usize) -> Vec<(usize, usize, Hedges)> {
    let nt = sys.outputs[o].var.terms.len();
    let mut v = Vec::new();
    for (r, rule) in sys.rules.iter().enumerate() {
        for c in &rule.consequents {
            if c.output == o && c.term < nt {
                v.push((r, c.term, c.hedges));
            }
        }
    }
    v
}

fn hedge(h: fuzzy_kernel::Hedge, x: String) -> String {
    use fuzzy_kernel::Hedge::*;
    match h {
        Not => format!("(FZ_C(1) - {x})"),
        Very => format!("fz_h_very({x})"),
        Somewhat => format!("fz_h_somewhat({x})"),
        Extremely => format!("fz_h_extremely({x})"),
        Seldom => format!("fz_h_seldom({x})"),
    }
}

/// The call of the runtime's `fz_activate` (the kernel's `activate`) on the strengths and
/// choices of `rules`, one line.
fn activate_call(rules: std::ops::Range<usize>, act: Activation, number: Number) -> String {
    let (m, k, cmp, t) = match act {
        Activation::First { n, threshold } => ("FZ_A_FIRST", n, 0, threshold),
        Activation::Last { n, threshold } => ("FZ_A_LAST", n, 0, threshold),
        Activation::Highest { n } => ("FZ_A_HIGHEST", n, 0, 0.0),
        Activation::Lowest { n } => ("FZ_A_LOWEST", n, 0, 0.0),
        Activation::Proportional => ("FZ_A_PROPORTIONAL", 0, 0, 0.0),
        Activation::Threshold { op, threshold } => {
            let c = match op {
                Comparator::Less => 0,
                Comparator::LessEqual => 1,
                Comparator::Equal => 2,
                Comparator::NotEqual => 3,
                Comparator::GreaterEqual => 4,
                Comparator::Greater => 5,
            };
            ("FZ_A_THRESHOLD", 0, c, threshold)
        }
        Activation::General => ("FZ_A_THRESHOLD", 0, 0, 0.0),
    };
    let (lo, len) = (rules.start, rules.len());
    let (w, on) = if lo == 0 {
        ("fz_f.w".to_string(), "fz_f.on".to_string())
    } else {
        (format!("fz_f.w + {lo}"), format!("fz_f.on + {lo}"))
    };
    format!(
        "    fz_activate({m}, {k}u, {cmp}, {}, {w}, {on}, {len});\n",
        lit(t, number)
    )
}

/// The antecedent as a C expression, folding as the interpreter does.
/// `norms`: the AND and OR of the rule's block ([`System::rule_norms`]).
fn antecedent(sys: &System, a: &Antecedent, norms: (AndOp, OrOp)) -> String {
    match a {
        Antecedent::Is { input, term } => {
            if sys.inputs.get(*input).is_some_and(|v| *term < v.terms.len()) {
                format!("mu_{input}_{term}")
            } else {
                "FZ_C(0)".into()
            }
        }
        Antecedent::Output { output, term } => {
            if sys.outputs.get(*output).is_some_and(|o| *term < o.var.terms.len()) {
                format!("deg_{output}_{term}")
            } else {
                "FZ_C(0)".into()
            }
        }
        Antecedent::Not(a) => format!("(FZ_C(1) - {})", antecedent(sys, a, norms)),
        Antecedent::Hedge(h, a) => hedge(*h, antecedent(sys, a, norms)),
        Antecedent::HedgeFunction(h, a) => format!("{}({})", hedge_fn(*h), antecedent(sys, a, norms)),
        Antecedent::Any { .. } => "FZ_C(1)".into(),
        Antecedent::And(list) => fold(
            list.iter().map(|p| antecedent(sys, p, norms)),
            &norm_call(norms.0, tnorm, "fz_tnorm"),
            "FZ_C(1)",
        ),
        Antecedent::Or(list) => fold(
            list.iter().map(|p| antecedent(sys, p, norms)),
            &norm_call(norms.1, snorm, "fz_snorm"),
            "FZ_C(0)",
        ),
    }
}

/// The start of a call of norm `n` on two values: `fz_tnorm(FZ_T_..., ` (`runtime` with
/// the enumerator `code` gives) for a named norm, the formula's own `fz_norm_<i>(`.
fn norm_call<N>(n: Norm<N>, code: fn(Norm<N>) -> String, runtime: &str) -> String {
    match n {
        Norm::Function(i) => format!("{}(", norm_fn(i)),
        named => format!("{runtime}({}, ", code(named)),
    }
}

/// The C function of the formula norm `i` of [`System::norms`].
fn norm_fn(i: usize) -> String {
    format!("fz_norm_{i}")
}

/// The C function of the expression hedge `h` of [`System::hedges`].
fn hedge_fn(h: usize) -> String {
    format!("fz_hedge_{h}")
}

fn fold(parts: impl Iterator<Item = String>, call: &str, empty: &str) -> String {
    let mut acc: Option<String> = None;
    for p in parts {
        acc = Some(match acc {
            None => p,
            Some(a) => format!("{call}{a}, {p})"),
        });
    }
    acc.unwrap_or_else(|| empty.to_string())
}

fn collect_tests(a: &Antecedent, out: &mut BTreeSet<(usize, usize)>) {
    match a {
        Antecedent::Is { input, term } => {
            out.insert((*input, *term));
        }
        Antecedent::Not(a) | Antecedent::Hedge(_, a) | Antecedent::HedgeFunction(_, a) => collect_tests(a, out),
        Antecedent::And(l) | Antecedent::Or(l) => l.iter().for_each(|a| collect_tests(a, out)),
        Antecedent::Output { .. } | Antecedent::Any { .. } => {}
    }
}

/// `f->w[r]` under the consequent's hedges (the last written first), 0 when a gated
/// activation method did not choose the rule (the interpreter's `hedged`); an expression
/// hedge is its `fz_hedge_<h>` function. `f` is how the fired rules are reached: `f->` in
/// an output's function, `fz_f.` where the rules fire.
fn hedged_strength(f: &str, r: usize, hedges: &Hedges, gated: bool) -> String {
    let h = hedges
        .as_slice()
        .iter()
        .rev()
        .fold(format!("{f}w[{r}]"), |x, &h| match h {
            HedgeOp::Named(h) => hedge(h, x),
            HedgeOp::Function(i) => format!("{}({x})", hedge_fn(i)),
        });
    if gated && !hedges.is_empty() {
        format!("({f}on[{r}] ? {h} : FZ_C(0))")
    } else {
        h
    }
}

/// The membership formulas of a system's function terms (`fz_formula`'s cases), each a C
/// expression over `c` (the clipped inputs, then the earlier outputs) and `x`.
struct Formulas {
    list: Vec<String>,
    n_in: usize,
    number: Number,
}

impl Formulas {
    /// The number of `formula` as a membership function reading the first `outputs`
    /// outputs: in `double` (the interpreter's `Formula::eval`), for `f32` from the widened
    /// values, then rounded (as `fuzzy!` does).
    fn add(&mut self, formula: &crate::shapes::Formula, outputs: usize) -> usize {
        let vars = (0..self.n_in)
            .map(|i| format!("c[{i}]"))
            .chain(["x".to_string()])
            .chain((0..outputs).map(|j| format!("c[{}]", self.n_in + j)));
        self.list.push(formula_c(&formula.expr, vars, self.number));
        self.list.len() - 1
    }
}

/// `expr` as a C expression of type `fz_real`, `(fz_real)(...)`, over `vars` (C expressions
/// of type `fz_real`, in the order of [`crate::expr::Expr::eval`]'s variables), written by
/// [`crate::expr::Expr::c`]: in `double` (the interpreter's `Expr::eval`), for `f32` from
/// the widened values, then rounded (as `fuzzy!` does).
fn formula_c(expr: &crate::expr::Expr, vars: impl IntoIterator<Item = String>, number: Number) -> String {
    let vars: Vec<String> = vars
        .into_iter()
        .map(|v| match number {
            Number::F32 => format!("(double){v}"),
            _ => v,
        })
        .collect();
    format!("(fz_real){}", expr.c(&vars))
}

/// Where `fz_tnorm` and `fz_snorm` (in `runtime.c`) get a case per formula norm.
const FORMULA_CASES: &str = "    /*= the formula norms' cases =*/\n";

/// The formulas of `sys` as runtime sections: `fz_norm_<i>(a, b)` per formula norm and
/// `fz_hedge_<h>(x)` per expression hedge, each the formula's value as written (never
/// clipped; NaN and values outside [0, 1] flow on, as the interpreter's `NormFormula` and
/// fuzzylite's `NormFunction`, `HedgeFunction` give them), computed as [`formula_c`] does.
/// A section is written only where the code calls it.
fn formula_fns(sys: &System, number: Number) -> Vec<(String, String)> {
    // The formula as written, safe inside a C comment.
    let text = |f: &NormFormula| f.text.replace("*/", "* /");
    let mut out = Vec::new();
    for (i, f) in sys.norms.iter().enumerate() {
        let body = formula_c(&f.expr, ["a".to_string(), "b".to_string()], number);
        out.push((
            norm_fn(i),
            format!(
                "/* The norm `function(\"{}\")` (fuzzylite's NormFunction), not clipped. */\nstatic fz_real {}(fz_real a, fz_real b)\n{{\n    (void)a;\n    (void)b;\n    return {body};\n}}\n",
                text(f),
                norm_fn(i)
            ),
        ));
    }
    for (h, f) in sys.hedges.iter().enumerate() {
        let body = formula_c(&f.expr, ["x".to_string()], number);
        out.push((
            hedge_fn(h),
            format!(
                "/* The hedge `{}` = function(\"{}\") (fuzzylite's HedgeFunction), not clipped. */\nstatic fz_real {}(fz_real x)\n{{\n    (void)x;\n    return {body};\n}}\n",
                f.name,
                text(f),
                hedge_fn(h)
            ),
        ));
    }
    out
}

/// `stext`, a runtime section, with `fz_tnorm`'s and `fz_snorm`'s [`FORMULA_CASES`] line
/// replaced by a case per formula norm of `sys` (none without formulas).
fn with_formula_cases(sys: &System, stext: &str) -> String {
    let cases: String = (0..sys.norms.len())
        .map(|i| format!("    case {}: return {}(a, b);\n", formula_code(i), norm_fn(i)))
        .collect();
    stext.replace(FORMULA_CASES, &cases)
}

/// A table of terms as `fz_mf` initialisers (the `points` arrays it refers to go to
/// `tables`): `static const`, or with `fns` (the formulas and how many outputs they may
/// read) and a function term among `terms`, a local of the output's function whose
/// function terms read `f->x` (the table is then returned for the function's body).
fn term_table(
    name: &str,
    terms: &[Term],
    number: Number,
    used: &mut BTreeSet<&'static str>,
    fns: Option<(&mut Formulas, usize)>,
    tables: &mut String,
) -> (String, bool) {
    let l = |x: f64| lit(x, number);
    let local = fns.is_some() && terms.iter().any(|t| t.shape.is_function_membership());
    let mut fns = fns;
    let mut items = Vec::new();
    for (k, t) in terms.iter().enumerate() {
        if let (
            Shape::Function {
                formula,
                membership: true,
            },
            Some((f, outputs)),
        ) = (&t.shape, fns.as_mut())
        {
            used.insert("Fn");
            let i = f.add(formula, *outputs);
            items.push(format!(
                "        {{{}, {{{z}, {z}, {z}, {z}}}, f->x, {i}}} /* {} */",
                mf_enum("Fn"),
                t.name,
                z = l(0.0)
            ));
            continue;
        }
        let m = t.shape.to_mf();
        let (kind, params, n) = m.parts();
        let shape = SHAPES.iter().copied().find(|s| *s == kind).unwrap_or("None");
        used.insert(shape);
        let ps: Vec<String> = (0..4).map(|i| if i < n { l(params[i]) } else { l(0.0) }).collect();
        let (pts, np) = match m {
            fuzzy_kernel::Mf::Pts(points) if !points.is_empty() => {
                let v: Vec<String> = points.iter().flat_map(|&(x, y)| [l(x), l(y)]).collect();
                let _ = writeln!(
                    tables,
                    "static const fz_real {name}_PTS_{k}[{}] = {{{}}};",
                    v.len(),
                    v.join(", ")
                );
                (format!("{name}_PTS_{k}"), points.len())
            }
            _ => ("0".to_string(), 0),
        };
        items.push(format!(
            "{}{{{}, {{{}}}, {pts}, {np}}} /* {} */",
            if local { "        " } else { "    " },
            mf_enum(shape),
            ps.join(", "),
            t.name
        ));
    }
    let items = if items.is_empty() {
        format!("    {{FZ_MF_NONE, {{{z}, {z}, {z}, {z}}}, 0, 0}}", z = l(0.0))
    } else {
        items.join(",\n")
    };
    let n = terms.len().max(1);
    if local {
        (format!("    const fz_mf {name}[{n}] = {{\n{items}\n    }};\n"), true)
    } else {
        (format!("static const fz_mf {name}[{n}] = {{\n{items}\n}};\n"), false)
    }
}

/// The C source of a system on the general path, in `double` or `float`.
pub(crate) fn source(sys: &System, number: Number) -> Result<String, EmitCError> {
    check(sys, number)?;
    let ty = number.c_type();
    let sfx = number.suffix();
    let name = &sys.name;
    let l = |x: f64| lit(x, number);
    let n = sys.inputs.len();
    let nr = sys.rules.len();
    let gated = sys.gated();
    let mut used_shapes = BTreeSet::new();
    let mut tables = String::new();
    let mut tests = BTreeSet::new();
    for r in &sys.rules {
        collect_tests(&r.antecedent, &mut tests);
    }
    for v in &sys.inputs {
        let names: Vec<&str> = v.terms.iter().map(|t| t.name.as_str()).collect();
        let _ = writeln!(tables, "/* The terms of `{}` ({}). */", v.name, names.join(", "));
        let (decl, _) = term_table(
            &format!("IN_{}_TERMS", v.name),
            &v.terms,
            number,
            &mut used_shapes,
            None,
            &mut tables,
        );
        tables.push_str(&decl);
    }
    let mut formulas = Formulas {
        list: Vec::new(),
        n_in: n,
        number,
    };

    // What the outputs need: the clipped inputs, every rule's strength (and choice).
    let mut fire = String::new();
    for (i, v) in sys.inputs.iter().enumerate() {
        let (lo, hi, a) = (l(v.universe.lo), l(v.universe.hi), &v.name);
        let _ = writeln!(fire, "    fz_f.x[{i}] = {a} < {lo} ? {lo} : ({a} > {hi} ? {hi} : {a});");
    }
    for &(i, t) in &tests {
        let Some(v) = sys.inputs.get(i) else { continue };
        if let Some(Shape::Function { formula, .. }) = v.terms.get(t).map(|t| &t.shape) {
            // A membership function of the input's value over every clipped input.
            let k = formulas.add(formula, 0);
            let _ = writeln!(
                fire,
                "    const fz_real mu_{i}_{t} = fz_formula({k}, fz_f.x, fz_f.x[{i}]);"
            );
        } else if t < v.terms.len() {
            let _ = writeln!(
                fire,
                "    const fz_real mu_{i}_{t} = fz_mf_at(&IN_{}_TERMS[{t}], fz_f.x[{i}]);",
                v.name
            );
        }
    }
    if gated {
        // Each block's activation method on its rules (the rules of the others fire); a
        // system whose blocks all activate in general has no choices (`fz_fired::on`).
        for r in 0..nr {
            let _ = writeln!(fire, "    fz_f.on[{r}] = 1;");
        }
    }
    if sys.reads_outputs() {
        // A chained system: the rules in `rule_order` (those concluding an output before
        // those reading it), each preceded by the activation degrees it reads, folded with
        // kernel::accumulate from 0 over the concluding rules in rule order. A gated block's
        // method applies after its last rule, so the rules after read the degrees it leaves
        // (fuzzylite's block order, `System::activation_points`).
        for r in 0..nr {
            let _ = writeln!(fire, "    fz_f.w[{r}] = FZ_C(0);");
        }
        let points = sys.activation_points();
        let mut done = BTreeSet::new();
        for r in sys.rule_order() {
            for (o, t) in sys.rules[r].antecedent.output_reads() {
                if t >= sys.outputs.get(o).map_or(0, |out| out.var.terms.len()) || !done.insert((o, t)) {
                    continue;
                }
                let agg = snorm(sys.output_ops(o).aggregation);
                // The conclusions' hedged strengths (`System::conclusions_of`), as the
                // interpreter's read folds them.
                let acc = sys
                    .conclusions_of(o, t)
                    .into_iter()
                    .fold("FZ_C(0)".to_string(), |acc, (q, h)| {
                        format!(
                            "fz_accumulate({agg}, {acc}, {})",
                            hedged_strength("fz_f.", q, &h, gated)
                        )
                    });
                let _ = writeln!(fire, "    const fz_real deg_{o}_{t} = {acc};");
            }
            let a = antecedent(sys, &sys.rules[r].antecedent, sys.rule_norms(r));
            let _ = writeln!(fire, "    fz_f.w[{r}] = {a} * {};", l(sys.rules[r].weight));
            for (_, rules, act) in points.iter().filter(|p| p.0 == r) {
                fire.push_str(&activate_call(rules.clone(), *act, number));
            }
        }
    } else {
        for (r, rule) in sys.rules.iter().enumerate() {
            let a = antecedent(sys, &rule.antecedent, sys.rule_norms(r));
            let _ = writeln!(fire, "    fz_f.w[{r}] = {a} * {};", l(rule.weight));
        }
        for (rules, act) in sys.activations().into_iter().filter(|(_, a)| *a != Activation::General) {
            fire.push_str(&activate_call(rules, act, number));
        }
    }

    let mut body = String::new();
    for (o, out) in sys.outputs.iter().enumerate() {
        output(
            sys,
            o,
            out,
            number,
            &mut used_shapes,
            &mut formulas,
            &mut tables,
            &mut body,
        );
    }

    let mut code = String::new();
    code.push_str("/* What the outputs need from the inputs. */\ntypedef struct {\n");
    if sys.formulas_read_outputs() {
        // Outputs are computed in declaration order, each settled before a later formula
        // reads it (the interpreter's order).
        let _ = writeln!(
            code,
            "    fz_real x[{}]; /* the clipped inputs, then each output's settled value */",
            n + sys.outputs.len()
        );
    } else {
        let _ = writeln!(code, "    fz_real x[{}]; /* the clipped inputs */", n.max(1));
    }
    let _ = writeln!(
        code,
        "    fz_real w[{}]; /* every rule's firing strength, weight included, in rule order */",
        nr.max(1)
    );
    if gated {
        let _ = writeln!(
            code,
            "    unsigned char on[{}]; /* whether the activation method chose each rule */",
            nr.max(1)
        );
    }
    code.push_str("} fz_fired;\n\n");
    code.push_str(&body);
    // Every input's parameter, each followed by ", ".
    let params: String = sys.inputs.iter().map(|v| format!("{ty} {}, ", v.name)).collect();
    let state = has_state(sys);
    if state {
        let _ = writeln!(code, "void {name}_init{sfx}({name}_state{sfx} *fz_s)\n{{");
        for o in sys.outputs.iter().filter(|o| o.ops.lock_previous) {
            let _ = writeln!(code, "    fz_s->{} = {};", o.var.name, l(f64::NAN));
        }
        code.push_str("}\n\n");
        let _ = writeln!(
            code,
            "void {name}_step{sfx}({name}_state{sfx} *fz_s, {params}{name}_output{sfx} *fz_out)\n{{"
        );
    } else {
        let _ = writeln!(code, "void {name}_infer{sfx}({params}{name}_output{sfx} *fz_out)\n{{");
    }
    code.push_str("    fz_fired fz_f;\n");
    if sys.outputs.iter().any(settled) {
        code.push_str("    fz_real v;\n");
    }
    let nan: Vec<String> = sys.inputs.iter().map(|v| format!("{0} != {0}", v.name)).collect();
    if !nan.is_empty() {
        let _ = writeln!(code, "    if ({}) {{", nan.join(" || "));
        for o in &sys.outputs {
            if settled(o) {
                code.push_str(&settle(o, &l(f64::NAN), number, "        "));
            } else {
                let _ = writeln!(code, "        fz_out->{} = {};", o.var.name, l(o.default));
            }
        }
        code.push_str("        return;\n    }\n");
    }
    if n == 0 {
        code.push_str("    fz_f.x[0] = FZ_C(0);\n");
    }
    if nr == 0 {
        code.push_str("    fz_f.w[0] = FZ_C(0);\n");
    }
    code.push_str(&fire);
    let read: BTreeSet<usize> = (0..sys.outputs.len()).flat_map(|o| sys.formula_reads(o)).collect();
    for (j, o) in sys.outputs.iter().enumerate() {
        if settled(o) {
            code.push_str(&settle(o, &format!("out_{}(&fz_f)", o.var.name), number, "    "));
        } else {
            let _ = writeln!(code, "    fz_out->{0} = out_{0}(&fz_f);", o.var.name);
        }
        if read.contains(&j) {
            let _ = writeln!(code, "    fz_f.x[{}] = fz_out->{};", n + j, o.var.name);
        }
    }
    code.push_str("}\n");
    if state {
        let args: Vec<&str> = sys.inputs.iter().map(|v| v.name.as_str()).collect();
        let _ = writeln!(
            code,
            "\nvoid {name}_infer{sfx}({params}{name}_output{sfx} *fz_out)\n{{\n    {name}_state{sfx} fz_s;\n    {name}_init{sfx}(&fz_s);\n    {name}_step{sfx}(&fz_s, {}fz_out);\n}}",
            args.iter().map(|a| format!("{a}, ")).collect::<String>()
        );
    }

    // The runtime sections the code needs, in the file's order (the shape functions
    // written for this system go before the defuzzifiers that call them).
    // The formula norms and hedges first: `fz_tnorm`, `fz_snorm` and the rules call them.
    let mfs = mf_functions(&used_shapes, &formulas.list);
    let mut secs: Vec<(String, String)> = formula_fns(sys, number);
    let n_formulas = secs.len();
    for (sname, stext) in sections() {
        if sname == "fz_aggregate_at" {
            secs.extend(mfs.iter().map(|(n, t)| (n.to_string(), t.clone())));
        }
        secs.push((sname.to_string(), with_formula_cases(sys, stext)));
    }
    let mut need = vec![false; secs.len()];
    let mut text = format!("{code}{tables}");
    loop {
        let mut more = false;
        for (k, (sname, stext)) in secs.iter().enumerate() {
            if !need[k] && calls(&text, sname) {
                need[k] = true;
                text.push_str(stext);
                more = true;
            }
        }
        if !more {
            break;
        }
    }
    let runtime: String = secs
        .iter()
        .zip(&need)
        .filter(|(_, n)| **n)
        .map(|((_, t), _)| t.as_str())
        .collect();
    let libm = ["FZ_SQRT(", "FZ_EXP(", "FZ_POW(", "FZ_COS(", "FZ_LOG(", "FZ_ACOS("]
        .iter()
        .any(|f| runtime.contains(f) || code.contains(f))
        // A formula may call any of <math.h>'s functions (and write HUGE_VAL).
        || need[..n_formulas].iter().any(|&n| n)
        || sys
            .inputs
            .iter()
            .chain(sys.outputs.iter().map(|o| &o.var))
            .any(|v| v.terms.iter().any(|t| matches!(t.shape, Shape::Function { .. })));
    let f = if number == Number::F32 { "f" } else { "" };

    let mut src = String::new();
    let _ = writeln!(
        src,
        "/* {name}{sfx}.c: fuzzy system `{name}` as C99 ({}), generated by `fz emit c`. Do not edit.\n * The general strategy: every membership and rule strength, then a C port of the\n * fuzzy-kernel's algorithms (static functions below, the ones this system needs). */",
        number.name()
    );
    let _ = writeln!(src, "#include \"{name}{sfx}.h\"");
    if libm {
        src.push_str("#include <math.h> /* link with -lm */\n");
    }
    let _ = writeln!(src, "\ntypedef {ty} fz_real;\n#define FZ_C(x) ((fz_real)(x))");
    if libm {
        let _ = writeln!(
            src,
            "#define FZ_SQRT(x) sqrt{f}(x)\n#define FZ_EXP(x) exp{f}(x)\n#define FZ_POW(x, y) pow{f}(x, y)\n#define FZ_COS(x) cos{f}(x)\n#define FZ_LOG(x) log{f}(x)\n#define FZ_ACOS(x) acos{f}(x)"
        );
    }
    let eps = if number == Number::F32 {
        "1.1920929e-7"
    } else {
        "2.220446049250313e-16"
    };
    let _ = writeln!(
        src,
        "#define FZ_PI FZ_C(3.141592653589793)\n#define FZ_EPS FZ_C({eps})\n"
    );
    src.push_str(TYPES);
    if !sys.norms.is_empty() {
        let codes: Vec<String> = (0..sys.norms.len()).map(formula_code).collect();
        let _ = writeln!(
            src,
            "/* The formula norms, as T-norms and S-norms (fz_tnorm, fz_snorm call fz_norm_<i>). */\nenum {{ {} = {FORMULA_BASE}{} }};",
            codes[0],
            codes[1..].iter().map(|c| format!(", {c}")).collect::<String>()
        );
    }
    let enums: Vec<String> = SHAPES.iter().map(|n| mf_enum(n)).collect();
    let _ = writeln!(src, "enum {{ {} }};", enums.join(", "));
    src.push_str(&runtime);
    src.push('\n');
    src.push_str(&tables);
    src.push('\n');
    src.push_str(&code);
    Ok(src)
}

/// The tables and function `out_<name>` of one output.
#[allow(clippy::too_many_arguments)]
fn output(
    sys: &System,
    o: usize,
    out: &Output,
    number: Number,
    used: &mut BTreeSet<&'static str>,
    formulas: &mut Formulas,
    tables: &mut String,
    body: &mut String,
) {
    let l = |x: f64| lit(x, number);
    let gated = sys.gated();
    let name = &out.var.name;
    let default = core_default(out, number);
    let cons = consequents(sys, o);
    let ops = sys.output_ops(o);
    let terms = &out.var.terms;
    let all_sugeno = terms.iter().all(|t| t.shape.is_sugeno());
    let any_sugeno = terms.iter().any(|t| t.shape.is_sugeno());
    let _ = writeln!(
        body,
        "/* `{name}`. */\nstatic fz_real out_{name}(const fz_fired *f)\n{{"
    );
    if (sys.is_tsukamoto(o) || (sys.is_inverse_tsukamoto(o) && !any_sugeno)) && !cons.is_empty() {
        tsukamoto(sys, o, out, &cons, number, used, formulas, tables, body);
        return;
    }
    let invalid = if sys.is_inverse_tsukamoto(o) {
        true
    } else if ops.defuzzifier.is_sugeno() {
        !all_sugeno
    } else {
        any_sugeno
    };
    if invalid || cons.is_empty() {
        let _ = writeln!(body, "    (void)f;\n    return {default};\n}}\n");
        return;
    }
    if ops.defuzzifier.is_sugeno() {
        let n_in = sys.inputs.len();
        // The value of term `t` at the strength (or degree) in `w`.
        let value = |t: usize| match &terms[t].shape {
            Shape::Singleton { x } => l(*x),
            Shape::Constant { c } => l(*c),
            Shape::Linear { coeffs } => {
                let parts: String = (0..n_in.min(coeffs.len()))
                    .map(|i| format!(" + {} * f->x[{i}]", l(coeffs[i])))
                    .collect();
                format!("(FZ_C(0){parts} + {})", l(coeffs.get(n_in).copied().unwrap_or(0.0)))
            }
            // In `double` (the interpreter's `Formula::eval`), rounded to `float` for f32.
            Shape::Function { formula, .. } => {
                let vars = (0..n_in)
                    .map(|i| format!("f->x[{i}]"))
                    .chain(["w".to_string()])
                    .chain((0..o).map(|j| format!("f->x[{}]", n_in + j)));
                format!("({})", formula_c(&formula.expr, vars, number))
            }
            _ => "(FZ_C(0) / FZ_C(0))".into(),
        };
        let add = "    if (w > FZ_C(0)) {\n        sw += w;\n        swz += w * ";
        match sys.sugeno_aggregation(o) {
            // Each term's degree: its rules' strengths folded with the output's S-norm, as
            // the interpreter's `sugeno_grouped`; then the terms in order of first conclusion.
            Some(agg) => {
                let nt = terms.len();
                let _ = writeln!(
                    body,
                    "    fz_real sw = FZ_C(0), swz = FZ_C(0), w, v, d[{nt}];\n    int i;\n    for (i = 0; i < {nt}; i++) d[i] = FZ_C(0);"
                );
                let agg = snorm(agg);
                let mut order: Vec<usize> = Vec::new();
                for &(r, t, ref h) in &cons {
                    let w = hedged_strength("f->", r, h, gated);
                    let _ = writeln!(
                        body,
                        "    w = {w};\n    if (w > FZ_C(0)) d[{t}] = fz_accumulate({agg}, d[{t}], w);"
                    );
                    if !order.contains(&t) {
                        order.push(t);
                    }
                }
                for t in order {
                    let _ = writeln!(body, "    w = d[{t}];\n{add}{};\n    }}", value(t));
                }
            }
            None => {
                let _ = writeln!(body, "    fz_real sw = FZ_C(0), swz = FZ_C(0), w, v;");
                for &(r, t, ref h) in &cons {
                    let w = hedged_strength("f->", r, h, gated);
                    let _ = writeln!(body, "    w = {w};\n{add}{};\n    }}", value(t));
                }
            }
        }
        let result = if ops.defuzzifier == Defuzzifier::WeightedAverage {
            "swz / sw"
        } else {
            "swz"
        };
        let _ = writeln!(
            body,
            "    if (!(sw > FZ_C(0))) {{\n        return {default};\n    }}\n    v = {result};\n    return v - v == FZ_C(0) ? v : {default};\n}}\n"
        );
        return;
    }
    let nt = terms.len();
    let names: Vec<&str> = terms.iter().map(|t| t.name.as_str()).collect();
    let local = terms.iter().any(|t| t.shape.is_function_membership());
    // With function terms the table is the function's: their formulas read `f->x`.
    let tab = if local {
        "terms".to_string()
    } else {
        format!("OUT_{name}_TERMS")
    };
    let (decl, _) = term_table(&tab, terms, number, used, Some((formulas, o)), tables);
    if local {
        let _ = writeln!(body, "    /* The terms of `{name}` ({}). */", names.join(", "));
        body.push_str(&decl);
    } else {
        let _ = writeln!(tables, "/* The terms of `{name}` ({}). */", names.join(", "));
        tables.push_str(&decl);
    }
    let k = if ops.aggregation == Aggregation::Max {
        let _ = writeln!(
            body,
            "    fz_set sets[{nt}];\n    fz_real v = FZ_C(0), w;\n    int has, i;"
        );
        let _ = writeln!(
            body,
            "    for (i = 0; i < {nt}; i++) {{\n        sets[i].term = i;\n        sets[i].strength = FZ_C(0);\n    }}"
        );
        for &(r, t, ref h) in &cons {
            let w = hedged_strength("f->", r, h, gated);
            let _ = writeln!(
                body,
                "    w = {w};\n    if (w > sets[{t}].strength) sets[{t}].strength = w;"
            );
        }
        nt
    } else {
        let _ = writeln!(
            body,
            "    fz_set sets[{}];\n    fz_real v = FZ_C(0);\n    int has;",
            cons.len()
        );
        for (i, &(r, t, ref h)) in cons.iter().enumerate() {
            let w = hedged_strength("f->", r, h, gated);
            let _ = writeln!(body, "    sets[{i}].term = {t};\n    sets[{i}].strength = {w};");
        }
        cons.len()
    };
    let (lo, hi) = (l(out.var.universe.lo), l(out.var.universe.hi));
    let imp = tnorm(ops.implication);
    let agg = snorm(ops.aggregation);
    let kd = kind(ops.defuzzifier.kind().unwrap_or(fuzzy_kernel::Kind::Mean));
    match ops.defuzzifier.resolution() {
        Some(Sampling { n, grid }) => {
            let g = match grid {
                Grid::Midpoint => "FZ_G_MIDPOINT",
                Grid::Linspace => "FZ_G_LINSPACE",
            };
            let _ = writeln!(
                body,
                "    has = fz_sampled({tab}, {nt}, sets, {k}, {imp}, {agg}, {lo}, {hi}, {n}u, {g}, {kd}, &v);"
            );
        }
        None if !crate::interpret::closed_form(out, ops.implication, ops.aggregation) => {
            let s = crate::interpret::scratch_sizes(out, ops, k);
            let (p, q) = (s.points.max(1), s.pieces.max(1));
            let _ = writeln!(
                body,
                "    {{\n        fz_real points[{p}];\n        fz_piece pieces[{q}];\n        has = fz_smooth({tab}, {nt}, sets, {k}, {imp}, {agg}, {lo}, {hi}, {kd}, points, {p}, pieces, {q}, &v);\n    }}"
            );
        }
        None => {
            let s = crate::interpret::scratch_sizes(out, ops, k);
            let (p, li, sp) = (s.points.max(1), s.lines.max(1), s.splits.max(1));
            let _ = writeln!(
                body,
                "    {{\n        fz_real points[{p}], lines[2 * {li}], splits[{sp}];\n        has = fz_pwl({tab}, {nt}, sets, {k}, {imp}, {agg}, {lo}, {hi}, {kd}, points, {p}, lines, {li}, splits, {sp}, &v);\n    }}"
            );
        }
    }
    let _ = writeln!(body, "    return fz_finish(has, v, {lo}, {hi}, {default});\n}}\n");
}

/// A Tsukamoto output ([`System::is_tsukamoto`]): each concluded term's degree, its rules'
/// strengths under the conclusions' hedges folded with `kernel::accumulate` in rule order,
/// in order of first conclusion (`System::term_degrees`), then `kernel::tsukamoto` (the
/// weighted average or sum of the terms' inverses). An inverse Tsukamoto output
/// ([`System::is_inverse_tsukamoto`]) the same with `kernel::inverse_tsukamoto`: each
/// term's membership at its degree (function terms through `fz_formula`, the table then
/// the function's own).
#[allow(clippy::too_many_arguments)]
fn tsukamoto(
    sys: &System,
    o: usize,
    out: &Output,
    cons: &[(usize, usize, Hedges)],
    number: Number,
    used: &mut BTreeSet<&'static str>,
    formulas: &mut Formulas,
    tables: &mut String,
    body: &mut String,
) {
    let name = &out.var.name;
    let ops = sys.output_ops(o);
    let agg = snorm(ops.aggregation);
    let gated = sys.gated();
    let inverse = sys.is_inverse_tsukamoto(o);
    let names: Vec<&str> = out.var.terms.iter().map(|t| t.name.as_str()).collect();
    let local = inverse && out.var.terms.iter().any(|t| t.shape.is_function_membership());
    let tab = if local {
        "terms".to_string()
    } else {
        format!("OUT_{name}_TERMS")
    };
    let fns = if inverse { Some((formulas, o)) } else { None };
    let (decl, _) = term_table(&tab, &out.var.terms, number, used, fns, tables);
    if local {
        let _ = writeln!(body, "    /* The terms of `{name}` ({}). */", names.join(", "));
        body.push_str(&decl);
    } else {
        let _ = writeln!(tables, "/* The terms of `{name}` ({}). */", names.join(", "));
        tables.push_str(&decl);
    }
    let mut order: Vec<usize> = Vec::new();
    for &(_, t, _) in cons {
        if !order.contains(&t) {
            order.push(t);
        }
    }
    let _ = writeln!(body, "    fz_real swz = FZ_C(0), sw = FZ_C(0), d, v;");
    for t in order {
        let acc = cons
            .iter()
            .filter(|&&(_, u, _)| u == t)
            .fold("FZ_C(0)".to_string(), |acc, &(r, _, ref h)| {
                format!("fz_accumulate({agg}, {acc}, {})", hedged_strength("f->", r, h, gated))
            });
        let z = if inverse {
            format!("fz_mf_at(&{tab}[{t}], d)")
        } else {
            format!("fz_mf_tsukamoto(&{tab}[{t}], d)")
        };
        let _ = writeln!(body, "    d = {acc};\n    swz += d * {z};\n    sw += d;");
    }
    let average = matches!(
        ops.defuzzifier,
        Defuzzifier::WeightedAverage | Defuzzifier::InverseTsukamoto { average: true }
    );
    let result = if average { "swz / sw" } else { "swz" };
    let _ = writeln!(
        body,
        "    (void)sw;\n    v = {result};\n    return fz_finite(v) ? v : {};\n}}\n",
        core_default(out, number)
    );
}
