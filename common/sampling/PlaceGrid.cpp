#include "hexflesh/sampling/PlaceGrid.h"

#include <fmt/core.h>

#include <cmath>

#include "hexflesh/util/Error.h"

namespace hexflesh {

GridFrame placeGrid(const Eigen::Vector3d& low, const Eigen::Vector3d& high, const GridSpec& spec) {
  GridFrame frame;
  frame.samplesPerAxis = spec.samplesPerAxis;
  frame.voxelSize = spec.voxelSize;
  for (int a = 0; a < 3; ++a) {
    frame.origin[a] = spec.origin ? (*spec.origin)[a] : low[a];
    if (frame.origin[a] > low[a])
      throw Error(fmt::format("grid.origin[{}] = {} lies above the level-0 volumes, which start at {}", a,
                              frame.origin[a], low[a]));
    const double voxels = std::ceil((high[a] - frame.origin[a]) / spec.voxelSize[a] - 1e-9);
    if (voxels > 1 << 24)
      throw Error(fmt::format("grid axis {} would have {} voxels of {} mm; use larger voxels or chunks", a, voxels,
                              spec.voxelSize[a]));
    frame.voxels[a] = std::max<std::int32_t>(1, static_cast<std::int32_t>(voxels));
  }
  return frame;
}

}  // namespace hexflesh
