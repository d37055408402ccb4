#!/usr/bin/env bash
# The forehead's generation before and after issue 17, in one run: the fibres stage and the whole
# generation (voxelise, layers, fibres, boundary, bind, assemble) at 1 mm and 0.5 mm, on 1 and 2
# threads, with a build of the old program and its data (its hand-made strips and tubes) as the
# baseline and this checkout's build and data as the new. Prints the stage's Newton iterations per
# sample and the share of samples inside their muscle's volume, then a table.
#   bash bench/fibres/bench_forehead_fibres.sh BASELINE_CHECKOUT [BUILD] [WORK]
# BASELINE_CHECKOUT is a checkout of the commit before (git worktree add /work/baseline-17 6b9ada2)
# with its stages built in BASELINE_CHECKOUT/build.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
baseline="$(realpath "${1:?usage: bench_forehead_fibres.sh BASELINE_CHECKOUT [BUILD] [WORK]}")"
build="$(realpath "${2:-$root/build}")"
work="${3:-/tmp/hexflesh-bench-forehead}"
stages=(voxelise layers fibres boundary bind assemble)
rm -rf "$work"
mkdir -p "$work"
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg)"
echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
rows=()
for version in before after; do
  if [ "$version" = before ]; then checkout="$baseline"; bin="$baseline/build/stages"; else checkout="$root"; bin="$build/stages"; fi
  for voxel in 1 0.5; do
    model_dir="$work/$version-$voxel/model"
    mkdir -p "$model_dir"
    cp "$checkout"/data/small/forehead/* "$model_dir/"
    sed -i "s/^  voxel_size: .*/  voxel_size: $voxel/" "$model_dir/model.yaml"
    for threads in 1 2; do
      run="$work/$version-$voxel/t$threads"
      mkdir -p "$run"
      total=0
      peak=0
      fibres=""
      for stage in "${stages[@]}"; do
        /usr/bin/time -f "%e %M" -o "$run/$stage.time" "$bin/$stage/hexflesh-$stage" --model "$model_dir/model.yaml" \
          --work "$run" --threads "$threads" > "$run/$stage.log" 2>&1
        read -r seconds kilobytes < "$run/$stage.time"
        total=$(echo "$total + $seconds" | bc -l)
        if [ "$kilobytes" -gt "$peak" ]; then peak=$kilobytes; fi
        if [ "$stage" = fibres ]; then fibres=$seconds; fi
      done
      stats=$(python3 - "$run/fibres.report.json" <<'EOF'
import json, sys
report = json.load(open(sys.argv[1]))
muscles = report["report"]["muscles"] if "report" in report else report["muscles"]
inversions = sum(m["inversions"] for m in muscles)
converged = sum(m["converged"] for m in muscles)
iterations = sum(m["mean_newton_iterations"] * m["inversions"] for m in muscles)
print(f"{len(muscles)} {inversions} {iterations / max(inversions, 1):.2f} {100.0 * converged / max(inversions, 1):.1f}")
EOF
)
      read -r muscles inversions newton inside <<< "$stats"
      rows+=("| $version | $voxel mm | $threads | $muscles | $inversions | $newton | $inside% | $fibres | $(printf %.1f "$total") | $((peak / 1024)) |")
    done
  done
done
echo
echo "| version | voxel | threads | muscles | samples inverted | Newton iterations per sample | inside | fibres s | generation s | peak MB |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
printf '%s\n' "${rows[@]}"
