#!/bin/bash
# One symflow batch as a Slurm job array: task I runs static shard I of SYMFLOW_SHARDS.
# Every task reads and writes the same OUT and CACHE on a shared filesystem.
#
#   export SYMFLOW_SHARDS=4 INPUTS=/shared/meshes OUT=/shared/run CACHE=/shared/cache
#   jid=$(sbatch --parsable --array=0-$((SYMFLOW_SHARDS - 1)) --export=ALL symflow-array.sbatch)
#   sbatch --dependency=afterok:$jid --export=ALL symflow-merge.sbatch
#
# Rerun shard 2 alone (its finished stages come from CACHE): sbatch --array=2 --export=ALL symflow-array.sbatch
#SBATCH --job-name=symflow
#SBATCH --cpus-per-task=2
#SBATCH --output=symflow-%A_%a.log
set -euo pipefail
: "${SYMFLOW_SHARDS:?the number of shards (the array is 0 to SYMFLOW_SHARDS-1)}"
: "${INPUTS:?mesh files, folders or a list file (space-separated)}"
: "${OUT:?the shared output folder}"
: "${CACHE:?the shared checkpoint folder}"
export SYMFLOW_SHARDS
# shellcheck disable=SC2086  # INPUTS is a list of paths
exec "${SYMFLOW:-symflow}" --threads "${SLURM_CPUS_PER_TASK:-1}" run "${PIPELINE:-default}" $INPUTS \
  --out "$OUT" --cache "$CACHE" --shard auto ${SYMFLOW_ARGS:-}
