#include "hexflesh/scene/MeshDefects.h"

#include <fmt/core.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>
#include <set>
#include <utility>

#include "hexflesh/mesh/MeshComponents.h"
#include "hexflesh/mesh/TriangleEdges.h"

namespace hexflesh {
namespace {

/// Triangles on the same three vertices as an earlier one, either way round. Two such triangles share
/// the edge between their two smallest vertices, so only the uses of one edge (a run of `edges`)
/// are compared; triangles with a repeated corner have no edges and are compared among themselves.
std::int64_t countDuplicateTriangles(const SurfaceMesh& mesh, const std::vector<TriangleEdge>& edges) {
  const auto sortedCorners = [&](std::size_t t) {
    std::array<std::int32_t, 3> c = mesh.triangles[t];
    std::sort(c.begin(), c.end());
    return c;
  };
  std::int64_t duplicates = 0;
  std::vector<std::int32_t> thirds;
  for (std::size_t first = 0; first < edges.size();) {
    std::size_t end = first;
    thirds.clear();
    for (; end < edges.size() && edges[end].key == edges[first].key; ++end) {
      const auto c = sortedCorners(edges[end].triangle());
      if (std::uint32_t(c[0]) == edges[end].from() && std::uint32_t(c[1]) == edges[end].to()) thirds.push_back(c[2]);
    }
    std::sort(thirds.begin(), thirds.end());
    duplicates +=
        std::int64_t(thirds.size()) - std::int64_t(std::unique(thirds.begin(), thirds.end()) - thirds.begin());
    first = end;
  }
  std::vector<std::array<std::int32_t, 3>> repeated;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    if (hasRepeatedCorner(mesh.triangles[t])) repeated.push_back(sortedCorners(t));
  std::sort(repeated.begin(), repeated.end());
  return duplicates + std::int64_t(repeated.size()) -
         std::int64_t(std::unique(repeated.begin(), repeated.end()) - repeated.begin());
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

/// The pairs of triangles, sharing no vertex, where an edge of one passes through the other: each
/// undirected edge (the runs of `edges`, sortedTriangleEdges) is traced once against the whole mesh.
std::int64_t countSelfIntersectingPairs(const SurfaceMesh& mesh, const std::vector<TriangleEdge>& edges,
                                        const RayScene& scene, std::size_t surface) {
  std::vector<std::size_t> runs;  // where each undirected edge's uses begin, and the end
  for (std::size_t e = 0; e < edges.size(); ++e)
    if (e == 0 || edges[e].key != edges[e - 1].key) runs.push_back(e);
  runs.push_back(edges.size());

  tbb::combinable<std::vector<std::pair<std::int32_t, std::int32_t>>> found;
  tbb::parallel_for(std::size_t{0}, runs.size() - 1, [&](std::size_t run) {
    const std::int32_t from = std::int32_t(edges[runs[run]].from()), to = std::int32_t(edges[runs[run]].to());
    thread_local std::vector<std::uint32_t> hits;
    scene.segmentHits(surface, mesh.vertices[std::size_t(from)].cast<float>(),
                      mesh.vertices[std::size_t(to)].cast<float>(), hits);
    for (const std::uint32_t hit : hits) {
      const auto& other = mesh.triangles[hit];
      if (std::count(other.begin(), other.end(), from) || std::count(other.begin(), other.end(), to)) continue;
      if (!segmentCrossesTriangle(mesh.vertices[from], mesh.vertices[to], mesh.vertices[other[0]],
                                  mesh.vertices[other[1]], mesh.vertices[other[2]]))
        continue;
      for (std::size_t use = runs[run]; use < runs[run + 1]; ++use) {
        const auto own = std::int32_t(edges[use].triangle());
        const auto& mine = mesh.triangles[std::size_t(own)];
        const bool sharesVertex = std::any_of(
            mine.begin(), mine.end(), [&](std::int32_t v) { return std::count(other.begin(), other.end(), v) > 0; });
        if (!sharesVertex)
          found.local().emplace_back(std::min(own, std::int32_t(hit)), std::max(own, std::int32_t(hit)));
      }
    }
  });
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

MeshDefects findMeshDefects(const SurfaceMesh& mesh) { return findMeshDefects(mesh, RayScene({&mesh}), 0); }

MeshDefects findMeshDefects(const SurfaceMesh& mesh, const RayScene& scene, std::size_t surface) {
  MeshDefects defects;
  defects.triangles = std::int64_t(mesh.triangles.size());
  const std::vector<TriangleEdge> edges = sortedTriangleEdges(mesh);
  defects.topology = analyseTopology(mesh, edges);
  defects.duplicateTriangles = countDuplicateTriangles(mesh, edges);
  defects.selfIntersectingPairs = countSelfIntersectingPairs(mesh, edges, scene, surface);
  defects.enclosedVolume = enclosedVolume(mesh);
  return defects;
}

}  // namespace hexflesh
