// hexflesh-fit-muscle: a muscle's closed surface mesh to the NURBS tube surface the fibres stage reads
// (docs/nurbs-format.md; paper section 4.3, Figure 7).
//
//   hexflesh-fit-muscle --mesh frontalis.obj --output frontalis.nurbs
//   hexflesh-fit-muscle --mesh zygomaticus.stl --name zygomaticus_major --centre-line zyg.txt --output zyg.nurbs
//
// The tube runs round the muscle's principal axis (or the centre polyline given, one "x y z" per line,
// '#' starts a comment) from one end to the other; its cross-sections are fitted to the mesh.
#include <CLI/CLI.hpp>

#include <fstream>
#include <sstream>

#include "hexflesh/fit-muscle/NurbsFitMuscleTube.h"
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
  FitMuscleTubeOptions fit;
};

std::vector<Eigen::Vector3d> readCentreLine(const std::filesystem::path& path) {
  std::ifstream input(path);
  if (!input) throw Error(fmt::format("{}: cannot open the centre line file", path.string()));
  std::vector<Eigen::Vector3d> points;
  std::string line;
  for (int number = 1; std::getline(input, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    Eigen::Vector3d point;
    if (!(words >> point.x())) continue;  // blank line
    std::string rest;
    if (!(words >> point.y() >> point.z()) || (words >> rest) || !point.allFinite())
      throw Error(fmt::format("{}:{}: expected three numbers 'x y z' (mm)", path.string(), number));
    points.push_back(point);
  }
  if (points.size() < 2)
    throw Error(fmt::format("{}: a centre line needs at least 2 points, found {}", path.string(), points.size()));
  return points;
}

int runFitMuscle(const FitMuscleCommand& command) {
  Stopwatch total;
  command.fit.check();
  const std::string name = command.name.empty() ? command.mesh.stem().string() : command.name;
  if (name.find_first_of(" \t#") != std::string::npos)
    throw Error(fmt::format("--name '{}': a muscle name must be one word without '#'", name));
  logInfo("mesh {}, muscle '{}', output {}", command.mesh.string(), name, command.output.string());
  logInfo(
      "options: --stations {} --rays {} --around {} --rows {} --degree-around {} --degree-along {} "
      "--end-inset {} --refinement-passes {}{}",
      command.fit.stations, command.fit.rays, command.fit.controlPointsAround, command.fit.controlRowsAlong,
      command.fit.degreeAround, command.fit.degreeAlong, command.fit.endInset, command.fit.refinementPasses,
      command.centreLine.empty() ? std::string() : " --centre-line " + command.centreLine.string());
  const std::vector<Eigen::Vector3d> centreLine =
      command.centreLine.empty() ? std::vector<Eigen::Vector3d>{} : readCentreLine(command.centreLine);
  SurfaceMesh mesh = loadSurfaceMesh(command.mesh, name);
  requireClosed(mesh);
  logInfo("loaded {} vertices, {} triangles", mesh.vertices.size(), mesh.triangles.size());
  FitMuscleTubeReport report;
  const NurbsSurface surface = fitNurbsMuscleTube(mesh, command.fit, centreLine, &report);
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
  writeNurbsSurface(surface, command.output);
  logInfo("wrote {} ({} x {} control points) in {:.2f} s", command.output.string(), surface.counts[0],
          surface.counts[1], total.seconds());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::FitMuscleCommand command;
  auto& fit = command.fit;
  CLI::App app{
      "Fit a NURBS tube surface (closed round the muscle, running along it) to a muscle's closed surface "
      "mesh, for the fibres stage (paper section 4.3, Figure 7; format: docs/nurbs-format.md)."};
  app.add_option("--mesh", command.mesh, "closed surface mesh of the muscle (OBJ, STL or PLY, mm)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--output", command.output, "NURBS surface file to write (.nurbs)")->required();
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
