#include "hexflesh/vdb/VoxelGridFile.h"

#include <fmt/core.h>
#include <openvdb/openvdb.h>

#include <mutex>

#include "hexflesh/util/Error.h"
#include "hexflesh/vdb/WriteGridFile.h"

namespace hexflesh {
namespace {

openvdb::math::Transform::Ptr frameTransform(const GridFrame& frame) {
  auto transform = openvdb::math::Transform::createLinearTransform(1.0);
  const openvdb::Vec3d size(frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]);
  transform->preScale(size);
  transform->postTranslate(openvdb::Vec3d(frame.origin[0], frame.origin[1], frame.origin[2]) + 0.5 * size);
  return transform;
}

/// Builds a grid from the occupied voxels (which come in tile order, so each leaf's voxels are
/// consecutive): `value(row, out)` says whether row's voxel is active and with which value.
template <typename GridType, typename ValueOf>
typename GridType::Ptr buildGrid(const VoxelModel& model, const std::string& name,
                                 typename GridType::ValueType background, ValueOf value) {
  using LeafType = typename GridType::TreeType::LeafNodeType;
  auto grid = GridType::create(background);
  grid->setName(name);
  grid->setTransform(frameTransform(model.frame));
  auto& tree = grid->tree();
  LeafType* leaf = nullptr;
  openvdb::Coord leafOrigin;
  for (std::size_t row = 0; row < model.voxels.index.size(); ++row) {
    typename GridType::ValueType v;
    if (!value(row, v)) continue;
    const auto& ijk = model.voxels.index[row];
    const openvdb::Coord coord(ijk[0], ijk[1], ijk[2]);
    const openvdb::Coord origin = coord & ~(LeafType::DIM - 1);
    if (!leaf || origin != leafOrigin) {
      if (leaf) tree.addLeaf(leaf);
      leaf = new LeafType(origin, background, false);
      leafOrigin = origin;
    }
    leaf->setValueOn(LeafType::coordToOffset(coord), v);
  }
  if (leaf) tree.addLeaf(leaf);
  return grid;
}

}  // namespace

void initialiseOpenVdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

void writeVoxelGrids(const std::filesystem::path& path, const VoxelModel& model, const std::string& inputHash) {
  static_assert(openvdb::FloatTree::LeafNodeType::DIM == kTileSize, "tiles are OpenVDB leaf nodes");
  initialiseOpenVdb();
  openvdb::GridPtrVec grids;
  grids.push_back(buildGrid<openvdb::FloatGrid>(model, "fraction", 0.0f, [&](std::size_t row, float& v) {
    v = static_cast<float>(model.fraction(row));
    return true;
  }));
  const std::size_t volumes = model.volumeCount();
  for (std::size_t volume = 0; volume < volumes; ++volume)
    grids.push_back(buildGrid<openvdb::FloatGrid>(
        model, "weight." + model.volumeNames[volume], 0.0f, [&](std::size_t row, float& v) {
          v = static_cast<float>(model.voxels.volumeWeights[row * volumes + volume]);
          return v > 0.0f;
        }));
  grids.push_back(buildGrid<openvdb::Int32Grid>(model, "element_index", -1, [&](std::size_t row, std::int32_t& v) {
    v = model.voxels.element[row];
    return v >= 0;
  }));
  for (auto& grid : grids) grid->insertMeta("input_hash", openvdb::StringMetadata(inputHash));
  writeGridFile(path, grids, openvdb::io::COMPRESS_ACTIVE_MASK | openvdb::io::COMPRESS_BLOSC);
}

}  // namespace hexflesh
