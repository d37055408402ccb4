// hexflesh-bench-simulate: time per TLED step on synthetic scenes, next to the measured copy bandwidth
// of the device and of the host's threads (the memory limit each backend works against), and the
// CUDA-against-CPU check.
//
// Sample runs:
//   hexflesh-bench-simulate                       # skin block and face-scale scene, every backend built
//   hexflesh-bench-simulate --scene skin --backend cpu
//   hexflesh-bench-simulate --scene skin --backend cpu --simd scalar,avx2,avx512 --threads 2
//   hexflesh-bench-simulate --check-backends      # CUDA vs CPU after 1,000 steps of the skin block
//   hexflesh-bench-simulate --write-model work/skin  # the skin block as model.h5 + scenario.json
//   hexflesh-bench-simulate --model work/forehead/model.h5 --scenario frontalis.json  # a model of the pipeline
//
// Scenes: "skin" is the paper's skin block, 120 x 120 x 9 voxels of 0.5 mm = 129,600 elements;
// "face" a face-scale block of 160 x 160 x 20 voxels = 512,000 elements (paper: 503,530), same layers.
#include <fmt/core.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#if defined(HEXFLESH_WITH_CUDA)
#include <cuda_runtime.h>
#endif

#include "hexflesh/solver/SimdPasses.h"
#include "hexflesh/solver/Solver.h"
#include "hexflesh/solver/SyntheticModels.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"

namespace {

using namespace hexflesh;
using namespace hexflesh::solver;

std::string cpuName() {
  std::ifstream info("/proc/cpuinfo");
  std::string line;
  while (std::getline(info, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

std::string hostName() {
  char name[256] = {0};
  gethostname(name, sizeof(name) - 1);
  return name;
}

/// Bytes one step must move through memory with this design: every array each pass touches, once per
/// pass (displacements of a node read once per pass, not once per element that shares it), and the
/// corner forces written by the element pass and read by the node pass.
double bytesPerStep(const SolverData& data) {
  const double E = data.elementCount, N = data.nodeCount, P = double(data.fibreMuscle.size()),
               S = double(data.slidingAnchor.size());
  const double elementPass = E * (32 + 8 + 4 + 128) + P * (16 + 4) + N * 16;
  // Node pass: slot offsets, u and d read and written, inverse mass, constraint; sliding records.
  const double nodePass = N * (4 + 16 + 16 + 16 + 16 + 4 + 4) + E * (32 + 128) + S * (16 + 16);
  return elementPass + nodePass;
}

struct Timing {
  double medianMs = 0, minMs = 0;
};

/// Median over `batches` of the time per step of a batch of `batchSteps` steps, after `warmup` steps.
Timing timeSteps(Solver& solver, int warmup, int batches, int batchSteps) {
  solver.advance(warmup);
  solver.backend().synchronize();
  std::vector<double> perStep;
  for (int b = 0; b < batches; ++b) {
    const auto start = std::chrono::steady_clock::now();
    solver.advance(batchSteps);
    solver.backend().synchronize();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    perStep.push_back(1e3 * seconds / batchSteps);
  }
  if (solver.blowupNode() >= 0) throw Error("the benchmark scene blew up; the timings would mean nothing");
  std::sort(perStep.begin(), perStep.end());
  return {perStep[perStep.size() / 2], perStep.front()};
}

/// Morton code of a point's offsets within its 8³ tile (3 bits per axis, interleaved).
int mortonWithinTile(const std::array<std::int32_t, 3>& p) {
  int code = 0;
  for (int bit = 0; bit < 3; ++bit)
    for (int axis = 0; axis < 3; ++axis) code |= ((p[axis] & 7) >> bit & 1) << (3 * bit + (2 - axis));
  return code;
}

/// The order of points (elements' voxels or nodes) by tile, as stored, then by Morton code inside each tile.
std::vector<std::int32_t> mortonOrder(const std::vector<std::array<std::int32_t, 3>>& points) {
  std::vector<std::int32_t> order(points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::int32_t(i);
  const auto key = [&](std::int32_t i) {
    const auto& p = points[std::size_t(i)];
    return std::tuple(p[0] >> 3, p[1] >> 3, p[2] >> 3, mortonWithinTile(p));
  };
  std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) { return key(a) < key(b); });
  return order;
}

/// `model` with its elements and nodes in Morton order inside each tile (--order morton): the same
/// model, numbered otherwise, to time against the tile order the pipeline writes.
SolverModel reorderedWithinTiles(const SolverModel& model) {
  const std::vector<std::int32_t> elements = mortonOrder(model.elementIjk), nodes = mortonOrder(model.nodeIjk);
  std::vector<std::int32_t> newNode(nodes.size()), newElement(elements.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) newNode[std::size_t(nodes[i])] = std::int32_t(i);
  for (std::size_t i = 0; i < elements.size(); ++i) newElement[std::size_t(elements[i])] = std::int32_t(i);
  SolverModel out = model;
  const auto permute = [](auto& values, const auto& source, const std::vector<std::int32_t>& order) {
    if (source.empty()) return;
    for (std::size_t i = 0; i < order.size(); ++i) values[i] = source[std::size_t(order[i])];
  };
  permute(out.nodeIjk, model.nodeIjk, nodes);
  permute(out.nodeKind, model.nodeKind, nodes);
  permute(out.rigidGroup, model.rigidGroup, nodes);
  permute(out.loadGroup, model.loadGroup, nodes);
  permute(out.slidingSurface, model.slidingSurface, nodes);
  permute(out.slidingDistance, model.slidingDistance, nodes);
  permute(out.elasticAnchorStiffness, model.elasticAnchorStiffness, nodes);
  permute(out.elementIjk, model.elementIjk, elements);
  permute(out.mu, model.mu, elements);
  permute(out.kappa, model.kappa, elements);
  permute(out.density, model.density, elements);
  for (std::size_t i = 0; i < elements.size(); ++i)
    for (int c = 0; c < 8; ++c)
      out.elementNodes[i][std::size_t(c)] =
          newNode[std::size_t(model.elementNodes[std::size_t(elements[i])][std::size_t(c)])];
  for (ElementFibre& fibre : out.fibres) fibre.element = newElement[std::size_t(fibre.element)];
  std::stable_sort(out.fibres.begin(), out.fibres.end(),
                   [](const ElementFibre& a, const ElementFibre& b) { return a.element < b.element; });
  for (BoundSurface& surface : out.boundSurfaces) {
    for (std::int32_t& e : surface.element) e = newElement[std::size_t(e)];
    surface.blend = {};
  }
  validateModel(out, "the model in Morton order");
  return out;
}

/// The host's copy bandwidth in GB/s (bytes read + written, as STREAM's copy counts them) over the
/// threads the TBB backend gets: one 512 MiB buffer into another in blocks spread over those threads,
/// the median of 10 after 2 unmeasured (the pages are touched before).
double measureHostCopyBandwidth() {
  const std::size_t bytes = std::size_t(512) << 20, block = std::size_t(1) << 20;
  std::vector<char> source(bytes, 1), target(bytes, 0);
  const auto copy = [&] {
    tbb::parallel_for(std::size_t{0}, bytes / block,
                      [&](std::size_t b) { std::memcpy(target.data() + b * block, source.data() + b * block, block); });
  };
  std::vector<double> rates;
  for (int i = 0; i < 12; ++i) {
    const auto start = std::chrono::steady_clock::now();
    copy();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (i >= 2) rates.push_back(2.0 * double(bytes) / seconds / 1e9);
  }
  std::sort(rates.begin(), rates.end());
  return rates[rates.size() / 2];
}

/// Device-to-device copy bandwidth in GB/s (bytes read + written), median of 20 copies of 1 GiB.
double measureCopyBandwidth() {
#if defined(HEXFLESH_WITH_CUDA)
  const std::size_t bytes = std::size_t(1) << 30;
  void *source = nullptr, *target = nullptr;
  if (cudaMalloc(&source, bytes) != cudaSuccess || cudaMalloc(&target, bytes) != cudaSuccess)
    throw Error("cannot allocate 2 GiB for the copy benchmark");
  cudaMemset(source, 1, bytes);
  cudaEvent_t begin, end;
  cudaEventCreate(&begin);
  cudaEventCreate(&end);
  for (int i = 0; i < 3; ++i) cudaMemcpy(target, source, bytes, cudaMemcpyDeviceToDevice);
  std::vector<double> rates;
  for (int i = 0; i < 20; ++i) {
    cudaEventRecord(begin);
    cudaMemcpy(target, source, bytes, cudaMemcpyDeviceToDevice);
    cudaEventRecord(end);
    cudaEventSynchronize(end);
    float ms = 0;
    cudaEventElapsedTime(&ms, begin, end);
    rates.push_back(2.0 * bytes / (ms * 1e-3) / 1e9);
  }
  cudaEventDestroy(begin);
  cudaEventDestroy(end);
  cudaFree(source);
  cudaFree(target);
  if (cudaGetLastError() != cudaSuccess) throw Error("the copy benchmark failed");
  std::sort(rates.begin(), rates.end());
  return rates[rates.size() / 2];
#else
  return 0;
#endif
}

std::array<std::int32_t, 3> sceneVoxels(const std::string& scene) {
  if (scene == "skin") return {120, 120, 9};
  if (scene == "face") return {160, 160, 20};
  throw Error("unknown scene '" + scene + "' (skin or face)");
}

Scenario contractionScenario(double rampTime) {
  return parseScenario(skinBlockScenarioJson(1e9, rampTime, 0), "benchmark scenario");
}

int checkBackends(int steps, double tolerance) {
  const SolverModel model = makeSkinBlockModel();
  const Scenario scenario = contractionScenario(2.0);
  Solver cpu(model, scenario, BackendKind::Cpu);
  Solver cuda(model, scenario, BackendKind::Cuda);
  logInfo("check: skin block, {} elements, {} steps of {:.6g} ms on {} and {}", model.elementCount(), steps,
          cpu.timeStep(), cpu.backendDescription(), cuda.backendDescription());
  cpu.advance(steps);
  cuda.advance(steps);
  const auto a = cpu.displacements(), b = cuda.displacements();
  double maxDifference = 0, maxDisplacement = 0;
  for (std::size_t n = 0; n < a.size(); ++n) {
    double d2 = 0, u2 = 0;
    for (int k = 0; k < 3; ++k) {
      d2 += (a[n][k] - b[n][k]) * (a[n][k] - b[n][k]);
      u2 += a[n][k] * a[n][k];
    }
    maxDifference = std::max(maxDifference, std::sqrt(d2));
    maxDisplacement = std::max(maxDisplacement, std::sqrt(u2));
  }
  const double relative = maxDifference / maxDisplacement;
  const bool pass = std::isfinite(relative) && relative <= tolerance && maxDisplacement > 0;
  fmt::print(
      "check cuda-vs-cpu skin-block steps={} max|u|={:.6g} mm max|du|={:.3g} mm relative={:.3g} "
      "tolerance={:.3g} {}\n",
      steps, maxDisplacement, maxDifference, relative, tolerance, pass ? "PASS" : "FAIL");
  return pass ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return runMain("hexflesh-bench-simulate", [&]() -> int {
    std::string scenes = "skin,face", backends = "auto", writeModelTo, modelFile, scenarioFile;
    int warmup = 200, batches = 15, batchSteps = 100, checkSteps = 1000;
    bool check = false;
    double tolerance = 0;  // the backends do the same float operations in the same order (docs/solver.md)
    int threads = 0;
    std::string simd;  // as HEXFLESH_SIMD says
    std::string order = "tile";
    CLI::App app{"Benchmarks the TLED step (ms/step, effective bandwidth vs a device-to-device copy)",
                 "hexflesh-bench-simulate"};
    app.add_option("--scene", scenes, "skin, face, or skin,face");
    app.add_option("--backend", backends, "cpu, cuda, cpu,cuda, or auto (every backend available)");
    app.add_option("--warmup", warmup, "steps before timing")->check(CLI::NonNegativeNumber);
    app.add_option("--batches", batches, "timed batches (the median is reported)")->check(CLI::PositiveNumber);
    app.add_option("--batch-steps", batchSteps, "steps per timed batch")->check(CLI::PositiveNumber);
    app.add_flag("--check-backends", check, "compare CUDA with the CPU on the skin block and exit");
    app.add_option("--check-steps", checkSteps, "steps of the CUDA-vs-CPU check")->check(CLI::PositiveNumber);
    app.add_option("--check-tolerance", tolerance,
                   "max relative displacement difference of the check (default 0: bitwise equal)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--threads", threads, "CPU threads for the TBB backend (0: all)")->check(CLI::NonNegativeNumber);
    app.add_option("--simd", simd,
                   "the CPU backend's passes: a list of auto (the widest this CPU runs), scalar, avx2, avx512, to "
                   "time each (sets HEXFLESH_SIMD; default: as HEXFLESH_SIMD says)");
    app.add_option("--model", modelFile,
                   "time this model.h5 (written by hexflesh-assemble) instead of the synthetic scenes")
        ->check(CLI::ExistingFile);
    app.add_option("--scenario", scenarioFile, "the loading for --model (default: none, the model at rest)")
        ->check(CLI::ExistingFile);
    app.add_option("--order", order,
                   "tile: the elements and nodes as stored (tile order); morton: reordered by Morton code inside "
                   "each tile, to compare")
        ->check(CLI::IsMember({"tile", "morton"}));
    app.add_option("--write-model", writeModelTo,
                   "write the skin block model.h5 and scenario.json into this folder and exit");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& error) {
      return app.exit(error);
    }
    if (!writeModelTo.empty()) {
      std::filesystem::create_directories(writeModelTo);
      writeModel(std::filesystem::path(writeModelTo) / "model.h5", makeSkinBlockModel());
      std::ofstream(std::filesystem::path(writeModelTo) / "scenario.json") << skinBlockScenarioJson(10.0, 5.0, 0.5);
      logInfo("wrote {}/model.h5 and scenario.json", writeModelTo);
      return 0;
    }
    std::unique_ptr<tbb::global_control> threadLimit;
    if (threads > 0)
      threadLimit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
    if (check) return checkBackends(checkSteps, tolerance);

    std::string gpuName;
    const bool haveGpu = cudaDeviceAvailable(&gpuName);
    std::vector<BackendKind> kinds;
    if (backends == "auto") {
      kinds.push_back(BackendKind::Cpu);
      if (haveGpu) kinds.push_back(BackendKind::Cuda);
    } else {
      if (backends.find("cpu") != std::string::npos) kinds.push_back(BackendKind::Cpu);
      if (backends.find("cuda") != std::string::npos) kinds.push_back(BackendKind::Cuda);
    }
    // The CPU runs: one per SIMD path asked for, each forced by HEXFLESH_SIMD as a user forces it.
    std::vector<std::string> simdPaths;
    if (simd.empty()) simdPaths.push_back("");
    for (std::string rest = simd; !rest.empty();) {
      const auto comma = rest.find(',');
      simdPaths.push_back(rest.substr(0, comma));
      rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
      parseSimdPath(simdPaths.back().c_str());  // refuses an unknown or unsupported path before any run
    }
    const bool cpuRuns = std::find(kinds.begin(), kinds.end(), BackendKind::Cpu) != kinds.end();
    const double copyBandwidth = haveGpu ? measureCopyBandwidth() : 0;
    const double hostCopyBandwidth = cpuRuns ? measureHostCopyBandwidth() : 0;
    fmt::print("machine: host {}, CPU {} ({} hardware threads), GPU {}\n", hostName(), cpuName(),
               sysconf(_SC_NPROCESSORS_ONLN), haveGpu ? gpuName : "none");
    if (haveGpu) fmt::print("device-to-device copy: {:.0f} GB/s (read + write, median of 20 x 1 GiB)\n", copyBandwidth);
    if (cpuRuns)
      fmt::print("host copy on {} threads: {:.1f} GB/s (read + write, STREAM-like, median of 10 x 512 MiB)\n",
                 cpuBackendThreads(), hostCopyBandwidth);

    std::vector<std::string> lines;
    if (!scenarioFile.empty() && modelFile.empty())
      throw Error("--scenario is the loading of --model: give --model too");
    if (!modelFile.empty()) scenes = std::filesystem::path(modelFile).parent_path().filename().string();
    for (std::string scene; !scenes.empty();) {
      const auto comma = modelFile.empty() ? scenes.find(',') : std::string::npos;
      scene = scenes.substr(0, comma);
      scenes = comma == std::string::npos ? "" : scenes.substr(comma + 1);
      SolverModel model = modelFile.empty() ? makeSkinBlockModel(sceneVoxels(scene)) : readModel(modelFile);
      if (order == "morton") model = reorderedWithinTiles(model);
      const Scenario scenario = modelFile.empty()      ? contractionScenario(1.0)
                                : scenarioFile.empty() ? parseScenario("{}", "no scenario")
                                                       : readScenario(scenarioFile);
      std::vector<std::pair<BackendKind, std::string>> runs;
      for (BackendKind kind : kinds)
        if (kind == BackendKind::Cpu)
          for (const std::string& path : simdPaths) runs.emplace_back(kind, path);
        else
          runs.emplace_back(kind, "");
      for (const auto& [kind, path] : runs) {
        if (!path.empty()) setenv("HEXFLESH_SIMD", path.c_str(), 1);
        Solver solver(model, scenario, kind);
        // Fewer steps on the CPU: it is 100x slower and the median settles quickly.
        const bool onCpu = kind == BackendKind::Cpu;
        const Timing timing =
            timeSteps(solver, onCpu ? std::min(warmup, 20) : warmup, onCpu ? std::min(batches, 5) : batches,
                      onCpu ? std::max(1, batchSteps / 10) : batchSteps);
        const double bytes = bytesPerStep(solver.data());
        const double bandwidth = bytes / (timing.medianMs * 1e-3) / 1e9;
        std::string line =
            fmt::format("{:<5} {:>8} elements {:>8} nodes  {:<34} {:9.4f} ms/step (min {:.4f})  {:7.1f} GB/s modelled",
                        scene, model.elementCount(), model.nodeCount(), solver.backendDescription(), timing.medianMs,
                        timing.minMs, bandwidth);
        const double limit = onCpu ? hostCopyBandwidth : copyBandwidth;
        if (limit > 0) line += fmt::format("  = {:.0f}% of copy", 100.0 * bandwidth / limit);
        line += fmt::format("  ({:.1f} MB/step)", bytes / 1e6);
        if (const DeviceMemory memory = solver.backend().deviceMemory(); memory.total > 0)
          line +=
              fmt::format("  GPU memory {:.0f} MB arrays, {:.0f} MB in use", memory.arrays / 1e6, memory.inUse / 1e6);
        fmt::print("{}\n", line);
        std::fflush(stdout);
        lines.push_back(line);
      }
    }
    fmt::print(
        "\nsummary (median ms/step; targets: skin H100 <= 0.05, skin CPU 2 cores <= 15 and >= 50% of the host's copy, "
        "face H100 <= 0.15 and >= 50% of copy)\n");
    for (const auto& line : lines) fmt::print("{}\n", line);
    return 0;
  });
}
