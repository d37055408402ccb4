// hexflesh-assemble: the simulation model from the stage tables, and its exports (docs/assemble.md).
//
//   hexflesh-assemble --model data/small/skin_block/model.yaml --work work/skin_block
//
// Reads elements.h5, materials.h5, fibres.h5, boundary.h5 (+ <surface>.sdf.vdb) and binding.h5 from
// the work folder, each checked against the stage key recomputed from model.yaml, and writes model.h5
// (docs/solver.md), model.xdmf, model.inp, assemble.report.json, summary.json and summary.md beside
// them; prints the summary (the paper's Table 2). Does nothing if the outputs are up to date.
#include <malloc.h>
#include <tbb/task_group.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "hexflesh/Version.h"
#include "hexflesh/assemble/AssembleModel.h"
#include "hexflesh/assemble/JoinModelParts.h"
#include "hexflesh/assemble/ModelInp.h"
#include "hexflesh/assemble/ModelPart.h"
#include "hexflesh/assemble/ModelXdmf.h"
#include "hexflesh/inputs/BoundaryInputs.h"
#include "hexflesh/inputs/VoxeliseInputs.h"
#include "hexflesh/solver/SolverData.h"
#include "hexflesh/stage/StageCache.h"
#include "hexflesh/stage/StageOptions.h"
#include "hexflesh/stage/StageRun.h"
#include "hexflesh/stage/StageSummary.h"
#include "hexflesh/tables/BoundaryTable.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Hash.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"
#include "hexflesh/util/WriteFailure.h"

namespace hexflesh {
namespace {

struct AssembleStageOptions : StageOptions {
  AssembleOptions assemble;
  int join = 0;            ///< --join N: join the N chunks' model parts
  bool exportInp = false;  ///< --export-inp: model.inp from model.h5
};

nlohmann::json parameters(const AssembleOptions& options) {
  return {{"fibres_tolerance_mm", options.fibresTolerance},
          {"sliding_margin_voxels", options.slidingMargin},
          {"gravity_mm_per_ms2", options.gravity}};
}

/// The key of model.h5: the same whether it is assembled whole or joined from chunks, since both hold
/// the same data.
std::string assembleKey(const StageKeys& keys, const nlohmann::json& params) {
  Hasher hasher;
  hasher.text("assemble").text(kVersion).text(params.dump());
  for (const std::string* key : {&keys.voxelise, &keys.layers, &keys.fibres, &keys.boundary, &keys.bind})
    hasher.text(*key);
  return hasher.hex();
}

/// The key of chunk K's model part: its chunk's stage keys; the other chunks' tables it reads (their
/// tile and sliding-node counts) are made from the same inputs.
std::string partKey(const StageKeys& chunkKeys, const nlohmann::json& params) {
  Hasher hasher;
  hasher.text("assemble part").text(kVersion).text(params.dump());
  for (const std::string* key : {&chunkKeys.voxelise, &chunkKeys.layers, &chunkKeys.fibres, &chunkKeys.boundary})
    hasher.text(*key);
  return hasher.hex();
}

std::vector<std::string> assembledStages(const ModelDescription& description, const StageKeys& keys) {
  std::vector<std::string> stages = {"voxelise"};
  if (!keys.layers.empty()) stages.push_back("layers");
  if (!keys.fibres.empty()) stages.push_back("fibres");
  if (description.boundary) stages.push_back("boundary");
  stages.push_back("bind");
  stages.push_back("assemble");
  return stages;
}

/// What the report and the summary say of a model.
struct ModelCounts {
  GridFrame frame;
  std::int64_t nodes = 0, elements = 0, materials = 0, muscles = 0, fibres = 0, fibresWithoutDirection = 0;
  std::int64_t rigidNodes = 0, slidingNodes = 0, slidingSurfaces = 0, boundSurfaces = 0, boundVertices = 0;
  double criticalStep = 0;  ///< ms, solver::estimateCriticalTimeStep
};

ModelCounts countsOf(const AssembledModel& model) {
  const solver::SolverModel& s = model.solver;
  ModelCounts counts;
  counts.frame = s.frame;
  counts.nodes = std::int64_t(s.nodeCount());
  counts.elements = std::int64_t(s.elementCount());
  counts.materials = std::int64_t(model.materialNames.size());
  counts.muscles = std::int64_t(s.muscles.size());
  counts.fibres = std::int64_t(s.fibres.size());
  counts.fibresWithoutDirection = model.fibresWithoutDirection;
  for (const auto kind : s.nodeKind) {
    counts.rigidNodes += kind == solver::NodeKindCode::Rigid;
    counts.slidingNodes += kind == solver::NodeKindCode::Sliding;
  }
  counts.slidingSurfaces = std::int64_t(s.slidingSurfaces.size());
  counts.boundSurfaces = std::int64_t(s.boundSurfaces.size());
  for (const auto& surface : s.boundSurfaces) counts.boundVertices += std::int64_t(surface.element.size());
  counts.criticalStep = solver::estimateCriticalTimeStep(s).criticalStep;
  return counts;
}

/// Ends a whole or a joined run: the report with `fields`, the stage keys, the parameters and the
/// counts, and the summary (Table 2).
void finishModel(StageRun& run, const ModelDescription& description, const StageKeys& keys,
                 const nlohmann::json& params, const ModelCounts& counts, nlohmann::json fields) {
  fields["stage_keys"] = {{"voxelise", keys.voxelise},
                          {"layers", keys.layers},
                          {"fibres", keys.fibres},
                          {"boundary", keys.boundary},
                          {"bind", keys.bind}};
  fields["parameters"] = params;
  nlohmann::json& c = fields["counts"];
  c["nodes"] = counts.nodes;
  c["elements"] = counts.elements;
  c["materials"] = counts.materials;
  c["muscles"] = counts.muscles;
  c["fibres"] = counts.fibres;
  c["fibres_without_direction"] = counts.fibresWithoutDirection;
  c["rigid_nodes"] = counts.rigidNodes;
  c["sliding_nodes"] = counts.slidingNodes;
  c["sliding_surfaces"] = counts.slidingSurfaces;
  c["bound_surfaces"] = counts.boundSurfaces;
  c["bound_vertices"] = counts.boundVertices;
  fields["critical_time_step_ms"] = counts.criticalStep;

  const std::filesystem::path& folder = run.folder();
  const ModelFigures figures{std::filesystem::absolute(folder).lexically_normal().filename().string(),
                             counts.nodes,
                             counts.elements,
                             counts.frame.voxelSize,
                             counts.frame.samplesPerAxis,
                             counts.criticalStep};
  // The summary's assemble row is this run's report itself.
  std::string table;
  run.finish(std::move(fields), [&](const nlohmann::json& report) {
    const nlohmann::json summary = summariseStages(folder, assembledStages(description, keys), figures, report);
    table = summaryMarkdown(summary);
    writeTextFile(run.output("summary.json"), summary.dump(2) + "\n");
    writeTextFile(run.output("summary.md"), table);
  });
  logInfo(
      "{} nodes ({} rigid, {} sliding), {} elements, {} fibres, {} bound vertices in {:.3f} s; peak memory {:.0f} MB; "
      "wrote {}",
      counts.nodes, counts.rigidNodes, counts.slidingNodes, counts.elements, counts.fibres, counts.boundVertices,
      run.seconds(), peakResidentBytes() / 1e6, folder.string());
  fmt::print("{}", table);
}

/// model.inp's heading: the model description and model.h5's key.
std::string inpHeading(const ModelDescription& description, const std::string& modelKey) {
  return fmt::format("hexflesh model {}, input hash {}", description.file.filename().string(), modelKey);
}

int runWhole(const AssembleStageOptions& options) {
  StageRun run("assemble", options);
  const ModelDescription description = loadModelDescription(options.model);
  const nlohmann::json params = parameters(options.assemble);
  const StageKeys keys = currentStageKeys(description, options.assemble);
  if (run.skip(assembleKey(keys, params))) return 0;
  const std::filesystem::path& folder = run.folder();

  AssembledModel model = run.time("read", [&] { return assembleModel(description, folder, options.assemble, keys); });
  model.solver.inputHash = run.key();
  const std::filesystem::path h5 = run.output("model.h5"), inp = run.output("model.inp");
  // model.h5 (HDF5, one thread, mostly deflate) and model.inp (text, formatted in parallel blocks) go
  // to disk side by side.
  InpStatistics inpStats;
  double h5Seconds = 0, inpSeconds = 0;
  tbb::task_group writers;
  writers.run([&] {
    Stopwatch clock;
    writeAssembledModel(h5, model, run.provenance(), params.dump());
    h5Seconds = clock.seconds();
  });
  {
    Stopwatch clock;
    inpStats = writeModelInp(inp, model, options.assemble.gravity, inpHeading(description, run.key()));
    inpSeconds = clock.seconds();
  }
  writers.wait();
  run.recordSeconds("write_h5", h5Seconds);
  run.recordSeconds("write_inp", inpSeconds);
  writeModelXdmf(run.output("model.xdmf"), "model.h5", model);
  finishModel(run, description, keys, params, countsOf(model),
              {{"counts", {{"inp_materials", inpStats.materials}}}, {"inp_bytes", inpStats.bytes}});
  return 0;
}

/// The folder of chunk k of n in the work folder.
std::filesystem::path chunkFolder(const AssembleStageOptions& options, int k, int n) {
  return std::filesystem::path(options.work) / ChunkSpec{k, n}.name();
}

/// Which restricting surfaces hold sliding nodes in any of the n chunks (slidingSurfaceIndices).
std::vector<std::int32_t> chunksSlidingSurfaces(const AssembleStageOptions& options,
                                                const ModelDescription& description, int n) {
  if (!description.boundary) return {};
  std::vector<std::int64_t> total(description.boundary->restrictions.size(), 0);
  for (int k = 0; k < n; ++k) {
    const auto counts = readCurrentSlidingNodeCounts(chunkFolder(options, k, n),
                                                     hashBoundaryInputs(description, ChunkSpec{k, n}), total.size());
    for (std::size_t r = 0; r < total.size(); ++r) total[r] += counts[r];
  }
  return slidingSurfaceIndices(total);
}

int runPart(const AssembleStageOptions& options) {
  StageRun run("assemble", options);
  const ChunkSpec chunk = run.chunk();
  const ModelDescription description = loadModelDescription(options.model);
  const nlohmann::json params = parameters(options.assemble);
  const StageKeys keys = currentStageKeys(description, options.assemble, chunk);
  if (run.skip(partKey(keys, params))) return 0;
  const std::filesystem::path& folder = run.folder();

  const VoxelModel voxels = run.time(
      "read_elements", [&] { return readCurrentVoxelModel(folder, keys.voxelise, assembledVoxelTables(description)); });
  const TileNumbering numbering = run.time("number", [&] {
    std::vector<TileCounts> counts;
    GridFrame frame;
    for (int k = 0; k < chunk.count; ++k) {
      try {
        counts.push_back(readCurrentTileCounts(chunkFolder(options, k, chunk.count),
                                               hashVoxeliseInputs(description, ChunkSpec{k, chunk.count}), frame));
      } catch (const Error& error) {
        throw Error(fmt::format("chunk {}/{}: {} (run hexflesh-voxelise --chunk {}/{} first)", k, chunk.count,
                                error.what(), k, chunk.count));
      }
    }
    return TileNumbering(voxels.frame, counts);
  });
  const std::vector<std::int32_t> sliding = chunksSlidingSurfaces(options, description, chunk.count);
  const AssembledModel model = run.time(
      "read", [&] { return assembleChunkModel(description, folder, options.assemble, keys, voxels, sliding); });
  const ModelPart part = run.time("extract", [&] { return extractModelPart(model, voxels, numbering); });
  run.time("write_part", [&] {
    writeModelPart(run.output(kModelPartFile), part, run.provenance(), params.dump());
    return 0;
  });
  run.finish({{"parameters", params},
              {"counts",
               {{"part_elements", part.rows.solver.elementCount()},
                {"part_nodes", part.rows.solver.nodeCount()},
                {"part_fibres", part.rows.solver.fibres.size()},
                {"element_runs", part.elementRuns.size()},
                {"node_runs", part.nodeRuns.size()},
                {"model_elements", part.modelElements},
                {"model_nodes", part.modelNodes}}}});
  logInfo("chunk {}: {} of the model's {} elements and {} of its {} nodes in {} + {} runs, in {:.3f} s; wrote {}",
          options.chunk, part.rows.solver.elementCount(), part.modelElements, part.rows.solver.nodeCount(),
          part.modelNodes, part.elementRuns.size(), part.nodeRuns.size(), run.seconds(),
          (folder / kModelPartFile).string());
  return 0;
}

int runJoin(const AssembleStageOptions& options) {
  const int n = options.join;
  if (n < 2) throw Error(fmt::format("--join must be at least 2 (the chunk count), not {}", n));
  StageRun run("assemble", options);
  const ModelDescription description = loadModelDescription(options.model);
  const nlohmann::json params = parameters(options.assemble);
  const StageKeys keys = currentStageKeys(description, options.assemble);
  if (run.skip(assembleKey(keys, params))) return 0;
  const std::filesystem::path& folder = run.folder();

  std::vector<std::string> parts;
  for (int k = 0; k < n; ++k) {
    const ChunkSpec chunk{k, n};
    const std::filesystem::path chunkDir = chunkFolder(options, k, n);
    const StageKeys chunkKeys = currentStageKeys(description, options.assemble, chunk);
    std::string changed;
    if (!StageCache(chunkDir, "assemble", partKey(chunkKeys, params)).upToDate(&changed))
      throw Error(fmt::format("chunk {}/{} ({}): {}; run hexflesh-assemble --chunk {}/{} first", k, n,
                              chunkDir.string(), changed.empty() ? "no model part of these inputs" : changed, k, n));
    if (description.boundary && !StageCache(chunkDir, "boundary", chunkKeys.boundary).upToDate(&changed))
      throw Error(
          fmt::format("chunk {}/{} ({}): no current run of hexflesh-boundary{}; run hexflesh-boundary "
                      "--chunk {}/{} again",
                      k, n, chunkDir.string(), changed.empty() ? "" : " (" + changed + ")", k, n));
    parts.push_back((std::filesystem::path(chunk.name()) / kModelPartFile).string());
  }

  JoinedModelGlobals globals;
  globals.keys = keys;
  globals.inputHash = run.key();
  globals.provenance = run.provenance();
  globals.parametersJson = params.dump();
  std::vector<ModelPartIndex> indices;
  XdmfModel xdmf;
  run.time("read_globals", [&] {
    GridFrame frame;
    readCurrentTileCounts(chunkFolder(options, 0, n), hashVoxeliseInputs(description, ChunkSpec{0, n}), frame);
    globals.frame = frame;
    for (const std::string& part : parts)
      indices.push_back(readModelPartIndex(TableFile(folder / part, TableFile::Mode::Read)));
    const std::vector<std::int32_t> sliding = chunksSlidingSurfaces(options, description, n);
    std::vector<std::string> names;
    for (std::size_t r = 0; r < sliding.size(); ++r)
      if (sliding[r] >= 0) names.push_back(description.boundary->restrictions[r].surface);
    const std::vector<PointBounds> bounds = joinedSlidingBounds(indices, parts, names);
    const double edge = std::min({frame.voxelSize[0], frame.voxelSize[1], frame.voxelSize[2]});
    for (std::size_t s = 0; s < names.size(); ++s) {
      std::vector<std::filesystem::path> files;
      std::vector<std::string> labels;
      for (int k = 0; k < n; ++k) {
        files.push_back(chunkFolder(options, k, n) / (names[s] + ".sdf.vdb"));
        labels.push_back(fmt::format("chunk {}/{} of stage boundary ({})", k, n, chunkFolder(options, k, n).string()));
      }
      globals.slidingSurfaces.push_back(
          mergedSlidingField(files, labels, keys.boundary, names[s], bounds[s], options.assemble.slidingMargin * edge));
    }
    globals.boundSurfaces =
        readBoundSurfaces(description, folder, keys.bind, frame, std::size_t(indices.front().modelElements));
    const TableFile first(folder / parts.front(), TableFile::Mode::Read);
    xdmf.frame = frame;
    xdmf.elements = std::uint64_t(indices.front().modelElements);
    xdmf.nodes = std::uint64_t(indices.front().modelNodes);
    xdmf.materialNames = first.readStrings("display/materials/names");
    xdmf.layerNames = first.readStrings("display/layers/names");
    xdmf.layerMaterial = first.read<std::int32_t>("display/layers/material");
    xdmf.muscles = first.exists("muscles/names") ? first.readStrings("muscles/names").size() : 0;
    return 0;
  });
  const JoinedModelCounts joined =
      run.time("write_h5", [&] { return writeJoinedModel(run.output("model.h5"), folder, parts, globals); });
  writeModelXdmf(run.output("model.xdmf"), "model.h5", xdmf);

  // The model's figures from the parts' own: no row is read again.
  ModelCounts counts;
  counts.frame = globals.frame;
  counts.nodes = joined.nodes;
  counts.elements = joined.elements;
  counts.materials = std::int64_t(xdmf.materialNames.size());
  counts.muscles = std::int64_t(xdmf.muscles);
  counts.fibres = joined.fibres;
  counts.fibresWithoutDirection = joined.fibresWithoutDirection;
  double elementStep = std::numeric_limits<double>::infinity(), anchorRate = 0;
  for (const ModelPartIndex& index : indices) {
    counts.rigidNodes += index.rigidNodes;
    counts.slidingNodes += index.slidingNodes;
    elementStep = std::min(elementStep, index.elementStep);
    anchorRate = std::max(anchorRate, index.largestAnchorRate);
  }
  counts.slidingSurfaces = std::int64_t(globals.slidingSurfaces.size());
  counts.boundSurfaces = std::int64_t(globals.boundSurfaces.size());
  for (const auto& surface : globals.boundSurfaces) counts.boundVertices += std::int64_t(surface.element.size());
  counts.criticalStep = solver::anchoredCriticalStep(elementStep, anchorRate);
  if (counts.fibresWithoutDirection > 0)
    logWarning(
        "{} (element, muscle) pairs of the chunks' fibres.h5 have no fibre direction (source 2); they stay passive",
        counts.fibresWithoutDirection);
  finishModel(run, description, keys, params, counts,
              {{"joined", {{"chunks", n}, {"mapped_datasets", joined.mappedDatasets}, {"mappings", joined.mappings}}}});
  return 0;
}

/// model.inp from the work folder's model.h5, for a model joined from chunks: the deck reads every
/// row, so the pipeline writes it beside the simulation rather than before it (the whole assemble
/// writes it itself).
int runExportInp(const AssembleStageOptions& options) {
  StageRun run("export-inp", options);
  const ModelDescription description = loadModelDescription(options.model);
  const std::filesystem::path modelPath = std::filesystem::path(options.work) / "model.h5";
  if (!std::filesystem::exists(modelPath))
    throw Error(fmt::format("{}: missing; run hexflesh-assemble (--join N) first", modelPath.string()));
  const std::string modelKey = TableFile(modelPath, TableFile::Mode::Read).stringAttribute("/", "inputHash");
  Hasher hasher;
  hasher.text("export-inp").text(kVersion).text(modelKey).text(nlohmann::json(options.assemble.gravity).dump());
  if (run.skip(hasher.hex())) return 0;
  const AssembledModel model = run.time("read", [&] { return readJoinedModel(modelPath); });
  const InpStatistics stats = run.time("write_inp", [&] {
    return writeModelInp(run.output("model.inp"), model, options.assemble.gravity, inpHeading(description, modelKey));
  });
  run.finish({{"counts", {{"inp_materials", stats.materials}}}, {"inp_bytes", stats.bytes}});
  logInfo("model.inp: {} nodes, {} elements, {} materials, {} bytes in {:.3f} s", model.solver.nodeCount(),
          model.solver.elementCount(), stats.materials, stats.bytes, run.seconds());
  return 0;
}

int runAssemble(const AssembleStageOptions& options) {
  options.assemble.check();
  if (int(options.join != 0) + int(!options.chunk.empty()) + int(options.exportInp) > 1)
    throw Error("--join, --chunk and --export-inp exclude each other");
  if (options.exportInp) return runExportInp(options);
  if (options.join != 0) return runJoin(options);
  if (!options.chunk.empty()) return runPart(options);
  return runWhole(options);
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  // Assemble holds a few hundred MB of tables that each live briefly. glibc would map every block over
  // its dynamic threshold afresh and hand freed memory back at once, and touching fresh pages again
  // (page faults, zeroing) cost about 0.1 s of 1.3 on the face-scale scene; kept in the heap, they are reused.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  hexflesh::AssembleStageOptions options;
  CLI::App app{
      "The simulation model from the generation stages' tables (model.h5, docs/solver.md), the same model\n"
      "for ParaView (model.xdmf) and CalculiX/Abaqus (model.inp), and the Table 2 summary.\n"
      "Reads elements.h5, materials.h5, fibres.h5, boundary.h5 (+ <surface>.sdf.vdb) and binding.h5.\n"
      "Chunked: --chunk K/N writes chunk K's part of the model (model.part.h5) from its own tables,\n"
      "then --join N writes model.h5 mapping the parts, model.xdmf and the summary, and\n"
      "--export-inp writes model.inp from model.h5."};
  options.addTo(app);
  auto& a = options.assemble;
  app.add_option("--fibres-tolerance", a.fibresTolerance, "the --tolerance hexflesh-fibres ran with, mm")
      ->capture_default_str();
  app.add_option("--sliding-margin", a.slidingMargin,
                 "margin around the sliding nodes within which their surface's distance field is kept, in voxel edges")
      ->capture_default_str();
  app.add_option("--gravity", a.gravity, "gravity of model.inp's step, mm/ms^2 (x y z)")->capture_default_str();
  app.add_option("--join", options.join,
                 "join the model parts of N chunks (each made by --chunk K/N) into model.h5, mapping their rows "
                 "(HDF5 virtual datasets), model.xdmf and the summary");
  app.add_flag("--export-inp", options.exportInp,
               "write model.inp from the work folder's model.h5 (after --join; a whole run writes it itself)");
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-assemble", [&] { return hexflesh::runAssemble(options); });
}
