//! Plans shared by the code generator and the interpreter: what is decided once per
//! system, before any evaluation.
//!
//! [`Grid`]: a (possibly partial) grid of AND rules over inputs whose terms are triangular
//! partitions, which is what a rule table gives. The generator turns it into straight-line
//! code (`codegen::grid`), the interpreter into its fast path (`interpret::grid`); the
//! closed-form centroids' coefficients ([`max_centroid_sums`], [`sum_centroid_tables`]) are
//! computed here once for both.

use crate::model::*;

/// Largest number of inputs the grid strategy unrolls (`2^n` firing cells).
const MAX_INPUTS: usize = 8;
/// Largest number of grid cells (the look-up tables hold one entry per cell per output).
const MAX_CELLS: usize = 1 << 20;

/// A system whose rules are a grid over triangular-partition inputs.
pub(crate) struct Grid {
    /// Terms per input.
    pub(crate) m: Vec<usize>,
    /// Cell index stride of each input (the last input varies fastest).
    pub(crate) strides: Vec<usize>,
    /// Per output, per cell: `(term, weight)` of the rule concluding it, if any.
    pub(crate) by_output: Vec<Vec<Option<(usize, f64)>>>,
    /// For product AND: the order in which the rules multiply the inputs.
    pub(crate) and_order: Vec<usize>,
}

/// Whether `ops` are among the operators the grid strategy is written for (see
/// [`Grid::detect`]).
pub(crate) fn classic_operators(ops: &Operators) -> bool {
    ops.activation == Activation::General
        && matches!(ops.and, AndOp::Min | AndOp::Product)
        && matches!(ops.implication, Implication::Min | Implication::Product)
        && matches!(
            ops.aggregation,
            Aggregation::Max | Aggregation::Sum | Aggregation::BoundedSum | Aggregation::ProbSum
        )
}

/// The peaks of a triangular partition.
pub(crate) fn peaks(v: &Variable) -> Vec<f64> {
    v.terms
        .iter()
        .map(|t| match t.shape {
            Shape::Triangle { b, .. } => b,
            _ => f64::NAN,
        })
        .collect()
}

impl Grid {
    /// The grid of `sys`, if it has one. Only systems with the classic operators have one
    /// (AND and implication `min` or `product`, aggregation `max`, `sum`, `bounded_sum` or
    /// `probor`, `general` activation): the specialised code of both the generator and the interpreter (and the C
    /// emitter) is written for those.
    pub(crate) fn detect(sys: &System) -> Option<Grid> {
        Grid::detect_with(sys, false)
    }

    /// As [`Grid::detect`], but outputs may set operators of their own (`with ...`), each
    /// among the classic ones: the fixed-point emitter plans every output with its own.
    pub(crate) fn detect_per_output(sys: &System) -> Option<Grid> {
        Grid::detect_with(sys, true)
    }

    fn detect_with(sys: &System, per_output: bool) -> Option<Grid> {
        let n = sys.inputs.len();
        // The grid strategies assume one set of operators for every output (or, per
        // output, classic ones), no Tsukamoto output and no function term (their tables
        // hold numbers, not formulas).
        let ops_ok = if per_output {
            (0..sys.outputs.len()).all(|o| classic_operators(&sys.output_ops(o))) && classic_operators(&sys.ops)
        } else {
            classic_operators(&sys.ops) && !sys.has_output_ops()
        };
        if !ops_ok
            || sys.has_blocks()
            || (0..sys.outputs.len()).any(|o| sys.is_tsukamoto(o) || sys.is_inverse_tsukamoto(o))
        {
            return None;
        }
        let formula = |o: &crate::model::Output| o.var.terms.iter().any(|t| matches!(t.shape, Shape::Function { .. }));
        if sys.outputs.iter().any(formula) {
            return None;
        }
        if n == 0 || n > MAX_INPUTS || !sys.inputs.iter().all(Variable::is_triangular_partition) {
            return None;
        }
        let m: Vec<usize> = sys.inputs.iter().map(|v| v.terms.len()).collect();
        let mut cells = 1usize;
        for &k in &m {
            cells = cells.checked_mul(k)?;
        }
        if cells > MAX_CELLS {
            return None;
        }
        let mut strides = vec![1usize; n];
        for i in (0..n - 1).rev() {
            strides[i] = strides[i + 1] * m[i + 1];
        }
        let mut by_output = vec![vec![None; cells]; sys.outputs.len()];
        let mut and_order: Option<Vec<usize>> = None;
        for rule in &sys.rules {
            let tests: Vec<(usize, usize)> = match &rule.antecedent {
                Antecedent::Is { input, term } if n == 1 => vec![(*input, *term)],
                Antecedent::And(parts) if parts.len() == n => parts
                    .iter()
                    .map(|p| match p {
                        Antecedent::Is { input, term } => Some((*input, *term)),
                        _ => None,
                    })
                    .collect::<Option<_>>()?,
                _ => return None,
            };
            let mut seen = vec![false; n];
            let mut cell = 0;
            for &(i, t) in &tests {
                if i >= n || seen[i] || t >= m[i] {
                    return None;
                }
                seen[i] = true;
                cell += t * strides[i];
            }
            let order: Vec<usize> = tests.iter().map(|&(i, _)| i).collect();
            match &and_order {
                None => and_order = Some(order),
                Some(o) if *o == order => {}
                // min is order-free, and two-factor products commute exactly
                Some(_) if sys.ops.and == AndOp::Min || n <= 2 => {}
                Some(_) => return None,
            }
            if rule.consequents.iter().any(|c| !c.hedges.is_empty()) {
                return None;
            }
            for c in &rule.consequents {
                let slot = by_output.get_mut(c.output)?.get_mut(cell)?;
                if slot.is_some() || c.term >= sys.outputs[c.output].var.terms.len() {
                    return None;
                }
                *slot = Some((c.term, rule.weight));
            }
        }
        Some(Grid {
            m,
            strides,
            by_output,
            and_order: and_order.unwrap_or_else(|| (0..n).collect()),
        })
    }

    /// Number of firing cells (`2^n`).
    pub(crate) fn corners(&self) -> usize {
        1 << self.m.len()
    }

    /// Upper (1) or lower (0) active term of input `i` in corner `j`.
    pub(crate) fn bit(&self, j: usize, i: usize) -> usize {
        (j >> (self.m.len() - 1 - i)) & 1
    }

    /// Cell offset of corner `j` from the lower corner.
    pub(crate) fn offset(&self, j: usize) -> usize {
        (0..self.m.len()).map(|i| self.bit(j, i) * self.strides[i]).sum()
    }
}

/// A sum `Σ c q` of quantities with constant coefficients, in order.
pub(crate) type LinearSum = Vec<(f64, Q)>;

/// A quantity of the max-aggregation closed form, per term `j` or neighbour pair `k`.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Q {
    /// Min implication: `l - l²/2` of term `j`.
    A(usize),
    /// Min implication: `l/2 - l³/6` of term `j`.
    Sm(usize),
    /// Product implication: the level of term `j`.
    L(usize),
    /// The overlap of pair `k` (area part).
    C(usize),
    /// Product implication: the overlap of pair `k` (moment part).
    Cm(usize),
}

/// Keep the terms whose coefficient exceeds `eps` in magnitude (the generator drops the
/// rounding residue of its constant folding the same way).
fn kept(terms: Vec<(f64, Q)>, eps: f64) -> Vec<(f64, Q)> {
    terms.into_iter().filter(|(c, _)| c.abs() > eps).collect()
}

/// The closed-form centroid of a max aggregate over a triangular-partition output with
/// implication `imp`: `(area, moment)` as sums `Σ c q` over the quantities [`Q`] (see
/// `docs/codegen.md`): per term the area and moment of its implied set, minus, per pair of
/// neighbours, the part where both overlap. Moment coefficients below `1e-14` of the
/// universe's scale (rounding residue of the constant folding, e.g. where two widths differ
/// in their last bit) are dropped, zero coefficients everywhere.
pub(crate) fn max_centroid_sums(out: &Output, imp: Implication) -> (LinearSum, LinearSum) {
    let nt = out.var.terms.len();
    let q = peaks(&out.var);
    let h: Vec<f64> = q.windows(2).map(|w| w[1] - w[0]).collect();
    let u = out.var.universe;
    let eps = 1e-14 * u.width() * u.width().max(u.lo.abs().max(u.hi.abs()));
    let (mut area, mut moment) = (Vec::new(), Vec::new());
    for j in 0..nt {
        let hl = if j > 0 { h[j - 1] } else { 0.0 };
        let hr = if j + 1 < nt { h[j] } else { 0.0 };
        let ql = if j > 0 { q[j - 1] } else { 0.0 };
        match imp {
            Implication::Min => {
                let (cs, cg) = (hl * hl, hr * hr);
                area.push((hl + hr, Q::A(j)));
                moment.push((hl * ql + hr * q[j] + cg, Q::A(j)));
                if (cs - cg).abs() > eps {
                    moment.push((cs - cg, Q::Sm(j)));
                }
            }
            _ => {
                area.push((0.5 * (hl + hr), Q::L(j)));
                moment.push((hl * (0.5 * ql + hl / 3.0) + hr * (0.5 * q[j] + hr / 6.0), Q::L(j)));
            }
        }
    }
    for k in 0..nt.saturating_sub(1) {
        match imp {
            Implication::Min => {
                area.push((-h[k], Q::C(k)));
                moment.push((-h[k] * (q[k] + 0.5 * h[k]), Q::C(k)));
            }
            _ => {
                area.push((-1.0, Q::C(k)));
                moment.push((-1.0, Q::Cm(k)));
            }
        }
    }
    (kept(area, 0.0), kept(moment, eps))
}

/// The per-term area, moment and skew coefficient tables of a sum aggregate over a
/// triangular-partition output with implication `imp` (one extra zero entry for "no
/// rule"): the aggregate is a sum, so its area and moment are sums over the firing cells.
pub(crate) fn sum_centroid_tables(out: &Output, imp: Implication) -> [Vec<f64>; 3] {
    let nt = out.var.terms.len();
    let q = peaks(&out.var);
    let h: Vec<f64> = q.windows(2).map(|w| w[1] - w[0]).collect();
    let (mut c1, mut c2, mut c3) = (vec![], vec![], vec![]);
    for j in 0..nt {
        let hl = if j > 0 { h[j - 1] } else { 0.0 };
        let hr = if j + 1 < nt { h[j] } else { 0.0 };
        let ql = if j > 0 { q[j - 1] } else { 0.0 };
        match imp {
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
    [c1, c2, c3]
}

/// The Sugeno tables of an output over `n_in` inputs: the constant part of each term
/// (singleton, constant, a linear term's last coefficient) and, when some term is linear,
/// each term's input coefficients; one extra zero entry each for "no rule".
#[allow(clippy::type_complexity)]
pub(crate) fn sugeno_tables(n_in: usize, out: &Output) -> (Vec<f64>, Option<Vec<Vec<f64>>>) {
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
            .map(|t| match &t.shape {
                Shape::Linear { coeffs } => (0..n_in).map(|i| coeffs.get(i).copied().unwrap_or(0.0)).collect(),
                _ => vec![0.0; n_in],
            })
            .chain([vec![0.0; n_in]])
            .collect()
    });
    (consts, coeffs)
}
