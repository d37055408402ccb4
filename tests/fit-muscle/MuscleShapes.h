#pragma once
// Closed, outward-oriented meshes of analytic muscles whose fibres are known: the image of the unit
// cube's boundary under a map (a bent sheet, a fan of a cone) and a torus.
#include <Eigen/Core>

#include <cmath>
#include <functional>
#include <map>
#include <utility>

#include "hexflesh/mesh/MeshComponents.h"
#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh::test {

constexpr double kShapePi = 3.14159265358979323846;

inline void orientOutwards(SurfaceMesh& mesh) {
  if (enclosedVolume(mesh) < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
}

/// The boundary of the unit cube (a, b, t) on an na × nb × nt grid, mapped by `map`: a closed mesh of
/// the curvilinear hexahedron, its shared edges sharing vertices.
inline SurfaceMesh mappedCubeMesh(const std::function<Eigen::Vector3d(double, double, double)>& map, int na, int nb,
                                  int nt, const std::string& name) {
  SurfaceMesh mesh;
  mesh.name = name;
  mesh.file = "in-memory";
  std::map<std::array<int, 3>, std::int32_t> index;
  const int n[3] = {na, nb, nt};
  auto vertex = [&](std::array<int, 3> ijk) {
    const auto found = index.find(ijk);
    if (found != index.end()) return found->second;
    const std::int32_t v = std::int32_t(mesh.vertices.size());
    mesh.vertices.push_back(map(double(ijk[0]) / n[0], double(ijk[1]) / n[1], double(ijk[2]) / n[2]));
    index[ijk] = v;
    return v;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      for (int i = 0; i < n[u]; ++i)
        for (int j = 0; j < n[w]; ++j) {
          std::array<int, 3> c[4];
          for (int k = 0; k < 4; ++k) {
            c[k][axis] = side * n[axis];
            c[k][u] = i + (k == 1 || k == 2);
            c[k][w] = j + (k >= 2);
          }
          std::int32_t q[4] = {vertex(c[0]), vertex(c[1]), vertex(c[2]), vertex(c[3])};
          if (side)
            mesh.triangles.push_back({q[0], q[1], q[2]}), mesh.triangles.push_back({q[0], q[2], q[3]});
          else
            mesh.triangles.push_back({q[0], q[2], q[1]}), mesh.triangles.push_back({q[0], q[3], q[2]});
        }
    }
  orientOutwards(mesh);
  return mesh;
}

/// Part of a cylinder shell round the z-axis: radii [r0, r1], angles [−half, half] from +y, z in [0, length].
inline SurfaceMesh bentSheetMesh(double r0, double r1, double half, double length) {
  return mappedCubeMesh(
      [=](double a, double b, double t) {
        const double angle = -half + 2 * half * a, r = r0 + (r1 - r0) * t;
        return Eigen::Vector3d(r * std::sin(angle), r * std::cos(angle), length * b);
      },
      48, 40, 3, "bent_sheet");
}

/// A sector of a cone shell with its apex at the origin: generators g(ψ) at `slope` below the xy-plane
/// for ψ in [−half, half] round the z-axis, from distance rho0 to rho1, `thickness` along the cone's normal.
inline Eigen::Vector3d coneGenerator(double psi, double slope) {
  return {std::cos(slope) * std::cos(psi), std::cos(slope) * std::sin(psi), -std::sin(slope)};
}
inline SurfaceMesh coneFanMesh(double rho0, double rho1, double half, double slope, double thickness) {
  return mappedCubeMesh(
      [=](double a, double b, double t) {
        const double psi = -half + 2 * half * a, rho = rho0 + (rho1 - rho0) * b;
        const Eigen::Vector3d g = coneGenerator(psi, slope);
        const Eigen::Vector3d normal(std::sin(slope) * std::cos(psi), std::sin(slope) * std::sin(psi), std::cos(slope));
        return Eigen::Vector3d(rho * g + (t - 0.5) * thickness * normal);
      },
      40, 48, 3, "cone_fan");
}

/// A torus round the z-axis, ring radius R, tube radius r.
inline SurfaceMesh torusMesh(double R, double r, int around, int section) {
  SurfaceMesh mesh;
  mesh.name = "torus";
  mesh.file = "in-memory";
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < section; ++j) {
      const double theta = 2 * kShapePi * i / around, phi = 2 * kShapePi * j / section;
      const double rho = R + r * std::cos(phi);
      mesh.vertices.emplace_back(rho * std::cos(theta), rho * std::sin(theta), r * std::sin(phi));
    }
  auto at = [&](int i, int j) { return std::int32_t((i % around) * section + (j % section)); };
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < section; ++j) {
      mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  orientOutwards(mesh);
  return mesh;
}

/// The angle between two lines (directions up to sign), degrees.
inline double lineAngleDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::min(1.0, std::abs(a.normalized().dot(b.normalized())));
  return std::acos(c) * 180.0 / kShapePi;
}

}  // namespace hexflesh::test
