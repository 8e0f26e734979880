//! The parse tree: what the text says, with every piece located, before any name is
//! resolved or any number is checked. [`crate::check`] turns it into the model.

use crate::model::Span;

/// A name as written, with its location.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ident {
    /// The text.
    pub name: String,
    /// Where it is.
    pub span: Span,
}

/// A number as written (decimal or fraction), already evaluated. It may be non-finite
/// (`1e999`, `1/0`); the checker reports that.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number {
    /// The value.
    pub value: f64,
    /// Where it is.
    pub span: Span,
}

/// A whole file.
#[derive(Debug, Clone, PartialEq)]
pub struct File {
    /// The systems, in order.
    pub systems: Vec<SystemDecl>,
    /// The trees of systems (`tree NAME { connect a.out -> b.in ... }`), in order.
    pub trees: Vec<TreeDecl>,
}

/// `tree NAME { connect SYSTEM.OUTPUT -> SYSTEM.INPUT ... }`: systems of the file connected
/// into one (MATLAB's `fistree`).
#[derive(Debug, Clone, PartialEq)]
pub struct TreeDecl {
    /// The name.
    pub name: Ident,
    /// The connections, in order.
    pub connections: Vec<ConnectionDecl>,
    /// The whole declaration.
    pub span: Span,
}

/// `connect FROM_SYSTEM.OUTPUT -> TO_SYSTEM.INPUT`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionDecl {
    /// The sending system and its output.
    pub from: (Ident, Ident),
    /// The receiving system and its input.
    pub to: (Ident, Ident),
    /// The whole connection.
    pub span: Span,
}

/// `system NAME { ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemDecl {
    /// The name.
    pub name: Ident,
    /// The items, in order.
    pub items: Vec<Item>,
    /// The whole declaration.
    pub span: Span,
}

/// One item of a system body.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `input ...`.
    Input(VarDecl),
    /// `output ...`.
    Output(VarDecl),
    /// `and = min` and friends.
    Setting(Setting),
    /// `table OUTPUT { ... }`.
    Table(TableDecl),
    /// `if ... then ...`.
    Rule(RuleDecl),
    /// `properties { ... }`: the properties, and the whole block.
    Properties(Vec<PropertyDecl>, Span),
    /// `rules NAME [disabled] [with ...] { ... }`: a named rule block.
    Block(BlockDecl),
    /// `hedge NAME = function("...")`: an expression hedge.
    Hedge(HedgeDecl),
}

/// `hedge NAME = function("formula")`: a hedge written as a formula of `x` (fuzzylite's
/// `HedgeFunction`).
#[derive(Debug, Clone, PartialEq)]
pub struct HedgeDecl {
    /// The hedge's name.
    pub name: Ident,
    /// The formula (`None` when the quotes are missing: reported by the checker).
    pub formula: Option<Formula>,
    /// The whole definition.
    pub span: Span,
}

/// `rules NAME [disabled] [with and = ..., or = ..., implication = ..., activation = ...] {
/// rules and tables }`: a rule block with operators of its own (fuzzylite's `RuleBlock`).
#[derive(Debug, Clone, PartialEq)]
pub struct BlockDecl {
    /// The block's name.
    pub name: Ident,
    /// `disabled`: where it is written (`None`: the block is enabled).
    pub disabled: Option<Span>,
    /// The `with` settings, in order.
    pub settings: Vec<Setting>,
    /// Its rules and tables ([`Item::Rule`] and [`Item::Table`] only), in order.
    pub items: Vec<Item>,
    /// The whole block.
    pub span: Span,
}

/// An input or output declaration.
#[derive(Debug, Clone, PartialEq)]
pub struct VarDecl {
    /// The variable's name.
    pub name: Ident,
    /// Lower bound of the universe.
    pub lo: Number,
    /// Upper bound of the universe.
    pub hi: Number,
    /// The universe text `in [lo, hi]`.
    pub universe_span: Span,
    /// `default N` (outputs only).
    pub default: Option<Number>,
    /// `with KEY = VALUE, ...` (outputs only): operators of this output alone; the flags
    /// `lock_previous` and `lock_range` are settings with that key and an empty value.
    pub settings: Vec<Setting>,
    /// The terms.
    pub terms: TermSet,
    /// The whole declaration.
    pub span: Span,
}

/// How a variable's terms are given.
#[derive(Debug, Clone, PartialEq)]
pub enum TermSet {
    /// `= triangles(A, B, C)`: evenly spaced triangles with 50 % overlap.
    Triangles {
        /// The term names, left to right.
        names: Vec<Ident>,
        /// The `triangles(...)` text.
        span: Span,
    },
    /// `{ A = shape(p, ...) ... }`.
    Explicit(Vec<TermDecl>),
}

/// `NAME = shape(p1, p2, ...)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TermDecl {
    /// The term's name.
    pub name: Ident,
    /// The shape keyword as written.
    pub shape: Ident,
    /// The parameters.
    pub params: Vec<Number>,
    /// The parameter list text (inside the parentheses).
    pub params_span: Span,
    /// `function("...")`: the formula (then `shape` is `function` and `params` is empty).
    pub formula: Option<Formula>,
    /// The whole definition.
    pub span: Span,
}

/// The text of an expression term's formula, as written (without the quotes), and where
/// it is in the host file: the checker parses it with [`crate::expr::parse`] at
/// `span.start`, so its errors point into the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Formula {
    /// The formula.
    pub text: String,
    /// Where the formula's text starts and ends.
    pub span: Span,
}

/// `KEY = VALUE`, `KEY = VALUE(N)` or `KEY = VALUE(N, GRID)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// `and`, `or`, `implication`, `aggregation` or `defuzzifier`.
    pub key: Ident,
    /// The operator's name.
    pub value: Ident,
    /// The optional argument (a sample count).
    pub arg: Option<Number>,
    /// The optional second argument, after the sample count: the sample grid
    /// (`midpoint` or `linspace`); alone, a weighted defuzzifier's kind
    /// (`weighted_average(inverse_tsukamoto)`).
    pub grid: Option<Ident>,
    /// `activation = threshold(>= 0.5)`: the comparison before the argument.
    pub comparator: Option<Ident>,
    /// `activation = first(2, 0.5)`: a second number.
    pub arg2: Option<Number>,
    /// `and = function("a * b")`: a norm's formula (then `value` is `function`).
    pub formula: Option<Formula>,
    /// The whole setting.
    pub span: Span,
}

/// `table OUTPUT { ROW \ COL | terms ... rows ... }`.
#[derive(Debug, Clone, PartialEq)]
pub struct TableDecl {
    /// The output the cells conclude about.
    pub output: Ident,
    /// The variable whose terms label the rows.
    pub row_var: Ident,
    /// The variable whose terms label the columns.
    pub col_var: Ident,
    /// The column terms, left to right.
    pub columns: Vec<Ident>,
    /// The rows, top to bottom.
    pub rows: Vec<TableRow>,
    /// The header line.
    pub header_span: Span,
    /// The whole table.
    pub span: Span,
}

/// One row: its term, then one cell per column.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// The row's term.
    pub term: Ident,
    /// The cells, left to right; `None` for an empty cell (`-` or `.`).
    pub cells: Vec<Cell>,
    /// The row's text.
    pub span: Span,
}

/// A table cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The output term, or `None` for an empty cell.
    pub term: Option<String>,
    /// Where it is.
    pub span: Span,
}

/// `if CONDITION then OUT is TERM, ... [with W]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleDecl {
    /// The condition.
    pub condition: Condition,
    /// What it concludes.
    pub consequents: Vec<Conclusion>,
    /// `with W`.
    pub weight: Option<Number>,
    /// The whole rule.
    pub span: Span,
}

/// One conclusion `OUT is [HEDGES] TERM`.
#[derive(Debug, Clone, PartialEq)]
pub struct Conclusion {
    /// The output.
    pub output: Ident,
    /// The hedges between `is` and the term, as written (`not` included).
    pub hedges: Vec<Ident>,
    /// The term.
    pub term: Ident,
}

/// fuzzylite's reading of a rule's conclusions (C++ and pyfuzzylite alike): a conclusion's
/// hedges apply to the strength the previous conclusion left. In `.fz` each conclusion's
/// hedges apply to the rule's strength, so each conclusion gets the earlier ones' hedges
/// after its own (`then a is very A and b is B` → `a is very A, b is very B`).
pub fn carry_conclusion_hedges(conclusions: &mut [Conclusion]) {
    let mut before: Vec<Ident> = Vec::new();
    for c in conclusions {
        c.hedges.extend(before.iter().cloned());
        before = c.hedges.clone();
    }
}

impl Conclusion {
    /// `output is term`, no hedges.
    pub fn new(output: Ident, term: Ident) -> Self {
        Conclusion {
            output,
            hedges: Vec::new(),
            term,
        }
    }
}

/// A rule's condition as written.
#[derive(Debug, Clone, PartialEq)]
pub enum Condition {
    /// `VAR is [not] [HEDGES] TERM`.
    Is {
        /// The variable.
        var: Ident,
        /// Whether `not` was written right after `is`.
        negated: bool,
        /// The hedges after that, as written (a later `not` included); the term may be
        /// `any`.
        hedges: Vec<Ident>,
        /// The term.
        term: Ident,
        /// The whole test.
        span: Span,
    },
    /// `not CONDITION`.
    Not(Box<Condition>),
    /// `A and B and ...`.
    And(Vec<Condition>),
    /// `A or B or ...`.
    Or(Vec<Condition>),
}

/// One line of a `properties { ... }` block, as written (see [`crate::properties`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PropertyDecl {
    /// The output it is about.
    pub output: Ident,
    /// What it says.
    pub kind: PropertyKind,
    /// `slow`: checked by `fz test` only, not at build time.
    pub slow: bool,
    /// `where VAR in [lo, hi], ...` (empty: the whole input box).
    pub region: Vec<RangeDecl>,
    /// The whole property.
    pub span: Span,
}

/// What a property says.
#[derive(Debug, Clone, PartialEq)]
pub enum PropertyKind {
    /// `u(e = 0.5, de = 0) ≈ -0.33 ± 0.01`.
    Example {
        /// The inputs' values.
        at: Vec<(Ident, Number)>,
        /// The expected value.
        value: Number,
        /// The tolerance (absent: 1e-9).
        tolerance: Option<Number>,
    },
    /// `u is odd` (`true`) or `u is even` (`false`).
    Symmetry {
        /// Odd rather than even.
        odd: bool,
    },
    /// `u is increasing in e` / `decreasing` (not strictly).
    Monotone {
        /// Increasing rather than decreasing.
        increasing: bool,
        /// The input.
        input: Ident,
        /// `± t`: how far the output may move the wrong way (absent: 1e-9).
        tolerance: Option<Number>,
    },
    /// `u in [lo, hi]`.
    Bounds {
        /// Lower bound.
        lo: Number,
        /// Upper bound.
        hi: Number,
    },
}

/// `VAR in [lo, hi]` in a `where` clause.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeDecl {
    /// The input.
    pub var: Ident,
    /// Lower end.
    pub lo: Number,
    /// Upper end.
    pub hi: Number,
    /// The whole range.
    pub span: Span,
}
