#include "hexflesh/boundary/SlidingDistanceGrid.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "hexflesh/mesh/ClosestPointRegions.h"
#include "hexflesh/mesh/ClosestTriangles.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/vdb/BlockLeaves.h"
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
  BandVoxels voxels;
  voxels.origin = frame.origin;
  voxels.spacing = std::min({frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]});
  double extent = 1;
  for (const auto& v : surface.mesh().vertices) extent = std::max(extent, v.cwiseAbs().maxCoeff());
  for (const double o : frame.origin) extent = std::max(extent, std::abs(o));
  const ClosestPointRegions regions(surface.mesh(), bandWidth, 1e-9 * extent);

  // Distance voxels whose centres lie within the band of the box's nodes.
  for (int a = 0; a < 3; ++a) {
    const double low = frame.planeCoordinate(a, box.firstVoxel(a)) - bandWidth;
    const double high = frame.planeCoordinate(a, box.endVoxel(a, frame)) + bandWidth;
    voxels.first[a] = std::int32_t(std::ceil((low - frame.origin[std::size_t(a)]) / voxels.spacing - 0.5));
    voxels.last[a] = std::int32_t(std::floor((high - frame.origin[std::size_t(a)]) / voxels.spacing - 0.5));
  }

  // Each voxel's value is the distance to its closest triangle, signed by the pseudo-normal there:
  // closestPoint's answer, depending on the voxel's index alone, whatever the threads or the chunk.
  BlockLeaves leaves;
  findClosestTriangles(
      regions, voxels,
      [&](const Eigen::Vector3d& point, std::uint32_t t) {
        return surface.triangleSquaredDistance(point, std::int32_t(t));
      },
      [&](const ClosestTriangleBlock& block) {
        leaves.add(
            block.origin, ClosestTriangleBlock::kSide, float(bandWidth), [&](const openvdb::Coord& xyz, float& value) {
              const std::uint32_t best = block.triangle[ClosestTriangleBlock::slot(xyz.x(), xyz.y(), xyz.z())];
              if (best == ClosestTriangleBlock::kNone) return false;
              const Eigen::Vector3d c(voxels.centre(0, xyz.x()), voxels.centre(1, xyz.y()), voxels.centre(2, xyz.z()));
              value = float(surface.closestPointOnTriangle(c, std::int32_t(best)).signedDistance);
              return true;
            });
      });

  auto grid = openvdb::FloatGrid::create(float(bandWidth));
  auto transform = openvdb::math::Transform::createLinearTransform(voxels.spacing);
  transform->postTranslate(openvdb::Vec3d(frame.origin[0], frame.origin[1], frame.origin[2]) +
                           openvdb::Vec3d(0.5 * voxels.spacing));
  grid->setTransform(transform);
  grid->setName("distance");
  grid->setGridClass(openvdb::GRID_UNKNOWN);
  leaves.moveInto(grid->tree());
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
