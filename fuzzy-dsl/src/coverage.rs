//! Whole-space coverage: the regions of the input box where no rule concluding about an
//! output can fire, so that output takes its `default` there.
//!
//! # Method (exact)
//!
//! Whether a rule fires (strength > 0) depends only on which of its input terms are
//! *positive* (`μ > 0`) and which are *below one* (`μ < 1`, what `not` needs): with
//! `μ ∈ [0, 1]`, for min and product AND, max and probabilistic-sum OR,
//!
//! - `a and b > 0` ⇔ both `> 0`; `a or b > 0` ⇔ either `> 0`; `not a > 0` ⇔ `a < 1`;
//! - `a and b < 1` ⇔ either `< 1`; `a or b < 1` ⇔ both `< 1`; `not a < 1` ⇔ `a > 0`;
//!
//! and a rule with weight 0 never fires. Each input's axis is cut at the breakpoints of the
//! terms the rules use into *atoms* (the breakpoints themselves and the open intervals
//! between them), on each of which every term is either positive or not, and below one or
//! not: exactly for piecewise-linear shapes (a line with values in `[0, 1]` cannot touch 0
//! or 1 inside an open interval) and for the splines; the other smooth shapes are positive
//! everywhere (a `dsigmoid` except where its two sigmoids are equal) and reach 1 only at
//! their centre (a `gauss2` on `[mean1, mean2]`). These are the mathematical values: a
//! membership that underflows to 0 in `f64` far from its centre still counts as positive.
//!
//! Each rule's condition becomes a union of boxes of atoms (its disjunctive normal form,
//! with tests of one input intersected). The uncovered set is then found by a sweep over
//! the first input, grouping its atoms by the set of boxes that contain them, and recursing
//! on the next input once per distinct group (memoised), so the cost grows with the number
//! of atoms and boxes, not their product: one input with 10,000 terms and one rule is one
//! sweep over 20,000 atoms.

use crate::model::{Antecedent, Rule, Shape, Variable};
use std::collections::{BTreeMap, HashMap};
use std::rc::Rc;

/// Above this many boxes in one rule's condition (a long `and` of `or`s), coverage is not
/// judged for that output rather than risk time and memory.
const MAX_CUBES_PER_RULE: usize = 4096;
/// At most this many uncovered regions are listed per output.
pub const MAX_REGIONS: usize = 64;

/// One side of a region: an interval of one input, with open or closed ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Side {
    /// Lower end.
    pub lo: f64,
    /// Whether `lo` belongs to the interval.
    pub lo_closed: bool,
    /// Upper end.
    pub hi: f64,
    /// Whether `hi` belongs to the interval.
    pub hi_closed: bool,
}

impl Side {
    /// The interval as text: `= 4` for a single point, else `[4, 6)` and the like.
    pub fn text(&self) -> String {
        if self.lo == self.hi {
            return format!("= {}", self.lo);
        }
        format!(
            "in {}{}, {}{}",
            if self.lo_closed { '[' } else { '(' },
            self.lo,
            self.hi,
            if self.hi_closed { ']' } else { ')' }
        )
    }

    /// A point inside the interval.
    pub fn inner_point(&self) -> f64 {
        if self.lo == self.hi {
            self.lo
        } else {
            0.5 * self.lo + 0.5 * self.hi
        }
    }
}

/// A box of the input space: one [`Side`] per input, in declaration order.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// One interval per input.
    pub sides: Vec<Side>,
}

impl Region {
    /// `e in [0, 1], de = 0`.
    pub fn text(&self, inputs: &[Variable]) -> String {
        inputs
            .iter()
            .zip(&self.sides)
            .map(|(v, s)| format!("{} {}", v.name, s.text()))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The uncovered part of the input box for one output.
#[derive(Debug, Clone, PartialEq)]
pub enum Coverage {
    /// Some rule fires everywhere.
    Complete,
    /// No rule fires in these regions (at most [`MAX_REGIONS`]; `more` says whether the
    /// list was cut).
    Gaps {
        /// The regions, disjoint.
        regions: Vec<Region>,
        /// Whether there are more regions than listed.
        more: bool,
    },
    /// Some rule's condition is too large to expand; nothing is claimed.
    Unknown,
}

/// The regions of the input box where no rule concluding about output `output` fires.
pub fn uncovered(inputs: &[Variable], rules: &[Rule], output: usize) -> Coverage {
    let rules: Vec<&Rule> = rules
        .iter()
        .filter(|r| r.weight > 0.0 && r.consequents.iter().any(|c| c.output == output))
        .collect();
    let axes: Vec<Axis> = inputs
        .iter()
        .enumerate()
        .map(|(i, v)| Axis::new(v, rules.iter().flat_map(|r| used_terms(&r.antecedent, i))))
        .collect();
    let mut lits = Literals {
        inputs,
        axes: &axes,
        cache: HashMap::new(),
    };
    let mut cubes: Vec<Cube> = Vec::new();
    for r in &rules {
        match lits.dnf(&r.antecedent, false) {
            Some(cs) => cubes.extend(cs),
            None => return Coverage::Unknown,
        }
    }
    let mut sweep = Sweep {
        axes: &axes,
        cubes: &cubes,
        memo: HashMap::new(),
        budget: MAX_REGIONS * 64,
    };
    let all: Vec<u32> = (0..cubes.len() as u32).collect();
    let boxes = sweep.uncovered(0, &all);
    let truncated = sweep.budget == 0;
    let mut boxes: Vec<AtomBox> = boxes.as_ref().clone();
    merge_boxes(&mut boxes, axes.len());
    if boxes.is_empty() && !truncated {
        return Coverage::Complete;
    }
    boxes.sort();
    let more = truncated || boxes.len() > MAX_REGIONS;
    boxes.truncate(MAX_REGIONS);
    Coverage::Gaps {
        regions: boxes
            .iter()
            .map(|b| Region {
                sides: b.iter().zip(&axes).map(|(&(i, j), a)| a.side(i, j)).collect(),
            })
            .collect(),
        more,
    }
}

/// The terms of input `input` that a condition tests.
fn used_terms(a: &Antecedent, input: usize) -> Vec<usize> {
    let mut out = Vec::new();
    fn go(a: &Antecedent, input: usize, out: &mut Vec<usize>) {
        match a {
            Antecedent::Is { input: i, term } if *i == input => out.push(*term),
            Antecedent::Is { .. } | Antecedent::Output { .. } | Antecedent::Any { .. } => {}
            Antecedent::Not(x) | Antecedent::Hedge(_, x) | Antecedent::HedgeFunction(_, x) => go(x, input, out),
            Antecedent::And(ps) | Antecedent::Or(ps) => ps.iter().for_each(|p| go(p, input, out)),
        }
    }
    go(a, input, &mut out);
    out
}

/// Where a term's positivity or being 1 may change.
fn breakpoints(shape: &Shape) -> Vec<f64> {
    match *shape {
        Shape::Points { ref points } => points.iter().map(|p| p.0).collect(),
        Shape::DiffSigmoid {
            slope1,
            center1,
            slope2,
            center2,
        } => dsigmoid_zero(slope1, center1, slope2, center2).into_iter().collect(),
        Shape::Gaussian { mean, .. } => vec![mean],
        Shape::Bell { c, .. } => vec![c],
        Shape::Gauss2 { mean1, mean2, .. } => vec![mean1, mean2],
        Shape::Cosine { center, width } => vec![center - 0.5 * width, center, center + 0.5 * width],
        Shape::Spike { center, .. } => vec![center],
        Shape::SemiEllipse { start, end } => vec![start, 0.5 * start + 0.5 * end, end],
        Shape::Concave { end, .. } => vec![end],
        Shape::Sigmoid { .. }
        | Shape::ProdSigmoid { .. }
        | Shape::Constant { .. }
        | Shape::Linear { .. }
        | Shape::Function { .. } => vec![],
        _ => shape.params(),
    }
}

/// Where a `dsigmoid` is 0: where its two sigmoids are equal (none for equal slopes).
fn dsigmoid_zero(slope1: f64, center1: f64, slope2: f64, center2: f64) -> Option<f64> {
    let x = (slope1 * center1 - slope2 * center2) / (slope1 - slope2);
    (slope1 != slope2 && x.is_finite()).then_some(x)
}

/// `(μ(x) > 0, μ(x) == 1)`, mathematically (see the module documentation).
fn predicates(shape: &Shape, x: f64) -> (bool, bool) {
    match *shape {
        Shape::Triangle { .. }
        | Shape::Trapezoid { .. }
        | Shape::Ramp { .. }
        | Shape::Rectangle { .. }
        | Shape::Binary { .. }
        | Shape::Points { .. }
        | Shape::Singleton { .. } => {
            let m = crate::interpret::membership(shape, x);
            (m > 0.0, m >= 1.0)
        }
        Shape::Gaussian { mean, .. } => (true, x == mean),
        Shape::Bell { c, .. } => (true, x == c),
        Shape::Sigmoid { .. } | Shape::ProdSigmoid { .. } => (true, false),
        Shape::Gauss2 { mean1, mean2, .. } => (true, mean1 <= x && x <= mean2),
        Shape::DiffSigmoid {
            slope1,
            center1,
            slope2,
            center2,
        } => (dsigmoid_zero(slope1, center1, slope2, center2) != Some(x), false),
        Shape::SShape { a, b } => (x > a, x >= b),
        Shape::ZShape { a, b } => (x < b, x <= a),
        Shape::PiShape { a, b, c, d } => (a < x && x < d, b <= x && x <= c),
        Shape::Cosine { center, width } => ((x - center).abs() < 0.5 * width, x == center),
        Shape::Spike { center, .. } => (true, x == center),
        Shape::SemiEllipse { start, end } => (start < x && x < end, x == 0.5 * start + 0.5 * end),
        Shape::Arc { start, end } => (
            (start < end && x > start) || (start > end && x < start),
            (start < end && x >= end) || (start > end && x <= end),
        ),
        Shape::Concave { inflection, end } => (true, (inflection < end && x >= end) || (inflection > end && x <= end)),
        // A formula's membership is not analysed: taken as positive (and never 1)
        // everywhere, so that a rule testing it is never said not to fire.
        Shape::Function { membership: true, .. } => (true, false),
        Shape::Constant { .. } | Shape::Linear { .. } | Shape::Function { .. } => (false, false),
    }
}

/// An inclusive range of atom indices.
type Range = (u32, u32);
/// Sorted, disjoint, non-adjacent ranges.
type Set = Vec<Range>;
/// A box: for each constrained input, its set of atoms (absent: the whole axis).
type Cube = BTreeMap<usize, Set>;
/// An uncovered box: one atom range per input.
type AtomBox = Vec<Range>;

/// One input's axis cut into atoms: atom `2k` is breakpoint `k`, atom `2k + 1` the open
/// interval between breakpoints `k` and `k + 1`.
struct Axis {
    bps: Vec<f64>,
}

impl Axis {
    fn new(v: &Variable, terms: impl Iterator<Item = usize>) -> Axis {
        let u = v.universe;
        let mut bps: Vec<f64> = terms
            .flat_map(|t| breakpoints(&v.terms[t].shape))
            .filter(|p| *p > u.lo && *p < u.hi)
            .collect();
        bps.push(u.lo);
        bps.push(u.hi);
        bps.sort_by(f64::total_cmp);
        bps.dedup();
        Axis { bps }
    }

    fn atoms(&self) -> u32 {
        (2 * self.bps.len() - 1) as u32
    }

    /// A point of atom `i`.
    fn point(&self, i: u32) -> f64 {
        let k = (i / 2) as usize;
        if i % 2 == 0 {
            self.bps[k]
        } else {
            0.5 * self.bps[k] + 0.5 * self.bps[k + 1]
        }
    }

    /// The interval made of atoms `i..=j`.
    fn side(&self, i: u32, j: u32) -> Side {
        Side {
            lo: self.bps[(i / 2) as usize],
            lo_closed: i % 2 == 0,
            hi: self.bps[j.div_ceil(2) as usize],
            hi_closed: j % 2 == 0,
        }
    }

    /// The atoms (as a range) whose points lie in `[lo, hi]`.
    fn span(&self, lo: f64, hi: f64) -> Range {
        let k_lo = self.bps.partition_point(|&b| b < lo);
        let k_hi = self.bps.partition_point(|&b| b <= hi);
        // Atoms from the interval before the first breakpoint >= lo, to the one after the
        // last breakpoint <= hi.
        let first = (2 * k_lo as u32).saturating_sub(1);
        let last = (2 * k_hi as u32).min(self.atoms() - 1);
        (first, last)
    }
}

/// The atom sets of `input is term` (positive) and `input is not term` (below one).
struct Literals<'a> {
    inputs: &'a [Variable],
    axes: &'a [Axis],
    cache: HashMap<(usize, usize), Rc<(Set, Set)>>,
}

impl Literals<'_> {
    /// Evaluate a term on its axis: exact on every atom inside its breakpoints' hull, and
    /// constant on each side outside it.
    fn sets(&mut self, input: usize, term: usize) -> Rc<(Set, Set)> {
        if let Some(s) = self.cache.get(&(input, term)) {
            return s.clone();
        }
        let shape = &self.inputs[input].terms[term].shape;
        let axis = &self.axes[input];
        let n = axis.atoms();
        let bps = breakpoints(shape);
        let (lo, hi) = bps
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &b| (l.min(b), h.max(b)));
        let (first, last) = if lo <= hi { axis.span(lo, hi) } else { (0, 0) };
        let mut pos = SetBuilder::default();
        let mut below = SetBuilder::default();
        let mut put = |i: u32, j: u32, x: f64| {
            let (p, one) = predicates(shape, x);
            if p {
                pos.push(i, j);
            }
            if !one {
                below.push(i, j);
            }
        };
        if first > 0 {
            put(0, first - 1, axis.point(first - 1));
        }
        for i in first..=last.min(n - 1) {
            put(i, i, axis.point(i));
        }
        if last + 1 < n {
            put(last + 1, n - 1, axis.point(last + 1));
        }
        let s = Rc::new((pos.0, below.0));
        self.cache.insert((input, term), s.clone());
        s
    }

    /// The condition (or its negation: "below one") as a union of boxes; `None` when too
    /// large.
    fn dnf(&mut self, a: &Antecedent, negated: bool) -> Option<Vec<Cube>> {
        Some(match a {
            Antecedent::Is { input, term } => {
                let sets = self.sets(*input, *term);
                let set = if negated { &sets.1 } else { &sets.0 };
                if set.is_empty() {
                    vec![]
                } else {
                    vec![Cube::from([(*input, set.clone())])]
                }
            }
            // Where an output's term is active depends on other rules: coverage unknown.
            Antecedent::Output { .. } => return None,
            Antecedent::Not(inner) => self.dnf(inner, !negated)?,
            // Every hedge but `not` keeps 0 and 1 and nothing else there: the same boxes.
            Antecedent::Hedge(_, inner) => self.dnf(inner, negated)?,
            // An expression hedge need not keep 0 and 1: coverage unknown.
            Antecedent::HedgeFunction(..) => return None,
            // `any` is 1 everywhere: positive on the whole box, below one nowhere.
            Antecedent::Any { .. } => {
                if negated {
                    vec![]
                } else {
                    vec![Cube::new()]
                }
            }
            Antecedent::And(ps) | Antecedent::Or(ps) => {
                let parts: Vec<Vec<Cube>> = ps.iter().map(|p| self.dnf(p, negated)).collect::<Option<_>>()?;
                // `and` (or a negated `or`) intersects; `or` (or a negated `and`) unites.
                if matches!(a, Antecedent::And(_)) != negated {
                    product(parts)?
                } else {
                    union(parts.into_iter().flatten().collect())
                }
            }
        })
    }
}

#[derive(Default)]
struct SetBuilder(Set);

impl SetBuilder {
    fn push(&mut self, i: u32, j: u32) {
        match self.0.last_mut() {
            Some(last) if last.1 + 1 >= i => last.1 = last.1.max(j),
            _ => self.0.push((i, j)),
        }
    }
}

fn intersect(a: &Set, b: &Set) -> Set {
    let (mut i, mut j, mut out) = (0, 0, SetBuilder::default());
    while i < a.len() && j < b.len() {
        let lo = a[i].0.max(b[j].0);
        let hi = a[i].1.min(b[j].1);
        if lo <= hi {
            out.push(lo, hi);
        }
        if a[i].1 < b[j].1 {
            i += 1;
        } else {
            j += 1;
        }
    }
    out.0
}

fn unite(a: &Set, b: &Set) -> Set {
    let mut all: Vec<Range> = a.iter().chain(b).copied().collect();
    all.sort_unstable();
    let mut out = SetBuilder::default();
    for (i, j) in all {
        out.push(i, j);
    }
    out.0
}

/// The intersection of unions of boxes, expanded.
fn product(parts: Vec<Vec<Cube>>) -> Option<Vec<Cube>> {
    let mut acc: Vec<Cube> = vec![Cube::new()];
    for part in parts {
        let mut next = Vec::new();
        for a in &acc {
            for b in &part {
                let mut c = a.clone();
                let mut empty = false;
                for (k, s) in b {
                    let merged = match c.get(k) {
                        Some(t) => intersect(t, s),
                        None => s.clone(),
                    };
                    empty |= merged.is_empty();
                    c.insert(*k, merged);
                }
                if !empty {
                    next.push(c);
                }
            }
            if next.len() > MAX_CUBES_PER_RULE {
                return None;
            }
        }
        acc = union(next);
    }
    Some(acc)
}

/// A union of boxes, simplified: a box that is the whole space absorbs the rest, and boxes
/// that constrain the same single input are merged into one.
fn union(cubes: Vec<Cube>) -> Vec<Cube> {
    if let Some(whole) = cubes.iter().find(|c| c.is_empty()) {
        return vec![whole.clone()];
    }
    let mut single: BTreeMap<usize, Set> = BTreeMap::new();
    let mut out = Vec::new();
    for c in cubes {
        if c.len() == 1 {
            let (k, s) = c.into_iter().next().expect("one entry");
            let merged = match single.remove(&k) {
                Some(t) => unite(&t, &s),
                None => s,
            };
            single.insert(k, merged);
        } else {
            out.push(c);
        }
    }
    out.extend(single.into_iter().map(|(k, s)| Cube::from([(k, s)])));
    out
}

struct Sweep<'a> {
    axes: &'a [Axis],
    cubes: &'a [Cube],
    memo: HashMap<(usize, Vec<u32>), Rc<Vec<AtomBox>>>,
    /// Boxes still allowed to be produced; 0 means the search was cut.
    budget: usize,
}

impl Sweep<'_> {
    /// The boxes of axes `d..` that no cube of `active` covers.
    fn uncovered(&mut self, d: usize, active: &[u32]) -> Rc<Vec<AtomBox>> {
        let rest = self.axes.len() - d;
        if active.is_empty() {
            let whole: AtomBox = self.axes[d..].iter().map(|a| (0, a.atoms() - 1)).collect();
            self.budget = self.budget.saturating_sub(1);
            return Rc::new(vec![whole]);
        }
        if rest == 0
            || active
                .iter()
                .any(|&c| self.cubes[c as usize].range(d..).next().is_none())
        {
            return Rc::new(vec![]);
        }
        let key = (d, active.to_vec());
        if let Some(r) = self.memo.get(&key) {
            return r.clone();
        }
        let n = self.axes[d].atoms();
        // Events: where each cube starts and stops containing the atoms of axis d.
        let mut events: Vec<(u32, bool, u32)> = Vec::new();
        for &c in active {
            match self.cubes[c as usize].get(&d) {
                Some(set) => {
                    for &(i, j) in set {
                        events.push((i, true, c));
                        events.push((j + 1, false, c));
                    }
                }
                None => events.push((0, true, c)),
            }
        }
        events.sort_unstable();
        let mut current: Vec<u32> = Vec::new();
        let mut out: Vec<AtomBox> = Vec::new();
        let mut pos = 0u32;
        let mut e = 0;
        while pos < n && self.budget > 0 {
            while e < events.len() && events[e].0 == pos {
                let (_, start, c) = events[e];
                if start {
                    current.push(c);
                } else if let Some(k) = current.iter().position(|&x| x == c) {
                    current.swap_remove(k);
                }
                e += 1;
            }
            let next = events.get(e).map_or(n, |ev| ev.0.min(n));
            let mut group = current.clone();
            group.sort_unstable();
            let sub = self.uncovered(d + 1, &group);
            for b in sub.iter() {
                let mut full = Vec::with_capacity(rest);
                full.push((pos, next - 1));
                full.extend_from_slice(b);
                out.push(full);
            }
            pos = next;
        }
        let r = Rc::new(out);
        self.memo.insert(key, r.clone());
        r
    }
}

/// Merge boxes that agree on every axis but one, where they are adjacent.
fn merge_boxes(boxes: &mut Vec<AtomBox>, dims: usize) {
    for _pass in 0..2 {
        for d in 0..dims {
            let mut groups: BTreeMap<Vec<Range>, Vec<Range>> = BTreeMap::new();
            for b in boxes.drain(..) {
                let mut key = b.clone();
                let r = key.remove(d);
                groups.entry(key).or_default().push(r);
            }
            for (key, mut rs) in groups {
                rs.sort_unstable();
                let mut merged = SetBuilder::default();
                for (i, j) in rs {
                    merged.push(i, j);
                }
                for r in merged.0 {
                    let mut b = key.clone();
                    b.insert(d, r);
                    boxes.push(b);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(src: &str) -> crate::System {
        let (m, _) = crate::load("t.fz", src).unwrap_or_else(|e| panic!("{e}"));
        m.systems.into_iter().next().unwrap()
    }

    fn gaps(src: &str) -> Vec<String> {
        let s = load(src);
        match uncovered(&s.inputs, &s.rules, 0) {
            Coverage::Complete => vec![],
            Coverage::Gaps { regions, .. } => regions.iter().map(|r| r.text(&s.inputs)).collect(),
            Coverage::Unknown => vec!["unknown".into()],
        }
    }

    #[test]
    fn missing_table_row_is_a_line() {
        let g = gaps(
            "system s { input a in [-1, 1] = triangles(N, Z, P) input b in [-1, 1] = triangles(N, Z, P)
             output u in [0, 1] = triangles(l, h)
             table u { b \\ a | N Z P
                       N | l l l
                       Z | - - -
                       P | h h h } }",
        );
        assert_eq!(g, vec!["a in [-1, 1], b = 0"]);
    }

    #[test]
    fn missing_corner_cell_is_a_corner() {
        let g = gaps(
            "system s { input a in [-1, 1] = triangles(N, Z, P) input b in [-1, 1] = triangles(N, Z, P)
             output u in [0, 1] = triangles(l, h)
             table u { b \\ a | N Z P
                       N | - l l
                       Z | l l l
                       P | h h h } }",
        );
        assert_eq!(g, vec!["a = -1, b = -1"]);
    }

    #[test]
    fn or_and_not_cover() {
        // food = 5 is covered by `service` through `or`; `not` covers the gap of `low`.
        let g = gaps(
            "system s { input x in [0, 10] { low = triangle(0, 0, 4) high = triangle(6, 10, 10) }
             input y in [0, 10] = triangles(p, q)
             output u in [0, 1] = triangles(l, h)
             if x is low or y is p then u is l
             if x is high or y is q then u is h }",
        );
        assert!(g.is_empty(), "{g:?}");
        let g = gaps(
            "system s { input x in [0, 10] { low = triangle(0, 0, 4) high = triangle(6, 10, 10) }
             output u in [0, 1] = triangles(l, h)
             if x is low then u is l
             if x is not high then u is h }",
        );
        assert_eq!(g, vec!["x = 10"]);
    }

    #[test]
    fn zero_weight_never_fires() {
        let g = gaps(
            "system s { input x in [0, 10] = triangles(a, b)
             output u in [0, 1] = triangles(l, h)
             if x is a then u is l
             if x is b then u is h with 0 }",
        );
        assert_eq!(g, vec!["x = 10"]);
    }
}
