#include "hexflesh/stage/StageCache.h"

#include "hexflesh/util/Log.h"
#include "hexflesh/util/StageManifest.h"

namespace hexflesh {

StageCache::StageCache(std::filesystem::path folder, std::string stage, std::string key)
    : folder_(std::move(folder)), stage_(std::move(stage)), key_(std::move(key)) {}

std::filesystem::path StageCache::manifestPath() const { return stageManifestPath(folder_, stage_); }

bool StageCache::upToDate(std::string* why) const {
  const std::optional<StageManifest> manifest = readStageManifest(folder_, stage_);
  if (!manifest || manifest->key != key_) return false;
  const std::optional<std::string> mismatch = outputMismatch(folder_, *manifest);
  if (mismatch && why) *why = *mismatch;
  return !mismatch;
}

bool StageCache::skipRun(bool force) const {
  if (force) return false;
  std::string why;
  if (!upToDate(&why)) {
    if (!why.empty()) logInfo("{} in {}: running again", why, folder_.string());
    return false;
  }
  logInfo("up to date in {} (inputs unchanged); nothing to do, --force redoes it", folder_.string());
  return true;
}

void StageCache::invalidate() const {
  std::error_code ignored;
  std::filesystem::remove(manifestPath(), ignored);
}

void StageCache::record(const std::vector<std::string>& outputs) const {
  writeStageManifest(folder_, stage_, key_, outputs);
}

}  // namespace hexflesh
