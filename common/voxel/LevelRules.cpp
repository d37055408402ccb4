#include "hexflesh/voxel/LevelRules.h"

#include <fmt/core.h>

#include <algorithm>

#include "hexflesh/util/Error.h"

namespace hexflesh {

LevelRules::LevelRules(std::vector<int> volumeLevels) : levels_(std::move(volumeLevels)) {
  if (levels_.size() > 64) throw Error(fmt::format("{} volumes given; at most 64 are supported", levels_.size()));
  const int levelCount = levels_.empty() ? 0 : *std::max_element(levels_.begin(), levels_.end()) + 1;
  levelMasks_.assign(static_cast<std::size_t>(levelCount), 0);
  for (std::size_t v = 0; v < levels_.size(); ++v) levelMasks_[levels_[v]] |= VolumeMask{1} << v;
}

VolumeMask LevelRules::owners(VolumeMask enclosing) const {
  VolumeMask owners = 0;
  for (VolumeMask levelMask : levelMasks_) {
    const VolumeMask here = enclosing & levelMask;
    if (!here) break;  // the chain of containment ends: deeper volumes here are ignored
    owners = here;
  }
  return owners;
}

}  // namespace hexflesh
