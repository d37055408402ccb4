// Depths from the distance grid against analytic distances: a sphere, and a plane.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "TestMeshes.h"
#include "hexflesh/layers/SkinDistance.h"

namespace hexflesh {
namespace {

using Eigen::Vector3d;

// A sphere of radius R = 10 mm (icosphere, 5 subdivisions: 20,480 triangles) on a 0.5 mm grid.
// Expected error: the facets lie inside the sphere by at most R (1 − cos θ) ≈ 0.002 mm (θ the angle
// from a facet's centre to its corners), and trilinear interpolation of the distance |x| − R, whose
// second derivatives are at most 1/r, errs by at most h²/8 · 2/r = 0.0089 mm at r ≥ 7 mm (depth ≤ 3 mm).
// Stated bound: 0.012 mm.
TEST(SkinDistance, SphereDepthsMatchTheAnalyticDistance) {
  const double radius = 10, h = 0.5;
  const SurfaceMesh sphere = test::makeSphere({0, 0, 0}, radius, 5, "skin");
  const SkinDistance distance(sphere, {-10, -10, -10}, h, 3.0 + 2 * std::sqrt(3.0) * h);
  SkinDistance::Cursor cursor(distance);
  std::mt19937_64 random(3);
  std::normal_distribution<double> direction;
  std::uniform_real_distribution<double> depth(0.0, 3.0);
  double worst = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vector3d unit = Vector3d(direction(random), direction(random), direction(random)).normalized();
    const double d = depth(random);
    const Vector3d p = unit * (radius - d);
    worst = std::max(worst, std::abs(cursor.depth(p) - d));
  }
  EXPECT_LT(worst, 0.012);
  // Beyond the band every depth reads as the band's width.
  EXPECT_DOUBLE_EQ(cursor.depth({0, 0, 0}), distance.bandWidth());
}

/// Distance from p to segment ab.
double segmentDistance(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - (a + t * (b - a))).norm();
}

/// Distance from p to triangle abc the plain way: the plane distance where p projects inside the
/// triangle (all three edge tests agree), else the nearest edge.
double triangleDistance(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d n = (b - a).cross(c - a).normalized();
  const Vector3d q = p - n * n.dot(p - a);
  const bool inside =
      (b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 && (a - c).cross(q - c).dot(n) >= 0;
  if (inside) return std::abs(n.dot(p - a));
  return std::min({segmentDistance(p, a, b), segmentDistance(p, b, c), segmentDistance(p, c, a)});
}

// Every voxel of the band holds the exact distance to the closest triangle (against a brute-force
// search over all triangles), signed negative inside; and every voxel centre within the band on the
// inner side (or within two voxels outside) is in the band. The sphere's triangles are smaller than
// a voxel, so the closest points of neighbouring voxels skip triangles as the band grows inward.
TEST(SkinDistance, TheBandHoldsExactDistancesAndEveryVoxelWithinIt) {
  const double radius = 5, h = 0.5, band = 2.0;
  const SurfaceMesh sphere = test::makeSphere({0, 0, 0}, radius, 4, "skin");
  const SkinDistance distance(sphere, {-6, -6, -6}, h, band);
  auto accessor = distance.grid().getConstAccessor();
  int checked = 0;
  for (int i = 11; i < 25; ++i)  // one octant: the rest is the same by symmetry
    for (int j = 11; j < 25; ++j)
      for (int k = 11; k < 25; ++k) {
        const Vector3d centre(-6 + (i + 0.5) * h, -6 + (j + 0.5) * h, -6 + (k + 0.5) * h);
        double exact = std::numeric_limits<double>::infinity();
        for (const auto& t : sphere.triangles)
          exact = std::min(
              exact, triangleDistance(centre, sphere.vertices[t[0]], sphere.vertices[t[1]], sphere.vertices[t[2]]));
        const bool inside = centre.norm() < radius - 0.01;
        float value = 0;
        const bool active = accessor.probeValue(openvdb::Coord(i, j, k), value);
        // Voxels right at the band's edge may go either way by rounding.
        if (std::abs(exact - (inside ? band : 2 * h)) < 1e-6) continue;
        const bool expected = inside ? exact < band : exact < 2 * h;
        ASSERT_EQ(active, expected) << "voxel " << i << " " << j << " " << k << " at distance " << exact;
        if (!active) continue;
        EXPECT_NEAR(value, inside ? -exact : exact, 1e-5) << "voxel " << i << " " << j << " " << k;
        ++checked;
      }
  EXPECT_GT(checked, 600);
}

// Chunks: a band kept in eight regions that split the sphere's grid at one voxel holds, region by
// region, exactly the values and the voxels of the whole band (the merge of chunks is the whole
// grid), and nothing outside its region. So does a box 1.75 mm deep, which holds no voxel next to
// the surface: its voxels join the band only through voxels several rounds outside it.
TEST(SkinDistance, RegionsHoldExactlyTheWholeBandsValues) {
  const double radius = 5, h = 0.5, band = 2.0;
  const SurfaceMesh sphere = test::makeSphere({0, 0, 0}, radius, 4, "skin");
  const std::array<double, 3> origin{-6, -6, -6};
  const SkinDistance whole(sphere, origin, h, band);
  const auto wholeValues = whole.grid().getConstAccessor();
  const openvdb::CoordBBox bounds = whole.grid().evalActiveVoxelBoundingBox();
  const std::array<std::int32_t, 3> split{13, 10, 15};  // off the centre voxel (12) on every axis
  std::vector<SkinDistance::Region> regions;
  for (int corner = 0; corner < 8; ++corner) {
    SkinDistance::Region region = SkinDistance::Region::everywhere();
    for (std::size_t a = 0; a < 3; ++a)
      ((corner >> a) & 1 ? region.lo[a] : region.hi[a]) = (corner >> a) & 1 ? split[a] : split[a] - 1;
    regions.push_back(region);
  }
  // Four voxels 1.75 mm deep (centres (±0.25, ±0.25, −3.25) mm): no voxel within one voxel of them
  // lies within the seeds' reach of the surface.
  regions.push_back({{11, 11, 5}, {12, 12, 5}});
  std::int64_t compared = 0, deep = 0;
  for (std::size_t corner = 0; corner < regions.size(); ++corner) {
    const SkinDistance::Region& region = regions[corner];
    const SkinDistance part(sphere, origin, h, band, 0.0, region);
    auto partValues = part.grid().getConstAccessor();
    for (auto voxel = bounds.begin(); voxel; ++voxel) {
      const openvdb::Coord c = *voxel;
      bool inside = true;
      for (int a = 0; a < 3; ++a)
        inside = inside && c[a] >= region.lo[std::size_t(a)] && c[a] <= region.hi[std::size_t(a)];
      float expected = 0, value = 0;
      const bool expectedActive = wholeValues.probeValue(c, expected) && inside;
      const bool active = partValues.probeValue(c, value);
      ASSERT_EQ(active, expectedActive) << "voxel " << c << " of region " << corner;
      if (!active) continue;
      ASSERT_EQ(value, expected) << "voxel " << c << " of region " << corner;
      ++(corner < 8 ? compared : deep);
    }
  }
  EXPECT_EQ(compared, std::int64_t(whole.grid().activeVoxelCount()));
  EXPECT_EQ(deep, 4);
}

// A plane's signed distance is linear, so trilinear interpolation is exact up to float storage,
// also within a cell of the surface (where |d| has its kink).
TEST(SkinDistance, PlaneDepthsAreExactAlsoNextToTheSurface) {
  SurfaceMesh top;
  top.name = "top";
  top.vertices = {{-5, -5, 2.3}, {5, -5, 2.3}, {5, 5, 2.3}, {-5, 5, 2.3}};
  top.triangles = {{0, 1, 2}, {0, 2, 3}};
  const SkinDistance distance(top, {0, 0, 0}, 0.5, 2.0);
  SkinDistance::Cursor cursor(distance);
  for (double z = 0.8; z < 2.3; z += 0.0137) EXPECT_NEAR(cursor.depth({1.13, 0.71, z}), 2.3 - z, 2e-6) << "z " << z;
  double low = 0, high = 0;
  ASSERT_TRUE(cursor.depthBounds({1.25, 1.25, 1.25}, {0.2, 0.2, 0.2}, low, high));
  EXPECT_NEAR(low, 1.05 - 0.2, 1e-5);  // slope 1 along z only
  EXPECT_NEAR(high, 1.05 + 0.2, 1e-5);
}

}  // namespace
}  // namespace hexflesh
