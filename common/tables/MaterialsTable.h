#pragma once
#include <filesystem>

#include "hexflesh/model/LayerMaterialSetup.h"
#include "hexflesh/voxel/VoxelModel.h"
#include "hexflesh/hdf5/Provenance.h"

namespace hexflesh {

/// The element types of the paper's Figure 6 that receive the epidermal layer.
enum class EpidermisType : std::uint8_t {
  None = 0,
  Intersected = 1,  ///< type 1: an element that the outer surface intersects
  Adjacent = 3,     ///< type 3: an element, not type 1, face-adjacent to a type-2 voxel (one that the
                    ///< surface intersects but that is not an element)
};

/// Per element materials: weights of every material and the blended parameters.
struct LayerMaterials {
  std::vector<double> weights;               ///< #E × #M, each row sums to 1
  std::vector<EpidermisType> epidermisType;  ///< #E
  std::vector<double> shearModulus, bulkModulus, density;  ///< #E, weight-blended μ, κ (MPa), ρ (g/mm³)
  std::vector<double> youngsModulus, poissonRatio;         ///< #E, E and ν of the blended μ, κ
};

/// Writes materials.h5 (docs/formats.md): the materials with E, ν, ρ, μ, κ; per element its grid
/// index, owned flag, material weights, blended μ, κ, ρ, E, ν and epidermis type; the layers; the
/// grid frame and the provenance.
void writeLayerMaterials(const std::filesystem::path& path, const VoxelModel& model, const LayerMaterialSetup& setup,
                         const LayerMaterials& materials, const Provenance& provenance);

}  // namespace hexflesh
