#include "hexflesh/util/AtomicOutput.h"

#include <fmt/core.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <vector>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {
constexpr const char* kTemporaryMark = ".tmp-";

/// The pid in a temporary output's name, or 0 if `name` is not one.
long temporaryOwner(const std::string& name) {
  const auto mark = name.rfind(kTemporaryMark);
  if (mark == std::string::npos || mark == 0) return 0;
  const std::string digits = name.substr(mark + std::char_traits<char>::length(kTemporaryMark));
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return 0;
  return std::strtol(digits.c_str(), nullptr, 10);
}
}  // namespace

AtomicOutput::~AtomicOutput() { discard(); }

void AtomicOutput::discard() {
  if (committed_) return;
  for (const auto& entry : entries_) {
    std::error_code ignored;
    std::filesystem::remove(entry.temporary, ignored);
  }
  entries_.clear();
}

std::filesystem::path AtomicOutput::add(const std::filesystem::path& finalPath) {
  std::filesystem::path temporary = finalPath;
  temporary += fmt::format("{}{}", kTemporaryMark, static_cast<long>(getpid()));
  entries_.push_back({temporary, finalPath});
  return temporary;
}

void AtomicOutput::commit() {
  for (const auto& entry : entries_) {
    std::error_code error;
    std::filesystem::rename(entry.temporary, entry.final, error);
    if (error) throw Error(fmt::format("{}: cannot move into place: {}", entry.final.string(), error.message()));
  }
  committed_ = true;
}

std::vector<std::filesystem::path> AtomicOutput::finalPaths() const {
  std::vector<std::filesystem::path> paths;
  for (const auto& entry : entries_) paths.push_back(entry.final);
  return paths;
}

std::filesystem::path finalPathOf(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  if (temporaryOwner(name) <= 0) return path;
  return path.parent_path() / name.substr(0, name.rfind(kTemporaryMark));
}

int removeStaleTemporaries(const std::filesystem::path& folder) {
  std::error_code error;
  std::vector<std::filesystem::path> stale;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder, error)) {
    const long owner = temporaryOwner(entry.path().filename().string());
    if (owner <= 0 || owner == static_cast<long>(getpid())) continue;
    if (kill(static_cast<pid_t>(owner), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    stale.push_back(entry.path());
  }
  int removed = 0;
  for (const auto& path : stale) {
    std::error_code ignored;
    if (std::filesystem::remove(path, ignored)) ++removed;
  }
  return removed;
}

}  // namespace hexflesh
