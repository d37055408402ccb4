#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace hexflesh {

/// The outputs of one stage run, written under temporary names and renamed into place together by
/// commit(). If the run throws before commit(), the destructor removes every temporary file, so an
/// interrupted or failed run leaves no half-written output that a later run could trust.
class AtomicOutput {
 public:
  AtomicOutput() = default;
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  /// Registers `finalPath` and returns the temporary path to write it under (same folder, so the
  /// rename is atomic).
  std::filesystem::path add(const std::filesystem::path& finalPath);
  /// Renames every temporary file to its final name, in the order they were added.
  void commit();
  /// Removes every temporary file not committed (what the destructor does).
  void discard();
  /// The final paths registered, in the order they were added.
  std::vector<std::filesystem::path> finalPaths() const;

 private:
  struct Entry {
    std::filesystem::path temporary, final;
  };
  std::vector<Entry> entries_;
  bool committed_ = false;
};

/// The final path of a temporary output (`materials.h5.tmp-123` → `materials.h5`); other paths as given.
std::filesystem::path finalPathOf(const std::filesystem::path& path);

/// Removes the temporary outputs (`*.tmp-<pid>`) of processes that no longer run from `folder` and its
/// subfolders (simulate's surfaces/, chunk folders): what a run killed before its commit left. Files of live processes
/// stay. Returns how many were removed.
int removeStaleTemporaries(const std::filesystem::path& folder);

}  // namespace hexflesh
