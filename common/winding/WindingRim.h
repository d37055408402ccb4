#pragma once
#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// The rim of a triangle soup: its directed edges that no other triangle traverses the other way
/// (with multiplicity), that is the boundary of the soup as a chain. Off the surface, the gradient of
/// the winding number is the Biot–Savart integral over the rim alone,
///   ∇w(x) = (1 / 4π) ∮_rim dl × (y − x) / |y − x|³,
/// so |∇w(x)| ≤ (1 / 4π) Σ_e m_e len_e / dist(x, e)², and w is constant between two crossings of a
/// soup without a rim (closed, even if it overlaps itself or comes twice). This bounds how far w can
/// change along a piece of sample line that crosses no triangle.
class WindingRim {
 public:
  explicit WindingRim(const SurfaceMesh& mesh);

  bool empty() const { return edges_.empty(); }
  std::size_t edgeCount() const { return edges_.size(); }

  /// An upper bound on |∇w| over the box [low, high] (a piece of an axis-aligned line, say); returns
  /// as soon as the bound passes `enough` (with a value above it).
  double gradientBound(const Eigen::Vector3d& low, const Eigen::Vector3d& high, double enough) const;

 private:
  struct Edge {
    Eigen::Vector3d low, high;  ///< its bounding box
    double weight;              ///< multiplicity × length / 4π
  };
  struct Node {
    Eigen::Vector3d low, high;
    double weight = 0;  ///< its edges' weights summed
    std::int32_t first = 0, count = 0, left = -1, right = -1;
  };
  std::int32_t build(std::int32_t first, std::int32_t count);

  std::vector<Edge> edges_;
  std::vector<Node> nodes_;
};

}  // namespace hexflesh
