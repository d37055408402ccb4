// The solver's physics beyond single elements, on every backend present, against references computed in
// the test: the total energy of an undamped run, the decay rate of mass-proportional damping, mass
// scaling from the requested step to sim.h5, and sliding nodes at face-scale coordinates (z ≈ 1550 mm)
// with the field at the assemble stage's default spacing, inside and beyond the field's box.
#include <gtest/gtest.h>

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "Scratch.h"
#include "SolverTestSupport.h"
#include "hexflesh/hdf5/TableFile.h"
#include "hexflesh/solver/Scenario.h"
#include "hexflesh/solver/Simulation.h"

namespace hexflesh::solver {
namespace {

using testing::fieldValue;
using testing::nodesWhere;
using testing::prepareNodeArrays;

class SolverPhysics : public ::testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override { HEXFLESH_SKIP_WITHOUT_DEVICE(GetParam()); }
};

TEST_P(SolverPhysics, AnUndampedBlockKeepsItsTotalEnergyWithinATenthOfAPercentOverTenThousandSteps) {
  // Central differences conserve ½ m v_{n−½}·v_{n+½} + W(u_n) exactly for a linear system, so what is
  // left is the material's nonlinearity and float rounding. Released from a smooth, non-affine
  // deformation (bending and twist) with strains of about 1% at the default step, the block below keeps
  // its total within 2.5e-4; 1e-3 leaves a margin and still fails a kinetic energy 1% off, or a velocity
  // update that loses a millionth per step. At four times the amplitude the nonlinearity takes it to
  // 1.9e-3, held to 4e-3.
  BoxModelOptions options;
  options.voxels = {4, 4, 4};
  options.mu = 0.1;
  options.kappa = 1.0;
  const SolverModel model = makeBoxModel(options);
  for (const auto& [amplitude, limit] : {std::pair{1.0, 1e-3}, std::pair{4.0, 4e-3}}) {
    Solver solver(model, Scenario{}, GetParam());  // no damping; the hourglass energy is part of the total
    solver.setState(testing::bentAndTwisted(model, amplitude));
    const Frame first = solver.stepWithFrame();
    const double initial = first.kineticEnergy + first.strainEnergy + first.hourglassEnergy;
    ASSERT_GT(first.strainEnergy, 0);
    double worst = 0, maxKinetic = 0;
    while (solver.stepIndex() < 10000) {
      solver.advance(99);
      const Frame frame = solver.stepWithFrame();
      const double total = frame.kineticEnergy + frame.strainEnergy + frame.hourglassEnergy;
      worst = std::max(worst, std::abs(total - initial) / initial);
      maxKinetic = std::max(maxKinetic, frame.kineticEnergy);
    }
    EXPECT_LE(worst, limit) << "amplitude x" << amplitude << ", of the initial " << initial << " mJ";
    EXPECT_GT(maxKinetic, 0.5 * initial) << "amplitude x" << amplitude;  // the energy went through kinetic
  }
}

TEST_P(SolverPhysics, MassProportionalDampingDecaysAFreeVibrationsAmplitudeAtHalfTheDampingRate) {
  // M ü + α M u̇ + K u = 0 damps every mode as exp(−α t / 2), whatever its frequency. One free cube in
  // its dilatation mode (u = ε (X − centre), a single mode by symmetry) at a small amplitude (linear),
  // stepped at a twentieth of the critical step so that a period spans some 60 steps. The central
  // difference form decays by sqrt((1 − αΔt/2)/(1 + αΔt/2)) a step: α/2 within 4e-6 here.
  BoxModelOptions options;
  options.voxels = {1, 1, 1};
  const SolverModel model = makeBoxModel(options);
  Scenario scenario;
  scenario.damping = 8.0;  // 1/ms: the amplitude falls by 2.9 over the five periods measured
  scenario.timeStep = estimateCriticalTimeStep(model).criticalStep / 20;
  Solver solver(model, scenario, GetParam());
  const double strain = 1e-3;
  std::vector<std::array<double, 3>> u(model.nodeCount());
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto X = model.nodePosition(n);
    u[n] = {strain * (X[0] - 0.5), strain * (X[1] - 0.5), strain * (X[2] - 0.5)};
  }
  solver.setState(u);
  const std::int32_t corner = findNode(model, 1, 1, 1);
  std::vector<double> history{u[std::size_t(corner)][0]};
  while (solver.stepIndex() < 440) {
    solver.advance(1);
    history.push_back(solver.displacements()[std::size_t(corner)][0]);
  }
  // Maxima, each refined by the parabola through it and its neighbours.
  std::vector<double> peakTime, peakValue;
  for (std::size_t i = 1; i + 1 < history.size(); ++i) {
    const double a = history[i - 1], b = history[i], c = history[i + 1];
    if (!(b > a && b >= c)) continue;
    const double shift = 0.5 * (a - c) / (a - 2 * b + c);
    peakTime.push_back((double(i) + shift) * solver.timeStep());
    peakValue.push_back(b - 0.25 * (a - c) * shift);
  }
  ASSERT_GE(peakTime.size(), 6u);
  // Measured: 3.9981 /ms against 4 (the parabolas' error); 1% fails a damping term 10% off.
  const double rate = std::log(peakValue.front() / peakValue.back()) / (peakTime.back() - peakTime.front());
  EXPECT_NEAR(rate, scenario.damping / 2, 0.01 * scenario.damping / 2)
      << peakTime.size() << " peaks from " << peakValue.front() << " to " << peakValue.back() << " mm";
}

TEST_P(SolverPhysics, SlidingNodesAtFaceScaleCoordinatesStayOnTheirFieldInsideAndBeyondItsBox) {
  // A 2 x 2 x 0.5 mm slab of 0.5 mm voxels whose bottom slides on a sphere of radius 20 mm topping out at
  // z = 1550.37 mm, where a float resolves only 1.2e-4 mm, with the field sampled as the assemble stage
  // samples it by default: every half voxel edge over the sliding nodes' box plus three voxel edges.
  // Gravity along x drags the slab 2.5 mm over the sphere, so that the nodes of its leading half leave
  // the field's box by up to 1 mm.
  const double voxel = 0.5, radius = 20.0, spacing = 0.5 * voxel, margin = 3 * voxel;
  const std::array<double, 3> centre{61.37, -87.93, 1550.37 - radius};
  BoxModelOptions options;
  options.voxels = {4, 4, 1};
  options.voxelSize = {voxel, voxel, voxel};
  options.origin = {centre[0] - 1.0, centre[1] - 1.0, 1550.37};
  options.mu = 0.02;
  options.kappa = 0.5;
  SolverModel model = makeBoxModel(options);
  prepareNodeArrays(model);
  auto sphere = [&](double x, double y, double z) {
    return std::sqrt((x - centre[0]) * (x - centre[0]) + (y - centre[1]) * (y - centre[1]) +
                     (z - centre[2]) * (z - centre[2])) -
           radius;
  };
  const auto bottom = nodesWhere(model, [](const auto& ijk) { return ijk[2] == 0; });
  std::array<double, 3> low{1e300, 1e300, 1e300}, high{-1e300, -1e300, -1e300};
  for (std::int32_t n : bottom)
    for (int axis = 0; axis < 3; ++axis) {
      low[axis] = std::min(low[axis], model.nodePosition(n)[axis]);
      high[axis] = std::max(high[axis], model.nodePosition(n)[axis]);
    }
  std::array<double, 3> origin{};
  std::array<std::int32_t, 3> counts{};
  // Whole bricks of 8 samples from the low side, so that the box ends `margin` beyond the nodes on the
  // high side, which the slab is dragged out of.
  for (int axis = 0; axis < 3; ++axis) {
    counts[axis] = std::int32_t(std::ceil((high[axis] - low[axis] + 2 * margin) / spacing - 1e-9)) + 1;
    counts[axis] = (counts[axis] + 7) / 8 * 8;
    origin[axis] = high[axis] + margin - (counts[axis] - 1) * spacing;
  }
  model.slidingSurfaces.push_back(sampleDistanceField("sphere", origin, {spacing, spacing, spacing}, counts, sphere));
  const SlidingSurfaceField& field = model.slidingSurfaces[0];
  for (std::int32_t n : bottom) {
    model.nodeKind[n] = NodeKindCode::Sliding;
    model.slidingSurface[n] = 0;
    model.slidingDistance[n] = fieldValue(field, model.nodePosition(n));  // as assemble records it
  }
  validateModel(model, "slab on a sphere");
  Scenario scenario;
  scenario.gravity = {0.05, 0.0, -0.02};
  Solver solver(model, scenario, GetParam());
  const std::int64_t steps = std::int64_t(10.0 / solver.timeStep());

  // On the field, the solver's float projection (relative to each node's anchor cell) should leave only
  // rounding: 4e-8 mm measured; projecting absolute float positions (1.2e-4 mm apart here) left 1.3e-5 mm. Off
  // the field's box it follows the border cells' linear extension. Against the sphere itself, inside
  // the box, the trilinear field errs by up to spacing² / (4 radius) (the sum of the two curvatures
  // times spacing² / 8), 7.8e-4 mm at this spacing; the nodes drift up to 4.0e-4 mm off the sphere.
  const double interpolation = spacing * spacing / (4 * radius);
  double farthestOut = 0;
  for (int round = 1; round <= 10; ++round) {
    solver.advance(steps / 10);
    const auto u = solver.displacements();
    for (std::int32_t n : bottom) {
      const auto X = model.nodePosition(n);
      const std::array<double, 3> p{X[0] + u[n][0], X[1] + u[n][1], X[2] + u[n][2]};
      const double out = p[0] - (field.origin[0] + (counts[0] - 1) * spacing);
      farthestOut = std::max(farthestOut, out);
      EXPECT_NEAR(fieldValue(field, p), model.slidingDistance[n], 1e-6)
          << "node " << n << ", " << out << " mm beyond the box, round " << round;
      if (out < 0) {
        EXPECT_NEAR(sphere(p[0], p[1], p[2]), sphere(X[0], X[1], X[2]), interpolation)
            << "node " << n << ", round " << round;
      }
    }
  }
  EXPECT_GT(farthestOut, 0.8) << "the slab should have left the field's box";
}

TEST_P(SolverPhysics, MassScalingRunsAStepAboveTheCriticalOneWithTheAnalyticAddedMassWhereUnscaledItBlowsUp) {
  // A cantilever of 0.5 mm voxels fixed at x = 0 whose two far layers are stiffer (κ = 8 and 20 MPa)
  // and set the critical step; a load bends its tip. Asked for 1.5 × the critical step with mass
  // scaling, each element whose own limit safetyFactor · L_e / c_e (c = sqrt((κ + 4μ/3)/ρ)) is below
  // the step gets (Δt / (safetyFactor · L_e / c_e))² its density: here the two far layers, by 2.78 and
  // 1.12. The run must record that mass in sim.h5, stay stable and settle where an unscaled run at the
  // default step settles (added mass changes the motion, not the equilibrium); the same step without
  // the added mass blows up.
  const auto folder = test::scratchFolder();
  BoxModelOptions options;
  options.voxels = {6, 2, 2};
  options.voxelSize = {0.5, 0.5, 0.5};
  SolverModel model = makeBoxModel(options);
  prepareNodeArrays(model);
  for (std::size_t e = 0; e < model.elementCount(); ++e)
    model.kappa[e] = model.elementIjk[e][0] == 5 ? 20.0 : model.elementIjk[e][0] == 4 ? 8.0 : 1.0;
  model.loadGroupNames = {"tip"};
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    if (model.nodeIjk[n][0] == 0) model.nodeKind[n] = NodeKindCode::Rigid;
    if (model.nodeIjk[n][0] == 6) model.loadGroup[n] = 0;
  }
  validateModel(model, "stiff-ended cantilever");
  writeModel(folder / "model.h5", model);

  const double length = 0.5 / std::sqrt(3.0), safety = 0.9, volume = 0.125;
  auto ownStep = [&](std::size_t e) {
    return length / std::sqrt((model.kappa[e] + 4.0 * model.mu[e] / 3.0) / model.density[e]);
  };
  double critical = 1e300;
  for (std::size_t e = 0; e < model.elementCount(); ++e) critical = std::min(critical, ownStep(e));
  const double step = 1.5 * critical;
  double mass = 0, added = 0;
  std::size_t scaled = 0;
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    const double factor = std::max(1.0, (step / (safety * ownStep(e))) * (step / (safety * ownStep(e))));
    mass += model.density[e] * volume;
    added += model.density[e] * volume * (factor - 1);
    scaled += factor > 1;
  }
  ASSERT_EQ(scaled, 8u);  // the two far layers, four elements each

  const double damping = 2.0, duration = 6.0;
  test::writeText(folder / "scenario.json",
                  fmt::format(R"({{"duration": {}, "frameInterval": 0.5, "timeStep": {:.17g}, "massScaling": true,
                      "damping": {}, "loads": {{"tip": [[0, 0, 0, -2e-4]]}}}})",
                              duration, step, damping));
  SimulateOptions simulate;
  simulate.model = folder / "model.h5";
  simulate.work = folder / "sim";
  simulate.scenario = folder / "scenario.json";
  simulate.backend = GetParam();
  const SimulationSummary summary = runSimulation(simulate);
  EXPECT_DOUBLE_EQ(summary.timeStep, step);

  const TableFile sim(folder / "sim" / "sim.h5", TableFile::Mode::Read);
  EXPECT_EQ(sim.doubleAttribute("/", "massScaling").at(0), 1.0);
  EXPECT_NEAR(sim.doubleAttribute("/", "addedMassFraction").at(0), added / mass, 1e-12);
  EXPECT_NEAR(sim.doubleAttribute("/", "criticalTimeStep").at(0), critical, 1e-12 * critical);
  EXPECT_DOUBLE_EQ(sim.doubleAttribute("/", "timeStep").at(0), step);
  // The step's nodes carry the added mass: their lumped masses sum to the scaled total.
  const Scenario scaledScenario = readScenario(folder / "scenario.json");
  Solver scaledSolver(model, scaledScenario, BackendKind::Cpu);
  double nodeMass = 0;
  for (double m : scaledSolver.data().nodeMass) nodeMass += m;
  EXPECT_NEAR(nodeMass, mass + added, 1e-12 * mass);

  // Stable: every frame's energy finite, and the tip settled where an unscaled run settles.
  const auto kinetic = sim.read<double>("frames/kineticEnergy"), strain = sim.read<double>("frames/strainEnergy");
  for (std::size_t f = 0; f < kinetic.size(); ++f) ASSERT_TRUE(std::isfinite(kinetic[f] + strain[f])) << "frame " << f;
  const auto displacement = sim.read<float>("frames/displacement");
  const std::size_t last = (kinetic.size() - 1) * model.nodeCount();
  Scenario reference;
  reference.damping = damping;
  reference.loads["tip"] = PiecewiseLinearCurve{{0.0}, {{0, 0, -2e-4}}};
  Solver unscaled(model, reference, BackendKind::Cpu);
  unscaled.advance(std::int64_t(std::llround(duration / unscaled.timeStep())));
  const auto settled = unscaled.displacements();
  const std::int32_t tip = findNode(model, 6, 1, 1);
  ASSERT_LT(settled[std::size_t(tip)][2], -0.01);
  EXPECT_NEAR(displacement[(last + std::size_t(tip)) * 3 + 2], settled[std::size_t(tip)][2],
              0.01 * std::abs(settled[std::size_t(tip)][2]));

  // Without the added mass the same step is unstable (the Solver refuses it, so step the backend).
  Solver unstable(model, reference, BackendKind::Cpu);
  StepLoads loads = unstable.loadsForStep(0, false);
  loads.timeStepSquared = static_cast<float>(step * step);
  for (int i = 0; i < 200; ++i) unstable.backend().step(loads);
  EXPECT_GE(unstable.blowupNode(), 0) << "1.5 x the critical step without mass scaling should blow up";
}

INSTANTIATE_TEST_SUITE_P(Backends, SolverPhysics, ::testing::ValuesIn(testing::testedBackends()), testing::backendName);

}  // namespace
}  // namespace hexflesh::solver
