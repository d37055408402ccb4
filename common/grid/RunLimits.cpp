#include "hexflesh/grid/RunLimits.h"

#include <fmt/core.h>

#include "hexflesh/util/Error.h"

namespace hexflesh {

void requireWithinLimits(const GridFrame& frame, const TileBox& box, const RunLimits& limits) {
  // In double: a runaway grid's counts overflow 64 bits (60,000³ voxels of 64³ samples).
  double voxels = 1;
  for (int a = 0; a < 3; ++a) voxels *= double(box.endVoxel(a, frame) - box.firstVoxel(a));
  const double n = frame.samplesPerAxis, samples = voxels * n * n * n;
  const bool tooManyVoxels = voxels > double(limits.maxVoxels), tooManySamples = samples > double(limits.maxSamples);
  if (!tooManyVoxels && !tooManySamples) return;
  const bool whole = box == wholeGrid(frame);
  throw Error(fmt::format(
      "the grid of {} x {} x {} voxels of {} x {} x {} mm with {}^3 samples each gives this run {}{:.3g} voxels and "
      "{:.3g} samples, more than the limit of {:.3g} {} per run ({}): use larger voxels (grid.voxel_size){}, or "
      "raise the limit with {} if the machine has the memory and time for it",
      frame.voxels[0], frame.voxels[1], frame.voxels[2], frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2],
      frame.samplesPerAxis, whole ? "" : "(its chunk and halo) ", voxels, samples,
      double(tooManyVoxels ? limits.maxVoxels : limits.maxSamples), tooManyVoxels ? "voxels" : "samples",
      tooManyVoxels ? "--max-voxels" : "--max-samples",
      ", fewer samples (grid.samples_per_axis) or split it into chunks (the pipeline's --chunks N, a stage's "
      "--chunk K/N)",
      tooManyVoxels ? "--max-voxels" : "--max-samples"));
}

}  // namespace hexflesh
