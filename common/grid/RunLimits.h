#pragma once
#include <cstdint>

#include "hexflesh/grid/GridFrame.h"
#include "hexflesh/grid/TileBox.h"

namespace hexflesh {

/// How much one run of a stage may take on (docs/reliability.md): the voxels of the tiles it computes
/// (its chunk and halo, or the whole grid) and their samples. A model whose grid is far finer than
/// meant (voxel_size 0.001 on a 60 mm block: 2e14 voxels) is refused at once, with what to do,
/// instead of growing until the machine's memory runs out. The stages' --max-voxels and --max-samples
/// raise the limits.
struct RunLimits {
  std::int64_t maxVoxels = 200'000'000;
  std::int64_t maxSamples = 20'000'000'000;
};

/// Throws Error naming the grid, the run's box and the limit it exceeds, and how to chunk or coarsen it,
/// unless the tiles `box` of `frame` are within `limits`.
void requireWithinLimits(const GridFrame& frame, const TileBox& box, const RunLimits& limits);

}  // namespace hexflesh
