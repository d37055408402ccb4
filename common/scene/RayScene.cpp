#include "hexflesh/scene/RayScene.h"

#include <embree3/rtcore.h>
#include <fmt/core.h>

#include <algorithm>
#include <limits>

#include "hexflesh/scene/EmbreeHits.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
using embree::CollectingContext;
using embree::RawHit;

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  /// Per surface, per triangle: sign of the triangle normal's component along each axis.
  std::vector<std::vector<std::array<std::int8_t, 3>>> facing;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayScene::RayScene(const std::vector<const SurfaceMesh*>& surfaces) : impl_(new Impl), surfaces_(surfaces) {
  // No "threads=N": Embree (built on TBB) would then cap the parallelism of the whole process.
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("cannot create an Embree device");
  rtcSetDeviceErrorFunction(impl_->device, embree::throwOnEmbreeError, nullptr);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d high = -low;
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    const SurfaceMesh& mesh = *surfaces[s];
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                 3 * sizeof(float), mesh.vertices.size()));
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      for (int a = 0; a < 3; ++a) vertices[3 * v + a] = static_cast<float>(mesh.vertices[v][a]);
      low = low.cwiseMin(mesh.vertices[v]);
      high = high.cwiseMax(mesh.vertices[v]);
    }
    auto* indices = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), mesh.triangles.size()));
    std::vector<std::array<std::int8_t, 3>> facing(mesh.triangles.size());
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      for (int c = 0; c < 3; ++c) indices[3 * t + c] = static_cast<std::uint32_t>(tri[c]);
      // The sign is taken from the float vertices Embree intersects, so it agrees with its hits.
      const auto at = [&](int c) {
        return Eigen::Vector3d(vertices[3 * tri[c]], vertices[3 * tri[c] + 1], vertices[3 * tri[c] + 2]);
      };
      const Eigen::Vector3d normal = (at(1) - at(0)).cross(at(2) - at(0));
      for (int a = 0; a < 3; ++a) facing[t][a] = static_cast<std::int8_t>((normal[a] > 0) - (normal[a] < 0));
    }
    impl_->facing.push_back(std::move(facing));
    rtcSetGeometryIntersectFilterFunction(geometry, embree::collectHit);
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(impl_->scene, geometry, static_cast<unsigned>(s));
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(impl_->scene);
  mergeDistance_ = 1e-6 * std::max(1.0, (high - low).maxCoeff());
}

RayScene::~RayScene() = default;

namespace {

/// Every hit of the ray origin + t · direction, 0 ≤ t ≤ tfar, into `hits` (overwritten), in the order of
/// the BVH traversal.
void traceAllHits(RTCScene scene, const std::array<float, 3>& origin, const std::array<float, 3>& direction, float tfar,
                  std::vector<RawHit>& hits) {
  hits.clear();
  CollectingContext collecting;
  rtcInitIntersectContext(&collecting.context);
  collecting.hits = &hits;
  RTCRayHit query{};
  query.ray.org_x = origin[0], query.ray.org_y = origin[1], query.ray.org_z = origin[2];
  query.ray.dir_x = direction[0], query.ray.dir_y = direction[1], query.ray.dir_z = direction[2];
  query.ray.tnear = 0.0f;
  query.ray.tfar = tfar;
  query.ray.mask = 0xFFFFFFFFu;
  query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &collecting.context, &query);
}

}  // namespace

void RayScene::segmentHits(std::size_t surface, const Eigen::Vector3f& from, const Eigen::Vector3f& to,
                           std::vector<std::uint32_t>& triangles) const {
  thread_local std::vector<RawHit> hits;
  const Eigen::Vector3f direction = to - from;
  // t from 0 to 1: the direction is the segment's whole length.
  traceAllHits(impl_->scene, {from.x(), from.y(), from.z()}, {direction.x(), direction.y(), direction.z()}, 1.0f, hits);
  triangles.clear();
  for (const RawHit& hit : hits)
    if (hit.geometry == surface) triangles.push_back(hit.triangle);
}

void RayScene::crossings(const std::array<double, 3>& origin, int axis, std::vector<Crossing>& out) const {
  out.clear();
  thread_local std::vector<RawHit> hits;
  std::array<float, 3> direction{0.0f, 0.0f, 0.0f};
  direction[std::size_t(axis)] = 1.0f;
  traceAllHits(impl_->scene,
               {static_cast<float>(origin[0]), static_cast<float>(origin[1]), static_cast<float>(origin[2])}, direction,
               std::numeric_limits<float>::infinity(), hits);

  // Sort by (surface, t, triangle) so that each surface's hits are contiguous and the order does not
  // depend on the order of BVH traversal.
  std::sort(hits.begin(), hits.end(), [](const RawHit& a, const RawHit& b) {
    if (a.geometry != b.geometry) return a.geometry < b.geometry;
    if (a.t != b.t) return a.t < b.t;
    return a.triangle < b.triangle;
  });
  for (std::size_t first = 0; first < hits.size();) {
    // One cluster: hits of one surface, each within mergeDistance of the previous one.
    std::size_t last = first;
    int entering = 0, leaving = 0;
    for (;;) {
      const int facing = impl_->facing[hits[last].geometry][hits[last].triangle][axis];
      const bool duplicate = last > first && hits[last].triangle == hits[last - 1].triangle;
      if (!duplicate) {
        entering += facing < 0;  // outward normal against the direction of travel: going in
        leaving += facing > 0;
      }
      if (last + 1 == hits.size() || hits[last + 1].geometry != hits[first].geometry ||
          double(hits[last + 1].t) - double(hits[last].t) > mergeDistance_)
        break;
      ++last;
    }
    if ((entering > 0) != (leaving > 0)) {
      out.push_back({0.5 * (double(hits[first].t) + double(hits[last].t)),
                     static_cast<std::int32_t>(hits[first].geometry), static_cast<std::int8_t>(entering ? 1 : -1)});
    }
    first = last + 1;
  }
  std::sort(out.begin(), out.end(),
            [](const Crossing& a, const Crossing& b) { return a.t != b.t ? a.t < b.t : a.surface < b.surface; });
}

}  // namespace hexflesh
