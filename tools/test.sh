#!/usr/bin/env bash
# Quick start, command 2: installs dependencies, builds, and runs the whole test suite (CTest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh
ctest --preset release "$@"
