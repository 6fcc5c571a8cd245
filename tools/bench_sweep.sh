#!/usr/bin/env bash
# Sweep speed (issue 12), all in one benchmark run:
#  - the same N paper-world runs (seeds 1..N) as a local sweep with --jobs 2 and with --jobs 1;
#  - the machine's own ceiling for two processes: one formsim run alone, then two copies at once (the
#    same workload, so the ratio is the most any pool could gain here: caches, memory bandwidth and the
#    host's scheduling of the two vCPUs are shared);
#  - each run's mean wall time in the two sweeps (what sharing the machine costs each run);
#  - the sweep machinery's overhead against the runs' own time: bookkeeping between runs, expansion and
#    validation (a rerun with every run complete), and the report, split into its fixed cost (Python,
#    numpy, scipy, matplotlib start-up and the plots) and its cost per run (reports over 10 and N runs).
# Usage: tools/bench_sweep.sh [FORMSIM_BINARY] [N]     (default build/src/apps/formsim, 40; N > 10)
set -eu
bin=${1:-build/src/apps/formsim}
n=${2:-40}
here=$(cd "$(dirname "$0")/.." && pwd)
world="$here/worlds/paper_three_robots.yaml"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
sweep_file() {  # sweep_file PATH SEEDS
  printf 'name: bench_paper_seeds\nbase: %s\naxes:\n  seed: {range: [1, %s]}\n' "$world" "$2" >"$1"
}
sweep_file "$tmp/bench.yaml" "$n"
sweep_file "$tmp/bench10.yaml" 10
now() { date +%s.%N; }
one_run() { "$bin" run "$world" --seed 1 --out "$tmp/ceil_$1" --progress off >/dev/null 2>&1 || [ $? -eq 3 ]; }
echo "load before: $(uptime)"
c0=$(now); one_run a; c1=$(now); one_run b & one_run c; wait; c2=$(now)
t0=$(now); "$bin" sweep "$tmp/bench.yaml" --out "$tmp/j2" --jobs 2 --progress off 2>"$tmp/j2.log"; t1=$(now)
echo "load between: $(uptime)"
"$bin" sweep "$tmp/bench.yaml" --out "$tmp/j1" --jobs 1 --progress off 2>"$tmp/j1.log"; t2=$(now)
# A rerun with every run complete: expansion, validation and the run-state checks only.
"$bin" sweep "$tmp/bench.yaml" --out "$tmp/j1" --jobs 1 --progress off 2>"$tmp/again.log"; t3=$(now)
"$bin" report "$tmp/j1" 2>"$tmp/report.log"; t4=$(now)
# The same folder narrowed to seeds 1..10 (the runs are kept: their worlds are unchanged), reported again.
cp -r "$tmp/j1" "$tmp/j10"
"$bin" sweep "$tmp/bench10.yaml" --out "$tmp/j10" --jobs 1 --progress off 2>"$tmp/j10.log"
t5=$(now); "$bin" report "$tmp/j10" 2>>"$tmp/report.log"; t6=$(now)
echo "load after: $(uptime)"
/usr/bin/python3 - "$tmp" "$n" "$c0" "$c1" "$c2" "$t0" "$t1" "$t2" "$t3" "$t4" "$t5" "$t6" <<'PY'
import glob, json, statistics, sys
tmp, n = sys.argv[1], int(sys.argv[2])
c0, c1, c2, t0, t1, t2, t3, t4, t5, t6 = map(float, sys.argv[3:])
def child_walls(d):
    return [json.load(open(f))["wall_time_s"] for f in glob.glob(d + "/exits/*.json")]
def sim_wall(d):  # formsim run's own wall time of the simulation (run.json), without process start-up
    return sum(json.load(open(f))["wall_time_s"] for f in glob.glob(d + "/runs/*/run.json"))
j2, j1 = t1 - t0, t2 - t1
w1, w2 = child_walls(tmp + "/j1"), child_walls(tmp + "/j2")
child1 = sum(w1)
print("runs: %d paper-world runs (45 s simulated each)" % n)
print("machine ceiling, the same run alone and two at once: %.2f s, %.2f s: two processes gain at most %.2fx"
      % (c1 - c0, c2 - c1, 2 * (c1 - c0) / (c2 - c1)))
print("--jobs 2: %.1f s   --jobs 1: %.1f s   speed-up (jobs 1 / jobs 2): %.2fx" % (j2, j1, j1 / j2))
print("each run's mean wall: %.3f s at --jobs 1, %.3f s at --jobs 2 (x%.3f from sharing the machine)"
      % (statistics.mean(w1), statistics.mean(w2), statistics.mean(w2) / statistics.mean(w1)))
print("--jobs 1: sum of child wall times %.1f s (formsim run's own simulation wall %.1f s)" % (child1, sim_wall(tmp + "/j1")))
book = j1 - child1
print("bookkeeping, --jobs 1: sweep wall - children's wall = %.2f s = %.4f s per run = %.2f %% of the runs' time" % (book, book / n, 100 * book / child1))
exp = t3 - t2
print("expansion + validation + state checks (rerun, nothing to run): %.2f s = %.2f %% of the runs' time" % (exp, 100 * exp / child1))
rep_n, rep_10 = t4 - t3, t6 - t5
per_run = (rep_n - rep_10) / (n - 10)
fixed = rep_10 - 10 * per_run
print("report (CSV + plots): %.2f s over %d runs, %.2f s over 10: %.4f s per run + %.2f s fixed" % (rep_n, n, rep_10, per_run, fixed))
run_mean = child1 / n
per = book / n + exp / n + per_run
print("per-run overhead (bookkeeping + expansion + the report's cost per run): %.4f s = %.2f %% of a run (%.3f s)"
      % (per, 100 * per / run_mean, run_mean))
print("the report's fixed cost, once per report: %.2f s = %.2f %% of these %d runs' time" % (fixed, 100 * fixed / child1, n))
print("total machinery share for these %d runs: %.2f %%" % (n, 100 * (book + exp + rep_n) / child1))
PY
