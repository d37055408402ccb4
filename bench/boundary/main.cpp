// bench_boundary: the boundary stage alone on the skin block and the face-scale scene (the skull
// sliding, the cut edges rigid), median of several runs, 1 thread and all cores; phase times and
// node counts from the stage's report.
//
//   ./build/bench/boundary/bench_boundary [--runs 5] [--work /tmp/hexflesh-bench]
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "BenchRunner.h"
#include "BenchScenes.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh::bench {
namespace {

int runBenchmark(const BenchOptions& options) {
  const std::vector<BenchScene> scenes = {{"skin block 0.5 mm", skinBlockModel()},
                                          {"face-scale 0.5 mm", writeFaceScene(options.work / "face")}};
  fmt::print("boundary stage, median of {} runs; {}\n\n", options.runs, machineDescription());
  fmt::print(
      "| scene | threads | nodes | outermost | sliding | rigid | sdf voxels | wall s | read s | prepare s | "
      "restrict s | distance grids s | write s | peak MB | target |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  benchStageOnScenes("boundary", {"voxelise"}, scenes, options,
                     [](const BenchScene& scene, int threads, bool allCores, const RepeatedStageRuns& run) {
                       const nlohmann::json& last = run.lastReport();
                       long voxels = 0;
                       for (const auto& surface : last["surfaces"])
                         if (surface.contains("distance_grid"))
                           voxels += surface["distance_grid"]["active_voxels"].get<long>();
                       const bool face = scene.name.rfind("face", 0) == 0;
                       fmt::print(
                           "| {} | {} | {} | {} | {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | "
                           "{:.0f} | {} |\n",
                           scene.name, threads, last["counts"]["nodes"].get<long>(),
                           last["counts"]["outermost_nodes"].get<long>(), last["counts"]["sliding"].get<long>(),
                           last["counts"]["rigid"].get<long>(), voxels, run.wallSeconds(),
                           run.median("/seconds/read_elements"), run.median("/seconds/prepare"),
                           run.median("/seconds/restrict"), run.median("/seconds/distance_grids"),
                           run.median("/seconds/write"), run.peakMegabytes(), allCores && face ? "≤ 0.5 s" : "");
                     });
  return 0;
}

}  // namespace
}  // namespace hexflesh::bench

int main(int argc, char** argv) {
  hexflesh::bench::BenchOptions options;
  CLI::App app{"Benchmark of the boundary stage on the skin block and the face-scale scene."};
  options.addTo(app);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_boundary", [&] { return hexflesh::bench::runBenchmark(options); });
}
