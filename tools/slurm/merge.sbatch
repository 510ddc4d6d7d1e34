#!/usr/bin/env bash
# After every array task of tools/slurm/map_cluster.sbatch (submit with
# --dependency=afterok:ARRAY_JOB): the part maps of WORK joined into MAP by `focustune merge`,
# which checks that they are all there, once each, from the plan and with the same backbone.
#
#   sbatch --dependency=afterok:JOB tools/slurm/merge.sbatch PLAN WORK MAP
#SBATCH --job-name=focustune-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: sbatch --dependency=afterok:JOB $0 PLAN WORK MAP" >&2; exit 2; }
plan=$1 work=$2 map=$3
shopt -s nullglob
parts=("$work"/part_*.map)
[ ${#parts[@]} -gt 0 ] || { echo "focustune merge: no part_*.map in $work" >&2; exit 3; }
exec "${FOCUSTUNE:-focustune}" merge "$plan" "${parts[@]}" "$map"
