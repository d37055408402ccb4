#include "hexflesh/stage/StageRun.h"

#include <fmt/core.h>
#include "hexflesh/Version.h"

#include "hexflesh/stage/StageReport.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {

StageRun::StageRun(std::string stage, const StageOptions& options)
    : stage_(std::move(stage)),
      chunkText_(options.chunk),
      threads_(options.threads),
      chunk_(options.chunkSpec()),
      folder_(options.folder()),
      threadLimit_(options.limitThreads()),
      force_(options.force) {}

StageRun::~StageRun() {
  if (finished_ || !lock_) return;
  const std::filesystem::path created = lock_->createdFolder();
  output_.discard();  // before the lock goes: the next run must not find them
  lock_.reset();
  removeEmptyFolders(folder_, created);
}

bool StageRun::skip(std::string key) {
  if (cache_) throw Error(fmt::format("{}: the run's key was given twice", stage_));
  lock_ = std::make_unique<StageLock>(folder_, stage_);
  if (const int removed = removeStaleTemporaries(folder_))
    logInfo("removed {} temporary file(s) that killed runs left in {}", removed, folder_.string());
  cache_.emplace(folder_, stage_, std::move(key));
  return cache_->skipRun(force_);
}

const StageCache& StageRun::cache() const {
  if (!cache_) throw Error(fmt::format("{}: the run was used before its key was given (StageRun::skip)", stage_));
  return *cache_;
}

Provenance StageRun::provenance() const { return {stage_, kVersion, key(), chunk_.whole() ? "" : chunkText_}; }

std::filesystem::path StageRun::output(const std::string& name) {
  if (!write_) {
    std::filesystem::create_directories(folder_);
    cache().invalidate();
    write_ = std::make_unique<Stopwatch>();
  }
  outputs_.push_back(name);
  return output_.add(folder_ / name);
}

nlohmann::json StageRun::report(nlohmann::json fields) const {
  nlohmann::json report = std::move(fields);
  report["stage"] = stage_;
  report["program_version"] = kVersion;
  report["input_hash"] = key();
  report["chunk"] = chunk_.whole() ? "" : chunkText_;
  report["threads"] = threads_;
  for (auto& [phase, seconds] : seconds_.items()) report["seconds"][phase] = seconds;
  report["seconds"]["write"] = write_ ? write_->seconds() : 0.0;
  report["seconds"]["total"] = total_.seconds();
  report["peak_rss_bytes"] = peakResidentBytes();
  return report;
}

void StageRun::finish(nlohmann::json fields, const std::function<void(const nlohmann::json& report)>& writeFromReport) {
  const nlohmann::json full = report(std::move(fields));
  if (writeFromReport) writeFromReport(full);
  const std::string name = stage_ + ".report.json";
  writeStageReport(output_, folder_ / name, full);
  output_.commit();
  outputs_.push_back(name);
  cache().record(outputs_);
  finished_ = true;
}

}  // namespace hexflesh
