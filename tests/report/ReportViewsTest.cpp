// The report's choices that need no renderer, on synthetic models with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "hexflesh/report/ReportInputs.h"
#include "hexflesh/report/ReportViews.h"
#include "hexflesh/solver/SyntheticModels.h"
#include "hexflesh/util/Error.h"

namespace hexflesh::report {
namespace {

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

TEST(ReportViews, CutGoesAcrossTheLongestAxisThroughTheCentreWithUpVertical) {
  const Box block{{0, 0, 0}, {60, 60, 4.5}};
  const CutPlane cut = chooseCut(block, std::nullopt, std::nullopt, {0, 0, 1});
  EXPECT_EQ(cut.axis, 0);  // x and y tie: the first
  EXPECT_DOUBLE_EQ(cut.at, 30);
  EXPECT_EQ(cut.vertical, 2);
  EXPECT_EQ(cut.horizontal, 1);
  const CutPlane tall = chooseCut(Box{{0, 0, 0}, {10, 40, 20}}, std::nullopt, std::nullopt, {0, 0, 1});
  EXPECT_EQ(tall.axis, 1);
  EXPECT_EQ(tall.vertical, 2);
  EXPECT_EQ(tall.horizontal, 0);
  const CutPlane given = chooseCut(block, 2, 1.0, {0, 0, 1});
  EXPECT_EQ(given.axis, 2);
  EXPECT_DOUBLE_EQ(given.at, 1.0);
  EXPECT_THROW(chooseCut(block, 2, 5.0, {0, 0, 1}), Error);
}

TEST(ReportViews, CutElementsAreExactlyTheVoxelLayerHoldingThePlane) {
  const solver::SolverModel model = solver::makeSkinBlockModel({6, 5, 3}, 1.0);
  for (const double at : {0.0, 2.5, 3.0, 6.0}) {
    const auto elements = cutElements(model, {0, at, 1, 2});
    const std::int32_t layer = std::min(5, static_cast<std::int32_t>(std::floor(at)));
    std::set<std::int32_t> expected;
    for (std::size_t e = 0; e < model.elementCount(); ++e) {
      const auto corner = model.nodePosition(model.elementNodes[e][0]);
      if (corner[0] <= at && at < corner[0] + 1.0) expected.insert(e);
      if (at == 6.0 && corner[0] == 5.0) expected.insert(e);  // the far face belongs to the last layer
    }
    EXPECT_EQ(std::set<std::int32_t>(elements.begin(), elements.end()), expected) << "at " << at;
    EXPECT_EQ(elements.size(), 5u * 3u) << "layer " << layer;
  }
}

TEST(ReportViews, CameraLooksFromTheSideTheSurfaceFacesRaised) {
  const solver::SolverModel block = solver::makeSkinBlockModel({6, 5, 3}, 1.0);
  const auto facing = facingDirection(block);  // the top face
  ASSERT_TRUE(facing);
  EXPECT_NEAR((*facing)[2], 1.0, 1e-12);
  const ViewDirection top = chooseView(facing, std::nullopt, {0, 0, 1});
  EXPECT_NEAR(top.towardsCamera[2], std::sin(55 * M_PI / 180), 1e-12);
  EXPECT_LT(top.towardsCamera[1], 0);  // from the front (−y)
  EXPECT_NEAR(dot(top.up, top.towardsCamera), 0, 1e-12);
  EXPECT_GT(top.up[2], 0);
  const ViewDirection front = chooseView(Vec3{0, -1, 0}, std::nullopt, {0, 0, 1});
  EXPECT_NEAR(front.towardsCamera[1], -std::cos(20 * M_PI / 180), 1e-12);
  EXPECT_NEAR(front.towardsCamera[2], std::sin(20 * M_PI / 180), 1e-12);
  const ViewDirection given = chooseView(facing, Vec3{0, 0, 2}, {0, 1, 1});
  EXPECT_EQ(given.towardsCamera, (Vec3{0, 0, 1}));
  EXPECT_NEAR(given.up[1], 1.0, 1e-12);
  EXPECT_THROW(chooseView(facing, Vec3{0, 0, 1}, {0, 0, 3}), Error);
}

TEST(ReportViews, FibreGlyphsTakeOnePerLatticeCellWithinTheLimit) {
  // The synthetic block's muscle fills its bottom layer, fibres along x.
  const solver::SolverModel model = solver::makeSkinBlockModel({40, 10, 3}, 0.5);
  int stride = 0;
  const auto glyphs = chooseFibreGlyphs(model, 0.5, 10, 1000, &stride);
  EXPECT_EQ(stride, 4);  // 40 voxels along the longest extent, 10 glyphs
  std::set<std::array<std::int32_t, 3>> cells;
  for (const FibreGlyph& glyph : glyphs) {
    const auto ijk = model.nodeIjk[model.elementNodes[glyph.element][0]];
    EXPECT_TRUE(cells.insert({ijk[0] / 4, ijk[1] / 4, ijk[2] / 4}).second) << "two glyphs in one cell";
    EXPECT_NEAR(glyph.direction[0], 1.0, 1e-12);
  }
  std::set<std::array<std::int32_t, 3>> muscleCells;
  for (const auto& fibre : model.fibres) {
    const auto ijk = model.nodeIjk[model.elementNodes[fibre.element][0]];
    muscleCells.insert({ijk[0] / 4, ijk[1] / 4, ijk[2] / 4});
  }
  EXPECT_EQ(cells, muscleCells);  // every cell the muscle reaches has its glyph
  const auto few = chooseFibreGlyphs(model, 0.5, 10, 5, &stride);
  EXPECT_LE(few.size(), 5u);
}

TEST(ReportViews, UniformStressIsTheSameAtEverySkinVertex) {
  const solver::SolverModel model = solver::makeSkinBlockModel({6, 5, 3}, 1.0);
  ASSERT_FALSE(model.boundSurfaces.empty());
  const auto stress = surfaceStress(model, model.boundSurfaces[0], std::vector<float>(model.elementCount(), 0.25f));
  for (double value : stress) EXPECT_NEAR(value, 0.25, 1e-7);
}

TEST(ReportViews, StressAtAVertexIsTheTrilinearMeanOfItsElementsNodes) {
  solver::SolverModel model = solver::makeBoxModel({{2, 1, 1}, {1, 1, 1}, {0, 0, 0}});
  // Element 0 spans x 0..1, element 1 x 1..2; a vertex at the centre of element 0.
  solver::BoundSurface surface;
  const std::int32_t left = model.nodePosition(model.elementNodes[0][0])[0] == 0 ? 0 : 1;
  surface.element = {left};
  surface.weights = {{0.5, 0.5, 0.5}};
  std::vector<float> vonMises(2);
  vonMises[left] = 1.0f;
  vonMises[1 - left] = 3.0f;
  // The left face's nodes belong to the left element only (1), the middle ones to both (2).
  EXPECT_NEAR(surfaceStress(model, surface, vonMises)[0], 0.5 * 1 + 0.5 * 2, 1e-12);
}

TEST(ReportViews, StressScaleIsTheRoundedUp99thPercentile) {
  std::vector<double> values;
  for (int i = 1; i <= 101; ++i) values.push_back(i * 1e-3);
  EXPECT_NEAR(stressScaleTop(values), 0.1, 1e-12);  // the 100th of 101 values: 0.100
  EXPECT_NEAR(stressScaleTop({0.01234}), 0.013, 1e-12);
  EXPECT_DOUBLE_EQ(stressScaleTop({0, 0}), 1e-6);
}

TEST(ReportInputs, MsPerStepComesFromTheLastTimingLineOfTheLog) {
  const std::string log =
      "hexflesh-simulate: simulated 1 ms in 10 steps of 0.1 ms: 1.00 s wall, 11 steps/s (90.91 ms/step, outputs "
      "included) on cpu\n"
      "hexflesh-simulate: simulated 2 ms in 20 steps of 0.1 ms: 0.42 s wall, 50 steps/s (2.5e-01 ms/step, outputs "
      "included) on cpu; 3 frames\n";
  ASSERT_TRUE(msPerStepFromLog(log));
  EXPECT_DOUBLE_EQ(*msPerStepFromLog(log), 0.25);
  EXPECT_FALSE(msPerStepFromLog("hexflesh-simulate: backend cpu\n"));
}

TEST(ReportInputs, DominantLayerSplitsTheCarrierByItsLayersMaterials) {
  // Materials: 0 stratum, 1 dermis, 2 hypodermis, 3 muscle. Carrier "skin" with the epidermis (0) and
  // one layer (1); its own material 2; muscle another volume.
  const std::vector<std::string> materials{"stratum_corneum", "dermis", "hypodermis", "muscle"};
  const std::vector<double> weights{0.6, 0.4, 0,   0,    // mostly epidermis
                                    0.1, 0.5, 0.4, 0,    // dermis
                                    0,   0.2, 0.3, 0.5,  // half muscle: other volumes
                                    0,   0.1, 0.9, 0};   // below the layers
  const std::vector<double> carrier{1, 1, 0.5, 1};
  const ElementCategories layers = dominantLayers(weights, materials, carrier, "skin", {"dermis"}, {1}, 0);
  ASSERT_EQ(layers.names.size(), 4u);
  EXPECT_EQ(layers.names[0], "epidermis (stratum_corneum)");
  EXPECT_EQ(layers.names[2], "skin below the layers");
  // Element 2: epidermis 0, dermis 0.2, the carrier's rest 0.3, other volumes 0.5.
  EXPECT_EQ(layers.ofElement, (std::vector<std::int32_t>{0, 1, 3, 2}));
}

}  // namespace
}  // namespace hexflesh::report
