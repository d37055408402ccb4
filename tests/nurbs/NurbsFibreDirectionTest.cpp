#include "hexflesh/nurbs/NurbsFibreDirection.h"

#include <gtest/gtest.h>

#include <random>

#include "NurbsTestShapes.h"

namespace hexflesh {
namespace {

double angleDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / test::kPi;
}

// Random points inside the volume, found by evaluating it at random interior parameters (the
// inversion must then find them again, so these are genuine V^-1 round trips).
std::vector<Eigen::Vector3d> interiorPoints(const NurbsVolume& volume, int count, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3d point;
    evaluateNurbsVolume(volume, Eigen::Vector3d(unit(random), 0.02 + 0.96 * unit(random), 0.02 + 0.98 * unit(random)),
                        point);
    points.push_back(point);
  }
  return points;
}

TEST(NurbsFibreDirection, StraightTubeFibresFollowTheAxis) {
  const NurbsVolume volume = makeNurbsVolumeFromSurface(test::nurbsCylinder(4.5, 30.0));
  const NurbsInverseLattice lattice = buildNurbsInverseLattice(volume);
  const NurbsInverseOptions options;
  double worst = 0.0;
  for (const auto& x : interiorPoints(volume, 5000, 1)) {
    const NurbsInverse inverse = invertNurbsVolume(lattice, x, options);
    ASSERT_TRUE(inverse.converged());
    Eigen::Vector3d direction;
    ASSERT_TRUE(nurbsFibreDirection(volume, inverse, direction));
    EXPECT_NEAR(direction.norm(), 1.0, 1e-14);
    worst = std::max(worst, angleDegrees(direction, Eigen::Vector3d::UnitZ()));
  }
  EXPECT_LE(worst, 0.1);
}

TEST(NurbsFibreDirection, BentTubeFibresFollowTheArcTangent) {
  const double bend = 40, tube = 6, angle = 1.5;
  const NurbsVolume volume = makeNurbsVolumeFromSurface(test::bentTube(bend, tube, angle));
  const NurbsInverseLattice lattice = buildNurbsInverseLattice(volume);
  const NurbsInverseOptions options;
  double worst = 0.0;
  for (const auto& x : interiorPoints(volume, 5000, 2)) {
    const NurbsInverse inverse = invertNurbsVolume(lattice, x, options);
    ASSERT_TRUE(inverse.converged());
    Eigen::Vector3d direction;
    ASSERT_TRUE(nurbsFibreDirection(volume, inverse, direction));
    // The arc runs round the z-axis: its tangent through x is z x x (direction of increasing angle).
    const Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ().cross(x).normalized();
    worst = std::max(worst, angleDegrees(direction, tangent));
  }
  EXPECT_LE(worst, 0.5);
}

TEST(NurbsFibreDirection, ElementMeanOfSampleDirectionsFollowsTheArcAtTheElementCentre) {
  // Equation 3 on 0.5 mm elements with 4x4x4 samples each, inside the bent tube.
  const double bend = 40, tube = 6, angle = 1.5;
  const NurbsVolume volume = makeNurbsVolumeFromSurface(test::bentTube(bend, tube, angle));
  const NurbsInverseLattice lattice = buildNurbsInverseLattice(volume);
  const NurbsInverseOptions options;
  double worst = 0.0;
  int elements = 0;
  for (const auto& centre : interiorPoints(volume, 400, 3)) {
    UnitDirectionMean mean;
    NurbsInverse previous = invertNurbsVolume(lattice, centre, options);
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        for (int c = 0; c < 4; ++c) {
          const Eigen::Vector3d sample =
              centre + 0.5 * Eigen::Vector3d((a + 0.5) / 4 - 0.5, (b + 0.5) / 4 - 0.5, (c + 0.5) / 4 - 0.5);
          const NurbsInverse inverse = invertNurbsVolumeFrom(lattice, sample, previous, options);
          if (!inverse.converged()) continue;  // outside the tube: not a muscle sample
          Eigen::Vector3d direction;
          if (nurbsFibreDirection(volume, inverse, direction)) mean.add(direction);
          previous = inverse;
        }
    Eigen::Vector3d direction;
    if (mean.count() < 32 || !mean.mean(direction)) continue;
    ++elements;
    worst = std::max(worst, angleDegrees(direction, Eigen::Vector3d::UnitZ().cross(centre).normalized()));
  }
  EXPECT_GT(elements, 300);
  EXPECT_LE(worst, 0.5);
}

TEST(UnitDirectionMean, OppositeVectorsDoNotCancel) {
  const Eigen::Vector3d d = Eigen::Vector3d(1, 2, 2) / 3.0;
  Eigen::Vector3d mean;
  ASSERT_TRUE(averageUnitDirections({d, -d, 4.0 * d, -0.5 * d}, mean));
  EXPECT_LE((mean - d).norm(), 1e-15);
  // Different lengths weigh the same (unit directions are averaged); the second is flipped to agree
  // with the first.
  const Eigen::Vector3d a(1, 0, 0), b(0, 1, 0);
  const Eigen::Vector3d diagonal = (a + b).normalized();
  ASSERT_TRUE(averageUnitDirections({10.0 * a, -0.1 * diagonal}, mean));
  EXPECT_LE((mean - (a + diagonal).normalized()).norm(), 1e-15);
  // An explicit reference sets the sign.
  UnitDirectionMean withReference(-a);
  withReference.add(a);
  withReference.add(a + 0.1 * b);
  ASSERT_TRUE(withReference.mean(mean));
  EXPECT_LT(mean.x(), 0.0);
  // Zero and non-finite directions are skipped; nothing left means no mean.
  UnitDirectionMean empty;
  empty.add(Eigen::Vector3d::Zero());
  empty.add(Eigen::Vector3d(NAN, 0, 0));
  EXPECT_EQ(empty.count(), 0);
  EXPECT_FALSE(empty.mean(mean));
}

}  // namespace
}  // namespace hexflesh
