// The forehead's shipped muscles (data/small/forehead, fitted by prepare.sh from their BodyParts3D
// meshes): each NURBS volume holds its muscle, and the fibres run as anatomy has them.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "MuscleShapes.h"
#include "hexflesh/fibres/HarmonicFibreField.h"
#include "hexflesh/fit-muscle/CheckMuscleFit.h"
#include "hexflesh/fit-muscle/NurbsFitMuscleShell.h"
#include "hexflesh/mesh/AttachmentRegion.h"
#include "hexflesh/model/ModelDescription.h"
#include "hexflesh/nurbs/NurbsFile.h"

namespace hexflesh {
namespace {

const std::filesystem::path kForehead = std::filesystem::path(HEXFLESH_SOURCE_DIR) / "data/small/forehead";

struct ShippedMuscle {
  SurfaceMesh mesh;
  NurbsVolume volume;
};

ShippedMuscle loadShipped(const std::string& name) {
  return {loadSurfaceMesh(kForehead / (name + ".ply"), name), readNurbsMuscleVolume(kForehead / (name + ".nurbs"))};
}

TEST(ShippedMuscles, EveryVolumeHoldsItsMuscle) {
  for (const char* name : {"frontalis_left", "frontalis_right", "procerus_left", "procerus_right", "corrugator_left",
                           "corrugator_right", "orbicularis_oculi_left", "orbicularis_oculi_right"}) {
    const ShippedMuscle muscle = loadShipped(name);
    const MuscleFitCheck check = checkMuscleFit(muscle.mesh, muscle.volume, 1.0, false);
    EXPECT_GE(check.insideShare(), 0.95) << name << ": " << check.samples << " samples";
    std::cout << name << ": " << 100.0 * check.insideShare() << "% of " << check.samples << " samples inside\n";
  }
}

/// Area-weighted vertex normals of an open surface.
std::vector<Eigen::Vector3d> vertexNormals(const SurfaceMesh& mesh) {
  std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n = (mesh.vertices[std::size_t(t[1])] - mesh.vertices[std::size_t(t[0])])
                                  .cross(mesh.vertices[std::size_t(t[2])] - mesh.vertices[std::size_t(t[0])]);
    for (int c = 0; c < 3; ++c) normals[std::size_t(t[c])] += n;
  }
  for (auto& n : normals) n.normalize();
  return normals;
}

/// How far a muscle's fibres are from the vertical direction in the tangent plane of the bone beneath
/// (the normal of the bone vertex nearest to each sample): the angle between the mean fibre and the
/// mean tangent, and the mean of the angles, degrees, over every 7th sample inside the muscle.
struct BoneTangentAngles {
  double ofMeans = 0, mean = 0;
  int samples = 0;
};

BoneTangentAngles boneTangentAngles(const std::vector<Eigen::Vector3d>& points,
                                    const std::function<bool(const Eigen::Vector3d&, Eigen::Vector3d&)>& fibreAt) {
  static const SurfaceMesh bone = loadSurfaceMesh(kForehead / "frontal_bone.ply", "bone");
  static const std::vector<Eigen::Vector3d> normals = vertexNormals(bone);
  Eigen::Vector3d meanFibre = Eigen::Vector3d::Zero(), meanTangent = Eigen::Vector3d::Zero();
  BoneTangentAngles angles;
  for (std::size_t k = 0; k < points.size(); k += 7) {
    Eigen::Vector3d fibre;
    if (!fibreAt(points[k], fibre)) continue;
    std::size_t nearest = 0;
    for (std::size_t v = 1; v < bone.vertices.size(); ++v)
      if ((bone.vertices[v] - points[k]).squaredNorm() < (bone.vertices[nearest] - points[k]).squaredNorm()) nearest = v;
    const Eigen::Vector3d& n = normals[nearest];
    const Eigen::Vector3d tangent = (Eigen::Vector3d::UnitZ() - n.z() * n).normalized();
    if (fibre.dot(tangent) < 0) fibre = -fibre;
    meanFibre += fibre;
    meanTangent += tangent;
    angles.mean += test::lineAngleDegrees(fibre, tangent);
    ++angles.samples;
  }
  angles.mean /= std::max(angles.samples, 1);
  angles.ofMeans = test::lineAngleDegrees(meanFibre, meanTangent);
  return angles;
}

TEST(ShippedMuscles, FrontalisFibresRiseAlongTheBone) {
  // The forehead's frontalis takes its fibres from the harmonic field between its attachments (model.yaml);
  // the NURBS sheet fitted to it is measured too, for the comparison of the two sources.
  const ModelDescription model = loadModelDescription(kForehead / "model.yaml");
  for (const char* name : {"frontalis_left", "frontalis_right"}) {
    const ShippedMuscle muscle = loadShipped(name);
    const MuscleFitCheck check = checkMuscleFit(muscle.mesh, muscle.volume, 1.0, true);
    std::vector<Eigen::Vector3d> points;
    for (const auto& sample : check.detail) points.push_back(sample.point);
    const MuscleSpec* spec = nullptr;
    for (const auto& volume : model.volumes)
      if (volume.name == name) spec = &*volume.muscle;
    ASSERT_NE(spec, nullptr) << name;
    ASSERT_EQ(spec->fibres, MuscleSpec::FibreField::Harmonic) << name;
    HarmonicFieldOptions options;
    options.spacing = 0.5;
    const HarmonicFibreField field(muscle.mesh, attachmentVertices(muscle.mesh, parseAttachmentRegion(spec->origin, "origin")),
                                   attachmentVertices(muscle.mesh, parseAttachmentRegion(spec->insertion, "insertion")),
                                   options);
    const BoneTangentAngles harmonic = boneTangentAngles(
        points, [&](const Eigen::Vector3d& x, Eigen::Vector3d& fibre) { return field.direction(x, fibre); });
    std::size_t at = 0;
    const BoneTangentAngles fitted = boneTangentAngles(points, [&](const Eigen::Vector3d&, Eigen::Vector3d& fibre) {
      fibre = check.detail[at].direction;
      at += 7;
      return !fibre.isZero();
    });
    ASSERT_GT(harmonic.samples, 1000) << name;
    EXPECT_LE(harmonic.ofMeans, 10.0) << name;
    std::cout << name << ": harmonic field " << harmonic.ofMeans << " degrees between the mean fibre and the mean vertical "
              << "bone tangent (" << harmonic.mean << " on average); NURBS sheet " << fitted.ofMeans << " ("
              << fitted.mean << ")\n";
  }
}

TEST(ShippedMuscles, OrbicularisOculiFibresCircleTheEye) {
  for (const char* name : {"orbicularis_oculi_left", "orbicularis_oculi_right"}) {
    const ShippedMuscle muscle = loadShipped(name);
    // The eye's centre and axis, independently of the fit: the muscle's area centroid and the
    // principal axis of its normals.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double area = 0;
    for (const auto& t : muscle.mesh.triangles) {
      const Eigen::Vector3d &a = muscle.mesh.vertices[std::size_t(t[0])], &b = muscle.mesh.vertices[std::size_t(t[1])],
                            &c = muscle.mesh.vertices[std::size_t(t[2])];
      const double triangleArea = 0.5 * (b - a).cross(c - a).norm();
      centre += triangleArea * (a + b + c) / 3.0;
      area += triangleArea;
    }
    centre /= area;
    const Eigen::Vector3d axis = shellNormal(muscle.mesh);
    const MuscleFitCheck check = checkMuscleFit(muscle.mesh, muscle.volume, 1.0, true);
    double sum = 0;
    int count = 0;
    for (const auto& sample : check.detail) {
      if (sample.direction.isZero()) continue;
      sum += test::lineAngleDegrees(sample.direction, axis.cross(sample.point - centre));
      ++count;
    }
    ASSERT_GT(count, 1000) << name;
    EXPECT_LE(sum / count, 20.0) << name;
    std::cout << name << ": fibres " << sum / count << " degrees from the circles round the eye on average\n";
  }
}

}  // namespace
}  // namespace hexflesh
