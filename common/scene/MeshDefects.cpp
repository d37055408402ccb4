#include "hexflesh/scene/MeshDefects.h"

#include <embree3/rtcore.h>
#include <fmt/core.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>
#include <set>
#include <unordered_map>
#include <utility>

#include "hexflesh/mesh/MeshComponents.h"
#include "hexflesh/scene/EmbreeHits.h"

namespace hexflesh {
namespace {

std::uint64_t edgeKey(std::int32_t a, std::int32_t b) {
  return (std::uint64_t(std::uint32_t(std::min(a, b))) << 32) | std::uint32_t(std::max(a, b));
}

std::int64_t countDuplicateTriangles(const SurfaceMesh& mesh) {
  std::vector<std::array<std::int32_t, 3>> sorted(mesh.triangles);
  for (auto& t : sorted) std::sort(t.begin(), t.end());
  std::sort(sorted.begin(), sorted.end());
  return std::int64_t(sorted.size()) - std::int64_t(std::unique(sorted.begin(), sorted.end()) - sorted.begin());
}

/// Whether the segment a–b passes through the inside of triangle (p, q, r), recomputed in double
/// (Embree's hit is in float, and also reports touching at an end or along an edge): a proper
/// crossing, clear of the segment's ends and of the triangle's edges by a relative 1e-9.
bool segmentCrossesTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p,
                            const Eigen::Vector3d& q, const Eigen::Vector3d& r) {
  constexpr double kClear = 1e-9;
  const Eigen::Vector3d direction = b - a, e1 = q - p, e2 = r - p;
  const Eigen::Vector3d h = direction.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) <= kClear * direction.norm() * e1.norm() * e2.norm()) return false;  // parallel or coplanar
  const Eigen::Vector3d s = a - p;
  const double u = s.dot(h) / det;
  const Eigen::Vector3d k = s.cross(e1);
  const double v = direction.dot(k) / det, t = e2.dot(k) / det;
  return t > kClear && t < 1 - kClear && u > kClear && v > kClear && u + v < 1 - kClear;
}

std::int64_t countSelfIntersectingPairs(const SurfaceMesh& mesh) {
  // Each undirected edge once, with the triangles that use it.
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> edgeTriangles;
  edgeTriangles.reserve(mesh.triangles.size() * 2);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& v = mesh.triangles[t];
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) continue;
    for (int e = 0; e < 3; ++e) edgeTriangles[edgeKey(v[e], v[(e + 1) % 3])].push_back(std::int32_t(t));
  }
  std::vector<std::pair<std::uint64_t, std::vector<std::int32_t>>> edges(edgeTriangles.begin(), edgeTriangles.end());
  std::sort(edges.begin(), edges.end());

  RTCDevice device = rtcNewDevice(nullptr);
  if (!device) throw Error("cannot create an Embree device");
  rtcSetDeviceErrorFunction(device, embree::throwOnEmbreeError, nullptr);
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.vertices.size()));
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    for (int a = 0; a < 3; ++a) vertices[3 * v + a] = float(mesh.vertices[v][a]);
  auto* indices = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), mesh.triangles.size()));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) indices[3 * t + c] = std::uint32_t(mesh.triangles[t][c]);
  rtcSetGeometryIntersectFilterFunction(geometry, embree::collectHit);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene);

  tbb::combinable<std::vector<std::pair<std::int32_t, std::int32_t>>> found;
  tbb::parallel_for(std::size_t{0}, edges.size(), [&](std::size_t e) {
    const std::int32_t from = std::int32_t(edges[e].first >> 32), to = std::int32_t(edges[e].first & 0xffffffffu);
    const Eigen::Vector3f a = mesh.vertices[from].cast<float>(), b = mesh.vertices[to].cast<float>();
    const Eigen::Vector3f direction = b - a;
    thread_local std::vector<embree::RawHit> hits;
    hits.clear();
    embree::CollectingContext collecting;
    rtcInitIntersectContext(&collecting.context);
    collecting.hits = &hits;
    RTCRayHit query{};
    query.ray.org_x = a.x(), query.ray.org_y = a.y(), query.ray.org_z = a.z();
    query.ray.dir_x = direction.x(), query.ray.dir_y = direction.y(), query.ray.dir_z = direction.z();
    query.ray.tnear = 0.0f;
    query.ray.tfar = 1.0f;  // the edge itself: the direction is its whole length
    query.ray.mask = 0xFFFFFFFFu;
    query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &collecting.context, &query);
    for (const embree::RawHit& hit : hits) {
      const auto& other = mesh.triangles[hit.triangle];
      if (std::count(other.begin(), other.end(), from) || std::count(other.begin(), other.end(), to)) continue;
      if (!segmentCrossesTriangle(mesh.vertices[from], mesh.vertices[to], mesh.vertices[other[0]],
                                  mesh.vertices[other[1]], mesh.vertices[other[2]]))
        continue;
      for (const std::int32_t own : edges[e].second) {
        const auto& mine = mesh.triangles[std::size_t(own)];
        const bool sharesVertex = std::any_of(mine.begin(), mine.end(), [&](std::int32_t v) {
          return std::count(other.begin(), other.end(), v) > 0;
        });
        if (!sharesVertex)
          found.local().emplace_back(std::min(own, std::int32_t(hit.triangle)), std::max(own, std::int32_t(hit.triangle)));
      }
    }
  });
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  std::set<std::pair<std::int32_t, std::int32_t>> pairs;
  found.combine_each([&](const auto& local) { pairs.insert(local.begin(), local.end()); });
  return std::int64_t(pairs.size());
}

}  // namespace

std::string MeshDefects::describe() const {
  if (clean() && topology.inconsistentEdges == 0 && topology.degenerateTriangles == 0 && enclosedVolume > 0)
    return fmt::format("{} triangles, clean, encloses {:.6g} mm³", triangles, enclosedVolume);
  return fmt::format(
      "{} triangles: {} boundary edges in {} holes, {} non-manifold edges, {} duplicate and {} degenerate triangles, "
      "{} self-intersecting triangle pairs, {} inconsistently oriented edges; encloses {:.6g} mm³",
      triangles, topology.boundaryEdges, topology.holes, topology.nonManifoldEdges, duplicateTriangles,
      topology.degenerateTriangles, selfIntersectingPairs, topology.inconsistentEdges, enclosedVolume);
}

MeshDefects findMeshDefects(const SurfaceMesh& mesh) {
  MeshDefects defects;
  defects.triangles = std::int64_t(mesh.triangles.size());
  defects.topology = analyseTopology(mesh);
  defects.duplicateTriangles = countDuplicateTriangles(mesh);
  defects.selfIntersectingPairs = countSelfIntersectingPairs(mesh);
  defects.enclosedVolume = enclosedVolume(mesh);
  return defects;
}

}  // namespace hexflesh
