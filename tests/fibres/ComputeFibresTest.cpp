// Muscle fibres through the whole chain — voxelise, fit a NURBS tube to the muscle mesh, invert every
// sample — against the analytic tangent of a tube bent along a circular arc.
#include "hexflesh/fibres/ComputeFibres.h"

#include <gtest/gtest.h>

#include <cmath>

#include "TestMeshes.h"
#include "hexflesh/fit-muscle/NurbsFitMuscleTube.h"
#include "voxelise/VoxeliseHarness.h"

namespace hexflesh {
namespace {

constexpr double kArcRadius = 20.0, kTubeRadius = 1.5, kFirstAngle = 0.2, kLastAngle = 1.6;
const Eigen::Vector3d kArcCentre(-5.0, -5.0, 3.0);

/// A skin box holding one muscle, voxelised at 0.5 mm with 4 samples per axis: what computeMuscleFibres
/// reads. The meshes must outlive it.
struct SkinWithMuscle {
  SkinWithMuscle(const SurfaceMesh& skin, const SurfaceMesh& muscle)
      : meshes{&skin, &muscle},
        setup(planVoxelise(meshes, {{"skin", 0, {0}}, {"muscle", 1, {1}}}, test::cubes(0.5, 4), ChunkSpec{})),
        scene(meshes),
        rules({0, 1}),
        model(voxeliseVolumes(scene, rules, setup)) {}
  std::vector<const SurfaceMesh*> meshes;
  VoxeliseSetup setup;
  RayScene scene;
  LevelRules rules;
  VoxelModel model;
};

/// A closed tube of radius kTubeRadius round the arc of radius kArcRadius about kArcCentre in the
/// plane z = 3, from kFirstAngle to kLastAngle, with flat end caps.
SurfaceMesh arcTube() {
  SurfaceMesh mesh;
  mesh.name = "muscle";
  const int stations = 120, around = 32;
  for (int s = 0; s <= stations; ++s) {
    const double theta = kFirstAngle + (kLastAngle - kFirstAngle) * s / stations;
    const Eigen::Vector3d radial(std::cos(theta), std::sin(theta), 0.0), centre = kArcCentre + kArcRadius * radial;
    for (int a = 0; a < around; ++a) {
      const double phi = 2 * M_PI * a / around;
      mesh.vertices.push_back(centre +
                              kTubeRadius * (std::cos(phi) * radial + std::sin(phi) * Eigen::Vector3d::UnitZ()));
    }
  }
  const int first = int(mesh.vertices.size());
  mesh.vertices.push_back(kArcCentre + kArcRadius * Eigen::Vector3d(std::cos(kFirstAngle), std::sin(kFirstAngle), 0));
  mesh.vertices.push_back(kArcCentre + kArcRadius * Eigen::Vector3d(std::cos(kLastAngle), std::sin(kLastAngle), 0));
  const auto ring = [&](int s, int a) { return s * around + a % around; };
  for (int s = 0; s < stations; ++s)
    for (int a = 0; a < around; ++a) {
      mesh.triangles.push_back({ring(s, a), ring(s + 1, a), ring(s + 1, a + 1)});
      mesh.triangles.push_back({ring(s, a), ring(s + 1, a + 1), ring(s, a + 1)});
    }
  for (int a = 0; a < around; ++a) {
    mesh.triangles.push_back({first, ring(0, a + 1), ring(0, a)});
    mesh.triangles.push_back({first + 1, ring(stations, a), ring(stations, a + 1)});
  }
  if (test::enclosedVolume(mesh) < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

TEST(ComputeFibres, TubeBentAlongAnArcHasFibresWithinHalfADegreeOfItsTangent) {
  const SurfaceMesh skin = test::makeBox({0, 0, 0}, {20, 20, 6}, "skin"), muscle = arcTube();
  ASSERT_TRUE(analyseTopology(muscle).closed());
  const SkinWithMuscle voxelised(skin, muscle);

  MuscleVolume volume;
  volume.name = "muscle";
  volume.volume = 1;
  volume.nurbs = makeNurbsVolumeFromSurface(fitNurbsMuscleTube(muscle, FitMuscleTubeOptions{}));
  volume.lattice = buildNurbsInverseLattice(volume.nurbs);
  std::vector<FibreStatistics> stats;
  const std::vector<MuscleFibres> fibres = computeMuscleFibres(
      voxelised.scene, voxelised.rules, voxelised.setup, voxelised.model, {volume}, NurbsInverseOptions{}, &stats);
  ASSERT_EQ(fibres.size(), 1u);
  EXPECT_EQ(stats[0].notConverged, 0);

  // The part of the arc inside the box, minus the fitted tube's 5% end insets.
  const double inset = 0.05 * (kLastAngle - kFirstAngle);
  std::size_t checked = 0;
  double worst = 0;
  for (std::size_t k = 0; k < fibres[0].element.size(); ++k) {
    const auto& v =
        voxelised.model.voxels.index[std::size_t(voxelised.model.elements.voxel[std::size_t(fibres[0].element[k])])];
    const Eigen::Vector3d centre = Eigen::Vector3d(v[0] + 0.5, v[1] + 0.5, v[2] + 0.5) * 0.5;
    const double theta = std::atan2(centre.y() - kArcCentre.y(), centre.x() - kArcCentre.x());
    if (fibres[0].source[k] != FibreSource::Converged) {
      // Only elements beyond the fitted tube's end sections may lack converged samples.
      EXPECT_TRUE(theta < kFirstAngle + inset + 0.05 || theta > kLastAngle - inset - 0.05) << theta;
      continue;
    }
    const Eigen::Vector3d tangent(-std::sin(theta), std::cos(theta), 0.0);
    const double angle = std::acos(std::min(1.0, std::abs(fibres[0].direction[k].dot(tangent)))) * 180.0 / M_PI;
    worst = std::max(worst, angle);
    ++checked;
  }
  EXPECT_LT(worst, 0.5);
  EXPECT_GT(checked, 500u);
}

/// A fan-shaped NURBS volume: the points apex + r (cos θ, sin θ, 0) + (0, 0, z) for r in 4…10 (the
/// along direction), θ in ±30° (an exact rational quadratic arc) and z in 1…3, apex at the origin. Its
/// fibres run radially; its outer face r = 10 is a cylinder, so the nearest point of the volume to a
/// point just beyond it is its radial projection, where the fibre is the point's own radial direction.
NurbsVolume fanVolume() {
  NurbsVolume fan;
  fan.name = "muscle";
  fan.degrees = {1, 2, 1};
  fan.counts = {2, 3, 2};
  fan.knots = {std::vector<double>{0, 0, 1, 1}, {0, 0, 0, 1, 1, 1}, {0, 0, 1, 1}};
  fan.closedDirection = -1;
  fan.alongDirection = 0;
  fan.collapsedDirection = -1;
  const double half = M_PI / 6;
  const Eigen::Vector2d arc[3] = {
      {std::cos(half), -std::sin(half)}, {1 / std::cos(half), 0}, {std::cos(half), std::sin(half)}};
  const double weights[3] = {1, std::cos(half), 1}, radii[2] = {4, 10}, heights[2] = {1, 3};
  fan.homogeneousControlPoints.resize(12);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 2; ++i) {
        const Eigen::Vector3d p(radii[i] * arc[j].x(), radii[i] * arc[j].y(), heights[k]);
        fan.homogeneousControlPoints[std::size_t(fan.index(i, j, k))] << weights[j] * p, weights[j];
      }
  checkNurbsVolume(fan, "fan");
  return fan;
}

TEST(ComputeFibres, ElementsBeyondTheVolumeTakeTheFibreAtItsNearestPointsAsSource1) {
  // The muscle mesh, a box on voxel faces, reaches 1.5 mm beyond the fan's outer face r = 10.
  const SurfaceMesh skin = test::makeBox({0, -4, 0}, {14, 4, 4}, "skin"),
                    muscle = test::makeBox({5, -2, 1}, {11.5, 2, 3}, "muscle");
  const SkinWithMuscle voxelised(skin, muscle);
  MuscleVolume volume;
  volume.name = "muscle";
  volume.volume = 1;
  volume.nurbs = fanVolume();
  volume.lattice = buildNurbsInverseLattice(volume.nurbs);
  std::vector<FibreStatistics> stats;
  const MuscleFibres fibres = computeMuscleFibres(voxelised.scene, voxelised.rules, voxelised.setup, voxelised.model,
                                                  {volume}, NurbsInverseOptions{}, &stats)
                                  .at(0);

  // Reference per element: the sign-free mean of the radial directions at its samples inside the fan
  // (source 0) or, where none is, at its samples beyond it (source 1), computed here from the geometry.
  const int n = 4;
  int beyond = 0;
  double worst[2] = {0, 0};
  for (std::size_t k = 0; k < fibres.element.size(); ++k) {
    const auto& v =
        voxelised.model.voxels.index[std::size_t(voxelised.model.elements.voxel[std::size_t(fibres.element[k])])];
    Eigen::Vector3d inside = Eigen::Vector3d::Zero(), outside = Eigen::Vector3d::Zero();
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int c = 0; c < n; ++c) {
          const Eigen::Vector3d x(voxelised.setup.frame.sampleCoordinate(0, v[0], a),
                                  voxelised.setup.frame.sampleCoordinate(1, v[1], b), 0);
          (x.norm() < 10 ? inside : outside) += x.normalized();
        }
    const bool allBeyond = inside.isZero();
    ASSERT_EQ(fibres.source[k], allBeyond ? FibreSource::Boundary : FibreSource::Converged)
        << "element (" << v[0] << ", " << v[1] << ", " << v[2] << ")";
    const Eigen::Vector3d reference = (allBeyond ? outside : inside).normalized();
    // atan2 of the cross and dot products keeps small angles exact, where acos of the dot would not.
    const double angle =
        std::atan2(fibres.direction[k].cross(reference).norm(), std::abs(fibres.direction[k].dot(reference))) * 180.0 /
        M_PI;
    worst[allBeyond] = std::max(worst[allBeyond], angle);
    beyond += allBeyond;
  }
  // Every sample lies beyond r = 10 in the elements of x 10…11.5: 3 columns × 8 × 4.
  EXPECT_EQ(beyond, 96);
  EXPECT_EQ(stats[0].elementsFromBoundary, beyond);
  EXPECT_EQ(stats[0].elementsWithoutDirection, 0);
  EXPECT_LT(worst[0], 1e-6) << "source 0, degrees";
  // Newton stops on the outer face once x − V(u) is near its normal (NurbsInverse.h): 0.025° measured.
  EXPECT_LT(worst[1], 0.1) << "source 1, degrees";
}

}  // namespace
}  // namespace hexflesh
