#!/usr/bin/env bash
# What a voxelise chunk repeats (issue 20, item 2): hexflesh-voxelise on one chunk and on the whole grid,
# one thread, for a baseline build's executable and this build's, run for run; prints the median wall
# time and the median load_meshes phase (loading the bounding surfaces, their ray scene and the defects
# check; with a baseline's build_scene added where it had one) of each, and the machine.
#
#   bench/voxelise/chunk_load.sh BASELINE_VOXELISE THIS_VOXELISE MODEL.yaml [CHUNK (0/4)] [RUNS (5)] [WORK]
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
baseline=$1 current=$2 model=$3 chunk=${4:-0/4} runs=${5:-5}
work=${6:-$(mktemp -d)}
mkdir -p "$work"
export GLIBC_TUNABLES=glibc.malloc.hugetlb=1  # as the pipeline runs the stages
echo "voxelise chunk $chunk and whole, 1 thread, median of $runs; $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores, $(date -u '+%Y-%m-%d %H:%M UTC')"
samples=$work/samples.txt
: > "$samples"
for _ in $(seq "$runs"); do
  for build in baseline current; do
    exe=$current; [ "$build" = baseline ] && exe=$baseline
    for what in chunk whole; do
      out=$work/$build-$what args=()
      report=$out/voxelise.report.json
      if [ "$what" = chunk ]; then
        args=(--chunk "$chunk")
        report=$out/chunk-${chunk%/*}-of-${chunk#*/}/voxelise.report.json
      fi
      start=$(date +%s%N)
      "$exe" --model "$model" --work "$out" "${args[@]}" --threads 1 --force > "$out.log" 2>&1 ||
        { echo "chunk_load.sh: $exe failed, see $out.log" >&2; exit 1; }
      end=$(date +%s%N)
      python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))["seconds"]; print(sys.argv[2], sys.argv[3], (int(sys.argv[4]) - int(sys.argv[5])) / 1e9, s["load_meshes"] + s.get("build_scene", 0.0))' \
        "$report" "$build" "$what" "$end" "$start" >> "$samples"
    done
  done
done
python3 - "$samples" <<'PY'
import collections, statistics, sys
rows = collections.defaultdict(lambda: ([], []))
for line in open(sys.argv[1]):
    build, what, wall, load = line.split()
    rows[(build, what)][0].append(float(wall))
    rows[(build, what)][1].append(float(load))
print("| run | baseline wall s | this build wall s | baseline load_meshes s | this build load_meshes s |\n|---|---|---|---|---|")
for what in ("chunk", "whole"):
    b, c = rows[("baseline", what)], rows[("current", what)]
    print(f"| {what} | {statistics.median(b[0]):.3f} | {statistics.median(c[0]):.3f} | {statistics.median(b[1]):.3f} | {statistics.median(c[1]):.3f} |")
PY
