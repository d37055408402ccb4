// TileNumbering: each chunk numbers its rows from the chunks' per-tile counts alone, and gets the ids
// the whole grid's voxel model gives the same voxels and nodes (the reference: assembleVoxelModel over
// the whole grid). Refuses counts that leave a tile uncovered or cover it twice.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "hexflesh/util/Error.h"
#include "hexflesh/voxel/TileNumbering.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {
namespace {

GridFrame frameOf(std::array<std::int32_t, 3> voxels) {
  GridFrame frame;
  frame.voxels = voxels;
  frame.voxelSize = {1, 1, 1};
  frame.samplesPerAxis = 2;
  return frame;
}

/// A blob with holes: voxel (i, j, k) is an element where a fixed pseudo-random draw says so, more
/// often near the centre, so that tiles hold from none to all of their voxels.
std::vector<std::array<std::int32_t, 3>> blob(const GridFrame& frame) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> draw(0, 1);
  std::vector<std::array<std::int32_t, 3>> voxels;
  for (std::int32_t i = 0; i < frame.voxels[0]; ++i)
    for (std::int32_t j = 0; j < frame.voxels[1]; ++j)
      for (std::int32_t k = 0; k < frame.voxels[2]; ++k) {
        const double x = (i + 0.5) / frame.voxels[0] - 0.5, y = (j + 0.5) / frame.voxels[1] - 0.5,
                     z = (k + 0.5) / frame.voxels[2] - 0.5;
        if (draw(random) < 1.2 - 3 * (x * x + y * y + z * z)) voxels.push_back({i, j, k});
      }
  return voxels;
}

VoxelModel modelOf(const GridFrame& frame, const std::vector<std::array<std::int32_t, 3>>& voxels,
                   const TileBox& owned) {
  const TileBox box = owned.grown(1, frame);
  OccupiedVoxels part;
  for (const auto& v : voxels)
    if (box.containsTile(v[0] / kTileSize, v[1] / kTileSize, v[2] / kTileSize)) {
      part.index.push_back(v);
      part.insideSamples.push_back(8);
      part.volumeWeights.push_back(1.0);
    }
  return assembleVoxelModel(frame, 0.5, {"tissue"}, box, owned, {part});
}

std::uint64_t packed(const std::array<std::int32_t, 3>& v) {
  return (std::uint64_t(v[0]) << 42) | (std::uint64_t(v[1]) << 21) | std::uint64_t(v[2]);
}

TEST(TileNumbering, ChunksNumberTheirRowsAsTheWholeGridDoes) {
  // 41 x 24 x 17 voxels: the last tile of every axis is partial, and along z the node lattice has no
  // tile beyond; 40 x 24 x 16 has one beyond on every axis.
  for (const auto voxels : {std::array<std::int32_t, 3>{41, 24, 17}, std::array<std::int32_t, 3>{40, 24, 16}}) {
    const GridFrame frame = frameOf(voxels);
    const auto occupied = blob(frame);
    const VoxelModel whole = modelOf(frame, occupied, wholeGrid(frame));
    std::map<std::uint64_t, std::int32_t> elementOf, nodeOf;
    const auto wholeElements = whole.elementIndices();
    for (std::size_t e = 0; e < wholeElements.size(); ++e) elementOf[packed(wholeElements[e])] = std::int32_t(e);
    for (std::size_t n = 0; n < whole.nodeIndex.size(); ++n) nodeOf[packed(whole.nodeIndex[n])] = std::int32_t(n);

    for (const int count : {1, 2, 5, 7}) {
      std::vector<VoxelModel> chunks;
      std::vector<TileCounts> counts;
      for (const TileBox& owned : splitIntoChunks(frame, count)) {
        chunks.push_back(modelOf(frame, occupied, owned));
        counts.push_back(countOwnedTiles(chunks.back()));
      }
      const TileNumbering numbering(frame, counts);
      EXPECT_EQ(numbering.elementCount(), std::int64_t(wholeElements.size()));
      EXPECT_EQ(numbering.nodeCount(), std::int64_t(whole.nodeIndex.size()));
      std::vector<int> elementClaims(wholeElements.size(), 0), nodeClaims(whole.nodeIndex.size(), 0);
      for (const VoxelModel& chunk : chunks) {
        const auto elementIds = numbering.elementIds(chunk);
        const auto indices = chunk.elementIndices();
        for (std::size_t e = 0; e < indices.size(); ++e) {
          ASSERT_EQ(elementIds[e] >= 0, chunk.elements.owned[e] != 0);
          if (elementIds[e] < 0) continue;
          EXPECT_EQ(elementIds[e], elementOf.at(packed(indices[e])));
          ++elementClaims[std::size_t(elementIds[e])];
        }
        const auto nodeIds = numbering.nodeIds(chunk);
        const TileBox ownedNodes = ownedNodeTiles(frame, chunk.owned);
        for (std::size_t n = 0; n < chunk.nodeIndex.size(); ++n) {
          const auto& v = chunk.nodeIndex[n];
          if (nodeIds[n] >= 0) {
            EXPECT_EQ(nodeIds[n], nodeOf.at(packed(v)));
          }
          if (ownedNodes.containsTile(v[0] / kTileSize, v[1] / kTileSize, v[2] / kTileSize)) {
            ASSERT_GE(nodeIds[n], 0);
            ++nodeClaims[std::size_t(nodeIds[n])];
          }
        }
        // Every corner of an owned element has an id, also where it lies in a neighbour's tile.
        for (std::size_t e = 0; e < indices.size(); ++e) {
          if (!chunk.elements.owned[e]) continue;
          for (const std::int32_t corner : chunk.elements.nodes[e]) EXPECT_GE(nodeIds[std::size_t(corner)], 0);
        }
      }
      // Each element and node is owned once over the chunks.
      EXPECT_EQ(std::count(elementClaims.begin(), elementClaims.end(), 1), std::ptrdiff_t(elementClaims.size()));
      EXPECT_EQ(std::count(nodeClaims.begin(), nodeClaims.end(), 1), std::ptrdiff_t(nodeClaims.size()));
    }
  }
}

TEST(TileNumbering, RefusesCountsThatLeaveATileUncoveredOrCoverItTwice) {
  const GridFrame frame = frameOf({24, 16, 16});
  const auto occupied = blob(frame);
  const auto boxes = splitIntoChunks(frame, 2);
  const TileCounts first = countOwnedTiles(modelOf(frame, occupied, boxes[0]));
  const TileCounts second = countOwnedTiles(modelOf(frame, occupied, boxes[1]));
  EXPECT_THROW(TileNumbering(frame, {first}), Error);
  EXPECT_THROW(TileNumbering(frame, {first, second, first}), Error);
  // A chunk whose rows disagree with the counts (made from other inputs) is refused.
  TileCounts wrong = second;
  ++wrong.nodes.front();
  const TileNumbering numbering(frame, {first, wrong});
  EXPECT_THROW(numbering.nodeIds(modelOf(frame, occupied, boxes[1])), Error);
}

}  // namespace
}  // namespace hexflesh
