#!/usr/bin/env bash
# Fuzzes the parsers: builds tests/fuzz's libFuzzer targets with clang under ASan and UBSan in
# build-fuzz/ (the libraries they need, no CUDA), then runs each (or the one named) for SECONDS (default
# 120) from its corpus in tests/fuzz/corpus/<kind>. New inputs go to build-fuzz/corpus/; a crash is written to
# build-fuzz/crash-* and ends the run with its exit code: copy it into tests/fuzz/corpus/<kind>/ and
# it becomes a regression test (fuzz.*.ReplayCorpus).
#   bash scripts/fuzz.sh [SECONDS] [model_description | surface_mesh | nurbs_file | scenario | centre_line | point_cache]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-120}"
only="${2:-}"  # model_description, surface_mesh, nurbs_file, scenario, centre_line or point_cache: fuzz that target alone
build="$root/build-fuzz"
# Each target as name:kind, its corpus being tests/fuzz/corpus/<kind>.
targets="model_description:model surface_mesh:mesh nurbs_file:nurbs scenario:scenario centre_line:centre-line point_cache:point-cache"
if [ -n "$only" ] && ! [[ " $targets" == *" $only:"* ]]; then
  echo "fuzz.sh: unknown target '$only' (model_description, surface_mesh, nurbs_file, scenario, centre_line or point_cache)" >&2
  exit 2
fi
bash "$root/scripts/install-deps.sh"
command -v clang++ > /dev/null || apt-get install -y -q clang > /dev/null
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DHEXFLESH_CUDA=OFF -DHEXFLESH_FUZZ=ON -DHEXFLESH_SANITIZE=address,undefined \
  > "$build.configure.log" 2>&1 || { tail -30 "$build.configure.log"; exit 1; }
selected=""
for target in $targets; do
  if [ -z "$only" ] || [ "$only" = "${target%%:*}" ]; then selected="$selected $target"; fi
done
executables=""
for target in $selected; do executables="$executables fuzz_${target%%:*}"; done
# shellcheck disable=SC2086
cmake --build "$build" --target $executables
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
for target in $selected; do
  name="fuzz_${target%%:*}"
  kind="${target##*:}"
  mkdir -p "$build/corpus/$kind"
  echo "== $name, $seconds s"
  (cd "$build" && "./tests/fuzz/$name" -max_total_time="$seconds" -max_len=4096 -timeout=10 \
    "$build/corpus/$kind" "$root/tests/fuzz/corpus/$kind")
done
