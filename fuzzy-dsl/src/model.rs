//! The checked model: the single source of truth that the interpreter and the code
//! generator both consume.
//!
//! A [`Model`] is produced by [`crate::check`] from a parse tree and is guaranteed to be
//! well formed: every name is resolved to an index, every term's parameters are ordered and
//! finite, every universe is non-empty, and every system has at least one rule. Code that
//! consumes a model may rely on these invariants (it never needs to re-validate).

use std::fmt;

/// A byte range in the source text, used to point diagnostics and documentation at the
/// text a model item came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Span {
    /// Byte offset of the first character.
    pub start: usize,
    /// Byte offset one past the last character.
    pub end: usize,
}

impl Span {
    /// A span from `start` to `end` (byte offsets).
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }
}

/// Every system of one source file.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The systems, in declaration order.
    pub systems: Vec<System>,
    /// The trees of systems (`tree NAME { connect ... }`), in declaration order.
    pub trees: Vec<Tree>,
}

impl Model {
    /// The system called `name`, if any.
    pub fn system(&self, name: &str) -> Option<&System> {
        self.systems.iter().find(|s| s.name == name)
    }

    /// The tree called `name`, if any.
    pub fn tree(&self, name: &str) -> Option<&Tree> {
        self.trees.iter().find(|t| t.name == name)
    }
}

/// Systems of one file connected into one (MATLAB's `fistree`): outputs of some systems
/// feed inputs of others. The tree's inputs are the inputs no connection feeds (inputs of
/// the same name are one tree input), its outputs the outputs no connection reads; the
/// members are evaluated in dependency order. See [`crate::tree`].
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    /// The tree's name (a Rust-compatible identifier, distinct from every system's).
    pub name: String,
    /// The tree's inputs: the members' unconnected inputs, by name, in the order of the
    /// systems in the file and of their inputs (the argument order of the generated `infer`).
    pub inputs: Vec<TreeInput>,
    /// The tree's outputs: the members' outputs no connection reads, in the order of the
    /// systems in the file and of their outputs.
    pub outputs: Vec<TreeOutput>,
    /// The member systems in evaluation order (every system after those feeding it; among
    /// independent ones, file order).
    pub members: Vec<Member>,
    /// The connections as written.
    pub connections: Vec<Connection>,
    /// Where the tree is declared.
    pub span: Span,
}

impl Tree {
    /// Index of the tree input called `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|v| v.name == name)
    }

    /// The names of the member systems, in evaluation order.
    pub fn member_names<'m>(&self, model: &'m Model) -> Vec<&'m str> {
        self.members
            .iter()
            .filter_map(|m| model.systems.get(m.system))
            .map(|s| s.name.as_str())
            .collect()
    }
}

/// An input of a [`Tree`]: one value given to every unconnected member input of its name.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeInput {
    /// The name (that of the member inputs it feeds).
    pub name: String,
    /// The hull of the universes of the inputs it feeds (each clips it to its own).
    pub universe: Universe,
    /// `(system, input)` of every member input it feeds.
    pub feeds: Vec<(usize, usize)>,
}

/// An output of a [`Tree`]: a member's output that no connection reads.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeOutput {
    /// The name (the member output's).
    pub name: String,
    /// The index into [`Tree::members`] of the member computing it.
    pub member: usize,
    /// The output's index in that member's system.
    pub output: usize,
}

/// A system of a [`Tree`] and where each of its inputs comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// The system's index in [`Model::systems`].
    pub system: usize,
    /// One source per input of the system, in its input order.
    pub sources: Vec<Source>,
}

/// Where a member's input takes its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The tree input of this index.
    Input(usize),
    /// Output `output` of the member of index `member` (an earlier one in evaluation order).
    Output {
        /// The index into [`Tree::members`].
        member: usize,
        /// The output's index in that member's system.
        output: usize,
    },
}

/// `connect FROM.OUTPUT -> TO.INPUT`, resolved to indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Connection {
    /// `(system, output)` of the sender.
    pub from: (usize, usize),
    /// `(system, input)` of the receiver.
    pub to: (usize, usize),
    /// Where it is written.
    pub span: Span,
}

/// One fuzzy inference system: inputs, outputs, operators and rules.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// The system's name (a Rust-compatible identifier).
    pub name: String,
    /// Input variables, in declaration order (this is the argument order of `infer`).
    pub inputs: Vec<Variable>,
    /// Output variables, in declaration order.
    pub outputs: Vec<Output>,
    /// The inference operators.
    pub ops: Operators,
    /// Every rule, tables expanded into one rule per non-empty cell, in source order.
    pub rules: Vec<Rule>,
    /// The rule tables as written, for display and documentation.
    pub tables: Vec<Table>,
    /// The rule blocks (`.fz`: `rules NAME with ... { ... }`; fuzzylite's `RuleBlock`s),
    /// in evaluation order. Empty: one block, the system's, holding every rule with the
    /// system's `and`, `or` and `activation` (every system without named blocks). See
    /// [`RuleBlock`].
    pub blocks: Vec<RuleBlock>,
    /// The formulas of the norms set as `function("...")` ([`Norm::Function`] indexes them).
    pub norms: Vec<NormFormula>,
    /// The expression hedges (`hedge barely = function("x ^ 1.3")`;
    /// [`Antecedent::HedgeFunction`] indexes them).
    pub hedges: Vec<NormFormula>,
    /// Where the system is declared.
    pub span: Span,
}

/// A rule block: rules with their own conjunction, disjunction and activation method
/// (fuzzylite's `RuleBlock`). The enabled blocks' rules are [`System::rules`], grouped by
/// block in block order (the unnamed block of the rules written outside any block first);
/// a disabled block's rules are kept in [`RuleBlock::disabled_rules`] (checked, exported,
/// never evaluated: no analysis sees them). A block's implication is the implication of
/// the outputs its rules conclude about ([`OutputOps::implication`], resolved by the
/// checker: an output has one).
#[derive(Debug, Clone, PartialEq)]
pub struct RuleBlock {
    /// The block's name; empty for the rules written outside any block.
    pub name: String,
    /// The block's AND (the system's unless it sets one).
    pub and: AndOp,
    /// The block's OR.
    pub or: OrOp,
    /// The implication the block sets (`None`: it sets none).
    pub implication: Option<Implication>,
    /// The block's activation method.
    pub activation: Activation,
    /// Whether the block is evaluated (`disabled`: fuzzylite's `enabled: false`).
    pub enabled: bool,
    /// The block's rules in [`System::rules`] (empty for a disabled block).
    pub rules: std::ops::Range<usize>,
    /// A disabled block's rules (tables expanded, origins [`RuleOrigin::Single`]); empty
    /// for an enabled block.
    pub disabled_rules: Vec<Rule>,
    /// Where the block is written.
    pub span: Span,
}

impl System {
    /// `t` resolved against [`System::norms`], for the kernel. A formula index out of range
    /// (only a hand-built system can have one) falls back to `min`, so that nothing panics.
    pub fn tnorm_op(&self, t: AndOp) -> NormOp<'_, fuzzy_kernel::TNorm> {
        match t {
            Norm::Named(n) => NormOp::Named(n),
            Norm::Function(i) => self
                .norms
                .get(i)
                .map_or(NormOp::Named(fuzzy_kernel::TNorm::Min), NormOp::Function),
        }
    }

    /// `s` resolved against [`System::norms`], for the kernel (see [`System::tnorm_op`]).
    pub fn snorm_op(&self, s: OrOp) -> NormOp<'_, fuzzy_kernel::SNorm> {
        match s {
            Norm::Named(n) => NormOp::Named(n),
            Norm::Function(i) => self
                .norms
                .get(i)
                .map_or(NormOp::Named(fuzzy_kernel::SNorm::Max), NormOp::Function),
        }
    }

    /// The first formula of the system as a refusal names it: ``the expression norm
    /// `function("a * b")` `` or ``the expression hedge `barely` (`function("x ^ 1.3")`)``;
    /// `None` without formulas. `why` is appended in parentheses.
    pub fn formula_refusal(&self, why: &str) -> Option<String> {
        if let Some(f) = self.norms.first() {
            return Some(format!("the expression norm `function(\"{}\")` ({why})", f.text));
        }
        self.hedges
            .first()
            .map(|f| format!("the expression hedge `{}` (`function(\"{}\")`; {why})", f.name, f.text))
    }

    /// The first conclusion with an expression hedge (`then y is barely HIGH`) as a refusal
    /// names it: ``the expression hedge `barely` in the conclusion of `if ... then ...` ``,
    /// `why` appended in parentheses; `None` when every conclusion's hedges are built in.
    pub fn conclusion_hedge_refusal(&self, why: &str) -> Option<String> {
        self.rules.iter().find_map(|r| {
            let i = r.consequents.iter().find_map(|c| c.hedges.first_function())?;
            let name = self.hedges.get(i).map_or("?", |f| f.name.as_str());
            Some(format!(
                "the expression hedge `{name}` in the conclusion of `{}` ({why})",
                crate::show::rule_text(self, r)
            ))
        })
    }

    /// The first rule reading a term that some conclusion concludes under hedges (`if y is
    /// A then ...` with `then y is very A` elsewhere), as a refusal names it, `why` appended
    /// in parentheses; `None` when no such read exists. The read takes the hedged strengths
    /// ([`System::conclusions_of`]), which an emitter folding bare strengths would miss.
    pub fn hedged_read_refusal(&self, why: &str) -> Option<String> {
        self.rules.iter().find_map(|r| {
            let (o, t) = r
                .antecedent
                .output_reads()
                .into_iter()
                .find(|&(o, t)| self.conclusions_of(o, t).iter().any(|(_, h)| !h.is_empty()))?;
            let out = self.outputs.get(o)?;
            let term = out.var.terms.get(t)?;
            Some(format!(
                "the read of `{} is {}` in `{}`, a term concluded under hedges ({why})",
                out.var.name,
                term.name,
                crate::show::rule_text(self, r)
            ))
        })
    }

    /// Whether some operator of the system (its own, an output's or a block's) is a formula,
    /// or some rule applies an expression hedge: what the exporters and the emitters that
    /// cannot say them refuse.
    pub fn uses_formulas(&self) -> bool {
        !self.norms.is_empty() || !self.hedges.is_empty()
    }

    /// Index of the input called `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|v| v.name == name)
    }

    /// Index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|v| v.var.name == name)
    }

    /// Whether the outputs are Sugeno (constant or linear terms) rather than Mamdani sets
    /// (some output is, in a hybrid system).
    pub fn is_sugeno(&self) -> bool {
        self.outputs.iter().any(Output::is_sugeno)
    }

    /// The operators output `o` is inferred with: the system's, with the output's own
    /// implication, aggregation and defuzzifier in place of the system's where it sets them
    /// ([`Output::ops`]). The system's operators for an index past the outputs.
    pub fn output_ops(&self, o: usize) -> Operators {
        match self.outputs.get(o) {
            Some(out) => out.ops.over(self.ops),
            None => self.ops,
        }
    }

    /// Whether output `o` is inferred by Tsukamoto's method: a weighted defuzzifier
    /// (`weighted_average`, `weighted_sum`) on monotone terms (ramp, sigmoid, s_shape,
    /// z_shape, concave, arc), as fuzzylite infers the type of its weighted defuzzifiers.
    /// Each concluded term's activation degree `w` (the strengths of the rules concluding it,
    /// folded with the output's aggregation) gives the point `z` where the term reaches `w`;
    /// the output is `Σ w z / Σ w` (or `Σ w z`) over the concluded terms
    /// ([`fuzzy_kernel::tsukamoto`]).
    pub fn is_tsukamoto(&self, o: usize) -> bool {
        let Some(out) = self.outputs.get(o) else { return false };
        self.output_ops(o).defuzzifier.is_sugeno()
            && !out.var.terms.is_empty()
            && out.var.terms.iter().all(|t| t.shape.to_mf().is_monotone())
    }

    /// Whether output `o` is inferred by fuzzylite's inverse Tsukamoto method
    /// ([`Defuzzifier::InverseTsukamoto`]): `z = μ(w)` for each concluded term's activation
    /// degree `w`, grouped as for Tsukamoto outputs ([`System::term_degrees`]).
    pub fn is_inverse_tsukamoto(&self, o: usize) -> bool {
        o < self.outputs.len() && matches!(self.output_ops(o).defuzzifier, Defuzzifier::InverseTsukamoto { .. })
    }

    /// The S-norm that groups the activations of one term of Sugeno output `o` before its
    /// weighted average or sum, as fuzzylite 8 does (`Aggregated.grouped_terms`): the
    /// output's own `aggregation` (`with aggregation = max`), `None` when it sets none (or
    /// `o` is not a Sugeno output, or is a Tsukamoto one). `None` is the plain weighted
    /// average over rules, `Σ w_r z_r / Σ w_r`, which is also the grouping by `sum` except
    /// for function terms reading `x`; with `Some(agg)` each concluded term `t` has degree
    /// `d_t`, its rules' strengths folded with `agg` ([`fuzzy_kernel::accumulate`]), and the
    /// output is `Σ d_t z_t / Σ d_t` over the terms in order of first conclusion. The
    /// system's `aggregation` is for Mamdani and Tsukamoto outputs only.
    pub fn sugeno_aggregation(&self, o: usize) -> Option<Aggregation> {
        let out = self.outputs.get(o)?;
        let weighted = self.output_ops(o).defuzzifier.is_sugeno();
        if !weighted || !out.is_sugeno() || self.is_tsukamoto(o) {
            return None;
        }
        out.ops.aggregation
    }

    /// `(term, degree)` of every term of output `o` some rule concludes, in order of first
    /// conclusion, given every rule's strength and whether the activation method chose it
    /// (`on`; a rule past its end counts as chosen): what [`fuzzy_kernel::tsukamoto`] weighs.
    /// A conclusion's hedges apply to the strength (fuzzylite's `Consequent.modify`; 0 for a
    /// rule not chosen, whatever its hedges).
    pub fn term_degrees(&self, o: usize, strengths: &[f64], on: &[bool]) -> Vec<(usize, f64)> {
        let agg = self.snorm_op(self.output_ops(o).aggregation);
        let mut out: Vec<(usize, f64)> = Vec::new();
        for (r, rule) in self.rules.iter().enumerate() {
            for c in rule.consequents.iter().filter(|c| c.output == o) {
                let w = strengths.get(r).copied().unwrap_or(0.0);
                let w = match (c.hedges.is_empty(), on.get(r).copied().unwrap_or(true)) {
                    (true, _) => w,
                    (false, true) => c.hedges.apply(w, &self.hedges),
                    (false, false) => 0.0,
                };
                match out.iter_mut().find(|(t, _)| *t == c.term) {
                    Some((_, d)) => *d = fuzzy_kernel::accumulate(agg, *d, w),
                    None => out.push((c.term, fuzzy_kernel::accumulate(agg, 0.0, w))),
                }
            }
        }
        out
    }

    /// Whether some rule reads an output ([`Antecedent::Output`]): a chained system.
    pub fn reads_outputs(&self) -> bool {
        self.rules.iter().any(|r| !r.antecedent.output_reads().is_empty())
    }

    /// The outputs whose values the function terms of output `o` read, ascending, each once
    /// (a formula's scope is the inputs, `x`, then the outputs: see
    /// [`crate::shapes::Formula::eval`]). The checker allows only outputs declared before
    /// `o`, so these are all below `o`: they are settled before `o` is computed.
    pub fn formula_reads(&self, o: usize) -> Vec<usize> {
        let first = self.inputs.len() + 1;
        let mut out: Vec<usize> = self
            .outputs
            .get(o)
            .into_iter()
            .flat_map(|out| &out.var.terms)
            .filter_map(|t| match &t.shape {
                Shape::Function { formula, .. } => Some(formula.expr.variables()),
                _ => None,
            })
            .flatten()
            .filter_map(|i| i.checked_sub(first))
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Whether some function term reads an output's value ([`System::formula_reads`]).
    pub fn formulas_read_outputs(&self) -> bool {
        (0..self.outputs.len()).any(|o| !self.formula_reads(o).is_empty())
    }

    /// The order rules are evaluated in: every rule that concludes an output before every
    /// rule that reads it, otherwise in source order (a stable sort by depth, where a rule
    /// reading no output has depth 0 and one reading outputs is one deeper than the deepest
    /// rule concluding them). A rule concluding an output in a block with an activation
    /// method other than `general` counts, for the readers outside that block, as deep as
    /// the block's deepest rule: the method chooses once all the block's rules are known,
    /// and those readers read the degrees it leaves ([`System::activation_points`], as
    /// fuzzylite reads the terms a block activated). `0..rules.len()` when no rule reads an
    /// output. With a cycle (which the checker refuses) the rules on it keep their source
    /// order.
    pub fn rule_order(&self) -> Vec<usize> {
        let n = self.rules.len();
        let reads: Vec<Vec<(usize, usize)>> = self.rules.iter().map(|r| r.antecedent.output_reads()).collect();
        if reads.iter().all(Vec::is_empty) {
            return (0..n).collect();
        }
        // The gated block of each rule (an index into `activations()`), if any.
        let gated: Vec<Option<usize>> = {
            let acts = self.activations();
            (0..n)
                .map(|r| {
                    acts.iter()
                        .position(|(rules, a)| rules.contains(&r) && *a != Activation::General)
                })
                .collect()
        };
        let n_blocks = gated.iter().flatten().max().map_or(0, |&k| k + 1);
        // Relax depths at most `n` times (enough for any acyclic chain of rules).
        let mut depth = vec![0usize; n];
        for _ in 0..n {
            let mut block_depth = vec![0usize; n_blocks];
            for (r, k) in gated.iter().enumerate() {
                if let Some(&k) = k.as_ref() {
                    block_depth[k] = block_depth[k].max(depth[r]);
                }
            }
            // Per output: the depth it has for readers in each gated block, and for the
            // others (`None`).
            let mut out_depth: Vec<Vec<(Option<usize>, usize)>> = vec![Vec::new(); self.outputs.len()];
            for (r, rule) in self.rules.iter().enumerate() {
                for c in &rule.consequents {
                    if let Some(d) = out_depth.get_mut(c.output) {
                        d.push((gated[r], depth[r] + 1));
                    }
                }
            }
            let mut changed = false;
            for (r, rs) in reads.iter().enumerate() {
                let d = rs
                    .iter()
                    .flat_map(|&(o, _)| out_depth.get(o).into_iter().flatten())
                    .map(|&(k, d)| match k {
                        Some(k) if gated[r] != Some(k) => block_depth[k] + 1,
                        _ => d,
                    })
                    .max()
                    .unwrap_or(0);
                if d > depth[r] && d <= n {
                    depth[r] = d;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&r| depth[r]);
        order
    }

    /// The rules concluding `output is term`, in source order: whose strengths make the
    /// term's activation degree when a rule reads it.
    pub fn concluding(&self, output: usize, term: usize) -> Vec<usize> {
        (0..self.rules.len())
            .filter(|&r| {
                self.rules[r]
                    .consequents
                    .iter()
                    .any(|c| c.output == output && c.term == term)
            })
            .collect()
    }

    /// The conclusions `output is [hedges] term`, as `(rule, hedges)` in source order: what
    /// a rule reading the term folds. fuzzylite's degree of a term is that of its activated
    /// terms, which carry the conclusion's hedges (`Consequent.modify`), so the read
    /// includes them, and a rule the activation method did not choose adds nothing.
    pub fn conclusions_of(&self, output: usize, term: usize) -> Vec<(usize, Hedges)> {
        let mut out = Vec::new();
        for (r, rule) in self.rules.iter().enumerate() {
            for c in rule.consequents.iter().filter(|c| c.output == output && c.term == term) {
                out.push((r, c.hedges));
            }
        }
        out
    }

    /// Whether the system has named rule blocks ([`System::blocks`] not empty). The
    /// specialised code paths (the grid strategy, the C emitter) assume one block and step
    /// aside for these.
    pub fn has_blocks(&self) -> bool {
        !self.blocks.is_empty()
    }

    /// The system as one rule block, for the formats that have one rule list (`.fis`, and
    /// `.fcl` here): `Ok(None)` without named blocks; `Ok(Some(flat))` when merging is
    /// exact (every block enabled, the same AND and OR, `general` activation; the blocks'
    /// implications are already the outputs'); else what stops it, naming the block.
    pub fn merged_blocks(&self) -> Result<Option<System>, String> {
        let Some(first) = self.blocks.first() else {
            return Ok(None);
        };
        for b in &self.blocks {
            let name = if b.name.is_empty() {
                "(the rules outside any block)"
            } else {
                b.name.as_str()
            };
            if !b.enabled {
                return Err(format!(
                    "the disabled rule block `{name}` (one rule list, every rule enabled)"
                ));
            }
            if b.and != first.and || b.or != first.or {
                return Err(format!("the rule block `{name}` (its `and`/`or` differ from another block's; one rule list has one of each)"));
            }
            if b.activation != Activation::General {
                return Err(format!(
                    "the activation method of rule block `{name}` (one rule list, every rule fires)"
                ));
            }
        }
        let mut flat = self.clone();
        flat.ops.and = first.and;
        flat.ops.or = first.or;
        flat.blocks.clear();
        Ok(Some(flat))
    }

    /// The AND and OR rule `r` is evaluated with: its block's ([`RuleBlock`]), else the
    /// system's.
    pub fn rule_norms(&self, r: usize) -> (AndOp, OrOp) {
        match self.blocks.iter().find(|b| b.rules.contains(&r)) {
            Some(b) => (b.and, b.or),
            None => (self.ops.and, self.ops.or),
        }
    }

    /// Every block's rules (a range of [`System::rules`]) with its activation method, for
    /// the enabled blocks: one range over every rule with the system's activation when
    /// there are no blocks.
    pub fn activations(&self) -> Vec<(std::ops::Range<usize>, Activation)> {
        if self.blocks.is_empty() {
            return vec![(0..self.rules.len(), self.ops.activation)];
        }
        self.blocks
            .iter()
            .filter(|b| b.enabled)
            .map(|b| (b.rules.clone(), b.activation))
            .collect()
    }

    /// Where each activation method other than `general` applies: for every enabled block
    /// with such a method and some rules, the rule of the block that comes last in
    /// [`System::rule_order`] (the method applies right after it), the block's rules and
    /// its method, in block order. Rules evaluated later read the degrees the method leaves
    /// (0 for the rules it does not choose), as fuzzylite evaluates each block, its
    /// activation method included, before the next; a rule reading a term its own gated
    /// block concludes reads the strengths before the method.
    pub fn activation_points(&self) -> Vec<(usize, std::ops::Range<usize>, Activation)> {
        let order = self.rule_order();
        let mut pos = vec![0usize; self.rules.len()];
        for (i, &r) in order.iter().enumerate() {
            if let Some(p) = pos.get_mut(r) {
                *p = i;
            }
        }
        self.activations()
            .into_iter()
            .filter(|(rules, a)| *a != Activation::General && !rules.is_empty())
            .filter_map(|(rules, a)| {
                let last = rules.clone().filter(|&r| r < pos.len()).max_by_key(|&r| pos[r])?;
                Some((last, rules, a))
            })
            .collect()
    }

    /// Whether some rule is evaluated with an activation method other than `general`.
    pub fn gated(&self) -> bool {
        self.activations().iter().any(|(_, a)| *a != Activation::General)
    }

    /// Whether some output sets an operator of its own (a *hybrid* system, in fuzzylite's
    /// words, when the defuzzifiers differ). The specialised code paths (the grid
    /// strategy, the C emitter) assume one set of operators and step aside for these.
    pub fn has_output_ops(&self) -> bool {
        self.outputs.iter().any(|o| o.ops != OutputOps::default())
    }
}

/// A closed interval `[lo, hi]` with `lo < hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Universe {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Universe {
    /// Clip `x` into the universe. NaN stays NaN (the caller decides what NaN means).
    pub fn clip(&self, x: f64) -> f64 {
        if x < self.lo {
            self.lo
        } else if x > self.hi {
            self.hi
        } else {
            x
        }
    }

    /// `hi - lo`.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
}

/// An input or output variable with its universe and terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The variable's name.
    pub name: String,
    /// The range of values it takes; inputs are clipped to it.
    pub universe: Universe,
    /// The linguistic terms, in declaration order.
    pub terms: Vec<Term>,
    /// Where the variable is declared.
    pub span: Span,
}

impl Variable {
    /// Index of the term called `name`.
    pub fn term_index(&self, name: &str) -> Option<usize> {
        self.terms.iter().position(|t| t.name == name)
    }

    /// Whether the terms form a *triangular partition*: triangles (and shoulder
    /// trapezoids/triangles at the ends) ordered by peak, where each term's support ends
    /// exactly at its neighbours' peaks, so at most two terms are active at any point and
    /// their memberships sum to one. The code generator specialises this case.
    pub fn is_triangular_partition(&self) -> bool {
        let pts: Option<Vec<(f64, f64, f64)>> = self
            .terms
            .iter()
            .map(|t| match t.shape {
                Shape::Triangle { a, b, c } => Some((a, b, c)),
                _ => None,
            })
            .collect();
        let Some(pts) = pts else { return false };
        if pts.len() < 2 {
            return false;
        }
        let u = self.universe;
        let first = pts[0];
        let last = pts[pts.len() - 1];
        if first.1 != u.lo || last.1 != u.hi {
            return false;
        }
        pts.windows(2)
            .all(|w| w[0].1 < w[1].1 && w[0].2 == w[1].1 && w[1].0 == w[0].1)
    }
}

/// A named membership function.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// The term's name, e.g. `NB`.
    pub name: String,
    /// Its shape and parameters.
    pub shape: Shape,
    /// Where the term is declared.
    pub span: Span,
}

pub use crate::shapes::Shape;

/// `n` evenly spaced triangles with 50 % overlap over `u` (what `triangles(...)` declares);
/// the end terms have their peak on the universe bound (left and right shoulders). `n >= 2`.
pub fn triangle_partition(u: Universe, n: usize) -> Vec<Shape> {
    let step = (u.hi - u.lo) / (n - 1) as f64;
    let peak = |k: usize| if k + 1 == n { u.hi } else { u.lo + k as f64 * step };
    (0..n)
        .map(|k| Shape::Triangle {
            a: peak(k.saturating_sub(1)),
            b: peak(k),
            c: peak((k + 1).min(n - 1)),
        })
        .collect()
}

/// An output variable: a variable plus what it yields when no rule fires.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// The variable (universe and terms).
    pub var: Variable,
    /// The value returned when the total firing strength for this output is zero, or when
    /// any input is NaN. NaN (`.fz`: `default nan`, fuzzylite's `default: nan`) is allowed.
    pub default: f64,
    /// Operators of this output alone (`.fz`: `output NAME in [lo, hi] with defuzzifier =
    /// ...`); unset ones are the system's. See [`System::output_ops`].
    pub ops: OutputOps,
}

impl Output {
    /// Whether the output's terms are Sugeno terms (singleton, constant, linear, function).
    pub fn is_sugeno(&self) -> bool {
        self.var.terms.iter().any(|t| t.shape.is_sugeno())
    }
}

/// The operators an output may set for itself, in place of its system's: fuzzylite sets
/// the aggregation and the defuzzifier per output, and the implication per rule block
/// (here, per output the block concludes about). `None`: the system's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OutputOps {
    /// The output's own implication.
    pub implication: Option<Implication>,
    /// The output's own aggregation.
    pub aggregation: Option<Aggregation>,
    /// The output's own defuzzifier.
    pub defuzzifier: Option<Defuzzifier>,
    /// `lock_previous` (fuzzylite's `lock-previous: true`): when the output would take its
    /// default (no rule fires, an input is NaN), it keeps its previous value instead, if it
    /// has one (not NaN). State: [`crate::interpret::Evaluator`] remembers it between
    /// evaluations; the generated code's `State::infer` does too, its `infer` starts afresh.
    pub lock_previous: bool,
    /// `lock_range` (fuzzylite's `lock-range: true` on an output): the value, default
    /// included, is clipped to the universe (Mamdani values lie in it anyway; this clips
    /// Sugeno outputs and defaults).
    pub lock_range: bool,
}

impl OutputOps {
    /// `system` with these settings in place of its own.
    pub fn over(self, system: Operators) -> Operators {
        Operators {
            implication: self.implication.unwrap_or(system.implication),
            aggregation: self.aggregation.unwrap_or(system.aggregation),
            defuzzifier: self.defuzzifier.unwrap_or(system.defuzzifier),
            ..system
        }
    }
}

/// A norm as a setting gives it: one of the kernel's named norms, or a formula of `a` and `b`
/// (`.fz`: `and = function("a * b")`; fuzzylite's `NormFunction`), the index of its
/// [`NormFormula`] in [`System::norms`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Norm<N> {
    /// A named norm.
    Named(N),
    /// A formula: its index in [`System::norms`].
    Function(usize),
}

impl<N> From<N> for Norm<N> {
    fn from(n: N) -> Self {
        Norm::Named(n)
    }
}

impl<N: Copy> Norm<N> {
    /// The named norm; `None` for a formula.
    pub fn named(self) -> Option<N> {
        match self {
            Norm::Named(n) => Some(n),
            Norm::Function(_) => None,
        }
    }
}

impl Norm<fuzzy_kernel::TNorm> {
    /// Whether the closed-form path applies ([`fuzzy_kernel::TNorm::is_piecewise_linear`]);
    /// never for a formula.
    pub fn is_piecewise_linear(self) -> bool {
        self.named().is_some_and(fuzzy_kernel::TNorm::is_piecewise_linear)
    }
}

impl Norm<fuzzy_kernel::SNorm> {
    /// Whether the closed-form path applies ([`fuzzy_kernel::SNorm::is_piecewise_linear`]);
    /// never for a formula.
    pub fn is_piecewise_linear(self) -> bool {
        self.named().is_some_and(fuzzy_kernel::SNorm::is_piecewise_linear)
    }
}

macro_rules! norm_consts {
    ($n:ident: $($v:ident),*) => {
        #[allow(non_upper_case_globals, missing_docs)]
        impl Norm<fuzzy_kernel::$n> {
            $(pub const $v: Self = Norm::Named(fuzzy_kernel::$n::$v);)*
        }
    };
}
norm_consts!(TNorm: Min, Product, BoundedDifference, DrasticProduct, EinsteinProduct, HamacherProduct, NilpotentMin);
norm_consts!(
    SNorm: Max,
    ProbSum,
    BoundedSum,
    DrasticSum,
    EinsteinSum,
    HamacherSum,
    NilpotentMax,
    NormalizedSum,
    Sum
);

/// A formula of a norm (`a`, `b`: variables 0 and 1) or of a hedge (`x`: variable 0), as
/// fuzzylite's `NormFunction` and `HedgeFunction` evaluate theirs: the value is whatever the
/// formula gives, never clipped (values outside [0, 1], NaN included, flow on as they do in
/// pyfuzzylite).
#[derive(Debug, Clone, PartialEq)]
pub struct NormFormula {
    /// The hedge's name (`hedge barely = function("...")`); empty for a norm.
    pub name: String,
    /// The formula as written.
    pub text: String,
    /// The parsed formula.
    pub expr: crate::expr::Expr,
    /// Where the formula is written.
    pub span: Span,
}

impl NormFormula {
    /// `f(a, b)`.
    #[inline]
    pub fn norm(&self, a: f64, b: f64) -> f64 {
        self.expr.eval(&[a, b])
    }

    /// `f(x)`.
    #[inline]
    pub fn hedge(&self, x: f64) -> f64 {
        self.expr.eval(&[x])
    }
}

/// A norm resolved against its system's formulas, as the interpreter hands it to the
/// kernel ([`fuzzy_kernel::TNormOp`], [`fuzzy_kernel::SNormOp`]).
#[derive(Debug, Clone, Copy)]
pub enum NormOp<'s, N> {
    /// A named norm.
    Named(N),
    /// A formula.
    Function(&'s NormFormula),
}

impl fuzzy_kernel::TNormOp<f64> for NormOp<'_, fuzzy_kernel::TNorm> {
    #[inline]
    fn t(self, a: f64, b: f64) -> f64 {
        match self {
            NormOp::Named(n) => n.apply(a, b),
            NormOp::Function(f) => f.norm(a, b),
        }
    }
    #[inline]
    fn named_t(self) -> Option<fuzzy_kernel::TNorm> {
        match self {
            NormOp::Named(n) => Some(n),
            NormOp::Function(_) => None,
        }
    }
}

impl fuzzy_kernel::SNormOp<f64> for NormOp<'_, fuzzy_kernel::SNorm> {
    #[inline]
    fn s(self, a: f64, b: f64) -> f64 {
        match self {
            NormOp::Named(n) => n.apply(a, b),
            NormOp::Function(f) => f.norm(a, b),
        }
    }
    #[inline]
    fn named_s(self) -> Option<fuzzy_kernel::SNorm> {
        match self {
            NormOp::Named(n) => Some(n),
            NormOp::Function(_) => None,
        }
    }
}

/// Fuzzy AND (a T-norm: `min`, `product`, `einstein_product`, ...; see
/// [`fuzzy_kernel::TNorm`]; or a formula, [`Norm::Function`]). `a and b and c` folds left
/// from `a`.
pub type AndOp = Norm<fuzzy_kernel::TNorm>;

/// Fuzzy OR (an S-norm: `max`, `probor`, `einstein_sum`, ...; see [`fuzzy_kernel::SNorm`];
/// or a formula). `a or b or c` folds left from `a`.
pub type OrOp = Norm<fuzzy_kernel::SNorm>;

/// How a rule's firing strength `w` shapes its consequent set: `T(w, μ(y))` with a T-norm
/// ([`fuzzy_kernel::TNorm`], or a formula): `min` clips, `product` scales.
pub type Implication = Norm<fuzzy_kernel::TNorm>;

/// How the implied sets of all rules are combined into one output set: an S-norm
/// ([`fuzzy_kernel::SNorm`], or a formula) folded pointwise from 0 in rule order. `max`,
/// `sum`, `bounded_sum` and `normalized_sum` of piecewise-linear sets are piecewise linear
/// (the exact defuzzifiers work in closed form); the others (`probor`, `einstein_sum`,
/// formulas, ...) are not, and the exact defuzzifiers integrate them numerically (adaptive
/// quadrature, as for smooth terms).
pub type Aggregation = Norm<fuzzy_kernel::SNorm>;

/// Where a discretised defuzzifier samples the output universe `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Grid {
    /// The `n` midpoints `y_i = lo + (i + 0.5) (hi - lo) / n`, `i = 0..n` (the midpoint
    /// rule; fuzzylite's convention). `.fz`: `centroid(100)`.
    Midpoint,
    /// `n >= 2` evenly spaced points including both bounds,
    /// `y_i = lo + i (hi - lo) / (n - 1)`, `i = 0..n`, the last exactly `hi` (MATLAB's
    /// `linspace`; its defuzzifiers use 101 points). `.fz`: `centroid(101, linspace)`.
    Linspace,
}

/// A discretised defuzzifier's samples: how many, and where.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sampling {
    /// The number of samples (`>= 1`; `>= 2` for [`Grid::Linspace`]).
    pub n: u32,
    /// Where they lie.
    pub grid: Grid,
}

impl Sampling {
    /// `n` midpoint samples ([`Grid::Midpoint`]).
    pub fn midpoint(n: u32) -> Self {
        Sampling {
            n,
            grid: Grid::Midpoint,
        }
    }

    /// `n` samples including both bounds ([`Grid::Linspace`]).
    pub fn linspace(n: u32) -> Self {
        Sampling {
            n,
            grid: Grid::Linspace,
        }
    }

    /// The `i`-th sample of `[lo, hi]` (`i < n`), computed as the interpreter and the
    /// generated code compute it: midpoint `lo + (i + 0.5) * ((hi - lo) / n)`; linspace
    /// `lo + i * (hi - lo) / (n - 1)`, exactly `lo` for `i == 0` and `hi` for `i == n - 1`.
    #[inline]
    pub fn point(&self, lo: f64, hi: f64, i: u32) -> f64 {
        self.grid.kernel().point(lo, hi, self.n, i)
    }
}

impl Grid {
    /// The kernel's grid.
    pub fn kernel(self) -> fuzzy_kernel::Grid {
        match self {
            Grid::Midpoint => fuzzy_kernel::Grid::Midpoint,
            Grid::Linspace => fuzzy_kernel::Grid::Linspace,
        }
    }
}

/// How the aggregated output set becomes one crisp number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Defuzzifier {
    /// Centre of gravity: `∫ y μ(y) dy / ∫ μ(y) dy` over the output universe. `None` means
    /// exact (closed form for piecewise-linear sets, adaptive quadrature to 1e-10 for smooth
    /// ones); `Some(sampling)` uses the samples of a [`Sampling`] grid.
    Centroid(Option<Sampling>),
    /// The point splitting the area under the aggregated set in half.
    Bisector(Option<Sampling>),
    /// The mean of the maximising set by length (plateaus weighted by their lengths; the
    /// midpoint of the smallest and largest maximising points when the set has no length).
    MeanOfMaximum(Option<Sampling>),
    /// Smallest maximising point.
    SmallestOfMaximum(Option<Sampling>),
    /// Largest maximising point.
    LargestOfMaximum(Option<Sampling>),
    /// Sugeno: `Σ w_i z_i / Σ w_i`.
    WeightedAverage,
    /// Sugeno: `Σ w_i z_i`.
    WeightedSum,
    /// fuzzylite's inverse Tsukamoto (`WeightedAverage TakagiSugeno` / `WeightedSum
    /// TakagiSugeno` on membership functions; `.fz` `weighted_average(inverse_tsukamoto)`,
    /// `weighted_sum(inverse_tsukamoto)`): each concluded term's activation degree `w` gives
    /// `z = μ(w)`, the term's membership at the degree; the output is `Σ w z / Σ w`
    /// (`average`) or `Σ w z` ([`fuzzy_kernel::inverse_tsukamoto`]).
    InverseTsukamoto {
        /// The weighted average (`weighted_average`) rather than the weighted sum.
        average: bool,
    },
}

impl Defuzzifier {
    /// The sampling, for the discretised variants (`None`: exact, or Sugeno).
    pub fn resolution(&self) -> Option<Sampling> {
        match *self {
            Defuzzifier::Centroid(n)
            | Defuzzifier::Bisector(n)
            | Defuzzifier::MeanOfMaximum(n)
            | Defuzzifier::SmallestOfMaximum(n)
            | Defuzzifier::LargestOfMaximum(n) => n,
            Defuzzifier::WeightedAverage | Defuzzifier::WeightedSum | Defuzzifier::InverseTsukamoto { .. } => None,
        }
    }

    /// Whether this defuzzifier is for Sugeno systems.
    pub fn is_sugeno(&self) -> bool {
        matches!(self, Defuzzifier::WeightedAverage | Defuzzifier::WeightedSum)
    }

    /// What the kernel looks for, for the Mamdani variants (`None` for Sugeno).
    pub fn kind(&self) -> Option<fuzzy_kernel::Kind> {
        use fuzzy_kernel::Kind;
        Some(match self {
            Defuzzifier::Centroid(_) => Kind::Centroid,
            Defuzzifier::Bisector(_) => Kind::Bisector,
            Defuzzifier::SmallestOfMaximum(_) => Kind::Smallest,
            Defuzzifier::LargestOfMaximum(_) => Kind::Largest,
            Defuzzifier::MeanOfMaximum(_) => Kind::Mean,
            Defuzzifier::WeightedAverage | Defuzzifier::WeightedSum | Defuzzifier::InverseTsukamoto { .. } => {
                return None
            }
        })
    }
}

pub use fuzzy_kernel::{Activation, Comparator};

/// The inference operators of a system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Operators {
    /// AND connective.
    pub and: AndOp,
    /// OR connective.
    pub or: OrOp,
    /// Implication.
    pub implication: Implication,
    /// Aggregation.
    pub aggregation: Aggregation,
    /// Defuzzification.
    pub defuzzifier: Defuzzifier,
    /// Which rules fire, and with what strength (fuzzylite's activation methods;
    /// `general`, the default: every rule, with its strength).
    pub activation: Activation,
}

impl Default for Operators {
    /// Mamdani's classic choice: min, max, min, max, exact centroid.
    fn default() -> Self {
        Operators {
            and: AndOp::Min,
            or: OrOp::Max,
            implication: Implication::Min,
            aggregation: Aggregation::Max,
            defuzzifier: Defuzzifier::Centroid(None),
            activation: Activation::General,
        }
    }
}

/// A rule's condition.
#[derive(Debug, Clone, PartialEq)]
pub enum Antecedent {
    /// `input is term` (indices into the system's inputs and that input's terms).
    Is {
        /// Input index.
        input: usize,
        /// Term index within that input.
        term: usize,
    },
    /// `output is term` (fuzzylite's chained outputs): the *activation degree* of the term
    /// in the output's fuzzy set, not a membership of its crisp value: the strengths of
    /// every rule concluding `output is term`, folded with the output's aggregation
    /// ([`fuzzy_kernel::accumulate`]). Rules are evaluated in [`System::rule_order`], so
    /// every rule concluding the output comes first; a cycle is refused by the checker.
    /// Mamdani outputs only.
    Output {
        /// Output index.
        output: usize,
        /// Term index within that output.
        term: usize,
    },
    /// `not a`: `1 - μ`.
    Not(Box<Antecedent>),
    /// A hedge other than `not` on a test, `input is very term`: the hedge of the value.
    Hedge(Hedge, Box<Antecedent>),
    /// An expression hedge on a test, `input is barely term`: the index of its formula in
    /// [`System::hedges`], applied to the value (fuzzylite's `HedgeFunction`).
    HedgeFunction(usize, Box<Antecedent>),
    /// `input is any`: 1 whatever the input (fuzzylite's `any`).
    Any {
        /// Input index.
        input: usize,
    },
    /// `a and b and ...` with the system's AND.
    And(Vec<Antecedent>),
    /// `a or b or ...` with the system's OR.
    Or(Vec<Antecedent>),
}

impl Antecedent {
    /// Every `(output, term)` the condition reads ([`Antecedent::Output`]), in order.
    pub fn output_reads(&self) -> Vec<(usize, usize)> {
        fn go(a: &Antecedent, out: &mut Vec<(usize, usize)>) {
            match a {
                Antecedent::Is { .. } => {}
                Antecedent::Output { output, term } => out.push((*output, *term)),
                Antecedent::Hedge(_, x) | Antecedent::HedgeFunction(_, x) | Antecedent::Not(x) => go(x, out),
                Antecedent::Any { .. } => {}
                Antecedent::And(ps) | Antecedent::Or(ps) => ps.iter().for_each(|p| go(p, out)),
            }
        }
        let mut out = Vec::new();
        go(self, &mut out);
        out
    }

    /// Whether a hedge other than `not`, or `any`, occurs in the condition.
    pub fn has_hedges(&self) -> bool {
        match self {
            Antecedent::Is { .. } | Antecedent::Output { .. } => false,
            Antecedent::Hedge(..) | Antecedent::HedgeFunction(..) | Antecedent::Any { .. } => true,
            Antecedent::Not(x) => x.has_hedges(),
            Antecedent::And(ps) | Antecedent::Or(ps) => ps.iter().any(Antecedent::has_hedges),
        }
    }

    /// A canonical text for the condition: nested connectives of the same kind flattened and
    /// operands sorted and deduplicated, so `a and b` and `b and a` compare equal (the
    /// checker's duplicate-rule test; matching rules across formats).
    pub fn canonical(&self) -> String {
        fn flat<'a>(a: &'a Antecedent, and: bool, out: &mut Vec<&'a Antecedent>) {
            match a {
                Antecedent::And(ps) if and => ps.iter().for_each(|p| flat(p, and, out)),
                Antecedent::Or(ps) if !and => ps.iter().for_each(|p| flat(p, and, out)),
                other => out.push(other),
            }
        }
        match self {
            Antecedent::Is { input, term } => format!("{input}:{term}"),
            Antecedent::Output { output, term } => format!("o{output}:{term}"),
            Antecedent::Not(inner) => format!("!({})", inner.canonical()),
            Antecedent::Hedge(h, inner) => format!("{h:?}({})", inner.canonical()),
            Antecedent::HedgeFunction(h, inner) => format!("hedge{h}({})", inner.canonical()),
            Antecedent::Any { input } => format!("{input}:*"),
            Antecedent::And(_) | Antecedent::Or(_) => {
                let and = matches!(self, Antecedent::And(_));
                let mut parts = Vec::new();
                flat(self, and, &mut parts);
                let mut keys: Vec<String> = parts.into_iter().map(Antecedent::canonical).collect();
                keys.sort();
                keys.dedup();
                if keys.len() == 1 {
                    return keys.remove(0);
                }
                format!("{}({})", if and { "&" } else { "|" }, keys.join(","))
            }
        }
    }
}

/// One consequent `output is [hedges] term`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Consequent {
    /// Output index.
    pub output: usize,
    /// Term index within that output.
    pub term: usize,
    /// The hedges written before the term (`then u is very PB`), which fuzzylite applies to
    /// the rule's firing strength for this consequent (innermost, the last written, first).
    pub hedges: Hedges,
}

impl Consequent {
    /// `output is term`, no hedges.
    pub fn new(output: usize, term: usize) -> Self {
        Consequent {
            output,
            term,
            hedges: Hedges::NONE,
        }
    }
}

pub use fuzzy_kernel::Hedge;

/// One hedge of a conclusion: a built-in one, or an expression hedge (fuzzylite's
/// `HedgeFunction`, its index in [`System::hedges`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HedgeOp {
    /// `very`, `somewhat`, `not`, ...
    Named(Hedge),
    /// `hedge barely = function("x ^ 1.3")`: the index of its formula.
    Function(usize),
}

impl HedgeOp {
    /// `x` under this hedge; an expression hedge is looked up in `functions` (the
    /// system's [`System::hedges`]; `x` unchanged for an index past its end, which the
    /// checker never builds).
    #[inline]
    pub fn apply(self, x: f64, functions: &[NormFormula]) -> f64 {
        match self {
            HedgeOp::Named(h) => h.apply(x),
            HedgeOp::Function(i) => functions.get(i).map_or(x, |f| f.hedge(x)),
        }
    }
}

/// At most [`Hedges::MAX`] hedges, as written left to right (outermost first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Hedges {
    list: [HedgeOp; Hedges::MAX],
    len: u8,
}

impl Hedges {
    /// The most hedges one consequent may have.
    pub const MAX: usize = 4;
    /// No hedges.
    pub const NONE: Hedges = Hedges {
        list: [HedgeOp::Named(Hedge::Not); Hedges::MAX],
        len: 0,
    };

    /// The hedges of `list` (as written, outermost first); `None` when there are more than
    /// [`Hedges::MAX`].
    pub fn of(list: &[HedgeOp]) -> Option<Hedges> {
        let mut h = Hedges::NONE;
        if list.len() > Hedges::MAX {
            return None;
        }
        h.list[..list.len()].copy_from_slice(list);
        h.len = list.len() as u8;
        Some(h)
    }

    /// The built-in hedges `list` (as written, outermost first); `None` when there are more
    /// than [`Hedges::MAX`].
    pub fn named(list: &[Hedge]) -> Option<Hedges> {
        let ops: Vec<HedgeOp> = list.iter().map(|&h| HedgeOp::Named(h)).collect();
        Hedges::of(&ops)
    }

    /// The hedges as written, outermost first.
    pub fn as_slice(&self) -> &[HedgeOp] {
        &self.list[..usize::from(self.len)]
    }

    /// The hedges as written when every one is built in; `None` when one is an expression
    /// hedge (what the formats without formulas cannot write).
    pub fn builtin(&self) -> Option<Vec<Hedge>> {
        self.as_slice()
            .iter()
            .map(|h| match h {
                HedgeOp::Named(h) => Some(*h),
                HedgeOp::Function(_) => None,
            })
            .collect()
    }

    /// The first expression hedge, if any (its index in [`System::hedges`]).
    pub fn first_function(&self) -> Option<usize> {
        self.as_slice().iter().find_map(|h| match h {
            HedgeOp::Function(i) => Some(*i),
            HedgeOp::Named(_) => None,
        })
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// `x` hedged: the last written hedge first, as fuzzylite's `Consequent.modify` applies
    /// them; `functions` are the system's expression hedges ([`System::hedges`]).
    pub fn apply(&self, x: f64, functions: &[NormFormula]) -> f64 {
        self.as_slice().iter().rev().fold(x, |v, h| h.apply(v, functions))
    }
}

/// Where a rule was written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RuleOrigin {
    /// A single `if ... then ...` rule.
    Single,
    /// Cell `(row, col)` of table `table` (index into [`System::tables`]).
    Table {
        /// Table index.
        table: usize,
        /// Row index (0 = first row as written).
        row: usize,
        /// Column index (0 = first column as written).
        col: usize,
    },
}

/// One rule: `if antecedent then consequents with weight`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// The condition.
    pub antecedent: Antecedent,
    /// What it concludes (one or more outputs).
    pub consequents: Vec<Consequent>,
    /// Weight in `[0, 1]`, multiplied into the firing strength (1 unless written).
    pub weight: f64,
    /// Where it came from.
    pub origin: RuleOrigin,
    /// The source text it came from (the whole rule, or the table cell).
    pub span: Span,
}

impl Rule {
    /// Whether the rule has a hedge (other than `not` in its condition), or `any`: what
    /// `.fis` and `.fcl` cannot write.
    pub fn has_hedges(&self) -> bool {
        self.antecedent.has_hedges() || self.consequents.iter().any(|c| !c.hedges.is_empty())
    }
}

/// A rule table as written: `output` as a function of `row_input` (rows) and `col_input`
/// (columns).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The output every cell concludes about.
    pub output: usize,
    /// The input indexing the rows.
    pub row_input: usize,
    /// The input indexing the columns.
    pub col_input: usize,
    /// Term index of each row (as written, top to bottom).
    pub row_terms: Vec<usize>,
    /// Term index of each column (as written, left to right).
    pub col_terms: Vec<usize>,
    /// `cells[row][col]`: the output term, or `None` for an empty cell (`-`).
    pub cells: Vec<Vec<Option<usize>>>,
    /// Where the table is written.
    pub span: Span,
}

impl fmt::Display for Span {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}..{}", self.start, self.end)
    }
}
