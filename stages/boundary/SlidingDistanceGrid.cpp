#include "hexflesh/boundary/SlidingDistanceGrid.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "hexflesh/boundary/ClosestPointRegions.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/vdb/VoxelGridFile.h"
#include "hexflesh/vdb/WriteGridFile.h"

namespace hexflesh {

double slidingBandWidth(const GridFrame& frame) {
  const Eigen::Vector3d size(frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]);
  return size.norm() + 4 * size.minCoeff();
}

namespace {

/// The distance voxels of a box (first > last on some axis when it holds none within `first`..`last`).
struct VoxelBox {
  std::array<std::int32_t, 3> first, last;
  bool empty() const { return first[0] > last[0] || first[1] > last[1] || first[2] > last[2]; }
};

/// Cheap lower bounds of a point's distance to a triangle: to its plane (zero normal for a
/// degenerate triangle) and to its bounding sphere.
/// (Inside a triangle's own prism the plane's bound is nearly the distance: the sphere is left out
/// there, as a sphere of no radius about the point itself.)
struct TriangleBounds {
  Eigen::Vector3d normal, sphereCentre;
  double planeOffset = 0, sphereRadius = -1;
  TriangleBounds(const SurfaceProximity& surface, std::uint32_t t, bool sphere) {
    const auto& corners = surface.mesh().triangles[t];
    const Eigen::Vector3d* p[3];
    for (int c = 0; c < 3; ++c) p[c] = &surface.mesh().vertices[std::size_t(corners[std::size_t(c)])];
    normal = surface.faceNormal(std::int32_t(t));
    planeOffset = normal.dot(*p[0]);
    if (!sphere) return;
    sphereCentre = (*p[0] + *p[1] + *p[2]) / 3;
    for (int c = 0; c < 3; ++c) sphereRadius = std::max(sphereRadius, (*p[c] - sphereCentre).norm());
  }
};

}  // namespace

openvdb::FloatGrid::Ptr computeSlidingDistanceGrid(const SurfaceProximity& surface, const GridFrame& frame,
                                                   const TileBox& box, double bandWidth) {
  initialiseOpenVdb();
  using Leaf = openvdb::FloatTree::LeafNodeType;
  const double edge = std::min({frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]});
  const auto centreOf = [&](int axis, std::int64_t i) {
    return frame.origin[std::size_t(axis)] + (double(i) + 0.5) * edge;
  };
  double extent = 1;
  for (const auto& v : surface.mesh().vertices) extent = std::max(extent, v.cwiseAbs().maxCoeff());
  for (const double o : frame.origin) extent = std::max(extent, std::abs(o));
  const ClosestPointRegions regions(surface, bandWidth, 1e-9 * extent);

  // Distance voxels whose centres lie within the band of the box's nodes, and the blocks of
  // kBlock³ voxels (2³ leaves) that hold them: work goes per block, which a triangle's prism
  // (2 × the band long) meets about half as often as it meets leaves.
  constexpr int kBlockBits = 4, kBlock = 1 << kBlockBits;
  std::array<std::int32_t, 3> first, last, blockFirst, blockCount;
  for (int a = 0; a < 3; ++a) {
    const double low = frame.planeCoordinate(a, box.firstVoxel(a)) - bandWidth;
    const double high = frame.planeCoordinate(a, box.endVoxel(a, frame)) + bandWidth;
    first[a] = std::int32_t(std::ceil((low - frame.origin[std::size_t(a)]) / edge - 0.5));
    last[a] = std::int32_t(std::floor((high - frame.origin[std::size_t(a)]) / edge - 0.5));
    blockFirst[a] = first[a] >> kBlockBits;
    blockCount[a] = (last[a] >> kBlockBits) - blockFirst[a] + 1;
  }
  const std::size_t blocks = std::size_t(blockCount[0]) * std::size_t(blockCount[1]) * std::size_t(blockCount[2]);

  // Each region's voxels, then the regions of each block (in region order) that it meets.
  const std::size_t count = regions.size();
  std::vector<VoxelBox> boxes(count);
  tbb::parallel_for(std::size_t{0}, count, [&](std::size_t r) {
    Eigen::Vector3d low, high;
    regions.box(r, low, high);
    for (int a = 0; a < 3; ++a) {
      const double origin = frame.origin[std::size_t(a)];
      boxes[r].first[a] = std::int32_t(std::max<double>(first[a], std::ceil((low[a] - origin) / edge - 0.5)));
      boxes[r].last[a] = std::int32_t(std::min<double>(last[a], std::floor((high[a] - origin) / edge - 0.5)));
    }
  });
  std::vector<std::uint32_t> blockStart(blocks + 1, 0);
  const auto forEachBlock = [&](const VoxelBox& b, auto&& visit) {
    for (std::int32_t x = b.first[0] >> kBlockBits; x <= b.last[0] >> kBlockBits; ++x)
      for (std::int32_t y = b.first[1] >> kBlockBits; y <= b.last[1] >> kBlockBits; ++y)
        for (std::int32_t z = b.first[2] >> kBlockBits; z <= b.last[2] >> kBlockBits; ++z)
          visit((std::size_t(x - blockFirst[0]) * std::size_t(blockCount[1]) + std::size_t(y - blockFirst[1])) *
                    std::size_t(blockCount[2]) +
                std::size_t(z - blockFirst[2]));
  };
  for (const VoxelBox& b : boxes)
    if (!b.empty()) forEachBlock(b, [&](std::size_t k) { ++blockStart[k + 1]; });
  for (std::size_t k = 0; k < blocks; ++k) blockStart[k + 1] += blockStart[k];
  std::vector<std::uint32_t> blockRegions(blockStart[blocks]);
  {
    std::vector<std::uint32_t> fill(blockStart.begin(), blockStart.end() - 1);
    for (std::size_t r = 0; r < count; ++r)
      if (!boxes[r].empty()) forEachBlock(boxes[r], [&](std::size_t k) { blockRegions[fill[k]++] = std::uint32_t(r); });
  }

  // Each voxel's value is the smallest distance, by (squared distance, triangle), over the
  // triangles that the regions holding it name, which include its closest one: so it is
  // closestPoint's answer, and depends on the voxel's index alone, whatever the threads or the chunk.
  constexpr std::size_t kSlots = std::size_t(kBlock) * kBlock * kBlock;
  const auto slotOf = [&](const std::int32_t voxel[3]) {
    return (std::size_t(voxel[0] & (kBlock - 1)) << (2 * kBlockBits)) |
           (std::size_t(voxel[1] & (kBlock - 1)) << kBlockBits) | std::size_t(voxel[2] & (kBlock - 1));
  };
  std::vector<std::unique_ptr<Leaf>> built(8 * blocks);
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t k) {
    if (blockStart[k] == blockStart[k + 1]) return;
    const std::int32_t origin[3] = {
        (blockFirst[0] + std::int32_t(k / (std::size_t(blockCount[1]) * blockCount[2]))) * kBlock,
        (blockFirst[1] + std::int32_t((k / blockCount[2]) % blockCount[1])) * kBlock,
        (blockFirst[2] + std::int32_t(k % blockCount[2])) * kBlock};
    std::vector<double> bestSquared(kSlots, bandWidth * bandWidth), bestDistance(kSlots, bandWidth);
    std::vector<std::uint32_t> bestTriangle(kSlots, std::numeric_limits<std::uint32_t>::max());
    std::vector<TriangleBounds> bounds;
    const auto scan = [&](std::uint32_t r) {
      VoxelBox range = boxes[r];
      for (int a = 0; a < 3; ++a) {
        range.first[a] = std::max(range.first[a], origin[a]);
        range.last[a] = std::min(range.last[a], origin[a] + kBlock - 1);
      }
      if (range.empty()) return;
      const ClosestPointRegions::Region region = regions.region(r);
      bounds.clear();
      for (const std::uint32_t t : region) bounds.emplace_back(surface, t, !regions.isTriangle(r));
      const int along = region.lineAxis, u = (along + 1) % 3, v = (along + 2) % 3;
      // Plane h holds the line's voxels i with i ≤ rest · scale[h] − shift (step +1), i ≥ … (step
      // −1), or all or none of them (step 0: the plane lies along the line).
      std::array<double, ClosestPointRegions::kMaxPlanes> scale{}, step{};
      for (int h = 0; h < region.planeCount; ++h) {
        const double component = region.planes[std::size_t(h)].normal[along];
        step[std::size_t(h)] = std::abs(component) < 1e-12 ? 0.0 : component > 0 ? 1.0 : -1.0;
        scale[std::size_t(h)] = step[std::size_t(h)] == 0 ? 0.0 : 1 / (component * edge);
      }
      const double shift = frame.origin[std::size_t(along)] / edge + 0.5;
      std::int32_t voxel[3];
      for (voxel[u] = range.first[u]; voxel[u] <= range.last[u]; ++voxel[u]) {
        const double cu = centreOf(u, voxel[u]);
        for (voxel[v] = range.first[v]; voxel[v] <= range.last[v]; ++voxel[v]) {
          // The stretch of this line of voxel centres inside the region.
          double low = range.first[along], high = range.last[along];
          const double cv = centreOf(v, voxel[v]);
          for (int h = 0; h < region.planeCount && low <= high; ++h) {
            const ClosestPointRegions::Plane& plane = region.planes[std::size_t(h)];
            const double rest = plane.offset - plane.normal[u] * cu - plane.normal[v] * cv;
            if (step[std::size_t(h)] == 0) {
              if (rest < 0) high = low - 1;
            } else if (step[std::size_t(h)] > 0) {
              high = std::min(high, std::floor(rest * scale[std::size_t(h)] - shift));
            } else {
              low = std::max(low, std::ceil(rest * scale[std::size_t(h)] - shift));
            }
          }
          if (low > high) continue;
          for (voxel[along] = std::int32_t(low); voxel[along] <= std::int32_t(high); ++voxel[along]) {
            const Eigen::Vector3d c(centreOf(0, voxel[0]), centreOf(1, voxel[1]), centreOf(2, voxel[2]));
            const std::size_t slot = slotOf(voxel);
            for (std::size_t i = 0; i < bounds.size(); ++i) {
              const std::uint32_t t = region.begin()[i];
              // Skip the exact distance where a lower bound already exceeds the best (with slack
              // for rounding, so that ties still meet the exact comparison).
              const double plane = bounds[i].normal.dot(c) - bounds[i].planeOffset;
              if (plane * plane > bestSquared[slot] * (1 + 1e-9)) continue;
              if (bounds[i].sphereRadius >= 0) {
                const double sphere = bounds[i].sphereRadius + bestDistance[slot];
                if ((c - bounds[i].sphereCentre).squaredNorm() > sphere * sphere * (1 + 1e-9)) continue;
              }
              const double squared = surface.triangleSquaredDistance(c, std::int32_t(t));
              if (squared < bestSquared[slot] || (squared == bestSquared[slot] && t < bestTriangle[slot])) {
                bestSquared[slot] = squared;
                bestDistance[slot] = std::sqrt(squared);
                bestTriangle[slot] = t;
              }
            }
          }
        }
      }
    };
    // The triangles' prisms first: their few voxels make the bounds tight that then skip most of
    // the wedges' and cones' voxels.
    for (std::uint32_t i = blockStart[k]; i < blockStart[k + 1]; ++i)
      if (regions.isTriangle(blockRegions[i])) scan(blockRegions[i]);
    for (std::uint32_t i = blockStart[k]; i < blockStart[k + 1]; ++i)
      if (!regions.isTriangle(blockRegions[i])) scan(blockRegions[i]);

    // The block's 2³ leaves, those that hold a value.
    for (int child = 0; child < 8; ++child) {
      const openvdb::Coord leafOrigin(origin[0] + 8 * (child >> 2), origin[1] + 8 * ((child >> 1) & 1),
                                      origin[2] + 8 * (child & 1));
      auto leaf = std::make_unique<Leaf>(leafOrigin, float(bandWidth), false);
      bool any = false;
      for (openvdb::Index offset = 0; offset < Leaf::SIZE; ++offset) {
        const openvdb::Coord xyz = leaf->offsetToGlobalCoord(offset);
        const std::int32_t voxel[3] = {xyz.x(), xyz.y(), xyz.z()};
        const std::uint32_t best = bestTriangle[slotOf(voxel)];
        if (best == std::numeric_limits<std::uint32_t>::max()) continue;
        const Eigen::Vector3d c(centreOf(0, xyz.x()), centreOf(1, xyz.y()), centreOf(2, xyz.z()));
        leaf->setValueOn(offset, float(surface.closestPointOnTriangle(c, std::int32_t(best)).signedDistance));
        any = true;
      }
      if (any) built[8 * k + std::size_t(child)] = std::move(leaf);
    }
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
