#include "hexflesh/nurbs/NurbsVolume.h"
#include "hexflesh/nurbs/NurbsVolumeEvaluator.h"

#include <gtest/gtest.h>

#include <random>

#include "NurbsTestShapes.h"
#include "hexflesh/nurbs/NurbsBasis.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

// Independent reference: equation 5 summed over every control point with Cox-de Boor basis values.
double coxDeBoor(const std::vector<double>& knots, int i, int degree, double u, double end) {
  if (degree == 0) {
    if (knots[i] <= u && u < knots[i + 1]) return 1.0;
    return (u == end && knots[i + 1] == end && knots[i] < knots[i + 1]) ? 1.0 : 0.0;
  }
  double value = 0.0;
  const double left = knots[i + degree] - knots[i], right = knots[i + degree + 1] - knots[i + 1];
  if (left > 0) value += (u - knots[i]) / left * coxDeBoor(knots, i, degree - 1, u, end);
  if (right > 0) value += (knots[i + degree + 1] - u) / right * coxDeBoor(knots, i + 1, degree - 1, u, end);
  return value;
}

Eigen::Vector3d referencePoint(const NurbsVolume& volume, const Eigen::Vector3d& u) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (int k = 0; k < volume.counts[2]; ++k)
    for (int j = 0; j < volume.counts[1]; ++j)
      for (int i = 0; i < volume.counts[0]; ++i) {
        const int index[3] = {i, j, k};
        double basis = 1.0;
        for (int d = 0; d < 3; ++d)
          basis *= coxDeBoor(volume.knots[d], index[d], volume.degrees[d], u[d], volume.domainEnd(d));
        sum += basis * volume.homogeneousControlPoints[volume.index(i, j, k)];
      }
  return sum.head<3>() / sum[3];
}

// A volume with arbitrary degrees, knots and positive weights (not from a surface).
NurbsVolume randomVolume(std::array<int, 3> degrees, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  NurbsVolume volume;
  volume.name = "random";
  volume.degrees = degrees;
  volume.closedDirection = -1;
  volume.collapsedDirection = -1;
  for (int d = 0; d < 3; ++d) {
    volume.counts[d] = degrees[d] + 3;
    auto& knots = volume.knots[d];
    for (int i = 0; i <= degrees[d]; ++i) knots.push_back(0.0);
    const double interior = 0.3 + 0.1 * unit(random);
    knots.push_back(interior);
    knots.push_back(degrees[d] >= 2 ? interior : interior + 0.2);  // a double knot where it keeps C0 or better
    for (int i = 0; i <= degrees[d]; ++i) knots.push_back(1.0);
  }
  for (int i = 0; i < volume.counts[0] * volume.counts[1] * volume.counts[2]; ++i) {
    const double w = 0.5 + unit(random);
    volume.homogeneousControlPoints.emplace_back(w * 10 * unit(random), w * 10 * unit(random), w * 10 * unit(random),
                                                 w);
  }
  return volume;
}

void expectJacobianMatchesCentralDifferences(const NurbsVolume& volume, const Eigen::Vector3d& u) {
  Eigen::Vector3d point;
  Eigen::Matrix3d jacobian;
  evaluateNurbsVolume(volume, u, point, &jacobian);
  const double h = 1e-6;
  for (int d = 0; d < 3; ++d) {
    Eigen::Vector3d plus, minus, step = Eigen::Vector3d::Zero();
    step[d] = h;
    evaluateNurbsVolume(volume, u + step, plus);
    evaluateNurbsVolume(volume, u - step, minus);
    const Eigen::Vector3d difference = (plus - minus) / (2 * h);
    EXPECT_LE((jacobian.col(d) - difference).norm(), 1e-6 * (1 + difference.norm()))
        << volume.name << " direction " << d << " at " << u.transpose();
  }
}

TEST(NurbsVolume, MatchesEquationFiveSummedOverAllControlPoints) {
  std::mt19937 random(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (auto degrees : {std::array<int, 3>{1, 1, 1}, {2, 3, 1}, {3, 3, 1}, {3, 2, 2}, {4, 1, 3}, {5, 2, 1}}) {
    const NurbsVolume volume = randomVolume(degrees, degrees[0] * 100 + degrees[1] * 10 + degrees[2]);
    checkNurbsVolume(volume, "random");
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::Vector3d u(unit(random), unit(random), unit(random));
      Eigen::Vector3d point;
      evaluateNurbsVolume(volume, u, point);
      EXPECT_LE((point - referencePoint(volume, u)).norm(), 1e-12 * 10) << u.transpose();
      expectJacobianMatchesCentralDifferences(volume, u);
    }
  }
}

TEST(NurbsVolume, CylinderVolumeBlendsSurfaceAndAxisAlongStraightLines) {
  const double radius = 4.5, height = 30.0;
  const NurbsSurface cylinder = test::nurbsCylinder(radius, height);
  const NurbsVolume volume = makeNurbsVolumeFromSurface(cylinder);
  checkNurbsVolume(volume, "cylinder volume");
  EXPECT_EQ(volume.counts, (std::array<int, 3>{9, 5, 2}));
  for (int a = 0; a <= 40; ++a)
    for (int b = 0; b <= 10; ++b)
      for (int c = 0; c <= 10; ++c) {
        const Eigen::Vector3d u(a / 40.0, b / 10.0, c / 10.0);
        Eigen::Vector3d point;
        evaluateNurbsVolume(volume, u, point);
        // Layer weights: the circle's weight function on the surface, the mean of the row's distinct
        // weights (4 x 1 and 4 x sqrt(1/2)) on the axis.
        const double surfaceWeight = test::circleWeight(u[0]), axisWeight = (1 + std::sqrt(0.5)) / 2;
        const double towardsAxis = u[2] * axisWeight / ((1 - u[2]) * surfaceWeight + u[2] * axisWeight);
        Eigen::Vector3d reference = (1.0 - towardsAxis) * test::circleReference(radius, u[0]);
        reference.z() = height * u[1];
        EXPECT_LE((point - reference).norm(), 1e-12 * height) << u.transpose();
      }
  for (double v : {0.0, 0.3, 1.0})
    EXPECT_LE((nurbsVolumeCentralPoint(volume, v) - Eigen::Vector3d(0, 0, height * v)).norm(), 1e-12 * height);
  for (const Eigen::Vector3d& u :
       {Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0.6, 0.7, 0.05), Eigen::Vector3d(0.93, 0.5, 0.9)})
    expectJacobianMatchesCentralDifferences(volume, u);
}

TEST(NurbsVolume, BentTubeCentralCurveIsTheExactArc) {
  const double bend = 40, tube = 6, angle = 1.2;
  const NurbsVolume volume = makeNurbsVolumeFromSurface(test::bentTube(bend, tube, angle));
  for (int s = 0; s <= 50; ++s) {
    const Eigen::Vector3d centre = nurbsVolumeCentralPoint(volume, s / 50.0);
    EXPECT_NEAR(centre.head<2>().norm(), bend, 1e-12 * bend);
    EXPECT_NEAR(centre.z(), 0.0, 1e-12 * bend);
  }
  // Every depth line is straight: V(u, v, w) lies on the segment from the surface to the central curve.
  for (double u : {0.1, 0.45, 0.8})
    for (double v : {0.2, 0.9}) {
      Eigen::Vector3d onSurface, onAxis, inside;
      evaluateNurbsVolume(volume, Eigen::Vector3d(u, v, 0), onSurface);
      evaluateNurbsVolume(volume, Eigen::Vector3d(u, v, 1), onAxis);
      evaluateNurbsVolume(volume, Eigen::Vector3d(u, v, 0.37), inside);
      const Eigen::Vector3d line = (onAxis - onSurface).normalized();
      const double along = (inside - onSurface).dot(line);
      EXPECT_LE((inside - onSurface - along * line).norm(), 1e-12 * bend);
      EXPECT_GT(along, 0.0);
      EXPECT_LT(along, tube);
      EXPECT_NEAR((onSurface - onAxis).norm(), tube, 1e-12 * bend);
    }
  for (const Eigen::Vector3d& u :
       {Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(0.6, 0.7, 0.05), Eigen::Vector3d(0.93, 0.5, 0.9)})
    expectJacobianMatchesCentralDifferences(volume, u);
}

TEST(NurbsVolume, PeriodicSurfaceVolumeWrapsAndUsesDistinctPointsForTheCentre) {
  const NurbsSurface surface = test::wavyPeriodicTube(4);
  const NurbsVolume volume = makeNurbsVolumeFromSurface(surface);
  // The centre of each row is the mean of its 8 distinct points, not of all 11 (with the wrapped repeats).
  for (int j = 0; j < surface.counts[1]; ++j) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i = 0; i < 8; ++i) mean += surface.controlPoints[surface.index(i, j)];
    mean /= 8;
    const Eigen::Vector4d& centre = volume.homogeneousControlPoints[volume.index(3, j, 1)];
    EXPECT_LE((centre.head<3>() / centre[3] - mean).norm(), 1e-12 * 50);
  }
  Eigen::Vector3d a, b;
  evaluateNurbsVolume(volume, Eigen::Vector3d(0.25, 0.5, 0.5), a);
  evaluateNurbsVolume(volume, Eigen::Vector3d(-0.75, 0.5, 0.5), b);
  EXPECT_LE((a - b).norm(), 1e-12 * 50);
  for (const Eigen::Vector3d& u :
       {Eigen::Vector3d(0.01, 0.2, 0.3), Eigen::Vector3d(0.6, 0.7, 0.05), Eigen::Vector3d(0.99, 0.5, 0.9)})
    expectJacobianMatchesCentralDifferences(volume, u);
}

TEST(NurbsVolume, CheckNamesTheDefect) {
  NurbsVolume volume = makeNurbsVolumeFromSurface(test::nurbsCylinder(1, 1));
  volume.homogeneousControlPoints[5][3] = 0.0;
  EXPECT_THROW(checkNurbsVolume(volume, "v"), Error);
  volume = makeNurbsVolumeFromSurface(test::nurbsCylinder(1, 1));
  volume.knots[1].pop_back();
  try {
    checkNurbsVolume(volume, "muscle 'm'");
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(
        std::string(error.what()).find("muscle 'm': knot vector 1 has 8 values but control count 5 + degree 3 + 1 = 9"),
        std::string::npos)
        << error.what();
  }
  NurbsSurface bad = test::nurbsCylinder(1, 1);
  bad.weights[3] = -2;
  EXPECT_THROW(makeNurbsVolumeFromSurface(bad), Error);
}

}  // namespace
}  // namespace hexflesh

namespace hexflesh {
namespace {

TEST(NurbsVolumeEvaluator, AgreesWithTheGeneralEvaluation) {
  std::mt19937 random(17);
  std::uniform_real_distribution<double> unit(-0.1, 1.1);  // also outside the domain: clamped and wrapped alike
  std::vector<NurbsVolume> volumes;
  for (const NurbsSurface& surface :
       {test::nurbsCylinder(4.5, 30.0), test::bentTube(40, 6, 1.5), test::wavyPeriodicTube(6)})
    volumes.push_back(makeNurbsVolumeFromSurface(surface));
  volumes.push_back(randomVolume({3, 2, 2}, 5));
  for (const std::array<int, 3> degrees : {std::array<int, 3>{3, 3, 1}, std::array<int, 3>{2, 3, 1}}) {
    // A shell, as fitted sheets are: linear between two rational faces.
    NurbsVolume shell = randomVolume(degrees, 9);
    shell.name = "shell";
    shell.counts[2] = 2;
    shell.knots[2] = {0.0, 0.0, 1.0, 1.0};
    shell.homogeneousControlPoints.resize(std::size_t(shell.counts[0] * shell.counts[1] * 2));
    volumes.push_back(shell);
  }
  for (const auto& volume : volumes) {
    const NurbsVolumeEvaluator evaluator(volume);
    EXPECT_EQ(evaluator.isTube(), volume.collapsedDirection == 2) << volume.name;
    EXPECT_EQ(evaluator.isShell(), volume.name == "shell") << volume.name;
    for (int trial = 0; trial < 2000; ++trial) {
      const Eigen::Vector3d u(unit(random), unit(random), unit(random));
      Eigen::Vector3d point, fastPoint;
      Eigen::Matrix3d jacobian, fastJacobian;
      evaluateNurbsVolume(volume, u, point, &jacobian);
      evaluator.evaluate(u, fastPoint, fastJacobian);
      EXPECT_LE((point - fastPoint).norm(), 1e-12 * (1 + point.norm())) << volume.name << " " << u.transpose();
      EXPECT_LE((jacobian - fastJacobian).norm(), 1e-11 * (1 + jacobian.norm())) << volume.name << " " << u.transpose();
    }
  }
}

}  // namespace
}  // namespace hexflesh
