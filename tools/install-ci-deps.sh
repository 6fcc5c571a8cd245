#!/usr/bin/env bash
# Installs what CI needs beyond tools/install-deps.sh (Debian 12 packages): clang 14 and its compiler-rt
# (libFuzzer, ASan, UBSan runtimes) for the fuzzing build (preset fuzz, tools/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
PACKAGES=(clang libclang-rt-14-dev)  # clang: Debian 12's clang 14 as clang / clang++
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
