#!/bin/bash
# Merges the shards of docs/slurm-reproduce.sh into $CAMPAIGN/merged, once every task of
# the array has ended, however it ended:
#
#   sbatch --dependency=afterany:JOBID docs/slurm-merge.sh
#
# `afterany`, not `afterok`: a task that failed would leave an `afterok` job pending forever
# (DependencyNeverSatisfied), even after the task is requeued and finishes. This job
# instead fails loudly, exit 2 with the missing trials on stderr and in its log, when a
# shard is missing or incomplete; requeue that task (`scontrol requeue JOBID_K`) and, once
# it has finished, submit this script again. Same settings as the array (SWARM, CAMPAIGN).
#SBATCH --job-name=swarm-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=00:10:00
#SBATCH --output=merge-%j.log
#SBATCH --open-mode=append
set -euo pipefail

SWARM=${SWARM:-target/release/swarm}
CAMPAIGN=${CAMPAIGN:-campaign}

shopt -s nullglob
shards=("$CAMPAIGN"/shard-*)
if [ ${#shards[@]} -eq 0 ]; then
  echo "slurm-merge: no shard folders in $CAMPAIGN (is CAMPAIGN the array's?)" >&2
  exit 2
fi
echo "slurm-merge: merging ${#shards[@]} folders of $CAMPAIGN into $CAMPAIGN/merged"
"$SWARM" merge "${shards[@]}" --out "$CAMPAIGN/merged"
