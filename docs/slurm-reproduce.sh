#!/bin/bash
# Runs `swarm reproduce all` as a Slurm job array: task K of N runs the K-th of N disjoint
# slices of the campaign into its own folder; a last job merges them into one report.
#
#   cargo build --release
#   sbatch docs/slurm-reproduce.sh                  # the array; prints its job id
#   sbatch --dependency=afterok:JOBID --wrap \
#     "target/release/swarm merge campaign/shard-* --out campaign/merged"
#
# A task that is preempted or times out can simply be requeued (`scontrol requeue`): it
# skips the trials its folder already holds. Every task must use the same --seeds,
# --duration and swarm build, or `swarm merge` refuses the folders. The log gets a
# progress line every 10 s.
#SBATCH --job-name=swarm-reproduce
#SBATCH --array=1-8
#SBATCH --cpus-per-task=4
#SBATCH --mem=2G
#SBATCH --time=00:20:00
#SBATCH --output=reproduce-%A_%a.log
set -euo pipefail

SWARM=${SWARM:-target/release/swarm}
CAMPAIGN=${CAMPAIGN:-campaign}
REPLICATES=${REPLICATES:-10}

"$SWARM" reproduce all \
  --seeds "1..=$REPLICATES" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
  --out "$CAMPAIGN/shard-${SLURM_ARRAY_TASK_ID}"
