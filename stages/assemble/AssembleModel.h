#pragma once
// Gathers the stage tables of one work folder into the simulation model (model.h5, docs/solver.md)
// plus what the viewers need (docs/assemble.md).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hexflesh/grid/TileBox.h"
#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/inputs/FibresInputs.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/solver/SolverModel.h"
#include "hexflesh/tables/ElementsTable.h"

namespace hexflesh {

/// The parameters of assembling.
struct AssembleOptions {
  double fibresTolerance = kDefaultFibresTolerance;  ///< mm, the --tolerance fibres.h5 was made with
  /// Margin around the sliding nodes within which the level set's leaves are kept, in smallest voxel
  /// edges (whole leaves of 8 edges are kept, so the field reaches at least this far). The boundary
  /// stage's band reaches |voxel size| + 4 edges from the surface and its sliding nodes lie within
  /// |voxel size| of it, so up to 4 edges every sample reads an exact distance.
  double slidingMargin = 3;
  std::array<double, 3> gravity{0, 0, -9.81e-3};  ///< mm/ms², the gravity of model.inp's step

  /// Throws Error naming the option that is out of range.
  void check() const;
};

/// The cache keys of the stages a model is made by ("" for a stage the model has no part for: layers
/// without a `layers:` section, fibres without muscles, boundary without a `boundary:` section).
struct StageKeys {
  std::string voxelise, layers, fibres, boundary, bind;
};

/// Recomputes every stage key from model.yaml and the files it names: the whole grid's, or one chunk's
/// (bind, never chunked, keeps its one key).
StageKeys currentStageKeys(const ModelDescription& description, const AssembleOptions& options,
                           const ChunkSpec& chunk = ChunkSpec{});

/// The solver's sliding surfaces are the sliding restrictions that hold some node, in file order:
/// given per restricting surface how many nodes slide on it, the surface index of each (−1 for none).
std::vector<std::int32_t> slidingSurfaceIndices(const std::vector<std::int64_t>& slidingNodes);

/// The assembled model: the solver's model and, for display and export, the per-element material
/// weights and muscle weights it was blended from. E elements, N nodes, M materials, U muscles.
struct AssembledModel {
  solver::SolverModel solver;                                      ///< validated (every optional per-node array filled)
  std::vector<std::array<double, 3>> nodePosition;                 ///< N, mm
  std::vector<std::string> materialNames;                          ///< M
  std::vector<double> materialMu, materialKappa, materialDensity;  ///< M, MPa, MPa, g/mm³
  std::vector<double> materialWeights;                             ///< E × M, rows sum to 1
  std::vector<std::int32_t> dominantMaterial;  ///< E, the column of the largest weight (first of ties)
  std::vector<std::string> layerNames;         ///< layers of the `layers:` section
  std::vector<std::int32_t> layerMaterial;     ///< their material columns
  std::vector<std::uint8_t> epidermisType;     ///< E, 0 none, 1, 3 (docs/model-format.md); 0 without layers
  /// every (element, muscle) pair of fibres.h5 with its weight, by element, muscles ascending within
  /// one; also the pairs the solver leaves passive (no direction); `direction` unused
  std::vector<solver::ElementFibre> musclePairs;
  std::vector<std::int32_t> dominantMuscle;   ///< E, the element's heaviest muscle (first of ties), −1 for none
  std::vector<float> muscleShare;             ///< E, the sum of the element's muscle weights
  std::vector<float> fibreDirection;          ///< E × 3, the direction of the element's heaviest muscle, else 0
  std::vector<std::string> restrictionNames;  ///< boundary.h5's restricting surfaces
  std::vector<std::int32_t> nodeRestriction;  ///< N, the surface restricting each node, or −1
  std::int64_t fibresWithoutDirection = 0;    ///< (element, muscle) pairs left passive: no direction found
  StageKeys keys;
};

/// Reads elements.h5, materials.h5 (or, without a `layers:` section, blends the volumes' materials by
/// the volume weights), fibres.h5 (if a volume is a muscle), boundary.h5 and the sliding surfaces'
/// level sets (with a `boundary:` section; otherwise every node is free) and binding.h5 from `folder`,
/// checks each against its stage key in `keys` (currentStageKeys), and builds the model. Throws Error
/// naming the file and the stage to rerun when a table is missing, malformed or made from other inputs.
AssembledModel assembleModel(const ModelDescription& description, const std::filesystem::path& folder,
                             const AssembleOptions& options, const StageKeys& keys);

/// The visual surfaces bound to the elements: `folder`/binding.h5, made by the inputs of bind key `bindKey`,
/// checked against model.yaml's visual_surfaces, the grid frame and the model's element count. Throws
/// Error naming binding.h5 and telling to run hexflesh-bind again where they disagree.
std::vector<solver::BoundSurface> readBoundSurfaces(const ModelDescription& description,
                                                    const std::filesystem::path& folder, const std::string& bindKey,
                                                    const GridFrame& frame, std::size_t elementCount);

/// Which tables of elements.h5 assembling reads (all, or without the volume weights where materials.h5
/// gives the materials).
VoxelTables assembledVoxelTables(const ModelDescription& description);

/// One chunk's model from its folder's tables (`keys`: the chunk's stage keys), as assembleModel builds
/// the whole one, from the chunk's voxel model `voxels` (read with assembledVoxelTables): every row of
/// the chunk's box, of which its part of the joined model takes the owned ones (extractModelPart). The
/// sliding surfaces are numbered by `slidingSurfaceOfRestriction` (slidingSurfaceIndices of every
/// chunk's counts), so as the whole model numbers them; only those the chunk's nodes slide on get a
/// field. No bindings, and not validated: the joined model is, whole.
AssembledModel assembleChunkModel(const ModelDescription& description, const std::filesystem::path& folder,
                                  const AssembleOptions& options, const StageKeys& keys, const VoxelModel& voxels,
                                  const std::vector<std::int32_t>& slidingSurfaceOfRestriction);

/// Writes model.h5: solver::writeModel's layout (its `inputHash` is model.solver.inputHash), the provenance (`stage`,
/// `program_version`, `input_hash`, `chunk`), each stage key as `<stage>_input_hash`, `parameters` (the options as
/// JSON), and the display datasets under `display/` (docs/solver.md).
void writeAssembledModel(const std::filesystem::path& path, const AssembledModel& model, const Provenance& provenance,
                         const std::string& parametersJson);
/// writeAssembledModel's root attributes besides the solver's: provenance, stage keys, parameters.
void writeModelProvenance(TableFile& file, const StageKeys& stageKeys, const Provenance& provenance,
                          const std::string& parametersJson);
/// writeAssembledModel's datasets under `display/`.
void writeDisplayData(TableFile& file, const AssembledModel& model);

}  // namespace hexflesh
