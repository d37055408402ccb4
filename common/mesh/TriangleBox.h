#pragma once
#include <Eigen/Core>

namespace hexflesh {

/// Whether a triangle and an axis-aligned box overlap, touching included (Akenine-Möller's
/// separating-axis test: the box's three face normals, the triangle's normal and the nine cross
/// products of box and triangle edges; the pair is disjoint iff one of these 13 axes separates them).
/// A triangle lying in a face of the box, or touching it at an edge or a corner, overlaps it.
/// @param[in] a, b, c   triangle corners, mm
/// @param[in] centre    box centre, mm
/// @param[in] halfSize  box half-extents, mm, each > 0
bool triangleOverlapsBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                         const Eigen::Vector3d& centre, const Eigen::Vector3d& halfSize);

}  // namespace hexflesh
