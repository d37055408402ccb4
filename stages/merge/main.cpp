// hexflesh-merge: stitches the per-chunk outputs of the generation stages into the outputs of one
// unchunked run (docs/stages/merge.md).
//
//   hexflesh-merge --model data/small/skin_block/model.yaml --work work/skin_block --chunks 4
//   hexflesh-merge --model model.yaml --work work --chunks 8 --stage layers
//   hexflesh-merge --model model.yaml --chunks 4 --print-keys
//   hexflesh-merge --model model.yaml --chunks 4 --print-keys --work work   # and the damaged or running stages
//
// Reads <work>/chunk-K-of-N/ (K = 0 … N−1) of each stage and writes the merged tables and grids,
// with the whole-grid input_hash and the stage's manifest, into <work>; does nothing for a stage
// whose merged outputs are up to date.
#include <fcntl.h>
#include <fmt/core.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "hexflesh/inputs/BindInputs.h"
#include "hexflesh/inputs/FibresInputs.h"
#include "hexflesh/merge/MergeChunks.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/RunMain.h"
#include "hexflesh/util/StageLock.h"
#include "hexflesh/util/StageManifest.h"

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

/// Whether a process holds a stage's lock, and the pid it wrote into the lock file.
struct LockHolder {
  bool held = false;
  std::optional<long> pid;
};

/// Whether a run of `stage` holds its lock in `folder` now (StageLock). The lock is probed with a
/// shared, non-blocking flock, released at once: it never waits and never writes, and a stage that
/// starts meanwhile waits for it only that instant.
LockHolder probeStageLock(const std::filesystem::path& folder, const std::string& stage) {
  const std::filesystem::path file = StageLock::path(folder, stage);
  const int descriptor = open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (descriptor < 0) {
    const int error = errno;
    if (error == ENOENT) return {};  // no run of the stage ever started in this folder
    throw Error(fmt::format("{}: cannot open the lock of hexflesh-{}: {}", file.string(), stage, std::strerror(error)));
  }
  int status;
  do status = flock(descriptor, LOCK_SH | LOCK_NB);
  while (status != 0 && errno == EINTR);
  const int error = status != 0 ? errno : 0;
  LockHolder holder;
  if (status == 0) {
    close(descriptor);
    return holder;
  }
  if (error != EWOULDBLOCK) {
    close(descriptor);
    throw Error(
        fmt::format("{}: cannot probe the lock of hexflesh-{}: {}", file.string(), stage, std::strerror(error)));
  }
  holder.held = true;
  char text[32] = {};
  const ssize_t size = pread(descriptor, text, sizeof text - 1, 0);
  close(descriptor);
  if (size > 0) {
    char* end = nullptr;
    const long pid = std::strtol(text, &end, 10);
    if (end != text && pid > 0) holder.pid = pid;
  }
  return holder;
}

/// What became of the last run of `stage` recorded in `folder`, for the workflow: a run that holds the
/// stage's lock now goes into `running` ({folder, pid}); a recorded run whose outputs no longer hold
/// the bytes its manifest lists (outputMismatch), or whose manifest is no longer one, goes into
/// `damaged` ({folder, why, remove: the manifest's outputs and the manifest, file names in the folder,
/// lock: the stage's lock file}), under "whole", or for a chunk folder under "chunks" and the chunk's
/// index; so do `outputs` that are there with no manifest. A folder where the stage never ran or whose
/// run is intact adds nothing.
void inspectRun(const std::filesystem::path& folder, const std::string& stage, const std::vector<std::string>& outputs,
                std::optional<int> chunk, nlohmann::json& damaged, nlohmann::json& running) {
  const auto put = [&](nlohmann::json& into, nlohmann::json entry) {
    if (chunk)
      into[stage]["chunks"][std::to_string(*chunk)] = std::move(entry);
    else
      into[stage]["whole"] = std::move(entry);
  };
  const LockHolder holder = probeStageLock(folder, stage);
  if (holder.held) {
    put(running, {{"folder", folder.string()}, {"pid", holder.pid ? nlohmann::json(*holder.pid) : nlohmann::json()}});
    return;  // its outputs are being written: what they hold now says nothing
  }
  const std::filesystem::path manifestPath = stageManifestPath(folder, stage);
  const std::string manifestName = manifestPath.filename().string();
  std::error_code error;
  std::optional<std::string> why;
  nlohmann::json remove = nlohmann::json::array();
  if (!std::filesystem::exists(manifestPath, error)) {
    // Outputs with no record of their run (the manifest removed, or a run killed between renaming its
    // outputs and recording them): no later stage takes them, so they are made again.
    std::vector<std::string> present;
    for (const std::string& file : outputs)
      if (std::filesystem::exists(folder / file, error)) present.push_back(file);
    if (present.empty()) return;
    for (const std::string& file : present) remove.push_back(file);
    put(damaged,
        {{"folder", folder.string()},
         {"why", fmt::format("{} is there without {}, the record of its run", fmt::join(present, ", "), manifestName)},
         {"remove", remove},
         {"lock", StageLock::path(folder, stage).string()}});
    return;
  }
  const std::optional<StageManifest> manifest = readStageManifest(folder, stage);
  if (!manifest) {
    why = fmt::format("{} is not a complete record of a run (damaged, cut short or of another version)", manifestName);
  } else {
    why = outputMismatch(folder, *manifest);
    for (const StageManifest::Output& output : manifest->outputs) remove.push_back(output.file);
  }
  if (!why) return;
  remove.push_back(manifestName);
  put(damaged, {{"folder", folder.string()},
                {"why", *why},
                {"remove", remove},
                {"lock", StageLock::path(folder, stage).string()}});
}

/// The runs recorded in the work folder, checked: every applicable generation stage in `work` (its
/// unchunked run or its merge) and, with --chunks N > 1, in each chunk-K-of-N/; bind and assemble in
/// `work`. Returns {"damaged": ..., "running": ...} as inspectRun fills them.
nlohmann::json recordedRuns(const ModelDescription& model, const MergeOptions& options) {
  nlohmann::json damaged = nlohmann::json::object();
  nlohmann::json running = nlohmann::json::object();
  for (const ChunkedStage stage : kChunkedStages) {
    if (!stageApplies(model, stage)) continue;
    const std::vector<std::string> outputs = stageOutputFiles(model, stageName(stage));
    inspectRun(options.work, stageName(stage), outputs, std::nullopt, damaged, running);
    if (options.chunks > 1)
      for (int k = 0; k < options.chunks; ++k)
        inspectRun(options.work / ChunkSpec{k, options.chunks}.name(), stageName(stage), outputs, k, damaged, running);
  }
  for (const std::string stage : {"bind", "assemble"})
    inspectRun(options.work, stage, stageOutputFiles(model, stage), std::nullopt, damaged, running);
  return {{"damaged", damaged}, {"running", running}};
}

int runMerge(const MergeOptions& options) {
  const ModelDescription model = loadModelDescription(options.model);
  if (options.printKeys) {
    nlohmann::json keys = stageKeys(model, options);
    if (!options.work.empty()) keys.update(recordedRuns(model, options));
    std::cout << keys.dump(2) << '\n';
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
  app.add_option("--work", options.work,
                 "folder of the chunked runs; the merged outputs go here (with --print-keys: the folder to check)");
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
               "print the stages' cache keys (whole grid and per chunk) as JSON and exit; for the workflow.\n"
               "With --work, also the runs recorded there whose outputs were changed since (\"damaged\")\n"
               "and those running now (\"running\"); it writes nothing");
  CLI11_PARSE(app, argc, argv);
  return hexflesh::runMain("hexflesh-merge", [&] { return hexflesh::runMerge(options); });
}
