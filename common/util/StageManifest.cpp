#include "hexflesh/util/StageManifest.h"

#include <fmt/core.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Hash.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {

const StageManifest::Output* StageManifest::find(const std::string& file) const {
  for (const Output& output : outputs)
    if (output.file == file) return &output;
  return nullptr;
}

std::filesystem::path stageManifestPath(const std::filesystem::path& folder, const std::string& stage) {
  return folder / (stage + ".manifest.json");
}

void writeStageManifest(const std::filesystem::path& folder, const std::string& stage, const std::string& key,
                        const std::vector<std::string>& outputs) {
  nlohmann::json listed = nlohmann::json::array();
  for (const std::string& file : outputs) listed.push_back({{"file", file}, {"xxh3", hashFile(folder / file)}});
  const nlohmann::json manifest = {{"stage", stage}, {"key", key}, {"outputs", listed}};
  const std::filesystem::path path = stageManifestPath(folder, stage);
  AtomicOutput output;
  writeTextFile(output.add(path), manifest.dump(2) + "\n");
  output.commit();
}

std::optional<StageManifest> readStageManifest(const std::filesystem::path& folder, const std::string& stage) {
  std::ifstream in(stageManifestPath(folder, stage));
  if (!in) return std::nullopt;
  const nlohmann::json json = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded() || !json.is_object() || !json.contains("key") || !json["key"].is_string() ||
      !json.contains("outputs") || !json["outputs"].is_array())
    return std::nullopt;
  StageManifest manifest{stage, json["key"].get<std::string>(), {}};
  for (const auto& output : json["outputs"]) {
    if (!output.is_object() || !output.contains("file") || !output["file"].is_string() || !output.contains("xxh3") ||
        !output["xxh3"].is_string())
      return std::nullopt;
    manifest.outputs.push_back({output["file"].get<std::string>(), output["xxh3"].get<std::string>()});
  }
  return manifest;
}

std::optional<std::string> outputMismatch(const std::filesystem::path& folder, const StageManifest& manifest) {
  for (const StageManifest::Output& output : manifest.outputs) {
    const std::filesystem::path path = folder / output.file;
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) return fmt::format("{} is missing", output.file);
    if (hashFile(path) != output.checksum) return fmt::format("{} was changed since the run", output.file);
  }
  return std::nullopt;
}

void requireRecordedOutput(const std::filesystem::path& path, const std::string& stage, bool requireManifest) {
  const std::filesystem::path folder = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  const std::string file = path.filename().string();
  const std::filesystem::path manifestPath = stageManifestPath(folder, stage);
  if (!requireManifest && !std::filesystem::exists(manifestPath)) return;
  const std::optional<StageManifest> manifest = readStageManifest(folder, stage);
  if (!manifest)
    throw Error(
        fmt::format("{}: no complete run of hexflesh-{} is recorded beside it ({} is missing or damaged); "
                    "run hexflesh-{} again",
                    path.string(), stage, manifestPath.filename().string(), stage));
  const StageManifest::Output* output = manifest->find(file);
  if (!output)
    throw Error(fmt::format("{}: not an output of the run of hexflesh-{} recorded in {}; run hexflesh-{} again",
                            path.string(), stage, manifestPath.filename().string(), stage));
  if (hashFile(path) != output->checksum)
    throw Error(
        fmt::format("{}: its bytes differ from those hexflesh-{} wrote (the checksum in {}): the file was "
                    "damaged, cut or replaced since; run hexflesh-{} again",
                    path.string(), stage, manifestPath.filename().string(), stage));
}

}  // namespace hexflesh
