// Restricted nodes of voxelised blocks and spheres against analytic references: a block on a flat
// skull, a tilted plane beside a side face at thresholds on either side of its tilt, an internal
// attachment plane, a surface that misses, precedence, rigid regions, node normals, elastic
// anchors' springs against the lumped face areas, and the same bits for any thread count and any
// chunking.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <map>

#include "TestMeshes.h"
#include "hexflesh/boundary/NodeNormals.h"
#include "hexflesh/boundary/RestrictNodes.h"
#include "voxelise/VoxeliseHarness.h"

namespace hexflesh {
namespace {

using Eigen::Vector3d;

/// A square of side `side` centred at `centre`, facing `normal` (counter-clockwise seen from there).
SurfaceMesh makeSquare(const Vector3d& centre, const Vector3d& normal, double side, const std::string& name) {
  const Vector3d n = normal.normalized();
  const Vector3d u = (std::abs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY()).cross(n).normalized();
  const Vector3d v = n.cross(u);
  SurfaceMesh mesh;
  mesh.name = name;
  const double h = side / 2;
  mesh.vertices = {centre - h * u - h * v, centre + h * u - h * v, centre + h * u + h * v, centre - h * u + h * v};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

/// Restrictions and rigid regions over in-memory meshes.
struct Boundary {
  BoundarySpec spec;
  BoundaryInputs inputs;
  void restrict(const SurfaceMesh& mesh, RestrictionKind kind, RestrictionPlacement placement, double maxAngle = 90) {
    spec.restrictions.push_back({mesh.name, kind, placement, maxAngle});
    inputs.restrictions.push_back(mesh);
  }
  void region(RigidRegionSpec region, const SurfaceMesh& mesh = {}) {
    spec.rigidRegions.push_back(std::move(region));
    inputs.regions.push_back(mesh);
  }
  BoundaryNodes run(const VoxelModel& model, BoundaryStatistics* stats = nullptr) const {
    std::vector<std::unique_ptr<SurfaceProximity>> proximity;
    std::vector<const SurfaceProximity*> pointers;
    for (const auto& mesh : inputs.restrictions) {
      proximity.push_back(std::make_unique<SurfaceProximity>(mesh));
      pointers.push_back(proximity.back().get());
    }
    return restrictNodes(model, spec, inputs, pointers, stats);
  }
};

Vector3d position(const VoxelModel& model, std::size_t n) {
  const auto& i = model.nodeIndex[n];
  return {model.frame.planeCoordinate(0, i[0]), model.frame.planeCoordinate(1, i[1]),
          model.frame.planeCoordinate(2, i[2])};
}

// The block [0, 10] × [0, 8] × [0, 4] at 0.5 mm: nodes 0 … 20, 0 … 16, 0 … 8.
VoxelModel block(ChunkSpec chunk = {}) {
  return test::voxelise({{test::makeBox({0, 0, 0}, {10, 8, 4}, "tissue"), 0}}, test::cubes(0.5), chunk);
}
constexpr std::int32_t kLast[3] = {20, 16, 8};

/// The block's outward normal at a node from its faces: the sum of the normals of the faces it lies on.
Vector3d blockNormal(const std::array<std::int32_t, 3>& index) {
  Vector3d n = Vector3d::Zero();
  for (int a = 0; a < 3; ++a) n[a] = index[a] == 0 ? -1 : index[a] == kLast[a] ? 1 : 0;
  return n;
}

double angleDegrees(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / M_PI;
}

TEST(RestrictNodes, BlockOnAFlatSkullSlidesExactlyItsBottomNodesAtTheirHeight) {
  const VoxelModel model = block();
  for (const double height : {0.2, 0.45}) {
    Boundary boundary;
    boundary.restrict(test::makeBox({-5, -5, -3}, {15, 13, -height}, "skull"), RestrictionKind::Sliding,
                      RestrictionPlacement::External);
    BoundaryStatistics stats;
    const BoundaryNodes nodes = boundary.run(model, &stats);
    std::size_t bottom = 0;
    for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
      const bool isBottom = model.nodeIndex[n][2] == 0;
      bottom += isBottom;
      ASSERT_EQ(nodes.kind[n], isBottom ? NodeKind::Sliding : NodeKind::Free) << n;
      ASSERT_EQ(nodes.restriction[n], isBottom ? 0 : -1);
      ASSERT_NEAR(nodes.signedDistance[n], isBottom ? height : 0.0, 1e-12);
    }
    EXPECT_EQ(bottom, 21u * 17u);
    EXPECT_EQ(stats.restrictions[0].restricted, std::int64_t(bottom));
    EXPECT_EQ(stats.slidingNodes, std::int64_t(bottom));
    // Outermost nodes: all but the (19 × 15 × 7) inside the block.
    EXPECT_EQ(stats.outermostNodes, 21 * 17 * 9 - 19 * 15 * 7);
    EXPECT_NEAR(stats.restrictions[0].largestDistance, height, 1e-12);
  }
}

TEST(RestrictNodes, NodeNormalsAreTheSumOfTheBlocksFaceNormals) {
  const VoxelModel model = block();
  const ElementLattice lattice(model);
  for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
    const auto& index = model.nodeIndex[n];
    const Vector3d expected = blockNormal(index);
    const std::uint8_t around = lattice.aroundNode(index);
    ASSERT_EQ(isOutermost(around), expected.squaredNorm() > 0);
    const Vector3d normal = nodeNormal(around, model.frame.voxelSize);
    if (expected.squaredNorm() == 0) {
      ASSERT_EQ(normal.squaredNorm(), 0.0);
    } else {
      ASSERT_NEAR((normal.normalized() - expected.normalized()).norm(), 0.0, 1e-12);
    }
  }
  // Cuboid voxels weight each exposed face by its area (2 × 4 mm² across x for 1 × 2 × 4 mm voxels).
  const Vector3d cuboid = nodeNormal(std::uint8_t(0b11110000), {1, 2, 4});  // elements on the high-x side only
  EXPECT_EQ(cuboid, Vector3d(-4 * 8, 0, 0));
}

TEST(RestrictNodes, TiltedPlaneBesideASideFaceRestrictsItsNodesOnlyAboveTheTilt) {
  const VoxelModel model = block();
  const double tilt = 30;
  const double t = tilt * M_PI / 180;
  const Vector3d normal(-std::cos(t), 0, std::sin(t)), point(10.2, 4, 2);  // facing the block, tilted by 30°
  const SurfaceMesh plane = makeSquare(point, normal, 40, "wall");
  for (const double threshold : {25.0, 35.0, 80.0}) {
    Boundary boundary;
    boundary.restrict(plane, RestrictionKind::Rigid, RestrictionPlacement::External, threshold);
    BoundaryStatistics stats;
    const BoundaryNodes nodes = boundary.run(model, &stats);
    std::int64_t faceNodes = 0, expectedHits = 0;
    for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
      const auto& index = model.nodeIndex[n];
      const Vector3d outward = blockNormal(index);
      bool expected = false;
      if (outward.squaredNorm() > 0) {
        // The plane meets the closed box node ± 0.5 iff the box's extent along the normal spans it.
        const double offset = normal.dot(position(model, n) - point);
        const bool hit = std::abs(offset) <= 0.5 * normal.cwiseAbs().sum();
        expectedHits += hit;
        expected = hit && angleDegrees(outward, -normal) < threshold;
      }
      ASSERT_EQ(nodes.kind[n], expected ? NodeKind::Rigid : NodeKind::Free)
          << index[0] << " " << index[1] << " " << index[2];
      const bool sideFace = index[0] == 20 && index[1] > 0 && index[1] < 16 && index[2] > 0 && index[2] < 8;
      faceNodes += sideFace && nodes.kind[n] == NodeKind::Rigid;
    }
    EXPECT_EQ(stats.restrictions[0].boxHits, expectedHits);
    EXPECT_GT(expectedHits, 0);
    if (threshold < tilt) {
      EXPECT_EQ(faceNodes, 0);
    } else {
      EXPECT_GT(faceNodes, 0);
    }
  }
}

TEST(RestrictNodes, InternalPlaneRestrictsTheFrontNodesOfTheElementsItIntersects) {
  const VoxelModel model = block();
  const Vector3d normal = Vector3d(0.3, 0.1, 1).normalized(), point(5, 4, 2.13);  // through no node
  Boundary boundary;
  boundary.restrict(makeSquare(point, normal, 40, "galea"), RestrictionKind::Rigid, RestrictionPlacement::Internal);
  BoundaryStatistics stats;
  const BoundaryNodes nodes = boundary.run(model, &stats);
  // Brute force: an element is intersected when its corners are not all strictly on one side.
  std::vector<bool> ofIntersected(model.nodeIndex.size(), false);
  std::int64_t intersected = 0;
  for (const auto& corners : model.elements.nodes) {
    double low = 1e9, high = -1e9;
    for (const std::int32_t c : corners) {
      const double s = normal.dot(position(model, std::size_t(c)) - point);
      low = std::min(low, s);
      high = std::max(high, s);
    }
    if (low > 0 || high < 0) continue;
    ++intersected;
    for (const std::int32_t c : corners) ofIntersected[std::size_t(c)] = true;
  }
  std::int64_t restricted = 0;
  for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
    const bool expected = ofIntersected[n] && normal.dot(position(model, n) - point) >= 0;
    restricted += expected;
    ASSERT_EQ(nodes.kind[n], expected ? NodeKind::Rigid : NodeKind::Free)
        << model.nodeIndex[n][0] << " " << model.nodeIndex[n][1] << " " << model.nodeIndex[n][2] << " offset "
        << normal.dot(position(model, n) - point);
    ASSERT_EQ(nodes.restriction[n], expected ? 0 : -1);
  }
  EXPECT_EQ(stats.restrictions[0].intersectedElements, intersected);
  EXPECT_EQ(stats.restrictions[0].restricted, restricted);
  EXPECT_GT(restricted, 100);
}

TEST(RestrictNodes, ASurfaceThatMissesTheModelRestrictsNothing) {
  const VoxelModel model = block();
  Boundary boundary;
  boundary.restrict(makeSquare({5, 4, -3}, {0, 0, 1}, 20, "far"), RestrictionKind::Sliding,
                    RestrictionPlacement::External);
  boundary.restrict(makeSquare({5, 4, 9}, {0, 0, 1}, 20, "above"), RestrictionKind::Rigid,
                    RestrictionPlacement::Internal);
  BoundaryStatistics stats;
  const BoundaryNodes nodes = boundary.run(model, &stats);
  for (const NodeKind kind : nodes.kind) ASSERT_EQ(kind, NodeKind::Free);
  EXPECT_EQ(stats.restrictions[0].claimed, 0);
  EXPECT_EQ(stats.restrictions[0].boxHits, 0);
  EXPECT_GT(stats.restrictions[0].candidates, 0);
  EXPECT_EQ(stats.restrictions[1].intersectedElements, 0);
  EXPECT_EQ(stats.freeNodes, std::int64_t(model.nodeIndex.size()));
}

TEST(RestrictNodes, InwardNormalsShowAsNodesFacingAlongTheSurface) {
  const VoxelModel model = block();
  SurfaceMesh skull = test::makeBox({-5, -5, -3}, {15, 13, -0.2}, "skull");
  for (auto& t : skull.triangles) std::swap(t[1], t[2]);
  Boundary boundary;
  boundary.restrict(skull, RestrictionKind::Sliding, RestrictionPlacement::External);
  BoundaryStatistics stats;
  const BoundaryNodes nodes = boundary.run(model, &stats);
  EXPECT_LT(SurfaceProximity(skull).signedVolume(), 0);
  EXPECT_EQ(stats.restrictions[0].boxHits, 21 * 17);
  EXPECT_EQ(stats.restrictions[0].facingAlong, 21 * 17);
  EXPECT_EQ(stats.restrictions[0].claimed, 0);
}

TEST(RestrictNodes, RigidRegionsComeFirstThenRigidSurfacesThenTheFirstSlidingSurface) {
  const VoxelModel model = block();
  Boundary boundary;
  boundary.restrict(makeSquare({5, 4, -0.3}, {0, 0, 1}, 40, "lower"), RestrictionKind::Sliding,
                    RestrictionPlacement::External);
  boundary.restrict(test::makeBox({-5, -5, -3}, {15, 13, -0.2}, "skull"), RestrictionKind::Sliding,
                    RestrictionPlacement::External);
  boundary.restrict(makeSquare({10.2, 4, 2}, {-1, 0, 0}, 40, "wall"), RestrictionKind::Rigid,
                    RestrictionPlacement::External);
  RigidRegionSpec jaw{"jaw", RigidRegionSpec::Shape::InsideBox, {-1, -1, -1}, {2, 100, 100}, ""};
  RigidRegionSpec rim{"rim", RigidRegionSpec::Shape::OutsideBox, {-1, 0.1, -1}, {100, 100, 100}, ""};
  boundary.region(jaw);
  boundary.region(rim);
  BoundaryStatistics stats;
  const BoundaryNodes nodes = boundary.run(model, &stats);
  for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
    const auto& index = model.nodeIndex[n];
    NodeKind kind = NodeKind::Free;
    std::int32_t region = -1, restriction = -1;
    double distance = 0;
    if (index[0] <= 4)
      region = 0;  // x ≤ 2, boundary included
    else if (index[1] == 0)
      region = 1;  // y < 0.1
    else if (index[0] == 20)
      restriction = 2;
    else if (index[2] == 0)
      restriction = 0, distance = 0.3;
    if (region >= 0 || restriction == 2)
      kind = NodeKind::Rigid;
    else if (restriction == 0)
      kind = NodeKind::Sliding;
    ASSERT_EQ(nodes.kind[n], kind) << index[0] << " " << index[1] << " " << index[2];
    ASSERT_EQ(nodes.rigidRegion[n], region);
    ASSERT_EQ(nodes.restriction[n], restriction);
    ASSERT_NEAR(nodes.signedDistance[n], distance, 1e-12);
  }
  EXPECT_EQ(stats.restrictions[1].restricted, 0);
  EXPECT_EQ(stats.restrictions[1].claimed, stats.restrictions[0].claimed);
  EXPECT_EQ(stats.regions[0].held, 5 * 17 * 9);
  EXPECT_EQ(stats.regions[1].held, 16 * 9);
}

TEST(RestrictNodes, RigidRegionSurfaceHoldsTheNodesInsideIt) {
  const VoxelModel model = block();
  const Vector3d centre(5.1, 3.9, 2.05);
  const double radius = 1.7;
  Boundary boundary;
  RigidRegionSpec ball{"ball", RigidRegionSpec::Shape::InsideSurface, {}, {}, "ball"};
  boundary.region(ball, test::makeSphere(centre, radius, 4, "ball"));
  const BoundaryNodes nodes = boundary.run(model);
  std::int64_t inside = 0;
  for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
    const double r = (position(model, n) - centre).norm();
    if (std::abs(r - radius) < 0.01) continue;  // within the facets' gap of the sphere
    inside += r < radius;
    ASSERT_EQ(nodes.rigidRegion[n], r < radius ? 0 : -1) << r;
  }
  EXPECT_GT(inside, 100);
}

TEST(RestrictNodes, AnOutermostNodeWithAZeroNormalIsClaimedByItsBoxAlone) {
  // Two 2 × 2 × 4 mm blocks that touch along the edge x = y = 2: the nodes (4, 4, 1 … 7) of that edge
  // have elements only at opposite corners (below in x and y, and above in both), so their exposed
  // faces cancel. A plane z = 2.2 facing up meets the boxes (± 0.5) of the layers z = 2 and 2.5 only.
  // Every other node there is on a side face, with a horizontal normal 90° from the plane's reversed
  // normal and so rejected at 45°; the two edge nodes have no normal and are claimed on the box test.
  const VoxelModel model = test::voxelise(
      {{test::makeBox({0, 0, 0}, {2, 2, 4}, "a"), 0}, {test::makeBox({2, 2, 0}, {4, 4, 4}, "b"), 0}}, test::cubes(0.5));
  const ElementLattice lattice(model);
  std::int64_t edgeNodes = 0;
  for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
    const auto& index = model.nodeIndex[n];
    const std::uint8_t around = lattice.aroundNode(index);
    if (!isOutermost(around)) continue;
    const bool onTheEdge = index[0] == 4 && index[1] == 4 && index[2] > 0 && index[2] < 8;
    edgeNodes += onTheEdge;
    if (onTheEdge) {
      ASSERT_EQ(around, 0b11000011) << index[2];  // voxels (3, 3, ·) and (4, 4, ·)
    }
    ASSERT_EQ(nodeNormal(around, model.frame.voxelSize).squaredNorm() == 0, onTheEdge)
        << index[0] << " " << index[1] << " " << index[2];
  }
  EXPECT_EQ(edgeNodes, 7);

  Boundary boundary;
  boundary.restrict(makeSquare({2.3, 1.9, 2.2}, {0, 0, 1}, 10, "shelf"), RestrictionKind::Sliding,
                    RestrictionPlacement::External, 45);
  BoundaryStatistics stats;
  const BoundaryNodes nodes = boundary.run(model, &stats);
  for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
    const auto& index = model.nodeIndex[n];
    const bool claimed = index[0] == 4 && index[1] == 4 && (index[2] == 4 || index[2] == 5);
    ASSERT_EQ(nodes.kind[n], claimed ? NodeKind::Sliding : NodeKind::Free)
        << index[0] << " " << index[1] << " " << index[2];
    // Below the plane, against its normal: −0.2 and −0.3 mm.
    ASSERT_NEAR(nodes.signedDistance[n], claimed ? 0.5 * index[2] - 2.2 : 0.0, 1e-12);
  }
  // Each of the two layers has the 2 × 16 − 1 outermost nodes of the two squares' rims.
  EXPECT_EQ(stats.restrictions[0].boxHits, 2 * 31);
  EXPECT_EQ(stats.restrictions[0].zeroNormals, 2);
  EXPECT_EQ(stats.restrictions[0].angleRejections, 2 * 31 - 2);
  EXPECT_EQ(stats.restrictions[0].restricted, 2);
}

/// A voxelised sphere (staircase normals in every direction) with a tilted skull plane under it, an
/// internal plane through it and a rigid box.
Boundary sphereBoundary() {
  Boundary boundary;
  boundary.restrict(makeSquare({0, 0, -3.6}, Vector3d(0.2, -0.1, 1), 30, "skull"), RestrictionKind::Sliding,
                    RestrictionPlacement::External, 70);
  boundary.restrict(makeSquare({0.3, 0, 0.4}, Vector3d(0.1, 0.5, 1), 30, "galea"), RestrictionKind::Sliding,
                    RestrictionPlacement::Internal);
  boundary.region({"cap", RigidRegionSpec::Shape::InsideBox, {-10, -10, 3}, {10, 10, 10}, ""});
  boundary.spec.elasticAnchors.push_back(
      {{"side", RigidRegionSpec::Shape::InsideBox, {1.2, -10, -10}, {10, 10, 10}, ""}, 0.02});
  return boundary;
}

VoxelModel sphereModel(ChunkSpec chunk = {}) {
  return test::voxelise({{test::makeSphere({0.1, 0.2, 0.3}, 4, 4, "tissue"), 0}}, test::cubes(0.5), chunk);
}

TEST(AnchorNodes, TopFaceSpringsAreTheStiffnessTimesEachNodesQuarterOfItsFaces) {
  // The top face z = 4 of the block: 20 × 16 faces of 0.25 mm². An interior node of it has four of
  // them (0.25 mm²), an edge node two, a corner one. The side faces reach down to z = 3.5, outside
  // the anchor's box, so they hold nothing. The nodes with x ≤ 1 are rigid and take no spring.
  const VoxelModel model = block();
  const double stiffness = 0.004;
  Boundary boundary;
  boundary.region({"strip", RigidRegionSpec::Shape::InsideBox, {-1, -1, -1}, {1, 9, 5}, ""});
  boundary.spec.elasticAnchors.push_back(
      {{"scalp", RigidRegionSpec::Shape::InsideBox, {-1, -1, 3.9}, {11, 9, 5}, ""}, stiffness});
  BoundaryStatistics stats;
  const BoundaryNodes nodes = boundary.run(model, &stats);
  double total = 0;
  std::int64_t anchored = 0;
  for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
    const auto& index = model.nodeIndex[n];
    double faces = 0;
    if (index[2] == kLast[2] && index[0] > 2) {
      const int edges = (index[0] == kLast[0]) + (index[1] == 0 || index[1] == kLast[1]);
      faces = edges == 0 ? 4 : edges == 1 ? 2 : 1;
    }
    const double expected = stiffness * faces * 0.25 / 4;
    ASSERT_EQ(nodes.anchor[n], faces > 0 ? 0 : -1) << index[0] << " " << index[1] << " " << index[2];
    ASSERT_DOUBLE_EQ(nodes.anchorStiffness[n], expected) << index[0] << " " << index[1] << " " << index[2];
    total += nodes.anchorStiffness[n];
    anchored += faces > 0;
  }
  ASSERT_EQ(stats.anchors.size(), 1u);
  EXPECT_EQ(stats.anchors[0].nodes, anchored);
  EXPECT_EQ(anchored, 18 * 17);  // x = 1.5 … 10 (the rigid strip takes x ≤ 1), all 17 rows of y
  // The face area the springs hold: the top face beyond x = 1, but for the faces between x = 1 and 1.5,
  // which hold only their corners at x = 1.5 (their x = 1 corners are rigid): 9 × 8 − 0.5 × 8 / 2.
  EXPECT_NEAR(stats.anchors[0].area, 9 * 8 - 0.5 * 8 / 2, 1e-12);
  EXPECT_NEAR(stats.anchors[0].stiffness, stiffness * stats.anchors[0].area, 1e-15);
  EXPECT_NEAR(total, stats.anchors[0].stiffness, 1e-15);
}

TEST(AnchorNodes, OutsideABoxHoldsTheFacesBeyondItAndSlidingNodesKeepTheirSurface) {
  // The bottom nodes slide on the skull 0.3 mm below; an anchor outside the box z ≥ 0.1 holds the
  // bottom face z = 0: the bottom nodes stay sliding and also get springs.
  const VoxelModel model = block();
  Boundary boundary;
  boundary.restrict(test::makeBox({-5, -5, -3}, {15, 13, -0.3}, "skull"), RestrictionKind::Sliding,
                    RestrictionPlacement::External);
  boundary.spec.elasticAnchors.push_back(
      {{"base", RigidRegionSpec::Shape::OutsideBox, {-1, -1, 0.1}, {11, 9, 5}, ""}, 1.0});
  BoundaryStatistics stats;
  const BoundaryNodes nodes = boundary.run(model, &stats);
  for (std::size_t n = 0; n < model.nodeIndex.size(); ++n) {
    const bool bottom = model.nodeIndex[n][2] == 0;
    ASSERT_EQ(nodes.kind[n], bottom ? NodeKind::Sliding : NodeKind::Free);
    ASSERT_EQ(nodes.anchor[n], bottom ? 0 : -1);
  }
  EXPECT_NEAR(stats.anchors[0].area, 10 * 8, 1e-12);
}

TEST(RestrictNodes, ThreadsAndChunksGiveTheSameNodes) {
  const Boundary boundary = sphereBoundary();
  const VoxelModel whole = sphereModel();
  BoundaryNodes one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = boundary.run(whole);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = boundary.run(whole);
  }
  EXPECT_EQ(one.kind, two.kind);
  EXPECT_EQ(one.restriction, two.restriction);
  EXPECT_EQ(one.rigidRegion, two.rigidRegion);
  EXPECT_EQ(one.signedDistance, two.signedDistance);
  EXPECT_EQ(one.anchor, two.anchor);
  EXPECT_EQ(one.anchorStiffness, two.anchorStiffness);
  EXPECT_GT(std::count(one.anchor.begin(), one.anchor.end(), 0), 50);
  std::int64_t sliding[2] = {0, 0};
  for (std::size_t n = 0; n < one.kind.size(); ++n)
    if (one.kind[n] == NodeKind::Sliding) ++sliding[one.restriction[n]];
  EXPECT_GT(sliding[0], 20);
  EXPECT_GT(sliding[1], 20);

  std::map<std::array<std::int32_t, 3>, std::size_t> row;
  for (std::size_t n = 0; n < whole.nodeIndex.size(); ++n) row[whole.nodeIndex[n]] = n;
  std::vector<bool> seen(whole.nodeIndex.size(), false);
  for (int c = 0; c < 3; ++c) {
    const VoxelModel chunk = sphereModel({c, 3});
    const BoundaryNodes nodes = boundary.run(chunk);
    for (std::size_t n = 0; n < chunk.nodeIndex.size(); ++n) {
      if (!nodes.owned[n]) {
        ASSERT_EQ(nodes.kind[n], NodeKind::Free);
        continue;
      }
      const std::size_t w = row.at(chunk.nodeIndex[n]);
      seen[w] = true;
      ASSERT_EQ(nodes.kind[n], one.kind[w]);
      ASSERT_EQ(nodes.restriction[n], one.restriction[w]);
      ASSERT_EQ(nodes.rigidRegion[n], one.rigidRegion[w]);
      ASSERT_EQ(nodes.signedDistance[n], one.signedDistance[w]);
      ASSERT_EQ(nodes.anchor[n], one.anchor[w]);
      ASSERT_EQ(nodes.anchorStiffness[n], one.anchorStiffness[w]);
    }
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), true), std::int64_t(seen.size()));
}

}  // namespace
}  // namespace hexflesh
