#!/bin/bash
# A sharded sweep on Slurm: an array job, one task per part, and a merge job that runs when
# every part has succeeded. Submit it by running it (not through sbatch):
#
#   bash deploy/slurm/sweep.sbatch SWEEP.toml OUT_DIR [PARTS]
#
# It then submits itself twice: as the array `--array=1-PARTS` (each task runs
# `gantry-suite sweep SWEEP.toml --shard auto/PARTS`, its part from SLURM_ARRAY_TASK_ID
# counted from SLURM_ARRAY_TASK_MIN, its threads from SLURM_CPUS_PER_TASK) and as the merge
# job (`--dependency=afterok:<array>`), which joins OUT_DIR/part-*/sweep.json into
# OUT_DIR/merged, byte-identical to the unsplit sweep. GANTRY_SUITE names the binary
# (default: gantry-suite on PATH). Paths are taken from the submitting folder.
#SBATCH --job-name=gantry-sweep
#SBATCH --cpus-per-task=2
#SBATCH --output=gantry-sweep-%A_%a.out
set -euo pipefail
sweep=${1:?usage: bash sweep.sbatch SWEEP.toml OUT_DIR [PARTS]}
out=${2:?usage: bash sweep.sbatch SWEEP.toml OUT_DIR [PARTS]}
parts=${3:-3}
bin=${GANTRY_SUITE:-gantry-suite}
if [[ -n "${SLURM_ARRAY_TASK_ID:-}" ]]; then
    exec "$bin" sweep "$sweep" --shard "auto/$parts" --out "$out/part-$SLURM_ARRAY_TASK_ID"
elif [[ "${GANTRY_SWEEP_STEP:-}" == merge ]]; then
    exec "$bin" merge "$out"/part-* --out "$out/merged"
else
    array=$(sbatch --parsable --array=1-"$parts" "$0" "$sweep" "$out" "$parts")
    merge=$(sbatch --parsable --dependency=afterok:"$array" --export=ALL,GANTRY_SWEEP_STEP=merge \
        --job-name=gantry-sweep-merge "$0" "$sweep" "$out" "$parts")
    echo "submitted array job $array ($parts parts) and merge job $merge"
fi
