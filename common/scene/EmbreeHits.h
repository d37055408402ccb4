#pragma once
// What the Embree queries of this folder share: a context that carries every hit along a ray.
#include <embree3/rtcore.h>
#include <fmt/core.h>

#include <cstdint>
#include <vector>

#include "hexflesh/util/Error.h"

namespace hexflesh::embree {

struct RawHit {
  float t;
  std::uint32_t geometry, triangle;
};

/// Embree passes the context to the filter; extending it carries the hit list (Embree 3 idiom).
struct CollectingContext {
  RTCIntersectContext context;
  std::vector<RawHit>* hits;
};

/// An intersect filter that records the hit and rejects it, so that traversal goes on and reports
/// every hit along the ray.
inline void collectHit(const RTCFilterFunctionNArguments* args) {
  auto* collecting = reinterpret_cast<CollectingContext*>(args->context);
  const RTCRay ray = rtcGetRayFromRayN(args->ray, args->N, 0);
  const RTCHit hit = rtcGetHitFromHitN(args->hit, args->N, 0);
  collecting->hits->push_back({ray.tfar, hit.geomID, hit.primID});
  args->valid[0] = 0;
}

inline void throwOnEmbreeError(void*, RTCError code, const char* message) {
  throw Error(fmt::format("Embree error {}: {}", static_cast<int>(code), message ? message : ""));
}

}  // namespace hexflesh::embree
