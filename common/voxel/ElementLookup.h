#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// Element ids by voxel grid index in a tile-ordered voxel model: a binary search over the occupied
/// voxels' tile-order keys (they ascend, since the model is in tile order), so a stage that walks
/// the samples finds the element of a voxel without a grid of its own. The model must outlive it.
class ElementLookup {
 public:
  explicit ElementLookup(const VoxelModel& model);

  /// The element id of voxel `v`, or −1 if the voxel is not occupied or not an element.
  std::int32_t element(const std::array<std::int32_t, 3>& v) const;

 private:
  const VoxelModel& model_;
  std::array<std::int32_t, 3> tiles_;
  std::vector<std::uint64_t> keys_;  ///< #O tile-order keys of model_.voxels.index, ascending
};

}  // namespace hexflesh
