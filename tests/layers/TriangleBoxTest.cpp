// Triangle/box overlap against an independent reference: clipping the triangle by the box's six
// planes (Sutherland–Hodgman) leaves a non-empty polygon exactly when they overlap.
#include <gtest/gtest.h>

#include <random>

#include "hexflesh/mesh/TriangleBox.h"

namespace hexflesh {
namespace {

using Eigen::Vector3d;

bool clippedTriangleIsEmpty(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& centre,
                            const Vector3d& half) {
  std::vector<Vector3d> polygon{a, b, c};
  for (int axis = 0; axis < 3; ++axis)
    for (const double side : {-1.0, 1.0}) {
      // Keep side · (p − centre)[axis] ≤ half[axis].
      const auto inside = [&](const Vector3d& p) { return side * (p[axis] - centre[axis]) - half[axis]; };
      std::vector<Vector3d> next;
      for (std::size_t i = 0; i < polygon.size(); ++i) {
        const Vector3d& p = polygon[i];
        const Vector3d& q = polygon[(i + 1) % polygon.size()];
        const double fp = inside(p), fq = inside(q);
        if (fp <= 0) next.push_back(p);
        if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) next.push_back(p + fp / (fp - fq) * (q - p));
      }
      polygon = std::move(next);
      if (polygon.empty()) return true;
    }
  return false;
}

TEST(TriangleBox, HandPickedCases) {
  const Vector3d centre(0, 0, 0), half(1, 1, 1);
  // Inside, far away, and crossing.
  EXPECT_TRUE(triangleOverlapsBox({-0.1, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, centre, half));
  EXPECT_FALSE(triangleOverlapsBox({5, 5, 5}, {6, 5, 5}, {5, 6, 5}, centre, half));
  EXPECT_TRUE(triangleOverlapsBox({-5, -5, 0}, {5, -5, 0}, {0, 5, 0}, centre, half));  // a big triangle through it
  // Lying in the box's top face, and touching it at one corner: both overlap (closed boxes).
  EXPECT_TRUE(triangleOverlapsBox({-5, -5, 1}, {5, -5, 1}, {0, 5, 1}, centre, half));
  EXPECT_TRUE(triangleOverlapsBox({1, 1, 1}, {2, 1, 1}, {1, 2, 1}, centre, half));
  EXPECT_FALSE(triangleOverlapsBox({-5, -5, 1.001}, {5, -5, 1.001}, {0, 5, 1.001}, centre, half));
  // Bounds overlap, plane crosses the box, but an edge cross-product axis separates them: a sliver
  // that passes beside the box's (1, 1, z) edge.
  EXPECT_FALSE(triangleOverlapsBox({1.6, 0.5, -3}, {0.5, 1.6, -3}, Vector3d(1.35, 1.35, 3), centre, half));
}

TEST(TriangleBox, MatchesClippingOnRandomTriangles) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> coordinate(-2.5, 2.5), size(0.2, 1.5);
  int overlaps = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vector3d a(coordinate(random), coordinate(random), coordinate(random));
    const Vector3d b = a + Vector3d(coordinate(random), coordinate(random), coordinate(random)) * 0.6;
    const Vector3d c = a + Vector3d(coordinate(random), coordinate(random), coordinate(random)) * 0.6;
    const Vector3d centre(coordinate(random) * 0.3, coordinate(random) * 0.3, coordinate(random) * 0.3);
    const Vector3d half(size(random), size(random), size(random));
    const bool expected = !clippedTriangleIsEmpty(a, b, c, centre, half);
    overlaps += expected;
    ASSERT_EQ(triangleOverlapsBox(a, b, c, centre, half), expected) << "trial " << trial;
  }
  EXPECT_GT(overlaps, 2000);
  EXPECT_LT(overlaps, 18000);
}

}  // namespace
}  // namespace hexflesh
