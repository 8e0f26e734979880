#!/usr/bin/env python3
"""Reference outputs of one .fll engine under several operator settings, from pyfuzzylite
8.0.6 (`pip install pyfuzzylite==8.0.6`).

    python3 tools/fuzzylite_variants.py ENGINE.fll > ENGINE.expected.csv

ENGINE.variants (beside ENGINE.fll) lists the variants, one a line, each a `;`-separated list
of `key: value` settings that replace the engine's lines with that key (e.g.
`conjunction: EinsteinProduct; implication: EinsteinProduct`, or `activation: Highest 2`);
a variant `rule N: TEXT` replaces the engine's N-th rule (from 1). Without a .variants file
the engine is evaluated as it is. The engine's first output is evaluated on a seeded set of
points (a 9 x 9 grid over the ranges of the first two inputs and 200 random points) with the
engine's own defuzzifier and resolution, and the script prints `inputs...,variant...` rows
with repr() floats, the header naming each variant by its line.
"""
import os
import random
import sys

import fuzzylite as fl


def apply(text: str, variant: str) -> str:
    """`text` with the settings of `variant` replaced."""
    lines = text.splitlines()
    for setting in filter(None, (s.strip() for s in variant.split(";"))):
        key, value = (p.strip() for p in setting.split(":", 1))
        if key.startswith("rule "):
            n = int(key.split()[1])
            rules = [i for i, l in enumerate(lines) if l.strip().startswith("rule:")]
            lines[rules[n - 1]] = f"  rule: {value}"
            continue
        hits = [i for i, l in enumerate(lines) if l.strip().startswith(key + ":")]
        if not hits:
            raise SystemExit(f"variant `{variant}`: the engine has no `{key}:` line")
        for i in hits:
            lines[i] = f"  {key}: {value}"
    return "\n".join(lines) + "\n"


def points(a, b):
    rng = random.Random(20261215)
    grid = [
        (a.minimum + i * (a.maximum - a.minimum) / 8, b.minimum + j * (b.maximum - b.minimum) / 8)
        for i in range(9)
        for j in range(9)
    ]
    rand = [(rng.uniform(a.minimum, a.maximum), rng.uniform(b.minimum, b.maximum)) for _ in range(200)]
    return grid + rand


def main(path: str) -> None:
    text = open(path).read()
    vpath = os.path.splitext(path)[0] + ".variants"
    variants = [l.strip() for l in open(vpath)] if os.path.exists(vpath) else [""]
    variants = [v for v in variants if v and not v.startswith("#")] or [""]
    columns = []
    for v in variants:
        engine = fl.FllImporter().from_string(apply(text, v))
        a, b = engine.input_variables[:2]
        out = engine.output_variables[0]
        col = []
        for x, y in points(a, b):
            a.value, b.value = x, y
            engine.process()
            col.append(float(getattr(out.value, "item", lambda: out.value)()))
        columns.append(col)
    engine = fl.FllImporter().from_string(text)
    a, b = engine.input_variables[:2]
    print(",".join([a.name, b.name] + [v or engine.output_variables[0].name for v in variants]))
    for k, (x, y) in enumerate(points(a, b)):
        print(",".join([repr(x), repr(y)] + [repr(c[k]) for c in columns]))


if __name__ == "__main__":
    main(sys.argv[1])
