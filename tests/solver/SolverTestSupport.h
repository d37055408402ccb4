#pragma once
// Helpers of the solver tests: small hand-built models and independent analytic references, computed
// in double precision without the solver's code.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hexflesh/solver/Backend.h"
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
  return field.values[b * 512 + std::size_t(((sample[0] - brick[0]) * 8 + sample[1] - brick[1]) * 8 + sample[2] - brick[2])];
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
