#include "hexflesh/nurbs/NurbsCurve.h"

#include <gtest/gtest.h>

#include "NurbsTestShapes.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

using test::circleReference;
using test::rationalCircle;

TEST(NurbsCurve, RationalQuadraticCircleReproducesExactPoints) {
  const double radius = 7.25;
  const NurbsCurve circle = rationalCircle(radius);
  checkNurbsCurve(circle, "circle");
  for (int s = 0; s <= 4000; ++s) {
    const double u = s / 4000.0;
    const Eigen::Vector3d point = nurbsCurvePoint(circle, u);
    EXPECT_NEAR(point.norm(), radius, 1e-12 * radius) << "u = " << u;
    EXPECT_LE((point - circleReference(radius, u)).norm(), 1e-12 * radius) << "u = " << u;
  }
  // The quarter points are the control points on the circle.
  EXPECT_LE((nurbsCurvePoint(circle, 0.25) - Eigen::Vector3d(0, radius, 0)).norm(), 1e-12 * radius);
  EXPECT_LE((nurbsCurvePoint(circle, 0.5) - Eigen::Vector3d(-radius, 0, 0)).norm(), 1e-12 * radius);
}

TEST(NurbsCurve, CircleDerivativesMatchCentralDifferences) {
  const double radius = 3.0;
  const NurbsCurve circle = rationalCircle(radius);
  std::vector<Eigen::Vector3d> derivatives, plus, minus;
  const double h = 1e-5;
  for (int s = 1; s < 400; ++s) {
    const double u = s / 400.0 + 0.00123;  // off the knots, where the curve is C1 but not C2
    if (std::abs(u * 4 - std::round(u * 4)) < 4 * h) continue;
    evaluateNurbsCurve(circle, u, 3, derivatives);
    evaluateNurbsCurve(circle, u + h, 2, plus);
    evaluateNurbsCurve(circle, u - h, 2, minus);
    for (int k = 1; k <= 3; ++k) {
      const Eigen::Vector3d difference = (plus[k - 1] - minus[k - 1]) / (2 * h);
      EXPECT_LE((derivatives[k] - difference).norm(), 1e-6 * (1 + difference.norm())) << "u = " << u << " order " << k;
    }
    // A circle's tangent is perpendicular to its radius.
    EXPECT_NEAR(derivatives[0].dot(derivatives[1]), 0.0, 1e-10 * derivatives[1].norm() * radius);
  }
}

TEST(NurbsCurve, CheckNamesTheDefect) {
  NurbsCurve curve = rationalCircle(1.0);
  curve.knots.pop_back();
  try {
    checkNurbsCurve(curve, "curve 'c'");
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("knot vector has 11 values but control count 9 + degree 2 + 1 = 12"),
              std::string::npos)
        << error.what();
  }
  curve = rationalCircle(1.0);
  curve.weights[3] = -1;
  EXPECT_THROW(checkNurbsCurve(curve, "c"), Error);
  curve = rationalCircle(1.0);
  curve.knots[5] = 0.1;
  EXPECT_THROW(checkNurbsCurve(curve, "c"), Error);
}

}  // namespace
}  // namespace hexflesh
