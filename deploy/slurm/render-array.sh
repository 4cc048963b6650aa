#!/bin/bash
# Renders an animation on a Slurm cluster: one array task per slice of the
# frames, every task writing frame_NNNNN.png into the same shared folder.
# `inbetween render` takes its slice from SLURM_ARRAY_TASK_ID and
# SLURM_ARRAY_TASK_COUNT (contiguous, balanced to within one frame), and
# --resume makes a requeued or re-submitted task skip the frames it already
# wrote. Join the slices afterwards with `inbetween stitch DIR --video OUT`.
#
#   sbatch --array=0-7 deploy/slurm/render-array.sh scene.json /shared/frames --size 1920x1080
#   inbetween stitch /shared/frames --video film.mp4
#
# Arguments: the keyframe file, the shared output folder, then any further
# `inbetween render` options. INBETWEEN names the binary (default: on PATH).
#SBATCH --job-name=inbetween-render
#SBATCH --array=0-7
#SBATCH --cpus-per-task=4
#SBATCH --output=inbetween-render-%A_%a.log
#SBATCH --requeue
set -euo pipefail

file=${1:?usage: sbatch --array=0-N render-array.sh FILE.json OUT_DIR [render options]}
out=${2:?usage: sbatch --array=0-N render-array.sh FILE.json OUT_DIR [render options]}
shift 2

exec "${INBETWEEN:-inbetween}" render "$file" --out "$out" --resume "$@"
