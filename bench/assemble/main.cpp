// bench_assemble: the assemble stage alone on the face-scale scene (n = 4) and the 0.5 mm forehead, after
// running the earlier stages once; median of several runs, 1 thread and all cores; phase times, the size
// of model.h5 and model.inp and the deck's material count from the stage's report. With --baseline, an
// earlier build's hexflesh-assemble runs on the same tables in the same rounds, for before-and-after rows.
//
//   ./build/bench/assemble/bench_assemble [--runs 5] [--work /tmp/hexflesh-bench] [--baseline OLD/hexflesh-assemble]
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <thread>

#include "BenchRunner.h"
#include "BenchScenes.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh::bench {
namespace {

int runBenchmark(int runs, const std::filesystem::path& work, const std::string& baseline) {
  std::vector<BenchScene> scenes = {{"face-scale 0.5 mm n=4", writeFaceScene(work / "face")}};
  const std::filesystem::path forehead = std::filesystem::path(HEXFLESH_SOURCE_DIR) / "data/small/forehead/model.yaml";
  if (std::filesystem::exists(forehead)) scenes.push_back({"forehead 0.5 mm", forehead});
  std::vector<std::pair<std::string, std::string>> builds;
  if (!baseline.empty()) builds.emplace_back("baseline", baseline);
  builds.emplace_back("this build", stageExecutable("assemble"));

  fmt::print("assemble stage, median of {} runs; {}\n\n", runs, machineDescription());
  fmt::print(
      "| scene | build | threads | elements | nodes | model.h5 MB | inp MB | wall s | read s | write h5 s | "
      "write inp s | peak MB | target |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const int cores = int(std::thread::hardware_concurrency());
  for (const BenchScene& scene : scenes) {
    const std::filesystem::path out = work / "out-assemble" / scene.name;
    std::vector<std::string> earlier = {"voxelise", "layers", "fibres"};
    if (loadModelDescription(scene.model).boundary) earlier.push_back("boundary");
    earlier.push_back("bind");
    for (const std::string& stage : earlier)
      runStage(fmt::format("{} --model '{}' --work '{}' --force", stageExecutable(stage), scene.model.string(),
                           out.string()),
               out / (stage + ".report.json"));
    for (const int threads : {1, cores})
      for (const auto& [build, executable] : builds) {
        const RepeatedStageRuns run(fmt::format("{} --model '{}' --work '{}' --threads {} --force", executable,
                                                scene.model.string(), out.string(), threads),
                                    out / "assemble.report.json", runs);
        const nlohmann::json& last = run.lastReport();
        const bool face = scene.name.rfind("face", 0) == 0;
        const std::string target = threads != cores ? "" : face ? "≤ 1.0 s" : "model.h5 ≤ 30 MB";
        fmt::print("| {} | {} | {} | {} | {} | {:.1f} | {:.0f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.0f} | {} |\n",
                   scene.name, build, threads, last["counts"]["elements"].get<long>(),
                   last["counts"]["nodes"].get<long>(), double(std::filesystem::file_size(out / "model.h5")) / 1e6,
                   last["inp_bytes"].get<double>() / 1e6, run.wallSeconds(), run.median("/seconds/read"),
                   run.median("/seconds/write_h5"), run.median("/seconds/write_inp"), run.peakMegabytes(), target);
        std::fflush(stdout);
      }
  }
  return 0;
}

}  // namespace
}  // namespace hexflesh::bench

int main(int argc, char** argv) {
  int runs = 5;
  std::filesystem::path work = std::filesystem::temp_directory_path() / "hexflesh-bench";
  std::string baseline;
  CLI::App app{"Benchmark of the assemble stage on the face-scale scene and the 0.5 mm forehead."};
  app.add_option("--runs", runs, "runs per scene, build and thread count (median reported)")
      ->check(CLI::PositiveNumber);
  app.add_option("--work", work, "scratch folder for scenes and outputs");
  app.add_option("--baseline", baseline, "an earlier build's hexflesh-assemble, run on the same tables for comparison")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_assemble", [&] { return hexflesh::bench::runBenchmark(runs, work, baseline); });
}
