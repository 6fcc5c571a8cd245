#!/usr/bin/env bash
# The viewer's own JavaScript (viewer/src, viewer/test) linted with ESLint (npm, viewer/package.json;
# rules in viewer/eslint.config.mjs): any warning fails. Exit 77 (SKIPPED) only when node is not installed.
# Usage: viewer_lint.sh SOURCE_DIR
set -u
src=$1
command -v node >/dev/null || { echo "SKIPPED: node is not installed (tools/install-deps.sh installs nodejs)"; exit 77; }
eslint=$src/viewer/node_modules/eslint/bin/eslint.js
[ -f "$eslint" ] || { echo "FAIL: $eslint is missing: run 'bash tools/install-deps.sh' (npm ci in viewer/)"; exit 1; }
cd "$src/viewer" || exit 1
node "$eslint" --max-warnings 0 src test eslint.config.mjs && echo "viewer_lint: eslint found nothing in src/ and test/"
