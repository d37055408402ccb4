#include "hexflesh/fit-muscle/NurbsFitMuscleTube.h"

#include <gtest/gtest.h>

#include <sstream>

#include "NurbsTestShapes.h"
#include "hexflesh/nurbs/NurbsFibreDirection.h"
#include "hexflesh/nurbs/NurbsFile.h"
#include "hexflesh/nurbs/NurbsVolume.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

constexpr double kVoxel = 0.5;  // mm: "within a voxel"

// Straight tube along a tilted axis, radius r(s) = 5 + 1.5 sin(pi s), from `origin` over `length`.
struct StraightTube {
  Eigen::Vector3d origin{3, -2, 10};
  Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 0.5).normalized();
  double length = 60;
  double radius(double s) const { return 5.0 + 1.5 * std::sin(test::kPi * s); }
  SurfaceMesh mesh() const {
    const Eigen::Vector3d x = axis.cross(Eigen::Vector3d::UnitZ()).normalized(), y = axis.cross(x);
    return test::tubeMesh(
        [&](double s, double phi) {
          return Eigen::Vector3d(origin + s * length * axis + radius(s) * (std::cos(phi) * x + std::sin(phi) * y));
        },
        [&](double s) { return Eigen::Vector3d(origin + s * length * axis); }, 121, 96);
  }
};

// Tube of radius 5 bent along an arc of radius 45 round the z-axis over 80 degrees.
struct ArcTube {
  double bend = 45, radius = 5, angle = 80 * test::kPi / 180;
  Eigen::Vector3d axisPoint(double s) const {
    return bend * Eigen::Vector3d(std::cos(angle * s), std::sin(angle * s), 0);
  }
  SurfaceMesh mesh() const {
    return test::tubeMesh(
        [&](double s, double phi) {
          const Eigen::Vector3d radial = axisPoint(s).normalized();
          return Eigen::Vector3d(axisPoint(s) +
                                 radius * (std::cos(phi) * radial + std::sin(phi) * Eigen::Vector3d::UnitZ()));
        },
        [&](double s) { return axisPoint(s); }, 161, 96);
  }
  // Distance of x from the arc's circle and the arc parameter of its nearest point.
  double distanceToAxis(const Eigen::Vector3d& x) const {
    return Eigen::Vector2d(x.head<2>().norm() - bend, x.z()).norm();
  }
};

TEST(FitMuscleTube, StraightTubeRecoversAxisAndRadii) {
  const StraightTube tube;
  const SurfaceMesh mesh = tube.mesh();
  FitMuscleTubeReport report;
  const NurbsSurface surface = fitNurbsMuscleTube(mesh, FitMuscleTubeOptions{}, {}, &report);
  EXPECT_FALSE(findNurbsSurfaceDefect(surface).has_value());
  EXPECT_GT(std::abs(report.initialAxisDirection.dot(tube.axis)), std::cos(0.5 * test::kPi / 180));
  const NurbsVolume volume = makeNurbsVolumeFromSurface(surface);
  // Central curve on the true axis.
  for (int s = 0; s <= 100; ++s) {
    const Eigen::Vector3d centre = nurbsVolumeCentralPoint(volume, s / 100.0);
    const Eigen::Vector3d offset = centre - tube.origin;
    EXPECT_LE((offset - offset.dot(tube.axis) * tube.axis).norm(), kVoxel) << "s = " << s;
  }
  // Surface at the true radius for its position along the axis.
  double worst = 0.0;
  for (int a = 0; a < 60; ++a)
    for (int b = 0; b <= 50; ++b) {
      Eigen::Vector3d point;
      evaluateNurbsSurface(surface, Eigen::Vector2d(a / 60.0, b / 50.0), point);
      const Eigen::Vector3d offset = point - tube.origin;
      const double along = offset.dot(tube.axis) / tube.length;
      const double distance = (offset - offset.dot(tube.axis) * tube.axis).norm();
      worst = std::max(worst, std::abs(distance - tube.radius(along)));
    }
  EXPECT_LE(worst, kVoxel);
  EXPECT_LE(report.maxFitDeviation, kVoxel);
  // The fitted surface covers the tube between the insets at the ends.
  const double first = (nurbsVolumeCentralPoint(volume, 0.0) - tube.origin).dot(tube.axis);
  const double last = (nurbsVolumeCentralPoint(volume, 1.0) - tube.origin).dot(tube.axis);
  const double inset = FitMuscleTubeOptions{}.endInset;
  EXPECT_NEAR(std::min(first, last), inset * tube.length, 1.0);
  EXPECT_NEAR(std::max(first, last), (1 - inset) * tube.length, 1.0);
  // And it is a valid file.
  std::stringstream text;
  writeNurbsSurface(surface, text);
  EXPECT_NO_THROW(readNurbsSurface(text, "fitted.nurbs"));
}

TEST(FitMuscleTube, ArcTubeRecoversAxisRadiusAndFibres) {
  const ArcTube tube;
  const NurbsSurface surface = fitNurbsMuscleTube(tube.mesh(), FitMuscleTubeOptions{});
  const NurbsVolume volume = makeNurbsVolumeFromSurface(surface);
  for (int s = 0; s <= 100; ++s)
    EXPECT_LE(tube.distanceToAxis(nurbsVolumeCentralPoint(volume, s / 100.0)), kVoxel) << "s = " << s;
  double worst = 0.0;
  for (int a = 0; a < 60; ++a)
    for (int b = 0; b <= 50; ++b) {
      Eigen::Vector3d point;
      evaluateNurbsSurface(surface, Eigen::Vector2d(a / 60.0, b / 50.0), point);
      worst = std::max(worst, std::abs(tube.distanceToAxis(point) - tube.radius));
    }
  EXPECT_LE(worst, kVoxel);
  // Fibres of the fitted volume follow the arc tangent at interior points away from the ends.
  const NurbsInverseLattice lattice = buildNurbsInverseLattice(volume);
  const NurbsInverseOptions options;
  double worstAngle = 0.0;
  for (int a = 0; a < 12; ++a)
    for (int b = 1; b < 20; ++b)
      for (double depth : {0.1, 0.5, 0.9}) {
        const double theta = tube.angle * (0.1 + 0.8 * b / 20.0), phi = 2 * test::kPi * a / 12;
        const Eigen::Vector3d radial(std::cos(theta), std::sin(theta), 0);
        const Eigen::Vector3d x =
            tube.bend * radial +
            (1 - depth) * 0.8 * tube.radius * (std::cos(phi) * radial + std::sin(phi) * Eigen::Vector3d::UnitZ());
        const NurbsInverse inverse = invertNurbsVolume(lattice, x, options);
        ASSERT_TRUE(inverse.converged());
        Eigen::Vector3d direction;
        ASSERT_TRUE(nurbsFibreDirection(volume, inverse, direction));
        const Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ().cross(x).normalized();
        worstAngle = std::max(worstAngle, std::acos(std::min(1.0, std::abs(direction.dot(tangent)))) * 180 / test::kPi);
      }
  EXPECT_LE(worstAngle, 0.5);
}

TEST(FitMuscleTube, GivenCentreLineIsUsed) {
  const ArcTube tube;
  std::vector<Eigen::Vector3d> line;
  for (int s = 0; s <= 8; ++s) line.push_back(tube.axisPoint(s / 8.0));
  FitMuscleTubeOptions options;
  options.refinementPasses = 0;
  const NurbsSurface surface = fitNurbsMuscleTube(tube.mesh(), options, line);
  const NurbsVolume volume = makeNurbsVolumeFromSurface(surface);
  for (int s = 0; s <= 50; ++s) EXPECT_LE(tube.distanceToAxis(nurbsVolumeCentralPoint(volume, s / 50.0)), kVoxel);
}

TEST(FitMuscleTube, BadInputsNameTheMuscleAndTheDefect) {
  SurfaceMesh empty;
  empty.name = "frontalis";
  empty.file = "frontalis.obj";
  try {
    fitNurbsMuscleTube(empty, FitMuscleTubeOptions{});
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("muscle 'frontalis' (frontalis.obj): the mesh has no triangles"),
              std::string::npos)
        << error.what();
  }
  FitMuscleTubeOptions options;
  options.controlRowsAlong = 50;
  try {
    options.check();
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("--stations 40 must be at least --rows 50"), std::string::npos)
        << error.what();
  }
  // A centre line that misses the mesh: the cross-sections are empty.
  const StraightTube tube;
  SurfaceMesh mesh = tube.mesh();
  mesh.name = "corrugator";
  try {
    fitNurbsMuscleTube(mesh, FitMuscleTubeOptions{}, {Eigen::Vector3d(100, 100, 100), Eigen::Vector3d(100, 100, 160)});
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("muscle 'corrugator'"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("is empty"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace hexflesh
