#pragma once
#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include <filesystem>
#include <memory>
#include <string>

#include "hexflesh/grid/RunLimits.h"
#include "hexflesh/grid/TileBox.h"

namespace hexflesh {

/// The options every generation stage takes (--model, --work, --chunk, --threads, --force, --max-voxels,
/// --max-samples), declared once, with what follows from them.
struct StageOptions {
  std::filesystem::path model;  ///< model.yaml
  std::filesystem::path work;   ///< folder of the stage outputs
  std::string chunk;            ///< "K/N", or empty for the whole grid
  int threads = 0;              ///< worker threads; 0: all cores
  bool force = false;           ///< redo even if the cache says up to date
  RunLimits limits;             ///< what one run may take on (RunLimits.h)

  /// Adds the options to a command line.
  void addTo(CLI::App& app) {
    app.add_option("--model", model, "model description (model.yaml)")->required()->check(CLI::ExistingFile);
    app.add_option("--work", work, "folder of the stage outputs")->required();
    app.add_option("--chunk", chunk, "compute chunk K of N only (K/N, K from 0), in <work>/chunk-K-of-N/");
    app.add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
    app.add_flag("--force", force, "redo even if the outputs are up to date");
    app.add_option("--max-voxels", limits.maxVoxels, "most voxels one run (its chunk and halo) may compute")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    app.add_option("--max-samples", limits.maxSamples, "most samples one run may compute")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
  }
  /// The chunk this run computes; throws Error on a malformed --chunk.
  ChunkSpec chunkSpec() const { return chunk.empty() ? ChunkSpec{} : parseChunkSpec(chunk); }
  /// Where the outputs of this run go: the work folder, or its chunk-K-of-N/ subfolder.
  std::filesystem::path folder() const {
    const ChunkSpec spec = chunkSpec();
    return spec.whole() ? work : work / spec.name();
  }
  /// Caps TBB at --threads for as long as the returned object lives (nothing if --threads is 0).
  std::unique_ptr<tbb::global_control> limitThreads() const {
    if (threads <= 0) return nullptr;
    return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  }
};

}  // namespace hexflesh
