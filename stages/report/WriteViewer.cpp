#include "hexflesh/report/WriteViewer.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>

#include "hexflesh/report/ViewerAssets.h"
#include "hexflesh/solver/SimulationOutput.h"
#include "hexflesh/util/Base64.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh::report {
namespace {

namespace fs = std::filesystem;

// Enough points to show where a model is held, few enough for a laptop's browser.
constexpr std::size_t kMaxNodesShown = 100000;

/// Little-endian bytes of `values` (every platform hexflesh builds on stores them so, as browsers read them).
template <typename T>
std::string base64Of(const std::vector<T>& values) {
  return base64Encode(values.data(), values.size() * sizeof(T));
}

/// A run's surfaces at every frame, all surfaces' vertices one after the other.
struct RunFrames {
  std::vector<float> rest;                  ///< V × 3, mm
  std::vector<std::vector<double>> position;  ///< F × V × 3, mm (quantised from double: float adds its own error)
  std::vector<std::vector<double>> stress;   ///< F × V, MPa
  Box box;                                  ///< of the rest and every frame
  double stressMax = 0, stressScaleTop = 0;  ///< MPa: the largest; the pictures' scale (last frame)
};

template <typename T>
void append(std::vector<T>& to, const std::vector<std::array<double, 3>>& points, Box& box) {
  for (const auto& p : points)
    for (int a = 0; a < 3; ++a) {
      to.push_back(static_cast<T>(p[a]));
      box.lo[a] = std::min(box.lo[a], p[a]);
      box.hi[a] = std::max(box.hi[a], p[a]);
    }
}

RunFrames runFrames(const ReportInputs& inputs) {
  const solver::SolverModel& model = inputs.model;
  const SimulationFrames& sim = *inputs.simulation;
  RunFrames run;
  run.box.lo = {INFINITY, INFINITY, INFINITY};
  run.box.hi = {-INFINITY, -INFINITY, -INFINITY};
  const std::vector<solver::Vec4> none(model.nodeCount());
  for (const auto& surface : model.boundSurfaces) append(run.rest, solver::deformBoundSurface(model, surface, none), run.box);
  for (std::int64_t f = 0; f < sim.frames; ++f) {
    const std::vector<solver::Vec4> displacement = sim.displacementOf(f);
    const std::vector<float> vonMises = sim.vonMisesOf(f);
    std::vector<double>& position = run.position.emplace_back();
    std::vector<double>& stress = run.stress.emplace_back();
    for (const auto& surface : model.boundSurfaces) {
      append(position, solver::deformBoundSurface(model, surface, displacement), run.box);
      const std::vector<double> values = surfaceStress(model, surface, vonMises);
      stress.insert(stress.end(), values.begin(), values.end());
    }
    for (double s : stress) run.stressMax = std::max(run.stressMax, s);
  }
  run.stressScaleTop = stressScaleTop(run.stress.back());
  if (!std::isfinite(run.stressMax)) throw Error(fmt::format("{}: sim.h5 holds a stress that is not finite", inputs.work.string()));
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(run.box.lo[a]) || !std::isfinite(run.box.hi[a]))
      throw Error(fmt::format("{}: a bound surface moves to a position that is not finite", inputs.work.string()));
  return run;
}

Vec3 quantisationStep(const Box& box) {
  Vec3 step;
  for (int a = 0; a < 3; ++a) step[a] = box.extent(a) > 0 ? box.extent(a) / 65535.0 : 1.0;
  return step;
}

std::uint16_t quantise(double value, double lo, double step) {
  return static_cast<std::uint16_t>(std::clamp(std::lround((value - lo) / step), 0L, 65535L));
}

/// One frame's script: positions in the run's box and stresses over 0 … stressMax, as uint16.
std::string frameScript(const std::string& key, std::size_t f, const RunFrames& run) {
  const Vec3 step = quantisationStep(run.box);
  const std::vector<double>& position = run.position[f];
  std::vector<std::uint16_t> positions(position.size()), stresses(run.stress[f].size());
  for (std::size_t i = 0; i < position.size(); ++i) positions[i] = quantise(position[i], run.box.lo[i % 3], step[i % 3]);
  const double stressTop = run.stressMax > 0 ? run.stressMax : 1.0;
  for (std::size_t v = 0; v < stresses.size(); ++v) stresses[v] = quantise(run.stress[f][v], 0.0, stressTop / 65535.0);
  return fmt::format("HexfleshViewer.addFrame(\"{}\", {}, \"{}\", \"{}\");\n", key, f, base64Of(positions),
                     base64Of(stresses));
}

std::vector<float> positionsOf(const std::vector<Vec3>& points) {
  std::vector<float> values;
  for (const auto& p : points)
    for (double c : p) values.push_back(static_cast<float>(c));
  return values;
}

/// The fibre picture's glyphs as line segments, coloured by muscle index.
nlohmann::json fibreGlyphs(const solver::SolverModel& model) {
  int stride = 1;
  const std::vector<FibreGlyph> glyphs = chooseFibreGlyphs(model, 0.5, 40, 4000, &stride);
  const double edge = *std::min_element(model.frame.voxelSize.begin(), model.frame.voxelSize.end());
  const double half = 0.42 * stride * edge;
  std::vector<Vec3> ends;
  std::vector<std::uint8_t> muscle;
  for (const FibreGlyph& glyph : glyphs) {
    for (double sign : {-1.0, 1.0})
      ends.push_back({glyph.centre[0] + sign * half * glyph.direction[0], glyph.centre[1] + sign * half * glyph.direction[1],
                      glyph.centre[2] + sign * half * glyph.direction[2]});
    muscle.push_back(static_cast<std::uint8_t>(std::min<std::int32_t>(glyph.muscle, 255)));
  }
  nlohmann::json names = nlohmann::json::array();
  for (const auto& m : model.muscles) names.push_back(m.name);
  return {{"count", glyphs.size()}, {"ends", base64Of(positionsOf(ends))}, {"muscle", base64Of(muscle)}, {"muscles", names}};
}

/// Rigid and sliding nodes at rest, every k-th of a kind where there are more than kMaxNodesShown.
nlohmann::json restrictedNodes(const ReportInputs& inputs, solver::NodeKindCode kind) {
  std::vector<Vec3> points;
  for (std::size_t n = 0; n < inputs.model.nodeCount(); ++n)
    if (inputs.model.nodeKind[n] == kind) points.push_back(inputs.nodePositions[n]);
  const std::size_t every = (points.size() + kMaxNodesShown - 1) / kMaxNodesShown;
  std::vector<Vec3> shown;
  for (std::size_t i = 0; i < points.size(); i += std::max<std::size_t>(every, 1)) shown.push_back(points[i]);
  return {{"count", points.size()}, {"shown", shown.size()}, {"positions", base64Of(positionsOf(shown))}};
}

std::string runScript(const std::string& key, const ViewerRun& viewerRun, const RunFrames& run,
                      const std::vector<std::size_t>& frameBytes) {
  const ReportInputs& inputs = *viewerRun.inputs;
  nlohmann::json surfaces = nlohmann::json::array();
  std::vector<std::uint32_t> triangles;
  std::uint32_t first = 0;
  for (const auto& surface : inputs.model.boundSurfaces) {
    for (const auto& t : surface.triangles)
      for (std::int32_t v : t) triangles.push_back(first + static_cast<std::uint32_t>(v));
    surfaces.push_back({{"name", surface.name}, {"vertices", surface.element.size()}, {"triangles", surface.triangles.size()}});
    first += static_cast<std::uint32_t>(surface.element.size());
  }
  const Vec3 step = quantisationStep(run.box);
  const nlohmann::json data{
      {"key", key},
      {"label", viewerRun.label},
      {"model", inputs.name},
      {"elements", inputs.model.elementCount()},
      {"vertices", first},
      {"surfaces", surfaces},
      {"triangles", base64Of(triangles)},
      {"rest", base64Of(run.rest)},
      {"frameTimes", inputs.simulation->times},
      {"frameBytes", frameBytes},
      {"box", {{"lo", run.box.lo}, {"hi", run.box.hi}, {"step", step}}},
      {"stress", {{"max", run.stressMax}, {"scaleTop", run.stressScaleTop}}},
      {"fibres", fibreGlyphs(inputs.model)},
      {"rigidNodes", restrictedNodes(inputs, solver::NodeKindCode::Rigid)},
      {"slidingNodes", restrictedNodes(inputs, solver::NodeKindCode::Sliding)}};
  return "HexfleshViewer.addRun(" + data.dump() + ");\n";
}

}  // namespace

std::string viewerUnavailableReason(const ReportInputs& inputs) {
  if (!inputs.simulation) return "the work folder has no simulation (sim/sim.h5); run hexflesh-simulate";
  if (inputs.model.boundSurfaces.empty()) return "the model has no bound visual surface";
  return "";
}

Vec3 viewerQuantisationError(const Box& box) {
  Vec3 error = quantisationStep(box);
  for (double& e : error) e /= 2;
  return error;
}

std::vector<std::string> writeViewer(const std::vector<ViewerRun>& runs, const ViewDirection& view,
                                     const fs::path& folder, AtomicOutput& output) {
  std::vector<std::string> written;
  const auto write = [&](const std::string& relative, const std::string& text) {
    fs::create_directories((folder / relative).parent_path());
    writeTextFile(output.add(folder / relative), text);
    written.push_back(relative);
  };
  for (const EmbeddedFile& asset : viewerAssets()) write(asset.name, std::string(asset.text));
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const ReportInputs& inputs = *runs[r].inputs;
    if (const std::string why = viewerUnavailableReason(inputs); !why.empty())
      throw Error(fmt::format("{}: no viewer: {}", inputs.work.string(), why));
    const std::string key = std::string(1, static_cast<char>('a' + r));
    const RunFrames run = runFrames(inputs);
    std::vector<std::size_t> frameBytes;
    for (std::size_t f = 0; f < run.position.size(); ++f) {
      const std::string script = frameScript(key, f, run);
      frameBytes.push_back(script.size());
      write(fmt::format("viewer/{}/frame-{:05d}.js", key, f), script);
    }
    write(fmt::format("viewer/{}/run.js", key), runScript(key, runs[r], run, frameBytes));
    list.push_back(key);
  }
  const nlohmann::json camera{{"towardsCamera", view.towardsCamera}, {"up", view.up}};
  write("viewer/runs.js", fmt::format("HexfleshViewer.open({}, {});\n", list.dump(), camera.dump()));
  return written;
}

void removeStaleViewerFiles(const fs::path& folder, const std::vector<std::string>& written) {
  const fs::path viewer = folder / "viewer";
  if (!fs::is_directory(viewer)) return;
  const std::set<fs::path> keep(written.begin(), written.end());
  std::vector<fs::path> stale, folders;
  for (const auto& entry : fs::recursive_directory_iterator(viewer)) {
    if (entry.is_directory()) {
      folders.push_back(entry.path());
    } else if (!keep.count(fs::relative(entry.path(), folder))) {
      stale.push_back(entry.path());
    }
  }
  for (const fs::path& path : stale) fs::remove(path);
  // Deepest first, so that a folder emptied by its children goes too.
  std::sort(folders.rbegin(), folders.rend());
  for (const fs::path& path : folders)
    if (fs::is_empty(path)) fs::remove(path);
  if (fs::is_empty(viewer)) fs::remove(viewer);
}

}  // namespace hexflesh::report
