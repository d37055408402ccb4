#pragma once
// Running stage executables repeatedly and summarising their reports.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hexflesh::bench {

/// One run of a stage executable: its wall time seen from outside and the report it wrote.
struct StageRun {
  double wallSeconds = 0;
  nlohmann::json report;
};

/// Runs `command` (a stage with --force) and reads `reportPath` afterwards; throws if it fails.
StageRun runStage(const std::string& command, const std::filesystem::path& reportPath);

double median(std::vector<double> values);

/// `runs` runs of one stage command, summarised: medians of the wall time and of report values.
class RepeatedStageRuns {
 public:
  RepeatedStageRuns(const std::string& command, const std::filesystem::path& reportPath, int runs);
  /// `runs` runs of each command, interleaved run by run (A, B, A, B, …), so that a machine whose
  /// speed drifts slows both alike: before and after in the same run.
  static std::vector<RepeatedStageRuns> interleaved(const std::vector<std::string>& commands,
                                                    const std::filesystem::path& reportPath, int runs);
  /// Median wall time seen from outside, s.
  double wallSeconds() const;
  /// Median of a number in the reports, named by a JSON pointer ("/seconds/trace").
  double median(const std::string& pointer) const;
  /// Median peak resident memory the reports give, MB.
  double peakMegabytes() const { return median("/peak_rss_bytes") / 1e6; }
  /// The report of the last run (for counts, which do not vary).
  const nlohmann::json& lastReport() const { return runs_.back().report; }

 private:
  RepeatedStageRuns() = default;
  std::vector<StageRun> runs_;
};

/// A scene of a stage benchmark: its name in the table and its model.yaml.
struct BenchScene {
  std::string name;
  std::filesystem::path model;
};

/// The options every stage benchmark takes: --runs, --work and --baseline.
struct BenchOptions {
  int runs = 5;
  std::filesystem::path work = std::filesystem::temp_directory_path() / "hexflesh-bench";
  std::filesystem::path baseline;  ///< another build's executable of the benchmarked stage, or empty
  void addTo(CLI::App& app) {
    app.add_option("--runs", runs, "runs per scene and thread count (median reported)")->check(CLI::PositiveNumber);
    app.add_option("--work", work, "scratch folder for scenes and outputs");
    app.add_option("--baseline", baseline,
                   "another build's executable of the same stage (before a change): every row is timed for it "
                   "too, run for run with this build's, and printed first, its scene marked 'before'")
        ->check(CLI::ExistingFile);
  }
};

/// The rows of a stage benchmark: for each scene, the stages in `before` run once on it (into
/// `work`/out-<stage>/<scene>), then `stage` `options.runs` times on 1 thread and as often on every
/// core; `row(scene, threads, allCores, runs)` prints the row of each. With a baseline, its runs
/// alternate with this build's and its row comes first, the scene's name ending in " (before)".
void benchStageOnScenes(
    const std::string& stage, const std::vector<std::string>& before, const std::vector<BenchScene>& scenes,
    const BenchOptions& options,
    const std::function<void(const BenchScene& scene, int threads, bool allCores, const RepeatedStageRuns& run)>& row);

/// "CPU model, N cores, M GiB, date" of this machine, for the figures' header.
std::string machineDescription();

/// Path of a built stage executable.
std::string stageExecutable(const std::string& stage);

}  // namespace hexflesh::bench
