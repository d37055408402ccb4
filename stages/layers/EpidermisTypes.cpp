#include "hexflesh/layers/EpidermisTypes.h"

#include "hexflesh/voxel/ElementLookup.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace hexflesh {

std::vector<EpidermisType> classifyEpidermis(const VoxelModel& model,
                                             const std::vector<std::array<std::int32_t, 3>>& intersected,
                                             std::int64_t* typeTwo) {
  const GridFrame& frame = model.frame;
  const ElementLookup lookup(model);
  const auto elementOf = [&](const std::array<std::int32_t, 3>& v) { return lookup.element(v); };
  std::vector<EpidermisType> types(model.elements.voxel.size(), EpidermisType::None);
  std::vector<std::array<std::int32_t, 3>> typeTwoVoxels;
  for (const auto& v : intersected) {
    const std::int32_t element = elementOf(v);
    if (element >= 0)
      types[std::size_t(element)] = EpidermisType::Intersected;
    else
      typeTwoVoxels.push_back(v);
  }
  static constexpr std::int32_t kFaces[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (const auto& v : typeTwoVoxels)
    for (const auto& f : kFaces) {
      const std::array<std::int32_t, 3> n{v[0] + f[0], v[1] + f[1], v[2] + f[2]};
      if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= frame.voxels[0] || n[1] >= frame.voxels[1] ||
          n[2] >= frame.voxels[2])
        continue;
      const std::int32_t element = elementOf(n);
      if (element >= 0 && types[std::size_t(element)] == EpidermisType::None)
        types[std::size_t(element)] = EpidermisType::Adjacent;
    }
  if (typeTwo) *typeTwo = std::int64_t(typeTwoVoxels.size());
  return types;
}

}  // namespace hexflesh
