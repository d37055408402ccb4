#include "hexflesh/voxel/TileNumbering.h"

#include <fmt/core.h>

#include <algorithm>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

std::array<std::int32_t, 3> nodeTileCounts(const GridFrame& frame) {
  return {frame.nodeTiles(0), frame.nodeTiles(1), frame.nodeTiles(2)};
}

std::size_t linearTile(const std::array<std::int32_t, 3>& tiles, std::int32_t ti, std::int32_t tj, std::int32_t tk) {
  return (std::size_t(ti) * std::size_t(tiles[1]) + std::size_t(tj)) * std::size_t(tiles[2]) + std::size_t(tk);
}

std::array<std::int32_t, 3> tileOf(const std::array<std::int32_t, 3>& index) {
  return {index[0] / kTileSize, index[1] / kTileSize, index[2] / kTileSize};
}

/// Counts the rows of `indices` (in tile order) per tile of `box`, x-major.
std::vector<std::int32_t> countPerTile(const std::vector<std::array<std::int32_t, 3>>& indices, const TileBox& box) {
  const std::array<std::int32_t, 3> extent{box.hi[0] - box.lo[0], box.hi[1] - box.lo[1], box.hi[2] - box.lo[2]};
  std::vector<std::int32_t> counts(std::size_t(std::max<std::int64_t>(box.tileCount(), 0)), 0);
  for (const auto& index : indices) {
    const auto t = tileOf(index);
    if (box.containsTile(t[0], t[1], t[2]))
      ++counts[linearTile(extent, t[0] - box.lo[0], t[1] - box.lo[1], t[2] - box.lo[2])];
  }
  return counts;
}

/// Exclusive prefix sums over the grid's tiles of the runs' counts, each tile taken from the one run
/// that owns it.
std::vector<std::int64_t> tileStarts(const std::array<std::int32_t, 3>& tiles, const std::vector<TileCounts>& runs,
                                     bool nodes) {
  const std::size_t total = std::size_t(tiles[0]) * std::size_t(tiles[1]) * std::size_t(tiles[2]);
  std::vector<std::int64_t> start(total + 1, -1);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const TileBox& box = nodes ? runs[r].nodeTiles : runs[r].elementTiles;
    const std::vector<std::int32_t>& counts = nodes ? runs[r].nodes : runs[r].elements;
    if (std::int64_t(counts.size()) != std::max<std::int64_t>(box.tileCount(), 0))
      throw Error(fmt::format("run {}: {} {} tile counts for a box of {} tiles", r, counts.size(),
                              nodes ? "node" : "element", box.tileCount()));
    std::size_t next = 0;
    for (std::int32_t ti = box.lo[0]; ti < box.hi[0]; ++ti)
      for (std::int32_t tj = box.lo[1]; tj < box.hi[1]; ++tj)
        for (std::int32_t tk = box.lo[2]; tk < box.hi[2]; ++tk) {
          if (ti < 0 || tj < 0 || tk < 0 || ti >= tiles[0] || tj >= tiles[1] || tk >= tiles[2])
            throw Error(fmt::format("run {}: {} tile ({}, {}, {}) lies outside the grid", r, nodes ? "node" : "element",
                                    ti, tj, tk));
          std::int64_t& slot = start[linearTile(tiles, ti, tj, tk)];
          if (slot >= 0)
            throw Error(
                fmt::format("{} tile ({}, {}, {}) is owned by two runs", nodes ? "node" : "element", ti, tj, tk));
          slot = counts[next++];
        }
  }
  std::int64_t sum = 0;
  for (std::size_t t = 0; t < total; ++t) {
    if (start[t] < 0) {
      const std::int32_t tk = std::int32_t(t % std::size_t(tiles[2]));
      const std::int32_t tj = std::int32_t(t / std::size_t(tiles[2]) % std::size_t(tiles[1]));
      const std::int32_t ti = std::int32_t(t / std::size_t(tiles[2]) / std::size_t(tiles[1]));
      throw Error(fmt::format("{} tile ({}, {}, {}) is owned by no run", nodes ? "node" : "element", ti, tj, tk));
    }
    const std::int64_t count = start[t];
    start[t] = sum;
    sum += count;
  }
  start[total] = sum;
  return start;
}

}  // namespace

TileBox ownedNodeTiles(const GridFrame& frame, const TileBox& owned) {
  TileBox box = owned;
  for (int a = 0; a < 3; ++a)
    if (owned.hi[a] >= frame.tiles(a)) box.hi[a] = frame.nodeTiles(a);
  return box;
}

TileCounts countOwnedTiles(const VoxelModel& model) {
  TileCounts counts;
  counts.elementTiles = model.owned;
  counts.nodeTiles = ownedNodeTiles(model.frame, model.owned);
  counts.elements = countPerTile(model.elementIndices(), counts.elementTiles);
  counts.nodes = countPerTile(model.nodeIndex, counts.nodeTiles);
  return counts;
}

TileNumbering::TileNumbering(const GridFrame& frame, const std::vector<TileCounts>& runs)
    : tiles_(frame.tileCounts()),
      nodeTiles_(nodeTileCounts(frame)),
      elementStart_(tileStarts(tiles_, runs, false)),
      nodeStart_(tileStarts(nodeTiles_, runs, true)) {}

std::int64_t TileNumbering::firstElement(std::int32_t ti, std::int32_t tj, std::int32_t tk) const {
  return elementStart_[linearTile(tiles_, ti, tj, tk)];
}

std::int64_t TileNumbering::firstNode(std::int32_t ti, std::int32_t tj, std::int32_t tk) const {
  return nodeStart_[linearTile(nodeTiles_, ti, tj, tk)];
}

std::vector<std::int32_t> TileNumbering::elementIds(const VoxelModel& model) const {
  std::vector<std::int32_t> index;
  index.reserve(model.elements.voxel.size() * 3);
  for (const std::int32_t row : model.elements.voxel)
    for (const std::int32_t v : model.voxels.index[std::size_t(row)]) index.push_back(v);
  return elementIds(index, model.owned);
}

std::vector<std::int32_t> TileNumbering::elementIds(const std::vector<std::int32_t>& index,
                                                    const TileBox& owned) const {
  const std::size_t count = index.size() / 3;
  std::vector<std::int32_t> ids(count, -1);
  std::int64_t next = 0;
  std::size_t tile = std::size_t(-1);
  for (std::size_t e = 0; e < count; ++e) {
    const std::array<std::int32_t, 3> t = tileOf({index[3 * e], index[3 * e + 1], index[3 * e + 2]});
    if (!owned.containsTile(t[0], t[1], t[2])) continue;
    const std::size_t here = linearTile(tiles_, t[0], t[1], t[2]);
    if (here != tile) {
      tile = here;
      next = elementStart_[here];
    }
    if (next >= elementStart_[here + 1])
      throw Error(fmt::format("tile ({}, {}, {}) holds more elements than its count", t[0], t[1], t[2]));
    ids[e] = std::int32_t(next++);
  }
  return ids;
}

std::vector<std::int32_t> TileNumbering::nodeIds(const VoxelModel& model) const {
  const std::size_t count = model.nodeIndex.size();
  std::vector<std::int32_t> ids(count, -1);
  // Nodes are in tile order, so each node tile's nodes are one run of rows; a tile is checked to be
  // complete when the next begins.
  std::int64_t next = 0;
  std::size_t tile = std::size_t(-1);
  std::array<std::int32_t, 3> tileIndex{};
  const auto requireComplete = [&] {
    if (tile != std::size_t(-1) && next != nodeStart_[tile + 1])
      throw Error(fmt::format("node tile ({}, {}, {}) holds {} nodes here, {} by the counts", tileIndex[0],
                              tileIndex[1], tileIndex[2], next - nodeStart_[tile],
                              nodeStart_[tile + 1] - nodeStart_[tile]));
  };
  for (std::size_t n = 0; n < count; ++n) {
    const auto t = tileOf(model.nodeIndex[n]);
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && t[a] >= model.owned.lo[a] && t[a] <= model.owned.hi[a];
    if (!inside) continue;
    const std::size_t here = linearTile(nodeTiles_, t[0], t[1], t[2]);
    if (here != tile) {
      requireComplete();
      tile = here;
      tileIndex = t;
      next = nodeStart_[here];
    }
    if (next >= nodeStart_[here + 1])
      throw Error(fmt::format("node tile ({}, {}, {}) holds more nodes here than its count", t[0], t[1], t[2]));
    ids[n] = std::int32_t(next++);
  }
  requireComplete();
  return ids;
}

}  // namespace hexflesh
