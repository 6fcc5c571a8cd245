#!/usr/bin/env bash
# `formsim sweep` and `formsim report` agree on every run's state (sweeps/README.md, "Run states"), with
# crashed, failed, killed and interrupted runs; resume and the report re-validate what they keep; the
# manifest is checked; the report never ends in a traceback; a result the sweep cannot record stops the
# pool with no child left running (issue 24). Runs: the paper's three robots on the kinematic plant for
# 1.5 s with the faulty plug-in (tests/data/plugins/faulty_controller.hpp): fault 0 behaves (complete),
# 6 returns NaN (exit 1), 15 aborts (exit 134, run.json left "running"), 16 takes 3 s (to kill or stop).
# Usage: sweep_states_test.sh FORMSIM SOURCE_DIR FAULTY_PLUGIN
set -u
KEEP_TMP=${KEEP_TMP:-}
bin=$1; src=$2; plugin=$3
tmp=$(mktemp -d); [ -n "$KEEP_TMP" ] || trap 'rm -rf "$tmp"' EXIT
. "$src/tests/integration/checks.sh"
cat > "$tmp/world.yaml" <<YAML
name: states
seed: 1
duration: 1.5
plant: unicycle
estimator: ground_truth
physics: {dt: 0.004166666666666667}
formation:
  center: [0.0, 0.0]
  omega_r: 1.5
  base_radius: 1.0
  virtual_vehicle: path_following
  edges:
    - {i: r1, j: r2, separation: 0.5235987755982988, weight: 100}
    - {i: r2, j: r3, separation: 0.5235987755982988, weight: 100}
controller: {type: plugin, period: 0.15, library: $plugin, params: {fault: 0, robot: 1, step: 2}}
robots:
  - {name: r1, urdf: $src/models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 0.15, distance: 2.4, heading_error: -0.35}}
  - {name: r2, urdf: $src/models/formsim_diffbot.urdf, path_radius: 1.0, start: {angle: 0.0, distance: 0.6, heading_error: 0.30}}
  - {name: r3, urdf: $src/models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: -1.0, distance: 1.6, heading_error: -0.25}}
YAML
sweep() {  # sweep NAME FAULTS: a sweep file over the faults x seeds 1, 2
  cat > "$tmp/$1.yaml" <<YAML
name: $1
base: $tmp/world.yaml
axes:
  controller.params.fault: [$2]
  seed: {range: [1, 2]}
YAML
}
# The states in report/runs.csv, sorted and counted: "2 complete 4 failed".
states() { /usr/bin/python3 -c '
import csv, sys, collections
c = collections.Counter(r["status"] for r in csv.DictReader(open(sys.argv[1])))
print(" ".join("%d %s" % (n, s) for s, n in sorted(c.items())))' "$1/report/runs.csv"; }
column() { /usr/bin/python3 -c '
import csv, sys
print(" ".join(sorted(r[sys.argv[2]] for r in csv.DictReader(open(sys.argv[1])) if r["status"] == sys.argv[3])))' \
  "$1/report/runs.csv" "$2" "$3"; }
ids_with() { /usr/bin/python3 -c '
import csv, sys
print(" ".join(r["id"] for r in csv.DictReader(open(sys.argv[1])) if r["status"] == sys.argv[2]))' "$1/report/runs.csv" "$2"; }
no_traceback() { ! grep -q Traceback "$tmp/err"; }

# Complete, failed (NaN: exit 1) and crashed (abort: exit 134, run.json "running") runs.
sweep mixed "0, 6, 15"
d=$tmp/mixed
expect_exit "a sweep with failed and crashed runs exits 1" 1 "$bin" sweep "$tmp/mixed.yaml" --out "$d" --jobs 2 --progress off
grep -q "sweep: 2 complete (.*), 4 failed, 0 interrupted, 0 damaged, 0 not run" "$tmp/err"; check "the sweep's count: $(grep 'sweep: [0-9]* complete' "$tmp/err")" $?
expect_exit "report" 0 "$bin" report "$d" --no-plots
[ "$(states "$d")" = "2 complete 4 failed" ]; check "the report agrees: $(states "$d") (was: 2 failed, 4 running)" $?
[ "$(column "$d" exit_code failed)" = "1 1 134 134" ]; check "exit codes of the failed: $(column "$d" exit_code failed)" $?
/usr/bin/python3 -c '
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["status"] == "failed"]
assert all(r["message"] for r in rows), rows
assert sum("controller failure: robot \x27r2\x27 at control step 2" in r["message"] for r in rows) == 2, rows
' "$d/report/runs.csv"; check "every failed run has its message" $?
grep -q "^Sweep file .*, 6 runs: 2 complete, 4 failed\.$" "$d/report/report.md"; check "report.md counts the same" $?

# Resume and the report re-validate a kept run: a garbage summary.json and a deleted trace.csv are damaged.
read -r c1 c2 <<< "$(ids_with "$d" complete)"
echo '{"status": "complete", "robots": [' > "$d/runs/$c1/summary.json"
rm "$d/runs/$c2/trace.csv"
expect_exit "report on damaged runs" 0 "$bin" report "$d" --no-plots
[ "$(states "$d")" = "2 damaged 4 failed" ]; check "damaged runs are reported as such: $(states "$d")" $?
grep -q "| $c1 | damaged | 0 | summary.json does not parse" "$d/report/report.md"; check "the garbage summary is named" $?
grep -q "| $c2 | damaged | 0 | trace.csv is missing |" "$d/report/report.md"; check "the missing trace is named" $?
expect_exit "resume reruns the damaged runs" 1 "$bin" sweep "$tmp/mixed.yaml" --out "$d" --jobs 2 --progress off
grep -q "run $c1 is damaged (summary.json does not parse" "$tmp/err"; check "resume says the run is damaged" $?
grep -q "0 complete already (kept), 6 to run" "$tmp/err"; check "nothing damaged is kept: $(grep 'complete already' "$tmp/err")" $?
expect_exit "report after the resume" 0 "$bin" report "$d" --no-plots
[ "$(states "$d")" = "2 complete 4 failed" ]; check "complete again: $(states "$d")" $?

# The report never ends in a traceback: metrics near the largest double, a section of the wrong shape, a
# folder it cannot write.
read -r c1 c2 <<< "$(ids_with "$d" complete)"
for c in $c1 $c2; do
  /usr/bin/python3 - "$d/runs/$c/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["robots"][0]["slip_rms"] = 1e300
s["sim_time_s"] = -1e308
json.dump(s, open(sys.argv[1], "w"))
PY
done
expect_exit "metrics of 1e300" 0 "$bin" report "$d" --no-plots
no_traceback; check "no traceback on 1e300" $?
grep -q "robot.r1.slip_rms" "$d/report/cells.csv"; check "the metric is summarized" $?
expect_exit "metrics of 1e300, plotted" 0 "$bin" report "$d" --metric robot.r1.slip_rms
no_traceback; check "no traceback when plotting 1e300" $?
cp "$d/runs/$c1/summary.json" "$tmp/keep.json"
/usr/bin/python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); s["controller"]=5; json.dump(s, open(sys.argv[1],"w"))' "$d/runs/$c1/summary.json"
/usr/bin/python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); s["edges"]=[1, 2]; json.dump(s, open(sys.argv[1],"w"))' "$d/runs/$c2/summary.json"
expect_exit "sections of the wrong type" 0 "$bin" report "$d" --no-plots
no_traceback; check "no traceback on wrong-typed sections" $?
[ "$(states "$d")" = "2 damaged 4 failed" ]; check "wrong-typed sections are damaged runs: $(states "$d")" $?
grep -q "summary.json's 'controller' is not an object" "$d/report/report.md"; check "the wrong section is named" $?
expect_exit "sweep --dry-run agrees" 0 "$bin" sweep "$tmp/mixed.yaml" --out "$d" --dry-run
grep -q -- "--dry-run: 6 runs would run" "$tmp/err"; check "the sweep would rerun the damaged ones: $(grep dry-run "$tmp/err")" $?
rm -rf "$d/report" && echo "not a folder" > "$d/report"
expect_exit "an unwritable report folder" 1 "$bin" report "$d" --no-plots
no_traceback; check "no traceback on an unwritable folder" $?
grep -q "sweep_report: error: cannot write" "$tmp/err"; check "it says it cannot write: $(tail -c 200 "$tmp/err")" $?
rm -f "$d/report"

# The manifest is checked: a duplicated line and a deleted line are refused with their place.
cp "$d/jobs.jsonl" "$tmp/jobs.keep"
sed -n 2p "$tmp/jobs.keep" >> "$d/jobs.jsonl"
expect_exit "a duplicated manifest line" 2 "$bin" report "$d" --no-plots
grep -q "jobs.jsonl:7:1: error: run id [0-9a-f]* is listed twice (first at line 2)" "$tmp/err"; check "the duplicate is named: $(tail -c 200 "$tmp/err")" $?
sed 3d "$tmp/jobs.keep" > "$d/jobs.jsonl"
expect_exit "a deleted manifest line" 2 "$bin" report "$d" --no-plots
grep -q "sweep.json says 6 runs; the manifest lists 5 (index 2 missing)" "$tmp/err"; check "the missing line is named: $(tail -c 200 "$tmp/err")" $?
expect_exit "the report script alone says the same" 2 /usr/bin/python3 "$src/tools/sweep_report.py" "$d"
grep -q "sweep.json says 6 runs; the manifest lists 5 (index 2 missing)" "$tmp/err"; check "sweep_report.py: $(tail -c 200 "$tmp/err")" $?
cp "$tmp/jobs.keep" "$d/jobs.jsonl"

# A sweep refused at validation leaves no folder behind (its expanded worlds were left in a new folder).
cat > "$tmp/refused.yaml" <<YAML
name: refused
base: $tmp/world.yaml
axes:
  comms.loss: [0, 1.5]
YAML
expect_exit "a sweep with a value the schema refuses" 2 "$bin" sweep "$tmp/refused.yaml" --out "$tmp/refused"
[ ! -e "$tmp/refused" ]; check "no folder left by the refused sweep" $?

children() { pgrep -f "$1/worlds/" || true; }
wait_children() {  # wait_children DIR N: until N children run
  for _ in $(seq 300); do [ "$(children "$1" | wc -l)" -ge "$2" ] && return 0; sleep 0.05; done; return 1
}
# Killed and interrupted runs: one child SIGKILLed (failed, "killed by signal 9"), then the sweep stopped
# with SIGTERM (the running one interrupted).
sweep slow "16"
k=$tmp/slow
"$bin" sweep "$tmp/slow.yaml" --out "$k" --jobs 2 --progress off >"$tmp/out" 2>"$tmp/err" &
sw=$!
wait_children "$k" 2; check "two slow runs start" $?
victim=$(children "$k" | head -n 1)
kill -KILL "$victim"
wait "$sw"; rc=$?
[ "$rc" = 1 ]; check "a sweep with a killed run exits 1 (got $rc)" $?
grep -q "sweep: 1 complete (.*), 1 failed, 0 interrupted, 0 damaged, 0 not run" "$tmp/err"; check "the sweep counts the killed run as failed: $(grep 'sweep: [0-9]* complete' "$tmp/err")" $?
expect_exit "report on a killed run" 0 "$bin" report "$k" --no-plots
[ "$(states "$k")" = "1 complete 1 failed" ]; check "the report agrees: $(states "$k")" $?
grep -q "| failed | 137 | killed by signal 9 (Killed) |" "$k/report/report.md"; check "killed by signal 9, exit 137: $(grep '| failed' "$k/report/report.md")" $?
rm -rf "$k"
"$bin" sweep "$tmp/slow.yaml" --out "$k" --jobs 2 --progress off >"$tmp/out" 2>"$tmp/err" &
sw=$!
wait_children "$k" 2; check "two slow runs start again" $?
kill -TERM "$sw"
wait "$sw"; rc=$?
[ "$rc" = 143 ]; check "a stopped sweep exits 143 (got $rc)" $?
grep -q "sweep: 0 complete (.*), 0 failed, 2 interrupted, 0 damaged, 0 not run" "$tmp/err"; check "the sweep counts them interrupted: $(grep 'sweep: [0-9]* complete' "$tmp/err")" $?
expect_exit "report on interrupted runs" 0 "$bin" report "$k" --no-plots
[ "$(states "$k")" = "2 interrupted" ]; check "the report agrees: $(states "$k")" $?

# A result the sweep cannot record (exits/ gone: a file in its place) stops the pool: every child stopped
# and waited for, none orphaned; the stopped runs are interrupted and run again later.
rm -rf "$k"
sweep slow3 "16, 0"
"$bin" sweep "$tmp/slow3.yaml" --out "$k" --jobs 3 --progress off >"$tmp/out" 2>"$tmp/err" &
sw=$!
# The two slow runs (300 ms a control step) are what is running when exits/ goes; the quick ones (about 50 ms)
# may have come and gone already: waiting to see three at once lost that race when runs got faster.
wait_children "$k" 2; check "the slow runs start" $?
rm -rf "$k/exits" && echo "not a folder" > "$k/exits"
wait "$sw"; rc=$?
[ "$rc" = 1 ]; check "a sweep that cannot record a result exits 1 (got $rc)" $?
grep -q "sweep stopped: .*every running run was stopped" "$tmp/err"; check "it says so: $(grep -i 'stopped' "$tmp/err" | tail -c 300)" $?
[ -z "$(children "$k")" ]; check "no child left running" $?
/usr/bin/python3 - "$k" <<'PY'
import json, os, sys
d = sys.argv[1]
paths = [os.path.join(d, json.loads(l)["out"], "run.json") for l in open(os.path.join(d, "jobs.jsonl"))]
st = [json.load(open(p))["status"] for p in paths if os.path.exists(p)]  # the 4th run never started
assert "running" not in st, st
assert st.count("interrupted") >= 1, st
PY
check "no run.json left running; the stopped ones interrupted" $?

finish sweep_states_test
