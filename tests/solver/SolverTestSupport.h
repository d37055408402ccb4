#pragma once
// Helpers of the solver tests: small hand-built models and independent analytic references, computed
// in double precision without the solver's code.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hexflesh/solver/Backend.h"
#include "hexflesh/solver/SimdPasses.h"
#include "hexflesh/solver/Solver.h"
#include "hexflesh/solver/SyntheticModels.h"

namespace hexflesh::solver::testing {

using Matrix = std::array<std::array<double, 3>, 3>;

inline Matrix multiply(const Matrix& a, const Matrix& b) {
  Matrix r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}
inline Matrix transpose(const Matrix& a) {
  Matrix r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = a[j][i];
  return r;
}
inline double determinant(const Matrix& a) {
  return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
         a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

/// Cauchy stress of the compressible neo-Hookean solid W = μ/2 (Ī₁ − 3) + κ/2 (J − 1)²:
/// σ = μ J^(-5/3) (B − I₁/3 I) + κ (J − 1) I, B = F Fᵀ.
inline Matrix neoHookeanCauchy(const Matrix& F, double mu, double kappa) {
  const Matrix B = multiply(F, transpose(F));
  const double J = determinant(F), I1 = B[0][0] + B[1][1] + B[2][2];
  Matrix sigma{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      sigma[i][j] =
          mu * std::pow(J, -5.0 / 3.0) * (B[i][j] - (i == j ? I1 / 3.0 : 0.0)) + (i == j ? kappa * (J - 1.0) : 0.0);
  return sigma;
}

/// Uniaxial stress of the compressible neo-Hookean solid at axial stretch λ: the lateral stretch that
/// makes the lateral stress vanish (bisection) and the axial Cauchy stress.
struct UniaxialReference {
  double lateralStretch = 1, axialCauchy = 0;
};
inline UniaxialReference uniaxialStressReference(double mu, double kappa, double stretch) {
  auto lateralStress = [&](double t) {
    const Matrix F{{{stretch, 0, 0}, {0, t, 0}, {0, 0, t}}};
    return neoHookeanCauchy(F, mu, kappa)[1][1];
  };
  double low = 0.5, high = 1.5;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (low + high);
    (lateralStress(mid) > 0 ? high : low) = mid;
  }
  const double t = 0.5 * (low + high);
  const Matrix F{{{stretch, 0, 0}, {0, t, 0}, {0, 0, t}}};
  return {t, neoHookeanCauchy(F, mu, kappa)[0][0]};
}

inline std::vector<std::int32_t> nodesWhere(const SolverModel& model,
                                            const std::function<bool(const std::array<std::int32_t, 3>&)>& predicate) {
  std::vector<std::int32_t> nodes;
  for (std::size_t n = 0; n < model.nodeCount(); ++n)
    if (predicate(model.nodeIjk[n])) nodes.push_back(static_cast<std::int32_t>(n));
  return nodes;
}

/// Prepares the optional per-node arrays for hand edits.
inline void prepareNodeArrays(SolverModel& model) {
  const std::size_t N = model.nodeCount();
  if (model.nodeKind.empty()) model.nodeKind.assign(N, NodeKindCode::Free);
  if (model.rigidGroup.empty()) model.rigidGroup.assign(N, -1);
  if (model.loadGroup.empty()) model.loadGroup.assign(N, -1);
  if (model.slidingSurface.empty()) model.slidingSurface.assign(N, -1);
  if (model.slidingDistance.empty()) model.slidingDistance.assign(N, 0.0);
}

/// A cube of n³ unit voxels of one material, its node arrays ready for hand edits.
inline SolverModel cube(std::int32_t n, double mu, double kappa) {
  BoxModelOptions options;
  options.voxels = {n, n, n};
  options.mu = mu;
  options.kappa = kappa;
  SolverModel model = makeBoxModel(options);
  prepareNodeArrays(model);
  return model;
}

/// A box whose two x-end faces slide on the planes x = 0 and x = stretch · L: the first step pulls the
/// far face out to the stretched length, and damping relaxes the block to uniaxial stress.
inline SolverModel stretchedBox(std::int32_t n, double mu, double kappa, double stretch) {
  SolverModel model = cube(n, mu, kappa);
  const double L = n;
  model.slidingSurfaces.push_back(sampleDistanceField("near", {-2, -2, -2}, {1, 1, 1}, {n + 6, n + 5, n + 5},
                                                      [](double x, double, double) { return x; }));
  model.slidingSurfaces.push_back(sampleDistanceField("far", {-2, -2, -2}, {1, 1, 1}, {n + 6, n + 5, n + 5},
                                                      [&](double x, double, double) { return x - stretch * L; }));
  for (std::size_t node = 0; node < model.nodeCount(); ++node) {
    const auto& ijk = model.nodeIjk[node];
    if (ijk[0] == 0 || ijk[0] == n) {
      model.nodeKind[node] = NodeKindCode::Sliding;
      model.slidingSurface[node] = ijk[0] == 0 ? 0 : 1;
      model.slidingDistance[node] = 0.0;
    }
  }
  validateModel(model, "stretched box");
  return model;
}

/// A box sheared by γ: every boundary node is driven to u = γ Y e_x over 1 ms, one rigid group per node
/// layer Y = j (`scenario` receives the curves, and a damping of 8/ms).
inline SolverModel shearedBox(std::int32_t n, double mu, double kappa, double shear, Scenario& scenario) {
  SolverModel model = cube(n, mu, kappa);
  scenario.damping = 8.0;
  for (std::int32_t j = 0; j <= n; ++j) {
    model.rigidGroupNames.push_back("layer" + std::to_string(j));
    scenario.prescribed[model.rigidGroupNames.back()] =
        PiecewiseLinearCurve{{0.0, 1.0}, {{0, 0, 0}, {shear * j, 0, 0}}};
  }
  for (std::size_t node = 0; node < model.nodeCount(); ++node) {
    const auto& ijk = model.nodeIjk[node];
    const bool boundary = ijk[0] == 0 || ijk[0] == n || ijk[1] == 0 || ijk[1] == n || ijk[2] == 0 || ijk[2] == n;
    if (boundary) {
      model.nodeKind[node] = NodeKindCode::Rigid;
      model.rigidGroup[node] = ijk[1];
    }
  }
  validateModel(model, "sheared box");
  return model;
}

/// A smooth, non-affine displacement of every node (bending and twist), strains of about `amplitude` %.
inline std::vector<std::array<double, 3>> bentAndTwisted(const SolverModel& model, double amplitude) {
  std::vector<std::array<double, 3>> u(model.nodeCount());
  for (std::size_t n = 0; n < model.nodeCount(); ++n) {
    const auto X = model.nodePosition(n);
    u[n] = {0.02 * amplitude * std::sin(0.5 * X[1]) * std::cos(0.3 * X[2]),
            0.015 * amplitude * std::sin(0.4 * X[0] + 0.2 * X[2]),
            0.0125 * amplitude * std::cos(0.6 * X[0]) * std::sin(0.3 * X[1])};
  }
  return u;
}

/// Sum of the gathered internal forces of `nodes` in a frame, N.
inline std::array<double, 3> forceSum(const Frame& frame, const std::vector<std::int32_t>& nodes) {
  std::array<double, 3> sum{0, 0, 0};
  for (std::int32_t n : nodes) {
    sum[0] += frame.diagnostics.internalForce[n].x;
    sum[1] += frame.diagnostics.internalForce[n].y;
    sum[2] += frame.diagnostics.internalForce[n].z;
  }
  return sum;
}

/// A sliding field's sample (i, j, k) (field indices), found by searching its bricks: `background` in none.
inline double fieldSampleAt(const SlidingSurfaceField& field, const std::array<std::int32_t, 3>& sample) {
  const auto floorDiv = [](std::int32_t i) { return i >= 0 ? i / 8 : -((7 - i) / 8); };
  const std::array<std::int32_t, 3> brick{8 * floorDiv(sample[0]), 8 * floorDiv(sample[1]), 8 * floorDiv(sample[2])};
  const auto found = std::find(field.brickOrigin.begin(), field.brickOrigin.end(), brick);
  if (found == field.brickOrigin.end()) return field.background;
  const std::size_t b = std::size_t(found - field.brickOrigin.begin());
  return field
      .values[b * 512 + std::size_t(((sample[0] - brick[0]) * 8 + sample[1] - brick[1]) * 8 + sample[2] - brick[2])];
}

/// A sliding field's trilinear value at `p` in double, extended linearly beyond the bounding box of its
/// bricks from the border cells (docs/solver.md, "Sliding surfaces"): sample (i, j, k) at
/// origin + (i, j, k) ∘ spacing.
inline double fieldValue(const SlidingSurfaceField& field, const std::array<double, 3>& p) {
  std::array<std::int32_t, 3> low = field.brickOrigin.front(), high = low;
  for (const auto& origin : field.brickOrigin)
    for (int axis = 0; axis < 3; ++axis) {
      low[axis] = std::min(low[axis], origin[axis]);
      high[axis] = std::max(high[axis], origin[axis] + 7);
    }
  std::array<std::int32_t, 3> cell{};
  std::array<double, 3> t{};
  for (int axis = 0; axis < 3; ++axis) {
    const double local = (p[axis] - field.origin[axis]) / field.spacing[axis];
    cell[axis] = std::clamp(std::int32_t(std::floor(local)), low[axis], high[axis] - 1);
    t[axis] = local - cell[axis];
  }
  double value = 0;
  for (int c = 0; c < 8; ++c) {
    double weight = 1;
    std::array<std::int32_t, 3> sample{};
    for (int axis = 0; axis < 3; ++axis) {
      const int up = (c >> axis) & 1;
      weight *= up ? t[axis] : 1 - t[axis];
      sample[axis] = cell[axis] + up;
    }
    value += weight * fieldSampleAt(field, sample);
  }
  return value;
}

/// Sets HEXFLESH_SIMD (which the CPU backend reads when it is built) for the object's life.
class ScopedSimdPath {
 public:
  explicit ScopedSimdPath(const char* value) {
    if (const char* old = std::getenv("HEXFLESH_SIMD")) previous_ = old;
    if (value)
      setenv("HEXFLESH_SIMD", value, 1);
    else
      unsetenv("HEXFLESH_SIMD");
  }
  ~ScopedSimdPath() {
    if (previous_)
      setenv("HEXFLESH_SIMD", previous_->c_str(), 1);
    else
      unsetenv("HEXFLESH_SIMD");
  }
  ScopedSimdPath(const ScopedSimdPath&) = delete;
  ScopedSimdPath& operator=(const ScopedSimdPath&) = delete;

 private:
  std::optional<std::string> previous_;
};

/// The SIMD paths of the element pass this CPU runs, widest first; the scalar one last.
inline std::vector<SimdPath> supportedSimdPaths() {
  std::vector<SimdPath> paths;
  for (const SimdPath path : {SimdPath::Avx512, SimdPath::Avx2, SimdPath::Scalar})
    if (simdPathSupported(path)) paths.push_back(path);
  return paths;
}

/// Runs `steps` steps of `model` (from `initial`, if given) on the CPU backend once on each SIMD path,
/// each forced by HEXFLESH_SIMD, and expects every path's displacements bitwise the scalar path's (the
/// bits of each value, so that −0 and +0 differ too). The model must have more elements than a few
/// batches of the widest path, or the batches would not be tested; the state must have moved.
inline void expectSimdPathsBitwiseEqual(const std::string& what, const SolverModel& model, const Scenario& scenario,
                                        std::int64_t steps, const std::vector<std::array<double, 3>>& initial = {}) {
  ASSERT_GE(model.elementCount(), 4u * 16u) << what << ": too few elements for a SIMD batch";
  const auto run = [&](SimdPath path) {
    const ScopedSimdPath forced(simdPathName(path));
    Solver solver(model, scenario, BackendKind::Cpu);
    EXPECT_EQ(solver.backendDescription().find(simdPathName(path)) != std::string::npos, path != SimdPath::Scalar)
        << solver.backendDescription();
    if (!initial.empty()) solver.setState(initial);
    solver.advance(steps);
    return solver.displacements();
  };
  const auto scalar = run(SimdPath::Scalar);
  double largest = 0;
  for (const auto& u : scalar) largest = std::max({largest, std::abs(u[0]), std::abs(u[1]), std::abs(u[2])});
  ASSERT_GT(largest, 0.0) << what << ": nothing moved";
  ASSERT_TRUE(std::isfinite(largest)) << what;
  for (const SimdPath path : supportedSimdPaths()) {
    if (path == SimdPath::Scalar) continue;
    const auto simd = run(path);
    ASSERT_EQ(simd.size(), scalar.size());
    std::size_t differing = 0, first = scalar.size();
    for (std::size_t n = 0; n < scalar.size(); ++n)
      if (std::memcmp(simd[n].data(), scalar[n].data(), sizeof(simd[n])) != 0) {
        ++differing;
        first = std::min(first, n);
      }
    EXPECT_EQ(differing, 0u) << what << " on " << simdPathName(path) << ": " << differing << " of " << scalar.size()
                             << " nodes differ from the scalar path, the first " << first << " after " << steps
                             << " steps";
  }
}

/// The backends a test runs on: the CPU always, CUDA when built and a device is present.
inline std::vector<BackendKind> testedBackends() {
  std::vector<BackendKind> kinds{BackendKind::Cpu};
#if defined(HEXFLESH_WITH_CUDA)
  kinds.push_back(BackendKind::Cuda);
#endif
  return kinds;
}

inline std::string backendName(const ::testing::TestParamInfo<BackendKind>& info) {
  return info.param == BackendKind::Cpu ? "cpu" : "cuda";
}

/// Skips the test when it asks for CUDA but no device is present.
#define HEXFLESH_SKIP_WITHOUT_DEVICE(kind)                                                             \
  do {                                                                                                 \
    if ((kind) == ::hexflesh::solver::BackendKind::Cuda && !::hexflesh::solver::cudaDeviceAvailable()) \
      GTEST_SKIP() << "no CUDA device";                                                                \
  } while (0)

}  // namespace hexflesh::solver::testing
