#pragma once
#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/tables/BoundaryTable.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// What one elastic anchor holds, over owned nodes.
struct AnchorCounts {
  std::int64_t nodes = 0;  ///< nodes it holds
  double area = 0;         ///< exposed face area it holds, mm²
  double stiffness = 0;    ///< sum of its springs, N/mm: stiffness × area
};

/// Whether a box region (RigidRegionSpec's InsideBox or OutsideBox) holds point `p`: inside the box,
/// its boundary included, or strictly outside it.
bool boxRegionHolds(const RigidRegionSpec& region, const Eigen::Vector3d& p);

/// The springs of the elastic anchors (docs/model-format.md, "Elastic anchors"): a traction
/// t = −stiffness · u on each exposed element face whose four corners lie in the anchor's region,
/// lumped to the corners, so node n gets the spring
///   k_n = stiffness · Σ (exposed faces at n with all corners in the region) A_face / 4,
/// A_face the face's area. A face is exposed when one of the two voxels beside it is an element and
/// the other is not; both voxels share the node as a corner, so the eight voxels around the node
/// decide it (ElementLattice), which a chunk's halo holds: any chunking gives the same bits. A node
/// takes the first anchor (in file order) whose faces reach it; rigid nodes and nodes not owned take
/// none.
/// @param[in] model      voxel model with nodes
/// @param[in] spec       boundary section; spec.elasticAnchors are read
/// @param[in,out] nodes  restrictNodes' result; its anchor and anchorStiffness are filled (sized #N)
/// @return #A counts, one per anchor
std::vector<AnchorCounts> anchorNodes(const VoxelModel& model, const BoundarySpec& spec, BoundaryNodes& nodes);

}  // namespace hexflesh
