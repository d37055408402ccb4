#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hexflesh {

/// What a complete run of a stage leaves in its folder, `<folder>/<stage>.manifest.json`: the run's key
/// and every output with the XXH3-128 checksum of its bytes (docs/reliability.md). The stage cache
/// trusts outputs only while their bytes still match it, and a later stage reads an earlier stage's
/// table only if it does, so that a damaged, cut or replaced table is named before anything parses it.
struct StageManifest {
  struct Output {
    std::string file;      ///< a file name in the folder
    std::string checksum;  ///< hashFile of its bytes, 32 hex digits
  };
  std::string stage;
  std::string key;
  std::vector<Output> outputs;

  /// The output named `file`, or nullptr.
  const Output* find(const std::string& file) const;
};

std::filesystem::path stageManifestPath(const std::filesystem::path& folder, const std::string& stage);

/// Checksums `outputs` (names of files in `folder`) and writes the manifest through a temporary file.
/// Throws Error naming the manifest or the output it cannot read.
void writeStageManifest(const std::filesystem::path& folder, const std::string& stage, const std::string& key,
                        const std::vector<std::string>& outputs);

/// The manifest of `stage` in `folder`; nullopt when there is none or it is not a manifest of this
/// program's form (a manifest cut short, or of an older version, is no record of a complete run).
std::optional<StageManifest> readStageManifest(const std::filesystem::path& folder, const std::string& stage);

/// Why `manifest`'s outputs are not what the run left, or nullopt when every output exists with its
/// recorded checksum: "elements.h5 is missing" or "elements.h5 was changed since the run".
std::optional<std::string> outputMismatch(const std::filesystem::path& folder, const StageManifest& manifest);

/// Throws Error unless `path` is an output of `stage` recorded in the manifest beside it, with the bytes
/// it was written with. The message names the file and tells the user to run hexflesh-<stage> again.
/// With `requireManifest` false, a file with no manifest beside it is taken as it is (model.h5 carried
/// to another machine on its own).
void requireRecordedOutput(const std::filesystem::path& path, const std::string& stage, bool requireManifest = true);

}  // namespace hexflesh
