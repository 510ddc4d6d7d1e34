#!/usr/bin/env bash
# Maps a scene on a Slurm cluster, one job per cluster of mapping cameras, then merges:
#
#   tools/slurm/submit.sh WORK SCENE/train MAP --clusters N [--sfm MODEL] [--weights FILE] [map settings...]
#
# 1. `focustune plan` writes WORK/plan.txt (the clusters and every setting the parts share);
# 2. tools/slurm/map_cluster.sbatch runs as an array of N tasks, task I mapping cluster I into
#    WORK/part_I.map with its checkpoint beside it (requeued tasks go on from it);
# 3. tools/slurm/merge.sbatch runs once they all succeeded (afterok) and writes MAP.
# WORK must be on a filesystem every node sees. Prints the two job ids. Environment:
#   FOCUSTUNE        the focustune command on the nodes (default: focustune on PATH)
#   FOCUSTUNE_GRES   the generic resource per mapping task (default gpu:1; empty: none, CPU nodes)
#   SBATCH_ARGS      more sbatch options for both jobs (--partition, --time, --account, ...)
set -euo pipefail
[ $# -ge 3 ] || { sed -n '2,16p' "$0" >&2; exit 2; }
work=$1 scene=$2 map=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd)
ft=${FOCUSTUNE:-focustune}
mkdir -p "$work"
plan="$work/plan.txt"
"$ft" plan "$scene" "$plan" "$@" -q
clusters=$(awk '$1 == "clusters" {print $2}' "$plan")
# The map jobs need the inputs' paths; the plan holds every other setting.
job_args=()
while [ $# -gt 0 ]; do
  case $1 in
    --sfm | --weights) job_args+=("$1" "$2"); shift 2 ;;
    --sfm=* | --weights=*) job_args+=("$1"); shift ;;
    *) shift ;;
  esac
done
gres=()
[ -n "${FOCUSTUNE_GRES-gpu:1}" ] && gres=(--gres="${FOCUSTUNE_GRES-gpu:1}")
read -ra extra <<<"${SBATCH_ARGS:-}"
array=$(sbatch --parsable --array=0-$((clusters - 1)) "${gres[@]}" "${extra[@]}" -o "$work/map_%a.log" \
  "$here/map_cluster.sbatch" "$plan" "$scene" "$work" "${job_args[@]}")
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$array" "${extra[@]}" -o "$work/merge.log" \
  "$here/merge.sbatch" "$plan" "$work" "$map")
merge=${merge%%;*}
echo "plan $plan: $clusters clusters; mapping array job $array, merge job $merge -> $map"
