#!/usr/bin/env bash
# Builds the libFuzzer harnesses (preset fuzz: clang, ASan, UBSan) and runs each for SECONDS (default 60),
# one after the other: bash tools/fuzz.sh [SECONDS] [HARNESS...]. Seeds: fuzz/corpus/<h> and
# fuzz/regressions/<h>; new inputs go to build-fuzz/corpus/<h>, a crasher to build-fuzz/artifacts/<h>/.
# Exits 1 if any harness finds a crash, a leak, undefined behaviour, a hang or an uncaught exception.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
harnesses=("$@")
if [ "${#harnesses[@]}" -eq 0 ]; then harnesses=(world urdf dmpc_problem run_data); fi

launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake --preset fuzz "${launcher[@]}" >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build build-fuzz --target "${targets[@]}" -j "$(nproc)"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
failed=()
for h in "${harnesses[@]}"; do
  work="build-fuzz/corpus/$h" artifacts="build-fuzz/artifacts/$h"
  mkdir -p "$work" "$artifacts"
  dict=()
  if [ -f "fuzz/dict/$h.dict" ]; then dict=(-dict="fuzz/dict/$h.dict"); fi
  log="build-fuzz/fuzz_$h.log"
  echo "== fuzz_$h: ${seconds} s (log $log)"
  start=$(date +%s)
  rc=0
  "build-fuzz/fuzz/fuzz_$h" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "${dict[@]}" "$work" "fuzz/corpus/$h" "fuzz/regressions/$h" >"$log" 2>&1 || rc=$?
  # The last status line: "#N DONE cov: C ft: F corp: ... exec/s: E ..."
  status=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  echo "   fuzz_$h: $(( $(date +%s) - start )) s, exit $rc: ${status:-no status line}"
  if [ "$rc" -ne 0 ]; then
    failed+=("$h")
    grep -E 'ERROR|SUMMARY|runtime error|Test unit written|fuzz:' "$log" | head -n 20 | sed 's/^/   /' || true
  fi
done
if [ "${#failed[@]}" -gt 0 ]; then
  echo "fuzz: FINDINGS in ${failed[*]} (crashers in build-fuzz/artifacts/; record them in fuzz/regressions/)"
  exit 1
fi
echo "fuzz: no findings in ${harnesses[*]} (${seconds} s each)"
