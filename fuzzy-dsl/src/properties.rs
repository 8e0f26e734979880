//! Properties and examples written in a `.fz` file, checked by `fz test` and by `fuzzy!`.
//!
//! ```text
//! properties {
//!     u(e = 0.5, de = 0) ≈ -0.33 ± 0.01          # an example (ASCII: `~=`, `+-`)
//!     u is odd                                    # u(-x) = -u(x)
//!     alpha is even                               # alpha(-x) = alpha(x)
//!     slow u is decreasing in e                   # `slow`: `fz test` only, not at build time
//!     u in [-1, 0] where e in [0, 1], de in [0, 1]
//! }
//! ```
//!
//! How each kind is checked, and what a pass means:
//!
//! - **examples**: one evaluation (exact).
//! - **symmetry**: *proved by structure* when every input's terms, the output's terms (for
//!   `odd`) and the rules concluding about the output map onto themselves under `x → -x`
//!   (term parameters equal to 1e-9 of the universe width), the default is 0 (for `odd`)
//!   and the defuzzifier commutes with the mirror (centroid, bisector, mean of maximum,
//!   weighted average/sum of constants): then the inference is mirror-symmetric step by step.
//!   Otherwise a dense search for a counterexample (see below); a pass is then "no
//!   counterexample found", not a proof.
//! - **bounds**: *proved* when the interval holds the output's default and every point where
//!   a rule concluding about the output can put mass (its terms' supports within the output
//!   universe; for Sugeno weighted average, the constants), since the defuzzified value lies
//!   in their hull; otherwise a dense search.
//! - **monotonicity**: a dense search (the defuzzified output is a rational function of the
//!   firing strengths between breakpoints, not piecewise linear, so breakpoints alone prove
//!   nothing).
//!
//! The dense search evaluates on a grid: on every input, the region's ends, every breakpoint
//! of its terms inside the region, and equally spaced points between consecutive
//! breakpoints, as many as the point budget allows ([`BUILD_BUDGET`] at build time,
//! [`TEST_BUDGET`] in `fz test`). Tolerance: 1e-9.

use crate::ast::{self, PropertyKind};
use crate::diagnostic::{Diagnostic, Diagnostics, SourceFile};
use crate::interpret::Evaluator;
use crate::model::{Activation, Defuzzifier, Hedges, Model, Shape, Span, System};
use std::collections::HashSet;

/// Grid points per searched property at build time (`fuzzy!`).
pub const BUILD_BUDGET: usize = 1_500;
/// Grid points per searched property in `fz test`.
pub const TEST_BUDGET: usize = 40_000;
const TOL: f64 = 1e-9;

/// A checked property of one output of one system.
#[derive(Debug, Clone, PartialEq)]
pub struct Property {
    /// Index of the system in the model.
    pub system: usize,
    /// Index of the output.
    pub output: usize,
    /// What it says.
    pub kind: Kind,
    /// `slow`: skipped at build time.
    pub slow: bool,
    /// The box checked, one `(lo, hi)` per input (the universes unless `where` narrows it).
    pub region: Vec<(f64, f64)>,
    /// The property's text in the file.
    pub span: Span,
    /// The property as written.
    pub text: String,
}

/// What a property says (names resolved).
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// The output at `at` is `value ± tolerance`.
    Example {
        /// One value per input.
        at: Vec<f64>,
        /// Expected.
        value: f64,
        /// Tolerance.
        tolerance: f64,
    },
    /// Odd (`true`) or even symmetry in all inputs at once.
    Symmetry {
        /// Odd rather than even.
        odd: bool,
    },
    /// Non-strict monotonicity in one input.
    Monotone {
        /// The input.
        input: usize,
        /// Increasing rather than decreasing.
        increasing: bool,
        /// How far the output may move the wrong way between any two points of a line.
        tolerance: f64,
    },
    /// The output stays in `[lo, hi]`.
    Bounds {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
}

/// How a property was checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Evaluated at its one point.
    Exact,
    /// Proved from the structure of the model.
    Structure,
    /// A dense search on this many points.
    Search(usize),
    /// Not checked (a `slow` property at build time).
    Skipped,
}

/// The result of checking one property.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Whether it holds (as far as the method can tell).
    pub passed: bool,
    /// How it was checked.
    pub method: Method,
    /// For a failure: the counterexample, in words.
    pub detail: String,
}

impl Method {
    /// The method in words, for `fz test`.
    pub fn text(&self) -> String {
        match self {
            Method::Exact => "exact evaluation".into(),
            Method::Structure => "proved by structure".into(),
            Method::Search(n) => format!("dense search, {n} points"),
            Method::Skipped => "skipped".into(),
        }
    }
}

/// Resolve the properties of one system declaration against its checked system: every name
/// known, every input given, ranges inside the universes. Errors are located.
pub fn resolve(
    decl: &ast::SystemDecl,
    sys: &System,
    system: usize,
    file: &SourceFile,
) -> (Vec<Property>, Vec<Diagnostic>) {
    let mut props = Vec::new();
    let mut diags = Vec::new();
    for item in &decl.items {
        let ast::Item::Properties(ps, _) = item else { continue };
        for p in ps {
            match resolve_one(p, sys, system, file) {
                Ok(prop) => props.push(prop),
                Err(d) => diags.push(d),
            }
        }
    }
    (props, diags)
}

fn err(msg: impl Into<String>, span: Span, label: &str, hint: impl Into<String>) -> Diagnostic {
    Diagnostic::error(msg, span).with_label(label).with_hint(hint)
}

fn resolve_one(p: &ast::PropertyDecl, sys: &System, system: usize, file: &SourceFile) -> Result<Property, Diagnostic> {
    let names = |vs: Vec<&str>| vs.join(", ");
    let output = sys.output_index(&p.output.name).ok_or_else(|| {
        err(
            format!("`{}` is not an output of `{}`", p.output.name, sys.name),
            p.output.span,
            "not an output",
            format!(
                "the outputs are {}",
                names(sys.outputs.iter().map(|o| o.var.name.as_str()).collect())
            ),
        )
    })?;
    let input_names = || names(sys.inputs.iter().map(|v| v.name.as_str()).collect());
    let input = |id: &ast::Ident| {
        sys.input_index(&id.name).ok_or_else(|| {
            err(
                format!("`{}` is not an input of `{}`", id.name, sys.name),
                id.span,
                "not an input",
                format!("the inputs are {}", input_names()),
            )
        })
    };
    let finite = |n: &ast::Number| {
        if n.value.is_finite() {
            Ok(n.value)
        } else {
            Err(err(
                "not a finite number",
                n.span,
                "not finite",
                "write a finite number",
            ))
        }
    };
    let mut region: Vec<(f64, f64)> = sys.inputs.iter().map(|v| (v.universe.lo, v.universe.hi)).collect();
    for r in &p.region {
        let i = input(&r.var)?;
        let (lo, hi) = (finite(&r.lo)?, finite(&r.hi)?);
        let u = sys.inputs[i].universe;
        if !(lo <= hi && u.lo <= lo && hi <= u.hi) {
            return Err(err(
                format!(
                    "`{} in [{lo}, {hi}]` is not a range inside the universe [{}, {}]",
                    r.var.name, u.lo, u.hi
                ),
                r.span,
                "bad range",
                "write `VAR in [lo, hi]` with lo <= hi, inside the input's universe",
            ));
        }
        region[i] = (lo, hi);
    }
    let kind = match &p.kind {
        PropertyKind::Example { at, value, tolerance } => {
            let mut xs: Vec<Option<f64>> = vec![None; sys.inputs.len()];
            for (id, n) in at {
                let i = input(id)?;
                if xs[i].replace(finite(n)?).is_some() {
                    return Err(err(
                        format!("`{}` is given twice", id.name),
                        id.span,
                        "given again",
                        "give each input once",
                    ));
                }
            }
            let missing: Vec<&str> = xs
                .iter()
                .zip(&sys.inputs)
                .filter(|(x, _)| x.is_none())
                .map(|(_, v)| v.name.as_str())
                .collect();
            if !missing.is_empty() {
                return Err(err(
                    format!("the example gives no value for {}", missing.join(", ")),
                    p.span,
                    "incomplete",
                    format!("an example gives every input: {}", input_names()),
                ));
            }
            let tolerance = tolerance_of(tolerance.as_ref())?;
            Kind::Example {
                at: xs.into_iter().map(|x| x.unwrap_or(0.0)).collect(),
                value: finite(value)?,
                tolerance,
            }
        }
        PropertyKind::Symmetry { odd } => {
            let asym: Vec<&str> = sys
                .inputs
                .iter()
                .filter(|v| v.universe.lo != -v.universe.hi)
                .map(|v| v.name.as_str())
                .collect();
            if !asym.is_empty() || !p.region.is_empty() {
                return Err(err(
                    format!(
                        "a symmetry needs every input's universe symmetric about 0 ({} is not)",
                        asym.join(", ")
                    ),
                    p.span,
                    "cannot be symmetric",
                    "symmetry compares the output at x and -x for every input at once; `where` is not allowed here",
                ));
            }
            Kind::Symmetry { odd: *odd }
        }
        PropertyKind::Monotone {
            increasing,
            input: id,
            tolerance,
        } => Kind::Monotone {
            input: input(id)?,
            increasing: *increasing,
            tolerance: tolerance_of(tolerance.as_ref())?,
        },
        PropertyKind::Bounds { lo, hi } => {
            let (lo, hi) = (finite(lo)?, finite(hi)?);
            if lo > hi {
                return Err(err(
                    "the bounds are reversed",
                    p.span,
                    "lo > hi",
                    "write `OUTPUT in [lo, hi]` with lo <= hi",
                ));
            }
            Kind::Bounds { lo, hi }
        }
    };
    let span = trim_span(file.text(), p.span);
    Ok(Property {
        system,
        output,
        kind,
        slow: p.slow,
        region,
        span,
        text: file.text()[span.start..span.end].to_string(),
    })
}

/// `span` without the whitespace and comments the grammar lets trail a property.
fn trim_span(text: &str, span: Span) -> Span {
    let body = &text[span.start..span.end];
    let mut end = 0;
    let mut offset = 0;
    for line in body.split_inclusive('\n') {
        let code = [line.find('#'), line.find("//")]
            .into_iter()
            .flatten()
            .min()
            .map_or(line, |c| &line[..c]);
        let kept = code.trim_end();
        if !kept.is_empty() {
            end = offset + kept.len();
        }
        offset += line.len();
    }
    Span::new(span.start, span.start + end.max(1).min(body.len()))
}

fn tolerance_of(t: Option<&ast::Number>) -> Result<f64, Diagnostic> {
    match t {
        Some(t) if t.value.is_finite() && t.value >= 0.0 => Ok(t.value),
        Some(t) => Err(err(
            "a tolerance must be a finite number >= 0",
            t.span,
            "bad tolerance",
            "write e.g. `± 0.01`",
        )),
        None => Ok(TOL),
    }
}

/// Every property of a `.fz` text whose model is `model` (re-parses the text; `.fis` and
/// `.fcl` files have none).
pub fn collect(file: &SourceFile, model: &Model) -> Vec<Property> {
    let Ok(tree) = crate::parse::parse(file) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for decl in &tree.systems {
        if let Some(i) = model.systems.iter().position(|s| s.name == decl.name.name) {
            out.extend(resolve(decl, &model.systems[i], i, file).0);
        }
    }
    out
}

/// Check one property. `budget`: grid points for a dense search (0: skip searches).
pub fn verify(sys: &System, p: &Property, budget: usize) -> Outcome {
    let mut ev = Evaluator::new(sys);
    let o = p.output;
    let mut f = |x: &[f64]| ev.evaluate_output(o, x).unwrap_or(f64::NAN);
    let pass = |method| Outcome {
        passed: true,
        method,
        detail: String::new(),
    };
    let fail = |method, detail: String| Outcome {
        passed: false,
        method,
        detail,
    };
    let name = &sys.outputs[o].var.name;
    let point = |x: &[f64]| {
        sys.inputs
            .iter()
            .zip(x)
            .map(|(v, x)| format!("{} = {x}", v.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match &p.kind {
        Kind::Example { at, value, tolerance } => {
            let y = f(at);
            if (y - value).abs() <= *tolerance {
                pass(Method::Exact)
            } else {
                fail(
                    Method::Exact,
                    format!("{name}({}) = {y}, expected {value} ± {tolerance}", point(at)),
                )
            }
        }
        Kind::Symmetry { odd } => {
            if mirror_symmetric(sys, o, *odd) {
                return pass(Method::Structure);
            }
            if budget == 0 {
                return pass(Method::Skipped);
            }
            let g = Grid::new(sys, &p.region, budget);
            let mut x = vec![0.0; sys.inputs.len()];
            let mut neg = x.clone();
            for k in 0..g.len() {
                g.point(k, &mut x);
                neg.iter_mut().zip(&x).for_each(|(n, v)| *n = -v);
                let (a, b) = (f(&x), f(&neg));
                let want = if *odd { -a } else { a };
                if (b - want).abs() > TOL {
                    let sign = if *odd { "-" } else { "" };
                    return fail(
                        Method::Search(g.len()),
                        format!(
                            "{name}({}) = {b}, but {sign}{name}({}) = {want}",
                            point(&neg),
                            point(&x)
                        ),
                    );
                }
            }
            pass(Method::Search(g.len()))
        }
        Kind::Bounds { lo, hi } => {
            if let Some((a, b)) = value_hull(sys, o) {
                if *lo <= a && b <= *hi {
                    return pass(Method::Structure);
                }
            }
            if budget == 0 {
                return pass(Method::Skipped);
            }
            let g = Grid::new(sys, &p.region, budget);
            let mut x = vec![0.0; sys.inputs.len()];
            for k in 0..g.len() {
                g.point(k, &mut x);
                let y = f(&x);
                if !(*lo - TOL <= y && y <= *hi + TOL) {
                    return fail(
                        Method::Search(g.len()),
                        format!("{name}({}) = {y}, outside [{lo}, {hi}]", point(&x)),
                    );
                }
            }
            pass(Method::Search(g.len()))
        }
        Kind::Monotone {
            input,
            increasing,
            tolerance,
        } => {
            if budget == 0 {
                return pass(Method::Skipped);
            }
            let g = Grid::new(sys, &p.region, budget);
            let mut x = vec![0.0; sys.inputs.len()];
            let line = g.axes[*input].len();
            // Along each line of the grid in `input`, the most extreme value so far: a
            // decreasing output may never rise above its running minimum by more than the
            // tolerance (an increasing one never fall below its running maximum).
            let mut best: (Vec<f64>, f64) = (Vec::new(), 0.0);
            for k in 0..g.len() {
                g.point_with_fastest(k, *input, &mut x);
                let y = f(&x);
                let sign = if *increasing { -1.0 } else { 1.0 };
                if k % line == 0 || sign * y < sign * best.1 {
                    best = (x.clone(), y);
                    continue;
                }
                if sign * (y - best.1) > *tolerance {
                    let word = if *increasing { "falls" } else { "rises" };
                    return fail(
                        Method::Search(g.len()),
                        format!(
                            "{name} {word} by {} (more than {tolerance:e}) from {} at ({}) to {y} at ({})",
                            (y - best.1).abs(),
                            best.1,
                            point(&best.0),
                            point(&x)
                        ),
                    );
                }
            }
            pass(Method::Search(g.len()))
        }
    }
}

/// Check every property of a model; the failures as located errors.
pub fn check_all(file: &SourceFile, model: &Model, props: &[Property], budget: usize) -> (Vec<Outcome>, Diagnostics) {
    let mut outcomes = Vec::new();
    let mut diags = Vec::new();
    for p in props {
        let sys = &model.systems[p.system];
        let out = if p.slow && budget <= BUILD_BUDGET {
            Outcome {
                passed: true,
                method: Method::Skipped,
                detail: String::new(),
            }
        } else {
            verify(sys, p, budget)
        };
        if !out.passed {
            diags.push(
                Diagnostic::error(format!("property does not hold: {}", out.detail), p.span)
                    .with_label(out.method.text())
                    .with_hint("fix the rules, or the property if it was wrong"),
            );
        }
        outcomes.push(out);
    }
    (outcomes, Diagnostics::new(file.clone(), diags))
}

/// The build-time check of `fuzzy!`: every property not marked `slow`, with a small search
/// budget. `Err` carries the failures, located.
pub fn build_time_check(file: &SourceFile, model: &Model) -> Result<(), Diagnostics> {
    let props = collect(file, model);
    let (_, diags) = check_all(file, model, &props, BUILD_BUDGET);
    if diags.has_errors() {
        Err(diags)
    } else {
        Ok(())
    }
}

// ---- structure ------------------------------------------------------------------------

/// `shape` reflected about 0, if the reflection is a shape of the language.
fn mirror(shape: &Shape) -> Option<Shape> {
    Some(match *shape {
        Shape::Triangle { a, b, c } => Shape::Triangle { a: -c, b: -b, c: -a },
        Shape::Trapezoid { a, b, c, d } => Shape::Trapezoid {
            a: -d,
            b: -c,
            c: -b,
            d: -a,
        },
        Shape::Gaussian { mean, sigma } => Shape::Gaussian { mean: -mean, sigma },
        Shape::Bell { a, b, c } => Shape::Bell { a, b, c: -c },
        Shape::Sigmoid { slope, center } => Shape::Sigmoid {
            slope: -slope,
            center: -center,
        },
        Shape::PiShape { a, b, c, d } => Shape::PiShape {
            a: -d,
            b: -c,
            c: -b,
            d: -a,
        },
        Shape::Ramp { start, end } => Shape::Ramp {
            start: -start,
            end: -end,
        },
        Shape::Binary { start, direction } => Shape::Binary {
            start: -start,
            direction: -direction,
        },
        Shape::Rectangle { start, end } => Shape::Rectangle {
            start: -end,
            end: -start,
        },
        Shape::Cosine { center, width } => Shape::Cosine { center: -center, width },
        Shape::Spike { center, width } => Shape::Spike { center: -center, width },
        Shape::Concave { inflection, end } => Shape::Concave {
            inflection: -inflection,
            end: -end,
        },
        Shape::SemiEllipse { start, end } => Shape::SemiEllipse {
            start: -end,
            end: -start,
        },
        Shape::Arc { start, end } => Shape::Arc {
            start: -start,
            end: -end,
        },
        Shape::SShape { a, b } => Shape::ZShape { a: -b, b: -a },
        Shape::ZShape { a, b } => Shape::SShape { a: -b, b: -a },
        Shape::Gauss2 {
            mean1,
            sigma1,
            mean2,
            sigma2,
        } => Shape::Gauss2 {
            mean1: -mean2,
            sigma1: sigma2,
            mean2: -mean1,
            sigma2: sigma1,
        },
        Shape::Points { ref points } => Shape::Points {
            points: points.iter().rev().map(|&(x, m)| (-x, m)).collect(),
        },
        Shape::Singleton { x } => Shape::Singleton { x: -x },
        Shape::Constant { c } => Shape::Constant { c: -c },
        _ => return None,
    })
}

fn same_shape(a: &Shape, b: &Shape, scale: f64) -> bool {
    let (pa, pb) = (a.params(), b.params());
    a.keyword() == b.keyword() && pa.len() == pb.len() && pa.iter().zip(&pb).all(|(x, y)| (x - y).abs() <= 1e-9 * scale)
}

/// For each term of a variable, the index of its mirror image among the terms.
fn mirror_map(terms: &[crate::model::Term], scale: f64) -> Option<Vec<usize>> {
    terms
        .iter()
        .map(|t| {
            let m = mirror(&t.shape)?;
            terms.iter().position(|u| same_shape(&m, &u.shape, scale))
        })
        .collect()
}

/// Whether the inference of output `o` is mirror-symmetric by construction (see the module
/// documentation).
fn mirror_symmetric(sys: &System, o: usize, odd: bool) -> bool {
    use crate::model::Antecedent;
    let out = &sys.outputs[o];
    let ou = out.var.universe;
    let defuzz_ok = matches!(
        sys.output_ops(o).defuzzifier,
        Defuzzifier::Centroid(_)
            | Defuzzifier::Bisector(_)
            | Defuzzifier::MeanOfMaximum(_)
            | Defuzzifier::WeightedAverage
            | Defuzzifier::WeightedSum
    );
    // The methods that choose rules by their order (first, last, ties of highest and
    // lowest) or by a threshold may break a mirror argument: only these two keep it.
    let activation_ok =
        matches!(sys.ops.activation, Activation::General | Activation::Proportional) && !sys.has_blocks();
    if !defuzz_ok || !activation_ok || sys.reads_outputs() || (odd && (ou.lo != -ou.hi || out.default != 0.0)) {
        return false;
    }
    let Some(in_maps) = sys
        .inputs
        .iter()
        .map(|v| mirror_map(&v.terms, v.universe.width()))
        .collect::<Option<Vec<_>>>()
    else {
        return false;
    };
    let out_map: Vec<usize> = if odd {
        match mirror_map(&out.var.terms, ou.width()) {
            Some(m) => m,
            None => return false,
        }
    } else {
        (0..out.var.terms.len()).collect()
    };
    fn reflect(a: &Antecedent, maps: &[Vec<usize>]) -> Antecedent {
        match a {
            Antecedent::Is { input, term } => Antecedent::Is {
                input: *input,
                term: maps[*input][*term],
            },
            // An output read stays as it is; `mirror_symmetric` gives up on chained systems.
            Antecedent::Output { output, term } => Antecedent::Output {
                output: *output,
                term: *term,
            },
            Antecedent::Not(x) => Antecedent::Not(Box::new(reflect(x, maps))),
            Antecedent::Hedge(h, x) => Antecedent::Hedge(*h, Box::new(reflect(x, maps))),
            Antecedent::HedgeFunction(h, x) => Antecedent::HedgeFunction(*h, Box::new(reflect(x, maps))),
            Antecedent::Any { input } => Antecedent::Any { input: *input },
            Antecedent::And(ps) => Antecedent::And(ps.iter().map(|p| reflect(p, maps)).collect()),
            Antecedent::Or(ps) => Antecedent::Or(ps.iter().map(|p| reflect(p, maps)).collect()),
        }
    }
    let rules: Vec<(String, usize, Hedges, u64)> = sys
        .rules
        .iter()
        .flat_map(|r| {
            r.consequents
                .iter()
                .filter(|c| c.output == o)
                .map(move |c| (format!("{:?}", r.antecedent), c.term, c.hedges, r.weight.to_bits()))
        })
        .collect();
    let set: HashSet<&(String, usize, Hedges, u64)> = rules.iter().collect();
    sys.rules.iter().all(|r| {
        r.consequents.iter().filter(|c| c.output == o).all(|c| {
            let key = (
                format!("{:?}", reflect(&r.antecedent, &in_maps)),
                out_map[c.term],
                c.hedges,
                r.weight.to_bits(),
            );
            set.contains(&key)
        })
    })
}

/// An interval that holds every value output `o` can take: its default and the hull of
/// where its concluded terms put mass (within the universe), or `None` if unknown.
fn value_hull(sys: &System, o: usize) -> Option<(f64, f64)> {
    let out = &sys.outputs[o];
    let u = out.var.universe;
    let mut lo = out.default;
    let mut hi = out.default;
    for r in &sys.rules {
        for c in r.consequents.iter().filter(|c| c.output == o) {
            let (a, b) = match (&out.var.terms[c.term].shape, sys.output_ops(o).defuzzifier) {
                (_, Defuzzifier::WeightedSum | Defuzzifier::InverseTsukamoto { .. }) => return None,
                (Shape::Constant { c } | Shape::Singleton { x: c }, Defuzzifier::WeightedAverage) => (*c, *c),
                (_, Defuzzifier::WeightedAverage) => return None,
                (Shape::Triangle { a, c, .. }, _) => (*a, *c),
                (Shape::Trapezoid { a, d, .. }, _) => (*a, *d),
                _ => (u.lo, u.hi),
            };
            lo = lo.min(a.max(u.lo));
            hi = hi.max(b.min(u.hi));
        }
    }
    Some((lo, hi))
}

// ---- dense search ---------------------------------------------------------------------

/// A product grid over a box.
struct Grid {
    axes: Vec<Vec<f64>>,
}

impl Grid {
    fn new(sys: &System, region: &[(f64, f64)], budget: usize) -> Grid {
        let bps: Vec<Vec<f64>> = sys
            .inputs
            .iter()
            .zip(region)
            .map(|(v, &(lo, hi))| {
                let mut b: Vec<f64> = v
                    .terms
                    .iter()
                    .flat_map(|t| t.shape.params())
                    .filter(|x| x.is_finite() && lo < *x && *x < hi)
                    .collect();
                b.push(lo);
                b.push(hi);
                b.sort_by(f64::total_cmp);
                b.dedup();
                b
            })
            .collect();
        let build = |k: usize| -> Vec<Vec<f64>> {
            bps.iter()
                .map(|b| {
                    let mut out = vec![b[0]];
                    for w in b.windows(2) {
                        for j in 1..=k {
                            out.push(w[0] + (w[1] - w[0]) * j as f64 / k as f64);
                        }
                        *out.last_mut().expect("just pushed") = w[1];
                    }
                    out
                })
                .collect()
        };
        // The largest subdivision whose grid fits the budget (at least the breakpoints).
        let size = |k: usize| {
            bps.iter()
                .map(|b| (b.len() - 1).checked_mul(k).and_then(|n| n.checked_add(1)))
                .try_fold(1usize, |acc, n| acc.checked_mul(n?))
        };
        let (mut lo, mut hi) = (1usize, budget.max(1));
        while lo < hi {
            let mid = lo + (hi - lo).div_ceil(2);
            if size(mid).is_some_and(|n| n <= budget) {
                lo = mid;
            } else {
                hi = mid - 1;
            }
        }
        let axes = build(lo);
        Grid { axes }
    }

    fn len(&self) -> usize {
        self.axes.iter().map(Vec::len).product()
    }

    fn point(&self, mut k: usize, x: &mut [f64]) {
        for (xi, a) in x.iter_mut().zip(&self.axes) {
            *xi = a[k % a.len()];
            k /= a.len();
        }
    }

    /// The `k`-th point in an order where axis `fastest` varies fastest.
    fn point_with_fastest(&self, mut k: usize, fastest: usize, x: &mut [f64]) {
        let a = &self.axes[fastest];
        x[fastest] = a[k % a.len()];
        k /= a.len();
        for (i, (xi, a)) in x.iter_mut().zip(&self.axes).enumerate() {
            if i != fastest {
                *xi = a[k % a.len()];
                k /= a.len();
            }
        }
    }
}
