#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "hexflesh/sampling/IntersectedVoxels.h"
#include "hexflesh/tables/MaterialsTable.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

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
