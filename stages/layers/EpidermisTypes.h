#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/SurfaceMesh.h"
#include "hexflesh/VoxelModel.h"

namespace hexflesh {

/// The element types of the paper's Figure 6 that receive the epidermal layer.
enum class EpidermisType : std::uint8_t {
  None = 0,
  Intersected = 1,  ///< type 1: an element that the outer surface intersects
  Adjacent = 3,     ///< type 3: an element, not type 1, face-adjacent to a type-2 voxel (one that the
                    ///< surface intersects but that is not an element)
};

/// The voxels of `box` that the surface intersects: every voxel whose closed box overlaps one of
/// its triangles (triangleOverlapsBox, exact), found by testing each triangle against the voxels of
/// its bounds. Sorted in tile order (tileOrderKey), each once; the same for any thread count.
/// @return #I voxel grid indices
std::vector<std::array<std::int32_t, 3>> intersectedVoxels(const SurfaceMesh& surface, const GridFrame& frame,
                                                           const TileBox& box);

/// Epidermis type of every element of `model` (types 1 and 3 of Figure 6) from the intersected
/// voxels. A type-2 voxel is an intersected voxel that is not an element (outside the model, or
/// occupied by too few samples). "Next to" means sharing a face: the six face neighbours.
/// @param[in]  intersected  from intersectedVoxels over model.box, tile order
/// @param[out] typeTwo      if not null, the number of type-2 voxels
/// @return #E types, in element order
std::vector<EpidermisType> classifyEpidermis(const VoxelModel& model,
                                             const std::vector<std::array<std::int32_t, 3>>& intersected,
                                             std::int64_t* typeTwo = nullptr);

}  // namespace hexflesh
