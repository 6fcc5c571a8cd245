#!/usr/bin/env bash
# The CI pipeline, the one place its steps and limits are written; .ci/run execs it. For a fresh 2-core
# Debian 12 machine as root, no compiler cache; CI's limit is 90 min. Steps, in order, each under its own
# `timeout` (then SIGKILL 30 s later) so that one overrunning step fails alone and the others still report:
#   1. apt-get update;
#   2. the README's test command, bash tools/test.sh (unchanged): installs the dependencies, builds the
#      release preset and runs its whole suite (which replays the fuzz corpus and every recorded crasher);
#   3. clang and its sanitizer/libFuzzer runtimes (tools/install-ci-deps.sh);
#   4. the asan preset (clang, ASan + UBSan, -O1 -g; no Python module, see CMakePresets.json) built with
#      FORMSIM_BUILD_FUZZERS=ON, so that the same tree also holds the 5 libFuzzer harnesses (the libraries
#      are compiled once for both: a separate fuzz build would cost another ~9 min), then
#   5. its whole suite (tools/lsan.supp: Mesa's own leak only; a sanitizer report exits 86 and fails it);
#   6. each of the 5 harnesses for FORMSIM_CI_FUZZ_SECONDS (default 60) from the committed corpus and
#      regressions (FORMSIM_FUZZ_TREE=build-asan tools/fuzz.sh; a seed libFuzzer draws, or FORMSIM_CI_FUZZ_SEED;
#      on a finding the log holds the report and the input in base64); a crash, leak, UB report, hang or
#      uncaught exception fails CI.
# The log ends with a summary: every step's time, limit and outcome, each suite's pass/fail line and
# failed tests, each harness's last libFuzzer status line. Exit status: 0 only if every step passed.
#
# Limits = a measurement x a margin (fuzz/README.md, "CI time", has the commands and load averages).
# Measured on 2026-12-16: the release CI (apt-get update + test.sh on CI's fresh 2-core Debian 12 machine)
# took 975-1012 s; steps 4-6 were timed in a fresh clone without a compiler cache on the 2-core development
# machine at a load of 1-2 (15:24-16:16 UTC). Limits in minutes, with their basis:
lim_apt=2         # apt-get update: 12 s measured (2 CPU-s); network-bound, so 10x
lim_release=24    # tools/test.sh: 1012 s measured by CI (with apt-get update and the dependencies) x 1.4
lim_clang=4       # clang + libclang-rt-14-dev (65-100 MB of .debs): not measurable here (installed); estimate
lim_asan_build=40 # asan tree + harnesses: 1718 s measured (2657 CPU-s) x 1.4, the release step's margin
lim_asan_suite=27 # asan suite: 1146 s measured (1939 CPU-s; 380 tests) x 1.4
fuzz_seconds="${FORMSIM_CI_FUZZ_SECONDS:-60}"
fuzz_seed="${FORMSIM_CI_FUZZ_SEED:-0}"  # 0: libFuzzer draws one (a fixed seed does not make a run repeatable)
# fuzzers: 5 x fuzz_seconds (libFuzzer stops itself) + loading the corpus and the no-op rebuild: 248 s
# measured at 60 s with 4 harnesses (8 s beyond the 240 s of fuzzing); 2 min of slack. fuzz_exchange (the
# controller boundary) is the fifth.
lim_fuzz=$(( 2 + (5 * fuzz_seconds + 59) / 60 ))
# The limits add up to 104 min at the default 60 s, the measurements to 70 min. So that the summary is always
# printed before CI's own 90-min kill, the whole pipeline also has a budget (FORMSIM_CI_BUDGET_MIN, default
# 86 min from the start of this script): no step's limit runs past what is left of it.
budget_min="${FORMSIM_CI_BUDGET_MIN:-86}"
set -uo pipefail
cd "$(dirname "$0")/.."  # tools/ -> the repository
export DEBIAN_FRONTEND=noninteractive
logs=build-ci
mkdir -p "$logs"

status=0
summary=()
# step NAME MINUTES LOG COMMAND...: runs COMMAND under `timeout`, its output shown and kept in LOG, and
# records the outcome (exit 124 or 137: the step timed out). Returns COMMAND's exit status.
t_begin=$(date +%s)
step() {
  local name="$1" minutes="$2" log="$3"
  shift 3
  local left=$(( budget_min - ($(date +%s) - t_begin) / 60 ))
  if [ "$left" -lt "$minutes" ]; then minutes=$(( left > 1 ? left : 1 )); name="$name [capped by the CI budget]"; fi
  echo "=== $name (limit ${minutes} min)"
  local start rc
  start=$(date +%s)
  timeout --kill-after=30 "${minutes}m" "$@" 2>&1 | tee "$log"
  rc=${PIPESTATUS[0]}
  local secs=$(( $(date +%s) - start ))
  local outcome=ok
  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then outcome="TIMED OUT after ${minutes} min"; status=1
  elif [ "$rc" -ne 0 ]; then outcome="FAILED (exit $rc)"; status=1; fi
  echo "=== $name: $outcome, ${secs} s"
  summary+=("$(printf '%-34s %5d s  %-6s %s' "$name" "$secs" "(${minutes}m)" "$outcome")")
  return "$rc"
}
# not_run NAME WHY: a step skipped because the one it needs failed (counts as a failure already).
not_run() { summary+=("$(printf '%-34s %7s  %-6s %s' "$1" "-" "" "NOT RUN: $2")"); }

step "apt-get update" "$lim_apt" "$logs/apt.log" apt-get update
step "release build + suite (test.sh)" "$lim_release" "$logs/release.log" bash tools/test.sh
if step "install clang + runtimes" "$lim_clang" "$logs/install-ci.log" bash tools/install-ci-deps.sh; then
  clang_ok=1
else
  clang_ok=0
fi
if [ "$clang_ok" -eq 0 ]; then
  not_run "asan build" "clang is not installed"
  not_run "asan suite" "clang is not installed"
  not_run "fuzzers" "clang is not installed"
elif step "asan build (+ fuzz harnesses)" "$lim_asan_build" "$logs/asan-build.log" \
     bash -c 'cmake --preset asan -DFORMSIM_BUILD_FUZZERS=ON && cmake --build --preset asan -j "$(nproc)"'; then
  step "asan suite" "$lim_asan_suite" "$logs/asan-suite.log" ctest --preset asan
  step "fuzzers (${fuzz_seconds} s each)" "$lim_fuzz" "$logs/fuzz.log" \
    env FORMSIM_FUZZ_TREE=build-asan FORMSIM_FUZZ_SEED="$fuzz_seed" bash tools/fuzz.sh "$fuzz_seconds"
else
  not_run "asan suite" "the asan build failed"
  not_run "fuzzers" "the asan build failed"
fi

echo
echo "=============================== CI summary ==============================="
printf '%-34s %7s  %-6s %s\n' "step" "time" "limit" "outcome"
printf '%s\n' "${summary[@]}"
for suite in release asan-suite; do
  [ -f "$logs/$suite.log" ] || continue
  line=$(grep -E 'tests passed|tests failed' "$logs/$suite.log" | tail -n 1)
  echo "--- $suite: ${line:-no CTest summary line (the step ended before its tests did)}"
  sed -n '/The following tests FAILED/,$p' "$logs/$suite.log" | grep -E '^\s+[0-9]+ - ' || true
done
if [ -f "$logs/fuzz.log" ]; then
  echo "--- fuzzers:"
  grep -E '^   fuzz_[a-z_]+: [0-9]+ s, exit|^fuzz:' "$logs/fuzz.log" || echo "   (no harness finished)"
  # A finding's first report line and its input (base64), so that the end of the log alone reproduces it.
  grep -E '^   ==[0-9]+== ?ERROR|^   [^ ].*runtime error|^   input |^   \| ' "$logs/fuzz.log" | head -n 120 || true
fi
if [ "$status" -eq 0 ]; then echo "CI: PASSED"; else echo "CI: FAILED"; fi
exit "$status"
