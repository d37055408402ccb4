#!/usr/bin/env bash
# The main job on the shipped example: installs what is missing, builds, and runs the pipeline
# (pipelines/hexflesh, Snakemake over the stage executables) on data/small/skin_block, from its meshes
# to simulation frames of the muscle's contraction (on the GPU when there is one, else the CPU); then
# prints the model's summary in the shape of the paper's Table 2 and the simulation's figures.
# Outputs go to work/skin_block/ (stage logs in work/skin_block/logs/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
work=work/skin_block
pipelines/hexflesh run data/small/skin_block/model.yaml --work "$work"
echo
cat "$work/summary.md"
echo
grep -E "simulated .* steps" "$work/logs/simulate.log" || tail -3 "$work/logs/simulate.log"
