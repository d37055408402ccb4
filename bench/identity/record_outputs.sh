#!/usr/bin/env bash
# Records what a build of hexflesh makes of three models, so that a redesign can show it changed
# nothing (compare_outputs.sh): the skin block, the face-scale benchmark scene and the 1 mm forehead,
# each through the whole pipeline with 200 solver steps on the CPU, in $TMPDIR/hexflesh-identity (the
# same folder for every recording). Writes OUT/<model>/ (the work folders) and OUT/<model>.manifest: one line per table, grid, model.h5, model.inp and frame file,
# with a SHA-256 of its bytes (tables, exports and frames) or a digest of every grid's values (.vdb).
#
#   bash bench/identity/record_outputs.sh --build build --out /tmp/after
#   bash bench/identity/record_outputs.sh --build /old/build --source /old/checkout --out /tmp/before
#
# Options: --build DIR (the build folder; default build), --source DIR (the checkout whose pipelines/
# drive it; default this one), --out DIR (required), --models "skin_block face forehead" (default all
# three), --digest PATH (bench_grid_digest; default the one in this build, else BUILD of --source).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
build=build out="" models="skin_block face forehead" digest=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --source) source_dir="$(cd "$2" && pwd)"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --models) models="$2"; shift 2 ;;
    --digest) digest="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "record_outputs.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$out" ] || { echo "record_outputs.sh: give --out DIR" >&2; exit 2; }
build="$(cd "$build" && pwd)"
[ -x "$build/stages/voxelise/hexflesh-voxelise" ] || { echo "record_outputs.sh: $build has no stage executables" >&2; exit 2; }
if [ -z "$digest" ]; then
  digest=/nonexistent
  for candidate in "$build/bench/identity/bench_grid_digest" "$here/../../build/bench/identity/bench_grid_digest"; do
    [ -x "$candidate" ] && { digest="$candidate"; break; }
  done
fi
[ -x "$digest" ] || { echo "record_outputs.sh: no bench_grid_digest (build it, or give --digest)" >&2; exit 2; }
mkdir -p "$out"
out="$(cd "$out" && pwd)"
# Every run works in the same folder, whatever OUT is: the simulation records its input paths, so two
# recordings must be made at the same place to compare.
scratch="${TMPDIR:-/tmp}/hexflesh-identity"
models_dir="$scratch/models"
rm -rf "$scratch"
mkdir -p "$models_dir"

# The scene and scenario files of each model, copied out of the source tree so both builds read the same.
prepare_model() {
  case "$1" in
    skin_block)
      cp -r "$source_dir/data/small/skin_block" "$models_dir/skin_block"
      echo "$models_dir/skin_block/model.yaml $models_dir/skin_block/contraction.json" ;;
    face)
      local yaml
      yaml="$("$build/bench/pipeline/bench_write_scene" --scene face --output "$models_dir/face")"
      cat > "$models_dir/face/gravity.json" <<'JSON'
{"comment": "The face-scale scene under gravity (the identity check runs 200 steps).",
 "duration": 1.0, "frameInterval": 0.1, "damping": 0.5, "gravity": [0, 0, -9.81e-3]}
JSON
      echo "$yaml $models_dir/face/gravity.json" ;;
    forehead)
      cp -r "$source_dir/data/small/forehead" "$models_dir/forehead"
      sed -i "s/^  voxel_size: .*/  voxel_size: 1/" "$models_dir/forehead/model.yaml"
      echo "$models_dir/forehead/model.yaml $models_dir/forehead/frontalis.json" ;;
    *) echo "record_outputs.sh: unknown model '$1' (skin_block, face or forehead)" >&2; exit 2 ;;
  esac
}

# Every output that is data, in a fixed order. Stage reports, logs, Snakemake's records and the
# report's pictures hold times and paths, so they are left out.
write_manifest() {
  local work="$1"
  (cd "$work" && find . -type f \( -name '*.h5' -o -name '*.vdb' -o -name '*.inp' -o -name '*.xdmf' \
      -o -name '*.obj' -o -name '*.pc2' \) -not -path './.snakemake/*' -not -path './report/*' | LC_ALL=C sort) |
  while read -r file; do
    if [ "${file%.vdb}" != "$file" ]; then
      "$digest" "$work/$file" | sed "s|^|$file |"
    else
      echo "$file sha256=$(sha256sum "$work/$file" | cut -d' ' -f1)"
    fi
  done
}

for model in $models; do
  read -r yaml scenario < <(prepare_model "$model")
  work="$scratch/$model"
  echo "== $model: $yaml"
  start=$(date +%s.%N)
  "$source_dir/pipelines/hexflesh" run "$yaml" --work "$work" --scenario "$scenario" --steps 200 \
    --stages "$build/stages" --cores 2 > "$out/$model.pipeline.log" 2>&1 ||
    { echo "record_outputs.sh: the pipeline failed on $model; see $out/$model.pipeline.log" >&2; exit 1; }
  write_manifest "$work" > "$out/$model.manifest"
  rm -rf "${out:?}/$model"
  mv "$work" "$out/$model"
  printf '   %d outputs recorded in %.0f s\n' "$(wc -l < "$out/$model.manifest")" "$(echo "$(date +%s.%N) - $start" | bc)"
done
