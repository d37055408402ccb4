#pragma once
#include <filesystem>

#include "hexflesh/ComputeFibres.h"
#include "hexflesh/Provenance.h"

namespace hexflesh {

/// Writes fibres.h5 (docs/formats.md): per muscle, the elements it owns part of with their weight,
/// fibre direction, its source and sample counts, and the element grid indices for merging chunks.
void writeMuscleFibres(const std::filesystem::path& path, const VoxelModel& model,
                       const std::vector<MuscleVolume>& muscles, const std::vector<MuscleFibres>& fibres,
                       const Provenance& provenance);

}  // namespace hexflesh
