// The sliding distance grid, scan-converted from the surface's closest-point regions, against the
// analytic distance to a box and against SurfaceProximity's closest point (an Embree search over every triangle) at
// every voxel centre the grid may hold: the same activity and the same bits, on smooth, sharp, noisy, open and
// degenerate surfaces, for any thread count and chunk; and which edges and corners the regions make sharp.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <random>

#include "TestMeshes.h"
#include "hexflesh/boundary/SlidingDistanceGrid.h"
#include "hexflesh/mesh/ClosestPointRegions.h"
#include "voxelise/VoxeliseHarness.h"

namespace hexflesh {
namespace {

using Eigen::Vector3d;

// The block [0, 10] × [0, 8] × [0, 4] at 0.5 mm, whole or one of its chunks.
VoxelModel block(ChunkSpec chunk = {}) {
  return test::voxelise({{test::makeBox({0, 0, 0}, {10, 8, 4}, "tissue"), 0}}, test::cubes(0.5), chunk);
}

/// Every voxel of the grid's range (centres within the band of the box's nodes) holds exactly
/// closestPoint's signed distance where that lies within the band, and nothing elsewhere.
/// Returns how many voxels are active.
std::int64_t expectClosestPointValues(const SurfaceProximity& surface, const VoxelModel& model,
                                      const openvdb::FloatGrid& grid) {
  const double band = slidingBandWidth(model.frame), edge = 0.5;
  std::array<int, 3> first, last;
  for (int a = 0; a < 3; ++a) {
    first[a] = int(std::ceil((model.frame.planeCoordinate(a, model.box.firstVoxel(a)) - band) / edge - 0.5));
    last[a] = int(std::floor((model.frame.planeCoordinate(a, model.box.endVoxel(a, model.frame)) + band) / edge - 0.5));
  }
  auto accessor = grid.getConstAccessor();
  std::int64_t active = 0;
  for (int i = first[0]; i <= last[0]; ++i)
    for (int j = first[1]; j <= last[1]; ++j)
      for (int k = first[2]; k <= last[2]; ++k) {
        const Vector3d c((i + 0.5) * edge, (j + 0.5) * edge, (k + 0.5) * edge);
        SurfacePoint closest;
        const bool within = surface.closestPoint(c, band, closest);
        float value = 0;
        const bool on = accessor.probeValue(openvdb::Coord(i, j, k), value);
        EXPECT_EQ(on, within) << surface.mesh().name << " at " << c.transpose();
        if (!on || !within) continue;
        ++active;
        EXPECT_EQ(value, float(closest.signedDistance)) << surface.mesh().name << " at " << c.transpose();
      }
  EXPECT_EQ(std::int64_t(grid.activeVoxelCount()), active) << surface.mesh().name;
  return active;
}

/// Every value of `part` (a chunk's grid, or one made on fewer threads) is `whole`'s, bit for bit.
void expectValuesOf(const openvdb::FloatGrid& part, const openvdb::FloatGrid& whole) {
  auto accessor = whole.getConstAccessor();
  for (auto v = part.cbeginValueOn(); v; ++v) {
    float value = 0;
    ASSERT_TRUE(accessor.probeValue(v.getCoord(), value)) << v.getCoord();
    ASSERT_EQ(value, *v) << v.getCoord();
  }
}

/// A height field z = height(x, y) over [x0, x1] × [y0, y1], `cells` squares a side, facing +z:
/// an open surface.
template <class Height>
SurfaceMesh makeSheet(double x0, double x1, double y0, double y1, int cells, Height height, const std::string& name) {
  SurfaceMesh mesh;
  mesh.name = name;
  for (int r = 0; r <= cells; ++r)
    for (int c = 0; c <= cells; ++c) {
      const double x = x0 + (x1 - x0) * c / cells, y = y0 + (y1 - y0) * r / cells;
      mesh.vertices.emplace_back(x, y, height(x, y));
    }
  const auto at = [&](int r, int c) { return std::int32_t(r * (cells + 1) + c); };
  for (int r = 0; r < cells; ++r)
    for (int c = 0; c < cells; ++c) {
      mesh.triangles.push_back({at(r, c), at(r, c + 1), at(r + 1, c + 1)});
      mesh.triangles.push_back({at(r, c), at(r + 1, c + 1), at(r + 1, c)});
    }
  return mesh;
}

/// A sphere whose vertices are moved along their radius by up to ± `jitter` of it: concave, convex
/// and saddle corners at every scale.
SurfaceMesh makeNoisySphere(double jitter, unsigned seed) {
  SurfaceMesh mesh = test::makeSphere({5, 4, 2}, 3.0, 4, "noisy sphere");
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> scale(1 - jitter, 1 + jitter);
  for (auto& v : mesh.vertices) v = Vector3d(5, 4, 2) + scale(random) * (v - Vector3d(5, 4, 2));
  return mesh;
}

TEST(SlidingDistanceGrid, ValuesAreTheAnalyticDistanceToTheSkullOverTheWholeBand) {
  const VoxelModel model = block();
  const Vector3d low(-5, -5, -3), high(15, 13, -0.2);
  const SurfaceMesh skull = test::makeBox(low, high, "skull");
  const SurfaceProximity proximity(skull);
  const double band = slidingBandWidth(model.frame);
  EXPECT_NEAR(band, std::sqrt(0.75) + 2.0, 1e-12);
  const auto grid = computeSlidingDistanceGrid(proximity, model.frame, model.box, band);
  EXPECT_EQ(grid->getName(), "distance");
  const auto analytic = [&](const Vector3d& p) {
    const Vector3d centre = (low + high) / 2, half = (high - low) / 2;
    const Vector3d q = (p - centre).cwiseAbs() - half;
    const double outside = q.cwiseMax(0.0).norm();
    return outside > 0 ? outside : q.maxCoeff();
  };
  // Every voxel centre within the band of the box's nodes: active iff within the band of the skull.
  auto accessor = grid->getConstAccessor();
  std::int64_t active = 0;
  for (int i = -6; i <= 26; ++i)
    for (int j = -6; j <= 22; ++j)
      for (int k = -8; k <= 14; ++k) {
        const Vector3d c((i + 0.5) * 0.5, (j + 0.5) * 0.5, (k + 0.5) * 0.5);
        bool within = true;
        for (int a = 0; a < 3; ++a) within &= c[a] >= -band && c[a] <= (a == 0 ? 10 : a == 1 ? 8 : 4) + band;
        if (!within) continue;
        const double d = analytic(c);
        float value = 0;
        const bool on = accessor.probeValue(openvdb::Coord(i, j, k), value);
        ASSERT_EQ(on, std::abs(d) <= band) << i << " " << j << " " << k;
        if (!on) continue;
        ++active;
        ASSERT_NEAR(value, d, 1e-6);
      }
  EXPECT_EQ(std::int64_t(grid->activeVoxelCount()), active);
  EXPECT_GT(active, 1000);

  // Threads and chunks: the same values.
  openvdb::FloatGrid::Ptr single;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    single = computeSlidingDistanceGrid(proximity, model.frame, model.box, band);
  }
  EXPECT_EQ(single->activeVoxelCount(), grid->activeVoxelCount());
  expectValuesOf(*single, *grid);
  const VoxelModel chunk = block({1, 2});
  expectValuesOf(*computeSlidingDistanceGrid(proximity, chunk.frame, chunk.box, band), *grid);
}

TEST(SlidingDistanceGrid, EveryVoxelHoldsTheClosestPointsDistanceOnSmoothSharpNoisyAndOpenSurfaces) {
  const VoxelModel model = block();
  const double band = slidingBandWidth(model.frame);
  std::vector<SurfaceMesh> meshes;
  meshes.push_back(test::makeSphere({5, 4, 2}, 3.0, 3, "coarse sphere"));
  meshes.push_back(test::makeSphere({5, 4, 2}, 3.0, 5, "fine sphere"));
  meshes.push_back(test::makeBox({1, 1, 1}, {9, 7, 3}, "box"));
  meshes.push_back(makeNoisySphere(0.08, 3));
  // Open, with its rim inside the band: the wave's crests and troughs, then its cut edges.
  SurfaceMesh wave = makeSheet(
      -1, 11, -1, 9, 40, [](double x, double y) { return 2 + 0.8 * std::sin(x) * std::cos(1.3 * y); }, "wave");
  // A degenerate triangle (collinear corners) and a needle, which the prisms must still bound.
  const auto corner = std::int32_t(wave.vertices.size());
  wave.vertices.push_back({4.0, 4.0, 1.0});
  wave.vertices.push_back({6.0, 4.0, 1.0});
  wave.vertices.push_back({5.0, 4.0, 1.0});
  wave.vertices.push_back({5.0, 4.001, 1.2});
  wave.triangles.push_back({corner, corner + 1, corner + 2});
  wave.triangles.push_back({corner, corner + 1, corner + 3});
  meshes.push_back(wave);
  // A roof folded by 150° along x = 5, and a zigzag of sharp folds (concave and convex ridges).
  meshes.push_back(makeSheet(
      -1, 11, -1, 9, 24, [](double x, double) { return 1 + 3.7 * std::abs(x - 5); }, "roof"));
  meshes.push_back(makeSheet(
      -1, 11, -1, 9, 24, [](double x, double y) { return 2 + (int(std::floor(x + y)) % 2 ? 0.4 : -0.4); }, "zigzag"));

  for (const SurfaceMesh& mesh : meshes) {
    const SurfaceProximity surface(mesh);
    const auto grid = computeSlidingDistanceGrid(surface, model.frame, model.box, band);
    EXPECT_GT(expectClosestPointValues(surface, model, *grid), 2000) << mesh.name;
  }
}

double angleDegrees(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180 / M_PI;
}

TEST(ClosestPointRegions, SharpEdgesAndCornersBecomeWedgesAndConesAndSmoothOnesWidenThePrisms) {
  const double reach = 2.0;
  // A box: its 12 edges meet at 90°, its 8 corners too; its faces' diagonals are flat. Nothing
  // widens a prism.
  const SurfaceMesh box = test::makeBox({0, 0, 0}, {1, 1, 1});
  const ClosestPointRegions boxRegions(box, reach, 0);
  EXPECT_EQ(boxRegions.sharpEdges(), 12u);
  EXPECT_EQ(boxRegions.sharpCorners(), 8u);
  EXPECT_EQ(boxRegions.size(), box.triangles.size() + 20);
  for (std::int32_t t = 0; t < std::int32_t(box.triangles.size()); ++t)
    for (int k = 0; k < 3; ++k) EXPECT_LT(boxRegions.edgeSpread(t, k), 1e-8);

  // A flat open sheet of 4 × 4 squares: its 16 border edges (of one triangle) and 16 border corners
  // are sharp, the rest flat.
  const SurfaceMesh flat = makeSheet(
      0, 4, 0, 4, 4, [](double, double) { return 0.0; }, "flat");
  const ClosestPointRegions flatRegions(flat, reach, 0);
  EXPECT_EQ(flatRegions.sharpEdges(), 16u);
  EXPECT_EQ(flatRegions.sharpCorners(), 16u);

  // A coarse sphere (normals about 20° apart) is all edges and corners; a fine one (about 2.5°) is
  // smooth everywhere, each prism widened across edge k by the sine of the largest angle between
  // its normal and those of the triangles at that edge's corners, by brute force.
  const SurfaceMesh coarse = test::makeSphere({0, 0, 0}, 1.0, 1);
  const ClosestPointRegions coarseRegions(coarse, reach, 0);
  EXPECT_EQ(coarseRegions.sharpEdges(), 120u);
  EXPECT_EQ(coarseRegions.sharpCorners(), 42u);
  const SurfaceMesh fine = test::makeSphere({0, 0, 0}, 1.0, 4);
  const ClosestPointRegions fineRegions(fine, reach, 0);
  EXPECT_EQ(fineRegions.sharpEdges(), 0u);
  EXPECT_EQ(fineRegions.sharpCorners(), 0u);
  std::vector<std::vector<std::int32_t>> around(fine.vertices.size());
  for (std::int32_t t = 0; t < std::int32_t(fine.triangles.size()); ++t)
    for (const std::int32_t v : fine.triangles[std::size_t(t)]) around[std::size_t(v)].push_back(t);
  for (std::int32_t t = 0; t < std::int32_t(fine.triangles.size()); ++t)
    for (int k = 0; k < 3; ++k) {
      double largest = 0;
      for (const int c : {k, (k + 1) % 3})
        for (const std::int32_t f : around[std::size_t(fine.triangles[std::size_t(t)][std::size_t(c)])])
          largest = std::max(largest, angleDegrees(fineRegions.faceNormal(t), fineRegions.faceNormal(f)));
      EXPECT_GT(largest, 0.5);
      EXPECT_NEAR(fineRegions.edgeSpread(t, k), std::sin(largest * M_PI / 180), 1e-7);
    }
}

TEST(SlidingDistanceGrid, NoisySurfaceGivesTheSameBitsForAnyThreadCountAndChunk) {
  const VoxelModel model = block();
  const SurfaceMesh mesh = makeNoisySphere(0.12, 11);
  const SurfaceProximity surface(mesh);
  const double band = slidingBandWidth(model.frame);
  const auto grid = computeSlidingDistanceGrid(surface, model.frame, model.box, band);
  openvdb::FloatGrid::Ptr single;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    single = computeSlidingDistanceGrid(surface, model.frame, model.box, band);
  }
  EXPECT_EQ(single->activeVoxelCount(), grid->activeVoxelCount());
  expectValuesOf(*single, *grid);
  for (std::int32_t k = 0; k < 3; ++k) {
    const VoxelModel chunk = block({k, 3});
    const auto part = computeSlidingDistanceGrid(surface, chunk.frame, chunk.box, band);
    EXPECT_GT(expectClosestPointValues(surface, chunk, *part), 1000);
    expectValuesOf(*part, *grid);
  }
}

}  // namespace
}  // namespace hexflesh
