// The sparse sliding field (docs/solver.md, "slidingSurfaces"): the kernels' lookup through the brick
// table against a search of the bricks in double, missing bricks, the table's box and its linear
// extension, the checks on a field read from model.h5, and the refusal of older model files.
#include <gtest/gtest.h>

#include <fmt/core.h>

#include <cmath>
#include <random>

#include "Scratch.h"
#include "SolverTestSupport.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/SlidingFieldTable.h"
#include "hexflesh/solver/SyntheticModels.h"

namespace hexflesh::solver {
namespace {

/// A curved field, d = |x − c| − 3, whose bricks reach from sample (−16, −8, 0) on, those farther than
/// 1 mm from the sphere left out.
SlidingSurfaceField sphereField() {
  SlidingSurfaceField field = sampleDistanceField(
      "sphere", {-4.1, -2.05, -0.3}, {0.25, 0.25, 0.25}, {40, 33, 29},
      [](double x, double y, double z) {
        return std::sqrt((x - 1) * (x - 1) + (y - 2) * (y - 2) + (z - 3) * (z - 3)) - 3;
      },
      1.0);
  // Shift the samples' indices (not their positions) so that the bricks start at negative indices.
  for (auto& origin : field.brickOrigin) {
    origin[0] -= 16;
    origin[1] -= 8;
  }
  for (int axis = 0; axis < 2; ++axis) field.origin[axis] += (axis == 0 ? 16 : 8) * 0.25;
  return field;
}

TEST(SparseDistanceField, TheKernelsLookupIsTheBricksTrilinearValueAndMissingBricksReadTheBackground) {
  const SlidingSurfaceField field = sphereField();
  ASSERT_EQ(slidingFieldProblem(field), "");
  const SlidingFieldTable table = buildSlidingFieldTable(field);
  // Of the 5 × 5 × 4 bricks of the box, those whose samples all lie more than 1 mm from the sphere are missing.
  EXPECT_EQ(table.brickCounts, (std::array<std::int32_t, 3>{5, 5, 4}));
  EXPECT_LT(field.brickOrigin.size(), 100u);
  EXPECT_GT(field.brickOrigin.size(), 20u);
  EXPECT_EQ(table.firstSample, (std::array<std::int32_t, 3>{-16, -8, 0}));

  std::mt19937 random(7);
  std::uniform_real_distribution<double> x(-4.5, 6.5), y(-2.5, 6.5), z(-0.8, 8.0);
  int missing = 0, beyond = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const std::array<double, 3> p{x(random), y(random), z(random)};
    const double expected = testing::fieldValue(field, p);  // the bricks searched, in double
    Vec3 offset;
    const SlidingAnchor anchor = slidingAnchorAt(field, table, p, &offset);
    Vec3 gradient;
    const float value = sampleDistanceNear(fieldView(field, table), anchor.cell, offset, &gradient);
    ASSERT_NEAR(value, expected, 2e-6 * (1 + std::abs(expected))) << p[0] << " " << p[1] << " " << p[2];
    // The gradient is the interpolant's: central differences of the double reference.
    const double h = 1e-4;
    for (int axis = 0; axis < 3; ++axis) {
      std::array<double, 3> up = p, down = p;
      up[axis] += h;
      down[axis] -= h;
      if (std::floor((up[axis] - field.origin[axis]) / 0.25) != std::floor((down[axis] - field.origin[axis]) / 0.25))
        continue;  // across a cell face the interpolant's derivative jumps
      ASSERT_NEAR(gradient[axis], (testing::fieldValue(field, up) - testing::fieldValue(field, down)) / (2 * h), 2e-3)
          << "axis " << axis << " at " << p[0] << " " << p[1] << " " << p[2];
    }
    missing += value == field.background;
    beyond += p[0] > field.origin[0] + (-16 + 5 * 8 - 1) * 0.25;
  }
  EXPECT_GT(missing, 1000) << "points whose eight samples all lie in missing bricks";
  EXPECT_GT(beyond, 500) << "points beyond the table's box, on its linear extension";
}

TEST(SparseDistanceField, AFieldsBricksAreCheckedNamingTheSurface) {
  const auto expectProblem = [](const std::function<void(SlidingSurfaceField&)>& damage, const std::string& words) {
    SlidingSurfaceField field = sphereField();
    damage(field);
    SolverModel model = makeBoxModel({});
    testing::prepareNodeArrays(model);
    model.slidingSurfaces = {field};
    const std::string message = test::errorMessageOf([&] { validateModel(model, "m.h5"); });
    EXPECT_EQ(message.rfind("m.h5: sliding surface 'sphere' ", 0), 0u) << message;
    EXPECT_NE(message.find(words), std::string::npos) << message;
  };
  expectProblem([](SlidingSurfaceField& f) { f.brickOrigin[3][1] += 4; }, "brick 3 starts at sample");
  expectProblem([](SlidingSurfaceField& f) { std::swap(f.brickOrigin[3], f.brickOrigin[4]); },
                "brick 4 does not follow brick 3");
  expectProblem([](SlidingSurfaceField& f) { f.brickOrigin[4] = f.brickOrigin[3]; }, "brick 4 does not follow brick 3");
  expectProblem([](SlidingSurfaceField& f) { f.values.pop_back(); }, "values for");
  expectProblem([](SlidingSurfaceField& f) { f.values[600] = std::nanf(""); }, "not finite in brick 1");
  expectProblem([](SlidingSurfaceField& f) { f.spacing[2] = 0; }, "spacing that is not positive");
  expectProblem([](SlidingSurfaceField& f) { f.background = INFINITY; }, "background that is not finite");
  expectProblem([](SlidingSurfaceField& f) { f.brickOrigin.back()[0] = 1 << 27; }, "more than the");
  expectProblem(
      [](SlidingSurfaceField& f) {
        f.brickOrigin.clear();
        f.values.clear();
      },
      "has no bricks");
}

TEST(ModelFile, ModelsOfEarlierFormatVersionsAreRefusedWithWhatToRun) {
  const auto folder = test::scratchFolder();
  for (const std::int64_t version : {1, 2, 3}) {
    const auto path = folder / fmt::format("v{}.h5", version);
    {
      TableFile file(path, TableFile::Mode::Create);
      file.setAttribute("/", "format", std::string("hexflesh-model"));
      file.setAttribute("/", "formatVersion", version);
    }
    const std::string message = test::errorMessageOf([&] { readModel(path); });
    EXPECT_EQ(message, fmt::format("{}: model format version {}, this solver reads version 4; run hexflesh-assemble "
                                   "again",
                                   path.string(), version));
  }
}

}  // namespace
}  // namespace hexflesh::solver
