// hexflesh-layers: skin layers, the epidermis and per-element materials (paper §4.2, Figure 6).
//
//   hexflesh-layers --model data/small/skin_block/model.yaml --work work/skin_block
//
// Reads the voxelise stage's elements.h5 from the work folder (or <work>/chunk-K-of-N/ with --chunk)
// and writes materials.h5, skin.sdf.vdb and layers.report.json beside it; does nothing if they are
// up to date.
#include <CLI/CLI.hpp>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/layers/LayerMaterials.h"
#include "hexflesh/tables/MaterialsTable.h"
#include "hexflesh/inputs/LayersInputs.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"
#include "hexflesh/stage/StageCache.h"
#include "hexflesh/stage/StageOptions.h"
#include "hexflesh/stage/StageReport.h"
#include "hexflesh/Version.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/inputs/VoxeliseInputs.h"

namespace hexflesh {
namespace {

int runLayers(const StageOptions& options) {
  Stopwatch total;
  const ChunkSpec chunk = options.chunkSpec();
  const auto threadLimit = options.limitThreads();

  const ModelDescription description = loadModelDescription(options.model);
  const LayerMaterialSetup layers = makeLayerMaterialSetup(description);
  const LayersSpec& spec = *description.layers;
  const std::filesystem::path folder = options.folder();
  const std::string voxeliseKey = hashVoxeliseInputs(description, chunk);
  const std::filesystem::path outerFile = description.surface(spec.outerSurface).file;

  const StageCache cache(folder, "layers", hashLayersInputs(description, chunk));
  if (cache.skipRun(options.force)) return 0;

  Stopwatch readClock;
  const VoxelModel model = readCurrentVoxelModel(folder, voxeliseKey, VoxelTables::WithoutNodes);
  const double readSeconds = readClock.seconds();

  Stopwatch prepareClock;
  const VoxeliseInputs inputs = loadVoxeliseInputs(description);
  const RayScene scene(inputs.meshPointers());
  const VoxeliseSetup setup = planVoxelise(inputs.meshPointers(), inputs.volumes, description.grid, chunk);
  std::vector<int> levels;
  for (const auto& volume : inputs.volumes) levels.push_back(volume.level);
  const SurfaceMesh outer = loadSurfaceMesh(outerFile, spec.outerSurface);
  const double prepareSeconds = prepareClock.seconds();

  // The distance grid: voxels of the smallest element edge, centred on the element centres when the
  // elements are cubes; its band reaches past the deepest layer by 1.25 cell diagonals, so that every
  // sample shallower than the deepest layer interpolates values inside the band.
  Stopwatch distanceClock;
  const GridFrame& frame = setup.frame;
  const double spacing = std::min({frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]});
  const double band = layers.deepestLayerEnd() + 1.25 * std::sqrt(3.0) * spacing;
  const SkinDistance distance(outer, frame.origin, spacing, band);
  const double distanceSeconds = distanceClock.seconds();

  Stopwatch epidermisClock;
  const auto intersected = intersectedVoxels(outer, frame, setup.box);
  const double epidermisSeconds = epidermisClock.seconds();

  Stopwatch layerClock;
  LayerStatistics stats;
  const LayerMaterials materials =
      computeLayerMaterials(scene, LevelRules(levels), setup, model, layers, distance, intersected, &stats);
  const double layerSeconds = layerClock.seconds();

  nlohmann::json layerReport = nlohmann::json::array();
  for (std::size_t l = 0; l < layers.layers.size(); ++l) {
    const LayerBand& layer = layers.layers[l];
    layerReport.push_back({{"name", layer.name},
                           {"material", layers.materials[std::size_t(layer.material)].name},
                           {"start_depth_mm", layer.startDepth},
                           {"thickness_mm", layer.endDepth - layer.startDepth},
                           {"samples", stats.layerSamples[l]}});
    if (stats.layerSamples[l] == 0)
      logWarning("layer '{}' (from {} mm) holds no sample: it lies deeper than the tissue of volume '{}' (deepest "
                 "sample {:.3f} mm below '{}')",
                 layer.name, layer.startDepth, spec.volume, stats.deepestDepth, spec.outerSurface);
  }

  Stopwatch writeClock;
  std::filesystem::create_directories(folder);
  cache.invalidate();
  AtomicOutput output;
  const Provenance provenance{"layers", kVersion, cache.key(), chunk.whole() ? "" : options.chunk};
  writeLayerMaterials(output.add(folder / "materials.h5"), model, layers, materials, provenance);
  distance.write(output.add(folder / "skin.sdf.vdb"), cache.key());

  nlohmann::json report = {{"stage", "layers"},
                           {"program_version", kVersion},
                           {"input_hash", cache.key()},
                           {"chunk", chunk.whole() ? "" : options.chunk},
                           {"carrier_volume", spec.volume},
                           {"outer_surface", spec.outerSurface},
                           {"outer_triangles", outer.triangles.size()},
                           {"distance_grid", {{"spacing_mm", spacing}, {"band_mm", distance.bandWidth()},
                                              {"active_voxels", distance.grid().activeVoxelCount()}}},
                           {"layers", layerReport},
                           {"counts",
                            {{"elements", model.elements.voxel.size()},
                             {"carrier_samples", stats.carrierSamples},
                             {"depth_queries", stats.depthQueries},
                             {"uniform_voxels", stats.uniformVoxels},
                             {"deepest_depth_mm", stats.deepestDepth},
                             {"intersected_voxels", intersected.size()},
                             {"epidermis_type_1", stats.typeOne},
                             {"epidermis_type_2_voxels", stats.typeTwo},
                             {"epidermis_type_3", stats.typeThree}}},
                           {"seconds",
                            {{"read_elements", readSeconds},
                             {"prepare", prepareSeconds},
                             {"distance", distanceSeconds},
                             {"intersect", epidermisSeconds},
                             {"layers", layerSeconds}}},
                           {"threads", options.threads}};
  finishStageRun(output, cache, std::move(report), writeClock.seconds(), total.seconds(), {"materials.h5", "skin.sdf.vdb"});
  logInfo("{} elements ({} type 1, {} type 3 epidermis; {} type-2 voxels), {} depth queries in {:.3f} s; peak "
          "memory {:.0f} MB; wrote {}",
          model.elements.voxel.size(), stats.typeOne, stats.typeThree, stats.typeTwo, stats.depthQueries,
          total.seconds(), peakResidentBytes() / 1e6, folder.string());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::StageOptions options;
  CLI::App app{"Skin layers, the epidermis and per-element material weights and parameters (paper section 4.2).\n"
               "Reads elements.h5 of hexflesh-voxelise; writes materials.h5, skin.sdf.vdb and layers.report.json."};
  options.addTo(app);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-layers", [&] { return hexflesh::runLayers(options); });
}
