#!/usr/bin/env python3
"""Reference outputs of a .fll engine from pyfuzzylite 8.0.6 (`pip install pyfuzzylite==8.0.6`).

    python3 tools/fuzzylite_reference.py ENGINE.fll > ENGINE.expected.csv

Evaluates the engine's first output on a seeded set of points (a 9 x 9 grid over the input
ranges and 200 random points) with the integral defuzzifier at RESOLUTION samples, and
prints `inputs...,output` rows with repr() floats. Two inputs only (what the tests use).
"""
import random
import sys

import fuzzylite as fl

RESOLUTION = 1_000_000


def main(path: str) -> None:
    engine = fl.FllImporter().from_string(open(path).read())
    a, b = engine.input_variables
    out = engine.output_variables[0]
    out.defuzzifier.resolution = RESOLUTION
    rng = random.Random(20261215)
    grid = [(a.minimum + i * (a.maximum - a.minimum) / 8, b.minimum + j * (b.maximum - b.minimum) / 8) for i in range(9) for j in range(9)]
    rand = [(rng.uniform(a.minimum, a.maximum), rng.uniform(b.minimum, b.maximum)) for _ in range(200)]
    print(f"{a.name},{b.name},{out.name}")
    for x, y in grid + rand:
        a.value, b.value = x, y
        engine.process()
        print(f"{x!r},{y!r},{float(out.value)!r}")


if __name__ == "__main__":
    main(sys.argv[1])
