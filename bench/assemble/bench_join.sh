#!/usr/bin/env bash
# bench_join.sh: the work that runs once after a chunked run's chunks (issue 20, item 3), before and
# after in the same run, on the face-scale scene in N chunks.
#
#   bench/assemble/bench_join.sh [--chunks 8] [--runs 3] [--threads 2] [--build build] [--work /tmp/hexflesh-bench-join]
#
# The chunked pipeline runs once (pipelines/hexflesh, generation only). Then, --runs times, alternating:
#   before: the four merges (hexflesh-merge --stage S --force) and one assemble of the whole grid from
#           the merged tables (in a copy of the folder), as the pipeline ran them before the parts;
#   after:  each chunk's part (hexflesh-assemble --chunk K/N --force; they run side by side, one per
#           node on a cluster: the largest counts) and bind from the chunks' elements (--chunks N),
#           which the join waits for beside the parts; then the join (hexflesh-assemble --join N
#           --force). model.inp (--export-inp) is timed too; the pipeline writes it beside the
#           simulation, off the critical path.
# And what reading and writing the model's bytes costs at disk speed (the parts and model.h5 read with
# cat, written with cp). Prints the medians and the join's phases.
set -euo pipefail
source_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build_dir="$source_dir/build"
work=/tmp/hexflesh-bench-join
chunks=8
runs=3
threads=2
while [ $# -gt 0 ]; do
  case "$1" in
    --chunks) chunks="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --build) build_dir="$(realpath "$2")"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_join.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
stages="$build_dir/stages"
[ -x "$stages/assemble/hexflesh-assemble" ] || { echo "bench_join.sh: no stage executables in $stages (build first)" >&2; exit 2; }
rm -rf "$work"
mkdir -p "$work"
echo "join benchmark; $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores, $(date -u '+%Y-%m-%d %H:%M UTC')"

"$build_dir/bench/pipeline/bench_write_scene" --scene face --output "$work/face" > /dev/null 2>&1
# The pipeline wants a scenario beside model.yaml, though only model.h5 is asked for here.
echo '{"duration": 1.0, "frameInterval": 1.0, "damping": 0.5, "gravity": [0, 0, -9.81e-3]}' > "$work/face/gravity.json"
model="$work/face/model.yaml"
run="$work/run"
"$source_dir/pipelines/hexflesh" run "$model" --work "$run" --stages "$stages" --chunks "$chunks" --cores 2 \
  -- "$run/model.h5" > "$work/pipeline.log" 2>&1 || { tail -20 "$work/pipeline.log"; exit 1; }

ms() { local start=$(date +%s%N); "$@" > /dev/null 2>&1 || { echo "failed: $*" >&2; exit 1; }; echo $(( ($(date +%s%N) - start) / 1000000 )); }
median() { tr ' ' '\n' | sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
args=(--model "$model" --threads "$threads")
whole="$work/whole"
before=(); after=(); parts_max=(); join=(); merges=(); assemble=(); chunk_bind=(); inp=()
for r in $(seq "$runs"); do
  # before
  m=0
  for stage in voxelise layers fibres boundary; do
    t=$(ms "$stages/merge/hexflesh-merge" --model "$model" --work "$run" --chunks "$chunks" --stage "$stage" --force)
    m=$((m + t))
  done
  b=$(ms "$stages/bind/hexflesh-bind" "${args[@]}" --work "$run" --force)
  rm -rf "$whole"; mkdir -p "$whole"
  for f in elements.h5 voxels.vdb materials.h5 skin.sdf.vdb fibres.h5 boundary.h5 binding.h5 "$run"/*.sdf.vdb "$run"/*.manifest.json; do
    cp "$run/$(basename "$f")" "$whole/" 2> /dev/null || true
  done
  rm -f "$whole/assemble.manifest.json"
  a=$(ms "$stages/assemble/hexflesh-assemble" "${args[@]}" --work "$whole")
  merges+=("$m"); assemble+=("$a"); before+=($((m + b + a)))
  # after
  pm=0
  for k in $(seq 0 $((chunks - 1))); do
    t=$(ms "$stages/assemble/hexflesh-assemble" "${args[@]}" --work "$run" --chunk "$k/$chunks" --force)
    [ "$t" -gt "$pm" ] && pm=$t
  done
  cb=$(ms "$stages/bind/hexflesh-bind" "${args[@]}" --work "$run" --chunks "$chunks" --force)
  j=$(ms "$stages/assemble/hexflesh-assemble" "${args[@]}" --work "$run" --join "$chunks" --force)
  i=$(ms "$stages/assemble/hexflesh-assemble" "${args[@]}" --work "$run" --export-inp --force)
  parts_max+=("$pm"); join+=("$j"); chunk_bind+=("$cb"); inp+=("$i")
  after+=($(( (pm > cb ? pm : cb) + j )))
done
bytes=$(cat "$run"/chunk-*/model.part.h5 "$run/model.h5" | wc -c)
read_ms=$(ms bash -c "cat '$run'/chunk-*/model.part.h5 '$run/model.h5' > /dev/null")
write_ms=$(ms bash -c "cat '$run'/chunk-*/model.part.h5 '$run/model.h5' > '$work/copy.bin' && sync '$work/copy.bin'")
rm -f "$work/copy.bin"
elements=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["counts"]["elements"])' "$run/assemble.report.json")
echo
echo "Face-scale scene ($elements elements), $chunks chunks, --threads $threads, median of $runs (ms)"
echo
echo "| work after the chunks | ms | runs |"
echo "|---|---|---|"
echo "| before: 4 merges (sum) | $(echo "${merges[*]}" | median) | ${merges[*]} |"
echo "| before: assemble of the whole grid | $(echo "${assemble[*]}" | median) | ${assemble[*]} |"
echo "| **before: merges + bind + assemble, serial** | **$(echo "${before[*]}" | median)** | ${before[*]} |"
echo "| after: largest chunk part (side by side) | $(echo "${parts_max[*]}" | median) | ${parts_max[*]} |"
echo "| after: bind from the chunks (beside the parts) | $(echo "${chunk_bind[*]}" | median) | ${chunk_bind[*]} |"
echo "| after: join | $(echo "${join[*]}" | median) | ${join[*]} |"
echo "| **after: max(part, bind) + join** | **$(echo "${after[*]}" | median)** | ${after[*]} |"
echo "| off the path: model.inp from model.h5 | $(echo "${inp[*]}" | median) | ${inp[*]} |"
echo "| reading the parts and model.h5 ($((bytes / 1000000)) MB, warm cache) | $read_ms | |"
echo "| writing them (cat > file, sync) | $write_ms | |"
echo
echo "The join's phases (assemble.report.json, last run):"
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); print(", ".join(f"{k} {v:.3f} s" for k, v in r["seconds"].items())); print("mappings:", r["joined"])' "$run/assemble.report.json"
echo "The largest part's phases:"
python3 -c 'import json,sys; r=max((json.load(open(p)) for p in sys.argv[1:]), key=lambda r: r["seconds"]["total"]); print(", ".join(f"{k} {v:.3f} s" for k, v in r["seconds"].items()))' "$run"/chunk-*/assemble.report.json
