use super::*;
use proptest::prelude::*;

const SCOPE: &[&str] = &["x", "y", "e"];

fn p(text: &str) -> Expr {
    match parse(text, 0, SCOPE) {
        Ok(e) => e,
        Err(d) => panic!("{text}: {d:?}"),
    }
}

fn ev(text: &str, x: f64, y: f64) -> f64 {
    p(text).eval(&[x, y, 0.25])
}

fn err(text: &str) -> Diagnostic {
    match parse(text, 0, SCOPE) {
        Ok(e) => panic!("{text} parsed as {e:?}"),
        Err(mut d) => d.remove(0),
    }
}

use crate::diagnostic::Diagnostic;

#[test]
fn precedence_and_associativity() {
    assert_eq!(ev("1 + 2 * 3", 0.0, 0.0), 7.0);
    assert_eq!(ev("(1 + 2) * 3", 0.0, 0.0), 9.0);
    assert_eq!(ev("10 - 4 - 3", 0.0, 0.0), 3.0);
    assert_eq!(ev("2 ^ 3 ^ 2", 0.0, 0.0), 512.0);
    assert_eq!(ev("2 ** 3", 0.0, 0.0), 8.0);
    assert_eq!(ev("-x^2", 3.0, 0.0), -9.0);
    assert_eq!(ev("~x^2", 3.0, 0.0), 9.0, "fuzzylite: ~ binds to the next operand");
    assert_eq!(ev("2^-1", 0.0, 0.0), 0.5);
    assert_eq!(ev("-2 * -3", 0.0, 0.0), 6.0);
    assert_eq!(ev("1 + 2 < 4", 0.0, 0.0), 1.0);
    assert_eq!(ev("x > 1 and y > 1 or x < 0", 2.0, 0.0), 0.0);
    assert_eq!(ev("x > 1 and (y > 1 or x > 0)", 2.0, 0.0), 1.0);
    assert_eq!(ev("1 || 0 && 0", 0.0, 0.0), 1.0, "and binds tighter than or");
    assert_eq!(ev("!0 + !5", 0.0, 0.0), 1.0);
    assert_eq!(ev("7 % 3", 0.0, 0.0), 1.0);
    assert_eq!(ev("-7 % 3", 0.0, 0.0), -1.0, "fmod keeps the sign of the dividend");
    assert_eq!(ev("8 / 4 / 2", 0.0, 0.0), 1.0);
}

#[test]
fn fuzzylite_spellings() {
    assert_eq!(
        ev(
            "gt(x, 1) + ge(1, 1) + eq(2, 2) + neq(1, 2) + le(3, 2) + lt(1, 2)",
            2.0,
            0.0
        ),
        5.0
    );
    assert_eq!(ev("pow(2, 10)", 0.0, 0.0), 1024.0);
    assert_eq!(ev("fmod(7, 4)", 0.0, 0.0), 3.0);
    assert_eq!(ev("fabs(-2)", 0.0, 0.0), 2.0);
    assert_eq!(ev("pi()", 0.0, 0.0), core::f64::consts::PI);
    // fuzzylite's examples: approximation.fll and the Function term docs
    assert_eq!(ev("sin(x)/x", 2.0, 0.0), libm::sin(2.0) / 2.0);
    let v = ev("(sin(x) / x) * 2 + 0.5 - ~1", 1.0, 0.0);
    assert_eq!(v, (libm::sin(1.0) / 1.0) * 2.0 + 0.5 + 1.0);
}

#[test]
fn every_function_is_its_libm_function() {
    let x = 0.375;
    let cases: &[(&str, f64)] = &[
        ("abs(-x)", libm::fabs(-x)),
        ("acos(x)", libm::acos(x)),
        ("acosh(1 + x)", libm::acosh(1.0 + x)),
        ("asin(x)", libm::asin(x)),
        ("asinh(x)", libm::asinh(x)),
        ("atan(x)", libm::atan(x)),
        ("atan2(x, 2)", libm::atan2(x, 2.0)),
        ("atanh(x)", libm::atanh(x)),
        ("cbrt(x)", libm::cbrt(x)),
        ("ceil(x)", 1.0),
        ("cos(x)", libm::cos(x)),
        ("cosh(x)", libm::cosh(x)),
        ("exp(x)", libm::exp(x)),
        ("expm1(x)", libm::expm1(x)),
        ("floor(x)", 0.0),
        ("hypot(x, 2)", libm::hypot(x, 2.0)),
        ("log(x)", libm::log(x)),
        ("log10(x)", libm::log10(x)),
        ("log1p(x)", libm::log1p(x)),
        ("log2(x)", libm::log2(x)),
        ("max(x, nan)", x),
        ("min(x, 2)", x),
        ("round(2.5)", 3.0),
        ("round(-2.5)", -3.0),
        ("sin(x)", libm::sin(x)),
        ("sinh(x)", libm::sinh(x)),
        ("sqrt(x)", libm::sqrt(x)),
        ("tan(x)", libm::tan(x)),
        ("tanh(x)", libm::tanh(x)),
        ("trunc(-2.7)", -2.0),
    ];
    for (text, want) in cases {
        assert_eq!(ev(text, x, 0.0).to_bits(), want.to_bits(), "{text}");
    }
    // every function in the table is covered above
    for (name, ..) in FUNCTIONS {
        assert!(
            cases.iter().any(|(t, _)| t.starts_with(&format!("{name}("))),
            "{name} untested"
        );
    }
}

#[test]
fn constants_and_scope() {
    assert!(ev("nan", 0.0, 0.0).is_nan());
    assert_eq!(ev("-inf", 0.0, 0.0), f64::NEG_INFINITY);
    assert_eq!(ev("e * 4", 0.0, 0.0), 1.0, "`e` is a variable here, not Euler's number");
    let e = parse("pi + x", 0, &["pi", "x"]).unwrap();
    assert_eq!(e.eval(&[1.0, 2.0]), 3.0, "a variable shadows a constant");
    assert_eq!(p("y * x + sin(x)").variables(), vec![0, 1]);
}

#[test]
fn logic_truth_values() {
    assert_eq!(ev("nan and 1", 0.0, 0.0), 1.0, "non-zero (NaN too) is true");
    assert_eq!(ev("nan == nan", 0.0, 0.0), 0.0, "IEEE comparison");
    assert_eq!(ev("0.5 and 2", 0.0, 0.0), 1.0);
    assert_eq!(ev("0 or 0", 0.0, 0.0), 0.0);
}

#[test]
fn errors_are_located_in_the_host_file() {
    let host = "term: f Function sin(x) + foo(x)";
    let at = host.find("sin").unwrap();
    let d = parse(&host[at..], at, &["x"]).unwrap_err();
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].message, "unknown function `foo`");
    assert_eq!(&host[d[0].span.start..d[0].span.end], "foo");

    let host = "x := 1 + * 2";
    let d = parse(&host[5..], 5, &[]).unwrap_err();
    assert_eq!(d[0].span.start, 9, "{:?}", d[0]);
    assert!(d[0].message.starts_with("expected"), "{}", d[0].message);
}

#[test]
fn error_messages() {
    assert_eq!(err("z + 1").message, "unknown name `z`");
    assert_eq!(
        err("z + 1").hint.as_deref(),
        Some("the variables here are x, y, e; the constants pi, inf and nan")
    );
    assert_eq!(err("sin + 1").message, "`sin` is a function: call it, e.g. `sin(x)`");
    assert_eq!(err("sin(1, 2)").message, "`sin` takes 1 argument, got 2");
    assert_eq!(err("max(1)").message, "`max` takes 2 arguments, got 1");
    assert_eq!(err("1e999").message, "the number `1e999` is too large");
    assert_eq!(err("").message, "empty expression");
    assert_eq!(err("   ").message, "empty expression");
    assert_eq!(err("1 < 2 < 3").span, Span::new(6, 7), "comparisons do not chain");
    assert_eq!(
        err("(1 + 2").message,
        "expected `)`, `and`, `or`, a comparison or an operator, found the end of the expression"
    );
    assert_eq!(err("2x").span, Span::new(1, 2));
    // every unknown name is reported
    let all = parse("a + b * c", 0, SCOPE).unwrap_err();
    assert_eq!(all.len(), 3);
}

#[test]
fn nesting_is_bounded() {
    let ok = format!("{}x{}", "(".repeat(MAX_NESTING), ")".repeat(MAX_NESTING));
    assert_eq!(p(&ok).eval(&[2.0]), 2.0);
    let deep = format!("{}x{}", "(".repeat(MAX_NESTING + 1), ")".repeat(MAX_NESTING + 1));
    let d = err(&deep);
    assert_eq!(
        d.message,
        format!("the expression nests more than {MAX_NESTING} levels deep")
    );
    assert_eq!(d.span, Span::new(MAX_NESTING, MAX_NESTING + 1));
    // prefix operators and powers count; binary operators end their chain
    assert!(parse(&"-".repeat(MAX_NESTING + 1), 0, SCOPE).unwrap_err()[0]
        .message
        .contains("nests"));
    assert!(parse(&"!".repeat(100_000), 0, SCOPE).unwrap_err()[0]
        .message
        .contains("nests"));
    let tower = vec!["2"; MAX_NESTING + 2].join("^");
    assert!(err(&tower).message.contains("nests"));
    let sum_of_powers = vec!["x^2"; 200].join(" + ");
    assert_eq!(p(&sum_of_powers).eval(&[1.0]), 200.0);
    // long flat chains are bounded by the tree depth
    let chain = vec!["1"; MAX_DEPTH].join(" + ");
    assert_eq!(p(&chain).eval(&[]), MAX_DEPTH as f64);
    let chain = vec!["1"; MAX_DEPTH + 1].join(" + ");
    assert_eq!(
        err(&chain).message,
        format!("the expression is more than {MAX_DEPTH} operations deep")
    );
    let huge = vec!["1"; 100_000].join("+");
    assert!(parse(&huge, 0, SCOPE).is_err());
}

#[test]
fn prints_with_the_fewest_parentheses() {
    for (text, printed) in [
        ("1 + (2 * 3)", "1 + 2 * 3"),
        ("(1 + 2) * 3", "(1 + 2) * 3"),
        ("1 - (2 - 3)", "1 - (2 - 3)"),
        ("(1 - 2) - 3", "1 - 2 - 3"),
        ("2 ^ (3 ^ 2)", "2 ^ 3 ^ 2"),
        ("(2 ^ 3) ^ 2", "(2 ^ 3) ^ 2"),
        ("~x^2", "(-x) ^ 2"),
        ("-(x^2)", "-x ^ 2"),
        ("2^(-x)", "2 ^ -x"),
        ("x * (-y)", "x * -y"),
        ("!(x > 1)", "!(x > 1)"),
        ("gt(x, 1) and (y or x)", "x > 1 and (y or x)"),
        ("pow(x, 2) + fmod(x, 2)", "x ^ 2 + x % 2"),
        ("0.000001 + 1e21 + 0.5", "1e-6 + 1e21 + 0.5"),
        ("pi()", "pi"),
    ] {
        assert_eq!(p(text).to_text(), printed, "{text}");
        assert!(p(printed).same_as(&p(text)), "{text}");
    }
}

#[test]
fn emits_plain_rust() {
    let libm = quote::quote!(::libm);
    let vars = [quote::quote!(x), quote::quote!(self.y), quote::quote!(inputs[2])];
    let cases = [
        ("sin(x) / x", "::libm::sin(x) / x"),
        ("(x + y) * -e", "(x + self.y) * -inputs[2]"),
        ("x - (y - 1)", "x - (self.y - 1.0)"),
        ("-(x * y)", "-(x * self.y)"),
        ("x ^ 2 % 3", "::libm::fmod(::libm::pow(x, 2.0), 3.0)"),
        (
            "x > 1 and !y",
            "f64::from(f64::from(x > 1.0) != 0.0 && f64::from(self.y == 0.0) != 0.0)",
        ),
        ("max(x, pi)", "::libm::fmax(x, ::core::f64::consts::PI)"),
    ];
    for (text, want) in cases {
        let got = p(text).emit(&libm, &vars).to_string();
        let squash = |s: &str| s.replace(' ', "");
        assert_eq!(squash(&got), squash(want), "{text}: {got}");
    }
}

// ---- properties ---------------------------------------------------------------------

fn leaf() -> impl Strategy<Value = Expr> {
    let sp = Span::default();
    prop_oneof![
        (0u32..2000, 0u32..4).prop_map(move |(m, e)| Expr {
            kind: Kind::Number(f64::from(m) / 8.0 * 10f64.powi(e as i32 * 3 - 3)),
            span: sp
        }),
        prop_oneof![Just(Const::Pi), Just(Const::Inf), Just(Const::Nan)].prop_map(move |c| Expr {
            kind: Kind::Const(c),
            span: sp
        }),
        (0usize..3).prop_map(move |i| Expr {
            kind: Kind::Var {
                name: SCOPE[i].to_string(),
                index: i
            },
            span: sp
        }),
    ]
}

pub(crate) fn arb_expr() -> impl Strategy<Value = Expr> {
    let sp = Span::default();
    let ops = [
        BinOp::Add,
        BinOp::Sub,
        BinOp::Mul,
        BinOp::Div,
        BinOp::Rem,
        BinOp::Pow,
        BinOp::Lt,
        BinOp::Le,
        BinOp::Gt,
        BinOp::Ge,
        BinOp::Eq,
        BinOp::Ne,
        BinOp::And,
        BinOp::Or,
    ];
    leaf().prop_recursive(6, 48, 2, move |inner| {
        prop_oneof![
            (prop_oneof![Just(UnOp::Neg), Just(UnOp::Not)], inner.clone()).prop_map(move |(op, a)| Expr {
                kind: Kind::Unary(op, Box::new(a)),
                span: sp
            }),
            (0..ops.len(), inner.clone(), inner.clone()).prop_map(move |(i, a, b)| Expr {
                kind: Kind::Binary(ops[i], Box::new(a), Box::new(b)),
                span: sp
            }),
            (0..FUNCTIONS.len(), inner.clone(), inner).prop_map(move |(i, a, b)| {
                let f = FUNCTIONS[i].1;
                let args = if f.arity() == 2 { vec![a, b] } else { vec![a] };
                Expr {
                    kind: Kind::Call(f, args),
                    span: sp,
                }
            }),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn parse_of_print_is_identity(e in arb_expr()) {
        let text = e.to_text();
        let back = parse(&text, 0, SCOPE).map_err(|d| TestCaseError::fail(format!("{text}: {d:?}")))?;
        prop_assert!(back.same_as(&e), "{} reads back as {}", text, back.to_text());
        let (x, y) = (0.7, -1.3);
        let (a, b) = (e.eval(&[x, y, 2.0]), back.eval(&[x, y, 2.0]));
        prop_assert_eq!(a.to_bits(), b.to_bits());
    }

    #[test]
    fn mutated_text_never_panics_and_errors_are_located(
        e in arb_expr(),
        cut in 0usize..200,
        pos in 0usize..200,
        ch in prop::sample::select(vec!['(', ')', '+', '-', '*', '^', '!', ',', ' ', 'x', '1', '.', 'é', '<', '=', '&']),
        prefix in "[a-z :]{0,8}",
    ) {
        let text = e.to_text();
        let cut = cut.min(text.len());
        let mut variants = vec![text[..floor_char(&text, cut)].to_string()];
        let mut m = text.clone();
        m.insert(floor_char(&text, pos.min(text.len())), ch);
        variants.push(m);
        let mut d = text.clone();
        if !d.is_empty() {
            d.remove(floor_char(&text, pos.min(text.len() - 1)));
        }
        variants.push(d);
        for v in variants {
            let host = format!("{prefix}{v}");
            if let Err(ds) = parse(&v, prefix.len(), SCOPE) {
                prop_assert!(!ds.is_empty());
                for d in ds {
                    prop_assert!(d.span.start >= prefix.len() && d.span.end <= host.len() && d.span.start <= d.span.end,
                        "{:?} outside {:?}", d.span, host);
                    prop_assert!(host.get(d.span.start..d.span.end).is_some(), "span not on char boundaries");
                }
            }
        }
    }
}

fn floor_char(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The editor grammar highlights exactly the language's function names inside a formula.
#[test]
fn the_editor_grammar_lists_the_functions() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fz.tmLanguage.json");
    let grammar = std::fs::read_to_string(path).expect("the editor grammar");
    let start = grammar.find("\\\\b(abs|").expect("the function alternation") + "\\\\b(".len();
    let len = grammar[start..].find(')').expect("its end");
    let mut listed: Vec<&str> = grammar[start..start + len].split('|').collect();
    let mut names: Vec<&str> = FUNCTIONS
        .iter()
        .map(|f| f.0)
        .chain(ALIASES.iter().map(|a| a.0))
        .collect();
    listed.sort_unstable();
    names.sort_unstable();
    assert_eq!(listed, names, "editors/vscode/syntaxes/fz.tmLanguage.json");
}
