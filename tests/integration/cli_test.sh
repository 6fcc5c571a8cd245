#!/usr/bin/env bash
# The formsim CLI as a user drives it: exit codes, --json output, a real SIGINT during a run.
# Usage: cli_test.sh FORMSIM_BINARY SOURCE_DIR
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
. "$src/tests/integration/checks.sh"

expect_exit "--version" 0 "$bin" --version
grep -q "^formsim [0-9]" "$tmp/out"; check "--version prints the version" $?
expect_exit "--help" 0 "$bin" --help
grep -q "Exit codes" "$tmp/out"; check "--help documents exit codes" $?
expect_exit "run --help" 0 "$bin" run --help
expect_exit "unknown flag" 2 "$bin" run --no-such-flag
expect_exit "bad log level" 2 "$bin" --log-level loud model "$src/models/formsim_diffbot.urdf"
# Global options after the command too, as users type them.
expect_exit "--log-level after the command" 0 "$bin" model "$src/models/formsim_diffbot.urdf" --log-level warn
! grep -q "\[info\]" "$tmp/err"; check "--log-level warn after the command silences info" $?
expect_exit "bad log level after the command" 2 "$bin" model "$src/models/formsim_diffbot.urdf" --log-level loud
expect_exit "--help again" 0 "$bin" --help
grep -q "3 the run completed" "$tmp/out"; check "--help documents exit code 3 (a missed expect:)" $?

# formsim model
expect_exit "model --json" 0 "$bin" model --json "$src/models/formsim_diffbot.urdf"
/usr/bin/python3 - "$tmp/out" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
assert m["root_link"] == "base_footprint", m["root_link"]
assert abs(m["mass_total_kg"] - 6.1) < 1e-9, m["mass_total_kg"]
assert [(w["joint"], w["side"], w["radius_m"]) for w in m["wheels"]] == [("left_wheel_joint", "left", 0.05), ("right_wheel_joint", "right", 0.05)]
assert abs(m["track_m"] - 0.30) < 1e-12
PY
check "model --json has root_link, mass_total_kg, wheels, track_m" $?
expect_exit "model husky (4 wheels)" 0 "$bin" model --json "$src/models/thirdparty/husky_bullet3/husky_optenv_expanded.urdf"
[ "$(/usr/bin/python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["wheels"]))' "$tmp/out")" = 4 ]; check "husky has 4 wheels" $?
expect_exit "model text" 0 "$bin" model "$src/models/formsim_diffbot.urdf"
grep -q "track         0.3000 m" "$tmp/out"; check "model text shows the track" $?
expect_exit "model pioneer refused" 2 "$bin" model "$src/models/thirdparty/pioneer3dx_amr/pioneer3dx.urdf"
grep -q "pioneer3dx.urdf:[0-9]*:[0-9]*: error: cannot be driven" "$tmp/err"; check "pioneer error names file:line:col" $?
expect_exit "model verbatim husky refused" 2 "$bin" model "$src/models/thirdparty/husky_bullet3/husky.urdf"
grep -q "husky.urdf:97:18: error: xacro leftover" "$tmp/err"; check "husky error names the xacro leftover" $?
expect_exit "model missing file" 2 "$bin" model "$tmp/nothing.urdf"

# formsim run
expect_exit "run bad world" 2 "$bin" run "$src/tests/data/bad_worlds/unknown_key.yaml" --out "$tmp/bad"
[ ! -e "$tmp/bad" ]; check "a refused world writes nothing" $?
expect_exit "run bad keep_out" 2 "$bin" run "$src/tests/data/bad_worlds/bad_keep_out.yaml" --out "$tmp/bad_ko"
grep -q "bad_keep_out.yaml:16:13: error: 'margin' = -0.1 is out of range" "$tmp/err"; check "keep_out error names file:line:col and key" $?
expect_exit "run scripted world" 0 "$bin" run "$src/worlds/scripted_drive.yaml" --out "$tmp/ok"
[ -s "$tmp/ok/trace.csv" ] && [ -s "$tmp/ok/run.json" ] && [ -s "$tmp/ok/scene.json" ]; check "run writes trace, run.json, scene.json" $?
# The log line's real-time factor is run.json's with 3 significant digits (it printed 0.47 as "0x").
/usr/bin/python3 - "$tmp/err" "$tmp/ok/run.json" <<'PY'
import json, math, re, sys
shown = re.search(r"\(([0-9.]+)x real time\)", open(sys.argv[1]).read()).group(1)
rtf = json.load(open(sys.argv[2]))["real_time_factor"]
assert len(shown.replace(".", "").lstrip("0")) >= 3, (shown, rtf)  # more digits only for factors >= 1000
half_unit = 0.5 * 10 ** (math.floor(math.log10(rtf)) - 2)  # of the third significant digit
assert abs(float(shown) - rtf) <= half_unit * (1 + 1e-9), (shown, rtf)
PY
check "the log's real-time factor has 3 significant digits of run.json's" $?

# Rendering during a run gives the same frames as re-rendering the run directory afterwards.
expect_exit "run with live frames" 0 "$bin" --log-level warn run "$src/worlds/scripted_drive.yaml" --out "$tmp/live" --frames "$tmp/live_frames" --width 160 --height 90 --progress off
expect_exit "re-render frames" 0 "$bin" --log-level warn render "$tmp/live" --frames "$tmp/re_frames" --width 160 --height 90 --progress off
[ "$(ls "$tmp/live_frames" | wc -l)" -eq 361 ]; check "12 s at 30 fps gives 361 frames" $?
diff -rq "$tmp/live_frames" "$tmp/re_frames" >/dev/null; check "live frames == re-rendered frames" $?
expect_exit "run with an unwritable video" 2 "$bin" run "$src/worlds/scripted_drive.yaml" --out "$tmp/nv" --video /proc/nope/video.mp4
[ ! -e "$tmp/nv/trace.csv" ]; check "a bad video path stops the run before it starts" $?

# SIGINT in the middle of a long run: exit 130, files marked incomplete, still readable.
cat > "$tmp/long.yaml" <<YAML
duration: 3600
robots:
  - name: r1
    urdf: $src/models/formsim_diffbot.urdf
    command: {type: twist, segments: [{until: 3600, v: 1.0, omega: 0.5}]}
YAML
"$bin" run "$tmp/long.yaml" --out "$tmp/long" >"$tmp/out" 2>"$tmp/err" &
pid=$!
for _ in $(seq 1 100); do [ -e "$tmp/long/trace.csv.partial" ] && break; sleep 0.05; done
sleep 0.5
kill -INT "$pid"; wait "$pid"; code=$?
[ "$code" -eq 130 ]; check "SIGINT exits 130 (got $code)" $?
[ ! -e "$tmp/long/trace.csv" ] && [ -s "$tmp/long/trace.csv.partial" ]; check "interrupted trace stays .partial" $?
grep -q '"status": "interrupted"' "$tmp/long/run.json"; check "run.json says interrupted" $?

# Verdict and expectations: a run is its own regression test.
expect_exit "diverging world completes" 0 "$bin" --log-level info run "$src/tests/data/verdict/diverging_slow_robot.yaml" --out "$tmp/div" --progress off
grep -q "verdict: diverging" "$tmp/err"; check "run prints a one-line verdict" $?
grep -q '"verdict": "diverging"' "$tmp/div/run.json"; check "run.json carries the verdict" $?
expect_exit "an unmet expectation exits 3" 3 "$bin" run "$src/tests/data/verdict/diverging_slow_robot.yaml" --out "$tmp/div" --progress off --expect verdict=converged --expect formation_rms_max=0.01
grep -q "expect: verdict converged: the run's verdict is diverging" "$tmp/err"; check "the verdict expectation names what was measured" $?
grep -qE "expect: formation_rms_max <= 0.01 m: edge r[0-9]-r[0-9] measured [0-9.]+ m" "$tmp/err"; check "the threshold expectation names edge and figure" $?
/usr/bin/python3 - "$tmp/div/run.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
e = {x["metric"]: x for x in r["expectations"]}
assert r["status"] == "complete" and not e["verdict"]["passed"] and not e["formation_rms_max"]["passed"], e
assert e["formation_rms_max"]["measured"] > 1.0, e  # the slow robot falls metres behind
PY
check "run.json records each expectation with its measured value" $?
expect_exit "an unknown expectation is bad input" 2 "$bin" run "$src/tests/data/verdict/diverging_slow_robot.yaml" --out "$tmp/div" --expect formation_rms=1
grep -q "unknown expectation 'formation_rms'" "$tmp/err"; check "the unknown expectation is named" $?
# SIGTERM (Slurm, timeout, containers) stops a run like SIGINT; the exit code is 128 + 15.
"$bin" run "$tmp/long.yaml" --out "$tmp/term" >"$tmp/out" 2>"$tmp/err" &
pid=$!
for _ in $(seq 1 100); do [ -e "$tmp/term/trace.csv.partial" ] && break; sleep 0.05; done
sleep 0.5
kill -TERM "$pid"; wait "$pid"; code=$?
[ "$code" -eq 143 ]; check "SIGTERM exits 143 (got $code)" $?
[ ! -e "$tmp/term/trace.csv" ] && [ -s "$tmp/term/trace.csv.partial" ]; check "terminated trace stays .partial" $?
grep -q '"status": "interrupted"' "$tmp/term/run.json"; check "run.json says interrupted after SIGTERM" $?

# A world that blows up: exit 1, a message naming robot, tick, time and quantity, run.json "failed".
expect_exit "exploding world fails" 1 "$bin" run "$src/tests/data/exploding_world.yaml" --out "$tmp/boom" --progress off
grep -q "physics failure: robot 'boom' at tick [0-9]* (t = [0-9.e-]* s): speed .* exceeds the limit" "$tmp/err"; check "the failure names robot, tick, time and quantity" $?
grep -q '"status": "failed"' "$tmp/boom/run.json" && grep -q '"error": "physics failure' "$tmp/boom/run.json"; check "run.json says failed with the error" $?

# A runtime failure outside the loop's checks (the video encoder dies): exit 1 and run.json "failed".
expect_exit "dying video encoder fails" 1 "$bin" --log-level warn run "$src/worlds/scripted_drive.yaml" --out "$tmp/vfail" --video "$tmp/vfail/v.mp4" --ffmpeg /bin/false --width 160 --height 90 --progress off
grep -q '"status": "failed"' "$tmp/vfail/run.json"; check "run.json says failed after a runtime error" $?

# --video creates its folder as --out does; an unwritable output is exit 2 whichever flag names it.
expect_exit "video into a new folder" 0 "$bin" --log-level warn run "$src/worlds/scripted_drive.yaml" --out "$tmp/vnew" --video "$tmp/vnew/sub/video.mp4" --width 160 --height 90 --progress off
[ -s "$tmp/vnew/sub/video.mp4" ]; check "--video DIR/video.mp4 created DIR" $?
expect_exit "unwritable --out" 2 "$bin" run "$src/worlds/scripted_drive.yaml" --out /proc/nope/out
grep -q "\-\-out: error: cannot create the output folder" "$tmp/err"; check "unwritable --out is named" $?

# formsim model loads meshes exactly as a run does: a missing collision mesh is refused by both.
expect_exit "model with a missing collision mesh" 2 "$bin" model "$src/tests/data/bad_urdf/missing_mesh.urdf"
grep -q "missing_mesh.urdf:[0-9]*:[0-9]*: error: link 'left_wheel': collision mesh" "$tmp/err"; check "missing mesh names file:line:col and link" $?

# --set / --seed change a world as editing its file would: the same trace bytes as the hand-edited world,
# the overrides recorded in run.json; a bad key or value is exit 2 naming the flag.
sed -e 's/^seed: 1$/seed: 3/' -e 's/^duration: 45.0$/duration: 4.0/' -e 's/^output:$/comms: {loss: 0.2}\noutput:/' \
  -e "s#\.\./models/#$src/models/#" "$src/worlds/paper_three_robots.yaml" > "$tmp/paper_three_robots.yaml"
expect_exit "hand-edited world" 3 "$bin" run "$tmp/paper_three_robots.yaml" --out "$tmp/edited" --progress off
expect_exit "run --set --seed" 3 "$bin" run "$src/worlds/paper_three_robots.yaml" --set comms.loss=0.2 --set duration=4 --seed 3 --out "$tmp/set" --progress off
cmp -s "$tmp/edited/trace.csv" "$tmp/set/trace.csv" && cmp -s "$tmp/edited/formation.csv" "$tmp/set/formation.csv"; check "--set/--seed give the hand-edited world's bytes" $?
/usr/bin/python3 - "$tmp/set/run.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["seed"] == 3, r["seed"]
assert [(o["key"], o["value"], o["from"]) for o in r["overrides"]] == [
    ("comms.loss", "0.2", "--set comms.loss=0.2"), ("duration", "4", "--set duration=4"), ("seed", "3", "--seed 3")], r["overrides"]
assert r["base_world"].endswith("worlds/paper_three_robots.yaml"), r["base_world"]
PY
check "run.json records the overrides and the base world" $?
expect_exit "--set a bad value" 2 "$bin" run "$src/worlds/paper_three_robots.yaml" --set comms.loss=2 --out "$tmp/badset"
grep -q "^--set comms.loss=2: error: .*\[comms.loss\]" "$tmp/err"; check "a bad --set value names the flag and key" $?
[ ! -e "$tmp/badset/run.json" ]; check "nothing runs after a bad --set" $?
expect_exit "--set a key that is not there" 2 "$bin" run "$src/worlds/paper_three_robots.yaml" --set 'robots[7].path_radius=1' --out "$tmp/badset"

finish cli_test
