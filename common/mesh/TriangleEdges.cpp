#include "hexflesh/mesh/TriangleEdges.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <unordered_map>

namespace hexflesh {

std::vector<TriangleEdge> sortedTriangleEdges(const SurfaceMesh& mesh) {
  std::vector<TriangleEdge> edges;
  edges.reserve(3 * mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& c = mesh.triangles[t];
    if (hasRepeatedCorner(c)) continue;
    for (std::size_t k = 0; k < 3; ++k) {
      const auto from = std::uint32_t(c[k]), to = std::uint32_t(c[(k + 1) % 3]);
      edges.push_back({(std::uint64_t(std::min(from, to)) << 32) | std::max(from, to), std::uint32_t(3 * t + k)});
    }
  }
  tbb::parallel_sort(edges.begin(), edges.end());  // the pairs are distinct: one order for any threads
  return edges;
}

MeshTopology analyseTopology(const SurfaceMesh& mesh, const std::vector<TriangleEdge>& edges) {
  MeshTopology topology;
  for (const auto& t : mesh.triangles) {
    if (hasRepeatedCorner(t)) {
      ++topology.degenerateTriangles;
      continue;
    }
    const Eigen::Vector3d& a = mesh.vertices[std::size_t(t[0])];
    if ((mesh.vertices[std::size_t(t[1])] - a).cross(mesh.vertices[std::size_t(t[2])] - a).squaredNorm() == 0.0)
      ++topology.degenerateTriangles;
  }
  // Per undirected edge: how many triangles use it, and the sum of its directions (+1 where a corner
  // runs from the smaller vertex index to the larger); two consistently oriented triangles traverse a
  // shared edge in opposite directions, so their sum is 0.
  std::vector<std::uint64_t> boundary;
  for (std::size_t first = 0; first < edges.size();) {
    std::size_t end = first;
    int direction = 0;
    for (; end < edges.size() && edges[end].key == edges[first].key; ++end) {
      const auto& c = mesh.triangles[edges[end].triangle()];
      direction += std::uint32_t(c[edges[end].corner % 3]) == edges[end].from() ? 1 : -1;
    }
    const std::size_t uses = end - first;
    if (uses == 1) boundary.push_back(edges[first].key);
    if (uses > 2) ++topology.nonManifoldEdges;
    if (uses == 2 && direction != 0) ++topology.inconsistentEdges;
    first = end;
  }
  topology.boundaryEdges = std::int64_t(boundary.size());
  // Holes: the boundary edges joined at shared vertices (union–find over their vertices).
  std::unordered_map<std::uint32_t, std::uint32_t> parent;
  const auto root = [&](std::uint32_t v) {
    while (parent.at(v) != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const std::uint64_t key : boundary) {
    const std::uint32_t a = std::uint32_t(key >> 32), b = std::uint32_t(key);
    parent.emplace(a, a);
    parent.emplace(b, b);
    const std::uint32_t ra = root(a), rb = root(b);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }
  for (const auto& [vertex, up] : parent) topology.holes += root(vertex) == vertex;
  return topology;
}

}  // namespace hexflesh
