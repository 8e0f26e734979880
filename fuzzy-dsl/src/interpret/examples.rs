//! Systems built in code, shared by the interpreter's tests and benchmarks (hidden from the
//! documentation: not a stable API).

use crate::model::*;

/// Evenly spaced triangles with 50% overlap over `[lo, hi]`, end peaks on the bounds (the
/// end terms are shoulders), like the language's `triangles(...)`.
pub fn triangles(names: &[&str], lo: f64, hi: f64) -> Vec<Term> {
    let n = names.len();
    if n == 1 {
        return vec![term(
            names[0],
            Shape::Triangle {
                a: lo,
                b: 0.5 * (lo + hi),
                c: hi,
            },
        )];
    }
    let peak = |k: usize| {
        if k + 1 == n {
            hi
        } else {
            lo + (hi - lo) * k as f64 / (n - 1) as f64
        }
    };
    (0..n)
        .map(|k| {
            let b = peak(k);
            let a = if k == 0 { b } else { peak(k - 1) };
            let c = if k + 1 == n { b } else { peak(k + 1) };
            term(names[k], Shape::Triangle { a, b, c })
        })
        .collect()
}

/// A term with no source span.
pub fn term(name: &str, shape: Shape) -> Term {
    Term {
        name: name.into(),
        shape,
        span: Span::default(),
    }
}

/// A variable with no source span.
pub fn variable(name: &str, lo: f64, hi: f64, terms: Vec<Term>) -> Variable {
    Variable {
        name: name.into(),
        universe: Universe { lo, hi },
        terms,
        span: Span::default(),
    }
}

/// `if input_a is term_a and input_b is term_b then output is term`, weight 1.
pub fn and_rule(a: (usize, usize), b: (usize, usize), output: usize, term: usize) -> Rule {
    Rule {
        antecedent: Antecedent::And(vec![
            Antecedent::Is { input: a.0, term: a.1 },
            Antecedent::Is { input: b.0, term: b.1 },
        ]),
        consequents: vec![Consequent::new(output, term)],
        weight: 1.0,
        origin: RuleOrigin::Single,
        span: Span::default(),
    }
}

/// Output terms of `u` (and of `e`, `de`).
pub const ERROR_TERMS: [&str; 7] = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"];
/// Output terms of `alpha`.
pub const ALPHA_TERMS: [&str; 7] = ["Z", "VS", "S", "SB", "MB", "B", "VB"];

/// Table 1 of the paper (output `u`): rows `de` from PB (top) to NB, columns `e` NB..PB.
pub const TABLE_U: [[&str; 7]; 7] = [
    ["Z", "NB", "NB", "NB", "NB", "NB", "NB"],
    ["PB", "Z", "NM", "NM", "NM", "NM", "NB"],
    ["PB", "PS", "Z", "NS", "NS", "NM", "NB"],
    ["PB", "PS", "PS", "Z", "NS", "NS", "NB"],
    ["PB", "PM", "PS", "PS", "Z", "NS", "NB"],
    ["PB", "PM", "PM", "PM", "PM", "Z", "NB"],
    ["PB", "PB", "PB", "PB", "PB", "PB", "Z"],
];

/// Table 2 of the paper (output `alpha`), same rows and columns.
pub const TABLE_ALPHA: [[&str; 7]; 7] = [
    ["Z", "S", "SB", "B", "VB", "VB", "VB"],
    ["VS", "S", "MB", "B", "B", "VB", "VB"],
    ["VS", "S", "VS", "VB", "B", "MB", "VB"],
    ["S", "SB", "MB", "Z", "MB", "SB", "S"],
    ["VB", "MB", "B", "VB", "VS", "S", "VS"],
    ["VB", "VB", "B", "B", "MB", "S", "VS"],
    ["VB", "VB", "VB", "B", "SB", "S", "Z"],
];

/// The paper's self-tuning controller `self_tuning`: inputs `e`, `de` on `[-1, 1]` (7
/// triangles each), outputs `u` on `[-1, 1]` and `alpha` on `[0, 1]` (default 0), min /
/// max / min / max / exact centroid, rules from the two 7×7 tables.
pub fn paper_system() -> System {
    paper_system_with(Operators::default())
}

/// [`paper_system`] with other operators.
pub fn paper_system_with(ops: Operators) -> System {
    let inputs = vec![
        variable("e", -1.0, 1.0, triangles(&ERROR_TERMS, -1.0, 1.0)),
        variable("de", -1.0, 1.0, triangles(&ERROR_TERMS, -1.0, 1.0)),
    ];
    let outputs = vec![
        Output {
            var: variable("u", -1.0, 1.0, triangles(&ERROR_TERMS, -1.0, 1.0)),
            default: 0.0,
            ops: Default::default(),
        },
        Output {
            var: variable("alpha", 0.0, 1.0, triangles(&ALPHA_TERMS, 0.0, 1.0)),
            default: 0.0,
            ops: Default::default(),
        },
    ];
    // Rows are de = PB (index 6) down to NB (0); columns e = NB (0) .. PB (6).
    let row_terms: Vec<usize> = (0..7).rev().collect();
    let col_terms: Vec<usize> = (0..7).collect();
    let mut rules = Vec::new();
    let mut tables = Vec::new();
    for (t, (table, names)) in [(&TABLE_U, &ERROR_TERMS), (&TABLE_ALPHA, &ALPHA_TERMS)]
        .into_iter()
        .enumerate()
    {
        let mut cells = Vec::new();
        for (row, line) in table.iter().enumerate() {
            let mut cell_row = Vec::new();
            for (col, name) in line.iter().enumerate() {
                let term = names.iter().position(|n| n == name);
                cell_row.push(term);
                if let Some(term) = term {
                    let mut r = and_rule((1, row_terms[row]), (0, col_terms[col]), t, term);
                    r.origin = RuleOrigin::Table { table: t, row, col };
                    rules.push(r);
                }
            }
            cells.push(cell_row);
        }
        tables.push(Table {
            output: t,
            row_input: 1,
            col_input: 0,
            row_terms: row_terms.clone(),
            col_terms: col_terms.clone(),
            cells,
            span: Span::default(),
        });
    }
    System {
        name: "self_tuning".into(),
        inputs,
        outputs,
        ops,
        rules,
        tables,
        blocks: vec![],
        norms: vec![],
        hedges: vec![],
        span: Span::default(),
    }
}

/// The classic tipper (see the module example of [`crate::interpret`]).
pub fn tipper() -> System {
    let rule = |i: usize| Rule {
        antecedent: Antecedent::Is { input: 0, term: i },
        consequents: vec![Consequent::new(0, i)],
        weight: 1.0,
        origin: RuleOrigin::Single,
        span: Span::default(),
    };
    System {
        name: "tip".into(),
        inputs: vec![variable(
            "service",
            0.0,
            10.0,
            triangles(&["poor", "good", "excellent"], 0.0, 10.0),
        )],
        outputs: vec![Output {
            var: variable("tip", 0.0, 30.0, triangles(&["low", "medium", "high"], 0.0, 30.0)),
            default: 15.0,
            ops: Default::default(),
        }],
        ops: Operators::default(),
        rules: (0..3).map(rule).collect(),
        tables: vec![],
        blocks: vec![],
        norms: vec![],
        hedges: vec![],
        span: Span::default(),
    }
}
