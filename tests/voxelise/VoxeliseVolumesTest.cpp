#include "hexflesh/sampling/VoxeliseVolumes.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "TestMeshes.h"
#include "voxelise/VoxeliseHarness.h"

namespace hexflesh {
namespace {

using test::cubes;
using test::makeBox;
using test::makeSphere;
using test::voxelise;

double weightOf(const VoxelModel& model, std::size_t row, std::size_t volume) {
  return model.voxels.volumeWeights[row * model.volumeCount() + volume];
}

TEST(Voxelise, SphereVolumeWithinOnePercent) {
  const double radius = 10.0;  // voxels of 1 mm
  const SurfaceMesh sphere = makeSphere({0.3, -0.2, 0.1}, radius, 5);
  const VoxelModel model = voxelise({{sphere, 0}}, cubes(1.0, 4));
  double volume = 0;
  for (std::size_t row = 0; row < model.voxels.index.size(); ++row) volume += model.fraction(row);
  const double exact = 4.0 / 3.0 * M_PI * radius * radius * radius;
  EXPECT_NEAR(volume, exact, 0.01 * exact);
  // The sampled volume also matches the polyhedron's own volume, which lies slightly inside the sphere.
  EXPECT_NEAR(volume, test::enclosedVolume(sphere), 0.005 * exact);
}

TEST(Voxelise, BoxOnVoxelFacesGivesFractionsOfExactlyOneAndDiagonalsDoNotBreakParity) {
  // Faces on voxel faces; every face is split along a diagonal that rows of samples pass through.
  GridSpec grid = cubes(1.0, 4);
  grid.origin = std::array<double, 3>{-2, -2, -2};
  const VoxelModel model = voxelise({{makeBox({0, 0, 0}, {4, 4, 4}), 0}}, grid);
  ASSERT_EQ(model.voxels.index.size(), 64u);
  for (std::size_t row = 0; row < 64; ++row) {
    EXPECT_EQ(model.voxels.insideSamples[row], 64u);
    EXPECT_EQ(weightOf(model, row, 0), 1.0);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(model.voxels.index[row][a], 2);
      EXPECT_LT(model.voxels.index[row][a], 6);
    }
  }
  EXPECT_EQ(model.elements.voxel.size(), 64u);
  EXPECT_EQ(model.nodeIndex.size(), 125u);
}

TEST(Voxelise, SkinBlockOfThePaperHasItsElementAndNodeCounts) {
  const VoxelModel model = voxelise({{makeBox({0, 0, 0}, {60, 60, 4.5}), 0}}, cubes(0.5, 4));
  EXPECT_EQ(model.frame.voxels, (std::array<std::int32_t, 3>{120, 120, 9}));
  EXPECT_EQ(model.elements.voxel.size(), 129600u);
  EXPECT_EQ(model.nodeIndex.size(), 146410u);
}

TEST(Voxelise, MuscleInsideSkinOverwritesIt) {
  const VoxelModel model = voxelise(
      {{makeBox({0, 0, 0}, {10, 10, 10}, "skin"), 0}, {makeBox({2, 2, 2}, {5, 5, 5}, "muscle"), 1}}, cubes(1.0));
  int muscleVoxels = 0;
  for (std::size_t row = 0; row < model.voxels.index.size(); ++row) {
    const auto& v = model.voxels.index[row];
    const bool inMuscle = v[0] >= 2 && v[0] < 5 && v[1] >= 2 && v[1] < 5 && v[2] >= 2 && v[2] < 5;
    EXPECT_EQ(weightOf(model, row, 1), inMuscle ? 1.0 : 0.0);
    EXPECT_EQ(weightOf(model, row, 0), inMuscle ? 0.0 : 1.0);
    muscleVoxels += inMuscle;
  }
  EXPECT_EQ(muscleVoxels, 27);
  EXPECT_EQ(model.voxels.index.size(), 1000u);
}

TEST(Voxelise, MusclePokingOutOfTheSkinIsIgnoredOutside) {
  const VoxelModel model = voxelise(
      {{makeBox({0, 0, 0}, {10, 10, 10}, "skin"), 0}, {makeBox({8, 2, 2}, {14, 5, 5}, "muscle"), 1}}, cubes(1.0));
  EXPECT_EQ(model.frame.voxels, (std::array<std::int32_t, 3>{10, 10, 10}));  // the grid covers level 0 only
  double muscle = 0;
  for (std::size_t row = 0; row < model.voxels.index.size(); ++row) muscle += weightOf(model, row, 1);
  EXPECT_EQ(muscle, 2.0 * 3 * 3);  // only the part from x = 8 to 10 is inside the skin
}

TEST(Voxelise, OverlappingSameLevelVolumesBlendHalfAndHalfInTheLens) {
  const VoxelModel model = voxelise({{makeBox({0, 0, 0}, {10, 4, 4}, "skin"), 0},
                                     {makeBox({2, 0, 0}, {6, 4, 4}, "a"), 1},
                                     {makeBox({4, 0, 0}, {8, 4, 4}, "b"), 1}},
                                    cubes(1.0));
  for (std::size_t row = 0; row < model.voxels.index.size(); ++row) {
    const int x = model.voxels.index[row][0];
    const double a = weightOf(model, row, 1), b = weightOf(model, row, 2);
    if (x >= 4 && x < 6) {
      EXPECT_EQ(a, 0.5);
      EXPECT_EQ(b, 0.5);
    } else {
      EXPECT_EQ(a, x >= 2 && x < 4 ? 1.0 : 0.0);
      EXPECT_EQ(b, x >= 6 && x < 8 ? 1.0 : 0.0);
    }
    EXPECT_DOUBLE_EQ(weightOf(model, row, 0) + a + b, 1.0);
  }
}

TEST(Voxelise, CuboidVoxels) {
  GridSpec grid;
  grid.voxelSize = {1.0, 0.5, 2.0};
  const VoxelModel model = voxelise({{makeBox({0, 0, 0}, {3, 3, 4}), 0}}, grid);
  EXPECT_EQ(model.frame.voxels, (std::array<std::int32_t, 3>{3, 6, 2}));
  EXPECT_EQ(model.elements.voxel.size(), 36u);
  EXPECT_EQ(model.nodeIndex.size(), 4u * 7u * 3u);
}

TEST(Voxelise, ThresholdSelectsVoxelsByFraction) {
  const SurfaceMesh sphere = makeSphere({0, 0, 0}, 6.0, 4);
  for (double threshold : {0.0, 0.25, 0.5, 0.9}) {
    const VoxelModel model = voxelise({{sphere, 0}}, cubes(1.0, 4, threshold));
    std::size_t expected = 0;
    for (std::size_t row = 0; row < model.voxels.index.size(); ++row) {
      const bool element = model.fraction(row) > threshold;
      expected += element;
      EXPECT_EQ(model.voxels.element[row] >= 0, element);
    }
    EXPECT_EQ(model.elements.voxel.size(), expected);
    EXPECT_GT(expected, 0u);
  }
}

void expectSameTables(const VoxelModel& a, const VoxelModel& b) {
  EXPECT_EQ(a.voxels.index, b.voxels.index);
  EXPECT_EQ(a.voxels.insideSamples, b.voxels.insideSamples);
  EXPECT_EQ(a.voxels.volumeWeights, b.voxels.volumeWeights);  // bitwise: operator== on doubles
  EXPECT_EQ(a.voxels.element, b.voxels.element);
  EXPECT_EQ(a.elements.voxel, b.elements.voxel);
  EXPECT_EQ(a.elements.nodes, b.elements.nodes);
  EXPECT_EQ(a.nodeIndex, b.nodeIndex);
}

std::vector<test::TestVolume> layeredScene() {
  // Three overlapping volumes with a non-trivial blend, and a box edge on a chunk boundary.
  return {{makeSphere({0, 0, 0}, 9.0, 4, "skin"), 0},
          {makeSphere({2, 0, 0}, 4.0, 3, "muscle_a"), 1},
          {makeSphere({-1.5, 1, 0}, 3.5, 3, "muscle_b"), 1}};
}

TEST(Voxelise, OneAndTwoThreadsGiveBitwiseEqualTables) {
  VoxelModel one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = voxelise(layeredScene(), cubes(0.5, 3));
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = voxelise(layeredScene(), cubes(0.5, 3));
  }
  expectSameTables(one, two);
}

TEST(Voxelise, ChunkedAndMergedEqualsWhole) {
  const VoxelModel whole = voxelise(layeredScene(), cubes(0.5, 3));
  for (int count : {2, 3, 5}) {
    std::vector<VoxelModel> chunks;
    for (int c = 0; c < count; ++c) chunks.push_back(voxelise(layeredScene(), cubes(0.5, 3), ChunkSpec{c, count}));
    // A chunk computes its halo too, and agrees with the whole run there.
    EXPECT_NE(chunks[0].box, chunks[0].owned);
    expectSameTables(mergeVoxelModels(chunks), whole);
  }
}

}  // namespace
}  // namespace hexflesh
