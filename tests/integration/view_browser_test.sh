#!/usr/bin/env bash
# formsim view's pages in a real browser (issue 23): Debian's headless Chromium driven by Playwright
# (viewer/test/browser_test.mjs; playwright-core from npm, no browser download). The pages of the paper's
# run (45 s), six robots on a ring, three on a rounded square (polyline paths), a scripted run (no formation, no estimator), a synthetic 1000-robot
# run and an interrupted run, each checked against its own trace.csv and formation.csv and against
# screenshots. FORMSIM_VIEW_SCREENSHOTS=DIR keeps a screenshot of each page (docs/images/view_paper.png).
# Exit 77 (SKIPPED) only when node or chromium is not installed; tools/install-deps.sh installs both (CI
# runs it), and their npm packages missing is a failure.
# Usage: view_browser_test.sh FORMSIM_BINARY SOURCE_DIR SYNTHETIC_RUN_BINARY
set -u
bin=$1; src=$2; synth=$3
chromium=${FORMSIM_CHROMIUM:-/usr/bin/chromium}
command -v node >/dev/null || { echo "SKIPPED: node is not installed (tools/install-deps.sh installs nodejs)"; exit 77; }
[ -x "$chromium" ] || { echo "SKIPPED: $chromium is not installed (tools/install-deps.sh installs Debian's chromium)"; exit 77; }
if [ ! -d "$src/viewer/node_modules/playwright-core" ]; then
  echo "FAIL: $src/viewer/node_modules has no playwright-core: run 'bash tools/install-deps.sh' (npm ci in viewer/)"
  echo "view_browser: 0 passed, 1 failed"; exit 1
fi
tmp=$(mktemp -d); trap 'kill "$long_pid" 2>/dev/null; rm -rf "$tmp"' EXIT
long_pid=
. "$src/tests/integration/checks.sh"
kLargeReadyLimitMs=20000  # the 1000-robot page (about 6 MB): 10x the paper page's limit (measured 1.4-1.8 s)

expect_exit "paper run --view" 0 "$bin" --log-level warn run "$src/worlds/paper_three_robots.yaml" --out "$tmp/paper" --progress off --view
expect_exit "ring run --view" 0 "$bin" --log-level warn run "$src/worlds/six_robots_ring.yaml" --set duration=15 --out "$tmp/ring" --progress off --view
expect_exit "polyline paths run --view" 0 "$bin" --log-level warn run "$src/tests/data/worlds/view_square_track.yaml" --out "$tmp/square" --progress off --view
/usr/bin/python3 -c 'import json,sys; p=json.load(open(sys.argv[1]))["paths"]; sys.exit(0 if len(p) == 4 and all(x["type"] == "polyline" for x in p) else 1)' "$tmp/square/scene.json"
check "the square track's scene.json has 4 polyline paths (3 robots and the base path)" $?
# A run with events (a robot's motors die, then the formation changes): marks on the time line and the plots.
sed 's|\.\./models/|'"$src"'/models/|' "$src/worlds/paper_three_robots_kinematic.yaml" >"$tmp/events.yaml"
cat >>"$tmp/events.yaml" <<'YAML'
events:
  - {at: 2.0, robot_stop: {robot: r3}}
  - at: 4.0
    name: closer
    formation: {separations: [{i: r1, j: r2, separation: 0.7}]}
YAML
expect_exit "events run --view" 0 "$bin" --log-level warn run "$tmp/events.yaml" --set duration=8 --out "$tmp/events" --progress off --view
expect_exit "scripted run --view" 0 "$bin" --log-level warn run "$src/worlds/scripted_drive.yaml" --out "$tmp/scripted" --progress off --view
expect_exit "synthetic 1000-robot run" 0 "$synth" "$tmp/swarm1000" 1000 10 24
expect_exit "view of the 1000-robot run" 0 "$bin" --log-level warn view "$tmp/swarm1000"
# An interrupted run: its page shows what was recorded, and says so.
cat >"$tmp/long.yaml" <<YAML
duration: 3600
robots:
  - name: r1
    urdf: $src/models/formsim_diffbot.urdf
    command: {type: twist, segments: [{until: 3600, v: 1.0, omega: 0.5}]}
  - name: r2
    urdf: $src/models/formsim_diffbot.urdf
    start: {x: 0, y: 10, yaw: 0}  # its circle (radius 2 about y = 8) clear of r1's (radius 2 about y = 2)
    command: {type: twist, segments: [{until: 3600, v: 0.8, omega: -0.4}]}
YAML
"$bin" --log-level warn run "$tmp/long.yaml" --out "$tmp/interrupted" --progress off --view >/dev/null 2>&1 &
long_pid=$!
for _ in $(seq 1 200); do [ -s "$tmp/interrupted/trace.csv.partial" ] && break; sleep 0.05; done
sleep 1.5
kill -INT "$long_pid"; wait "$long_pid"; code=$?; long_pid=
[ "$code" -eq 130 ] && [ -s "$tmp/interrupted/view.html" ]; check "an interrupted run --view still writes its page (exit $code)" $?

shots=()
[ -n "${FORMSIM_VIEW_SCREENSHOTS:-}" ] && shots=(--screenshots "$FORMSIM_VIEW_SCREENSHOTS")
node "$src/viewer/test/browser_test.mjs" "${shots[@]}" "$tmp/paper" "$tmp/ring" "$tmp/square" "$tmp/scripted" "$tmp/events" "$tmp/interrupted" \
  "$tmp/swarm1000:$kLargeReadyLimitMs"
check "the pages in Chromium (viewer/test/browser_test.mjs)" $?
finish view_browser_test
