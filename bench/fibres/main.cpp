// bench_fibres: the fibres stage alone on the skin block and the face-scale scene (three muscles,
// n = 4), median of several runs, 1 thread and all cores; inversions per second and mean Newton
// iterations from the stage's report.
//
//   ./build/bench/fibres/bench_fibres [--runs 5] [--work /tmp/hexflesh-bench]
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "BenchRunner.h"
#include "BenchScenes.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh::bench {
namespace {

int runBenchmark(const BenchOptions& options) {
  const std::vector<BenchScene> scenes = {{"skin block 0.5 mm n=4", skinBlockModel()},
                                          {"face-scale 0.5 mm n=4, 3 muscles", writeFaceScene(options.work / "face")}};
  fmt::print("fibres stage, median of {} runs; {}\n\n", options.runs, machineDescription());
  fmt::print(
      "| scene | threads | muscle elements | inversions | wall s | fibres s | inversions/s | Newton iterations | "
      "outside | not converged | peak MB | target |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  benchStageOnScenes(
      "fibres", {"voxelise"}, scenes, options,
      [](const BenchScene& scene, int threads, bool allCores, const RepeatedStageRuns& run) {
        const nlohmann::json& last = run.lastReport();
        long elements = 0, inversions = 0, outside = 0, failed = 0;
        double iterations = 0;
        for (const auto& muscle : last["muscles"]) {
          elements += muscle["elements"].get<long>();
          inversions += muscle["inversions"].get<long>();
          outside += muscle["outside"].get<long>();
          failed += muscle["not_converged"].get<long>();
          iterations += muscle["mean_newton_iterations"].get<double>() * muscle["inversions"].get<double>();
        }
        fmt::print("| {} | {} | {} | {} | {:.3f} | {:.3f} | {:.3g} | {:.2f} | {} | {} | {:.0f} | {} |\n", scene.name,
                   threads, elements, inversions, run.wallSeconds(), run.median("/seconds/fibres"),
                   run.median("/inversions_per_second"), inversions ? iterations / inversions : 0.0, outside, failed,
                   run.peakMegabytes(), allCores && scene.name.rfind("face", 0) == 0 ? "≤ 1.0 s" : "");
      });
  return 0;
}

}  // namespace
}  // namespace hexflesh::bench

int main(int argc, char** argv) {
  hexflesh::bench::BenchOptions options;
  CLI::App app{"Benchmark of the fibres stage on the skin block and the face-scale scene."};
  options.addTo(app);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_fibres", [&] { return hexflesh::bench::runBenchmark(options); });
}
