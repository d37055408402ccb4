// bench_assemble: the assemble stage alone on the face-scale scene (n = 4), after running the earlier
// stages once; median of several runs, 1 thread and all cores; phase times, the size of model.inp and
// its material count from the stage's report.
//
//   ./build/bench/assemble/bench_assemble [--runs 5] [--work /tmp/hexflesh-bench]
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <thread>

#include "BenchRunner.h"
#include "BenchScenes.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh::bench {
namespace {

int runBenchmark(int runs, const std::filesystem::path& work) {
  const std::vector<std::pair<std::string, std::filesystem::path>> scenes = {
      {"face-scale 0.5 mm n=4", writeFaceScene(work / "face")}};
  const int cores = int(std::thread::hardware_concurrency());
  fmt::print("assemble stage, median of {} runs; {}\n\n", runs, machineDescription());
  fmt::print("| scene | threads | elements | nodes | inp materials | inp MB | wall s | read s | write h5 s | write inp s | "
             "peak MB | target |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [name, model] : scenes) {
    const auto out = work / "out-assemble" / name;
    std::vector<std::string> earlier = {"voxelise", "layers", "fibres"};
    if (loadModelDescription(model).boundary) earlier.push_back("boundary");
    earlier.push_back("bind");
    for (const std::string& stage : earlier)
      runStage(fmt::format("{} --model {} --work '{}' --force", stageExecutable(stage), model.string(), out.string()),
               out / (stage + ".report.json"));
    for (int threads : {1, cores}) {
      std::vector<double> wall, read, h5, inp, peak;
      nlohmann::json last;
      for (int r = 0; r < runs; ++r) {
        const StageRun run = runStage(fmt::format("{} --model {} --work '{}' --threads {} --force",
                                                  stageExecutable("assemble"), model.string(), out.string(), threads),
                                      out / "assemble.report.json");
        wall.push_back(run.wallSeconds);
        read.push_back(run.report["seconds"]["read"]);
        h5.push_back(run.report["seconds"]["write_h5"]);
        inp.push_back(run.report["seconds"]["write_inp"]);
        peak.push_back(run.report["peak_rss_bytes"].get<double>() / 1e6);
        last = run.report;
      }
      fmt::print("| {} | {} | {} | {} | {} | {:.0f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.0f} | {} |\n", name, threads,
                 last["counts"]["elements"].get<long>(), last["counts"]["nodes"].get<long>(),
                 last["counts"]["inp_materials"].get<long>(), last["inp_bytes"].get<double>() / 1e6, median(wall),
                 median(read), median(h5), median(inp), median(peak), threads == cores ? "≤ 1.0 s" : "");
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
  CLI::App app{"Benchmark of the assemble stage on the face-scale scene."};
  app.add_option("--runs", runs, "runs per scene and thread count (median reported)")->check(CLI::PositiveNumber);
  app.add_option("--work", work, "scratch folder for scenes and outputs");
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_assemble", [&] { return hexflesh::bench::runBenchmark(runs, work); });
}
