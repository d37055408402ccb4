#include "hexflesh/report/WriteReport.h"

#include <fmt/core.h>

#include <fstream>

#include "hexflesh/report/ReportHtml.h"
#include "hexflesh/report/WriteViewer.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"

namespace hexflesh::report {
namespace {

namespace fs = std::filesystem;

std::string axisName(int axis) { return std::string(1, "xyz"[axis]); }

std::string vectorText(const Vec3& v) { return fmt::format("({:.3g}, {:.3g}, {:.3g})", v[0], v[1], v[2]); }

}  // namespace

void ReportOptions::check() const {
  if (work.empty()) throw Error("--work: give the pipeline's work folder");
  if (size.width < 200 || size.height < 150 || size.width > 8192 || size.height > 8192)
    throw Error(fmt::format("--width {} --height {}: pictures must be 200 to 8192 by 150 to 8192 pixels", size.width,
                            size.height));
  if (cutAxis && (*cutAxis < 0 || *cutAxis > 2)) throw Error("--cut-axis must be x, y or z");
}

const std::vector<std::string>& reportFileNames() {
  static const std::vector<std::string> names{"cut.png",         "cut-layers.png", "fibres.png",  "boundary.png",
                                              "skin-before.png", "skin-after.png", "viewer.html", "report.html"};
  return names;
}

std::vector<std::string> writeReport(const ReportOptions& options) {
  options.check();
  const ReportInputs inputs = readReportInputs(options.work);
  requireDisplay();
  const fs::path folder = options.output.empty() ? options.work / "report" : options.output;
  fs::create_directories(folder);
  const solver::SolverModel& model = inputs.model;

  const Box box = boundingBox(inputs.nodePositions);
  const CutPlane cut = chooseCut(box, options.cutAxis, options.cutAt, options.up);
  const ViewDirection view = chooseView(facingDirection(model), options.view, options.up);
  logInfo("{}: {} elements, {} nodes; cut at {} = {:.4g} mm; camera from {}, up {}", inputs.name, model.elementCount(),
          model.nodeCount(), axisName(cut.axis), cut.at, vectorText(view.towardsCamera), vectorText(view.up));

  AtomicOutput output;
  std::vector<Picture> pictures;
  std::vector<std::string> notes, written;
  const auto picture = [&](const std::string& file, const std::string& heading, const std::string& caption) {
    pictures.push_back({file, heading, caption});
    written.push_back(file);
    return output.add(folder / file);
  };
  const std::string cutName = fmt::format("{} = {:.4g} mm", axisName(cut.axis), cut.at);

  renderCut(inputs, inputs.materials, cut, fmt::format("{}: cut at {}, by dominant material", inputs.name, cutName),
            options.size,
            picture("cut.png", "Cut by material",
                    fmt::format("Every element the plane {} crosses, coloured by the material with the largest weight "
                                "in it (model.h5 display/elements/dominant_material). Above or left the whole cut, "
                                "below or right a 4× detail around its centre (the framed window).",
                                cutName)));
  if (inputs.layers) {
    renderCut(inputs, *inputs.layers, cut, fmt::format("{}: cut at {}, by layer", inputs.name, cutName), options.size,
              picture("cut-layers.png", "Cut by layer",
                      "The same cut coloured by the layer with the largest share of each element: the epidermis, the "
                      "layers of model.yaml, the carrying volume below them, and other volumes (materials.h5 and the "
                      "volume weights of elements.h5)."));
  } else {
    notes.push_back("No layer picture: the model has no layers section.");
  }
  if (!model.muscles.empty()) {
    renderFibres(inputs, view, options.size,
                 picture("fibres.png", "Fibre directions",
                         "Muscle fibre directions (fibres/direction of model.h5) as short tubes at element centres "
                         "where a muscle's weight exceeds 0.5, one per lattice cell so that they stay readable, "
                         "coloured by muscle, over the model's outline."));
  } else {
    notes.push_back("No fibre picture: the model has no muscles.");
  }
  renderBoundary(inputs, view, options.size,
                 picture("boundary.png", "Restricted nodes",
                         "Nodes that slide over a restricting surface and nodes held rigid (model.h5 nodes/kind), "
                         "over the translucent model."));
  if (!inputs.simulation) {
    notes.push_back("No skin pictures: the work folder has no simulation (sim/sim.h5); run hexflesh-simulate.");
  } else if (model.boundSurfaces.empty()) {
    notes.push_back("No skin pictures: the model has no bound visual surface.");
  } else {
    // One camera box and one colour scale for both frames, so the pictures compare directly.
    std::vector<Vec3> all;
    for (bool after : {false, true})
      for (const auto& positions : skinPositions(inputs, after))
        all.insert(all.end(), positions.begin(), positions.end());
    const Box frame = boundingBox(all);
    std::vector<double> stresses;
    for (const auto& surface : model.boundSurfaces) {
      const auto values = surfaceStress(model, surface, inputs.simulation->vonMisesOf(inputs.simulation->frames - 1));
      stresses.insert(stresses.end(), values.begin(), values.end());
    }
    const double top = stressScaleTop(stresses);
    const std::string scale = fmt::format(
        "Colour: von Mises stress of sim.h5's elements averaged to the nodes and interpolated at each vertex through "
        "its binding, 0 to {:.3g} MPa in both pictures.",
        top);
    renderSkin(inputs, false, top, view, frame, options.size,
               picture("skin-before.png", "Skin at rest",
                       fmt::format("The bound visual surface at the first frame (t = {:.4g} ms). {}",
                                   inputs.simulation->firstTime, scale)));
    renderSkin(inputs, true, top, view, frame, options.size,
               picture("skin-after.png", "Skin at the last frame",
                       fmt::format("The bound visual surface at the last frame (t = {:.4g} ms), moved with its "
                                   "elements (paper eq. 6). {}",
                                   inputs.simulation->lastTime, scale)));
  }
  std::vector<std::string> viewerFiles;
  if (const std::string why = viewerUnavailableReason(inputs); why.empty()) {
    viewerFiles = writeViewer({{&inputs, inputs.name}}, view, folder, output);
    written.push_back("viewer.html");
  } else {
    notes.push_back("No 3-D viewer: " + why + ".");
  }
  {
    const fs::path html = output.add(folder / "report.html");
    std::ofstream out(html, std::ios::binary);
    out << reportHtml(inputs, pictures, notes, viewerFiles.empty() ? "" : "viewer.html");
    if (!out.flush()) throw Error(fmt::format("{}: write failed", html.string()));
    written.push_back("report.html");
  }
  output.commit();
  for (const std::string& name : reportFileNames())
    if (std::find(written.begin(), written.end(), name) == written.end()) fs::remove(folder / name);
  removeStaleViewerFiles(folder, viewerFiles);
  logInfo("wrote {} files into {}{}", written.size(), folder.string(),
          viewerFiles.empty() ? "" : fmt::format(" and the viewer's {} files", viewerFiles.size() - 1));
  return written;
}

std::vector<std::string> writeComparison(const fs::path& first, const fs::path& second, const fs::path& output,
                                         const std::optional<Vec3>& view, const Vec3& up) {
  const ReportInputs a = readReportInputs(first), b = readReportInputs(second);
  for (const ReportInputs* inputs : {&a, &b})
    if (const std::string why = viewerUnavailableReason(*inputs); !why.empty())
      throw Error(fmt::format("--compare {}: nothing to show: {}", inputs->work.string(), why));
  const fs::path folder = output.empty() ? first / "compare" : output;
  fs::create_directories(folder);
  const ViewDirection direction = chooseView(facingDirection(a.model), view, up);
  const auto label = [](const ReportInputs& inputs) {
    return fmt::format("{} ({})", inputs.name, inputs.work.filename().string());
  };
  AtomicOutput atomic;
  std::vector<std::string> files = writeViewer({{&a, label(a)}, {&b, label(b)}}, direction, folder, atomic);
  atomic.commit();
  removeStaleViewerFiles(folder, files);
  logInfo("wrote the viewer of {} and {} into {} ({} files)", a.work.string(), b.work.string(),
          (folder / "viewer.html").string(), files.size());
  return files;
}

}  // namespace hexflesh::report
