#!/usr/bin/env bash
# Maps a scene on Kubernetes with the three Jobs of this folder, in order, waiting for each:
# plan, one pod per cluster (an Indexed Job), merge. Not run by the tests (no cluster here).
#
#   NAME=kitchen IMAGE=registry/focustune:1 CLUSTERS=8 SCENE=redkitchen/train SFM=redkitchen/sfm \
#   WEIGHTS=weights/xfeat.onnx DATA_CLAIM=scenes WORK_CLAIM=kitchen-work MAP=kitchen.map \
#   [PARALLELISM=8] [SETTINGS='"--height", "480"'] tools/k8s/run.sh
#
# SCENE, SFM and WEIGHTS are paths inside the data claim (mounted read-only at /data); the work
# claim (ReadWriteMany: every pod writes its part there) receives plan.txt, the parts and MAP.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
: "${NAME:?}" "${IMAGE:?}" "${CLUSTERS:?}" "${SCENE:?}" "${SFM:?}" "${WEIGHTS:?}" "${DATA_CLAIM:?}" "${WORK_CLAIM:?}" "${MAP:?}"
PARALLELISM=${PARALLELISM:-$CLUSTERS}
SETTINGS=${SETTINGS:-}
render() {
  sed -e "s|@NAME@|$NAME|g" -e "s|@IMAGE@|$IMAGE|g" -e "s|@CLUSTERS@|$CLUSTERS|g" -e "s|@PARALLELISM@|$PARALLELISM|g" \
    -e "s|@SCENE@|$SCENE|g" -e "s|@SFM@|$SFM|g" -e "s|@WEIGHTS@|$WEIGHTS|g" -e "s|@DATA_CLAIM@|$DATA_CLAIM|g" \
    -e "s|@WORK_CLAIM@|$WORK_CLAIM|g" -e "s|@MAP@|$MAP|g" -e "s|@SETTINGS@|$SETTINGS|g" "$here/$1"
}
for step in plan map merge; do
  file=$step-job.yaml
  [ $step = map ] && file=map-indexed-job.yaml
  render "$file" | kubectl apply -f -
  kubectl wait --for=condition=complete --timeout=24h "job/focustune-$step-$NAME"
done
echo "map written to /work/$MAP on claim $WORK_CLAIM"
