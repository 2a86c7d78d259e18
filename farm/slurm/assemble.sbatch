#!/bin/bash
# Joins the tiles of a region job into the whole frame; submitted with
# --dependency=afterok:REGION_JOB --kill-on-invalid-dep=yes, so it runs
# only when every tile succeeded (and is cancelled otherwise).
#
#   sbatch --dependency=afterok:JOB assemble.sbatch TESSERA FULL.exr PART.exr...
#SBATCH --job-name=tessera-assemble
set -euo pipefail
if [ "$#" -lt 3 ]; then
  echo "usage: assemble.sbatch TESSERA FULL.exr PART.exr..." >&2
  exit 2
fi
tessera=$1 full=$2
shift 2
echo "tessera-assemble: job ${SLURM_JOB_ID:-?} on $(hostname -s): $# parts -> ${full}"
exec "$tessera" assemble -o "$full" "$@"
