#pragma once
#include <filesystem>
#include <string>

namespace hexflesh {

/// The lock a run of a stage holds on its folder, `<folder>/.<stage>.lock` (flock), for as long as the
/// object lives: no two runs of one stage ever write one folder, whoever started them (a rerun of the
/// pipeline while a killed driver's stage still runs, two shells). A second run waits, saying for
/// whom, and then finds the first one's outputs current. The kernel drops the lock when its holder
/// dies, even by SIGKILL, so a dead run never blocks the next. The file is removed as the lock is let
/// go, so a folder keeps no lock file after its runs (one a killed run left is locked by nobody).
class StageLock {
 public:
  /// Creates `folder` if missing and takes the lock, waiting while another process holds it. Throws
  /// Error naming the folder when no lock file can be made there (read-only, full, not a folder).
  StageLock(const std::filesystem::path& folder, const std::string& stage);
  ~StageLock();
  StageLock(const StageLock&) = delete;
  StageLock& operator=(const StageLock&) = delete;

  static std::filesystem::path path(const std::filesystem::path& folder, const std::string& stage);
  /// The outermost folder that taking the lock created (requireWritableFolder), or empty.
  const std::filesystem::path& createdFolder() const { return created_; }

 private:
  [[noreturn]] void fail(const char* what);

  std::filesystem::path path_, created_;
  int descriptor_ = -1;
};

}  // namespace hexflesh
