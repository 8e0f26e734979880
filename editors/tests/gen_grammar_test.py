#!/usr/bin/env python3
"""Writes grammar.fz, the TextMate grammar test for editors/vscode/syntaxes/fz.tmLanguage.json
(checked by vscode-tmgrammar-test from editors/test-grammar.sh). Run from this directory."""
import re
src = [
 ("  system demo {", [("system","keyword.declaration.system.fz"),("demo","entity.name.type.system.fz"),("{","punctuation.section.braces.fz")]),
 ("    input e in [-1, 1] = triangles(N, Z, P) # trailing", [("input","keyword.declaration.variable.fz"),("e","variable.other.definition.fz"),("in","keyword.other.fz"),("-1","constant.numeric.fz"),("triangles","support.function.triangles.fz"),("# trailing","comment.line.number-sign.fz")]),
 ("    output u in [0, 1] default 0.5 {", [("output","keyword.declaration.variable.fz"),("u","variable.other.definition.fz"),("default","keyword.other.fz"),("0.5","constant.numeric.fz")]),
 ("      lo = triangle(0, 0, 2/3)", [("lo","variable.other.enummember.term.fz"),("=","keyword.operator.assignment.fz"),("triangle","support.function.shape.fz"),("2/3","constant.numeric.fz")]),
 ("      hi = gaussian(1, .25e-1)", [("gaussian","support.function.shape.fz"),(".25e-1","constant.numeric.fz")]),
 ("    }", []),
 ("    and = product", [("and","variable.language.setting.fz"),("product","support.constant.operator.fz")]),
 ("    defuzzifier = centroid(101, linspace)", [("defuzzifier","variable.language.setting.fz"),("centroid","support.constant.operator.fz"),("101","constant.numeric.fz"),("linspace","support.constant.grid.fz")]),
 ("    table u {", [("table","keyword.declaration.table.fz"),("u","variable.other.output.fz")]),
 ("      e \\ e | N  Z  P", [("e","variable.other.row.fz"),("\\","punctuation.separator.corner.fz"),("e","variable.other.column.fz"),("|","punctuation.separator.table.fz"),("Z","variable.other.enummember.term.fz")]),
 ("      ------+---------", [("------+---------","punctuation.separator.table.fz")]),
 ("      N     | lo -  hi // row comment", [("N","variable.other.enummember.term.fz"),("-","constant.language.empty-cell.fz"),("// row comment","comment.line.double-slash.fz")]),
 ("    }", [("}","punctuation.section.braces.fz")]),
 ("    if e is not N and (e is Z or e is P) then u is hi with 0.5", [("if","keyword.control.rule.fz"),("is","keyword.operator.word.fz"),("not","keyword.operator.word.fz"),("and","keyword.operator.word.fz"),("or","keyword.operator.word.fz"),("then","keyword.control.rule.fz"),("with","keyword.control.rule.fz"),("0.5","constant.numeric.fz")]),
 ("    output v in [0, 1] with aggregation = sum, lock_range {", [("output","keyword.declaration.variable.fz"),("with","keyword.control.rule.fz"),("aggregation","variable.language.setting.fz"),("sum","support.constant.operator.fz"),("lock_range","storage.modifier.fz")]),
 ("      f = function(\"sin(e) * x + 2\")", [("f","variable.other.enummember.term.fz"),("function","support.function.shape.fz"),("\"","punctuation.definition.string.begin.fz"),("sin","support.function.math.fz"),("e","variable.other.formula.fz"),("*","keyword.operator.arithmetic.fz"),("x","variable.other.formula.fz"),("2","constant.numeric.fz"),("\"","punctuation.definition.string.end.fz")]),
 ("    }", []),
 ("    and = function(\"a * b\")", [("and","variable.language.setting.fz"),("=","keyword.operator.assignment.fz"),("function","support.function.shape.fz"),("a","string.quoted.double.fz")]),
 ("    hedge barely = function(\"x ^ 1.3\")", [("hedge","keyword.declaration.hedge.fz"),("barely","entity.name.function.hedge.fz"),("function","support.function.shape.fz"),("^","keyword.operator.arithmetic.fz"),("1.3","constant.numeric.fz")]),
 ("    rules spare disabled with and = min, activation = highest(2) {", [("rules","keyword.declaration.rules.fz"),("spare","entity.name.section.rules.fz"),("disabled","storage.modifier.disabled.fz"),("with","keyword.control.rule.fz"),("and","variable.language.setting.fz"),("min","support.constant.operator.fz"),("activation","variable.language.setting.fz"),("highest","support.constant.operator.fz"),("2","constant.numeric.fz")]),
 ("      if e is barely N then u is lo", [("if","keyword.control.rule.fz"),("is","keyword.operator.word.fz"),("then","keyword.control.rule.fz")]),
 ("    }", [("}","punctuation.section.braces.fz")]),
 ("  }", []),
 ("  tree plant {", [("tree","keyword.declaration.tree.fz"),("plant","entity.name.type.tree.fz")]),
 ("    connect demo.u -> other.e", [("connect","keyword.other.connect.fz"),("demo","entity.name.type.system.fz"),(".","punctuation.accessor.fz"),("u","variable.other.port.fz"),("->","keyword.operator.arrow.fz"),("other","entity.name.type.system.fz"),("e","variable.other.port.fz")]),
 ("  }", []),
]
def w(c): return c.isalnum() or c == '_'
def find(line, tok, start):
    for m in re.finditer(re.escape(tok), line):
        s, e = m.start(), m.end()
        if s < start: continue
        if w(tok[0]) and s > 0 and w(line[s-1]): continue
        if w(tok[-1]) and e < len(line) and w(line[e]): continue
        return s
    raise SystemExit("%r not in %r" % (tok, line))
out = ['# SYNTAX TEST "source.fz" "every construct of the .fz language"',
       "# Written by gen_grammar_test.py; `^` marks columns of the line above. Not formatted by",
       "# `fz fmt` (it would move the markers).", ""]
for line, asserts in src:
    out.append(line)
    pos = 0
    for tok, scope in asserts:
        col = find(line, tok, pos)
        pos = col + len(tok)
        assert col >= 1
        out.append("#" + " " * (col - 1) + "^" * len(tok) + " " + scope)
open("grammar.fz", "w").write("\n".join(out) + "\n")
