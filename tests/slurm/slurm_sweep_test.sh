#!/usr/bin/env bash
# The sbatch script of docs/sweeps.md, really run: starts a single-node Slurm (slurmctld, slurmd,
# munged: everything in a scratch folder, nothing of the system's configuration touched), submits a
# sweep as a job array of 4 tasks with that script, waits for it, merges the folder and compares
# its summary with the same sweep run locally. Stops the daemons it started.
#
# Usage: slurm_sweep_test.sh COUNTERPOISE_BINARY SOURCE_DIR WORK_DIR
# Exit codes: 0 pass, 1 fail, 77 skipped (Slurm cannot be started here; the reason is printed).
set -euo pipefail

cli=$1
source_dir=$2
work=$3
skip() { echo "SKIPPED: $*" >&2; exit 77; }
fail() { echo "FAILED: $*" >&2; exit 1; }

for tool in slurmctld slurmd sbatch scontrol sinfo munged mungekey runuser; do
  command -v "$tool" >/dev/null || skip "$tool not found: install slurm-wlm and munge (scripts/install-deps)"
done
[ "$(id -u)" -eq 0 ] || skip "slurmd must run as root (SlurmdUser=root) and this test is not root"
id munge >/dev/null 2>&1 || skip "no user 'munge' (the munge package creates it)"

rm -rf "$work"
mkdir -p "$work"/{munge,munge-run,slurm/state,slurm/spool,sweep}
work=$(cd "$work" && pwd)
pids=()
cleanup() {
  # Only the daemons this test started, by the pids they wrote.
  for f in "$work/slurm/slurmd.pid" "$work/slurm/slurmctld.pid" "$work/munge-run/munged.pid"; do
    if [ -s "$f" ]; then kill "$(cat "$f")" 2>/dev/null || true; fi
  done
  sleep 1
  for f in "$work/slurm/slurmd.pid" "$work/slurm/slurmctld.pid" "$work/munge-run/munged.pid"; do
    if [ -s "$f" ] && kill -0 "$(cat "$f")" 2>/dev/null; then kill -9 "$(cat "$f")" 2>/dev/null || true; fi
  done
}
trap cleanup EXIT

# munge: its own key, socket, pid, log and seed files, owned by the munge user.
mungekey --create --keyfile="$work/munge/munge.key" >/dev/null 2>&1 || skip "mungekey cannot create a key"
chown -R munge: "$work/munge" "$work/munge-run"
chmod 700 "$work/munge"
chmod 755 "$work/munge-run"  # clients must reach the socket
chmod 400 "$work/munge/munge.key"
socket="$work/munge-run/munge.socket"
runuser -u munge -- munged --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge-run/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munged.seed" 2>"$work/munge/start.err" ||
  skip "munged does not start: $(cat "$work/munge/start.err")"

host=$(hostname -s)
cpus=$(nproc)
cat >"$work/slurm/slurm.conf" <<CONF
ClusterName=counterpoise-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=$work/slurm/state
SlurmdSpoolDir=$work/slurm/spool
SlurmctldPidFile=$work/slurm/slurmctld.pid
SlurmdPidFile=$work/slurm/slurmd.pid
SlurmctldLogFile=$work/slurm/slurmctld.log
SlurmdLogFile=$work/slurm/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
echo "CgroupPlugin=autodetect" >"$work/slurm/cgroup.conf"
export SLURM_CONF="$work/slurm/slurm.conf"

slurmctld -i >"$work/slurm/slurmctld.out" 2>&1 || skip "slurmctld does not start: $(tail -3 "$work/slurm/slurmctld.log" 2>/dev/null)"
slurmd >"$work/slurm/slurmd.out" 2>&1 || skip "slurmd does not start: $(tail -3 "$work/slurm/slurmd.log" 2>/dev/null)"
for _ in $(seq 60); do
  state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
  case "$state" in idle*|mix*|alloc*) break ;; esac
  sleep 0.5
done
case "${state:-}" in idle*|mix*|alloc*) ;; *) skip "the Slurm node did not come up (state '${state:-none}'): $(tail -3 "$work/slurm/slurmd.log" 2>/dev/null)" ;; esac
echo "slurm: node $host up with $cpus CPUs"

# The sweep: 8 short pendulum runs, so 2 per array task.
cat >"$work/sweep/pendulum_sweep.yaml" <<YAML
base: $source_dir/experiments/examples/pendulum.yaml
set: {duration: 0.5, plant.pendulum.push.start: 0.1}
grid:
  plant.pendulum.push.force: [0, 10, 20, 30]
seeds: 2
YAML

# The script exactly as docs/sweeps.md shows it.
sed -n '/<!-- sbatch-script:begin -->/,/<!-- sbatch-script:end -->/p' "$source_dir/docs/sweeps.md" |
  sed '1,/^```sh$/d;/^```$/,$d' >"$work/sweep/sweep.sbatch"
grep -q '^#SBATCH --array=0-3' "$work/sweep/sweep.sbatch" || fail "no sbatch script with --array=0-3 found in docs/sweeps.md"

cd "$work/sweep"
echo "slurm: submitting $work/sweep/sweep.sbatch"
timeout 300 sbatch --wait --export="ALL,COUNTERPOISE=$cli,SWEEP=$work/sweep/pendulum_sweep.yaml,OUT=$work/sweep/cluster" \
  sweep.sbatch || { cat "$work"/sweep/*.log 2>/dev/null || true; fail "the job array did not finish successfully"; }

logs=$(ls "$work"/sweep/counterpoise-sweep-*.log 2>/dev/null | wc -l)
[ "$logs" -ge 4 ] || fail "expected 4 task logs, found $logs"
for n in 1 2 3 4; do
  grep -q "slice $n/4" "$work"/sweep/counterpoise-sweep-*.log || fail "no task ran slice $n/4"
done

"$cli" sweep --merge "$work/sweep/cluster" || fail "merge: not every run is complete"
"$cli" sweep "$work/sweep/pendulum_sweep.yaml" --jobs 2 --out "$work/sweep/local" >/dev/null 2>&1 || fail "local sweep failed"
cmp "$work/sweep/cluster/summary.csv" "$work/sweep/local/summary.csv" ||
  { diff "$work/sweep/cluster/summary.csv" "$work/sweep/local/summary.csv" | head -20; fail "the merged summary differs from the local sweep's"; }
rows=$(($(wc -l <"$work/sweep/cluster/summary.csv") - 1))
[ "$rows" -eq 8 ] || fail "expected 8 rows in the summary, found $rows"
echo "slurm: 4 array tasks, 8 runs merged; summary equal to the local sweep's"
