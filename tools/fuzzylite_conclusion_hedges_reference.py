#!/usr/bin/env python3
"""Reference outputs of the conclusion-hedge fixtures in fuzzy-dsl/tests/data/fuzzylite/ from
pyfuzzylite 8.0.6 (`pip install pyfuzzylite==8.0.6`):

    python3 tools/fuzzylite_conclusion_hedges_reference.py NAME > fuzzy-dsl/tests/data/fuzzylite/NAME.expected.csv

for NAME in the ENGINES below. fuzzylite's FLL cannot define an expression hedge
(`HedgeFunction` is in no `HedgeFactory`), so each engine is written here in FLL by hand,
independently of its `.fz` file, with the expression hedges registered in the hedge factory
before the rules are parsed. The rules are written fuzzylite's way: a conclusion's hedges
apply on top of the previous conclusion's (`Consequent.modify` carries the hedged degree
on), where the `.fz` file writes each conclusion's whole chain. Points: a 9 x 9 grid over the
inputs' ranges, then 200 seeded random points (as tools/fuzzylite_reference.py). Prints the
inputs and every output, with repr() floats (`nan` for no value).
"""
import sys

import fuzzylite as fl

from fuzzylite_reference import print_table, register_hedges

HEDGES = {"barely": "x ^ 1.3", "boost": "1.2 * x - 0.1 * x ^ 2", "half": "0.5 * x"}

INPUTS = """InputVariable: e
  enabled: true
  range: -1 1
  lock-range: true
  term: neg Triangle -2 -1 0
  term: zero Triangle -1 0 1
  term: pos Triangle 0 1 2
InputVariable: de
  enabled: true
  range: -1 1
  lock-range: true
  term: neg Triangle -2 -1 0
  term: zero Triangle -1 0 1
  term: pos Triangle 0 1 2
"""

ENGINES = {
    "conclusion_hedges": "Engine: conclusion_hedges\n" + INPUTS + """OutputVariable: u
  enabled: true
  range: -1 1
  lock-range: false
  aggregation: UnboundedSum
  defuzzifier: Centroid 200
  default: 0
  lock-previous: false
  term: down Triangle -2 -1 0
  term: hold Triangle -1 0 1
  term: up Triangle 0 1 2
OutputVariable: v
  enabled: true
  range: 0 1
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 200
  default: 0.5
  lock-previous: false
  term: low Triangle 0 0 0.6
  term: high Triangle 0.4 1 1
OutputVariable: w
  enabled: true
  range: 0 3
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage Automatic
  default: 1.5
  lock-previous: false
  term: one Constant 1
  term: two Constant 2
RuleBlock: rules
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if e is neg and de is neg then v is high and u is barely down
  rule: if e is zero or de is zero then u is very barely hold
  rule: if e is pos and de is not pos then u is boost up and v is barely low and w is one
  rule: if e is barely pos or de is boost pos then u is not half up and w is two
  rule: if e is zero and de is somewhat zero then v is half low
""",
}


def main() -> None:
    register_hedges(HEDGES)
    print_table(fl.FllImporter().from_string(ENGINES[sys.argv[1]]))


if __name__ == "__main__":
    main()
