#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hexflesh/grid/GridFrame.h"

namespace hexflesh {

/// A box of OpenVDB leaf tiles, half-open: tiles lo ≤ t < hi per axis.
struct TileBox {
  std::array<std::int32_t, 3> lo{0, 0, 0}, hi{0, 0, 0};

  std::int64_t tileCount() const { return std::int64_t(hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]); }
  bool empty() const { return tileCount() <= 0; }
  bool containsTile(std::int32_t ti, std::int32_t tj, std::int32_t tk) const {
    return ti >= lo[0] && ti < hi[0] && tj >= lo[1] && tj < hi[1] && tk >= lo[2] && tk < hi[2];
  }
  /// Voxel-index range [first, last) of the box along `axis`, clipped to the grid.
  std::int32_t firstVoxel(int axis) const { return lo[axis] * kTileSize; }
  std::int32_t endVoxel(int axis, const GridFrame& frame) const {
    return std::min(hi[axis] * kTileSize, frame.voxels[axis]);
  }
  /// This box grown by `halo` tiles on every side, clipped to the grid's tiles.
  TileBox grown(std::int32_t halo, const GridFrame& frame) const;
  bool operator==(const TileBox& o) const { return lo == o.lo && hi == o.hi; }
  bool operator!=(const TileBox& o) const { return !(*this == o); }
};

/// All tiles of the grid.
TileBox wholeGrid(const GridFrame& frame);

/// Which chunk of how many a run computes: "K/N", 0 ≤ K < N.
struct ChunkSpec {
  int index = 0;
  int count = 1;
  bool whole() const { return count == 1; }
  std::string name() const;  ///< "chunk-K-of-N", the folder a chunk's outputs go to
};

/// Parses "K/N"; throws Error quoting the text when it is not of that form or K is out of range.
ChunkSpec parseChunkSpec(const std::string& text);

/// Splits the grid's tiles into `count` boxes by recursive bisection along the box's longest axis,
/// each half receiving a share of tiles proportional to its share of chunks. A pure function of the
/// frame and the count, so every job of a chunked run agrees on the split. Throws Error when there
/// are more chunks than tiles.
std::vector<TileBox> splitIntoChunks(const GridFrame& frame, int count);

}  // namespace hexflesh
