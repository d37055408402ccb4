// bench_write_scene: writes one of the benchmark scenes (bench/scenes/BenchScenes.h) as meshes and a
// model.yaml into a folder, for benchmarks that run the whole pipeline on it (bench_pipeline.sh).
//
//   ./build/bench/pipeline/bench_write_scene --scene face --output /tmp/face
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "BenchScenes.h"
#include "hexflesh/util/RunMain.h"

int main(int argc, char** argv) {
  CLI::App app{"Writes a benchmark scene (meshes and model.yaml) into a folder and prints the model.yaml path"};
  std::string scene;
  std::filesystem::path output;
  app.add_option("--scene", scene, "face (the face-scale scene) or armadillo")
      ->required()
      ->check(CLI::IsMember({"face", "armadillo"}));
  app.add_option("--output", output, "folder to write into")->required();
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("bench_write_scene", [&] {
    const auto model =
        scene == "face" ? hexflesh::bench::writeFaceScene(output) : hexflesh::bench::writeArmadilloScene(output);
    fmt::print("{}\n", model.string());
    return 0;
  });
}
