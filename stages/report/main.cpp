// hexflesh-report: pictures and an HTML page of a pipeline work folder (docs/report.md).
//
// Sample runs (Debian's VTK renders through X; without a display, under a private Xvfb):
//   pipelines/with-display.sh hexflesh-report --work work/skin_block
//   hexflesh-report --compare work/forehead work/forehead-single-layer --output compare
//   pipelines/with-display.sh hexflesh-report --work work/skin_block --cut-axis y --cut-at 30 --view 1,-1,1 --width 1600 --height
//   1200
#include <CLI/CLI.hpp>

#include <iostream>
#include <sstream>

#include "hexflesh/report/WriteReport.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/RunMain.h"

namespace {

hexflesh::report::Vec3 parseVector(const std::string& option, const std::string& text) {
  hexflesh::report::Vec3 v{};
  std::stringstream in(text);
  char comma1 = 0, comma2 = 0;
  if (!(in >> v[0] >> comma1 >> v[1] >> comma2 >> v[2]) || comma1 != ',' || comma2 != ',' || !(in >> std::ws).eof())
    throw hexflesh::Error(option + " " + text + ": give three numbers separated by commas, e.g. 0,-1,0");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  return hexflesh::runMain("hexflesh-report", [&]() -> int {
    hexflesh::report::ReportOptions options;
    std::string cutAxis, view, up = "0,0,1";
    double cutAt = 0;
    CLI::App app{
        "Renders pictures of a hexflesh work folder off-screen and writes report.html beside them: a cut by material\n"
        "and by layer, fibre directions, restricted nodes, and the skin at rest and at the last frame coloured by\n"
        "von Mises stress, with the paper's Table 2 figures, and viewer.html, an interactive 3-D view of every frame.\n"
        "Needs an X display (Debian's VTK 9.1 has no headless\n"
        "build): run it as `pipelines/with-display.sh hexflesh-report ...`\n"
        "on a machine without one. Units: mm, ms, MPa.\n"
        "Details: docs/report.md.",
        "hexflesh-report"};
    std::vector<std::string> compare;
    auto* workOption =
        app.add_option("--work", options.work, "the pipeline's work folder (model.h5, summary.json, sim/ ...)");
    auto* compareOption =
        app.add_option("--compare", compare,
                       "WORK_A WORK_B: only the viewer, of two simulated work folders side by side with one camera and "
                       "one frame slider, into --output (default WORK_A/compare); needs no display")
            ->expected(2);
    workOption->excludes(compareOption);
    app.add_option("--output", options.output, "folder for the PNGs and report.html (default <work>/report)");
    app.add_option("--width", options.size.width, "picture width, pixels")->capture_default_str();
    app.add_option("--height", options.size.height, "picture height, pixels")->capture_default_str();
    auto* axisOption = app.add_option("--cut-axis", cutAxis, "the axis the cut plane is across (default: the longest)")
                           ->check(CLI::IsMember({"x", "y", "z"}));
    auto* atOption = app.add_option("--cut-at", cutAt, "the cut's position along that axis, mm (default: the centre)");
    auto* viewOption = app.add_option("--view", view,
                                      "X,Y,Z: direction from the model towards the camera (default: from the side the "
                                      "bound surface faces, raised)");
    app.add_option("--up", up, "X,Y,Z: the pictures' up direction")->capture_default_str();
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& error) {
      return app.exit(error);
    }
    if (!workOption->count() && !compareOption->count()) {
      std::cerr << "hexflesh-report: give --work (a report) or --compare WORK_A WORK_B (a viewer of two runs)\n";
      return 2;
    }
    if (axisOption->count()) options.cutAxis = cutAxis[0] - 'x';
    if (atOption->count()) options.cutAt = cutAt;
    if (viewOption->count()) options.view = parseVector("--view", view);
    options.up = parseVector("--up", up);
    if (compareOption->count()) {
      hexflesh::report::writeComparison(compare[0], compare[1], options.output, options.view, options.up);
      return 0;
    }
    hexflesh::report::writeReport(options);
    return 0;
  });
}
