#pragma once
#include <memory>
#include <string>
#include <vector>

#include "hexflesh/grid/TileBox.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/sampling/VoxeliseVolumes.h"
#include "hexflesh/scene/MeshDefects.h"
#include "hexflesh/scene/RayScene.h"
#include "hexflesh/voxel/VoxelModel.h"
#include "hexflesh/winding/SurfaceWindings.h"

namespace hexflesh {

/// The meshes that bound the model's volumes, loaded and checked, and the volumes in terms of them.
struct VoxeliseInputs {
  std::vector<SurfaceMesh> meshes;        ///< the surfaces that bound some volume, in model.yaml order
  std::vector<MeshDefects> defects;       ///< per mesh; empty where the inside tests were recorded ones
  std::vector<VolumeBounds> volumes;      ///< the model's volumes, surfaces as indices into `meshes`
  std::vector<InsideTest> volumeInside;   ///< per volume: parity or winding, `auto` resolved
  std::vector<std::string> insideReason;  ///< per volume: why it got that test, for the log and the report
  std::vector<bool> meshByWinding;        ///< per mesh: its inside is decided by its winding number
  /// The meshes' ray scene, surface s being meshes[s]: built once, for the defects check and for the
  /// stage's sample lines. It points into `meshes`, which moving the inputs leaves in place.
  std::unique_ptr<RayScene> scene;
  std::vector<const SurfaceMesh*> meshPointers() const;
};

/// Loads (in parallel) every surface that bounds a volume, builds their ray scene, finds each one's
/// defects in it (findMeshDefects) and
/// gives each volume its inside test: `parity` requires its surfaces closed; `auto` takes parity where
/// every surface of the volume is clean and winding numbers otherwise; a surface shared by a winding
/// volume and a `parity` one is refused. Throws Error naming the volume, the surface and its file.
VoxeliseInputs loadVoxeliseInputs(const ModelDescription& model);

/// The same meshes and volumes for a stage that walks voxelise's sample lines again: the inside tests
/// are those voxelise recorded in elements.h5 (`voxelised.volumeByWinding`), so the meshes are loaded
/// (and their ray scene built) but not checked again, and `defects` stays empty. Throws Error if elements.h5's volumes
/// are not the model's.
VoxeliseInputs loadVoxeliseInputs(const ModelDescription& model, const VoxelModel& voxelised);

/// The winding numbers of the meshes that inputs.meshByWinding names (none built where it names none).
SurfaceWindings buildSurfaceWindings(const VoxeliseInputs& inputs);

/// The voxelise stage's cache key: program version, grid parameters, chunk, volumes (names, levels,
/// surfaces) and the content of their mesh files. Materials, muscles and everything the later stages
/// read are left out, so that changing them does not re-run voxelisation.
/// @param[out] meshHashes  if not null, receives each bounding mesh file's content hash
std::string hashVoxeliseInputs(const ModelDescription& model, const ChunkSpec& chunk,
                               std::vector<std::pair<std::filesystem::path, std::string>>* meshHashes = nullptr);

}  // namespace hexflesh
