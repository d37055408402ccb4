#include "hexflesh/nurbs/NurbsSurface.h"

#include <gtest/gtest.h>

#include "NurbsTestShapes.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

TEST(NurbsSurface, CylinderReproducesExactPoints) {
  const double radius = 4.5, height = 30.0;
  const NurbsSurface cylinder = test::nurbsCylinder(radius, height);
  ASSERT_FALSE(findNurbsSurfaceDefect(cylinder).has_value());
  EXPECT_EQ(nurbsSurfaceClosure(cylinder), NurbsClosure::Clamped);
  for (int a = 0; a <= 200; ++a)
    for (int b = 0; b <= 20; ++b) {
      const double u = a / 200.0, v = b / 20.0;
      Eigen::Vector3d point;
      evaluateNurbsSurface(cylinder, Eigen::Vector2d(u, v), point);
      Eigen::Vector3d reference = test::circleReference(radius, u);
      reference.z() = height * v;
      EXPECT_LE((point - reference).norm(), 1e-12 * height) << u << " " << v;
      EXPECT_NEAR(point.head<2>().norm(), radius, 1e-12 * radius);
    }
}

TEST(NurbsSurface, PartialsMatchCentralDifferences) {
  for (const NurbsSurface& surface :
       {test::nurbsCylinder(4.5, 30.0), test::bentTube(40, 6, 1.5), test::wavyPeriodicTube(3)}) {
    ASSERT_FALSE(findNurbsSurfaceDefect(surface).has_value()) << surface.name;
    const double h = 1e-6;
    for (double u : {0.013, 0.2, 0.37, 0.61, 0.88}) {
      for (double v : {0.05, 0.33, 0.52, 0.97}) {
        Eigen::Vector3d point, plus, minus;
        Eigen::Matrix<double, 3, 2> partials;
        evaluateNurbsSurface(surface, Eigen::Vector2d(u, v), point, &partials);
        for (int d = 0; d < 2; ++d) {
          Eigen::Vector2d step = Eigen::Vector2d::Zero();
          step[d] = h;
          evaluateNurbsSurface(surface, Eigen::Vector2d(u, v) + step, plus);
          evaluateNurbsSurface(surface, Eigen::Vector2d(u, v) - step, minus);
          const Eigen::Vector3d difference = (plus - minus) / (2 * h);
          EXPECT_LE((partials.col(d) - difference).norm(), 1e-6 * (1 + difference.norm()))
              << surface.name << " " << u << " " << v;
        }
      }
    }
  }
}

TEST(NurbsSurface, PeriodicSurfaceIsClosedAndSmoothAcrossTheSeam) {
  const NurbsSurface surface = test::wavyPeriodicTube(11);
  EXPECT_EQ(nurbsSurfaceClosure(surface), NurbsClosure::Periodic);
  for (double v : {0.0, 0.25, 0.5, 1.0}) {
    Eigen::Vector3d atStart, atEnd;
    Eigen::Matrix<double, 3, 2> startPartials, endPartials;
    evaluateNurbsSurface(surface, Eigen::Vector2d(0.0, v), atStart, &startPartials);
    evaluateNurbsSurface(surface, Eigen::Vector2d(std::nextafter(1.0, 0.0), v), atEnd, &endPartials);
    EXPECT_LE((atStart - atEnd).norm(), 1e-12 * 50);
    EXPECT_LE((startPartials - endPartials).norm(), 1e-9 * startPartials.norm());
    // Parameters beyond the domain wrap.
    Eigen::Vector3d wrapped, inside;
    evaluateNurbsSurface(surface, Eigen::Vector2d(1.3, v), wrapped);
    evaluateNurbsSurface(surface, Eigen::Vector2d(0.3, v), inside);
    EXPECT_LE((wrapped - inside).norm(), 1e-12 * 50);
  }
}

std::string defectOf(const NurbsSurface& surface) {
  auto defect = findNurbsSurfaceDefect(surface);
  return defect ? defect->message : std::string("none");
}

TEST(NurbsSurface, DefectsAreFoundAndNamed) {
  NurbsSurface s = test::nurbsCylinder(1, 1);
  s.knots[1].push_back(1.0);
  EXPECT_NE(defectOf(s).find("knot vector v has 10 values but control count 5 + degree 3 + 1 = 9"), std::string::npos)
      << defectOf(s);
  s = test::nurbsCylinder(1, 1);
  s.knots[0][4] = 0.1;  // 0.25 0.25 -> 0.25 0.1
  EXPECT_NE(defectOf(s).find("knot vector u decreases at position 4"), std::string::npos) << defectOf(s);
  s = test::nurbsCylinder(1, 1);
  s.weights[12] = 0.0;
  EXPECT_NE(defectOf(s).find("weight 0 of control point 12 is not positive"), std::string::npos) << defectOf(s);
  EXPECT_EQ(findNurbsSurfaceDefect(s)->controlPointIndex, 12);
  s = test::nurbsCylinder(1, 1);
  s.controlPoints[s.index(8, 2)].x() += 0.01;  // last row of the clamped circle no longer equals the first
  EXPECT_NE(defectOf(s).find("net is not closed along u (clamped"), std::string::npos) << defectOf(s);
  EXPECT_EQ(findNurbsSurfaceDefect(s)->controlPointIndex, s.index(8, 2));
  s = test::wavyPeriodicTube(1);
  s.controlPoints[s.index(9, 3)].y() += 0.5;  // wrapped repeat of row 1
  EXPECT_NE(defectOf(s).find("net is not closed along u (periodic"), std::string::npos) << defectOf(s);
  s = test::wavyPeriodicTube(1);
  s.knots[0].back() += 0.05;  // breaks the periodic knot spacing
  EXPECT_NE(defectOf(s).find("neither clamped at both ends nor periodic"), std::string::npos) << defectOf(s);
  s = test::nurbsCylinder(1, 1);
  s.closedDirection = 1;
  s.alongDirection = 1;
  EXPECT_NE(defectOf(s).find("must be u and v"), std::string::npos) << defectOf(s);
  s = test::nurbsCylinder(1, 1);
  s.degrees[0] = 9;
  EXPECT_NE(defectOf(s).find("degree 9 along u"), std::string::npos) << defectOf(s);
  EXPECT_THROW(checkNurbsSurface(s, "muscle 'x'"), Error);
}

}  // namespace
}  // namespace hexflesh
