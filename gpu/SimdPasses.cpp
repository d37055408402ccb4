// Highway compiles this file once per instruction set (foreach_target.h includes it again for each);
// the part under HWY_ONCE picks one at run time. Within a target's namespace the kernels' number type
// is Lanes (one float per element or node of the batch), the element kernel's corner CornerLanes.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "hexflesh/solver/SimdPasses.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "hexflesh/solver/SimdPasses.h"
#include "hexflesh/solver/StepKernels.h"

HWY_BEFORE_NAMESPACE();
namespace hexflesh::solver::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using FloatTag = hn::ScalableTag<float>;
using IntTag = hn::RebindToSigned<FloatTag>;
using IntVector = hn::Vec<IntTag>;

/// One float per element of a batch. Every operation is one IEEE operation per lane (no fused
/// multiply-add: this file is built with -ffp-contract=off), so lane l computes exactly what
/// elementPass computes for element l. The operations are plain `inline`: the kernel's templates,
/// defined outside this target's region, are forced inline into elementPassBatches (HEXFLESH_FORCE_INLINE),
/// where these then inline too; forced themselves, GCC would have to inline them into the templates'
/// own bodies, which are compiled without this target, and refuses.
struct Lanes {
  hn::Vec<FloatTag> v;
  Lanes() = default;
  Lanes(float x) : v(hn::Set(FloatTag(), x)) {}  // NOLINT: literals of the kernel broadcast
  explicit Lanes(hn::Vec<FloatTag> x) : v(x) {}
};
inline Lanes operator+(const Lanes& a, const Lanes& b) { return Lanes(hn::Add(a.v, b.v)); }
inline Lanes operator-(const Lanes& a, const Lanes& b) { return Lanes(hn::Sub(a.v, b.v)); }
inline Lanes operator*(const Lanes& a, const Lanes& b) { return Lanes(hn::Mul(a.v, b.v)); }
inline Lanes operator/(const Lanes& a, const Lanes& b) { return Lanes(hn::Div(a.v, b.v)); }

/// Which lanes a condition holds in; the kernel's fibre loop updates only those.
struct LaneMask {
  hn::Mask<FloatTag> m;
};
inline LaneMask operator!=(const Lanes& a, const Lanes& b) { return {hn::Ne(a.v, b.v)}; }
inline bool anyLane(const LaneMask& mask) { return !hn::AllFalse(FloatTag(), mask.m); }
inline Lanes selectLanes(const LaneMask& mask, const Lanes& yes, const Lanes& no) {
  return Lanes(hn::IfThenElse(mask.m, yes.v, no.v));
}

/// inverseCubeRootGuess lane by lane: the integer division of the float's bits by 3 has no Highway
/// operation, and the scalar one is what the other backends do.
inline Lanes inverseCubeRootGuess(const Lanes& J) {
  const FloatTag d;
  const IntTag di;
  HWY_ALIGN std::int32_t bits[HWY_MAX_BYTES / sizeof(std::int32_t)];
  hn::Store(hn::BitCast(di, J.v), di, bits);
  for (std::size_t l = 0; l < hn::Lanes(di); ++l) bits[l] = 0x54a2fa8c - bits[l] / 3;
  return Lanes(hn::BitCast(d, hn::Load(di, bits)));
}

/// The x, y, z of one corner of every element of the batch (Lane4's counterpart).
struct CornerLanes {
  Lanes v[3];
  Lanes& operator[](int i) { return v[i]; }
  const Lanes& operator[](int i) const { return v[i]; }
};
inline CornerLanes makeLanes(const Lanes& x, const Lanes& y, const Lanes& z) { return {{x, y, z}}; }
inline CornerLanes operator+(const CornerLanes& a, const CornerLanes& b) {
  return {{a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2]}};
}
inline CornerLanes operator-(const CornerLanes& a, const CornerLanes& b) {
  return {{a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2]}};
}
inline CornerLanes operator*(const Lanes& s, const CornerLanes& a) { return {{s * a.v[0], s * a.v[1], s * a.v[2]}}; }

/// x, y and z of the Vec4 records `index` (in Vec4 units) of `records`.
inline Vector3<Lanes> gatherXyz(const Vec4* records, const IntVector& index) {
  const FloatTag d;
  const float* base = &records->x;
  const IntVector at = hn::ShiftLeft<2>(index);
  return {Lanes(hn::GatherIndex(d, base, at)), Lanes(hn::GatherIndex(d, base + 1, at)),
          Lanes(hn::GatherIndex(d, base + 2, at))};
}

void elementPassBatches(const SolverArrays& a, const StepLoads& loads, std::int32_t first, std::int32_t batches) {
  const FloatTag d;
  const IntTag di;
  const std::int32_t lanes = std::int32_t(hn::Lanes(d));
  // Element l of the batch has its corner c at elementNodes[(first + l) · 8 + c].
  const IntVector cornerRow = hn::ShiftLeft<3>(hn::Iota(di, 0));
  for (std::int32_t batch = 0; batch < batches; ++batch) {
    const std::int32_t e = first + batch * lanes;
    CornerLanes u[kCorners];
    for (int c = 0; c < kCorners; ++c) {
      const IntVector nodes = hn::GatherIndex(di, a.elementNodes + std::int64_t(e) * kCorners + c, cornerRow);
      const Vector3<Lanes> displacement = gatherXyz(a.displacement, nodes);
      u[c] = makeLanes(displacement[0], displacement[1], displacement[2]);
    }
    const IntVector fibreBegin = hn::LoadU(di, a.fibreOffsets + e);
    const IntVector fibreCount = hn::Sub(hn::LoadU(di, a.fibreOffsets + e + 1), fibreBegin);
    const int mostFibres = hn::GetLane(hn::MaxOfLanes(di, fibreCount));
    // Fibre k of each element. An element without a k-th fibre reads fibre 0 (there is one: another
    // element of the batch has k + 1 fibres) and gets stress 0, which the kernel leaves out.
    const auto fibreAt = [&](int k) {
      const auto has = hn::Lt(hn::Set(di, k), fibreCount);
      const IntVector index = hn::IfThenElseZero(has, hn::Add(fibreBegin, hn::Set(di, k)));
      const Lanes weight(hn::GatherIndex(d, &a.fibreDirectionWeight->w, hn::ShiftLeft<2>(index)));
      const Lanes muscleStress(hn::GatherIndex(d, loads.muscleStress, hn::GatherIndex(di, a.fibreMuscle, index)));
      FibreStressOf<Lanes> fibre;
      fibre.direction = gatherXyz(a.fibreDirectionWeight, index);
      fibre.stress = Lanes(hn::IfThenElseZero(hn::RebindMask(d, has), (weight * muscleStress).v));
      return fibre;
    };
    const Lanes mu(hn::LoadU(d, a.elementMu + e)), kappa(hn::LoadU(d, a.elementKappa + e));
    CornerLanes force[kCorners];
    computeElementForcesOf(a.shape, u, mu, kappa, loads.hourglassCoefficient, mostFibres, fibreAt, force,
                           static_cast<ElementStressState<Lanes>*>(nullptr));
    for (int c = 0; c < kCorners; ++c)
      hn::StoreInterleaved4(force[c][0].v, force[c][1].v, force[c][2].v, hn::Zero(d), d,
                            &a.cornerForces[std::int64_t(c) * a.elementCount + e].x);
  }
}

inline Vector3<Lanes> selectLanes(const LaneMask& mask, const Vector3<Lanes>& yes, const Vector3<Lanes>& no) {
  return {selectLanes(mask, yes[0], no[0]), selectLanes(mask, yes[1], no[1]), selectLanes(mask, yes[2], no[2])};
}

/// Rows `index` of an array of Vec3 (loads.loadForce, loads.groupDisplacement).
inline Vector3<Lanes> gatherVec3(const Vec3* rows, const IntVector& index) {
  const FloatTag d;
  const float* base = &rows->v[0];
  const IntVector at = hn::Mul(index, hn::Set(IntTag(), 3));
  return {Lanes(hn::GatherIndex(d, base, at)), Lanes(hn::GatherIndex(d, base + 1, at)),
          Lanes(hn::GatherIndex(d, base + 2, at))};
}

/// Nodes `first`, `first` + 1, ... of a Vec4 array (u_n, d_n), and storing them back with w = 0.
inline Vector3<Lanes> loadXyz(const Vec4* rows) {
  const FloatTag d;
  hn::Vec<FloatTag> x, y, z, w;
  hn::LoadInterleaved4(d, &rows->x, x, y, z, w);
  return {Lanes(x), Lanes(y), Lanes(z)};
}
inline void storeXyz(const Vector3<Lanes>& value, Vec4* rows) {
  const FloatTag d;
  hn::StoreInterleaved4(value[0].v, value[1].v, value[2].v, hn::Zero(d), d, &rows->x);
}

/// Adds nodePass's sliding correction to the increments of the `sliding` lanes, one lane at a time: the
/// projection onto the surface walks the distance field's bricks with Newton steps that stop when
/// each node's residual does.
inline void correctSlidingLanes(const SolverArrays& a, const StepLoads& loads, hn::Mask<IntTag> sliding,
                                const IntVector& index, const Vector3<Lanes>& current, Vector3<Lanes>& increment) {
  const FloatTag d;
  const IntTag di;
  constexpr std::size_t kMax = HWY_MAX_BYTES / sizeof(float);
  HWY_ALIGN float u[3][kMax], du[3][kMax];
  HWY_ALIGN std::int32_t record[kMax], isSliding[kMax];
  for (int axis = 0; axis < 3; ++axis) {
    hn::Store(current[axis].v, d, u[axis]);
    hn::Store(increment[axis].v, d, du[axis]);
  }
  hn::Store(index, di, record);
  hn::Store(hn::VecFromMask(di, sliding), di, isSliding);
  for (std::size_t l = 0; l < hn::Lanes(d); ++l)
    if (isSliding[l]) {
      const Vec3 corrected =
          slidingIncrement(a, loads, record[l], Vec3(u[0][l], u[1][l], u[2][l]), Vec3(du[0][l], du[1][l], du[2][l]));
      for (int axis = 0; axis < 3; ++axis) du[axis][l] = corrected[axis];
    }
  for (int axis = 0; axis < 3; ++axis) increment[axis] = Lanes(hn::Load(d, du[axis]));
}

void nodePassBatches(const SolverArrays& a, const StepLoads& loads, std::int32_t first, std::int32_t batches) {
  const FloatTag d;
  const IntTag di;
  const std::int32_t lanes = std::int32_t(hn::Lanes(d));
  for (std::int32_t batch = 0; batch < batches; ++batch) {
    const std::int32_t n = first + batch * lanes;
    const IntVector constraint = hn::LoadU(di, a.nodeConstraint + n);
    const IntVector kind = hn::And(constraint, hn::Set(di, 3));
    // The corner slots in nodePass's order; a node with fewer slots than s stops adding.
    const IntVector slotBegin = hn::LoadU(di, a.nodeSlotOffsets + n);
    const IntVector slotCount = hn::Sub(hn::LoadU(di, a.nodeSlotOffsets + n + 1), slotBegin);
    const int mostSlots = hn::GetLane(hn::MaxOfLanes(di, slotCount));
    Vector3<Lanes> internal;
    for (int slot = 0; slot < mostSlots; ++slot) {
      const auto has = hn::Lt(hn::Set(di, slot), slotCount);
      const IntVector corner =
          hn::GatherIndex(di, a.nodeSlots, hn::IfThenElseZero(has, hn::Add(slotBegin, hn::Set(di, slot))));
      internal = selectLanes(LaneMask{hn::RebindMask(d, has)}, internal + gatherXyz(a.cornerForces, corner), internal);
    }
    const Vector3<Lanes> current = loadXyz(a.displacement + n), increment = loadXyz(a.increment + n);
    const Lanes inverseMass(hn::LoadU(d, a.nodeInverseMass + n));
    const IntVector index = hn::ShiftRight<3>(constraint);
    const auto rigid = hn::Eq(kind, hn::Set(di, kRigidNode)), loaded = hn::Eq(kind, hn::Set(di, kLoadedNode));
    const auto anchored = hn::Ne(hn::And(constraint, hn::Set(di, kElasticAnchorBit)), hn::Zero(di));
    const LaneMask isAnchored{hn::RebindMask(d, anchored)};
    // The rates exist only in a model with anchors, and only then is a node's anchor bit set.
    const Lanes anchorRate = hn::AllFalse(di, anchored)
                                 ? Lanes(0.0f)
                                 : Lanes(hn::IfThenElseZero(isAnchored.m, hn::LoadU(d, a.elasticAnchorRate + n)));
    const Vector3<Lanes> acceleration = nodeAcceleration(
        loads, inverseMass, internal, LaneMask{hn::RebindMask(d, loaded)},
        gatherVec3(loads.loadForce, hn::IfThenElseZero(loaded, index)), isAnchored, anchorRate, current);
    Vector3<Lanes> freeIncrement = dampedIncrement(loads, increment, acceleration);
    const auto sliding = hn::Eq(kind, hn::Set(di, kSlidingNode));
    if (!hn::AllFalse(di, sliding)) correctSlidingLanes(a, loads, sliding, index, current, freeIncrement);
    const Vector3<Lanes> prescribed = gatherVec3(loads.groupDisplacement, hn::IfThenElseZero(rigid, index));
    const LaneMask isRigid{hn::RebindMask(d, rigid)};
    const Vector3<Lanes> next = selectLanes(isRigid, prescribed, current + freeIncrement);
    const Vector3<Lanes> nextIncrement = selectLanes(isRigid, prescribed - current, freeIncrement);
    storeXyz(next, a.displacement + n);
    storeXyz(nextIncrement, a.increment + n);
    const Lanes magnitude2 = dot(next, next);
    const auto blownUp = hn::Not(hn::Le(magnitude2.v, hn::Set(d, loads.blowupDisplacementSquared)));  // NaN too
    if (!hn::AllFalse(d, blownUp)) {
      HWY_ALIGN float m2[HWY_MAX_BYTES / sizeof(float)];
      hn::Store(magnitude2.v, d, m2);
      for (std::int32_t l = 0; l < lanes; ++l)
        if (!(m2[l] <= loads.blowupDisplacementSquared)) reportBlowup(a.blowupNode, n + l);
    }
  }
}

int batchLanes() { return int(hn::Lanes(FloatTag())); }

}  // namespace hexflesh::solver::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <fmt/core.h>

#include <cstdlib>
#include <cstring>

#include "hexflesh/util/Error.h"

namespace hexflesh::solver {
namespace {

constexpr SimdPath kPaths[] = {SimdPath::Avx512, SimdPath::Avx2, SimdPath::Scalar};

/// The Highway target of a path, 0 where this build has none.
std::int64_t highwayTarget(SimdPath path) {
  switch (path) {
    case SimdPath::Avx512:
      return HWY_TARGETS & HWY_AVX3;
    case SimdPath::Avx2:
      return HWY_TARGETS & HWY_AVX2;
    case SimdPath::Scalar:
      break;
  }
  return 0;
}

}  // namespace

const char* simdPathName(SimdPath path) {
  switch (path) {
    case SimdPath::Avx512:
      return "avx512";
    case SimdPath::Avx2:
      return "avx2";
    case SimdPath::Scalar:
      break;
  }
  return "scalar";
}

bool simdPathSupported(SimdPath path) {
  if (path == SimdPath::Scalar) return true;
  const std::int64_t target = highwayTarget(path);
  return target != 0 && (hwy::SupportedTargets() & target) != 0;
}

SimdPath widestSimdPath() {
  for (const SimdPath path : kPaths)
    if (simdPathSupported(path)) return path;
  return SimdPath::Scalar;
}

SimdPath parseSimdPath(const char* setting) {
  if (!setting || !*setting || std::strcmp(setting, "auto") == 0) return widestSimdPath();
  for (const SimdPath path : kPaths)
    if (std::strcmp(setting, simdPathName(path)) == 0) {
      if (!simdPathSupported(path))
        throw Error(fmt::format("HEXFLESH_SIMD={}: this CPU cannot run the {} element pass; the widest it runs is {}",
                                setting, setting, simdPathName(widestSimdPath())));
      return path;
    }
  throw Error(fmt::format("HEXFLESH_SIMD={}: expected auto, avx512, avx2 or scalar", setting));
}

SimdPath simdPathFromEnvironment() { return parseSimdPath(std::getenv("HEXFLESH_SIMD")); }

int simdLanes(SimdPath path) {
  switch (path) {
#if HWY_TARGETS & HWY_AVX3
    case SimdPath::Avx512:
      return N_AVX3::batchLanes();
#endif
#if HWY_TARGETS & HWY_AVX2
    case SimdPath::Avx2:
      return N_AVX2::batchLanes();
#endif
    default:
      break;
  }
  return 1;
}

void simdElementPass(SimdPath path, const SolverArrays& a, const StepLoads& loads, std::int32_t first,
                     std::int32_t batches) {
  switch (path) {
#if HWY_TARGETS & HWY_AVX3
    case SimdPath::Avx512:
      return N_AVX3::elementPassBatches(a, loads, first, batches);
#endif
#if HWY_TARGETS & HWY_AVX2
    case SimdPath::Avx2:
      return N_AVX2::elementPassBatches(a, loads, first, batches);
#endif
    default:
      break;
  }
  for (std::int32_t e = first; e < first + batches; ++e) elementPass(a, loads, e);
}

void simdNodePass(SimdPath path, const SolverArrays& a, const StepLoads& loads, std::int32_t first,
                  std::int32_t batches) {
  switch (path) {
#if HWY_TARGETS & HWY_AVX3
    case SimdPath::Avx512:
      return N_AVX3::nodePassBatches(a, loads, first, batches);
#endif
#if HWY_TARGETS & HWY_AVX2
    case SimdPath::Avx2:
      return N_AVX2::nodePassBatches(a, loads, first, batches);
#endif
    default:
      break;
  }
  for (std::int32_t n = first; n < first + batches; ++n) nodePass(a, loads, n);
}

}  // namespace hexflesh::solver
#endif  // HWY_ONCE
