#include "hexflesh/grid/TileBox.h"

#include <fmt/core.h>

#include <algorithm>
#include <regex>

#include "hexflesh/util/Error.h"

namespace hexflesh {

TileBox TileBox::grown(std::int32_t halo, const GridFrame& frame) const {
  TileBox box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = std::max(0, lo[a] - halo);
    box.hi[a] = std::min(frame.tiles(a), hi[a] + halo);
  }
  return box;
}

TileBox wholeGrid(const GridFrame& frame) { return {{0, 0, 0}, {frame.tiles(0), frame.tiles(1), frame.tiles(2)}}; }

std::string ChunkSpec::name() const { return fmt::format("chunk-{}-of-{}", index, count); }

ChunkSpec parseChunkSpec(const std::string& text) {
  static const std::regex pattern(R"(^\s*(\d+)\s*/\s*(\d+)\s*$)");
  std::smatch match;
  if (!std::regex_match(text, match, pattern))
    throw Error(fmt::format("--chunk '{}': expected K/N, chunk K (counted from 0) of N", text));
  ChunkSpec spec;
  try {
    spec.index = std::stoi(match[1]);
    spec.count = std::stoi(match[2]);
  } catch (const std::out_of_range&) {
    throw Error(fmt::format("--chunk '{}': number too large", text));
  }
  if (spec.count < 1 || spec.index >= spec.count) throw Error(fmt::format("--chunk '{}': need 0 <= K < N", text));
  return spec;
}

namespace {
/// Appends `count` boxes that split `box` to `out`: the box is halved along its longest axis and the
/// chunks shared between the halves in proportion to their tiles. Needs count ≤ box.tileCount().
void bisect(const TileBox& box, int count, std::vector<TileBox>& out) {
  if (count == 1) {
    out.push_back(box);
    return;
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (box.hi[a] - box.lo[a] > box.hi[axis] - box.lo[axis]) axis = a;
  TileBox low = box, high = box;
  low.hi[axis] = high.lo[axis] = box.lo[axis] + (box.hi[axis] - box.lo[axis]) / 2;
  const std::int64_t lowTiles = low.tileCount(), highTiles = high.tileCount();
  const std::int64_t proportional = (std::int64_t(count) * lowTiles + box.tileCount() / 2) / box.tileCount();
  const int lowCount = static_cast<int>(std::clamp<std::int64_t>(
      proportional, std::max<std::int64_t>(1, count - highTiles), std::min<std::int64_t>(count - 1, lowTiles)));
  bisect(low, lowCount, out);
  bisect(high, count - lowCount, out);
}
}  // namespace

std::vector<TileBox> splitIntoChunks(const GridFrame& frame, int count) {
  const TileBox all = wholeGrid(frame);
  if (count < 1) throw Error(fmt::format("chunk count must be at least 1, got {}", count));
  if (count > all.tileCount())
    throw Error(
        fmt::format("cannot split the grid of {} x {} x {} tiles ({} tiles of {}^3 voxels) into {} chunks: "
                    "more chunks than tiles",
                    all.hi[0], all.hi[1], all.hi[2], all.tileCount(), kTileSize, count));
  std::vector<TileBox> boxes;
  bisect(all, count, boxes);
  return boxes;
}

}  // namespace hexflesh
