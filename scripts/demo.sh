#!/usr/bin/env bash
# The main job on the shipped example: installs what is missing, builds, and runs every stage on
# data/small/skin_block, from its meshes to simulation frames of the muscle's contraction (on the GPU
# when there is one, else the CPU), printing each stage's summary. Outputs go to work/skin_block/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
example=data/small/skin_block
work=work/skin_block
mkdir -p "$work"
for stage in voxelise layers fibres boundary bind assemble; do
  "./build/stages/$stage/hexflesh-$stage" --model "$example/model.yaml" --work "$work"
done
./build/stages/simulate/hexflesh-simulate --model "$work/model.h5" --work "$work/sim" \
  --scenario "$example/contraction.json"
