// Equation 6 against the solver's rule (docs/solver.md): a bound vertex placed by the trilinear
// interpolation of its element's eight nodes, x(p) = Σ_c N_c(t) X_c with t_i = 1 − w_i, lands on the
// vertex at rest and follows any affine map of the nodes, also outside the model (extrapolation); and
// the binding does not depend on the thread count.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstring>
#include <random>

#include "TestMeshes.h"
#include "hexflesh/bind/BindSurface.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/voxel/VoxelModel.h"

namespace hexflesh {
namespace {

/// An L-shaped block of cuboid elements with a tunnel through it, ids in tile order as the voxelise
/// stage numbers them.
struct LBlock {
  GridFrame frame;
  std::vector<std::array<std::int32_t, 3>> index;
  std::vector<std::int32_t> flat() const {
    std::vector<std::int32_t> rows;
    for (const auto& v : index) rows.insert(rows.end(), v.begin(), v.end());
    return rows;
  }
  LBlock() {
    frame.origin = {10.0, -4.0, 2.0};
    frame.voxelSize = {0.6, 0.45, 0.8};
    frame.voxels = {30, 24, 14};
    std::vector<std::pair<std::uint64_t, std::array<std::int32_t, 3>>> keyed;
    const std::array<std::int32_t, 3> tiles{frame.tiles(0), frame.tiles(1), frame.tiles(2)};
    for (std::int32_t i = 0; i < 30; ++i)
      for (std::int32_t j = 0; j < 24; ++j)
        for (std::int32_t k = 0; k < 14; ++k) {
          if (i >= 15 && k >= 6) continue;                     // the L's notch
          if (j >= 10 && j < 13 && k >= 2 && k < 4) continue;  // the tunnel along x
          keyed.push_back({tileOrderKey(tiles, i, j, k), {i, j, k}});
        }
    std::sort(keyed.begin(), keyed.end());
    for (const auto& [key, v] : keyed) index.push_back(v);
  }
  Eigen::Vector3d node(const std::array<std::int32_t, 3>& voxel, int corner) const {
    Eigen::Vector3d x;
    for (int a = 0; a < 3; ++a) x[a] = frame.planeCoordinate(a, voxel[a] + kHexCorners[corner][a]);
    return x;
  }
};

/// The solver's rule: the vertex from its element's eight (moved) node positions and its weights.
template <typename Nodes>
Eigen::Vector3d followElement(const Nodes& nodes, const std::array<double, 3>& w) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int c = 0; c < 8; ++c) {
    double n = 1;
    for (int a = 0; a < 3; ++a) {
      const double t = 1 - w[a];
      n *= kHexCorners[c][a] ? t : 1 - t;
    }
    x += n * nodes(c);
  }
  return x;
}

/// Vertices inside the block, in the tunnel and the notch, and up to 20 mm outside it.
SurfaceMesh scatteredVertices(int count, unsigned seed) {
  SurfaceMesh mesh;
  mesh.name = "scattered";
  std::mt19937 random(seed);
  // Every other vertex in the block's bounds (10 … 28, −4 … 6.8, 2 … 13.2), the others up to 20 mm beyond.
  std::uniform_real_distribution<double> x(-10, 48), y(-24, 27), z(-18, 33), bx(10, 28), by(-4, 6.8), bz(2, 13.2);
  for (int v = 0; v < count; ++v)
    mesh.vertices.push_back(v % 2 ? Eigen::Vector3d(x(random), y(random), z(random))
                                  : Eigen::Vector3d(bx(random), by(random), bz(random)));
  for (int v = 0; v + 2 < count; v += 3) mesh.triangles.push_back({v, v + 1, v + 2});
  return mesh;
}

TEST(BindSurface, AtRestTheBoundPositionsReproduceTheVertices) {
  const LBlock block;
  const NearestElement nearest(block.frame, block.flat());
  SurfaceMesh mesh = scatteredVertices(20000, 3);
  // A sphere around the block's far corner, half inside and half outside.
  const SurfaceMesh sphere = test::makeSphere({28, 6.8, 13.2}, 4.0, 3);
  mesh.vertices.insert(mesh.vertices.end(), sphere.vertices.begin(), sphere.vertices.end());
  const BoundSurface bound = bindSurface(nearest, mesh);
  ASSERT_EQ(bound.element.size(), mesh.vertices.size());
  int inside = 0, outside = 0;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const auto& voxel = block.index[std::size_t(bound.element[v])];
    const Eigen::Vector3d x = followElement([&](int c) { return block.node(voxel, c); }, bound.weights[v]);
    ASSERT_LT((x - mesh.vertices[v]).norm(), 1e-6) << "vertex " << v;
    const bool extrapolated =
        std::any_of(bound.weights[v].begin(), bound.weights[v].end(), [](double w) { return w < 0 || w > 1; });
    (extrapolated ? outside : inside)++;
  }
  EXPECT_GT(inside, 5000);
  EXPECT_GT(outside, 10000);
  const BindStatistics stats = bindStatistics(bound);
  EXPECT_EQ(stats.vertices, std::int64_t(mesh.vertices.size()));
  EXPECT_EQ(stats.extrapolated, outside);
  // The farthest excursion is beyond the block's +y face (y up to 27; the last elements' corner 0 at
  // y = −4 + 23 · 0.45 = 6.35): w_y = 1 − (27 − 6.35) / 0.45, an excursion of 44.89 below 0.
  EXPECT_NEAR(stats.largestExcursion, (27 - 6.35) / 0.45 - 1, 0.02);
}

TEST(BindSurface, BoundVerticesFollowAnAffineMapOfTheNodes) {
  const LBlock block;
  const NearestElement nearest(block.frame, block.flat());
  const SurfaceMesh mesh = scatteredVertices(20000, 5);
  const BoundSurface bound = bindSurface(nearest, mesh);
  Eigen::Matrix3d a;
  a << 1.3, 0.2, -0.4,  //
      -0.1, 0.8, 0.3,   //
      0.25, -0.35, 1.1;
  ASSERT_GT(std::abs(a.determinant()), 0.5);
  const Eigen::Vector3d b(-7.5, 3.25, 12.0);
  int extrapolated = 0;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const auto& voxel = block.index[std::size_t(bound.element[v])];
    const Eigen::Vector3d x =
        followElement([&](int c) { return Eigen::Vector3d(a * block.node(voxel, c) + b); }, bound.weights[v]);
    ASSERT_LT((x - (a * mesh.vertices[v] + b)).norm(), 1e-6)
        << "vertex " << v << " at " << mesh.vertices[v].transpose();
    extrapolated +=
        std::any_of(bound.weights[v].begin(), bound.weights[v].end(), [](double w) { return w < 0 || w > 1; });
  }
  EXPECT_GT(extrapolated, 9000);
}

TEST(BindSurface, WeightsAreEquationSixFromCornerZero) {
  const LBlock block;
  const NearestElement nearest(block.frame, block.flat());
  SurfaceMesh mesh;
  mesh.name = "two";
  // Inside voxel (3, 4, 5) at fractions (0.25, 0.5, 0.75); and 1.2 mm beyond the block's -x face by
  // voxel (0, 0, 0)'s centre.
  mesh.vertices = {{10 + 3.25 * 0.6, -4 + 4.5 * 0.45, 2 + 5.75 * 0.8}, {10 - 1.2, -4 + 0.5 * 0.45, 2 + 0.5 * 0.8}};
  const BoundSurface bound = bindSurface(nearest, mesh);
  EXPECT_EQ(block.index[std::size_t(bound.element[0])], (std::array<std::int32_t, 3>{3, 4, 5}));
  EXPECT_NEAR(bound.weights[0][0], 0.75, 1e-12);
  EXPECT_NEAR(bound.weights[0][1], 0.5, 1e-12);
  EXPECT_NEAR(bound.weights[0][2], 0.25, 1e-12);
  EXPECT_EQ(block.index[std::size_t(bound.element[1])], (std::array<std::int32_t, 3>{0, 0, 0}));
  EXPECT_NEAR(bound.weights[1][0], 1 + 1.2 / 0.6, 1e-12);  // 3: two voxels beyond corner 0
  EXPECT_NEAR(bound.weights[1][1], 0.5, 1e-12);
  EXPECT_NEAR(bound.weights[1][2], 0.5, 1e-12);
}

TEST(BindSurface, OneAndTwoThreadsBindBitwiseAlike) {
  const LBlock block;
  const NearestElement nearest(block.frame, block.flat());
  const SurfaceMesh mesh = scatteredVertices(50000, 9);
  const auto bindWith = [&](int threads) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    return bindSurface(nearest, mesh);
  };
  const BoundSurface one = bindWith(1), two = bindWith(2);
  EXPECT_EQ(one.element, two.element);
  ASSERT_EQ(one.weights.size(), two.weights.size());
  EXPECT_EQ(0, std::memcmp(one.weights.data(), two.weights.data(), one.weights.size() * sizeof(one.weights[0])));
}

TEST(BindSurface, NoElementsIsAnErrorNamingTheSurface) {
  GridFrame frame;
  frame.voxels = {4, 4, 4};
  const NearestElement nearest(frame, {});
  SurfaceMesh mesh = scatteredVertices(3, 1);
  mesh.name = "face";
  mesh.file = "face.obj";
  try {
    bindSurface(nearest, mesh);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("face.obj: surface 'face' has no element"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace hexflesh
