#include "hexflesh/sampling/IntersectedVoxels.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "hexflesh/mesh/TriangleBox.h"

namespace hexflesh {

std::vector<std::array<std::int32_t, 3>> intersectedVoxels(const SurfaceMesh& surface, const GridFrame& frame,
                                                           const TileBox& box) {
  const auto tiles = frame.tileCounts();
  std::array<std::int32_t, 3> first, end;
  for (int a = 0; a < 3; ++a) {
    first[a] = box.firstVoxel(a);
    end[a] = box.endVoxel(a, frame);
  }
  const Eigen::Vector3d half(0.5 * frame.voxelSize[0], 0.5 * frame.voxelSize[1], 0.5 * frame.voxelSize[2]);
  tbb::enumerable_thread_specific<std::vector<std::uint64_t>> found;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, surface.triangles.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      auto& keys = found.local();
                      for (std::size_t t = range.begin(); t != range.end(); ++t) {
                        const auto& tri = surface.triangles[t];
                        const Eigen::Vector3d& a = surface.vertices[std::size_t(tri[0])];
                        const Eigen::Vector3d& b = surface.vertices[std::size_t(tri[1])];
                        const Eigen::Vector3d& c = surface.vertices[std::size_t(tri[2])];
                        std::array<std::int32_t, 3> lo, hi;
                        bool empty = false;
                        for (int axis = 0; axis < 3; ++axis) {
                          const double low = std::min({a[axis], b[axis], c[axis]});
                          const double high = std::max({a[axis], b[axis], c[axis]});
                          // One voxel of slack each way: a triangle on a voxel face touches both voxels.
                          const double l = std::floor((low - frame.origin[axis]) / frame.voxelSize[axis]) - 1;
                          const double h = std::floor((high - frame.origin[axis]) / frame.voxelSize[axis]) + 1;
                          lo[axis] = std::int32_t(std::max<double>(l, first[axis]));
                          hi[axis] = std::int32_t(std::min<double>(h, end[axis] - 1));
                          empty |= lo[axis] > hi[axis];
                        }
                        if (empty) continue;
                        for (std::int32_t i = lo[0]; i <= hi[0]; ++i)
                          for (std::int32_t j = lo[1]; j <= hi[1]; ++j)
                            for (std::int32_t k = lo[2]; k <= hi[2]; ++k) {
                              const Eigen::Vector3d centre(frame.planeCoordinate(0, i) + half[0],
                                                           frame.planeCoordinate(1, j) + half[1],
                                                           frame.planeCoordinate(2, k) + half[2]);
                              if (triangleOverlapsBox(a, b, c, centre, half))
                                keys.push_back(tileOrderKey(tiles, i, j, k));
                            }
                      }
                    });
  std::vector<std::uint64_t> keys;
  for (auto& part : found) keys.insert(keys.end(), part.begin(), part.end());
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  // Back from keys to indices: the key is (tile, offset in the tile).
  std::vector<std::array<std::int32_t, 3>> voxels;
  voxels.reserve(keys.size());
  constexpr std::uint64_t leaf = kTileSize * kTileSize * kTileSize;
  for (const std::uint64_t key : keys) {
    const std::uint64_t tile = key / leaf, local = key % leaf;
    const std::int32_t tk = std::int32_t(tile % std::uint64_t(tiles[2]));
    const std::int32_t tj = std::int32_t(tile / std::uint64_t(tiles[2]) % std::uint64_t(tiles[1]));
    const std::int32_t ti = std::int32_t(tile / (std::uint64_t(tiles[2]) * std::uint64_t(tiles[1])));
    voxels.push_back({ti * kTileSize + std::int32_t(local / (kTileSize * kTileSize)),
                      tj * kTileSize + std::int32_t(local / kTileSize % kTileSize),
                      tk * kTileSize + std::int32_t(local % kTileSize)});
  }
  return voxels;
}

}  // namespace hexflesh
