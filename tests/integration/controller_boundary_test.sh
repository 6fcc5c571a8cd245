#!/usr/bin/env bash
# The controller boundary through `formsim run` with a plug-in (tests/data/plugins/faulty_plugin.cpp) that
# breaks the contract on robot r2 at control step 2, in process and over the radio (loss 0): every case
# exits 1 with run.json "failed" and an error naming the robot, the step, the time and the callback (before:
# passed on, an internal error in network.cpp, a segmentation fault, or `terminate called` with exit 134 and
# run.json left "running"). MaxRounds() == 0 is refused at load (exit 2, controller.library's place).
# Usage: controller_boundary_test.sh FORMSIM SOURCE_DIR PLUGIN
set -u
FORMSIM=$1; SRC=$2; PLUGIN=$3
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; fi; }

world() {  # world FAULT COMMS -> $T/w.yaml
  cat > "$T/w.yaml" <<YAML
name: boundary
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
controller:
  type: plugin
  period: 0.15
  library: $PLUGIN
  params: {fault: $1, robot: 1, step: 2}
$2
robots:
  - {name: r1, urdf: $SRC/models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: 0.15, distance: 2.4, heading_error: -0.35}}
  - {name: r2, urdf: $SRC/models/formsim_diffbot.urdf, path_radius: 1.0, start: {angle: 0.0, distance: 0.6, heading_error: 0.30}}
  - {name: r3, urdf: $SRC/models/formsim_diffbot.urdf, path_radius: 2.0, start: {angle: -1.0, distance: 1.6, heading_error: -0.25}}
YAML
}

# fault number (tests/data/plugins/faulty_controller.hpp), callback, what
cases=(
  "1|in Begin|size 17, outside 0..16"
  "2|in Begin|size -1, outside 0..16"
  "3|in Round 1|values[0] is nan"
  "4|in Round 1|scalar is inf"
  "5|in Round 1|size 17, outside 0..16"
  "6|in Decide|v is nan"
  "7|in Decide|omega is inf"
  "8|in Decide|left wheel speed is nan"
  "9|in Decide|kind 7"
  "11|in Round 1|not a std::exception (int)"
  "12|in Decide|threw std::runtime_error: the controller's own error"
)
# Every case in process; over the radio the message cases and the exception (the command cases do not
# touch the radio, and test_controller_boundary.cpp runs every case both ways): fewer runs for the
# sanitizer suite.
for comms in "" "comms: {latency: 0, loss: 0}"; do
  for c in "${cases[@]}"; do
    IFS='|' read -r fault cb what <<< "$c"
    if [ -n "$comms" ] && [[ " 6 7 8 9 12 " == *" $fault "* ]]; then continue; fi
    world "$fault" "$comms"
    out="$T/out"; rm -rf "$out"
    "$FORMSIM" run "$T/w.yaml" --out "$out" --progress off > "$T/log" 2>&1; rc=$?
    name="fault $fault ${comms:-in process}"
    check "$name: exit 1 (got $rc)" '[ "$rc" = 1 ]'
    st=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["status"])' "$out/run.json" 2>/dev/null)
    check "$name: run.json failed (got $st)" '[ "$st" = failed ]'
    err=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["error"])' "$out/run.json" 2>/dev/null)
    check "$name: error names robot, step, time ($err)" '[[ "$err" == *"robot '"'"'r2'"'"' at control step 2 (t = 0.3 s), $cb: "*"$what"* ]]'
    check "$name: the log says it" 'grep -qF "$what" "$T/log"'
    check "$name: no complete trace" '[ ! -e "$out/trace.csv" ]'
  done
done

# MaxRounds() == 0: refused at load, at controller.library, before anything is written
world 13 ""
rm -rf "$T/out"
"$FORMSIM" run "$T/w.yaml" --out "$T/out" --progress off > "$T/log" 2>&1; rc=$?
check "MaxRounds 0: exit 2 (got $rc)" '[ "$rc" = 2 ]'
check "MaxRounds 0: the place and the reason" 'grep -q "w.yaml:[0-9]*:[0-9]*: error: .*MaxRounds() it returned 0" "$T/log"'
check "MaxRounds 0: nothing written" '[ ! -e "$T/out" ]'

if [ $fail = 0 ]; then echo "controller boundary: all cases passed"; fi
exit $fail
