#!/usr/bin/env bash
# A sweep as a Slurm job array on a real single-node cluster started here (Debian slurm-wlm + munge, as
# root, a private munge socket and free ports, every file in a scratch folder): `formsim sweep --emit
# slurm`, sbatch --wait, the per-task exit codes and output files, then the report must equal the one of
# the same sweep run by the local pool. Exit 77 (CTest SKIP_RETURN_CODE) with "SKIPPED: why" when the
# daemons cannot start here; never a silent pass.
# Usage: sweep_slurm_test.sh FORMSIM_BINARY SOURCE_DIR
set -u
bin=$1; src=$2
kSkip=77
tmp=$(mktemp -d)
. "$src/tests/integration/checks.sh"
skip() { echo "SKIPPED: $*"; exit "$kSkip"; }
cleanup() {
  for p in "$tmp"/slurmd.pid "$tmp"/slurmctld.pid "$tmp"/munged.pid; do
    [ -s "$p" ] && kill "$(cat "$p")" 2>/dev/null
  done
  sleep 0.5
  rm -rf "$tmp"
}
trap cleanup EXIT

[ "$(id -u)" -eq 0 ] || skip "the test cluster's daemons need root (slurmd runs tasks as their user)"
for t in munged slurmctld slurmd sbatch sinfo; do
  command -v "$t" >/dev/null || skip "$t not found: install slurm-wlm and munge (tools/install-deps.sh)"
done

# munge: a private key and socket, so that nothing of the machine's own munge (if any) is touched.
head -c 1024 /dev/urandom >"$tmp/munge.key"
chmod 400 "$tmp/munge.key"
munged --force --key-file="$tmp/munge.key" --socket="$tmp/munge.sock" --pid-file="$tmp/munged.pid" \
  --log-file="$tmp/munged.log" --seed-file="$tmp/munge.seed" >"$tmp/munged.out" 2>&1 \
  || skip "munged did not start: $(tail -c 300 "$tmp/munged.out" "$tmp/munged.log" 2>/dev/null | tr '\n' ' ')"

ports=$(/usr/bin/python3 -c 'import socket
s=[socket.socket() for _ in range(2)]
[x.bind(("127.0.0.1", 0)) for x in s]
print(" ".join(str(x.getsockname()[1]) for x in s))')
set -- $ports
mkdir -p "$tmp/state" "$tmp/spool"
cat >"$tmp/slurm.conf" <<EOF
ClusterName=formsimtest
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge.sock
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
SlurmctldPort=$1
SlurmdPort=$2
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=localhost CPUs=2 RealMemory=4000 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$tmp/slurm.conf
slurmctld -f "$SLURM_CONF" >"$tmp/slurmctld.out" 2>&1 || skip "slurmctld did not start: $(tail -c 300 "$tmp/slurmctld.out" "$tmp/slurmctld.log" 2>/dev/null | tr '\n' ' ')"
slurmd -f "$SLURM_CONF" >"$tmp/slurmd.out" 2>&1 || skip "slurmd did not start: $(tail -c 300 "$tmp/slurmd.out" "$tmp/slurmd.log" 2>/dev/null | tr '\n' ' ')"
kStartupS=30  # the daemons came up in about 3 s on this kind of machine (platform-facts); 10x for a loaded one
for _ in $(seq 1 $((kStartupS * 4))); do
  state=$(sinfo -h -N -o '%t' 2>/dev/null | head -1)
  [ "$state" = idle ] && break
  sleep 0.25
done
[ "$state" = idle ] || skip "the test node did not come up idle within $kStartupS s (state '$state'): $(tail -c 300 "$tmp/slurmd.log" 2>/dev/null | tr '\n' ' ')"

sed "s|^base: .*|base: $src/worlds/paper_three_robots.yaml|" "$src/tests/data/sweeps/small.yaml" >"$tmp/small.yaml"

"$bin" sweep "$tmp/small.yaml" --out "$tmp/s" --emit slurm --slurm-throttle 2 >"$tmp/emit.out" 2>&1
check "emit slurm exits 0: $(tail -c 300 "$tmp/emit.out")" $?
grep -q '^#SBATCH --array=0-5%2$' "$tmp/s/slurm/sweep.sbatch"; check "6 array tasks, at most 2 at a time" $?
kArrayTimeoutS=600  # 6 runs of 4 s simulated, about 2 s each on an idle core; generous for a loaded machine
timeout "$kArrayTimeoutS" sbatch --wait --parsable "$tmp/s/slurm/sweep.sbatch" >"$tmp/sbatch.out" 2>&1
check "sbatch --wait: the array ran and every task exited 0: $(tail -c 300 "$tmp/sbatch.out")" $?
job=$(head -1 "$tmp/sbatch.out" | cut -d';' -f1)
[ "$(ls "$tmp/s/slurm/logs/${job}_"*.out 2>/dev/null | wc -l)" -eq 6 ]; check "one output file per task" $?
[ "$(grep -l '"engine": "slurm"' "$tmp/s/exits/"*.json | wc -l)" -eq 6 ]; check "every run recorded by a Slurm task" $?
grep -q '"exit_code": 3' "$tmp/s/exits/"*.json; check "formsim's own exit code (3) is recorded" $?
"$bin" sweep "$tmp/small.yaml" --out "$tmp/s" --emit slurm >"$tmp/emit2.out" 2>&1
grep -q "every run is complete; nothing to submit" "$tmp/emit2.out"; check "re-emitting after the array: nothing left to run" $?

# A failing task: its world made unreadable, the task's exit code is formsim's (2) and Slurm sees it.
"$bin" sweep "$tmp/small.yaml" --out "$tmp/f" --emit slurm >/dev/null 2>&1
first=$(head -1 "$tmp/f/slurm/ids.txt")
echo "not: [a world" >"$tmp/f/worlds/$first.yaml"
timeout "$kArrayTimeoutS" sbatch --wait --parsable --array=0 "$tmp/f/slurm/sweep.sbatch" >"$tmp/sbatch_f.out" 2>&1
[ $? -ne 0 ]; check "sbatch --wait reports the failed task" $?
grep -q '"exit_code": 2' "$tmp/f/exits/$first.json"; check "the failed task's exit code is recorded" $?

# The same sweep on the local pool: the same report.
"$bin" sweep "$tmp/small.yaml" --out "$tmp/l" --jobs 2 >"$tmp/local.out" 2>&1; check "local pool" $?
"$bin" report "$tmp/s" --no-plots >/dev/null 2>&1; check "report of the Slurm run" $?
"$bin" report "$tmp/l" --no-plots >/dev/null 2>&1; check "report of the local run" $?
cmp "$tmp/s/report/cells.csv" "$tmp/l/report/cells.csv"; check "cells.csv: Slurm == local" $?
cut_timing() { /usr/bin/python3 -c 'import csv,sys; r=list(csv.reader(open(sys.argv[1]))); k=[i for i,h in enumerate(r[0]) if h not in ("wall_time_s","real_time_factor","time_per_step_us")]; [print(",".join(x[i] for i in k)) for x in r]' "$1"; }
[ "$(cut_timing "$tmp/s/report/runs.csv")" = "$(cut_timing "$tmp/l/report/runs.csv")" ]; check "runs.csv: Slurm == local but for timing" $?
for id in $(cat "$tmp/s/slurm/ids.txt"); do
  cmp -s "$tmp/s/runs/$id/trace.csv" "$tmp/l/runs/$id/trace.csv" || { echo "FAIL: trace.csv of $id differs"; fail=$((fail + 1)); }
done

finish sweep_slurm_test
