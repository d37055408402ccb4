// bench_layers: the layers stage alone on the skin block and the face-scale scene (n = 4, the
// paper's dermis and stratum corneum), median of several runs, 1 thread and all cores; phase times,
// depth queries and epidermis counts from the stage's report.
//
//   ./build/bench/layers/bench_layers [--runs 5] [--work /tmp/hexflesh-bench]
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "BenchRunner.h"
#include "BenchScenes.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh::bench {
namespace {

int runBenchmark(const BenchOptions& options) {
  const std::vector<BenchScene> scenes = {{"skin block 0.5 mm n=4", skinBlockModel()},
                                          {"face-scale 0.5 mm n=4", writeFaceScene(options.work / "face")}};
  fmt::print("layers stage, median of {} runs; {}\n\n", options.runs, machineDescription());
  fmt::print(
      "| scene | threads | elements | outer triangles | depth queries | type 1 | type 3 | wall s | distance s | "
      "intersect s | layers s | write s | peak MB | target |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  benchStageOnScenes(
      "layers", {"voxelise"}, scenes, options,
      [](const BenchScene& scene, int threads, bool allCores, const RepeatedStageRuns& run) {
        const nlohmann::json& last = run.lastReport();
        const bool face = scene.name.rfind("face", 0) == 0;
        fmt::print("| {} | {} | {} | {} | {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.0f} | {} |\n",
                   scene.name, threads, last["counts"]["elements"].get<long>(), last["outer_triangles"].get<long>(),
                   last["counts"]["depth_queries"].get<long>(), last["counts"]["epidermis_type_1"].get<long>(),
                   last["counts"]["epidermis_type_3"].get<long>(), run.wallSeconds(), run.median("/seconds/distance"),
                   run.median("/seconds/intersect"), run.median("/seconds/layers"), run.median("/seconds/write"),
                   run.peakMegabytes(), allCores ? (face ? "≤ 1.0 s, ≤ 400 MB" : "≤ 0.2 s") : "");
      });
  return 0;
}

}  // namespace
}  // namespace hexflesh::bench

int main(int argc, char** argv) {
  hexflesh::bench::BenchOptions options;
  CLI::App app{"Benchmark of the layers stage on the skin block and the face-scale scene."};
  options.addTo(app);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_layers", [&] { return hexflesh::bench::runBenchmark(options); });
}
