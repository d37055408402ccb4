#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/grid/TileBox.h"
#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// The voxels of `box` that the surface intersects: every voxel whose closed box overlaps one of
/// its triangles (triangleOverlapsBox, exact), found by testing each triangle against the voxels of
/// its bounds. Sorted in tile order (tileOrderKey), each once; the same for any thread count.
/// @return #I voxel grid indices
std::vector<std::array<std::int32_t, 3>> intersectedVoxels(const SurfaceMesh& surface, const GridFrame& frame,
                                                           const TileBox& box);

}  // namespace hexflesh
