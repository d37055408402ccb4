#pragma once
// The tables of the earlier stages as hexflesh-assemble reads them (docs/formats.md), each checked to
// exist, to be of its format, to carry the grid frame of elements.h5 and to have been made from the
// current inputs (its `input_hash` root attribute equals the stage key recomputed from model.yaml).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// Opens `folder`/`name` for reading after checking that it exists, that its root attribute `format`
/// is `format` and that its `input_hash` is `key`. Errors name the file and tell the user to run
/// hexflesh-`stage` (again).
TableFile openCurrentTable(const std::filesystem::path& folder, const std::string& name, const std::string& format,
                           const std::string& stage, const std::string& key);

/// Throws Error naming `file` unless its `/grid` frame is `frame` exactly.
void requireSameFrame(const TableFile& file, const GridFrame& frame);

/// materials.h5 of the layers stage. E elements, M materials, L layers.
struct MaterialTable {
  std::vector<std::string> names;                               ///< M
  std::vector<double> shearModulus;                             ///< M, μ, MPa
  std::vector<double> bulkModulus;                              ///< M, κ, MPa
  std::vector<double> density;                                  ///< M, ρ, g/mm³
  std::vector<std::string> layerNames;                          ///< L
  std::vector<std::int32_t> layerMaterial;                      ///< L, column of the layer's material
  std::vector<double> weights;                                  ///< E × M, rows sum to 1
  std::vector<double> elementMu, elementKappa, elementDensity;  ///< E, blended
  std::vector<std::uint8_t> epidermisType;                      ///< E
};

/// Reads materials.h5; its elements must be those of `elements` (same count and grid indices).
MaterialTable readCurrentMaterials(const std::filesystem::path& folder, const std::string& layersKey,
                                   const VoxelModel& elements);

/// fibres.h5 of the fibres stage: per muscle the elements it owns part of.
struct FibreTable {
  struct Muscle {
    std::string name;
    double maxActiveStress = 0;                    ///< MPa
    std::vector<std::int32_t> element;             ///< K, ascending
    std::vector<double> weight;                    ///< K
    std::vector<std::array<double, 3>> direction;  ///< K, unit or zero (source 2)
    std::vector<std::uint8_t> source;              ///< K, 0/1 direction found, 2 none
  };
  std::vector<Muscle> muscles;
};

/// Reads fibres.h5; element ids must lie within `elements` and match its grid indices.
FibreTable readCurrentFibres(const std::filesystem::path& folder, const std::string& fibresKey,
                             const VoxelModel& elements);

/// boundary.h5 of the boundary stage. N nodes, R restricting surfaces, G rigid regions.
struct BoundaryTable {
  std::vector<std::string> restrictionNames;  ///< R
  std::vector<std::uint8_t> restrictionKind;  ///< R, 1 rigid, 2 sliding
  std::vector<std::string> rigidRegionNames;  ///< G
  std::vector<std::uint8_t> nodeKind;         ///< N, 0 free, 1 rigid, 2 sliding
  std::vector<std::int32_t> nodeRestriction;  ///< N, index into restrictionNames or −1
  std::vector<std::int32_t> nodeRigidRegion;  ///< N, index into rigidRegionNames or −1
  std::vector<double> signedDistance;         ///< N, mm (sliding nodes)
};

/// Reads boundary.h5; its nodes must be those of `elements` (same count and grid indices).
BoundaryTable readCurrentBoundary(const std::filesystem::path& folder, const std::string& boundaryKey,
                                  const VoxelModel& elements);

}  // namespace hexflesh
