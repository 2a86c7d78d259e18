#!/bin/bash
# One task of a job array that renders a shot in chunks of frames.
#
#   sbatch --array=FIRST-LAST:CHUNK render-array.sbatch LAST CHUNK TESSERA SCENE OUT [OPTION...]
#
# Task SLURM_ARRAY_TASK_ID renders frames ID .. ID+CHUNK-1, clipped to LAST
# (passed explicitly: SLURM_ARRAY_TASK_MAX is the last index used, not the
# last frame). OUT holds a frame pattern (out/beauty.####.exr); OPTIONs go
# to `tessera render` as they are. --skip-existing: a requeued or
# resubmitted task only renders what is missing or truncated.
# --continue-on-error: one bad frame does not cost the rest of the chunk,
# and the task still fails (exit code of the first failure), naming it.
# SIGTERM (scancel, preemption, time limit) stops the render at the next
# stage and removes its temporary files: exit 143.
#
# submit.sh writes the sbatch command; see farm/slurm/README section in the
# main README ("Rendering a shot on a Slurm cluster").
#SBATCH --job-name=tessera-frames
set -euo pipefail
if [ "$#" -lt 5 ]; then
  echo "usage: render-array.sbatch LAST CHUNK TESSERA SCENE OUT [OPTION...]" >&2
  exit 2
fi
last=$1 chunk=$2 tessera=$3 scene=$4 out=$5
shift 5
first=${SLURM_ARRAY_TASK_ID:?not run as a task of a job array}
end=$((first + chunk - 1))
if [ "$end" -gt "$last" ]; then end=$last; fi
echo "tessera-frames: task ${SLURM_ARRAY_JOB_ID:-?}_${first} on $(hostname -s): frames ${first}-${end}"
# As many threads as Slurm gave the task (unless the options say).
threads=()
if [ -n "${SLURM_CPUS_PER_TASK:-}" ] && [[ " $* " != *" --threads "* ]]; then
  threads=(--threads "$SLURM_CPUS_PER_TASK")
fi
exec "$tessera" render "$scene" --frames "${first}-${end}" -o "$out" \
  --skip-existing --continue-on-error "${threads[@]}" "$@"
