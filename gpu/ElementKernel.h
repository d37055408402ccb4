#pragma once
// The element computation of the TLED step, written once for the CPU and the GPU (HEXFLESH_HOST_DEVICE).
//
// Total Lagrangian, one-point (centre) integration of the 8-node hexahedron: the deformation gradient at
// the centre from the total displacements, the neo-Hookean second Piola–Kirchhoff stress plus the
// active fibre stress, the nodal forces f_c = V · F S ∇N_c, and Flanagan–Belytschko hourglass forces
// f_c = k Σ_α Γ_αc (Σ_d Γ_αd u_d), k calibrated on pure bending. Every element of a model is the same axis-aligned
// voxel, so ∇N, V and Γ come in one ElementShape shared by all (computeElementShape, SolverData.h).
#include <cstdint>

#include "hexflesh/solver/SmallMatrix.h"
#include "hexflesh/util/HostDevice.h"

namespace hexflesh::solver {

inline constexpr int kCorners = 8;
inline constexpr int kHourglassModes = 4;

/// Offset (0 or 1) along `axis` of hexahedron corner `c`, in the VTK / Abaqus C3D8 order:
/// (0,0,0) (1,0,0) (1,1,0) (0,1,0) (0,0,1) (1,0,1) (1,1,1) (0,1,1).
HEXFLESH_HOST_DEVICE inline int cornerOffset(int c, int axis) {
  if (axis == 0) return ((c & 3) == 1 || (c & 3) == 2) ? 1 : 0;
  if (axis == 1) return (c & 3) >= 2 ? 1 : 0;
  return c >= 4 ? 1 : 0;
}

/// Sign (±1) along `axis` of corner `c` seen from the element centre.
HEXFLESH_HOST_DEVICE constexpr int cornerSign(int c, int axis) {
  return axis == 0   ? (((c & 3) == 1 || (c & 3) == 2) ? 1 : -1)
         : axis == 1 ? ((c & 3) >= 2 ? 1 : -1)
                     : (c >= 4 ? 1 : -1);
}

/// Flanagan–Belytschko hourglass base vector α at corner c: s_y s_z, s_x s_z, s_x s_y, s_x s_y s_z.
HEXFLESH_HOST_DEVICE constexpr int hourglassSign(int a, int c) {
  return a == 0   ? cornerSign(c, 1) * cornerSign(c, 2)
         : a == 1 ? cornerSign(c, 0) * cornerSign(c, 2)
         : a == 2 ? cornerSign(c, 0) * cornerSign(c, 1)
                  : cornerSign(c, 0) * cornerSign(c, 1) * cornerSign(c, 2);
}

/// What every element shares: shape-function gradients at the centre, volume and hourglass vectors.
///
/// For an axis-aligned voxel, ∇N_c = (s_cx g_x, s_cy g_y, s_cz g_z) with g_i = 1/(4 h_i), and the
/// hourglass vectors Γ_α, made orthogonal to every linear field, come out as the ±1 base vectors
/// themselves (computeElementShape computes Γ from the general formula and checks this). The kernel
/// therefore multiplies by compile-time signs and the three scales g_i: no per-corner tables to load.
struct ElementShape {
  float gradient[kCorners][3] = {};             ///< ∇N_c at the element centre, 1/mm
  float gamma[kHourglassModes][kCorners] = {};  ///< Γ_α = h_α − Σ_i (h_α·X_i) ∇_i N: orthogonal to linear fields
  float gradientScale[3] = {};                  ///< g_i = 1/(4 h_i), 1/mm
  float volume = 0;                             ///< mm³
  float gradientNormSquared = 0;                ///< Σ_c |∇N_c|², 1/mm²
};

/// One fibre of one muscle in an element, with its stress for the current step.
template <typename Real>
struct FibreStressOf {
  Vector3<Real> direction;  ///< unit fibre direction in the reference configuration
  Real stress = 0;          ///< weight × activation(t) × maximum active stress, MPa
};
using FibreStress = FibreStressOf<float>;

/// Per-element quantities computed on frame steps only.
struct ElementDiagnostics {
  float strainEnergy = 0;     ///< V · W(F), passive neo-Hookean, mJ (N·mm)
  float hourglassEnergy = 0;  ///< ½ k Σ_α |q_α|², mJ
  float vonMises = 0;         ///< of the Cauchy stress (passive + active), MPa
  float jacobian = 1;         ///< det F
  float cauchy[6] = {};       ///< Cauchy stress xx yy zz xy yz zx, MPa
};

/// Hourglass stiffness of an element, from its shear modulus and calibrated on pure bending:
/// k = coefficient · μ · V · Σ_c |∇N_c|² / 18. With coefficient 1, a cube of side h bent by u_x = κxz
/// (the ±1 mode s_x s_z on u_x, q = 2κh²) stores ½kq² = μ κ² h⁵/6, the bending energy
/// ½ Ē κ² ∫z² dV = Ē κ² h⁵/24 of an incompressible layer in plane strain (Ē = 4μ): a layer one element
/// thick bends as a plate of its thickness. Hourglass modes are isochoric, so the stiffness that
/// resists them is the shear modulus; NiftySim's λ + 2μ scaling makes nearly incompressible tissue
/// (κ ≈ 50μ at ν = 0.49) about ten times too stiff in bending, stiff enough that a stiff film one
/// element thick never wrinkles (docs/solver.md, "Hourglass control").
template <typename Real>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Real hourglassStiffness(const ElementShape& shape, const Real& mu,
                                                                   float coefficient) {
  return coefficient * mu * shape.volume * shape.gradientNormSquared * (1.0f / 18.0f);
}

/// What an element's diagnostics need of its state besides the forces.
template <typename Real>
struct ElementStressState {
  Matrix3<Real> F, P;  ///< deformation gradient and first Piola–Kirchhoff stress
  Real J, jMinusOne, jPowMinusTwoThirds, traceE;
  Real hourglassStiffness, hourglassSquares;  ///< k and Σ_α |q_α|²
};

/// Internal nodal forces of one element, or of several at once (the forces the element exerts are −force).
/// Real is float, with Corner the Lane4 of one element, or a SIMD vector with one lane per element and
/// its corner type (SimdPasses.cpp): the same IEEE operations in the same order either way.
/// @param[in]  shape       the shared element shape
/// @param[in]  u           8 corner displacements (mm), VTK corner order
/// @param[in]  mu, kappa   shear and bulk modulus, MPa
/// @param[in]  hourglassCoefficient  dimensionless, 1 by default (exact pure bending, see hourglassStiffness)
/// @param[in]  fibreCount  number of fibres; fibreAt(i) returns FibreStressOf<Real> i (stress 0 in the
///                         lanes of elements with fewer fibres)
/// @param[out] force       8 internal nodal force vectors, N
/// @param[out] state       if not null, what computeElementDiagnostics needs
template <typename Real, typename Corner, typename FibreAt>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE void computeElementForcesOf(const ElementShape& shape,
                                                                       const Corner (&u)[kCorners], const Real& mu,
                                                                       const Real& kappa, float hourglassCoefficient,
                                                                       int fibreCount, FibreAt fibreAt,
                                                                       Corner (&force)[kCorners],
                                                                       ElementStressState<Real>* state) {
  const Real zero(0.0f);
  // Displacement gradient H = Σ u_c ⊗ ∇N_c; F = I + H. Working from H (not F) keeps small strains
  // accurate in single precision: E, dev(E) and J − 1 are formed without cancelling against 1.
  // Column j of H is g_j Σ_c s_cj u_c: signed sums of whole corner vectors, then one scale.
  Corner column[3] = {makeLanes(zero, zero, zero), makeLanes(zero, zero, zero), makeLanes(zero, zero, zero)};
  HEXFLESH_UNROLL
  for (int c = 0; c < kCorners; ++c) HEXFLESH_UNROLL
  for (int j = 0; j < 3; ++j) column[j] = cornerSign(c, j) > 0 ? column[j] + u[c] : column[j] - u[c];
  Matrix3<Real> H;
  HEXFLESH_UNROLL
  for (int i = 0; i < 3; ++i) HEXFLESH_UNROLL
  for (int j = 0; j < 3; ++j) H.m[i][j] = column[j][i] * shape.gradientScale[j];
  Matrix3<Real> F = H;
  for (int i = 0; i < 3; ++i) F.m[i][i] = F.m[i][i] + 1.0f;

  // Green–Lagrange strain E = (H + Hᵀ + HᵀH) / 2 and C = I + 2E.
  const Matrix3<Real> HtH = multiplyTransposedLeft(H, H);
  Matrix3<Real> E;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) E.m[i][j] = 0.5f * (H.m[i][j] + H.m[j][i] + HtH.m[i][j]);
  Matrix3<Real> C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C.m[i][j] = (i == j ? 1.0f : 0.0f) + 2.0f * E.m[i][j];

  // J − 1 = tr H + ½((tr H)² − tr(H²)) + det H, exact for J = det(I + H).
  const Real trH = trace(H);
  Real trH2 = zero;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) trH2 = trH2 + H.m[i][k] * H.m[k][i];
  const Real jMinusOne = trH + 0.5f * (trH * trH - trH2) + determinant(H);
  const Real J = 1.0f + jMinusOne;
  const Real jPowMinusTwoThirds = inverseCubeRootSquared(J);

  // S = μ J^(-2/3) (I − I₁/3 C⁻¹) + κ J (J − 1) C⁻¹ = C⁻¹ [2μ J^(-2/3) dev(E) + κ J (J − 1) I],
  // using I − I₁/3 C⁻¹ = C⁻¹ (C − I₁/3 I) = 2 C⁻¹ dev(E).
  const Matrix3<Real> Cinv = inverseSymmetric(C, Real(J * J));
  const Real trE = trace(E);
  Matrix3<Real> inner;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      inner.m[i][j] = 2.0f * mu * jPowMinusTwoThirds * (E.m[i][j] - (i == j ? trE / 3.0f : zero)) +
                      (i == j ? kappa * J * jMinusOne : zero);
  Matrix3<Real> S = multiply(Cinv, inner);
  // Symmetrise: the product of two symmetric matrices is symmetric only up to rounding.
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) S.m[i][j] = S.m[j][i] = 0.5f * (S.m[i][j] + S.m[j][i]);

  // Active stress T along each fibre, as a Cauchy stress T f⊗f on the deformed fibre f = F a / |F a|:
  // S_active = J T / λ² a⊗a with λ² = aᵀ C a.
  for (int k = 0; k < fibreCount; ++k) {
    const FibreStressOf<Real> fibre = fibreAt(k);
    const auto active = fibre.stress != 0.0f;
    if (!anyLane(active)) continue;
    const Vector3<Real>& a = fibre.direction;
    const Real stretchSquared = dot(a, multiply(C, a));
    const Real scale = J * fibre.stress / stretchSquared;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) S.m[i][j] = selectLanes(active, S.m[i][j] + scale * a[i] * a[j], S.m[i][j]);
  }

  // One-point nodal forces: f_c = V · P ∇N_c with P = F S (first Piola–Kirchhoff).
  // f_c = Σ_j s_cj w_j with w_j = V g_j (column j of P).
  const Matrix3<Real> P = multiply(F, S);
  Corner weighted[3];
  HEXFLESH_UNROLL
  for (int j = 0; j < 3; ++j) {
    const float scale = shape.volume * shape.gradientScale[j];
    weighted[j] = makeLanes(scale * P.m[0][j], scale * P.m[1][j], scale * P.m[2][j]);
  }
  HEXFLESH_UNROLL
  for (int c = 0; c < kCorners; ++c) {
    Corner sum = makeLanes(zero, zero, zero);
    HEXFLESH_UNROLL
    for (int j = 0; j < 3; ++j) sum = cornerSign(c, j) > 0 ? sum + weighted[j] : sum - weighted[j];
    force[c] = sum;
  }

  // Hourglass forces: q_α = Σ_d Γ_αd u_d, f_c += k Σ_α Γ_αc q_α. Γ annihilates every linear field, so
  // rigid motions and uniform strains give no hourglass force.
  const Real k = hourglassStiffness(shape, mu, hourglassCoefficient);
  Real hourglassSquares = zero;
  HEXFLESH_UNROLL
  for (int a = 0; a < kHourglassModes; ++a) {
    Corner q = makeLanes(zero, zero, zero);
    HEXFLESH_UNROLL
    for (int d = 0; d < kCorners; ++d) q = hourglassSign(a, d) > 0 ? q + u[d] : q - u[d];
    if (state) hourglassSquares = hourglassSquares + (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    const Corner kq = k * q;
    HEXFLESH_UNROLL
    for (int c = 0; c < kCorners; ++c) force[c] = hourglassSign(a, c) > 0 ? force[c] + kq : force[c] - kq;
  }

  if (state) {
    state->F = F;
    state->P = P;
    state->J = J;
    state->jMinusOne = jMinusOne;
    state->jPowMinusTwoThirds = jPowMinusTwoThirds;
    state->traceE = trE;
    state->hourglassStiffness = k;
    state->hourglassSquares = hourglassSquares;
  }
}

/// Energies and stresses of one element from its state (frame steps only: expm1f, log1pf and sqrtf).
HEXFLESH_HOST_DEVICE inline ElementDiagnostics computeElementDiagnostics(const ElementShape& shape, float mu,
                                                                         float kappa,
                                                                         const ElementStressState<float>& state) {
  ElementDiagnostics diagnostics;
  diagnostics.hourglassEnergy = 0.5f * state.hourglassStiffness * state.hourglassSquares;
  diagnostics.jacobian = state.J;
  // W = μ/2 (Ī₁ − 3) + κ/2 (J − 1)², Ī₁ − 3 = J^(-2/3) (2 tr E − 3 (J^(2/3) − 1)).
  const float jMinusOne = state.jMinusOne;
  const float jPowTwoThirdsMinusOne = expm1f((2.0f / 3.0f) * log1pf(jMinusOne));
  const float isochoric = state.jPowMinusTwoThirds * (2.0f * state.traceE - 3.0f * jPowTwoThirdsMinusOne);
  diagnostics.strainEnergy = shape.volume * (0.5f * mu * isochoric + 0.5f * kappa * jMinusOne * jMinusOne);
  // Cauchy stress σ = F S Fᵀ / J.
  const Mat3 sigma = multiplyTransposedRight(state.P, state.F);
  const float invJ = 1.0f / state.J;
  const float sxx = sigma.m[0][0] * invJ, syy = sigma.m[1][1] * invJ, szz = sigma.m[2][2] * invJ;
  const float sxy = 0.5f * (sigma.m[0][1] + sigma.m[1][0]) * invJ;
  const float syz = 0.5f * (sigma.m[1][2] + sigma.m[2][1]) * invJ;
  const float szx = 0.5f * (sigma.m[2][0] + sigma.m[0][2]) * invJ;
  diagnostics.cauchy[0] = sxx;
  diagnostics.cauchy[1] = syy;
  diagnostics.cauchy[2] = szz;
  diagnostics.cauchy[3] = sxy;
  diagnostics.cauchy[4] = syz;
  diagnostics.cauchy[5] = szx;
  const float vm2 = 0.5f * ((sxx - syy) * (sxx - syy) + (syy - szz) * (syy - szz) + (szz - sxx) * (szz - sxx)) +
                    3.0f * (sxy * sxy + syz * syz + szx * szx);
  diagnostics.vonMises = sqrtf(vm2 > 0.0f ? vm2 : 0.0f);
  return diagnostics;
}

/// computeElementForcesOf for one element, with its diagnostics if `diagnostics` is not null.
template <typename FibreAt>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE void computeElementForces(const ElementShape& shape,
                                                                     const Lane4 (&u)[kCorners], float mu, float kappa,
                                                                     float hourglassCoefficient, int fibreCount,
                                                                     FibreAt fibreAt, Lane4 (&force)[kCorners],
                                                                     ElementDiagnostics* diagnostics) {
  ElementStressState<float> state;
  computeElementForcesOf(shape, u, mu, kappa, hourglassCoefficient, fibreCount, fibreAt, force,
                         diagnostics ? &state : nullptr);
  if (diagnostics) *diagnostics = computeElementDiagnostics(shape, mu, kappa, state);
}

/// computeElementForces on 3-vectors (tests and host tools).
template <typename FibreAt>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE void computeElementForces(const ElementShape& shape,
                                                                     const Vec3 (&u)[kCorners], float mu, float kappa,
                                                                     float hourglassCoefficient, int fibreCount,
                                                                     FibreAt fibreAt, Vec3 (&force)[kCorners],
                                                                     ElementDiagnostics* diagnostics) {
  Lane4 lanes[kCorners], forces[kCorners];
  for (int c = 0; c < kCorners; ++c) lanes[c] = makeLanes(u[c][0], u[c][1], u[c][2]);
  computeElementForces(shape, lanes, mu, kappa, hourglassCoefficient, fibreCount, fibreAt, forces, diagnostics);
  for (int c = 0; c < kCorners; ++c) force[c] = Vec3(forces[c][0], forces[c][1], forces[c][2]);
}

}  // namespace hexflesh::solver
