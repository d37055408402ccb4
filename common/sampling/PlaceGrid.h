#pragma once
#include <Eigen/Core>

#include "hexflesh/grid/GridFrame.h"
#include "hexflesh/model/ModelDescription.h"

namespace hexflesh {

/// The grid over the bounds [low, high] of the level-0 volumes: its origin is `low` (or the model's
/// grid.origin, which must not lie above `low`), and each axis has the fewest voxels that reach
/// `high`, ceil((high − origin) / size − 1e-9), so that a block whose extent is a whole number of
/// voxels gets exactly that many despite rounding (60 mm / 0.5 mm gives 120, not 121).
/// Throws Error if grid.origin lies inside the bounds.
GridFrame placeGrid(const Eigen::Vector3d& low, const Eigen::Vector3d& high, const GridSpec& spec);

}  // namespace hexflesh
