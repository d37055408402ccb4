#pragma once
// The plain-data view of a model and its state that both backends hand to the step kernels: pointers
// into host memory (TBB backend) or device memory (CUDA backend), and the loads of one step by value.
#include <cstdint>

#include "hexflesh/solver/DistanceField.h"
#include "hexflesh/solver/ElementKernel.h"

namespace hexflesh::solver {

/// Limits of the by-value step loads (kernel parameters, so no per-step copy to the device is needed).
inline constexpr int kMaxMuscles = 64;
inline constexpr int kMaxRigidGroups = 31;  ///< plus the implicit fixed group 0
inline constexpr int kMaxLoadGroups = 16;
inline constexpr int kMaxSlidingSurfaces = 16;

/// 16-byte vector: one load or store per node on the GPU. w is unused (kept 0).
struct alignas(16) Vec4 {
  float x = 0, y = 0, z = 0, w = 0;
};

HEXFLESH_HOST_DEVICE inline Vec3 xyz(const Vec4& v) { return {v.x, v.y, v.z}; }
HEXFLESH_HOST_DEVICE inline Vec4 withW(Vec3 v, float w) { return {v[0], v[1], v[2], w}; }
/// One 16-byte load or store between the stored Vec4 and the lanes the element kernel works in.
HEXFLESH_HOST_DEVICE inline Lane4 toLanes(const Vec4& v) {
#if defined(__CUDACC__) || !defined(__GNUC__)
  // w is always stored as 0; a constant 0 lets the compiler drop the w-lane arithmetic.
  return {{v.x, v.y, v.z, 0.0f}};
#else
  Lane4 lanes;
  __builtin_memcpy(&lanes, &v, sizeof(lanes));
  return lanes;
#endif
}
HEXFLESH_HOST_DEVICE inline Vec4 fromLanes(const Lane4& lanes) {
#if defined(__CUDACC__) || !defined(__GNUC__)
  return {lanes[0], lanes[1], lanes[2], lanes[3]};
#else
  Vec4 v;
  __builtin_memcpy(static_cast<void*>(&v), &lanes, sizeof(v));  // Vec4: four floats, nothing else
  return v;
#endif
}

/// Node kinds, stored in the low two bits of SolverArrays::nodeConstraint; bit 2 (kElasticAnchorBit)
/// marks a free or sliding node that an elastic anchor also holds; the rest holds an index.
enum NodeKind : std::int32_t { kFreeNode = 0, kRigidNode = 1, kSlidingNode = 2, kLoadedNode = 3 };
inline constexpr std::int32_t kElasticAnchorBit = 4;
HEXFLESH_HOST_DEVICE inline std::int32_t encodeConstraint(NodeKind kind, std::int32_t index, bool anchored = false) {
  return kind | (anchored ? kElasticAnchorBit : 0) | (index << 3);
}

struct SolverArrays {
  std::int32_t elementCount = 0;
  std::int32_t nodeCount = 0;
  ElementShape shape;

  // Elements (E).
  const std::int32_t* elementNodes = nullptr;  ///< E x 8 node ids, VTK corner order
  const float* elementMu = nullptr;            ///< MPa
  const float* elementKappa = nullptr;         ///< MPa
  const std::int32_t* fibreOffsets = nullptr;  ///< E + 1: fibres of element e are [offsets[e], offsets[e+1])
  const Vec4* fibreDirectionWeight = nullptr;  ///< unit direction (xyz) and muscle weight (w)
  const std::int32_t* fibreMuscle = nullptr;   ///< muscle index of each fibre

  // Nodes (N).
  const std::int32_t* nodeSlotOffsets = nullptr;  ///< N + 1, into nodeSlots
  const std::int32_t* nodeSlots = nullptr;        ///< corner slots c · E + e that touch the node
  const float* nodeInverseMass = nullptr;         ///< 1/g
  const std::int32_t* nodeConstraint = nullptr;   ///< NodeKind | kElasticAnchorBit | index << 3
  /// N, k/m of the node's elastic anchor, 1/ms²; read only where the node's anchor bit is set (null
  /// in a model without anchors)
  const float* elasticAnchorRate = nullptr;
  const Vec4* slidingReference = nullptr;        ///< per sliding record: offset in its anchor cell, target distance (w)
  const SlidingAnchor* slidingAnchor = nullptr;  ///< per sliding record: anchor cell and surface index
  DistanceFieldView surfaces[kMaxSlidingSurfaces];

  // State, updated in place by the node pass (each node reads and writes only its own entries).
  // The state is u_n and the increment d_n = u_n − u_{n−1} rather than u_n and u_{n−1}: forming
  // 2 u_n − u_{n−1} in single precision cancels most digits of a small step, while the increment
  // update d_{n+1} = ((1 − αΔt/2) d_n + Δt² a_n) / (1 + αΔt/2) keeps them.
  Vec4* cornerForces = nullptr;  ///< 8 x E internal corner forces, slot c · E + e
  Vec4* displacement = nullptr;  ///< u_n, mm
  Vec4* increment = nullptr;     ///< d_n = u_n − u_{n−1}, mm

  // Diagnostics (frame steps only).
  float* elementStrainEnergy = nullptr;
  float* elementHourglassEnergy = nullptr;
  float* elementVonMises = nullptr;
  float* nodeKineticEnergy = nullptr;
  Vec4* nodeInternalForce = nullptr;  ///< gathered internal force per node (reaction on rigid nodes), N
  Vec4* frameDisplacement = nullptr;  ///< u_n of the frame step (the pass overwrites displacement)

  /// Lowest node index whose displacement became non-finite or exceeded the blow-up limit; INT32_MAX
  /// while none has.
  std::int32_t* blowupNode = nullptr;
};

/// Everything that changes from step to step, passed by value.
struct StepLoads {
  float muscleStress[kMaxMuscles] = {};              ///< activation(t) × maximum stress, MPa
  Vec3 groupDisplacement[kMaxRigidGroups + 1] = {};  ///< [0] is the fixed group (zero)
  Vec3 loadForce[kMaxLoadGroups] = {};               ///< force per node of each load group, N
  Vec3 gravity;                                      ///< mm/ms²
  float timeStepSquared = 0;                         ///< Δt², ms²
  float dampingTerm = 0;                             ///< α Δt / 2 (α: mass-proportional damping, 1/ms)
  float inverseStepSquared = 0;                      ///< 1 / Δt², 1/ms²
  float hourglassCoefficient = 1.0f;
  float blowupDisplacementSquared = 1e30f;  ///< |u|² above which a node counts as blown up
  /// mm; 0 runs the Newton steps until the residual is exactly 0 (at most 4), which keeps the
  /// projection a smooth function of the state: a tolerance makes nearby states project differently.
  float slidingTolerance = 0.0f;
  std::int32_t diagnostics = 0;  ///< non-zero on frame steps
};

}  // namespace hexflesh::solver
