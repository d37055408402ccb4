#pragma once
#include <cstdint>
#include <filesystem>
#include <vector>

#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/hdf5/Provenance.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// How the solver treats a node (boundary.h5 `/nodes/kind`).
enum class NodeKind : std::uint8_t { Free = 0, Rigid = 1, Sliding = 2 };

/// Per node of a voxel model (rows in its node order): what holds it.
struct BoundaryNodes {
  std::vector<std::uint8_t> owned;          ///< #N 1 if the node belongs to an owned element
  std::vector<NodeKind> kind;               ///< #N
  std::vector<std::int32_t> restriction;    ///< #N the restricting surface (index into boundary.surfaces), or −1
  std::vector<std::int32_t> rigidRegion;    ///< #N the rigid region (index into boundary.rigid_regions), or −1
  std::vector<double> signedDistance;       ///< #N for sliding nodes, mm, else 0
};


/// Writes the boundary stage's table, boundary.h5 (layout in docs/formats.md): the grid frame, the
/// restricting surfaces (name, kind, placement) and rigid regions (name) of `spec`, and per node of
/// `model` its grid index, owned flag, kind, restricting surface, rigid region and signed distance.
void writeBoundaryNodes(const std::filesystem::path& path, const VoxelModel& model, const BoundarySpec& spec,
                        const BoundaryNodes& nodes, const Provenance& provenance);

}  // namespace hexflesh
