// hexflesh-layers: skin layers, the epidermis and per-element materials (paper §4.2, Figure 6).
//
//   hexflesh-layers --model data/small/skin_block/model.yaml --work work/skin_block
//
// Reads the voxelise stage's elements.h5 from the work folder (or <work>/chunk-K-of-N/ with --chunk)
// and writes materials.h5, skin.sdf.vdb and layers.report.json beside it; does nothing if they are
// up to date.
#include <CLI/CLI.hpp>

#include <tbb/task_group.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "hexflesh/Version.h"
#include "hexflesh/inputs/LayersInputs.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/layers/LayerMaterials.h"
#include "hexflesh/stage/StageOptions.h"
#include "hexflesh/stage/StageRun.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/tables/MaterialsTable.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh {
namespace {

/// The distance voxels a chunk's depths interpolate: those whose cells meet its box (chunk and halo),
/// and a voxel more on every side; unbounded where the box reaches the edge of the grid, since the band
/// reaches past it there.
SkinDistance::Region chunkRegion(const VoxelModel& model, double spacing) {
  const GridFrame& frame = model.frame;
  const std::array<std::int32_t, 3> tiles = frame.tileCounts();
  SkinDistance::Region region = SkinDistance::Region::everywhere();
  for (int a = 0; a < 3; ++a) {
    const double low = frame.planeCoordinate(a, model.box.firstVoxel(a)) - frame.origin[std::size_t(a)];
    const double high = frame.planeCoordinate(a, model.box.endVoxel(a, frame)) - frame.origin[std::size_t(a)];
    if (model.box.lo[a] > 0) region.lo[std::size_t(a)] = std::int32_t(std::floor(low / spacing - 0.5)) - 2;
    if (model.box.hi[a] < tiles[std::size_t(a)])
      region.hi[std::size_t(a)] = std::int32_t(std::ceil(high / spacing - 0.5)) + 2;
  }
  return region;
}

int runLayers(const StageOptions& options) {
  StageRun run("layers", options);
  const ChunkSpec& chunk = run.chunk();
  const ModelDescription description = loadModelDescription(options.model);
  const LayerMaterialSetup layers = makeLayerMaterialSetup(description);
  const LayersSpec& spec = *description.layers;
  const std::string voxeliseKey = hashVoxeliseInputs(description, chunk);
  if (run.skip(hashLayersInputs(description, chunk))) return 0;

  const VoxelModel model = run.time(
      "read_elements", [&] { return readCurrentVoxelModel(run.folder(), voxeliseKey, VoxelTables::WithoutNodes); });

  const SurfaceMesh outer = run.time(
      "prepare", [&] { return loadSurfaceMesh(description.surface(spec.outerSurface).file, spec.outerSurface); });

  // The distance grid: voxels of the smallest element edge, centred on the element centres when the
  // elements are cubes; its band reaches past the deepest layer by 1.25 cell diagonals, so that every
  // sample shallower than the deepest layer interpolates values inside the band. It needs only the
  // outer surface and the grid, so it grows while the ray scene and the winding numbers are built.
  const GridFrame& frame = model.frame;
  const double spacing = std::min({frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]});
  const double band = layers.deepestLayerEnd() + 1.25 * std::sqrt(3.0) * spacing;
  std::optional<SkinDistance> distance;
  std::optional<VoxeliseInputs> inputs;
  std::optional<SurfaceWindings> windings;
  VoxeliseSetup setup;
  std::vector<std::array<std::int32_t, 3>> intersected;
  double distanceSeconds = 0, prepareSeconds = 0, intersectSeconds = 0;
  tbb::task_group overlapped;
  const SkinDistance::Region region = chunk.whole() ? SkinDistance::Region::everywhere() : chunkRegion(model, spacing);
  overlapped.run([&] {
    const Stopwatch clock;
    distance.emplace(outer, frame.origin, spacing, band, 0.0, region);
    distanceSeconds = clock.seconds();
  });
  overlapped.run_and_wait([&] {
    const Stopwatch clock;
    inputs.emplace(loadVoxeliseInputs(description, model));
    setup = planVoxelise(inputs->meshPointers(), inputs->volumes, description.grid, chunk, options.limits);
    windings.emplace(buildSurfaceWindings(*inputs));
    setup.windings = &*windings;
    prepareSeconds = clock.seconds();
    const Stopwatch intersectClock;
    intersected = intersectedVoxels(outer, setup.frame, setup.box);
    intersectSeconds = intersectClock.seconds();
  });
  overlapped.wait();
  run.recordSeconds("distance", distanceSeconds);
  run.recordSeconds("prepare", prepareSeconds);
  run.recordSeconds("intersect", intersectSeconds);
  std::vector<int> levels;
  for (const auto& volume : inputs->volumes) levels.push_back(volume.level);

  LayerStatistics stats;
  const LayerMaterials materials = run.time("layers", [&] {
    return computeLayerMaterials(*inputs->scene, LevelRules(levels), setup, model, layers, *distance, intersected,
                                 &stats);
  });

  nlohmann::json layerReport = nlohmann::json::array();
  for (std::size_t l = 0; l < layers.layers.size(); ++l) {
    const LayerBand& layer = layers.layers[l];
    layerReport.push_back({{"name", layer.name},
                           {"material", layers.materials[std::size_t(layer.material)].name},
                           {"start_depth_mm", layer.startDepth},
                           {"thickness_mm", layer.endDepth - layer.startDepth},
                           {"samples", stats.layerSamples[l]}});
    if (stats.layerSamples[l] == 0)
      logWarning(
          "layer '{}' (from {} mm) holds no sample: it lies deeper than the tissue of volume '{}' (deepest "
          "sample {:.3f} mm below '{}')",
          layer.name, layer.startDepth, spec.volume, stats.deepestDepth, spec.outerSurface);
  }

  writeLayerMaterials(run.output("materials.h5"), model, layers, materials, run.provenance());
  distance->write(run.output("skin.sdf.vdb"), run.key());

  run.finish({{"carrier_volume", spec.volume},
              {"outer_surface", spec.outerSurface},
              {"outer_triangles", outer.triangles.size()},
              {"distance_grid",
               {{"spacing_mm", spacing},
                {"band_mm", distance->bandWidth()},
                {"active_voxels", distance->grid().activeVoxelCount()}}},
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
                {"epidermis_type_3", stats.typeThree}}}});
  logInfo(
      "{} elements ({} type 1, {} type 3 epidermis; {} type-2 voxels), {} depth queries in {:.3f} s; peak "
      "memory {:.0f} MB; wrote {}",
      model.elements.voxel.size(), stats.typeOne, stats.typeThree, stats.typeTwo, stats.depthQueries, run.seconds(),
      peakResidentBytes() / 1e6, run.folder().string());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::StageOptions options;
  CLI::App app{
      "Skin layers, the epidermis and per-element material weights and parameters (paper section 4.2).\n"
      "Reads elements.h5 of hexflesh-voxelise; writes materials.h5, skin.sdf.vdb and layers.report.json."};
  options.addTo(app);
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-layers", [&] { return hexflesh::runLayers(options); });
}
