// Generalised winding numbers (common/winding/) and the inside test they give the sample lines
// (common/sampling/WindingSamples.cpp), against brute-force sums and analytic volumes.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <functional>
#include <map>
#include <random>

#include "TestMeshes.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/sampling/WindingSamples.h"
#include "hexflesh/scene/MeshDefects.h"
#include "hexflesh/winding/SurfaceWindings.h"
#include "hexflesh/winding/WindingNumberTree.h"
#include "hexflesh/winding/WindingRim.h"
#include "voxelise/VoxeliseHarness.h"

namespace hexflesh {
namespace {

using test::cubes;
using test::makeBox;
using test::makeSphere;
using test::voxelise;

double insideVolume(const VoxelModel& model) {
  double volume = 0;
  for (std::size_t row = 0; row < model.voxels.index.size(); ++row) volume += model.fraction(row);
  return volume * model.frame.voxelSize[0] * model.frame.voxelSize[1] * model.frame.voxelSize[2];
}

/// The sphere less its triangles whose centroid lies above the plane z = centre.z + cut.
SurfaceMesh withCapCut(SurfaceMesh mesh, double zCut) {
  std::vector<std::array<std::int32_t, 3>> kept;
  for (const auto& t : mesh.triangles)
    if ((mesh.vertices[t[0]].z() + mesh.vertices[t[1]].z() + mesh.vertices[t[2]].z()) / 3 < zCut) kept.push_back(t);
  mesh.triangles = kept;
  return mesh;
}

/// Every `every`-th triangle turned round.
SurfaceMesh withFlipped(SurfaceMesh mesh, int every) {
  for (std::size_t t = 0; t < mesh.triangles.size(); t += std::size_t(every))
    std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
  return mesh;
}

/// Two meshes written into one (the vertices of the second after the first's).
SurfaceMesh joined(const SurfaceMesh& a, const SurfaceMesh& b) {
  SurfaceMesh mesh = a;
  const std::int32_t offset = std::int32_t(a.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  return mesh;
}

TEST(WindingNumbers, TreeMatchesTheBruteForceSumNearAndFarOnOpenAndClosedSoups) {
  const SurfaceMesh sphere = makeSphere({0.2, -0.1, 0.3}, 5.0, 4);
  const SurfaceMesh open = withCapCut(sphere, 3.0);
  const SurfaceMesh flipped = withFlipped(sphere, 7);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-12.0, 12.0);
  // The far field's error falls with β: within kWindingMargin / 2 at the β the sample lines use.
  for (const auto& [beta, tolerance] : {std::pair{2.0, 0.5 * kWindingMargin}, std::pair{4.0, 1e-3}})
    for (const SurfaceMesh* mesh : {&sphere, &open, &flipped}) {
      const WindingNumberTree tree(*mesh, beta);
      double worst = 0;
      for (int q = 0; q < 400; ++q) {
        const Eigen::Vector3d p(coordinate(random), coordinate(random), coordinate(random));
        worst = std::max(worst, std::abs(tree(p) - exactWindingNumber(*mesh, p)));
      }
      EXPECT_LT(worst, tolerance) << "beta " << beta;
    }
  // The closed sphere: 1 inside, 0 outside, exactly as a sum of solid angles.
  EXPECT_NEAR(exactWindingNumber(sphere, {0.2, -0.1, 0.3}), 1.0, 1e-12);
  EXPECT_NEAR(exactWindingNumber(sphere, {20, 0, 0}), 0.0, 1e-12);
  // Without a rim, w is an integer off the surface: at kRimFreeBeta the error is far below ½.
  {
    const WindingNumberTree coarse(sphere, kRimFreeBeta);
    double worst = 0;
    for (int q = 0; q < 400; ++q) {
      const Eigen::Vector3d p(coordinate(random), coordinate(random), coordinate(random));
      worst = std::max(worst, std::abs(coarse(p) - exactWindingNumber(sphere, p)));
    }
    EXPECT_LT(worst, 0.1);
  }
  // A duplicated sphere winds twice.
  EXPECT_NEAR(WindingNumberTree(joined(sphere, sphere))({0, 0, 0}), 2.0, 0.5 * kWindingMargin);
}

TEST(WindingNumbers, RimBoundHoldsAlongSegmentsAndClosedSoupsHaveNoRim) {
  const SurfaceMesh sphere = makeSphere({0, 0, 0}, 5.0, 3);
  EXPECT_TRUE(WindingRim(sphere).empty());
  EXPECT_TRUE(WindingRim(joined(sphere, sphere)).empty());
  const SurfaceMesh open = withCapCut(sphere, 3.0);
  const WindingRim rim(open);
  ASSERT_FALSE(rim.empty());
  // Along short axis-aligned segments that no triangle crosses (outside the sphere's radius), the
  // change of w is at most the segment's length times the bound.
  std::mt19937 random(3);
  std::uniform_real_distribution<double> coordinate(-9.0, 9.0);
  int checked = 0;
  while (checked < 200) {
    Eigen::Vector3d a(coordinate(random), coordinate(random), coordinate(random));
    if (a.norm() < 5.5) continue;
    Eigen::Vector3d b = a;
    b.z() += 0.25;
    if (b.norm() < 5.5) continue;
    const double change = std::abs(exactWindingNumber(open, b) - exactWindingNumber(open, a));
    EXPECT_LE(change, 0.25 * rim.gradientBound(a.cwiseMin(b), a.cwiseMax(b), 1e300) + 1e-12);
    ++checked;
  }
}

TEST(WindingNumbers, SphereWithItsCapCutOffHasTheClosedSpheresVolume) {
  const double radius = 10.0;
  const SurfaceMesh sphere = makeSphere({0.3, -0.2, 0.1}, radius, 5);
  // A hole of 20 % of the radius: the cap above z where the circle's radius is 2.
  const double zCut = 0.1 + std::sqrt(radius * radius - 4.0);
  const SurfaceMesh open = withCapCut(sphere, zCut);
  ASSERT_GT(analyseTopology(open).boundaryEdges, 0);
  const double closed = insideVolume(voxelise({{sphere, 0}}, cubes(1.0, 4)));
  const double holed = insideVolume(voxelise({{open, 0}}, cubes(1.0, 4), {}, nullptr, true));
  EXPECT_NEAR(holed, closed, 0.01 * closed);
}

TEST(WindingNumbers, OverlappingBoxesInOneMeshGiveTheirUnion) {
  const SurfaceMesh a = makeBox({0, 0, 0}, {4, 4, 4}), b = makeBox({2, 1, 1}, {6, 3, 3});
  GridSpec grid = cubes(0.5, 4);
  grid.origin = std::array<double, 3>{-1, -1, -1};
  const VoxelModel separate = [&] {
    // The union of the two boxes meshed separately: two level-0 volumes.
    return voxelise({{a, 0}, {b, 0}}, grid);
  }();
  const VoxelModel together = voxelise({{joined(a, b), 0}}, grid, {}, nullptr, true);
  const VoxelModel parity = voxelise({{joined(a, b), 0}}, grid);
  EXPECT_EQ(together.voxels.index, separate.voxels.index);
  EXPECT_EQ(together.voxels.insideSamples, separate.voxels.insideSamples);
  EXPECT_NEAR(insideVolume(together), 64 + 16 - 2 * 2 * 2, 1e-9);
  EXPECT_NEAR(insideVolume(parity), 64 + 16 - 2 * 2 * 2 * 2, 1e-9);  // parity leaves the overlap out
}

TEST(WindingNumbers, FlippedAndDuplicatedTrianglesKeepTheSpheresVolume) {
  const double radius = 10.0;
  const SurfaceMesh sphere = makeSphere({0.3, -0.2, 0.1}, radius, 5);
  const double closed = insideVolume(voxelise({{sphere, 0}}, cubes(1.0, 4)));
  const SurfaceMesh flipped = withFlipped(sphere, 20);  // 5 %
  EXPECT_NEAR(insideVolume(voxelise({{flipped, 0}}, cubes(1.0, 4), {}, nullptr, true)), closed, 0.01 * closed);
  EXPECT_NEAR(insideVolume(voxelise({{joined(sphere, sphere), 0}}, cubes(1.0, 4), {}, nullptr, true)), closed,
              0.01 * closed);
}

/// A torus about the z axis: `around` × `tube` quads, each split in two, outward-facing.
SurfaceMesh makeTorus(const Eigen::Vector3d& centre, double major, double minor, int around, int tube) {
  SurfaceMesh mesh;
  mesh.name = "torus";
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < tube; ++j) {
      const double u = 2 * M_PI * i / around, v = 2 * M_PI * j / tube;
      mesh.vertices.push_back(centre + Eigen::Vector3d((major + minor * std::cos(v)) * std::cos(u),
                                                       (major + minor * std::cos(v)) * std::sin(u),
                                                       minor * std::sin(v)));
    }
  const auto at = [&](int i, int j) { return std::int32_t((i % around) * tube + j % tube); };
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < tube; ++j) {
      mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return mesh;
}

TEST(WindingNumbers, OnCleanClosedMeshesWindingGivesTheElementsOfParity) {
  const SurfaceMesh skin = makeBox({0, 0, 0}, {60, 60, 4.5}, "skin");
  SurfaceMesh muscle = makeSphere({30, 30, 2.2}, 1.8, 3, "muscle");
  const SurfaceMesh sphere = makeSphere({0.3, -0.2, 0.1}, 7.0, 4);
  const SurfaceMesh torus = makeTorus({0.1, 0.2, -0.3}, 6.0, 2.0, 48, 24);
  ASSERT_GT(test::enclosedVolume(torus), 0);
  for (const SurfaceMesh* mesh : std::vector<const SurfaceMesh*>{&skin, &muscle, &sphere, &torus})
    EXPECT_TRUE(findMeshDefects(*mesh).clean());
  for (const auto& [volumes, grid] : std::vector<std::pair<std::vector<test::TestVolume>, GridSpec>>{
           {{{skin, 0}, {muscle, 1}}, cubes(0.5, 4)}, {{{sphere, 0}}, cubes(0.7, 5)}, {{{torus, 0}}, cubes(0.4, 4)}}) {
    const VoxelModel parity = voxelise(volumes, grid);
    const VoxelModel winding = voxelise(volumes, grid, {}, nullptr, true);
    EXPECT_EQ(winding.voxels.index, parity.voxels.index);
    EXPECT_EQ(winding.voxels.insideSamples, parity.voxels.insideSamples);
    EXPECT_EQ(winding.voxels.volumeWeights, parity.voxels.volumeWeights);
    EXPECT_EQ(winding.elements.voxel.size(), parity.elements.voxel.size());
  }
}

TEST(WindingNumbers, OneOrTwoThreadsAndWholeOrFourChunksGiveTheSameBits) {
  const SurfaceMesh open = withCapCut(makeSphere({0.3, -0.2, 0.1}, 10.0, 5), 7.0);
  const auto run = [&](int threads, ChunkSpec chunk) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    return voxelise({{open, 0}}, cubes(1.0, 4), chunk, nullptr, true);
  };
  const VoxelModel one = run(1, {}), two = run(2, {});
  EXPECT_EQ(one.voxels.index, two.voxels.index);
  EXPECT_EQ(one.voxels.insideSamples, two.voxels.insideSamples);
  EXPECT_EQ(one.voxels.volumeWeights, two.voxels.volumeWeights);
  // Each chunk's owned voxels are the whole model's there.
  std::map<std::array<std::int32_t, 3>, std::uint32_t> whole;
  for (std::size_t row = 0; row < one.voxels.index.size(); ++row)
    whole[one.voxels.index[row]] = one.voxels.insideSamples[row];
  std::size_t seen = 0;
  for (int k = 0; k < 4; ++k) {
    const VoxelModel part = run(2, ChunkSpec{k, 4});
    for (std::size_t row = 0; row < part.voxels.index.size(); ++row) {
      const auto& v = part.voxels.index[row];
      const auto it = whole.find(v);
      ASSERT_NE(it, whole.end());
      EXPECT_EQ(part.voxels.insideSamples[row], it->second);
      if (part.owned.containsTile(v[0] / kTileSize, v[1] / kTileSize, v[2] / kTileSize)) ++seen;
    }
  }
  EXPECT_EQ(seen, whole.size());
}

TEST(MeshDefects, CountsKnownHolesFlipsAndCrossings) {
  const SurfaceMesh sphere = makeSphere({0, 0, 0}, 5.0, 3);
  const MeshDefects clean = findMeshDefects(sphere);
  EXPECT_TRUE(clean.clean());
  EXPECT_EQ(clean.topology.holes, 0);
  EXPECT_NEAR(clean.enclosedVolume, test::enclosedVolume(sphere), 1e-9);
  // k = 3 holes: three triangles apart from each other removed.
  SurfaceMesh holed = sphere;
  for (std::size_t t : {std::size_t{700}, std::size_t{300}, std::size_t{5}})
    holed.triangles.erase(holed.triangles.begin() + t);
  const MeshDefects holes = findMeshDefects(holed);
  EXPECT_EQ(holes.topology.holes, 3);
  EXPECT_EQ(holes.topology.boundaryEdges, 9);
  EXPECT_FALSE(holes.clean());
  // m = 4 flipped triangles apart from each other: 3 inconsistent edges each.
  SurfaceMesh flipped = sphere;
  for (std::size_t t : {std::size_t{10}, std::size_t{200}, std::size_t{400}, std::size_t{900}})
    std::swap(flipped.triangles[t][1], flipped.triangles[t][2]);
  EXPECT_EQ(findMeshDefects(flipped).topology.inconsistentEdges, 12);
  // Duplicates, and an inward sphere's negative volume.
  EXPECT_EQ(findMeshDefects(joined(sphere, sphere)).duplicateTriangles, 0);  // its own vertices: not the same triangles
  SurfaceMesh twice = sphere;
  twice.triangles.insert(twice.triangles.end(), sphere.triangles.begin(), sphere.triangles.begin() + 5);
  EXPECT_EQ(findMeshDefects(twice).duplicateTriangles, 5);
  EXPECT_LT(findMeshDefects(withFlipped(sphere, 1)).enclosedVolume, 0);
  // p self-intersecting pairs: two triangles that cross, far from a box.
  SurfaceMesh crossing;
  crossing.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, -1}, {0.5, 0.5, 1}, {1.5, 1.5, 0.3}};
  crossing.triangles = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_EQ(findMeshDefects(crossing).selfIntersectingPairs, 1);
  const MeshDefects boxes = findMeshDefects(joined(makeBox({0, 0, 0}, {4, 4, 4}), makeBox({2, 1, 1}, {6, 3, 3})));
  EXPECT_GT(boxes.selfIntersectingPairs, 0);
  EXPECT_EQ(findMeshDefects(makeBox({0, 0, 0}, {4, 4, 4})).selfIntersectingPairs, 0);
}

/// The defects' edge counts and duplicates, counted the slow way: a map of every edge's uses, a
/// union–find of the boundary edges, and each triangle compared with every earlier one.
MeshDefects bruteForceDefects(const SurfaceMesh& mesh) {
  MeshDefects counted;
  std::map<std::pair<int, int>, std::pair<int, int>> uses;  // edge -> (triangles, sum of directions)
  std::vector<std::array<std::int32_t, 3>> seen;
  for (const auto& t : mesh.triangles) {
    std::array<std::int32_t, 3> corners = t;
    std::sort(corners.begin(), corners.end());
    counted.duplicateTriangles += std::count(seen.begin(), seen.end(), corners) > 0;
    seen.push_back(corners);
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      auto& use = uses[{std::min(a, b), std::max(a, b)}];
      ++use.first;
      use.second += a < b ? 1 : -1;
    }
  }
  std::map<int, int> parent;
  const std::function<int(int)> root = [&](int v) { return parent[v] == v ? v : root(parent[v]); };
  for (const auto& [edge, use] : uses) {
    counted.topology.boundaryEdges += use.first == 1;
    counted.topology.nonManifoldEdges += use.first > 2;
    counted.topology.inconsistentEdges += use.first == 2 && use.second != 0;
    if (use.first != 1) continue;
    for (int v : {edge.first, edge.second}) parent.emplace(v, v);
    parent[root(edge.first)] = root(edge.second);
  }
  for (const auto& [vertex, up] : parent) counted.topology.holes += root(vertex) == vertex;
  return counted;
}

TEST(MeshDefects, EdgeCountsAndDuplicatesEqualABruteForceCountOnAScrambledMesh) {
  const SurfaceMesh sphere = makeSphere({0, 0, 0}, 5.0, 2);
  std::mt19937 random(20261225);
  for (int trial = 0; trial < 20; ++trial) {
    SurfaceMesh mesh = sphere;
    std::uniform_int_distribution<std::size_t> pick(0, sphere.triangles.size() - 1);
    std::uniform_int_distribution<int> vertex(0, int(sphere.vertices.size()) - 1);
    for (int k = 0; k < 6; ++k) mesh.triangles.erase(mesh.triangles.begin() + std::ptrdiff_t(pick(random)));
    for (int k = 0; k < 8; ++k) {  // duplicates: either way round, from any corner
      auto t = sphere.triangles[pick(random)];
      std::rotate(t.begin(), t.begin() + std::ptrdiff_t(random() % 3), t.end());
      if (random() % 2) std::swap(t[1], t[2]);
      mesh.triangles.push_back(t);
    }
    for (int k = 0; k < 5; ++k) {  // non-manifold fins, and triangles with a repeated corner (some twice)
      const auto& t = sphere.triangles[pick(random)];
      mesh.triangles.push_back({t[0], t[1], vertex(random)});
      const std::array<std::int32_t, 3> repeated{t[0], t[0], t[2]};
      mesh.triangles.push_back(repeated);
      if (k % 2) mesh.triangles.push_back({t[2], t[0], t[0]});
    }
    std::shuffle(mesh.triangles.begin(), mesh.triangles.end(), random);
    const MeshDefects found = findMeshDefects(mesh), expected = bruteForceDefects(mesh);
    EXPECT_EQ(found.duplicateTriangles, expected.duplicateTriangles) << "trial " << trial;
    EXPECT_EQ(found.topology.boundaryEdges, expected.topology.boundaryEdges) << "trial " << trial;
    EXPECT_EQ(found.topology.nonManifoldEdges, expected.topology.nonManifoldEdges) << "trial " << trial;
    EXPECT_EQ(found.topology.inconsistentEdges, expected.topology.inconsistentEdges) << "trial " << trial;
    EXPECT_EQ(found.topology.holes, expected.topology.holes) << "trial " << trial;
    EXPECT_GT(found.duplicateTriangles, 0);
  }
}

TEST(MeshDefects, InASceneOfSeveralSurfacesOnlyTheSurfacesOwnTrianglesCount) {
  const SurfaceMesh box = makeBox({0, 0, 0}, {4, 4, 4}), crossing = makeBox({2, 1, 1}, {6, 3, 3});
  const SurfaceMesh both = joined(box, crossing);
  const RayScene scene({&box, &crossing, &both});
  EXPECT_EQ(findMeshDefects(box, scene, 0).selfIntersectingPairs, 0);
  EXPECT_EQ(findMeshDefects(crossing, scene, 1).selfIntersectingPairs, 0);
  EXPECT_EQ(findMeshDefects(both, scene, 2).selfIntersectingPairs, findMeshDefects(both).selfIntersectingPairs);
  EXPECT_GT(findMeshDefects(both, scene, 2).selfIntersectingPairs, 0);
}

TEST(WindingNumbers, TheShippedSkinBlockIsCleanSoAutoTakesParityAndWindingAgrees) {
  const ModelDescription model =
      loadModelDescription(std::string(HEXFLESH_SOURCE_DIR) + "/data/small/skin_block/model.yaml");
  const VoxeliseInputs inputs = loadVoxeliseInputs(model);
  for (std::size_t v = 0; v < inputs.volumes.size(); ++v)
    EXPECT_EQ(inputs.volumeInside[v], InsideTest::Parity) << inputs.volumes[v].name << ": " << inputs.insideReason[v];
  for (std::size_t s = 0; s < inputs.meshes.size(); ++s)
    EXPECT_FALSE(inputs.meshByWinding[s]) << inputs.meshes[s].name << ": " << inputs.defects[s].describe();
  std::vector<test::TestVolume> volumes;
  for (std::size_t v = 0; v < inputs.volumes.size(); ++v)
    volumes.push_back({inputs.meshes[std::size_t(inputs.volumes[v].surfaces[0])], inputs.volumes[v].level});
  const VoxelModel parity = voxelise(volumes, model.grid);
  const VoxelModel winding = voxelise(volumes, model.grid, {}, nullptr, true);
  EXPECT_EQ(winding.voxels.index, parity.voxels.index);
  EXPECT_EQ(winding.voxels.insideSamples, parity.voxels.insideSamples);
  EXPECT_EQ(winding.voxels.volumeWeights, parity.voxels.volumeWeights);
  EXPECT_EQ(parity.elements.voxel.size(), 129600u);
}

}  // namespace
}  // namespace hexflesh
