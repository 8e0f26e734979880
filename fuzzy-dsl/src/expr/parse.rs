//! Expression text → [`Expr`], every error located in the host file.

use super::{Alias, BinOp, Const, Expr, Kind, UnOp, ALIASES, FUNCTIONS};
use crate::diagnostic::Diagnostic;
use crate::model::Span;
use pest::iterators::Pair;
use pest::Parser;

#[derive(pest_derive::Parser)]
#[grammar = "expr/expr.pest"]
struct ExprParser;

type P<'i> = Pair<'i, Rule>;

/// The children of `p` that carry meaning (not `)` and `,`).
fn parts(p: P) -> Vec<P> {
    p.into_inner()
        .filter(|c| !matches!(c.as_rule(), Rule::close | Rule::comma))
        .collect()
}

/// At most this many parentheses, prefix operators and powers inside one another.
pub const MAX_NESTING: usize = 64;

/// At most this many operations deep in the tree.
pub const MAX_DEPTH: usize = 1024;

/// Parse `text`, which starts at byte `offset` of its host file, resolving names against
/// `scope` (a variable's index is its position there). Every error is located in the host
/// file (spans are `offset`-based); unknown names are all reported, with the scope as hint.
pub fn parse(text: &str, offset: usize, scope: &[&str]) -> Result<Expr, Vec<Diagnostic>> {
    let at = |s: usize, e: usize| Span::new(offset + s, offset + e);
    if let Some((pos, len)) = too_deep(text) {
        return Err(vec![Diagnostic::error(
            format!("the expression nests more than {MAX_NESTING} levels deep"),
            at(pos, pos + len),
        )
        .with_label("too deep")
        .with_hint(
            "parentheses, prefix operators and powers nest here; simplify the expression",
        )]);
    }
    let mut pairs = ExprParser::parse(Rule::formula, text).map_err(|e| vec![syntax_error(text, offset, &e)])?;
    let Some(top) = pairs.next().and_then(|f| f.into_inner().next()) else {
        return Err(vec![
            Diagnostic::error("empty expression", at(0, text.len())).with_label("no expression")
        ]);
    };
    let mut b = Builder {
        offset,
        scope,
        errors: Vec::new(),
    };
    let e = b.expr(top);
    match e {
        Some(e) if b.errors.is_empty() => Ok(e.0),
        _ if b.errors.is_empty() => Err(vec![Diagnostic::error("invalid expression", at(0, text.len()))]),
        _ => Err(b.errors),
    }
}

fn syntax_error(text: &str, offset: usize, e: &pest::error::Error<Rule>) -> Diagnostic {
    let mut d = crate::parse::worded_error(
        text,
        e,
        describe,
        hint_for,
        "the expression ends too early: is an operand or `)` missing?",
    );
    d.span = Span::new(d.span.start + offset, d.span.end + offset);
    if text.trim().is_empty() {
        d.message = "empty expression".to_string();
    } else if let Some(m) = d.message.strip_suffix("found end of file") {
        // the expression may sit inside a longer line of its host file
        d.message = format!("{m}found the end of the expression");
    }
    d
}

fn describe(r: Rule) -> Option<&'static str> {
    Some(match r {
        Rule::number => "a number",
        Rule::name | Rule::call => "a name",
        Rule::or_op => "`or`",
        Rule::and_op => "`and`",
        Rule::cmp_op => "a comparison",
        Rule::add_op | Rule::mul_op | Rule::pow_op => "an operator",
        Rule::sign
        | Rule::bang
        | Rule::disj
        | Rule::conj
        | Rule::cmp
        | Rule::sum
        | Rule::product
        | Rule::unary
        | Rule::power
        | Rule::tight => "an operand",
        Rule::EOI => "the end of the expression",
        Rule::close => "`)`",
        Rule::comma => "`,`",
        _ => return None,
    })
}

fn hint_for(expected: &[&str]) -> &'static str {
    let has = |s: &str| expected.iter().any(|e| e.contains(s));
    if has("an operator") {
        "operands are joined by operators: + - * / % ^ < <= > >= == != and or"
    } else if has("a number") || has("an operand") {
        "an operand is a number, a variable, a call such as sin(x), or an expression in parentheses"
    } else {
        "see the syntax in fuzzy-dsl/src/expr/mod.rs"
    }
}

/// The first place where `text` nests deeper than [`MAX_NESTING`] (offset, length), counted
/// on the characters so that the grammar (which recurses once per level) never sees it.
///
/// A level is an open parenthesis, or a prefix operator or power operator since the last
/// operator that binds more loosely (which ends the recursion they started).
fn too_deep(text: &str) -> Option<(usize, usize)> {
    let mut chains: Vec<usize> = vec![0];
    // Whether the previous token ends an operand (so `-` is binary, not a sign).
    let mut after_operand = false;
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let mut len = 1;
        let mut deeper = false;
        match c {
            b'(' => {
                chains.push(0);
                after_operand = false;
            }
            b')' => {
                if chains.len() > 1 {
                    chains.pop();
                }
                after_operand = true;
            }
            b'^' => {
                deeper = true;
                after_operand = false;
            }
            b'*' if b.get(i + 1) == Some(&b'*') => {
                len = 2;
                deeper = true;
                after_operand = false;
            }
            b'!' if b.get(i + 1) != Some(&b'=') => {
                deeper = true;
                after_operand = false;
            }
            b'~' => {
                deeper = true;
                after_operand = false;
            }
            b'-' | b'+' if !after_operand => deeper = true,
            b' ' | b'\t' | b'\r' | b'\n' => {}
            c if c.is_ascii_alphanumeric() || c == b'_' || c == b'.' => {
                let start = i;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'.') {
                    // an exponent sign belongs to the number: 1e-3
                    if (b[i] == b'e' || b[i] == b'E')
                        && b[start].is_ascii_digit()
                        && matches!(b.get(i + 1), Some(b'-' | b'+'))
                    {
                        i += 1;
                    }
                    i += 1;
                }
                let word = &text[start..i];
                // `and` / `or` are operators
                after_operand = !(word == "and" || word == "or");
                if !after_operand {
                    if let Some(top) = chains.last_mut() {
                        *top = 0;
                    }
                }
                continue;
            }
            _ => {
                // any other operator binds more loosely than signs and powers
                if let Some(top) = chains.last_mut() {
                    *top = 0;
                }
                after_operand = false;
            }
        }
        if deeper {
            if let Some(top) = chains.last_mut() {
                *top += 1;
            }
        }
        let depth = chains.len() - 1 + chains.iter().sum::<usize>();
        if depth > MAX_NESTING {
            return Some((i, len));
        }
        i += len;
    }
    None
}

/// A node and its depth.
type Node = (Expr, usize);

struct Builder<'s> {
    offset: usize,
    scope: &'s [&'s str],
    errors: Vec<Diagnostic>,
}

impl Builder<'_> {
    fn span(&self, p: &P) -> Span {
        Span::new(self.offset + p.as_span().start(), self.offset + p.as_span().end())
    }

    /// A node with `kind` over `span`, refused when deeper than [`MAX_DEPTH`].
    fn node(&mut self, kind: Kind, span: Span, depth: usize) -> Option<Node> {
        if depth > MAX_DEPTH {
            if self.errors.is_empty() {
                self.errors.push(
                    Diagnostic::error(format!("the expression is more than {MAX_DEPTH} operations deep"), span)
                        .with_label("too deep")
                        .with_hint("split the expression, or group a long chain with parentheses"),
                );
            }
            return None;
        }
        Some((Expr { kind, span }, depth))
    }

    fn binary(&mut self, op: BinOp, a: Node, b: Node) -> Option<Node> {
        let span = Span::new(a.0.span.start, b.0.span.end);
        let depth = 1 + a.1.max(b.1);
        self.node(Kind::Binary(op, Box::new(a.0), Box::new(b.0)), span, depth)
    }

    fn expr(&mut self, p: P) -> Option<Node> {
        match p.as_rule() {
            Rule::disj | Rule::conj | Rule::sum | Rule::product | Rule::cmp => self.chain(p),
            Rule::unary => self.unary(p),
            Rule::power => {
                let mut inner = parts(p).into_iter();
                let base = self.expr(inner.next()?);
                match (inner.next(), inner.next()) {
                    (Some(_op), Some(exp)) => {
                        let exp = self.expr(exp);
                        self.binary(BinOp::Pow, base?, exp?)
                    }
                    _ => base,
                }
            }
            Rule::tight => self.tight(p),
            Rule::number => self.number(p),
            Rule::name => self.name(p),
            Rule::call => self.call(p),
            _ => None,
        }
    }

    /// A left-associative chain `a op b op c ...` (one operator at most for comparisons).
    fn chain(&mut self, p: P) -> Option<Node> {
        let mut inner = parts(p).into_iter();
        // Every operand is built (so that every unknown name is reported) before folding.
        let first = self.expr(inner.next()?);
        let mut rest = Vec::new();
        while let (Some(op), Some(rhs)) = (inner.next(), inner.next()) {
            rest.push((binop(op.as_str()), self.expr(rhs)));
        }
        let mut acc = first?;
        for (op, rhs) in rest {
            acc = self.binary(op?, acc, rhs?)?;
        }
        Some(acc)
    }

    fn unary(&mut self, p: P) -> Option<Node> {
        let span = self.span(&p);
        let parts = parts(p);
        let (last, signs) = parts.split_last()?;
        let mut acc = self.expr(last.clone())?;
        for s in signs.iter().rev() {
            if s.as_str() == "-" {
                let sp = Span::new(self.span(s).start, span.end);
                let depth = acc.1 + 1;
                acc = self.node(Kind::Unary(UnOp::Neg, Box::new(acc.0)), sp, depth)?;
            }
        }
        Some(acc)
    }

    fn tight(&mut self, p: P) -> Option<Node> {
        let span = self.span(&p);
        let parts = parts(p);
        let (last, bangs) = parts.split_last()?;
        let mut acc = self.expr(last.clone())?;
        for s in bangs.iter().rev() {
            let op = if s.as_str() == "!" { UnOp::Not } else { UnOp::Neg };
            let sp = Span::new(self.span(s).start, span.end);
            let depth = acc.1 + 1;
            acc = self.node(Kind::Unary(op, Box::new(acc.0)), sp, depth)?;
        }
        Some(acc)
    }

    fn number(&mut self, p: P) -> Option<Node> {
        let span = self.span(&p);
        match p.as_str().parse::<f64>() {
            Ok(v) if v.is_finite() => self.node(Kind::Number(v), span, 1),
            _ => {
                self.errors.push(
                    Diagnostic::error(format!("the number `{}` is too large", p.as_str()), span)
                        .with_label("not a finite number")
                        .with_hint("numbers must be finite; write `inf` for infinity"),
                );
                None
            }
        }
    }

    fn name(&mut self, p: P) -> Option<Node> {
        let span = self.span(&p);
        let name = p.as_str();
        if let Some(index) = self.scope.iter().position(|s| *s == name) {
            return self.node(
                Kind::Var {
                    name: name.to_string(),
                    index,
                },
                span,
                1,
            );
        }
        if let Some(c) = constant(name) {
            return self.node(Kind::Const(c), span, 1);
        }
        let is_function = FUNCTIONS.iter().any(|f| f.0 == name) || ALIASES.iter().any(|a| a.0 == name);
        let (message, hint) = if is_function {
            (
                format!("`{name}` is a function: call it, e.g. `{name}(x)`"),
                "functions take their arguments in parentheses".to_string(),
            )
        } else {
            (format!("unknown name `{name}`"), scope_hint(self.scope))
        };
        self.errors.push(
            Diagnostic::error(message, span)
                .with_label("not known here")
                .with_hint(hint),
        );
        None
    }

    fn call(&mut self, p: P) -> Option<Node> {
        let span = self.span(&p);
        let mut inner = parts(p).into_iter();
        let name_pair = inner.next()?;
        let name = name_pair.as_str();
        let name_span = self.span(&name_pair);
        let mut args = Vec::new();
        let mut depth = 0;
        let mut ok = true;
        for a in inner {
            match self.expr(a) {
                Some((e, d)) => {
                    depth = depth.max(d);
                    args.push(e);
                }
                None => ok = false,
            }
        }
        let target = FUNCTIONS
            .iter()
            .find(|f| f.0 == name)
            .map(|f| Alias::Func(f.1))
            .or_else(|| ALIASES.iter().find(|a| a.0 == name).map(|a| a.1));
        if name == "pi" && args.is_empty() && !self.scope.contains(&"pi") {
            return self.node(Kind::Const(Const::Pi), span, 1);
        }
        let Some(target) = target else {
            self.errors.push(
                Diagnostic::error(format!("unknown function `{name}`"), name_span)
                    .with_label("not a function")
                    .with_hint(format!("the functions are {}", function_list())),
            );
            return None;
        };
        let arity = match target {
            Alias::Func(f) => f.arity(),
            Alias::Op(_) => 2,
        };
        if ok && args.len() != arity {
            self.errors.push(
                Diagnostic::error(
                    format!(
                        "`{name}` takes {arity} argument{}, got {}",
                        if arity == 1 { "" } else { "s" },
                        args.len()
                    ),
                    span,
                )
                .with_label("wrong number of arguments")
                .with_hint(format!(
                    "call it as `{name}({})`",
                    if arity == 1 { "x" } else { "a, b" }
                )),
            );
            return None;
        }
        if !ok {
            return None;
        }
        match target {
            Alias::Func(f) => self.node(Kind::Call(f, args), span, depth + 1),
            Alias::Op(op) => {
                let mut it = args.into_iter();
                let (a, b) = (it.next()?, it.next()?);
                self.node(Kind::Binary(op, Box::new(a), Box::new(b)), span, depth + 1)
            }
        }
    }
}

fn binop(s: &str) -> Option<BinOp> {
    Some(match s {
        "+" => BinOp::Add,
        "-" => BinOp::Sub,
        "*" => BinOp::Mul,
        "/" => BinOp::Div,
        "%" => BinOp::Rem,
        "<" => BinOp::Lt,
        "<=" => BinOp::Le,
        ">" => BinOp::Gt,
        ">=" => BinOp::Ge,
        "==" => BinOp::Eq,
        "!=" => BinOp::Ne,
        "and" | "&&" => BinOp::And,
        "or" | "||" => BinOp::Or,
        _ => return None,
    })
}

fn constant(name: &str) -> Option<Const> {
    Some(match name {
        "pi" => Const::Pi,
        "inf" => Const::Inf,
        "nan" => Const::Nan,
        _ => return None,
    })
}

fn scope_hint(scope: &[&str]) -> String {
    if scope.is_empty() {
        "no variables are in scope here; the constants are pi, inf and nan".to_string()
    } else {
        format!(
            "the variables here are {}; the constants pi, inf and nan",
            scope.join(", ")
        )
    }
}

fn function_list() -> String {
    let mut names: Vec<&str> = FUNCTIONS
        .iter()
        .map(|f| f.0)
        .chain(ALIASES.iter().map(|a| a.0))
        .collect();
    names.sort_unstable();
    names.join(", ")
}
