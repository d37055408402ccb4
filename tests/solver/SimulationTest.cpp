// model.h5 and scenario files and the solver's limits on a model, and whole hexflesh-simulate runs: their
// outputs recomputed from sim.h5 and model.h5, the energies and stresses of prescribed deformations, and
// the stop on a blow-up.
#include <gtest/gtest.h>

#include <fmt/core.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "Scratch.h"
#include "SolverTestSupport.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/Simulation.h"
#include "hexflesh/util/Error.h"

namespace hexflesh::solver {
namespace {

std::filesystem::path freshFolder(const std::string& name) {
  const auto folder = std::filesystem::temp_directory_path() / ("hexflesh-solver-test-" + name);
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

SolverModel richModel() {
  SolverModel model = makeSkinBlockModel({8, 6, 4}, 0.5);
  model.loadGroupNames = {"tip"};
  model.rigidGroupNames = {"jaw"};
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    if (model.nodeIjk[n][2] == 4 && model.nodeIjk[n][0] == 4) model.loadGroup[n] = 0;
    if (model.nodeKind[n] == NodeKindCode::Rigid && model.nodeIjk[n][0] == 8) model.rigidGroup[n] = 0;
  }
  validateModel(model, "rich model");
  return model;
}

/// The options of a CPU run of folder/model.h5 with folder/scenario.json into folder/sim.
SimulateOptions cpuRunIn(const std::filesystem::path& folder) {
  SimulateOptions options;
  options.model = folder / "model.h5";
  options.work = folder / "sim";
  options.scenario = folder / "scenario.json";
  options.backend = BackendKind::Cpu;
  return options;
}

TEST(ModelFile, WriteThenReadKeepsEveryField) {
  const auto folder = freshFolder("roundtrip");
  // Every optional table filled (but the blend, the next test's), with rows that differ from each other,
  // so that a reader which repeats one row, drops a column or mixes two up cannot give the model back.
  SolverModel model = richModel();
  model.frame.samplesPerAxis = 3;
  model.muscles.push_back({"second", 0.25});
  for (std::size_t f = 0; f < model.fibres.size(); ++f) {
    ElementFibre& fibre = model.fibres[f];
    fibre.muscle = std::int32_t(f % 2);
    fibre.weight = double(f % 7 + 1) / 8;
    const double angle = 0.1 * double(f);
    fibre.direction = {std::cos(angle), std::sin(angle) * 0.6, std::sin(angle) * 0.8};
  }
  model.loadGroupNames.push_back("brow");
  model.elasticAnchorStiffness.assign(model.nodeCount(), 0.0);
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    if (model.nodeKind[n] == NodeKindCode::Free && model.loadGroup[n] < 0 && model.nodeIjk[n][2] == 4 &&
        model.nodeIjk[n][0] == 2)
      model.loadGroup[n] = 1;
    if (model.nodeKind[n] != NodeKindCode::Rigid && n % 5 == 0) model.elasticAnchorStiffness[n] = 1e-3 * double(n + 1);
  }
  validateModel(model, "round-trip model");
  writeModel(folder / "model.h5", model);
  const SolverModel read = readModel(folder / "model.h5");

  EXPECT_EQ(read.frame.origin, model.frame.origin);
  EXPECT_EQ(read.frame.voxelSize, model.frame.voxelSize);
  EXPECT_EQ(read.frame.voxels, model.frame.voxels);
  EXPECT_EQ(read.frame.samplesPerAxis, 3);
  EXPECT_EQ(read.nodeIjk, model.nodeIjk);
  EXPECT_EQ(read.elementNodes, model.elementNodes);
  EXPECT_EQ(read.elementIjk, model.elementIjk);
  EXPECT_EQ(read.mu, model.mu);
  EXPECT_EQ(read.kappa, model.kappa);
  EXPECT_EQ(read.density, model.density);
  ASSERT_EQ(read.muscles.size(), model.muscles.size());
  for (std::size_t m = 0; m < model.muscles.size(); ++m) {
    EXPECT_EQ(read.muscles[m].name, model.muscles[m].name) << "muscle " << m;
    EXPECT_EQ(read.muscles[m].maxStress, model.muscles[m].maxStress) << "muscle " << m;
  }
  ASSERT_EQ(read.fibres.size(), model.fibres.size());
  for (std::size_t f = 0; f < model.fibres.size(); ++f) {
    EXPECT_EQ(read.fibres[f].element, model.fibres[f].element) << "fibre " << f;
    EXPECT_EQ(read.fibres[f].muscle, model.fibres[f].muscle) << "fibre " << f;
    // Stored as float32, the precision the solver computes in: each value comes back rounded to float.
    EXPECT_EQ(read.fibres[f].weight, double(float(model.fibres[f].weight))) << "fibre " << f;
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(read.fibres[f].direction[a], double(float(model.fibres[f].direction[a]))) << "fibre " << f;
  }
  // So the solver's own arrays are the same whether built from the model or from its file.
  const SolverData fromModel = buildSolverData(model), fromFile = buildSolverData(read);
  ASSERT_EQ(fromFile.fibreDirectionWeight.size(), fromModel.fibreDirectionWeight.size());
  EXPECT_EQ(std::memcmp(fromFile.fibreDirectionWeight.data(), fromModel.fibreDirectionWeight.data(),
                        fromModel.fibreDirectionWeight.size() * sizeof(Vec4)),
            0);
  EXPECT_EQ(read.nodeKind, model.nodeKind);
  EXPECT_EQ(read.rigidGroup, model.rigidGroup);
  EXPECT_EQ(read.rigidGroupNames, model.rigidGroupNames);
  EXPECT_EQ(read.loadGroup, model.loadGroup);
  EXPECT_EQ(read.loadGroupNames, model.loadGroupNames);
  EXPECT_EQ(read.slidingSurface, model.slidingSurface);
  EXPECT_EQ(read.slidingDistance, model.slidingDistance);
  EXPECT_EQ(read.elasticAnchorStiffness, model.elasticAnchorStiffness);
  ASSERT_EQ(read.slidingSurfaces.size(), model.slidingSurfaces.size());
  for (std::size_t s = 0; s < model.slidingSurfaces.size(); ++s) {
    EXPECT_EQ(read.slidingSurfaces[s].name, model.slidingSurfaces[s].name) << "sliding surface " << s;
    EXPECT_EQ(read.slidingSurfaces[s].brickOrigin, model.slidingSurfaces[s].brickOrigin) << "sliding surface " << s;
    EXPECT_EQ(read.slidingSurfaces[s].background, model.slidingSurfaces[s].background) << "sliding surface " << s;
    EXPECT_EQ(read.slidingSurfaces[s].origin, model.slidingSurfaces[s].origin) << "sliding surface " << s;
    EXPECT_EQ(read.slidingSurfaces[s].spacing, model.slidingSurfaces[s].spacing) << "sliding surface " << s;
    EXPECT_EQ(read.slidingSurfaces[s].values, model.slidingSurfaces[s].values) << "sliding surface " << s;
  }
  ASSERT_EQ(read.boundSurfaces.size(), model.boundSurfaces.size());
  for (std::size_t b = 0; b < model.boundSurfaces.size(); ++b) {
    EXPECT_EQ(read.boundSurfaces[b].name, model.boundSurfaces[b].name) << "surface " << b;
    EXPECT_EQ(read.boundSurfaces[b].element, model.boundSurfaces[b].element) << "surface " << b;
    EXPECT_EQ(read.boundSurfaces[b].weights, model.boundSurfaces[b].weights) << "surface " << b;
    EXPECT_EQ(read.boundSurfaces[b].triangles, model.boundSurfaces[b].triangles) << "surface " << b;
    EXPECT_TRUE(read.boundSurfaces[b].blend.empty()) << "surface " << b;
  }
  EXPECT_EQ(read.inputHash, model.inputHash);
}

TEST(ModelFile, ABlendedSurfaceIsKeptAndAWrongBlendIsNamed) {
  const auto folder = freshFolder("blend");
  SolverModel model = richModel();
  BoundSurface& surface = model.boundSurfaces[0];
  const std::size_t V = surface.element.size();
  surface.blend.elements.assign(V, {-1, -1, -1, -1, -1, -1, -1, -1});
  surface.blend.weights.assign(V, {0, 0, 0, 0, 0, 0, 0, 0});
  for (std::size_t v = 0; v < V; v += 2) {
    surface.blend.elements[v] = {surface.element[v], std::int32_t(v % model.elementCount()), -1, -1, -1, -1, -1, -1};
    if (surface.blend.elements[v][1] == surface.element[v]) surface.blend.elements[v][1] = -1;
    surface.blend.weights[v] = {surface.blend.elements[v][1] < 0 ? 1.0 : 0.625,
                                surface.blend.elements[v][1] < 0 ? 0.0 : 0.375,
                                0,
                                0,
                                0,
                                0,
                                0,
                                0};
  }
  validateModel(model, "blended model");
  writeModel(folder / "model.h5", model);
  const SolverModel read = readModel(folder / "model.h5");
  EXPECT_EQ(read.boundSurfaces[0].blend.elements, surface.blend.elements);
  EXPECT_EQ(read.boundSurfaces[0].blend.weights, surface.blend.weights);

  SolverModel wrong = model;
  wrong.boundSurfaces[0].blend.elements[4][0] = std::int32_t(model.elementCount());
  const std::string outOfRange = test::errorMessageOf([&] { validateModel(wrong, "m.h5"); });
  EXPECT_NE(outOfRange.find(
                fmt::format("m.h5: surface 'skin': vertex 4 is blended with element {}, but there are {} elements",
                            model.elementCount(), model.elementCount())),
            std::string::npos)
      << outOfRange;
  wrong = model;
  wrong.boundSurfaces[0].blend.weights.pop_back();
  EXPECT_NE(test::errorMessageOf([&] { validateModel(wrong, "m.h5"); }).find("blend weights for"), std::string::npos);
}

TEST(ModelFile, ErrorsNameTheFileAndTheField) {
  const auto folder = freshFolder("errors");
  SolverModel model = makeBoxModel({});
  model.elementNodes[3][5] = 9999;
  const std::string badNode = test::errorMessageOf([&] { validateModel(model, "m.h5"); });
  EXPECT_NE(badNode.find("m.h5"), std::string::npos) << badNode;
  EXPECT_NE(badNode.find("elements/nodes row 3"), std::string::npos) << badNode;

  model = makeBoxModel({});
  model.kappa[2] = -1;
  EXPECT_NE(test::errorMessageOf([&] { validateModel(model, "m.h5"); }).find("element 2"), std::string::npos);

  model = makeBoxModel({});
  testing::prepareNodeArrays(model);
  model.nodeKind[0] = NodeKindCode::Sliding;  // but no surface
  EXPECT_NE(test::errorMessageOf([&] { validateModel(model, "m.h5"); }).find("sliding node 0"), std::string::npos);

  {
    TableFile file(folder / "other.h5", TableFile::Mode::Create);
    file.write<double>("x", {1.0}, {1});
  }
  const std::string notModel = test::errorMessageOf([&] { readModel(folder / "other.h5"); });
  EXPECT_NE(notModel.find("not a hexflesh model"), std::string::npos) << notModel;
  EXPECT_NE(test::errorMessageOf([&] { readModel(folder / "missing.h5"); }).find("no such file"), std::string::npos);
}

// docs/solver.md: at most 64 muscles, 31 rigid groups, 16 load groups and 16 sliding surfaces. A model
// at every limit runs, and its last muscle, group and surface act; one more of any is refused by name.
TEST(ModelFile, AModelAtTheGroupMuscleAndSurfaceLimitsRunsAndOneMoreIsRefused) {
  SolverModel model = makeBoxModel({{4, 2, 2}, {1, 1, 1}, {0, 0, 0}, 0.1, 1.0, 1e-3});
  testing::prepareNodeArrays(model);
  for (int m = 0; m < 64; ++m) model.muscles.push_back({fmt::format("m{}", m), 0.01});
  model.fibres = {{0, 63, 1.0, {0, 1, 0}}};
  for (int g = 0; g < 31; ++g) model.rigidGroupNames.push_back(fmt::format("g{}", g));
  for (int l = 0; l < 16; ++l) model.loadGroupNames.push_back(fmt::format("l{}", l));
  for (int s = 0; s < 16; ++s)
    model.slidingSurfaces.push_back(sampleDistanceField(fmt::format("s{}", s), {-1, -1, -1}, {1, 1, 1}, {7, 5, 4},
                                                        [s](double, double, double z) { return z - (15 - s); }));
  const std::int32_t driven = findNode(model, 0, 0, 0), pushed = findNode(model, 4, 2, 2);
  std::vector<std::int32_t> sliding;
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    if (model.nodeIjk[n][0] == 0) model.nodeKind[n] = NodeKindCode::Rigid;  // fixed, but for `driven`
    if (model.nodeIjk[n][0] > 0 && model.nodeIjk[n][2] == 0) {
      model.nodeKind[n] = NodeKindCode::Sliding;  // on the last surface, the plane z = 0 (surface s: z = 15 − s)
      model.slidingSurface[n] = 15;
      sliding.push_back(std::int32_t(n));
    }
  }
  model.rigidGroup[driven] = 30;
  model.loadGroup[pushed] = 15;
  validateModel(model, "at the limits");

  Scenario scenario = parseScenario(R"({"gravity": [0, 0, -1], "activations": {"m63": [[0, 1]]},
      "prescribed": {"g30": [[0, 0, 0, 0], [1, 0, 0, 1]]}, "loads": {"l15": [[0, 0.001, 0, 0]]}})",
                                    "limits.json");
  Solver solver(model, scenario, BackendKind::Cpu);
  // At rest only the fibre of muscle 63 is stressed: uniaxially, by its maximum stress.
  const Frame rest = solver.stepWithFrame();
  EXPECT_NEAR(rest.diagnostics.vonMises[0], 0.01, 1e-8);
  for (std::size_t e = 1; e < model.elementCount(); ++e) EXPECT_EQ(rest.diagnostics.vonMises[e], 0.0f) << e;
  solver.advance(19);
  const auto u = solver.displacements();
  EXPECT_NEAR(u[driven][2], 20 * solver.timeStep(), 1e-7) << "rigid group 30 follows its curve";
  EXPECT_GT(u[pushed][0], 0.0) << "load group 15 pushes along +x";
  for (std::int32_t n : sliding) EXPECT_NEAR(u[n][2], 0.0, 1e-6) << "node " << n << " keeps to surface 15";
  EXPECT_LT(u[pushed][2], -1e-4) << "gravity pulls the nodes off the plane";

  auto refusal = [&](const std::function<void(SolverModel&)>& addOne) {
    SolverModel beyond = model;
    addOne(beyond);
    return test::errorMessageOf([&] { Solver(beyond, Scenario{}, BackendKind::Cpu); });
  };
  EXPECT_EQ(refusal([](SolverModel& m) {
              m.muscles.push_back({"m64", 0.01});
            }),
            "the model has 65 muscles; the solver handles at most 64");
  EXPECT_EQ(refusal([](SolverModel& m) { m.rigidGroupNames.push_back("g31"); }),
            "the model has 32 rigid groups; the solver handles at most 31");
  EXPECT_EQ(refusal([](SolverModel& m) { m.loadGroupNames.push_back("l16"); }),
            "the model has 17 load groups; the solver handles at most 16");
  EXPECT_EQ(refusal([](SolverModel& m) { m.slidingSurfaces.push_back(m.slidingSurfaces[0]); }),
            "the model has 17 sliding surfaces; the solver handles at most 16");
}

TEST(ScenarioFile, CurvesInterpolateAndMistakesAreNamed) {
  const Scenario scenario = parseScenario(R"({"duration": 2, "damping": 0.5, "gravity": [0, 0, -0.01],
      "activations": {"frontalis": [[0, 0], [1, 1], [3, 0.5]]},
      "prescribed": {"jaw": [[1, 0, 0, 0], [2, 0, -2, 4]]}})",
                                          "s.json");
  const PiecewiseLinearCurve& activation = scenario.activations.at("frontalis");
  EXPECT_DOUBLE_EQ(activation.at(-1)[0], 0.0);
  EXPECT_DOUBLE_EQ(activation.at(0.25)[0], 0.25);
  EXPECT_DOUBLE_EQ(activation.at(2)[0], 0.75);
  EXPECT_DOUBLE_EQ(activation.at(9)[0], 0.5);
  const auto jaw = scenario.prescribed.at("jaw").at(1.5);
  EXPECT_DOUBLE_EQ(jaw[1], -1.0);
  EXPECT_DOUBLE_EQ(jaw[2], 2.0);
  EXPECT_DOUBLE_EQ(scenario.gravity[2], -0.01);

  EXPECT_NE(test::errorMessageOf([] { parseScenario(R"({"dampng": 1})", "s.json"); }).find("unknown key 'dampng'"),
            std::string::npos);
  EXPECT_NE(test::errorMessageOf([] {
              parseScenario(R"({"activations": {"m": [[1, 0], [0, 1]]}})", "s.json");
            }).find("activations.m"),
            std::string::npos);
  EXPECT_NE(test::errorMessageOf([] {
              parseScenario(R"({"activations": {"m": [[0, 2]]}})", "s.json");
            }).find("outside [0, 1]"),
            std::string::npos);
  EXPECT_NE(test::errorMessageOf([] { parseScenario("{not json", "s.json"); }).find("not valid JSON"),
            std::string::npos);

  const SolverModel model = makeSkinBlockModel({4, 4, 3}, 0.5);
  Scenario unknownMuscle;
  unknownMuscle.activations["frontalis"] = activation;
  const std::string message = test::errorMessageOf([&] { Solver(model, unknownMuscle, BackendKind::Cpu); });
  EXPECT_NE(message.find("muscle 'frontalis' is not in the model (it has: muscle)"), std::string::npos) << message;
}

// Issue 18, item 9: every error about a scenario, from its parse, its checks or the names its curves give
// the model, starts with the scenario file's path and names the key or curve at fault.
TEST(ScenarioFile, EveryErrorNamesTheFileAndTheField) {
  const auto folder = freshFolder("scenario-errors");
  const auto path = folder / "run.json";
  const std::string file = path.string();
  const SolverModel model = richModel();  // muscle "muscle", rigid group "jaw", load group "tip"
  // The error of a scenario file holding `text`, read and then given to a Solver of `model`.
  auto errorOf = [&](const std::string& text) {
    std::ofstream(path) << text;
    return test::errorMessageOf([&] { Solver(model, readScenario(path), BackendKind::Cpu); });
  };
  auto expectNamed = [&](const std::string& text, const std::string& field, const std::string& what) {
    const std::string message = errorOf(text);
    EXPECT_EQ(message.rfind(file + ": " + field, 0), 0u) << text << " gave: " << message;
    EXPECT_NE(message.find(what), std::string::npos) << text << " gave: " << message;
  };
  // Names that are not in the model, with the names it has.
  expectNamed(R"({"activations": {"frontalis": [[0, 0], [1, 1]]}})", "activations.frontalis",
              "muscle 'frontalis' is not in the model (it has: muscle)");
  expectNamed(R"({"prescribed": {"mandible": [[0, 0, 0, 0]]}})", "prescribed.mandible",
              "rigid group 'mandible' is not in the model (it has: jaw)");
  expectNamed(R"({"loads": {"chin": [[0, 0, 0, 1]]}})", "loads.chin",
              "load group 'chin' is not in the model (it has: tip)");
  // Values out of range or of the wrong kind.
  expectNamed(R"({"timeStep": -1})", "timeStep", "-1 must be >= 0 ms");
  expectNamed(R"({"safetyFactor": 2})", "safetyFactor", "2 must be in (0, 1]");
  expectNamed(R"({"duration": "long"})", "duration", "must be a number (saw \"long\")");
  expectNamed(R"({"steps": 2.5})", "steps", "must be an integer");
  expectNamed(R"({"steps": 18446744073709551615})", "steps", "must be an integer in [0, 9007199254740992]");
  expectNamed(R"({"massScaling": 1})", "massScaling", "must be true or false");
  expectNamed(R"({"gravity": [0, 0]})", "gravity", "must be [gx, gy, gz]");
  expectNamed(R"({"activations": {"muscle": [[0, 0.5], [1, 1.5]]}})", "activations.muscle",
              "the activation of muscle 'muscle' at 1 ms is 1.5, outside [0, 1]");
  expectNamed(R"({"activations": {"muscle": [[1, 0], [1, 1]]}})", "activations.muscle", "knot times must increase");
  expectNamed(R"({"loads": {"tip": [[0, 0, 0]]}})", "loads.tip", "each knot must be [time, x, y, z]");
  expectNamed(R"({"prescribed": {"jaw": [[0, 0, 0, "up"]]}})", "prescribed.jaw",
              "knots must hold numbers (saw \"up\")");
  // The file as a whole.
  EXPECT_EQ(errorOf("[1, 2]"), file + ": the scenario must be a JSON object");
  EXPECT_EQ(errorOf(R"({"dampng": 1})"), file + ": unknown key 'dampng'");
  EXPECT_EQ(errorOf("{").rfind(file + ": not valid JSON", 0), 0u);
  // A number beyond the double range is valid JSON that nlohmann::json refuses by another exception
  // (out_of_range), which escaped uncaught: found by fuzzing (tests/fuzz/corpus/scenario).
  const std::string overflow = errorOf(R"({"damping": 1e400})");
  EXPECT_EQ(overflow.rfind(file + ": not valid JSON", 0), 0u) << overflow;
  EXPECT_NE(overflow.find("number overflow parsing '1e400'"), std::string::npos) << overflow;
  EXPECT_EQ(test::errorMessageOf([&] { readScenario(folder / "missing.json"); }),
            (folder / "missing.json").string() + ": cannot open the scenario file");
  EXPECT_EQ(test::errorMessageOf([&] { readScenario(folder); }),
            folder.string() + ": is a directory, not a scenario file");
  {
    std::ofstream big(folder / "big.json");
    big << "{\"comment\": \"" << std::string(maxScenarioFileBytes, 'x') << "\"}";
  }
  EXPECT_NE(test::errorMessageOf([&] { readScenario(folder / "big.json"); }).find("big.json: more than 16 MiB"),
            std::string::npos);
  // A scenario read from a file keeps its path for the checks made later (hexflesh-simulate checks again
  // after the command line's overrides, and counts the steps once the time step is known).
  std::ofstream(path) << R"({"duration": 1e300})";
  const Scenario farOff = readScenario(path);
  EXPECT_EQ(farOff.source, file);
  const std::string tooLong = test::errorMessageOf([&] { (void)farOff.stepCount(1e-3); });
  EXPECT_EQ(tooLong.rfind(file + ": duration: 1e+300 ms at a time step of 0.001 ms would be 1e+303 steps", 0), 0u)
      << tooLong;
  Scenario overridden = farOff;
  overridden.damping = -1;
  EXPECT_EQ(test::errorMessageOf([&] { overridden.check(); }), file + ": damping: -1 must be >= 0 per ms");
  // One built in code says "scenario".
  Scenario inCode;
  inCode.hourglassCoefficient = -2;
  EXPECT_EQ(test::errorMessageOf([&] { inCode.check(); }), "scenario: hourglassCoefficient: -2 must be >= 0");
}

TEST(ScenarioFile, StepsAndFrameIntervalOfARun) {
  Scenario scenario;
  EXPECT_EQ(scenario.stepCount(0.1), 1);  // neither duration nor steps: one step
  scenario.duration = 1.0;
  EXPECT_EQ(scenario.stepCount(0.1), 10);
  EXPECT_EQ(scenario.stepCount(0.3), 4);
  scenario.duration = 1e-15;  // below a billionth of a step: one step (it used to give 0 and a frame every 0)
  EXPECT_EQ(scenario.stepCount(0.1), 1);
  scenario.steps = 7;  // steps win over duration
  EXPECT_EQ(scenario.stepCount(0.1), 7);
  EXPECT_EQ(scenario.frameEverySteps(0.1, 7), 7);  // no frame interval: the first and last frames only
  scenario.frameInterval = 0.32;
  EXPECT_EQ(scenario.frameEverySteps(0.1, 7), 3);  // 3.2 rounded to the nearest
  scenario.frameInterval = 0.01;
  EXPECT_EQ(scenario.frameEverySteps(0.1, 7), 1);
  scenario.frameInterval = 1e300;  // longer than any run: not a frame every step (llround's overflow did that)
  EXPECT_EQ(scenario.frameEverySteps(0.1, 7), Scenario::maxSteps);
}

/// A bound surface as model.h5 stores it (docs/solver.md, "Bound visual surfaces"), read from the file
/// itself rather than through readModel.
struct StoredSurface {
  std::string name;
  std::vector<std::int32_t> element, blendElements;  ///< V; V x 8 or empty
  std::vector<double> weights, blendWeights;         ///< V x 3; V x 8 or empty
  std::size_t triangles = 0;
};

std::vector<StoredSurface> readStoredSurfaces(const TableFile& file) {
  std::vector<StoredSurface> surfaces;
  const auto names = file.readStrings("surfaces/names");
  for (std::size_t b = 0; b < names.size(); ++b) {
    const std::string group = fmt::format("surfaces/{}/", b);
    StoredSurface surface{names[b], file.read<std::int32_t>(group + "element"),
                          {},       file.read<double>(group + "weights"),
                          {},       std::size_t(file.shape(group + "triangles").at(0))};
    if (file.exists(group + "blend_elements")) {
      surface.blendElements = file.read<std::int32_t>(group + "blend_elements");
      surface.blendWeights = file.read<double>(group + "blend_weights");
    }
    surfaces.push_back(std::move(surface));
  }
  return surfaces;
}

/// x(p) = Σ_c N_c(t) (X_c + u_c) over the corners of element e (docs/solver.md, eq. 6): t_i = 1 − w_i,
/// N_c = Π_i (t_i if corner c is on the far side of axis i, else 1 − t_i), the corners in the VTK order
/// the format documents. `nodes` and `hexahedra` are sim.h5's mesh, `u` one frame of its displacements.
std::array<double, 3> trilinearPoint(const std::vector<double>& nodes, const std::vector<std::int32_t>& hexahedra,
                                     const float* u, std::size_t e, const double* w) {
  static const int far[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  std::array<double, 3> x{0, 0, 0};
  for (int c = 0; c < 8; ++c) {
    double N = 1;
    for (int i = 0; i < 3; ++i) N *= far[c][i] ? 1 - w[i] : w[i];
    const std::size_t node = std::size_t(hexahedra[e * 8 + c]);
    for (int i = 0; i < 3; ++i) x[i] += N * (nodes[node * 3 + i] + double(u[node * 3 + i]));
  }
  return x;
}

/// Every vertex of `surface` in the frame of displacements `u`: eq. 6 in its element, or for a blended
/// vertex Σ_e β_e x_e(p), x_e being eq. 6 in element e with the weights of the rest position p.
std::vector<std::array<double, 3>> referenceVertices(const StoredSurface& surface, const std::vector<double>& nodes,
                                                     const std::vector<std::int32_t>& hexahedra,
                                                     const std::array<double, 3>& voxelSize, const float* u) {
  const std::vector<float> rest(nodes.size(), 0.0f);
  std::vector<std::array<double, 3>> vertices(surface.element.size());
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    const std::size_t bound = std::size_t(surface.element[v]);
    if (surface.blendElements.empty() || surface.blendElements[v * 8] < 0) {
      vertices[v] = trilinearPoint(nodes, hexahedra, u, bound, &surface.weights[v * 3]);
      continue;
    }
    const auto p = trilinearPoint(nodes, hexahedra, rest.data(), bound, &surface.weights[v * 3]);
    vertices[v] = {0, 0, 0};
    for (int s = 0; s < 8; ++s) {
      const std::int32_t e = surface.blendElements[v * 8 + s];
      if (e < 0) continue;
      const std::size_t first = std::size_t(hexahedra[std::size_t(e) * 8]);
      double w[3];
      for (int i = 0; i < 3; ++i) w[i] = 1 - (p[i] - nodes[first * 3 + i]) / voxelSize[i];
      const auto q = trilinearPoint(nodes, hexahedra, u, std::size_t(e), w);
      for (int i = 0; i < 3; ++i) vertices[v][i] += surface.blendWeights[v * 8 + s] * q[i];
    }
  }
  return vertices;
}

TEST(Simulate, WritesFramesXdmfObjSequenceAndPointCache) {
  const auto folder = freshFolder("run");
  SolverModel model = richModel();
  // Beside the skin, whose vertices sit on nodes, a surface of vertices inside and outside their
  // elements (weights in [-0.2, 1.2]), every third one blended over two elements, so that every corner's
  // shape function counts.
  BoundSurface probe;
  probe.name = "probe";
  const std::size_t E = model.elementCount();
  for (std::size_t v = 0; v < 30; ++v) {
    probe.element.push_back(std::int32_t(v * 7 % E));
    probe.weights.push_back({-0.2 + 1.4 * double(v * 37 % 101) / 100, -0.2 + 1.4 * double(v * 53 % 101) / 100,
                             -0.2 + 1.4 * double(v * 71 % 101) / 100});
    const bool blended = v % 3 == 0;
    probe.blend.elements.push_back(
        {blended ? probe.element[v] : -1, blended ? std::int32_t((v * 7 + 9) % E) : -1, -1, -1, -1, -1, -1, -1});
    probe.blend.weights.push_back({blended ? 0.7 : 0.0, blended ? 0.3 : 0.0, 0, 0, 0, 0, 0, 0});
    if (v % 3 == 2) probe.triangles.push_back({std::int32_t(v - 2), std::int32_t(v - 1), std::int32_t(v)});
  }
  model.boundSurfaces.push_back(probe);
  validateModel(model, "run model");
  writeModel(folder / "model.h5", model);
  std::ofstream(folder / "scenario.json") << R"({"duration": 0.2, "frameInterval": 0.05, "damping": 1,
      "gravity": [0, 0, -0.01], "activations": {"muscle": [[0, 0], [0.1, 1]]},
      "prescribed": {"jaw": [[0, 0, 0, 0], [0.2, 0.01, 0, 0]]}, "loads": {"tip": [[0, 0, 0, 0.0001]]}})";
  SimulateOptions options = cpuRunIn(folder);
  options.exports.objFrames = true;
  const SimulationSummary summary = runSimulation(options);
  ASSERT_GE(summary.frames, 5);
  const std::size_t frames = static_cast<std::size_t>(summary.frames), N = model.nodeCount();

  const TableFile sim(folder / "sim" / "sim.h5", TableFile::Mode::Read);
  EXPECT_EQ(sim.stringAttribute("/", "format"), "hexflesh-sim");
  EXPECT_DOUBLE_EQ(sim.doubleAttribute("/", "timeStep").at(0), summary.timeStep);
  EXPECT_EQ(sim.shape("frames/displacement"), (std::vector<std::uint64_t>{frames, N, 3}));
  EXPECT_EQ(sim.shape("frames/vonMises"), (std::vector<std::uint64_t>{frames, E}));
  EXPECT_EQ(sim.shape("mesh/hexahedra"), (std::vector<std::uint64_t>{E, 8}));
  const auto times = sim.read<double>("frames/time");
  EXPECT_DOUBLE_EQ(times.front(), 0.0);
  EXPECT_NEAR(times.back(), 0.2, summary.timeStep);
  const auto kinetic = sim.read<double>("frames/kineticEnergy");
  EXPECT_GT(kinetic.back(), 0.0);
  // The driven group really moved: u_x of a jaw node at the last frame is the prescribed value.
  const auto displacement = sim.read<float>("frames/displacement");
  std::int32_t jawNode = -1;
  for (std::size_t n = 0; n < N && jawNode < 0; ++n)
    if (model.rigidGroup[n] == 0) jawNode = static_cast<std::int32_t>(n);
  ASSERT_GE(jawNode, 0);
  EXPECT_NEAR(displacement[((frames - 1) * N + jawNode) * 3], 0.01 * std::min(times.back(), 0.2) / 0.2, 1e-6);

  std::ifstream xdmf(folder / "sim" / "sim.xdmf");
  const std::string xdmfText((std::istreambuf_iterator<char>(xdmf)), std::istreambuf_iterator<char>());
  EXPECT_NE(xdmfText.find("CollectionType=\"Temporal\""), std::string::npos);
  EXPECT_NE(xdmfText.find(fmt::format("Name=\"frame{}\"", frames - 1)), std::string::npos);
  EXPECT_NE(xdmfText.find("sim.h5:/frames/displacement"), std::string::npos);

  // Every frame of every surface, recomputed from the binding in model.h5 and the mesh and displacements
  // in sim.h5: the PC2 cache holds them as float32 (to the rounding of the float, 4 ulps), the OBJ files
  // with 7 significant digits; and the rest OBJ beside the cache, the surface without displacement.
  const TableFile stored(folder / "model.h5", TableFile::Mode::Read);
  const auto surfaces = readStoredSurfaces(stored);
  ASSERT_EQ(surfaces.size(), 2u);
  const auto voxelSize = stored.doubleAttribute("/", "voxelSize");
  const auto nodes = sim.read<double>("mesh/nodes");
  const auto hexahedra = sim.read<std::int32_t>("mesh/hexahedra");
  for (const StoredSurface& surface : surfaces) {
    const std::size_t V = surface.element.size();
    const std::string cache = test::readText(folder / "sim" / "surfaces" / (surface.name + ".pc2"));
    ASSERT_EQ(cache.size(), 32 + frames * V * 12) << surface.name;
    std::int32_t version = 0, points = 0, samples = 0;
    float start = -1, rate = 0;
    std::memcpy(&version, cache.data() + 12, 4);
    std::memcpy(&points, cache.data() + 16, 4);
    std::memcpy(&start, cache.data() + 20, 4);
    std::memcpy(&rate, cache.data() + 24, 4);
    std::memcpy(&samples, cache.data() + 28, 4);
    EXPECT_EQ(cache.compare(0, 12, std::string("POINTCACHE2\0", 12)), 0);
    EXPECT_EQ(version, 1);
    EXPECT_EQ(points, std::int32_t(V));
    EXPECT_EQ(start, 0.0f);
    EXPECT_EQ(rate, 1.0f);
    EXPECT_EQ(samples, std::int32_t(frames));
    std::vector<float> cached(frames * V * 3);
    std::memcpy(cached.data(), cache.data() + 32, cached.size() * sizeof(float));

    std::size_t cacheMismatches = 0, objMismatches = 0;
    std::string firstMismatch;
    const std::vector<float> still(N * 3, 0.0f);
    for (std::size_t f = 0; f <= frames; ++f) {
      const bool rest = f == frames;  // after the frames, the rest OBJ
      const auto reference = referenceVertices(surface, nodes, hexahedra, {voxelSize[0], voxelSize[1], voxelSize[2]},
                                               rest ? still.data() : &displacement[f * N * 3]);
      std::vector<std::array<double, 3>> obj;
      std::size_t faces = 0;
      std::ifstream objFile(rest ? folder / "sim" / "surfaces" / (surface.name + ".obj")
                                 : folder / "sim" / "surfaces" / surface.name /
                                       fmt::format("{}_{:05d}.obj", surface.name, f));
      for (std::string line; std::getline(objFile, line);) {
        std::array<double, 3> p;
        if (std::sscanf(line.c_str(), "v %lf %lf %lf", &p[0], &p[1], &p[2]) == 3) obj.push_back(p);
        if (line.rfind("f ", 0) == 0) ++faces;
      }
      ASSERT_EQ(obj.size(), V) << surface.name << " frame " << f;
      EXPECT_EQ(faces, surface.triangles) << surface.name << " frame " << f;
      for (std::size_t v = 0; v < V; ++v)
        for (int i = 0; i < 3; ++i) {
          const double expected = reference[v][i];
          const float inCache = cached[((rest ? 0 : f) * V + v) * 3 + i];
          const bool cacheOk = rest || ::testing::internal::FloatingPoint<float>(inCache).AlmostEquals(
                                           ::testing::internal::FloatingPoint<float>(float(expected)));
          const bool objOk = std::abs(obj[v][i] - expected) <= 5e-7 * std::abs(expected) + 1e-12;
          cacheMismatches += !cacheOk;
          objMismatches += !objOk;
          if ((!cacheOk || !objOk) && firstMismatch.empty())
            firstMismatch = fmt::format("frame {} vertex {} axis {}: expected {:.9g}, PC2 {:.9g}, OBJ {:.9g}", f, v, i,
                                        expected, inCache, obj[v][i]);
        }
    }
    EXPECT_EQ(cacheMismatches, 0u) << surface.name << ", first: " << firstMismatch;
    EXPECT_EQ(objMismatches, 0u) << surface.name << ", first: " << firstMismatch;
    EXPECT_FALSE(std::filesystem::exists(folder / "sim" / "surfaces" / (surface.name + ".glb")))
        << "a glTF file without --gltf";
  }
}

/// W = μ/2 (J^(−2/3) tr C − 3) + κ/2 (J − 1)² of docs/solver.md, C = FᵀF.
double neoHookeanEnergyDensity(const testing::Matrix& F, double mu, double kappa) {
  const testing::Matrix C = testing::multiply(testing::transpose(F), F);
  const double J = testing::determinant(F);
  return 0.5 * mu * (std::pow(J, -2.0 / 3.0) * (C[0][0] + C[1][1] + C[2][2]) - 3) + 0.5 * kappa * (J - 1) * (J - 1);
}

double vonMisesOf(const testing::Matrix& s) {
  return std::sqrt(0.5 * ((s[0][0] - s[1][1]) * (s[0][0] - s[1][1]) + (s[1][1] - s[2][2]) * (s[1][1] - s[2][2]) +
                          (s[2][2] - s[0][0]) * (s[2][2] - s[0][0])) +
                   3 * (s[0][1] * s[0][1] + s[1][2] * s[1][2] + s[2][0] * s[2][0]));
}

// docs/solver.md, "Outputs": frames are written on writer threads while the solver steps on; the files
// are byte for byte those of writing each frame before the next step.
TEST(Simulate, TheWriterThreadWritesTheSameFilesAsWritingEachFrameInLine) {
  const auto folder = freshFolder("writer");
  writeModel(folder / "model.h5", richModel());
  std::ofstream(folder / "scenario.json") << R"({"duration": 0.3, "frameInterval": 0.01, "damping": 1,
      "gravity": [0, 0, -0.01], "activations": {"muscle": [[0, 0], [0.1, 1]]},
      "prescribed": {"jaw": [[0, 0, 0, 0], [0.2, 0.01, 0, 0]]}})";
  std::map<std::string, std::string> files[2];
  for (const bool inLine : {true, false}) {
    SimulateOptions options = cpuRunIn(folder);
    options.work = folder / (inLine ? "inline" : "thread");
    options.writeFramesInline = inLine;
    options.exports.objFrames = true;
    options.exports.gltf = true;
    EXPECT_GE(runSimulation(options).frames, 25);
    for (const auto& entry : std::filesystem::recursive_directory_iterator(options.work))
      if (entry.is_regular_file())
        files[inLine][entry.path().lexically_relative(options.work).string()] = test::readText(entry.path());
  }
  EXPECT_GT(files[0].size(), 25u);  // sim.h5, sim.xdmf, the PC2, glTF and OBJ files, the manifest
  ASSERT_EQ(files[0].size(), files[1].size());
  for (const auto& [name, bytes] : files[1]) {
    ASSERT_EQ(files[0].count(name), 1u) << name;
    EXPECT_TRUE(files[0][name] == bytes) << name << " differs";
  }
}

// docs/solver.md, "Outputs": the point cache and its rest surface always, an OBJ per frame only when asked.
TEST(Simulate, WritesObjFramesOnlyWhenAsked) {
  const auto folder = freshFolder("no-obj-frames");
  const SolverModel model = richModel();
  ASSERT_FALSE(model.boundSurfaces.empty());
  writeModel(folder / "model.h5", model);
  std::ofstream(folder / "scenario.json") << R"({"duration": 0.05, "frameInterval": 0.01})";
  EXPECT_GE(runSimulation(cpuRunIn(folder)).frames, 5);
  for (const BoundSurface& surface : model.boundSurfaces) {
    const auto surfaces = folder / "sim" / "surfaces";
    EXPECT_TRUE(std::filesystem::is_regular_file(surfaces / (surface.name + ".pc2"))) << surface.name;
    EXPECT_TRUE(std::filesystem::is_regular_file(surfaces / (surface.name + ".obj"))) << surface.name;
    EXPECT_FALSE(std::filesystem::exists(surfaces / surface.name)) << surface.name << ": OBJ frames, not asked for";
  }
}

TEST(Simulate, FrameEnergiesAndVonMisesAreTheHandComputedOnesOfPrescribedDeformations) {
  // Two elements of 1 x 0.8 x 0.6 mm of different materials, one with an active fibre, and every node
  // its own rigid group, so that the scenario prescribes the deformation of each frame: at rest
  // (frame 0), a homogeneous deformation F = I + H (frame 1), then two hourglass modes (frame 2).
  const auto folder = freshFolder("energies");
  const std::array<double, 3> h{1.0, 0.8, 0.6};
  SolverModel model = makeBoxModel({{2, 1, 1}, h, {0.5, -0.25, 1.0}, 0.02, 0.3, 1e-3});
  testing::prepareNodeArrays(model);
  const std::size_t N = model.nodeCount(), E = model.elementCount();
  for (std::size_t n = 0; n < N; ++n) {
    model.nodeKind[n] = NodeKindCode::Rigid;
    model.rigidGroup[n] = std::int32_t(n);
    model.rigidGroupNames.push_back(fmt::format("n{}", n));
  }
  const std::size_t fibred = model.elementIjk[0][0] == 1 ? 0 : 1;
  model.mu[fibred] = 0.05;
  model.kappa[fibred] = 0.8;
  const double maxStress = 0.05, weight = 0.8, activation = 0.75;
  const std::array<double, 3> a{1.0 / 3, 2.0 / 3, 2.0 / 3};
  model.muscles = {{"m", maxStress}};
  model.fibres = {{std::int32_t(fibred), 0, weight, a}};
  validateModel(model, "two elements");
  writeModel(folder / "model.h5", model);

  const double dt = 1.0 / 1024, hourglassCoefficient = 1.5, delta = 0.03, epsilon = -0.02;
  const testing::Matrix H{{{0.08, 0.03, -0.02}, {0.01, -0.05, 0.04}, {0.02, 0.0, 0.06}}};
  // u_x = δ (−1)^(j+k) and u_y = ε (−1)^(i+k): in each element the base vectors s_y s_z and ±s_x s_z, which
  // leave the centre unstrained.
  std::vector<std::array<double, 3>> homogeneous(N), hourglass(N);
  std::string prescribed;
  for (std::size_t n = 0; n < N; ++n) {
    const auto X = model.nodePosition(n);
    for (int i = 0; i < 3; ++i) homogeneous[n][i] = H[i][0] * X[0] + H[i][1] * X[1] + H[i][2] * X[2];
    const auto& ijk = model.nodeIjk[n];
    hourglass[n] = {(ijk[1] + ijk[2]) % 2 ? -delta : delta, (ijk[0] + ijk[2]) % 2 ? -epsilon : epsilon, 0};
    prescribed += fmt::format(R"({}"n{}": [[0, 0, 0, 0], [{}, {:.17g}, {:.17g}, {:.17g}], [{}, {:.17g}, {:.17g}, 0]])",
                              n ? ", " : "", n, dt, homogeneous[n][0], homogeneous[n][1], homogeneous[n][2], 2 * dt,
                              hourglass[n][0], hourglass[n][1]);
  }
  std::ofstream(folder / "scenario.json") << fmt::format(
      R"({{"steps": 2, "timeStep": {}, "frameInterval": {}, "hourglassCoefficient": {},
          "activations": {{"m": [[0, {}]]}}, "prescribed": {{{}}}}})",
      dt, dt, hourglassCoefficient, activation, prescribed);
  ASSERT_EQ(runSimulation(cpuRunIn(folder)).frames, 3);

  const TableFile sim(folder / "sim" / "sim.h5", TableFile::Mode::Read);
  EXPECT_EQ(sim.read<std::int64_t>("frames/step"), (std::vector<std::int64_t>{0, 1, 2}));
  const auto displacement = sim.read<float>("frames/displacement");
  for (std::size_t n = 0; n < N; ++n)
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(displacement[(N + n) * 3 + i], float(homogeneous[n][i])) << "node " << n;
      ASSERT_EQ(displacement[(2 * N + n) * 3 + i], float(hourglass[n][i])) << "node " << n;
    }
  const auto strain = sim.read<double>("frames/strainEnergy");
  const auto hourglassEnergy = sim.read<double>("frames/hourglassEnergy");
  const auto vonMises = sim.read<float>("frames/vonMises");

  // By hand: the element volume V, the strain energy V W(F) of each element, the Cauchy stress
  // σ = μ J^(−5/3) (B − tr B/3 I) + κ (J − 1) I plus T f⊗f along the deformed fibre f = Fa/|Fa|, and the
  // hourglass energy ½ k Σ_α |q_α|², q_α = Σ_c h_αc u_c, k = coefficient · μ · V · Σ_c |∇N_c|² / 18 with
  // ∇N_c = (s_x/4h_x, s_y/4h_y, s_z/4h_z) at the centre.
  const double V = h[0] * h[1] * h[2];
  const double gradientNormSquared = 8 * (1 / (16 * h[0] * h[0]) + 1 / (16 * h[1] * h[1]) + 1 / (16 * h[2] * h[2]));
  const double T = weight * activation * maxStress;
  testing::Matrix F = H;
  for (int i = 0; i < 3; ++i) F[i][i] += 1;
  std::array<double, 3> Fa{0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Fa[i] += F[i][j] * a[j];
  const double FaLength = std::hypot(Fa[0], Fa[1], Fa[2]);
  double strainOfF = 0, hourglassOfModes = 0;
  for (std::size_t e = 0; e < E; ++e) {
    strainOfF += V * neoHookeanEnergyDensity(F, model.mu[e], model.kappa[e]);
    testing::Matrix sigma = testing::neoHookeanCauchy(F, model.mu[e], model.kappa[e]);
    if (e == fibred)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) sigma[i][j] += T * Fa[i] * Fa[j] / (FaLength * FaLength);
    EXPECT_NEAR(vonMises[0 * E + e], e == fibred ? T : 0.0, 1e-6 * T) << "at rest, element " << e;
    EXPECT_NEAR(vonMises[1 * E + e], vonMisesOf(sigma), 1e-5 * vonMisesOf(sigma)) << "F, element " << e;
    EXPECT_NEAR(vonMises[2 * E + e], e == fibred ? T : 0.0, 1e-6 * T) << "hourglass modes, element " << e;

    const double k = hourglassCoefficient * model.mu[e] * V * gradientNormSquared / 18;
    for (int alpha = 0; alpha < 4; ++alpha) {
      std::array<double, 3> q{0, 0, 0};
      for (std::int32_t node : model.elementNodes[e]) {
        int sign[3];
        for (int i = 0; i < 3; ++i) sign[i] = 2 * (model.nodeIjk[node][i] - model.elementIjk[e][i]) - 1;
        const int base[4] = {sign[1] * sign[2], sign[0] * sign[2], sign[0] * sign[1], sign[0] * sign[1] * sign[2]};
        for (int i = 0; i < 3; ++i) q[i] += base[alpha] * hourglass[node][i];
      }
      hourglassOfModes += 0.5 * k * (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    }
  }
  ASSERT_GT(hourglassOfModes, 0.0);
  EXPECT_EQ(strain[0], 0.0);
  EXPECT_EQ(hourglassEnergy[0], 0.0);
  EXPECT_NEAR(strain[1], strainOfF, 1e-5 * strainOfF);
  // A homogeneous deformation has no hourglass part; what is left comes from rounding u to float.
  EXPECT_LT(hourglassEnergy[1], 1e-9 * strainOfF);
  // Nor do hourglass modes strain the centre, up to the rounding of the float sums.
  EXPECT_LT(strain[2], 1e-9 * hourglassOfModes);
  EXPECT_NEAR(hourglassEnergy[2], hourglassOfModes, 1e-6 * hourglassOfModes);
}

TEST(Simulate, StopsOnABlowUpNamingTheStepAndTheWorstElementAndKeepsTheFrames) {
  const auto folder = freshFolder("blowup");
  SolverModel model = makeBoxModel({{6, 4, 4}, {0.5, 0.5, 0.5}, {0, 0, 0}, 0.1, 1.0, 1e-3});
  writeModel(folder / "model.h5", model);
  // An absurd hourglass coefficient makes the hourglass modes far stiffer than the step allows.
  std::ofstream(folder / "scenario.json") << R"({"steps": 20000, "frameInterval": 0.01, "hourglassCoefficient": 10000,
      "gravity": [0.001, 0.002, -0.01]})";
  const std::string message = test::errorMessageOf([&] { runSimulation(cpuRunIn(folder)); });
  EXPECT_NE(message.find("blew up by step"), std::string::npos) << message;
  EXPECT_NE(message.find("worst element"), std::string::npos) << message;
  // The default limit is the bounding box's diagonal: sqrt(3² + 2² + 2²) = 4.123 mm.
  EXPECT_NE(message.find("one above 4.123 mm"), std::string::npos) << message;
  const TableFile sim(folder / "sim" / "sim.h5", TableFile::Mode::Read);
  EXPECT_GE(sim.shape("frames/time").at(0), 1u);
  EXPECT_TRUE(std::filesystem::exists(folder / "sim" / "sim.xdmf"));
}

TEST(Simulate, ABlowUpNamesTheFirstCheckedStepTheLowestNodePastTheLimitAndTheElementThatSpreadMost) {
  // A cantilever: a box hanging from its x = 0 face under gravity, with a custom limit of 0.02 mm that
  // its free end passes after some 50 steps. The reference steps the same model one step at a
  // time and finds, independently of the run's check, the first step any node passes the limit, the
  // lowest node past it by the next check (every 100 steps), and the element whose corners spread most.
  const auto folder = freshFolder("blowup-limit");
  SolverModel model = makeBoxModel({{6, 2, 2}, {0.5, 0.5, 0.5}, {0, 0, 0}, 0.01, 0.1, 1e-3});
  testing::prepareNodeArrays(model);
  for (std::size_t n = 0; n < model.nodeCount(); ++n)
    if (model.nodeIjk[n][0] == 0) model.nodeKind[n] = NodeKindCode::Rigid;
  writeModel(folder / "model.h5", model);
  const std::string scenarioText =
      R"({"steps": 20000, "frameInterval": 1000, "damping": 0, "gravity": [0, 0, -0.01], "blowupDisplacement": 0.02})";
  std::ofstream(folder / "scenario.json") << scenarioText;
  const std::string message = test::errorMessageOf([&] { runSimulation(cpuRunIn(folder)); });

  Solver reference(model, parseScenario(scenarioText, "scenario.json"), BackendKind::Cpu);
  std::int64_t first = -1, named = -1;
  std::int32_t lowest = std::numeric_limits<std::int32_t>::max();
  std::vector<std::array<double, 3>> u;
  for (std::int64_t step = 0; step < 20000 && named < 0; ++step) {
    reference.advance(1);
    u = reference.displacements();
    for (std::size_t n = 0; n < u.size(); ++n) {
      const double d2 = u[n][0] * u[n][0] + u[n][1] * u[n][1] + u[n][2] * u[n][2];
      if (d2 > 0.02 * 0.02) {
        if (first < 0) first = step;
        lowest = std::min(lowest, std::int32_t(n));
      }
    }
    if (first >= 0 && (step == 0 || (step + 1) % 100 == 0)) named = step;
  }
  ASSERT_GE(first, 10) << "the limit should take some steps to pass";
  ASSERT_GT(named, first) << "the check should come after the step that passed the limit";
  // The corner spread: the largest distance of an element's corner displacements from their mean.
  std::size_t worst = 0;
  double worstSpread = -1;
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    std::array<double, 3> mean{0, 0, 0};
    for (std::int32_t n : model.elementNodes[e])
      for (int a = 0; a < 3; ++a) mean[a] += u[n][a] / 8;
    double spread = 0;
    for (std::int32_t n : model.elementNodes[e])
      spread = std::max(spread, std::hypot(u[n][0] - mean[0], u[n][1] - mean[1], u[n][2] - mean[2]));
    if (spread > worstSpread) worstSpread = spread, worst = e;
  }
  EXPECT_NE(message.find(fmt::format("blew up by step {} ", named)), std::string::npos)
      << message << "\nfirst past " << first;
  EXPECT_NE(message.find(fmt::format("node {} has", lowest)), std::string::npos) << message;
  EXPECT_NE(message.find("one above 0.02 mm"), std::string::npos) << message;
  EXPECT_NE(message.find(fmt::format("worst element {} (voxel {} {} {}", worst, model.elementIjk[worst][0],
                                     model.elementIjk[worst][1], model.elementIjk[worst][2])),
            std::string::npos)
      << message;
  // By the check the nodes past the limit reach back from the free end (x = 3 mm) to x = 2 mm; the
  // hanging face never moves.
  EXPECT_GE(model.nodeIjk[std::size_t(lowest)][0], 4) << message;
}

}  // namespace
}  // namespace hexflesh::solver
