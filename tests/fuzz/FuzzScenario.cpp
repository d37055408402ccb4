// Fuzz target: a simulation scenario (docs/solver.md, "Scenario") through parseScenario, then what
// hexflesh-simulate does with a scenario it read before stepping: a Solver on a small skin block whose
// muscle, rigid group and load group the seeds name (curves resolved to the model, time step chosen),
// the step count and frame interval of the run, and the loads of its first, middle and last steps. Any
// input must give a Scenario or a hexflesh::Error; anything else (a crash, another exception, a
// sanitizer report) is a bug. The steps themselves are left out: a scenario may blow the model up by
// design, and what the kernels do then is the solver's concern, not the scenario parser's.
#include <cstdint>
#include <string>

#include "hexflesh/solver/Scenario.h"
#include "hexflesh/solver/Solver.h"
#include "hexflesh/solver/SyntheticModels.h"
#include "hexflesh/util/Error.h"

namespace {

/// The skin block of 4 x 4 x 3 voxels with muscle "muscle", rigid group "jaw" (its x = 4 end) and load
/// group "tip" (the top nodes at x = 2), so that the seeds' names resolve.
const hexflesh::solver::SolverModel& model() {
  static const hexflesh::solver::SolverModel made = [] {
    using namespace hexflesh::solver;
    SolverModel model = makeSkinBlockModel({4, 4, 3}, 0.5);
    model.rigidGroupNames = {"jaw"};
    model.loadGroupNames = {"tip"};
    model.loadGroup.assign(model.nodeCount(), -1);
    for (std::size_t n = 0; n < model.nodeCount(); ++n) {
      if (model.nodeIjk[n][2] == 3 && model.nodeIjk[n][0] == 2) model.loadGroup[n] = 0;
      if (model.nodeKind[n] == NodeKindCode::Rigid && model.nodeIjk[n][0] == 4) model.rigidGroup[n] = 0;
    }
    validateModel(model, "fuzz model");
    return model;
  }();
  return made;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hexflesh::solver;
  try {
    const Scenario scenario = parseScenario(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
    Solver solver(model(), scenario, BackendKind::Cpu);
    const std::int64_t steps = scenario.stepCount(solver.timeStep());
    (void)scenario.frameEverySteps(solver.timeStep(), steps);
    for (const std::int64_t step : {std::int64_t(0), steps / 2, steps - 1}) (void)solver.loadsForStep(step, false);
  } catch (const hexflesh::Error&) {
  }
  return 0;
}
