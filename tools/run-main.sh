#!/usr/bin/env bash
# Quick start, command 1: installs dependencies, builds, and runs the main job: the paper's scenario
# (worlds/paper_three_robots.yaml, formsim run's default) -> runs/main/ with the trace, formation.csv,
# summary.json (metrics), run.json, video.mp4 (rendered while simulating) and plots/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh
bin=build/src/apps/formsim
out=runs/main
mkdir -p "$out"
"$bin" run --out "$out" --video "$out/video.mp4" "$@"
"$bin" plot "$out"
echo
echo "main job done: $out"
ls -l "$out" "$out/plots"
/usr/bin/python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for e in s["edges"]:
    f = e["formation_error_m"]
    print(f"formation error {e['i']}-{e['j']}: RMS over the last 10 s {f['rms_last_10s']*1000:.2f} mm, "
          f"settled (< 1 cm) at {f['settle_time_s']} s")
PY
