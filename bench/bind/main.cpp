// bench_bind: the bind stage alone, on the skin block's top face (14,641 vertices) and on the
// face-scale scene with a 100,489-vertex skin surface (its outer cap re-tessellated at 316 x 316
// cells, about 0.35 mm), median of several runs, 1 thread and all cores; phase times from the report.
//
//   ./build/bench/bind/bench_bind [--runs 5] [--work /tmp/hexflesh-bench]
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <fstream>

#include "BenchRunner.h"
#include "BenchScenes.h"
#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/mesh/WriteBinaryPly.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh::bench {
namespace {

/// The face-scale scene's outer cap (writeFaceScene: the sphere of radius 90 mm over x, y in
/// [−55, 55]) as a grid of `cells` x `cells` squares, two triangles each, facing out.
SurfaceMesh fineOuterCap(int cells) {
  constexpr double kSkinRadius = 90.0, kHalfWidth = 55.0;
  SurfaceMesh mesh;
  mesh.name = "skin_fine";
  for (int r = 0; r <= cells; ++r)
    for (int c = 0; c <= cells; ++c) {
      const double x = -kHalfWidth + 2 * kHalfWidth * c / cells, y = -kHalfWidth + 2 * kHalfWidth * r / cells;
      mesh.vertices.emplace_back(x, y, std::sqrt(kSkinRadius * kSkinRadius - x * x - y * y));
    }
  const auto vertex = [&](int r, int c) { return std::int32_t(r * (cells + 1) + c); };
  for (int r = 0; r < cells; ++r)
    for (int c = 0; c < cells; ++c) {
      mesh.triangles.push_back({vertex(r, c), vertex(r, c + 1), vertex(r + 1, c + 1)});
      mesh.triangles.push_back({vertex(r, c), vertex(r + 1, c + 1), vertex(r + 1, c)});
    }
  return mesh;
}

/// The face scene's model.yaml with the fine cap as a further surface and the only visual surface,
/// written beside it (its mesh paths are relative to that folder). The voxelise inputs are unchanged.
std::filesystem::path writeFaceBindScene(const std::filesystem::path& folder) {
  const std::filesystem::path face = writeFaceScene(folder);
  writeBinaryPly(fineOuterCap(316), folder / "skin_fine.ply");
  std::ifstream in(face);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string surfaces = "\nsurfaces:\n";
  const std::size_t at = text.find(surfaces);
  if (at == std::string::npos) throw Error(fmt::format("{}: no top-level 'surfaces:' line", face.string()));
  text.insert(at + surfaces.size(), "  skin_fine: skin_fine.ply\n");
  text += "visual_surfaces: [skin_fine]\n";
  const std::filesystem::path model = folder / "model-bind.yaml";
  std::ofstream(model) << text;
  return model;
}

int runBenchmark(const BenchOptions& options) {
  const std::vector<BenchScene> scenes = {{"skin block top", skinBlockModel()},
                                          {"face-scale fine skin", writeFaceBindScene(options.work / "face-bind")}};
  fmt::print("bind stage, median of {} runs; {}\n\n", options.runs, machineDescription());
  fmt::print(
      "| scene | threads | elements | vertices | outside | wall s | stage total s | read s | load s | index s | bind s "
      "| "
      "write s | peak MB | target |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  benchStageOnScenes(
      "bind", {"voxelise"}, scenes, options,
      [](const BenchScene& scene, int threads, bool allCores, const RepeatedStageRuns& run) {
        const nlohmann::json& last = run.lastReport();
        const bool face = scene.name.rfind("face", 0) == 0;
        fmt::print(
            "| {} | {} | {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.0f} | {} |\n",
            scene.name, threads, last["elements"].get<long>(), last["surfaces"][0]["vertices"].get<long>(),
            last["surfaces"][0]["extrapolated_vertices"].get<long>(), run.wallSeconds(), run.median("/seconds/total"),
            run.median("/seconds/read_elements"), run.median("/seconds/load_surfaces"), run.median("/seconds/index"),
            run.median("/seconds/bind"), run.median("/seconds/write"), run.peakMegabytes(),
            face && allCores ? "≤ 0.2 s" : "");
      });
  return 0;
}

}  // namespace
}  // namespace hexflesh::bench

int main(int argc, char** argv) {
  hexflesh::bench::BenchOptions options;
  CLI::App app{"Benchmark of the bind stage on the skin block and a 100,000-vertex skin on the face-scale scene."};
  options.addTo(app);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_bind", [&] { return hexflesh::bench::runBenchmark(options); });
}
