#pragma once
#include <string>
#include <vector>

#include "hexflesh/grid/TileBox.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/sampling/VoxeliseVolumes.h"

namespace hexflesh {

/// The meshes that bound the model's volumes, loaded and checked, and the volumes in terms of them.
struct VoxeliseInputs {
  std::vector<SurfaceMesh> meshes;    ///< the surfaces that bound some volume, in model.yaml order
  std::vector<VolumeBounds> volumes;  ///< the model's volumes, surfaces as indices into `meshes`
  std::vector<const SurfaceMesh*> meshPointers() const;
};

/// Loads (in parallel) every surface that bounds a volume and requires it to be closed.
/// Throws Error naming the surface, its file and the defect.
VoxeliseInputs loadVoxeliseInputs(const ModelDescription& model);

/// The voxelise stage's cache key: program version, grid parameters, chunk, volumes (names, levels,
/// surfaces) and the content of their mesh files. Materials, muscles and everything the later stages
/// read are left out, so that changing them does not re-run voxelisation.
/// @param[out] meshHashes  if not null, receives each bounding mesh file's content hash
std::string hashVoxeliseInputs(const ModelDescription& model, const ChunkSpec& chunk,
                               std::vector<std::pair<std::filesystem::path, std::string>>* meshHashes = nullptr);

}  // namespace hexflesh
