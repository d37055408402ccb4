#pragma once
// One run of hexflesh-simulate: load the model and scenario, choose the step, run with frames,
// progress and blow-up detection, write the outputs. main() only parses the options and calls this.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "hexflesh/solver/Backend.h"
#include "hexflesh/solver/SimulationOutput.h"

namespace hexflesh::solver {

struct SimulateOptions {
  std::filesystem::path model;              ///< model.h5
  std::filesystem::path work;               ///< output folder
  std::filesystem::path scenario;           ///< scenario JSON; empty = defaults (no loads)
  BackendKind backend = BackendKind::Auto;  ///< cpu, cuda or auto
  std::optional<std::int64_t> steps;        ///< overrides the scenario's steps / duration
  std::optional<double> duration;           ///< ms, overrides the scenario's duration
  std::optional<double> frameInterval;      ///< ms, overrides the scenario's frameInterval
  std::optional<double> timeStep;           ///< ms, overrides the scenario's timeStep
  bool massScaling = false;                 ///< turns mass scaling on (in addition to the scenario's)
  SurfaceExports exports;                   ///< OBJ frames and glTF files beside the PC2 ones
  std::int64_t blowupCheckInterval = 100;   ///< steps between checks for NaN / blow-up
  /// Writes each frame before the next step, instead of on the writer threads while the solver steps on
  /// (the same files either way; for comparing the two and for debugging).
  bool writeFramesInline = false;
  /// Throws Error naming the bad option.
  void check() const;
};

struct SimulationSummary {
  std::int64_t steps = 0, frames = 0;
  double simulatedTime = 0;    ///< ms
  double wallSeconds = 0;      ///< of the stepping loop, outputs included
  double timeStep = 0;         ///< ms
  double maxDisplacement = 0;  ///< mm, of the last frame
  std::string backend;
  DeviceMemory deviceMemory;  ///< zero on the CPU
};

/// Runs the simulation. On a NaN or blow-up, the frames so far are kept (outputs committed) and an
/// Error names the step and the worst element.
SimulationSummary runSimulation(const SimulateOptions& options);

}  // namespace hexflesh::solver
