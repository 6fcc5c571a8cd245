#!/usr/bin/env bash
# Quick start, command 1: installs dependencies, builds, and runs the main job: the default world
# (formsim run with no world) -> runs/<world>/ with trace, run.json, scene, and (when the renderer is
# built) the video and the plots.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh
bin=build/src/apps/formsim
out=runs/main
"$bin" run --out "$out" "$@"
if "$bin" --help | grep -q "^  render"; then "$bin" render "$out" --video "$out/video.mp4"; fi
if "$bin" --help | grep -q "^  plot"; then "$bin" plot "$out"; fi
echo "main job done: $out"
ls -l "$out"
