#!/usr/bin/env bash
# Controller plug-in failures are input errors: exit 2, the world file and the key named (file:line:col),
# nothing written, before anything runs. A bad path, a library without the entry symbols, an ABI
# mismatch, and a parameter the plug-in refuses; and the good plug-in runs.
# Usage: plugin_errors_test.sh FORMSIM SOURCE_DIR GOOD_PLUGIN NO_ENTRY_PLUGIN BAD_ABI_PLUGIN
set -u
bin=$1; src=$2; good=$3; no_entry=$4; bad_abi=$5
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
. "$src/tests/integration/checks.sh"
. "$src/tests/integration/plugin_world.sh"
expect_refused() {  # expect_refused NAME LIBRARY PARAMS KEY MESSAGE-REGEX
  local name=$1 world=$tmp/$1.yaml
  plugin_world "$src/worlds/paper_three_robots.yaml" "$src/models" "$2" "$3" "$world"
  local line; line=$(grep -n "^  $4:" "$world" | cut -d: -f1)
  "$bin" --log-level warn run "$world" --out "$tmp/$name.out" >"$tmp/out" 2>"$tmp/err"; local rc=$?
  [ $rc -eq 2 ]; local ok=$?; check "$name: exit $rc, want 2: $(head -c 300 "$tmp/err")" $ok
  grep -Eq "^$world:$line:[0-9]+: error: .*$5.*\[controller\.$4\]" "$tmp/err"; ok=$?
  check "$name: '$world:$line:' (key $4) and /$5/ in: $(head -c 300 "$tmp/err")" $ok
  [ ! -e "$tmp/$name.out" ]; check "$name: nothing written" $?
}
expect_refused missing_library "$tmp/no_such_plugin.so" "" library "does not exist"
expect_refused no_entry_symbol "$no_entry" "" library "lacks formsim_plugin_abi_version"
expect_refused abi_mismatch "$bad_abi" "" library "built for plug-in ABI [0-9]+; this formsim has ABI [0-9]+: rebuild it"
expect_refused not_a_library "$src/worlds/README.md" "" library "cannot load controller plug-in"
expect_refused refused_param "$good" "{k_nope: 1.0}" params "unknown parameter 'k_nope'"

# The good plug-in runs on the paper's world (a short run: the package test checks convergence).
plugin_world "$src/worlds/paper_three_robots.yaml" "$src/models" "$good" "{k_arc: 1.0}" "$tmp/good.yaml"
sed -i 's/^duration: .*/duration: 3.0/' "$tmp/good.yaml"
"$bin" --log-level warn run "$tmp/good.yaml" --out "$tmp/good" --progress off >"$tmp/out" 2>"$tmp/err"; rc=$?
check "good plug-in runs (exit $rc): $(head -c 300 "$tmp/err")" $rc
[ -s "$tmp/good/summary.json" ]; check "good plug-in writes summary.json" $?

finish plugin_errors_test
