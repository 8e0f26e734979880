//! The interpreter's fast path for grid systems: the plan the generator specialises
//! ([`crate::plan::Grid`]), executed from tables built once when the system is loaded.
//!
//! Each input locates its two active terms by comparisons against the peaks, only the
//! `2^n` firing cells are evaluated, and a triangular-partition output with the exact
//! centroid under max or sum aggregation gets the same closed form as the generated code
//! (`docs/codegen.md`); any other output feeds the firing cells to the kernel. Agrees with
//! the general path and the generated code to rounding (the tests check `1e-12`).

use crate::model::{Aggregation, AndOp, Defuzzifier, Implication, Output, System};
use crate::plan::{max_centroid_sums, peaks, sugeno_tables, sum_centroid_tables, Grid, Q};
use fuzzy_kernel::defuzzify::{self, PwlScratch, SmoothScratch};
use fuzzy_kernel::{ImpliedSet, Mf, Piece};

/// One input: its universe, its peaks and the inverse distances between them.
#[derive(Debug, Clone)]
struct Input {
    lo: f64,
    hi: f64,
    peaks: Vec<f64>,
    inv_widths: Vec<f64>,
    stride: usize,
}

/// How one output is computed from the firing cells.
#[derive(Debug, Clone)]
enum How<'s> {
    /// Always the default (terms and defuzzifier do not match).
    Default,
    /// Sugeno weighted average / sum; per term the constant and input coefficients.
    Sugeno {
        avg: bool,
        consts: Vec<f64>,
        coeffs: Option<Vec<Vec<f64>>>,
    },
    /// Max aggregation, exact centroid, triangular-partition output: `Σ c q` sums.
    MaxCentroid {
        imp: Implication,
        peaks: Vec<f64>,
        area: Vec<(f64, Q)>,
        moment: Vec<(f64, Q)>,
    },
    /// Sum aggregation, exact centroid, triangular-partition output: per-term tables.
    SumCentroid {
        imp: Implication,
        area: Vec<f64>,
        moment: Vec<f64>,
        skew: Vec<f64>,
    },
    /// The kernel's defuzzifier on the firing cells' implied sets.
    Kernel {
        terms: Vec<Mf<'s, f64>>,
        pwl: bool,
        max: bool,
    },
}

/// One output: the consequent term and weight of every cell, and how it is computed.
#[derive(Debug, Clone)]
struct Out<'s> {
    /// Consequent term per cell (`nt`: no rule).
    term: Vec<usize>,
    /// Weight per cell (0: no rule).
    weight: Vec<f64>,
    weighted: bool,
    nt: usize,
    lo: f64,
    hi: f64,
    default: f64,
    how: How<'s>,
}

/// A grid system ready to evaluate.
#[derive(Debug, Clone)]
pub(crate) struct FastGrid<'s> {
    inputs: Vec<Input>,
    and: AndOp,
    and_order: Vec<usize>,
    /// Cell offset of each firing cell from the lower corner, and its bit per input.
    offsets: Vec<usize>,
    bits: Vec<Vec<usize>>,
    outputs: Vec<Out<'s>>,
    imp: fuzzy_kernel::Imp,
    agg: fuzzy_kernel::Agg,
    kind: Option<fuzzy_kernel::Kind>,
    sampling: Option<crate::model::Sampling>,
    // Scratch.
    x: Vec<f64>,
    mu: Vec<[f64; 2]>,
    s: Vec<f64>,
    levels: Vec<f64>,
    q: Vec<f64>,
    sets: Vec<ImpliedSet<f64>>,
    points: Vec<f64>,
    lines: Vec<(f64, f64)>,
    splits: Vec<f64>,
    pieces: Vec<Piece<f64>>,
}

impl<'s> FastGrid<'s> {
    /// The fast path of `sys`, if its rules form a grid.
    pub(crate) fn new(sys: &'s System) -> Option<FastGrid<'s>> {
        let g = Grid::detect(sys)?;
        let n = g.m.len();
        let nc = g.corners();
        let inputs = sys
            .inputs
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let p = peaks(v);
                Input {
                    lo: v.universe.lo,
                    hi: v.universe.hi,
                    inv_widths: p.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect(),
                    peaks: p,
                    stride: g.strides[i],
                }
            })
            .collect();
        let outputs: Vec<Out<'s>> = sys
            .outputs
            .iter()
            .enumerate()
            .map(|(o, out)| output(sys, &g, o, out))
            .collect();
        let mut sizes = fuzzy_kernel::Sizes {
            points: 0,
            lines: 0,
            splits: 0,
            pieces: 0,
        };
        for (out, plan) in sys.outputs.iter().zip(&outputs) {
            if let How::Kernel { max, .. } = plan.how {
                let k = if max { plan.nt } else { nc };
                let s = super::scratch_sizes(out, sys.ops, k);
                sizes.points = sizes.points.max(s.points);
                sizes.lines = sizes.lines.max(s.lines);
                sizes.splits = sizes.splits.max(s.splits);
                sizes.pieces = sizes.pieces.max(s.pieces);
            }
        }
        let max_nt = outputs.iter().map(|o| o.nt).max().unwrap_or(0);
        Some(FastGrid {
            inputs,
            and: sys.ops.and,
            offsets: (0..nc).map(|j| g.offset(j)).collect(),
            bits: (0..nc).map(|j| (0..n).map(|i| g.bit(j, i)).collect()).collect(),
            and_order: g.and_order.clone(),
            outputs,
            // The grid holds the classic (named) operators only (`Grid::detect`).
            imp: sys.ops.implication.named()?,
            agg: sys.ops.aggregation.named()?,
            kind: sys.ops.defuzzifier.kind(),
            sampling: sys.ops.defuzzifier.resolution(),
            x: vec![0.0; n],
            mu: vec![[0.0; 2]; n],
            s: vec![0.0; nc],
            levels: vec![0.0; max_nt + 1],
            q: vec![0.0; 2 * max_nt + 2],
            sets: Vec::with_capacity(nc.max(max_nt)),
            points: vec![0.0; sizes.points],
            lines: vec![(0.0, 0.0); sizes.lines],
            splits: vec![0.0; sizes.splits],
            pieces: vec![Piece::ZERO; sizes.pieces],
        })
    }

    /// Every output at `inputs` (no NaN among them; the caller checked arity and NaN).
    pub(crate) fn evaluate(&mut self, inputs: &[f64], out: &mut [f64]) {
        let base = self.fire(inputs);
        for (o, v) in out.iter_mut().enumerate().take(self.outputs.len()) {
            *v = self.output(o, base);
        }
    }

    /// Output `o` only at `inputs` (no NaN among them).
    pub(crate) fn evaluate_output(&mut self, o: usize, inputs: &[f64]) -> f64 {
        let base = self.fire(inputs);
        self.output(o, base)
    }

    /// Clip, locate the active terms, and compute the strength of every firing cell;
    /// returns the cell index of the lower corner.
    fn fire(&mut self, inputs: &[f64]) -> usize {
        let mut base = 0;
        for (i, v) in self.inputs.iter().enumerate() {
            let x = inputs[i];
            let x = if x < v.lo {
                v.lo
            } else if x > v.hi {
                v.hi
            } else {
                x
            };
            let p = &v.peaks;
            let k = p[1..p.len() - 1].iter().map(|&q| usize::from(x >= q)).sum::<usize>();
            let r = v.inv_widths[k];
            self.x[i] = x;
            self.mu[i] = [(p[k + 1] - x) * r, (x - p[k]) * r];
            base += k * v.stride;
        }
        for (j, s) in self.s.iter_mut().enumerate() {
            let bits = &self.bits[j];
            let mut it = self.and_order.iter().map(|&i| self.mu[i][bits[i]]);
            let first = it.next().unwrap_or(0.0);
            *s = match self.and {
                AndOp::Min => it.fold(first, min),
                _ => it.fold(first, |a, b| a * b),
            };
        }
        base
    }

    /// Firing cell `j`: its consequent term and strength for output `out`.
    #[inline]
    fn corner(&self, out: &Out<'_>, base: usize, j: usize) -> (usize, f64) {
        let cell = base + self.offsets[j];
        let s = if out.weighted {
            self.s[j] * out.weight[cell]
        } else {
            self.s[j]
        };
        (out.term[cell], s)
    }

    fn output(&mut self, o: usize, base: usize) -> f64 {
        let out = &self.outputs[o];
        let nc = self.s.len();
        let finish = |v: f64| {
            let v = if v < out.lo {
                out.lo
            } else if v > out.hi {
                out.hi
            } else {
                v
            };
            if v.is_finite() {
                v
            } else {
                out.default
            }
        };
        match &out.how {
            How::Default => out.default,
            How::Sugeno { avg, consts, coeffs } => {
                let (mut sw, mut swz) = (0.0f64, 0.0f64);
                for j in 0..nc {
                    let (t, w) = self.corner(out, base, j);
                    if w > 0.0 {
                        let z = match coeffs {
                            Some(k) => {
                                let mut acc = 0.0;
                                for (c, x) in k[t].iter().zip(&self.x) {
                                    acc += c * x;
                                }
                                acc + consts[t]
                            }
                            None => consts[t],
                        };
                        sw += w;
                        swz += w * z;
                    }
                }
                if !super::positive(sw) {
                    return out.default;
                }
                let v = if *avg { swz / sw } else { swz };
                if v.is_finite() {
                    v
                } else {
                    out.default
                }
            }
            How::MaxCentroid {
                imp,
                peaks: hs,
                area,
                moment,
            } => {
                let nt = out.nt;
                let mut levels = std::mem::take(&mut self.levels);
                levels.iter_mut().for_each(|l| *l = 0.0);
                for j in 0..nc {
                    let (t, s) = self.corner(out, base, j);
                    levels[t] = max(levels[t], s);
                }
                // The quantities: per term `A` / `L` at `q[j]`, `Sm` at `q[nt + j]`; per
                // pair `C` at `q[2 nt + k]`, `Cm` at `q[3 nt + k]`.
                let mut q = std::mem::take(&mut self.q);
                q.resize(4 * nt + 2, 0.0);
                for j in 0..nt {
                    let l = levels[j];
                    match *imp {
                        Implication::Min => {
                            q[j] = l * (1.0 - 0.5 * l);
                            q[nt + j] = l * (0.5 - l * l * (1.0 / 6.0));
                        }
                        _ => q[j] = l,
                    }
                }
                for k in 0..nt.saturating_sub(1) {
                    let (a, b) = (levels[k], levels[k + 1]);
                    match *imp {
                        Implication::Min => {
                            let c = min(min(a, b), 0.5);
                            q[2 * nt + k] = c - c * c;
                        }
                        _ => {
                            let h = hs[k + 1] - hs[k];
                            let s = a + b;
                            let (c, m) = if s > 0.0 {
                                let r = 0.5 * h * (a * b / s);
                                (r, r * (hs[k] + h * (1.0 + a / s) * (1.0 / 3.0)))
                            } else {
                                (0.0, 0.0)
                            };
                            q[2 * nt + k] = c;
                            q[3 * nt + k] = m;
                        }
                    }
                }
                let at = |x: &Q| match *x {
                    Q::A(j) | Q::L(j) => q[j],
                    Q::Sm(j) => q[nt + j],
                    Q::C(k) => q[2 * nt + k],
                    Q::Cm(k) => q[3 * nt + k],
                };
                let a = linear_sum(area, &at);
                let m = linear_sum(moment, &at);
                self.levels = levels;
                self.q = q;
                if !super::positive(a) {
                    return out.default;
                }
                finish(m / a)
            }
            How::SumCentroid {
                imp,
                area,
                moment,
                skew,
            } => {
                let (mut a, mut m) = (0.0f64, 0.0f64);
                for j in 0..nc {
                    let (t, w) = self.corner(out, base, j);
                    match *imp {
                        Implication::Min => {
                            let aw = w * (1.0 - 0.5 * w);
                            a += area[t] * aw;
                            m += moment[t] * aw + skew[t] * (w * (0.5 - w * w * (1.0 / 6.0)));
                        }
                        _ => {
                            a += area[t] * w;
                            m += moment[t] * w;
                        }
                    }
                }
                if !super::positive(a) {
                    return out.default;
                }
                finish(m / a)
            }
            How::Kernel {
                terms,
                pwl,
                max: by_term,
            } => {
                let mut sets = std::mem::take(&mut self.sets);
                sets.clear();
                if *by_term {
                    let mut levels = std::mem::take(&mut self.levels);
                    levels.iter_mut().for_each(|l| *l = 0.0);
                    for j in 0..nc {
                        let (t, s) = self.corner(out, base, j);
                        levels[t] = max(levels[t], s);
                    }
                    sets.extend((0..out.nt).map(|t| ImpliedSet::new(t, levels[t])));
                    self.levels = levels;
                } else {
                    sets.extend((0..nc).map(|j| {
                        let (t, s) = self.corner(out, base, j);
                        ImpliedSet::new(t, s)
                    }));
                }
                let (imp, agg) = (self.imp, self.agg);
                let kind = self.kind.unwrap_or(fuzzy_kernel::Kind::Mean);
                let v = if let Some(s) = self.sampling {
                    let f = |y: f64| fuzzy_kernel::aggregate_at(terms, &sets, imp, agg, y);
                    defuzzify::sampled(&f, out.lo, out.hi, s.n, s.grid.kernel(), kind)
                } else if *pwl {
                    let mut scratch = PwlScratch {
                        points: &mut self.points,
                        lines: &mut self.lines,
                        splits: &mut self.splits,
                    };
                    defuzzify::pwl(terms, &sets, imp, agg, out.lo, out.hi, kind, &mut scratch)
                } else {
                    let mut scratch = SmoothScratch {
                        points: &mut self.points,
                        pieces: &mut self.pieces,
                    };
                    defuzzify::smooth(terms, &sets, imp, agg, out.lo, out.hi, kind, &mut scratch)
                };
                self.sets = sets;
                fuzzy_kernel::finish(v, out.lo, out.hi, out.default)
            }
        }
    }
}

/// `a` if `a < b` else `b` (the generated code's select; no NaN reaches it).
#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// `a` if `a > b` else `b`.
#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// `Σ c q` in order (the coefficients the plan kept).
#[inline]
fn linear_sum(terms: &[(f64, Q)], at: &impl Fn(&Q) -> f64) -> f64 {
    let mut it = terms.iter();
    let Some((c, q)) = it.next() else { return 0.0 };
    let mut acc = c * at(q);
    for (c, q) in it {
        acc += c * at(q);
    }
    acc
}

/// The plan of output `o`.
fn output<'s>(sys: &System, g: &Grid, o: usize, out: &'s Output) -> Out<'s> {
    let cells = &g.by_output[o];
    let nt = out.var.terms.len();
    let sugeno = sys.ops.defuzzifier.is_sugeno();
    let weighted = sugeno || cells.iter().any(|c| matches!(c, Some((_, w)) if *w != 1.0));
    let ops = sys.ops;
    let all_sugeno = out.var.terms.iter().all(|t| t.shape.is_sugeno());
    let any_sugeno = out.var.terms.iter().any(|t| t.shape.is_sugeno());
    let how = if sugeno {
        if all_sugeno {
            sugeno_plan(sys, out)
        } else {
            How::Default
        }
    } else if any_sugeno {
        How::Default
    } else {
        let partition = out.var.is_triangular_partition();
        let exact = ops.defuzzifier == Defuzzifier::Centroid(None);
        if partition && exact && ops.aggregation == Aggregation::Max {
            max_plan(out, ops.implication)
        } else if partition && exact && ops.aggregation == Aggregation::Sum {
            sum_plan(out, ops.implication)
        } else {
            How::Kernel {
                terms: out.var.terms.iter().map(|t| t.shape.to_mf()).collect(),
                pwl: ops.aggregation != Aggregation::ProbSum
                    && out.var.terms.iter().all(|t| t.shape.is_piecewise_linear()),
                max: ops.aggregation == Aggregation::Max,
            }
        }
    };
    Out {
        term: cells.iter().map(|c| c.map_or(nt, |(t, _)| t)).collect(),
        weight: cells.iter().map(|c| c.map_or(0.0, |(_, w)| w)).collect(),
        weighted,
        nt,
        lo: out.var.universe.lo,
        hi: out.var.universe.hi,
        default: out.default,
        how,
    }
}

fn sugeno_plan(sys: &System, out: &Output) -> How<'static> {
    let (consts, coeffs) = sugeno_tables(sys.inputs.len(), out);
    How::Sugeno {
        avg: sys.ops.defuzzifier == Defuzzifier::WeightedAverage,
        consts,
        coeffs,
    }
}

/// The closed-form centroid of a max aggregate over a triangular-partition output (the
/// sums the generator emits).
fn max_plan(out: &Output, imp: Implication) -> How<'static> {
    let (area, moment) = max_centroid_sums(out, imp);
    How::MaxCentroid {
        imp,
        peaks: peaks(&out.var),
        area,
        moment,
    }
}

/// The per-term tables of a sum aggregate over a triangular-partition output.
fn sum_plan(out: &Output, imp: Implication) -> How<'static> {
    let [area, moment, skew] = sum_centroid_tables(out, imp);
    How::SumCentroid {
        imp,
        area,
        moment,
        skew,
    }
}
