#include "hexflesh/nurbs/NurbsInverse.h"

#include <gtest/gtest.h>

#include <random>

#include "NurbsTestShapes.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

struct Shape {
  NurbsVolume volume;
  NurbsInverseLattice lattice;
};

std::vector<Shape> shapes() {
  std::vector<Shape> result;
  for (const NurbsSurface& surface : {test::nurbsCylinder(4.5, 30.0), test::bentTube(40, 6, 1.5),
                                      test::wavyPeriodicTube(2), test::wavyPeriodicTube(9)}) {
    Shape shape;
    shape.volume = makeNurbsVolumeFromSurface(surface);
    shape.lattice = buildNurbsInverseLattice(shape.volume);
    result.push_back(std::move(shape));
  }
  return result;
}

Eigen::Vector3d pointAt(const NurbsVolume& volume, const Eigen::Vector3d& u) {
  Eigen::Vector3d point;
  evaluateNurbsVolume(volume, u, point);
  return point;
}

TEST(NurbsInverse, RandomInteriorPointsRoundTrip) {
  std::mt19937 random(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  NurbsInverseOptions options;
  options.tolerance = 1e-10;
  for (const auto& shape : shapes()) {
    int worstIterations = 0;
    for (int trial = 0; trial < 3000; ++trial) {
      // Interior: away from the surface (w = 0) and the ends (v = 0, 1); any angle; up to the central curve.
      const Eigen::Vector3d u(unit(random), 0.01 + 0.98 * unit(random), 0.01 + 0.99 * unit(random));
      const Eigen::Vector3d x = pointAt(shape.volume, u);
      const NurbsInverse inverse = invertNurbsVolume(shape.lattice, x, options);
      ASSERT_EQ(inverse.status, NurbsInverseStatus::Converged) << shape.volume.name << " u = " << u.transpose();
      EXPECT_LE((pointAt(shape.volume, inverse.parameter) - x).norm(), 1e-9) << shape.volume.name;
      EXPECT_LE(inverse.residual, options.tolerance);
      for (int d = 0; d < 3; ++d) {
        EXPECT_GE(inverse.parameter[d], shape.volume.domainStart(d));
        EXPECT_LE(inverse.parameter[d], shape.volume.domainEnd(d));
      }
      worstIterations = std::max(worstIterations, inverse.iterations);
    }
    EXPECT_LE(worstIterations, 40) << shape.volume.name;
  }
}

TEST(NurbsInverse, WarmStartsAlongALineConvergeInFewIterations) {
  NurbsInverseOptions options;
  options.tolerance = 1e-10;
  for (const auto& shape : shapes()) {
    // A line of samples 0.125 mm apart through the middle of the volume.
    const Eigen::Vector3d from = pointAt(shape.volume, Eigen::Vector3d(0.1, 0.5, 0.2));
    const Eigen::Vector3d to = pointAt(shape.volume, Eigen::Vector3d(0.6, 0.5, 0.2));
    const int samples = static_cast<int>((to - from).norm() / 0.125);
    NurbsInverse previous = invertNurbsVolume(shape.lattice, from, options);
    ASSERT_TRUE(previous.converged());
    long evaluations = 0;
    for (int s = 1; s <= samples; ++s) {
      const Eigen::Vector3d x = from + (to - from) * (static_cast<double>(s) / samples);
      const NurbsInverse inverse = invertNurbsVolumeFrom(shape.lattice, x, previous, options);
      ASSERT_TRUE(inverse.converged()) << shape.volume.name << " sample " << s;
      EXPECT_LE((pointAt(shape.volume, inverse.parameter) - x).norm(), 1e-9);
      evaluations += inverse.evaluations;
      previous = inverse;
    }
    EXPECT_LE(static_cast<double>(evaluations) / samples, 3.5) << shape.volume.name;
  }
}

TEST(NurbsInverse, FarStartsConvergeOrAreReported) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  NurbsInverseOptions options;
  options.tolerance = 1e-10;
  for (const auto& shape : shapes()) {
    int converged = 0, reported = 0;
    const int trials = 1000;
    for (int trial = 0; trial < trials; ++trial) {
      const Eigen::Vector3d u(unit(random), 0.02 + 0.96 * unit(random), 0.02 + 0.96 * unit(random));
      const Eigen::Vector3d x = pointAt(shape.volume, u);
      // Start half a turn round, at the other end and the other depth.
      const Eigen::Vector3d start(u[0] + 0.5, 1.0 - u[1], 1.0 - u[2]);
      const NurbsInverse run = newtonInvertNurbsVolume(shape.lattice.evaluator, x, start, options);
      if (run.converged()) {
        ++converged;
        EXPECT_LE((pointAt(shape.volume, run.parameter) - x).norm(), 1e-9);  // never a wrong "converged"
      } else {
        ++reported;
        EXPECT_GT(run.residual, options.tolerance);
        EXPECT_LE(run.iterations, options.maxIterations);
      }
      // With the lattice fallback every interior point converges from a far start.
      NurbsInverse far;
      far.parameter = start;
      far.point = pointAt(shape.volume, start);
      const NurbsInverse rescued = invertNurbsVolumeFrom(shape.lattice, x, far, options);
      ASSERT_TRUE(rescued.converged()) << shape.volume.name;
    }
    EXPECT_EQ(converged + reported, trials);
    EXPECT_GT(converged, trials / 2) << shape.volume.name << ": far starts should mostly converge on their own";
  }
}

TEST(NurbsInverse, PointsOutsideAreReportedOutside) {
  std::mt19937 random(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  NurbsInverseOptions options;
  for (const auto& shape : shapes()) {
    for (int trial = 0; trial < 500; ++trial) {
      const Eigen::Vector3d u(unit(random), 0.05 + 0.9 * unit(random), 0.0);
      Eigen::Vector3d onSurface;
      Eigen::Matrix3d jacobian;
      evaluateNurbsVolume(shape.volume, u, onSurface, &jacobian);
      const Eigen::Vector3d onAxis = pointAt(shape.volume, Eigen::Vector3d(u[0], u[1], 1.0));
      // Beyond the surface along the depth line, by 0.2 mm to 3 mm.
      const Eigen::Vector3d x = onSurface + (onSurface - onAxis).normalized() * (0.2 + 2.8 * unit(random));
      const NurbsInverse inverse = invertNurbsVolume(shape.lattice, x, options);
      EXPECT_EQ(inverse.status, NurbsInverseStatus::Outside) << shape.volume.name << " u = " << u.transpose();
      EXPECT_GT(inverse.residual, 0.1);
    }
    // Beyond the ends of the along direction.
    for (double end : {0.0, 1.0}) {
      Eigen::Vector3d point;
      Eigen::Matrix3d jacobian;
      evaluateNurbsVolume(shape.volume, Eigen::Vector3d(0.3, end, 0.5), point, &jacobian);
      const Eigen::Vector3d outward = (end == 0.0 ? -1.0 : 1.0) * jacobian.col(1).normalized();
      const Eigen::Vector3d x = point + 2.0 * outward;
      const NurbsInverse inverse = invertNurbsVolume(shape.lattice, x, options);
      EXPECT_EQ(inverse.status, NurbsInverseStatus::Outside) << shape.volume.name << " end " << end;
      if (mayLieInNurbsVolume(shape.lattice, x)) {
        EXPECT_NEAR(inverse.parameter[1], end, 1e-12);  // Newton stopped on the end face
      } else {
        // Rejected by the span boxes without Newton: the nearest lattice point's parameter.
        EXPECT_EQ(inverse.iterations, 0);
        EXPECT_EQ(inverse.parameter, shape.lattice.parameters[std::size_t(nearestLatticePoints(shape.lattice, x, 1)[0])]);
      }
    }
    // Far away.
    const NurbsInverse far = invertNurbsVolume(shape.lattice, Eigen::Vector3d(500, -300, 200), options);
    EXPECT_NE(far.status, NurbsInverseStatus::Converged);
  }
}

TEST(NurbsInverse, SpanBoxesHoldEveryPointOfTheVolume) {
  // The convex hull property the rejection relies on: V over a span lies in its control points' box.
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const auto& shape : shapes()) {
    const NurbsVolume& volume = shape.volume;
    int rejectedOutside = 0;
    for (int trial = 0; trial < 5000; ++trial) {
      Eigen::Vector3d u;
      for (int d = 0; d < 3; ++d) u[d] = volume.domainStart(d) + unit(random) * (volume.domainEnd(d) - volume.domainStart(d));
      ASSERT_TRUE(mayLieInNurbsVolume(shape.lattice, pointAt(volume, u))) << volume.name << " u = " << u.transpose();
      rejectedOutside += !mayLieInNurbsVolume(shape.lattice, pointAt(volume, u) + Eigen::Vector3d(1e3, 0, 0));
    }
    EXPECT_EQ(rejectedOutside, 5000) << volume.name;
  }
}

TEST(NurbsInverse, PointsOnTheCentralCurveConverge) {
  NurbsInverseOptions options;
  options.tolerance = 1e-10;
  for (const auto& shape : shapes())
    for (int s = 1; s < 20; ++s) {
      const Eigen::Vector3d x = nurbsVolumeCentralPoint(shape.volume, s / 20.0);
      const NurbsInverse inverse = invertNurbsVolume(shape.lattice, x, options);
      ASSERT_TRUE(inverse.converged()) << shape.volume.name << " s = " << s;
      EXPECT_LE((pointAt(shape.volume, inverse.parameter) - x).norm(), 1e-9);
    }
}

TEST(NurbsInverse, LatticeNearestPointsAreTheNearest) {
  const auto all = shapes();
  const auto& shape = all[1];
  std::mt19937 random(8);
  std::uniform_real_distribution<double> coordinate(-50, 50);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d x(coordinate(random), coordinate(random), coordinate(random) * 0.2);
    const auto nearest = nearestLatticePoints(shape.lattice, x, 3);
    ASSERT_EQ(nearest.size(), 3u);
    std::vector<double> distances;
    for (const auto& p : shape.lattice.points) distances.push_back((p - x).norm());
    std::sort(distances.begin(), distances.end());
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ((shape.lattice.points[nearest[k]] - x).norm(), distances[k]);
  }
}

TEST(NurbsInverse, OptionsAreChecked) {
  NurbsInverseOptions options;
  options.tolerance = 0;
  EXPECT_THROW(options.check(), Error);
  options = {};
  options.maxIterations = 0;
  EXPECT_THROW(options.check(), Error);
}

}  // namespace
}  // namespace hexflesh
