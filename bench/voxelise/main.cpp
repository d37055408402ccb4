// bench_voxelise: the voxelise stage alone on the three scenes of issue 2, median of several runs,
// with 1 thread (the paper's single-threaded baseline) and with every core.
//
//   ./build/bench/voxelise/bench_voxelise [--runs 5] [--work /tmp/hexflesh-bench]
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "BenchRunner.h"
#include "BenchScenes.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh::bench {
namespace {

struct Targets {
  double seconds, megabytes;  ///< issue 2's targets on 2 cores (0: none)
  std::string paper;          ///< the paper's whole-generation figure, single-threaded
};

int runBenchmark(const BenchOptions& options) {
  const std::vector<BenchScene> scenes = {{"skin block 0.5 mm n=4", skinBlockModel()},
                                          {"armadillo 2.5 mm n=10", writeArmadilloScene(options.work / "armadillo")},
                                          {"face-scale 0.5 mm n=4", writeFaceScene(options.work / "face")}};
  const std::vector<Targets> targets = {
      {0.3, 0, "0:23, 496 MB"}, {0.3, 0, "0:41, 148 MB"}, {1.5, 300, "6:00, 3250 MB"}};
  fmt::print("voxelise stage, median of {} runs; {}\n\n", options.runs, machineDescription());
  fmt::print(
      "| scene | threads | elements | nodes | wall s | trace s | number s | write s | samples/s | peak MB | target | "
      "paper (whole generation) |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  benchStageOnScenes(
      "voxelise", {}, scenes, options,
      [&](const BenchScene& scene, int threads, bool allCores, const RepeatedStageRuns& run) {
        const Targets& aim = targets[std::size_t(&scene - scenes.data())];
        const nlohmann::json& last = run.lastReport();
        const std::string target =
            allCores
                ? fmt::format("≤ {} s{}", aim.seconds, aim.megabytes > 0 ? fmt::format(", ≤ {} MB", aim.megabytes) : "")
                : "";
        fmt::print("| {} | {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3g} | {:.0f} | {} | {} |\n",
                   scene.name, threads, last["counts"]["elements"].get<long>(), last["counts"]["nodes"].get<long>(),
                   run.wallSeconds(), run.median("/seconds/trace"), run.median("/seconds/number"),
                   run.median("/seconds/write"), run.median("/samples_per_second"), run.peakMegabytes(), target,
                   aim.paper);
      });
  return 0;
}

}  // namespace
}  // namespace hexflesh::bench

int main(int argc, char** argv) {
  hexflesh::bench::BenchOptions options;
  CLI::App app{"Benchmark of the voxelise stage on the skin block, the armadillo and the face-scale scene."};
  options.addTo(app);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_voxelise", [&] { return hexflesh::bench::runBenchmark(options); });
}
