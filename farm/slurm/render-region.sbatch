#!/bin/bash
# One task of a job array that renders one frame in tiles: task N renders
# tile N of a TXxTY grid over a WIDTHxHEIGHT image (row by row from the top
# left) to PART_PREFIX.tileN.exr, an EXR whose data window is the tile and
# whose display window the whole frame. assemble.sbatch joins them.
#
#   sbatch --array=0-(TX*TY-1) render-region.sbatch TX TY WIDTH HEIGHT FRAME TESSERA SCENE \
#          PART_PREFIX [OPTION...]
#SBATCH --job-name=tessera-region
set -euo pipefail
if [ "$#" -lt 8 ]; then
  echo "usage: render-region.sbatch TX TY WIDTH HEIGHT FRAME TESSERA SCENE PART_PREFIX [OPTION...]" >&2
  exit 2
fi
tx=$1 ty=$2 width=$3 height=$4 frame=$5 tessera=$6 scene=$7 prefix=$8
shift 8
tile=${SLURM_ARRAY_TASK_ID:?not run as a task of a job array}
col=$((tile % tx)) row=$((tile / tx))
# Integer edges: the tiles meet exactly and cover the frame.
x0=$((col * width / tx)) x1=$(((col + 1) * width / tx))
y0=$((row * height / ty)) y1=$(((row + 1) * height / ty))
echo "tessera-region: task ${SLURM_ARRAY_JOB_ID:-?}_${tile} on $(hostname -s): frame ${frame}, region ${x0},${y0},${x1},${y1}"
# As many threads as Slurm gave the task (unless the options say).
threads=()
if [ -n "${SLURM_CPUS_PER_TASK:-}" ] && [[ " $* " != *" --threads "* ]]; then
  threads=(--threads "$SLURM_CPUS_PER_TASK")
fi
exec "$tessera" render "$scene" --frames "$frame" --width "$width" --height "$height" \
  --region "${x0},${y0},${x1},${y1}" -o "${prefix}.tile${tile}.exr" --skip-existing "${threads[@]}" "$@"
