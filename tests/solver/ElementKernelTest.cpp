// The element computation on its own: the shared element shape, stresses against the analytic
// neo-Hookean solution, rigid rotation, the hourglass mode energy and its calibration on pure bending.
#include <gtest/gtest.h>

#include <random>

#include "SolverTestSupport.h"
#include "hexflesh/solver/ElementKernel.h"
#include "hexflesh/solver/SolverData.h"

namespace hexflesh::solver {
namespace {

using testing::Matrix;

const std::array<double, 3> kVoxel{0.5, 0.7, 0.9};  // a cuboid, not a cube, so axes are not interchangeable

std::array<double, 3> cornerPosition(int c) {
  return {cornerOffset(c, 0) * kVoxel[0], cornerOffset(c, 1) * kVoxel[1], cornerOffset(c, 2) * kVoxel[2]};
}

/// Corner displacements of the affine map x = F X + t.
void affineDisplacements(const Matrix& F, const std::array<double, 3>& t, Vec3 (&u)[kCorners]) {
  for (int c = 0; c < kCorners; ++c) {
    const auto X = cornerPosition(c);
    for (int i = 0; i < 3; ++i) {
      double x = t[i];
      for (int j = 0; j < 3; ++j) x += F[i][j] * X[j];
      u[c][i] = static_cast<float>(x - X[i]);
    }
  }
}

struct Result {
  Vec3 force[kCorners];
  ElementDiagnostics diagnostics;
};

Result evaluate(const Vec3 (&u)[kCorners], double mu, double kappa, double hourglass = 1.0,
                std::vector<FibreStress> fibres = {}) {
  const ElementShape shape = computeElementShape(kVoxel);
  Result result;
  computeElementForces(
      shape, u, float(mu), float(kappa), float(hourglass), int(fibres.size()), [&](int k) { return fibres[k]; },
      result.force, &result.diagnostics);
  return result;
}

TEST(ElementShape, GradientsReproduceLinearFieldsAndHourglassVectorsAreOrthogonalToThem) {
  const ElementShape shape = computeElementShape(kVoxel);
  EXPECT_NEAR(shape.volume, kVoxel[0] * kVoxel[1] * kVoxel[2], 1e-6);
  // Σ_c ∇N_c = 0 (constants have no gradient) and Σ_c X_c ⊗ ∇N_c = I (linear fields are exact).
  for (int j = 0; j < 3; ++j) {
    double sum = 0;
    for (int c = 0; c < kCorners; ++c) sum += shape.gradient[c][j];
    EXPECT_NEAR(sum, 0.0, 1e-6);
    for (int i = 0; i < 3; ++i) {
      double identity = 0;
      for (int c = 0; c < kCorners; ++c) identity += cornerPosition(c)[i] * shape.gradient[c][j];
      EXPECT_NEAR(identity, i == j ? 1.0 : 0.0, 1e-6);
    }
  }
  for (int a = 0; a < kHourglassModes; ++a) {
    double constant = 0, norm = 0;
    for (int c = 0; c < kCorners; ++c) {
      constant += shape.gamma[a][c];
      norm += shape.gamma[a][c] * shape.gamma[a][c];
    }
    EXPECT_NEAR(constant, 0.0, 1e-6);
    EXPECT_NEAR(norm, 8.0, 1e-5);  // ±1 entries: the base vectors are already orthogonal on a cuboid
    for (int i = 0; i < 3; ++i) {
      double linear = 0;
      for (int c = 0; c < kCorners; ++c) linear += shape.gamma[a][c] * cornerPosition(c)[i];
      EXPECT_NEAR(linear, 0.0, 1e-6);
    }
    for (int b = a + 1; b < kHourglassModes; ++b) {
      double product = 0;
      for (int c = 0; c < kCorners; ++c) product += shape.gamma[a][c] * shape.gamma[b][c];
      EXPECT_NEAR(product, 0.0, 1e-6);
    }
  }
}

TEST(SmallMatrix, InverseCubeRootSquaredIsAccurateToAFewUlps) {
  for (double J = 0.05; J < 20.0; J *= 1.01) {
    const float value = inverseCubeRootSquared(static_cast<float>(J));
    const double exact = std::pow(double(static_cast<float>(J)), -2.0 / 3.0);
    EXPECT_NEAR(value, exact, 4e-7 * exact) << "J = " << J;
  }
}

TEST(ElementKernel, AffineDeformationGivesTheAnalyticStressAndNoHourglassForce) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> perturbation(-0.25, 0.25);
  const double mu = 0.05, kappa = 2.0;
  for (int trial = 0; trial < 20; ++trial) {
    Matrix F{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) F[i][j] = (i == j ? 1.0 : 0.0) + perturbation(random);
    if (testing::determinant(F) < 0.3) continue;
    Vec3 u[kCorners];
    affineDisplacements(F, {perturbation(random), perturbation(random), perturbation(random)}, u);
    const Result result = evaluate(u, mu, kappa);
    const Matrix sigma = testing::neoHookeanCauchy(F, mu, kappa);
    const int row[6] = {0, 1, 2, 0, 1, 2}, column[6] = {0, 1, 2, 1, 2, 0};
    double scale = 0;
    for (int k = 0; k < 6; ++k) scale = std::max(scale, std::abs(sigma[row[k]][column[k]]));
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(result.diagnostics.cauchy[k], sigma[row[k]][column[k]], 2e-4 * scale) << "trial " << trial;
    EXPECT_NEAR(result.diagnostics.jacobian, testing::determinant(F), 1e-5);
    EXPECT_LT(result.diagnostics.hourglassEnergy, 1e-10);
    // The nodal forces of a uniform stress balance: they sum to zero.
    for (int i = 0; i < 3; ++i) {
      double sum = 0;
      for (int c = 0; c < kCorners; ++c) sum += result.force[c][i];
      EXPECT_NEAR(sum, 0.0, 1e-6 * scale);
    }
  }
}

TEST(ElementKernel, RigidRotationOfNinetyDegreesGivesNoForce) {
  const Matrix R{{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};                                  // 90° about z
  const Matrix R2 = testing::multiply(R, Matrix{{{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}});  // then 90° about x
  for (const Matrix& rotation : {R, R2}) {
    Vec3 u[kCorners];
    affineDisplacements(rotation, {3.0, -1.0, 2.0}, u);
    const Result result = evaluate(u, 0.1, 5.0);
    for (int c = 0; c < kCorners; ++c)
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(result.force[c][i], 0.0, 1e-5);  // N; a 1% strain would give ~1e-3
    EXPECT_NEAR(result.diagnostics.strainEnergy, 0.0, 1e-7);
    EXPECT_NEAR(result.diagnostics.vonMises, 0.0, 1e-4);
  }
}

TEST(ElementKernel, PureHourglassModeIsResistedOnlyByHourglassForcesWithEnergyHalfUHU) {
  const double mu = 0.2, kappa = 3.0, coefficient = 0.7, amplitude = 0.01;
  // Reference hourglass stiffness matrix H = k Γ Γᵀ (per displacement component) from its definition,
  // with Γ the ±1 base vectors (exact on a cuboid) and k = coefficient μ V Σ|∇N|² / 18.
  const double volume = kVoxel[0] * kVoxel[1] * kVoxel[2];
  double gradientNorm = 0;
  for (double h : kVoxel) gradientNorm += 8.0 / (16.0 * h * h);
  const double k = coefficient * mu * volume * gradientNorm / 18.0;
  for (int mode = 0; mode < kHourglassModes; ++mode)
    for (int component = 0; component < 3; ++component) {
      double h[kCorners];
      Vec3 u[kCorners];
      for (int c = 0; c < kCorners; ++c) {
        const double sx = 2 * cornerOffset(c, 0) - 1, sy = 2 * cornerOffset(c, 1) - 1, sz = 2 * cornerOffset(c, 2) - 1;
        h[c] = mode == 0 ? sy * sz : mode == 1 ? sx * sz : mode == 2 ? sx * sy : sx * sy * sz;
        u[c][component] = static_cast<float>(amplitude * h[c]);
      }
      const Result result = evaluate(u, mu, kappa, coefficient);
      // The centre sees no strain, so the one-point rule gives no stress at all.
      EXPECT_NEAR(result.diagnostics.strainEnergy, 0.0, 1e-9);
      EXPECT_NEAR(result.diagnostics.vonMises, 0.0, 1e-6);
      double uHu = 0, uDotForce = 0;
      for (int c = 0; c < kCorners; ++c) {
        double Hu = 0;
        for (int d = 0; d < kCorners; ++d) Hu += k * h[c] * h[d] * amplitude * h[d];
        EXPECT_NEAR(result.force[c][component], Hu, 1e-4 * std::abs(Hu) + 1e-9);
        uHu += amplitude * h[c] * Hu;
        uDotForce += u[c][component] * result.force[c][component];
      }
      EXPECT_NEAR(result.diagnostics.hourglassEnergy, 0.5 * uHu, 1e-4 * uHu) << "mode " << mode;
      EXPECT_NEAR(0.5 * uDotForce, 0.5 * uHu, 1e-4 * uHu);
    }
}

TEST(ElementKernel, ACubeInPureBendingStoresTheBendingEnergyOfAnIncompressiblePlate) {
  // u_x = κ x z about the centre of a cube of side h: the bending of a plate in plane strain, whose
  // energy is ½ Ē κ² ∫ z² dV = Ē κ² h⁵ / 24 with Ē = E / (1 − ν²) = 4μ for an incompressible solid.
  // The centre sees no strain, so with the default coefficient the hourglass forces alone must store it.
  const double h = 0.5, mu = 0.027, kappa = 1.36, curvature = 0.02;
  const ElementShape shape = computeElementShape({h, h, h});
  Vec3 u[kCorners], force[kCorners];
  for (int c = 0; c < kCorners; ++c) {
    const double x = (cornerOffset(c, 0) - 0.5) * h, z = (cornerOffset(c, 2) - 0.5) * h;
    u[c][0] = static_cast<float>(curvature * x * z);
  }
  ElementDiagnostics diagnostics;
  computeElementForces(
      shape, u, float(mu), float(kappa), float(Scenario{}.hourglassCoefficient), 0, [](int) { return FibreStress{}; },
      force, &diagnostics);
  const double plateEnergy = 4.0 * mu * curvature * curvature * std::pow(h, 5) / 24.0;
  EXPECT_NEAR(diagnostics.strainEnergy, 0.0, 1e-12);
  EXPECT_NEAR(diagnostics.hourglassEnergy, plateEnergy, 1e-4 * plateEnergy);
}

TEST(ElementKernel, ActiveFibreStressAddsTheTrueStressAlongTheDeformedFibre) {
  // Uniaxial stretch along the fibre: the active Cauchy stress along x must equal T.
  const double stretch = 1.2, T = 0.03;
  const Matrix F{{{stretch, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  Vec3 u[kCorners];
  affineDisplacements(F, {0, 0, 0}, u);
  const Result passive = evaluate(u, 0.1, 1.0);
  const Result active = evaluate(u, 0.1, 1.0, 0.075, {FibreStress{Vec3(1, 0, 0), float(T)}});
  EXPECT_NEAR(active.diagnostics.cauchy[0] - passive.diagnostics.cauchy[0], T, 1e-5);
  EXPECT_NEAR(active.diagnostics.cauchy[1] - passive.diagnostics.cauchy[1], 0.0, 1e-6);
}

TEST(ElementKernel, AnOffAxisFibreUnderShearPullsAlongItsDeformedDirection) {
  // Shear, stretch and a change of volume, with a fibre off every axis: the active part of S must be
  // J T / (aᵀ C a) a⊗a, so the active Cauchy stress is T n⊗n along the deformed fibre n = F a / |F a|
  // and the active nodal forces are V (F S_active) ∇N_c. A kernel that left the fibre unrotated (T a⊗a)
  // or dropped J or the stretch would miss every component.
  const Matrix F{{{1.1, 0.35, 0.0}, {0.0, 0.95, 0.1}, {-0.05, 0.0, 1.02}}};
  const double T = 0.03;
  const std::array<double, 3> a = [] {
    const double x = 0.8, y = 0.5, z = 0.33, norm = std::sqrt(x * x + y * y + z * z);
    return std::array<double, 3>{x / norm, y / norm, z / norm};
  }();
  Vec3 u[kCorners];
  affineDisplacements(F, {0, 0, 0}, u);
  const Result passive = evaluate(u, 0.1, 1.0);
  const Result active =
      evaluate(u, 0.1, 1.0, 1.0, {FibreStress{Vec3(float(a[0]), float(a[1]), float(a[2])), float(T)}});

  std::array<double, 3> Fa{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Fa[i] += F[i][j] * a[j];
  const double stretchSquared = Fa[0] * Fa[0] + Fa[1] * Fa[1] + Fa[2] * Fa[2];
  const int rows[6] = {0, 1, 2, 0, 1, 2}, columns[6] = {0, 1, 2, 1, 2, 0};  // xx yy zz xy yz zx
  for (int k = 0; k < 6; ++k) {
    const double expected = T * Fa[rows[k]] * Fa[columns[k]] / stretchSquared;
    EXPECT_NEAR(active.diagnostics.cauchy[k] - passive.diagnostics.cauchy[k], expected, 2e-6) << "component " << k;
  }

  const double J = F[0][0] * (F[1][1] * F[2][2] - F[1][2] * F[2][1]) -
                   F[0][1] * (F[1][0] * F[2][2] - F[1][2] * F[2][0]) +
                   F[0][2] * (F[1][0] * F[2][1] - F[1][1] * F[2][0]);
  // P_active = F S_active = J T / λ² (F a) ⊗ a.
  const ElementShape shape = computeElementShape(kVoxel);
  for (int c = 0; c < kCorners; ++c)
    for (int i = 0; i < 3; ++i) {
      double expected = 0;
      for (int j = 0; j < 3; ++j) expected += J * T / stretchSquared * Fa[i] * a[j] * shape.gradient[c][j];
      expected *= shape.volume;
      EXPECT_NEAR(active.force[c][i] - passive.force[c][i], expected, 1e-7) << "corner " << c << ", axis " << i;
    }
}

}  // namespace
}  // namespace hexflesh::solver
