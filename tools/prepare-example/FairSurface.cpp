#include "FairSurface.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace hexflesh::prepare {
namespace {

/// Per vertex, its neighbours along triangle edges, sorted.
std::vector<std::vector<std::int32_t>> edgeNeighbours(const SurfaceMesh& mesh) {
  std::vector<std::vector<std::int32_t>> neighbours(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      neighbours[t[k]].push_back(t[(k + 1) % 3]);
      neighbours[t[k]].push_back(t[(k + 2) % 3]);
    }
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return neighbours;
}

/// The movable vertices' directions averaged over their movable neighbours `passes` times and
/// normalised: neighbours then move along nearly parallel lines, which keeps small triangles from
/// tilting over.
std::vector<Eigen::Vector3d> smoothedDirections(const std::vector<std::vector<std::int32_t>>& neighbours,
                                                const std::vector<bool>& movable,
                                                std::vector<Eigen::Vector3d> directions, int passes) {
  for (int pass = 0; pass < passes; ++pass) {
    std::vector<Eigen::Vector3d> next = directions;
    for (std::size_t v = 0; v < directions.size(); ++v) {
      if (!movable[v]) continue;
      Eigen::Vector3d sum = directions[v];
      for (std::int32_t u : neighbours[v])
        if (movable[u]) sum += directions[u];
      next[v] = sum.normalized();
    }
    directions = std::move(next);
  }
  return directions;
}

/// Per vertex, the lowest vertex id of its cluster: the vertices joined by edges shorter than
/// `weldDistance` (marching cubes with adaptivity leaves pairs a few 1e-6 mm apart, whose triangles
/// would fold at the first step that moved the two apart).
std::vector<std::int32_t> shortEdgeClusters(const SurfaceMesh& mesh, double weldDistance) {
  std::vector<std::int32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&](std::int32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = t[k], b = t[(k + 1) % 3];
      if ((mesh.vertices[a] - mesh.vertices[b]).norm() >= weldDistance) continue;
      const std::int32_t ra = root(a), rb = root(b);
      if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
    }
  for (std::size_t v = 0; v < parent.size(); ++v) parent[v] = root(std::int32_t(v));
  return parent;
}

Eigen::Vector3d triangleNormal(const SurfaceMesh& mesh, const std::array<std::int32_t, 3>& t) {
  return (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
}

}  // namespace

FairingResult fairAlongDirections(SurfaceMesh& mesh, const std::vector<bool>& movableVertices,
                                  const std::vector<Eigen::Vector3d>& rawDirections, int iterations, double maxOffset,
                                  double weldDistance) {
  const std::size_t n = mesh.vertices.size();
  const std::vector<std::vector<std::int32_t>> neighbours = edgeNeighbours(mesh);
  // A cluster moves as one, along its members' mean direction, and only if all its members may move.
  const std::vector<std::int32_t> cluster = shortEdgeClusters(mesh, weldDistance);
  std::vector<bool> clusterMovable(n, true);
  for (std::size_t v = 0; v < n; ++v)
    if (!movableVertices[v]) clusterMovable[cluster[v]] = false;
  std::vector<bool> movable(n);
  for (std::size_t v = 0; v < n; ++v) movable[v] = clusterMovable[cluster[v]];
  std::vector<Eigen::Vector3d> directions = smoothedDirections(neighbours, movable, rawDirections, 4);
  std::vector<Eigen::Vector3d> clusterDirection(n, Eigen::Vector3d::Zero());
  for (std::size_t v = 0; v < n; ++v)
    if (movable[v]) clusterDirection[cluster[v]] += directions[v];
  for (std::size_t v = 0; v < n; ++v)
    if (movable[v]) directions[v] = clusterDirection[cluster[v]].normalized();
  std::vector<int> members(n, 0);
  for (std::size_t v = 0; v < n; ++v) ++members[cluster[v]];
  std::vector<Eigen::Vector3d> normalBefore;
  for (const auto& t : mesh.triangles) normalBefore.push_back(triangleNormal(mesh, t));

  const std::vector<Eigen::Vector3d> start = mesh.vertices;
  std::vector<double> offset(n, 0.0), previous(n, 0.0), step(n, 0.0);  // per cluster, at its root
  const auto place = [&](std::int32_t v) { mesh.vertices[v] = start[v] + offset[cluster[v]] * directions[v]; };
  std::int64_t heldBack = 0;
  const auto pass = [&](double factor) {
    std::fill(step.begin(), step.end(), 0.0);
    for (std::size_t v = 0; v < n; ++v) {
      if (!movable[v] || neighbours[v].empty()) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::int32_t u : neighbours[v]) mean += mesh.vertices[u];
      mean /= double(neighbours[v].size());
      step[cluster[v]] += factor * (mean - mesh.vertices[v]).dot(directions[v]) / members[cluster[v]];
    }
    for (std::size_t v = 0; v < n; ++v)
      if (movable[v] && cluster[v] == std::int32_t(v)) offset[v] += step[v];
    for (std::size_t v = 0; v < n; ++v)
      if (movable[v]) place(std::int32_t(v));
  };
  // The limits hold after each pair of steps, not after its λ step alone: a λ step clamped or taken back
  // followed by a whole μ step would push the vertex out, against the smoothing, a little at every pair.
  for (int i = 0; i < iterations; ++i) {
    previous = offset;
    pass(0.5);
    pass(-0.53);
    for (std::size_t v = 0; v < n; ++v)
      if (movable[v] && cluster[v] == std::int32_t(v)) offset[v] = std::clamp(offset[v], -maxOffset, maxOffset);
    for (std::size_t v = 0; v < n; ++v)
      if (movable[v]) place(std::int32_t(v));
    // A pair that would turn a triangle over is taken back for its vertices, until none turns: in the
    // worst case every vertex is back where the last pair left it, where no triangle was turned.
    for (bool turned = true; turned;) {
      turned = false;
      for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        if (normalBefore[f].isZero() || triangleNormal(mesh, mesh.triangles[f]).dot(normalBefore[f]) > 0) continue;
        for (std::int32_t v : mesh.triangles[f]) {
          const std::int32_t root = cluster[v];
          if (!movable[v] || offset[root] == previous[root]) continue;
          offset[root] = previous[root];
          turned = true;
          ++heldBack;
        }
      }
      for (std::size_t v = 0; v < n; ++v)
        if (movable[v]) place(std::int32_t(v));
    }
  }

  FairingResult result;
  for (std::size_t v = 0; v < n; ++v) {
    if (!movable[v]) continue;
    ++result.moved;
    result.welded += cluster[v] != std::int32_t(v);
    result.clamped += std::abs(offset[cluster[v]]) >= maxOffset;
    result.largestOffset = std::max(result.largestOffset, std::abs(offset[cluster[v]]));
  }
  result.heldBack = heldBack;
  return result;
}

}  // namespace hexflesh::prepare
