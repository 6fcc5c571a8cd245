#!/usr/bin/env bash
# formsim as another project uses it: install the build into a temporary prefix, build the two examples
# out of tree against it with find_package(formsim REQUIRED), then run from a folder outside the source
# tree: the installed `formsim run` with its default world, the example plug-in on the paper's world
# through `formsim run`, and the consumer program stepping the world with its own controller.
# Usage: package_test.sh BUILD_DIR SOURCE_DIR
set -u
build=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
. "$src/tests/integration/checks.sh"
. "$src/tests/integration/plugin_world.sh"
run_logged() {  # run_logged NAME LOG CMD...: runs CMD, keeps its output in LOG, shows the tail on failure
  local name=$1 log=$2; shift 2
  "$@" >"$log" 2>&1; local rc=$?
  [ $rc -eq 0 ] || { echo "--- $name (exit $rc):"; tail -20 "$log"; }
  check "$name" $rc
  return $rc
}
summary() {  # summary FILE PYTHON-EXPR: prints the expression over the parsed summary.json `s`
  /usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print($2)" "$1"
}

prefix=$tmp/prefix
run_logged "cmake --install" "$tmp/install.log" cmake --install "$build" --prefix "$prefix" || { echo "$fail failed"; exit 1; }
share=$prefix/share/formsim
for f in worlds/paper_three_robots.yaml worlds/README.md models/formsim_diffbot.urdf plot_run.py; do
  [ -e "$share/$f" ]; ok=$?; check "installed share/formsim/$f" $ok
done
[ -n "$(find "$prefix" -name formsimConfig.cmake)" ]; ok=$?; check "installed formsimConfig.cmake" $ok

# Out-of-tree builds against the prefix only (no path into the source or build tree).
cfg=(-DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release)
# The examples are built with the package's own compilers: the plug-in is loaded into the installed formsim,
# and a sanitized package (preset asan: clang's static ASan runtime in the executable) refuses a plug-in that
# gcc linked against its own libasan ("incompatible ASan runtimes").
for lang in C CXX; do
  compiler=$(sed -n "s/^CMAKE_${lang}_COMPILER:[A-Z]*=//p" "$build/CMakeCache.txt")
  [ -n "$compiler" ] && cfg+=(-DCMAKE_${lang}_COMPILER="$compiler")
done
[ -n "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ] && cfg+=(-DCMAKE_CXX_COMPILER_LAUNCHER="$CMAKE_CXX_COMPILER_LAUNCHER")
run_logged "configure plug-in" "$tmp/p1.log" cmake -S "$src/examples/controllers" -B "$tmp/plugin" "${cfg[@]}" &&
  run_logged "build plug-in" "$tmp/p2.log" cmake --build "$tmp/plugin"
run_logged "configure consumer" "$tmp/c1.log" cmake -S "$src/examples/consumer" -B "$tmp/consumer" "${cfg[@]}" &&
  run_logged "build consumer" "$tmp/c2.log" cmake --build "$tmp/consumer" -j2
lib=$tmp/plugin/libproportional_follower.so

# From a folder that is neither the source nor the build tree.
mkdir -p "$tmp/cwd" && cd "$tmp/cwd" || exit 1
run_logged "installed formsim run (default world)" "$tmp/default.log" "$prefix/bin/formsim" run --out default --progress off
grep -q "^\[info\] $share/worlds/paper_three_robots.yaml: complete" "$tmp/default.log"; ok=$?
check "the default world is the installed one ($(tail -1 "$tmp/default.log"))" $ok
[ "$(summary default/summary.json 's["status"]')" = complete ]; check "default run complete" $?
# formsim view from the prefix: its page parts (formsim's and uPlot's) are installed with it.
for f in page.html viewer.js viewer.css uPlot.iife.min.js uPlot.min.css uPlot.LICENSE; do
  [ -s "$share/viewer/$f" ]; ok=$?; check "installed share/formsim/viewer/$f" $ok
done
run_logged "installed formsim view" "$tmp/view.log" "$prefix/bin/formsim" view default
[ -s default/view.html ] && grep -q "window.formsimViewData" default/view.html; ok=$?; check "the installed formsim view wrote default/view.html" $ok

# The example plug-in on the paper's world (Bullet, EKF on the estimated poses), through `formsim run`.
plugin_world "$share/worlds/paper_three_robots.yaml" "$share/models" "$lib" "{k_arc: 1.0}" "$tmp/plugin_world.yaml"
run_logged "formsim run with the plug-in" "$tmp/plugin_run.log" "$prefix/bin/formsim" run "$tmp/plugin_world.yaml" --out plugin_run --progress off
# Convergence bounds [m, m, s, m]. Measured (45 s, seed 1, slip-aware EKF): the plug-in's edges end at 1.2 /
# 0.6 mm, RMS over the last 10 s 1.5 / 1.3 mm, settle (|e| < 1 cm for good) at 3.4 / 3.8 s, y_e RMS <= 2.0 mm;
# the consumer's end at 1.1 / 0.6 mm (before the examples' sign fix: 0.6 / 0.3 mm, 1.5 / 1.2 mm, 8.5 / 8.0 s,
# y_e RMS <= 2.0 mm). Bounds: about 3x the worst.
kMaxFinalFormationErrorM=0.005; kMaxRmsLast10sM=0.005; kMaxSettleS=15; kMaxYeRmsM=0.01
if [ -f plugin_run/summary.json ]; then
  summary plugin_run/summary.json '"plug-in: " + " ".join("%s-%s final %.4f rms %.4f settle %s" % (e["i"], e["j"], e["formation_error_m"]["final"], e["formation_error_m"]["rms_last_10s"], e["formation_error_m"]["settle_time_s"]) for e in s["edges"]) + " | y_e rms " + " ".join("%.4f" % r["y_e_m"]["rms_last_10s"] for r in s["robots"])'
  /usr/bin/python3 - plugin_run/summary.json "$kMaxFinalFormationErrorM" "$kMaxRmsLast10sM" "$kMaxSettleS" "$kMaxYeRmsM" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); fin, rms, settle, ye = map(float, sys.argv[2:])
assert s["status"] == "complete", s["status"]
for e in s["edges"]:
    f = e["formation_error_m"]
    assert abs(f["final"]) < fin and f["rms_last_10s"] < rms, e
    assert f["settle_time_s"] is not None and f["settle_time_s"] < settle, e
for r in s["robots"]:
    assert r["y_e_m"]["rms_last_10s"] < ye and not r["tipped"], r
PY
  ok=$?; check "the plug-in converges on the paper's world" $ok
else check "plug-in summary.json written" 1; fi

# The consumer: its own controller through the ControllerFactory constructor, the installed default world.
run_logged "consumer" "$tmp/consumer.log" "$tmp/consumer/formsim_consumer"
cat "$tmp/consumer.log"
grep -q "^t =  45.0 s  formation errors" "$tmp/consumer.log"; ok=$?; check "the consumer printed errors to t = 45 s" $ok
! grep -q "^\[" "$tmp/consumer.log"; ok=$?; check "formsim's logger silenced by the consumer (no [level] lines)" $ok
if [ -f consumer_run/summary.json ]; then
  /usr/bin/python3 - consumer_run/summary.json "$kMaxFinalFormationErrorM" "$kMaxRmsLast10sM" "$kMaxSettleS" "$kMaxYeRmsM" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); fin, rms, settle, ye = map(float, sys.argv[2:])
assert s["status"] == "complete" and s["controller"]["type"] == "arc_consensus", (s["status"], s["controller"])
for r in s["robots"]:
    assert r["y_e_m"]["rms_last_10s"] < ye and not r["tipped"], r
for e in s["edges"]:
    f = e["formation_error_m"]
    assert abs(f["final"]) < fin and f["rms_last_10s"] < rms and f["settle_time_s"] is not None and f["settle_time_s"] < settle, e
PY
  ok=$?; check "the consumer's controller converges" $ok
else check "consumer summary.json written" 1; fi

finish package_test
