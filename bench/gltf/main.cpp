// The glTF file of a run's bound surfaces against its PC2 point cache, for the same frames: the size
// of each file and the time to write it (median of --runs). The frames are those of an earlier
// hexflesh-simulate run (its sim/ folder and model.h5), read back from the point cache.
//
//   hexflesh-bench-gltf --model work/skin_block/model.h5 --sim work/skin_block/sim
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "BenchRunner.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/AnimatedSurfaceGlb.h"
#include "hexflesh/solver/SimulationOutput.h"
#include "hexflesh/solver/SolverModel.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh {
namespace {

namespace fs = std::filesystem;

/// The point cache's bytes and its frames, points × 3 floats each.
struct PointCache {
  std::string bytes;
  std::vector<std::vector<std::array<float, 3>>> frames;
};

PointCache readPointCache(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  PointCache cache;
  cache.bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (cache.bytes.size() < 32) throw Error(fmt::format("{}: not a point cache", path.string()));
  std::int32_t points = 0, frames = 0;
  std::memcpy(&points, cache.bytes.data() + 16, 4);
  std::memcpy(&frames, cache.bytes.data() + 28, 4);
  if (cache.bytes.size() != 32 + std::size_t(points) * std::size_t(frames) * 12)
    throw Error(
        fmt::format("{}: {} bytes for {} frames of {} points", path.string(), cache.bytes.size(), frames, points));
  for (std::int32_t f = 0; f < frames; ++f) {
    auto& frame = cache.frames.emplace_back(std::size_t(points));
    std::memcpy(frame.data(), cache.bytes.data() + 32 + std::size_t(f) * std::size_t(points) * 12,
                std::size_t(points) * 12);
  }
  return cache;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

int run(const fs::path& modelPath, const fs::path& sim, int runs) {
  const solver::SolverModel model = solver::readModel(modelPath);
  const TableFile table(sim / "sim.h5", TableFile::Mode::Read);
  const std::vector<double> times = table.read<double>("frames/time");
  fmt::print("machine: {}\nmodel {}, {} elements; frames of {}\n", bench::machineDescription(), modelPath.string(),
             model.elementCount(), sim.string());
  fmt::print("{:<12} {:>9} {:>7} {:>12} {:>12} {:>10} {:>10}\n", "surface", "vertices", "frames", "PC2 MB", "glb MB",
             "PC2 ms", "glb ms");
  const fs::path scratch = fs::temp_directory_path() / "hexflesh-bench-gltf";
  fs::create_directories(scratch);
  for (const solver::BoundSurface& bound : model.boundSurfaces) {
    const PointCache cache = readPointCache(sim / "surfaces" / (bound.name + ".pc2"));
    if (cache.frames.size() != times.size())
      throw Error(fmt::format("{}: {} frames in the point cache, {} in sim.h5", sim.string(), cache.frames.size(),
                              times.size()));
    solver::AnimatedSurface surface;
    surface.name = bound.name;
    surface.triangles = bound.triangles;
    surface.frames = cache.frames;
    surface.frameTimes = times;
    const std::vector<solver::Vec4> none(model.nodeCount(), solver::Vec4{});
    for (const auto& p : solver::deformBoundSurface(model, bound, none))
      surface.rest.push_back({float(p[0]), float(p[1]), float(p[2])});

    std::vector<double> pc2Ms, glbMs;
    const fs::path pc2 = scratch / (bound.name + ".pc2"), glb = scratch / (bound.name + ".glb");
    for (int r = 0; r < runs; ++r) {
      // The point cache as hexflesh-simulate writes it: its bytes through stdio, closed.
      Stopwatch pc2Clock;
      std::FILE* file = std::fopen(pc2.c_str(), "wb");
      if (!file || std::fwrite(cache.bytes.data(), 1, cache.bytes.size(), file) != cache.bytes.size() ||
          std::fclose(file) != 0)
        throw Error(fmt::format("{}: write failed", pc2.string()));
      pc2Ms.push_back(1e3 * pc2Clock.seconds());
      Stopwatch glbClock;
      solver::writeAnimatedSurfaceGlb(glb, surface);
      glbMs.push_back(1e3 * glbClock.seconds());
    }
    fmt::print("{:<12} {:>9} {:>7} {:>12.3f} {:>12.3f} {:>10.1f} {:>10.1f}\n", bound.name, surface.rest.size(),
               times.size(), fs::file_size(pc2) / 1e6, fs::file_size(glb) / 1e6, median(pc2Ms), median(glbMs));
  }
  fs::remove_all(scratch);
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  CLI::App app{"The glTF files of a run's bound surfaces against their PC2 point caches: size and write time."};
  std::filesystem::path model, sim;
  int runs = 5;
  app.add_option("--model", model, "the run's model.h5")->required();
  app.add_option("--sim", sim, "the run's folder (sim.h5, surfaces/<name>.pc2)")->required();
  app.add_option("--runs", runs, "writes per file (median reported)")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-bench-gltf", [&] { return hexflesh::run(model, sim, runs); });
}
