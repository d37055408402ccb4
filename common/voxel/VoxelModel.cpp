#include "hexflesh/voxel/VoxelModel.h"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

constexpr int kTileVolume = kTileSize * kTileSize * kTileSize;

/// Tiles of a box of lattice points (voxels, or nodes), numbered in tile order: x-major, z fastest,
/// as tileOrderKey orders them; local offsets within a tile follow OpenVDB's leaf order.
struct TileLattice {
  std::array<std::int32_t, 3> first, count;  ///< first tile and tiles per axis

  std::size_t tiles() const { return std::size_t(count[0]) * count[1] * count[2]; }
  std::size_t tileOf(const std::array<std::int32_t, 3>& p) const {
    return (std::size_t(p[0] / kTileSize - first[0]) * count[1] + std::size_t(p[1] / kTileSize - first[1])) * count[2] +
           std::size_t(p[2] / kTileSize - first[2]);
  }
  static int localOf(const std::array<std::int32_t, 3>& p) {
    return ((p[0] % kTileSize) * kTileSize + p[1] % kTileSize) * kTileSize + p[2] % kTileSize;
  }
  std::array<std::int32_t, 3> point(std::size_t tile, int local) const {
    const std::int32_t ti = first[0] + std::int32_t(tile / (std::size_t(count[1]) * count[2]));
    const std::int32_t tj = first[1] + std::int32_t((tile / count[2]) % count[1]);
    const std::int32_t tk = first[2] + std::int32_t(tile % count[2]);
    return {ti * kTileSize + local / (kTileSize * kTileSize), tj * kTileSize + (local / kTileSize) % kTileSize,
            tk * kTileSize + local % kTileSize};
  }
};

/// Which of a tile's 512 points are in use, with the rank of each among them.
struct TileMask {
  std::uint64_t words[kTileVolume / 64] = {};
  void set(int local) { words[local / 64] |= std::uint64_t{1} << (local % 64); }
  int count() const {
    int total = 0;
    for (std::uint64_t w : words) total += __builtin_popcountll(w);
    return total;
  }
  /// Number of set points before `local`.
  int rank(int local) const {
    int below = 0;
    for (int w = 0; w < local / 64; ++w) below += __builtin_popcountll(words[w]);
    const std::uint64_t partial = local % 64 ? words[local / 64] & ((std::uint64_t{1} << (local % 64)) - 1) : 0;
    return below + __builtin_popcountll(partial);
  }
};

}  // namespace

VoxelModel assembleVoxelModel(const GridFrame& frame, double minInsideFraction,
                              const std::vector<std::string>& volumeNames, const TileBox& box, const TileBox& owned,
                              std::vector<OccupiedVoxels> parts) {
  const std::size_t volumes = volumeNames.size();
  const TileLattice voxelTiles{box.lo, {box.hi[0] - box.lo[0], box.hi[1] - box.lo[1], box.hi[2] - box.lo[2]}};
  std::size_t occupiedCount = 0;
  for (const auto& part : parts) {
    occupiedCount += part.index.size();
    for (const auto& v : part.index)
      for (int a = 0; a < 3; ++a)
        if (v[a] < box.firstVoxel(a) || v[a] >= box.endVoxel(a, frame))
          throw Error(fmt::format("voxel ({}, {}, {}) lies outside the box being assembled", v[0], v[1], v[2]));
  }

  // Tile order by a counting sort over tiles, then by local offset within each tile.
  struct Source {
    std::uint32_t part, row;
  };
  const auto indexOf = [&](Source s) -> const std::array<std::int32_t, 3>& { return parts[s.part].index[s.row]; };
  std::vector<std::size_t> tileStart(voxelTiles.tiles() + 1, 0);
  for (const auto& part : parts)
    for (const auto& v : part.index) ++tileStart[voxelTiles.tileOf(v) + 1];
  for (std::size_t t = 0; t < voxelTiles.tiles(); ++t) tileStart[t + 1] += tileStart[t];
  std::vector<Source> order(occupiedCount);
  {
    std::vector<std::size_t> next(tileStart.begin(), tileStart.end() - 1);
    for (std::uint32_t p = 0; p < parts.size(); ++p)
      for (std::uint32_t row = 0; row < parts[p].index.size(); ++row)
        order[next[voxelTiles.tileOf(parts[p].index[row])]++] = {p, row};
  }
  tbb::parallel_for(std::size_t{0}, voxelTiles.tiles(), [&](std::size_t t) {
    std::sort(order.begin() + tileStart[t], order.begin() + tileStart[t + 1],
              [&](Source a, Source b) { return TileLattice::localOf(indexOf(a)) < TileLattice::localOf(indexOf(b)); });
  });
  for (std::size_t r = 1; r < occupiedCount; ++r)
    if (indexOf(order[r]) == indexOf(order[r - 1])) {
      const auto& v = indexOf(order[r]);
      throw Error(fmt::format("voxel ({}, {}, {}) given twice", v[0], v[1], v[2]));
    }

  VoxelModel model;
  model.frame = frame;
  model.minInsideFraction = minInsideFraction;
  model.volumeNames = volumeNames;
  model.box = box;
  model.owned = owned;
  model.voxels.index.resize(occupiedCount);
  model.voxels.insideSamples.resize(occupiedCount);
  model.voxels.volumeWeights.resize(occupiedCount * volumes);
  model.voxels.element.assign(occupiedCount, -1);
  tbb::parallel_for(std::size_t{0}, occupiedCount, [&](std::size_t rank) {
    const Source source = order[rank];
    const OccupiedVoxels& part = parts[source.part];
    model.voxels.index[rank] = part.index[source.row];
    model.voxels.insideSamples[rank] = part.insideSamples[source.row];
    std::copy_n(part.volumeWeights.begin() + std::size_t(source.row) * volumes, volumes,
                model.voxels.volumeWeights.begin() + rank * volumes);
  });
  parts.clear();
  parts.shrink_to_fit();
  order = {};

  // Elements: occupied voxels with more than the threshold inside; the order stays the tile order.
  const int n = frame.samplesPerAxis;
  const double samplesPerVoxel = double(n) * n * n;
  for (std::size_t row = 0; row < occupiedCount; ++row) {
    if (model.voxels.insideSamples[row] / samplesPerVoxel > minInsideFraction) {
      model.voxels.element[row] = std::int32_t(model.elements.voxel.size());
      model.elements.voxel.push_back(std::int32_t(row));
    }
  }

  // Nodes: the elements' corners, numbered in tile order of the node lattice (one more point per axis).
  TileLattice nodeTiles{box.lo, {}};
  for (int a = 0; a < 3; ++a) nodeTiles.count[a] = box.endVoxel(a, frame) / kTileSize - box.lo[a] + 1;
  std::vector<TileMask> used(nodeTiles.tiles());
  const std::size_t elementCount = model.elements.voxel.size();
  const auto cornerOf = [&](std::size_t e, int c) {
    const auto& v = model.voxels.index[model.elements.voxel[e]];
    return std::array<std::int32_t, 3>{v[0] + kHexCorners[c][0], v[1] + kHexCorners[c][1], v[2] + kHexCorners[c][2]};
  };
  for (std::size_t e = 0; e < elementCount; ++e)
    for (int c = 0; c < 8; ++c) {
      const auto node = cornerOf(e, c);
      used[nodeTiles.tileOf(node)].set(TileLattice::localOf(node));
    }
  std::vector<std::int32_t> firstNode(used.size() + 1, 0);
  for (std::size_t t = 0; t < used.size(); ++t) firstNode[t + 1] = firstNode[t] + used[t].count();
  model.nodeIndex.resize(std::size_t(firstNode.back()));
  tbb::parallel_for(std::size_t{0}, used.size(), [&](std::size_t t) {
    std::int32_t id = firstNode[t];
    for (int local = 0; local < kTileVolume; ++local)
      if (used[t].words[local / 64] >> (local % 64) & 1) model.nodeIndex[id++] = nodeTiles.point(t, local);
  });
  model.elements.nodes.resize(elementCount);
  model.elements.owned.resize(elementCount);
  tbb::parallel_for(std::size_t{0}, elementCount, [&](std::size_t e) {
    for (int c = 0; c < 8; ++c) {
      const auto node = cornerOf(e, c);
      const std::size_t tile = nodeTiles.tileOf(node);
      model.elements.nodes[e][c] = firstNode[tile] + used[tile].rank(TileLattice::localOf(node));
    }
    const auto& v = model.voxels.index[model.elements.voxel[e]];
    model.elements.owned[e] = owned.containsTile(v[0] / kTileSize, v[1] / kTileSize, v[2] / kTileSize) ? 1 : 0;
  });
  return model;
}

VoxelModel mergeVoxelModels(const std::vector<VoxelModel>& chunks) {
  if (chunks.empty()) throw Error("no chunks to merge");
  const VoxelModel& first = chunks.front();
  const auto sameFrame = [](const GridFrame& a, const GridFrame& b) {
    return a.origin == b.origin && a.voxelSize == b.voxelSize && a.voxels == b.voxels &&
           a.samplesPerAxis == b.samplesPerAxis;
  };
  const TileBox whole = wholeGrid(first.frame);
  std::vector<std::uint8_t> covered(static_cast<std::size_t>(whole.tileCount()), 0);
  std::vector<OccupiedVoxels> parts(chunks.size());
  const std::size_t volumes = first.volumeCount();
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    const VoxelModel& chunk = chunks[c];
    if (!sameFrame(chunk.frame, first.frame) || chunk.volumeNames != first.volumeNames ||
        chunk.volumeByWinding != first.volumeByWinding || chunk.minInsideFraction != first.minInsideFraction)
      throw Error(
          fmt::format("chunk {} was made with another grid, volumes, inside tests or threshold than chunk 0", c));
    for (std::int32_t ti = chunk.owned.lo[0]; ti < chunk.owned.hi[0]; ++ti)
      for (std::int32_t tj = chunk.owned.lo[1]; tj < chunk.owned.hi[1]; ++tj)
        for (std::int32_t tk = chunk.owned.lo[2]; tk < chunk.owned.hi[2]; ++tk) {
          std::uint8_t& seen = covered[(std::size_t(ti) * whole.hi[1] + tj) * whole.hi[2] + tk];
          if (seen) throw Error(fmt::format("tile ({}, {}, {}) is owned by two chunks", ti, tj, tk));
          seen = 1;
        }
    OccupiedVoxels& part = parts[c];
    for (std::size_t row = 0; row < chunk.voxels.index.size(); ++row) {
      const auto& v = chunk.voxels.index[row];
      if (!chunk.owned.containsTile(v[0] / kTileSize, v[1] / kTileSize, v[2] / kTileSize)) continue;
      part.index.push_back(v);
      part.insideSamples.push_back(chunk.voxels.insideSamples[row]);
      part.volumeWeights.insert(part.volumeWeights.end(), chunk.voxels.volumeWeights.begin() + row * volumes,
                                chunk.voxels.volumeWeights.begin() + (row + 1) * volumes);
    }
  }
  const auto missing = std::count(covered.begin(), covered.end(), 0);
  if (missing) throw Error(fmt::format("{} tile(s) of the grid are owned by no chunk", missing));
  VoxelModel merged =
      assembleVoxelModel(first.frame, first.minInsideFraction, first.volumeNames, whole, whole, std::move(parts));
  merged.volumeByWinding = first.volumeByWinding;
  return merged;
}

}  // namespace hexflesh
