#!/usr/bin/env bash
# The paper's world over seeds 1-20 as a regression test: sweeps/paper_seeds.yaml's expect: (the
# distribution's median and tail, the share that converge, every seed meeting the world's own expect:) must
# hold, `formsim sweep` and `formsim report` must judge it alike, and a bound the runs do not meet must fail
# with exit 3 naming the statistic and what was measured.
# Usage: paper_seeds_test.sh FORMSIM_BINARY SOURCE_DIR
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
. "$src/tests/integration/checks.sh"

expect_exit "the paper's world over 20 seeds meets the sweep's expect:" 0 \
  "$bin" sweep "$src/sweeps/paper_seeds.yaml" --out "$tmp/s" --jobs 2 --progress off
grep -q "expect: all [0-9]* statistics held" "$tmp/err"; check "the sweep says its statistics held: $(grep -i expect "$tmp/err" | head -5)" $?
/usr/bin/python3 - "$tmp/s/expectations.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
e = {(x["metric"], x["statistic"]): x for x in j["expectations"]}
assert j["passed"] and len(e) == 6, j
assert all(x["runs"] == 20 and x["judged"] == 20 for x in e.values()), e
assert 0 < e[("formation_rms_max", "median")]["measured"] <= e[("formation_rms_max", "q90")]["measured"], e
PY
check "expectations.json: 6 statistics, each over all 20 runs" $?
cp "$tmp/s/expectations.json" "$tmp/by_sweep.json"
expect_exit "formsim report judges the same" 0 "$bin" report "$tmp/s" --no-views
cmp -s "$tmp/s/expectations.json" "$tmp/by_sweep.json"; check "report's expectations.json is the sweep's, byte for byte" $?
grep -q "^## Expectations" "$tmp/s/report/report.md" && grep -q "6 of 6 held" "$tmp/s/report/report.md"
check "report.md shows the expectations" $?

# A bound these runs do not meet (the median RMS below 1 mm): exit 3, the statistic and figure named.
/usr/bin/python3 - "$tmp/s/sweep.json" <<'PY'
import json, sys
p = sys.argv[1]
j = json.load(open(p))
for e in j["expect"]:
    if e["metric"] == "formation_rms_max" and e["statistic"] == "median":
        e["limit"] = 0.001
open(p, "w").write(json.dumps(j, indent=2) + "\n")
PY
expect_exit "a tighter median fails the report" 3 "$bin" report "$tmp/s" --no-views
grep -qE "paper_seeds.yaml:[0-9]+:[0-9]+: expect: formation_rms_max median <= 0.001 m: cell all runs: measured 0.00[0-9]+ m over 20 runs" "$tmp/err"
check "the failure names the statistic, the cell and the figure: $(grep 'expect:' "$tmp/err" | head -2)" $?
grep -q "\*\*1 failed\*\*" "$tmp/s/report/report.md"; check "report.md says one failed" $?
# The figures README.md and docs/sweeps.md quote from this study are what it gives (tools/doc_figures.py).
seeds_blocks=(--only paper_seeds_summary --only paper_seeds_table --sweep "paper_seeds=$tmp/s")
expect_exit "README and docs/sweeps.md quote this study's figures" 0 \
  /usr/bin/python3 "$src/tools/doc_figures.py" "${seeds_blocks[@]}" "$src/README.md" "$src/docs"
cp "$src/docs/sweeps.md" "$tmp/sweeps.md"
sed -i '/figures: paper_seeds_table/,/\/figures/s/in 20 of 20/in 19 of 20/' "$tmp/sweeps.md"
expect_exit "a figure that no longer holds fails" 1 /usr/bin/python3 "$src/tools/doc_figures.py" "${seeds_blocks[@]}" "$tmp/sweeps.md"
grep -q "sweeps.md:[0-9]*: block 'paper_seeds_table' differs from what the program gives" "$tmp/err"; check "the stale block is named" $?
printf 'x\n<!-- figures: nonsense -->\n<!-- /figures -->\n' >"$tmp/bad.md"
expect_exit "an unknown block is bad input" 2 /usr/bin/python3 "$src/tools/doc_figures.py" "$tmp/bad.md"
grep -q "bad.md:2: unknown figures block 'nonsense'" "$tmp/err"; check "the unknown block is named with its line" $?
finish paper_seeds_test
