#!/usr/bin/env bash
# formsim view (issue 23) as a user drives it, without a browser (view_browser_test.sh opens the pages):
# the page of a run and of `formsim run --view` (the same bytes), self-contained (no address it would load),
# the paper run's page within its size limit, and bad input: not a run, a sweep folder, a run still being
# written, another format version, a trace or formation file that does not match its scene, an output that
# cannot be written -- each exit 2 with the file and place named, and nothing written.
# Usage: view_test.sh FORMSIM_BINARY SOURCE_DIR
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'kill "$long_pid" 2>/dev/null; rm -rf "$tmp"' EXIT
long_pid=
. "$src/tests/integration/checks.sh"
kMaxPaperPageBytes=5000000  # the issue's limit for the paper run's page (45 s, 3 robots: about 0.9 MB)

expect_exit "view --help" 0 "$bin" view --help
grep -q "Exit codes" "$tmp/out" && grep -q -- "--out" "$tmp/out"; check "view --help documents --out and the exit codes" $?
expect_exit "--help lists view" 0 "$bin" --help
grep -q "view" "$tmp/out"; check "formsim --help lists the view command" $?

# The paper's run with --view, then formsim view of the same run: the same page.
expect_exit "run --view" 0 "$bin" --log-level warn run "$src/worlds/paper_three_robots.yaml" --out "$tmp/paper" --progress off --view
[ -s "$tmp/paper/view.html" ]; check "run --view writes OUT/view.html" $?
size=$(stat -c %s "$tmp/paper/view.html")
[ "$size" -le "$kMaxPaperPageBytes" ]; check "the paper run's page is at most $kMaxPaperPageBytes bytes ($size)" $?
expect_exit "view --out" 0 "$bin" view "$tmp/paper" --out "$tmp/pages/paper.html"
grep -q "wrote $tmp/pages/paper.html (" "$tmp/err"; check "view says where it wrote the page: $(tail -1 "$tmp/err")" $?
cmp -s "$tmp/paper/view.html" "$tmp/pages/paper.html"; check "formsim view and run --view write the same bytes" $?
[ ! -e "$tmp/pages/paper.html.partial" ]; check "no .partial left" $?
# Self-contained: nothing it would fetch (the only addresses are in uPlot's licence comment).
! grep -qiE '<script[^>]+src=|<link[^>]+href="?https?:|@import|url\(["'"'"']?https?:|fetch\(' "$tmp/paper/view.html"
check "the page loads nothing from elsewhere" $?
grep -q "window.formsimViewData" "$tmp/paper/view.html" && grep -q "uPlot" "$tmp/paper/view.html"; check "the page holds its data and uPlot" $?
/usr/bin/python3 - "$tmp/paper/view.html" "$tmp/paper/scene.json" <<'PY'
import json, re, sys
html, scene = open(sys.argv[1]).read(), json.load(open(sys.argv[2]))
m = re.search(r'window\.formsimViewData = \{"header": (.*),\n"bytes": ', html)
h = json.loads(m.group(1))
assert h["format"] == "formsim-view" and h["version"] == 1, (h["format"], h["version"])
assert len(h["scene"]["robots"]) == len(scene["robots"]) == 3
assert h["frames"]["stride"] == 1 and h["frames"]["count"] == h["frames"]["recorded"] == 2701, h["frames"]
assert all(h["has"][k] for k in ("estimate", "covariance", "path_errors", "ctrl_iter", "msgs", "formation")), h["has"]
assert h["summary"]["verdict"]["status"] == "converged" and h["run"]["status"] == "complete"
PY
check "the page's header: 3 robots, 2701 frames, every series, the run's summary" $?

# The new trace columns: the covariance of the estimate and the messages each robot's controller sent.
/usr/bin/python3 - "$tmp/paper/trace.csv" "$tmp/paper/summary.json" <<'PY'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
last = {r["robot"]: r for r in rows}  # each robot's last row
for r in rows:
    assert float(r["est_cov_xx"]) > 0 and float(r["est_cov_yy"]) > 0, r
    assert float(r["est_cov_xy"]) ** 2 <= float(r["est_cov_xx"]) * float(r["est_cov_yy"]), r  # positive semidefinite
sent = sum(int(r["msgs_sent"]) for r in last.values())
s = json.load(open(sys.argv[2]))
# The last record is at the last tick; summary.json counts the messages of the whole run.
assert 0 < sent <= s["controller"]["messages_sent"], (sent, s["controller"]["messages_sent"])
assert s["controller"]["messages_sent"] - sent <= 2 * len(s["robots"]) * s["controller"]["iterations_max"], (sent, s["controller"])
PY
check "trace.csv: est_cov_* positive semidefinite, msgs_sent adds up to summary.json's messages_sent" $?

# A run without a formation or an estimator, and a team without them in its trace, still make a page.
expect_exit "run scripted world --view" 0 "$bin" --log-level warn run "$src/worlds/scripted_drive.yaml" --out "$tmp/scripted" --progress off --view
[ -s "$tmp/scripted/view.html" ]; check "a scripted run gets a page" $?

# Bad input: exit 2, the file and place named, nothing written.
mkdir -p "$tmp/empty"
expect_exit "a folder that is not a run" 2 "$bin" view "$tmp/empty"
grep -q "$tmp/empty/run.json: error: missing: not a formsim run directory" "$tmp/err"; check "not a run: run.json named" $?
[ -z "$(ls -A "$tmp/empty")" ]; check "nothing written into a folder that is not a run" $?
expect_exit "a folder that does not exist" 2 "$bin" view "$tmp/nothing"
grep -q "no such run directory" "$tmp/err"; check "a missing folder is named" $?
mkdir -p "$tmp/sweepdir" && echo '{"axes": []}' >"$tmp/sweepdir/sweep.json"
expect_exit "a sweep folder" 2 "$bin" view "$tmp/sweepdir"
grep -q "this is a sweep folder, not a run; 'formsim report" "$tmp/err"; check "a sweep folder points to formsim report" $?

bad_copy() {  # bad_copy NAME: a copy of the paper run without its page
  cp -r "$tmp/paper" "$tmp/$1" && rm -f "$tmp/$1/view.html"
}
expect_nothing_written() {  # expect_nothing_written NAME
  [ ! -e "$tmp/$1/view.html" ] && [ ! -e "$tmp/$1/view.html.partial" ]; check "$1: nothing written" $?
}
bad_copy version
sed -i 's/"format_version": 1/"format_version": 7/' "$tmp/version/run.json"
expect_exit "another format version" 2 "$bin" view "$tmp/version"
grep -q "run.json: error: format_version 7 is not supported (this formsim reads version 1) \[format_version\]" "$tmp/err"; check "another version: file, key and what is read: $(tail -c 200 "$tmp/err")" $?
expect_nothing_written version

bad_copy fewer_robots  # the scene lists 2 robots, the trace 3
/usr/bin/python3 - "$tmp/fewer_robots/scene.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["robots"] = s["robots"][:2]
s["edges"] = s["edges"][:1]
json.dump(s, open(sys.argv[1], "w"))
PY
expect_exit "a trace with a robot the scene lacks" 2 "$bin" view "$tmp/fewer_robots"
grep -qE "fewer_robots/trace.csv:4: error: robot 2 is not in scene.json \(2 robots\)" "$tmp/err"; check "robot not in the scene: trace.csv:line: $(tail -c 200 "$tmp/err")" $?
expect_nothing_written fewer_robots

bad_copy no_yaw  # a trace without a column the page needs
/usr/bin/python3 - "$tmp/no_yaw/trace.csv" <<'PY'
import sys
lines = open(sys.argv[1]).read().split("\n")
lines[0] = lines[0].replace(",yaw,", ",heading,")
open(sys.argv[1], "w").write("\n".join(lines))
PY
expect_exit "a trace without yaw" 2 "$bin" view "$tmp/no_yaw"
grep -q "no_yaw/trace.csv:1: error: missing column 'yaw'" "$tmp/err"; check "missing column: trace.csv:1 and its name" $?
expect_nothing_written no_yaw

bad_copy short_row
sed -i '100s/,[^,]*$//' "$tmp/short_row/trace.csv"
expect_exit "a trace row with a cell missing" 2 "$bin" view "$tmp/short_row"
grep -qE "short_row/trace.csv:100: error: expected [0-9]+ cells, found [0-9]+" "$tmp/err"; check "short row: trace.csv:100: $(tail -c 200 "$tmp/err")" $?
expect_nothing_written short_row

bad_copy bad_edge  # formation.csv names an edge the scene does not have
sed -i '5s/^\([0-9]*\),\([^,]*\),1,/\1,\2,9,/' "$tmp/bad_edge/formation.csv"
expect_exit "formation.csv with an edge the scene lacks" 2 "$bin" view "$tmp/bad_edge"
grep -q "bad_edge/formation.csv:5: error: edge 9 is not in scene.json" "$tmp/err"; check "edge not in the scene: formation.csv:5: $(tail -c 200 "$tmp/err")" $?
expect_nothing_written bad_edge

expect_exit "an output that cannot be written" 2 "$bin" view "$tmp/paper" --out /proc/nope/view.html
grep -q "\-\-out: error: cannot create the folder '/proc/nope'" "$tmp/err"; check "unwritable --out named" $?
expect_exit "an output that is a folder" 2 "$bin" view "$tmp/paper" --out "$tmp/pages"
grep -q "is a folder; name a file" "$tmp/err"; check "a folder as --out named" $?
for mb in 0 -1 nan inf 1e300 4097; do
  expect_exit "--max-mb $mb" 2 "$bin" view "$tmp/paper" --out "$tmp/pages/mb.html" --max-mb "$mb"
  grep -q -- "--max-mb: error: must be in (0, 4096\] MB" "$tmp/err" && [ ! -e "$tmp/pages/mb.html" ]
  check "--max-mb $mb refused, nothing written: $(tail -c 200 "$tmp/err")" $?
done

# A run still being written: refused (exit 2, nothing written) unless --allow-partial.
cat >"$tmp/long.yaml" <<YAML
duration: 3600
robots:
  - name: r1
    urdf: $src/models/formsim_diffbot.urdf
    command: {type: twist, segments: [{until: 3600, v: 1.0, omega: 0.5}]}
YAML
"$bin" run "$tmp/long.yaml" --out "$tmp/long" --progress off >/dev/null 2>&1 &
long_pid=$!
for _ in $(seq 1 200); do [ -s "$tmp/long/trace.csv.partial" ] && break; sleep 0.05; done
sleep 0.3
expect_exit "a run still being written" 2 "$bin" view "$tmp/long"
grep -q "long/run.json: error: the run is still being written (status 'running'; trace.csv.partial): view it when it has ended, or pass --allow-partial" "$tmp/err"
check "still being written: run.json, status and the .partial named: $(tail -c 250 "$tmp/err")" $?
[ ! -e "$tmp/long/view.html" ] && [ ! -e "$tmp/long/view.html.partial" ]; check "nothing written for a running run" $?
expect_exit "--allow-partial views it" 0 "$bin" --log-level error view "$tmp/long" --allow-partial --out "$tmp/pages/long.html"
[ -s "$tmp/pages/long.html" ]; check "--allow-partial wrote what was recorded" $?
kill -INT "$long_pid"; wait "$long_pid"; long_pid=
expect_exit "an interrupted run can be viewed" 0 "$bin" --log-level error view "$tmp/long"
grep -q '"status":"interrupted"' "$tmp/long/view.html"; check "its page says interrupted" $?

# A sweep: formsim report writes each complete run's page and report.md links it.
cat >"$tmp/tiny.yaml" <<YAML
name: tiny
base: $src/worlds/paper_three_robots.yaml
set:
  duration: 2.0
axes:
  seed: {range: [1, 2]}
YAML
expect_exit "sweep" 0 "$bin" --log-level warn sweep "$tmp/tiny.yaml" --out "$tmp/sw" --jobs 2 --progress off
expect_exit "report" 0 "$bin" report "$tmp/sw" --no-plots
grep -q "wrote the replay pages of 2 runs" "$tmp/err"; check "report writes the runs' pages: $(grep replay "$tmp/err")" $?
n=0
for id in $(/usr/bin/python3 -c 'import json,sys; [print(json.loads(l)["id"]) for l in open(sys.argv[1])]' "$tmp/sw/jobs.jsonl"); do
  [ -s "$tmp/sw/runs/$id/view.html" ] && grep -q "\[view\](../runs/$id/view.html)" "$tmp/sw/report/report.md" && n=$((n + 1))
done
[ "$n" -eq 2 ]; check "report.md links both runs' pages ($n of 2)" $?
expect_exit "report --no-views" 0 "$bin" report "$tmp/sw" --no-plots --no-views
! grep -q "replay pages" "$tmp/err"; check "--no-views writes no pages" $?

finish view_test
