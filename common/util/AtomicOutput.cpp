#include "hexflesh/util/AtomicOutput.h"

#include <fmt/core.h>
#include <unistd.h>

#include "hexflesh/util/Error.h"

namespace hexflesh {

AtomicOutput::~AtomicOutput() {
  if (committed_) return;
  for (const auto& entry : entries_) {
    std::error_code ignored;
    std::filesystem::remove(entry.temporary, ignored);
  }
}

std::filesystem::path AtomicOutput::add(const std::filesystem::path& finalPath) {
  std::filesystem::path temporary = finalPath;
  temporary += fmt::format(".tmp-{}", static_cast<long>(getpid()));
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

}  // namespace hexflesh
