#!/usr/bin/env bash
# A full disk, on a real one: small tmpfs mounts (needs root; CI runs as root - skipped with exit 77 and a
# reason otherwise). Issue 24: a run that fills the disk exited 1 but left run.json "running" beside an empty
# run.json.partial; `render --frames` onto a full disk exited 2 (bad input) instead of 1.
#   - formsim run into a 256 KiB folder: exit 1, run.json says "failed" (or is gone), never "running", and no
#     empty or cut run.json.partial / summary.json.partial;
#   - formsim render --frames into a 64 KiB folder: exit 1, no frame left half-written.
# Usage: disk_full_test.sh FORMSIM SOURCE_DIR
set -u
bin=$1; src=$2
if [ "$(id -u)" != 0 ]; then echo "disk_full_test: SKIPPED: needs root to mount a small tmpfs"; exit 77; fi
tmp=$(mktemp -d)
mounts=()
cleanup() { for m in "${mounts[@]}"; do umount "$m" 2>/dev/null; done; rm -rf "$tmp"; }
trap cleanup EXIT
small() {  # small DIR SIZE: a tmpfs of SIZE at DIR
  mkdir -p "$1"
  if ! mount -t tmpfs -o "size=$2" tmpfs "$1" 2>/dev/null; then echo "disk_full_test: SKIPPED: cannot mount a tmpfs here"; exit 77; fi
  mounts+=("$1")
}
. "$src/tests/integration/checks.sh"
status_of() { /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["status"])' "$1" 2>/dev/null; }
kin=$tmp/kinematic.yaml
sed "s|\.\./models/|$src/models/|" "$src/worlds/paper_three_robots_kinematic.yaml" > "$kin"

small "$tmp/full" 256k
expect_exit "a run that fills the disk is a runtime failure" 1 "$bin" run "$kin" --out "$tmp/full/run" --progress off
grep -q "No space left on device" "$tmp/err"; check "it says why: $(tail -c 300 "$tmp/err")" $?
st=$(status_of "$tmp/full/run/run.json")
[ "$st" = failed ] || [ ! -e "$tmp/full/run/run.json" ]; check "run.json says failed or is gone (got '${st}')" $?
[ "$st" != running ]; check "run.json does not say running" $?
[ ! -e "$tmp/full/run/run.json.partial" ] && [ ! -e "$tmp/full/run/summary.json.partial" ]
check "no run.json.partial or summary.json.partial left: $(ls "$tmp/full/run")" $?
[ ! -e "$tmp/full/run/trace.csv" ]; check "no trace.csv posing as complete" $?

# The same when the disk is already full when the run ends: run.json rewritten in place.
"$bin" run "$kin" --set duration=1 --out "$tmp/short" --progress off >/dev/null 2>&1
small "$tmp/frames" 64k
expect_exit "render --frames onto a full disk is a runtime failure, not bad input" 1 "$bin" render "$tmp/short" \
  --frames "$tmp/frames/f" --progress off
ls "$tmp/frames/f" | grep -q partial; [ $? -ne 0 ]; check "no frame left half-written: $(ls "$tmp/frames/f" | tail -3)" $?

finish disk_full_test
