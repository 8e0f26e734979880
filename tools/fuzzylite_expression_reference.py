#!/usr/bin/env python3
"""Reference outputs of fuzzy-dsl/tests/data/fuzzylite/expression_norms.fz from pyfuzzylite
8.0.6 (`pip install pyfuzzylite==8.0.6`):

    python3 tools/fuzzylite_expression_reference.py > fuzzy-dsl/tests/data/fuzzylite/expression_norms.expected.csv

fuzzylite's FLL cannot write expression norms (`NormFunction`: the exporter writes the class
name alone, which no factory constructs) nor define expression hedges (`HedgeFunction` is
registered in no `HedgeFactory`), so the engine is built here by hand, independently of the
`.fz` file: the variables, terms and rules in FLL with placeholder norms, the two expression
hedges registered in the hedge factory before the rules are parsed, and then every norm
replaced by a `NormFunction` of its formula. `u` is defuzzified at RESOLUTION samples (the
`.fz` file's exact centroid), `v` at 200 as written. Points: a 9 x 9 grid over the inputs'
ranges, then 200 seeded random points (as tools/fuzzylite_reference.py). Prints
`e,de,u,v` rows with repr() floats (`nan` for no value).
"""
import fuzzylite as fl

from fuzzylite_reference import print_table, register_hedges

RESOLUTION = 1_000_000

HEDGES = {"barely": "x ^ 1.3", "boost": "1.2 * x - 0.1 * x ^ 2"}
AND = "a * b / (a + b - a * b + 0.000001)"
OR = "a + b - a * b"
IMPLICATION = "a * b ^ 0.5"
AGGREGATION = "a + b - a * b * (1 - 0.2 * (a - b) ^ 2)"
V_AGGREGATION = "(a + b) / (1 + a * b)"

ENGINE = """Engine: expression_norms
InputVariable: e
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
OutputVariable: u
  enabled: true
  range: -1 1
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 1000000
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
RuleBlock: rules
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if e is barely neg and de is neg then u is down and v is high
  rule: if e is zero or de is boost zero then u is hold
  rule: if e is pos and de is not barely pos then u is up and v is low
  rule: if e is very pos or de is boost pos then u is up
  rule: if e is barely zero and de is somewhat zero then v is low
"""


def norm(formula: str) -> fl.NormFunction:
    f = fl.Function("f", formula)
    f.load()
    return fl.NormFunction(f)


def main() -> None:
    register_hedges(HEDGES)
    engine = fl.FllImporter().from_string(ENGINE)
    block = engine.rule_blocks[0]
    block.conjunction = norm(AND)
    block.disjunction = norm(OR)
    block.implication = norm(IMPLICATION)
    u, v = engine.output_variables
    u.aggregation = norm(AGGREGATION)
    v.aggregation = norm(V_AGGREGATION)
    u.defuzzifier.resolution = RESOLUTION
    print_table(engine)


if __name__ == "__main__":
    main()
