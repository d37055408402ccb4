#include "hexflesh/layers/SkinDistance.h"

#include <fmt/core.h>
#include <openvdb/math/Proximity.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "hexflesh/mesh/ClosestPointRegions.h"
#include "hexflesh/mesh/ClosestTriangles.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/vdb/BlockLeaves.h"
#include "hexflesh/vdb/VoxelGridFile.h"
#include "hexflesh/vdb/WriteGridFile.h"

namespace hexflesh {
namespace {

openvdb::Vec3d toVdb(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// The point of triangle (a, b, c) closest to p.
Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c) {
  openvdb::Vec3d barycentric;
  const openvdb::Vec3d q =
      openvdb::math::closestPointOnTriangleToPoint(toVdb(a), toVdb(b), toVdb(c), toVdb(p), barycentric);
  return {q[0], q[1], q[2]};
}

/// Squared distance from `point` to triangle t.
double squaredDistance(const SurfaceMesh& surface, const Eigen::Vector3d& point, std::uint32_t t) {
  const auto& tri = surface.triangles[t];
  return (point - closestPointOnTriangle(point, surface.vertices[std::size_t(tri[0])],
                                         surface.vertices[std::size_t(tri[1])], surface.vertices[std::size_t(tri[2])]))
      .squaredNorm();
}

/// −1 if `point` lies behind triangle t (the side its normal points away from), else 1.
double side(const SurfaceMesh& surface, const Eigen::Vector3d& point, std::uint32_t t) {
  const auto& tri = surface.triangles[t];
  const Eigen::Vector3d& a = surface.vertices[std::size_t(tri[0])];
  const Eigen::Vector3d& b = surface.vertices[std::size_t(tri[1])];
  const Eigen::Vector3d& c = surface.vertices[std::size_t(tri[2])];
  return (point - closestPointOnTriangle(point, a, b, c)).dot((b - a).cross(c - a)) < 0 ? -1.0 : 1.0;
}

}  // namespace

SkinDistance::Region SkinDistance::Region::everywhere() {
  constexpr std::int32_t low = std::numeric_limits<std::int32_t>::min(),
                         high = std::numeric_limits<std::int32_t>::max();
  return {{low, low, low}, {high, high, high}};
}

SkinDistance::SkinDistance(const SurfaceMesh& surface, const std::array<double, 3>& origin, double spacing,
                           double bandWidth, double outsideWidth, const Region& region)
    : origin_(origin), spacing_(spacing), bandWidth_(bandWidth) {
  if (!(spacing > 0) || !(bandWidth > 0))
    throw Error(fmt::format("surface '{}': distance grid spacing and band width must be positive", surface.name));
  initialiseOpenVdb();
  bandWidth_ = std::ceil(bandWidth / spacing) * spacing;
  const double outside = outsideWidth > 0 ? outsideWidth : 2.0 * spacing;
  double extent = 1;
  for (const auto& v : surface.vertices) extent = std::max(extent, v.cwiseAbs().maxCoeff());
  for (const double o : origin) extent = std::max(extent, std::abs(o));
  const ClosestPointRegions regions(surface, std::max(bandWidth_, outside), 1e-9 * extent);

  // The voxels of `region` within the band's reach of the surface's box.
  BandVoxels voxels;
  voxels.origin = origin;
  voxels.spacing = spacing;
  Eigen::Vector3d low = surface.vertices.front(), high = low;
  for (const auto& v : surface.vertices) {
    low = low.cwiseMin(v);
    high = high.cwiseMax(v);
  }
  for (int a = 0; a < 3; ++a) {
    const double reach = regions.reach() + spacing;
    voxels.first[a] = std::max(region.lo[std::size_t(a)],
                               std::int32_t(std::floor((low[a] - reach - origin[std::size_t(a)]) / spacing - 0.5)));
    voxels.last[a] = std::min(region.hi[std::size_t(a)],
                              std::int32_t(std::ceil((high[a] + reach - origin[std::size_t(a)]) / spacing - 0.5)));
  }

  // Each voxel takes the distance to its closest triangle, signed by that triangle's side, where it
  // lies within the band on that side.
  BlockLeaves leaves;
  findClosestTriangles(
      regions, voxels,
      [&](const Eigen::Vector3d& point, std::uint32_t t) { return squaredDistance(surface, point, t); },
      [&](const ClosestTriangleBlock& block) {
        leaves.add(block.origin, ClosestTriangleBlock::kSide, float(bandWidth_),
                   [&](const openvdb::Coord& xyz, float& value) {
                     const std::size_t slot = ClosestTriangleBlock::slot(xyz.x(), xyz.y(), xyz.z());
                     const std::uint32_t best = block.triangle[slot];
                     if (best == ClosestTriangleBlock::kNone) return false;
                     const Eigen::Vector3d point(voxels.centre(0, xyz.x()), voxels.centre(1, xyz.y()),
                                                 voxels.centre(2, xyz.z()));
                     const double sign = side(surface, point, best), width = sign < 0 ? bandWidth_ : outside;
                     if (block.squared[slot] > width * width) return false;
                     value = float(sign * std::sqrt(block.squared[slot]));
                     return true;
                   });
      });
  grid_ = openvdb::FloatGrid::create(float(bandWidth_));
  leaves.moveInto(grid_->tree());
  grid_->tree().prune();
  // Index space: distance voxel (i, j, k) is centred at origin + (i + ½) · spacing.
  auto transform = openvdb::math::Transform::createLinearTransform(spacing);
  transform->postTranslate(openvdb::Vec3d(origin[0], origin[1], origin[2]) + openvdb::Vec3d(0.5 * spacing));
  grid_->setTransform(transform);
  grid_->setName("outer_distance");
  grid_->setGridClass(openvdb::GRID_UNKNOWN);
}

double SkinDistance::Cursor::depth(const Eigen::Vector3d& point) {
  const SkinDistance& d = distance_;
  const double u[3] = {(point.x() - d.origin_[0]) / d.spacing_ - 0.5, (point.y() - d.origin_[1]) / d.spacing_ - 0.5,
                       (point.z() - d.origin_[2]) / d.spacing_ - 0.5};
  const openvdb::Coord low(std::int32_t(std::floor(u[0])), std::int32_t(std::floor(u[1])),
                           std::int32_t(std::floor(u[2])));
  if (low != cell_) {
    cell_ = low;
    complete_ = true;
    for (int dx = 0; dx < 2; ++dx)
      for (int dy = 0; dy < 2; ++dy)
        for (int dz = 0; dz < 2; ++dz) {
          float value = 0;
          complete_ = accessor_.probeValue(low.offsetBy(dx, dy, dz), value) && complete_;
          values_[dx][dy][dz] = value;
        }
  }
  if (!complete_) return d.bandWidth_;
  const double fx = u[0] - low[0], fy = u[1] - low[1], fz = u[2] - low[2];
  double alongX[2][2];
  for (int dy = 0; dy < 2; ++dy)
    for (int dz = 0; dz < 2; ++dz) alongX[dy][dz] = values_[0][dy][dz] + fx * (values_[1][dy][dz] - values_[0][dy][dz]);
  const double alongY0 = alongX[0][0] + fy * (alongX[1][0] - alongX[0][0]);
  const double alongY1 = alongX[0][1] + fy * (alongX[1][1] - alongX[0][1]);
  return std::min(std::abs(alongY0 + fz * (alongY1 - alongY0)), d.bandWidth_);
}

namespace {

/// The distance voxels whose cells meet the box centre ± halfExtent: index ranges lo..hi per axis.
void cellVoxels(const Eigen::Vector3d& centre, const std::array<double, 3>& halfExtent,
                const std::array<double, 3>& origin, double spacing, openvdb::Coord& lo, openvdb::Coord& hi) {
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::int32_t(std::floor((centre[a] - halfExtent[a] - origin[a]) / spacing - 0.5));
    hi[a] = std::int32_t(std::floor((centre[a] + halfExtent[a] - origin[a]) / spacing - 0.5)) + 1;
  }
}

}  // namespace

bool SkinDistance::Cursor::depthBounds(const Eigen::Vector3d& centre, const std::array<double, 3>& halfExtent,
                                       double& low, double& high) {
  const SkinDistance& d = distance_;
  openvdb::Coord lo, hi;
  cellVoxels(centre, halfExtent, d.origin_, d.spacing_, lo, hi);
  const int nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1, nz = hi[2] - lo[2] + 1;
  thread_local std::vector<float> values;
  values.resize(std::size_t(nx) * ny * nz);
  const auto at = [&](int i, int j, int k) -> float& { return values[(std::size_t(i) * ny + j) * nz + k]; };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k)
        if (!accessor_.probeValue(lo.offsetBy(i, j, k), at(i, j, k))) return false;
  double slope[3] = {0, 0, 0};
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const double v = at(i, j, k);
        if (i + 1 < nx) slope[0] = std::max(slope[0], std::abs(at(i + 1, j, k) - v));
        if (j + 1 < ny) slope[1] = std::max(slope[1], std::abs(at(i, j + 1, k) - v));
        if (k + 1 < nz) slope[2] = std::max(slope[2], std::abs(at(i, j, k + 1) - v));
      }
  const double middle = depth(centre);
  // Slack for the rounding of the interpolation itself, far below any sample spacing.
  double reach = 1e-9 * (1.0 + d.bandWidth_);
  for (int a = 0; a < 3; ++a) reach += slope[a] / d.spacing_ * halfExtent[a];
  low = middle - reach;
  high = middle + reach;
  return true;
}

bool SkinDistance::Cursor::deeperThan(const Eigen::Vector3d& centre, const std::array<double, 3>& halfExtent,
                                      double threshold) {
  const SkinDistance& d = distance_;
  openvdb::Coord lo, hi;
  cellVoxels(centre, halfExtent, d.origin_, d.spacing_, lo, hi);
  int sign = 0;
  for (std::int32_t i = lo[0]; i <= hi[0]; ++i)
    for (std::int32_t j = lo[1]; j <= hi[1]; ++j)
      for (std::int32_t k = lo[2]; k <= hi[2]; ++k) {
        float v = 0;
        if (!accessor_.probeValue(openvdb::Coord(i, j, k), v)) continue;
        if (std::abs(double(v)) < threshold) return false;
        const int s = v < 0 ? -1 : 1;
        if (sign && s != sign) return false;
        sign = s;
      }
  return true;
}

void SkinDistance::write(const std::filesystem::path& path, const std::string& inputHash) const {
  openvdb::GridPtrVec grids;
  openvdb::FloatGrid::Ptr copy = grid_->deepCopy();
  copy->insertMeta("input_hash", openvdb::StringMetadata(inputHash));
  copy->insertMeta("band_width_mm", openvdb::DoubleMetadata(bandWidth_));
  grids.push_back(copy);
  writeGridFile(path, grids);
}

}  // namespace hexflesh
