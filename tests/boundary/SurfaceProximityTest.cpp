// Closest points, their side and box overlaps of SurfaceProximity against brute force over every
// triangle and against the analytic inside of a sphere and a box.
#include <gtest/gtest.h>

#include <random>

#include "TestMeshes.h"
#include "hexflesh/boundary/SurfaceProximity.h"
#include "hexflesh/mesh/TriangleBox.h"

namespace hexflesh {
namespace {

using Eigen::Vector3d;

/// Distance from p to triangle (a, b, c) by minimising over a fine barycentric lattice refined
/// around the best point: independent of any closed-form closest-point routine.
double bruteDistance(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  double best = std::numeric_limits<double>::infinity();
  double u0 = 0, v0 = 0, span = 1;
  for (int round = 0; round < 6; ++round) {
    const int steps = 40;
    double bestU = u0, bestV = v0;
    for (int i = -steps; i <= steps; ++i)
      for (int j = -steps; j <= steps; ++j) {
        const double u = std::clamp(u0 + span * i / steps, 0.0, 1.0), v = std::clamp(v0 + span * j / steps, 0.0, 1.0);
        if (u + v > 1) continue;
        const double d = (a + u * (b - a) + v * (c - a) - p).norm();
        if (d < best) {
          best = d;
          bestU = u;
          bestV = v;
        }
      }
    u0 = bestU;
    v0 = bestV;
    span /= 10;
  }
  return best;
}

TEST(SurfaceProximity, ClosestDistancesMatchBruteForceAndSidesMatchTheBox) {
  // A box: closest points on its faces, edges and corners, whose triangle normals alone would give
  // the wrong side next to the edges; the pseudo-normal gives the analytic inside.
  const SurfaceMesh box = test::makeBox({0, 0, 0}, {4, 3, 2});
  const SurfaceProximity proximity(box);
  EXPECT_NEAR(proximity.signedVolume(), 24.0, 1e-12);
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> coordinate(-1.0, 5.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const Vector3d p(coordinate(random), coordinate(random) * 0.75, coordinate(random) * 0.5);
    double brute = std::numeric_limits<double>::infinity();
    for (const auto& t : box.triangles)
      brute = std::min(brute, bruteDistance(p, box.vertices[t[0]], box.vertices[t[1]], box.vertices[t[2]]));
    SurfacePoint closest;
    ASSERT_TRUE(proximity.closestPoint(p, 10.0, closest));
    EXPECT_NEAR(closest.distance, brute, 1e-5) << p.transpose();
    const bool inside = p.x() > 0 && p.x() < 4 && p.y() > 0 && p.y() < 3 && p.z() > 0 && p.z() < 2;
    if (closest.distance > 1e-9) {
      EXPECT_EQ(closest.signedDistance < 0, inside) << p.transpose();
    }
    EXPECT_NEAR(std::abs(closest.signedDistance), closest.distance, 0.0);
    EXPECT_NEAR(closest.normal.norm(), 1.0, 1e-12);
  }
  // Beyond the search radius there is no answer.
  SurfacePoint far;
  EXPECT_FALSE(proximity.closestPoint({10, 10, 10}, 1.0, far));
}

TEST(SurfaceProximity, SphereSidesAndDistancesMatchTheAnalyticSphere) {
  const double radius = 5;
  const SurfaceMesh sphere = test::makeSphere({1, 2, 3}, radius, 4);
  const SurfaceProximity proximity(sphere);
  EXPECT_NEAR(proximity.signedVolume(), test::enclosedVolume(sphere), 1e-9);
  std::mt19937_64 random(11);
  std::normal_distribution<double> direction;
  std::uniform_real_distribution<double> offset(-1.0, 1.0);
  // Facets lie inside the sphere by at most R (1 − cos θ) with θ ≈ 0.04 rad at 4 subdivisions.
  const double facetGap = 0.01;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vector3d unit = Vector3d(direction(random), direction(random), direction(random)).normalized();
    const double d = offset(random);
    const Vector3d p = Vector3d(1, 2, 3) + (radius + d) * unit;
    SurfacePoint closest;
    ASSERT_TRUE(proximity.closestPoint(p, 2.0, closest));
    EXPECT_NEAR(closest.signedDistance, d, facetGap) << p.transpose();
    if (std::abs(d) > facetGap) {
      EXPECT_EQ(closest.signedDistance < 0, d < 0);
    }
  }
}

TEST(SurfaceProximity, BoxOverlapMatchesTestingEveryTriangle) {
  const SurfaceMesh sphere = test::makeSphere({0, 0, 0}, 3, 3);
  const SurfaceProximity proximity(sphere);
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> coordinate(-4.0, 4.0), size(0.05, 0.6);
  int hits = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vector3d centre(coordinate(random), coordinate(random), coordinate(random));
    const Vector3d half(size(random), size(random), size(random));
    bool expected = false;
    for (const auto& t : sphere.triangles)
      expected |=
          triangleOverlapsBox(sphere.vertices[t[0]], sphere.vertices[t[1]], sphere.vertices[t[2]], centre, half);
    ASSERT_EQ(proximity.overlapsBox(centre, half), expected) << centre.transpose();
    hits += expected;
  }
  EXPECT_GT(hits, 100);
}

TEST(SurfaceProximity, ClosedAsTheMeshTopologyCountsIt) {
  const SurfaceMesh box = test::makeBox({0, 0, 0}, {2, 1, 1});
  SurfaceMesh open = box, doubled = box, withRepeatedCorner = box;
  open.triangles.pop_back();
  doubled.triangles.push_back(box.triangles.front());
  withRepeatedCorner.triangles.push_back({0, 0, 1});  // skipped by the count, as by analyseTopology
  for (const SurfaceMesh* mesh :
       {&box, static_cast<const SurfaceMesh*>(&open), static_cast<const SurfaceMesh*>(&doubled),
        static_cast<const SurfaceMesh*>(&withRepeatedCorner)}) {
    const SurfaceProximity proximity(*mesh);
    EXPECT_EQ(proximity.closed(), analyseTopology(*mesh).closed()) << mesh->triangles.size();
  }
  EXPECT_TRUE(SurfaceProximity(box).closed());
  EXPECT_FALSE(SurfaceProximity(open).closed());
  EXPECT_FALSE(SurfaceProximity(doubled).closed());
  EXPECT_TRUE(SurfaceProximity(withRepeatedCorner).closed());
}

}  // namespace
}  // namespace hexflesh
