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
    """The grid part of the points: 9 per input for one or two inputs, 5 for more."""
    k = {1: 9, 2: 9}.get(len(inputs), 5)
    axes = [[v.minimum + i * (v.maximum - v.minimum) / (k - 1) for i in range(k)] for v in inputs]
    return list(itertools.product(*axes))


def points(inputs, seed: int = 20261215) -> list[tuple]:
    """Every script's points: the [grid], then 200 seeded random points in the ranges."""
    rng = random.Random(seed)
    return grid(inputs) + [tuple(rng.uniform(v.minimum, v.maximum) for v in inputs) for _ in range(200)]


def register_hedges(hedges: dict[str, str]) -> None:
    """Registers each `name: formula` as a `HedgeFunction` in pyfuzzylite's hedge factory,
    before an engine using them is imported (FLL has no way to define one)."""
    factory = fl.settings.factory_manager.hedge
    for name, formula in hedges.items():
        factory[name] = lambda name=name, formula=formula: fl.HedgeFunction(fl.Function.create(name, formula))


def print_table(engine) -> None:
    """Processes `engine` at every one of its [points], in order and without a restart, and
    prints the `inputs...,outputs...` rows with repr() floats (`nan` for no value)."""
    inputs, outputs = engine.input_variables, engine.output_variables
    print(",".join(v.name for v in inputs + outputs))
    for point in points(inputs):
        for v, x in zip(inputs, point):
            v.value = x
        engine.process()
        print(",".join(repr(float(x)) for x in list(point) + [float(o.value) for o in outputs]))


def main(path: str) -> None:
    engine = fl.FllImporter().from_string(open(path).read())
    for out in engine.output_variables:
        if isinstance(out.defuzzifier, fl.IntegralDefuzzifier):
            out.defuzzifier.resolution = RESOLUTION
    print_table(engine)


if __name__ == "__main__":
    main(sys.argv[1])
