//! Rule conditions: parse-tree pairs → [`Condition`], once for every pest grammar that
//! writes conditions the same way (`.fz`, and FCL in upper case):
//!
//! ```text
//! disjunction = conjunction (OR conjunction)*
//! conjunction = negation (AND negation)*
//! negation    = NOT negation | "(" disjunction ")" | is_test
//! is_test     = ident IS (NOT | hedge)* ident
//! hedge       = ("very" | "somewhat" | "extremely" | "seldom") &(NOT | ident)
//! ```
//!
//! A grammar takes part by saying which of its rules are which ([`ConditionGrammar`]).

use crate::ast::{Condition, Ident};
use crate::model::Span;
use pest::iterators::Pair;

/// What a grammar rule is, as far as conditions go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Node {
    /// `a or b or ...`.
    Disjunction,
    /// `a and b and ...`.
    Conjunction,
    /// `not x`, `(x)` or a test.
    Negation,
    /// `var is [not] term`.
    IsTest,
    /// The `not` keyword.
    Not,
    /// A hedge word.
    Hedge,
    /// A name.
    Ident,
    /// Anything else (other keywords, parentheses): skipped.
    Other,
}

/// A pest grammar whose conditions have the shape of the module docs.
pub(crate) trait ConditionGrammar: pest::RuleType {
    /// What `self` is.
    fn node(self) -> Node;
}

fn node<R: ConditionGrammar>(p: &Pair<R>) -> Node {
    p.as_rule().node()
}

fn span<R: ConditionGrammar>(p: &Pair<R>) -> Span {
    Span::new(p.as_span().start(), p.as_span().end())
}

/// An empty name at `span`, for a part the grammar left out (only reached on a tree the
/// grammar cannot produce; the checker reports it as an unknown name).
fn empty(span: Span) -> Ident {
    Ident {
        name: String::new(),
        span,
    }
}

/// `a or b or c`; a single operand is returned as it is.
pub(crate) fn disjunction<R: ConditionGrammar>(p: Pair<R>) -> Condition {
    operands(p, Node::Conjunction, conjunction, Condition::Or)
}

/// `a and b and c`; a single operand is returned as it is.
fn conjunction<R: ConditionGrammar>(p: Pair<R>) -> Condition {
    operands(p, Node::Negation, negation, Condition::And)
}

/// The children of `p` that are `part`s, lowered, and joined when there are several.
fn operands<R: ConditionGrammar>(
    p: Pair<R>,
    part: Node,
    lower: fn(Pair<R>) -> Condition,
    join: fn(Vec<Condition>) -> Condition,
) -> Condition {
    let mut parts: Vec<Condition> = p.into_inner().filter(|c| node(c) == part).map(lower).collect();
    if parts.len() == 1 {
        parts.remove(0)
    } else {
        join(parts)
    }
}

fn negation<R: ConditionGrammar>(p: Pair<R>) -> Condition {
    let sp = span(&p);
    let mut inner = p.into_inner().filter(|c| node(c) != Node::Other);
    match inner.next() {
        Some(first) if node(&first) == Node::Not => {
            let rest = inner.next().map_or(Condition::And(Vec::new()), negation);
            Condition::Not(Box::new(rest))
        }
        Some(first) if node(&first) == Node::Disjunction => disjunction(first),
        Some(first) if node(&first) == Node::IsTest => is_test(first),
        _ => Condition::Is {
            var: empty(sp),
            negated: false,
            hedges: Vec::new(),
            term: empty(sp),
            span: sp,
        },
    }
}

fn is_test<R: ConditionGrammar>(p: Pair<R>) -> Condition {
    let sp = span(&p);
    let (var, negated, hedges, term) = test_parts(p);
    Condition::Is {
        var: var.unwrap_or_else(|| empty(sp)),
        negated: negated.is_some(),
        hedges,
        term: term.unwrap_or_else(|| empty(sp)),
        span: sp,
    }
}

/// The parts of `VAR is [not] [HEDGES] TERM` (a test or a conclusion): the variable,
/// whether `not` comes right after `is`, the hedges after that (a later `not` as the word
/// `not`), the term.
pub(crate) fn test_parts<R: ConditionGrammar>(p: Pair<R>) -> (Option<Ident>, Option<Span>, Vec<Ident>, Option<Ident>) {
    let mut negated = None;
    let mut hedges = Vec::new();
    let mut ids = Vec::new();
    let word = |c: &Pair<R>| Ident {
        name: c.as_str().to_string(),
        span: span(c),
    };
    for c in p.into_inner() {
        match node(&c) {
            Node::Not if negated.is_none() && hedges.is_empty() => negated = Some(span(&c)),
            Node::Not => hedges.push(Ident {
                name: "not".to_string(),
                span: span(&c),
            }),
            // The hedge's own word (the rule also spans the space before the next word).
            Node::Hedge => match c.clone().into_inner().next() {
                Some(w) => hedges.push(word(&w)),
                None => hedges.push(word(&c)),
            },
            Node::Ident => ids.push(word(&c)),
            _ => {}
        }
    }
    let mut ids = ids.into_iter();
    (ids.next(), negated, hedges, ids.next())
}

/// Implements [`ConditionGrammar`] for the pest `Rule` enum `$rule` of a grammar whose
/// condition rules are named as in the module docs (`disjunction`, `conjunction`,
/// `negation`, `is_test`, `kw_not`, `ident`); every other rule is [`Node::Other`].
macro_rules! condition_grammar {
    ($rule:ident $(, $hedge:ident)*) => {
        impl $crate::parse::condition::ConditionGrammar for $rule {
            fn node(self) -> $crate::parse::condition::Node {
                use $crate::parse::condition::Node;
                match self {
                    $rule::disjunction => Node::Disjunction,
                    $rule::conjunction => Node::Conjunction,
                    $rule::negation => Node::Negation,
                    $rule::is_test => Node::IsTest,
                    $rule::kw_not => Node::Not,
                    $rule::hedge $(| $rule::$hedge)* => Node::Hedge,
                    $rule::ident => Node::Ident,
                    _ => Node::Other,
                }
            }
        }
    };
}
pub(crate) use condition_grammar;
