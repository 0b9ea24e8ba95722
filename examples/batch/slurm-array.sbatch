#!/bin/bash
#SBATCH --job-name=clshade-batch
#SBATCH --array=0-15
#SBATCH --cpus-per-task=16
#SBATCH --time=01:00:00
# One shard of a clshade batch per array task (docs/batch.md, "Slurm job array"). Submit with
#   MANIFEST=/shared/shots/manifest.json OUT=/shared/shots/out sbatch slurm-array.sbatch
# (sbatch passes the environment on; options on sbatch's command line override the lines above).
# Resubmit the same way to retry: --skip-existing skips every output that is already whole.
set -euo pipefail
exec clshade batch "${MANIFEST:-/shared/shots/manifest.json}" -o "${OUT:-/shared/shots/out}" \
    --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" --skip-existing --quiet
