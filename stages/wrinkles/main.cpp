// hexflesh-wrinkles: counts and measures the furrows a deformation made on a surface (issue 9, the
// comparison of the paper's Figures 11-12; the measure is defined in docs/wrinkles.md).
//
//   s=work/skin_block/sim/surfaces
//   hexflesh-wrinkles --rest $s/skin_top.obj --deformed $s/skin_top.pc2 --frame 40
//                     --outward 0,-1,0 --up 0,0,1 --output wrinkles.json
//
// Prints one line per profile, where the skin's gross vertical motion changes sign, and a verdict, and
// writes the whole measurement as JSON.
#include <CLI/CLI.hpp>

#include <cctype>
#include <sstream>

#include "hexflesh/Version.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/stage/StageReport.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"
#include "hexflesh/wrinkles/PointCacheFrame.h"
#include "hexflesh/wrinkles/SurfaceFrame.h"
#include "hexflesh/wrinkles/WrinkleMeasure.h"

namespace hexflesh {
namespace {

/// The command line, with its defaults (the measure's options carry theirs).
struct WrinklesCommand {
  std::filesystem::path rest;      ///< the surface at rest (frame 0)
  std::filesystem::path deformed;  ///< the same surface deformed: a mesh, or a PC2 point cache of the rest's vertices
  std::int64_t frame = -1;         ///< the point cache's frame (−1: the last)
  bool frameGiven = false;         ///< --frame was on the command line
  std::filesystem::path output;    ///< JSON file to write
  std::string outward = "0,-1,0", up = "0,0,1", region;
  WrinkleOptions measure;
};

/// `count` comma-separated numbers, or an Error naming the option.
std::vector<double> parseNumbers(const std::string& option, const std::string& text, std::size_t count) {
  std::vector<double> numbers;
  std::stringstream words(text);
  std::string word;
  while (std::getline(words, word, ',')) {
    std::size_t used = 0;
    double value = 0;
    try {
      value = std::stod(word, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || word.find_first_not_of(" \t", used) != std::string::npos || !std::isfinite(value))
      throw Error(fmt::format("{} {}: '{}' is not a number", option, text, word));
    numbers.push_back(value);
  }
  if (numbers.size() != count)
    throw Error(
        fmt::format("{} {}: expected {} comma-separated numbers, found {}", option, text, count, numbers.size()));
  return numbers;
}

Eigen::Vector3d parseDirection(const std::string& option, const std::string& text) {
  const std::vector<double> v = parseNumbers(option, text, 3);
  return {v[0], v[1], v[2]};
}

void printDirection(const char* title, const char* across, const WrinkleDirection& direction) {
  fmt::print("{} profiles ({} position, samples, furrows, depths mm):\n", title, across);
  for (const WrinkleProfile& p : direction.profiles) {
    std::string depths;
    for (const Furrow& f : p.furrows) depths += fmt::format(" {:.3f}", f.depth);
    fmt::print("  {:9.3f} {:6d} {:4d} {}\n", p.position, p.samples, int(p.furrows.size()), depths);
  }
  fmt::print("  mean {:.2f} furrows per profile, {:.0f}% with one or more, depth mean {:.3f} max {:.3f} mm\n",
             direction.meanFurrows, 100 * direction.shareWithFurrow, direction.meanDepth, direction.maxDepth);
}

/// Where the vertical profiles' gross motion turns from up (below) to down (above), in one line.
void printVerticalMotion(const WrinkleMeasurement& m) {
  const VerticalMotionSummary& v = m.verticalMotion;
  if (v.profiles == 0) {
    fmt::print(
        "vertical motion: does not change sign from up (below) to down (above) on any of the {} vertical profiles\n",
        m.vertical.sampledProfiles);
    return;
  }
  fmt::print(
      "vertical motion: changes sign from up (below) to down (above) on {} of {} vertical profiles, median at "
      "{:.1f} mm along up ({:.0f}% of the region's height, {:.1f} to {:.1f} mm)\n",
      v.profiles, m.vertical.sampledProfiles, *v.medianConvergence, 100 * *v.medianFraction, m.upLow, m.upHigh);
}

std::string lowerCaseExtension(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  for (char& c : extension) c = char(std::tolower(static_cast<unsigned char>(c)));
  return extension;
}

/// A frame of the simulation (OBJ) as written, vertex for vertex; other formats through the mesh loader.
SurfaceMesh loadFrame(const std::filesystem::path& path, const std::string& name) {
  return lowerCaseExtension(path) == ".obj" ? readSurfaceFrame(path, name) : loadSurfaceMesh(path, name);
}

int runWrinkles(WrinklesCommand& command) {
  Stopwatch total;
  WrinkleOptions& options = command.measure;
  options.outward = parseDirection("--outward", command.outward);
  options.up = parseDirection("--up", command.up);
  if (!command.region.empty()) {
    const std::vector<double> box = parseNumbers("--region", command.region, 6);
    options.region = WrinkleRegion{{box[0], box[1], box[2]}, {box[3], box[4], box[5]}};
  }
  options.check();
  logInfo("options: --outward {} --up {} --profiles {} --spacing {} --window {} --min-wavelength {} --min-depth {} {}",
          command.outward, command.up, options.profiles, options.spacing, options.window, options.minWavelength,
          options.minDepth,
          command.region.empty() ? fmt::format("--margin {}", options.margin) : "--region " + command.region);
  const bool pointCache = lowerCaseExtension(command.deformed) == ".pc2";
  if (command.frameGiven && !pointCache)
    throw Error(fmt::format("--frame {} picks a frame of a PC2 point cache, but --deformed {} is a mesh", command.frame,
                            command.deformed.string()));
  const SurfaceMesh rest = loadFrame(command.rest, "rest");
  const SurfaceMesh deformed = pointCache ? readPointCacheFrame(command.deformed, command.frame, rest, "deformed")
                                          : loadFrame(command.deformed, "deformed");
  logInfo("{}: {} vertices, {} triangles", command.rest.string(), rest.vertices.size(), rest.triangles.size());

  const WrinkleMeasurement measurement = measureWrinkles(rest, deformed, options);
  nlohmann::json report = {{"program", "hexflesh-wrinkles"},
                           {"program_version", kVersion},
                           {"rest", command.rest.string()},
                           {"deformed", command.deformed.string()}};
  if (pointCache) report["deformed_frame"] = command.frame;
  report.update(wrinkleMeasurementJson(measurement, options));
  AtomicOutput output;
  if (command.output.has_parent_path()) std::filesystem::create_directories(command.output.parent_path());
  writeStageReport(output, command.output, report);
  output.commit();

  printDirection("vertical", "across", measurement.vertical);
  printDirection("horizontal", "up", measurement.horizontal);
  printVerticalMotion(measurement);
  fmt::print("verdict: {}\n", measurement.verdictLine);
  logInfo("wrote {} in {:.2f} s", command.output.string(), total.seconds());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::WrinklesCommand command;
  auto& measure = command.measure;
  CLI::App app{
      "Counts and measures the furrows on a deformed surface (docs/wrinkles.md): vertical profiles (along\n"
      "--up) cross horizontal furrows, horizontal ones (across) vertical furrows. The two surfaces must be\n"
      "frames of one surface (same vertices and triangles), e.g. hexflesh-simulate's\n"
      "sim/surfaces/<name>.obj (at rest) and a frame of its point cache sim/surfaces/<name>.pc2. Lengths in mm."};
  app.add_option("--rest", command.rest, "surface at rest (OBJ, STL or PLY)")->required()->check(CLI::ExistingFile);
  app.add_option("--deformed", command.deformed,
                 "the same surface deformed: a mesh (OBJ, STL or PLY), or a PC2 point cache of the rest surface's "
                 "vertices")
      ->required()
      ->check(CLI::ExistingFile);
  const CLI::Option* frame =
      app.add_option("--frame", command.frame, "with a PC2 --deformed: its frame, from 0; negative counts from the end")
          ->capture_default_str();
  app.add_option("--output", command.output, "JSON file to write")->required();
  app.add_option("--outward", command.outward, "direction the surface faces, 'x,y,z'")->capture_default_str();
  app.add_option("--up", command.up, "direction along the surface that vertical profiles follow, 'x,y,z'")
      ->capture_default_str();
  app.add_option("--profiles", measure.profiles, "profiles in each direction")->capture_default_str();
  app.add_option("--spacing", measure.spacing, "mm between samples along a profile")->capture_default_str();
  app.add_option("--window", measure.window,
                 "mm: wavelength the low-pass keeps half of; longer shape changes are removed as gross motion")
      ->capture_default_str();
  app.add_option("--min-wavelength", measure.minWavelength,
                 "mm: wavelength a second low-pass keeps half of; shorter relief (the voxel mesh's: give a few "
                 "voxels) is removed; 0: off")
      ->capture_default_str();
  app.add_option("--min-depth", measure.minDepth, "mm: shallowest dip counted as a furrow")->capture_default_str();
  app.add_option("--margin", measure.margin, "mm left out at each side of the rest surface's extent (without --region)")
      ->capture_default_str();
  app.add_option("--region", command.region,
                 "box 'xmin,ymin,zmin,xmax,ymax,zmax' (rest coordinates, mm) the samples must lie in; "
                 "default: the surface's extent less --margin");
  CLI11_PARSE(app, argc, argv);
  command.frameGiven = frame->count() > 0;
  return hexflesh::runMain("hexflesh-wrinkles", [&] { return hexflesh::runWrinkles(command); });
}
