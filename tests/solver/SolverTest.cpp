// The solver on small hand-built models, on every backend present, against analytic references:
// uniaxial stretch and simple shear, the patch test, the dilatational wave speed, energy conservation,
// an active muscle block's reaction force, sliding and rigid nodes, elastic anchors (a spring–mass
// oscillation and the weight they carry), and the critical time step.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <fmt/core.h>
#include <random>

#include "SolverTestSupport.h"
#include "hexflesh/util/Error.h"

namespace hexflesh::solver {
namespace {

using testing::forceSum;
using testing::nodesWhere;
using testing::prepareNodeArrays;
using testing::shearedBox;
using testing::stretchedBox;

class SolverOnBackend : public ::testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override { HEXFLESH_SKIP_WITHOUT_DEVICE(GetParam()); }
};

TEST_P(SolverOnBackend, UniaxialStretchMatchesTheAnalyticNeoHookeanStressAndForce) {
  const double mu = 0.1, kappa = 1.0, stretch = 1.15;
  const testing::UniaxialReference reference = testing::uniaxialStressReference(mu, kappa, stretch);
  for (std::int32_t n : {1, 4}) {
    const SolverModel model = stretchedBox(n, mu, kappa, stretch);
    Scenario scenario;
    scenario.damping = 8.0;  // near the critical damping of the block's lowest axial mode
    Solver solver(model, scenario, GetParam());
    solver.advance(static_cast<std::int64_t>(6.0 / solver.timeStep()));
    const Frame frame = solver.stepWithFrame();
    const auto far = nodesWhere(model, [&](const auto& ijk) { return ijk[0] == n; });
    const auto near = nodesWhere(model, [&](const auto& ijk) { return ijk[0] == 0; });
    const double area = double(n) * n;
    // Reaction force = P₁₁ A₀ = σ₁₁ λ_t² A₀.
    const double expectedForce = reference.axialCauchy * reference.lateralStretch * reference.lateralStretch * area;
    EXPECT_NEAR(forceSum(frame, far)[0], expectedForce, 0.005 * expectedForce) << n << " elements per side";
    EXPECT_NEAR(forceSum(frame, near)[0], -expectedForce, 0.005 * expectedForce);
    for (const ElementDiagnostics& element : solver.elementDiagnostics(frame.displacement)) {
      EXPECT_NEAR(element.cauchy[0], reference.axialCauchy, 0.005 * reference.axialCauchy);
      EXPECT_NEAR(element.cauchy[1], 0.0, 0.005 * reference.axialCauchy);
      EXPECT_NEAR(element.cauchy[2], 0.0, 0.005 * reference.axialCauchy);
    }
    // The width shrinks by the analytic lateral stretch.
    const double width =
        frame.displacement[findNode(model, n, n, n)].y - frame.displacement[findNode(model, n, 0, n)].y;
    EXPECT_NEAR(width, (reference.lateralStretch - 1.0) * n, 0.005 * std::abs(reference.lateralStretch - 1.0) * n);
  }
}

TEST_P(SolverOnBackend, SimpleShearMatchesTheAnalyticStressAndForce) {
  const double mu = 0.1, kappa = 1.0, shear = 0.2;
  for (std::int32_t n : {1, 4}) {
    Scenario scenario;
    const SolverModel model = shearedBox(n, mu, kappa, shear, scenario);
    Solver solver(model, scenario, GetParam());
    solver.advance(static_cast<std::int64_t>(4.0 / solver.timeStep()));
    const Frame frame = solver.stepWithFrame();
    // J = 1: σ = μ (B − I₁/3 I), so σ_xy = μγ, σ_xx = 2μγ²/3, σ_yy = σ_zz = −μγ²/3; P_xy = σ_xy.
    const double sxy = mu * shear;
    for (const ElementDiagnostics& element : solver.elementDiagnostics(frame.displacement)) {
      EXPECT_NEAR(element.cauchy[3], sxy, 0.005 * sxy);
      EXPECT_NEAR(element.cauchy[0], 2.0 * mu * shear * shear / 3.0, 0.005 * sxy);
      EXPECT_NEAR(element.cauchy[1], -mu * shear * shear / 3.0, 0.005 * sxy);
      EXPECT_NEAR(element.cauchy[2], -mu * shear * shear / 3.0, 0.005 * sxy);
    }
    const auto top = nodesWhere(model, [&](const auto& ijk) { return ijk[1] == n; });
    EXPECT_NEAR(forceSum(frame, top)[0], sxy * n * n, 0.005 * sxy * n * n) << n << " elements per side";
  }
}

TEST_P(SolverOnBackend, PatchTestAffineDisplacementGivesUniformStressNoHourglassForceAndBalancedInteriorNodes) {
  BoxModelOptions options;
  options.voxels = {4, 3, 5};
  options.voxelSize = {0.5, 0.6, 0.4};
  options.mu = 0.05;
  options.kappa = 1.5;
  const SolverModel model = makeBoxModel(options);
  const testing::Matrix F{{{1.1, 0.15, -0.05}, {0.02, 0.92, 0.1}, {-0.08, 0.05, 1.04}}};
  std::vector<std::array<double, 3>> u(model.nodeCount());
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto X = model.nodePosition(n);
    for (int i = 0; i < 3; ++i) u[n][i] = F[i][0] * X[0] + F[i][1] * X[1] + F[i][2] * X[2] - X[i] + 0.3;
  }
  Scenario scenario;
  Solver solver(model, scenario, GetParam());
  solver.setState(u);
  const Frame frame = solver.stepWithFrame();
  EXPECT_LT(frame.hourglassEnergy, 1e-9 * frame.strainEnergy);
  const testing::Matrix sigma = testing::neoHookeanCauchy(F, options.mu, options.kappa);
  for (const ElementDiagnostics& element : solver.elementDiagnostics(frame.displacement)) {
    EXPECT_NEAR(element.cauchy[0], sigma[0][0], 1e-4);
    EXPECT_NEAR(element.cauchy[3], sigma[0][1], 1e-4);
    EXPECT_NEAR(element.cauchy[4], sigma[1][2], 1e-4);
  }
  double largest = 0;
  for (const Vec4& f : frame.diagnostics.internalForce) largest = std::max(largest, double(std::abs(f.x)));
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto& ijk = model.nodeIjk[n];
    const bool interior = ijk[0] > 0 && ijk[0] < 4 && ijk[1] > 0 && ijk[1] < 3 && ijk[2] > 0 && ijk[2] < 5;
    if (!interior) continue;
    const Vec4& f = frame.diagnostics.internalForce[n];
    EXPECT_LT(std::sqrt(f.x * f.x + f.y * f.y + f.z * f.z), 1e-4 * largest) << "node " << n;
  }
}

TEST_P(SolverOnBackend, RigidRotationOfNinetyDegreesGivesNoInternalForceOrEnergy) {
  BoxModelOptions options;
  options.voxels = {3, 4, 2};
  options.mu = 0.1;
  options.kappa = 5.0;
  const SolverModel model = makeBoxModel(options);
  // 90° about z, then 90° about x, plus a translation: u = R X + t − X, large displacements everywhere.
  const testing::Matrix R{{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}}};
  std::vector<std::array<double, 3>> u(model.nodeCount());
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto X = model.nodePosition(n);
    for (int i = 0; i < 3; ++i) u[n][i] = R[i][0] * X[0] + R[i][1] * X[1] + R[i][2] * X[2] - X[i] + 1.5;
  }
  Solver solver(model, Scenario{}, GetParam());
  solver.setState(u);
  const Frame frame = solver.stepWithFrame();
  for (const Vec4& f : frame.diagnostics.internalForce)
    EXPECT_LT(std::sqrt(f.x * f.x + f.y * f.y + f.z * f.z), 1e-5);  // N; a 0.1% strain gives ~1e-3 here
  EXPECT_LT(frame.strainEnergy, 1e-9);
  EXPECT_LT(frame.hourglassEnergy, 1e-9);
}

TEST_P(SolverOnBackend, DilatationalWaveSpeedMatchesTheAnalyticSpeed) {
  // A column of 40 elements whose corners at y = 1 and z = 1 are the same nodes as at y = 0 and
  // z = 0: the field cannot vary across the column (periodic in y and z), so the motion is exactly
  // uniaxial strain and waves travel at c = sqrt((λ + 2μ)/ρ). Both end nodes are fixed; the column
  // starts in its first mode u = A sin(πX/L), whose period is 2L/c.
  const std::int32_t count = 40;
  // κ/μ = 2, where c² = (κ + 4μ/3)/ρ is 11% above (κ + μ)/ρ: a wrong shear term cannot hide in the
  // tolerance. The discrete first mode of 40 lumped elements is slow by 1 − sin(x)/x, x = π/80: 0.026%.
  const double h = 0.5, mu = 0.1, kappa = 0.2, density = 1e-3;
  SolverModel model;
  model.frame.voxelSize = {h, h, h};
  model.frame.voxels = {count, 1, 1};
  for (std::int32_t i = 0; i <= count; ++i) model.nodeIjk.push_back({i, 0, 0});
  for (std::int32_t e = 0; e < count; ++e) {
    std::array<std::int32_t, 8> corners{};
    for (int c = 0; c < 8; ++c) corners[c] = e + cornerOffset(c, 0);
    model.elementNodes.push_back(corners);
  }
  model.mu.assign(count, mu);
  model.kappa.assign(count, kappa);
  model.density.assign(count, density);
  prepareNodeArrays(model);
  model.nodeKind[0] = model.nodeKind[count] = NodeKindCode::Rigid;
  validateModel(model, "column");

  const double L = count * h, amplitude = 1e-3 * L;
  std::vector<std::array<double, 3>> u(model.nodeCount());
  for (std::int32_t i = 0; i <= count; ++i) u[i] = {amplitude * std::sin(M_PI * i * h / L), 0, 0};
  Solver solver(model, Scenario{}, GetParam());
  solver.setState(u);
  const std::int32_t middle = count / 2;
  // Upward zero crossings of the quarter-point node's velocity sign are awkward; use the middle
  // node's displacement: it crosses zero going down at T/4, 5T/4, ...
  std::vector<double> crossings;
  double previous = amplitude;
  while (crossings.size() < 5 && solver.stepIndex() < 100000) {
    solver.advance(1);
    const double value = solver.displacements()[middle][0];
    if ((previous > 0) != (value > 0)) {
      // Linear interpolation between the two steps.
      const double fraction = previous / (previous - value);
      crossings.push_back((solver.stepIndex() - 1 + fraction) * solver.timeStep());
    }
    previous = value;
  }
  ASSERT_EQ(crossings.size(), 5u);
  const double period = (crossings[4] - crossings[0]) / 2.0;  // four half periods
  const double measured = 2.0 * L / period;
  const double analytic = std::sqrt((kappa - 2.0 * mu / 3.0 + 2.0 * mu) / density);
  EXPECT_NEAR(measured, analytic, 0.002 * analytic);
}

TEST_P(SolverOnBackend, ActiveMuscleBlockFixedAtBothEndsPullsWithActiveStressTimesArea) {
  BoxModelOptions options;
  options.voxels = {6, 2, 3};
  options.voxelSize = {1.0, 0.8, 0.7};
  options.mu = 0.1;
  options.kappa = 1.0;
  SolverModel model = makeBoxModel(options);
  prepareNodeArrays(model);
  model.muscles = {{"a", 0.05}, {"b", 0.2}};
  for (std::size_t e = 0; e < model.elementCount(); ++e) {
    model.fibres.push_back({std::int32_t(e), 0, 0.8, {1, 0, 0}});
    model.fibres.push_back({std::int32_t(e), 1, 0.2, {1, 0, 0}});
  }
  for (std::size_t n = 0; n < model.nodeCount(); ++n)
    if (model.nodeIjk[n][0] == 0 || model.nodeIjk[n][0] == 6) model.nodeKind[n] = NodeKindCode::Rigid;
  validateModel(model, "muscle block");
  Scenario scenario;
  scenario.damping = 5.0;
  scenario.activations["a"] = PiecewiseLinearCurve{{0.0, 0.5}, {{0, 0, 0}, {1.0, 0, 0}}};
  scenario.activations["b"] = PiecewiseLinearCurve{{0.0, 0.5}, {{0, 0, 0}, {0.5, 0, 0}}};
  Solver solver(model, scenario, GetParam());
  solver.advance(static_cast<std::int64_t>(2.0 / solver.timeStep()));
  const Frame frame = solver.stepWithFrame();
  const double activeStress = 0.8 * 1.0 * 0.05 + 0.2 * 0.5 * 0.2;  // Σ weight × activation × max stress
  const double area = 2 * 0.8 * 3 * 0.7;
  const auto far = nodesWhere(model, [](const auto& ijk) { return ijk[0] == 6; });
  const auto near = nodesWhere(model, [](const auto& ijk) { return ijk[0] == 0; });
  EXPECT_NEAR(forceSum(frame, far)[0], activeStress * area, 0.01 * activeStress * area);
  EXPECT_NEAR(forceSum(frame, near)[0], -activeStress * area, 0.01 * activeStress * area);
}

TEST_P(SolverOnBackend, SlidingNodesKeepTheirSignedDistanceAndRigidNodesStayPut) {
  BoxModelOptions options;
  options.voxels = {4, 4, 2};
  options.mu = 0.02;
  options.kappa = 0.5;
  SolverModel model = makeBoxModel(options);
  prepareNodeArrays(model);
  // The bottom slides on a sphere of radius 20 mm centred below the block; the x = 0 face is rigid.
  const std::array<double, 3> centre{2.0, 2.0, -20.0};
  const double radius = 20.0;
  auto sphere = [&](double x, double y, double z) {
    return std::sqrt((x - centre[0]) * (x - centre[0]) + (y - centre[1]) * (y - centre[1]) +
                     (z - centre[2]) * (z - centre[2])) -
           radius;
  };
  model.slidingSurfaces.push_back(
      sampleDistanceField("sphere", {-1, -1, -1}, {0.05, 0.05, 0.05}, {141, 141, 41}, sphere));
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto& ijk = model.nodeIjk[n];
    if (ijk[0] == 0) {
      model.nodeKind[n] = NodeKindCode::Rigid;
    } else if (ijk[2] == 0) {
      const auto X = model.nodePosition(n);
      model.nodeKind[n] = NodeKindCode::Sliding;
      model.slidingSurface[n] = 0;
      model.slidingDistance[n] = sphere(X[0], X[1], X[2]);
    }
  }
  validateModel(model, "sliding block");
  Scenario scenario;
  scenario.gravity = {0.06, 0.03, -0.05};  // pushes into the sphere and along it
  scenario.damping = 1.0;
  Solver solver(model, scenario, GetParam());
  double maxSlide = 0;
  for (int round = 0; round < 6; ++round) {
    solver.advance(500);
    const auto u = solver.displacements();
    for (std::size_t n = 0; n < model.nodeCount(); ++n) {
      const auto X = model.nodePosition(n);
      if (model.nodeKind[n] == NodeKindCode::Sliding) {
        EXPECT_NEAR(sphere(X[0] + u[n][0], X[1] + u[n][1], X[2] + u[n][2]), model.slidingDistance[n], 1e-4)
            << "node " << n;
        maxSlide = std::max(maxSlide, std::hypot(u[n][0], u[n][1]));
      } else if (model.nodeKind[n] == NodeKindCode::Rigid) {
        EXPECT_EQ(u[n][0], 0.0);
        EXPECT_EQ(u[n][1], 0.0);
        EXPECT_EQ(u[n][2], 0.0);
      }
    }
  }
  EXPECT_GT(maxSlide, 0.01);  // the nodes did slide, so the check meant something
}

TEST_P(SolverOnBackend, TheCriticalStepIsTheStabilityLimitOfOneElementAndTheDefaultStepIsStable) {
  const Moduli moduli = moduliFromYoung(0.3, 0.49);  // nearly incompressible: κ dominates
  auto largestAfter = [&](const SolverModel& model, const std::vector<std::array<double, 3>>& u, double factor,
                          int steps) {
    Scenario scenario;
    Solver solver(model, scenario, GetParam());
    solver.setState(u);
    const double critical = solver.timeStepChoice().critical.criticalStep;
    // Step with Δt = factor × critical directly through the backend (the Solver refuses factor > 1).
    StepLoads loads = solver.loadsForStep(0, false);
    loads.timeStepSquared = static_cast<float>(factor * critical * factor * critical);
    for (int step = 0; step < steps; ++step) solver.backend().step(loads);
    std::vector<Vec4> state;
    solver.backend().getState(&state, nullptr);
    double largest = 0;
    for (const Vec4& v : state)
      largest = std::max(largest, std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)
                                      ? double(std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}))
                                      : 1e30);
    return largest;
  };
  // A single free element in its dilatation mode u_c = ε s_c, the mode whose frequency
  // ω = 2c sqrt(Σ 1/h_i²) the estimate is built on: stable just below the estimate, not just above.
  BoxModelOptions options;
  options.voxels = {1, 1, 1};
  options.voxelSize = {0.5, 0.5, 0.5};
  options.mu = moduli.mu;
  options.kappa = moduli.kappa;
  const SolverModel element = makeBoxModel(options);
  std::vector<std::array<double, 3>> dilatation(element.nodeCount());
  for (std::size_t n = 0; n < element.nodeCount(); ++n)
    for (int axis = 0; axis < 3; ++axis) dilatation[n][axis] = 1e-4 * (element.nodeIjk[n][axis] ? 1.0 : -1.0);
  EXPECT_LT(largestAfter(element, dilatation, 0.97, 2000), 2e-4);
  EXPECT_GT(largestAfter(element, dilatation, 1.03, 2000), 1.0);
  // A block perturbed at random stays bounded at the default step (0.9 x critical).
  options.voxels = {6, 5, 4};
  const SolverModel block = makeBoxModel(options);
  std::mt19937 random(3);
  std::uniform_real_distribution<double> noise(-1e-4, 1e-4);
  std::vector<std::array<double, 3>> u(block.nodeCount());
  for (auto& value : u) value = {noise(random), noise(random), noise(random)};
  EXPECT_LT(largestAfter(block, u, 0.9, 3000), 1e-3);
}

/// The top and bottom faces of a 4 × 4 × 4 block of 1 mm voxels on springs of `stiffness` MPa/mm: each
/// of their nodes holds a quarter of each of its faces (1 mm² inside, ½ on an edge, ¼ at a corner), so
/// the springs sum to stiffness × 32 mm², placed symmetrically about the block's centre.
SolverModel blockOnAnchoredTopAndBottom(double stiffness) {
  BoxModelOptions options;
  options.voxels = {4, 4, 4};
  options.mu = 0.1;
  options.kappa = 1.0;
  SolverModel model = makeBoxModel(options);
  prepareNodeArrays(model);
  model.elasticAnchorStiffness.assign(model.nodeCount(), 0.0);
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto& ijk = model.nodeIjk[n];
    if (ijk[2] != 0 && ijk[2] != 4) continue;
    const int edges = (ijk[0] == 0 || ijk[0] == 4) + (ijk[1] == 0 || ijk[1] == 4);
    model.elasticAnchorStiffness[n] = stiffness * (edges == 0 ? 1.0 : edges == 1 ? 0.5 : 0.25);
  }
  validateModel(model, "hanging block");
  return model;
}

TEST_P(SolverOnBackend, ABlockOnSoftAnchorSpringsOscillatesAtTheSpringMassFrequency) {
  // Springs far softer than the block (ω² = K/M = 0.05/ms², against its lowest elastic mode's
  // (πc/2L)² ≈ 170/ms²), symmetric about its centre, move it as a rigid body without rocking:
  // u(t) = (v₀/ω) sin ωt, ω = sqrt(K/M).
  const double stiffness = 1e-4;
  const SolverModel model = blockOnAnchoredTopAndBottom(stiffness);
  const double K = stiffness * 32, M = 1e-3 * 64, omega = std::sqrt(K / M);
  const std::array<double, 3> v0{0.01, -0.004, 0.007};  // mm/ms
  Scenario scenario;
  scenario.damping = 0;
  Solver solver(model, scenario, GetParam());
  solver.setState(std::vector<std::array<double, 3>>(model.nodeCount(), {0, 0, 0}),
                  std::vector<std::array<double, 3>>(model.nodeCount(), v0));
  const double dt = solver.timeStep();
  for (const double fraction : {0.25, 0.6, 1.1}) {  // of the period 2π/ω ≈ 28 ms
    const double t = fraction * 2 * M_PI / omega;
    solver.advance(static_cast<std::int64_t>(std::llround(t / dt)) - solver.stepIndex());
    const Frame frame = solver.stepWithFrame();
    // u₀ = 0 and u₋₁ = −Δt v₀: the central-difference solution is A sin(Ω t_n), A ≈ v₀/ω, Ω ≈ ω to O(ω²Δt²).
    const double phase = omega * frame.time;
    for (int axis = 0; axis < 3; ++axis) {
      double mean = 0;
      for (const Vec4& u : frame.displacement) mean += (axis == 0 ? u.x : axis == 1 ? u.y : u.z);
      mean /= double(frame.displacement.size());
      const double expected = v0[axis] / omega * std::sin(phase), amplitude = std::abs(v0[axis]) / omega;
      EXPECT_NEAR(mean, expected, 0.005 * amplitude) << "axis " << axis << " at " << frame.time << " ms";
    }
  }
}

TEST_P(SolverOnBackend, UnderGravityTheAnchorSpringsCarryTheWholeWeight) {
  // At rest the springs' force Σ k_n u_n balances the weight M g exactly, however the block sags.
  const double stiffness = 0.02;
  const SolverModel model = blockOnAnchoredTopAndBottom(stiffness);
  Scenario scenario;
  scenario.damping = 4.0;
  scenario.gravity = {0, 0, -9.81e-3};
  Solver solver(model, scenario, GetParam());
  solver.advance(static_cast<std::int64_t>(8.0 / solver.timeStep()));
  const Frame frame = solver.stepWithFrame();
  double spring = 0;
  for (std::size_t n = 0; n < model.nodeCount(); ++n)
    spring += model.elasticAnchorStiffness[n] * double(frame.displacement[n].z);
  const double weight = 1e-3 * 64 * 9.81e-3;  // g · mm/ms² = N
  EXPECT_NEAR(-spring, weight, 2e-3 * weight);
  EXPECT_LT(frame.kineticEnergy, 1e-6 * 0.5 * weight * weight / (stiffness * 32));
}

TEST_P(SolverOnBackend, TheCriticalStepAllowsForStiffAnchorSprings) {
  // One element with a spring of rate r = k/m on every node: M⁻¹(K + rM) has the eigenvalues of
  // M⁻¹K plus r, so its dilatation mode's ω² = (2/Δt_e)² + r exactly, and the estimate is tight.
  BoxModelOptions options;
  options.voxels = {1, 1, 1};
  options.voxelSize = {0.5, 0.5, 0.5};
  SolverModel model = makeBoxModel(options);
  prepareNodeArrays(model);
  const double mass = 1e-3 * 0.125 / 8;
  const double elementStep = estimateCriticalTimeStep(model).criticalStep;
  const double rate = 3.0 * (2 / elementStep) * (2 / elementStep);  // springs three times the element
  model.elasticAnchorStiffness.assign(model.nodeCount(), rate * mass);
  const TimeStepEstimate estimate = estimateCriticalTimeStep(model);
  EXPECT_NEAR(estimate.largestAnchorRate, rate, 1e-9 * rate);
  EXPECT_NEAR(estimate.criticalStep, elementStep / 2, 1e-12 * elementStep);  // 1 / sqrt(1 + 3)
  auto largestAfter = [&](double factor) {
    Scenario scenario;
    Solver solver(model, scenario, GetParam());
    std::vector<std::array<double, 3>> u(model.nodeCount());
    for (std::size_t n = 0; n < model.nodeCount(); ++n)
      for (int axis = 0; axis < 3; ++axis) u[n][axis] = 1e-4 * (model.nodeIjk[n][axis] ? 1.0 : -1.0);
    solver.setState(u);
    StepLoads loads = solver.loadsForStep(0, false);
    const double step = factor * solver.timeStepChoice().critical.criticalStep;
    loads.timeStepSquared = static_cast<float>(step * step);
    for (int s = 0; s < 2000; ++s) solver.backend().step(loads);
    std::vector<Vec4> state;
    solver.backend().getState(&state, nullptr);
    double largest = 0;
    for (const Vec4& v : state) largest = std::max(largest, std::isfinite(v.x) ? double(std::abs(v.x)) : 1e30);
    return largest;
  };
  EXPECT_LT(largestAfter(0.97), 2e-4);
  EXPECT_GT(largestAfter(1.03), 1.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, SolverOnBackend, ::testing::ValuesIn(testing::testedBackends()),
                         testing::backendName);

TEST(ElasticAnchors, AreWrittenSparseAndReadBackAndRefusedOnRigidNodes) {
  SolverModel model = blockOnAnchoredTopAndBottom(0.3);
  const std::filesystem::path path = std::filesystem::path(::testing::TempDir()) / "anchored-model.h5";
  writeModel(path, model);
  const SolverModel back = readModel(path);
  EXPECT_EQ(back.elasticAnchorStiffness, model.elasticAnchorStiffness);
  std::filesystem::remove(path);
  const std::int32_t top = findNode(model, 2, 2, 4);
  model.nodeKind[std::size_t(top)] = NodeKindCode::Rigid;  // an anchored node
  try {
    validateModel(model, "anchored model");
    FAIL() << "a rigid anchored node was accepted";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find(fmt::format("node {} is rigid and elastically anchored", top)),
              std::string::npos)
        << error.what();
  }
}

TEST(TimeStep, AStepAboveTheCriticalOneIsRefusedUnlessMassScalingIsAsked) {
  BoxModelOptions options;
  options.voxels = {2, 2, 2};
  options.voxelSize = {0.5, 0.5, 0.5};
  SolverModel model = makeBoxModel(options);
  model.kappa[3] = 8.0;  // one stiff element sets the limit
  Scenario scenario;
  const double critical = estimateCriticalTimeStep(model).criticalStep;
  EXPECT_EQ(estimateCriticalTimeStep(model).stiffestElement, 3);
  scenario.timeStep = 1.5 * critical;
  try {
    chooseTimeStep(model, scenario);
    FAIL() << "a step of 1.5 x critical was accepted";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("above the critical step"), std::string::npos) << message;
    EXPECT_NE(message.find(fmt::format("{:.6g}", critical)), std::string::npos) << message;
    EXPECT_NE(message.find("element 3"), std::string::npos) << message;
  }
  scenario.massScaling = true;
  const TimeStepChoice choice = chooseTimeStep(model, scenario);
  EXPECT_DOUBLE_EQ(choice.timeStep, 1.5 * critical);
  EXPECT_GE(choice.scaledCritical.criticalStep * scenario.safetyFactor, choice.timeStep * (1 - 1e-12));
  EXPECT_GT(choice.addedMassFraction, 0.0);
  // Only the stiff element needed more mass: (1.5 / 0.9)² times its density.
  EXPECT_NEAR(choice.densityFactor[3], (1.5 / 0.9) * (1.5 / 0.9), 1e-9);
  EXPECT_DOUBLE_EQ(choice.densityFactor[0], 1.0);
}

TEST(Determinism, TheCpuBackendGivesBitwiseIdenticalResultsForAnyThreadCount) {
  const SolverModel model = makeSkinBlockModel({12, 10, 6}, 0.5);
  const Scenario scenario = parseScenario(skinBlockScenarioJson(1.0, 0.2, 0.0), "test");
  std::vector<std::vector<std::array<double, 3>>> results;
  for (int threads : {1, 2, 3}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    Solver solver(model, scenario, BackendKind::Cpu);
    solver.advance(200);
    results.push_back(solver.displacements());
  }
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(results[0], results[2]);
}

}  // namespace
}  // namespace hexflesh::solver

namespace hexflesh::solver {
namespace {

TEST(Backends, CudaMatchesTheCpuOnASkinBlockAfterAThousandSteps) {
  HEXFLESH_SKIP_WITHOUT_DEVICE(BackendKind::Cuda);
  const SolverModel model = makeSkinBlockModel({30, 30, 9}, 0.5);
  const Scenario scenario = parseScenario(skinBlockScenarioJson(1e9, 2.0, 0.0), "test");
  Solver cpu(model, scenario, BackendKind::Cpu), cuda(model, scenario, BackendKind::Cuda);
  cpu.advance(1000);
  cuda.advance(1000);
  // The two backends do the same IEEE float operations in the same order (no FMA contraction, the same
  // Newton J^(-2/3); docs/solver.md), so their states are bitwise equal.
  const auto a = cpu.displacements(), b = cuda.displacements();
  double difference = 0, largest = 0;
  std::size_t differing = 0;
  for (std::size_t n = 0; n < a.size(); ++n) {
    differing += a[n] != b[n];
    difference = std::max(difference, std::hypot(a[n][0] - b[n][0], a[n][1] - b[n][1], a[n][2] - b[n][2]));
    largest = std::max(largest, std::hypot(a[n][0], a[n][1], a[n][2]));
  }
  ASSERT_GT(largest, 0.0);
  EXPECT_EQ(differing, 0u) << "of " << a.size() << " nodes; max |u| " << largest << " mm, max difference " << difference
                           << " mm";
}

}  // namespace
}  // namespace hexflesh::solver
