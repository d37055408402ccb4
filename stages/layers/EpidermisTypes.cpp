#include "hexflesh/layers/EpidermisTypes.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>


namespace hexflesh {
namespace {

std::array<std::int32_t, 3> tilesOf(const GridFrame& frame) { return {frame.tiles(0), frame.tiles(1), frame.tiles(2)}; }

}  // namespace

std::vector<EpidermisType> classifyEpidermis(const VoxelModel& model,
                                             const std::vector<std::array<std::int32_t, 3>>& intersected,
                                             std::int64_t* typeTwo) {
  const GridFrame& frame = model.frame;
  const auto tiles = tilesOf(frame);
  std::vector<std::uint64_t> occupiedKeys;
  occupiedKeys.reserve(model.voxels.index.size());
  for (const auto& v : model.voxels.index) occupiedKeys.push_back(tileOrderKey(tiles, v[0], v[1], v[2]));
  const auto elementOf = [&](const std::array<std::int32_t, 3>& v) -> std::int32_t {
    const std::uint64_t key = tileOrderKey(tiles, v[0], v[1], v[2]);
    const auto it = std::lower_bound(occupiedKeys.begin(), occupiedKeys.end(), key);
    return it != occupiedKeys.end() && *it == key ? model.voxels.element[std::size_t(it - occupiedKeys.begin())] : -1;
  };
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
