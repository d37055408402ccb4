// hexflesh-voxelise: closed surface meshes and model.yaml to a level-based voxel model (paper §4.1).
//
//   hexflesh-voxelise --model data/small/skin_block/model.yaml --work work/skin_block
//   hexflesh-voxelise --model model.yaml --work work --chunk 2/8 --threads 2
//
// Writes elements.h5, voxels.vdb and voxelise.report.json into the work folder (into
// <work>/chunk-K-of-N/ with --chunk); does nothing if they are up to date.
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "hexflesh/Version.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/stage/StageOptions.h"
#include "hexflesh/stage/StageRun.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"
#include "hexflesh/vdb/VoxelGridFile.h"

namespace hexflesh {
namespace {

/// The mesh report: per surface, its defects; per volume, its inside test and why.
nlohmann::json meshReport(const ModelDescription& model, const VoxeliseInputs& inputs) {
  nlohmann::json surfaces = nlohmann::json::array(), volumes = nlohmann::json::array();
  for (std::size_t s = 0; s < inputs.meshes.size(); ++s) {
    const MeshDefects& d = inputs.defects[s];
    surfaces.push_back({{"name", inputs.meshes[s].name},
                        {"file", inputs.meshes[s].file.string()},
                        {"triangles", d.triangles},
                        {"boundary_edges", d.topology.boundaryEdges},
                        {"holes", d.topology.holes},
                        {"non_manifold_edges", d.topology.nonManifoldEdges},
                        {"duplicate_triangles", d.duplicateTriangles},
                        {"degenerate_triangles", d.topology.degenerateTriangles},
                        {"self_intersecting_pairs", d.selfIntersectingPairs},
                        {"inconsistent_edges", d.topology.inconsistentEdges},
                        {"enclosed_volume", d.enclosedVolume},
                        {"clean", d.clean()},
                        {"inside", inputs.meshByWinding[s] ? "winding" : "parity"}});
  }
  for (std::size_t v = 0; v < inputs.volumes.size(); ++v)
    volumes.push_back({{"name", inputs.volumes[v].name},
                       {"asked", insideTestName(model.volumes[v].inside)},
                       {"inside", insideTestName(inputs.volumeInside[v])},
                       {"why", inputs.insideReason[v]}});
  return {{"surfaces", surfaces}, {"volumes", volumes}};
}

void logMeshReport(const VoxeliseInputs& inputs) {
  for (std::size_t s = 0; s < inputs.meshes.size(); ++s)
    logInfo("surface '{}' ({}): {}", inputs.meshes[s].name, inputs.meshes[s].file.string(),
            inputs.defects[s].describe());
  for (std::size_t v = 0; v < inputs.volumes.size(); ++v)
    logInfo("volume '{}': inside by {} ({})", inputs.volumes[v].name, insideTestName(inputs.volumeInside[v]),
            inputs.insideReason[v]);
}

/// --check-meshes: the mesh report alone, on the log and as JSON on standard output; writes nothing.
int checkMeshes(const StageOptions& options) {
  const ModelDescription model = loadModelDescription(options.model);
  const auto limit = options.limitThreads();
  const VoxeliseInputs inputs = loadVoxeliseInputs(model);
  logMeshReport(inputs);
  std::cout << meshReport(model, inputs).dump(2) << "\n";
  return 0;
}

int runVoxelise(const StageOptions& options) {
  StageRun run("voxelise", options);
  const ModelDescription model = loadModelDescription(options.model);
  std::vector<std::pair<std::filesystem::path, std::string>> meshHashes;
  if (run.skip(hashVoxeliseInputs(model, run.chunk(), &meshHashes))) return 0;
  const ChunkSpec& chunk = run.chunk();

  auto inputs = run.time("load_meshes", [&] { return std::make_unique<VoxeliseInputs>(loadVoxeliseInputs(model)); });
  std::size_t triangles = 0;
  for (const auto& mesh : inputs->meshes) triangles += mesh.triangles.size();

  std::vector<int> levels;
  for (const auto& volume : inputs->volumes) levels.push_back(volume.level);
  VoxeliseSetup setup;
  logMeshReport(*inputs);
  const nlohmann::json meshes = meshReport(model, *inputs);
  run.time("plan",
           [&] { setup = planVoxelise(inputs->meshPointers(), inputs->volumes, model.grid, chunk, options.limits); });
  auto windings =
      run.time("build_windings", [&] { return std::make_unique<SurfaceWindings>(buildSurfaceWindings(*inputs)); });
  setup.windings = windings.get();
  logInfo("grid {} x {} x {} voxels of {} x {} x {} mm, {}^3 samples each; {} surfaces, {} triangles{}",
          setup.frame.voxels[0], setup.frame.voxels[1], setup.frame.voxels[2], setup.frame.voxelSize[0],
          setup.frame.voxelSize[1], setup.frame.voxelSize[2], setup.frame.samplesPerAxis, inputs->meshes.size(),
          triangles, chunk.whole() ? "" : fmt::format("; chunk {}/{}", chunk.index, chunk.count));

  VoxeliseStatistics stats;
  const VoxelModel voxels = voxeliseVolumes(*inputs->scene, LevelRules(levels), setup, &stats);
  run.recordSeconds("trace", stats.traceSeconds);
  run.recordSeconds("number", stats.numberSeconds);
  const std::size_t surfaces = inputs->meshes.size();
  setup.windings = nullptr;
  windings.reset();
  inputs.reset();  // the ray scene and the meshes are done with: free them before the outputs are built

  writeVoxelModel(run.output("elements.h5"), voxels, run.provenance());
  writeVoxelGrids(run.output("voxels.vdb"), voxels, run.key());

  const double computeSeconds = stats.traceSeconds + stats.numberSeconds;
  nlohmann::json inputHashes = nlohmann::json::object();
  for (const auto& [file, hash] : meshHashes) inputHashes[file.string()] = hash;
  run.finish({{"grid",
               {{"origin", setup.frame.origin},
                {"voxel_size", setup.frame.voxelSize},
                {"voxels", setup.frame.voxels},
                {"samples_per_axis", setup.frame.samplesPerAxis},
                {"box_tiles", {voxels.box.lo, voxels.box.hi}},
                {"owned_tiles", {voxels.owned.lo, voxels.owned.hi}}}},
              {"counts",
               {{"surfaces", surfaces},
                {"triangles", triangles},
                {"volumes", voxels.volumeCount()},
                {"occupied_voxels", voxels.voxels.index.size()},
                {"elements", voxels.elements.voxel.size()},
                {"nodes", voxels.nodeIndex.size()},
                {"rays", stats.rays},
                {"crossings", stats.crossings},
                {"samples", stats.samples},
                {"inside_samples", stats.insideSamples}}},
              {"samples_per_second", computeSeconds > 0 ? stats.samples / computeSeconds : 0.0},
              {"meshes", meshes},
              {"inputs", inputHashes}});

  logInfo("{} elements, {} nodes ({} voxels with samples inside) in {:.3f} s; peak memory {:.0f} MB; wrote {}",
          voxels.elements.voxel.size(), voxels.nodeIndex.size(), voxels.voxels.index.size(), run.seconds(),
          peakResidentBytes() / 1e6, run.folder().string());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::StageOptions options;
  CLI::App app{
      "Voxelise surface meshes into a level-based, non-conforming hexahedral model (paper section 4.1): a sample is\n"
      "inside a volume by the parity of ray crossings where its surfaces are clean, by generalised winding numbers\n"
      "where they are open, overlapping or broken (model.yaml inside: auto | parity | winding).\n"
      "Writes elements.h5, voxels.vdb and voxelise.report.json into the work folder."};
  options.addTo(app);
  bool checkMeshes = false;
  app.add_flag("--check-meshes", checkMeshes,
               "only report each surface's defects and each volume's inside test (log and JSON on standard output), "
               "write nothing; exit 0 when every mesh can be used");
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-voxelise", [&] {
    return checkMeshes ? hexflesh::checkMeshes(options) : hexflesh::runVoxelise(options);
  });
}
