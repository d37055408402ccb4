#pragma once
// Surfaces for the wrinkle tests: a sheet over a square of (s, t) parameters, placed by a function and
// deformed by a displacement along its normal, and on the flat sheet moved along up.
#include <Eigen/Geometry>

#include <cmath>
#include <functional>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh::test {

/// A point of a sheet and its unit normal, facing the outward side, at parameters (s, t).
struct SheetPoint {
  Eigen::Vector3d position, normal;
};
using SheetPlacement = std::function<SheetPoint(double s, double t)>;

/// The flat sheet of the forehead frame: s along +X, t along +Z (up), facing −Y (outward).
inline SheetPoint flatSheet(double s, double t) { return {{s, 0, t}, {0, -1, 0}}; }

/// A cylinder patch round an axis along X at height 30 mm, `radius` behind the sheet's middle: t is the
/// arc length from the bottom (t = 30 at the front-most line, which faces −Y).
inline SheetPlacement cylinderSheet(double radius) {
  return [radius](double s, double t) {
    const double angle = (t - 30) / radius;
    const Eigen::Vector3d normal(0, -std::cos(angle), std::sin(angle));
    return SheetPoint{Eigen::Vector3d(s, radius, 30) + radius * normal, normal};
  };
}

/// The sheet over s, t in [0, size] with vertices every `step`, each moved by height(s, t) along its normal;
/// triangles split along the same diagonal, facing the outward side.
inline SurfaceMesh makeSheet(double size, double step, const SheetPlacement& place,
                             const std::function<double(double s, double t)>& height = {},
                             const std::string& name = "sheet") {
  SurfaceMesh mesh;
  mesh.name = name;
  const int n = int(std::lround(size / step));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double s = i * step, t = j * step;
      const SheetPoint p = place(s, t);
      mesh.vertices.push_back(p.position + (height ? height(s, t) : 0.0) * p.normal);
    }
  const auto id = [n](int i, int j) { return std::int32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      // (+s) × (+t) faces −Y on the flat sheet: the outward side.
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return mesh;
}

/// A sheet on `flatSheet` (facing −Y, up +Z) with every vertex moved along +Z by up(x, z) of its position.
/// Relief along the normal moves only y, so it leaves x and z at rest and does not mix with the motion.
inline SurfaceMesh movedUp(SurfaceMesh mesh, const std::function<double(double x, double z)>& up) {
  for (auto& p : mesh.vertices) p.z() += up(p.x(), p.z());
  return mesh;
}

}  // namespace hexflesh::test
