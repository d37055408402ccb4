// The hexflesh-simulate command line (docs/stages/simulate.md, "Options"): its values over the
// scenario's, the default backend, and a run that names neither a duration nor a number of steps.
#include <gtest/gtest.h>

#include <fmt/core.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "Scratch.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/Backend.h"
#include "hexflesh/solver/SolverModel.h"
#include "hexflesh/solver/SyntheticModels.h"

namespace hexflesh::solver {
namespace {

/// A folder with a small box model.h5 in it.
std::filesystem::path folderWithBoxModel() {
  const auto folder = test::scratchFolder();
  writeModel(folder / "model.h5", makeBoxModel({{3, 2, 2}, {0.5, 0.5, 0.5}, {0, 0, 0}, 0.1, 1.0, 1e-3}));
  return folder;
}

/// Runs hexflesh-simulate on folder/model.h5 into folder/sim with `arguments`; fails the test unless it
/// succeeds.
void simulate(const std::filesystem::path& folder, const std::string& arguments) {
  const auto result =
      test::runCommand(fmt::format("{} --model {} --work {} {}", test::executable("simulate", "hexflesh-simulate"),
                                   (folder / "model.h5").string(), (folder / "sim").string(), arguments));
  ASSERT_EQ(result.exitCode, 0) << arguments << "\n" << result.output;
}

double number(const TableFile& sim, const std::string& name) { return sim.doubleAttribute("/", name).at(0); }

// The critical step of the box: L / c with L = h/√3 and c = sqrt((κ + 4μ/3)/ρ) (docs/solver.md, "Time step").
const double kCriticalStep = 0.5 / std::sqrt(3.0) / std::sqrt((1.0 + 4.0 * 0.1 / 3.0) / 1e-3);

TEST(SimulateCommand, CommandLineValuesOverrideTheScenarios) {
  const auto folder = folderWithBoxModel();
  const double scenarioStep = 0.5 * kCriticalStep, commandStep = 1.5 * kCriticalStep;
  test::writeText(folder / "scenario.json", fmt::format(R"({{"steps": 50, "duration": 5, "frameInterval": 1,
      "timeStep": {:.17g}, "massScaling": false}})",
                                                        scenarioStep));
  // A step above the critical one runs only with --mass-scaling, which adds to the scenario's "false".
  simulate(folder, fmt::format("--backend cpu --scenario {} --steps 4 --frame-every {:.17g} --time-step {:.17g} "
                               "--mass-scaling",
                               (folder / "scenario.json").string(), 2 * commandStep, commandStep));
  {
    const TableFile sim(folder / "sim" / "sim.h5", TableFile::Mode::Read);
    EXPECT_NEAR(number(sim, "criticalTimeStep"), kCriticalStep, 1e-9 * kCriticalStep);
    EXPECT_EQ(number(sim, "timeStep"), commandStep);
    EXPECT_EQ(number(sim, "steps"), 4);
    EXPECT_EQ(number(sim, "frameEverySteps"), 2);
    EXPECT_EQ(number(sim, "massScaling"), 1);
    EXPECT_GT(number(sim, "addedMassFraction"), 0);
    EXPECT_EQ(sim.read<std::int64_t>("frames/step"), (std::vector<std::int64_t>{0, 2, 4}));
  }
  // --duration wins over the scenario's steps as well as its duration: 3 steps of the scenario's step.
  simulate(folder, fmt::format("--backend cpu --scenario {} --duration {:.17g}", (folder / "scenario.json").string(),
                               3 * scenarioStep));
  const TableFile sim(folder / "sim" / "sim.h5", TableFile::Mode::Read);
  EXPECT_EQ(number(sim, "timeStep"), scenarioStep);
  EXPECT_EQ(number(sim, "steps"), 3);
  EXPECT_EQ(number(sim, "massScaling"), 0);
  EXPECT_EQ(sim.read<std::int64_t>("frames/step"), (std::vector<std::int64_t>{0, 3}));
}

TEST(SimulateCommand, WithNeitherDurationNorStepsARunTakesOneStep) {
  const auto folder = folderWithBoxModel();
  test::writeText(folder / "scenario.json", R"({"damping": 1, "frameInterval": 0.5})");
  for (const std::string& scenario : {std::string(), "--scenario " + (folder / "scenario.json").string()}) {
    simulate(folder, "--backend cpu " + scenario);
    const TableFile sim(folder / "sim" / "sim.h5", TableFile::Mode::Read);
    EXPECT_EQ(number(sim, "steps"), 1) << scenario;
    EXPECT_EQ(sim.read<std::int64_t>("frames/step"), (std::vector<std::int64_t>{0, 1})) << scenario;
  }
}

TEST(SimulateCommand, BackendAutoIsTheDefaultAndTakesCudaExactlyWhenADeviceIsPresent) {
  const auto folder = folderWithBoxModel();
  const std::string expected = cudaDeviceAvailable() ? "cuda" : "cpu";
  for (const std::string option : {"", "--backend auto", "--backend cpu"}) {
    simulate(folder, "--steps 2 " + option);
    const TableFile sim(folder / "sim" / "sim.h5", TableFile::Mode::Read);
    const std::string backend = sim.stringAttribute("/", "backend");
    EXPECT_EQ(backend.substr(0, backend.find(' ')), option == "--backend cpu" ? "cpu" : expected)
        << "'" << option << "' ran on " << backend;
  }
}

TEST(SimulateCommand, AnUnknownSimdPathIsRefusedByNameBeforeAnythingIsWritten) {
  const auto folder = folderWithBoxModel();
  const auto result = test::runCommand(fmt::format("HEXFLESH_SIMD=sse9 {} --model {} --work {} --backend cpu --steps 2",
                                                   test::executable("simulate", "hexflesh-simulate"),
                                                   (folder / "model.h5").string(), (folder / "sim").string()));
  EXPECT_EQ(result.exitCode, 1) << result.output;
  EXPECT_NE(result.output.find("HEXFLESH_SIMD=sse9: expected auto, avx512, avx2 or scalar"), std::string::npos)
      << result.output;
  // (The stage's lock may have made the folder; nothing is left in it.)
  EXPECT_TRUE(!std::filesystem::exists(folder / "sim") || std::filesystem::is_empty(folder / "sim"))
      << "the run wrote into --work";
  // Forced to the scalar passes it runs, and says so in sim.h5's backend.
  const auto scalar = test::runCommand(fmt::format(
      "HEXFLESH_SIMD=scalar {} --model {} --work {} --backend cpu --steps 2",
      test::executable("simulate", "hexflesh-simulate"), (folder / "model.h5").string(), (folder / "sim").string()));
  ASSERT_EQ(scalar.exitCode, 0) << scalar.output;
  const TableFile sim(folder / "sim" / "sim.h5", TableFile::Mode::Read);
  EXPECT_EQ(sim.stringAttribute("/", "backend").find("avx"), std::string::npos) << sim.stringAttribute("/", "backend");
}

}  // namespace
}  // namespace hexflesh::solver
