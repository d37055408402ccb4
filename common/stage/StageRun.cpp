#include "hexflesh/stage/StageRun.h"

#include "hexflesh/Version.h"
#include "hexflesh/stage/StageReport.h"

namespace hexflesh {

StageRun::StageRun(std::string stage, const StageOptions& options, std::string key)
    : stage_(std::move(stage)),
      chunkText_(options.chunk),
      threads_(options.threads),
      chunk_(options.chunkSpec()),
      folder_(options.folder()),
      threadLimit_(options.limitThreads()),
      cache_(folder_, stage_, std::move(key)),
      force_(options.force) {}

bool StageRun::skip() const { return cache_.skipRun(force_); }

Provenance StageRun::provenance() const { return {stage_, kVersion, cache_.key(), chunk_.whole() ? "" : chunkText_}; }

std::filesystem::path StageRun::output(const std::string& name) {
  if (!write_) {
    std::filesystem::create_directories(folder_);
    cache_.invalidate();
    write_ = std::make_unique<Stopwatch>();
  }
  outputs_.push_back(name);
  return output_.add(folder_ / name);
}

nlohmann::json StageRun::report(nlohmann::json fields) const {
  nlohmann::json report = std::move(fields);
  report["stage"] = stage_;
  report["program_version"] = kVersion;
  report["input_hash"] = cache_.key();
  report["chunk"] = chunk_.whole() ? "" : chunkText_;
  report["threads"] = threads_;
  for (auto& [phase, seconds] : seconds_.items()) report["seconds"][phase] = seconds;
  report["seconds"]["write"] = write_ ? write_->seconds() : 0.0;
  report["seconds"]["total"] = total_.seconds();
  report["peak_rss_bytes"] = peakResidentBytes();
  return report;
}

void StageRun::finish(nlohmann::json fields) {
  finishStageRun(output_, cache_, report(std::move(fields)), write_ ? write_->seconds() : 0.0, total_.seconds(),
                 outputs_);
}

}  // namespace hexflesh
