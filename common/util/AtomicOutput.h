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

 private:
  struct Entry {
    std::filesystem::path temporary, final;
  };
  std::vector<Entry> entries_;
  bool committed_ = false;
};

}  // namespace hexflesh
