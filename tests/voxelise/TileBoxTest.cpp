#include "hexflesh/grid/TileBox.h"

#include <gtest/gtest.h>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

GridFrame frameOf(int x, int y, int z) {
  GridFrame frame;
  frame.voxels = {x, y, z};
  return frame;
}

TEST(TileBox, ChunksPartitionTheGridExactly) {
  const GridFrame frame = frameOf(120, 120, 9);  // 15 x 15 x 2 tiles
  for (int count : {1, 2, 3, 4, 7, 8, 16, 449, 450}) {
    const auto boxes = splitIntoChunks(frame, count);
    ASSERT_EQ(boxes.size(), std::size_t(count));
    std::vector<int> owners(15 * 15 * 2, 0);
    for (const auto& box : boxes) {
      EXPECT_FALSE(box.empty());
      for (int i = box.lo[0]; i < box.hi[0]; ++i)
        for (int j = box.lo[1]; j < box.hi[1]; ++j)
          for (int k = box.lo[2]; k < box.hi[2]; ++k) ++owners[(i * 15 + j) * 2 + k];
    }
    for (int o : owners) EXPECT_EQ(o, 1) << count << " chunks";
  }
}

TEST(TileBox, MoreChunksThanTilesIsAnError) {
  EXPECT_THROW(splitIntoChunks(frameOf(16, 8, 8), 3), Error);  // 2 tiles
}

TEST(TileBox, ChunkSpecParsesAndRejects) {
  const ChunkSpec spec = parseChunkSpec("2/4");
  EXPECT_EQ(spec.index, 2);
  EXPECT_EQ(spec.count, 4);
  EXPECT_EQ(spec.name(), "chunk-2-of-4");
  EXPECT_THROW(parseChunkSpec("4/4"), Error);
  EXPECT_THROW(parseChunkSpec("a/4"), Error);
  EXPECT_THROW(parseChunkSpec("1"), Error);
}

TEST(TileBox, HaloIsClippedToTheGrid) {
  const GridFrame frame = frameOf(32, 32, 32);
  const TileBox grown = TileBox{{0, 1, 3}, {1, 2, 4}}.grown(1, frame);
  EXPECT_EQ(grown.lo, (std::array<std::int32_t, 3>{0, 0, 2}));
  EXPECT_EQ(grown.hi, (std::array<std::int32_t, 3>{2, 3, 4}));
}

}  // namespace
}  // namespace hexflesh
