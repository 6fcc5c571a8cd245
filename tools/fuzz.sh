#!/usr/bin/env bash
# Builds the libFuzzer harnesses (preset fuzz: clang, ASan, UBSan) and runs each for SECONDS (default 60),
# one after the other: bash tools/fuzz.sh [SECONDS] [HARNESS...]. Seeds: fuzz/corpus/<h> and
# fuzz/regressions/<h>; new inputs go to <tree>/corpus/<h>, a crasher to <tree>/artifacts/<h>/.
# <tree> is build-fuzz (configured here with the preset fuzz), or FORMSIM_FUZZ_TREE: an already configured
# clang tree with FORMSIM_BUILD_FUZZERS=ON (CI uses its asan tree, tools/ci-full.sh), only built here.
# Exits 1 if any harness finds a crash, a leak, undefined behaviour, a hang or an uncaught exception.
# FORMSIM_FUZZ_SEED=N passes libFuzzer -seed=N (unset: libFuzzer draws one; it is printed either way). A seed
# starts the same mutations but does not make a run repeatable: two runs of one seed drift apart (measured,
# cause not isolated: fuzz/README.md). What makes a finding repeatable is its
# input: on a finding this prints the input in base64 (up to 64 KiB), so that a CI log alone reproduces it.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
harnesses=("$@")
if [ "${#harnesses[@]}" -eq 0 ]; then harnesses=(world urdf dmpc_problem run_data exchange); fi

tree="${FORMSIM_FUZZ_TREE:-build-fuzz}"
if [ -z "${FORMSIM_FUZZ_TREE:-}" ]; then
  launcher=()
  # ccache for a new tree only: a tree configured without it is left as it is (no rebuild).
  if command -v ccache >/dev/null && [ ! -f build-fuzz/CMakeCache.txt ]; then
    launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  cmake --preset fuzz "${launcher[@]}" >/dev/null
fi
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build "$tree" --target "${targets[@]}" -j "$(nproc)"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
seed="${FORMSIM_FUZZ_SEED:-0}"  # libFuzzer: 0 = draw one
case "$seed" in ''|*[!0-9]*) echo "fuzz.sh: FORMSIM_FUZZ_SEED must be a non-negative integer, not '$seed'" >&2; exit 2;; esac
failed=()
for h in "${harnesses[@]}"; do
  work="$tree/corpus/$h" artifacts="$tree/artifacts/$h"
  mkdir -p "$work" "$artifacts"
  dict=()
  if [ -f "fuzz/dict/$h.dict" ]; then dict=(-dict="fuzz/dict/$h.dict"); fi
  log="$tree/fuzz_$h.log"
  echo "== fuzz_$h: ${seconds} s (log $log)"
  start=$(date +%s)
  rc=0
  "$tree/fuzz/fuzz_$h" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -seed="$seed" -artifact_prefix="$artifacts/" "${dict[@]}" "$work" "fuzz/corpus/$h" "fuzz/regressions/$h" >"$log" 2>&1 || rc=$?
  # The last status line: "#N DONE cov: C ft: F corp: ... exec/s: E ..."
  status=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  used_seed=$(sed -n 's/^INFO: Seed: \([0-9]*\)$/\1/p' "$log" | head -n 1)
  echo "   fuzz_$h: $(( $(date +%s) - start )) s, exit $rc, seed ${used_seed:-?}: ${status:-no status line}"
  if [ "$rc" -ne 0 ]; then
    failed+=("$h")
    # The report from its first line (with the top of its stacks, so that a CI log alone says where), then
    # where the input went, and the input itself.
    sed -n '/ERROR\|runtime error\|fuzz: /,$p' "$log" | grep -vE '^\s*$' | head -n 40 | sed 's/^/   /' || true
    input=$(ls -t "$artifacts"/* 2>/dev/null | head -n 1 || true)
    if [ -n "$input" ]; then
      bytes=$(stat -c %s "$input")
      if [ "$bytes" -le 65536 ]; then
        echo "   input $(basename "$input"), $bytes bytes, base64 (base64 -d > input; $tree/fuzz/fuzz_$h input):"
        base64 -w 76 "$input" | sed 's/^/   | /'
      else
        echo "   input $(basename "$input"): $bytes bytes, too long to print"
      fi
    fi
  fi
done
if [ "${#failed[@]}" -gt 0 ]; then
  echo "fuzz: FINDINGS in ${failed[*]} (crashers in $tree/artifacts/; record them in fuzz/regressions/)"
  exit 1
fi
echo "fuzz: no findings in ${harnesses[*]} (${seconds} s each)"
