#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace hexflesh {

/// The stage cache (docs/architecture.md). A run of a stage is identified by its key: the hash of the program
/// version, the stage's parameters and the content of its inputs. After a complete run the stage
/// records the key and its outputs with their checksums in `<folder>/<stage>.manifest.json`
/// (StageManifest); a later run with the same key whose outputs all still hold those bytes has nothing
/// to do.
class StageCache {
 public:
  StageCache(std::filesystem::path folder, std::string stage, std::string key);

  /// True if the manifest exists, holds this key, and every output it lists exists with its recorded
  /// checksum. Where only the outputs disagree, `why` receives which one and how.
  bool upToDate(std::string* why = nullptr) const;
  /// Whether a stage run can stop here: up to date and not forced. Says so on the log when it is.
  bool skipRun(bool force) const;
  /// Removes the manifest: call before writing outputs, so that a run killed half-way through
  /// renaming its outputs is never taken as complete.
  void invalidate() const;
  /// Records the key and the outputs (file names in the folder) with their checksums, atomically. Call
  /// after the outputs are in place.
  void record(const std::vector<std::string>& outputs) const;

  const std::string& key() const { return key_; }
  const std::string& stage() const { return stage_; }
  const std::filesystem::path& folder() const { return folder_; }
  std::filesystem::path manifestPath() const;

 private:
  std::filesystem::path folder_;
  std::string stage_, key_;
};

}  // namespace hexflesh
