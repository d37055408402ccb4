#include "hexflesh/mesh/MeshComponents.h"

#include <algorithm>
#include <numeric>

namespace hexflesh {

double enclosedVolume(const SurfaceMesh& mesh) {
  double volume = 0.0;
  for (const auto& t : mesh.triangles)
    volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  return volume / 6.0;
}

double surfaceArea(const SurfaceMesh& mesh) {
  double area = 0.0;
  for (const auto& t : mesh.triangles)
    area += 0.5 * (mesh.vertices[std::size_t(t[1])] - mesh.vertices[std::size_t(t[0])])
                      .cross(mesh.vertices[std::size_t(t[2])] - mesh.vertices[std::size_t(t[0])])
                      .norm();
  return area;
}

Eigen::Vector3d vertexCentroid(const SurfaceMesh& mesh, const std::vector<std::int32_t>& vertices) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const std::int32_t v : vertices) sum += mesh.vertices[std::size_t(v)];
  return sum / double(vertices.size());
}

std::vector<std::vector<std::int32_t>> triangleComponents(const SurfaceMesh& mesh) {
  std::vector<std::int32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::int32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& t : mesh.triangles)
    for (int e = 1; e < 3; ++e) {
      const std::int32_t a = find(t[0]), b = find(t[e]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<std::int32_t> slot(mesh.vertices.size(), -1);
  std::vector<std::vector<std::int32_t>> components;
  for (std::int32_t f = 0; f < std::int32_t(mesh.triangles.size()); ++f) {
    const std::int32_t root = find(mesh.triangles[f][0]);
    if (slot[root] < 0) {
      slot[root] = std::int32_t(components.size());
      components.emplace_back();
    }
    components[slot[root]].push_back(f);
  }
  std::stable_sort(components.begin(), components.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return components;
}

SurfaceMesh subMesh(const SurfaceMesh& mesh, const std::vector<std::int32_t>& triangles, const std::string& name) {
  SurfaceMesh part;
  part.name = name;
  std::vector<std::int32_t> renumbered(mesh.vertices.size(), -1);
  for (const std::int32_t f : triangles) {
    std::array<std::int32_t, 3> t;
    for (int c = 0; c < 3; ++c) {
      std::int32_t& v = renumbered[mesh.triangles[f][c]];
      if (v < 0) {
        v = std::int32_t(part.vertices.size());
        part.vertices.push_back(mesh.vertices[mesh.triangles[f][c]]);
      }
      t[c] = v;
    }
    part.triangles.push_back(t);
  }
  return part;
}

}  // namespace hexflesh
