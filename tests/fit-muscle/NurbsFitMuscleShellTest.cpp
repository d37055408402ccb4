// Sheets, rings and fans fitted from their meshes alone and from the mesh plus its two ends, against
// the fibres the shapes have by construction; the fits must hold ≥ 99% of the inside.
#include <gtest/gtest.h>

#include <sstream>

#include "MuscleShapes.h"
#include "hexflesh/fibres/HarmonicFibreField.h"
#include "hexflesh/fit-muscle/CheckMuscleFit.h"
#include "hexflesh/fit-muscle/NurbsFitMuscleShell.h"
#include "hexflesh/mesh/AttachmentRegion.h"
#include "hexflesh/mesh/MeshComponents.h"
#include "hexflesh/nurbs/NurbsFile.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

using test::lineAngleDegrees;

struct AngleErrors {
  double mean = 0, max = 0;
  std::int64_t count = 0;
};

/// Angles between the fitted fibres and the known ones at the check's samples inside the volume.
AngleErrors fibreErrors(const MuscleFitCheck& check, const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& known) {
  AngleErrors errors;
  for (const auto& sample : check.detail) {
    if (sample.status != NurbsInverseStatus::Converged || sample.direction.isZero()) continue;
    const double angle = lineAngleDegrees(sample.direction, known(sample.point));
    errors.mean += angle;
    errors.max = std::max(errors.max, angle);
    ++errors.count;
  }
  if (errors.count) errors.mean /= double(errors.count);
  return errors;
}

MuscleAttachments endsWhere(const SurfaceMesh& mesh, const std::function<bool(const Eigen::Vector3d&)>& origin,
                            const std::function<bool(const Eigen::Vector3d&)>& insertion) {
  MuscleAttachments ends;
  for (std::int32_t v = 0; v < std::int32_t(mesh.vertices.size()); ++v) {
    if (origin(mesh.vertices[std::size_t(v)])) ends.origin.push_back(v);
    if (insertion(mesh.vertices[std::size_t(v)])) ends.insertion.push_back(v);
  }
  return ends;
}

const Eigen::Vector3d kAxisZ = Eigen::Vector3d::UnitZ();

TEST(FitMuscleShell, BentSheetFibresRunAlongItsAxis) {
  // 90 degrees of a cylinder shell of radius 30, 3 mm thick and 60 mm long: the fibres run along z.
  const SurfaceMesh sheet = test::bentSheetMesh(28.5, 31.5, test::kShapePi / 4, 60.0);
  std::string reason;
  EXPECT_EQ(classifyMuscleShape(sheet, &reason), MuscleShape::Sheet) << reason;
  const MuscleAttachments ends = endsWhere(
      sheet, [](const Eigen::Vector3d& x) { return x.z() < 1e-9; }, [](const Eigen::Vector3d& x) { return x.z() > 60 - 1e-9; });
  for (const MuscleAttachments& attachments : {MuscleAttachments{}, ends}) {
    FitMuscleShellReport report;
    const NurbsVolume volume = fitNurbsMuscleShell(sheet, MuscleShape::Sheet, attachments, {}, &report);
    const MuscleFitCheck check = checkMuscleFit(sheet, volume, 0.5, true);
    const AngleErrors errors = fibreErrors(check, [](const Eigen::Vector3d&) { return kAxisZ; });
    SCOPED_TRACE(attachments.given() ? "from the mesh and its ends" : "from the mesh alone");
    EXPECT_GE(check.insideShare(), 0.99) << check.samples << " samples";
    EXPECT_LE(errors.mean, 2.0);
    EXPECT_LE(errors.max, 5.0);
    EXPECT_GT(errors.count, 1000);
    std::cout << "bent sheet" << (attachments.given() ? " with ends" : "") << ": inside " << check.insideShare()
              << ", fibre error mean " << errors.mean << " max " << errors.max << " degrees, faces off by max "
              << report.maxFitDeviation << " mm\n";
  }
}

TEST(FitMuscleShell, TorusRingFibresCircleItsAxis) {
  const SurfaceMesh torus = test::torusMesh(10.0, 2.0, 96, 24);
  std::string reason;
  EXPECT_EQ(classifyMuscleShape(torus, &reason), MuscleShape::Ring) << reason;
  FitMuscleShellReport report;
  const NurbsVolume volume = fitNurbsMuscleShell(torus, MuscleShape::Ring, {}, {}, &report);
  EXPECT_EQ(volume.closedDirection, 0);
  EXPECT_EQ(volume.alongDirection, 0);
  const MuscleFitCheck check = checkMuscleFit(torus, volume, 0.25, true);
  const AngleErrors errors =
      fibreErrors(check, [](const Eigen::Vector3d& x) { return Eigen::Vector3d(-x.y(), x.x(), 0.0); });
  EXPECT_GE(check.insideShare(), 0.99);
  EXPECT_LE(errors.mean, 2.0);
  EXPECT_GT(errors.count, 1000);
  std::cout << "torus: inside " << check.insideShare() << ", fibre error mean " << errors.mean << " max " << errors.max
            << " degrees\n";
}

TEST(FitMuscleShell, ConeFanFibresRunAlongTheGenerators) {
  const double slope = 0.35;  // the generators fall 20 degrees below the plane of the fan's rim
  const SurfaceMesh fan = test::coneFanMesh(6.0, 40.0, 0.5, slope, 2.0);
  std::string reason;
  EXPECT_EQ(classifyMuscleShape(fan, &reason), MuscleShape::Fan) << reason;
  const auto generator = [slope](const Eigen::Vector3d& x) {
    return test::coneGenerator(std::atan2(x.y(), x.x()), slope);
  };
  const auto distance = [](const Eigen::Vector3d& x) { return std::hypot(x.x(), x.y()); };
  const MuscleAttachments ends = endsWhere(
      fan, [&](const Eigen::Vector3d& x) { return distance(x) < 6.0 * std::cos(slope) + 0.8; },
      [&](const Eigen::Vector3d& x) { return distance(x) > 40.0 * std::cos(slope) - 0.8; });
  for (const MuscleAttachments& attachments : {MuscleAttachments{}, ends}) {
    FitMuscleShellReport report;
    const NurbsVolume volume = fitNurbsMuscleShell(fan, MuscleShape::Fan, attachments, {}, &report);
    const MuscleFitCheck check = checkMuscleFit(fan, volume, 0.4, true);
    const AngleErrors errors = fibreErrors(check, generator);
    SCOPED_TRACE(attachments.given() ? "from the mesh and its ends" : "from the mesh alone");
    EXPECT_GE(check.insideShare(), 0.99);
    EXPECT_LE(errors.mean, 2.0);
    EXPECT_LE(errors.max, 10.0);
    // The apex, where the generators meet, projects onto the origin along the fan's normal.
    const Eigen::Vector3d apexOffset = report.apex - report.apex.dot(report.normal) * report.normal;
    EXPECT_LT(apexOffset.norm(), 1.5) << report.apex.transpose();
    std::cout << "cone fan" << (attachments.given() ? " with ends" : "") << ": inside " << check.insideShare()
              << ", fibre error mean " << errors.mean << " max " << errors.max << " degrees, apex "
              << report.apex.transpose() << "\n";
  }
}

TEST(FitMuscleShell, HarmonicFieldAgreesWithTheNurbsSheet) {
  const SurfaceMesh sheet = test::bentSheetMesh(28.5, 31.5, test::kShapePi / 4, 60.0);
  const MuscleAttachments ends = endsWhere(
      sheet, [](const Eigen::Vector3d& x) { return x.z() < 1e-9; }, [](const Eigen::Vector3d& x) { return x.z() > 60 - 1e-9; });
  const NurbsVolume volume = fitNurbsMuscleShell(sheet, MuscleShape::Sheet, ends, {});
  const MuscleFitCheck check = checkMuscleFit(sheet, volume, 1.0, true);
  HarmonicFieldOptions options;
  options.spacing = 0.5;
  const HarmonicFibreField field(sheet, ends.origin, ends.insertion, options);
  double sum = 0;
  int count = 0;
  for (const auto& sample : check.detail) {
    Eigen::Vector3d harmonic;
    if (sample.status != NurbsInverseStatus::Converged || !field.direction(sample.point, harmonic)) continue;
    sum += lineAngleDegrees(harmonic, sample.direction);
    ++count;
  }
  ASSERT_GT(count, 500);
  EXPECT_LE(sum / count, 3.0);
  std::cout << "bent sheet, harmonic against NURBS: mean " << sum / count << " degrees over " << count << " samples\n";
}

TEST(FitMuscleShell, VolumeFileRoundTrips) {
  const SurfaceMesh torus = test::torusMesh(10.0, 2.0, 48, 16);
  const NurbsVolume volume = fitNurbsMuscleShell(torus, MuscleShape::Ring, {}, {});
  std::stringstream text;
  writeNurbsVolume(volume, text);
  const NurbsVolume back = readNurbsMuscleVolume(text, "torus.nurbs");
  EXPECT_EQ(back.counts, volume.counts);
  EXPECT_EQ(back.closedDirection, 0);
  EXPECT_EQ(back.alongDirection, 0);
  EXPECT_EQ(back.collapsedDirection, -1);
  ASSERT_EQ(back.homogeneousControlPoints.size(), volume.homogeneousControlPoints.size());
  for (std::size_t i = 0; i < back.homogeneousControlPoints.size(); ++i)
    EXPECT_EQ(back.homogeneousControlPoints[i], volume.homogeneousControlPoints[i]) << i;
}

TEST(FitMuscleShell, VolumeFileThatIsNotClosedIsRefused) {
  const SurfaceMesh torus = test::torusMesh(10.0, 2.0, 48, 16);
  NurbsVolume volume = fitNurbsMuscleShell(torus, MuscleShape::Ring, {}, {});
  volume.homogeneousControlPoints.back()[0] += 0.5;  // the last repeat of the seam no longer equals the first
  std::stringstream text;
  writeNurbsVolume(volume, text);
  try {
    readNurbsMuscleVolume(text, "torus.nurbs");
    FAIL() << "an open net was read";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("torus.nurbs:"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("not closed"), std::string::npos) << error.what();
  }
}

TEST(FitMuscleShell, ShapesThatDoNotFitAreRefusedNamingTheMuscle) {
  const SurfaceMesh sheet = test::bentSheetMesh(28.5, 31.5, test::kShapePi / 4, 60.0);
  const auto expectRefused = [&](MuscleShape shape, const char* words) {
    try {
      fitNurbsMuscleShell(sheet, shape, {}, {});
      FAIL() << muscleShapeName(shape) << " fitted to a sheet";
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find("muscle 'bent_sheet'"), std::string::npos) << error.what();
      EXPECT_NE(std::string(error.what()).find(words), std::string::npos) << error.what();
    }
  };
  expectRefused(MuscleShape::Ring, "no opening");
  expectRefused(MuscleShape::Fan, "fit it as a sheet");
  // Ends on either face of the thickness give no fibre axis in the sheet.
  const MuscleAttachments faces = endsWhere(
      sheet, [](const Eigen::Vector3d& x) { return std::hypot(x.x(), x.y()) < 28.5 + 1e-9; },
      [](const Eigen::Vector3d& x) { return std::hypot(x.x(), x.y()) > 31.5 - 1e-9; });
  EXPECT_THROW(fitNurbsMuscleShell(sheet, MuscleShape::Sheet, faces, {}), Error);
}

TEST(FitMuscleShell, AttachmentsThatDoNotTouchTheMuscleAreRefused) {
  const SurfaceMesh sheet = test::bentSheetMesh(28.5, 31.5, test::kShapePi / 4, 60.0);
  try {
    attachmentVertices(sheet, parseAttachmentRegion("box:100,100,100,110,110,110", "--origin"));
    FAIL() << "a box away from the muscle was accepted";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("does not touch the muscle"), std::string::npos) << error.what();
  }
  EXPECT_THROW(parseAttachmentRegion("box:1,2,3", "--origin"), Error);
  EXPECT_THROW(parseAttachmentRegion("sphere:1,2,3,4", "--origin"), Error);
  EXPECT_THROW(attachmentVertices(sheet, parseAttachmentRegion("vertices:1,99999999", "--origin")), Error);
  EXPECT_EQ(attachmentVertices(sheet, parseAttachmentRegion("vertices:5,3,5", "--origin")),
            (std::vector<std::int32_t>{3, 5}));
  const auto end = attachmentVertices(sheet, parseAttachmentRegion("box:-40,-40,-1,40,40,0.001", "--origin"));
  for (const std::int32_t v : end) EXPECT_LT(sheet.vertices[std::size_t(v)].z(), 0.001);
  EXPECT_GT(end.size(), 40u);
}

}  // namespace
}  // namespace hexflesh
