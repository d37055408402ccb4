// hexflesh-fit-muscle: a muscle's closed surface mesh to the NURBS volume the fibres stage reads
// (docs/nurbs-format.md; paper section 4.3, Figure 7; docs/stages/fit-muscle.md).
//
//   hexflesh-fit-muscle --mesh frontalis.stl --output frontalis.nurbs --shape sheet
//       --origin box:-60,-200,1590,0,-130,1610 --insertion box:-60,-200,1535,0,-130,1550  (one line)
//   hexflesh-fit-muscle --mesh orbicularis_oculi.stl --output orbicularis_oculi.nurbs   # shape found: ring
//   hexflesh-fit-muscle --mesh zygomaticus.stl --centre-line zyg.txt --output zyg.nurbs  # a tube
//
// Tubes run round the muscle's principal axis (or the centre polyline given, or the line from origin
// to insertion); sheets, rings and fans are fitted between their two faces. The fit is then checked on
// a grid of points inside the mesh: the share that falls inside the volume is logged.
#include <CLI/CLI.hpp>

#include <algorithm>

#include "hexflesh/fit-muscle/CentreLineFile.h"
#include "hexflesh/fit-muscle/CheckMuscleFit.h"
#include "hexflesh/fit-muscle/NurbsFitMuscleShell.h"
#include "hexflesh/fit-muscle/NurbsFitMuscleTube.h"
#include "hexflesh/mesh/AttachmentRegion.h"
#include "hexflesh/mesh/MeshComponents.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/nurbs/NurbsFile.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh {
namespace {

/// The command line, with its defaults (the fitting options carry theirs).
struct FitMuscleCommand {
  std::filesystem::path mesh;        ///< closed surface mesh of the muscle (OBJ, STL, PLY; mm)
  std::filesystem::path output;      ///< .nurbs file to write
  std::filesystem::path centreLine;  ///< optional centre polyline, one "x y z" (mm) per line
  std::string name;                  ///< muscle name; default: the mesh file's stem
  std::string shape = "auto";        ///< auto, tube, sheet, ring or fan
  std::string origin, insertion;     ///< attachment regions (parseAttachmentRegion), or empty
  double checkSpacing = 0.5;         ///< mm between the points the fit is checked on
  FitMuscleTubeOptions fit;
  FitMuscleShellOptions shell;
};

MuscleAttachments findAttachments(const FitMuscleCommand& command, const SurfaceMesh& mesh) {
  MuscleAttachments attachments;
  if (command.origin.empty() != command.insertion.empty())
    throw Error(fmt::format("muscle '{}': give both --origin and --insertion, or neither", mesh.name));
  if (command.origin.empty()) return attachments;
  attachments.origin = attachmentVertices(mesh, parseAttachmentRegion(command.origin, "--origin"));
  attachments.insertion = attachmentVertices(mesh, parseAttachmentRegion(command.insertion, "--insertion"));
  for (const std::int32_t v : attachments.origin)
    if (std::binary_search(attachments.insertion.begin(), attachments.insertion.end(), v))
      throw Error(fmt::format("muscle '{}': vertex {} lies in both --origin and --insertion: give separate ends",
                              mesh.name, v));
  logInfo("attachments: origin {} vertices, insertion {} vertices", attachments.origin.size(),
          attachments.insertion.size());
  return attachments;
}

/// The tube of today's files: the given centre line, else the line from origin to insertion, else the
/// principal axis.
NurbsVolume fitTube(const FitMuscleCommand& command, const SurfaceMesh& mesh, const MuscleAttachments& attachments,
                    NurbsSurface& surface) {
  std::vector<Eigen::Vector3d> centreLine;
  if (!command.centreLine.empty())
    centreLine = readCentreLine(command.centreLine);
  else if (attachments.given())
    centreLine = {vertexCentroid(mesh, attachments.origin), vertexCentroid(mesh, attachments.insertion)};
  FitMuscleTubeReport report;
  surface = fitNurbsMuscleTube(mesh, command.fit, centreLine, &report);
  double minRadius = 1e300, maxRadius = 0.0, centreLength = 0.0;
  for (std::size_t k = 0; k < report.sectionMeanRadii.size(); ++k) {
    minRadius = std::min(minRadius, report.sectionMeanRadii[k]);
    maxRadius = std::max(maxRadius, report.sectionMeanRadii[k]);
    if (k > 0) centreLength += (report.sectionCentres[k] - report.sectionCentres[k - 1]).norm();
  }
  logInfo("centre line {:.2f} mm between the end sections, mean section radius {:.2f} to {:.2f} mm", centreLength,
          minRadius, maxRadius);
  logInfo("fit deviation from the ray hits: max {:.3f} mm, rms {:.3f} mm", report.maxFitDeviation,
          report.rmsFitDeviation);
  if (report.maxFitDeviation > 0.5)
    logWarning("the fit deviates by more than 0.5 mm somewhere: more --around or --rows follow the mesh closer");
  return makeNurbsVolumeFromSurface(surface);
}

NurbsVolume fitShell(const FitMuscleCommand& command, const SurfaceMesh& mesh, MuscleShape shape,
                     const MuscleAttachments& attachments) {
  FitMuscleShellReport report;
  NurbsVolume volume = fitNurbsMuscleShell(mesh, shape, attachments, command.shell, &report);
  logInfo("{}: normal ({:.3f}, {:.3f}, {:.3f}), fibre axis ({:.3f}, {:.3f}, {:.3f}){}", muscleShapeName(shape),
          report.normal.x(), report.normal.y(), report.normal.z(), report.along.x(), report.along.y(), report.along.z(),
          shape == MuscleShape::Fan
              ? fmt::format(", apex ({:.2f}, {:.2f}, {:.2f})", report.apex.x(), report.apex.y(), report.apex.z())
              : std::string());
  logInfo("{} of {} lines cross the muscle; faces fitted to them: max {:.3f} mm, rms {:.3f} mm off, then moved out "
          "{:.3f} mm to hold them all",
          report.linesThrough, report.lines, report.maxFitDeviation, report.rmsFitDeviation, report.padding);
  if (report.maxFitDeviation > 1.0)
    logWarning("the faces deviate by more than 1 mm somewhere: more --across or --along follow the mesh closer");
  return volume;
}

int runFitMuscle(const FitMuscleCommand& command) {
  Stopwatch total;
  command.fit.check();
  command.shell.check();
  const std::string name = command.name.empty() ? command.mesh.stem().string() : command.name;
  if (name.find_first_of(" \t#") != std::string::npos)
    throw Error(fmt::format("--name '{}': a muscle name must be one word without '#'", name));
  MuscleShape shape = parseMuscleShape(command.shape, "--shape");
  if (!command.centreLine.empty() && shape != MuscleShape::Tube && shape != MuscleShape::Auto)
    throw Error(fmt::format("--centre-line is for tubes, not --shape {}", command.shape));
  logInfo("mesh {}, muscle '{}', output {}", command.mesh.string(), name, command.output.string());
  SurfaceMesh mesh = loadSurfaceMesh(command.mesh, name);
  requireClosed(mesh);
  const auto pieces = triangleComponents(mesh);
  if (pieces.size() > 1)
    throw Error(fmt::format("muscle '{}' ({}): the mesh is {} separate pieces (the largest {} of {} triangles): keep "
                            "its largest piece, or fit each piece as a muscle of its own",
                            name, command.mesh.string(), pieces.size(), pieces.front().size(), mesh.triangles.size()));
  logInfo("loaded {} vertices, {} triangles", mesh.vertices.size(), mesh.triangles.size());
  const MuscleAttachments attachments = findAttachments(command, mesh);
  if (shape == MuscleShape::Auto) {
    std::string reason;
    shape = command.centreLine.empty() ? classifyMuscleShape(mesh, &reason) : MuscleShape::Tube;
    logInfo("shape: {} ({})", muscleShapeName(shape), command.centreLine.empty() ? reason : "a centre line is given");
  }
  NurbsSurface tube;
  const NurbsVolume volume =
      shape == MuscleShape::Tube ? fitTube(command, mesh, attachments, tube) : fitShell(command, mesh, shape, attachments);
  const MuscleFitCheck check = checkMuscleFit(mesh, volume, command.checkSpacing, false);
  logInfo("check on {} points {} mm apart inside the mesh: {:.2f}% inside the volume ({} outside, {} not converged), "
          "{:.2f} Newton iterations each",
          check.samples, command.checkSpacing, 100.0 * check.insideShare(), check.outside, check.notConverged,
          double(check.newtonIterations) / double(check.samples));
  if (check.insideShare() < 0.95)
    logWarning("muscle '{}': only {:.1f}% of its inside lies in the fitted volume: the fibres stage gives the rest the "
               "direction of the nearest part of the volume; try another --shape, or --origin and --insertion",
               name, 100.0 * check.insideShare());
  if (shape == MuscleShape::Tube)
    writeNurbsSurface(tube, command.output);
  else
    writeNurbsVolume(volume, command.output);
  logInfo("wrote {} ({} volume, {} x {} x {} control points) in {:.2f} s", command.output.string(),
          muscleShapeName(shape), volume.counts[0], volume.counts[1], volume.counts[2], total.seconds());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::FitMuscleCommand command;
  auto& fit = command.fit;
  auto& shell = command.shell;
  CLI::App app{
      "Fit a NURBS volume whose along direction follows the fibres to a muscle's closed surface mesh, for the "
      "fibres stage: a tube round a centre line, a sheet, a ring or a fan (paper section 4.3, Figure 7; "
      "docs/stages/fit-muscle.md; format: docs/nurbs-format.md)."};
  app.add_option("--mesh", command.mesh, "closed surface mesh of the muscle (OBJ, STL or PLY, mm)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--output", command.output, "NURBS file to write (.nurbs: a surface for tubes, a volume otherwise)")
      ->required();
  app.add_option("--shape", command.shape, "auto, tube, sheet, ring or fan (auto: from the mesh's shape)")
      ->capture_default_str();
  app.add_option("--origin", command.origin,
                 "where the fibres start: box:XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX, vertices:I,J,... or mesh:PATH[,REACH_MM]");
  app.add_option("--insertion", command.insertion, "where the fibres end, in the same forms as --origin");
  app.add_option("--check-spacing", command.checkSpacing, "mm between the points inside the mesh the fit is checked on")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--across", shell.controlPointsAcross, "sheet, fan: control points across the fibres; ring: radially")
      ->capture_default_str();
  app.add_option("--along", shell.controlPointsAlong, "sheet, fan: control points along the fibres; ring: round it")
      ->capture_default_str();
  app.add_option("--degree", shell.degree, "sheet, ring, fan: degree of both surface directions")->capture_default_str();
  app.add_option("--lines-per-span", shell.linesPerSpan, "sheet, ring, fan: lines cast through it per knot span")
      ->capture_default_str();
  app.add_option("--name", command.name, "muscle name written into the file (default: the mesh file's stem)");
  app.add_option("--centre-line", command.centreLine,
                 "centre polyline from one end of the muscle to the other, one 'x y z' (mm) per line "
                 "(default: the principal axis of the mesh)")
      ->check(CLI::ExistingFile);
  app.add_option("--stations", fit.stations, "cross-sections cut along the centre line")->capture_default_str();
  app.add_option("--rays", fit.rays, "rays per cross-section")->capture_default_str();
  app.add_option("--around", fit.controlPointsAround, "distinct control points round each closed row")
      ->capture_default_str();
  app.add_option("--rows", fit.controlRowsAlong, "control rows along the muscle")->capture_default_str();
  app.add_option("--degree-around", fit.degreeAround, "degree round the muscle (u, periodic)")->capture_default_str();
  app.add_option("--degree-along", fit.degreeAlong, "degree along the muscle (v, clamped)")->capture_default_str();
  app.add_option("--end-inset", fit.endInset, "fraction of the centre line left out at each tip")
      ->capture_default_str();
  app.add_option("--refinement-passes", fit.refinementPasses,
                 "passes re-cutting the sections perpendicular to the centre line found before")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-fit-muscle", [&] { return hexflesh::runFitMuscle(command); });
}
