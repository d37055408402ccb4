#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/model/LayerMaterialSetup.h"
#include "hexflesh/tables/ReadTable.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// materials.h5's format; hexflesh-layers writes it.
inline constexpr TableFormat kMaterialsFormat{"hexflesh-materials", 1, "layers", "materials.h5"};

/// The element types of the paper's Figure 6 that receive the epidermal layer.
enum class EpidermisType : std::uint8_t {
  None = 0,
  Intersected = 1,  ///< type 1: an element that the outer surface intersects
  Adjacent = 3,     ///< type 3: an element, not type 1, face-adjacent to a type-2 voxel (one that the
                    ///< surface intersects but that is not an element)
};

/// Per element materials: weights of every material and the blended parameters.
struct LayerMaterials {
  std::vector<double> weights;                             ///< #E × #M, each row sums to 1
  std::vector<EpidermisType> epidermisType;                ///< #E
  std::vector<double> shearModulus, bulkModulus, density;  ///< #E, weight-blended μ, κ (MPa), ρ (g/mm³)
  std::vector<double> youngsModulus, poissonRatio;         ///< #E, E and ν of the blended μ, κ
};

/// Writes materials.h5 (docs/formats.md): the materials with E, ν, ρ, μ, κ; per element its grid
/// index, owned flag, material weights, blended μ, κ, ρ, E, ν and epidermis type; the layers; the
/// grid frame and the provenance.
void writeLayerMaterials(const std::filesystem::path& path, const VoxelModel& model, const LayerMaterialSetup& setup,
                         const LayerMaterials& materials, const Provenance& provenance);

/// materials.h5 as read back: its columns (the materials), its layers, and per element its grid index,
/// owned flag and the LayerMaterials row. E elements, M materials, L layers.
struct MaterialsTable {
  std::vector<std::string> materialNames;                 ///< M
  std::vector<double> materialShearModulus;               ///< M, μ, MPa
  std::vector<double> materialBulkModulus;                ///< M, κ, MPa
  std::vector<double> materialDensity;                    ///< M, ρ, g/mm³
  std::vector<std::string> layerNames;                    ///< L
  std::vector<std::int32_t> layerMaterial;                ///< L, column of the layer's material
  std::string carrierVolume;                              ///< the volume that carries the layers
  std::string epidermisMaterial;                          ///< the epidermis' material, or "" for none
  std::vector<std::array<std::int32_t, 3>> elementIndex;  ///< E, voxel grid indices
  std::vector<std::uint8_t> owned;                        ///< E, 1 if the run owned the element
  LayerMaterials elements;                                ///< E rows (weights E × M)
};

/// Reads a materials.h5 (of the whole grid or of one chunk) and checks its format, that every
/// dataset has its shape and that every layer names a material and every epidermis type is one of
/// Figure 6's. Errors name the file and the dataset.
MaterialsTable readMaterialsTable(const TableFile& file);

/// What a later stage reads of the layers stage: `folder`/materials.h5, made from the inputs whose
/// layers key is `layersKey`, of the grid frame and the elements of `elements`.
MaterialsTable readCurrentMaterials(const std::filesystem::path& folder, const std::string& layersKey,
                                    const VoxelModel& elements);

}  // namespace hexflesh
