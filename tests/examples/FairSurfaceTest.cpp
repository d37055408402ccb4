// The fairing of the forehead's outer skin (tools/prepare-example/FairSurface.h) on a terraced slope
// whose exact surface is known: the terraces shrink, no vertex moves more than it may or off its line,
// the fixed rim stays, no triangle turns over, and a pair of vertices 1e-6 mm apart moves as one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "FairSurface.h"

namespace hexflesh::prepare {
namespace {

constexpr int kSide = 61;           // vertices per side
constexpr double kSpacing = 0.25;   // mm
constexpr double kSlope = 0.2;      // the exact surface z = 0.2 x
constexpr double kTerrace = 0.125;  // mm, the height of one terrace

/// z = kSlope x rounded to terraces, on a grid of kSide² vertices in two triangles per square; with
/// the edge from vertex (30, 30) to (31, 30) split 1e-6 mm from its start, by the last vertex.
SurfaceMesh terracedSlope() {
  SurfaceMesh mesh;
  mesh.name = "slope";
  for (int j = 0; j < kSide; ++j)
    for (int i = 0; i < kSide; ++i) {
      const double x = i * kSpacing;
      mesh.vertices.emplace_back(x, j * kSpacing, kTerrace * std::round(kSlope * x / kTerrace));
    }
  const auto id = [](int i, int j) { return j * kSide + i; };
  const std::int32_t twin = std::int32_t(mesh.vertices.size());
  mesh.vertices.push_back(mesh.vertices[id(30, 30)] + Eigen::Vector3d(1e-6, 0, 0));
  for (int j = 0; j + 1 < kSide; ++j)
    for (int i = 0; i + 1 < kSide; ++i) {
      const std::array<std::int32_t, 4> q{id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      if (i == 30 && j == 30) {  // (a, b, c) with the edge a–b split at the twin t: (a, t, c), (t, b, c)
        mesh.triangles.push_back({q[0], twin, q[2]});
        mesh.triangles.push_back({twin, q[1], q[2]});
      } else {
        mesh.triangles.push_back({q[0], q[1], q[2]});
      }
      if (i == 30 && j == 29) {  // (p, b, a), b–a the same edge: (p, b, t), (p, t, a)
        mesh.triangles.push_back({q[0], q[2], twin});
        mesh.triangles.push_back({q[0], twin, q[3]});
      } else {
        mesh.triangles.push_back({q[0], q[2], q[3]});
      }
    }
  return mesh;
}

double facingUp(const SurfaceMesh& mesh, const std::array<std::int32_t, 3>& t) {
  return (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).z();
}

/// The largest |z − kSlope x| over the vertices at least `margin` vertices from the rim.
double largestRelief(const SurfaceMesh& mesh, int margin) {
  double largest = 0;
  for (int j = margin; j < kSide - margin; ++j)
    for (int i = margin; i < kSide - margin; ++i) {
      const Eigen::Vector3d& p = mesh.vertices[std::size_t(j * kSide + i)];
      largest = std::max(largest, std::abs(p.z() - kSlope * p.x()));
    }
  return largest;
}

TEST(FairSurface, TerracesShrinkWithinTheOffsetAndNoTriangleTurns) {
  const SurfaceMesh before = terracedSlope();
  SurfaceMesh mesh = before;
  const std::size_t n = mesh.vertices.size();
  std::vector<bool> movable(n, true);
  for (int j = 0; j < kSide; ++j)
    for (int i = 0; i < kSide; ++i)
      if (i == 0 || j == 0 || i == kSide - 1 || j == kSide - 1) movable[std::size_t(j * kSide + i)] = false;
  // Up, tilted by a little noise that the fairing's averaging of directions must absorb.
  std::vector<Eigen::Vector3d> directions(n);
  for (std::size_t v = 0; v < n; ++v)
    directions[v] = Eigen::Vector3d(0.05 * std::sin(7.0 * double(v)), 0.05 * std::cos(3.0 * double(v)), 1).normalized();
  const double maxOffset = 0.1;
  const FairingResult result = fairAlongDirections(mesh, movable, directions, 40, maxOffset, 1e-3);

  EXPECT_NEAR(largestRelief(before, 5), 0.05, 1e-9);  // at x = 0.25 k: 0.2 x off the nearest 0.125 by 0.05 at most
  EXPECT_LT(largestRelief(mesh, 5), 0.02);            // measured: 0.0131
  EXPECT_EQ(result.moved, std::int64_t(4 * (kSide - 2) * (kSide - 2) / 4 + 1));
  EXPECT_EQ(result.welded, 1);
  EXPECT_LE(result.largestOffset, maxOffset);
  double largestSideways = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const Eigen::Vector3d moved = mesh.vertices[v] - before.vertices[v];
    if (!movable[v]) {
      ASSERT_EQ(moved.norm(), 0.0) << v;
      continue;
    }
    ASSERT_LE(moved.norm(), maxOffset + 1e-12) << v;
    // Along the vertex's averaged direction: within a few degrees of up, never sideways of it by more.
    largestSideways =
        std::max(largestSideways, std::hypot(moved.x(), moved.y()) / std::max(std::abs(moved.z()), 1e-300));
  }
  EXPECT_LT(largestSideways, 0.05);
  for (const auto& t : mesh.triangles) ASSERT_GT(facingUp(mesh, t), 0.0);
  // The split pair moved as one.
  const std::size_t twin = n - 1, original = 30 * kSide + 30;
  EXPECT_EQ((mesh.vertices[twin] - mesh.vertices[original]).norm(),
            (before.vertices[twin] - before.vertices[original]).norm());
}

TEST(FairSurface, ASpikeIsHeldAtTheLargestOffset) {
  SurfaceMesh mesh = terracedSlope();
  const std::size_t n = mesh.vertices.size(), spike = 20 * kSide + 20;
  const double z = mesh.vertices[spike].z();
  mesh.vertices[spike].z() += 1.0;
  std::vector<bool> movable(n, false);
  for (int j = 10; j <= 28; ++j)
    for (int i = 10; i <= 28; ++i) movable[std::size_t(j * kSide + i)] = true;
  const std::vector<Eigen::Vector3d> up(n, Eigen::Vector3d::UnitZ());
  const FairingResult result = fairAlongDirections(mesh, movable, up, 40, 0.3, 1e-3);
  EXPECT_EQ(result.moved, 19 * 19);
  EXPECT_GE(result.clamped, 1);
  EXPECT_DOUBLE_EQ(result.largestOffset, 0.3);
  EXPECT_NEAR(mesh.vertices[spike].z(), z + 0.7, 1e-12);
}

TEST(FairSurface, AStepThatWouldTurnATriangleOverIsTakenBack) {
  // A riser as marching cubes leaves them: the sliver (A, B, C) stands nearly vertical, 0.01 mm wide,
  // with A 1 mm above B and C. A's other neighbours, D and E, lie 2 mm below, so its umbrella pulls it
  // down to z = −1, through the level of B and C: the sliver's normal (z, 0, 0.01) for A at height z
  // turns over once z < −1e-4.
  SurfaceMesh mesh;
  mesh.name = "riser";
  mesh.vertices = {{0, 0, 1}, {0.01, 0, 0}, {0.01, 1, 0}, {-1, 0, -2}, {-1, 1, -2}};
  mesh.triangles = {{0, 1, 2}, {0, 3, 4}};
  const std::vector<bool> movable{true, false, false, false, false};
  const std::vector<Eigen::Vector3d> up(5, Eigen::Vector3d::UnitZ());
  const FairingResult result = fairAlongDirections(mesh, movable, up, 40, 3.0, 1e-3);
  EXPECT_GT(result.heldBack, 0);
  EXPECT_GT(mesh.vertices[0].z(), -1e-4);
  EXPECT_LT(mesh.vertices[0].z(), 0.5);  // it came down as far as the sliver let it
}

}  // namespace
}  // namespace hexflesh::prepare
