#!/usr/bin/env bash
# The cluster workflow of docs/REPRODUCE.md against a real Slurm: starts munged, slurmctld
# and slurmd for one node on this machine (no systemd, no cgroups; everything in a scratch
# folder, on ports of its own), submits docs/slurm-reproduce.sh as a 2-task array with
# small settings, kills both tasks mid-run, checks that the `afterany` merge then fails
# loudly, requeues one task and resubmits the other alone (`sbatch --array=1`), merges
# again and checks the merged campaign equals an unsharded run byte for byte. It stops the
# daemons it started and removes its folder, whatever happens.
#
#   scripts/slurm-test.sh [SWARM]     # SWARM: the binary [target/release/swarm]
#
# Needs root and Debian's slurm-wlm and munge (scripts/install-test-deps.sh installs them).
# Fails, saying why, where Slurm cannot be started. About 40 s on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
swarm=$(realpath "${1:-target/release/swarm}")
limit=${SLURM_TEST_LIMIT:-600} # seconds for the whole test
started=$SECONDS

die() {
  say "FAILED: $*" >&2
  for f in "${tmp:-/nonexistent}"/*.log "${tmp:-/nonexistent}"/run/*.log; do
    [ -f "$f" ] && { echo "--- $f (last lines)" >&2; tail -n 15 "$f" >&2; }
  done
  exit 1
}
[ -x "$swarm" ] || die "no swarm binary at $swarm (cargo build --release)"
for c in munged slurmctld slurmd sbatch squeue scontrol sacct; do
  command -v "$c" >/dev/null || die "$c not found: install slurm-wlm and munge (scripts/install-test-deps.sh)"
done
[ "$(id -u)" = 0 ] || die "needs root, to run slurmd and munged as this machine's daemons would"

tmp=$(mktemp -d /tmp/swarm-slurm.XXXXXX)
pids=()
cleanup() {
  set +e
  [ -n "${SLURM_CONF:-}" ] && scancel --quiet --user=root >/dev/null 2>&1
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null
  done
  # a job's processes outlive slurmd under proctrack/linuxproc only if slurmd was killed
  pkill -9 -f "$tmp/" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT

say() { echo "slurm-test: [$((SECONDS - started)) s] $*"; }
free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
wait_for() { # SECONDS WHAT COMMAND...
  local limit=$1 what=$2
  shift 2
  for _ in $(seq $((limit * 5))); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.2
  done
  die "timed out after ${limit}s waiting until $what"
}

# --- munge: its own key, socket and files
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/run"
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
munged --force --key-file="$tmp/munge/munge.key" --socket="$tmp/munge/munge.sock" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munged.log" \
  --seed-file="$tmp/munge/munge.seed" ||
  die "munged did not start"
pids+=("$(cat "$tmp/munge/munged.pid")")

# --- one node, this machine, two CPUs at most: what a small cluster node offers
host=$(hostname -s)
cpus=$(($(nproc) < 2 ? $(nproc) : 2))
mem_mb=$(($(awk '/MemTotal/{print $2}' /proc/meminfo) / 1024 / 2))
export SLURM_CONF=$tmp/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=swarmtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/munge.sock
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
JobRequeue=1
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >"$tmp/slurmctld.out" 2>&1 &
pids+=($!)
wait_for 30 "slurmctld answers" scontrol ping
slurmd -D -f "$SLURM_CONF" -N "$host" >"$tmp/slurmd.out" 2>&1 &
pids+=($!)
idle() { sinfo -h -n "$host" -o %T | grep -qx idle; }
wait_for 60 "the node is idle" idle
say "one-node Slurm up ($host, $cpus CPUs) in $((SECONDS - started)) s"

# --- the array, as documented, with small settings; the CPUs fit the node
settings=(EXPERIMENTS="table-bases d0-sweep" REPLICATES=2 DURATION=300)
# a progress line every second (10 s by default), so these short tasks log some
export SWARM=$swarm CAMPAIGN=$tmp/run/campaign SWARM_PROGRESS_EVERY_S=1 "${settings[@]}"
cd "$tmp/run"
submit() { sbatch --parsable --export=ALL "$@" | cut -d';' -f1; }
array=$(submit --array=1-2 --cpus-per-task=1 "$repo/docs/slurm-reproduce.sh")
merge=$(submit --dependency=afterany:"$array" "$repo/docs/slurm-merge.sh")
say "array $array and merge $merge submitted"

state() { scontrol show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1 | cut -d= -f2; }
ended() { case $(state "$1") in COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) return 0 ;; esac; return 1; }
trials() { local f=$CAMPAIGN/shard-$1/trials.csv; [ -f "$f" ] && echo $(($(wc -l <"$f") - 1)) || echo 0; }

# --- kill both tasks mid-run (their swarm processes, as a crash or an OOM kill would);
# task 1 is then recovered by resubmitting it alone, task 2 by requeueing it
under_way() { [ "$(state "${array}_$1")" = RUNNING ] && [ "$(trials "$1")" -ge 5 ]; }
for k in 1 2; do
  wait_for 120 "task $k is running and has finished a few trials" under_way "$k"
done
declare -A kept
for k in 1 2; do
  pkill -KILL -f -- "--out $CAMPAIGN/shard-$k\$" || die "no swarm process of task $k to kill"
  kept[$k]=$(trials "$k")
done
for k in 1 2; do
  wait_for 60 "task $k has ended" ended "${array}_$k"
  [ "$(state "${array}_$k")" = FAILED ] || die "task $k is $(state "${array}_$k") after the kill, not FAILED"
done
say "both tasks killed mid-run (after ${kept[1]} and ${kept[2]} trials): FAILED"

# --- the afterany merge runs and refuses the incomplete set, loudly
wait_for 120 "the first merge has ended" ended "$merge"
[ "$(state "$merge")" = FAILED ] || die "the merge with shards missing trials is $(state "$merge"), not FAILED"
grep -q "missing" "$tmp/run/merge-$merge.log" || die "the failed merge's log does not say what is missing"
[ ! -e "$CAMPAIGN/merged" ] || die "the refused merge wrote $CAMPAIGN/merged"
say "the merge refused the incomplete shards: $(grep -m1 missing "$tmp/run/merge-$merge.log")"

# --- recover: task 2 requeued (its start made eligible at once: Slurm holds a requeued
# job back about two minutes), task 1 resubmitted alone, the obvious way
scontrol requeue "${array}_2"
scontrol update JobId="${array}_2" StartTime=now >/dev/null 2>&1 || true
again=$(submit --array=1 --cpus-per-task=1 "$repo/docs/slurm-reproduce.sh")
completed() { [ "$(state "$1")" = COMPLETED ]; }
wait_for 300 "the requeued task 2 has completed" completed "${array}_2"
wait_for 300 "the resubmitted task 1 has completed" completed "${again}_1"
grep -q "restart 1" "$tmp/run/reproduce-${array}_2.log" ||
  die "task 2's log does not hold its second run (open-mode=append)"
for k in 1 2; do
  log=$tmp/run/reproduce-${array}_$k.log
  [ "$k" = 1 ] && log=$tmp/run/reproduce-${again}_1.log
  grep -q "task $k of 2" "$log" || die "task $k's rerun did not see 2 shards: $(cat "$log")"
  grep -q "progress:" "$log" || die "task $k's log has no progress line: $(tail -3 "$log")"
  grep -q "${kept[$k]} already on record" "$log" ||
    die "task $k's rerun did not resume from the ${kept[$k]} trials on record: $(tail -3 "$log")"
done
merge2=$(submit "$repo/docs/slurm-merge.sh")
wait_for 120 "the second merge has ended" ended "$merge2"
[ "$(state "$merge2")" = COMPLETED ] || die "the merge of complete shards is $(state "$merge2")"
say "task 2 requeued and task 1 resubmitted resumed from their trials on record; the merge completed"

# --- the merged campaign equals an unsharded run
"$swarm" reproduce $EXPERIMENTS --seeds "1..=$REPLICATES" --duration "$DURATION" \
  --out "$tmp/run/whole" >"$tmp/run/whole.log" 2>&1 || die "the unsharded run failed"
diff -r "$tmp/run/whole" "$CAMPAIGN/merged" >"$tmp/run/diff.txt" ||
  die "the merged campaign differs from the unsharded run: $(head -c 2000 "$tmp/run/diff.txt")"
say "the merged campaign equals the unsharded run byte for byte"
[ $((SECONDS - started)) -le "$limit" ] || die "took $((SECONDS - started)) s, over the limit of $limit s"
