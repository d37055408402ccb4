#pragma once
#include <string>

#include "hexflesh/grid/GridFrame.h"
#include "hexflesh/hdf5/TableFile.h"

namespace hexflesh {

/// Stores the grid frame as attributes of `group` ("origin", "voxel_size", "voxels",
/// "samples_per_axis"), as every table of every stage carries it (docs/formats.md).
void writeGridFrame(TableFile& file, const std::string& group, const GridFrame& frame);
/// Reads it back; throws Error naming the file and the attribute if one is missing or malformed.
GridFrame readGridFrame(const TableFile& file, const std::string& group);

}  // namespace hexflesh
