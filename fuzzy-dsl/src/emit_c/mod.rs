//! `fz emit c`: checked model → dependency-free C99 (a header and a source file per system).
//!
//! For a grid system the C code mirrors the Rust code generator's grid strategy (see
//! [`crate::codegen`]): the active terms of each input are located by comparisons against
//! constant peaks, only the `2^n` firing cells are evaluated, and each output's centroid is
//! computed in closed form by straight-line code. No allocation, no library calls (no
//! `libm`: the grid path needs none), `const` tables only.
//!
//! In `q15`/`q31`, a system outside the grid goes through the general fixed-point strategy
//! (`fixed_general.rs`: memberships by segments or interpolated tables, the conditions as
//! written, the centroid on samples, Sugeno sums), with its error bound stated per point.
//!
//! Every other system goes, in `f64` and `f32`, through the general strategy (`general.rs`):
//! straight-line memberships and rule strengths, then a C port of the kernel's algorithms
//! written once (`runtime.c`), of which each source file gets the functions it calls;
//! `<math.h>` only where a shape, hedge or formula needs it (function terms, formula norms
//! and expression hedges are C functions in `double`, see `general.rs`). What it does not
//! cover yet is refused ([`EmitCError::Construct`]). The fixed-point types refuse formula
//! norms and expression hedges by name.
//!
//! # The API
//!
//! For a system `S` with inputs `a, b` and outputs `u, v`, number type `f64` (the default)
//! gives `S.h` and `S.c` with
//!
//! ```c
//! typedef struct { double u; double v; } S_output;
//! void S_infer(double a, double b, S_output *out);
//! ```
//!
//! A system with state (an output with `lock_previous`) also gets
//!
//! ```c
//! typedef struct { double u; } S_state; /* the previous value of each lock_previous output */
//! void S_init(S_state *state);          /* no previous values (NaN) */
//! void S_step(S_state *state, double a, double b, S_output *out);
//! ```
//!
//! and its `S_infer` is one step from a new state (the Rust code's `State` and `infer`).
//!
//! The other number types add a suffix to the file names and to every C name, and change
//! the element type ([`Number`]):
//!
//! | `--number` | files | names | element type |
//! | --- | --- | --- | --- |
//! | `f64` | `S.h`, `S.c` | `S_output`, `S_infer` | `double` |
//! | `f32` | `S_f32.h`, `S_f32.c` | `S_output_f32`, `S_infer_f32` | `float` |
//! | `q15` | `S_q15.h`, `S_q15.c` | `S_output_q15`, `S_infer_q15` | `int16_t` |
//! | `q31` | `S_q31.h`, `S_q31.c` | `S_output_q31`, `S_infer_q31` | `int32_t` |
//!
//! The fixed-point types are documented in [`fixed`] (scaling, saturation and the error
//! bound).
//!
//! Names: the `.fz` names become C identifiers as they are; a name that is a C keyword
//! (`int`, `float`, ...) or starts with `fz_` (the generated code's prefix) is refused.
//!
//! # NaN and out-of-range inputs
//!
//! - `f64`, `f32`: as the interpreter: inputs outside their universe are clipped to it
//!   (`±inf` become the bounds); if any input is NaN every output is its default. The code
//!   relies on IEEE comparisons, so it must not be compiled with `-ffast-math`.
//! - `q15`, `q31`: every integer is a value inside the universe (the scaling maps the
//!   universe onto the whole integer range), so there is nothing to clip and no NaN; the
//!   caller's conversion from physical units saturates (see [`fixed`]).

pub mod fixed;
mod fixed_general;
mod float;
mod general;

use crate::model::*;
use crate::plan::Grid;
use std::fmt::Write as _;

/// The element type of the generated C code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Number {
    /// `double`, agreeing with the interpreter to rounding (1e-12).
    F64,
    /// `float`: the same code in single precision.
    F32,
    /// `int16_t` with 15 fractional bits of the normalised universe (see [`fixed`]).
    Q15,
    /// `int32_t` with 31 fractional bits of the normalised universe (see [`fixed`]).
    Q31,
}

impl Number {
    /// Every number type, in the order of the table above.
    pub const ALL: [Number; 4] = [Number::F64, Number::F32, Number::Q15, Number::Q31];

    /// The suffix of the file names and the C names (`""` for f64).
    pub fn suffix(self) -> &'static str {
        match self {
            Number::F64 => "",
            Number::F32 => "_f32",
            Number::Q15 => "_q15",
            Number::Q31 => "_q31",
        }
    }

    /// The option value (`f64`, `f32`, `q15`, `q31`).
    pub fn name(self) -> &'static str {
        match self {
            Number::F64 => "f64",
            Number::F32 => "f32",
            Number::Q15 => "q15",
            Number::Q31 => "q31",
        }
    }

    /// The C type of inputs and outputs.
    pub fn c_type(self) -> &'static str {
        match self {
            Number::F64 => "double",
            Number::F32 => "float",
            Number::Q15 => "int16_t",
            Number::Q31 => "int32_t",
        }
    }
}

/// The two files of one system.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CFiles {
    /// File name of the header, e.g. `self_tuning.h`.
    pub header_name: String,
    /// Its text.
    pub header: String,
    /// File name of the source, e.g. `self_tuning.c`.
    pub source_name: String,
    /// Its text.
    pub source: String,
}

/// Why a system cannot be emitted as C.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EmitCError {
    /// The system is not a grid of AND rules over triangular partitions.
    #[error(
        "system `{system}` is not a grid of AND rules over triangular-partition inputs; the C emitter supports only the grid strategy so far"
    )]
    NotGrid {
        /// The system.
        system: String,
    },
    /// An output has a function term (an expression), in fixed point.
    #[error(
        "system `{system}`: the function term `{term}` of `{output}` is an expression, which fixed point cannot write (`--number f64` or `f32` and `fuzzy!` can)"
    )]
    Function {
        /// The system.
        system: String,
        /// The output.
        output: String,
        /// The term.
        term: String,
    },
    /// Some output sets operators of its own (a hybrid system).
    #[error(
        "system `{system}` sets operators per output (`with ...`); the C emitter supports one set of operators per system so far"
    )]
    OutputOps {
        /// The system.
        system: String,
    },
    /// The system's operators are not the classic ones the C emitter is written for.
    #[error(
        "system `{system}` uses `{setting} = {name}`; the C emitter supports only `and` and `implication` min or product, `aggregation` max, sum, bounded_sum or probor and `activation = general` so far"
    )]
    Operators {
        /// The system.
        system: String,
        /// The setting (`and`, `implication`, `aggregation`).
        setting: &'static str,
        /// The operator's `.fz` name.
        name: &'static str,
    },
    /// One output has a setting fixed point refuses by name (both strategies).
    #[error("output `{output}` of system `{system}` cannot be emitted as {number}: {why}")]
    Output {
        /// The system.
        system: String,
        /// The output.
        output: String,
        /// The number type asked for.
        number: &'static str,
        /// What is missing.
        why: String,
    },
    /// One output is outside what the grid strategy computes (a defuzzifier or aggregation
    /// without its closed form, or a state); the message is [`EmitCError::Output`]'s. Where
    /// the number type has a general strategy, that one takes the system instead
    /// ([`general_fixed`]).
    #[error("output `{output}` of system `{system}` cannot be emitted as {number}: {why}")]
    OutsideGrid {
        /// The system.
        system: String,
        /// The output.
        output: String,
        /// The number type asked for.
        number: &'static str,
        /// What the grid strategy lacks.
        why: String,
    },
    /// A construct the C general strategy does not have yet.
    #[error("system `{system}` cannot be emitted as {number}: the C emitter does not support {construct} yet")]
    Construct {
        /// The system.
        system: String,
        /// The number type asked for.
        number: &'static str,
        /// What is missing.
        construct: String,
    },
    /// A name is a C keyword or uses the generated code's prefix.
    #[error(
        "`{name}` in system `{system}` is a C keyword or starts with the reserved prefix `fz_`; rename it to emit C"
    )]
    Name {
        /// The system.
        system: String,
        /// The name.
        name: String,
    },
    /// The fixed-point scheme does not cover the system.
    #[error("system `{system}` cannot be emitted as {number}: {why}")]
    Fixed {
        /// The system.
        system: String,
        /// The number type asked for.
        number: &'static str,
        /// What is missing.
        why: String,
    },
}

/// The C files of `sys` in the number type `number`.
pub fn emit_system(sys: &System, number: Number) -> Result<CFiles, EmitCError> {
    let float = matches!(number, Number::F64 | Number::F32);
    // The general float strategy applies a conclusion's hedges (expression ones included) to
    // the rule's strength and folds the hedged strengths where a rule reads the term; the
    // fixed-point strategies fold bare strengths.
    if !float {
        if let Some(construct) = sys
            .conclusion_hedge_refusal("fixed point does not apply expression hedges to rule strengths")
            .or_else(|| sys.hedged_read_refusal("fixed point reads the bare strengths"))
        {
            return Err(refusal(sys, number, construct));
        }
    }
    // Formula norms and hedges are written as C functions in double (general strategy);
    // the fixed-point scheme has no formula.
    if !float {
        if let Some(what) = sys.formula_refusal("fixed point cannot write a formula; `--number f64` or `f32` can") {
            return Err(refusal(sys, number, what));
        }
    }
    if !float {
        if let Some(why) = discontinuity(sys) {
            return Err(refusal(sys, number, why));
        }
    }
    let base = format!("{}{}", sys.name, number.suffix());
    let (source, plans, general) = match prepare(sys, number) {
        Ok((grid, plans)) => {
            let source = match number {
                Number::F64 | Number::F32 => float::source(sys, &grid, &plans, number),
                Number::Q15 | Number::Q31 => {
                    fixed::source(sys, &grid, &plans, number).map_err(|why| refusal(sys, number, why))?
                }
            };
            (source, plans, false)
        }
        // Outside the grid strategy: the general one.
        Err(e) if float && !matches!(e, EmitCError::Name { .. }) => (general::source(sys, number)?, vec![], true),
        Err(e) if general_fixed(&e) => {
            let source = fixed_general::source(sys, number).map_err(|why| refusal(sys, number, why))?;
            (source, vec![], true)
        }
        Err(e) => return Err(e),
    };
    let header = header(sys, number, &plans, general);
    Ok(CFiles {
        header_name: format!("{base}.h"),
        header,
        source_name: format!("{base}.c"),
        source,
    })
}

/// The first operator or defuzzifier of `sys` that is discontinuous, as fixed point's
/// refusal says it; `None` without. A rounding of one unit there can move the result by a
/// finite jump, so no error bound in units of the last place holds: the drastic and
/// nilpotent norms (`drastic_product` is `min(a, b)` only where `max(a, b) = 1`, else 0;
/// `nilpotent_min` is `min(a, b)` only where `a + b > 1`; their S-norms likewise) and the
/// maximum-based defuzzifiers (`mom`, `som`, `lom`, exact or sampled: the result jumps
/// across the universe where two maxima tie, and a rounding decides the tie), and the
/// activation methods that choose rules by comparing strengths ([`activation_jumps`]).
pub(crate) fn discontinuity(sys: &System) -> Option<String> {
    use fuzzy_kernel::{SNorm, TNorm};
    let t_jumps = |t: AndOp| matches!(t.named(), Some(TNorm::DrasticProduct | TNorm::NilpotentMin));
    let s_jumps = |s: OrOp| matches!(s.named(), Some(SNorm::DrasticSum | SNorm::NilpotentMax));
    let norm = |setting: &str, name: &str| {
        format!("`{setting} = {name}` is discontinuous (a rounding of one unit can move a strength by a finite jump), so fixed point states no error bound for it")
    };
    let mut blocks: Vec<(AndOp, OrOp)> = vec![(sys.ops.and, sys.ops.or)];
    blocks.extend(sys.blocks.iter().map(|b| (b.and, b.or)));
    for (and, or) in blocks {
        if t_jumps(and) {
            return Some(norm("and", crate::norms::tnorm(and).fz));
        }
        if s_jumps(or) {
            return Some(norm("or", crate::norms::snorm(or).fz));
        }
    }
    if let Some(why) = sys
        .activations()
        .into_iter()
        .find_map(|(rules, a)| activation_jumps(a, rules.len()))
    {
        return Some(why);
    }
    for (o, out) in sys.outputs.iter().enumerate() {
        let ops = sys.output_ops(o);
        if t_jumps(ops.implication) {
            return Some(norm("implication", crate::norms::tnorm(ops.implication).fz));
        }
        if s_jumps(ops.aggregation) {
            return Some(norm("aggregation", crate::norms::snorm(ops.aggregation).fz));
        }
        let maximum = match ops.defuzzifier {
            Defuzzifier::MeanOfMaximum(_) => Some("mom"),
            Defuzzifier::SmallestOfMaximum(_) => Some("som"),
            Defuzzifier::LargestOfMaximum(_) => Some("lom"),
            _ => None,
        };
        if let Some(d) = maximum {
            return Some(format!(
                "output `{}`: the defuzzifier `{d}` is discontinuous (the result jumps across the universe where two maxima tie, and a rounding decides the tie), so fixed point states no error bound for it",
                out.var.name
            ));
        }
    }
    None
}

/// Why an activation method that chooses among `rules` rules by their strengths is
/// discontinuous, as fixed point's refusal says it; `None` for `general`, for the
/// methods that then choose every rule with a positive strength (`threshold(> t)` or
/// `threshold(>= t)` with `t <= 0`, `first`/`last` with a threshold `<= 0` and room for
/// every rule, `highest`/`lowest` with room for every rule: the same as `general`) and for `proportional` (continuous where the
/// strengths' sum is positive). `highest`/`lowest` compare the strengths with each other,
/// `first`/`last` and `threshold` with a threshold: where two strengths tie, or one
/// crosses the threshold, the chosen rules change and a strength jumps (to or from 0) with
/// the output, and a rounding of one unit decides which side a point is on.
fn activation_jumps(a: fuzzy_kernel::Activation, rules: usize) -> Option<String> {
    use fuzzy_kernel::{Activation as A, Comparator as C};
    let n = crate::show::number;
    let how = match a {
        A::General | A::Proportional => return None,
        A::Threshold {
            op: C::Greater | C::GreaterEqual,
            threshold,
        } if threshold <= 0.0 => return None,
        A::First { n: k, threshold } | A::Last { n: k, threshold } if threshold <= 0.0 && k as usize >= rules => {
            return None
        }
        A::Highest { n: k } | A::Lowest { n: k } if k as usize >= rules => return None,
        A::Highest { n: k } | A::Lowest { n: k } => {
            let most = if matches!(a, A::Highest { .. }) { "largest" } else { "smallest" };
            let which = if k == 1 {
                format!("the rule with the {most} positive strength")
            } else {
                format!("the {k} rules with the {most} positive strengths")
            };
            format!("it keeps {which}: where two strengths tie, the chosen rules change and the output jumps")
        }
        A::First { n: k, threshold } | A::Last { n: k, threshold } => {
            let end = if matches!(a, A::First { .. }) { "first" } else { "last" };
            let which = if k == 1 {
                format!("the {end} rule whose strength is")
            } else {
                format!("the {end} {k} rules whose strength is")
            };
            format!(
                "it keeps {which} positive and at least {}: where a strength crosses that, the chosen rules change and the output jumps",
                n(threshold)
            )
        }
        A::Threshold { threshold, .. } => format!(
            "a rule fires only while its strength satisfies the comparison: where a strength crosses {}, it jumps between {} and 0 and so does the output",
            n(threshold),
            n(threshold)
        ),
    };
    Some(format!(
        "`activation = {}` is discontinuous ({how}; a rounding of one unit decides which side a point is on), so fixed point states no error bound for it",
        crate::norms::activation_text(a).0
    ))
}

/// Whether a fixed-point refusal of the grid path leaves the general fixed-point strategy
/// to try: not a grid, an output outside it ([`EmitCError::OutsideGrid`]: no closed form,
/// or a state), or operators the grid's
/// closed form does not have (the general strategy folds the conditions with the `and`,
/// implies and aggregates with the output's operators and applies the activation method,
/// or refuses each by name with its reason).
pub(crate) fn general_fixed(e: &EmitCError) -> bool {
    matches!(
        e,
        EmitCError::NotGrid { .. } | EmitCError::Operators { .. } | EmitCError::OutsideGrid { .. }
    )
}

/// The grid of `sys` and the plan of each output.
pub(crate) fn prepare(sys: &System, number: Number) -> Result<(Grid, Vec<OutPlan>), EmitCError> {
    let names = std::iter::once(sys.name.as_str())
        .chain(sys.inputs.iter().map(|v| v.name.as_str()))
        .chain(sys.outputs.iter().map(|o| o.var.name.as_str()));
    for n in names {
        if C_KEYWORDS.contains(&n) || n.starts_with("fz_") {
            return Err(EmitCError::Name {
                system: sys.name.clone(),
                name: n.to_string(),
            });
        }
    }
    // Fixed point plans every output with its own operators (`fixed::check_output_ops`).
    let fixed = matches!(number, Number::Q15 | Number::Q31);
    if fixed {
        fixed::check_output_ops(sys, number)?;
    } else if sys.has_output_ops() {
        return Err(EmitCError::OutputOps {
            system: sys.name.clone(),
        });
    }
    let function = sys.outputs.iter().find_map(|o| {
        let t = o.var.terms.iter().find(|t| matches!(t.shape, Shape::Function { .. }))?;
        Some((o.var.name.clone(), t.name.clone()))
    });
    if let Some((output, term)) = function {
        return Err(EmitCError::Function {
            system: sys.name.clone(),
            output,
            term,
        });
    }
    if fixed {
        fixed::check_state(sys, number)?;
    }
    for o in 0..sys.outputs.len().max(1) {
        let ops = sys.output_ops(o);
        if !crate::plan::classic_operators(&ops) {
            let (setting, name) = crate::norms::unusual_operator(&ops);
            return Err(EmitCError::Operators {
                system: sys.name.clone(),
                setting,
                name,
            });
        }
    }
    let grid = if fixed {
        Grid::detect_per_output(sys)
    } else {
        Grid::detect(sys)
    };
    let grid = grid.ok_or_else(|| EmitCError::NotGrid {
        system: sys.name.clone(),
    })?;
    let plans = sys
        .outputs
        .iter()
        .map(|out| plan_output(sys, out, number))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((grid, plans))
}

/// C99 keywords (and standard macro names the generated code uses) that `.fz` allows as names.
const C_KEYWORDS: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "_Bool",
    "_Complex",
    "_Imaginary",
    "int16_t",
    "int32_t",
    "int64_t",
    "uint32_t",
    "uint64_t",
    "INT64_MIN",
];

/// A system the fixed-point scheme cannot handle (the reason names the output or input).
pub(crate) fn refusal(sys: &System, number: Number, why: String) -> EmitCError {
    EmitCError::Fixed {
        system: sys.name.clone(),
        number: number.name(),
        why,
    }
}

/// How one output is computed from the firing cells.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum OutPlan {
    /// Max aggregation over a triangular-partition output, exact centroid in closed form.
    MaxCentroid {
        /// Implication.
        imp: Implication,
        /// `Σ coeff · term` for the area.
        area: Vec<(f64, Piece)>,
        /// `Σ coeff · term` for the moment.
        moment: Vec<(f64, Piece)>,
        /// Which per-term `sm_j` pieces are needed.
        sm: Vec<bool>,
    },
    /// Sum aggregation over a triangular-partition output, exact centroid.
    SumCentroid {
        /// Implication.
        imp: Implication,
        /// Per term (plus one empty slot): area, moment and skew coefficients.
        area: Vec<f64>,
        /// Moment coefficients.
        moment: Vec<f64>,
        /// Skew coefficients (min implication only).
        skew: Vec<f64>,
    },
    /// Sugeno weighted average or sum.
    Sugeno {
        /// Constant part of each term (plus one empty slot).
        consts: Vec<f64>,
        /// Input coefficients of each term (plus one empty slot), if any term is linear.
        coeffs: Option<Vec<Vec<f64>>>,
        /// Weighted average (else sum).
        average: bool,
    },
    /// Always the default (a Sugeno output of a Mamdani system or the reverse).
    Constant,
}

/// One piece of the max-aggregation closed form (see `codegen/grid.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Piece {
    /// `a_j = l_j (1 - l_j / 2)` (min) or `l_j` (product).
    A(usize),
    /// `sm_j = l_j (1/2 - l_j² / 6)`.
    Sm(usize),
    /// The overlap of neighbours `k`, `k + 1` (min: `c - c²`, `c = min(l_k, l_k+1, 1/2)`).
    C(usize),
    /// The overlap moment of neighbours `k`, `k + 1` (product implication).
    Cm(usize),
}

/// The plan of one output: the same closed forms as the Rust grid generator.
pub(crate) fn plan_output(sys: &System, out: &Output, number: Number) -> Result<OutPlan, EmitCError> {
    let err = |why: &str| EmitCError::OutsideGrid {
        system: sys.name.clone(),
        output: out.var.name.clone(),
        number: number.name(),
        why: why.to_string(),
    };
    let ops = out.ops.over(sys.ops);
    let n_in = sys.inputs.len();
    if ops.defuzzifier.is_sugeno() {
        if !out.var.terms.iter().all(|t| t.shape.is_sugeno()) {
            return Ok(OutPlan::Constant);
        }
        let consts = out
            .var
            .terms
            .iter()
            .map(|t| match &t.shape {
                Shape::Singleton { x } => *x,
                Shape::Constant { c } => *c,
                Shape::Linear { coeffs } => coeffs.get(n_in).copied().unwrap_or(0.0),
                _ => 0.0,
            })
            .chain([0.0])
            .collect();
        let any_linear = out.var.terms.iter().any(|t| matches!(t.shape, Shape::Linear { .. }));
        let coeffs = any_linear.then(|| {
            out.var
                .terms
                .iter()
                .map(|t| {
                    (0..n_in)
                        .map(|i| match &t.shape {
                            Shape::Linear { coeffs } => coeffs.get(i).copied().unwrap_or(0.0),
                            _ => 0.0,
                        })
                        .collect()
                })
                .chain([vec![0.0; n_in]])
                .collect()
        });
        return Ok(OutPlan::Sugeno {
            consts,
            coeffs,
            average: ops.defuzzifier == Defuzzifier::WeightedAverage,
        });
    }
    if out.var.terms.iter().any(|t| t.shape.is_sugeno()) {
        return Ok(OutPlan::Constant);
    }
    let partition = out.var.is_triangular_partition();
    let exact = ops.defuzzifier == Defuzzifier::Centroid(None);
    if !(partition && exact) {
        return Err(err(
            "only the exact centroid over a triangular-partition output has a closed form in C so far",
        ));
    }
    let q = crate::plan::peaks(&out.var);
    let h: Vec<f64> = q.windows(2).map(|w| w[1] - w[0]).collect();
    let nt = q.len();
    match ops.aggregation {
        Aggregation::Max => Ok(max_plan(out, ops.implication, &q, &h)),
        Aggregation::Sum => {
            let (mut c1, mut c2, mut c3) = (vec![], vec![], vec![]);
            for j in 0..nt {
                let hl = if j > 0 { h[j - 1] } else { 0.0 };
                let hr = if j + 1 < nt { h[j] } else { 0.0 };
                let ql = if j > 0 { q[j - 1] } else { 0.0 };
                match ops.implication {
                    Implication::Min => {
                        c1.push(hl + hr);
                        c2.push(hl * ql + hr * q[j] + hr * hr);
                        c3.push(hl * hl - hr * hr);
                    }
                    _ => {
                        c1.push(0.5 * (hl + hr));
                        c2.push(hl * (0.5 * ql + hl / 3.0) + hr * (0.5 * q[j] + hr / 6.0));
                        c3.push(0.0);
                    }
                }
            }
            for c in [&mut c1, &mut c2, &mut c3] {
                c.push(0.0);
            }
            Ok(OutPlan::SumCentroid {
                imp: ops.implication,
                area: c1,
                moment: c2,
                skew: c3,
            })
        }
        _ => Err(err(
            "only max and sum aggregation have a closed-form centroid in C so far",
        )),
    }
}

/// The max-aggregation closed form (the coefficients of `codegen/grid.rs`'s `max_centroid`).
fn max_plan(out: &Output, imp: Implication, q: &[f64], h: &[f64]) -> OutPlan {
    let nt = q.len();
    let u = out.var.universe;
    let scale = u.width() * u.width().max(u.lo.abs().max(u.hi.abs()));
    let eps = 1e-14 * scale;
    let (mut area, mut moment, mut sm) = (vec![], vec![], vec![false; nt]);
    for j in 0..nt {
        let hl = if j > 0 { h[j - 1] } else { 0.0 };
        let hr = if j + 1 < nt { h[j] } else { 0.0 };
        let ql = if j > 0 { q[j - 1] } else { 0.0 };
        match imp {
            Implication::Min => {
                let (cs, cg) = (hl * hl, hr * hr);
                area.push((hl + hr, Piece::A(j)));
                moment.push((hl * ql + hr * q[j] + cg, Piece::A(j)));
                if (cs - cg).abs() > eps {
                    sm[j] = true;
                    moment.push((cs - cg, Piece::Sm(j)));
                }
            }
            _ => {
                area.push((0.5 * (hl + hr), Piece::A(j)));
                moment.push((hl * (0.5 * ql + hl / 3.0) + hr * (0.5 * q[j] + hr / 6.0), Piece::A(j)));
            }
        }
    }
    for k in 0..nt - 1 {
        match imp {
            Implication::Min => {
                area.push((-h[k], Piece::C(k)));
                moment.push((-h[k] * (q[k] + 0.5 * h[k]), Piece::C(k)));
            }
            _ => {
                area.push((-1.0, Piece::C(k)));
                moment.push((-1.0, Piece::Cm(k)));
            }
        }
    }
    // As the Rust generator: rounding residue in the moment is dropped.
    let area = area.into_iter().filter(|(c, _)| *c != 0.0).collect();
    let moment = moment.into_iter().filter(|(c, _)| c.abs() > eps).collect();
    OutPlan::MaxCentroid { imp, area, moment, sm }
}

/// The header: the output struct, the function, and the documentation of the scaling.
fn header(sys: &System, number: Number, plans: &[OutPlan], general: bool) -> String {
    let sfx = number.suffix();
    let ty = number.c_type();
    let name = &sys.name;
    let guard = format!("FZ_{}{}_H", name.to_uppercase(), sfx.to_uppercase());
    let mut h = String::new();
    let _ = writeln!(
        h,
        "/* {name}{sfx}.h: fuzzy system `{name}` as C99 ({}), generated by `fz emit c`. Do not edit.",
        number.name()
    );
    h.push_str(" *\n");
    for v in &sys.inputs {
        let _ = writeln!(
            h,
            " * input  {:<10} in [{}, {}]",
            v.name,
            crate::show::number(v.universe.lo),
            crate::show::number(v.universe.hi)
        );
    }
    for o in &sys.outputs {
        let _ = writeln!(
            h,
            " * output {:<10} in [{}, {}], default {}",
            o.var.name,
            crate::show::number(o.var.universe.lo),
            crate::show::number(o.var.universe.hi),
            crate::show::number(o.default)
        );
    }
    h.push_str(" *\n");
    match number {
        Number::F64 | Number::F32 => {
            h.push_str(
            " * Inputs outside their universe are clipped to it (+-inf become the bounds); if any\n * input is NaN every output is its default. Needs IEEE comparisons: do not compile with\n * -ffast-math.",
        );
            h.push_str(if general {
                " No allocation; the only library calls are <math.h>'s\n * where a shape, hedge or formula needs them (link with -lm).\n"
            } else {
                " No allocation, no library calls.\n"
            });
        }
        Number::Q15 | Number::Q31 => {
            h.push_str(&fixed::header_doc(sys, number, plans, general));
            if general {
                h.push_str(&fixed_general::header_doc(sys, number));
            }
        }
    }
    h.push_str(" */\n");
    let _ = writeln!(h, "#ifndef {guard}\n#define {guard}\n");
    if matches!(number, Number::Q15 | Number::Q31) {
        h.push_str("#include <stdint.h>\n\n");
    }
    h.push_str("#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n");
    let _ = writeln!(h, "#define {name}_NUM_INPUTS{sfx} {}", sys.inputs.len());
    let _ = writeln!(h, "#define {name}_NUM_OUTPUTS{sfx} {}\n", sys.outputs.len());
    h.push_str("/* The crisp outputs of one inference. */\ntypedef struct {\n");
    for o in &sys.outputs {
        let _ = writeln!(h, "    {ty} {};", o.var.name);
    }
    let _ = writeln!(h, "}} {name}_output{sfx};\n");
    let params: String = sys.inputs.iter().map(|v| format!("{ty} {}, ", v.name)).collect();
    if general && general::has_state(sys) {
        h.push_str("/* The previous value of each output that keeps it (`lock_previous`): where it would\n * take its default (no rule fires, an input is NaN) it keeps this value instead, unless\n * that is NaN (as before the first step).");
        let fixed = matches!(number, Number::Q15 | Number::Q31);
        if fixed {
            h.push_str(" In fixed point (no NaN) fz_set_<output> says\n * whether <output> holds a value: none before the first step, or after a NaN default.");
        }
        h.push_str(" */\ntypedef struct {\n");
        for o in sys.outputs.iter().filter(|o| o.ops.lock_previous) {
            let _ = writeln!(h, "    {ty} {};", o.var.name);
            if fixed {
                let _ = writeln!(h, "    unsigned char fz_set_{};", o.var.name);
            }
        }
        let _ = writeln!(h, "}} {name}_state{sfx};\n");
        let _ = writeln!(
            h,
            "/* A new state: no previous values. */\nvoid {name}_init{sfx}({name}_state{sfx} *state);\n"
        );
        let _ = writeln!(
            h,
            "/* One inference that reads and updates *state; every output written to *out. */\nvoid {name}_step{sfx}({name}_state{sfx} *state, {params}{name}_output{sfx} *out);\n"
        );
        let _ = writeln!(
            h,
            "/* One step from a new state (the previous values are not kept). */\nvoid {name}_infer{sfx}({params}{name}_output{sfx} *out);\n"
        );
    } else {
        let _ = writeln!(
            h,
            "/* Every output at the given inputs, written to *out. */\nvoid {name}_infer{sfx}({params}{name}_output{sfx} *out);\n"
        );
    }
    h.push_str("#ifdef __cplusplus\n}\n#endif\n\n");
    let _ = writeln!(h, "#endif /* {guard} */");
    h
}

/// The corners' cell offsets and the `__min`/product chains, shared by both emitters.
pub(crate) fn corner_terms(grid: &Grid, j: usize) -> Vec<(usize, usize)> {
    grid.and_order.iter().map(|&i| (i, grid.bit(j, i))).collect()
}

/// Whether the output's cells carry weights (any weight other than 1, or Sugeno).
pub(crate) fn weighted(sys: &System, grid: &Grid, o: usize) -> bool {
    sys.ops.defuzzifier.is_sugeno() || grid.by_output[o].iter().any(|c| matches!(c, Some((_, w)) if *w != 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn system(src: &str) -> System {
        let (model, _) = crate::load("t.fz", src).unwrap();
        model.systems[0].clone()
    }

    #[test]
    fn a_general_system_goes_through_the_general_strategy() {
        let sys = system(
            "system s { input a in [0, 1] { p = gaussian(0.5, 0.1) q = triangle(0, 0.2, 0.6) }\n output y in [0, 1] = triangles(l, h)\n if a is very p or not a is q then y is h with 0.5\n if a is q then y is l }",
        );
        for number in [Number::F64, Number::F32] {
            let f = emit_system(&sys, number).unwrap();
            assert!(f.source.contains("The general strategy"), "{}", f.source);
            // The gaussian needs exp, so <math.h>; the hedge is `very` (no sqrt).
            assert!(f.source.contains("#include <math.h>"));
            assert!(f.source.contains("static fz_real fz_h_very("));
            assert!(!f.source.contains("fz_h_somewhat"));
            assert!(f.source.contains("fz_pwl("));
        }
        // Fixed point: the general strategy in integers (the gaussian as a table).
        let f = emit_system(&sys, Number::Q15).unwrap();
        assert!(
            f.source.contains("fz_lut((int64_t)a + 32768LL, IN_0_0_TAB, 6)"),
            "{}",
            f.source
        );
        assert!(f.header.contains("E_NUM = "), "{}", f.header);
    }

    #[test]
    fn formulas_read_the_settled_earlier_outputs() {
        let sys = system(
            "system s { input a in [0, 1] = triangles(lo, hi)\n output y in [0, 1] default 0 = triangles(l, h)\n output z in [0, 1] default 0 with defuzzifier = weighted_average { k = function(\"y / 2\") }\n if a is lo then y is h, z is k }",
        );
        let f = emit_system(&sys, Number::F64).unwrap();
        assert!(
            f.source
                .contains("    fz_f.x[1] = fz_out->y;\n    fz_out->z = out_z(&fz_f);"),
            "{}",
            f.source
        );
        assert!(f.source.contains("((fz_real)(f->x[1] / 2.0))"), "{}", f.source);
    }

    #[test]
    fn rule_blocks_have_their_own_norms_and_activation() {
        let sys = system(
            "system s { input a in [0, 1] = triangles(lo, hi)\n output y in [0, 1] default 0 = triangles(l, h)\n if a is lo then y is l\n rules b with and = product, activation = highest(1) { if a is lo and a is hi then y is h\n if a is hi then y is l } }",
        );
        let f = emit_system(&sys, Number::F64).unwrap();
        assert!(
            f.source
                .contains("fz_f.w[1] = fz_tnorm(FZ_T_PRODUCT, mu_0_0, mu_0_1) * 1.0;"),
            "{}",
            f.source
        );
        assert!(f.source.contains("fz_f.on[0] = 1;"), "{}", f.source);
        assert!(
            f.source
                .contains("fz_activate(FZ_A_HIGHEST, 1u, 0, 0.0, fz_f.w + 1, fz_f.on + 1, 2);"),
            "{}",
            f.source
        );
    }

    #[test]
    fn inverse_tsukamoto_and_hedged_tsukamoto_conclusions() {
        let sys = system(
            "system s { input a in [0, 1] = triangles(lo, hi)\n output y in [0, 1] default 0 with defuzzifier = weighted_average(inverse_tsukamoto) { l = triangle(0, 0.2, 0.6)\n h = function(\"x * a\") }\n output t in [0, 1] default 0 with defuzzifier = weighted_average { u = ramp(0, 1) }\n if a is lo then y is very l, t is very u\n if a is hi then y is h }",
        );
        let f = emit_system(&sys, Number::F64).unwrap();
        // Inverse: each term's membership at its degree, the function term's table local.
        assert!(f.source.contains("swz += d * fz_mf_at(&terms[1], d);"), "{}", f.source);
        assert!(
            f.source.contains("{FZ_MF_FN, {0.0, 0.0, 0.0, 0.0}, f->x, 0} /* h */"),
            "{}",
            f.source
        );
        assert!(
            f.source
                .contains("d = fz_accumulate(FZ_S_MAX, FZ_C(0), fz_h_very(f->w[0]));"),
            "{}",
            f.source
        );
        // Tsukamoto: the hedge on the strength before the degree is folded.
        assert!(
            f.source.contains("swz += d * fz_mf_tsukamoto(&OUT_t_TERMS[0], d);"),
            "{}",
            f.source
        );
    }

    #[test]
    fn function_terms_as_memberships_call_their_formulas() {
        let sys = system(
            "system s { input a in [0, 1] { lo = function(\"1 - x\")\n hi = ramp(0, 1) }\n output y in [0, 1] default 0 { l = function(\"x * a\")\n h = ramp(0, 1) }\n if a is lo then y is l\n if a is hi then y is h }",
        );
        let f = emit_system(&sys, Number::F32).unwrap();
        // The input's term at its value, the output's in a table of the function's own
        // (its formula reads the inputs), through the smooth path.
        assert!(
            f.source
                .contains("const fz_real mu_0_0 = fz_formula(0, fz_f.x, fz_f.x[0]);"),
            "{}",
            f.source
        );
        assert!(f.source.contains("v = (fz_real)(1.0 - (double)x);"), "{}", f.source);
        assert!(
            f.source.contains("v = (fz_real)((double)x * (double)c[0]);"),
            "{}",
            f.source
        );
        assert!(
            f.source
                .contains("{FZ_MF_FN, {0.0f, 0.0f, 0.0f, 0.0f}, f->x, 1} /* l */"),
            "{}",
            f.source
        );
        assert!(f.source.contains("fz_smooth(terms, 2,"), "{}", f.source);
    }

    #[test]
    fn lock_previous_gives_a_state_api_and_lock_range_a_clip() {
        let sys = system(
            "system s { input a in [0, 1] = triangles(lo, hi)\n output y in [0, 1] default 0 with lock_previous = triangles(l, h)\n output z in [0, 1] default 2 with lock_range { c = constant(0.5) }\n if a is lo then y is h, z is c }",
        );
        let f = emit_system(&sys, Number::F32).unwrap();
        for decl in [
            "} s_state_f32;",
            "void s_init_f32(s_state_f32 *state);",
            "void s_step_f32(s_state_f32 *state, float a, s_output_f32 *out);",
            "void s_infer_f32(float a, s_output_f32 *out);",
        ] {
            assert!(f.header.contains(decl), "{decl}\n{}", f.header);
        }
        // Only `y` keeps a previous value; `z` (no value: its default 2) is clipped to 1.
        assert!(
            f.header.contains("typedef struct {\n    float y;\n} s_state_f32;"),
            "{}",
            f.header
        );
        assert!(
            f.source.contains("if (v != v) v = fz_s->y == fz_s->y ? fz_s->y : "),
            "{}",
            f.source
        );
        assert!(
            f.source.contains("v = v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);"),
            "{}",
            f.source
        );
        // Without `lock_previous` the API stays stateless.
        let plain = system(
            "system p { input a in [0, 1] = triangles(lo, hi)\n output z in [0, 1] default 2 with lock_range { c = constant(0.5) }\n if a is lo then z is c }",
        );
        let f = emit_system(&plain, Number::F64).unwrap();
        assert!(!f.header.contains("p_state"), "{}", f.header);
    }

    #[test]
    fn function_terms_are_written_as_c_expressions() {
        let sys = system(
            "system s { input a in [0, 1] = triangles(lo, hi)\n output y in [-1, 1] { f = function(\"sin(a) ^ 2 - (a < 0.5)\") }\n defuzzifier = weighted_average\n if a is lo then y is f }",
        );
        let f = emit_system(&sys, Number::F64).unwrap();
        assert!(
            f.source
                .contains("((fz_real)(pow(sin(f->x[0]), 2.0) - (f->x[0] < 0.5 ? 1.0 : 0.0)))"),
            "{}",
            f.source
        );
        assert!(f.source.contains("#include <math.h>"));
    }

    #[test]
    fn smooth_outputs_take_the_quadrature_and_libm() {
        let sys = system(
            "system s { input a in [0, 1] = triangles(lo, hi)\n output y in [0, 1] { g = gaussian(0.3, 0.1) h = bell(0.2, 2, 0.7) }\n if a is lo then y is g\n if a is hi then y is h }",
        );
        let f = emit_system(&sys, Number::F32).unwrap();
        assert!(f.source.contains("fz_smooth("), "{}", f.source);
        assert!(f.source.contains("#define FZ_EXP(x) expf(x)"));
        assert!(!f.source.contains("static int fz_pwl("));
    }

    #[test]
    fn expression_hedges_in_conclusions_apply_to_the_strengths() {
        let sys = system(
            "system s { input a in [0, 1] = triangles(lo, hi)\n output y in [0, 1] = triangles(l, h)\n output q in [0, 1] = triangles(off, on)\n hedge barely = function(\"x ^ 1.3\")\n if a is lo then y is very barely l\n if a is hi then y is h\n if y is l then q is on }",
        );
        let f = emit_system(&sys, Number::F64).unwrap();
        // The hedged strength where the output folds it and where a rule reads the term
        // (`very` applied last, as written first).
        for want in [
            "fz_h_very(fz_hedge_0(f->w[0]))",
            "fz_accumulate(FZ_S_MAX, FZ_C(0), fz_h_very(fz_hedge_0(fz_f.w[0])))",
        ] {
            assert!(f.source.contains(want), "{want}\n{}", f.source);
        }
        for number in [Number::Q15, Number::Q31] {
            let e = emit_system(&sys, number).unwrap_err().to_string();
            assert!(
                e.contains("the expression hedge `barely` in the conclusion of `if a is lo then y is very barely l` (fixed point does not apply expression hedges to rule strengths)"),
                "{e}"
            );
        }
    }

    #[test]
    fn expression_norms_and_hedges_are_c_functions() {
        let sys = system(
            "system s { input a in [0, 1] = triangles(lo, hi)\n input b in [0, 1] = triangles(lo, hi)\n output y in [0, 1] = triangles(l, h)\n hedge barely = function(\"x ^ 1.3\")\n hedge unused = function(\"1 - x\")\n and = function(\"a * b\")\n or = function(\"max(a, b)\")\n implication = function(\"a * sqrt(b)\")\n if a is barely lo and b is hi then y is l\n if a is hi or b is lo then y is h }",
        );
        let f = emit_system(&sys, Number::F64).unwrap();
        // One function per formula, the rules calling the AND and OR directly, the hedge
        // on its membership; the implication reaches the runtime as its code.
        for want in [
            "static fz_real fz_norm_0(fz_real a, fz_real b)\n{\n    (void)a;\n    (void)b;\n    return (fz_real)(a * b);\n}",
            "return (fz_real)fmax(a, b);",
            "return (fz_real)(a * sqrt(b));",
            "static fz_real fz_hedge_0(fz_real x)\n{\n    (void)x;\n    return (fz_real)pow(x, 1.3);\n}",
            "fz_f.w[0] = fz_norm_0(fz_hedge_0(mu_0_0), mu_1_1) * 1.0;",
            "fz_f.w[1] = fz_norm_1(mu_0_1, mu_1_0) * 1.0;",
            "enum { FZ_N_0 = 16, FZ_N_1, FZ_N_2 };",
            "    case FZ_N_2: return fz_norm_2(a, b);\n",
            "FZ_N_2, FZ_S_MAX,",
            "#include <math.h>",
        ] {
            assert!(f.source.contains(want), "{want}\n{}", f.source);
        }
        // An expression hedge no rule applies is not written.
        assert!(!f.source.contains("fz_hedge_1"), "{}", f.source);
        // f32: in double from the widened values, then rounded.
        let f = emit_system(&sys, Number::F32).unwrap();
        assert!(
            f.source.contains("return (fz_real)((double)a * sqrt((double)b));"),
            "{}",
            f.source
        );
        // Fixed point refuses them by name.
        for number in [Number::Q15, Number::Q31] {
            let e = emit_system(&sys, number).unwrap_err().to_string();
            assert!(
                e.contains(&format!(
                    "system `s` cannot be emitted as {}: the expression norm `function(\"a * b\")` (fixed point cannot write a formula",
                    number.name()
                )),
                "{e}"
            );
        }
    }

    #[test]
    fn calls_matches_whole_names_only() {
        assert!(general_calls("x = fz_max(a, b);", "fz_max"));
        assert!(!general_calls("x = fz_fmax(a, b);", "fz_max"));
        assert!(!general_calls("fz_max", "fz_max"));
    }

    fn general_calls(text: &str, name: &str) -> bool {
        general::calls(text, name)
    }
}
