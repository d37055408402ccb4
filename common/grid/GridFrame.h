#pragma once
#include <array>
#include <cstdint>

#include "hexflesh/util/HostDevice.h"

namespace hexflesh {

/// Voxels per axis of an OpenVDB leaf node; work is split, and chunks are aligned, in tiles of
/// kTileSize³ voxels.
inline constexpr int kTileSize = 8;

/// The regular voxel grid every stage shares. Voxel (i, j, k) spans
/// [origin + (i, j, k) ∘ voxelSize, origin + (i+1, j+1, k+1) ∘ voxelSize]; node (i, j, k) is its
/// lowest corner, so there are voxels + 1 nodes per axis. Lengths in mm.
struct GridFrame {
  std::array<double, 3> origin{0, 0, 0};
  std::array<double, 3> voxelSize{1, 1, 1};
  std::array<std::int32_t, 3> voxels{0, 0, 0};  ///< voxel count per axis
  std::int32_t samplesPerAxis = 4;              ///< n: n³ samples per voxel

  HEXFLESH_HOST_DEVICE std::int64_t voxelCount() const { return std::int64_t{voxels[0]} * voxels[1] * voxels[2]; }
  HEXFLESH_HOST_DEVICE std::int32_t tiles(int axis) const { return (voxels[axis] + kTileSize - 1) / kTileSize; }
  /// Tiles along the three axes, as tileOrderKey takes them.
  HEXFLESH_HOST_DEVICE std::array<std::int32_t, 3> tileCounts() const { return {tiles(0), tiles(1), tiles(2)}; }
  /// Tiles per axis of the node lattice (one node more per axis than voxels).
  HEXFLESH_HOST_DEVICE std::int32_t nodeTiles(int axis) const { return voxels[axis] / kTileSize + 1; }

  /// Coordinate along `axis` of grid plane `index` (a node coordinate).
  HEXFLESH_HOST_DEVICE double planeCoordinate(int axis, std::int64_t index) const {
    return origin[axis] + static_cast<double>(index) * voxelSize[axis];
  }
  /// Coordinate along `axis` of sample `s` (0 ≤ s < n) of voxel `index`: samples sit at the centres of
  /// an n×n×n subdivision, never on a voxel face.
  HEXFLESH_HOST_DEVICE double sampleCoordinate(int axis, std::int64_t index, int s) const {
    return origin[axis] + (static_cast<double>(index) + (s + 0.5) / samplesPerAxis) * voxelSize[axis];
  }
};

/// Position of a voxel or node in the documented storage order (docs/formats.md): by tile, tiles in
/// x-major order, then within the tile in OpenVDB's leaf order (x-major, z fastest). Elements and nodes
/// sorted by this key are numbered identically for any thread count and any chunking, and neighbours
/// in a tile are close in memory, which the solver's gathers rely on.
HEXFLESH_HOST_DEVICE inline std::uint64_t tileOrderKey(const std::array<std::int32_t, 3>& tilesPerAxis, std::int32_t i,
                                                       std::int32_t j, std::int32_t k) {
  const std::uint64_t tile =
      (std::uint64_t(i / kTileSize) * tilesPerAxis[1] + std::uint64_t(j / kTileSize)) * tilesPerAxis[2] +
      std::uint64_t(k / kTileSize);
  const std::uint64_t local = (std::uint64_t(i % kTileSize) * kTileSize + std::uint64_t(j % kTileSize)) * kTileSize +
                              std::uint64_t(k % kTileSize);
  return tile * (kTileSize * kTileSize * kTileSize) + local;
}

}  // namespace hexflesh
