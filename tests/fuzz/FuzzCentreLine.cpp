// Fuzz target: a tube muscle's centre-line file (hexflesh-fit-muscle --centre-line) through
// parseCentreLine, then what the fit does with a line it read: fitNurbsMuscleTube round it on a small
// spindle (an ellipsoid 16 mm long), with few stations and rays so that a run is quick. Any input must
// give a centre line (and a tube, or an Error naming why it does not fit) or a hexflesh::Error; anything
// else (a crash, another exception, a sanitizer report) is a bug.
#include <cstdint>
#include <string>

#include "TestMeshes.h"
#include "hexflesh/fit-muscle/CentreLineFile.h"
#include "hexflesh/fit-muscle/NurbsFitMuscleTube.h"
#include "hexflesh/util/Error.h"

namespace {

const hexflesh::SurfaceMesh& spindle() {
  static const hexflesh::SurfaceMesh mesh = [] {
    hexflesh::SurfaceMesh made = hexflesh::test::makeSphere({0, 0, 0}, 2.0, 2, "spindle");
    for (auto& vertex : made.vertices) vertex.x() *= 4.0;
    return made;
  }();
  return mesh;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const std::vector<Eigen::Vector3d> line =
        hexflesh::parseCentreLine(std::string(reinterpret_cast<const char*>(data), size), "fuzz.txt");
    // Lines far longer than any muscle's only make the run slow, not find bugs.
    if (line.size() > 512) return 0;
    hexflesh::FitMuscleTubeOptions options;
    options.stations = 8;
    options.rays = 16;
    options.controlPointsAround = 6;
    options.controlRowsAlong = 5;
    options.refinementPasses = 1;
    hexflesh::FitMuscleTubeReport report;
    (void)hexflesh::fitNurbsMuscleTube(spindle(), options, line, &report);
  } catch (const hexflesh::Error&) {
  }
  return 0;
}
