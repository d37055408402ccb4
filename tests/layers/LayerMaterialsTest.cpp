// computeLayerMaterials on small in-memory models whose answers are worked out here: a flat block
// with known layers, overlapping layers, a muscle inside a layer, and the epidermis types of Figure 6.
#include <gtest/gtest.h>

#include "TestMeshes.h"
#include "hexflesh/layers/LayerMaterials.h"
#include "voxelise/VoxeliseHarness.h"

namespace hexflesh {
namespace {

using Eigen::Vector3d;

/// An open square at height z over [lo, hi]², facing +z.
SurfaceMesh topSquare(double lo, double hi, double z) {
  SurfaceMesh mesh;
  mesh.name = "top";
  mesh.vertices = {{lo, lo, z}, {hi, lo, z}, {hi, hi, z}, {lo, hi, z}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

enum MaterialColumn { kBase = 0, kLayerA = 1, kLayerB = 2, kEpidermis = 3, kMuscle = 4 };

LayerMaterialSetup testSetup(std::vector<LayerBand> layers, int volumes) {
  LayerMaterialSetup setup;
  setup.materials = {{"base", 0.034, 0.49, 1.0e-3},
                     {"a", 0.0814, 0.49, 1.1e-3},
                     {"b", 0.2, 0.45, 1.2e-3},
                     {"epi", 48.0, 0.49, 1.3e-3},
                     {"muscle", 0.5, 0.49, 1.05e-3}};
  setup.volumeMaterial = {kBase, kMuscle};
  setup.volumeMaterial.resize(std::size_t(volumes));
  setup.carrier = 0;
  setup.layers = std::move(layers);
  return setup;
}

struct LayerRun {
  VoxelModel model;
  LayerMaterials materials;
  LayerStatistics stats;
  double weight(std::size_t element, int column) const { return materials.weights[element * 5 + std::size_t(column)]; }
  const std::array<std::int32_t, 3>& index(std::size_t element) const {
    return model.voxels.index[std::size_t(model.elements.voxel[element])];
  }
};

LayerRun run(const std::vector<test::TestVolume>& volumes, const SurfaceMesh& outer, const GridSpec& grid,
             const LayerMaterialSetup& setup, ChunkSpec chunk = {}) {
  LayerRun result;
  result.model = test::voxelise(volumes, grid, chunk);
  std::vector<const SurfaceMesh*> meshes;
  std::vector<VolumeBounds> bounds;
  std::vector<int> levels;
  for (std::size_t v = 0; v < volumes.size(); ++v) {
    meshes.push_back(&volumes[v].mesh);
    bounds.push_back({volumes[v].mesh.name, volumes[v].level, {int(v)}});
    levels.push_back(volumes[v].level);
  }
  const VoxeliseSetup plan = planVoxelise(meshes, bounds, grid, chunk);
  const RayScene scene(meshes);
  const double spacing = std::min({plan.frame.voxelSize[0], plan.frame.voxelSize[1], plan.frame.voxelSize[2]});
  const SkinDistance distance(outer, plan.frame.origin, spacing,
                              setup.deepestLayerEnd() + 2 * std::sqrt(3.0) * spacing);
  const auto intersected = intersectedVoxels(outer, plan.frame, plan.box);
  result.materials =
      computeLayerMaterials(scene, LevelRules(levels), plan, result.model, setup, distance, intersected, &result.stats);
  return result;
}

// A 4 × 4 × 2.35 mm block at 0.5 mm voxels, n = 4: its top lies inside voxel row 4 (2.0 … 2.5), whose
// voxels have 3 of their 4 sample planes inside and are elements. Sample plane s of row k sits at
// z = 0.5k + (s + ½)/8 and its depth below the top is 2.35 − z; no plane lies on a layer boundary.
TEST(LayerMaterials, FlatBlockWeightsAreTheShareOfSamplePlanesInEachLayer) {
  const double top = 2.35;
  const std::vector<test::TestVolume> volumes{{test::makeBox({0, 0, 0}, {4, 4, top}, "skin"), 0}};
  // The outer surface reaches past the block, so that no sample is near its edge.
  const LayerMaterialSetup setup = testSetup({{"a", kLayerA, 0.1, 0.6}, {"b", kLayerB, 0.9, 1.6}}, 1);
  const LayerRun r = run(volumes, topSquare(-3, 7, top), test::cubes(0.5), setup);
  ASSERT_EQ(r.model.elements.voxel.size(), 8u * 8u * 5u);
  for (std::size_t e = 0; e < r.model.elements.voxel.size(); ++e) {
    const int k = r.index(e)[2];
    int inside = 0, inA = 0, inB = 0;
    for (int s = 0; s < 4; ++s) {
      const double z = 0.5 * k + (s + 0.5) / 8.0;
      if (z >= top) continue;
      ++inside;
      const double depth = top - z;
      inA += depth >= 0.1 && depth < 0.6;
      inB += depth >= 0.9 && depth < 1.6;
    }
    SCOPED_TRACE(::testing::Message() << "element row " << k);
    EXPECT_NEAR(r.weight(e, kLayerA), double(inA) / inside, 1e-12);
    EXPECT_NEAR(r.weight(e, kLayerB), double(inB) / inside, 1e-12);
    EXPECT_NEAR(r.weight(e, kBase), double(inside - inA - inB) / inside, 1e-12);
    EXPECT_EQ(r.weight(e, kEpidermis), 0.0);
  }
  // Row 3 (z 1.5 … 2.0, depths 0.4125 … 0.7875): planes at depths 0.7875, 0.6625 are below a, 0.5375,
  // 0.4125 in it.
  for (std::size_t e = 0; e < r.model.elements.voxel.size(); ++e)
    if (r.index(e)[2] == 3) {
      EXPECT_DOUBLE_EQ(r.weight(e, kLayerA), 0.5);
    }
}

TEST(LayerMaterials, OverlappingLayersBlendHalfAndHalf) {
  // Top at z = 4; layers a (depth 0 … 2) and b (1 … 3) overlap on depths 1 … 2, i.e. z 2 … 3.
  const std::vector<test::TestVolume> volumes{{test::makeBox({0, 0, 0}, {4, 4, 4}, "skin"), 0}};
  const LayerMaterialSetup setup = testSetup({{"a", kLayerA, 0.0, 2.0}, {"b", kLayerB, 1.0, 3.0}}, 1);
  const LayerRun r = run(volumes, topSquare(-3, 7, 4), test::cubes(0.5), setup);
  for (std::size_t e = 0; e < r.model.elements.voxel.size(); ++e) {
    const double z = 0.5 * r.index(e)[2] + 0.25;  // voxel centre; voxel planes are the boundaries
    const double a = z > 2 ? (z > 3 ? 1.0 : 0.5) : 0.0;
    const double b = z > 1 && z < 3 ? (z > 2 ? 0.5 : 1.0) : 0.0;
    SCOPED_TRACE(::testing::Message() << "element centre z " << z);
    EXPECT_NEAR(r.weight(e, kLayerA), a, 1e-12);
    EXPECT_NEAR(r.weight(e, kLayerB), b, 1e-12);
    EXPECT_NEAR(r.weight(e, kBase), 1.0 - a - b, 1e-12);
  }
}

TEST(LayerMaterials, AMuscleInsideTheDermisKeepsItsMaterial) {
  // The layer spans depths 0 … 2 (z 2 … 4); the muscle box z 2.5 … 3.5 lies inside it.
  const std::vector<test::TestVolume> volumes{{test::makeBox({0, 0, 0}, {4, 4, 4}, "skin"), 0},
                                              {test::makeBox({1, 1, 2.5}, {3, 3, 3.5}, "muscle"), 1}};
  const LayerMaterialSetup setup = testSetup({{"dermis", kLayerA, 0.0, 2.0}}, 2);
  const LayerRun r = run(volumes, topSquare(-3, 7, 4), test::cubes(0.5), setup);
  int muscleElements = 0;
  for (std::size_t e = 0; e < r.model.elements.voxel.size(); ++e) {
    const auto& v = r.index(e);
    const Vector3d centre = (Vector3d(v[0], v[1], v[2]) + Vector3d::Constant(0.5)) * 0.5;
    const bool inMuscle =
        centre.x() > 1 && centre.x() < 3 && centre.y() > 1 && centre.y() < 3 && centre.z() > 2.5 && centre.z() < 3.5;
    const bool inDermis = centre.z() > 2;
    muscleElements += inMuscle;
    EXPECT_NEAR(r.weight(e, kMuscle), inMuscle ? 1.0 : 0.0, 1e-12);
    EXPECT_NEAR(r.weight(e, kLayerA), inDermis && !inMuscle ? 1.0 : 0.0, 1e-12);
    EXPECT_NEAR(r.weight(e, kBase), !inDermis ? 1.0 : 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(r.materials.shearModulus[e], setup.materials[inMuscle   ? kMuscle
                                                                  : inDermis ? kLayerA
                                                                             : kBase]
                                                      .shearModulus());
  }
  EXPECT_EQ(muscleElements, 4 * 4 * 2);
}

// Figure 6 on a 4 × 4 × 2.2 mm block at 1 mm voxels (n = 4). Its grid has three rows of voxels; row 2
// (z 2 … 3) has a quarter of its samples inside and no elements. t = 0.1 mm, e_avg = 1 mm: t / e_avg = 0.1.
struct TypesCase {
  double surface;  ///< height of the outer surface
  int rowOneType, rowZeroType;
  std::int64_t typeTwo;
};

class EpidermisTypes : public ::testing::TestWithParam<TypesCase> {};

TEST_P(EpidermisTypes, TypesAndWeightsOfARowOfElements) {
  const TypesCase c = GetParam();
  const std::vector<test::TestVolume> volumes{{test::makeBox({0, 0, 0}, {4, 4, 2.2}, "skin"), 0}};
  LayerMaterialSetup setup = testSetup({}, 1);
  setup.epidermisMaterial = kEpidermis;
  setup.epidermisThickness = 0.1;
  const LayerRun r = run(volumes, topSquare(-3, 7, c.surface), test::cubes(1.0), setup);
  ASSERT_EQ(r.model.elements.voxel.size(), 32u);
  EXPECT_EQ(r.stats.typeTwo, c.typeTwo);
  for (std::size_t e = 0; e < 32; ++e) {
    const int row = r.index(e)[2];
    const int type = row == 1 ? c.rowOneType : c.rowZeroType;
    SCOPED_TRACE(::testing::Message() << "row " << row);
    EXPECT_EQ(int(r.materials.epidermisType[e]), type);
    EXPECT_NEAR(r.weight(e, kEpidermis), type ? 0.1 : 0.0, 1e-15);
    EXPECT_NEAR(r.weight(e, kBase), type ? 0.9 : 1.0, 1e-15);
    const double mu =
        type ? 0.9 * setup.materials[kBase].shearModulus() + 0.1 * setup.materials[kEpidermis].shearModulus()
             : setup.materials[kBase].shearModulus();
    EXPECT_NEAR(r.materials.shearModulus[e], mu, 1e-12 * mu);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Figure6, EpidermisTypes,
    ::testing::Values(
        // The surface crosses row 2 only: its 16 voxels are type 2, and the elements below them type 3.
        TypesCase{2.2, 3, 0, 16},
        // The surface crosses row 1: its elements are type 1, and nothing is type 2.
        TypesCase{1.5, 1, 0, 0},
        // The surface lies on the plane between rows 1 and 2 and touches both: row 1 is type 1 (which
        // wins over type 3), row 2 is type 2.
        TypesCase{2.0, 1, 0, 16},
        // The surface on the plane between rows 0 and 1: both rows are type 1.
        TypesCase{1.0, 1, 1, 0}));

TEST(LayerMaterials, ChunksGiveTheWholeRunsBitsForOwnedElements) {
  const std::vector<test::TestVolume> volumes{{test::makeSphere({0, 0, 0}, 10, 4, "skin"), 0},
                                              {test::makeBox({-3, -3, 4}, {3, 3, 8}, "muscle"), 1}};
  LayerMaterialSetup setup = testSetup({{"a", kLayerA, 0.3, 1.5}, {"b", kLayerB, 1.2, 2.0}}, 2);
  setup.epidermisMaterial = kEpidermis;
  setup.epidermisThickness = 0.05;
  const SurfaceMesh outer = test::makeSphere({0, 0, 0}, 10, 4, "outer");
  const LayerRun whole = run(volumes, outer, test::cubes(0.5, 2), setup);
  std::map<std::array<std::int32_t, 3>, std::size_t> element;
  for (std::size_t e = 0; e < whole.model.elements.voxel.size(); ++e) element[whole.index(e)] = e;
  std::size_t compared = 0;
  for (int c = 0; c < 4; ++c) {
    const LayerRun chunk = run(volumes, outer, test::cubes(0.5, 2), setup, ChunkSpec{c, 4});
    for (std::size_t e = 0; e < chunk.model.elements.voxel.size(); ++e) {
      if (!chunk.model.elements.owned[e]) continue;
      const std::size_t w = element.at(chunk.index(e));
      ++compared;
      ASSERT_EQ(int(chunk.materials.epidermisType[e]), int(whole.materials.epidermisType[w]));
      for (int m = 0; m < 5; ++m) ASSERT_EQ(chunk.weight(e, m), whole.weight(w, m));
      ASSERT_EQ(chunk.materials.bulkModulus[e], whole.materials.bulkModulus[w]);
    }
  }
  EXPECT_EQ(compared, whole.model.elements.voxel.size());
  EXPECT_GT(whole.stats.typeOne, 0);
}

}  // namespace
}  // namespace hexflesh
