//! Single rules that form a complete grid over two inputs, printed as a rule table (what
//! `fz convert` of a `.fis` or `.fcl` file writes instead of one line per cell).

use crate::model::{Antecedent, Rule, System, Table};

/// A rule as a cell: output, (input, term), (input, term), output term.
type Cell = (usize, (usize, usize), (usize, usize), usize);
/// Rules concluding about one output from one pair of inputs: (output, input, input).
type Group<'r> = ((usize, usize, usize), Vec<&'r Rule>);

/// Split `singles` into the tables they form and the rules left over. A table is made of
/// rules `if a is A and b is B then out is T` (weight 1, no `not`) for one output and one
/// pair of inputs, one rule for every pair of terms of `a` and `b`. Its rows are the input
/// whose term changes less often from one rule to the next (the outer loop of whoever wrote
/// the list), in the order of first use, like its columns.
pub(super) fn tables<'r>(s: &System, singles: Vec<&'r Rule>) -> (Vec<Table>, Vec<&'r Rule>) {
    let cell = |r: &Rule| -> Option<Cell> {
        let [c] = r.consequents.as_slice() else { return None };
        let Antecedent::And(parts) = &r.antecedent else {
            return None;
        };
        let [Antecedent::Is { input: a, term: i }, Antecedent::Is { input: b, term: j }] = parts.as_slice() else {
            return None;
        };
        (r.weight == 1.0 && a != b).then_some((c.output, (*a, *i), (*b, *j), c.term))
    };
    let mut groups: Vec<Group<'r>> = Vec::new();
    for r in &singles {
        if let Some((out, (a, _), (b, _), _)) = cell(r) {
            let key = (out, a.min(b), a.max(b));
            match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, rs)) => rs.push(r),
                None => groups.push((key, vec![r])),
            }
        }
    }
    let mut tables = Vec::new();
    let mut used: Vec<*const Rule> = Vec::new();
    for ((output, x, y), rules) in groups {
        let nx = s.inputs[x].terms.len();
        let ny = s.inputs[y].terms.len();
        if rules.len() != nx * ny {
            continue;
        }
        // (term of x, term of y, output term) per rule, in order.
        let cells: Vec<(usize, usize, usize)> = rules
            .iter()
            .filter_map(|r| cell(r))
            .map(|(_, (a, i), (_, j), t)| if a == x { (i, j, t) } else { (j, i, t) })
            .collect();
        let changes =
            |f: fn(&(usize, usize, usize)) -> usize| cells.windows(2).filter(|w| f(&w[0]) != f(&w[1])).count();
        let x_rows = changes(|c| c.0) <= changes(|c| c.1);
        let (row_input, col_input) = if x_rows { (x, y) } else { (y, x) };
        let rc = |c: &(usize, usize, usize)| if x_rows { (c.0, c.1) } else { (c.1, c.0) };
        let mut row_terms: Vec<usize> = Vec::new();
        let mut col_terms: Vec<usize> = Vec::new();
        for c in &cells {
            let (r, k) = rc(c);
            if !row_terms.contains(&r) {
                row_terms.push(r);
            }
            if !col_terms.contains(&k) {
                col_terms.push(k);
            }
        }
        let mut grid = vec![vec![None; col_terms.len()]; row_terms.len()];
        let mut complete = row_terms.len() * col_terms.len() == cells.len();
        for c in &cells {
            let (r, k) = rc(c);
            let (ri, ci) = (
                row_terms.iter().position(|&t| t == r),
                col_terms.iter().position(|&t| t == k),
            );
            match (ri, ci) {
                (Some(ri), Some(ci)) if grid[ri][ci].is_none() => grid[ri][ci] = Some(c.2),
                _ => complete = false,
            }
        }
        if !complete {
            continue;
        }
        used.extend(rules.iter().map(|r| *r as *const Rule));
        tables.push(Table {
            output,
            row_input,
            col_input,
            row_terms,
            col_terms,
            cells: grid,
            span: Default::default(),
        });
    }
    let rest = singles
        .into_iter()
        .filter(|r| !used.contains(&(*r as *const Rule)))
        .collect();
    (tables, rest)
}
