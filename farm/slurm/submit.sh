#!/bin/bash
# Submits a shot to Slurm with the job scripts next to this one, and waits
# for jobs. Prints the job ids it submitted on stdout (one line).
#
#   submit.sh frames [OPTION...] SCENE FIRST-LAST OUT_PATTERN [-- RENDER_OPTION...]
#       a job array of chunks: task ID renders ID..ID+CHUNK-1 (clipped to LAST)
#       prints: frames JOBID
#   submit.sh region [OPTION...] SCENE FRAME WIDTHxHEIGHT FULL.exr [-- RENDER_OPTION...]
#       a job array of one task per tile (FULL.tileN.exr next to FULL.exr),
#       then an afterok job that assembles them into FULL.exr
#       prints: region JOBID assemble JOBID
#   submit.sh wait [--timeout SEC] JOBID...
#       waits until the jobs (every array task) have ended; exit 0 when all
#       completed, 1 when any failed, was cancelled or timed out (each such
#       task is named on stderr), 124 on --timeout
#
# OPTIONs of frames and region:
#   --chunk N         frames per array task (frames; default 10)
#   --tiles TXxTY     tile grid (region; default 2x2)
#   --logs DIR        one log per task: DIR/frames_JOB_TASK.log,
#                     DIR/region_JOB_TASK.log, DIR/assemble_JOB.log
#                     (default ./logs)
#   --tessera BIN     the tessera binary every node can run (default: tessera
#                     on PATH)
#   --sbatch ARG      passed to every sbatch (repeatable): --partition=...,
#                     --cpus-per-task=8, --time=1:00:00, --requeue, ...
#   --dry-run         print the sbatch commands instead of running them
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

die() { echo "submit.sh: $*" >&2; exit 2; }
abs() { realpath -m -- "$1"; }

cmd=${1:-}
[ -n "$cmd" ] || die "usage: submit.sh frames|region|wait ... (see the top of this file)"
shift

if [ "$cmd" = wait ]; then
  timeout=0
  if [ "${1:-}" = --timeout ]; then timeout=$2; shift 2; fi
  [ "$#" -gt 0 ] || die "wait needs job ids"
  start=$SECONDS
  while :; do
    active=0 failed=0
    report=()
    for job in "$@"; do
      # One line per job (and per array task once it has been started).
      while IFS= read -r line; do
        [ -n "$line" ] || continue
        state=$(sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' <<<"$line")
        id=$(sed -n 's/^JobId=\([0-9]*\).*/\1/p' <<<"$line")
        task=$(sed -n 's/.* ArrayTaskId=\([^ ]*\).*/\1/p' <<<"$line")
        code=$(sed -n 's/.* ExitCode=\([0-9:]*\).*/\1/p' <<<"$line")
        reason=$(sed -n 's/.* Reason=\([^ ]*\).*/\1/p' <<<"$line")
        name=$job${task:+_$task}
        case "$state" in
          COMPLETED) ;;
          PENDING|RUNNING|CONFIGURING|COMPLETING|SUSPENDED|REQUEUED|RESIZING|SIGNALING|STAGE_OUT)
            active=1 ;;
          *) failed=1; report+=("job $name (id $id): $state, exit code ${code%%:*}, reason $reason") ;;
        esac
      done < <(scontrol show job -o "$job" 2>/dev/null || echo "JobId=$job JobState=UNKNOWN")
    done
    if [ "$active" = 0 ]; then
      for r in "${report[@]+"${report[@]}"}"; do echo "submit.sh: $r" >&2; done
      exit "$failed"
    fi
    if [ "$timeout" != 0 ] && [ $((SECONDS - start)) -ge "$timeout" ]; then
      echo "submit.sh: jobs $* still running after ${timeout} s" >&2
      exit 124
    fi
    sleep 0.5
  done
fi

[ "$cmd" = frames ] || [ "$cmd" = region ] || die "unknown command '$cmd' (frames, region or wait)"
chunk=10 tiles=2x2 logs=./logs tessera=tessera dry=0
sbatch_args=()
while [ "$#" -gt 0 ]; do
  case "$1" in
    --chunk) chunk=$2; shift 2 ;;
    --tiles) tiles=$2; shift 2 ;;
    --logs) logs=$2; shift 2 ;;
    --tessera) tessera=$2; shift 2 ;;
    --sbatch) sbatch_args+=("$2"); shift 2 ;;
    --dry-run) dry=1; shift ;;
    --) break ;;
    -*) die "unknown option '$1'" ;;
    *) break ;;
  esac
done
npos=3
[ "$cmd" = region ] && npos=4
[ "$#" -ge "$npos" ] || die "$cmd needs $npos arguments (see the top of this file)"
pos=("${@:1:$npos}")
shift "$npos"
if [ "${1:-}" = -- ]; then shift; fi
render_options=("$@")
scene=$(abs "${pos[0]}")
if [[ "$tessera" == */* ]]; then tessera=$(abs "$tessera"); else
  tessera=$(command -v "$tessera") || die "no '$tessera' on PATH (give --tessera BIN)"
fi
[ -x "$tessera" ] || die "$tessera is not executable"
[ -f "$scene" ] || die "$scene: no such scene"
mkdir -p "$logs"
logs=$(abs "$logs")

run_sbatch() {
  if [ "$dry" = 1 ]; then
    printf '%q ' sbatch "$@" >&2
    echo >&2
    echo "DRYRUN"
  else
    sbatch --parsable "$@" | cut -d';' -f1
  fi
}
extra=("${sbatch_args[@]+"${sbatch_args[@]}"}")
opts=("${render_options[@]+"${render_options[@]}"}")

if [ "$cmd" = frames ]; then
  [[ "${pos[1]}" =~ ^(-?[0-9]+)-(-?[0-9]+)$ ]] || die "frames: FIRST-LAST expected, got '${pos[1]}'"
  first=${BASH_REMATCH[1]} last=${BASH_REMATCH[2]}
  [ "$first" -le "$last" ] || die "frames: ${pos[1]} ends before it starts"
  [ "$first" -ge 0 ] || die "frames: Slurm array indices start at 0; ${pos[1]} has negative frames"
  [[ "$chunk" =~ ^[1-9][0-9]*$ ]] || die "--chunk expects a whole number >= 1"
  out=$(abs "${pos[2]}")
  mkdir -p "$(dirname "$out")"
  job=$(run_sbatch "${extra[@]+"${extra[@]}"}" --array="${first}-${last}:${chunk}" \
        --output="$logs/frames_%A_%a.log" --chdir="$PWD" \
        "$here/render-array.sbatch" "$last" "$chunk" "$tessera" "$scene" "$out" \
        "${opts[@]+"${opts[@]}"}")
  echo "frames $job"
  exit 0
fi

frame=${pos[1]} size=${pos[2]}
[[ "$frame" =~ ^-?[0-9]+$ ]] || die "region: FRAME must be a frame number, got '$frame'"
[[ "$size" =~ ^([1-9][0-9]*)x([1-9][0-9]*)$ ]] || die "region: WIDTHxHEIGHT expected, got '$size'"
width=${BASH_REMATCH[1]} height=${BASH_REMATCH[2]}
[[ "$tiles" =~ ^([1-9][0-9]*)x([1-9][0-9]*)$ ]] || die "--tiles expects TXxTY, got '$tiles'"
tx=${BASH_REMATCH[1]} ty=${BASH_REMATCH[2]}
[ "$tx" -le "$width" ] && [ "$ty" -le "$height" ] || die "--tiles $tiles: more tiles than pixels"
full=$(abs "${pos[3]}")
[[ "$full" == *.exr ]] || die "region: FULL must end in .exr, got '${pos[3]}'"
mkdir -p "$(dirname "$full")"
prefix=${full%.exr}
count=$((tx * ty))
parts=()
for ((i = 0; i < count; ++i)); do parts+=("${prefix}.tile${i}.exr"); done
region=$(run_sbatch "${extra[@]+"${extra[@]}"}" --array="0-$((count - 1))" \
         --output="$logs/region_%A_%a.log" --chdir="$PWD" \
         "$here/render-region.sbatch" "$tx" "$ty" "$width" "$height" "$frame" "$tessera" \
         "$scene" "$prefix" "${opts[@]+"${opts[@]}"}")
assemble=$(run_sbatch "${extra[@]+"${extra[@]}"}" --dependency="afterok:$region" \
           --kill-on-invalid-dep=yes --output="$logs/assemble_%j.log" --chdir="$PWD" \
           "$here/assemble.sbatch" "$tessera" "$full" "${parts[@]}")
echo "region $region assemble $assemble"
