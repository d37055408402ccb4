#pragma once
#include <tbb/global_control.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hexflesh/grid/TileBox.h"
#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/stage/StageCache.h"
#include "hexflesh/stage/StageOptions.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/StageLock.h"

namespace hexflesh {

/// One run of a generation stage: what every stage's main does around its own work. It owns the
/// options' thread limit, the stage cache, the phase clocks, the atomic outputs and the report's
/// header, so that a main keeps only its own work and counts:
///
///   StageRun run("boundary", options);
///   const ModelDescription description = loadModelDescription(options.model);
///   if (run.skip(hashBoundaryInputs(description, run.chunk()))) return 0;
///   const VoxelModel model = run.time("read_elements", [&] { return readCurrentVoxelModel(...); });
///   ...
///   writeBoundaryNodes(run.output("boundary.h5"), model, spec, nodes, run.provenance());
///   run.finish({{"counts", ...}});
///
/// Outputs are written under temporary names and appear together, with the report
/// (<stage>.report.json) and the cache's manifest last, so that a run stopped anywhere before finish()
/// leaves the folder as it was, and is never taken as done.
class StageRun {
 public:
  /// Starts a run of `stage` (its name: "layers") in options.folder(): its clock and thread limit.
  StageRun(std::string stage, const StageOptions& options);
  /// A run that did not finish lets go of its lock and takes away the folders it made, if empty.
  ~StageRun();
  StageRun(const StageRun&) = delete;
  StageRun& operator=(const StageRun&) = delete;

  /// Takes the run's cache key and says whether the run stops here: its outputs are current and
  /// --force was not given (it says so). Call once, before anything else of the run but chunk(). It
  /// first takes the folder's lock for this stage (StageLock: waiting while another run of the stage
  /// writes there, failing at once where the folder cannot be written) and removes what killed runs
  /// left (removeStaleTemporaries).
  bool skip(std::string key);

  const std::filesystem::path& folder() const { return folder_; }
  const ChunkSpec& chunk() const { return chunk_; }
  const std::string& key() const { return cache().key(); }
  /// What every table of the run records: the stage, the program version, the key and the chunk.
  Provenance provenance() const;

  /// Runs `work`, adds its wall time to `seconds.<phase>` of the report, and returns its result.
  template <typename Work>
  decltype(auto) time(const std::string& phase, Work&& work) {
    const PhaseClock clock{*this, phase, Stopwatch()};  // records when the result is made, even a non-movable one
    return work();
  }
  /// Adds seconds timed elsewhere (by the stage's library) to `seconds.<phase>`.
  void recordSeconds(const std::string& phase, double seconds) {
    seconds_[phase] = seconds_.value(phase, 0.0) + seconds;
  }

  /// The temporary path to write output `name` (a file of the folder) to. The first output creates the
  /// folder, removes the cache's manifest and starts the write clock.
  std::filesystem::path output(const std::string& name);

  /// The report as far as the run has got: `fields` under the header (stage, program version, key,
  /// chunk, threads) with the seconds of every phase, of the writing and of the run so far, and the
  /// peak memory.
  nlohmann::json report(nlohmann::json fields) const;

  /// Ends the run: writes the report (report(fields), now), commits every output and records them in
  /// the stage cache. `writeFromReport`, if given, writes outputs made from that same report first
  /// (assemble's summary), so that they agree with it to the last digit.
  void finish(nlohmann::json fields,
              const std::function<void(const nlohmann::json& report)>& writeFromReport = nullptr);

  /// Seconds since the run started.
  double seconds() const { return total_.seconds(); }

 private:
  const StageCache& cache() const;

  struct PhaseClock {
    StageRun& run;
    const std::string& phase;
    Stopwatch clock;
    ~PhaseClock() { run.recordSeconds(phase, clock.seconds()); }
  };

  std::string stage_;
  std::string chunkText_;
  int threads_;
  ChunkSpec chunk_;
  std::filesystem::path folder_;
  std::unique_ptr<tbb::global_control> threadLimit_;
  bool force_;
  std::unique_ptr<StageLock> lock_;
  std::optional<StageCache> cache_;
  Stopwatch total_;
  std::unique_ptr<Stopwatch> write_;
  AtomicOutput output_;
  std::vector<std::string> outputs_;
  bool finished_ = false;
  nlohmann::json seconds_ = nlohmann::json::object();
};

}  // namespace hexflesh
