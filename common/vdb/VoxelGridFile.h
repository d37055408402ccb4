#pragma once
#include <filesystem>
#include <string>

#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// Writes the voxel model as OpenVDB grids (voxels.vdb, docs/formats.md): "fraction" (float, the
/// share of samples inside the level-0 volumes), one "weight.<volume>" float grid per volume
/// (equation 2), and "element_index" (int32, background −1). Every grid carries the frame as its
/// transform (voxel (i, j, k) centred at origin + (i + ½) · voxelSize) and `inputHash` as metadata.
/// Grids are built leaf by leaf from the tile-ordered tables.
void writeVoxelGrids(const std::filesystem::path& path, const VoxelModel& model, const std::string& inputHash);

/// Initialises OpenVDB once (grid types registration); safe to call repeatedly.
void initialiseOpenVdb();

}  // namespace hexflesh
