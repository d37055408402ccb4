#include "hexflesh/inputs/FibresInputs.h"

#include <fmt/core.h>

#include "hexflesh/Version.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/mesh/AttachmentRegion.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Hash.h"

namespace hexflesh {

std::string hashFibresInputs(const ModelDescription& model, const ChunkSpec& chunk, double tolerance) {
  Hasher hasher;
  hasher.text("fibres").text(kVersion).text(hashVoxeliseInputs(model, chunk)).number(tolerance);
  for (std::size_t v = 0; v < model.volumes.size(); ++v) {
    const VolumeSpec& volume = model.volumes[v];
    if (!volume.muscle) continue;
    const MuscleSpec& muscle = *volume.muscle;
    hasher.text(volume.name).number(muscle.maxActiveStress);
    if (muscle.fibres == MuscleSpec::FibreField::Harmonic) {
      // The field's inputs: the regions as spelt, any surface they name, and the muscle's own surfaces
      // (already in the voxelise key).
      hasher.text("harmonic").text(muscle.origin).text(muscle.insertion);
      for (const std::string* region : {&muscle.origin, &muscle.insertion})
        if (const auto file = attachmentRegionFile(*region)) hasher.text(hashInputFile(*file));
      continue;
    }
    if (muscle.nurbs.empty())
      throw Error(
          fmt::format("{}: volumes[{}].muscle.nurbs: muscle '{}' has no NURBS file; make one with "
                      "hexflesh-fit-muscle, or give it `fibres: harmonic` with an origin and an insertion",
                      model.file.string(), v, volume.name));
    hasher.text(hashInputFile(muscle.nurbs));
  }
  return hasher.hex();
}

}  // namespace hexflesh
