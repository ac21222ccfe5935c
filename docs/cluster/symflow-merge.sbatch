#!/bin/bash
# The gather step of symflow-array.sbatch, submitted with --dependency=afterok:<array job>:
# one run.json, one trace.tsv and the batch symmetry space in OUT.
#SBATCH --job-name=symflow-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=symflow-merge-%j.log
set -euo pipefail
: "${OUT:?the shared output folder of the array job}"
exec "${SYMFLOW:-symflow}" merge "$OUT"
