#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/bind/NearestElement.h"
#include "hexflesh/tables/BindingTable.h"

namespace hexflesh {

/// Binds every vertex of `mesh` to its nearest element by centre distance and computes equation 6
/// from the element's corner 0, x = origin + index ∘ voxelSize, with e the voxel edges. Weights
/// outside [0, 1] (vertices outside the model, the paper's extrapolation) are kept. Parallel over
/// vertices (TBB); the result does not depend on the thread count.
/// @param[in] nearest  the elements, indexed (its frame is the grid frame of the weights)
/// @param[in] mesh     the visual surface, taken over as the result's mesh
/// Throws Error naming the surface if there are no elements to bind to.
BoundSurface bindSurface(const NearestElement& nearest, SurfaceMesh mesh);

/// What bind.report.json tells of one bound surface.
struct BindStatistics {
  std::int64_t vertices = 0;
  std::int64_t extrapolated = 0;  ///< vertices with a weight outside [0, 1]: outside every element
  double largestExcursion = 0;    ///< the largest distance of a weight below 0 or above 1
};

BindStatistics bindStatistics(const BoundSurface& surface);

}  // namespace hexflesh
