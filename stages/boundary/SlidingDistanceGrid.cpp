#include "hexflesh/boundary/SlidingDistanceGrid.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "hexflesh/util/Error.h"
#include "hexflesh/vdb/VoxelGridFile.h"
#include "hexflesh/vdb/WriteGridFile.h"

namespace hexflesh {

double slidingBandWidth(const GridFrame& frame) {
  const Eigen::Vector3d size(frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]);
  return size.norm() + 4 * size.minCoeff();
}

openvdb::FloatGrid::Ptr computeSlidingDistanceGrid(const SurfaceProximity& surface, const GridFrame& frame,
                                                   const TileBox& box, double bandWidth) {
  initialiseOpenVdb();
  using Leaf = openvdb::FloatTree::LeafNodeType;
  const double edge = std::min({frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]});
  const auto centreOf = [&](int axis, std::int64_t i) {
    return frame.origin[std::size_t(axis)] + (double(i) + 0.5) * edge;
  };
  // Distance voxels whose centres lie within the band of the box's nodes, and the leaves that hold them.
  std::array<std::int32_t, 3> first, last, leafFirst, leafCount;
  for (int a = 0; a < 3; ++a) {
    const double low = frame.planeCoordinate(a, box.firstVoxel(a)) - bandWidth;
    const double high = frame.planeCoordinate(a, box.endVoxel(a, frame)) + bandWidth;
    first[a] = std::int32_t(std::ceil((low - frame.origin[std::size_t(a)]) / edge - 0.5));
    last[a] = std::int32_t(std::floor((high - frame.origin[std::size_t(a)]) / edge - 0.5));
    leafFirst[a] = first[a] >> 3;
    leafCount[a] = (last[a] >> 3) - leafFirst[a] + 1;
  }
  const std::size_t leaves = std::size_t(leafCount[0]) * std::size_t(leafCount[1]) * std::size_t(leafCount[2]);
  std::vector<std::unique_ptr<Leaf>> built(leaves);
  const double leafReach = std::sqrt(3.0) * 3.5 * edge;  // leaf centre to its farthest voxel centre
  tbb::parallel_for(std::size_t{0}, leaves, [&](std::size_t l) {
    const std::int32_t origin[3] = {(leafFirst[0] + std::int32_t(l / (std::size_t(leafCount[1]) * leafCount[2]))) * 8,
                                    (leafFirst[1] + std::int32_t((l / leafCount[2]) % leafCount[1])) * 8,
                                    (leafFirst[2] + std::int32_t(l % leafCount[2])) * 8};
    const Eigen::Vector3d centre(centreOf(0, origin[0]) + 3.5 * edge, centreOf(1, origin[1]) + 3.5 * edge,
                                 centreOf(2, origin[2]) + 3.5 * edge);
    SurfacePoint closest;
    if (!surface.closestPoint(centre, bandWidth + leafReach, closest)) return;
    const double centreDistance = closest.distance;
    std::int32_t seed = closest.triangle;
    auto leaf = std::make_unique<Leaf>(openvdb::Coord(origin[0], origin[1], origin[2]), float(bandWidth), false);
    bool any = false;
    for (int x = std::max(origin[0], first[0]); x <= std::min(origin[0] + 7, last[0]); ++x)
      for (int y = std::max(origin[1], first[1]); y <= std::min(origin[1] + 7, last[1]); ++y)
        for (int z = std::max(origin[2], first[2]); z <= std::min(origin[2] + 7, last[2]); ++z) {
          const Eigen::Vector3d c(centreOf(0, x), centreOf(1, y), centreOf(2, z));
          // Both the leaf centre's distance plus the offset from it (triangle inequality) and the
          // distance to the last voxel's closest triangle bound this voxel's distance; the tighter
          // bound keeps the query to the few triangles that can be closer.
          // (The slack keeps the seed itself inside the bound despite the rounding of its square.)
          const double bound = std::min({bandWidth, centreDistance + (c - centre).norm(),
                                         surface.triangleDistance(c, seed) * (1 + 1e-12) + 1e-12});
          if (!surface.closestPoint(c, bound, closest)) continue;
          seed = closest.triangle;
          leaf->setValueOn(openvdb::Coord(x, y, z), float(closest.signedDistance));
          any = true;
        }
    if (any) built[l] = std::move(leaf);
  });

  auto grid = openvdb::FloatGrid::create(float(bandWidth));
  auto transform = openvdb::math::Transform::createLinearTransform(edge);
  transform->postTranslate(openvdb::Vec3d(frame.origin[0], frame.origin[1], frame.origin[2]) +
                           openvdb::Vec3d(0.5 * edge));
  grid->setTransform(transform);
  grid->setName("distance");
  grid->setGridClass(openvdb::GRID_UNKNOWN);
  for (auto& leaf : built)
    if (leaf) grid->tree().addLeaf(leaf.release());
  return grid;
}

void writeSlidingDistanceGrid(const std::filesystem::path& path, const openvdb::FloatGrid& grid,
                              const std::string& inputHash, double bandWidth) {
  openvdb::FloatGrid::Ptr copy = grid.deepCopy();
  copy->insertMeta("input_hash", openvdb::StringMetadata(inputHash));
  copy->insertMeta("band_width_mm", openvdb::DoubleMetadata(bandWidth));
  writeGridFile(path, openvdb::GridPtrVec{copy});
}

}  // namespace hexflesh
