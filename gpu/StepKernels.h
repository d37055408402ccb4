#pragma once
// The two passes of one explicit step, per element and per node, as HEXFLESH_HOST_DEVICE functions that
// the TBB backend calls in parallel_for and the CUDA backend calls one thread per item.
//
// Pass 1 (elements): read the 8 corner displacements u_n, compute the internal corner forces, store them
// in the element's own slots (no two elements write the same memory).
// Pass 2 (nodes): gather the node's corner slots in a fixed order (the node→element map), so the sum is
// the same on every run; then the central-difference update with mass-proportional damping, gravity
// and loads, the elastic anchors' springs, and the constraints. A node reads and writes only its own state, so the
// update is in place.
#include <cstdint>

#include "hexflesh/solver/SolverArrays.h"

namespace hexflesh::solver {

HEXFLESH_HOST_DEVICE inline void elementPass(const SolverArrays& a, const StepLoads& loads, std::int32_t e) {
  const std::int32_t* nodes = a.elementNodes + static_cast<std::int64_t>(e) * kCorners;
  Lane4 u[kCorners];
  HEXFLESH_UNROLL
  for (int c = 0; c < kCorners; ++c) u[c] = toLanes(a.displacement[nodes[c]]);
  const std::int32_t fibreBegin = a.fibreOffsets[e];
  const std::int32_t fibreCount = a.fibreOffsets[e + 1] - fibreBegin;
  auto fibreAt = [&](int k) {
    const Vec4 record = a.fibreDirectionWeight[fibreBegin + k];
    return FibreStress{xyz(record), record.w * loads.muscleStress[a.fibreMuscle[fibreBegin + k]]};
  };
  Lane4 force[kCorners];
  ElementDiagnostics diagnostics;
  computeElementForces(a.shape, u, a.elementMu[e], a.elementKappa[e], loads.hourglassCoefficient, fibreCount, fibreAt,
                       force, loads.diagnostics ? &diagnostics : nullptr);
  HEXFLESH_UNROLL
  for (int c = 0; c < kCorners; ++c)
    a.cornerForces[static_cast<std::int64_t>(c) * a.elementCount + e] = fromLanes(force[c]);
  if (loads.diagnostics) {
    a.elementStrainEnergy[e] = diagnostics.strainEnergy;
    a.elementHourglassEnergy[e] = diagnostics.hourglassEnergy;
    a.elementVonMises[e] = diagnostics.vonMises;
  }
}

/// A free node's acceleration: gravity less the internal force, plus its load group's force where
/// `loaded`, less its elastic anchor's pull back to the rest position (f = −k u_n) where `anchored`.
/// Written once for nodePass (one node, bool conditions) and the SIMD node pass (a lane per node).
template <typename Real, typename Condition>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Vector3<Real> nodeAcceleration(
    const StepLoads& loads, const Real& inverseMass, const Vector3<Real>& internal, const Condition& loaded,
    const Vector3<Real>& loadForce, const Condition& anchored, const Real& anchorRate, const Vector3<Real>& current) {
  Vector3<Real> acceleration = Vector3<Real>(loads.gravity) - inverseMass * internal;
  acceleration = selectLanes(loaded, acceleration + inverseMass * loadForce, acceleration);
  return selectLanes(anchored, acceleration - anchorRate * current, acceleration);
}

/// M ü + α M u̇ = f_ext − f_int by central differences, in increments:
/// d_{n+1} = ((1 − αΔt/2) d_n + Δt² (f_ext − f_int)/m) / (1 + αΔt/2).
template <typename Real>
HEXFLESH_HOST_DEVICE HEXFLESH_FORCE_INLINE Vector3<Real> dampedIncrement(const StepLoads& loads,
                                                                         const Vector3<Real>& increment,
                                                                         const Vector3<Real>& acceleration) {
  const float c = loads.dampingTerm;
  return (1.0f / (1.0f + c)) * ((1.0f - c) * increment + loads.timeStepSquared * acceleration);
}

/// Records `node` as blown up (the lowest such index wins, so the report does not depend on timing).
HEXFLESH_HOST_DEVICE inline void reportBlowup(std::int32_t* slot, std::int32_t node) {
#if defined(__CUDA_ARCH__)
  atomicMin(slot, node);
#else
  // The CPU backend runs nodes on several threads: a compare-and-swap loop on the shared minimum.
  std::int32_t seen = __atomic_load_n(slot, __ATOMIC_RELAXED);
  while (node < seen && !__atomic_compare_exchange_n(slot, &seen, node, true, __ATOMIC_RELAXED, __ATOMIC_RELAXED)) {
  }
#endif
}

/// A sliding node's increment: the free one, `increment`, corrected so that the node lands back on the
/// level set of its surface that sliding record `record` keeps.
HEXFLESH_HOST_DEVICE inline Vec3 slidingIncrement(const SolverArrays& a, const StepLoads& loads, std::int32_t record,
                                                  const Vec3& current, const Vec3& increment) {
  const Vec4 reference = a.slidingReference[record];
  const SlidingAnchor anchor = a.slidingAnchor[record];
  return increment + slidingCorrection(a.surfaces[anchor.surface], anchor, xyz(reference), current + increment,
                                       reference.w, loads.slidingTolerance);
}

HEXFLESH_HOST_DEVICE inline void nodePass(const SolverArrays& a, const StepLoads& loads, std::int32_t n) {
  Vec3 internal;
  const std::int32_t end = a.nodeSlotOffsets[n + 1];
  for (std::int32_t s = a.nodeSlotOffsets[n]; s < end; ++s) internal = internal + xyz(a.cornerForces[a.nodeSlots[s]]);

  const Vec3 current = xyz(a.displacement[n]);
  const Vec3 increment = xyz(a.increment[n]);
  const std::int32_t constraint = a.nodeConstraint[n];
  const std::int32_t kind = constraint & 3;
  const std::int32_t index = constraint >> 3;
  const float inverseMass = a.nodeInverseMass[n];

  Vec3 next, nextIncrement;
  if (kind == kRigidNode) {
    next = loads.groupDisplacement[index];  // exactly the prescribed value
    nextIncrement = next - current;
  } else {
    const bool loaded = kind == kLoadedNode, anchored = (constraint & kElasticAnchorBit) != 0;
    const Vec3 acceleration =
        nodeAcceleration(loads, inverseMass, internal, loaded, loaded ? loads.loadForce[index] : Vec3(), anchored,
                         anchored ? a.elasticAnchorRate[n] : 0.0f, current);
    nextIncrement = dampedIncrement(loads, increment, acceleration);
    if (kind == kSlidingNode) nextIncrement = slidingIncrement(a, loads, index, current, nextIncrement);
    next = current + nextIncrement;
  }
  a.displacement[n] = withW(next, 0.0f);
  a.increment[n] = withW(nextIncrement, 0.0f);

  const float magnitude2 = dot(next, next);
  if (!(magnitude2 <= loads.blowupDisplacementSquared)) reportBlowup(a.blowupNode, n);  // also catches NaN

  if (loads.diagnostics) {
    // ½ m v_{n−½} · v_{n+½}: with the strain energy at u_n, the energy the central-difference scheme
    // conserves exactly for a linear system (½ m v_n² with the centred v_n oscillates by O(ω²Δt²)).
    a.nodeKineticEnergy[n] = 0.5f * loads.inverseStepSquared * dot(increment, nextIncrement) / inverseMass;
    a.nodeInternalForce[n] = withW(internal, 0.0f);
    a.frameDisplacement[n] = withW(current, 0.0f);
  }
}

}  // namespace hexflesh::solver
