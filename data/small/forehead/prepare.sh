#!/usr/bin/env bash
# Rebuilds every generated file of data/small/forehead from the BodyParts3D head meshes: the surfaces,
# the muscles' centre lines and model descriptions (hexflesh-prepare-example), then each muscle's NURBS
# tube (hexflesh-fit-muscle along its centre line; for the frontalis and procerus fitted to the strip
# <muscle>.fit.ply, see README.md). Deterministic: a second run writes the same bytes.
#   data/small/forehead/prepare.sh [build folder, default build] [BodyParts3D folder]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
build="$(realpath "${1:-$root/build}")"
source="${2:-$root/../shared/data/real/bodyparts3d_head}"
"$build/tools/prepare-example/hexflesh-prepare-example" forehead --source "$source" --output "$here" --thickness 6
for muscle in frontalis_left frontalis_right procerus_left procerus_right corrugator_left corrugator_right; do
  if [ -f "$here/$muscle.fit.ply" ]; then
    # The strips' ends are where the layer meets the brow ridge: leave 15 % out at each end.
    fit=(--mesh "$here/$muscle.fit.ply" --end-inset 0.15)
  else
    fit=(--mesh "$here/$muscle.ply")
  fi
  "$build/stages/fit-muscle/hexflesh-fit-muscle" "${fit[@]}" --name "$muscle" \
    --centre-line "$here/$muscle.centre.txt" --output "$here/$muscle.nurbs"
done
