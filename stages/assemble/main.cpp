// hexflesh-assemble: the simulation model from the stage tables, and its exports (docs/assemble.md).
//
//   hexflesh-assemble --model data/small/skin_block/model.yaml --work work/skin_block
//
// Reads elements.h5, materials.h5, fibres.h5, boundary.h5 (+ <surface>.sdf.vdb) and binding.h5 from
// the work folder, each checked against the stage key recomputed from model.yaml, and writes model.h5
// (docs/solver.md), model.xdmf, model.inp, assemble.report.json, summary.json and summary.md beside
// them; prints the summary (the paper's Table 2). Does nothing if the outputs are up to date.
#include <tbb/task_group.h>
#include <CLI/CLI.hpp>
#include <malloc.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "hexflesh/Version.h"
#include "hexflesh/assemble/AssembleModel.h"
#include "hexflesh/assemble/ModelInp.h"
#include "hexflesh/assemble/ModelXdmf.h"
#include "hexflesh/solver/SolverData.h"
#include "hexflesh/stage/StageOptions.h"
#include "hexflesh/stage/StageRun.h"
#include "hexflesh/stage/StageSummary.h"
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
};

nlohmann::json parameters(const AssembleOptions& options) {
  return {{"fibres_tolerance_mm", options.fibresTolerance},
          {"sliding_margin_voxels", options.slidingMargin},
          {"gravity_mm_per_ms2", options.gravity}};
}

int runAssemble(const AssembleStageOptions& options) {
  if (!options.chunk.empty())
    throw Error("--chunk: assemble builds the whole model; merge the chunks' tables first and run it without --chunk");
  options.assemble.check();
  StageRun run("assemble", options);
  const ModelDescription description = loadModelDescription(options.model);
  const nlohmann::json params = parameters(options.assemble);

  const StageKeys keys = currentStageKeys(description, options.assemble);
  Hasher hasher;
  hasher.text("assemble").text(kVersion).text(params.dump());
  for (const std::string* key : {&keys.voxelise, &keys.layers, &keys.fibres, &keys.boundary, &keys.bind})
    hasher.text(*key);
  if (run.skip(hasher.hex())) return 0;
  const std::filesystem::path& folder = run.folder();

  AssembledModel model = run.time("read", [&] { return assembleModel(description, folder, options.assemble, keys); });
  model.solver.inputHash = run.key();
  const solver::TimeStepEstimate step = solver::estimateCriticalTimeStep(model.solver);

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
    inpStats =
        writeModelInp(inp, model, options.assemble.gravity,
                      fmt::format("hexflesh model {}, input hash {}", description.file.filename().string(), run.key()));
    inpSeconds = clock.seconds();
  }
  writers.wait();
  run.recordSeconds("write_h5", h5Seconds);
  run.recordSeconds("write_inp", inpSeconds);
  writeModelXdmf(run.output("model.xdmf"), "model.h5", model);

  const solver::SolverModel& s = model.solver;
  std::int64_t rigid = 0, sliding = 0, vertices = 0;
  for (const auto kind : s.nodeKind) {
    rigid += kind == solver::NodeKindCode::Rigid;
    sliding += kind == solver::NodeKindCode::Sliding;
  }
  for (const auto& surface : s.boundSurfaces) vertices += std::int64_t(surface.element.size());
  nlohmann::json fields = {{"stage_keys",
                            {{"voxelise", keys.voxelise},
                             {"layers", keys.layers},
                             {"fibres", keys.fibres},
                             {"boundary", keys.boundary},
                             {"bind", keys.bind}}},
                           {"parameters", params},
                           {"counts",
                            {{"nodes", s.nodeCount()},
                             {"elements", s.elementCount()},
                             {"materials", model.materialNames.size()},
                             {"inp_materials", inpStats.materials},
                             {"muscles", s.muscles.size()},
                             {"fibres", s.fibres.size()},
                             {"fibres_without_direction", model.fibresWithoutDirection},
                             {"rigid_nodes", rigid},
                             {"sliding_nodes", sliding},
                             {"sliding_surfaces", s.slidingSurfaces.size()},
                             {"bound_surfaces", s.boundSurfaces.size()},
                             {"bound_vertices", vertices}}},
                           {"critical_time_step_ms", step.criticalStep},
                           {"inp_bytes", inpStats.bytes}};

  std::vector<std::string> stages = {"voxelise"};
  if (!keys.layers.empty()) stages.push_back("layers");
  if (!keys.fibres.empty()) stages.push_back("fibres");
  if (description.boundary) stages.push_back("boundary");
  stages.push_back("bind");
  stages.push_back("assemble");
  const ModelFigures figures{std::filesystem::absolute(folder).lexically_normal().filename().string(),
                             std::int64_t(s.nodeCount()),
                             std::int64_t(s.elementCount()),
                             s.frame.voxelSize,
                             s.frame.samplesPerAxis,
                             step.criticalStep};
  // The summary's assemble row is this run's report itself.
  std::string table;
  run.finish(std::move(fields), [&](const nlohmann::json& report) {
    const nlohmann::json summary = summariseStages(folder, stages, figures, report);
    table = summaryMarkdown(summary);
    writeTextFile(run.output("summary.json"), summary.dump(2) + "\n");
    writeTextFile(run.output("summary.md"), table);
  });
  logInfo(
      "{} nodes ({} rigid, {} sliding), {} elements, {} fibres, {} bound vertices in {:.3f} s; peak memory {:.0f} MB; "
      "wrote {}",
      s.nodeCount(), rigid, sliding, s.elementCount(), s.fibres.size(), vertices, run.seconds(),
      peakResidentBytes() / 1e6, folder.string());
  fmt::print("{}", table);
  return 0;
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
      "Reads elements.h5, materials.h5, fibres.h5, boundary.h5 (+ <surface>.sdf.vdb) and binding.h5."};
  options.addTo(app);
  auto& a = options.assemble;
  app.add_option("--fibres-tolerance", a.fibresTolerance, "the --tolerance hexflesh-fibres ran with, mm")
      ->capture_default_str();
  app.add_option("--sliding-margin", a.slidingMargin,
                 "margin around the sliding nodes within which their surface's distance field is kept, in voxel edges")
      ->capture_default_str();
  app.add_option("--gravity", a.gravity, "gravity of model.inp's step, mm/ms^2 (x y z)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-assemble", [&] { return hexflesh::runAssemble(options); });
}
