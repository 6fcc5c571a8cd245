#!/usr/bin/env bash
# The full CI pipeline, for a fresh Debian 12 machine as root (limit: 90 min on 2 cores). NOT YET what
# .ci/run runs: the asan build and suite and the fuzz build have not been timed on a quiet 2-core machine
# (the budget below is an estimate); .ci/run runs step 1 only until they are. Steps, each under its own
# `timeout` (a step that overruns fails and CI goes on to the next one):
#   1. the README's test command, bash tools/test.sh: installs the dependencies, builds the release
#      preset and runs its whole suite (which replays the fuzz corpus and every recorded crasher);
#   2. clang and its sanitizer/libFuzzer runtimes (tools/install-ci-deps.sh);
#   3. the asan preset (ASan + UBSan, -O1) built, then 4. its whole suite (tools/lsan.supp for Mesa);
#   5. each libFuzzer harness for FORMSIM_CI_FUZZ_SECONDS (default 60) from the committed corpus; any
#      crash, leak, UB report, hang or uncaught exception fails CI (tools/fuzz.sh).
# Ends with a summary of every step and every CTest run; exits non-zero if any step failed.
#
# Time budget for a quiet 2-core machine without a compiler cache, estimated (fuzz/README.md "CI time"
# has the measurements and their limits): dependencies 4 min, release build 13 + suite 3, clang 2, asan
# build 15 + suite 12, fuzz build 7 + 4 x 1 min of fuzzing: about 60 min. Each step's timeout is
# 1.2-2x its estimate and all of them together come to 86 min, so CI ends inside 90 min even if every
# step runs to its limit, and one overrunning step cannot hide the others' results.
set -uo pipefail
cd "$(dirname "$0")/.."  # tools/ -> the repository
export DEBIAN_FRONTEND=noninteractive
fuzz_seconds="${FORMSIM_CI_FUZZ_SECONDS:-60}"
logs=build-ci
mkdir -p "$logs"

status=0
summary=()
# step NAME MINUTES LOG COMMAND...: runs COMMAND under `timeout` (MINUTES, then SIGKILL 30 s later), its
# output shown and kept in LOG, and records the outcome (exit 124: the step timed out).
step() {
  local name="$1" minutes="$2" log="$3"
  shift 3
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
  summary+=("$(printf '%-34s %5d s  %s' "$name" "$secs" "$outcome")")
  return "$rc"
}

step "apt-get update" 5 "$logs/apt.log" apt-get update
step "release build + suite (test.sh)" 30 "$logs/release.log" bash tools/test.sh
step "install clang + runtimes" 4 "$logs/install-ci.log" bash tools/install-ci-deps.sh
if step "asan build" 20 "$logs/asan-build.log" \
     bash -c 'cmake --preset asan >/dev/null && cmake --build --preset asan -j "$(nproc)"'; then
  step "asan suite" 15 "$logs/asan-suite.log" ctest --preset asan
fi
# The fuzz build (about 7 min) plus 4 harnesses x fuzz_seconds, rounded up: 12 min at the default 60 s.
fuzz_minutes=$(( 8 + (4 * fuzz_seconds + 59) / 60 ))
step "fuzzers (${fuzz_seconds} s each)" "$fuzz_minutes" "$logs/fuzz.log" bash tools/fuzz.sh "$fuzz_seconds"

echo
echo "=============================== CI summary ==============================="
printf '%s\n' "${summary[@]}"
for suite in release asan-suite; do
  [ -f "$logs/$suite.log" ] || continue
  echo "--- $suite: $(grep -E 'tests passed|tests failed' "$logs/$suite.log" | tail -n 1)"
  sed -n '/The following tests FAILED/,$p' "$logs/$suite.log" | grep -E '^\s+[0-9]+ - ' || true
done
[ -f "$logs/fuzz.log" ] && grep -E '^   fuzz_[a-z_]+: [0-9]+ s, exit|^fuzz:' "$logs/fuzz.log"
if [ "$status" -eq 0 ]; then echo "CI: PASSED"; else echo "CI: FAILED"; fi
exit "$status"
