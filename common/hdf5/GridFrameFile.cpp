#include "hexflesh/hdf5/GridFrameFile.h"

#include <fmt/core.h>

#include "hexflesh/util/Error.h"

namespace hexflesh {

void writeGridFrame(TableFile& file, const std::string& group, const GridFrame& frame) {
  file.createGroup(group);
  file.setAttribute(group, "origin", std::vector<double>(frame.origin.begin(), frame.origin.end()));
  file.setAttribute(group, "voxel_size", std::vector<double>(frame.voxelSize.begin(), frame.voxelSize.end()));
  file.setAttribute(group, "voxels", std::vector<std::int64_t>(frame.voxels.begin(), frame.voxels.end()));
  file.setAttribute(group, "samples_per_axis", std::int64_t{frame.samplesPerAxis});
}

GridFrame readGridFrame(const TableFile& file, const std::string& group) {
  const auto triple = [&](const std::vector<double>& values, const char* name) {
    if (values.size() != 3)
      throw Error(fmt::format("{}: attribute '{}' of '{}' must hold 3 values", file.path().string(), name, group));
    return std::array<double, 3>{values[0], values[1], values[2]};
  };
  GridFrame frame;
  frame.origin = triple(file.doubleAttribute(group, "origin"), "origin");
  frame.voxelSize = triple(file.doubleAttribute(group, "voxel_size"), "voxel_size");
  const auto voxels = file.intAttribute(group, "voxels");
  if (voxels.size() != 3)
    throw Error(fmt::format("{}: attribute 'voxels' of '{}' must hold 3 values", file.path().string(), group));
  for (int a = 0; a < 3; ++a) frame.voxels[a] = static_cast<std::int32_t>(voxels[a]);
  frame.samplesPerAxis = static_cast<std::int32_t>(file.intAttribute(group, "samples_per_axis").at(0));
  return frame;
}

}  // namespace hexflesh
