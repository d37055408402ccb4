// model.h5 and scenario files, and a whole hexflesh-simulate run: its outputs, and its stop on a
// blow-up.
#include <gtest/gtest.h>

#include <fmt/core.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "Scratch.h"
#include "SolverTestSupport.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/Simulation.h"
#include "hexflesh/solver/SimulationOutput.h"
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

TEST(ModelFile, WriteThenReadKeepsEveryField) {
  const auto folder = freshFolder("roundtrip");
  const SolverModel model = richModel();
  writeModel(folder / "model.h5", model);
  const SolverModel read = readModel(folder / "model.h5");
  EXPECT_EQ(read.frame.origin, model.frame.origin);
  EXPECT_EQ(read.frame.voxelSize, model.frame.voxelSize);
  EXPECT_EQ(read.frame.voxels, model.frame.voxels);
  EXPECT_EQ(read.nodeIjk, model.nodeIjk);
  EXPECT_EQ(read.elementNodes, model.elementNodes);
  EXPECT_EQ(read.elementIjk, model.elementIjk);
  EXPECT_EQ(read.mu, model.mu);
  EXPECT_EQ(read.kappa, model.kappa);
  EXPECT_EQ(read.density, model.density);
  ASSERT_EQ(read.muscles.size(), 1u);
  EXPECT_EQ(read.muscles[0].name, "muscle");
  EXPECT_EQ(read.muscles[0].maxStress, model.muscles[0].maxStress);
  ASSERT_EQ(read.fibres.size(), model.fibres.size());
  EXPECT_EQ(read.fibres.back().element, model.fibres.back().element);
  EXPECT_EQ(read.fibres.back().direction, model.fibres.back().direction);
  EXPECT_EQ(read.nodeKind, model.nodeKind);
  EXPECT_EQ(read.rigidGroup, model.rigidGroup);
  EXPECT_EQ(read.rigidGroupNames, model.rigidGroupNames);
  EXPECT_EQ(read.loadGroup, model.loadGroup);
  EXPECT_EQ(read.loadGroupNames, model.loadGroupNames);
  EXPECT_EQ(read.slidingSurface, model.slidingSurface);
  EXPECT_EQ(read.slidingDistance, model.slidingDistance);
  ASSERT_EQ(read.slidingSurfaces.size(), 1u);
  EXPECT_EQ(read.slidingSurfaces[0].counts, model.slidingSurfaces[0].counts);
  EXPECT_EQ(read.slidingSurfaces[0].origin, model.slidingSurfaces[0].origin);
  EXPECT_EQ(read.slidingSurfaces[0].values, model.slidingSurfaces[0].values);
  ASSERT_EQ(read.boundSurfaces.size(), 1u);
  EXPECT_EQ(read.boundSurfaces[0].element, model.boundSurfaces[0].element);
  EXPECT_EQ(read.boundSurfaces[0].weights, model.boundSurfaces[0].weights);
  EXPECT_EQ(read.boundSurfaces[0].triangles, model.boundSurfaces[0].triangles);
  EXPECT_TRUE(read.boundSurfaces[0].blend.empty());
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

TEST(Simulate, WritesFramesXdmfObjSequenceAndPointCache) {
  const auto folder = freshFolder("run");
  const SolverModel model = richModel();
  writeModel(folder / "model.h5", model);
  std::ofstream(folder / "scenario.json") << R"({"duration": 0.2, "frameInterval": 0.05, "damping": 1,
      "gravity": [0, 0, -0.01], "activations": {"muscle": [[0, 0], [0.1, 1]]},
      "prescribed": {"jaw": [[0, 0, 0, 0], [0.2, 0.01, 0, 0]]}, "loads": {"tip": [[0, 0, 0, 0.0001]]}})";
  SimulateOptions options;
  options.model = folder / "model.h5";
  options.work = folder / "sim";
  options.scenario = folder / "scenario.json";
  options.backend = BackendKind::Cpu;
  const SimulationSummary summary = runSimulation(options);
  ASSERT_GE(summary.frames, 5);
  const std::size_t frames = static_cast<std::size_t>(summary.frames), N = model.nodeCount(), E = model.elementCount();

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

  // PC2: header then frames × points × xyz float32.
  const BoundSurface& skin = model.boundSurfaces[0];
  std::ifstream cache(folder / "sim" / "surfaces" / "skin.pc2", std::ios::binary);
  char signature[12];
  std::int32_t version = 0, points = 0, samples = 0;
  float start = -1, rate = 0;
  cache.read(signature, 12);
  cache.read(reinterpret_cast<char*>(&version), 4);
  cache.read(reinterpret_cast<char*>(&points), 4);
  cache.read(reinterpret_cast<char*>(&start), 4);
  cache.read(reinterpret_cast<char*>(&rate), 4);
  cache.read(reinterpret_cast<char*>(&samples), 4);
  EXPECT_EQ(std::memcmp(signature, "POINTCACHE2\0", 12), 0);
  EXPECT_EQ(version, 1);
  EXPECT_EQ(points, static_cast<std::int32_t>(skin.element.size()));
  EXPECT_EQ(samples, static_cast<std::int32_t>(frames));
  EXPECT_EQ(std::filesystem::file_size(folder / "sim" / "surfaces" / "skin.pc2"), 32 + frames * points * 12);
  EXPECT_FALSE(std::filesystem::exists(folder / "sim" / "surfaces" / "skin.glb")) << "a glTF file without --gltf";

  // Frame 0 is the undeformed model: its OBJ vertices are the bound positions of eq. 6.
  std::ifstream obj(folder / "sim" / "surfaces" / "skin" / "skin_00000.obj");
  std::string line;
  std::size_t vertex = 0, faces = 0;
  while (std::getline(obj, line)) {
    if (line.rfind("v ", 0) == 0) {
      double x, y, z;
      std::sscanf(line.c_str(), "v %lf %lf %lf", &x, &y, &z);
      const auto rest = boundVertexRestPosition(model, skin, vertex++);
      EXPECT_NEAR(x, rest[0], 1e-6);
      EXPECT_NEAR(y, rest[1], 1e-6);
      EXPECT_NEAR(z, rest[2], 1e-6);
    } else if (line.rfind("f ", 0) == 0) {
      ++faces;
    }
  }
  EXPECT_EQ(vertex, skin.element.size());
  EXPECT_EQ(faces, skin.triangles.size());
  EXPECT_TRUE(
      std::filesystem::exists(folder / "sim" / "surfaces" / "skin" / fmt::format("skin_{:05d}.obj", frames - 1)));
}

TEST(Simulate, StopsOnABlowUpNamingTheStepAndTheWorstElementAndKeepsTheFrames) {
  const auto folder = freshFolder("blowup");
  SolverModel model = makeBoxModel({{6, 4, 4}, {0.5, 0.5, 0.5}, {0, 0, 0}, 0.1, 1.0, 1e-3});
  writeModel(folder / "model.h5", model);
  // An absurd hourglass coefficient makes the hourglass modes far stiffer than the step allows.
  std::ofstream(folder / "scenario.json") << R"({"steps": 20000, "frameInterval": 0.01, "hourglassCoefficient": 10000,
      "gravity": [0.001, 0.002, -0.01]})";
  SimulateOptions options;
  options.model = folder / "model.h5";
  options.work = folder / "sim";
  options.scenario = folder / "scenario.json";
  options.backend = BackendKind::Cpu;
  const std::string message = test::errorMessageOf([&] { runSimulation(options); });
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
  SimulateOptions options;
  options.model = folder / "model.h5";
  options.work = folder / "sim";
  options.scenario = folder / "scenario.json";
  options.backend = BackendKind::Cpu;
  const std::string message = test::errorMessageOf([&] { runSimulation(options); });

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
