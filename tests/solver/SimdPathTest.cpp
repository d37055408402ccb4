// The CPU backend's SIMD passes (SimdPasses.h) against its scalar passes, bit for bit: on the
// scenes of the analytic solver tests (stretch, shear, bending, film wrinkling), on the skin block after
// 1,000 steps and on a model with muscles of 0 to 3 fibres per element, sliding, rigid, loaded and
// anchored nodes; each path forced by HEXFLESH_SIMD, as a user forces it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "FilmStrip.h"
#include "SolverTestSupport.h"
#include "hexflesh/util/Error.h"

namespace hexflesh::solver {
namespace {

using testing::expectSimdPathsBitwiseEqual;
using testing::ScopedSimdPath;
using testing::supportedSimdPaths;

TEST(SimdPaths, HexfleshSimdChoosesThePathAndRefusesWhatItDoesNotKnow) {
  const SolverModel model = makeSkinBlockModel({8, 8, 4}, 0.5);
  for (const SimdPath path : supportedSimdPaths()) {
    const ScopedSimdPath forced(simdPathName(path));
    const Solver solver(model, Scenario{}, BackendKind::Cpu);
    EXPECT_EQ(solver.backendDescription().find("avx") != std::string::npos, path != SimdPath::Scalar)
        << solver.backendDescription();
    EXPECT_EQ(simdLanes(path), path == SimdPath::Avx512 ? 16 : path == SimdPath::Avx2 ? 8 : 1);
  }
  {
    const ScopedSimdPath unset(nullptr);
    EXPECT_EQ(simdPathFromEnvironment(), widestSimdPath());
    EXPECT_EQ(parseSimdPath("auto"), widestSimdPath());
    EXPECT_EQ(widestSimdPath(), supportedSimdPaths().front());
  }
  {
    const ScopedSimdPath unknown("sse9");
    try {
      const Solver solver(model, Scenario{}, BackendKind::Cpu);
      FAIL() << "HEXFLESH_SIMD=sse9 was taken";
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find("HEXFLESH_SIMD=sse9: expected auto, avx512, avx2 or scalar"),
                std::string::npos)
          << error.what();
    }
  }
  for (const SimdPath path : {SimdPath::Avx512, SimdPath::Avx2}) {
    if (!simdPathSupported(path)) {
      EXPECT_THROW(parseSimdPath(simdPathName(path)), Error) << simdPathName(path);
    }
  }
}

TEST(SimdPaths, TheAnalyticTestsScenesRunBitwiseAsOnTheScalarPath) {
  if (supportedSimdPaths().size() == 1) GTEST_SKIP() << "this CPU has neither AVX2 nor AVX-512";
  Scenario damped;
  damped.damping = 8.0;
  // 1.05, not the analytic test's 1.15: the first step moves the far face by the whole stretch, and
  // 1.2 mm in one step inverts the 1 mm elements of this longer box.
  expectSimdPathsBitwiseEqual("uniaxial stretch", testing::stretchedBox(8, 0.1, 1.0, 1.05), damped, 400);

  Scenario shear;
  const SolverModel sheared = testing::shearedBox(8, 0.1, 1.0, 0.2, shear);
  expectSimdPathsBitwiseEqual("simple shear", sheared, shear, 400);

  BoxModelOptions options;
  options.voxels = {9, 8, 8};
  options.mu = 0.1;
  options.kappa = 1.0;
  const SolverModel block = makeBoxModel(options);
  expectSimdPathsBitwiseEqual("bending and twist, undamped", block, Scenario{}, 500,
                              testing::bentAndTwisted(block, 4.0));

  using namespace testing::film;
  expectSimdPathsBitwiseEqual("film on a substrate at 1.3 critical strains", filmStrip(),
                              filmCompression(1.3 * criticalStrain()), 3000);
}

TEST(SimdPaths, TheSkinBlockAfterAThousandStepsIsBitwiseTheScalarPaths) {
  if (supportedSimdPaths().size() == 1) GTEST_SKIP() << "this CPU has neither AVX2 nor AVX-512";
  expectSimdPathsBitwiseEqual("skin block", makeSkinBlockModel({30, 30, 9}, 0.5),
                              parseScenario(skinBlockScenarioJson(1e9, 2.0, 0.0), "test"), 1000);
}

TEST(SimdPaths, MixedFibreCountsAndEveryKindOfNodeRunBitwiseAsOnTheScalarPath) {
  if (supportedSimdPaths().size() == 1) GTEST_SKIP() << "this CPU has neither AVX2 nor AVX-512";
  // 1,368 elements: 85 batches of 16 and a tail of 8 that the scalar pass takes.
  BoxModelOptions options;
  options.voxels = {19, 12, 6};
  options.voxelSize = {0.9, 1.0, 0.8};
  SolverModel model = makeBoxModel(options);
  testing::prepareNodeArrays(model);
  // Every lane its own moduli, and 0, 1, 2 or 3 fibres in turn; "idle" is never activated, so its
  // lanes carry a stress of 0 beside active ones.
  model.muscles = {{"a", 0.05}, {"b", 0.2}, {"idle", 0.1}};
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    model.mu[e] = 0.05 * (1.0 + 0.3 * double((e * 7) % 5));
    model.kappa[e] = 2.0 * (1.0 + 0.2 * double((e * 3) % 4));
    const double t = 0.37 * double(e);
    const std::array<double, 3> along{std::cos(t), std::sin(t) * 0.6, std::sin(t) * 0.8};
    for (std::int32_t m = 0; m < std::int32_t(e % 4); ++m)
      model.fibres.push_back({std::int32_t(e), m, 0.3 + 0.2 * m, m == 1 ? std::array<double, 3>{0, 0, 1} : along});
  }
  const std::array<double, 3> centre{8.0, 6.0, -30.0};
  const double radius = 30.0;
  const auto sphere = [&](double x, double y, double z) {
    return std::sqrt((x - centre[0]) * (x - centre[0]) + (y - centre[1]) * (y - centre[1]) +
                     (z - centre[2]) * (z - centre[2])) -
           radius;
  };
  model.slidingSurfaces.push_back(
      sampleDistanceField("sphere", {-2, -2, -2}, {0.25, 0.25, 0.25}, {90, 60, 20}, sphere));
  model.loadGroupNames = {"top"};
  model.elasticAnchorStiffness.assign(model.nodeCount(), 0.0);
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto& ijk = model.nodeIjk[n];
    const auto X = model.nodePosition(n);
    if (ijk[0] == 0) {
      model.nodeKind[n] = NodeKindCode::Rigid;
    } else if (ijk[2] == 0) {
      model.nodeKind[n] = NodeKindCode::Sliding;
      model.slidingSurface[n] = 0;
      model.slidingDistance[n] = sphere(X[0], X[1], X[2]);
    } else if (ijk[2] == options.voxels[2]) {
      model.loadGroup[n] = 0;
    }
    if (model.nodeKind[n] != NodeKindCode::Rigid && n % 5 == 0) model.elasticAnchorStiffness[n] = 0.02;
  }
  validateModel(model, "mixed block");
  Scenario scenario;
  scenario.damping = 1.0;
  scenario.gravity = {0.02, 0.01, -0.03};
  scenario.activations["a"] = PiecewiseLinearCurve{{0.0, 0.5}, {{0, 0, 0}, {1.0, 0, 0}}};
  scenario.activations["b"] = PiecewiseLinearCurve{{0.0, 0.5}, {{0, 0, 0}, {0.5, 0, 0}}};
  scenario.loads["top"] = PiecewiseLinearCurve{{0.0, 1.0}, {{0, 0, 0}, {0, 1e-4, -2e-4}}};
  // From a bent and twisted state of strains near 20%, far from the rest state's J = 1.
  expectSimdPathsBitwiseEqual("mixed block", model, scenario, 1000, testing::bentAndTwisted(model, 20.0));
}

}  // namespace
}  // namespace hexflesh::solver
