#!/usr/bin/env bash
# Rebuilds every generated file of data/small/forehead from the BodyParts3D head meshes: the surfaces and
# model descriptions (hexflesh-prepare-example), then each muscle's NURBS volume, fitted to its whole
# BodyParts3D mesh by hexflesh-fit-muscle with the shape and the attachment regions below (README.md).
# Deterministic: a second run writes the same bytes.
#   data/small/forehead/prepare.sh [build folder, default build] [BodyParts3D folder]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
build="$(realpath "${1:-$root/build}")"
source="${2:-$root/../shared/data/real/bodyparts3d_head}"
"$build/tools/prepare-example/hexflesh-prepare-example" forehead --source "$source" --output "$here" --thickness 6

# Attachment regions as boxes (mm, the BodyParts3D frame: +x left, -y anterior, +z superior). Each box
# spans the whole head but for the one coordinate that picks the muscle's end.
above() { echo "box:-100,-300,$1,100,0,1700"; }
below() { echo "box:-100,-300,1400,100,0,$1"; }
left_of() { echo "box:-100,-300,1400,$1,0,1700"; }   # x below the value (the subject's right)
right_of() { echo "box:$1,-300,1400,100,0,1700"; }   # x above the value (the subject's left)
fit() {
  local muscle=$1
  shift
  "$build/stages/fit-muscle/hexflesh-fit-muscle" --mesh "$here/$muscle.ply" --name "$muscle" \
    --output "$here/$muscle.nurbs" "$@"
}
# The frontalis rises from the skin of the brows (its insertion) to the galea above (its origin).
fit frontalis_left --shape sheet --origin "$(above 1598)" --insertion "$(below 1548)"
fit frontalis_right --shape sheet --origin "$(above 1598)" --insertion "$(below 1548)"
# The procerus runs from the nasal bones up to the skin between the brows.
fit procerus_left --shape sheet --origin "$(below 1537)" --insertion "$(above 1558)"
fit procerus_right --shape sheet --origin "$(below 1537)" --insertion "$(above 1558)"
# The corrugator runs from the medial brow ridge out to the skin above the middle of the brow.
fit corrugator_left --shape sheet --origin "$(left_of 11.5)" --insertion "$(right_of 26)"
fit corrugator_right --shape sheet --origin "$(right_of -13)" --insertion "$(left_of -27.5)"
# The orbicularis oculi circles the eye: its shape alone gives its fibres.
fit orbicularis_oculi_left --shape ring
fit orbicularis_oculi_right --shape ring
