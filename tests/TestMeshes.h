#pragma once
// Surfaces with known geometry for tests, built in memory (outward-facing, closed).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"
#include "hexflesh/mesh/WriteBinaryStl.h"

namespace hexflesh::test {

/// An axis-aligned box; each face is split along the diagonal from its lowest to its highest corner,
/// so face diagonals line up with rows of samples whose two cross coordinates are equal.
inline SurfaceMesh makeBox(const Eigen::Vector3d& low, const Eigen::Vector3d& high, const std::string& name = "box") {
  SurfaceMesh mesh;
  mesh.name = name;
  for (int c = 0; c < 8; ++c)
    mesh.vertices.emplace_back(c & 1 ? high.x() : low.x(), c & 2 ? high.y() : low.y(), c & 4 ? high.z() : low.z());
  // Quads (counter-clockwise seen from outside) as corner bit patterns.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    // Split along q[0]–q[2], the diagonal from the face's lowest corner to its highest.
    mesh.triangles.push_back({q[0], q[1], q[2]});
    mesh.triangles.push_back({q[0], q[2], q[3]});
  }
  return mesh;
}

/// A sphere made by subdividing an icosahedron `levels` times and projecting onto the sphere.
inline SurfaceMesh makeSphere(const Eigen::Vector3d& centre, double radius, int levels,
                              const std::string& name = "sphere") {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                                    {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  std::vector<std::array<std::int32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                                {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                                {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                                {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    const auto middle = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return midpoint[key] = int(v.size()) - 1;
    };
    std::vector<std::array<std::int32_t, 3>> finer;
    for (const auto& t : f) {
      const int ab = middle(t[0], t[1]), bc = middle(t[1], t[2]), ca = middle(t[2], t[0]);
      finer.push_back({t[0], ab, ca});
      finer.push_back({t[1], bc, ab});
      finer.push_back({t[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    f = std::move(finer);
  }
  SurfaceMesh mesh;
  mesh.name = name;
  for (const auto& p : v) mesh.vertices.push_back(centre + radius * p);
  mesh.triangles = f;
  return mesh;
}

/// Signed volume enclosed by a closed mesh (divergence theorem); positive if outward-facing.
inline double enclosedVolume(const SurfaceMesh& mesh) {
  double volume = 0;
  for (const auto& t : mesh.triangles)
    volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]])) / 6.0;
  return volume;
}

inline void writeObj(const SurfaceMesh& mesh, const std::string& path) {
  std::ofstream out(path);
  out.precision(17);
  for (const auto& p : mesh.vertices) out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const auto& t : mesh.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

/// The vertices of each mesh in `frames` as the bytes of one PC2 point cache, as hexflesh-simulate writes
/// them (docs/solver.md, "Outputs"): the header with `version`, then float32 xyz per point per frame.
inline std::string pointCacheBytes(const std::vector<SurfaceMesh>& frames, std::int32_t version = 1) {
  std::string bytes("POINTCACHE2\0", 12);
  const auto put = [&](auto value) { bytes.append(reinterpret_cast<const char*>(&value), sizeof(value)); };
  put(version);
  put(std::int32_t(frames.empty() ? 0 : frames[0].vertices.size()));
  put(0.0f);
  put(1.0f);
  put(std::int32_t(frames.size()));
  for (const SurfaceMesh& frame : frames)
    for (const auto& p : frame.vertices)
      for (int axis = 0; axis < 3; ++axis) put(float(p[axis]));
  return bytes;
}

}  // namespace hexflesh::test

namespace hexflesh::test {

/// Rounds every coordinate to float, so that all mesh formats (binary STL stores floats) carry the
/// same values.
inline SurfaceMesh roundedToFloat(SurfaceMesh mesh) {
  for (auto& p : mesh.vertices)
    for (int a = 0; a < 3; ++a) p[a] = double(float(p[a]));
  return mesh;
}

inline void writeStlAscii(const SurfaceMesh& mesh, const std::string& path) {
  std::ofstream out(path);
  out.precision(9);
  out << "solid " << mesh.name << '\n';
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n =
        (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).normalized();
    out << " facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n  outer loop\n";
    for (int c = 0; c < 3; ++c) {
      const auto& p = mesh.vertices[t[c]];
      out << "   vertex " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid " << mesh.name << '\n';
}

inline void writePly(const SurfaceMesh& mesh, const std::string& path) {
  std::ofstream out(path);
  out.precision(9);
  out << "ply\nformat ascii 1.0\nelement vertex " << mesh.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << mesh.triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : mesh.vertices) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const auto& t : mesh.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
}

}  // namespace hexflesh::test
