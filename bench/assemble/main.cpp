// bench_assemble: the assemble stage alone on the face-scale scene (n = 4), after running the earlier
// stages once; median of several runs, 1 thread and all cores; phase times, the size of model.inp and
// its material count from the stage's report.
//
//   ./build/bench/assemble/bench_assemble [--runs 5] [--work /tmp/hexflesh-bench]
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "BenchRunner.h"
#include "BenchScenes.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh::bench {
namespace {

int runBenchmark(int runs, const std::filesystem::path& work) {
  const std::vector<BenchScene> scenes = {{"face-scale 0.5 mm n=4", writeFaceScene(work / "face")}};
  std::vector<std::string> earlier = {"voxelise", "layers", "fibres"};
  if (loadModelDescription(scenes.front().model).boundary) earlier.push_back("boundary");
  earlier.push_back("bind");
  fmt::print("assemble stage, median of {} runs; {}\n\n", runs, machineDescription());
  fmt::print(
      "| scene | threads | elements | nodes | inp materials | inp MB | wall s | read s | write h5 s | write inp s | "
      "peak MB | target |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  benchStageOnScenes(
      "assemble", earlier, scenes, runs, work,
      [](const BenchScene& scene, int threads, bool allCores, const RepeatedStageRuns& run) {
        const nlohmann::json& last = run.lastReport();
        fmt::print("| {} | {} | {} | {} | {} | {:.0f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.0f} | {} |\n",
                   scene.name, threads, last["counts"]["elements"].get<long>(), last["counts"]["nodes"].get<long>(),
                   last["counts"]["inp_materials"].get<long>(), last["inp_bytes"].get<double>() / 1e6,
                   run.wallSeconds(), run.median("/seconds/read"), run.median("/seconds/write_h5"),
                   run.median("/seconds/write_inp"), run.peakMegabytes(), allCores ? "≤ 1.0 s" : "");
      });
  return 0;
}

}  // namespace
}  // namespace hexflesh::bench

int main(int argc, char** argv) {
  int runs = 5;
  std::filesystem::path work = std::filesystem::temp_directory_path() / "hexflesh-bench";
  CLI::App app{"Benchmark of the assemble stage on the face-scale scene."};
  app.add_option("--runs", runs, "runs per scene and thread count (median reported)")->check(CLI::PositiveNumber);
  app.add_option("--work", work, "scratch folder for scenes and outputs");
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_assemble", [&] { return hexflesh::bench::runBenchmark(runs, work); });
}
