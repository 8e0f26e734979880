#!/usr/bin/env bash
# Tests the TextMate grammar (vscode/syntaxes/fz.tmLanguage.json) on tests/grammar.fz with
# the npm package vscode-tmgrammar-test, installed here into a temporary directory. Skips,
# saying so, when npm is not available.
set -euo pipefail
cd "$(dirname "$0")"
if ! command -v npm >/dev/null 2>&1; then
    echo "editors/test-grammar.sh: skipped, npm is not installed"
    exit 0
fi
tools=$(mktemp -d)
trap 'rm -rf "$tools"' EXIT
npm install --no-save --no-audit --no-fund --loglevel=error --prefix "$tools" vscode-tmgrammar-test@0.1.3 >/dev/null
"$tools/node_modules/.bin/vscode-tmgrammar-test" -g vscode/syntaxes/fz.tmLanguage.json 'tests/*.fz'
