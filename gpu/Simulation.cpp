#include "hexflesh/solver/Simulation.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "hexflesh/solver/FrameWriter.h"
#include "hexflesh/solver/SimulationOutput.h"
#include "hexflesh/solver/Solver.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Hash.h"
#include "hexflesh/util/Log.h"
#include "hexflesh/util/StageManifest.h"

namespace hexflesh::solver {

void SimulateOptions::check() const {
  if (model.empty()) throw Error("--model is required");
  if (work.empty()) throw Error("--work is required");
  if (steps && *steps < 0) throw Error(fmt::format("--steps {} must be >= 0", *steps));
  if (duration && !(*duration >= 0)) throw Error(fmt::format("--duration {} must be >= 0 ms", *duration));
  if (frameInterval && !(*frameInterval >= 0))
    throw Error(fmt::format("--frame-every {} must be >= 0 ms", *frameInterval));
  if (timeStep && !(*timeStep > 0)) throw Error(fmt::format("--time-step {} must be > 0 ms", *timeStep));
  if (blowupCheckInterval < 1) throw Error("the blow-up check interval must be at least 1 step");
}

SimulationSummary runSimulation(const SimulateOptions& options) {
  options.check();
  const SolverModel model = readModel(options.model);
  Scenario scenario = options.scenario.empty() ? Scenario{} : readScenario(options.scenario);
  if (options.steps) scenario.steps = *options.steps;
  if (options.duration) {
    scenario.duration = *options.duration;
    if (!options.steps) scenario.steps = 0;
  }
  if (options.frameInterval) scenario.frameInterval = *options.frameInterval;
  if (options.timeStep) scenario.timeStep = *options.timeStep;
  scenario.massScaling = scenario.massScaling || options.massScaling;
  scenario.check();

  logInfo("model {}: {} elements, {} nodes, voxel {} x {} x {} mm, {} muscles, {} bound surfaces",
          options.model.string(), model.elementCount(), model.nodeCount(), model.frame.voxelSize[0],
          model.frame.voxelSize[1], model.frame.voxelSize[2], model.muscles.size(), model.boundSurfaces.size());
  Solver solver(model, scenario, options.backend);
  const TimeStepChoice& choice = solver.timeStepChoice();
  const double dt = solver.timeStep();
  logInfo("critical step {:.6g} ms (element {}, dilatational wave speed {:.4g} mm/ms); time step {:.6g} ms ({})",
          choice.critical.criticalStep, choice.critical.stiffestElement, choice.critical.waveSpeed, dt,
          scenario.timeStep == 0 ? fmt::format("safety factor {}", scenario.safetyFactor) : "requested");
  if (choice.critical.largestAnchorRate > 0) {
    const auto anchored = std::count_if(model.elasticAnchorStiffness.begin(), model.elasticAnchorStiffness.end(),
                                        [](double k) { return k > 0; });
    logInfo("elastic anchors: {} nodes, largest k/m {:.4g} /ms² (the step allows for it)", anchored,
            choice.critical.largestAnchorRate);
  }
  if (!choice.densityFactor.empty())
    logWarning("mass scaling: {:.3g}% mass added so that {:.6g} ms is stable (scaled critical step {:.6g} ms)",
               100.0 * choice.addedMassFraction, dt, choice.scaledCritical.criticalStep);
  logInfo("backend {}", solver.backendDescription());

  const std::int64_t steps = scenario.stepCount(dt);
  const std::int64_t frameEvery = scenario.frameEverySteps(dt, steps);
  logInfo("{} steps ({:.6g} ms), a frame every {} steps, damping {} /ms, hourglass coefficient {}", steps, steps * dt,
          frameEvery, scenario.damping, scenario.hourglassCoefficient);

  // The outputs are recorded with their checksums as every stage's are (docs/reliability.md), so that
  // hexflesh-report refuses a damaged sim.h5. The old record goes before anything is written: a run that
  // fails before its commit leaves none.
  std::filesystem::remove(stageManifestPath(options.work, "simulate"));
  AtomicOutput output;
  std::map<std::string, std::string> text{{"model", options.model.string()},
                                          {"modelInputHash", model.inputHash},
                                          {"modelFileHash", hashFile(options.model)},
                                          {"scenario", options.scenario.string()},
                                          {"backend", solver.backendDescription()}};
  if (!options.scenario.empty()) text["scenarioFileHash"] = hashFile(options.scenario);
  std::map<std::string, double> numbers{{"timeStep", dt},
                                        {"criticalTimeStep", choice.critical.criticalStep},
                                        {"safetyFactor", scenario.safetyFactor},
                                        {"massScaling", scenario.massScaling ? 1.0 : 0.0},
                                        {"addedMassFraction", choice.addedMassFraction},
                                        {"damping", scenario.damping},
                                        {"hourglassCoefficient", scenario.hourglassCoefficient},
                                        {"gravityX", scenario.gravity[0]},
                                        {"gravityY", scenario.gravity[1]},
                                        {"gravityZ", scenario.gravity[2]},
                                        {"steps", double(steps)},
                                        {"frameEverySteps", double(frameEvery)}};
  SimulationOutput writer(options.work, model, output, text, numbers, options.exports);
  FrameWriter frames(writer, !options.writeFramesInline);
  // The record's key: what the run simulated.
  const std::string runKey =
      text.at("modelFileHash") + " " + (options.scenario.empty() ? "" : text.at("scenarioFileHash"));
  const auto commitOutputs = [&] {
    frames.finish();
    writer.finish();
    output.commit();
    std::vector<std::string> files;
    for (const auto& path : output.finalPaths()) files.push_back(path.lexically_relative(options.work).string());
    writeStageManifest(options.work, "simulate", runKey, files);
  };

  SimulationSummary summary;
  summary.backend = solver.backendDescription();
  summary.deviceMemory = solver.backend().deviceMemory();
  summary.timeStep = dt;
  Stopwatch clock;
  double lastReport = 0;
  auto stopOnBlowup = [&](std::int64_t step) {
    const std::int32_t node = solver.blowupNode();
    if (node < 0) return;
    std::vector<Vec4> u;
    solver.backend().getState(&u, nullptr);
    const auto [element, spread] = solver.worstElement(u);
    commitOutputs();
    const auto& ijk = model.elementIjk[element];
    throw Error(fmt::format(
        "the simulation blew up by step {} (t = {:.6g} ms): node {} has a non-finite displacement or one above {:.4g} "
        "mm; "
        "worst element {} (voxel {} {} {}, corner spread {:.4g} mm, mu {:.4g} MPa, kappa {:.4g} MPa). {} frames were "
        "kept in {}",
        step, step * dt, node, std::sqrt(solver.loadsForStep(0, false).blowupDisplacementSquared), element, ijk[0],
        ijk[1], ijk[2], spread, model.mu[element], model.kappa[element], writer.frameCount(), options.work.string()));
  };

  for (std::int64_t step = 0; step <= steps; ++step) {
    if (step % frameEvery == 0 || step == steps) {
      Frame frame = solver.stepWithPendingFrame();
      stopOnBlowup(step);
      frames.push(std::move(frame));
    } else {
      solver.advance(1);
      if ((step + 1) % options.blowupCheckInterval == 0) stopOnBlowup(step);
    }
    const double elapsed = clock.seconds();
    if (elapsed - lastReport >= 2.0) {
      lastReport = elapsed;
      logInfo("step {}/{} ({:.0f}%), t = {:.4g} ms, {:.0f} steps/s", step, steps,
              100.0 * step / std::max<std::int64_t>(steps, 1), step * dt, (step + 1) / elapsed);
    }
  }
  solver.backend().synchronize();
  frames.finish();  // the frames still being written count in the run's time
  summary.wallSeconds = clock.seconds();
  summary.maxDisplacement = frames.lastMaxDisplacement();
  summary.steps = steps;
  summary.frames = writer.frameCount();
  summary.simulatedTime = steps * dt;
  commitOutputs();
  logInfo(
      "simulated {:.6g} ms in {} steps of {:.6g} ms: {:.2f} s wall, {:.0f} steps/s ({:.4g} ms/step, outputs included) "
      "on {}; {} frames in {}; max displacement {:.4g} mm",
      summary.simulatedTime, steps, dt, summary.wallSeconds, (steps + 1) / summary.wallSeconds,
      1e3 * summary.wallSeconds / (steps + 1), summary.backend, summary.frames, options.work.string(),
      summary.maxDisplacement);
  if (const FrameWriterTimes& times = frames.times(); times.frames > 0) {
    const double each = 1e3 / double(times.frames);
    logInfo(
        "frames: {} written {}; per frame {:.2f} ms receiving, {:.2f} ms preparing, {:.2f} ms storing; the steps "
        "waited {:.3f} s for room in the writer's queue",
        times.frames, options.writeFramesInline ? "in line" : "on the writer threads", each * times.receiving,
        each * times.preparing, each * times.storing, times.waited);
  }
  if (const DeviceMemory& memory = summary.deviceMemory; memory.total > 0)
    logInfo(
        "GPU memory: {:.0f} MB of model and step arrays; {:.0f} MB of the device's {:.0f} MB in use (the CUDA "
        "context included)",
        memory.arrays / 1e6, memory.inUse / 1e6, memory.total / 1e6);
  return summary;
}

}  // namespace hexflesh::solver
