// hexflesh-voxelise: closed surface meshes and model.yaml to a level-based voxel model (paper §4.1).
//
//   hexflesh-voxelise --model data/small/skin_block/model.yaml --work work/skin_block
//   hexflesh-voxelise --model model.yaml --work work --chunk 2/8 --threads 2
//
// Writes elements.h5, voxels.vdb and voxelise.report.json into the work folder (into
// <work>/chunk-K-of-N/ with --chunk); does nothing if they are up to date.
#include <fstream>
#include <nlohmann/json.hpp>

#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"
#include "hexflesh/stage/StageCache.h"
#include "hexflesh/stage/StageOptions.h"
#include "hexflesh/stage/StageReport.h"
#include "hexflesh/Version.h"
#include "hexflesh/vdb/VoxelGridFile.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/inputs/VoxeliseInputs.h"

namespace hexflesh {
namespace {

int runVoxelise(const StageOptions& options) {
  Stopwatch total;
  const ChunkSpec chunk = options.chunkSpec();
  const auto threadLimit = options.limitThreads();
  const ModelDescription model = loadModelDescription(options.model);
  const std::filesystem::path folder = options.folder();
  std::vector<std::pair<std::filesystem::path, std::string>> meshHashes;
  const std::string key = hashVoxeliseInputs(model, chunk, &meshHashes);
  const StageCache cache(folder, "voxelise", key);
  if (cache.skipRun(options.force)) return 0;

  Stopwatch loadClock;
  auto inputs = std::make_unique<VoxeliseInputs>(loadVoxeliseInputs(model));
  std::size_t triangles = 0;
  std::vector<std::filesystem::path> meshFiles;
  for (const auto& mesh : inputs->meshes) {
    triangles += mesh.triangles.size();
    meshFiles.push_back(mesh.file);
  }
  const double loadSeconds = loadClock.seconds();

  Stopwatch sceneClock;
  auto scene = std::make_unique<RayScene>(inputs->meshPointers());
  const VoxeliseSetup setup = planVoxelise(inputs->meshPointers(), inputs->volumes, model.grid, chunk);
  std::vector<int> levels;
  for (const auto& volume : inputs->volumes) levels.push_back(volume.level);
  const double sceneSeconds = sceneClock.seconds();
  logInfo("grid {} x {} x {} voxels of {} x {} x {} mm, {}^3 samples each; {} surfaces, {} triangles{}",
          setup.frame.voxels[0], setup.frame.voxels[1], setup.frame.voxels[2], setup.frame.voxelSize[0],
          setup.frame.voxelSize[1], setup.frame.voxelSize[2], setup.frame.samplesPerAxis, meshFiles.size(),
          triangles, chunk.whole() ? "" : fmt::format("; chunk {}/{}", chunk.index, chunk.count));

  VoxeliseStatistics stats;
  const VoxelModel voxels = voxeliseVolumes(*scene, LevelRules(levels), setup, &stats);
  scene.reset();  // the ray scene and the meshes are done with: free them before the outputs are built
  inputs.reset();

  Stopwatch writeClock;
  std::filesystem::create_directories(folder);
  cache.invalidate();
  AtomicOutput output;
  const Provenance provenance{"voxelise", kVersion, key, chunk.whole() ? "" : options.chunk};
  writeVoxelModel(output.add(folder / "elements.h5"), voxels, provenance);
  writeVoxelGrids(output.add(folder / "voxels.vdb"), voxels, key);
  const double writeSeconds = writeClock.seconds();

  const double computeSeconds = stats.traceSeconds + stats.numberSeconds;
  nlohmann::json report = {
      {"stage", "voxelise"},
      {"program_version", kVersion},
      {"input_hash", key},
      {"chunk", chunk.whole() ? "" : options.chunk},
      {"grid",
       {{"origin", setup.frame.origin},
        {"voxel_size", setup.frame.voxelSize},
        {"voxels", setup.frame.voxels},
        {"samples_per_axis", setup.frame.samplesPerAxis},
        {"box_tiles", {voxels.box.lo, voxels.box.hi}},
        {"owned_tiles", {voxels.owned.lo, voxels.owned.hi}}}},
      {"counts",
       {{"surfaces", meshFiles.size()},
        {"triangles", triangles},
        {"volumes", voxels.volumeCount()},
        {"occupied_voxels", voxels.voxels.index.size()},
        {"elements", voxels.elements.voxel.size()},
        {"nodes", voxels.nodeIndex.size()},
        {"rays", stats.rays},
        {"crossings", stats.crossings},
        {"samples", stats.samples},
        {"inside_samples", stats.insideSamples}}},
      {"seconds",
       {{"load_meshes", loadSeconds},
        {"build_scene", sceneSeconds},
        {"trace", stats.traceSeconds},
        {"number", stats.numberSeconds},
        {"write", writeSeconds},
        {"total", total.seconds()}}},
      {"samples_per_second", computeSeconds > 0 ? stats.samples / computeSeconds : 0.0},
      {"peak_rss_bytes", peakResidentBytes()},
      {"threads", options.threads},
      {"inputs", nlohmann::json::object()}};
  for (const auto& [file, hash] : meshHashes) report["inputs"][file.string()] = hash;
  writeStageReport(output, folder / "voxelise.report.json", report);
  output.commit();
  cache.record({"elements.h5", "voxels.vdb", "voxelise.report.json"});

  logInfo("{} elements, {} nodes ({} voxels with samples inside) in {:.3f} s; peak memory {:.0f} MB; wrote {}",
          voxels.elements.voxel.size(), voxels.nodeIndex.size(), voxels.voxels.index.size(), total.seconds(),
          peakResidentBytes() / 1e6, folder.string());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::StageOptions options;
  CLI::App app{"Voxelise closed surface meshes into a level-based, non-conforming hexahedral model (paper section 4.1).\n"
               "Writes elements.h5, voxels.vdb and voxelise.report.json into the work folder."};
  options.addTo(app);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-voxelise", [&] { return hexflesh::runVoxelise(options); });
}
