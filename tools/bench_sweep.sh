#!/usr/bin/env bash
# Sweep speed (issue 12): the same N paper-world runs (seeds 1..N) as a local sweep with --jobs 2 and with
# --jobs 1, in one benchmark run, and the per-run overhead of the sweep machinery (expansion and
# validation, bookkeeping between runs, the report) against the runs' own time.
# Usage: tools/bench_sweep.sh [FORMSIM_BINARY] [N]     (default build/src/apps/formsim, 40)
set -eu
bin=${1:-build/src/apps/formsim}
n=${2:-40}
here=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/bench.yaml" <<EOF
name: bench_paper_seeds
base: $here/worlds/paper_three_robots.yaml
axes:
  seed: {range: [1, $n]}
EOF
now() { date +%s.%N; }
echo "load before: $(uptime)"
t0=$(now); "$bin" sweep "$tmp/bench.yaml" --out "$tmp/j2" --jobs 2 --progress off 2>"$tmp/j2.log"; t1=$(now)
echo "load between: $(uptime)"
"$bin" sweep "$tmp/bench.yaml" --out "$tmp/j1" --jobs 1 --progress off 2>"$tmp/j1.log"; t2=$(now)
# A rerun with every run complete: expansion, validation and the run-state checks only.
"$bin" sweep "$tmp/bench.yaml" --out "$tmp/j1" --jobs 1 --progress off 2>"$tmp/again.log"; t3=$(now)
"$bin" report "$tmp/j1" 2>"$tmp/report.log"; t4=$(now)
echo "load after: $(uptime)"
/usr/bin/python3 - "$tmp" "$n" "$t0" "$t1" "$t2" "$t3" "$t4" <<'PY'
import glob, json, sys
tmp, n = sys.argv[1], int(sys.argv[2])
t0, t1, t2, t3, t4 = map(float, sys.argv[3:])
def runs_wall(d):
    return sum(json.load(open(f))["wall_time_s"] for f in glob.glob(d + "/exits/*.json"))
def cpu_wall(d):  # formsim run's own wall time of the simulation (run.json), without process start-up
    return sum(json.load(open(f))["wall_time_s"] for f in glob.glob(d + "/runs/*/run.json"))
j2, j1 = t1 - t0, t2 - t1
child1 = runs_wall(tmp + "/j1")
print("runs: %d paper-world runs (45 s simulated each)" % n)
print("--jobs 2: %.1f s   --jobs 1: %.1f s   speed-up (jobs 1 / jobs 2): %.2fx" % (j2, j1, j1 / j2))
print("--jobs 1: sum of child wall times %.1f s (formsim run's own simulation wall %.1f s)" % (child1, cpu_wall(tmp + "/j1")))
book = j1 - child1
print("machinery, --jobs 1: sweep wall - children's wall = %.2f s = %.3f s per run = %.2f %% of the runs' time" % (book, book / n, 100 * book / child1))
print("expansion + validation + state checks (rerun, nothing to run): %.2f s = %.2f %% of the runs' time" % (t3 - t2, 100 * (t3 - t2) / child1))
print("report (CSV + plots): %.2f s = %.2f %% of the runs' time" % (t4 - t3, 100 * (t4 - t3) / child1))
print("total machinery share: %.2f %%" % (100 * (book + (t3 - t2) + (t4 - t3)) / child1))
PY
