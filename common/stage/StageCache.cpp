#include "hexflesh/stage/StageCache.h"

#include <fmt/core.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"

namespace hexflesh {

StageCache::StageCache(std::filesystem::path folder, std::string stage, std::string key)
    : folder_(std::move(folder)), stage_(std::move(stage)), key_(std::move(key)) {}

std::filesystem::path StageCache::manifestPath() const { return folder_ / (stage_ + ".manifest.json"); }

bool StageCache::upToDate() const {
  std::ifstream in(manifestPath());
  if (!in) return false;
  const nlohmann::json manifest = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (manifest.is_discarded() || !manifest.is_object() || manifest.value("key", "") != key_) return false;
  if (!manifest.contains("outputs") || !manifest["outputs"].is_array()) return false;
  for (const auto& output : manifest["outputs"])
    if (!output.is_string() || !std::filesystem::exists(folder_ / output.get<std::string>())) return false;
  return true;
}

bool StageCache::skipRun(bool force) const {
  if (force || !upToDate()) return false;
  logInfo("up to date in {} (inputs unchanged); nothing to do, --force redoes it", folder_.string());
  return true;
}

void StageCache::invalidate() const {
  std::error_code ignored;
  std::filesystem::remove(manifestPath(), ignored);
}

void StageCache::record(const std::vector<std::string>& outputs) const {
  const nlohmann::json manifest = {{"stage", stage_}, {"key", key_}, {"outputs", outputs}};
  AtomicOutput output;
  {
    std::ofstream out(output.add(manifestPath()));
    out << manifest.dump(2) << '\n';
    if (!out) throw Error(fmt::format("{}: cannot write", manifestPath().string()));
  }
  output.commit();
}

}  // namespace hexflesh
