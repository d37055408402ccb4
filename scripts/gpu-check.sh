#!/usr/bin/env bash
# On a GPU machine with CUDA, CMake and ninja but no package registry: builds the solver (with its CUDA
# backend for sm_90), runs the solver tests on both backends, checks CUDA against the CPU on the skin
# block after 1,000 steps, simulates the skin block's contraction end to end, benchmarks, and prints a
# short table last.
#
# What the build needs beyond such a machine (HDF5, fmt, Eigen, GoogleTest, nlohmann-json and CLI11 are
# usually there): TBB, the xxHash header, tinygltf, Highway and libdeflate, as Debian packages unpacked into
# one folder, default .gpu-deps/root (ignored by git; carry it along with the tree):
#   mkdir -p .gpu-deps/debs && cd .gpu-deps/debs &&
#   apt-get download libtbb-dev libtbb12 libtbbmalloc2 libtbbbind-2-5 libxxhash-dev libtinygltf-dev libtinygltf2d libstb0 libhwy-dev libhwy1 libdeflate-dev libdeflate0 &&
#   for f in *.deb; do dpkg -x "$f" ../root; done
#
# The CPU backend is timed too: scalar and SIMD passes on 1, 2 and all the host's threads, each against
# the host's copy bandwidth on as many threads.
#
# Usage: scripts/gpu-check.sh [deps-root] [model folder ...]. Logs go to build-gpu/out, and with $OUT set
# (the device machine's return folder) into one $OUT/gpu-check.tar.gz, since only a few files come back.
# Each model folder holds a model.h5 (or model.h5.xz, as carried: the 0.25 mm forehead's 63.7 MB are
# more than the carry limit leaves beside the tree; `h5repack -f NONE model.h5 raw.h5 && xz -6 raw.h5`
# makes 40.5 MB of it, since deflated chunks do not compress further) and one scenario *.json; it is
# simulated on CUDA, 200 steps of it are checked against the CPU backend, and the first and last frames
# of its bound surfaces come back in $OUT/<folder name>/. Carry only the folders the call names:
#   carry [".gpu-deps/root", ".gpu-deps/models/forehead025"]
#
# With HEXFLESH_BASELINE_SOURCE set to an older commit's source (a folder, or the .tar.gz of
# `git archive --format=tar.gz -o .gpu-deps/baseline/REV.tar.gz REV`, carried too), that commit's
# hexflesh-simulate is built beside this one, and what frames cost is measured on both, run for run.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
deps=$(cd "${1:-$root/.gpu-deps/root}" && pwd)
shift || true
models=("$@")
build=$root/build-gpu
out=$build/out
rm -rf "$out"
mkdir -p "$out"
[ -n "${OUT:-}" ] && trap 'tar -czf "$OUT/gpu-check.tar.gz" -C "$out" .' EXIT
cpu_threads=${HEXFLESH_BENCH_CPU_THREADS:-2}

echo "== machine"
uname -srm
grep -m1 "model name" /proc/cpuinfo || true
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv,noheader || true
nvcc --version | tail -1
cmake --version | head -1

echo "== build"
# Before the build: gtest_discover_tests runs test_solver while building, and it needs the carried TBB and stb.
export LD_LIBRARY_PATH="$deps/usr/lib/x86_64-linux-gnu${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
tbb_dir=$(dirname "$(find "$deps" -name TBBConfig.cmake | head -1)")
tinygltf_dir=$(dirname "$(find "$deps" -name TinyGLTFConfig.cmake | head -1)")
hwy_dir=$(dirname "$(find "$deps" -name hwy-config.cmake | head -1)")
configure() {  # source folder, build folder, log
  cmake -S "$1" -B "$2" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DHEXFLESH_SOLVER_ONLY=ON -DHEXFLESH_TESTS=ON -DHEXFLESH_CUDA=ON -DCMAKE_PREFIX_PATH="$deps/usr" \
    -DCMAKE_CUDA_ARCHITECTURES=90 -DTBB_DIR="$tbb_dir" -DTinyGLTF_DIR="$tinygltf_dir" -Dhwy_DIR="$hwy_dir" \
    -DCMAKE_CXX_FLAGS="-isystem $deps/usr/include" -DCMAKE_CUDA_FLAGS="-isystem $deps/usr/include" \
    > "$3" 2>&1 || { tail -40 "$3"; exit 1; }
}
configure "$root" "$build" "$out/configure.log"
cmake --build "$build" --target test_solver test_simulate_stage hexflesh-simulate hexflesh-bench-simulate > "$out/build.log" 2>&1 ||
  { grep -E "error|Error" -A3 "$out/build.log" | head -60; exit 1; }
baseline_simulate=
if [ -n "${HEXFLESH_BASELINE_SOURCE:-}" ]; then
  baseline_source=$HEXFLESH_BASELINE_SOURCE
  if [ -f "$baseline_source" ]; then
    mkdir -p "$build/baseline-source"
    tar -xzf "$baseline_source" -C "$build/baseline-source"
    baseline_source=$build/baseline-source
  fi
  configure "$baseline_source" "$build/baseline" "$out/configure-baseline.log"
  cmake --build "$build/baseline" --target hexflesh-simulate > "$out/build-baseline.log" 2>&1 ||
    { grep -E "error|Error" -A3 "$out/build-baseline.log" | head -60; exit 1; }
  baseline_simulate=$build/baseline/stages/simulate/hexflesh-simulate
fi
grep -E "spill|stack frame" "$out/build.log" | sort | uniq -c | head -10 || true
bench=$build/bench/simulate/hexflesh-bench-simulate
simulate=$build/stages/simulate/hexflesh-simulate

echo "== tests (CPU and CUDA)"
set +e
"$build/tests/solver/test_solver" > "$out/tests.log" 2>&1
tests_status=$?
"$build/tests/solver/test_simulate_stage" >> "$out/tests.log" 2>&1 || tests_status=1
set -e
grep -E "^\[ +(PASSED|FAILED|SKIPPED) +\]|Failure" "$out/tests.log" | head -40 || true
tests_line=$(grep -E "^\[ +PASSED +\]" "$out/tests.log" | tr "\n" " " || true)  # test_solver, then test_simulate_stage
failed_line=$(grep -E "^\[ +FAILED +\].*listed below" "$out/tests.log" | tail -1 || true)

echo "== CUDA against CPU"
set +e
"$bench" --check-backends --check-steps 1000 2>&1 | tee "$out/check.log"
check_status=${PIPESTATUS[0]}
set -e

echo "== end to end: skin block contraction on CUDA"
"$bench" --write-model "$build/skin" > /dev/null 2>&1
"$simulate" --model "$build/skin/model.h5" --work "$build/skin/sim" --scenario "$build/skin/scenario.json" \
  --backend cuda --duration 10 --frame-every 0.5 2>&1 | tee "$out/simulate.log"
ls "$build/skin/sim" "$build/skin/sim/surfaces" | head -8

echo "== what frames cost: skin block on CUDA, without frames, on the writer threads, in line"
set +e
for round in 1 2; do
  for build_name in this ${baseline_simulate:+baseline}; do
    exe=$simulate
    [ "$build_name" = baseline ] && exe=$baseline_simulate
    echo "round $round, $build_name build"
    bash "$root/bench/simulate/bench_frames.sh" "$exe" "$build/skin/model.h5" "$build/skin/scenario.json" cuda 10 0.5 \
      "$build/frames/skin-$build_name-$round"
    grep -h "^hexflesh-simulate: frames:" "$build/frames/skin-$build_name-$round"/{thread,inline}.log || true
  done
done 2>&1 | tee "$out/frames-skin.log"
set -e

if command -v ncu > /dev/null; then
  echo "== profile (ncu: skin block, two steps)"
  ncu --kernel-name regex:"elementKernel|nodeKernel" --launch-skip 40 --launch-count 4 \
    --section SpeedOfLight --section LaunchStats --section Occupancy --section MemoryWorkloadAnalysis \
    "$bench" --scene skin --backend cuda --warmup 30 --batches 1 --batch-steps 10 > "$out/ncu.log" 2>&1 || true
  grep -E "elementKernel|nodeKernel|Duration|DRAM Throughput|Memory Throughput|Registers Per|Achieved Occupancy|Compute \(SM\) Throughput|L2 Hit|L1/TEX Hit" "$out/ncu.log" | head -60 || true
fi

models_status=0
for folder in "${models[@]}"; do
  name=$(basename "$folder")
  echo "== model $name on CUDA"
  work=$build/models/$name
  mkdir -p "$work"
  if [ -f "$folder/model.h5.xz" ]; then xz -dc "$folder/model.h5.xz" > "$work/model.h5"; else cp "$folder/model.h5" "$work/model.h5"; fi
  scenario=$(ls "$folder"/*.json | head -1)
  "$simulate" --model "$work/model.h5" --work "$work/cpu" --scenario "$scenario" --backend cpu \
    --steps 200 --frame-every 1e9 > "$out/$name-cpu.log" 2>&1
  "$simulate" --model "$work/model.h5" --work "$work/cuda200" --scenario "$scenario" --backend cuda \
    --steps 200 --frame-every 1e9 > "$out/$name-cuda200.log" 2>&1
  # The point caches hold the bound surfaces' positions as raw floats, frame 0 and step 200.
  if cmp "$work/cpu/surfaces/"*.pc2 "$work/cuda200/surfaces/"*.pc2 > /dev/null; then
    echo "check $name: CUDA against CPU after 200 steps: bound surface positions bitwise equal" | tee "$out/$name-check.log"
  else
    echo "check $name: CUDA against CPU after 200 steps: bound surface positions DIFFER" | tee "$out/$name-check.log"
    models_status=1
  fi
  "$bench" --model "$work/model.h5" --scenario "$scenario" --backend cuda 2>&1 | tee "$out/$name-bench.log"
  "$simulate" --model "$work/model.h5" --work "$work/cuda" --scenario "$scenario" --backend cuda --obj-frames 2>&1 |
    tee "$out/$name-cuda.log"
  bash "$root/bench/simulate/bench_frames.sh" "$simulate" "$work/model.h5" "$scenario" cuda scenario 0.5 \
    "$build/frames/$name" 2>&1 | tee "$out/frames-$name.log" || true
  mkdir -p "$out/$name"
  for surface in "$work/cuda/surfaces"/*/; do
    frames=("$surface"*.obj)
    cp "${frames[0]}" "${frames[-1]}" "$out/$name/"
  done
done

echo "== benchmark"
"$bench" --threads "$cpu_threads" 2>&1 | tee "$out/bench.log"

echo "== the CPU backend, scalar and SIMD, on 1, 2 and all threads against the host's copy (skin block)"
for threads in 1 2 "$(nproc)"; do
  "$bench" --scene skin --backend cpu --simd scalar,auto --threads "$threads" > "$out/cpu-$threads.log" 2>&1 || true
  grep -E "^host copy" "$out/cpu-$threads.log" || true
  sed -n '/^summary/,$p' "$out/cpu-$threads.log" | tail -n +2
done | tee "$out/cpu-threads.log"

echo
echo "== summary ($(date -u +%Y-%m-%d), $(nvidia-smi --query-gpu=name --format=csv,noheader | head -1), CPU backend on $cpu_threads threads)"
echo "tests:  ${tests_line:-none passed} ${failed_line}  (exit $tests_status)"
grep -E "^check " "$out/check.log" || echo "check: did not run (exit $check_status)"
grep -E "steps of .* ms:" "$out/simulate.log" | sed 's/^hexflesh-simulate: /simulate: /'
sed -n '/^summary/,$p' "$out/bench.log"
cat "$out/cpu-threads.log"
cat "$out"/frames-*.log 2>/dev/null || true
for folder in "${models[@]}"; do
  name=$(basename "$folder")
  grep -h "^check" "$out/$name-check.log" || true
  grep -E "ms/step" "$out/$name-bench.log" | tail -1
  grep -E "steps of .* ms:" "$out/$name-cuda.log" | sed "s/^hexflesh-simulate: /$name, whole scenario: /"
done
# Non-zero when a test failed, the skin block's check was not bitwise equal, or a model's point caches differ.
[ "$tests_status" -eq 0 ] && [ "$check_status" -eq 0 ] && [ "$models_status" -eq 0 ]
