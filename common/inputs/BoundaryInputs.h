#pragma once
#include <string>
#include <vector>

#include "hexflesh/grid/TileBox.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/model/ModelDescription.h"

namespace hexflesh {

/// The meshes of a model's `boundary:` section, loaded and checked.
struct BoundaryInputs {
  std::vector<SurfaceMesh> restrictions;  ///< #R, one per boundary.surfaces entry, in model.yaml order (open allowed)
  std::vector<SurfaceMesh> regions;       ///< #G, one per boundary.rigid_regions entry: the surface of a
                                          ///< `surface:` region, an empty mesh for the box shapes
  std::vector<bool> regionByWinding;      ///< #G: the region's inside is decided by winding numbers
};

/// Loads (in parallel) the restricting surfaces and the surfaces of the rigid regions, and gives each
/// surface region its inside test as voxelise gives volumes theirs: `parity` requires the surface
/// closed, `auto` takes parity on a clean surface (findMeshDefects) and winding numbers otherwise.
/// Throws Error naming the model file when it has no `boundary:` section, and the region, the surface,
/// its file and the defect when a mesh cannot be used.
BoundaryInputs loadBoundaryInputs(const ModelDescription& model);

/// The boundary stage's cache key: the voxelise stage's key (hashVoxeliseInputs: the grid, the
/// volumes, their meshes and the chunk), the program version, every restriction (surface, kind,
/// placement, angle threshold) and rigid region (name, shape, box, surface) in file order, and the
/// content of their mesh files. Another stage calls it to check that boundary.h5 is current.
std::string hashBoundaryInputs(const ModelDescription& model, const ChunkSpec& chunk);

}  // namespace hexflesh
