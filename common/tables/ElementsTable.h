#pragma once
#include <filesystem>

#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/tables/ReadTable.h"
#include "hexflesh/voxel/TileNumbering.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// elements.h5's format; hexflesh-voxelise writes it.
inline constexpr TableFormat kElementsFormat{"hexflesh-elements", 2, "voxelise", "elements.h5"};

/// Writes the voxelise stage's tables, elements.h5 (layout in docs/formats.md): the grid frame, the
/// volumes, the occupied voxels, the elements with their nodes, the node grid indices, and the
/// provenance.
void writeVoxelModel(const std::filesystem::path& path, const VoxelModel& model, const Provenance& provenance);

/// Which tables a reader of elements.h5 takes: all; all but the nodes and the elements' corner nodes
/// (a stage that works on voxels); or all but the voxels' volume weights (assemble, when materials.h5
/// gives the materials).
enum class VoxelTables { All, WithoutNodes, WithoutVolumeWeights };

/// Throws Error naming `path` and the dataset unless `model` is a voxel model as voxelise writes it:
/// its boxes inside the grid's tiles, every voxel inside its box and in tile order, every index
/// (voxels/element, elements/voxel, elements/nodes) inside the table it points into and pointing back,
/// every element's nodes at its voxel's corners, weights in [0, 1]. Cheap (linear in the tables), so
/// that a table damaged after its checksum was taken, or made by another program, is refused before
/// a stage indexes with it.
void validateVoxelModel(const VoxelModel& model, const std::filesystem::path& path, VoxelTables tables);

/// Reads elements.h5 back and validates it (validateVoxelModel). Throws Error naming the file and the table when it is
/// missing or malformed.
VoxelModel readVoxelModel(const std::filesystem::path& path, Provenance* provenance = nullptr,
                          VoxelTables tables = VoxelTables::All);

/// What a later stage reads of the voxelise stage: `folder`/elements.h5, which must exist and have
/// been made from the inputs whose voxelise cache key is `voxeliseKey`. Throws Error telling the user to
/// run hexflesh-voxelise when it is missing or was made from other inputs.
VoxelModel readCurrentVoxelModel(const std::filesystem::path& folder, const std::string& voxeliseKey,
                                 VoxelTables tables = VoxelTables::All);

/// Only the grid frame and the per-tile counts of the owned tiles (`/tiles`) of `folder`/elements.h5, with the
/// checks of readCurrentVoxelModel: what a chunk needs of the other chunks' tables to number its rows
/// (TileNumbering).
TileCounts readCurrentTileCounts(const std::filesystem::path& folder, const std::string& voxeliseKey, GridFrame& frame);

/// Only the grid frame and the elements' voxel grid indices (`/elements/index`, #E × 3, row e for
/// element id e) of `folder`/elements.h5, with the checks of readCurrentVoxelModel: for a stage that
/// needs nothing else of the table, whose whole reading would cost more than its own work.
std::vector<std::int32_t> readCurrentElementIndex(const std::filesystem::path& folder, const std::string& voxeliseKey,
                                                  GridFrame& frame);

}  // namespace hexflesh
