//! Plans shared by the code generator and the interpreter: what is decided once per
//! system, before any evaluation.
//!
//! [`Grid`]: a (possibly partial) grid of AND rules over inputs whose terms are triangular
//! partitions, which is what a rule table gives. The generator turns it into straight-line
//! code (`codegen::grid`), the interpreter into its fast path (`interpret::grid`).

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
    /// The grid of `sys`, if it has one.
    pub(crate) fn detect(sys: &System) -> Option<Grid> {
        let n = sys.inputs.len();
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
