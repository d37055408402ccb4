#include "hexflesh/mesh/ClosestTriangles.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace hexflesh {
namespace {

/// The voxels of a box (first > last on some axis when it holds none of the band's).
struct VoxelBox {
  std::array<std::int32_t, 3> first, last;
  bool empty() const { return first[0] > last[0] || first[1] > last[1] || first[2] > last[2]; }
};

/// Cheap lower bounds of a point's distance to a triangle: to its plane (zero normal for a
/// degenerate triangle) and to its bounding sphere. Inside a triangle's own prism the plane's bound
/// is nearly the distance: the sphere is left out there (radius −1).
struct TriangleBounds {
  Eigen::Vector3d normal, sphereCentre;
  double planeOffset = 0, sphereRadius = -1;
  TriangleBounds(const ClosestPointRegions& regions, std::uint32_t t, bool sphere) {
    const auto& corners = regions.mesh().triangles[t];
    const Eigen::Vector3d* p[3];
    for (int c = 0; c < 3; ++c) p[c] = &regions.mesh().vertices[std::size_t(corners[std::size_t(c)])];
    normal = regions.faceNormal(std::int32_t(t));
    planeOffset = normal.dot(*p[0]);
    if (!sphere) return;
    sphereCentre = (*p[0] + *p[1] + *p[2]) / 3;
    for (int c = 0; c < 3; ++c) sphereRadius = std::max(sphereRadius, (*p[c] - sphereCentre).norm());
  }
};

}  // namespace

void findClosestTriangles(const ClosestPointRegions& regions, const BandVoxels& voxels,
                          const TriangleSquaredDistance& squaredDistance,
                          const std::function<void(const ClosestTriangleBlock&)>& visit) {
  constexpr int kBlockBits = ClosestTriangleBlock::kBits, kBlock = ClosestTriangleBlock::kSide;
  const auto& first = voxels.first;
  const auto& last = voxels.last;
  std::array<std::int32_t, 3> blockFirst, blockCount;
  for (int a = 0; a < 3; ++a) {
    if (first[a] > last[a]) return;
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
      const double origin = voxels.origin[std::size_t(a)];
      boxes[r].first[a] = std::int32_t(std::max<double>(first[a], std::ceil((low[a] - origin) / voxels.spacing - 0.5)));
      boxes[r].last[a] = std::int32_t(std::min<double>(last[a], std::floor((high[a] - origin) / voxels.spacing - 0.5)));
    }
  });
  std::vector<std::uint32_t> blockStart(blocks + 1, 0);
  const auto forEachBlock = [&](const VoxelBox& b, auto&& on) {
    for (std::int32_t x = b.first[0] >> kBlockBits; x <= b.last[0] >> kBlockBits; ++x)
      for (std::int32_t y = b.first[1] >> kBlockBits; y <= b.last[1] >> kBlockBits; ++y)
        for (std::int32_t z = b.first[2] >> kBlockBits; z <= b.last[2] >> kBlockBits; ++z)
          on((std::size_t(x - blockFirst[0]) * std::size_t(blockCount[1]) + std::size_t(y - blockFirst[1])) *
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

  constexpr std::size_t kSlots = std::size_t(kBlock) * kBlock * kBlock;
  const double reach = regions.reach();
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t k) {
    if (blockStart[k] == blockStart[k + 1]) return;
    const std::int32_t origin[3] = {
        (blockFirst[0] + std::int32_t(k / (std::size_t(blockCount[1]) * blockCount[2]))) * kBlock,
        (blockFirst[1] + std::int32_t((k / blockCount[2]) % blockCount[1])) * kBlock,
        (blockFirst[2] + std::int32_t(k % blockCount[2])) * kBlock};
    std::vector<double> bestSquared(kSlots, reach * reach), bestDistance(kSlots, reach);
    std::vector<std::uint32_t> bestTriangle(kSlots, ClosestTriangleBlock::kNone);
    std::vector<TriangleBounds> bounds;
    const auto slotOf = [](const std::int32_t voxel[3]) {
      return ClosestTriangleBlock::slot(voxel[0], voxel[1], voxel[2]);
    };
    const auto scan = [&](std::uint32_t r) {
      VoxelBox range = boxes[r];
      for (int a = 0; a < 3; ++a) {
        range.first[a] = std::max(range.first[a], origin[a]);
        range.last[a] = std::min(range.last[a], origin[a] + kBlock - 1);
      }
      if (range.empty()) return;
      const ClosestPointRegions::Region region = regions.region(r);
      bounds.clear();
      for (const std::uint32_t t : region) bounds.emplace_back(regions, t, !regions.isTriangle(r));
      const int along = region.lineAxis, u = (along + 1) % 3, v = (along + 2) % 3;
      // Plane h holds the line's voxels i with i ≤ rest · scale[h] − shift (step +1), i ≥ … (step
      // −1), or all or none of them (step 0: the plane lies along the line).
      std::array<double, ClosestPointRegions::kMaxPlanes> scale{}, step{};
      for (int h = 0; h < region.planeCount; ++h) {
        const double component = region.planes[std::size_t(h)].normal[along];
        step[std::size_t(h)] = std::abs(component) < 1e-12 ? 0.0 : component > 0 ? 1.0 : -1.0;
        scale[std::size_t(h)] = step[std::size_t(h)] == 0 ? 0.0 : 1 / (component * voxels.spacing);
      }
      const double shift = voxels.origin[std::size_t(along)] / voxels.spacing + 0.5;
      std::int32_t voxel[3];
      for (voxel[u] = range.first[u]; voxel[u] <= range.last[u]; ++voxel[u]) {
        const double cu = voxels.centre(u, voxel[u]);
        for (voxel[v] = range.first[v]; voxel[v] <= range.last[v]; ++voxel[v]) {
          // The stretch of this line of voxel centres inside the region.
          double low = range.first[along], high = range.last[along];
          const double cv = voxels.centre(v, voxel[v]);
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
            const Eigen::Vector3d c(voxels.centre(0, voxel[0]), voxels.centre(1, voxel[1]), voxels.centre(2, voxel[2]));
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
              const double squared = squaredDistance(c, t);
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

    ClosestTriangleBlock block;
    block.origin = {origin[0], origin[1], origin[2]};
    block.triangle = bestTriangle.data();
    block.squared = bestSquared.data();
    if (std::any_of(bestTriangle.begin(), bestTriangle.end(),
                    [](std::uint32_t t) { return t != ClosestTriangleBlock::kNone; }))
      visit(block);
  });
}

}  // namespace hexflesh
