#pragma once
#include <filesystem>

#include "hexflesh/LayerMaterials.h"
#include "hexflesh/Provenance.h"

namespace hexflesh {

/// Writes materials.h5 (docs/formats.md): the materials with E, ν, ρ, μ, κ; per element its grid
/// index, owned flag, material weights, blended μ, κ, ρ, E, ν and epidermis type; the layers; the
/// grid frame and the provenance.
void writeLayerMaterials(const std::filesystem::path& path, const VoxelModel& model, const LayerMaterialSetup& setup,
                         const LayerMaterials& materials, const Provenance& provenance);

}  // namespace hexflesh
