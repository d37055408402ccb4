#include "hexflesh/inputs/FibresInputs.h"

#include <fmt/core.h>

#include "hexflesh/Version.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Hash.h"

namespace hexflesh {

std::string hashFibresInputs(const ModelDescription& model, const ChunkSpec& chunk, double tolerance) {
  Hasher hasher;
  hasher.text("fibres").text(kVersion).text(hashVoxeliseInputs(model, chunk)).number(tolerance);
  for (std::size_t v = 0; v < model.volumes.size(); ++v) {
    const VolumeSpec& volume = model.volumes[v];
    if (!volume.muscle) continue;
    if (volume.muscle->nurbs.empty())
      throw Error(
          fmt::format("{}: volumes[{}].muscle.nurbs: muscle '{}' has no NURBS surface; make one with "
                      "hexflesh-fit-muscle",
                      model.file.string(), v, volume.name));
    hasher.text(volume.name).number(volume.muscle->maxActiveStress).text(hashFile(volume.muscle->nurbs));
  }
  return hasher.hex();
}

}  // namespace hexflesh
