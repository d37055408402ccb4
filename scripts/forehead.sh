#!/usr/bin/env bash
# The forehead of issue 9 (data/small/forehead, from BodyParts3D meshes): installs what is missing,
# builds, runs the pipeline on the multi-layer model and on its single-layer twin under the same
# frontalis contraction (frontalis.json, 12 ms), measures the furrows of both skin surfaces with
# hexflesh-wrinkles and prints the comparison of the paper's Figures 11-12. Each run's pictures and
# report.html are in work/forehead-*/report/.
#
#   bash scripts/forehead.sh                 # 0.5 mm (the paper's resolution) with a GPU, else 1 mm
#   bash scripts/forehead.sh --voxel 0.5     # force the voxel size (0.5 mm on 2 CPU cores: ~20 min a model)
set -euo pipefail
cd "$(dirname "$0")/.."
voxel=""
while [ $# -gt 0 ]; do
  case "$1" in
    --voxel) voxel="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "forehead.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [ -z "$voxel" ]; then
  if command -v nvidia-smi > /dev/null && nvidia-smi -L > /dev/null 2>&1; then voxel=0.5; else voxel=1; fi
fi
bash scripts/install-deps.sh
bash scripts/build.sh

wrinkles=build/stages/wrinkles/hexflesh-wrinkles
for variant in model model-single-layer; do
  work="work/forehead${variant#model}-${voxel}mm"
  # The voxel size is the one line that changes: a copy of the example beside the work folder.
  mkdir -p "$work/model"
  cp data/small/forehead/* "$work/model/"
  sed -i "s/^  voxel_size: .*/  voxel_size: $voxel/" "$work/model/$variant.yaml"
  echo "== $variant at $voxel mm into $work"
  pipelines/hexflesh run "$work/model/$variant.yaml" --work "$work" --scenario "$work/model/frontalis.json"
  surfaces="$work/sim/surfaces"
  # Furrows of the forehead, not the voxel mesh's relief: relief shorter than 4 mm is filtered out, a furrow
  # must be at least 1 mm deep, the window spans more than twice the furrows' spacing, and the region is the
  # forehead above the brows (the eyebrow landmark FMA71098 ends at z = 1553.5; docs/wrinkles.md, "The forehead").
  "$wrinkles" --rest "$surfaces/skin_outer.obj" --deformed "$surfaces/skin_outer.pc2" --frame -1 --outward 0,-1,0 --up 0,0,1 --window 25 \
    --min-wavelength 4 --min-depth 1 --region=-40.5,-250,1554,39.3,-100,1606.8 \
    --output "$work/wrinkles.json" > "$work/logs/wrinkles.log" 2>&1
  cat "$work/summary.md"
  grep -E "simulated .* steps" "$work/logs/simulate.log" || true
  echo
done
echo "== furrows of the skin at the end of the contraction (docs/wrinkles.md)"
for work in work/forehead-"$voxel"mm work/forehead-single-layer-"$voxel"mm; do
  printf '%-36s %s\n' "$work" "$(grep -E '^verdict' "$work/logs/wrinkles.log")"
done
