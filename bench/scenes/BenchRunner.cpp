#include "BenchRunner.h"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <thread>

#include "hexflesh/util/Error.h"

namespace hexflesh::bench {

StageRun runStage(const std::string& command, const std::filesystem::path& reportPath) {
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  StageRun run;
  run.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (status != 0) throw Error(fmt::format("benchmark command failed ({}): {}", status, command));
  std::ifstream in(reportPath);
  if (!in) throw Error(fmt::format("{}: no report after {}", reportPath.string(), command));
  run.report = nlohmann::json::parse(in);
  return run;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const std::size_t middle = values.size() / 2;
  return values.size() % 2 ? values[middle] : 0.5 * (values[middle - 1] + values[middle]);
}

RepeatedStageRuns::RepeatedStageRuns(const std::string& command, const std::filesystem::path& reportPath, int runs) {
  for (int r = 0; r < std::max(1, runs); ++r) runs_.push_back(runStage(command, reportPath));
}

std::vector<RepeatedStageRuns> RepeatedStageRuns::interleaved(const std::vector<std::string>& commands,
                                                              const std::filesystem::path& reportPath, int runs) {
  std::vector<RepeatedStageRuns> repeated;
  for (std::size_t c = 0; c < commands.size(); ++c) repeated.push_back(RepeatedStageRuns());
  for (int r = 0; r < std::max(1, runs); ++r)
    for (std::size_t c = 0; c < commands.size(); ++c) repeated[c].runs_.push_back(runStage(commands[c], reportPath));
  return repeated;
}

double RepeatedStageRuns::wallSeconds() const {
  std::vector<double> values;
  for (const auto& run : runs_) values.push_back(run.wallSeconds);
  return bench::median(values);
}

double RepeatedStageRuns::median(const std::string& pointer) const {
  std::vector<double> values;
  const nlohmann::json::json_pointer at(pointer);
  for (const auto& run : runs_) {
    if (!run.report.contains(at)) throw Error(fmt::format("benchmark: the stage report has no '{}'", pointer));
    values.push_back(run.report.at(at).get<double>());
  }
  return bench::median(values);
}

std::string machineDescription() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  const double memory = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE)) / (1u << 30);
  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  return fmt::format("{}, {} cores, {:.0f} GiB, {}", cpu, std::thread::hardware_concurrency(), memory, date);
}

std::string stageExecutable(const std::string& stage) {
  return fmt::format("{}/stages/{}/hexflesh-{}", HEXFLESH_BINARY_DIR, stage, stage);
}

void benchStageOnScenes(
    const std::string& stage, const std::vector<std::string>& before, const std::vector<BenchScene>& scenes,
    const BenchOptions& options,
    const std::function<void(const BenchScene& scene, int threads, bool allCores, const RepeatedStageRuns& run)>& row) {
  const int cores = int(std::thread::hardware_concurrency());
  std::vector<std::string> executables;
  if (!options.baseline.empty()) executables.push_back(options.baseline.string());
  executables.push_back(stageExecutable(stage));
  for (const BenchScene& scene : scenes) {
    const std::filesystem::path out = options.work / ("out-" + stage) / scene.name;
    for (const std::string& earlier : before)
      runStage(fmt::format("{} --model '{}' --work '{}' --force", stageExecutable(earlier), scene.model.string(),
                           out.string()),
               out / (earlier + ".report.json"));
    for (const int threads : {1, cores}) {
      std::vector<std::string> commands;
      for (const std::string& executable : executables)
        commands.push_back(fmt::format("{} --model '{}' --work '{}' --threads {} --force", executable,
                                       scene.model.string(), out.string(), threads));
      const auto runs = RepeatedStageRuns::interleaved(commands, out / (stage + ".report.json"), options.runs);
      for (std::size_t e = 0; e < runs.size(); ++e) {
        BenchScene named = scene;
        if (e + 1 < runs.size()) named.name += " (before)";
        row(named, threads, threads == cores, runs[e]);
      }
      std::fflush(stdout);
    }
  }
}

}  // namespace hexflesh::bench
