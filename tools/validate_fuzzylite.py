#!/usr/bin/env python3
"""Validate fz's .fll/.fis/.fcl importers and interpreter against fuzzylite, on fuzzylite's own examples.

Reference implementations (both third-party, neither written by us):

* pyfuzzylite 8.0.6 (PyPI: `pip install pyfuzzylite==8.0.6`) — loads every example engine
  it ships (`fuzzylite/examples/**/*.fll`) and computes the reference outputs;
* fuzzylite 6.0, the C++ library of the same author (Debian: `apt-get install fuzzylite`) —
  its `fuzzylite` binary holds the FisExporter and FclExporter (pyfuzzylite 8 has no FIS
  or FCL exporter), and evaluates the exported engine once more as a cross-check. Without
  it only the `.fll` rows can be compared (the others say "fuzzylite export failed").

For every example engine the script

1. loads it with pyfuzzylite's FllImporter and writes it back (FllExporter, 12 decimals) as
   OUT/NAME.fll — the engine exactly as pyfuzzylite understood it, and the file fz reads for
   the `fll` row (fuzzylite's native format: nothing is lost in an exporter);
2. exports that file with the C++ FisExporter and FclExporter to OUT/NAME.fis, OUT/NAME.fcl;
3. builds a reproducible set of input points (a grid of k^n points, at most --grid-cap, with
   both bounds of every range, plus --random seeded points of which a fifth lie up to 10 % of
   the range outside it) and writes OUT/NAME.inputs.csv (header = the input names as the
   exporters write them);
4. evaluates the engine with pyfuzzylite at a high defuzzifier resolution (--resolution),
   at pyfuzzylite's own default (1000) and at 100 (the C++ fuzzylite default, which our
   README quotes), computes MATLAB's 101-point centroid from pyfuzzylite's aggregated fuzzy
   set, and lets the C++ binary evaluate the exported engine (at its default, 100) —
   all into OUT/NAME.fuzzylite.csv;
5. runs `fz eval` on the .fll, the .fis and the .fcl with the inputs on stdin (and, where
   `fz eval` has a native-sampling flag, once more with it on the .fis — against MATLAB's
   101-point centroid — and on the .fll — against pyfuzzylite at the resolution the file
   states) and compares each output over the points where fuzzylite's value is finite, as
   max |Δ| / (output range); an output whose range is a single point is compared absolutely.

Semantic differences, and how they are handled:

* no rule fires: fuzzylite gives NaN (every example has `default: nan`; a non-NaN default is
  set to NaN here and noted), fz gives the output's default (NaN too for `default: nan`). Only points where fuzzylite's
  high-resolution value is finite are compared; the number left out is reported.
* inputs outside the range: fz clips them to the universe (README), fuzzylite does not (unless
  the input has `lock-range: true`). fuzzylite is therefore fed the clipped point and fz the
  raw one — which also tests fz's clipping.
* what the FIS/FCL exporters drop silently (lock-previous, lock-range on outputs, disabled
  variables or rule blocks, activation methods other than General, more than one rule block
  in FIS): the exported file is then not the engine fuzzylite evaluates, so such engines are
  still run through fz; a row that agrees anyway is "ok (agrees although the exporter
  drops: REASON)", one that does not is "excluded: REASON (Δ ...)" and never counts against
  the tolerance.
  The `.fll` rows are pyfuzzylite's own export of the engine, so they are never excluded:
  fz evaluates a table's rows in order with one evaluator, as pyfuzzylite processes the
  points of a chunk, so `lock-previous` outputs are compared too.
* what the exported file states but fz's model may lack (hedges, Concave/Cosine/Ramp/
  Rectangle/Spike/Binary/Function/... terms, einstein/hamacher/drastic norms, Tsukamoto,
  hybrid engines): listed in the "fuzzylite features" column. fz is expected to refuse them
  ("import refused: FIRST LINE OF ITS ERROR"); if it accepts such a file the outputs are
  compared like any other, so a silent approximation shows up as a mismatch.
* engines that pyfuzzylite and the C++ fuzzylite read differently (a variable with several
  terms of one name: pyfuzzylite takes the last, C++ fuzzylite and fz the first): if every
  output is Sugeno (so the C++ library's resolution does not matter) and fz agrees with the
  C++ fuzzylite within the Sugeno tolerance, the row is "ok against C++ fuzzylite (Δ ...)";
  otherwise "excluded: REASON".
* engines whose export the C++ fuzzylite 6.0 cannot write (terms newer than 6.0: Arc,
  SemiEllipse) appear as "fuzzylite export failed: ...".

Nothing is skipped: every engine gets one row per format.

Tolerance (checked unless --no-assert; exit status 1 on a violation):

* Sugeno (weighted average / sum): 1e-9 of the output range — both sides compute the same
  closed formula; the only differences are floating-point rounding.
* Mamdani and other integral defuzzifiers: 1e-6 of the output range against pyfuzzylite at
  --resolution (default 100000). pyfuzzylite integrates with the midpoint rule on N samples;
  with kinks (min clipping, triangle peaks) its error is O((range/N)^2) — about 1e-10 of the
  range at N = 1e5 (measured on mam21: 1e5, 4e5, 1e6, 4e6 samples agree to 1.3e-11) — so
  1e-6 leaves four orders of magnitude of margin and still catches errors far below what a
  user sees. Where an output term has a vertical edge strictly inside the range the midpoint
  rule is only O(range/N): 10/N of the range there (--tol-mamdani-jump, 1e-4 at N = 1e5).
  mom/som/lom depend on which samples hit the plateau: 2/N of the range.

Usage:
    python3 tools/validate_fuzzylite.py [--fz target/release/fz] [--out /tmp/fl-validate]
"""

from __future__ import annotations

import argparse
import csv
import difflib
import io
import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

try:
    import numpy as np
    import fuzzylite as fl
except ImportError as e:  # pragma: no cover
    sys.exit(f"validate_fuzzylite: needs pyfuzzylite 8.0.6 (pip install pyfuzzylite==8.0.6): {e}")

EXPECTED_PYFUZZYLITE = "8.0.6"

# What our model has, as fuzzylite names (the exporters map them to FIS/FCL names).
# Informational only: the verdict is always fz's own behaviour on the exported file.
TERMS_IN_MODEL = {"Triangle", "Trapezoid", "Gaussian", "Bell", "Sigmoid", "Constant", "Linear",
                  # being added (gauss2, dsigmoid, psigmoid, s/z/pi shape, points):
                  "GaussianProduct", "SigmoidDifference", "SigmoidProduct", "SShape", "ZShape",
                  "PiShape", "Discrete"}
TNORMS_IN_MODEL = {"Minimum", "AlgebraicProduct"}
SNORMS_IN_MODEL = {"Maximum", "AlgebraicSum", "BoundedSum", "UnboundedSum"}
HEDGES = {"any", "extremely", "seldom", "somewhat", "very"}

# `fll` is pyfuzzylite's own file; `fis`/`fcl` come from the C++ exporters, `fcl*` is the
# latter made IEC-like (normalize_fcl).
EXPORTER_FORMATS = ("fll", "fis", "fcl", "fcl*")


def normalize_fcl(text: str) -> str:
    """fuzzylite 6.0's FCL made IEC 61131-7-like, for the `fcl*` rows.

    Only three things are changed, none of them semantic: `DEFAULT := nan;` (fuzzylite's
    "no default") is dropped, the anonymous `RULEBLOCK` is named, and each `RULE` gets its
    closing `;`. Term syntax (fuzzylite's class names and parameter orders) is kept.
    """
    text = re.sub(r"(?m)^\s*DEFAULT := nan;\n", "", text)
    text = re.sub(r"(?m)^RULEBLOCK\s*$", "RULEBLOCK rules", text)
    return re.sub(r"(?m)^(\s*RULE \d+ : .*[^;\s])\s*$", r"\1;", text)


# --------------------------------------------------------------------------------------------
# fuzzylite side


def examples_root() -> Path:
    return Path(fl.__file__).parent / "examples"


def engine_name(path: Path) -> str:
    rel = path.relative_to(examples_root()).with_suffix("")
    return "-".join(rel.parts)


def cls(x) -> str | None:
    return None if x is None else type(x).__name__


def survey(engine) -> dict:
    """What the engine uses: features fz's model may lack, and what the exporters drop."""
    unsupported: list[str] = []  # stated in the exported file; fz should refuse if it lacks them
    dropped: list[str] = []  # lost by the exporters: the exported file is another engine
    ambiguous: list[str] = []  # read differently by fuzzylite's two implementations, in every format
    etype = engine.infer_type().name
    if etype not in ("Mamdani", "Larsen", "TakagiSugeno"):
        unsupported.append(f"engine type {etype}")
    terms = sorted({cls(t) for v in engine.variables for t in v.terms})
    odd_terms = [t for t in terms if t not in TERMS_IN_MODEL]
    if odd_terms:
        unsupported.append("terms " + "/".join(odd_terms))
    hedges = set()
    norms = set()
    for rb in engine.rule_blocks:
        if not rb.enabled:
            dropped.append(f"rule block `{rb.name}` disabled")
        for kind, norm, ok in (("conjunction", rb.conjunction, TNORMS_IN_MODEL),
                               ("disjunction", rb.disjunction, SNORMS_IN_MODEL),
                               ("implication", rb.implication, TNORMS_IN_MODEL)):
            if norm is not None and cls(norm) not in ok:
                norms.add(f"{kind} {cls(norm)}")
        if rb.activation is not None and cls(rb.activation) != "General":
            dropped.append(f"activation {cls(rb.activation)}")
        for r in rb.rules:
            words = re.findall(r"[A-Za-z_]+", r.text)
            hedges |= {w for w in words if w in HEDGES}
            if " and " in r.antecedent.text and " or " in r.antecedent.text or "(" in r.antecedent.text:
                unsupported.append("rules mixing and/or (not expressible in FIS)")
    # fuzzylite's FisExporter merges rule blocks; its FclExporter writes each one.
    dropped_fis = []
    if len(engine.rule_blocks) > 1:
        dropped_fis.append(f"{len(engine.rule_blocks)} rule blocks (FIS has one)")
    for v in engine.variables:
        for t in v.terms:
            if getattr(t, "height", 1.0) != 1.0:
                dropped.append(f"term `{v.name}.{t.name}` height {t.height}")
        names = [t.name for t in v.terms]
        for n in sorted({n for n in names if names.count(n) > 1}):
            # Not an exporter's loss but an ambiguity: rules name the term, and pyfuzzylite
            # takes the last term of that name where C++ fuzzylite (and fz) take the first.
            ambiguous.append(f"`{v.name}` has {names.count(n)} terms named `{n}` (pyfuzzylite reads the last, C++ fuzzylite and fz the first)")
    for v in engine.input_variables:
        if not v.enabled:
            dropped.append(f"input `{v.name}` disabled")
        if not v.terms:
            unsupported.append(f"input `{v.name}` has no terms")
    for v in engine.output_variables:
        if not v.enabled:
            dropped.append(f"output `{v.name}` disabled")
        if v.lock_previous:
            dropped.append(f"output `{v.name}` lock-previous")
        if v.lock_range:
            dropped.append(f"output `{v.name}` lock-range")
        if v.aggregation is not None and cls(v.aggregation) not in SNORMS_IN_MODEL:
            norms.add(f"aggregation {cls(v.aggregation)}")
        if not math.isnan(v.default_value):
            dropped.append(f"output `{v.name}` default {v.default_value} (set to NaN here)")
    if hedges:
        unsupported.append("hedges " + "/".join(sorted(hedges)))
    if norms:
        unsupported.append(", ".join(sorted(norms)))
    return {
        "type": etype,
        "terms": terms,
        "unsupported": sorted(set(unsupported)),
        "dropped": sorted(set(dropped)),
        "dropped_fis": dropped_fis,
        "ambiguous": sorted(set(ambiguous)),
        "rules": sum(len(rb.rules) for rb in engine.rule_blocks),
    }


def input_points(engine, grid_cap: int, n_random: int, seed: int) -> np.ndarray:
    """Grid (bounds included) plus seeded random points, some outside the ranges."""
    ins = engine.input_variables
    n = len(ins)
    k = max(2, min(101, int(math.floor(grid_cap ** (1.0 / n) + 1e-9))))
    axes = [np.linspace(v.minimum, v.maximum, k) for v in ins]
    mesh = np.meshgrid(*axes, indexing="ij")
    grid = np.column_stack([m.ravel() for m in mesh])
    rng = random.Random(seed)
    rows = []
    for i in range(n_random):
        outside = i % 5 == 4
        row = []
        for v in ins:
            lo, hi = v.minimum, v.maximum
            w = hi - lo
            if outside and rng.random() < 0.7:
                x = rng.choice([lo - rng.uniform(0, 0.1) * w, hi + rng.uniform(0, 0.1) * w])
            else:
                x = rng.uniform(lo, hi)
            row.append(x)
        rows.append(row)
    pts = np.vstack([grid, np.array(rows).reshape(-1, n)]) if rows else grid
    # Round through the decimal text both sides will read, so they see identical doubles.
    return np.array([[float(repr(float(x))) for x in row] for row in pts])


def clipped(engine, pts: np.ndarray) -> np.ndarray:
    lo = np.array([v.minimum for v in engine.input_variables])
    hi = np.array([v.maximum for v in engine.input_variables])
    return np.clip(pts, lo, hi)


def evaluate(engine, pts: np.ndarray, resolution: int | None, chunk_cells: int = 4_000_000) -> np.ndarray:
    """Outputs (points × outputs); integral defuzzifiers at `resolution` (None = as loaded)."""
    saved = {}
    for ov in engine.output_variables:
        d = ov.defuzzifier
        if isinstance(d, fl.IntegralDefuzzifier):
            saved[ov.name] = d.resolution
            if resolution is not None:
                d.resolution = resolution
    res = max([resolution or r for r in saved.values()] or [1])
    chunk = max(1, chunk_cells // res)
    out = []
    try:
        for s in range(0, len(pts), chunk):
            engine.restart()
            engine.input_values = pts[s : s + chunk]
            engine.process()
            out.append(np.atleast_2d(engine.output_values).reshape(len(pts[s : s + chunk]), -1))
    finally:
        for ov in engine.output_variables:
            if ov.name in saved:
                ov.defuzzifier.resolution = saved[ov.name]
    return np.vstack(out)


def matlab_centroid(engine, pts: np.ndarray, samples: int = 101) -> np.ndarray:
    """MATLAB's sampled centroid: Σxμ/Σμ over linspace(lo, hi, 101) of fuzzylite's aggregated set.

    NaN for outputs that are not centroid-defuzzified, and where Σμ = 0.
    """
    res = np.full((len(pts), len(engine.output_variables)), np.nan)
    chunk = 2000
    for s in range(0, len(pts), chunk):
        engine.restart()
        engine.input_values = pts[s : s + chunk]
        engine.process()
        for j, ov in enumerate(engine.output_variables):
            if not isinstance(ov.defuzzifier, fl.Centroid):
                continue
            x = np.atleast_2d(np.linspace(ov.minimum, ov.maximum, samples))
            y = np.atleast_2d(ov.fuzzy.membership(x))
            with np.errstate(invalid="ignore", divide="ignore"):
                z = (x * y).sum(axis=1) / y.sum(axis=1)
            res[s : s + chunk, j] = np.broadcast_to(z, (len(pts[s : s + chunk]),))
    return res


def has_inner_jump(engine) -> bool:
    """Whether some output term has a vertical edge strictly inside the output range."""
    for ov in engine.output_variables:
        lo, hi = ov.minimum, ov.maximum
        for t in ov.terms:
            if isinstance(t, fl.Triangle):
                edges = [t.left for _ in [0] if t.left == t.top] + [t.right for _ in [0] if t.top == t.right]
            elif isinstance(t, fl.Trapezoid):
                edges = ([t.bottom_left] if t.bottom_left == t.top_left else []) + (
                    [t.bottom_right] if t.top_right == t.bottom_right else [])
            elif cls(t) in ("Rectangle", "Binary", "Spike", "Discrete"):
                return True
            else:
                edges = []
            if any(lo < e < hi for e in edges):
                return True
    return False


def against_cpp(ours: np.ndarray, cpp: np.ndarray, widths, integral, tol: float) -> float | None:
    """The worst Δ of fz against the C++ fuzzylite, if every output is a Sugeno one (whose
    value does not depend on the C++ library's resolution of 100), C++ fuzzylite evaluated
    the engine, and the two agree within `tol`; None otherwise."""
    if any(integral) or not np.isfinite(cpp).any():
        return None
    worst = 0.0
    for j in range(ours.shape[1]):
        d, cnt = rel_max(ours[:, j], cpp[:, j], widths[j])
        if cnt:
            worst = max(worst, d)
    return worst if worst <= tol else None


def cpp_reading(binary: str, exported: Path, pts: np.ndarray, out_names: list[str]) -> str:
    """What the C++ fuzzylite makes of a file fz refuses, evaluated on `pts`: the outputs it
    leaves NaN at every point (so fuzzylite cannot evaluate the file either), or ""."""
    vals = cpp_eval(binary, exported, pts, exported.with_name(exported.name + ".reread"), len(out_names))
    if isinstance(vals, str):
        return f" (C++ fuzzylite cannot evaluate this file either: {vals})"
    dead = [o for j, o in enumerate(out_names) if not np.isfinite(vals[:, j]).any()]
    if not dead:
        return ""
    return f" (C++ fuzzylite reading this file: {', '.join(f'`{o}`' for o in dead)} NaN at all {len(pts)} points)"


def cpp_export(binary: str, fll: Path, fmt: str, out: Path, decimals: int) -> str | None:
    """Export with the C++ fuzzylite; the error text, or None on success."""
    if out.exists():
        out.unlink()
    try:
        p = subprocess.run([binary, "-i", str(fll), "-of", fmt, "-decimals", str(decimals), "-o", str(out)],
                           capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as e:
        return str(e)
    text = (p.stdout + p.stderr).strip()
    # fuzzylite 6.0 exits 0 even when the export fails; its errors say "error".
    if p.returncode != 0 or "error" in text.lower() or not out.exists() or out.stat().st_size == 0:
        return (text.splitlines() or [f"exit status {p.returncode}"])[0]
    return None


def cpp_eval(binary: str, fll: Path, pts: np.ndarray, work: Path, n_out: int) -> np.ndarray | str:
    """The C++ fuzzylite's outputs on `pts` (its default resolution, 100), or an error."""
    data = work.with_suffix(".cpp-in.fld")
    res = work.with_suffix(".cpp-out.fld")
    data.write_text("\n".join(" ".join(repr(float(x)) for x in row) for row in pts) + "\n")
    try:
        p = subprocess.run([binary, "-i", str(fll), "-of", "fld", "-d", str(data), "-dheader", "false",
                            "-dinputs", "false", "-decimals", "15", "-o", str(res)],
                           capture_output=True, text=True, timeout=600)
    except (OSError, subprocess.TimeoutExpired) as e:
        return str(e)
    text = (p.stdout + p.stderr).strip()
    if p.returncode != 0 or "error" in text.lower() or not res.exists():
        return (text.splitlines() or [f"exit status {p.returncode}"])[0]
    rows = [line.split() for line in res.read_text().splitlines() if line.strip()]
    try:
        vals = np.array([[float(x) for x in r] for r in rows], dtype=float)
    except ValueError as e:
        return f"unreadable output: {e}"
    if vals.shape != (len(pts), n_out):
        return f"expected {len(pts)}×{n_out} values, got {vals.shape}"
    return vals


# --------------------------------------------------------------------------------------------
# fz side


def first_error_line(stderr: str) -> str:
    """The first error of a miette report, its wrapped continuation lines joined."""
    clean = re.sub(r"\x1b\[[0-9;]*m", "", stderr)
    lines = clean.splitlines()
    for i, line in enumerate(lines):
        s = line.strip()
        if s.startswith("×"):
            parts = [s[1:].strip()]
            for more in lines[i + 1 :]:
                m = more.strip()
                if not m.startswith("│"):
                    break
                parts.append(m[1:].strip())
            joined = parts[0]
            for p in parts[1:]:  # miette breaks long words (paths) without a space
                joined += ("" if joined.endswith(("-", "/", "_")) else " ") + p
            return joined[:200]
    return (clean.strip().splitlines() or ["(no message)"])[0][:200]


def fz_input_names(fz: list[str], path: Path) -> list[str] | str:
    """The input names fz gives the imported system (from `fz show`), or the error line."""
    p = subprocess.run(fz + ["show", path.name], capture_output=True, text=True, env=fz_env(), cwd=path.parent)
    if p.returncode != 0:
        return first_error_line(p.stderr)
    return re.findall(r"^\s*input\s+(\S+)\s+in\s", p.stdout, flags=re.M)


def fz_env() -> dict:
    env = dict(os.environ)
    env["NO_COLOR"] = "1"
    env["CLICOLOR"] = "0"
    return env


def fz_eval(fz: list[str], path: Path, names: list[str], pts: np.ndarray, extra: list[str]) -> np.ndarray | str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    for row in pts:
        w.writerow([repr(float(x)) for x in row])
    p = subprocess.run(fz + ["eval", path.name] + extra, input=buf.getvalue(), capture_output=True,
                       text=True, env=fz_env(), cwd=path.parent)
    if p.returncode != 0:
        return first_error_line(p.stderr)
    rows = list(csv.reader(io.StringIO(p.stdout)))
    if len(rows) != len(pts) + 1:
        return f"fz eval wrote {len(rows) - 1} rows for {len(pts)} points"
    n_in = len(names)
    try:
        vals = np.array([[float(x) for x in r[n_in:]] for r in rows[1:]], dtype=float)
    except ValueError as e:
        return f"fz eval output unreadable: {e}"
    return vals


def native_flag(fz: list[str]) -> str | None:
    p = subprocess.run(fz + ["eval", "--help"], capture_output=True, text=True, env=fz_env())
    m = re.search(r"(--[a-z-]*native[a-z-]*)", p.stdout)
    return m.group(1) if m else None


# --------------------------------------------------------------------------------------------


def rel_max(a: np.ndarray, b: np.ndarray, width: float) -> tuple[float, int]:
    """max |a - b| / width over the points where b is finite (and the count compared)."""
    mask = np.isfinite(b)
    if not mask.any():
        return float("nan"), 0
    d = np.abs(a[mask] - b[mask])
    d = np.where(np.isfinite(d), d, np.inf)  # fz NaN/inf where fuzzylite is finite: a failure
    return float(d.max() / width), int(mask.sum())


def fmt(x: float | None) -> str:
    if x is None:
        return "–"
    if isinstance(x, float) and math.isnan(x):
        return "n/a"
    if x == 0:
        return "0"
    return f"{x:.1e}"


def doc_is_current(doc: Path, report: str) -> bool:
    """Whether the committed report `doc` has this run's results table and per-format counts
    (from the last `| engine |` header to the `` - `fcl*` `` line, every Δ of at least 1e-12
    to its two digits); prints the difference if not."""
    def pinned(text: str) -> list[str]:
        lines = text.splitlines()
        heads = [i for i, line in enumerate(lines) if line.startswith("| engine |")]
        if not heads:
            return []
        start = heads[-1]
        end = next((i for i in range(start, len(lines)) if lines[i].startswith("- `fcl*`")), len(lines) - 1)
        # The run time in the totals line varies. Differences below 1e-12 of the range are
        # rounding, which another numpy may round otherwise: compared as "tiny".
        tiny = lambda m: "tiny" if float(m.group(0)) < 1e-12 else m.group(0)
        return [re.sub(r"\b[0-9]\.[0-9]e-[0-9]{2}\b", tiny, re.sub(r"; [0-9]+ s$", "", line))
                for line in lines[start:end + 1] if line.strip()]
    ours, theirs = pinned(report), pinned(doc.read_text())
    if ours and ours == theirs:
        print(f"{doc}: the table is this run's ({len(ours)} lines)")
        return True
    print(f"error: {doc} is not this run's report; regenerate it from OUT/report.md:", file=sys.stderr)
    for line in difflib.unified_diff(theirs, ours, "committed", "this run", lineterm="", n=0):
        print(line, file=sys.stderr)
    return False


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="/tmp/fl-validate", help="output directory (default /tmp/fl-validate)")
    ap.add_argument("--fz", help="path to a built fz binary (default: cargo run -q --release -p fuzzy-dsl --bin fz --)")
    ap.add_argument("--fuzzylite-bin", default=shutil.which("fuzzylite") or "fuzzylite",
                    help="the C++ fuzzylite 6.0 binary (Debian package `fuzzylite`)")
    ap.add_argument("--resolution", type=int, default=100_000, help="high defuzzifier resolution (default 100000)")
    ap.add_argument("--grid-cap", type=int, default=2000, help="at most this many grid points (default 2000)")
    ap.add_argument("--random", type=int, default=300, help="seeded random points (default 300)")
    ap.add_argument("--seed", type=int, default=61131)
    ap.add_argument("--decimals", type=int, default=12, help="decimals of the exported files (default 12)")
    ap.add_argument("--tol-mamdani", type=float, default=1e-6)
    ap.add_argument("--tol-mamdani-jump", type=float, default=None, help="default 10/resolution")
    ap.add_argument("--tol-sugeno", type=float, default=1e-9)
    ap.add_argument("--only", nargs="*", help="only engines whose name contains one of these")
    ap.add_argument("--no-assert", action="store_true", help="report only; exit 0 even on disagreement")
    ap.add_argument("--min-compared", type=int, default=0,
                    help="fail unless at least this many (engine, format) pairs were compared")
    ap.add_argument("--check-doc", type=Path, metavar="MD",
                    help="fail unless the table rows and counts of MD (docs/interop-validation.md) are this run's")
    args = ap.parse_args()

    if fl.__version__ != EXPECTED_PYFUZZYLITE:
        print(f"warning: pyfuzzylite {fl.__version__}, the documented results are for {EXPECTED_PYFUZZYLITE}",
              file=sys.stderr)
    if shutil.which(args.fuzzylite_bin) is None and not Path(args.fuzzylite_bin).exists():
        print(f"error: the C++ fuzzylite binary `{args.fuzzylite_bin}` is missing (apt-get install fuzzylite); "
              "without it no engine can be exported", file=sys.stderr)
    repo = Path(__file__).resolve().parent.parent
    if args.fz:
        fz = [str(Path(args.fz).resolve()) if os.sep in args.fz else args.fz]
    else:
        fz = ["cargo", "run", "-q", "--release", "--manifest-path", str(repo / "Cargo.toml"), "-p", "fuzzy-dsl",
              "--bin", "fz", "--"]
    nflag = native_flag(fz)

    if args.tol_mamdani_jump is None:
        args.tol_mamdani_jump = 10.0 / args.resolution
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fl.settings.decimals = args.decimals

    files = sorted(examples_root().rglob("*.fll"))
    if args.only:
        files = [f for f in files if any(o in engine_name(f) for o in args.only)]
    if not files:
        print("error: no example engines found", file=sys.stderr)
        return 2

    rows = []
    failures = []
    compared_pairs = 0
    t_start = time.time()
    for path in files:
        name = engine_name(path)
        t0 = time.time()
        engine = fl.FllImporter().from_file(path)
        info = survey(engine)
        for ov in engine.output_variables:
            ov.lock_previous = False
            ov.default_value = math.nan
        fll = out / f"{name}.fll"
        fll.write_text(fl.FllExporter().to_string(engine) + "\n")
        n_in, n_out = len(engine.input_variables), len(engine.output_variables)
        in_names = [v.name for v in engine.input_variables]
        out_names = [v.name for v in engine.output_variables]
        # A single-point output range (juggler's theta, [0, 0]) is compared absolutely.
        widths = [(v.maximum - v.minimum) or 1.0 for v in engine.output_variables]
        integral = [isinstance(v.defuzzifier, fl.IntegralDefuzzifier) for v in engine.output_variables]
        defz = [cls(v.defuzzifier) for v in engine.output_variables]
        jump = has_inner_jump(engine)

        pts = input_points(engine, args.grid_cap, args.random, args.seed)
        fl_pts = clipped(engine, pts)
        with (out / f"{name}.inputs.csv").open("w", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(in_names)
            w.writerows([[repr(float(x)) for x in r] for r in pts])

        hi = evaluate(engine, fl_pts, args.resolution)
        dflt = evaluate(engine, fl_pts, None)  # as loaded: pyfuzzylite's default 1000
        r100 = evaluate(engine, fl_pts, 100)
        mat = matlab_centroid(engine, fl_pts)
        cpp = cpp_eval(args.fuzzylite_bin, fll, fl_pts, out / name, n_out)
        cpp_note = ""
        if isinstance(cpp, str):
            cpp_note = f"C++ fuzzylite could not evaluate: {cpp}"
            cpp = np.full_like(hi, np.nan)
        with (out / f"{name}.fuzzylite.csv").open("w", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(in_names + [f"{o}@{args.resolution}" for o in out_names] + [f"{o}@default" for o in out_names]
                       + [f"{o}@100" for o in out_names] + [f"{o}@matlab101" for o in out_names]
                       + [f"{o}@cpp" for o in out_names])
            for i in range(len(pts)):
                w.writerow([repr(float(x)) for x in pts[i]] + [repr(float(x)) for x in
                           np.concatenate([hi[i], dflt[i], r100[i], mat[i], cpp[i]])])
        # Sanity: the C++ library reads the same engine pyfuzzylite evaluates.
        cpp_vs_py = max((rel_max(cpp[:, j], r100[:, j], widths[j])[0] for j in range(n_out)
                         if np.isfinite(cpp[:, j]).any()), default=float("nan"))
        no_fire = int((~np.isfinite(hi)).any(axis=1).sum())

        export_failed: dict[str, str] = {}
        for fmt_name in EXPORTER_FORMATS:
            target = out / (f"{name}.fcl" if fmt_name == "fcl*" else f"{name}.{fmt_name}")
            row = {"engine": name, "format": fmt_name, "type": info["type"], "inputs": n_in, "outputs": n_out,
                   "rules": info["rules"], "features": "; ".join(info["unsupported"]),
                   "dropped": "; ".join(info["dropped"] + (info["dropped_fis"] if fmt_name == "fis" else [])),
                   "defuzzifier": "/".join(sorted(set(defz))),
                   "points": len(pts), "not_fired": no_fire, "cpp_vs_py100": cpp_vs_py, "cpp_note": cpp_note,
                   "hi": None, "default": None, "r100": None, "matlab": None, "native": None, "status": ""}
            if fmt_name == "fll":
                err = None  # written above by pyfuzzylite's FllExporter
            elif fmt_name == "fcl*":
                plain = out / f"{name}.fcl"
                # fuzzylite may leave a file behind when it fails: go by the fcl row.
                err = export_failed.get("fcl") or (None if plain.exists() else "see the fcl row")
                if err is None:
                    target = out / f"{name}.iec.fcl"
                    target.write_text(normalize_fcl(plain.read_text()))
            else:
                err = cpp_export(args.fuzzylite_bin, fll, fmt_name, target, args.decimals)
            if err is not None:
                export_failed[fmt_name] = err
                row["status"] = f"fuzzylite export failed: {err}"
                rows.append(row)
                continue
            names = fz_input_names(fz, target)
            if isinstance(names, str):
                row["status"] = f"import refused: {names}" + cpp_reading(args.fuzzylite_bin, target, fl_pts, out_names)
                rows.append(row)
                continue
            if len(names) != n_in:
                row["status"] = f"FAIL: fz sees {len(names)} inputs, fuzzylite {n_in}"
                failures.append(f"{name}.{fmt_name}: {row['status']}")
                rows.append(row)
                continue
            ours = fz_eval(fz, target, names, pts, [])
            if isinstance(ours, str) or ours.shape[1] != n_out:
                msg = ours if isinstance(ours, str) else f"fz has {ours.shape[1]} outputs, fuzzylite {n_out}"
                row["status"] = f"FAIL: fz eval: {msg}"
                failures.append(f"{name}.{fmt_name}: {row['status']}")
                rows.append(row)
                continue
            np.savetxt(out / f"{target.name}.fz.csv", np.column_stack([pts, ours]), delimiter=",",
                       header=",".join(names + out_names), comments="", fmt="%.17g")
            worst = {"hi": 0.0, "default": 0.0, "r100": 0.0, "matlab": float("nan")}
            bad = []
            for j in range(n_out):
                d_hi, cnt = rel_max(ours[:, j], hi[:, j], widths[j])
                worst["hi"] = max(worst["hi"], d_hi) if cnt else worst["hi"]
                worst["default"] = max(worst["default"], rel_max(ours[:, j], dflt[:, j], widths[j])[0] if cnt else 0.0)
                worst["r100"] = max(worst["r100"], rel_max(ours[:, j], r100[:, j], widths[j])[0] if cnt else 0.0)
                if defz[j] == "Centroid":
                    m = rel_max(ours[:, j], mat[:, j], widths[j])[0]
                    worst["matlab"] = m if math.isnan(worst["matlab"]) else max(worst["matlab"], m)
                if not integral[j]:
                    tol = args.tol_sugeno
                elif defz[j] in ("LargestOfMaximum", "MeanOfMaximum", "SmallestOfMaximum"):
                    tol = 2.0 / args.resolution
                else:
                    tol = args.tol_mamdani_jump if jump else args.tol_mamdani
                if not d_hi <= tol:
                    bad.append(f"{out_names[j]} {d_hi:.2e} > {tol:.0e}")
            row.update(worst)
            if nflag and fmt_name in ("fis", "fll"):
                nat = fz_eval(fz, target, names, pts, [nflag])
                if isinstance(nat, np.ndarray):
                    # .fis: MATLAB's 101-point centroid; .fll: pyfuzzylite at the file's resolution
                    ref = mat if fmt_name == "fis" else dflt
                    vals = [rel_max(nat[:, j], ref[:, j], widths[j])[0] for j in range(n_out) if defz[j] == "Centroid"]
                    row["native"] = max(vals) if vals else float("nan")
            # The drops are the FIS/FCL exporters'; the .fll row is the engine itself.
            vs_cpp = against_cpp(ours, cpp, widths, integral, args.tol_sugeno) if info["ambiguous"] else None
            if info["ambiguous"] and vs_cpp is not None:
                # pyfuzzylite and C++ fuzzylite read the engine differently; fz reads it as the
                # C++ library does, so the C++ library is the reference of this row.
                row["status"] = (f"ok against C++ fuzzylite (Δ {fmt(vs_cpp)}): " + "; ".join(info["ambiguous"])
                                 + (f" (Δ pyfuzzylite {fmt(worst['hi'])})" if bad else ""))
                compared_pairs += 1
            elif info["ambiguous"]:
                row["status"] = "excluded: " + "; ".join(info["ambiguous"]) + (f" (Δ {fmt(worst['hi'])})" if bad else "")
            elif row["dropped"] and fmt_name != "fll" and bad:
                row["status"] = "excluded: " + row["dropped"] + f" (Δ {fmt(worst['hi'])})"
            elif row["dropped"] and fmt_name != "fll":
                # What the exporter dropped made no difference within the tolerance.
                row["status"] = "ok (agrees although the exporter drops: " + row["dropped"] + ")"
            elif bad:
                row["status"] = "MISMATCH: " + ", ".join(bad)
                failures.append(f"{name}.{fmt_name}: {row['status']}")
                compared_pairs += 1
            else:
                row["status"] = "ok"
                compared_pairs += 1
            rows.append(row)
        print(f"[{time.time() - t0:6.1f}s] {name}: " + " | ".join(r["status"] for r in rows[-len(EXPORTER_FORMATS):]), file=sys.stderr)

    # ----------------------------------------------------------------------------------------
    lines = [
        f"pyfuzzylite {fl.__version__} (reference outputs), C++ fuzzylite 6.0 `{args.fuzzylite_bin}` (FIS/FCL export); "
        f"high resolution {args.resolution}; {args.grid_cap} grid points max + {args.random} random (seed {args.seed}); "
        f"native-sampling flag: {nflag or 'none'}",
        "",
        "Δ columns: max |fz − fuzzylite| / output range, over the points where fuzzylite's output is finite. "
        f"`hi` = pyfuzzylite at resolution {args.resolution}; `fl 1000` = pyfuzzylite's default resolution; "
        "`fl 100` = resolution 100 (C++ fuzzylite's default); `matlab 101` = MATLAB's 101-point centroid of "
        "fuzzylite's aggregated set (exact fz vs sampled MATLAB); `native` = fz with its native-sampling flag vs that "
        "(`fis` rows) or vs pyfuzzylite at the resolution the .fll states (`fll` rows).",
        "",
        "| engine | format | in | out | rules | status | Δ hi | Δ fl 1000 | Δ fl 100 | Δ matlab 101 | Δ native | fuzzylite features fz may lack |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        status = r["status"].replace("|", "\\|")
        lines.append(f"| {r['engine']} | {r['format']} | {r['inputs']} | {r['outputs']} | {r['rules']} | {status} | "
                     f"{fmt(r['hi'])} | {fmt(r['default'])} | {fmt(r['r100'])} | {fmt(r['matlab'])} | "
                     f"{fmt(r['native'])} | {r['features'].replace('|', '/') or '–'} |")
    lines.append("")
    n_ok = sum(r["status"].startswith("ok") for r in rows)
    n_ref = sum(r["status"].startswith("import refused") for r in rows)
    n_exp = sum(r["status"].startswith("fuzzylite export failed") for r in rows)
    n_exc = sum(r["status"].startswith("excluded") for r in rows)
    lines.append(f"{len(files)} engines, {len(rows)} (engine, format) pairs: {n_ok} ok, {len(failures)} failed, "
                 f"{n_ref} refused by fz, {n_exp} not exportable by fuzzylite, {n_exc} excluded; "
                 f"{time.time() - t_start:.0f} s")
    for f in EXPORTER_FORMATS:
        fr = [r for r in rows if r["format"] == f]
        lines.append(f"- `{f}`: {sum(r['status'].startswith('ok') for r in fr)} ok, "
                     f"{sum(r['status'].startswith(('MISMATCH', 'FAIL')) for r in fr)} failed, "
                     f"{sum(r['status'].startswith('import refused') for r in fr)} refused, "
                     f"{sum(r['status'].startswith('fuzzylite export failed') for r in fr)} not exportable, "
                     f"{sum(r['status'].startswith('excluded') for r in fr)} excluded (of {len(fr)})")
    # The refusal reasons, located part removed, most frequent first: the checklist of what
    # the language still lacks.
    reasons: dict[str, list[str]] = {}
    for r in rows:
        if r["status"].startswith("import refused: "):
            why = re.sub(r"\s*\((C\+\+ fuzzylite [^()]*|[^()]*:\d+:\d+)\)", "", r["status"][len("import refused: "):])
            reasons.setdefault(why, []).append(f"{r['engine']}.{r['format']}")
    lines.append("")
    lines.append("Refusal reasons (count, reason, where):")
    lines.append("")
    for why, where in sorted(reasons.items(), key=lambda kv: (-len(kv[1]), kv[0])):
        lines.append(f"- {len(where)} × {why}: {', '.join(where)}")
    cross = [(r["engine"], r["cpp_vs_py100"], r["cpp_note"]) for r in rows if r["format"] == "fis"]
    lines.append("")
    lines.append("C++ fuzzylite vs pyfuzzylite, both at resolution 100 (sanity check that both read the same engine): "
                 + ", ".join(f"{e} {fmt(v)}" + (f" ({n})" if n else "") for e, v, n in cross))
    report = "\n".join(lines)
    print(report)
    (out / "report.md").write_text(report + "\n")
    (out / "summary.json").write_text(json.dumps(rows, indent=1, default=str) + "\n")
    if failures:
        print("\nFAILURES:\n  " + "\n  ".join(failures), file=sys.stderr)
    if args.check_doc and not doc_is_current(args.check_doc, report):
        return 1
    if args.no_assert:
        return 0
    if compared_pairs < args.min_compared:
        print(f"error: only {compared_pairs} pairs compared, --min-compared {args.min_compared}", file=sys.stderr)
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
