#!/usr/bin/env python3
"""Reference outputs of a .fll engine from pyfuzzylite 8.0.6 (`pip install pyfuzzylite==8.0.6`).

    python3 tools/fuzzylite_reference.py ENGINE.fll > ENGINE.expected.csv

Evaluates the engine on a seeded set of points, in this order: a grid over the input ranges
(9 points per input for one input, 9 x 9 for two, 5 per input for three or more) and then
200 random points; every integral defuzzifier at RESOLUTION samples. Prints
`inputs...,outputs...` rows (every output, in declaration order) with repr() floats (`nan`
for fuzzylite's "no value"). The engine is processed once per row, in row order, without
a restart, so stateful outputs (`lock-previous: true`) see the previous row's value, as the
tests' evaluator does when it walks the rows in order.
"""
import itertools
import random
import sys

import fuzzylite as fl

RESOLUTION = 1_000_000


def grid(inputs):
    k = {1: 9, 2: 9}.get(len(inputs), 5)
    axes = [[v.minimum + i * (v.maximum - v.minimum) / (k - 1) for i in range(k)] for v in inputs]
    return list(itertools.product(*axes))


def main(path: str) -> None:
    engine = fl.FllImporter().from_string(open(path).read())
    inputs = engine.input_variables
    outputs = engine.output_variables
    for out in outputs:
        if isinstance(out.defuzzifier, fl.IntegralDefuzzifier):
            out.defuzzifier.resolution = RESOLUTION
    rng = random.Random(20261215)
    rand = [tuple(rng.uniform(v.minimum, v.maximum) for v in inputs) for _ in range(200)]
    print(",".join(v.name for v in inputs + outputs))
    for point in grid(inputs) + rand:
        for v, x in zip(inputs, point):
            v.value = x
        engine.process()
        print(",".join(repr(float(x)) for x in list(point) + [o.value for o in outputs]))


if __name__ == "__main__":
    main(sys.argv[1])
