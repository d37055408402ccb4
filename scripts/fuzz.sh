#!/usr/bin/env bash
# Fuzzes the parsers: builds tests/fuzz's libFuzzer targets with clang under ASan and UBSan in
# build-fuzz/ (geometry libraries only, no CUDA), then runs each for SECONDS (default 120) from its
# corpus in tests/fuzz/corpus/<kind>. New inputs go to build-fuzz/corpus/; a crash is written to
# build-fuzz/crash-* and ends the run with its exit code: copy it into tests/fuzz/corpus/<kind>/ and
# it becomes a regression test (fuzz.*.ReplayCorpus).
#   bash scripts/fuzz.sh [SECONDS] [model_description | surface_mesh | nurbs_file]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-120}"
only="${2:-}"  # model_description, surface_mesh or nurbs_file: fuzz that target alone
build="$root/build-fuzz"
bash "$root/scripts/install-deps.sh"
command -v clang++ > /dev/null || apt-get install -y -q clang > /dev/null
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DHEXFLESH_CUDA=OFF -DHEXFLESH_FUZZ=ON -DHEXFLESH_SANITIZE=address,undefined \
  > "$build.configure.log" 2>&1 || { tail -30 "$build.configure.log"; exit 1; }
cmake --build "$build" --target fuzz_model_description fuzz_surface_mesh fuzz_nurbs_file
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
for target in model_description:model surface_mesh:mesh nurbs_file:nurbs; do
  name="fuzz_${target%%:*}"
  [ -z "$only" ] || [ "$only" = "${target%%:*}" ] || continue
  kind="${target##*:}"
  mkdir -p "$build/corpus/$kind"
  echo "== $name, $seconds s"
  (cd "$build" && "./tests/fuzz/$name" -max_total_time="$seconds" -max_len=4096 -timeout=10 \
    "$build/corpus/$kind" "$root/tests/fuzz/corpus/$kind")
done
