// bench_voxelise_winding: the voxelise stage with every volume's inside decided by winding numbers
// against the same scenes by parity, in the same run (issue 16): wall time and whether the two give
// the same elements. Scenes: the face-scale scene and the BodyParts3D forehead at 0.5 mm.
//
//   ./build/bench/voxelise/bench_voxelise_winding [--runs 3] [--work /tmp/hexflesh-bench]
#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <fstream>

#include "BenchRunner.h"
#include "BenchScenes.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh::bench {
namespace {

namespace fs = std::filesystem;

/// A copy of `model` in `folder` with `inside: <test>` on every volume and every file path absolute.
fs::path withInsideTest(const fs::path& model, const std::string& test, const fs::path& folder) {
  YAML::Node root = YAML::LoadFile(model.string());
  const fs::path base = fs::absolute(model).parent_path();
  const auto absolute = [&](YAML::Node node) {
    if (fs::path(node.as<std::string>()).is_relative()) node = (base / node.as<std::string>()).string();
  };
  for (auto surface : root["surfaces"]) absolute(surface.second);
  for (auto volume : root["volumes"]) {
    volume["inside"] = test;
    if (volume["muscle"] && volume["muscle"]["nurbs"]) absolute(volume["muscle"]["nurbs"]);
  }
  fs::create_directories(folder);
  const fs::path out = folder / ("model-" + test + ".yaml");
  std::ofstream(out) << root;
  return out;
}

bool sameElements(const fs::path& a, const fs::path& b) {
  const VoxelModel x = readVoxelModel(a / "elements.h5"), y = readVoxelModel(b / "elements.h5");
  return x.voxels.index == y.voxels.index && x.voxels.insideSamples == y.voxels.insideSamples &&
         x.voxels.volumeWeights == y.voxels.volumeWeights && x.elements.voxel == y.elements.voxel;
}

int runBenchmark(int runs, const fs::path& work) {
  std::vector<BenchScene> scenes = {{"face-scale 0.5 mm n=4", writeFaceScene(work / "face")}};
  const fs::path forehead = fs::path(HEXFLESH_SOURCE_DIR) / "data/small/forehead/model.yaml";
  if (fs::exists(forehead)) scenes.push_back({"forehead 0.5 mm n=4", forehead});
  fmt::print("voxelise stage, inside by parity against winding numbers on every volume, median of {} runs, 2 threads; {}\n\n",
             runs, machineDescription());
  fmt::print("| scene | elements | parity s | winding s | winding / parity | build windings s | trace s (p / w) | same elements | target |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|\n");
  for (const BenchScene& scene : scenes) {
    const fs::path folder = work / "winding" / fs::path(scene.model).parent_path().filename();
    std::vector<RepeatedStageRuns> measured;
    for (const std::string test : {"parity", "winding"}) {
      const fs::path model = withInsideTest(scene.model, test, folder);
      const fs::path out = folder / ("out-" + test);
      const std::string command = fmt::format("{} --model {} --work {} --threads 2 --force", stageExecutable("voxelise"),
                                              model.string(), out.string());
      measured.emplace_back(command, out / "voxelise.report.json", runs);
    }
    const double parity = measured[0].wallSeconds(), winding = measured[1].wallSeconds();
    const bool same = sameElements(folder / "out-parity", folder / "out-winding");
    fmt::print("| {} | {} | {:.3f} | {:.3f} | {:.2f} | {:.3f} | {:.3f} / {:.3f} | {} | ≤ 3 × parity {} |\n", scene.name,
               measured[1].lastReport()["counts"]["elements"].get<long>(), parity, winding, winding / parity,
               measured[1].median("/seconds/build_windings"), measured[0].median("/seconds/trace"),
               measured[1].median("/seconds/trace"), same ? "yes" : "NO", winding <= 3 * parity ? "✓" : "✗");
  }
  return 0;
}

}  // namespace
}  // namespace hexflesh::bench

int main(int argc, char** argv) {
  hexflesh::bench::BenchOptions options;
  options.runs = 3;
  CLI::App app{"Benchmark of voxelise with winding numbers against parity on the face-scale scene and the forehead."};
  options.addTo(app);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_voxelise_winding",
                           [&] { return hexflesh::bench::runBenchmark(options.runs, options.work); });
}
