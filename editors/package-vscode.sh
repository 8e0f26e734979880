#!/usr/bin/env bash
# Packages the VS Code extension (vscode/) as vscode/fz-rules-VERSION.vsix with @vscode/vsce,
# installing its dependency (vscode-languageclient, pinned by package-lock.json) and vsce
# itself with npm. Skips, saying
# so, when npm is not available.
set -euo pipefail
cd "$(dirname "$0")/vscode"
if ! command -v npm >/dev/null 2>&1; then
    echo "editors/package-vscode.sh: skipped, npm is not installed"
    exit 0
fi
tools=$(mktemp -d)
trap 'rm -rf "$tools"' EXIT
npm ci --no-audit --no-fund --loglevel=error --omit=dev >/dev/null
npm install --no-save --no-audit --no-fund --loglevel=error --prefix "$tools" @vscode/vsce@3 >/dev/null
"$tools/node_modules/.bin/vsce" package --skip-license --out fz-rules.vsix
# The package holds the manifest, the entry point, the grammar and the client library.
listing=$(unzip -l fz-rules.vsix)
for f in extension/package.json extension/extension.js extension/syntaxes/fz.tmLanguage.json \
    extension/node_modules/vscode-languageclient/node.js; do
    grep -qF "$f" <<<"$listing" || { echo "editors/package-vscode.sh: $f missing from the package"; exit 1; }
done
echo "editors/package-vscode.sh: wrote editors/vscode/fz-rules.vsix"
