#pragma once
#include <cstdint>
#include <vector>

#include "hexflesh/boundary/AnchorNodes.h"
#include "hexflesh/boundary/SurfaceProximity.h"
#include "hexflesh/inputs/BoundaryInputs.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/tables/BoundaryTable.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {

/// Counts of one restricting surface, over owned nodes.
struct RestrictionCounts {
  std::int64_t candidates = 0;           ///< external: outermost nodes tested; internal: nodes of intersected elements
  std::int64_t intersectedElements = 0;  ///< internal: elements the surface intersects
  std::int64_t boxHits = 0;              ///< external: candidates whose box the surface meets
  std::int64_t angleRejections = 0;      ///< external: box hits at or over the angle threshold
  std::int64_t facingAlong = 0;          ///< external: box hits whose node normal lies under the threshold from the
                                 ///< surface normal itself (not reversed): the surface faces away from the tissue
  std::int64_t zeroNormals = 0;  ///< external: box hits of nodes whose normal vanishes (no angle test)
  std::int64_t behind = 0;       ///< internal: candidates behind the surface
  std::int64_t claimed = 0;      ///< nodes that pass the surface's test
  std::int64_t restricted = 0;   ///< nodes it restricts after precedence
  double largestDistance = 0;    ///< largest |signed distance| of the nodes it restricts, mm
};

/// Counts of one rigid region, over owned nodes.
struct RegionCounts {
  std::int64_t claimed = 0;  ///< nodes inside the region
  std::int64_t held = 0;     ///< nodes it holds after precedence (an earlier region comes first)
};

struct BoundaryStatistics {
  std::vector<RestrictionCounts> restrictions;  ///< #R
  std::vector<RegionCounts> regions;            ///< #G
  std::vector<AnchorCounts> anchors;            ///< #A
  std::int64_t ownedNodes = 0, outermostNodes = 0, freeNodes = 0, rigidNodes = 0, slidingNodes = 0;
};

/// Rigid and sliding nodes from restricting surfaces and rigid regions (paper section 4.4, Figure 8).
///
/// Each owned node is tested against every restriction of `spec`, in file order:
/// - external: an outermost node (isOutermost) whose box node ± voxelSize the surface meets
///   (SurfaceProximity::overlapsBox, exact) is claimed if the angle between its outward normal
///   (nodeNormal) and the reversed surface normal at its closest surface point is under
///   max_angle; a node whose normal vanishes is claimed on the box test alone;
/// - internal: a node of an element the surface intersects (intersectedVoxels) is claimed if it
///   lies in front of the surface: (node − closest point) · normal ≥ 0.
/// Rigid regions claim the nodes inside a box (boundary included), strictly outside a box, or
/// inside a closed surface (odd count of crossings of the line from the node along +x, by
/// RayScene from the grid's x origin, so that chunks see the same crossings).
/// A node takes, in order: the first rigid region, the first rigid surface, the first sliding
/// surface that claims it (docs/formats.md). A sliding node records its signed distance to its
/// surface (SurfaceProximity::closestPoint). Nodes not owned stay free. Then the elastic anchors
/// hold the outermost free and sliding nodes of their regions (anchorNodes).
///
/// Every per-node result is a pure function of the inputs and the node's global index (the eight
/// voxels around an owned node lie inside a chunk's box), so any thread count and any chunking give
/// the same bits for owned nodes.
/// @param[in] model      the voxelise stage's output, with nodes
/// @param[in] spec       the model's boundary: section
/// @param[in] inputs     loadBoundaryInputs of the same model
/// @param[in] proximity  #R, a SurfaceProximity of each inputs.restrictions mesh
/// @param[out] stats     counts, if not null
BoundaryNodes restrictNodes(const VoxelModel& model, const BoundarySpec& spec, const BoundaryInputs& inputs,
                            const std::vector<const SurfaceProximity*>& proximity, BoundaryStatistics* stats = nullptr);

}  // namespace hexflesh
