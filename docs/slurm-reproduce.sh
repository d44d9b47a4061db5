#!/bin/bash
# Runs `swarm reproduce` as a Slurm job array: task K of an array 1-N runs the K-th of N
# disjoint slices of the campaign into $CAMPAIGN/shard-K; docs/slurm-merge.sh (submitted
# `--dependency=afterany:JOBID`) merges them. docs/REPRODUCE.md ("On a Slurm cluster")
# walks through submitting, watching, recovering a failed task and merging;
# scripts/slurm-test.sh does all of it on a one-node Slurm started for the test.
#
# FIRST, fit the resources to your nodes: --cpus-per-task below (trials run at once per
# task; 2 fits the smallest node, raise it on bigger ones: a request larger than any node
# pends forever as `PD (PartitionConfig)`), and the array size with SHARDS.
#
#   cargo build --release
#   sbatch docs/slurm-reproduce.sh                   # prints: Submitted batch job JOBID
#   sbatch --dependency=afterany:JOBID docs/slurm-merge.sh
#
# Settings (environment, e.g. `sbatch --export=ALL,REPLICATES=2 ...`; every task and the
# merge must see the same ones, or `swarm merge` refuses the folders):
#   SWARM        the binary                               [target/release/swarm]
#   CAMPAIGN     the campaign's folder                    [campaign]
#   EXPERIMENTS  which experiments, space-separated       [all]
#   REPLICATES   seeds 1..=REPLICATES                     [10, the paper's]
#   DURATION     simulated seconds per trial              [900, the paper's]
#   SHARDS       slices of the campaign: the array's size [read from $CAMPAIGN/shards, else
#                the array 1-N when it starts at 1 and steps by 1; set it for any other array]
#
# A task that failed, timed out or was preempted is rerun with `scontrol requeue JOBID_K`,
# or resubmitted alone with `sbatch --array=K docs/slurm-reproduce.sh` (SHARDS comes from
# $CAMPAIGN/shards): it skips the trials its folder already holds. The log gets a
# progress line every 10 s.
#SBATCH --job-name=swarm-reproduce
#SBATCH --array=1-8
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=reproduce-%A_%a.log
#SBATCH --open-mode=append
#SBATCH --requeue
set -euo pipefail

SWARM=${SWARM:-target/release/swarm}
CAMPAIGN=${CAMPAIGN:-campaign}
EXPERIMENTS=${EXPERIMENTS:-all}
REPLICATES=${REPLICATES:-10}
DURATION=${DURATION:-900}

fail() {
  echo "slurm-reproduce: $*" >&2
  exit 2
}

k=${SLURM_ARRAY_TASK_ID:?not a task of a job array: submit with sbatch --array=1-N}
mkdir -p "$CAMPAIGN"
if [ -z "${SHARDS:-}" ] && [ -s "$CAMPAIGN/shards" ]; then
  SHARDS=$(cat "$CAMPAIGN/shards")
fi
if [ -z "${SHARDS:-}" ]; then
  # only an array 1-N tells its size: a resubmitted `--array=K` or a stepped array does not
  if [ "${SLURM_ARRAY_TASK_MIN:-}" = 1 ] && [ "${SLURM_ARRAY_TASK_STEP:-1}" = 1 ] &&
    [ "${SLURM_ARRAY_TASK_MAX:-}" = "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
    SHARDS=$SLURM_ARRAY_TASK_MAX
  else
    fail "cannot tell the shard count from the array ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}:${SLURM_ARRAY_TASK_STEP:-1}; set SHARDS (sbatch --export=ALL,SHARDS=N ...)"
  fi
fi
case $SHARDS in '' | *[!0-9]*) fail "SHARDS must be a whole number, got '$SHARDS'" ;; esac
[ "$k" -ge 1 ] && [ "$k" -le "$SHARDS" ] || fail "task $k is outside the shards 1-$SHARDS"
# the first task records the count, so a lone resubmitted task uses the same one
if [ -s "$CAMPAIGN/shards" ]; then
  [ "$(cat "$CAMPAIGN/shards")" = "$SHARDS" ] ||
    fail "SHARDS=$SHARDS, but $CAMPAIGN/shards says $(cat "$CAMPAIGN/shards"): one campaign, one count"
else
  echo "$SHARDS" >"$CAMPAIGN/shards.$k" && mv -n "$CAMPAIGN/shards.$k" "$CAMPAIGN/shards"
  rm -f "$CAMPAIGN/shards.$k"
fi

echo "slurm-reproduce: task $k of $SHARDS (job ${SLURM_JOB_ID:-?}, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): $EXPERIMENTS, $REPLICATES replicates, $DURATION s"
# shellcheck disable=SC2086 # EXPERIMENTS is a list
"$SWARM" reproduce $EXPERIMENTS \
  --seeds "1..=$REPLICATES" \
  --duration "$DURATION" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$k/$SHARDS" \
  --out "$CAMPAIGN/shard-$k"
