// hexflesh-bind: binds the visual surfaces to the hex mesh (paper §4.5, equation 6).
//
//   hexflesh-bind --model data/small/skin_block/model.yaml --work work/skin_block
//
// Reads the voxelise stage's elements.h5 from the work folder and the surfaces of `visual_surfaces:`
// (default the layers' outer surface), and writes binding.h5 and bind.report.json beside it; does
// nothing if they are up to date. Binding works on the whole model: chunks are merged before it.
#include <CLI/CLI.hpp>

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <optional>

#include "hexflesh/Version.h"
#include "hexflesh/bind/BindSurface.h"
#include "hexflesh/bind/BlendSurface.h"
#include "hexflesh/bind/NearestElement.h"
#include "hexflesh/inputs/BindInputs.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/stage/StageOptions.h"
#include "hexflesh/stage/StageRun.h"
#include "hexflesh/tables/BindingTable.h"
#include "hexflesh/tables/ElementsTable.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"
#include "hexflesh/voxel/TileNumbering.h"

namespace hexflesh {
namespace {

struct BindStageOptions : StageOptions {
  int chunks = 0;  ///< --chunks N: the elements from the N chunks' elements.h5
};

/// The whole model's element grid indices (#E × 3, flat, in element order) from the chunks' elements.h5,
/// each row placed by its global id (TileNumbering), as the voxelise merge would order them.
std::vector<std::int32_t> chunksElementIndex(const ModelDescription& description, const std::filesystem::path& work,
                                             int chunks, GridFrame& frame) {
  std::vector<TileCounts> counts;
  std::vector<std::vector<std::int32_t>> indices;
  for (int k = 0; k < chunks; ++k) {
    const ChunkSpec chunk{k, chunks};
    const std::filesystem::path folder = work / chunk.name();
    try {
      const std::string key = hashVoxeliseInputs(description, chunk);
      counts.push_back(readCurrentTileCounts(folder, key, frame));
      indices.push_back(readCurrentElementIndex(folder, key, frame));
    } catch (const Error& error) {
      throw Error(fmt::format("chunk {}/{}: {} (run hexflesh-voxelise --chunk {}/{} first)", k, chunks, error.what(), k,
                              chunks));
    }
  }
  const TileNumbering numbering(frame, counts);
  std::vector<std::int32_t> whole(std::size_t(numbering.elementCount()) * 3, 0);
  for (int k = 0; k < chunks; ++k) {
    const std::vector<std::int32_t> ids =
        numbering.elementIds(indices[std::size_t(k)], counts[std::size_t(k)].elementTiles);
    for (std::size_t e = 0; e < ids.size(); ++e)
      if (ids[e] >= 0) std::copy_n(&indices[std::size_t(k)][3 * e], 3, &whole[3 * std::size_t(ids[e])]);
  }
  return whole;
}

int runBind(const BindStageOptions& options) {
  if (!options.chunk.empty())
    throw Error(
        fmt::format("--chunk {}: hexflesh-bind binds to the whole model; give --chunks N to read the chunks' "
                    "elements, or merge them first",
                    options.chunk));
  if (options.chunks < 0 || options.chunks == 1)
    throw Error(fmt::format("--chunks must be at least 2 (the chunk count), not {}", options.chunks));
  StageRun run("bind", options);
  const ModelDescription description = loadModelDescription(options.model);
  if (run.skip(hashBindInputs(description))) return 0;
  const std::filesystem::path& folder = run.folder();

  // The elements and the surfaces are independent inputs, so they are read side by side.
  GridFrame frame;
  std::optional<NearestElement> nearest;
  std::vector<SurfaceMesh> meshes;
  double readSeconds = 0, indexSeconds = 0, loadSeconds = 0;
  Stopwatch inputClock;
  tbb::parallel_invoke(
      [&] {
        Stopwatch readClock;
        // Chunked, the chunks' own tables give the elements: bind need not wait for the voxelise merge.
        const std::vector<std::int32_t> index =
            options.chunks > 1 ? chunksElementIndex(description, folder, options.chunks, frame)
                               : readCurrentElementIndex(folder, hashVoxeliseInputs(description, ChunkSpec{}), frame);
        readSeconds = readClock.seconds();
        Stopwatch indexClock;
        nearest.emplace(frame, index);
        indexSeconds = indexClock.seconds();
      },
      [&] {
        Stopwatch loadClock;
        meshes = loadVisualSurfaces(description);
        loadSeconds = loadClock.seconds();
      });
  run.recordSeconds("read_elements", readSeconds);
  run.recordSeconds("index", indexSeconds);
  run.recordSeconds("load_surfaces", loadSeconds);
  run.recordSeconds("inputs", inputClock.seconds());
  if (nearest->elementCount() == 0)
    throw Error(fmt::format("{}: has no elements to bind the visual surfaces to", (folder / "elements.h5").string()));

  const Stopwatch bindClock;
  Binding binding{frame, {}};
  nlohmann::json surfaceReport = nlohmann::json::array();
  for (SurfaceMesh& mesh : meshes) {
    binding.surfaces.push_back(bindSurface(*nearest, std::move(mesh)));
    BoundSurface& bound = binding.surfaces.back();
    if (description.binding == BindingMode::Blended) bound.blend = blendSurface(*nearest, bound.mesh);
    const BindStatistics stats = bindStatistics(bound);
    surfaceReport.push_back({{"name", bound.mesh.name},
                             {"file", bound.mesh.file.string()},
                             {"vertices", stats.vertices},
                             {"triangles", bound.mesh.triangles.size()},
                             {"extrapolated_vertices", stats.extrapolated},
                             {"largest_weight_excursion", stats.largestExcursion}});
    if (!bound.blend.empty()) surfaceReport.back()["blended_vertices"] = blendedVertexCount(bound.blend);
  }
  run.recordSeconds("bind", bindClock.seconds());

  writeBinding(run.output("binding.h5"), binding, run.provenance());
  const char* mode = description.binding == BindingMode::Blended ? "blended" : "element";
  run.finish({{"elements", nearest->elementCount()}, {"binding", mode}, {"surfaces", surfaceReport}});
  for (const auto& surface : surfaceReport) {
    logInfo("surface '{}': {} vertices bound, {} outside the model (largest weight excursion {:.3g})",
            surface["name"].get<std::string>(), surface["vertices"].get<long>(),
            surface["extrapolated_vertices"].get<long>(), surface["largest_weight_excursion"].get<double>());
    if (surface.contains("blended_vertices"))
      logInfo("surface '{}': {} vertices blended over the elements round them, {} follow their nearest element alone",
              surface["name"].get<std::string>(), surface["blended_vertices"].get<long>(),
              surface["vertices"].get<long>() - surface["blended_vertices"].get<long>());
  }
  logInfo("{} elements; {:.3f} s; peak memory {:.0f} MB; wrote {}", nearest->elementCount(), run.seconds(),
          peakResidentBytes() / 1e6, (folder / "binding.h5").string());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::BindStageOptions options;
  CLI::App app{
      "Binds the vertices of the visual surfaces to the hex mesh (paper section 4.5, equation 6).\n"
      "Reads elements.h5 of hexflesh-voxelise (with --chunks N, the N chunks' own); writes binding.h5\n"
      "and bind.report.json. Works on the whole model: --chunk is refused."};
  options.addTo(app);
  app.add_option("--chunks", options.chunks,
                 "read the elements from the N chunks' elements.h5 (chunk-K-of-N/) rather than the merged one");
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-bind", [&] { return hexflesh::runBind(options); });
}
