#include "hexflesh/boundary/RestrictNodes.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

#include "hexflesh/boundary/AnchorNodes.h"
#include "hexflesh/boundary/NodeNormals.h"
#include "hexflesh/sampling/IntersectedVoxels.h"
#include "hexflesh/scene/RayScene.h"
#include "hexflesh/voxel/TileNumbering.h"
#include "hexflesh/winding/WindingNumberTree.h"

namespace hexflesh {
namespace {

Eigen::Vector3d nodePosition(const GridFrame& frame, const std::array<std::int32_t, 3>& node) {
  return {frame.planeCoordinate(0, node[0]), frame.planeCoordinate(1, node[1]), frame.planeCoordinate(2, node[2])};
}

/// The nodes of the owned elements, and those of the owned node tiles: a chunk's model part holds the
/// latter (assemble --chunk), whose elements around may all lie in the halo. The box holds every element
/// around either kind, so their rows are what the unchunked run computes.
std::vector<std::uint8_t> ownedNodes(const VoxelModel& model) {
  std::vector<std::uint8_t> owned(model.nodeIndex.size(), 0);
  for (std::size_t e = 0; e < model.elements.nodes.size(); ++e)
    if (model.elements.owned[e])
      for (const std::int32_t n : model.elements.nodes[e]) owned[std::size_t(n)] = 1;
  const TileBox nodeTiles = ownedNodeTiles(model.frame, model.owned);
  for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
    const auto& v = model.nodeIndex[n];
    if (nodeTiles.containsTile(v[0] / kTileSize, v[1] / kTileSize, v[2] / kTileSize)) owned[n] = 1;
  }
  return owned;
}

/// Nodes of the elements an internal surface intersects: the intersected voxels and the elements
/// are both in tile order, so one merge finds the elements among them.
std::vector<std::uint8_t> nodesOfIntersectedElements(const VoxelModel& model, const SurfaceMesh& surface,
                                                     std::int64_t& elements) {
  const std::array<std::int32_t, 3> tiles = model.frame.tileCounts();
  const auto key = [&](const std::array<std::int32_t, 3>& v) { return tileOrderKey(tiles, v[0], v[1], v[2]); };
  const auto intersected = intersectedVoxels(surface, model.frame, model.box);
  std::vector<std::uint8_t> marked(model.nodeIndex.size(), 0);
  elements = 0;
  std::size_t next = 0;
  for (std::size_t e = 0; e < model.elements.voxel.size() && next < intersected.size(); ++e) {
    const std::uint64_t element = key(model.voxels.index[std::size_t(model.elements.voxel[e])]);
    while (next < intersected.size() && key(intersected[next]) < element) ++next;
    if (next == intersected.size() || key(intersected[next]) != element) continue;
    ++elements;
    for (const std::int32_t n : model.elements.nodes[e]) marked[std::size_t(n)] = 1;
  }
  return marked;
}

/// For each rigid region given by a surface, which nodes lie inside it. By parity: nodes on one grid
/// row (j, k) share the line along +x from the row's node i = 0, and a node is inside if the line
/// crosses the surface an odd number of times beyond it. By winding numbers: a node is inside where
/// the surface's winding number there is at least ½, node by node.
std::vector<std::vector<std::uint8_t>> nodesInsideRegionSurfaces(const VoxelModel& model, const BoundarySpec& spec,
                                                                 const BoundaryInputs& inputs,
                                                                 const std::vector<std::uint8_t>& owned) {
  std::vector<std::vector<std::uint8_t>> inside(spec.rigidRegions.size());
  std::vector<const SurfaceMesh*> meshes;
  std::vector<std::size_t> regionOf;
  for (std::size_t g = 0; g < spec.rigidRegions.size(); ++g) {
    if (spec.rigidRegions[g].shape != RigidRegionSpec::Shape::InsideSurface) continue;
    inside[g].assign(model.nodeIndex.size(), 0);
    if (g < inputs.regionByWinding.size() && inputs.regionByWinding[g]) {
      const WindingNumberTree winding(inputs.regions[g]);
      tbb::parallel_for(std::size_t{0}, owned.size(), [&](std::size_t n) {
        if (owned[n]) inside[g][n] = winding(nodePosition(model.frame, model.nodeIndex[n])) >= 0.5;
      });
      continue;
    }
    meshes.push_back(&inputs.regions[g]);
    regionOf.push_back(g);
  }
  if (meshes.empty()) return inside;
  const RayScene scene(meshes);
  std::vector<std::uint32_t> order;
  for (std::size_t n = 0; n < owned.size(); ++n)
    if (owned[n]) order.push_back(std::uint32_t(n));
  const auto row = [&](std::uint32_t n) {
    const auto& p = model.nodeIndex[n];
    return std::make_tuple(p[1], p[2], p[0]);
  };
  tbb::parallel_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return row(a) < row(b); });
  std::vector<std::size_t> rowStart;
  for (std::size_t r = 0; r < order.size(); ++r)
    if (r == 0 || std::get<0>(row(order[r])) != std::get<0>(row(order[r - 1])) ||
        std::get<1>(row(order[r])) != std::get<1>(row(order[r - 1])))
      rowStart.push_back(r);
  rowStart.push_back(order.size());
  const GridFrame& frame = model.frame;
  tbb::parallel_for(std::size_t{0}, rowStart.size() - 1, [&](std::size_t r) {
    thread_local std::vector<Crossing> crossings;
    const auto& first = model.nodeIndex[order[rowStart[r]]];
    scene.crossings({frame.origin[0], frame.planeCoordinate(1, first[1]), frame.planeCoordinate(2, first[2])}, 0,
                    crossings);
    for (std::size_t s = 0; s < meshes.size(); ++s)
      for (std::size_t m = rowStart[r]; m < rowStart[r + 1]; ++m) {
        const std::uint32_t n = order[m];
        const double t = double(model.nodeIndex[n][0]) * frame.voxelSize[0];
        std::size_t beyond = 0;
        for (const Crossing& c : crossings) beyond += c.surface == std::int32_t(s) && c.t > t;
        inside[regionOf[s]][n] = beyond % 2;
      }
  });
  return inside;
}

bool insideRegion(const RigidRegionSpec& region, const Eigen::Vector3d& p,
                  const std::vector<std::uint8_t>& insideSurface, std::size_t node) {
  switch (region.shape) {
    case RigidRegionSpec::Shape::InsideBox:
    case RigidRegionSpec::Shape::OutsideBox:
      return boxRegionHolds(region, p);
    case RigidRegionSpec::Shape::InsideSurface:
      return insideSurface[node] != 0;
  }
  return false;
}

// A node that a restriction may claim, with what the tests need of it.
struct CandidateNode {
  std::size_t index;
  Eigen::Vector3d position;
  Eigen::Vector3d normal;  ///< outward, from the elements around it (zero where they do not say)
  bool outermost;
  Eigen::Vector3d halfBox;  ///< the node's box, half of it in each direction
  double reach;             ///< how far its box or an element it belongs to reaches
};

// Whether `restriction` claims the node; counts in `c` why it does not; `closest` is the point of the
// restriction's surface found for it. An external restriction claims outermost nodes whose box the
// surface meets and whose normal faces it within the restriction's angle; an internal one claims the
// nodes of the elements its surface intersects that lie in front of it.
bool restrictionClaims(const RestrictionSpec& restriction, const SurfaceProximity& proximity,
                       const std::vector<std::uint8_t>& intersected, double cosine, const CandidateNode& node,
                       RestrictionCounts& c, SurfacePoint& closest) {
  if (restriction.placement == RestrictionPlacement::External) {
    if (!node.outermost) return false;
    ++c.candidates;
    if (!proximity.overlapsBox(node.position, node.halfBox) ||
        !proximity.closestPoint(node.position, node.reach, closest))
      return false;
    ++c.boxHits;
    const double length = node.normal.norm();
    if (length == 0) {
      ++c.zeroNormals;
      return true;
    }
    const double along = node.normal.dot(closest.normal);
    c.facingAlong += along > cosine * length;
    if (!(-along > cosine * length)) {
      ++c.angleRejections;
      return false;
    }
    return true;
  }
  if (!intersected[node.index]) return false;
  ++c.candidates;
  if (!proximity.closestPoint(node.position, node.reach, closest) || closest.signedDistance < 0) {
    ++c.behind;
    return false;
  }
  return true;
}

// One thread's counts of the restriction pass.
struct ThreadCounts {
  std::vector<RestrictionCounts> restrictions;
  std::vector<RegionCounts> regions;
  std::int64_t owned = 0, outermost = 0;
};

void addThreadCounts(const ThreadCounts& local, BoundaryStatistics& counts) {
  counts.ownedNodes += local.owned;
  counts.outermostNodes += local.outermost;
  for (std::size_t r = 0; r < local.restrictions.size(); ++r) {
    RestrictionCounts& c = counts.restrictions[r];
    const RestrictionCounts& l = local.restrictions[r];
    c.candidates += l.candidates;
    c.boxHits += l.boxHits;
    c.angleRejections += l.angleRejections;
    c.facingAlong += l.facingAlong;
    c.zeroNormals += l.zeroNormals;
    c.behind += l.behind;
    c.claimed += l.claimed;
  }
  for (std::size_t g = 0; g < local.regions.size(); ++g) counts.regions[g].claimed += local.regions[g].claimed;
}

// The counts of what the nodes became, from the finished table.
void countNodeKinds(const BoundaryNodes& out, BoundaryStatistics& counts) {
  for (std::size_t n = 0; n < out.kind.size(); ++n) {
    if (!out.owned[n]) continue;
    counts.freeNodes += out.kind[n] == NodeKind::Free;
    counts.rigidNodes += out.kind[n] == NodeKind::Rigid;
    counts.slidingNodes += out.kind[n] == NodeKind::Sliding;
    if (out.rigidRegion[n] >= 0) ++counts.regions[std::size_t(out.rigidRegion[n])].held;
    if (out.restriction[n] >= 0) {
      RestrictionCounts& c = counts.restrictions[std::size_t(out.restriction[n])];
      ++c.restricted;
      c.largestDistance = std::max(c.largestDistance, std::abs(out.signedDistance[n]));
    }
  }
}

}  // namespace

BoundaryNodes restrictNodes(const VoxelModel& model, const BoundarySpec& spec, const BoundaryInputs& inputs,
                            const std::vector<const SurfaceProximity*>& proximity, BoundaryStatistics* stats) {
  const std::size_t nodes = model.nodeIndex.size(), restrictions = spec.restrictions.size();
  const std::size_t regions = spec.rigidRegions.size();
  BoundaryNodes out;
  out.owned = ownedNodes(model);
  out.kind.assign(nodes, NodeKind::Free);
  out.restriction.assign(nodes, -1);
  out.rigidRegion.assign(nodes, -1);
  out.signedDistance.assign(nodes, 0.0);

  BoundaryStatistics counts;
  counts.restrictions.resize(restrictions);
  counts.regions.resize(regions);
  std::vector<std::vector<std::uint8_t>> intersected(restrictions);
  for (std::size_t r = 0; r < restrictions; ++r)
    if (spec.restrictions[r].placement == RestrictionPlacement::Internal)
      intersected[r] =
          nodesOfIntersectedElements(model, inputs.restrictions[r], counts.restrictions[r].intersectedElements);
  const auto insideSurface = nodesInsideRegionSurfaces(model, spec, inputs, out.owned);
  const ElementLattice lattice(model);

  const GridFrame& frame = model.frame;
  const Eigen::Vector3d halfBox(frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]);
  // The surface meets a node's box, or an element the node belongs to, within the box's
  // half-diagonal (which is also the element's diagonal); the slack covers rounding of that bound.
  const double reach = halfBox.norm() * (1 + 1e-9);
  std::vector<double> cosine(restrictions);
  for (std::size_t r = 0; r < restrictions; ++r)
    cosine[r] = std::cos(spec.restrictions[r].maxAngleDegrees * M_PI / 180.0);

  tbb::enumerable_thread_specific<ThreadCounts> locals([&] {
    return ThreadCounts{std::vector<RestrictionCounts>(restrictions), std::vector<RegionCounts>(regions), 0, 0};
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nodes, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    ThreadCounts& local = locals.local();
    for (std::size_t n = range.begin(); n != range.end(); ++n) {
      if (!out.owned[n]) continue;
      ++local.owned;
      const auto& index = model.nodeIndex[n];
      const Eigen::Vector3d p = nodePosition(frame, index);
      for (std::size_t g = 0; g < regions; ++g)
        if (insideRegion(spec.rigidRegions[g], p, insideSurface[g], n)) {
          ++local.regions[g].claimed;
          if (out.rigidRegion[n] < 0) out.rigidRegion[n] = std::int32_t(g);
        }
      const std::uint8_t around = lattice.aroundNode(index);
      const CandidateNode node{n, p, nodeNormal(around, frame.voxelSize), isOutermost(around), halfBox, reach};
      local.outermost += node.outermost;
      std::int32_t firstRigid = -1, firstSliding = -1;
      double slidingDistance = 0;
      for (std::size_t r = 0; r < restrictions; ++r) {
        const RestrictionSpec& restriction = spec.restrictions[r];
        RestrictionCounts& c = local.restrictions[r];
        SurfacePoint closest;
        if (!restrictionClaims(restriction, *proximity[r], intersected[r], cosine[r], node, c, closest)) continue;
        ++c.claimed;
        if (restriction.kind == RestrictionKind::Rigid) {
          if (firstRigid < 0) firstRigid = std::int32_t(r);
        } else if (firstSliding < 0) {
          firstSliding = std::int32_t(r);
          slidingDistance = closest.signedDistance;
        }
      }
      if (out.rigidRegion[n] >= 0) {
        out.kind[n] = NodeKind::Rigid;
      } else if (firstRigid >= 0) {
        out.kind[n] = NodeKind::Rigid;
        out.restriction[n] = firstRigid;
      } else if (firstSliding >= 0) {
        out.kind[n] = NodeKind::Sliding;
        out.restriction[n] = firstSliding;
        out.signedDistance[n] = slidingDistance;
      }
    }
  });
  counts.anchors = anchorNodes(model, spec, out);

  if (!stats) return out;
  for (const ThreadCounts& local : locals) addThreadCounts(local, counts);
  countNodeKinds(out, counts);
  *stats = std::move(counts);
  return out;
}

}  // namespace hexflesh
