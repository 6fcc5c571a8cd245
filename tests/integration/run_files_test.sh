#!/usr/bin/env bash
# Files never lie, and the CLI refuses what it cannot honour (issue 24, hard edges):
#   - two runs into one --out: the second is refused (exit 2) and the first ends complete with its own files;
#   - a refused command leaves no folder behind;
#   - numbers out of range are refused: --fps 1e9, NaN --trail / --camera-width / --frame-at, --seed 2^70;
#   - absurd URDF geometry and invalid UTF-8 are refused by `formsim model` (exit 2, with the place);
#   - paths in a world resolve from the file that wrote them (`extends:`), an override's error points at the
#     `set:` entry or the --set flag;
#   - an interrupted run with a slow video encoder is "interrupted" (130 / 143), not "failed".
# Usage: run_files_test.sh FORMSIM SOURCE_DIR FAULTY_PLUGIN
set -u
bin=$1; src=$2; plugin=$3
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
. "$src/tests/integration/checks.sh"
status_of() { /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["status"])' "$1" 2>/dev/null; }
kin=$tmp/kinematic.yaml
sed "s|\.\./models/|$src/models/|" "$src/worlds/paper_three_robots_kinematic.yaml" > "$kin"

# Two runs into one folder: the second is refused before it touches anything; the first is unharmed. The
# first takes 3 s whatever the machine (the faulty plug-in's fault 16 sleeps 0.3 s per control step).
cat > "$tmp/slow.yaml" <<YAML
extends: $kin
set:
  duration: 1.5
  controller: {type: plugin, period: 0.15, library: $plugin, params: {fault: 16, robot: 1, step: 0}}
YAML
"$bin" run "$tmp/slow.yaml" --out "$tmp/shared" --progress off >"$tmp/first.log" 2>&1 &
first=$!
for _ in $(seq 200); do [ "$(status_of "$tmp/shared/run.json")" = running ] && break; sleep 0.05; done
expect_exit "a second run into a folder in use is refused" 2 "$bin" run "$kin" --out "$tmp/shared" --progress off
grep -q "the output folder is in use by another formsim run (pid $first)" "$tmp/err"; check "names the folder and the pid: $(tail -c 300 "$tmp/err")" $?
wait "$first"; rc=$?
[ "$rc" = 0 ] || [ "$rc" = 3 ]; check "the first run completes (exit $rc)" $?
[ "$(status_of "$tmp/shared/run.json")" = complete ]; check "its run.json says complete" $?
grep -q '"type": "plugin"' "$tmp/shared/summary.json"; check "its summary is its own" $?
[ -s "$tmp/shared/trace.csv" ] && [ ! -e "$tmp/shared/trace.csv.partial" ]; check "its trace is complete" $?

# Refused commands leave no folder behind, and numbers are range-checked.
expect_exit "--fps 1e9 is refused" 2 "$bin" run "$kin" --out "$tmp/new/deep" --frames "$tmp/frames" --fps 1e9
[ ! -e "$tmp/new" ] && [ ! -e "$tmp/frames" ]; check "no folder left by the refused run" $?
for flag in "--trail nan" "--camera-width nan" "--trail 1e300" "--camera-width -1"; do
  # shellcheck disable=SC2086
  expect_exit "run --video $flag is refused" 2 "$bin" run "$kin" --out "$tmp/o2" --frames "$tmp/f2" $flag
  [ ! -e "$tmp/o2" ] && [ ! -e "$tmp/f2" ]; check "no folder left by $flag" $?
done
expect_exit "--seed 2^70 is refused, not clamped" 2 "$bin" run "$kin" --out "$tmp/o3" --seed 1180591620717411303424
grep -q "the seed is beyond 64 bits" "$tmp/err"; check "the seed's message" $?
[ ! -e "$tmp/o3" ]; check "no folder left by the bad seed" $?
"$bin" run "$kin" --set duration=0.5 --out "$tmp/short" --progress off >/dev/null 2>&1
expect_exit "render --frame-at nan is refused" 2 "$bin" render "$tmp/short" --frame-at nan
expect_exit "render --fps 1e9 is refused" 2 "$bin" render "$tmp/short" --frames "$tmp/f4" --fps 1e9
[ ! -e "$tmp/f4" ]; check "no frames folder left by the refused render" $?
expect_exit "a render refused for its encoder leaves no frames folder" 2 "$bin" render "$tmp/short" --frames "$tmp/f5" \
  --video "$tmp/v5.mp4" --ffmpeg /nonexistent/ffmpeg
[ ! -e "$tmp/f5" ]; check "no frames folder left when ffmpeg cannot start" $?

# formsim model refuses what formsim run refuses.
for u in huge_box:"collision box size [1e+09, 0.2, 0.1] m is outside" far_collision_origin:"collision origin" \
         invalid_utf8_name:"invalid UTF-8 (byte 0xff)"; do
  expect_exit "formsim model ${u%%:*}" 2 "$bin" model "$src/tests/data/bad_urdf/${u%%:*}.urdf"
  grep -qF "${u#*:}" "$tmp/err"; check "formsim model ${u%%:*}: $(tail -c 200 "$tmp/err")" $?
done

# Paths resolve from the file that wrote them: a plug-in named relative to an extending world, in a folder
# other than the base world's, is found there; its errors point at that file's `set:` or at the flag.
mkdir -p "$tmp/base" "$tmp/ext"
cp "$kin" "$tmp/base/world.yaml"
cp "$plugin" "$tmp/ext/libfaulty.so"
cat > "$tmp/ext/extends.yaml" <<YAML
extends: ../base/world.yaml
set:
  duration: 0.6
  controller: {type: plugin, period: 0.15, library: ./libfaulty.so, params: {fault: 0, robot: 0, step: 0}}
YAML
expect_exit "a relative library in an extending world is taken from its folder" 0 "$bin" run "$tmp/ext/extends.yaml" \
  --out "$tmp/o6" --progress off
sed -i 's|library: ./libfaulty.so|library: ./missing.so|' "$tmp/ext/extends.yaml"
expect_exit "a missing plug-in named by an extending world" 2 "$bin" run "$tmp/ext/extends.yaml" --out "$tmp/o7"
grep -q "extends.yaml:4:3: error: controller plug-in '$tmp/ext/missing.so' does not exist" "$tmp/err"
check "the error points at the set: entry and the extending file's folder: $(tail -c 300 "$tmp/err")" $?
sed -i 's|library: ./missing.so|library: ./libfaulty.so|' "$tmp/ext/extends.yaml"
(cd "$tmp" && "$bin" run ext/extends.yaml --set controller.library=./nowhere.so --out "$tmp/o8" >"$tmp/out" 2>"$tmp/err"); rc=$?
[ "$rc" = 2 ]; check "--set controller.library=./nowhere.so refused (exit $rc)" $?
grep -q "^--set controller.library=./nowhere.so: error: controller plug-in '$tmp/nowhere.so' does not exist" "$tmp/err"
check "the error points at the flag, the path from the current folder: $(tail -c 300 "$tmp/err")" $?
# An extending world named without a folder (`formsim run extends.yaml` in its folder): its folder is the
# current one (it was 'filesystem error: cannot make absolute path', exit 1, for any set: entry).
(cd "$tmp/ext" && "$bin" run extends.yaml --out "$tmp/o9" --progress off >"$tmp/out" 2>"$tmp/err"); rc=$?
[ "$rc" = 0 ]; check "an extending world named without a folder runs (exit $rc: $(tail -c 200 "$tmp/err"))" $?
printf 'extends: world.yaml\nset:\n  duration: 0.3\n' > "$tmp/base/short.yaml"
(cd "$tmp/base" && "$bin" run short.yaml --set duration=0.2 --out "$tmp/o10" --progress off >"$tmp/out" 2>"$tmp/err"); rc=$?
[ "$rc" = 0 ]; check "... and one whose base is named without a folder, with a --set (exit $rc: $(tail -c 200 "$tmp/err"))" $?

# team.weight: 0 with 300 robots: a working run (rho(G^-1 T) = 0; it was "TridiagEigen: eigen decomposition failed").
expect_exit "team.weight 0 with 300 robots runs" 0 "$bin" run "$src/worlds/swarm_100.yaml" --set team.count=300 \
  --set team.weight=0 --set duration=0.1 --out "$tmp/w0" --progress off
grep -q "rho(G^-1 T) = 0 " "$tmp/err"; check "its rho is 0" $?

# An interrupted run with a slow encoder: the signal reaches formsim alone (ffmpeg in its own process group).
if command -v ffmpeg >/dev/null; then
  for sig in INT:130 TERM:143; do
    rm -rf "$tmp/vid"
    # 6 s into a run of 200 s of video (6000 frames at veryslow: minutes on any machine), after its start-up
    # even on a sanitizer build.
    timeout -s "${sig%%:*}" 6 "$bin" run "$src/worlds/paper_three_robots.yaml" --set duration=200 --out "$tmp/vid" \
      --video "$tmp/vid/v.mp4" --preset veryslow --width 640 --height 360 --progress off >"$tmp/vid.log" 2>&1; rc=$?
    [ "$rc" = "${sig#*:}" ]; check "SIG${sig%%:*} during --video --preset veryslow exits ${sig#*:} (got $rc: $(tail -c 200 "$tmp/vid.log"))" $?
    [ "$(status_of "$tmp/vid/run.json")" = interrupted ]; check "SIG${sig%%:*}: run.json says interrupted" $?
    [ ! -e "$tmp/vid/v.mp4" ]; check "SIG${sig%%:*}: no video posing as complete" $?
  done
else
  echo "run_files_test: ffmpeg not installed: the interrupted-encoder cases are skipped"
fi

finish run_files_test
