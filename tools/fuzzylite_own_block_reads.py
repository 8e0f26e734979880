#!/usr/bin/env python3
"""What pyfuzzylite 8.0.6 reads when a rule reads a term its own rule block concludes, for
each activation method (`pip install pyfuzzylite==8.0.6`; `python3 tools/fuzzylite_own_block_reads.py`).

Rule 2 of the block reads `y is A`, which rule 1 concludes. At x = 0.8 it prints each rule's
activation degree: 0.8 for rule 2 under General, First and Threshold (which conclude each
rule as they go), 0 under Highest, Lowest and Proportional (which compute every degree
before concluding any) and under Last (which goes bottom up). fz refuses such a rule in a
block with an activation method other than `general` (tests/broken/reads_own_gated_block.fz).
"""
import fuzzylite as fl
T = """Engine: own
InputVariable: x
  enabled: true
  range: 0 1
  term: lo Ramp 1 0
  term: hi Ramp 0 1
OutputVariable: y
  enabled: true
  range: 0 1
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: 0
  term: A Triangle 0 0.25 0.5
  term: B Triangle 0.5 0.75 1
RuleBlock: b
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: %s
  rule: if x is hi then y is A
  rule: if y is A then y is B
"""
for act in ["General", "Highest 2", "Lowest 2", "Proportional", "First 2 0.0", "Last 2 0.0", "Threshold >= 0.0"]:
    e = fl.FllImporter().from_string(T % act)
    e.input_variable("x").value = 0.8
    e.process()
    print(act, [(r.text, float(r.activation_degree)) for r in e.rule_blocks[0].rules])
