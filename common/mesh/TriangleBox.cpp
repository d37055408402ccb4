#include "hexflesh/mesh/TriangleBox.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace hexflesh {

bool triangleOverlapsBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                         const Eigen::Vector3d& centre, const Eigen::Vector3d& halfSize) {
  // Move the box to the origin.
  const Eigen::Vector3d v[3] = {a - centre, b - centre, c - centre};
  const Eigen::Vector3d e[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
  // The box's face normals: the triangle's bounds against the box's.
  for (int axis = 0; axis < 3; ++axis) {
    const double lo = std::min({v[0][axis], v[1][axis], v[2][axis]});
    const double hi = std::max({v[0][axis], v[1][axis], v[2][axis]});
    if (lo > halfSize[axis] || hi < -halfSize[axis]) return false;
  }
  // The nine cross products of a box axis with a triangle edge.
  for (int axis = 0; axis < 3; ++axis)
    for (const auto& edge : e) {
      const Eigen::Vector3d n = Eigen::Vector3d::Unit(axis).cross(edge);
      if (n.squaredNorm() == 0) continue;  // edge parallel to the box axis: covered by the other axes
      const double p0 = n.dot(v[0]), p1 = n.dot(v[1]), p2 = n.dot(v[2]);
      const double radius = halfSize.cwiseProduct(n.cwiseAbs()).sum();
      if (std::min({p0, p1, p2}) > radius || std::max({p0, p1, p2}) < -radius) return false;
    }
  // The triangle's plane against the box.
  const Eigen::Vector3d normal = e[0].cross(e[1]);
  const double distance = normal.dot(v[0]);
  const double radius = halfSize.cwiseProduct(normal.cwiseAbs()).sum();
  return std::abs(distance) <= radius;
}

}  // namespace hexflesh
