// The wrinkle measure on sheets with known furrows: analytic signals through the high-pass and the dip
// finder, then flat and curved sheets with horizontal or vertical sinusoidal furrows, smooth bulges, rigid
// motions and furrows too shallow to count; then the gross vertical motion of sheets moved up below and
// down above a known height, and where it changes sign.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <optional>

#include "WrinkleSheets.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/wrinkles/WrinkleMeasure.h"

namespace hexflesh {
namespace {

using test::flatSheet;
using test::makeSheet;
using test::movedUp;

constexpr double kStep = 0.5;  // mm between sheet vertices
constexpr double kSize = 60;   // mm, the sheet's side

/// The analytic fraction of a sinusoid of wavelength λ that the high-pass keeps: 1 − exp(−2π²σ²/λ²).
double keptFraction(double wavelength, const WrinkleOptions& options) {
  const double sigma = options.lowPassSigma();
  return 1 - std::exp(-2 * M_PI * M_PI * sigma * sigma / (wavelength * wavelength));
}

/// Furrows along s (horizontal): crests at t = 0, λ, 2λ …, troughs between, 2A from crest to trough.
std::function<double(double, double)> horizontalFurrows(double amplitude, double wavelength) {
  return [=](double, double t) { return amplitude * std::cos(2 * M_PI * t / wavelength); };
}

int furrowCount(const WrinkleProfile& profile) { return int(profile.furrows.size()); }

TEST(WrinkleFrame, UpLosesItsOutwardPartAndAcrossCompletesTheFrame) {
  WrinkleOptions options;
  options.outward = {0, -2, 0};
  options.up = {0, 1, 1};
  const WrinkleFrame frame = makeWrinkleFrame(options);
  EXPECT_TRUE(frame.outward.isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_TRUE(frame.up.isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_TRUE(frame.across.isApprox(Eigen::Vector3d(1, 0, 0)));
}

TEST(WrinkleFrame, ZeroOrParallelDirectionsNameTheOption) {
  WrinkleOptions options;
  options.outward = {0, 0, 0};
  EXPECT_THROW(
      {
        try {
          makeWrinkleFrame(options);
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("--outward"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
  options.outward = {0, -1, 0};
  options.up = {0, 3, 0};
  try {
    makeWrinkleFrame(options);
    ADD_FAILURE() << "parallel directions accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("parallel"), std::string::npos) << e.what();
  }
  options.up = {0, 0, 1};
  options.window = 0.5;  // below 4 × the 0.25 mm spacing
  EXPECT_THROW(options.check(), Error);
}

TEST(HighPass, ALinearTrendLeavesNothingEvenAtTheEnds) {
  std::vector<double> arc, values;
  for (int i = 0; i <= 200; ++i) {
    arc.push_back(0.25 * i + 0.001 * i * i);  // uneven spacing, as on a curved profile
    values.push_back(3.0 - 0.4 * arc.back());
  }
  const std::vector<double> residual = highPassProfile(arc, values, WrinkleOptions{}.lowPassSigma());
  for (double r : residual) EXPECT_NEAR(r, 0.0, 1e-9);
}

TEST(HighPass, KeepsTheGaussianTransferFunctionsShareOfASinusoid) {
  const WrinkleOptions options;  // 10 mm window
  for (double wavelength : {2.5, 5.0, 10.0, 20.0}) {
    std::vector<double> arc, values;
    for (int i = 0; i <= 800; ++i) {
      arc.push_back(0.25 * i);
      values.push_back(std::cos(2 * M_PI * arc.back() / wavelength));
    }
    const std::vector<double> residual = highPassProfile(arc, values, options.lowPassSigma());
    const double kept = keptFraction(wavelength, options);
    for (std::size_t i = 0; i < arc.size(); ++i)
      if (arc[i] > 30 && arc[i] < 170) {
        ASSERT_NEAR(residual[i], kept * values[i], 1e-4) << wavelength << " at " << arc[i];
      }
  }
  EXPECT_NEAR(keptFraction(options.window, options), 0.5, 1e-12);  // the window's definition
}

TEST(ProfileDips, ProminenceIsTheDepthBelowTheLowerNeighbouringCrest) {
  const std::vector<double> values = {0, -1, 0.5, -0.2, 1, -2, 0.3};
  const std::vector<ProfileDip> dips = findProfileDips(values, 0.0);
  ASSERT_EQ(dips.size(), 3u);
  EXPECT_EQ(dips[0].sample, 1);
  EXPECT_DOUBLE_EQ(dips[0].depth, 1.0);  // the profile's start (0) is the lower crest
  EXPECT_EQ(dips[1].sample, 3);
  EXPECT_DOUBLE_EQ(dips[1].depth, 0.7);  // left crest 0.5: the walk stops at −1, lower than −0.2
  EXPECT_EQ(dips[2].sample, 5);
  EXPECT_DOUBLE_EQ(dips[2].depth, 2.3);  // right crest 0.3, the profile's end
  const std::vector<ProfileDip> deep = findProfileDips(values, 0.8);
  ASSERT_EQ(deep.size(), 2u);
  EXPECT_EQ(deep[1].sample, 5);
}

TEST(ProfileDips, FlatMinimaCountOnceAtTheirMiddleAndEndsAreNeverDips) {
  const std::vector<ProfileDip> flat = findProfileDips({1, 0, 0, 0, 2}, 0.0);
  ASSERT_EQ(flat.size(), 1u);
  EXPECT_EQ(flat[0].sample, 2);
  EXPECT_DOUBLE_EQ(flat[0].depth, 1.0);
  EXPECT_TRUE(findProfileDips({1, 0, 0}, 0.0).empty());
  EXPECT_TRUE(findProfileDips({-1, 0, 1, 2}, 0.0).empty());
}

/// Every profile of `direction` has `count` furrows of depth `depth` ± `tolerance`, at t (or s) =
/// first + k·wavelength within a sample.
void expectFurrows(const WrinkleDirection& direction, int count, double depth, double tolerance, double first,
                   double wavelength) {
  EXPECT_EQ(direction.sampledProfiles, int(direction.profiles.size()));
  for (const WrinkleProfile& profile : direction.profiles) {
    ASSERT_EQ(furrowCount(profile), count) << "profile at " << profile.position;
    for (int k = 0; k < count; ++k) {
      EXPECT_NEAR(profile.furrows[k].depth, depth, tolerance) << "profile at " << profile.position << ", furrow " << k;
      EXPECT_NEAR(profile.furrows[k].at, first + k * wavelength, 0.26) << "profile at " << profile.position;
    }
  }
  EXPECT_DOUBLE_EQ(direction.shareWithFurrow, count > 0 ? 1.0 : 0.0);
}

TEST(WrinkleMeasure, HorizontalFurrowsCountOnVerticalProfilesOnly) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const double amplitude = 0.1, wavelength = 5;
  const SurfaceMesh deformed = makeSheet(kSize, kStep, flatSheet, horizontalFurrows(amplitude, wavelength));
  const WrinkleOptions options;
  const WrinkleMeasurement m = measureWrinkles(rest, deformed, options);
  // The default region is the sheet less 5 mm each side: t in [5, 55] starts and ends on a crest, and
  // holds troughs at 7.5, 12.5, …, 52.5.
  EXPECT_DOUBLE_EQ(m.upLow, 5);
  EXPECT_DOUBLE_EQ(m.upHigh, 55);
  const double depth = 2 * amplitude * keptFraction(wavelength, options);
  expectFurrows(m.vertical, 10, depth, 0.01 * depth, 7.5, wavelength);
  expectFurrows(m.horizontal, 0, 0, 0, 0, 0);
  ASSERT_TRUE(m.vertical.meanSpacing);
  EXPECT_NEAR(*m.vertical.meanSpacing, wavelength, 0.01);
  EXPECT_NEAR(m.vertical.maxDepth, depth, 0.01 * depth);
  EXPECT_EQ(m.verdict, "horizontal_furrows");
}

TEST(WrinkleMeasure, AWindowFarAboveTheWavelengthReadsTheFullDepth) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const SurfaceMesh deformed = makeSheet(kSize, kStep, flatSheet, horizontalFurrows(0.1, 5));
  WrinkleOptions options;
  options.window = 40;
  const WrinkleMeasurement m = measureWrinkles(rest, deformed, options);
  expectFurrows(m.vertical, 10, 0.2, 0.004, 7.5, 5);
  EXPECT_EQ(m.horizontal.furrows, 0);
}

TEST(WrinkleMeasure, AMinimumWavelengthRemovesVoxelScaleReliefAndKeepsTheFurrows) {
  // Horizontal furrows (5 mm, 0.1 mm amplitude) under a relief that alternates ±0.05 mm from one sheet
  // vertex to the next in both directions, as an embedded surface following a voxel mesh does.
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const auto furrows = horizontalFurrows(0.1, 5);
  const SurfaceMesh deformed = makeSheet(kSize, kStep, flatSheet, [&](double s, double t) {
    return furrows(s, t) + 0.05 * (std::cos(2 * M_PI * s / (2 * kStep)) + std::cos(2 * M_PI * t / (2 * kStep)));
  });
  WrinkleOptions options;
  options.window = 20;
  const WrinkleMeasurement raw = measureWrinkles(rest, deformed, options);
  EXPECT_GT(raw.horizontal.meanFurrows, 40) << "the relief alone makes dips every voxel";
  options.minWavelength = 3;
  const WrinkleMeasurement m = measureWrinkles(rest, deformed, options);
  // The band-pass keeps exp(−2π²σ²/λ²) of the short low-pass less that of the window's.
  const auto transfer = [](double sigma, double wavelength) {
    return std::exp(-2 * M_PI * M_PI * sigma * sigma / (wavelength * wavelength));
  };
  const double depth = 0.2 * (transfer(options.shortPassSigma(), 5) - transfer(options.lowPassSigma(), 5));
  // 4%: the short low-pass (σ = 0.56 mm) spans few 0.25 mm samples and a sheet of 0.5 mm triangles, so
  // its discrete transfer differs from the continuous one by a few percent.
  expectFurrows(m.vertical, 10, depth, 0.04 * depth, 7.5, 5);
  expectFurrows(m.horizontal, 0, 0, 0, 0, 0);
  EXPECT_EQ(m.verdict, "horizontal_furrows");
  options.minWavelength = options.window;
  EXPECT_THROW(options.check(), Error);
}

TEST(WrinkleMeasure, VerticalFurrowsCountOnHorizontalProfilesOnly) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const SurfaceMesh deformed =
      makeSheet(kSize, kStep, flatSheet, [](double s, double) { return 0.1 * std::cos(2 * M_PI * s / 5); });
  const WrinkleOptions options;
  const WrinkleMeasurement m = measureWrinkles(rest, deformed, options);
  const double depth = 0.2 * keptFraction(5, options);
  expectFurrows(m.horizontal, 10, depth, 0.01 * depth, 7.5, 5);
  expectFurrows(m.vertical, 0, 0, 0, 0, 0);
  EXPECT_EQ(m.verdict, "vertical_furrows");
}

TEST(WrinkleMeasure, FlatSheetAndSmoothBulgeHaveNoFurrows) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const WrinkleOptions options;
  const WrinkleMeasurement still = measureWrinkles(rest, rest, options);
  EXPECT_EQ(still.vertical.furrows + still.horizontal.furrows, 0);
  EXPECT_EQ(still.verdict, "no_furrows");

  // A 3 mm bulge of 15 mm standard deviation: far wider than the window.
  const SurfaceMesh bulge = makeSheet(kSize, kStep, flatSheet, [](double s, double t) {
    return 3.0 * std::exp(-((s - 30) * (s - 30) + (t - 30) * (t - 30)) / (2 * 15.0 * 15.0));
  });
  const WrinkleMeasurement m = measureWrinkles(rest, bulge, options);
  EXPECT_EQ(m.vertical.furrows + m.horizontal.furrows, 0);
  EXPECT_NEAR(m.vertical.profiles[4].maxNormalDisplacement, 3.0, 0.01);  // the bulge was seen, and removed
  EXPECT_EQ(m.verdict, "no_furrows");
}

SurfaceMesh moved(SurfaceMesh mesh, const Eigen::Isometry3d& motion) {
  for (auto& p : mesh.vertices) p = motion * p;
  return mesh;
}

TEST(WrinkleMeasure, RigidMotionsMakeNoFurrows) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const WrinkleOptions options;
  Eigen::Isometry3d translation = Eigen::Isometry3d::Identity();
  translation.translate(Eigen::Vector3d(3, -2, 5));
  Eigen::Isometry3d rotation = Eigen::Isometry3d::Identity();
  rotation.translate(Eigen::Vector3d(1, 2, -3));
  rotation.rotate(Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d(1, 2, 3).normalized()));
  for (const auto& motion : {translation, rotation}) {
    const WrinkleMeasurement m = measureWrinkles(rest, moved(rest, motion), options);
    EXPECT_EQ(m.vertical.furrows + m.horizontal.furrows, 0);
    EXPECT_GT(m.vertical.profiles[0].maxNormalDisplacement, 1.0);  // it did move
  }
  // On the curved sheet too, where a rigid motion's normal displacement varies along the profiles.
  const SurfaceMesh curved = makeSheet(kSize, kStep, test::cylinderSheet(40));
  const WrinkleMeasurement m = measureWrinkles(curved, moved(curved, rotation), options);
  EXPECT_EQ(m.vertical.furrows + m.horizontal.furrows, 0);
}

TEST(WrinkleMeasure, FurrowsShallowerThanTheMinimumDepthAreNotCounted) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const WrinkleOptions options;  // 0.05 mm
  // 2A = 0.04 mm (0.0375 after the high-pass): none; 2A = 0.06 mm (0.05625): all ten.
  const WrinkleMeasurement shallow =
      measureWrinkles(rest, makeSheet(kSize, kStep, flatSheet, horizontalFurrows(0.02, 5)), options);
  EXPECT_EQ(shallow.vertical.furrows + shallow.horizontal.furrows, 0);
  const WrinkleMeasurement deeper =
      measureWrinkles(rest, makeSheet(kSize, kStep, flatSheet, horizontalFurrows(0.03, 5)), options);
  EXPECT_EQ(deeper.vertical.furrows, 10 * options.profiles);
}

TEST(WrinkleMeasure, FurrowsOnACurvedSheetFollowItsArcLength) {
  // A cylinder patch of radius 40 mm (curved along up, as a forehead is) with furrows every 5 mm of arc;
  // the region spans arc 5 … 55 mm, crest to crest.
  const double radius = 40, amplitude = 0.1, wavelength = 5;
  const auto place = test::cylinderSheet(radius);
  const SurfaceMesh rest = makeSheet(kSize, 0.25, place);
  const SurfaceMesh deformed = makeSheet(kSize, 0.25, place, horizontalFurrows(amplitude, wavelength));
  WrinkleOptions options;
  options.region = WrinkleRegion{{5, -100, place(0, 5).position.z()}, {55, 100, place(0, 55).position.z()}};
  const WrinkleMeasurement m = measureWrinkles(rest, deformed, options);
  const double depth = 2 * amplitude * keptFraction(wavelength, options);
  for (const WrinkleProfile& profile : m.vertical.profiles) {
    ASSERT_EQ(furrowCount(profile), 10) << "profile at " << profile.position;
    for (int k = 0; k < 10; ++k) {
      // Samples are even in z, not in arc, so crests and troughs fall up to half a sample (0.14 mm of arc)
      // off them: 1 − cos(2π · 0.14 / 5) = 1.5% of A at each end of the depth.
      EXPECT_NEAR(profile.furrows[k].depth, depth, 0.03 * depth) << "furrow " << k;
      EXPECT_NEAR(profile.furrows[k].point.z(), place(0, 7.5 + k * wavelength).position.z(), 0.2) << "furrow " << k;
    }
  }
  EXPECT_NEAR(*m.vertical.meanSpacing, wavelength, 0.05);  // along the arc, not its projection
  EXPECT_EQ(m.horizontal.furrows, 0);
  EXPECT_EQ(m.verdict, "horizontal_furrows");
}

TEST(WrinkleMeasure, EitherOrientationOfTheMeshReadsTheSame) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const SurfaceMesh deformed = makeSheet(kSize, kStep, flatSheet, horizontalFurrows(0.1, 5));
  SurfaceMesh flippedRest = rest, flippedDeformed = deformed;
  for (auto* mesh : {&flippedRest, &flippedDeformed})
    for (auto& t : mesh->triangles) std::swap(t[1], t[2]);
  const WrinkleMeasurement a = measureWrinkles(rest, deformed, {}),
                           b = measureWrinkles(flippedRest, flippedDeformed, {});
  ASSERT_EQ(a.vertical.furrows, b.vertical.furrows);
  for (std::size_t p = 0; p < a.vertical.profiles.size(); ++p)
    for (std::size_t k = 0; k < a.vertical.profiles[p].furrows.size(); ++k)
      EXPECT_NEAR(a.vertical.profiles[p].furrows[k].depth, b.vertical.profiles[p].furrows[k].depth, 1e-12);
}

/// Where the gross up-motion of every vertical profile turns from up to down, and how often.
void expectConvergence(const WrinkleMeasurement& m, const std::optional<double>& at, int crossings) {
  for (const WrinkleProfile& profile : m.vertical.profiles) {
    ASSERT_TRUE(profile.verticalMotion) << "profile at " << profile.position;
    EXPECT_EQ(profile.verticalMotion->crossings, crossings) << "profile at " << profile.position;
    ASSERT_EQ(profile.verticalMotion->convergence.has_value(), at.has_value()) << "profile at " << profile.position;
    if (at) {
      EXPECT_NEAR(*profile.verticalMotion->convergence, *at, 1e-9 * *at) << "profile at " << profile.position;
    }
  }
}

TEST(WrinkleVerticalMotion, ALinearMotionChangesSignExactlyWhereItVanishes) {
  // u_z = a (z0 − z): up below z0, down above. Barycentric interpolation carries a linear field exactly and
  // the local linear low-pass keeps it exactly, so the crossing interpolated between the samples at 31 and
  // 31.25 mm is z0 but for rounding.
  const double a = 0.05, z0 = 31.1;
  const auto motion = [&](double, double z) { return a * (z0 - z); };
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const WrinkleOptions options;
  const WrinkleMeasurement m = measureWrinkles(rest, movedUp(rest, motion), options);
  ASSERT_DOUBLE_EQ(m.upLow, 5);
  ASSERT_DOUBLE_EQ(m.upHigh, 55);
  expectConvergence(m, z0, 1);
  for (const WrinkleProfile& profile : m.vertical.profiles) {
    const VerticalMotion& v = *profile.verticalMotion;
    EXPECT_NEAR(v.bottom, a * (z0 - 5), 1e-12);  // the region's first sample lies on its edge, z = 5
    EXPECT_NEAR(v.top, a * (z0 - 55), 1e-12);
    EXPECT_EQ(v.max, v.bottom);
    EXPECT_EQ(v.min, v.top);
  }
  for (const WrinkleProfile& profile : m.horizontal.profiles) EXPECT_FALSE(profile.verticalMotion);
  EXPECT_EQ(m.verticalMotion.profiles, options.profiles);
  ASSERT_TRUE(m.verticalMotion.medianConvergence);
  EXPECT_NEAR(*m.verticalMotion.medianConvergence, z0, 1e-9 * z0);
  EXPECT_NEAR(*m.verticalMotion.medianFraction, (z0 - 5) / (55 - 5), 1e-10);

  // Horizontal furrows along the normal on top: they are counted, and the vertical motion is unchanged.
  const SurfaceMesh furrowed = movedUp(makeSheet(kSize, kStep, flatSheet, horizontalFurrows(0.1, 5)), motion);
  const WrinkleMeasurement f = measureWrinkles(rest, furrowed, options);
  EXPECT_EQ(f.vertical.furrows, 10 * options.profiles);
  for (std::size_t p = 0; p < m.vertical.profiles.size(); ++p) {
    const VerticalMotion &plain = *m.vertical.profiles[p].verticalMotion,
                         &with = *f.vertical.profiles[p].verticalMotion;
    ASSERT_TRUE(with.convergence);
    EXPECT_NEAR(*with.convergence, *plain.convergence, 1e-12);
    EXPECT_EQ(with.crossings, 1);
    EXPECT_NEAR(with.bottom, plain.bottom, 1e-12);
    EXPECT_NEAR(with.top, plain.top, 1e-12);
  }
}

TEST(WrinkleVerticalMotion, FurrowScaleUpAndDownMotionDoesNotChangeTheSign) {
  // The same motion with a 2.5 mm up-and-down ripple of 0.1 mm on top: its slope (0.25) beats the gross
  // motion's (0.05), so the raw signal turns from up to down several times round z0, but the low-pass
  // keeps H(2.5) = 2^−16 of the ripple (W = 10 mm): ≤ 1.6e-6 mm, which moves the crossing by ≤ 3.1e-5 mm.
  const double a = 0.05, z0 = 31.1, ripple = 0.1, wavelength = 2.5;
  const auto motion = [&](double, double z) { return a * (z0 - z) + ripple * std::cos(2 * M_PI * z / wavelength); };
  int rawCrossings = 0;
  for (double z = 5; z + 0.25 <= 55; z += 0.25)
    if (motion(0, z) > 0 && motion(0, z + 0.25) <= 0) ++rawCrossings;
  ASSERT_GT(rawCrossings, 1) << "the ripple alone would make the raw motion change sign more than once";
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const WrinkleMeasurement m = measureWrinkles(rest, movedUp(rest, motion), {});
  for (const WrinkleProfile& profile : m.vertical.profiles) {
    ASSERT_TRUE(profile.verticalMotion);
    EXPECT_EQ(profile.verticalMotion->crossings, 1) << "profile at " << profile.position;
    ASSERT_TRUE(profile.verticalMotion->convergence);
    EXPECT_NEAR(*profile.verticalMotion->convergence, z0, 4e-5) << "profile at " << profile.position;
  }
}

TEST(WrinkleVerticalMotion, MotionThatNeverTurnsFromUpToDownHasNoConvergence) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const WrinkleOptions options;
  const auto none = [&](const std::function<double(double, double)>& motion, const char* what) {
    SCOPED_TRACE(what);
    const WrinkleMeasurement m = measureWrinkles(rest, movedUp(rest, motion), options);
    expectConvergence(m, std::nullopt, 0);
    EXPECT_EQ(m.verticalMotion.profiles, 0);
    EXPECT_FALSE(m.verticalMotion.medianConvergence);
    EXPECT_FALSE(m.verticalMotion.medianFraction);
    return m;
  };
  const WrinkleMeasurement up = none([](double, double z) { return 0.5 + 0.01 * z; }, "up everywhere");
  EXPECT_NEAR(up.vertical.profiles[0].verticalMotion->min, 0.55, 1e-12);
  EXPECT_NEAR(up.vertical.profiles[0].verticalMotion->max, 1.05, 1e-12);
  // Down below and up above: a sign change, but the other way round.
  const WrinkleMeasurement turned = none([](double, double z) { return 0.05 * (z - 31.1); }, "down below, up above");
  EXPECT_LT(turned.vertical.profiles[0].verticalMotion->min, 0);
  EXPECT_GT(turned.vertical.profiles[0].verticalMotion->max, 0);
  // The turn at z = 57 lies on the sheet (which the profiles sample up to z = 60) but above the region.
  none([](double, double z) { return 0.05 * (57 - z); }, "turns above the region");
  none([](double, double) { return 0.0; }, "no motion");  // zero is not up
  // The same with a region box that ends at z = 40 below a turn at z = 45 …
  WrinkleOptions box = options;
  box.region = WrinkleRegion{{5, -1, 5}, {55, 1, 40}};
  const auto below45 = [](double, double z) { return 0.05 * (45 - z); };
  EXPECT_FALSE(measureWrinkles(rest, movedUp(rest, below45), box).verticalMotion.medianConvergence);
  // … and with one at z = 35 inside it.
  const WrinkleMeasurement inside =
      measureWrinkles(rest, movedUp(rest, [](double, double z) { return 0.05 * (35.1 - z); }), box);
  EXPECT_EQ(inside.verticalMotion.profiles, box.profiles);
  EXPECT_NEAR(*inside.verticalMotion.medianFraction, (35.1 - 5) / (40 - 5), 1e-10);
}

TEST(WrinkleVerticalMotion, TwoTurnsFromUpToDownReportTheLowestAndCountBoth) {
  // u_z = sin(2π (z1 − z) / L): up to down at z1 and z1 + L, down to up at z1 + L/2 and z1 + 3L/2, none else
  // in the region. On a sheet with a vertex row at every sample, the samples carry the sine exactly; where
  // the low-pass's window lies wholly on the sheet (z1 ± 5σ here) it is symmetric about its sample, so it
  // scales a sinusoid without shifting it: the gross motion there is the sampled sine times a constant, and
  // the crossing is the zero of the straight line through the sine's two bracketing samples.
  const double z1 = 14.1, wavelength = 24;
  const auto motion = [&](double, double z) { return std::sin(2 * M_PI * (z1 - z) / wavelength); };
  const double below = 14.0, above = 14.25;  // the samples that bracket z1
  const double expected = below + (above - below) * motion(0, below) / (motion(0, below) - motion(0, above));
  ASSERT_GT(std::abs(expected - z1), 1e-6) << "the straight line's zero differs from the sine's";
  const SurfaceMesh rest = makeSheet(kSize, 0.25, flatSheet);
  const WrinkleMeasurement m = measureWrinkles(rest, movedUp(rest, motion), {});
  expectConvergence(m, expected, 2);
  EXPECT_NEAR(*m.verticalMotion.medianConvergence, expected, 1e-9 * expected);
}

TEST(WrinkleVerticalMotion, TheSummaryIsTheMedianOverTheProfilesThatHaveAConvergence) {
  // u_z = a (z0(x) − z), z0 piecewise linear in x with its kink on the vertex column x = 30, so the mesh
  // carries it exactly. Five profiles at x = 10, 20, …, 50 turn at 20.1, 28.1, 36.1, 47.1 and (above the
  // region) 58.1: four convergences, whose median (32.1) is not their mean (32.85).
  const auto z0 = [](double x) { return x <= 30 ? 12.1 + 0.8 * x : 36.1 + 1.1 * (x - 30); };
  const auto motion = [&](double x, double z) { return 0.05 * (z0(x) - z); };
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  WrinkleOptions options;
  options.profiles = 5;
  const WrinkleMeasurement m = measureWrinkles(rest, movedUp(rest, motion), options);
  ASSERT_EQ(m.vertical.profiles.size(), 5u);
  for (const WrinkleProfile& profile : m.vertical.profiles) {
    const std::optional<double>& convergence = profile.verticalMotion->convergence;
    if (z0(profile.position) > m.upHigh) {
      EXPECT_FALSE(convergence) << "profile at " << profile.position;
      continue;
    }
    ASSERT_TRUE(convergence) << "profile at " << profile.position;
    EXPECT_NEAR(*convergence, z0(profile.position), 1e-9 * *convergence) << "profile at " << profile.position;
  }
  EXPECT_EQ(m.verticalMotion.profiles, 4);
  EXPECT_NEAR(*m.verticalMotion.medianConvergence, 32.1, 1e-9 * 32.1);
  EXPECT_NEAR(*m.verticalMotion.medianFraction, (32.1 - 5) / 50, 1e-10);
  // A region that ends at z = 40 leaves three (20.1, 28.1, 36.1): the median is the middle one.
  options.region = WrinkleRegion{{5, -1, 5}, {55, 1, 40}};
  const WrinkleMeasurement lower = measureWrinkles(rest, movedUp(rest, motion), options);
  EXPECT_EQ(lower.verticalMotion.profiles, 3);
  EXPECT_NEAR(*lower.verticalMotion.medianConvergence, 28.1, 1e-9 * 28.1);
  EXPECT_NEAR(*lower.verticalMotion.medianFraction, (28.1 - 5) / (40 - 5), 1e-10);
}

TEST(WrinkleMeasure, BadInputsAreRefused) {
  SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet, {}, "rest");
  rest.file = "rest.obj";
  SurfaceMesh smaller = makeSheet(30, kStep, flatSheet);
  smaller.file = "small.obj";
  const auto message = [](const auto& run) {
    try {
      run();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string sizes = message([&] { measureWrinkles(rest, smaller, {}); });
  EXPECT_NE(sizes.find("rest.obj"), std::string::npos) << sizes;
  EXPECT_NE(sizes.find("small.obj"), std::string::npos) << sizes;
  EXPECT_NE(sizes.find("vertices"), std::string::npos) << sizes;

  SurfaceMesh shuffled = rest;
  std::swap(shuffled.triangles[7][0], shuffled.triangles[7][1]);
  EXPECT_NE(message([&] { measureWrinkles(rest, shuffled, {}); }).find("triangle 7"), std::string::npos);
  EXPECT_NE(message([&] { measureWrinkles(shuffled, shuffled, {}); }).find("consistently oriented"), std::string::npos);

  WrinkleOptions away;
  away.region = WrinkleRegion{{100, -1, 100}, {120, 1, 120}};
  EXPECT_NE(message([&] { measureWrinkles(rest, rest, away); }).find("no profile hits"), std::string::npos);
  WrinkleOptions backwards;
  backwards.outward = {0, 0, 1};  // looking down on the sheet edge-on
  backwards.up = {1, 0, 0};
  EXPECT_NE(message([&] { measureWrinkles(rest, rest, backwards); }).find("rest.obj"), std::string::npos);
}

// Terraces: relief one sheet row high, alternating ±A from one row of vertices to the next (period 1 mm,
// sampled at the peaks and half-way: ±A and 0), as a surface bound to a voxel mesh shows.
std::function<double(double, double)> rowTerraces(double amplitude) {
  return [=](double, double t) { return amplitude * std::cos(M_PI * t / kStep); };
}

WrinkleOptions terraceOptions() {
  WrinkleOptions options;
  options.window = 20;
  options.minWavelength = 4;  // the forehead's: σ = 0.75 mm, which passes a 1 mm relief whole
  return options;
}

TEST(WrinkleTerraces, ReliefOfTheRestSurfaceReadsAtRestAndNotInTheMotion) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet, rowTerraces(0.05));
  const WrinkleMeasurement m = measureWrinkles(rest, rest, terraceOptions());
  // Vertical profiles cross the rows: samples ±0.05 and 0, so the maximum is A and the RMS A/√2.
  EXPECT_NEAR(m.vertical.restTerraces.max, 0.05, 0.0015);
  EXPECT_NEAR(m.vertical.restTerraces.rms(), 0.05 / std::sqrt(2.0), 0.0018);
  EXPECT_GT(m.vertical.restTerraces.samples, 1000);
  // Horizontal profiles run along a row (or between two, where the height is constant too).
  EXPECT_LT(m.horizontal.restTerraces.max, 1e-9);
  EXPECT_EQ(m.vertical.motionTerraces.max, 0.0);
  EXPECT_EQ(m.horizontal.motionTerraces.max, 0.0);
}

TEST(WrinkleTerraces, ReliefTheMotionMakesReadsInTheMotionAndNotAtRest) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet);
  const SurfaceMesh deformed = makeSheet(kSize, kStep, flatSheet, rowTerraces(0.05));
  const WrinkleMeasurement m = measureWrinkles(rest, deformed, terraceOptions());
  EXPECT_NEAR(m.vertical.motionTerraces.max, 0.05, 0.0015);
  EXPECT_NEAR(m.vertical.motionTerraces.rms(), 0.05 / std::sqrt(2.0), 0.0018);
  EXPECT_LT(m.horizontal.motionTerraces.max, 1e-9);
  EXPECT_LT(m.vertical.restTerraces.max, 1e-9);
}

TEST(WrinkleTerraces, ASmoothCylinderReadsOnlyTheHighPassCurvatureBias) {
  // The high-pass (a Gaussian-weighted local linear fit) leaves σ²κ/2 of a curve of curvature κ: its
  // weighted mean of the parabola κs²/2 is κ(s² + σ²)/2. The height along the fixed outward of a circle
  // of radius R, at angle θ from the front-most line, curves by κ = cos θ / R; the samples lie evenly in
  // up, z − 30 = R sin θ, so the RMS is σ²/2R · √(1 − mean((z − 30)²)/R²). Nothing along the straight
  // horizontal lines.
  const double radius = 40;
  const SurfaceMesh rest = makeSheet(kSize, 0.25, test::cylinderSheet(radius));
  const WrinkleOptions options = terraceOptions();
  const WrinkleMeasurement m = measureWrinkles(rest, rest, options);
  const double sigma = options.shortPassSigma(), bias = sigma * sigma / (2 * radius);
  const double a = m.upLow - 30, b = m.upHigh - 30;
  const double meanSquare = (a * a + a * b + b * b) / 3;
  // The facets' sagitta, (0.25 mm)²/8R = 0.0002 mm, rides on it.
  EXPECT_NEAR(m.vertical.restTerraces.rms(), bias * std::sqrt(1 - meanSquare / (radius * radius)), 0.00015);
  EXPECT_NEAR(m.vertical.restTerraces.max, bias, 0.0003);
  EXPECT_LT(m.horizontal.restTerraces.max, 1e-9);
}

TEST(WrinkleTerraces, AreReportedInTheJsonOnlyWithAMinimumWavelength) {
  const SurfaceMesh rest = makeSheet(kSize, kStep, flatSheet, rowTerraces(0.05));
  WrinkleOptions options = terraceOptions();
  const nlohmann::json with = wrinkleMeasurementJson(measureWrinkles(rest, rest, options), options);
  EXPECT_NEAR(with["vertical"]["terraces"]["rest"]["max"].get<double>(), 0.05, 0.0015);
  EXPECT_EQ(with["vertical"]["terraces"]["motion"]["rms"].get<double>(), 0.0);
  options.minWavelength = 0;
  const nlohmann::json without = wrinkleMeasurementJson(measureWrinkles(rest, rest, options), options);
  EXPECT_TRUE(without["vertical"]["terraces"]["rest"].is_null());
}

}  // namespace
}  // namespace hexflesh
