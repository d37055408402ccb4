#!/usr/bin/env bash
# Start-up of every stage executable: the median wall time of `hexflesh-<stage> --help` over N runs,
# and which of the heavy geometry libraries it loads (OpenVDB, Embree, assimp, yaml-cpp, VTK), for one
# build or two side by side (a baseline first). Prints a Markdown table and the machine.
#
#   bash bench/startup/help_times.sh build                          # this build
#   bash bench/startup/help_times.sh /old/build build --runs 50     # before and after
set -euo pipefail
runs=30
builds=()
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) builds+=("$1"); shift ;;
  esac
done
[ ${#builds[@]} -ge 1 ] || { echo "help_times.sh: give one or two build folders (see --help)" >&2; exit 2; }

# Median milliseconds of N runs of a command.
median_ms() {
  local times=()
  for _ in $(seq "$runs"); do
    local start end
    start=$(date +%s%N)
    "$@" > /dev/null 2>&1
    end=$(date +%s%N)
    times+=($(( (end - start) / 1000 )))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {printf "%.1f", (NR % 2 ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2) / 1000}'
}

heavy_libraries() {
  ldd "$1" | grep -oE 'lib(openvdb|embree3|assimp|yaml-cpp|vtkRenderingCore)[^ ]*' | sed -E 's/^lib([a-zA-Z-]+[a-zA-Z]).*/\1/' |
    sed 's/vtkRenderingCore/VTK/' | sort -u | paste -sd, - || true
}

echo "machine: $(uname -srm), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
echo "runs per figure: $runs (median)"
echo
header="| stage |"; rule="|---|"
for b in "${builds[@]}"; do header+=" $b: --help ms | $b: loads |"; rule+="---|---|"; done
echo "$header"; echo "$rule"
for stage_dir in "${builds[0]}"/stages/*/; do
  stage=$(basename "$stage_dir")
  [ -x "$stage_dir/hexflesh-$stage" ] || continue
  row="| $stage |"
  for b in "${builds[@]}"; do
    exe="$b/stages/$stage/hexflesh-$stage"
    if [ -x "$exe" ]; then
      row+=" $(median_ms "$exe" --help) | $(heavy_libraries "$exe") |"
    else
      row+=" – | – |"
    fi
  done
  echo "$row"
done
