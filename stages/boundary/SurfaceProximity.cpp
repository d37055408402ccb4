#include "hexflesh/boundary/SurfaceProximity.h"

#include <embree3/rtcore.h>
#include <fmt/core.h>
#include <openvdb/math/Proximity.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "hexflesh/mesh/TriangleBox.h"
#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

void throwOnEmbreeError(void*, RTCError code, const char* message) {
  throw Error(fmt::format("Embree error {}: {}", static_cast<int>(code), message ? message : ""));
}

Eigen::Vector3d normalisedOrZero(const Eigen::Vector3d& v) {
  const double length = v.norm();
  return length > 0 ? Eigen::Vector3d(v / length) : Eigen::Vector3d::Zero();
}

openvdb::Vec3d vdb(const Eigen::Vector3d& p) { return openvdb::Vec3d(p.x(), p.y(), p.z()); }

/// The point of triangle t closest to `query`, and its barycentric weights.
openvdb::Vec3d closestPointOfTriangle(const SurfaceMesh& mesh, std::size_t t, const Eigen::Vector3d& query,
                                      openvdb::Vec3d& uvw) {
  const auto& corners = mesh.triangles[t];
  return openvdb::math::closestPointOnTriangleToPoint(vdb(mesh.vertices[std::size_t(corners[0])]),
                                                      vdb(mesh.vertices[std::size_t(corners[1])]),
                                                      vdb(mesh.vertices[std::size_t(corners[2])]), vdb(query), uvw);
}

}  // namespace

struct SurfaceProximity::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Eigen::Vector3d> faceNormal;    // #F unit, zero for degenerate triangles
  std::vector<Eigen::Vector3d> vertexNormal;  // #V angle-weighted pseudo-normals
  std::vector<Eigen::Vector3d> edgeNormal;    // #F × 3: edge e joins corners e and (e + 1) mod 3
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

SurfaceProximity::SurfaceProximity(const SurfaceMesh& mesh) : mesh_(mesh), impl_(new Impl) {
  const std::size_t triangles = mesh.triangles.size();
  const auto corner = [&](std::size_t t, int c) -> const Eigen::Vector3d& {
    return mesh.vertices[std::size_t(mesh.triangles[t][std::size_t(c)])];
  };
  impl_->faceNormal.resize(triangles);
  impl_->vertexNormal.assign(mesh.vertices.size(), Eigen::Vector3d::Zero());
  impl_->edgeNormal.resize(3 * triangles);
  double extent = 1.0;
  for (const auto& v : mesh.vertices) extent = std::max(extent, v.cwiseAbs().maxCoeff());
  padding_ = 1e-6 * extent;

  // Edges of all triangles sorted by their vertex pair, so that the triangles along one edge are
  // adjacent and their normals sum in triangle order.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> edges;
  edges.reserve(3 * triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    const Eigen::Vector3d &a = corner(t, 0), &b = corner(t, 1), &c = corner(t, 2);
    impl_->faceNormal[t] = normalisedOrZero((b - a).cross(c - a));
    signedVolume_ += a.dot(b.cross(c)) / 6.0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = corner(t, k);
      const Eigen::Vector3d u = corner(t, (k + 1) % 3) - p, w = corner(t, (k + 2) % 3) - p;
      const double lengths = u.norm() * w.norm();
      if (lengths > 0) {
        const double angle = std::acos(std::clamp(u.dot(w) / lengths, -1.0, 1.0));
        impl_->vertexNormal[std::size_t(mesh.triangles[t][std::size_t(k)])] += angle * impl_->faceNormal[t];
      }
      const auto from = std::uint32_t(mesh.triangles[t][std::size_t(k)]);
      const auto to = std::uint32_t(mesh.triangles[t][std::size_t((k + 1) % 3)]);
      edges.emplace_back((std::uint64_t(std::min(from, to)) << 32) | std::max(from, to), std::uint32_t(3 * t + k));
    }
  }
  for (auto& n : impl_->vertexNormal) n = normalisedOrZero(n);
  tbb::parallel_sort(edges.begin(), edges.end());  // the pairs are distinct: one order for any threads
  // Closed as analyseTopology counts it: every edge of the triangles without a repeated corner
  // joins two of them.
  const auto repeated = [&](std::size_t t) {
    const auto& c = mesh.triangles[t];
    return c[0] == c[1] || c[1] == c[2] || c[0] == c[2];
  };
  for (std::size_t first = 0; first < edges.size();) {
    std::size_t end = first, uses = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (; end < edges.size() && edges[end].first == edges[first].first; ++end) {
      sum += impl_->faceNormal[edges[end].second / 3];
      uses += !repeated(edges[end].second / 3);
    }
    const Eigen::Vector3d normal = normalisedOrZero(sum);
    for (std::size_t e = first; e < end; ++e) impl_->edgeNormal[edges[e].second] = normal;
    closed_ = closed_ && (uses == 0 || uses == 2);
    first = end;
  }

  // No "threads=N": Embree (built on TBB) would then cap the parallelism of the whole process.
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("cannot create an Embree device");
  rtcSetDeviceErrorFunction(impl_->device, throwOnEmbreeError, nullptr);
  impl_->scene = rtcNewScene(impl_->device);
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.vertices.size()));
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    for (int a = 0; a < 3; ++a) vertices[3 * v + a] = static_cast<float>(mesh.vertices[v][a]);
  auto* indices = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), triangles));
  for (std::size_t t = 0; t < triangles; ++t)
    for (int c = 0; c < 3; ++c) indices[3 * t + c] = static_cast<std::uint32_t>(mesh.triangles[t][std::size_t(c)]);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl_->scene);
}

SurfaceProximity::~SurfaceProximity() = default;

namespace {

struct BoxQuery {
  const SurfaceMesh* mesh;
  Eigen::Vector3d centre, halfSize;
  bool found = false;
};

bool testBox(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<BoxQuery*>(args->userPtr);
  if (q->found) return false;
  const auto& t = q->mesh->triangles[args->primID];
  const auto& v = q->mesh->vertices;
  if (!triangleOverlapsBox(v[std::size_t(t[0])], v[std::size_t(t[1])], v[std::size_t(t[2])], q->centre, q->halfSize))
    return false;
  q->found = true;
  args->query->radius = 0;  // nothing more to look for
  return true;
}

struct ClosestQuery {
  const SurfaceMesh* mesh;
  const std::vector<Eigen::Vector3d>* faceNormal;
  Eigen::Vector3d query;
  double padding;
  double bestSquared;
  std::uint32_t triangle = std::numeric_limits<std::uint32_t>::max();
};

bool testClosest(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<ClosestQuery*>(args->userPtr);
  const auto& t = q->mesh->triangles[args->primID];
  const auto& v = q->mesh->vertices;
  // The distance to the triangle's plane bounds the distance to the triangle from below.
  const double plane = (q->query - v[std::size_t(t[0])]).dot((*q->faceNormal)[args->primID]);
  if (plane * plane > q->bestSquared) return false;
  openvdb::Vec3d uvw;
  const double squared = (closestPointOfTriangle(*q->mesh, args->primID, q->query, uvw) - vdb(q->query)).lengthSqr();
  if (squared > q->bestSquared || (squared == q->bestSquared && args->primID > q->triangle)) return false;
  q->bestSquared = squared;
  q->triangle = args->primID;
  const float radius = float(std::sqrt(squared) + q->padding);
  if (radius >= args->query->radius) return false;
  args->query->radius = radius;
  return true;
}

}  // namespace

double SurfaceProximity::triangleSquaredDistance(const Eigen::Vector3d& query, std::int32_t triangle) const {
  openvdb::Vec3d uvw;
  return (closestPointOfTriangle(mesh_, std::size_t(triangle), query, uvw) - vdb(query)).lengthSqr();
}

SurfacePoint SurfaceProximity::closestPointOnTriangle(const Eigen::Vector3d& query, std::int32_t triangle) const {
  const auto t = std::size_t(triangle);
  openvdb::Vec3d uvw;
  const openvdb::Vec3d point = closestPointOfTriangle(mesh_, t, query, uvw);
  // The feature that holds the point: the corners whose barycentric weight is not zero.
  int corners[3], count = 0;
  for (int c = 0; c < 3; ++c)
    if (uvw[c] != 0) corners[count++] = c;
  SurfacePoint out;
  if (count == 2)
    out.normal = impl_->edgeNormal[3 * t + std::size_t(corners[1] - corners[0] == 2 ? 2 : corners[0])];
  else if (count == 1)
    out.normal = impl_->vertexNormal[std::size_t(mesh_.triangles[t][std::size_t(corners[0])])];
  else
    out.normal = impl_->faceNormal[t];
  out.point = Eigen::Vector3d(point[0], point[1], point[2]);
  out.distance = std::sqrt((point - vdb(query)).lengthSqr());
  out.signedDistance = (query - out.point).dot(out.normal) < 0 ? -out.distance : out.distance;
  out.triangle = triangle;
  return out;
}

bool SurfaceProximity::overlapsBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& halfSize) const {
  BoxQuery box{&mesh_, centre, halfSize};
  RTCPointQuery query;
  query.x = float(centre.x());
  query.y = float(centre.y());
  query.z = float(centre.z());
  query.time = 0;
  query.radius = float(halfSize.norm() + padding_);
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, testBox, &box);
  return box.found;
}

bool SurfaceProximity::closestPoint(const Eigen::Vector3d& query, double maxDistance, SurfacePoint& out) const {
  ClosestQuery closest{&mesh_,   &impl_->faceNormal,        query,
                       padding_, maxDistance * maxDistance, std::numeric_limits<std::uint32_t>::max()};
  RTCPointQuery point;
  point.x = float(query.x());
  point.y = float(query.y());
  point.z = float(query.z());
  point.time = 0;
  point.radius = float(maxDistance + padding_);
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &point, &context, testClosest, &closest);
  if (closest.triangle == std::numeric_limits<std::uint32_t>::max()) return false;
  out = closestPointOnTriangle(query, std::int32_t(closest.triangle));
  return true;
}

}  // namespace hexflesh
