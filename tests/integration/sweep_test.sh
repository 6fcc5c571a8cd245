#!/usr/bin/env bash
# formsim sweep and formsim report as a user drives them: the local pool (expansion, resume, a changed sweep
# file, a failed run, SIGTERM), bad sweep files, the report (same bytes on rerun), and GNU parallel on the
# emitted job file giving the same report as the local pool.
# Usage: sweep_test.sh FORMSIM_BINARY SOURCE_DIR
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
. "$src/tests/integration/checks.sh"
status_of() { /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["status"])' "$1"; }
count_status() {  # count_status DIR STATUS: runs of the manifest whose run.json has that status
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, os, sys
d, want = sys.argv[1], sys.argv[2]
n = 0
for line in open(os.path.join(d, "jobs.jsonl")):
    j = json.loads(line)
    try:
        s = json.load(open(os.path.join(d, j["out"], "run.json")))["status"]
    except OSError:
        s = "missing"
    n += s == want
print(n)
PY
}
sweeps=$src/tests/data/sweeps
cp "$sweeps/small.yaml" "$tmp/small.yaml"
sed -i "s|^base: .*|base: $src/worlds/paper_three_robots.yaml|" "$tmp/small.yaml"

# Bad sweep files: exit 2, the place named, nothing run.
expect_exit "bad axis key" 2 "$bin" sweep "$sweeps/bad_axis.yaml" --out "$tmp/bad"
grep -q "bad_axis.yaml:4:3: error: 'comms..loss' is not a dotted world key" "$tmp/err"; check "bad key named with line:col" $?
grep -q "bad_axis.yaml:6:28: error: zip group 0: 'comms.latency' has 1 values" "$tmp/err"; check "zip length mismatch named" $?
expect_exit "value the schema refuses" 2 "$bin" sweep "$sweeps/bad_value.yaml" --out "$tmp/badv"
grep -q "bad_value.yaml:6:21: error: run [0-9a-f]\{12\} (index [23]), comms.loss = 1.5" "$tmp/err"; check "refused value names file:line:col, run id, axis: $(head -c 300 "$tmp/err")" $?
[ "$(grep -c 'comms.loss = 1.5' "$tmp/err")" -eq 2 ]; check "both refused runs listed" $?
[ ! -e "$tmp/badv/jobs.jsonl" ] && [ ! -e "$tmp/badv/runs" ]; check "nothing ran for a refused sweep" $?

# A bad expect: (an unknown statistic) is refused with its place before anything runs.
printf 'base: %s\naxes:\n  seed: [1, 2]\nexpect:\n  formation_rms_max: {p90: 0.01}\n' "$src/worlds/paper_three_robots.yaml" >"$tmp/bad_expect.yaml"
expect_exit "bad expect: statistic" 2 "$bin" sweep "$tmp/bad_expect.yaml" --out "$tmp/bade"
grep -q "bad_expect.yaml:5:23: error: unknown statistic 'p90'" "$tmp/err"; check "bad expect: statistic named with line:col" $?
[ ! -e "$tmp/bade/jobs.jsonl" ]; check "nothing prepared for a bad expect:" $?

# The shipped studies expand and validate (run counts as documented in their files and docs/sweeps.md).
for s in loss_latency:150 controllers:160 paper_seeds:20 world_seeds:180 path_seeds:100 safety_controllers:150 obstacle_seeds:160; do
  expect_exit "shipped sweep ${s%%:*} validates" 0 "$bin" sweep "$src/sweeps/${s%%:*}.yaml" --out "$tmp/dry_${s%%:*}" --dry-run
  [ "$(wc -l <"$tmp/dry_${s%%:*}/jobs.jsonl")" -eq "${s##*:}" ]; check "${s%%:*}: ${s##*:} runs" $?
done

# The local pool: 6 runs, all complete (each exits 3: 4 s do not satisfy the world's expect:).
expect_exit "sweep --jobs 2" 0 "$bin" sweep "$tmp/small.yaml" --out "$tmp/a" --jobs 2 --progress lines
[ "$(wc -l <"$tmp/a/jobs.jsonl")" -eq 6 ]; check "6 manifest lines" $?
[ "$(ls "$tmp/a/worlds" | wc -l)" -eq 6 ]; check "6 expanded worlds" $?
[ "$(count_status "$tmp/a" complete)" -eq 6 ]; check "6 runs complete" $?
grep -q '"exit_code": 3' "$tmp/a/exits/$(head -1 "$tmp/a/jobs.jsonl" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])').json"
check "exits/<id>.json records exit code 3" $?
grep -q "sweep: 6/6 runs, 0 failed" "$tmp/err"; check "progress line with failures: $(grep 'sweep:' "$tmp/err" | tail -2)" $?

# Resume: nothing to do; then one interrupted run is the only one rerun.
expect_exit "rerun" 0 "$bin" sweep "$tmp/small.yaml" --out "$tmp/a" --jobs 2
grep -q "6 complete already (kept), 0 to run" "$tmp/err"; check "rerun keeps every complete run" $?
first=$(head -1 "$tmp/a/jobs.jsonl" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
sed -i 's/"status": "complete"/"status": "interrupted"/' "$tmp/a/runs/$first/run.json"
expect_exit "resume after an interruption" 0 "$bin" sweep "$tmp/small.yaml" --out "$tmp/a" --jobs 2
grep -q "5 complete already (kept), 1 to run" "$tmp/err"; check "only the interrupted run reruns" $?
[ "$(status_of "$tmp/a/runs/$first/run.json")" = complete ]; check "the interrupted run is complete now" $?

# A changed sweep file: a new loss value adds 3 runs, the 6 others are kept.
sed -i 's/comms.loss: \[0, 0.3\]/comms.loss: [0, 0.1, 0.3]/' "$tmp/small.yaml"
expect_exit "changed sweep" 0 "$bin" sweep "$tmp/small.yaml" --out "$tmp/a" --jobs 2
grep -q "9 runs, 6 complete already (kept), 3 to run" "$tmp/err"; check "changed sweep keeps unchanged runs" $?

# A failed run (its output folder cannot be created) is recorded and does not stop the others.
cp -r "$tmp/a" "$tmp/f"
victim=$(sed -n 2p "$tmp/f/jobs.jsonl" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
rm -rf "$tmp/f/runs/$victim" "$tmp/f/runs/$first"
mkdir -p "$tmp/f/runs"; echo "not a folder" >"$tmp/f/runs/$victim"
expect_exit "one run fails" 1 "$bin" sweep "$tmp/small.yaml" --out "$tmp/f" --jobs 2
grep -q "run $victim failed (exit" "$tmp/err"; check "the failure is logged with its exit code" $?
[ "$(status_of "$tmp/f/runs/$first/run.json")" = complete ]; check "the other run still ran" $?

# SIGTERM stops the sweep: children terminated, nothing running or half-written left looking complete.
sed 's/duration: 4.0/duration: 3000.0/' "$tmp/small.yaml" >"$tmp/long.yaml"
"$bin" sweep "$tmp/long.yaml" --out "$tmp/t" --jobs 2 >"$tmp/out" 2>"$tmp/err" &
pid=$!
for _ in $(seq 1 100); do [ "$(ls "$tmp/t/runs" 2>/dev/null | wc -l)" -ge 2 ] && break; sleep 0.1; done
sleep 1
kill -TERM "$pid"
wait "$pid"; rc=$?
[ "$rc" -eq 143 ]; check "SIGTERM exits 143 (got $rc)" $?
[ "$(count_status "$tmp/t" running)" -eq 0 ]; check "no run left 'running'" $?
[ "$(count_status "$tmp/t" interrupted)" -ge 1 ]; check "the running ones say interrupted" $?
[ "$(count_status "$tmp/t" complete)" -eq 0 ]; check "no 3000 s run completed in ~1 s" $?
[ -z "$(find "$tmp/t/runs" -name trace.csv)" ]; check "no trace.csv without .partial" $?
pgrep -f "$tmp/t/worlds" >/dev/null; [ $? -ne 0 ]; check "no child left running" $?

# The report: the tables and plots, the same bytes on a rerun.
expect_exit "report" 0 "$bin" report "$tmp/a"
for f in runs.csv cells.csv report.md; do [ -s "$tmp/a/report/$f" ]; check "report/$f written" $?; done
[ "$(wc -l <"$tmp/a/report/runs.csv")" -eq 10 ]; check "runs.csv: header + 9 runs" $?
head -1 "$tmp/a/report/runs.csv" | grep -q "^index,id,cell,duration,comms.loss,seed,status,exit_code,message,run_seed,formation_rms_max,"
check "runs.csv columns: $(head -1 "$tmp/a/report/runs.csv" | cut -c1-120)" $?
/usr/bin/python3 - "$tmp/a/report/cells.csv" <<'PY'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["metric"] == "formation_rms_max"]
assert len(rows) == 3, len(rows)                     # 3 loss values, seeds pooled
for r in rows:
    assert r["n"] == "3" and r["runs"] == "3", r
    lo, mean, hi = float(r["ci95_low"]), float(r["mean"]), float(r["ci95_high"])
    assert float(r["min"]) <= mean <= float(r["max"]) and lo < mean < hi, r
PY
check "cells.csv: 3 cells of 3 seeds with mean inside its CI" $?
ls "$tmp/a/report/plots/"*.png >/dev/null 2>&1; check "plots written" $?
grep -q "plots/formation_rms_max_vs_comms_loss.png" "$tmp/a/report/report.md"; check "report.md links the plot" $?
mkdir "$tmp/before"; cp -r "$tmp/a/report" "$tmp/before/"
expect_exit "report again" 0 "$bin" report "$tmp/a"
diff -r "$tmp/before/report" "$tmp/a/report" >/dev/null; check "report rerun gives the same bytes" $?
expect_exit "report of a folder that is not a sweep" 2 "$bin" report "$tmp"

# GNU parallel on the emitted job file: the same results as the local pool.
if command -v parallel >/dev/null; then
  expect_exit "emit parallel" 0 "$bin" sweep "$tmp/small.yaml" --out "$tmp/p" --emit parallel
  [ "$(wc -l <"$tmp/p/parallel/jobs.txt")" -eq 9 ]; check "9 jobs emitted" $?
  expect_exit "GNU parallel runs the jobs" 0 bash "$tmp/p/parallel/run.sh" -j 2
  [ "$(count_status "$tmp/p" complete)" -eq 9 ]; check "parallel: 9 runs complete" $?
  [ "$(tail -n +2 "$tmp/p/parallel/joblog" | awk '$7 != 0' | wc -l)" -eq 0 ]; check "joblog: every job exit 0" $?
  expect_exit "parallel resume skips done jobs" 0 bash "$tmp/p/parallel/run.sh" -j 2
  [ "$(tail -n +2 "$tmp/p/parallel/joblog" | wc -l)" -eq 9 ]; check "joblog still 9 jobs after resume" $?
  expect_exit "report of the parallel run" 0 "$bin" report "$tmp/p" --no-plots
  cmp -s "$tmp/a/report/cells.csv" "$tmp/p/report/cells.csv"; check "cells.csv equal: local pool vs GNU parallel" $?
  cut_timing() { /usr/bin/python3 -c 'import csv,sys; r=list(csv.reader(open(sys.argv[1]))); k=[i for i,h in enumerate(r[0]) if h not in ("wall_time_s","real_time_factor","time_per_step_us","exit_code","message")]; [print(",".join(x[i] for i in k)) for x in r]' "$1"; }
  [ "$(cut_timing "$tmp/a/report/runs.csv")" = "$(cut_timing "$tmp/p/report/runs.csv")" ]; check "runs.csv equal but for timing" $?
else
  echo "FAIL: GNU parallel is not installed (tools/install-deps.sh installs it)"; fail=$((fail + 1))
fi

finish sweep_test
