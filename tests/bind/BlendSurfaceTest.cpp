// The blended binding (binding: blended): its weights against the tent functions of the element
// centres, summed brute force over the elements; the solver's blended motion exact under any affine map
// of the nodes, inside and outside the model; continuous where equation 6 steps, at the boundary between
// two nearest elements outside the model; and the blend's validation.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <set>

#include "hexflesh/bind/BindSurface.h"
#include "hexflesh/bind/BlendSurface.h"
#include "hexflesh/solver/SimulationOutput.h"
#include "hexflesh/solver/SyntheticModels.h"

namespace hexflesh {
namespace {

/// A box of 6 x 5 x 4 cuboid voxels with the voxels of a notch (i ≥ 3, k ≥ 2) taken out, as the solver
/// reads it, and the nearest-element index over the same elements.
struct NotchedBox {
  solver::SolverModel model;
  std::set<std::array<std::int32_t, 3>> voxels;
  NotchedBox() {
    solver::BoxModelOptions options;
    options.voxels = {6, 5, 4};
    // Sizes and origin of few binary digits, so that affine node displacements are exact in float.
    options.voxelSize = {0.75, 0.5, 1.25};
    options.origin = {3.0, -2.0, 1.5};
    const solver::SolverModel full = solver::makeBoxModel(options);
    model = full;
    model.elementNodes.clear();
    model.elementIjk.clear();
    model.mu.clear();
    model.kappa.clear();
    model.density.clear();
    for (std::size_t e = 0; e < full.elementCount(); ++e) {
      const auto& ijk = full.elementIjk[e];
      if (ijk[0] >= 3 && ijk[2] >= 2) continue;
      model.elementNodes.push_back(full.elementNodes[e]);
      model.elementIjk.push_back(ijk);
      model.mu.push_back(full.mu[e]);
      model.kappa.push_back(full.kappa[e]);
      model.density.push_back(full.density[e]);
      voxels.insert(ijk);
    }
  }
  NearestElement nearest() const {
    std::vector<std::int32_t> rows;
    for (const auto& ijk : model.elementIjk) rows.insert(rows.end(), ijk.begin(), ijk.end());
    return NearestElement(model.frame, rows);
  }
  /// The surface bound both ways, as the assemble stage hands it to the solver.
  solver::BoundSurface bind(const SurfaceMesh& mesh, bool blended) const {
    const NearestElement index = nearest();
    const BoundSurface bound = bindSurface(index, mesh);
    solver::BoundSurface surface{mesh.name, bound.element, bound.weights, bound.mesh.triangles, {}};
    if (blended) surface.blend = blendSurface(index, mesh);
    return surface;
  }
};

/// Points in the box's bounds (3 … 7.5, −2 … 0.5, 1.5 … 6.5) and up to 1.5 voxels beyond them.
SurfaceMesh scatteredPoints(int count, unsigned seed) {
  SurfaceMesh mesh;
  mesh.name = "points";
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> x(1.875, 8.625), y(-2.75, 1.25), z(-0.375, 8.375);
  for (int v = 0; v < count; ++v) mesh.vertices.emplace_back(x(random), y(random), z(random));
  return mesh;
}

TEST(BlendSurface, WeightsAreTheElementCentresTentFunctionsRenormalisedOverTheElements) {
  const NotchedBox box;
  const SurfaceMesh points = scatteredPoints(20000, 11);
  const ElementBlend blend = blendSurface(box.nearest(), points);
  ASSERT_EQ(blend.elements.size(), points.vertices.size());
  const GridFrame& frame = box.model.frame;
  int full = 0, partial = 0, none = 0;
  for (std::size_t v = 0; v < points.vertices.size(); ++v) {
    // Brute force: every element's tent function max(0, 1 − |p − centre| / h) per axis.
    std::map<std::int32_t, double> expected;
    double sum = 0;
    for (std::size_t e = 0; e < box.model.elementCount(); ++e) {
      double weight = 1;
      for (int a = 0; a < 3; ++a) {
        const double centre = frame.origin[a] + (box.model.elementIjk[e][a] + 0.5) * frame.voxelSize[a];
        weight *= std::max(0.0, 1.0 - std::abs(points.vertices[v][a] - centre) / frame.voxelSize[a]);
      }
      if (weight > 0) expected[std::int32_t(e)] = weight, sum += weight;
    }
    std::map<std::int32_t, double> got;
    for (int s = 0; s < 8; ++s)
      if (blend.elements[v][s] >= 0) got[blend.elements[v][s]] = blend.weights[v][s];
    ASSERT_EQ(got.size(), expected.size()) << "vertex " << v << " at " << points.vertices[v].transpose();
    for (const auto& [e, weight] : expected) {
      ASSERT_TRUE(got.count(e)) << "vertex " << v << " lacks element " << e;
      ASSERT_NEAR(got[e], weight / sum, 1e-12) << "vertex " << v << ", element " << e;
    }
    (expected.empty() ? none : expected.size() == 8 ? full : partial)++;
  }
  EXPECT_GT(full, 1000);
  EXPECT_GT(partial, 4000);
  EXPECT_GT(none, 4000);
  EXPECT_EQ(blendedVertexCount(blend), full + partial);
  EXPECT_EQ(elementBlendProblem(blend, points.vertices.size(), box.model.elementCount()), "");
}

TEST(BlendSurface, AVertexFarOffTheGridKeepsEquationSix) {
  const NotchedBox box;
  SurfaceMesh far;
  far.name = "far";
  far.vertices = {{1e30, 0, 0}, {3.1, -1e300, 2}, {-4e18, 3e18, 9e18}};
  const ElementBlend blend = blendSurface(box.nearest(), far);
  for (const auto& row : blend.elements) EXPECT_EQ(row[0], -1);
  EXPECT_EQ(blendedVertexCount(blend), 0);
}

TEST(BlendSurface, OneAndTwoThreadsBlendBitwiseAlike) {
  const NotchedBox box;
  const SurfaceMesh points = scatteredPoints(50000, 12);
  const auto blendWith = [&](int threads) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    return blendSurface(box.nearest(), points);
  };
  const ElementBlend one = blendWith(1), two = blendWith(2);
  EXPECT_EQ(one.elements, two.elements);
  EXPECT_EQ(0, std::memcmp(one.weights.data(), two.weights.data(), one.weights.size() * sizeof(one.weights[0])));
}

TEST(BlendSurface, BlendedVerticesFollowAnAffineMapOfTheNodesExactly) {
  const NotchedBox box;
  const SurfaceMesh points = scatteredPoints(20000, 13);
  const solver::BoundSurface surface = box.bind(points, true);
  Eigen::Matrix3d a;
  a << 0.3125, 0.1875, -0.375,  //
      -0.0625, -0.25, 0.3125,   //
      0.25, -0.4375, 0.125;
  const Eigen::Vector3d b(-0.75, 0.25, 1.5);
  std::vector<solver::Vec4> displacement(box.model.nodeCount());
  for (std::size_t n = 0; n < displacement.size(); ++n) {
    const auto X = box.model.nodePosition(n);
    const Eigen::Vector3d u = a * Eigen::Vector3d(X[0], X[1], X[2]) + b;
    displacement[n] = {float(u.x()), float(u.y()), float(u.z()), 0};
    for (int k = 0; k < 3; ++k) ASSERT_EQ(double(float(u[k])), u[k]) << "the test's map is not exact in float";
  }
  const auto moved = solver::deformBoundSurface(box.model, surface, displacement);
  double worst = 0;
  for (std::size_t v = 0; v < points.vertices.size(); ++v) {
    const Eigen::Vector3d p = points.vertices[v];
    const Eigen::Vector3d expected = p + a * p + b;
    worst = std::max(worst, (Eigen::Vector3d(moved[v][0], moved[v][1], moved[v][2]) - expected).norm());
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(blendedVertexCount(surface.blend), 5000);
}

TEST(BlendSurface, BlendedMotionIsContinuousWhereTheNearestElementChanges) {
  const NotchedBox box;
  // A line along x through the notch, 0.3 mm above its floor (the top of layer k = 1 at z = 4): from
  // inside the wall (i < 3, k = 2) out over the floor, where the nearest element changes from the
  // wall's to the floor's on a plane that is no face of either, in steps of 1e-4 mm.
  SurfaceMesh line;
  line.name = "line";
  const double step = 1e-4;
  for (double x = 3.1; x < 7.4; x += step) line.vertices.emplace_back(x, -0.9, 4.3);
  std::mt19937 random(5);
  std::uniform_real_distribution<float> noise(-0.1f, 0.1f);
  std::vector<solver::Vec4> displacement(box.model.nodeCount());
  for (auto& u : displacement) u = {noise(random), noise(random), noise(random), 0};
  // The largest change of displacement from one vertex of the line to the next.
  const auto largestStep = [&](bool blended) {
    const auto moved = solver::deformBoundSurface(box.model, box.bind(line, blended), displacement);
    double largest = 0;
    for (std::size_t v = 1; v < moved.size(); ++v) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double change = (moved[v][a] - line.vertices[v][a]) - (moved[v - 1][a] - line.vertices[v - 1][a]);
        d2 += change * change;
      }
      largest = std::max(largest, std::sqrt(d2));
    }
    return largest;
  };
  // Equation 6 steps where the nearest element changes from the wall to the floor, by about the node
  // noise; the blend changes no faster than its gradient allows, O(0.2 mm per 0.75 mm voxel): 1e-4 mm.
  const double element = largestStep(false), blended = largestStep(true);
  EXPECT_GT(element, 1e-2);
  EXPECT_LT(blended, 1e-3);
  std::printf("largest change of displacement between neighbours 1e-4 mm apart: %.3g mm (eq. 6), %.3g mm (blended)\n",
              element, blended);
}

TEST(BlendSurface, ABlendWithABadRowIsNamed) {
  ElementBlend blend;
  blend.elements = {{0, 1, -1, -1, -1, -1, -1, -1}};
  blend.weights = {{0.25, 0.75, 0, 0, 0, 0, 0, 0}};
  EXPECT_EQ(elementBlendProblem(blend, 1, 2), "");
  EXPECT_NE(elementBlendProblem(blend, 2, 2).find("for 2 vertices"), std::string::npos);
  EXPECT_NE(elementBlendProblem(blend, 1, 1).find("element 1, but there are 1 elements"), std::string::npos);
  ElementBlend sum = blend;
  sum.weights[0][1] = 0.7;
  EXPECT_NE(elementBlendProblem(sum, 1, 2).find("summing to 0.95"), std::string::npos);
  ElementBlend twice = blend;
  twice.elements[0][1] = 0;
  EXPECT_NE(elementBlendProblem(twice, 1, 2).find("names blend element 0 twice"), std::string::npos);
  ElementBlend empty = blend;
  empty.weights[0][2] = 0.5;
  EXPECT_NE(elementBlendProblem(empty, 1, 2).find("an empty slot is -1 with weight 0"), std::string::npos);
  ElementBlend negative = blend;
  negative.weights[0][0] = -0.25;
  EXPECT_NE(elementBlendProblem(negative, 1, 2).find("outside [0, 1]"), std::string::npos);
}

}  // namespace
}  // namespace hexflesh
