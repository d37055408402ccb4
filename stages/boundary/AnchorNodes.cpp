#include "hexflesh/boundary/AnchorNodes.h"

#include <tbb/parallel_for.h>

#include "hexflesh/boundary/NodeNormals.h"

namespace hexflesh {

bool boxRegionHolds(const RigidRegionSpec& region, const Eigen::Vector3d& p) {
  bool inside = true;
  for (int a = 0; a < 3; ++a) inside = inside && p[a] >= region.boxMin[a] && p[a] <= region.boxMax[a];
  return region.shape == RigidRegionSpec::Shape::OutsideBox ? !inside : inside;
}

namespace {

/// The exposed face area at a node whose corners all lie in `region`, a quarter of each face.
double anchoredArea(const GridFrame& frame, const std::array<std::int32_t, 3>& node, std::uint8_t around,
                    const RigidRegionSpec& region) {
  const auto position = [&](std::int32_t i, std::int32_t j, std::int32_t k) {
    return Eigen::Vector3d(frame.planeCoordinate(0, i), frame.planeCoordinate(1, j), frame.planeCoordinate(2, k));
  };
  double area = 0;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    // The voxels on the two sides of the plane through the node across axis a, in each of the
    // plane's four quadrants (sb, sc): bit (dx · 4 + dy · 2 + dz) of `around`, d = 1 on the high side.
    for (int sb = 0; sb < 2; ++sb)
      for (int sc = 0; sc < 2; ++sc) {
        int low[3] = {0, 0, 0};
        low[b] = sb;
        low[c] = sc;
        int high[3] = {low[0], low[1], low[2]};
        high[a] = 1;
        const bool lowElement = around >> (low[0] * 4 + low[1] * 2 + low[2]) & 1;
        const bool highElement = around >> (high[0] * 4 + high[1] * 2 + high[2]) & 1;
        if (lowElement == highElement) continue;
        bool held = true;
        for (int db = 0; db < 2 && held; ++db)
          for (int dc = 0; dc < 2 && held; ++dc) {
            std::array<std::int32_t, 3> corner = node;
            corner[b] += db * (sb ? 1 : -1);
            corner[c] += dc * (sc ? 1 : -1);
            held = boxRegionHolds(region, position(corner[0], corner[1], corner[2]));
          }
        if (held) area += frame.voxelSize[b] * frame.voxelSize[c] / 4;
      }
  }
  return area;
}

}  // namespace

std::vector<AnchorCounts> anchorNodes(const VoxelModel& model, const BoundarySpec& spec, BoundaryNodes& nodes) {
  const std::size_t count = model.nodeIndex.size();
  nodes.anchor.assign(count, -1);
  nodes.anchorStiffness.assign(count, 0.0);
  std::vector<AnchorCounts> counts(spec.elasticAnchors.size());
  if (spec.elasticAnchors.empty()) return counts;
  std::vector<double> area(count, 0.0);
  const ElementLattice lattice(model);
  tbb::parallel_for(std::size_t{0}, count, [&](std::size_t n) {
    if (!nodes.owned[n] || nodes.kind[n] == NodeKind::Rigid) return;
    const std::uint8_t around = lattice.aroundNode(model.nodeIndex[n]);
    if (!isOutermost(around)) return;
    for (std::size_t a = 0; a < spec.elasticAnchors.size(); ++a) {
      const double held = anchoredArea(model.frame, model.nodeIndex[n], around, spec.elasticAnchors[a].region);
      if (held == 0) continue;
      nodes.anchor[n] = std::int32_t(a);
      nodes.anchorStiffness[n] = spec.elasticAnchors[a].stiffness * held;
      area[n] = held;
      return;
    }
  });
  // Summed in node order, so the report does not depend on the threads.
  for (std::size_t n = 0; n < count; ++n)
    if (nodes.anchor[n] >= 0) {
      AnchorCounts& c = counts[std::size_t(nodes.anchor[n])];
      ++c.nodes;
      c.area += area[n];
      c.stiffness += nodes.anchorStiffness[n];
    }
  return counts;
}

}  // namespace hexflesh
