#pragma once
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <limits>

#include "hexflesh/mesh/ClosestPointRegions.h"

namespace hexflesh {

/// The voxels of a narrow band: centres origin + (i + ½) · spacing, first ≤ i ≤ last on each axis.
struct BandVoxels {
  std::array<double, 3> origin{};
  double spacing = 1;
  std::array<std::int32_t, 3> first{}, last{};
  double centre(int axis, std::int64_t i) const { return origin[std::size_t(axis)] + (double(i) + 0.5) * spacing; }
};

/// The closest triangles of one block of kSide³ voxels whose first voxel is `origin`: for the voxel
/// origin + (x, y, z), slot (x · kSide + y) · kSide + z holds its closest triangle, or kNone beyond
/// the reach, and the squared distance to it.
struct ClosestTriangleBlock {
  static constexpr int kBits = 4, kSide = 1 << kBits;
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::array<std::int32_t, 3> origin{};
  const std::uint32_t* triangle = nullptr;
  const double* squared = nullptr;
  static std::size_t slot(std::int32_t x, std::int32_t y, std::int32_t z) {
    return (std::size_t(x & (kSide - 1)) << (2 * kBits)) | (std::size_t(y & (kSide - 1)) << kBits) |
           std::size_t(z & (kSide - 1));
  }
};

/// The squared distance from a point to a triangle as the caller rounds it: its comparisons decide
/// which of two equally close triangles is the closest.
using TriangleSquaredDistance = std::function<double(const Eigen::Vector3d& point, std::uint32_t triangle)>;

/// For every voxel of `voxels` within the regions' reach of their surface, the closest triangle:
/// the smallest (squared distance, triangle index) over all triangles, found among the few that the
/// regions holding the voxel name (ClosestPointRegions). Each region is scan-converted into the
/// voxels along lines of its lineAxis, per block of ClosestTriangleBlock::kSide³ voxels, the
/// triangles' prisms first so that their distances bound (by plane and bounding sphere) most of the
/// wedges' and cones' voxels away. Calls `visit` for each block that holds such a voxel, from TBB
/// tasks in any order; what a block holds depends on its voxels alone, whatever the threads or the
/// part of the band asked for.
void findClosestTriangles(const ClosestPointRegions& regions, const BandVoxels& voxels,
                          const TriangleSquaredDistance& squaredDistance,
                          const std::function<void(const ClosestTriangleBlock&)>& visit);

}  // namespace hexflesh
