// hexflesh-merge: stitches the per-chunk outputs of the generation stages into the outputs of one
// unchunked run (docs/stages/merge.md).
//
//   hexflesh-merge --model data/small/skin_block/model.yaml --work work/skin_block --chunks 4
//   hexflesh-merge --model model.yaml --work work --chunks 8 --stage layers
//   hexflesh-merge --model model.yaml --chunks 4 --print-keys
//
// Reads <work>/chunk-K-of-N/ (K = 0 … N−1) of each stage and writes the merged tables and grids,
// with the whole-grid input_hash and the stage's manifest, into <work>; does nothing for a stage
// whose merged outputs are up to date.
#include <CLI/CLI.hpp>

#include <iostream>
#include <nlohmann/json.hpp>

#include "hexflesh/inputs/BindInputs.h"
#include "hexflesh/inputs/FibresInputs.h"
#include "hexflesh/merge/MergeChunks.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"

namespace hexflesh {
namespace {

struct MergeOptions {
  std::filesystem::path model;                       ///< model.yaml
  std::filesystem::path work;                        ///< the work folder of the chunked runs
  int chunks = 0;                                    ///< N
  std::string stage = "all";                         ///< a chunked stage, or all of them
  double fibresTolerance = kDefaultFibresTolerance;  ///< mm, the fibres chunks' --tolerance
  bool force = false;
  bool printKeys = false;
};

/// The cache keys the stages will record for these inputs, for a workflow engine to rerun exactly
/// the stages whose key changed: per chunked stage the whole-grid key and each chunk's, and bind's;
/// and the boundary stage's distance grid files, so that the workflow needs no reader of its own for
/// model.yaml.
nlohmann::json stageKeys(const ModelDescription& model, const MergeOptions& options) {
  nlohmann::json keys = nlohmann::json::object();
  for (const ChunkedStage stage : kChunkedStages) {
    if (!stageApplies(model, stage)) continue;
    nlohmann::json entry = {{"whole", chunkedStageKey(model, stage, ChunkSpec{}, options.fibresTolerance)},
                            {"chunks", nlohmann::json::array()}};
    for (int k = 0; k < options.chunks; ++k)
      entry["chunks"].push_back(chunkedStageKey(model, stage, ChunkSpec{k, options.chunks}, options.fibresTolerance));
    if (stage == ChunkedStage::Boundary) entry["sliding_grids"] = slidingGridFiles(*model.boundary);
    keys[stageName(stage)] = entry;
  }
  keys["bind"] = {{"whole", hashBindInputs(model)}};
  return keys;
}

int runMerge(const MergeOptions& options) {
  const ModelDescription model = loadModelDescription(options.model);
  if (options.printKeys) {
    std::cout << stageKeys(model, options).dump(2) << '\n';
    return 0;
  }
  if (options.work.empty()) throw Error("--work is required (the folder of the chunked runs)");
  MergeRequest request;
  request.work = options.work;
  request.chunks = options.chunks;
  request.fibresTolerance = options.fibresTolerance;
  request.force = options.force;
  Stopwatch total;
  if (options.stage == "all") {
    for (const ChunkedStage stage : kChunkedStages)
      if (stageApplies(model, stage)) mergeChunks(model, stage, request);
  } else {
    mergeChunks(model, parseChunkedStage(options.stage), request);
  }
  logInfo("merged {} chunks of {} in {:.3f} s into {}", options.chunks, options.stage, total.seconds(),
          options.work.string());
  return 0;
}

}  // namespace
}  // namespace hexflesh

int main(int argc, char** argv) {
  hexflesh::MergeOptions options;
  CLI::App app{
      "Stitch the per-chunk outputs of voxelise, layers, fibres and boundary (<work>/chunk-K-of-N/) into\n"
      "the outputs one unchunked run writes into <work>: elements.h5, voxels.vdb, materials.h5,\n"
      "skin.sdf.vdb, fibres.h5, boundary.h5 and the sliding surfaces' <surface>.sdf.vdb."};
  app.add_option("--model", options.model, "model description (model.yaml)")->required()->check(CLI::ExistingFile);
  app.add_option("--work", options.work, "folder of the chunked runs; the merged outputs go here");
  app.add_option("--chunks", options.chunks, "N, the chunk count of the chunked runs")
      ->required()
      ->check(CLI::PositiveNumber);
  app.add_option("--stage", options.stage, "voxelise, layers, fibres, boundary or all (in that order)")
      ->capture_default_str()
      ->check(CLI::IsMember({"voxelise", "layers", "fibres", "boundary", "all"}));
  app.add_option("--fibres-tolerance", options.fibresTolerance, "the --tolerance hexflesh-fibres ran with, mm")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--force", options.force, "merge again even if the merged outputs are up to date");
  app.add_flag("--print-keys", options.printKeys,
               "print the stages' cache keys (whole grid and per chunk) as JSON and exit; for the workflow");
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-merge", [&] { return hexflesh::runMerge(options); });
}
