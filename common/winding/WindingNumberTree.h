#pragma once
#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// The generalised winding number of a triangle soup at p (Jacobson et al. 2013):
///   w(p) = (1 / 4π) Σ_t Ω_t(p),
/// Ω_t the signed solid angle of triangle t seen from p (Van Oosterom & Strackee 1983), positive
/// where p sees the triangle's back (its counter-clockwise side faces away). w is 1 inside and 0
/// outside a closed, outward-oriented surface, k where k sheets overlap, and varies smoothly near the
/// holes of an open one; a point is inside when w ≥ ½. Brute force over every triangle: the reference
/// for the tests, and the near field of WindingNumberTree.
double exactWindingNumber(const SurfaceMesh& mesh, const Eigen::Vector3d& p);

/// The signed solid angle of triangle (a, b, c) seen from the origin, divided by 4π.
double triangleWindingNumber(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Fast winding numbers of one triangle soup (Barill et al. 2018, "Fast winding numbers for soups and
/// clouds"): a binary tree over the triangles (median splits of their centroids, at most
/// kWindingLeafSize per leaf), each node carrying its Taylor expansion to second order about its
/// area-weighted centroid c: Σ a_t n_t, Σ a_t (x̄_t − c) n_tᵀ and Σ_t n_t ∫_t (x − c)(x − c)ᵀ dA.
/// A query farther from c than β times the node's radius takes the expansion; nearer, it opens the
/// node, down to exact solid angles at the leaves, computed over a leaf's triangles at once (its
/// corners laid out lane by lane; the same arithmetic as triangleWindingNumber, so the same bits).
///
/// The tree depends only on the mesh, and a query sums in one fixed order: w(p) is the same bits
/// for any thread, tile or chunk that asks. Thread-safe.
class WindingNumberTree {
 public:
  /// @param[in] mesh  any triangles (open, overlapping, flipped, duplicated); must outlive the tree
  /// @param[in] beta  accuracy: larger is more exact and slower (Barill et al. use 2)
  explicit WindingNumberTree(const SurfaceMesh& mesh, double beta = 2.0);

  /// w(p), within 5e-3 of exactWindingNumber for β = 2 and 1e-3 for β = 4 (tested); the error
  /// of one node's expansion falls as (r / d)³.
  double operator()(const Eigen::Vector3d& p) const;

  double beta() const { return beta_; }
  std::size_t nodeCount() const { return nodes_.size(); }

 private:
  struct Node {
    Eigen::Vector3d centre;              ///< area-weighted centroid of its triangles
    double radiusSquared = 0;            ///< (β × the largest distance from centre to a vertex)²
    Eigen::Vector3d normalSum;           ///< Σ a_t n_t
    Eigen::Matrix3d firstMoment;         ///< Σ a_t (x̄_t − c) n_tᵀ
    double secondMoment[3][3][3];        ///< [i][k][j]: Σ_t n_tj ∫_t (x − c)_i (x − c)_k dA
    double firstTrace = 0;               ///< trace of firstMoment
    Eigen::Vector3d secondTrace;         ///< m: Σ_i S_imi + S_iim + S_mii, the δ terms' contraction
    std::int32_t first = 0, count = 0;   ///< its triangles: order_[first … first + count − 1]
    std::int32_t left = -1, right = -1;  ///< children, −1 at a leaf
    std::int32_t leafCorners = -1;       ///< at a leaf: its block of leafCorners_
  };
  std::int32_t build(std::int32_t first, std::int32_t count);
  void computeExpansion(Node& node) const;

  const SurfaceMesh& mesh_;
  double beta_;
  std::vector<std::int32_t> order_;  ///< triangle indices, each node's contiguous
  std::vector<Eigen::Vector3d> centroids_;
  std::vector<Node> nodes_;  ///< nodes_[0] is the root
  /// Per leaf, its triangles' corners as nine rows of kWindingLeafSize lanes (a.x, a.y, a.z, b.x, …,
  /// c.z; unused lanes 0), so that the near field's arithmetic runs over the lanes in vector registers.
  std::vector<double> leafCorners_;
};

/// Most triangles in a leaf of WindingNumberTree.
inline constexpr std::int32_t kWindingLeafSize = 8;

}  // namespace hexflesh
