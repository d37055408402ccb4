#include "hexflesh/voxel/ElementLookup.h"

#include <algorithm>

namespace hexflesh {

ElementLookup::ElementLookup(const VoxelModel& model) : model_(model), tiles_(model.frame.tileCounts()) {
  keys_.reserve(model.voxels.index.size());
  for (const auto& v : model.voxels.index) keys_.push_back(tileOrderKey(tiles_, v[0], v[1], v[2]));
}

std::int32_t ElementLookup::element(const std::array<std::int32_t, 3>& v) const {
  const std::uint64_t key = tileOrderKey(tiles_, v[0], v[1], v[2]);
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
  return it != keys_.end() && *it == key ? model_.voxels.element[std::size_t(it - keys_.begin())] : -1;
}

}  // namespace hexflesh
